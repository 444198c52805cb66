//! The variables of a JBini file and where each goes in the JBike6 description: the table [`VARS`]
//! (names, what each holds, meaning and unit, in the order JBike6 writes them), the storing of a read
//! value into JBike6 slots ([`Var::store`]) and back ([`Var::written`]), and the names of slots in
//! `% uncertainty:` comments ([`sigma_name`], [`sigma_slot`]).

use super::matlab::Value;
use crate::bike::params::{BASKET, FORK, FRAME, FRONT_WHEEL, JB_SLOTS, RACK, REAR_WHEEL, RIDER};

/// What a JBini variable holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Kind {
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
pub(super) struct Var {
    /// The names: the first is written, the others (the rack's regular spellings) are read too.
    pub(super) names: &'static [&'static str],
    /// What it holds.
    pub(super) kind: Kind,
    /// Its meaning with unit, for messages (`rear rack mass, kg`).
    pub(super) meaning: &'static str,
}

/// A comment line of the written file, before the variable at the same index of [`VARS`].
pub(super) fn group_comment(index: usize) -> Option<&'static str> {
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
pub(super) const VARS: [Var; 36] = [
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
pub(super) fn var_of(name: &str) -> Option<usize> {
    VARS.iter().position(|v| v.names.contains(&name))
}
/// The name of a JBike6 slot in `% uncertainty:` comments: the variable, or `Iriders(1)` for an element.
pub(super) fn sigma_name(slot: usize) -> Option<String> {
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
pub(super) fn sigma_slot(name: &str) -> Option<usize> {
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

/// Why a value cannot be stored in a JBini variable; the text is the message after the line in
/// [`crate::bike::BikeError::Line`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(super) enum VarError {
    /// A wheel's `[Ixx Iyy Izz]` with Ixx ≠ Iyy.
    #[error(
        "JBike6's wheels are symmetric: `{name}` = [Ixx Iyy Izz] needs Ixx = Iyy, found {ixx} and {iyy}"
    )]
    AsymmetricWheel {
        /// The variable as written.
        name: String,
        /// The first element.
        ixx: f64,
        /// The second element.
        iyy: f64,
    },
    /// A wheel's inertia vector of another length than 3.
    #[error("`{name}` must be a vector of 3 numbers [Ixx Iyy Izz], found {len}")]
    WheelLength {
        /// The variable as written.
        name: String,
        /// The length found.
        len: usize,
    },
    /// A body's inertia vector of another length than 3.
    #[error("`{name}` must be a vector of 3 numbers [I11 I22 Izz], found {len}")]
    BodyLength {
        /// The variable as written.
        name: String,
        /// The length found.
        len: usize,
    },
    /// Something other than a vector for an inertia.
    #[error("`{name}` must be a vector of 3 numbers, found {found}")]
    NotVector {
        /// The variable as written.
        name: String,
        /// What was found (`a number`, `a string`…).
        found: &'static str,
    },
    /// Something other than a number for a scalar.
    #[error("`{name}` must be one number, found {found}")]
    NotNumber {
        /// The variable as written.
        name: String,
        /// What was found (`a vector`, `a string`…).
        found: &'static str,
    },
}

impl Var {
    /// Stores `value`, read for this variable under `name`, in the JBike6 description: `set(slot, x)`
    /// for each of its numbers. A wheel's angle is read and ignored.
    pub(super) fn store(
        &self,
        name: &str,
        value: &Value,
        mut set: impl FnMut(usize, f64),
    ) -> Result<(), VarError> {
        let name = name.to_string();
        match (self.kind, value) {
            (Kind::Scalar(slot), Value::Num(x)) => set(slot, *x),
            (Kind::WheelAlpha, Value::Num(_)) => {}
            (Kind::Wheel(ixx, izz), Value::Vector(xs)) if xs.len() == 3 => {
                if xs[0] != xs[1] {
                    return Err(VarError::AsymmetricWheel {
                        name,
                        ixx: xs[0],
                        iyy: xs[1],
                    });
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
                return Err(VarError::WheelLength {
                    name,
                    len: xs.len(),
                });
            }
            (Kind::Body(_), Value::Vector(xs)) => {
                return Err(VarError::BodyLength {
                    name,
                    len: xs.len(),
                });
            }
            (Kind::Wheel(..) | Kind::Body(_), other) => {
                return Err(VarError::NotVector {
                    name,
                    found: other.describe(),
                });
            }
            (_, other) => {
                return Err(VarError::NotNumber {
                    name,
                    found: other.describe(),
                });
            }
        }
        Ok(())
    }

    /// The value of this variable as written, from the JBike6 slots: `num` writes one number; a wheel's
    /// `[Ixx Iyy Izz]` repeats Ixx, its angle is 0.
    pub(super) fn written(&self, slots: &[f64], num: impl Fn(f64) -> String) -> String {
        match self.kind {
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
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_of_uncertainty_comments() {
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

    #[test]
    fn values_go_to_their_slots_and_back() {
        let mut slots = [0.0; JB_SLOTS];
        let wheel = &VARS[var_of("Irearwheel").unwrap()];
        let v = Value::Vector(vec![0.1, 0.1, 0.2]);
        wheel.store("Irearwheel", &v, |s, x| slots[s] = x).unwrap();
        assert_eq!(slots[REAR_WHEEL + 2..REAR_WHEEL + 4], [0.1, 0.2]);
        assert_eq!(wheel.written(&slots, |x| format!("{x}")), "[0.1 0.1 0.2]");
        let e = wheel.store("Irearwheel", &Value::Vector(vec![0.1, 0.3, 0.2]), |_, _| {});
        assert_eq!(
            e.unwrap_err().to_string(),
            "JBike6's wheels are symmetric: `Irearwheel` = [Ixx Iyy Izz] needs Ixx = Iyy, found 0.1 and 0.3"
        );
        let rack = &VARS[var_of("Iracks").unwrap()];
        let e = rack.store("Iracks", &Value::Num(1.0), |_, _| {});
        assert_eq!(
            e.unwrap_err().to_string(),
            "`Iracks` must be a vector of 3 numbers, found a number"
        );
    }
}
