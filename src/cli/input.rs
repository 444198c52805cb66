//! Where the commands' bike, rider and study files come from, and what `--set` changes in a bike.
//!
//! A path of `-` is standard input: read here, in the CLI (the library never reads the terminal), and
//! handed to the library's from-text readers with `<stdin>` as the file's name in messages. A bike
//! or rider text is recognised by its content, as a file's is (TOML where the content does not tell:
//! standard input has no extension); a study from standard input resolves its `bike = "…"` and
//! `rider = "…"` relative to the current folder.
//!
//! `--set NAME=VALUE` changes a parameter of the bike after its rider is added, by
//! [`Bike::set_param`]: the names and units of a study's `[set]` table.

use anyhow::{Result, bail};
use std::fmt::Write as _;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use whipple::bike::{Bike, BikeError, Rider};
use whipple::doc::error_chain;
use whipple::study::{Limits, Study, StudyError};

/// The name of standard input in messages and as the origin of what was read from it.
pub const STDIN: &str = "<stdin>";

/// Whether a path on the command line means standard input.
pub fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// A path of the command line as messages name it: `<stdin>` for `-`.
pub fn named(path: &Path) -> String {
    match is_stdin(path) {
        true => STDIN.to_string(),
        false => path.display().to_string(),
    }
}

/// The text of standard input, for `what` (`the bike file`): read once per command, as much as a
/// bike, rider or study file may hold.
pub fn read_stdin(what: &str) -> Result<String> {
    static TAKEN: AtomicBool = AtomicBool::new(false);
    if TAKEN.swap(true, Ordering::Relaxed) {
        bail!(
            "{STDIN}: standard input (`-`) can be read only once, and {what} is the second file \
             given as `-`: give the others as paths"
        );
    }
    let stdin = std::io::stdin();
    if std::io::IsTerminal::is_terminal(&stdin) {
        eprintln!("reading {what} from standard input (`-`); end it with Ctrl-D");
    }
    let limit = whipple::doc::MAX_FILE_BYTES;
    whipple::doc::read_bounded(stdin.lock(), limit).map_err(|e| match e.kind() {
        std::io::ErrorKind::FileTooLarge => anyhow::anyhow!(
            "{STDIN}: {what} is larger than {} MB, the limit for bike, rider and study files",
            limit / (1024 * 1024)
        ),
        std::io::ErrorKind::InvalidData => {
            anyhow::anyhow!("{STDIN}: {what} is not UTF-8 text ({e})")
        }
        _ => anyhow::Error::new(e).context(format!("{STDIN}: reading {what}")),
    })
}

/// A bike file, or standard input for `-`.
pub fn bike(path: &Path) -> Result<Bike> {
    if is_stdin(path) {
        return Ok(Bike::parse(&read_stdin("the bike file")?, STDIN)?);
    }
    Ok(Bike::load(path)?)
}

/// A rider file, or standard input for `-`.
pub fn rider(path: &Path) -> Result<Rider> {
    if is_stdin(path) {
        return Ok(Rider::parse(&read_stdin("the rider file")?, STDIN)?);
    }
    Ok(Rider::load(path)?)
}

/// A study file, or standard input for `-` (its files relative to the current folder); the errors
/// of a study with several are printed but the last, as [`last_line`] does.
pub fn study(path: &Path, limits: Limits) -> Result<Study> {
    let study = if is_stdin(path) {
        let text = read_stdin("the study file")?;
        Study::from_toml_str(&text, Path::new(STDIN), limits)
    } else {
        Study::load(path, limits)
    };
    study.map_err(last_line)
}

/// Prints the errors of a study file, each on its own `error:` line, but the last line: the error
/// itself when there is one, else the line that counts them, which is returned (`main` prints it).
pub fn last_line(e: StudyError) -> anyhow::Error {
    match e.count_line() {
        None => anyhow::Error::new(e),
        Some(count) => {
            let errors: Vec<String> = e.errors().iter().map(|e| error_chain(e)).collect();
            // Control characters of the file (in a quoted expression) are shown, not sent raw.
            for e in &errors {
                eprintln!("error: {}", whipple::doc::visible_controls(e, true));
            }
            anyhow::Error::new(Counted { count, errors })
        }
    }
}

/// The errors of a study file once each is printed on its own line: its text is the line that
/// counts them; `errors` keeps them for `check --format json`.
#[derive(Debug)]
pub struct Counted {
    /// `studies/x.toml: 3 errors`.
    pub count: String,
    /// Each error with its causes.
    pub errors: Vec<String>,
}

impl std::fmt::Display for Counted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.count)
    }
}

impl std::error::Error for Counted {}

/// `--set NAME=VALUE` of the commands that read one bike file.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct Edits {
    /// Change a parameter of the bike (after --rider is added): NAME=VALUE with the names and units
    /// of a study's [set] table: the bike file's keys, degrees for `_deg` names (c=0.1, lam_deg=20;
    /// a JBike6 bike's wheelbase, head_angle_deg, trail, fork.mass, …); repeat it for several,
    /// applied in order. What is printed says the bike was changed
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_setting,
          action = clap::ArgAction::Append, allow_hyphen_values = true)]
    pub set: Vec<Setting>,
}

/// One `--set NAME=VALUE`.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// The parameter's name, as in a study's `[set]` table.
    pub name: String,
    /// Its value, in the name's unit (degrees for a `_deg` name).
    pub value: f64,
}

/// Parses `NAME=VALUE` (the name is checked against the bike once it is read).
fn parse_setting(text: &str) -> Result<Setting, String> {
    let Some((name, value)) = text.split_once('=') else {
        return Err(format!(
            "`{text}` is not NAME=VALUE (a parameter of the bike file and its new value, e.g. \
             c=0.1 or lam_deg=20)"
        ));
    };
    let (name, value) = (name.trim(), value.trim());
    if name.is_empty() {
        return Err(format!(
            "`{text}` names no parameter: NAME=VALUE, e.g. c=0.1 or lam_deg=20"
        ));
    }
    match value.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(Setting {
            name: name.to_string(),
            value: x,
        }),
        Ok(_) => Err(format!(
            "`{name}` = `{value}`: the value must be a finite number"
        )),
        Err(_) => Err(format!(
            "`{name}` = `{value}` is not a number (in the parameter's unit: m, kg, kg m^2, rad, or \
             degrees for a `_deg` name)"
        )),
    }
}

impl Edits {
    /// Sets each parameter of `bike` in order, as a study's `[set]` does; an unknown name is an
    /// error naming the flag (with the closest name, or the bike's names).
    pub fn apply(&self, bike: &mut Bike) -> Result<()> {
        for s in &self.set {
            if let Err(e) = bike.set_param(&s.name, s.value) {
                let flag = format!("--set `{}={}`", s.name, super::format::full(s.value));
                match e {
                    BikeError::UnknownParam {
                        format, suggestion, ..
                    } => {
                        let mut rule = format!("{flag}: unknown parameter of a {format} bike");
                        match suggestion {
                            Some(near) => {
                                let _ = write!(rule, "; did you mean `{near}`?");
                            }
                            None => {
                                let _ = write!(
                                    rule,
                                    " (the names are those of its bike file: {}, with `_deg` for \
                                     angles in degrees)",
                                    bike.param_names().join(", ")
                                );
                            }
                        }
                        bail!("{rule}");
                    }
                    other => bail!("{flag}: {other}"),
                }
            }
        }
        Ok(())
    }

    /// Whether a violated rule's parameters (`mH`, or `mB, xB`) include one that `--set` changed.
    pub fn changes(&self, params: &str) -> bool {
        params.split(", ").any(|p| {
            self.set
                .iter()
                .any(|s| s.name == p || s.name.strip_suffix("_deg") == Some(p))
        })
    }

    /// The changes for people, `c = 0.1, lam_deg = 20`, in the order given.
    pub fn describe(&self) -> Option<String> {
        if self.set.is_empty() {
            return None;
        }
        let parts: Vec<String> = self
            .set
            .iter()
            .map(|s| format!("{} = {}", s.name, super::format::full(s.value)))
            .collect();
        Some(parts.join(", "))
    }

    /// The changes for JSON output: each name's final value.
    pub fn json(&self) -> Option<std::collections::BTreeMap<String, f64>> {
        if self.set.is_empty() {
            return None;
        }
        Some(self.set.iter().map(|s| (s.name.clone(), s.value)).collect())
    }

    /// The bike's name as a picture shows it: with the changes after it.
    pub fn titled(&self, name: &str) -> String {
        match self.describe() {
            Some(d) => format!("{name} (set {d})"),
            None => name.to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_parse_and_refuse_what_is_not_a_finite_number() {
        assert_eq!(
            parse_setting("lam_deg = -20").unwrap(),
            Setting {
                name: "lam_deg".into(),
                value: -20.0
            }
        );
        for bad in ["c", "=1", "c=", "c=x", "c=nan", "c=inf", "c=1e400"] {
            assert!(parse_setting(bad).is_err(), "{bad}");
        }
    }
}
