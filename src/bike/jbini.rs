//! JBike6's bike files, `JBini*.m`: MATLAB assignments that JBike6 runs as a script.
//!
//! The variables are those the JBike6 thesis lists under "Parameters" (units: meters, kilograms and
//! radians; JBike6's frames, see [`crate::bike::jbike6`]), in the order JBike6 writes them:
//!
//! ```text
//! wheelbase = 1.01600000;                                   wheelbase (m)
//! head_angle = 1.23879599;                                  head angle (rad)
//! trail = 0.09096800;                                       trail (m)
//! % rear wheel
//! Drearwheel, mrearwheel, Irearwheel = [Ixx Iyy Izz], alphaIrearwheel
//! % front wheel
//! Dfrontwheel, mfrontwheel, Ifrontwheel = [Ixx Iyy Izz], alphaIfrontwheel
//! % rider
//! mrider, xcmrider, ycmrider, Iriders = [I11 I22 Izz], alphaIriders
//! % frame
//! mframe, xcmframe, ycmframe, Iframes = [I11 I22 Izz], alphaIframes
//! % front fork
//! mfork, ucmfork, vcmfork, Iforks = [I11 I22 Izz], alphaIforks
//! % front basket
//! mbasket, ucmbasket, vcmbasket, Ibaskets = [I11 I22 Izz], alphaIbaskets
//! % rear rack
//! mrack, xcmrack, ycmrack, Itracks = [I11 I22 Izz], alphaTrack
//! ```
//!
//! `D…` is a wheel's diameter, `m…` a mass, `xcm…`/`ycm…` a rear body's centre of mass in x, y and
//! `ucm…`/`vcm…` a front body's in the steer-axis frame u, v (JBike6 saves front bodies in u, v), `I…` the
//! principal moments about the centre of mass and `alphaI…` the angle of axis 1 from +x. A wheel's
//! `Ixx` and `Iyy` must be equal (JBike6's wheels are symmetric) and its `alpha` is then irrelevant; it is
//! read and ignored, and written as 0. The rack's two names are spelt as the thesis prints them
//! (`Itracks`, `alphaTrack`); the regular spellings `Iracks` and `alphaIracks` are read as well.
//!
//! JBike6 writes the gravity g and the critical speeds only as comments (`% g = 9.80665000;`) and does
//! not read them back. whipple writes the same comments and reads `% g = …;` back (or an assignment
//! `g = …;`); without either, g is JBike6's default, 9.80665 m/s². The bike's name is the string
//! `name = '…';` or, failing that, the file name without `JBini` and `.m`, underscores read as spaces;
//! `description = '…';` is its free text. Uncertainties, which JBike6 has no place for, are comments
//! `% uncertainty: mrider = 1.5;` (vector elements as `Iriders(1)`), read back by whipple.
//!
//! The reader understands the MATLAB that such files hold: `%` comments, statements ended by `;` or `,`
//! (several on a line), `...` continuations, strings in quotes, cell arrays of strings, row vectors
//! (`[a b c]`, `[a, b, c]`) and numeric expressions with `pi`, `+ - * / ^` and parentheses (numbers with
//! an `e` or `d` exponent). Other variables are ignored; a line that is none of this is an error naming
//! the file, the line number and the line, as is a number followed by a unit, a variable given twice and
//! a missing variable.

use std::fmt::Write as _;
use std::path::Path;

use super::jbike6::Jbike6;
use super::params::{BASKET, FORK, FRAME, FRONT_WHEEL, JB_SLOTS, RACK, REAR_WHEEL, RIDER};
use super::{Bike, BikeError, Description};
use crate::doc::{DocError, Location, shown};
use crate::linear::Matrices;
use crate::stability::{CharPoly, critical_speeds};

/// JBike6's default gravity (m/s²), used when a JBini file gives none.
pub const DEFAULT_G: f64 = 9.80665;

/// How many digits a JBini file is written with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Precision {
    /// Shortest round-trip decimals (up to 17 significant digits): reading the file back gives
    /// bit-identical parameters.
    #[default]
    Full,
    /// Eight decimals, as JBike6 writes its files (`wheelbase = 1.01600000;`).
    Jbike6,
}

/// What a JBini variable holds.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// One number, the JBike6 slot.
    Scalar(usize),
    /// A wheel's `[Ixx Iyy Izz]`: the slots of Ixx (= Iyy) and Izz.
    Wheel(usize, usize),
    /// A body's `[I11 I22 Izz]`: the slot of I11 (then I22, Izz).
    Body(usize),
    /// A wheel's principal axis angle: read, ignored (the wheel is symmetric), written as 0.
    WheelAlpha,
}

/// A JBini variable: its names (the first is written), what it holds, its meaning with unit.
struct Var {
    names: &'static [&'static str],
    kind: Kind,
    meaning: &'static str,
}

/// A comment line of the written file, before the variable at the same index of [`VARS`].
fn group_comment(index: usize) -> Option<&'static str> {
    match index {
        3 => Some("% rear wheel"),
        7 => Some("% front wheel"),
        11 => Some("% rider"),
        16 => Some("% frame"),
        21 => Some("% front fork"),
        26 => Some("% front basket"),
        31 => Some("% rear rack"),
        _ => None,
    }
}

const fn v(names: &'static [&'static str], kind: Kind, meaning: &'static str) -> Var {
    Var {
        names,
        kind,
        meaning,
    }
}

/// The variables of a JBini file, in the order JBike6 writes them (the thesis's "Parameters" listing).
const VARS: [Var; 36] = [
    v(&["wheelbase"], Kind::Scalar(0), "wheelbase, m"),
    v(&["head_angle"], Kind::Scalar(1), "head angle, rad"),
    v(&["trail"], Kind::Scalar(2), "trail, m"),
    v(
        &["Drearwheel"],
        Kind::Scalar(REAR_WHEEL),
        "rear wheel diameter, m",
    ),
    v(
        &["mrearwheel"],
        Kind::Scalar(REAR_WHEEL + 1),
        "rear wheel mass, kg",
    ),
    v(
        &["Irearwheel"],
        Kind::Wheel(REAR_WHEEL + 2, REAR_WHEEL + 3),
        "rear wheel [Ixx Iyy Izz], kg m^2",
    ),
    v(
        &["alphaIrearwheel"],
        Kind::WheelAlpha,
        "rear wheel principal axis angle, rad",
    ),
    v(
        &["Dfrontwheel"],
        Kind::Scalar(FRONT_WHEEL),
        "front wheel diameter, m",
    ),
    v(
        &["mfrontwheel"],
        Kind::Scalar(FRONT_WHEEL + 1),
        "front wheel mass, kg",
    ),
    v(
        &["Ifrontwheel"],
        Kind::Wheel(FRONT_WHEEL + 2, FRONT_WHEEL + 3),
        "front wheel [Ixx Iyy Izz], kg m^2",
    ),
    v(
        &["alphaIfrontwheel"],
        Kind::WheelAlpha,
        "front wheel principal axis angle, rad",
    ),
    v(&["mrider"], Kind::Scalar(RIDER), "rider mass, kg"),
    v(
        &["xcmrider"],
        Kind::Scalar(RIDER + 1),
        "rider centre of mass x, m",
    ),
    v(
        &["ycmrider"],
        Kind::Scalar(RIDER + 2),
        "rider centre of mass y, m",
    ),
    v(
        &["Iriders"],
        Kind::Body(RIDER + 3),
        "rider [I11 I22 Izz], kg m^2",
    ),
    v(
        &["alphaIriders"],
        Kind::Scalar(RIDER + 6),
        "rider principal axis angle, rad",
    ),
    v(&["mframe"], Kind::Scalar(FRAME), "frame mass, kg"),
    v(
        &["xcmframe"],
        Kind::Scalar(FRAME + 1),
        "frame centre of mass x, m",
    ),
    v(
        &["ycmframe"],
        Kind::Scalar(FRAME + 2),
        "frame centre of mass y, m",
    ),
    v(
        &["Iframes"],
        Kind::Body(FRAME + 3),
        "frame [I11 I22 Izz], kg m^2",
    ),
    v(
        &["alphaIframes"],
        Kind::Scalar(FRAME + 6),
        "frame principal axis angle, rad",
    ),
    v(&["mfork"], Kind::Scalar(FORK), "front fork mass, kg"),
    v(
        &["ucmfork"],
        Kind::Scalar(FORK + 1),
        "front fork centre of mass u, m",
    ),
    v(
        &["vcmfork"],
        Kind::Scalar(FORK + 2),
        "front fork centre of mass v, m",
    ),
    v(
        &["Iforks"],
        Kind::Body(FORK + 3),
        "front fork [I11 I22 Izz], kg m^2",
    ),
    v(
        &["alphaIforks"],
        Kind::Scalar(FORK + 6),
        "front fork principal axis angle, rad",
    ),
    v(&["mbasket"], Kind::Scalar(BASKET), "front basket mass, kg"),
    v(
        &["ucmbasket"],
        Kind::Scalar(BASKET + 1),
        "front basket centre of mass u, m",
    ),
    v(
        &["vcmbasket"],
        Kind::Scalar(BASKET + 2),
        "front basket centre of mass v, m",
    ),
    v(
        &["Ibaskets"],
        Kind::Body(BASKET + 3),
        "front basket [I11 I22 Izz], kg m^2",
    ),
    v(
        &["alphaIbaskets"],
        Kind::Scalar(BASKET + 6),
        "front basket principal axis angle, rad",
    ),
    v(&["mrack"], Kind::Scalar(RACK), "rear rack mass, kg"),
    v(
        &["xcmrack"],
        Kind::Scalar(RACK + 1),
        "rear rack centre of mass x, m",
    ),
    v(
        &["ycmrack"],
        Kind::Scalar(RACK + 2),
        "rear rack centre of mass y, m",
    ),
    v(
        &["Itracks", "Iracks"],
        Kind::Body(RACK + 3),
        "rear rack [I11 I22 Izz], kg m^2",
    ),
    v(
        &["alphaTrack", "alphaIracks"],
        Kind::Scalar(RACK + 6),
        "rear rack principal axis angle, rad",
    ),
];

/// Whether `name` is one of the variables of a JBini file (for recognising the format).
pub(crate) fn is_jbini_name(name: &str) -> bool {
    VARS.iter().any(|v| v.names.contains(&name))
}

/// The index in [`VARS`] of a variable name.
fn var_of(name: &str) -> Option<usize> {
    VARS.iter().position(|v| v.names.contains(&name))
}

// ---------------------------------------------------------------------------------------------------
// Reading: tokens, values, statements.

/// A token of a MATLAB statement, with whether white space precedes it.
#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Ident(String),
    Str(String),
    /// One of `+ - * / ^ ( ) [ ] { } , ; =` (element-wise `.*`, `./`, `.^` are `*`, `/`, `^`).
    Op(char),
}

#[derive(Debug, Clone, PartialEq)]
struct Token {
    tok: Tok,
    space: bool,
}

/// A value of an assignment.
#[derive(Debug, Clone, PartialEq)]
enum Value {
    Num(f64),
    Vector(Vec<f64>),
    Str(String),
    Cell(Vec<String>),
}

impl Value {
    fn describe(&self) -> &'static str {
        match self {
            Value::Num(_) => "a number",
            Value::Vector(_) => "a vector",
            Value::Str(_) => "a string",
            Value::Cell(_) => "a cell array",
        }
    }
}

/// The advice for a number followed by a name.
const NO_UNITS: &str =
    "JBini values are plain numbers in meters, kilograms and radians, without units";

/// Splits the code of a logical line into tokens.
fn tokenize(code: &str) -> Result<Vec<Token>, String> {
    let chars: Vec<char> = code.chars().collect();
    let mut out: Vec<Token> = Vec::new();
    let mut i = 0;
    let mut space = false;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            space = true;
            i += 1;
            continue;
        }
        let tok = if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            if i < chars.len() && matches!(chars[i], 'e' | 'E' | 'd' | 'D') {
                let mut j = i + 1;
                if j < chars.len() && matches!(chars[j], '+' | '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    while j < chars.len() && chars[j].is_ascii_digit() {
                        j += 1;
                    }
                    i = j;
                }
            }
            let text: String = chars[start..i]
                .iter()
                .map(|&c| if c == 'd' || c == 'D' { 'e' } else { c })
                .collect();
            let x: f64 = text.parse().map_err(|_| {
                format!(
                    "`{}` is not a number",
                    chars[start..i].iter().collect::<String>()
                )
            })?;
            i -= 1;
            Tok::Num(x)
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i + 1 < chars.len() && (chars[i + 1].is_alphanumeric() || chars[i + 1] == '_') {
                i += 1;
            }
            Tok::Ident(chars[start..=i].iter().collect())
        } else if c == '\'' || c == '"' {
            let transpose = c == '\''
                && !space
                && matches!(
                    out.last().map(|t| &t.tok),
                    Some(Tok::Num(_) | Tok::Ident(_) | Tok::Str(_) | Tok::Op(')' | ']' | '}'))
                );
            if transpose {
                return Err("the transpose operator `'` is not supported".into());
            }
            let mut s = String::new();
            let mut j = i + 1;
            loop {
                match chars.get(j) {
                    None => return Err(format!("unterminated string: no closing {c}")),
                    Some(&d) if d == c && chars.get(j + 1) == Some(&c) => {
                        s.push(c);
                        j += 2;
                    }
                    Some(&d) if d == c => break,
                    Some(&d) => {
                        s.push(d);
                        j += 1;
                    }
                }
            }
            i = j;
            Tok::Str(s)
        } else if c == '.' && matches!(chars.get(i + 1), Some('*' | '/' | '^')) {
            i += 1;
            Tok::Op(chars[i])
        } else if "+-*/^()[]{},;=".contains(c) {
            Tok::Op(c)
        } else {
            return Err(format!("unexpected character `{c}`"));
        };
        out.push(Token { tok, space });
        space = false;
        i += 1;
    }
    Ok(out)
}

/// A recursive-descent parser of one statement's tokens.
struct Parser<'t> {
    toks: &'t [Token],
    pos: usize,
}

fn tok_text(t: &Tok) -> String {
    match t {
        Tok::Num(x) => format!("{x}"),
        Tok::Ident(s) => s.clone(),
        Tok::Str(s) => format!("'{s}'"),
        Tok::Op(c) => c.to_string(),
    }
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Token> {
        self.toks.get(self.pos)
    }

    fn peek_at(&self, k: usize) -> Option<&Token> {
        self.toks.get(self.pos + k)
    }

    fn is_op(&self, c: char) -> bool {
        matches!(self.peek(), Some(Token { tok: Tok::Op(d), .. }) if *d == c)
    }

    /// Whether the next token starts a new element of a bracketed list: an operand after white
    /// space, or a sign after white space that sticks to what follows (`[1 -2]` has two elements).
    fn starts_element(&self) -> bool {
        let Some(t) = self.peek() else { return false };
        if !t.space {
            return false;
        }
        match &t.tok {
            Tok::Num(_) | Tok::Ident(_) | Tok::Str(_) | Tok::Op('(' | '[') => true,
            Tok::Op('+' | '-') => self.peek_at(1).is_some_and(|n| !n.space),
            _ => false,
        }
    }

    fn expr(&mut self, in_list: bool) -> Result<f64, String> {
        let mut x = self.term(in_list)?;
        loop {
            if in_list && self.starts_element() {
                return Ok(x);
            }
            if self.is_op('+') {
                self.pos += 1;
                x += self.term(in_list)?;
            } else if self.is_op('-') {
                self.pos += 1;
                x -= self.term(in_list)?;
            } else {
                return Ok(x);
            }
        }
    }

    fn term(&mut self, in_list: bool) -> Result<f64, String> {
        let mut x = self.unary(in_list)?;
        loop {
            if in_list && self.starts_element() {
                return Ok(x);
            }
            if self.is_op('*') {
                self.pos += 1;
                x *= self.unary(in_list)?;
            } else if self.is_op('/') {
                self.pos += 1;
                x /= self.unary(in_list)?;
            } else {
                return Ok(x);
            }
        }
    }

    fn unary(&mut self, in_list: bool) -> Result<f64, String> {
        if self.is_op('-') {
            self.pos += 1;
            return Ok(-self.unary(in_list)?);
        }
        if self.is_op('+') {
            self.pos += 1;
            return self.unary(in_list);
        }
        let base = self.primary(in_list)?;
        if self.is_op('^') && !(in_list && self.starts_element()) {
            self.pos += 1;
            let e = self.unary(in_list)?;
            return Ok(base.powf(e));
        }
        Ok(base)
    }

    fn primary(&mut self, in_list: bool) -> Result<f64, String> {
        let Some(t) = self.peek().cloned() else {
            return Err("a value is missing".into());
        };
        self.pos += 1;
        let x = match &t.tok {
            Tok::Num(x) => *x,
            Tok::Ident(name) if name == "pi" => std::f64::consts::PI,
            Tok::Ident(name) => {
                return Err(format!(
                    "unknown name `{name}`: whipple evaluates numbers, `pi` and + - * / ^ only"
                ));
            }
            Tok::Op('(') => {
                let x = self.expr(false)?;
                if !self.is_op(')') {
                    return Err("unclosed `(`".into());
                }
                self.pos += 1;
                x
            }
            Tok::Str(_) => return Err("a string is not a number".into()),
            other => return Err(format!("unexpected `{}`", tok_text(other))),
        };
        // A name right after a number, as in `1.016 m` or `72 deg`, is a unit.
        if let Some(Token {
            tok: Tok::Ident(unit),
            ..
        }) = self.peek()
            && !in_list
        {
            return Err(format!("unexpected `{unit}` after the number: {NO_UNITS}"));
        }
        if let Some(Token {
            tok: Tok::Ident(unit),
            space: false,
        }) = self.peek()
        {
            return Err(format!("unexpected `{unit}` after the number: {NO_UNITS}"));
        }
        Ok(x)
    }

    /// `[a b c]` after the `[`: the numbers up to the matching `]`.
    fn vector(&mut self) -> Result<Vec<f64>, String> {
        let mut out = Vec::new();
        loop {
            if self.is_op(']') {
                self.pos += 1;
                return Ok(out);
            }
            if self.peek().is_none() {
                return Err("unclosed `[`: the vector has no `]`".into());
            }
            if self.is_op(',') || self.is_op(';') {
                self.pos += 1;
                continue;
            }
            if let Some(Token {
                tok: Tok::Ident(unit),
                ..
            }) = self.peek()
                && !out.is_empty()
                && unit != "pi"
            {
                return Err(format!("unexpected `{unit}` in the vector: {NO_UNITS}"));
            }
            out.push(self.expr(true)?);
        }
    }

    /// `{'a' 'b'}` after the `{`: the strings up to the matching `}`.
    fn cell(&mut self) -> Result<Vec<String>, String> {
        let mut out = Vec::new();
        loop {
            let Some(t) = self.peek().cloned() else {
                return Err("unclosed `{`: the cell array has no `}`".into());
            };
            self.pos += 1;
            match t.tok {
                Tok::Op('}') => return Ok(out),
                Tok::Op(',' | ';') => {}
                Tok::Str(s) => out.push(s),
                Tok::Num(x) => out.push(format!("{x}")),
                other => {
                    return Err(format!(
                        "unexpected `{}` in the cell array",
                        tok_text(&other)
                    ));
                }
            }
        }
    }

    /// The value of an assignment, up to the end of the tokens.
    fn value(&mut self) -> Result<Value, String> {
        let value = match self.peek().map(|t| t.tok.clone()) {
            None => return Err("the value is missing after `=`".into()),
            Some(Tok::Str(s)) => {
                self.pos += 1;
                Value::Str(s)
            }
            Some(Tok::Op('[')) => {
                self.pos += 1;
                Value::Vector(self.vector()?)
            }
            Some(Tok::Op('{')) => {
                self.pos += 1;
                Value::Cell(self.cell()?)
            }
            Some(_) => Value::Num(self.expr(false)?),
        };
        match self.peek() {
            None => Ok(value),
            Some(t) => Err(format!("unexpected `{}` after the value", tok_text(&t.tok))),
        }
    }
}

/// One statement: `name = value`.
fn statement(toks: &[Token]) -> Result<(String, Value), String> {
    let name = match toks.first().map(|t| &t.tok) {
        Some(Tok::Ident(n)) => n.clone(),
        _ => return Err("expected an assignment `name = value;`".into()),
    };
    match toks.get(1).map(|t| &t.tok) {
        Some(Tok::Op('=')) => {}
        Some(Tok::Op('(')) => {
            return Err(format!(
                "`{name}(…) = …` assigns an element: give the whole value, `{name} = …;`"
            ));
        }
        _ => return Err("expected an assignment `name = value;`".into()),
    }
    let mut p = Parser {
        toks: &toks[2..],
        pos: 0,
    };
    let value = p.value()?;
    if let Value::Num(x) = value
        && !x.is_finite()
    {
        return Err("the value must be a finite number".into());
    }
    if let Value::Vector(xs) = &value
        && xs.iter().any(|x| !x.is_finite())
    {
        return Err("every element must be a finite number".into());
    }
    Ok((name, value))
}

/// Splits tokens into statements at `;` and `,` outside brackets.
fn statements(toks: Vec<Token>) -> Result<Vec<Vec<Token>>, String> {
    let mut out = vec![Vec::new()];
    let mut depth = 0i32;
    for t in toks {
        match t.tok {
            Tok::Op('[' | '(' | '{') => depth += 1,
            Tok::Op(']' | ')' | '}') => depth -= 1,
            _ => {}
        }
        if depth < 0 {
            return Err(format!("unmatched `{}`", tok_text(&t.tok)));
        }
        if depth == 0 && matches!(t.tok, Tok::Op(';' | ',')) {
            out.push(Vec::new());
        } else if let Some(last) = out.last_mut() {
            last.push(t);
        }
    }
    if depth > 0 {
        return Err("unclosed bracket: the line ends inside `[`, `(` or `{`".into());
    }
    out.retain(|s| !s.is_empty());
    Ok(out)
}

/// Splits a line into code and comment at the first `%` outside a string.
fn split_comment(line: &str) -> (&str, Option<&str>) {
    let mut quote: Option<char> = None;
    let mut prev: Option<char> = None;
    for (i, c) in line.char_indices() {
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None if c == '%' => return (&line[..i], Some(&line[i + 1..])),
            None if c == '"' => quote = Some(c),
            None if c == '\'' => {
                // A quote after an operand is MATLAB's transpose, not a string.
                let operand = prev.is_some_and(|p| p.is_alphanumeric() || "_)]}.'".contains(p));
                if !operand {
                    quote = Some(c);
                }
            }
            None => {}
        }
        if !c.is_whitespace() {
            prev = Some(c);
        }
    }
    (line, None)
}

/// An assignment or special comment found in the file.
struct Found {
    value: Value,
    line: usize,
    text: String,
}

/// The special comments whipple reads: `% g = …;` and `% uncertainty: NAME = …;`.
enum Special {
    G(f64),
    Sigma(String, f64),
}

fn special_comment(comment: &str) -> Option<Result<Special, String>> {
    let c = comment.trim_start_matches('%').trim();
    if let Some(rest) = c.strip_prefix("uncertainty:") {
        let rest = rest.trim().trim_end_matches(';').trim_end();
        let Some((name, value)) = rest.split_once('=') else {
            return Some(Err("expected `% uncertainty: NAME = SIGMA;`".into()));
        };
        let name = name.trim().to_string();
        let sigma = tokenize(value).and_then(|toks| {
            let mut p = Parser {
                toks: &toks,
                pos: 0,
            };
            let x = p.expr(false)?;
            match p.peek() {
                None => Ok(x),
                Some(t) => Err(format!("unexpected `{}` after the value", tok_text(&t.tok))),
            }
        });
        return Some(sigma.map(|s| Special::Sigma(name, s)));
    }
    let rest = c.strip_prefix('g')?;
    if !rest.trim_start().starts_with('=') {
        return None;
    }
    let toks = tokenize(c).ok()?;
    let stmts = statements(toks).ok()?;
    match stmts.as_slice() {
        [one] => match statement(one) {
            Ok((_, Value::Num(g))) => Some(Ok(Special::G(g))),
            _ => None,
        },
        _ => None,
    }
}

impl Bike {
    /// Parse the text of a JBini file (see the module documentation); `path` is used in messages, for
    /// the bike's name when the file has no `name`, and kept as the bike's origin.
    ///
    /// # Errors
    ///
    /// A line that is not MATLAB this reader understands ([`BikeError::Line`], with the file, the line
    /// number and the line), a number with a unit, a non-number, a variable given twice, a vector of the
    /// wrong length, a wheel whose `Ixx` and `Iyy` differ, or missing variables
    /// ([`BikeError::Missing`], naming each). Validity rules are not checked here: see
    /// [`Bike::validate`].
    pub fn from_jbini_str(text: &str, path: impl AsRef<Path>) -> Result<Bike, BikeError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let line_err = |line: usize, text: &str, message: String| BikeError::Line {
            location: Location::new(file.clone(), Some(line)),
            line: shown(text),
            message,
        };
        // Logical lines: `...` continues a line.
        let mut logical: Vec<(usize, String, String)> = Vec::new();
        let mut pending: Option<(usize, String, String)> = None;
        for (i, raw) in text.lines().enumerate() {
            let (code, _) = split_comment(raw);
            let code = code.trim_end();
            let (code, continued) = match code.strip_suffix("...") {
                Some(c) => (c, true),
                None => (code, false),
            };
            let entry = match pending.take() {
                Some((n, mut c, mut shown_text)) => {
                    c.push(' ');
                    c.push_str(code);
                    shown_text.push(' ');
                    shown_text.push_str(raw.trim());
                    (n, c, shown_text)
                }
                None => (i + 1, code.to_string(), raw.to_string()),
            };
            if continued {
                pending = Some(entry);
            } else {
                logical.push(entry);
            }
        }
        if let Some(entry) = pending {
            logical.push(entry);
        }

        let mut found: Vec<(String, Found)> = Vec::new();
        let mut g: Option<(f64, usize)> = None;
        let mut sigmas: Vec<(String, f64, usize, String)> = Vec::new();
        for (line, code, raw) in &logical {
            if code.trim().is_empty() {
                match special_comment(raw.trim()) {
                    Some(Ok(Special::G(x))) => {
                        if let Some((_, first)) = g {
                            return Err(line_err(
                                *line,
                                raw,
                                format!("g is already given on line {first}"),
                            ));
                        }
                        g = Some((x, *line));
                    }
                    Some(Ok(Special::Sigma(name, s))) => sigmas.push((name, s, *line, raw.clone())),
                    Some(Err(m)) => return Err(line_err(*line, raw, m)),
                    None => {}
                }
                continue;
            }
            let toks = tokenize(code).map_err(|m| line_err(*line, raw, m))?;
            for stmt in statements(toks).map_err(|m| line_err(*line, raw, m))? {
                let (name, value) = statement(&stmt).map_err(|m| line_err(*line, raw, m))?;
                if name == "g" {
                    let Value::Num(x) = value else {
                        return Err(line_err(*line, raw, "g must be a number".into()));
                    };
                    if let Some((_, first)) = g {
                        return Err(line_err(
                            *line,
                            raw,
                            format!("g is already given on line {first}"),
                        ));
                    }
                    g = Some((x, *line));
                    continue;
                }
                let same = |n: &str| match (var_of(n), var_of(&name)) {
                    (Some(a), Some(b)) => a == b,
                    _ => n == name,
                };
                if let Some((first_name, first)) = found.iter().find(|(n, _)| same(n)) {
                    return Err(line_err(
                        *line,
                        raw,
                        format!(
                            "`{name}` is given twice: `{first_name}` is already given on line {}",
                            first.line
                        ),
                    ));
                }
                found.push((
                    name,
                    Found {
                        value,
                        line: *line,
                        text: raw.clone(),
                    },
                ));
            }
        }
        if found.is_empty() && g.is_none() {
            return Err(DocError::Empty {
                location: Location::new(file.clone(), None),
                hint: ": a JBini file assigns JBike6's variables, `wheelbase = 1.016;` and so on"
                    .into(),
            }
            .into());
        }

        let mut j = Jbike6::zero(g.map_or(DEFAULT_G, |(x, _)| x));
        let mut lines = vec![None; JB_SLOTS];
        if let Some((_, line)) = g {
            lines[3] = Some(line);
        }
        let mut missing = Vec::new();
        for var in &VARS {
            let Some((name, f)) = found.iter().find(|(n, _)| var.names.contains(&n.as_str()))
            else {
                if var.kind != Kind::WheelAlpha {
                    missing.push(format!("`{}` ({})", var.names[0], var.meaning));
                }
                continue;
            };
            let err = |m: String| line_err(f.line, &f.text, m);
            let mut set = |slot: usize, x: f64| {
                if let Some(p) = j.slot_mut(slot) {
                    *p = x;
                }
                lines[slot] = Some(f.line);
            };
            match (var.kind, &f.value) {
                (Kind::Scalar(slot), Value::Num(x)) => set(slot, *x),
                (Kind::WheelAlpha, Value::Num(_)) => {}
                (Kind::Wheel(ixx, izz), Value::Vector(xs)) if xs.len() == 3 => {
                    if xs[0] != xs[1] {
                        return Err(err(format!(
                            "JBike6's wheels are symmetric: `{name}` = [Ixx Iyy Izz] needs Ixx = Iyy, \
                             found {} and {}",
                            xs[0], xs[1]
                        )));
                    }
                    set(ixx, xs[0]);
                    set(izz, xs[2]);
                }
                (Kind::Body(first), Value::Vector(xs)) if xs.len() == 3 => {
                    for (k, x) in xs.iter().enumerate() {
                        set(first + k, *x);
                    }
                }
                (Kind::Wheel(..), Value::Vector(xs)) => {
                    return Err(err(format!(
                        "`{name}` must be a vector of 3 numbers [Ixx Iyy Izz], found {}",
                        xs.len()
                    )));
                }
                (Kind::Body(_), Value::Vector(xs)) => {
                    return Err(err(format!(
                        "`{name}` must be a vector of 3 numbers [I11 I22 Izz], found {}",
                        xs.len()
                    )));
                }
                (Kind::Wheel(..) | Kind::Body(_), other) => {
                    return Err(err(format!(
                        "`{name}` must be a vector of 3 numbers, found {}",
                        other.describe()
                    )));
                }
                (_, other) => {
                    return Err(err(format!(
                        "`{name}` must be one number, found {}",
                        other.describe()
                    )));
                }
            }
        }
        if !missing.is_empty() {
            return Err(BikeError::Missing {
                location: Location::new(file.clone(), None),
                what: "variables of a JBini file".into(),
                missing,
            });
        }

        let text_of = |key: &str| {
            found
                .iter()
                .find(|(n, _)| n == key)
                .and_then(|(_, f)| match &f.value {
                    Value::Str(s) => Some(s.clone()),
                    Value::Cell(c) => Some(c.join("\n")),
                    _ => None,
                })
        };
        let name = text_of("name").unwrap_or_else(|| name_from_path(path));
        let mut bike = Bike::new(name, Description::Jbike6(j)).with_origin(file.clone(), lines);
        bike.about = text_of("description");

        let mut slots = Vec::new();
        for (name, s, line, raw) in sigmas {
            let slot = sigma_slot(&name).ok_or_else(|| {
                line_err(
                    line,
                    &raw,
                    format!("`{name}` is not a JBini parameter (vector elements are written `Iriders(1)`)"),
                )
            })?;
            if !(s.is_finite() && s >= 0.0) {
                return Err(line_err(
                    line,
                    &raw,
                    "an uncertainty must be a finite number >= 0".into(),
                ));
            }
            if slots.iter().any(|&(t, _)| t == slot) {
                return Err(line_err(
                    line,
                    &raw,
                    format!("the uncertainty of `{name}` is given twice"),
                ));
            }
            slots.push((slot, s));
        }
        Ok(bike.with_sigma_slots(slots))
    }

    /// The bike as a JBini file (see the module documentation), converted to the JBike6 description if
    /// needed, front bodies in u, v. [`Precision::Full`] writes every number so that it reads back
    /// bit-identically; [`Precision::Jbike6`] writes eight decimals, as JBike6 does.
    ///
    /// The uncertainties go into `% uncertainty:` comments; use [`Bike::export`] to learn which ones a
    /// conversion could not carry.
    pub fn to_jbini_string(&self, precision: Precision) -> String {
        let c = self.front_in_uv();
        let bike = &c.bike;
        let Description::Jbike6(j) = &bike.description else {
            return String::new();
        };
        let num = |x: f64| match precision {
            Precision::Full => format!("{x:?}"),
            Precision::Jbike6 => format!("{:.8}", if x == 0.0 { 0.0 } else { x }),
        };
        let slots = j.slots();
        let mut s = String::new();
        let _ = writeln!(
            s,
            "% JBini file: bike parameters for JBike6, written by whipple {}.\n\
             % Units are meters, kilograms, and radians. x forward and y up from the rear wheel contact;\n\
             % fork and basket centres of mass in the uv (steer axis) frame; alpha counter-clockwise from x.",
            env!("CARGO_PKG_VERSION")
        );
        let _ = writeln!(s, "name = {};", matlab_string(&bike.name));
        if let Some(about) = &bike.about {
            let _ = writeln!(s, "description = {};", matlab_string(about));
        }
        let _ = writeln!(s);
        for (i, var) in VARS.iter().enumerate() {
            if let Some(c) = group_comment(i) {
                let _ = writeln!(s, "\n{c}");
            }
            let value = match var.kind {
                Kind::Scalar(slot) => num(slots[slot]),
                Kind::WheelAlpha => num(0.0),
                Kind::Wheel(ixx, izz) => format!(
                    "[{} {} {}]",
                    num(slots[ixx]),
                    num(slots[ixx]),
                    num(slots[izz])
                ),
                Kind::Body(first) => format!(
                    "[{} {} {}]",
                    num(slots[first]),
                    num(slots[first + 1]),
                    num(slots[first + 2])
                ),
            };
            let _ = writeln!(s, "{} = {value};", var.names[0]);
        }
        let _ = writeln!(
            s,
            "\n% Gravity and critical speeds (0 to 10 m/s), as comments: JBike6 does not read them back.\n% g = {};",
            num(j.g)
        );
        let cs = critical_speeds(
            &CharPoly::new(&Matrices::from_benchmark(&j.to_benchmark())),
            0.0,
            10.0,
        );
        if let Some(w) = cs.weave {
            let _ = writeln!(s, "% vweave = {};", num(w));
        }
        if let Some(c) = cs.capsize {
            let _ = writeln!(s, "% vcapsize = {};", num(c));
        }
        if bike.has_uncertainties() {
            let _ = writeln!(
                s,
                "\n% Standard uncertainties (one standard deviation), read by whipple, not by JBike6."
            );
            for &(slot, sigma) in bike.sigma_slots() {
                if let Some(name) = sigma_name(slot) {
                    let _ = writeln!(s, "% uncertainty: {name} = {sigma:?};");
                }
            }
        }
        s
    }
}

/// The name of a JBike6 slot in `% uncertainty:` comments: the variable, or `Iriders(1)` for an element.
fn sigma_name(slot: usize) -> Option<String> {
    VARS.iter()
        .find_map(|v| match v.kind {
            Kind::Scalar(s) if s == slot => Some(v.names[0].to_string()),
            Kind::Wheel(ixx, _) if ixx == slot => Some(format!("{}(1)", v.names[0])),
            Kind::Wheel(_, izz) if izz == slot => Some(format!("{}(3)", v.names[0])),
            Kind::Body(first) if (first..first + 3).contains(&slot) => {
                Some(format!("{}({})", v.names[0], slot - first + 1))
            }
            _ => None,
        })
        .or_else(|| (slot == 3).then(|| "g".to_string()))
}

/// The JBike6 slot of a name in `% uncertainty:` comments (see [`sigma_name`]; the rack's regular
/// spellings are accepted too).
fn sigma_slot(name: &str) -> Option<usize> {
    let canonical = VARS
        .iter()
        .find_map(|v| {
            v.names[1..].iter().find_map(|alias| {
                let rest = name.strip_prefix(alias)?;
                (rest.is_empty() || rest.starts_with('(')).then(|| format!("{}{rest}", v.names[0]))
            })
        })
        .unwrap_or_else(|| name.to_string());
    (0..JB_SLOTS).find(|&s| sigma_name(s).as_deref() == Some(canonical.as_str()))
}

/// A MATLAB string literal in single quotes.
fn matlab_string(s: &str) -> String {
    let one_line: String = s.replace(['\n', '\r'], " ");
    format!("'{}'", one_line.replace('\'', "''"))
}

/// The bike name from a JBini file name: `JBiniSchwinn_Crown.m` is `Schwinn Crown`.
fn name_from_path(path: &Path) -> String {
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("JBini bike");
    let rest = stem
        .strip_prefix("JBini")
        .or_else(|| stem.strip_prefix("BJini"))
        .unwrap_or(stem)
        .trim_start_matches('_');
    let name = rest.replace('_', " ");
    if name.trim().is_empty() {
        "JBini bike".to_string()
    } else {
        name
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value(text: &str) -> Result<Value, String> {
        let toks = tokenize(text)?;
        let stmts = statements(toks)?;
        statement(&stmts[0]).map(|(_, v)| v)
    }

    #[test]
    fn numbers_and_expressions() {
        assert_eq!(value("a = 1.016;"), Ok(Value::Num(1.016)));
        assert_eq!(value("a = -1.23e2"), Ok(Value::Num(-123.0)));
        assert_eq!(value("a = 1.5d1;"), Ok(Value::Num(15.0)));
        assert_eq!(value("a = .5;"), Ok(Value::Num(0.5)));
        assert_eq!(
            value("a = pi/10;"),
            Ok(Value::Num(std::f64::consts::PI / 10.0))
        );
        assert_eq!(value("a = -2^2;"), Ok(Value::Num(-4.0)));
        assert_eq!(value("a = 2*(1 + 2);"), Ok(Value::Num(6.0)));
        assert_eq!(
            value("a = 72*pi/180;"),
            Ok(Value::Num(72.0 * std::f64::consts::PI / 180.0))
        );
    }

    #[test]
    fn vectors_follow_matlab_spacing() {
        assert_eq!(
            value("a = [1 2 3];"),
            Ok(Value::Vector(vec![1.0, 2.0, 3.0]))
        );
        assert_eq!(
            value("a = [1, -2, 3];"),
            Ok(Value::Vector(vec![1.0, -2.0, 3.0]))
        );
        assert_eq!(
            value("a = [1 -2 3];"),
            Ok(Value::Vector(vec![1.0, -2.0, 3.0]))
        );
        assert_eq!(value("a = [1 - 2 3];"), Ok(Value::Vector(vec![-1.0, 3.0])));
        assert_eq!(
            value("a = [1 pi/2];"),
            Ok(Value::Vector(vec![1.0, std::f64::consts::FRAC_PI_2]))
        );
        assert!(value("a = [1 2").is_err());
    }

    #[test]
    fn units_and_strangers_are_errors() {
        assert!(value("a = 1.016 m;").unwrap_err().contains("without units"));
        assert!(value("a = 72deg;").unwrap_err().contains("without units"));
        assert!(value("a = [1 2 3] kg;").is_err());
        assert!(
            value("a = [1 2 3 kg];")
                .unwrap_err()
                .contains("without units")
        );
        assert!(
            value("a = abc;")
                .unwrap_err()
                .contains("unknown name `abc`")
        );
        assert!(value("a = 1/0;").unwrap_err().contains("finite"));
        assert!(value("a = ;").is_err());
        assert!(value("a = 1 2;").is_err());
    }

    #[test]
    fn strings_and_comments() {
        assert_eq!(value("name = 'It''s';"), Ok(Value::Str("It's".into())));
        assert_eq!(
            split_comment("a = 'x % y'; % c"),
            ("a = 'x % y'; ", Some(" c"))
        );
        assert_eq!(split_comment("a = b'; % c").1, Some(" c"));
        assert_eq!(
            value("d = {'one' 'two'};"),
            Ok(Value::Cell(vec!["one".into(), "two".into()]))
        );
    }

    #[test]
    fn names_of_files_and_uncertainty_comments() {
        assert_eq!(
            name_from_path(Path::new("JBiniSchwinn_Crown.m")),
            "Schwinn Crown"
        );
        assert_eq!(
            name_from_path(Path::new("x/JBini_Benchmark_Paper.m")),
            "Benchmark Paper"
        );
        assert_eq!(sigma_name(RIDER), Some("mrider".into()));
        assert_eq!(sigma_name(RIDER + 4), Some("Iriders(2)".into()));
        assert_eq!(sigma_name(REAR_WHEEL + 2), Some("Irearwheel(1)".into()));
        assert_eq!(sigma_name(3), Some("g".into()));
        for s in 0..JB_SLOTS {
            assert_eq!(sigma_slot(&sigma_name(s).unwrap()), Some(s), "{s}");
        }
        assert_eq!(sigma_slot("Iracks(2)"), Some(RACK + 4));
        assert_eq!(sigma_slot("alphaIracks"), Some(RACK + 6));
        assert!(is_jbini_name("Drearwheel") && !is_jbini_name("w"));
    }
}
