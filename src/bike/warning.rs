//! What is reported about a bike without refusing it: [`Warning`]s on a valid design (a broken
//! triangle inequality, the bike tipping over, overlapping wheels) and [`FileNote`]s on what a file
//! reader did with a file (a value read as 0, a redundant value that disagrees with the one used, a
//! rider added to the rear frame).
//!
//! The library never prints: the CLI prints both on stderr, `warning: …` or `note: …`.

use std::fmt;

use crate::doc::Location;

/// A number for a message: plain when reasonable, scientific when very large or small.
pub(crate) fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// The bound of a triangle inequality of principal moments of inertia, by the names of the
/// parameters it is made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TriangleBound {
    /// `param <= a + b`: one principal moment at most the sum of the other two.
    Sum(&'static str, &'static str),
    /// `param <= 2 a`: a wheel's polar moment at most twice its diametral one.
    TwiceDiametral(&'static str),
    /// `param >= sqrt((xx - zz)^2 + 4 xz^2)`: a benchmark body's out-of-plane moment at least the
    /// difference of its in-plane principal moments (names of `xx`, `zz`, `xz`).
    InPlaneDifference(&'static str, &'static str, &'static str),
}

/// A property of a valid design that is probably not intended, or not physical but harmless to the
/// linearized equations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Warning {
    /// The total centre of mass is not between the wheel contacts: the bike tips over.
    TipsOver {
        /// Forward position of the total centre of mass from the rear contact (m).
        x_t: f64,
        /// Wheelbase (m).
        w: f64,
    },
    /// The wheels overlap: |w| < rR + rF.
    WheelsOverlap {
        /// Wheelbase (m).
        w: f64,
        /// Sum of the wheel radii rR + rF (m).
        radii: f64,
    },
    /// Principal moments of inertia that break a triangle inequality (measured bodies do, by a few
    /// percent). The equations can still be formed, so the design is analysed.
    Triangle {
        /// The parameter, in the description's own names (`IByy`, `rider.Izz`).
        param: &'static str,
        /// Its value (kg m²).
        value: f64,
        /// The inequality broken.
        bound: TriangleBound,
        /// The value of the bound (kg m²).
        limit: f64,
    },
}

impl Warning {
    /// The parameter the warning is about, when it is about one parameter.
    pub fn param(&self) -> Option<&'static str> {
        match self {
            Warning::Triangle { param, .. } => Some(param),
            Warning::TipsOver { .. } | Warning::WheelsOverlap { .. } => None,
        }
    }
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Warning::TipsOver { x_t, w } => {
                let place = if (w >= 0.0 && x_t > w) || (w < 0.0 && x_t < w) {
                    "ahead of the front contact"
                } else {
                    "behind the rear contact"
                };
                write!(
                    f,
                    "the total centre of mass (x = {x_t:.4} m) is {place} (wheelbase {} m): the bike tips over",
                    num(w)
                )
            }
            Warning::WheelsOverlap { w, radii } => write!(
                f,
                "the wheels overlap: |w| = {} m < rR + rF = {} m",
                num(w.abs()),
                num(radii)
            ),
            Warning::Triangle {
                param,
                value,
                bound,
                limit,
            } => {
                let relation = match bound {
                    TriangleBound::Sum(a, b) => format!("{param} <= {a} + {b}"),
                    TriangleBound::TwiceDiametral(a) => format!("{param} <= 2 {a}"),
                    TriangleBound::InPlaneDifference(xx, zz, xz) => format!(
                        "{param} >= the difference of the in-plane principal moments, \
                         sqrt(({xx} - {zz})^2 + 4 {xz}^2)"
                    ),
                };
                let by = if limit != 0.0 {
                    format!(" (off by {:.2} %)", 100.0 * ((value - limit) / limit).abs())
                } else {
                    String::new()
                };
                let formed = if matches!(param, "IByy" | "IHyy") {
                    format!(
                        "{param} does not enter the linearized equations, which are formed all the same"
                    )
                } else {
                    "the linearized equations are formed all the same".to_string()
                };
                write!(
                    f,
                    "parameter `{param}` = {}: principal moments of inertia should obey the triangle \
                     inequality {relation} = {}{by}; {formed}",
                    num(value),
                    num(limit)
                )
            }
        }
    }
}

/// How much a [`FileNote`] matters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    /// Something in the file disagrees with itself or is not physical; the file is used as described.
    Warning,
    /// What the reader did, for the record (a value within rounding of zero read as zero).
    Note,
}

impl Severity {
    /// `warning` or `note`, as the CLI prefixes the message.
    pub fn word(self) -> &'static str {
        match self {
            Severity::Warning => "warning",
            Severity::Note => "note",
        }
    }
}

/// What a file reader has to say about a file it read (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct FileNote {
    /// A warning or a note.
    pub severity: Severity,
    /// The file, and the line when there is one.
    pub location: Location,
    /// The message, naming the parameter, its value and what was done.
    pub message: String,
}

impl FileNote {
    pub(crate) fn new(severity: Severity, location: Location, message: impl Into<String>) -> Self {
        FileNote {
            severity,
            location,
            message: message.into(),
        }
    }
}

impl fmt::Display for FileNote {
    /// `file:line: message` (without the severity).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.location, self.message)
    }
}
