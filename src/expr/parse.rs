//! The reader of expressions and constraints: tokens, then recursive descent emitting postfix code.

use super::{
    Comparison, Constraint, Expr, ExprError, FUNCTION_NAMES, FUNCTIONS1, MAX_DEPTH, MAX_STACK, Op,
};

/// An expression (no comparison).
pub(super) fn expression(text: &str) -> Result<Expr, ExprError> {
    let mut p = Parser::new(text)?;
    let e = p.expr()?;
    match p.peek() {
        Tok::End => Ok(e),
        Tok::Cmp(op) => Err(ExprError::ComparisonInExpression {
            column: p.column(),
            op: op.as_str(),
        }),
        _ => Err(p.operator_error("or the end")),
    }
}

/// A constraint: one comparison between two expressions.
pub(super) fn constraint(text: &str) -> Result<Constraint, ExprError> {
    let mut p = Parser::new(text)?;
    let lhs = p.expr()?;
    let op = match p.peek() {
        Tok::Cmp(op) => op,
        Tok::End => return Err(ExprError::NoComparison { column: p.column() }),
        _ => return Err(p.operator_error("or a comparison")),
    };
    p.next();
    let rhs = p.expr()?;
    match p.peek() {
        Tok::End => Ok(Constraint { lhs, op, rhs }),
        Tok::Cmp(second) => Err(ExprError::SecondComparison {
            column: p.column(),
            op: second.as_str(),
        }),
        _ => Err(p.operator_error("or the end")),
    }
}

/// A token.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Tok {
    Num(f64),
    Name,
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    Open,
    Close,
    Comma,
    Cmp(Comparison),
    End,
}

/// A token with its text's byte range and its 1-based character column.
#[derive(Debug, Clone, Copy)]
struct Token {
    tok: Tok,
    start: usize,
    end: usize,
    column: usize,
}

/// The tokens of a text, ending with one `End`.
fn tokenize(text: &str) -> Result<Vec<Token>, ExprError> {
    let chars: Vec<(usize, char)> = text.char_indices().collect();
    let byte = |i: usize| chars.get(i).map_or(text.len(), |c| c.0);
    let at = |i: usize| chars.get(i).map(|c| c.1);
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(ch) = at(i) {
        let start = i;
        let tok = match ch {
            ' ' | '\t' | '\r' | '\n' => {
                i += 1;
                continue;
            }
            '+' => Tok::Plus,
            '-' => Tok::Minus,
            '*' => Tok::Star,
            '/' => Tok::Slash,
            '^' => Tok::Caret,
            '(' => Tok::Open,
            ')' => Tok::Close,
            ',' => Tok::Comma,
            '<' | '>' | '=' | '!' => {
                let eq = at(i + 1) == Some('=');
                let op = match (ch, eq) {
                    ('<', false) => Comparison::Less,
                    ('<', true) => Comparison::LessEqual,
                    ('>', false) => Comparison::Greater,
                    ('>', true) => Comparison::GreaterEqual,
                    ('=', true) => Comparison::Equal,
                    ('!', true) => Comparison::NotEqual,
                    ('=', false) => return Err(ExprError::SingleEquals { column: i + 1 }),
                    _ => {
                        return Err(ExprError::BadCharacter {
                            column: i + 1,
                            found: "!".into(),
                        });
                    }
                };
                i += usize::from(eq);
                Tok::Cmp(op)
            }
            c if c.is_ascii_digit()
                || (c == '.' && at(i + 1).is_some_and(|d| d.is_ascii_digit())) =>
            {
                while at(i + 1).is_some_and(|c| c.is_ascii_digit() || c == '_' || c == '.') {
                    i += 1;
                }
                if at(i + 1).is_some_and(|c| c == 'e' || c == 'E') {
                    i += 1;
                    if at(i + 1).is_some_and(|c| c == '+' || c == '-') {
                        i += 1;
                    }
                    while at(i + 1).is_some_and(|c| c.is_ascii_alphanumeric() || c == '_') {
                        i += 1;
                    }
                }
                let raw = &text[byte(start)..byte(i + 1)];
                let value = number(raw, start + 1)?;
                if at(i + 1).is_some_and(|c| c.is_ascii_alphabetic() || c == '_' || c == '.') {
                    return Err(ExprError::BadNumber {
                        column: start + 1,
                        text: text[byte(start)..byte(i + 2)].to_string(),
                        rule: "a number must be followed by an operator or a space (write `2 * x`, not `2x`)",
                    });
                }
                Tok::Num(value)
            }
            c if c.is_ascii_alphabetic() || c == '_' => {
                while at(i + 1).is_some_and(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.') {
                    i += 1;
                }
                Tok::Name
            }
            other => {
                return Err(ExprError::BadCharacter {
                    column: i + 1,
                    found: other.escape_debug().to_string(),
                });
            }
        };
        i += 1;
        out.push(Token {
            tok,
            start: byte(start),
            end: byte(i),
            column: start + 1,
        });
    }
    out.push(Token {
        tok: Tok::End,
        start: text.len(),
        end: text.len(),
        column: chars.len() + 1,
    });
    Ok(out)
}

/// The value of a number's text (digits, `.`, `_`, exponent), or why it is none.
fn number(raw: &str, column: usize) -> Result<f64, ExprError> {
    let bad = |rule| ExprError::BadNumber {
        column,
        text: raw.to_string(),
        rule,
    };
    let b = raw.as_bytes();
    for (k, &c) in b.iter().enumerate() {
        if c == b'_'
            && !(k > 0 && b[k - 1].is_ascii_digit() && b.get(k + 1).is_some_and(u8::is_ascii_digit))
        {
            return Err(bad("`_` must stand between two digits (1_000)"));
        }
    }
    let clean: String = raw.chars().filter(|&c| c != '_').collect();
    let (mantissa, exponent) = match clean.find(['e', 'E']) {
        Some(k) => (&clean[..k], Some(&clean[k + 1..])),
        None => (clean.as_str(), None),
    };
    if mantissa.matches('.').count() > 1 {
        return Err(bad("a number has at most one decimal point"));
    }
    if let Some(e) = exponent {
        let digits = e.strip_prefix(['+', '-']).unwrap_or(e);
        if digits.is_empty() || !digits.bytes().all(|c| c.is_ascii_digit()) {
            return Err(bad(
                "an exponent is digits after `e`, with an optional sign (1e-3)",
            ));
        }
    }
    match clean.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(bad("too large for double precision")),
        Err(_) => Err(bad("not a number")),
    }
}

/// The parser: recursive descent over the tokens, emitting postfix code.
struct Parser<'a> {
    text: &'a str,
    toks: Vec<Token>,
    pos: usize,
    depth: usize,
    stack: usize,
    ops: Vec<Op>,
    names: Vec<String>,
    columns: Vec<usize>,
}

impl<'a> Parser<'a> {
    fn new(text: &'a str) -> Result<Self, ExprError> {
        let toks = tokenize(text)?;
        if toks.len() == 1 {
            return Err(ExprError::Empty { column: 1 });
        }
        Ok(Parser {
            text,
            toks,
            pos: 0,
            depth: 0,
            stack: 0,
            ops: Vec::new(),
            names: Vec::new(),
            columns: Vec::new(),
        })
    }

    fn current(&self) -> Token {
        self.toks[self.pos.min(self.toks.len() - 1)]
    }

    fn peek(&self) -> Tok {
        self.current().tok
    }

    fn column(&self) -> usize {
        self.current().column
    }

    fn next(&mut self) -> Token {
        let t = self.current();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }

    /// How the current token reads in a message: `` `x` `` or `the end`.
    fn found(&self) -> String {
        let t = self.current();
        match t.tok {
            Tok::End => "the end".into(),
            _ => format!("`{}`", &self.text[t.start..t.end]),
        }
    }

    /// The error for a token where an operator (or `what`) should be.
    fn operator_error(&self, what: &'static str) -> ExprError {
        match self.peek() {
            Tok::Close => ExprError::Unopened {
                column: self.column(),
            },
            _ => ExprError::MissingOperator {
                column: self.column(),
                expected: what,
                found: self.found(),
            },
        }
    }

    /// Emits an instruction, keeping the evaluation stack within [`MAX_STACK`].
    fn emit(&mut self, op: Op, column: usize) -> Result<(), ExprError> {
        match op {
            Op::Const(_) | Op::Var(_) => self.stack += 1,
            Op::Neg | Op::Call(_) => {}
            _ => self.stack = self.stack.saturating_sub(1),
        }
        if self.stack > MAX_STACK {
            return Err(ExprError::TooDeep { column });
        }
        self.ops.push(op);
        Ok(())
    }

    /// Goes one level deeper (parentheses, a call, an exponent).
    fn enter(&mut self, column: usize) -> Result<(), ExprError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(ExprError::TooDeep { column });
        }
        Ok(())
    }

    /// One whole expression, taken out of the parser as an [`Expr`].
    fn expr(&mut self) -> Result<Expr, ExprError> {
        let start = self.current().start;
        self.sum()?;
        let end = self.toks[self.pos.saturating_sub(1)].end.max(start);
        self.stack = 0;
        Ok(Expr {
            text: self.text[start..end].to_string(),
            ops: std::mem::take(&mut self.ops),
            names: std::mem::take(&mut self.names),
            columns: std::mem::take(&mut self.columns),
        })
    }

    fn sum(&mut self) -> Result<(), ExprError> {
        self.term()?;
        loop {
            let op = match self.peek() {
                Tok::Plus => Op::Add,
                Tok::Minus => Op::Sub,
                _ => return Ok(()),
            };
            let t = self.next();
            self.term()?;
            self.emit(op, t.column)?;
        }
    }

    fn term(&mut self) -> Result<(), ExprError> {
        self.unary()?;
        loop {
            let op = match self.peek() {
                Tok::Star => Op::Mul,
                Tok::Slash => Op::Div,
                _ => return Ok(()),
            };
            let t = self.next();
            self.unary()?;
            self.emit(op, t.column)?;
        }
    }

    fn unary(&mut self) -> Result<(), ExprError> {
        let mut minus = false;
        let mut column = self.column();
        while self.peek() == Tok::Minus {
            minus = !minus;
            column = self.next().column;
        }
        self.power()?;
        if minus {
            self.emit(Op::Neg, column)?;
        }
        Ok(())
    }

    fn power(&mut self) -> Result<(), ExprError> {
        self.atom()?;
        if self.peek() == Tok::Caret {
            let t = self.next();
            self.enter(t.column)?;
            self.unary()?;
            self.depth -= 1;
            self.emit(Op::Pow, t.column)?;
        }
        Ok(())
    }

    fn atom(&mut self) -> Result<(), ExprError> {
        let t = self.current();
        match t.tok {
            Tok::Num(v) => {
                self.next();
                self.emit(Op::Const(v), t.column)
            }
            Tok::Name => {
                self.next();
                let name = &self.text[t.start..t.end];
                if name == "pi" {
                    return self.emit(Op::Const(std::f64::consts::PI), t.column);
                }
                let is_function = FUNCTION_NAMES.iter().find(|f| **f == name);
                if self.peek() == Tok::Open {
                    match is_function {
                        Some(f) => self.call(f, t.column),
                        None => Err(ExprError::UnknownFunction {
                            column: t.column,
                            name: name.to_string(),
                            suggestion: crate::doc::closest(name, FUNCTION_NAMES),
                        }),
                    }
                } else if let Some(f) = is_function {
                    Err(ExprError::FunctionWithoutArguments {
                        column: t.column,
                        name: f,
                    })
                } else {
                    let index = match self.names.iter().position(|n| n == name) {
                        Some(k) => k,
                        None => {
                            self.names.push(name.to_string());
                            self.columns.push(t.column);
                            self.names.len() - 1
                        }
                    };
                    self.emit(Op::Var(index), t.column)
                }
            }
            Tok::Open => {
                self.next();
                self.enter(t.column)?;
                self.sum()?;
                self.close(t.column)?;
                self.depth -= 1;
                Ok(())
            }
            _ => Err(ExprError::MissingOperand {
                column: t.column,
                found: self.found(),
            }),
        }
    }

    /// The `)` closing the `(` at `open`.
    fn close(&mut self, open: usize) -> Result<(), ExprError> {
        match self.peek() {
            Tok::Close => {
                self.next();
                Ok(())
            }
            Tok::End => Err(ExprError::Unclosed { column: open }),
            _ => Err(self.operator_error("or `)`")),
        }
    }

    /// A function call after its name (at `column`): the arguments and the function.
    fn call(&mut self, name: &'static str, column: usize) -> Result<(), ExprError> {
        let open = self.next().column;
        self.enter(open)?;
        let mut count = 0;
        loop {
            self.sum()?;
            count += 1;
            if count >= 2 {
                match name {
                    "min" => self.emit(Op::Min, column)?,
                    "max" => self.emit(Op::Max, column)?,
                    _ => {}
                }
            }
            if self.peek() == Tok::Comma {
                self.next();
            } else {
                break;
            }
        }
        match self.peek() {
            Tok::Close => {}
            Tok::End => return Err(ExprError::Unclosed { column: open }),
            _ => return Err(self.operator_error("`,` or `)`")),
        }
        self.close(open)?;
        self.depth -= 1;
        match FUNCTIONS1.iter().find(|(n, _)| *n == name) {
            Some(&(_, f)) if count == 1 => self.emit(Op::Call(f), column),
            Some(_) => Err(ExprError::Arity {
                column,
                name,
                expected: "one argument",
                found: count,
            }),
            None if count < 2 => Err(ExprError::Arity {
                column,
                name,
                expected: "two or more arguments",
                found: count,
            }),
            None => Ok(()),
        }
    }
}
