//! Reading a JBini file into a bike ([`Bike::from_jbini_str`]): logical lines (`...` continues one),
//! the assignments of each, whipple's special comments (`% g = …;`, `% uncertainty: NAME = …;`), the
//! checks across lines (a variable given twice, missing variables) and the bike's name.

use std::path::Path;

use super::DEFAULT_G;
use super::matlab::{
    MatlabError, Value, expression, split_comment, statement, statements, tokenize,
};
use super::vars::{Kind, VARS, VarError, sigma_slot, var_of};
use crate::bike::jbike6::Jbike6;
use crate::bike::params::JB_SLOTS;
use crate::bike::{Bike, BikeError, Description};
use crate::doc::{DocError, Location};

/// Why a line of a JBini file cannot be used; the text is the message after the line in
/// [`BikeError::Line`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
enum LineError {
    /// Not MATLAB this reader understands.
    #[error(transparent)]
    Matlab(#[from] MatlabError),
    /// A value that does not fit its variable.
    #[error(transparent)]
    Var(#[from] VarError),
    /// A `% uncertainty:` comment without `=`.
    #[error("expected `% uncertainty: NAME = SIGMA;`")]
    UncertaintyComment,
    /// g given a second time (the line of the first).
    #[error("g is already given on line {0}")]
    GAgain(usize),
    /// g assigned something other than a number.
    #[error("g must be a number")]
    GNotNumber,
    /// A variable given a second time, perhaps under its other spelling.
    #[error("`{name}` is given twice: `{first_name}` is already given on line {first}")]
    Twice {
        /// The name on this line.
        name: String,
        /// The name on the first line.
        first_name: String,
        /// The first line.
        first: usize,
    },
    /// An uncertainty for a name that is no parameter.
    #[error("`{0}` is not a JBini parameter (vector elements are written `Iriders(1)`)")]
    NotParameter(String),
    /// An uncertainty that is negative (NaN and infinities cannot be written).
    #[error("an uncertainty must be a finite number >= 0")]
    BadSigma,
    /// An uncertainty given a second time.
    #[error("the uncertainty of `{0}` is given twice")]
    SigmaTwice(String),
}

/// A logical line: the number of its first line, its code (comments removed, continuations joined)
/// and its text as shown in messages.
struct Logical {
    line: usize,
    code: String,
    raw: String,
}

/// The logical lines of a file: `...` at the end of the code continues a line on the next.
fn logical_lines(text: &str) -> Vec<Logical> {
    let mut logical = Vec::new();
    let mut pending: Option<Logical> = None;
    for (i, raw) in text.lines().enumerate() {
        let (code, _) = split_comment(raw);
        let code = code.trim_end();
        let (code, continued) = match code.strip_suffix("...") {
            Some(c) => (c, true),
            None => (code, false),
        };
        let entry = match pending.take() {
            Some(mut l) => {
                l.code.push(' ');
                l.code.push_str(code);
                l.raw.push(' ');
                l.raw.push_str(raw.trim());
                l
            }
            None => Logical {
                line: i + 1,
                code: code.to_string(),
                raw: raw.to_string(),
            },
        };
        if continued {
            pending = Some(entry);
        } else {
            logical.push(entry);
        }
    }
    logical.extend(pending);
    logical
}

/// An assignment found in the file.
struct Found {
    value: Value,
    line: usize,
    text: String,
}

/// An uncertainty comment found in the file: the name as written, the value, the line and its text.
struct SigmaComment {
    name: String,
    sigma: f64,
    line: usize,
    text: String,
}

/// The special comments whipple reads: `% g = …;` and `% uncertainty: NAME = …;`.
enum Special {
    G(f64),
    Sigma(String, f64),
}

/// The special comment in a line with no code, if it is one.
fn special_comment(comment: &str) -> Option<Result<Special, LineError>> {
    let c = comment.trim_start_matches('%').trim();
    if let Some(rest) = c.strip_prefix("uncertainty:") {
        let rest = rest.trim().trim_end_matches(';').trim_end();
        let Some((name, value)) = rest.split_once('=') else {
            return Some(Err(LineError::UncertaintyComment));
        };
        let name = name.trim().to_string();
        let sigma = expression(value).map_err(LineError::from);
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

/// What the lines of a file give: the assignments by name as written, g and its line, and the
/// uncertainty comments.
#[derive(Default)]
struct Scan {
    found: Vec<(String, Found)>,
    g: Option<(f64, usize)>,
    sigmas: Vec<SigmaComment>,
}

impl Scan {
    /// Reads one logical line.
    fn line(&mut self, l: &Logical) -> Result<(), LineError> {
        if l.code.trim().is_empty() {
            match special_comment(l.raw.trim()) {
                Some(Ok(Special::G(x))) => self.set_g(x, l.line)?,
                Some(Ok(Special::Sigma(name, sigma))) => self.sigmas.push(SigmaComment {
                    name,
                    sigma,
                    line: l.line,
                    text: l.raw.clone(),
                }),
                Some(Err(e)) => return Err(e),
                None => {}
            }
            return Ok(());
        }
        for stmt in statements(tokenize(&l.code)?)? {
            let (name, value) = statement(&stmt)?;
            if name == "g" {
                let Value::Num(x) = value else {
                    return Err(LineError::GNotNumber);
                };
                self.set_g(x, l.line)?;
                continue;
            }
            let same = |n: &str| match (var_of(n), var_of(&name)) {
                (Some(a), Some(b)) => a == b,
                _ => n == name,
            };
            if let Some((first_name, first)) = self.found.iter().find(|(n, _)| same(n)) {
                return Err(LineError::Twice {
                    first_name: first_name.clone(),
                    first: first.line,
                    name,
                });
            }
            self.found.push((
                name,
                Found {
                    value,
                    line: l.line,
                    text: l.raw.clone(),
                },
            ));
        }
        Ok(())
    }

    fn set_g(&mut self, x: f64, line: usize) -> Result<(), LineError> {
        if let Some((_, first)) = self.g {
            return Err(LineError::GAgain(first));
        }
        self.g = Some((x, line));
        Ok(())
    }

    /// The string (or cell array of strings, joined by newlines) assigned to `key`.
    fn text_of(&self, key: &str) -> Option<String> {
        self.found
            .iter()
            .find(|(n, _)| n == key)
            .and_then(|(_, f)| match &f.value {
                Value::Str(s) => Some(s.clone()),
                Value::Cell(c) => Some(c.join("\n")),
                _ => None,
            })
    }
}

impl Bike {
    /// Parse the text of a JBini file (see the module documentation of [`crate::bike::jbini`]);
    /// `path` is used in messages, for the bike's name when the file has no `name`, and kept as the
    /// bike's origin.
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
        let line_err =
            |line: usize, text: &str, e: LineError| BikeError::line(&file, line, text, e);
        let mut scan = Scan::default();
        for l in logical_lines(text) {
            scan.line(&l).map_err(|e| line_err(l.line, &l.raw, e))?;
        }
        if scan.found.is_empty() && scan.g.is_none() {
            return Err(DocError::Empty {
                location: Location::new(file.clone(), None),
                hint: ": a JBini file assigns JBike6's variables, `wheelbase = 1.016;` and so on"
                    .into(),
            }
            .into());
        }

        let mut j = Jbike6::zero(scan.g.map_or(DEFAULT_G, |(x, _)| x));
        let mut lines = vec![None; JB_SLOTS];
        if let Some((_, line)) = scan.g {
            lines[3] = Some(line);
        }
        let mut missing = Vec::new();
        for var in &VARS {
            let Some((name, f)) = scan
                .found
                .iter()
                .find(|(n, _)| var.names.contains(&n.as_str()))
            else {
                if var.kind != Kind::WheelAlpha {
                    missing.push(format!("`{}` ({})", var.names[0], var.meaning));
                }
                continue;
            };
            var.store(name, &f.value, |slot, x| {
                if let Some(p) = j.slot_mut(slot) {
                    *p = x;
                }
                lines[slot] = Some(f.line);
            })
            .map_err(|e| line_err(f.line, &f.text, e.into()))?;
        }
        if !missing.is_empty() {
            return Err(BikeError::Missing {
                location: Location::new(file.clone(), None),
                what: "variables of a JBini file".into(),
                missing,
            });
        }

        let name = scan.text_of("name").unwrap_or_else(|| name_from_path(path));
        let mut bike = Bike::new(name, Description::Jbike6(j)).with_origin(file.clone(), lines);
        bike.about = scan.text_of("description");

        let mut slots = Vec::new();
        for c in scan.sigmas {
            let err = |e: LineError| line_err(c.line, &c.text, e);
            let slot =
                sigma_slot(&c.name).ok_or_else(|| err(LineError::NotParameter(c.name.clone())))?;
            if !(c.sigma.is_finite() && c.sigma >= 0.0) {
                return Err(err(LineError::BadSigma));
            }
            if slots.iter().any(|&(t, _)| t == slot) {
                return Err(err(LineError::SigmaTwice(c.name.clone())));
            }
            slots.push((slot, c.sigma));
        }
        Ok(bike.with_sigma_slots(slots))
    }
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

    #[test]
    fn names_of_files() {
        assert_eq!(
            name_from_path(Path::new("JBiniSchwinn_Crown.m")),
            "Schwinn Crown"
        );
        assert_eq!(
            name_from_path(Path::new("x/JBini_Benchmark_Paper.m")),
            "Benchmark Paper"
        );
    }

    #[test]
    fn logical_lines_join_continuations() {
        let l = logical_lines("a = [1 ...\n  2 3]; % c\nb = 4;\nc = 5 ...");
        let got: Vec<_> = l.iter().map(|l| (l.line, l.code.as_str())).collect();
        assert_eq!(got, [(1, "a = [1    2 3];"), (3, "b = 4;"), (4, "c = 5 ")]);
        assert_eq!(l[0].raw, "a = [1 ... 2 3]; % c");
    }

    #[test]
    fn special_comments() {
        assert!(matches!(special_comment("% g = 9.81;"), Some(Ok(Special::G(g))) if g == 9.81));
        assert!(special_comment("% gravity here").is_none());
        let Some(Ok(Special::Sigma(name, s))) = special_comment("% uncertainty: Iriders(1) = 0.5;")
        else {
            panic!("not an uncertainty comment")
        };
        assert_eq!((name.as_str(), s), ("Iriders(1)", 0.5));
        let e = special_comment("% uncertainty: mrider")
            .unwrap()
            .err()
            .unwrap();
        assert_eq!(e.to_string(), "expected `% uncertainty: NAME = SIGMA;`");
    }
}
