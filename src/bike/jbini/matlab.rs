//! The MATLAB that JBini files hold, read into assignments: `%` comments ([`split_comment`]), tokens
//! ([`tokenize`]), statements ended by `;` or `,` ([`statements`]) and the value of each assignment
//! ([`statement`]): numeric expressions with `pi`, `+ - * / ^` and parentheses, row vectors, strings
//! and cell arrays of strings. Knows nothing of JBike6's variables (see `vars`).

/// The advice for a number followed by a name.
const NO_UNITS: &str =
    "JBini values are plain numbers in meters, kilograms and radians, without units";

/// Why a line of MATLAB cannot be read; the text is the message after the line in
/// [`crate::bike::BikeError::Line`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(super) enum MatlabError {
    /// A number that does not parse, as written.
    #[error("`{0}` is not a number")]
    NotANumber(String),
    /// MATLAB's `'` after an operand.
    #[error("the transpose operator `'` is not supported")]
    Transpose,
    /// A string without its closing quote (the quote).
    #[error("unterminated string: no closing {0}")]
    Unterminated(char),
    /// A character that is no part of the MATLAB read here.
    #[error("unexpected character `{0}`")]
    Character(char),
    /// An operator with no operand after it.
    #[error("a value is missing")]
    ValueMissing,
    /// A name other than `pi` in an expression.
    #[error("unknown name `{0}`: whipple evaluates numbers, `pi` and + - * / ^ only")]
    UnknownName(String),
    /// `(` without `)`.
    #[error("unclosed `(`")]
    UnclosedParenthesis,
    /// A string where a number should be.
    #[error("a string is not a number")]
    StringNotNumber,
    /// A token where an operand should be.
    #[error("unexpected `{0}`")]
    Unexpected(String),
    /// A name right after a number: a unit.
    #[error("unexpected `{0}` after the number: {NO_UNITS}", NO_UNITS = NO_UNITS)]
    Unit(String),
    /// A name among the numbers of a vector: a unit.
    #[error("unexpected `{0}` in the vector: {NO_UNITS}", NO_UNITS = NO_UNITS)]
    UnitInVector(String),
    /// `[` without `]`.
    #[error("unclosed `[`: the vector has no `]`")]
    UnclosedVector,
    /// `{` without `}`.
    #[error("unclosed `{{`: the cell array has no `}}`")]
    UnclosedCell,
    /// Something other than a string or number in a cell array.
    #[error("unexpected `{0}` in the cell array")]
    InCell(String),
    /// Nothing after `=`.
    #[error("the value is missing after `=`")]
    NoValue,
    /// Tokens after a complete value.
    #[error("unexpected `{0}` after the value")]
    AfterValue(String),
    /// A statement that is not `name = value`.
    #[error("expected an assignment `name = value;`")]
    NotAssignment,
    /// `name(…) = …`.
    #[error("`{0}(…) = …` assigns an element: give the whole value, `{0} = …;`")]
    ElementAssignment(String),
    /// A number that is NaN or infinite (`1/0`).
    #[error("the value must be a finite number")]
    NotFinite,
    /// A vector with an element that is NaN or infinite.
    #[error("every element must be a finite number")]
    ElementNotFinite,
    /// A closing bracket without its opening one.
    #[error("unmatched `{0}`")]
    Unmatched(String),
    /// A line that ends inside brackets.
    #[error("unclosed bracket: the line ends inside `[`, `(` or `{{`")]
    UnclosedBracket,
    /// Parentheses nested deeper than [`MAX_DEPTH`] (the variable, when known).
    #[error(
        "{}nests parentheses deeper than {MAX_DEPTH} levels: write a plain number",
        .0.as_ref().map_or_else(|| "the value ".to_string(), |n| format!("the value of `{n}` "))
    )]
    TooDeep(Option<String>),
}

/// The deepest nesting of parentheses an expression may have: deeper ones are an error, not a stack
/// overflow (signs and `^` chains are read without recursion and have no limit).
pub(super) const MAX_DEPTH: usize = 256;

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
pub(super) struct Token {
    tok: Tok,
    space: bool,
}

/// A value of an assignment.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Value {
    Num(f64),
    Vector(Vec<f64>),
    Str(String),
    Cell(Vec<String>),
}

impl Value {
    /// What kind of value this is, for messages: `a number`, `a vector`…
    pub(super) fn describe(&self) -> &'static str {
        match self {
            Value::Num(_) => "a number",
            Value::Vector(_) => "a vector",
            Value::Str(_) => "a string",
            Value::Cell(_) => "a cell array",
        }
    }
}

/// Splits the code of a logical line into tokens.
pub(super) fn tokenize(code: &str) -> Result<Vec<Token>, MatlabError> {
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
            let x: f64 = text
                .parse()
                .map_err(|_| MatlabError::NotANumber(chars[start..i].iter().collect()))?;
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
                return Err(MatlabError::Transpose);
            }
            let mut s = String::new();
            let mut j = i + 1;
            loop {
                match chars.get(j) {
                    None => return Err(MatlabError::Unterminated(c)),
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
            return Err(MatlabError::Character(c));
        };
        out.push(Token { tok, space });
        space = false;
        i += 1;
    }
    Ok(out)
}

/// A binary operator and what it computes.
type BinaryOp = (char, fn(f64, f64) -> f64);

/// A recursive-descent parser of one statement's tokens.
struct Parser<'t> {
    toks: &'t [Token],
    pos: usize,
    /// How many `(` enclose the current position.
    depth: usize,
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

    /// A sum or difference of terms.
    fn expr(&mut self, in_list: bool) -> Result<f64, MatlabError> {
        self.chain(
            in_list,
            [('+', |a, b| a + b), ('-', |a, b| a - b)],
            Self::term,
        )
    }

    /// A product or quotient of factors.
    fn term(&mut self, in_list: bool) -> Result<f64, MatlabError> {
        self.chain(
            in_list,
            [('*', |a, b| a * b), ('/', |a, b| a / b)],
            Self::unary,
        )
    }

    /// `operand (op operand)*`, left to right, for the two operators `ops` with their functions;
    /// in a bracketed list it ends where a new element starts.
    fn chain(
        &mut self,
        in_list: bool,
        ops: [BinaryOp; 2],
        operand: fn(&mut Self, bool) -> Result<f64, MatlabError>,
    ) -> Result<f64, MatlabError> {
        let mut x = operand(self, in_list)?;
        loop {
            if in_list && self.starts_element() {
                return Ok(x);
            }
            let Some(&(_, f)) = ops.iter().find(|(c, _)| self.is_op(*c)) else {
                return Ok(x);
            };
            self.pos += 1;
            x = f(x, operand(self, in_list)?);
        }
    }

    /// A signed power: `-x`, `+x`, `x ^ y` (right to left, binding tighter than a sign on its left).
    ///
    /// Read as a chain `signs operand ^ signs operand ^ …` and folded from the right, without
    /// recursion, so that a long chain of signs or powers cannot overflow the stack.
    fn unary(&mut self, in_list: bool) -> Result<f64, MatlabError> {
        // Each link: whether its signs negate, and its operand.
        let mut links: Vec<(bool, f64)> = Vec::new();
        loop {
            let mut negative = false;
            loop {
                if self.is_op('-') {
                    negative = !negative;
                } else if !self.is_op('+') {
                    break;
                }
                self.pos += 1;
            }
            links.push((negative, self.primary(in_list)?));
            if self.is_op('^') && !(in_list && self.starts_element()) {
                self.pos += 1;
            } else {
                break;
            }
        }
        let mut links = links.into_iter().rev();
        let sign = |negative: bool, x: f64| if negative { -x } else { x };
        let (negative, last) = links.next().unwrap_or((false, 0.0));
        let mut x = sign(negative, last);
        for (negative, base) in links {
            x = sign(negative, base.powf(x));
        }
        Ok(x)
    }

    /// A number, `pi` or a parenthesised expression, not followed by a unit.
    fn primary(&mut self, in_list: bool) -> Result<f64, MatlabError> {
        let Some(t) = self.peek().cloned() else {
            return Err(MatlabError::ValueMissing);
        };
        self.pos += 1;
        let x = match &t.tok {
            Tok::Num(x) => *x,
            Tok::Ident(name) if name == "pi" => std::f64::consts::PI,
            Tok::Ident(name) => {
                return Err(MatlabError::UnknownName(name.clone()));
            }
            Tok::Op('(') => {
                if self.depth >= MAX_DEPTH {
                    return Err(MatlabError::TooDeep(None));
                }
                self.depth += 1;
                let x = self.expr(false)?;
                self.depth -= 1;
                if !self.is_op(')') {
                    return Err(MatlabError::UnclosedParenthesis);
                }
                self.pos += 1;
                x
            }
            Tok::Str(_) => return Err(MatlabError::StringNotNumber),
            other => return Err(MatlabError::Unexpected(tok_text(other))),
        };
        // A name right after a number, as in `1.016 m` or `72 deg`, is a unit.
        if let Some(Token {
            tok: Tok::Ident(unit),
            ..
        }) = self.peek()
            && !in_list
        {
            return Err(MatlabError::Unit(unit.clone()));
        }
        if let Some(Token {
            tok: Tok::Ident(unit),
            space: false,
        }) = self.peek()
        {
            return Err(MatlabError::Unit(unit.clone()));
        }
        Ok(x)
    }

    /// `[a b c]` after the `[`: the numbers up to the matching `]`.
    fn vector(&mut self) -> Result<Vec<f64>, MatlabError> {
        let mut out = Vec::new();
        loop {
            if self.is_op(']') {
                self.pos += 1;
                return Ok(out);
            }
            if self.peek().is_none() {
                return Err(MatlabError::UnclosedVector);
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
                return Err(MatlabError::UnitInVector(unit.clone()));
            }
            out.push(self.expr(true)?);
        }
    }

    /// `{'a' 'b'}` after the `{`: the strings up to the matching `}`.
    fn cell(&mut self) -> Result<Vec<String>, MatlabError> {
        let mut out = Vec::new();
        loop {
            let Some(t) = self.peek().cloned() else {
                return Err(MatlabError::UnclosedCell);
            };
            self.pos += 1;
            match t.tok {
                Tok::Op('}') => return Ok(out),
                Tok::Op(',' | ';') => {}
                Tok::Str(s) => out.push(s),
                Tok::Num(x) => out.push(format!("{x}")),
                other => {
                    return Err(MatlabError::InCell(tok_text(&other)));
                }
            }
        }
    }

    /// The value of an assignment, up to the end of the tokens.
    fn value(&mut self) -> Result<Value, MatlabError> {
        let value = match self.peek().map(|t| t.tok.clone()) {
            None => return Err(MatlabError::NoValue),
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
            Some(t) => Err(MatlabError::AfterValue(tok_text(&t.tok))),
        }
    }
}

/// One statement: `name = value`.
pub(super) fn statement(toks: &[Token]) -> Result<(String, Value), MatlabError> {
    let name = match toks.first().map(|t| &t.tok) {
        Some(Tok::Ident(n)) => n.clone(),
        _ => return Err(MatlabError::NotAssignment),
    };
    match toks.get(1).map(|t| &t.tok) {
        Some(Tok::Op('=')) => {}
        Some(Tok::Op('(')) => {
            return Err(MatlabError::ElementAssignment(name));
        }
        _ => return Err(MatlabError::NotAssignment),
    }
    let mut p = Parser {
        toks: &toks[2..],
        pos: 0,
        depth: 0,
    };
    let value = p.value().map_err(|e| match e {
        MatlabError::TooDeep(None) => MatlabError::TooDeep(Some(name.clone())),
        e => e,
    })?;
    if let Value::Num(x) = value
        && !x.is_finite()
    {
        return Err(MatlabError::NotFinite);
    }
    if let Value::Vector(xs) = &value
        && xs.iter().any(|x| !x.is_finite())
    {
        return Err(MatlabError::ElementNotFinite);
    }
    Ok((name, value))
}

/// Splits tokens into statements at `;` and `,` outside brackets.
pub(super) fn statements(toks: Vec<Token>) -> Result<Vec<Vec<Token>>, MatlabError> {
    let mut out = vec![Vec::new()];
    let mut depth = 0i32;
    for t in toks {
        match t.tok {
            Tok::Op('[' | '(' | '{') => depth += 1,
            Tok::Op(']' | ')' | '}') => depth -= 1,
            _ => {}
        }
        if depth < 0 {
            return Err(MatlabError::Unmatched(tok_text(&t.tok)));
        }
        if depth == 0 && matches!(t.tok, Tok::Op(';' | ',')) {
            out.push(Vec::new());
        } else if let Some(last) = out.last_mut() {
            last.push(t);
        }
    }
    if depth > 0 {
        return Err(MatlabError::UnclosedBracket);
    }
    out.retain(|s| !s.is_empty());
    Ok(out)
}

/// Splits a line into code and comment at the first `%` outside a string.
///
/// MATLAB's rules: inside a string a doubled quote (`''`, or `""` in double quotes) is the quote
/// itself and `%` is text; a `'` right after an operand is the transpose, not a string.
pub(super) fn split_comment(line: &str) -> (&str, Option<&str>) {
    let mut quote: Option<char> = None;
    let mut prev: Option<char> = None;
    let mut chars = line.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        match quote {
            Some(q) if c == q => {
                if chars.peek().is_some_and(|&(_, d)| d == q) {
                    chars.next();
                } else {
                    quote = None;
                    // A string is an operand: a `'` right after it is the transpose.
                    prev = Some(')');
                    continue;
                }
            }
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

/// The value of a numeric expression that is all of `code` (as in `% uncertainty: mrider = 1.5;`).
pub(super) fn expression(code: &str) -> Result<f64, MatlabError> {
    let toks = tokenize(code)?;
    let mut p = Parser {
        toks: &toks,
        pos: 0,
        depth: 0,
    };
    let x = p.expr(false)?;
    match p.peek() {
        None => Ok(x),
        Some(t) => Err(MatlabError::AfterValue(tok_text(&t.tok))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value(text: &str) -> Result<Value, MatlabError> {
        let toks = tokenize(text)?;
        let stmts = statements(toks)?;
        statement(&stmts[0]).map(|(_, v)| v)
    }

    /// The message of the error that reading `text` gives.
    fn message(text: &str) -> String {
        value(text).unwrap_err().to_string()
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
        assert!(message("a = 1.016 m;").contains("without units"));
        assert!(message("a = 72deg;").contains("without units"));
        assert!(value("a = [1 2 3] kg;").is_err());
        assert!(message("a = [1 2 3 kg];").contains("without units"));
        assert!(message("a = abc;").contains("unknown name `abc`"));
        assert!(message("a = 1/0;").contains("finite"));
        assert_eq!(message("a = ;"), "the value is missing after `=`");
        assert_eq!(message("a = 1 2;"), "unexpected `2` after the value");
        assert_eq!(
            message("a = 1.016 m;"),
            "unexpected `m` after the number: JBini values are plain numbers in meters, kilograms \
             and radians, without units"
        );
        assert_eq!(message("a = {1 +};"), "unexpected `+` in the cell array");
        assert_eq!(
            message("a = [1 (2];"),
            "unclosed bracket: the line ends inside `[`, `(` or `{`"
        );
        assert_eq!(
            message("a(2) = 1;"),
            "`a(…) = …` assigns an element: give the whole value, `a = …;`"
        );
        assert_eq!(expression("1 + 2"), Ok(3.0));
        assert_eq!(
            expression("1 2").unwrap_err().to_string(),
            "unexpected `2` after the value"
        );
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
    fn doubled_quotes_and_percent_inside_strings() {
        let line = "name = 'Jim''s commuter, 30% lighter fork'; % c";
        assert_eq!(
            split_comment(line),
            ("name = 'Jim''s commuter, 30% lighter fork'; ", Some(" c"))
        );
        assert_eq!(
            value(split_comment(line).0),
            Ok(Value::Str("Jim's commuter, 30% lighter fork".into()))
        );
        assert_eq!(split_comment("a = '''%'''; %c").1, Some("c"));
        assert_eq!(split_comment("a = \"x \"\"%\"; %c").1, Some("c"));
        assert_eq!(split_comment("a = 'x'' % c").1, None);
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        let nested = |n: usize| format!("mrider = {}85{};", "(".repeat(n), ")".repeat(n));
        assert_eq!(value(&nested(MAX_DEPTH)), Ok(Value::Num(85.0)));
        assert_eq!(
            message(&nested(17_500)),
            "the value of `mrider` nests parentheses deeper than 256 levels: write a plain number"
        );
        let deep = format!(
            "{}1{}",
            "(".repeat(MAX_DEPTH + 1),
            ")".repeat(MAX_DEPTH + 1)
        );
        assert!(matches!(expression(&deep), Err(MatlabError::TooDeep(None))));
        // Signs and powers have no depth: they are read without recursion.
        assert_eq!(
            value(&format!("a = {}85;", "-".repeat(26_001))),
            Ok(Value::Num(-85.0))
        );
        assert_eq!(
            value(&format!("a = {}85;", "- +".repeat(26_000))),
            Ok(Value::Num(85.0))
        );
        assert_eq!(
            value(&format!("a = 1{};", "^2".repeat(30_000))),
            Ok(Value::Num(1.0))
        );
        assert_eq!(value("a = 2^3^2;"), Ok(Value::Num(512.0)));
        assert_eq!(value("a = 2^-3^2;"), Ok(Value::Num(2f64.powf(-9.0))));
        assert_eq!(value("a = -2^-2;"), Ok(Value::Num(-0.25)));
        assert_eq!(
            value("a = [2 -2^2 -+3];"),
            Ok(Value::Vector(vec![2.0, -4.0, -3.0]))
        );
    }
}
