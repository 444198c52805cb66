//! A small expression grammar for study constraints (a search objective is one column name).
//!
//! ```text
//! constraint := expr cmp expr                      one comparison, no more
//! cmp        := "<" | "<=" | ">" | ">=" | "==" | "!="
//! expr       := term (("+" | "-") term)*          left-associative
//! term       := unary (("*" | "/") unary)*        left-associative
//! unary      := "-"* power                         -2^2 = -(2^2) = -4
//! power      := atom ("^" unary)?                  right-associative: 2^3^2 = 2^9 = 512; 2^-1 = 0.5
//! atom       := number | "pi" | name | function "(" expr ("," expr)* ")" | "(" expr ")"
//! number     := digits ["." digits] [("e" | "E") ["+" | "-"] digits]   also ".5"; "_" between digits: 1_000
//! name       := (letter | "_") (letter | digit | "_" | ".")*           ASCII: w, head_angle_deg, rider.mass
//! function   := abs sqrt sin cos tan exp ln log10 (one argument) | min max (two or more)
//! ```
//!
//! Spaces and tabs may stand between tokens. `pi` is the constant π, never a name, and the function
//! names are not names either. Arithmetic is IEEE double precision: a division by zero is ±∞, `ln`
//! or `sqrt` of a negative number NaN, and NaN goes through every operation (`min` and `max`
//! included). A constraint does not hold when either side is NaN, whatever its comparison (`!=`
//! included).
//!
//! [`Expr::parse`] reads an expression and [`Constraint::parse`] a constraint; their errors
//! ([`ExprError`]) give the 1-based character column and the rule broken. The names an expression
//! uses ([`Expr::names`]) are resolved by the caller to slots ([`Expr::resolve`]), which gives a
//! [`Compiled`] program: a flat postfix list that [`Compiled::eval`] runs on a fixed stack of
//! [`MAX_STACK`] values, allocating nothing. Parsing never panics and never recurses more than
//! [`MAX_DEPTH`] levels deep.

use std::fmt;

mod parse;

/// The deepest nesting of parentheses, function calls and `^` exponents an expression may have.
pub const MAX_DEPTH: usize = 64;

/// The most values an expression may hold pending while it is evaluated (the evaluation stack).
pub const MAX_STACK: usize = 64;

/// The one-argument functions, by name.
const FUNCTIONS1: [(&str, Func); 8] = [
    ("abs", Func::Abs),
    ("sqrt", Func::Sqrt),
    ("sin", Func::Sin),
    ("cos", Func::Cos),
    ("tan", Func::Tan),
    ("exp", Func::Exp),
    ("ln", Func::Ln),
    ("log10", Func::Log10),
];

/// Every function name, for suggestions.
const FUNCTION_NAMES: [&str; 10] = [
    "abs", "sqrt", "sin", "cos", "tan", "exp", "ln", "log10", "min", "max",
];

/// Why a text is not an expression or a constraint. `column` is the 1-based character column of
/// the offending token in the text given to [`Expr::parse`] or [`Constraint::parse`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExprError {
    /// Nothing but spaces.
    #[error("column {column}: empty expression: write a number, a name or a formula")]
    Empty {
        /// Where the expression should be.
        column: usize,
    },
    /// A character that no token starts with.
    #[error(
        "column {column}: unexpected character `{found}`: not part of any number, name or operator"
    )]
    BadCharacter {
        /// Its column.
        column: usize,
        /// The character (control characters escaped).
        found: String,
    },
    /// `=` alone.
    #[error("column {column}: `=` is not a comparison: write `==` for equality")]
    SingleEquals {
        /// Its column.
        column: usize,
    },
    /// A malformed number.
    #[error("column {column}: bad number `{text}`: {rule}")]
    BadNumber {
        /// Where it starts.
        column: usize,
        /// Its text.
        text: String,
        /// The rule broken.
        rule: &'static str,
    },
    /// An operand (number, name, `(`) was expected.
    #[error("column {column}: expected a number, a name or `(`, found {found}")]
    MissingOperand {
        /// Where.
        column: usize,
        /// What was found: `` `)` ``, `the end`, ….
        found: String,
    },
    /// Something other than an operator after a complete operand.
    #[error("column {column}: expected an operator {expected}, found {found}")]
    MissingOperator {
        /// Where.
        column: usize,
        /// What could come instead (`, ), or the end`).
        expected: &'static str,
        /// What was found.
        found: String,
    },
    /// A `(` without its `)`.
    #[error("column {column}: unbalanced parentheses: this `(` is never closed")]
    Unclosed {
        /// The column of the `(`.
        column: usize,
    },
    /// A `)` without its `(`.
    #[error("column {column}: unbalanced parentheses: this `)` has no `(`")]
    Unopened {
        /// The column of the `)`.
        column: usize,
    },
    /// A name followed by `(` that is no function.
    #[error("column {column}: unknown function `{name}`{}; the functions are {}",
        .suggestion.map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default(),
        FUNCTION_NAMES.join(", "))]
    UnknownFunction {
        /// Its column.
        column: usize,
        /// The name.
        name: String,
        /// The closest function name.
        suggestion: Option<&'static str>,
    },
    /// A function name without its argument list.
    #[error("column {column}: `{name}` is a function, not a name: write `{name}(…)`")]
    FunctionWithoutArguments {
        /// Its column.
        column: usize,
        /// The function.
        name: &'static str,
    },
    /// A function given the wrong number of arguments.
    #[error("column {column}: `{name}` takes {expected}, found {found}")]
    Arity {
        /// The column of the function name.
        column: usize,
        /// The function.
        name: &'static str,
        /// How many it takes, in words.
        expected: &'static str,
        /// How many it was given.
        found: usize,
    },
    /// A comparison in an expression (an objective, not a constraint).
    #[error("column {column}: a comparison (`{op}`) belongs in a constraint, not in an expression")]
    ComparisonInExpression {
        /// Its column.
        column: usize,
        /// The comparison.
        op: &'static str,
    },
    /// A constraint without a comparison.
    #[error("column {column}: a constraint needs one comparison: <, <=, >, >=, == or !=")]
    NoComparison {
        /// The end of the text.
        column: usize,
    },
    /// A second comparison in a constraint (`0 < x < 1`).
    #[error(
        "column {column}: one comparison per constraint: `{op}` is a second one; write two constraints"
    )]
    SecondComparison {
        /// Its column.
        column: usize,
        /// The second comparison.
        op: &'static str,
    },
    /// Nested deeper than [`MAX_DEPTH`] or needing more than [`MAX_STACK`] pending values.
    #[error(
        "column {column}: nested too deeply (at most {MAX_DEPTH} levels of parentheses, calls and `^`, and {MAX_STACK} pending values)"
    )]
    TooDeep {
        /// Where the limit was passed.
        column: usize,
    },
}

impl ExprError {
    /// The 1-based character column the error points at.
    pub fn column(&self) -> usize {
        use ExprError::*;
        match self {
            Empty { column }
            | BadCharacter { column, .. }
            | SingleEquals { column }
            | BadNumber { column, .. }
            | MissingOperand { column, .. }
            | MissingOperator { column, .. }
            | Unclosed { column }
            | Unopened { column }
            | UnknownFunction { column, .. }
            | FunctionWithoutArguments { column, .. }
            | Arity { column, .. }
            | ComparisonInExpression { column, .. }
            | NoComparison { column }
            | SecondComparison { column, .. }
            | TooDeep { column } => *column,
        }
    }
}

/// A name that the caller's lookup did not know ([`Expr::resolve`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("column {column}: unknown name `{name}`")]
pub struct UnknownName {
    /// The name.
    pub name: String,
    /// The 1-based character column of its first use.
    pub column: usize,
}

/// A one-argument function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Func {
    Abs,
    Sqrt,
    Sin,
    Cos,
    Tan,
    Exp,
    Ln,
    Log10,
}

impl Func {
    #[inline]
    fn apply(self, x: f64) -> f64 {
        match self {
            Func::Abs => x.abs(),
            Func::Sqrt => x.sqrt(),
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Log10 => x.log10(),
        }
    }
}

/// One instruction of a postfix program. `Var` holds a name's index in [`Expr`] and a slot in
/// [`Compiled`].
#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
    Const(f64),
    Var(usize),
    Neg,
    Call(Func),
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Min,
    Max,
}

/// Like `f64::min`/`max`, but NaN if either is NaN.
#[inline]
fn nan_or(a: f64, b: f64, f: fn(f64, f64) -> f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        f(a, b)
    }
}

/// A comparison of a constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Comparison {
    /// `<`
    Less,
    /// `<=`
    LessEqual,
    /// `>`
    Greater,
    /// `>=`
    GreaterEqual,
    /// `==`
    Equal,
    /// `!=`
    NotEqual,
}

impl Comparison {
    /// The operator as written: `<=`.
    pub fn as_str(self) -> &'static str {
        match self {
            Comparison::Less => "<",
            Comparison::LessEqual => "<=",
            Comparison::Greater => ">",
            Comparison::GreaterEqual => ">=",
            Comparison::Equal => "==",
            Comparison::NotEqual => "!=",
        }
    }

    /// Whether `a op b` holds; false when either is NaN (`!=` included).
    #[inline]
    pub fn holds(self, a: f64, b: f64) -> bool {
        if a.is_nan() || b.is_nan() {
            return false;
        }
        match self {
            Comparison::Less => a < b,
            Comparison::LessEqual => a <= b,
            Comparison::Greater => a > b,
            Comparison::GreaterEqual => a >= b,
            Comparison::Equal => a == b,
            Comparison::NotEqual => a != b,
        }
    }
}

/// A parsed expression: a postfix program over the names it uses, not yet resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    text: String,
    ops: Vec<Op>,
    names: Vec<String>,
    columns: Vec<usize>,
}

impl Expr {
    /// Parses an expression (no comparison): `total_com_x / w`, `-2^2`, `max(c, 0.05) * 1e-3`.
    pub fn parse(text: &str) -> Result<Expr, ExprError> {
        parse::expression(text)
    }

    /// The names the expression uses (not `pi`, not the functions), each once, in order of first
    /// use.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The text it was parsed from.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Maps every name to a slot of the values [`Compiled::eval`] will be given, by `lookup`
    /// (called once per name, in [`Expr::names`] order); the first name it does not know is the
    /// error.
    pub fn resolve(&self, lookup: impl Fn(&str) -> Option<usize>) -> Result<Compiled, UnknownName> {
        let mut slots = Vec::with_capacity(self.names.len());
        for (name, &column) in self.names.iter().zip(&self.columns) {
            match lookup(name) {
                Some(slot) => slots.push(slot),
                None => {
                    return Err(UnknownName {
                        name: name.clone(),
                        column,
                    });
                }
            }
        }
        let ops = self
            .ops
            .iter()
            .map(|op| match *op {
                Op::Var(i) => Op::Var(slots[i]),
                other => other,
            })
            .collect();
        Ok(Compiled { ops })
    }
}

impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.text.trim())
    }
}

/// A resolved expression: a flat postfix program over slots.
#[derive(Debug, Clone, PartialEq)]
pub struct Compiled {
    ops: Vec<Op>,
}

impl Compiled {
    /// The value of the expression with each name's value at its slot of `values`. A slot past
    /// the end of `values` reads as NaN. Allocates nothing.
    pub fn eval(&self, values: &[f64]) -> f64 {
        let mut st = [0.0f64; MAX_STACK];
        let mut sp = 0usize;
        for op in &self.ops {
            match *op {
                Op::Const(c) => {
                    st[sp] = c;
                    sp += 1;
                }
                Op::Var(slot) => {
                    st[sp] = values.get(slot).copied().unwrap_or(f64::NAN);
                    sp += 1;
                }
                Op::Neg => st[sp - 1] = -st[sp - 1],
                Op::Call(f) => st[sp - 1] = f.apply(st[sp - 1]),
                binary => {
                    sp -= 1;
                    let (a, b) = (st[sp - 1], st[sp]);
                    st[sp - 1] = match binary {
                        Op::Add => a + b,
                        Op::Sub => a - b,
                        Op::Mul => a * b,
                        Op::Div => a / b,
                        Op::Pow => a.powf(b),
                        Op::Min => nan_or(a, b, f64::min),
                        _ => nan_or(a, b, f64::max),
                    };
                }
            }
        }
        st[0]
    }

    /// The largest slot the program reads, `None` if it reads none: `values` of
    /// [`Compiled::eval`] should be longer than this.
    pub fn max_slot(&self) -> Option<usize> {
        self.ops
            .iter()
            .filter_map(|op| match *op {
                Op::Var(s) => Some(s),
                _ => None,
            })
            .max()
    }
}

/// A parsed constraint: two expressions and a comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// The left side.
    pub lhs: Expr,
    /// The comparison.
    pub op: Comparison,
    /// The right side.
    pub rhs: Expr,
}

impl Constraint {
    /// Parses a constraint with exactly one comparison: `front_offset > 0`,
    /// `total_com_x < 0.5 * w`. Columns in errors count from the start of `text`.
    pub fn parse(text: &str) -> Result<Constraint, ExprError> {
        parse::constraint(text)
    }

    /// The names both sides use, each once, in order of first use.
    pub fn names(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for n in self.lhs.names().iter().chain(self.rhs.names()) {
            if !out.contains(&n.as_str()) {
                out.push(n);
            }
        }
        out
    }

    /// Resolves both sides ([`Expr::resolve`]).
    pub fn resolve(
        &self,
        lookup: impl Fn(&str) -> Option<usize>,
    ) -> Result<CompiledConstraint, UnknownName> {
        Ok(CompiledConstraint {
            lhs: self.lhs.resolve(&lookup)?,
            op: self.op,
            rhs: self.rhs.resolve(&lookup)?,
        })
    }
}

impl fmt::Display for Constraint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {} {}", self.lhs, self.op.as_str(), self.rhs)
    }
}

/// A resolved constraint.
#[derive(Debug, Clone, PartialEq)]
pub struct CompiledConstraint {
    /// The left side.
    pub lhs: Compiled,
    /// The comparison.
    pub op: Comparison,
    /// The right side.
    pub rhs: Compiled,
}

impl CompiledConstraint {
    /// Whether the constraint holds for these values; false when either side is NaN.
    /// Allocates nothing.
    pub fn holds(&self, values: &[f64]) -> bool {
        self.op.holds(self.lhs.eval(values), self.rhs.eval(values))
    }
}

#[cfg(test)]
mod tests;
