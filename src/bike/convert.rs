//! Changing a bike's description, and writing it in any of the file formats.
//!
//! - [`Bike::convert_to_benchmark`]: JBike6 bodies combined into B and H ([`Jbike6::to_benchmark`]);
//! - [`Bike::convert_to_jbike6`]: B becomes the rider and H the fork, in u, v ([`Jbike6::from_benchmark`]);
//! - [`Bike::export`]: the text of a TOML bike file (either description), a JBini file or a
//!   BicycleParameters file.
//!
//! Uncertainties are carried across a change of description only where that is exact: where the
//! parameter is, up to a constant factor, exactly one parameter of the other description, and changing
//! it changes nothing else there. The wheels, `g`, and (with no front mass given in u, v, which would
//! move with the steer axis) `w`, `c` and `lam` map that way; so do the mass, position and out-of-plane
//! moment of a body that is alone in its group (B or H). The others (in-plane moments, which mix through
//! the diagonalisation, and any parameter of a group of several bodies) are listed in
//! [`Converted::dropped`], never dropped silently.

use super::jbike6::{Body, FrontBody, FrontPosition, Jbike6};
use super::params::{BASKET, FORK, FRAME, FRONT_WHEEL, JB_SLOTS, RACK, REAR_WHEEL, RIDER};
use super::{Bike, Description, Precision};

/// A bike in another description, and the uncertainties that could not be carried to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Converted {
    /// The converted bike (same name and free text; not tied to a file).
    pub bike: Bike,
    /// The parameters (names of the source description) whose uncertainty was not carried over, because
    /// no parameter of the target description stands for them alone.
    pub dropped: Vec<String>,
}

/// The file formats whipple writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum OutputFormat {
    /// A TOML bike file in the benchmark description.
    Benchmark,
    /// A TOML bike file in the JBike6 description.
    Jbike6,
    /// A JBike6 `JBini*.m` file ([`crate::bike::jbini`]).
    Jbini,
    /// A BicycleParameters `<Name>Benchmark.txt` file ([`crate::bike::bicycleparameters`]).
    BicycleParameters,
}

/// The text of a bike file, and the uncertainties that it could not hold.
#[derive(Debug, Clone, PartialEq)]
pub struct Exported {
    /// The file's text.
    pub text: String,
    /// The parameters (names of the bike's description) whose uncertainty is not in the text (see
    /// [`Converted::dropped`]).
    pub dropped: Vec<String>,
}

/// Whether a rear body contributes nothing (zero mass and inertia).
fn empty_rear(b: &Body) -> bool {
    b.mass == 0.0 && b.I11 == 0.0 && b.I22 == 0.0 && b.Izz == 0.0
}

/// Whether a front body contributes nothing (zero mass and inertia).
fn empty_front(b: &FrontBody) -> bool {
    b.mass == 0.0 && b.I11 == 0.0 && b.I22 == 0.0 && b.Izz == 0.0
}

/// Whether some front body with mass is given in u, v (so it moves with the wheelbase, trail and head
/// angle).
fn front_moves_with_axis(j: &Jbike6) -> bool {
    [&j.fork, &j.basket]
        .iter()
        .any(|b| b.mass != 0.0 && matches!(b.position, FrontPosition::SteerAxis { .. }))
}

/// The parameters that are the same in both descriptions up to a factor, `(JBike6 slot, benchmark
/// slot, benchmark value per JBike6 value)`: the axis parameters `w`, `lam`, `c` (exact only while no
/// front mass moves with the axis), `g` and the wheels (radius = diameter / 2).
const SHARED: [(usize, usize, f64); 12] = [
    (0, 0, 1.0),
    (1, 2, 1.0),
    (2, 1, 1.0),
    (3, 3, 1.0),
    (REAR_WHEEL, 4, 0.5),
    (REAR_WHEEL + 1, 5, 1.0),
    (REAR_WHEEL + 2, 6, 1.0),
    (REAR_WHEEL + 3, 7, 1.0),
    (FRONT_WHEEL, 22, 0.5),
    (FRONT_WHEEL + 1, 23, 1.0),
    (FRONT_WHEEL + 2, 24, 1.0),
    (FRONT_WHEEL + 3, 25, 1.0),
];

/// The number of axis parameters at the start of [`SHARED`].
const AXIS: usize = 3;

/// The other side of a parameter in [`SHARED`]: `(slot, factor)` in the benchmark description for a
/// JBike6 slot (`to_benchmark`), or in the JBike6 description for a benchmark slot; `None` for a
/// parameter not in the table, or an axis parameter when `axis_free` is false.
fn shared(slot: usize, to_benchmark: bool, axis_free: bool) -> Option<Option<(usize, f64)>> {
    let (i, &(jb, bm, k)) = SHARED
        .iter()
        .enumerate()
        .find(|(_, (jb, bm, _))| slot == if to_benchmark { *jb } else { *bm })?;
    let mapped = if to_benchmark { (bm, k) } else { (jb, 1.0 / k) };
    Some((i >= AXIS || axis_free).then_some(mapped))
}

/// The benchmark slot and factor that a JBike6 slot's uncertainty maps to exactly, if any.
fn jbike6_to_benchmark(j: &Jbike6, slot: usize) -> Option<(usize, f64)> {
    if let Some(m) = shared(slot, true, !front_moves_with_axis(j)) {
        return m;
    }
    match slot {
        RIDER..FORK => {
            let rear = [(RIDER, &j.rider), (FRAME, &j.frame), (RACK, &j.rack)];
            let (start, body) = rear.iter().rev().find(|(s, _)| slot >= *s)?;
            let alone = body.mass != 0.0 && rear.iter().all(|(s, b)| s == start || empty_rear(b));
            // Offsets: mass, x, y, I11, I22, Izz, alpha -> mB, xB, zB, -, -, IByy, -.
            let target = match slot - start {
                0 => 10,
                1 => 8,
                2 => 9,
                5 => 12,
                _ => return None,
            };
            alone.then_some((target, 1.0))
        }
        FORK..JB_SLOTS => {
            let front = [(FORK, &j.fork), (BASKET, &j.basket)];
            let (start, body) = front.iter().rev().find(|(s, _)| slot >= *s)?;
            let alone = body.mass != 0.0 && front.iter().all(|(s, b)| s == start || empty_front(b));
            let ground = matches!(body.position, FrontPosition::Ground { .. });
            let target = match slot - start {
                0 => 17,
                1 if ground => 15,
                2 if ground => 16,
                5 => 19,
                _ => return None,
            };
            alone.then_some((target, 1.0))
        }
        _ => None,
    }
}

/// The JBike6 slot and factor that a benchmark slot's uncertainty maps to exactly under
/// [`Jbike6::from_benchmark`], if any.
fn benchmark_to_jbike6(j: &Jbike6, slot: usize) -> Option<(usize, f64)> {
    if let Some(m) = shared(slot, false, !front_moves_with_axis(j)) {
        return m;
    }
    let has_b = j.rider.mass != 0.0;
    let has_h = j.fork.mass != 0.0;
    match slot {
        10 => has_b.then_some((RIDER, 1.0)),
        8 => has_b.then_some((RIDER + 1, 1.0)),
        9 => has_b.then_some((RIDER + 2, 1.0)),
        12 => Some((RIDER + 5, 1.0)),
        17 => has_h.then_some((FORK, 1.0)),
        19 => Some((FORK + 5, 1.0)),
        _ => None,
    }
}

/// The slot identity when front bodies in x, y are rewritten in u, v, except their x, y (and the axis
/// parameters, if a body with mass starts to move with the axis).
fn to_uv(j: &Jbike6, slot: usize) -> Option<(usize, f64)> {
    let moved = |b: &FrontBody| matches!(b.position, FrontPosition::Ground { .. });
    let starts_moving = [&j.fork, &j.basket]
        .iter()
        .any(|b| moved(b) && b.mass != 0.0);
    match slot {
        0..=2 if starts_moving => None,
        s if (s == FORK + 1 || s == FORK + 2) && moved(&j.fork) => None,
        s if (s == BASKET + 1 || s == BASKET + 2) && moved(&j.basket) => None,
        s => Some((s, 1.0)),
    }
}

impl Bike {
    /// This bike in `description`, its uncertainties carried by `map` (source slot → target slot and
    /// factor).
    fn carried(
        &self,
        description: Description,
        map: impl Fn(usize) -> Option<(usize, f64)>,
    ) -> Converted {
        let mut sigmas = Vec::new();
        let mut dropped = Vec::new();
        for &(slot, s) in self.sigma_slots() {
            match map(slot) {
                Some((to, k)) => sigmas.push((to, s * k.abs())),
                None => dropped.push(self.description.slot_name(slot).to_string()),
            }
        }
        let mut bike = Bike::new(self.name.clone(), description).with_sigma_slots(sigmas);
        bike.about = self.about.clone();
        Converted { bike, dropped }
    }

    /// The same bike in the benchmark description, with the uncertainties that carry over exactly (see
    /// the module documentation); a benchmark bike is returned unchanged (but not tied to a file).
    pub fn convert_to_benchmark(&self) -> Converted {
        match &self.description {
            Description::Benchmark(_) => self.carried(self.description.clone(), |s| Some((s, 1.0))),
            Description::Jbike6(j) => self.carried(Description::Benchmark(j.to_benchmark()), |s| {
                jbike6_to_benchmark(j, s)
            }),
        }
    }

    /// The same bike in the JBike6 description ([`Jbike6::from_benchmark`]: body B as the rider, body H
    /// as the fork in u, v), with the uncertainties that carry over exactly; a JBike6 bike is returned
    /// unchanged (but not tied to a file).
    pub fn convert_to_jbike6(&self) -> Converted {
        match &self.description {
            Description::Jbike6(_) => self.carried(self.description.clone(), |s| Some((s, 1.0))),
            Description::Benchmark(b) => {
                let j = Jbike6::from_benchmark(b);
                self.carried(Description::Jbike6(j), |s| benchmark_to_jbike6(&j, s))
            }
        }
    }

    /// The same JBike6 bike with every front body in u, v (as JBike6 saves bikes); the uncertainties of
    /// front bodies' x, y are dropped.
    pub(crate) fn front_in_uv(&self) -> Converted {
        match &self.description {
            Description::Jbike6(j) => {
                self.carried(Description::Jbike6(j.with_front_in_uv()), |s| to_uv(j, s))
            }
            Description::Benchmark(_) => self.convert_to_jbike6(),
        }
    }

    /// The text of this bike as a file of `format`, converting the description when needed.
    ///
    /// TOML files and BicycleParameters files are written at full precision (shortest round-trip
    /// decimals), so reading them back gives bit-identical parameters. `precision` applies to JBini
    /// files only: [`Precision::Full`] for exact round trips, [`Precision::Jbike6`] for eight decimals
    /// as JBike6 writes them.
    pub fn export(&self, format: OutputFormat, precision: Precision) -> Exported {
        let (text, dropped) = match format {
            OutputFormat::Benchmark => {
                let c = self.convert_to_benchmark();
                (c.bike.to_toml_string(), c.dropped)
            }
            OutputFormat::Jbike6 => {
                let c = self.convert_to_jbike6();
                (c.bike.to_toml_string(), c.dropped)
            }
            OutputFormat::Jbini => {
                let c = self.convert_to_jbike6();
                let mut dropped = c.dropped;
                let uv = c.bike.front_in_uv();
                dropped.extend(uv.dropped);
                (uv.bike.to_jbini_string(precision), dropped)
            }
            OutputFormat::BicycleParameters => {
                let c = self.convert_to_benchmark();
                (c.bike.to_bicycleparameters_string(), c.dropped)
            }
        };
        Exported { text, dropped }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigmas_of_wheels_and_geometry_carry_both_ways() {
        let mut b = Bike::meijaard2007();
        for (name, s) in [
            ("rR", 0.001),
            ("mB", 1.0),
            ("IBxx", 0.1),
            ("c", 0.002),
            ("g", 0.01),
        ] {
            b.set_uncertainty(name, s).unwrap();
        }
        let j = b.convert_to_jbike6();
        assert_eq!(j.bike.uncertainty("rear_wheel.diameter"), Some(0.002));
        assert_eq!(j.bike.uncertainty("rider.mass"), Some(1.0));
        assert_eq!(j.bike.uncertainty("g"), Some(0.01));
        // The fork (mass 4 kg) is in u, v: the trail moves it, so `c` does not map to `trail` alone.
        assert_eq!(j.dropped, vec!["c".to_string(), "IBxx".to_string()]);
        let back = j.bike.convert_to_benchmark();
        assert_eq!(back.bike.uncertainty("rR"), Some(0.001));
        assert_eq!(back.bike.uncertainty("mB"), Some(1.0));
        assert!(back.dropped.is_empty());
    }

    #[test]
    fn several_rear_bodies_keep_their_sigmas_to_themselves() {
        let mut b = Bike::new("s", Description::Jbike6(Jbike6::schwinn_crown()));
        b.set_uncertainty("rider.mass", 1.0).unwrap();
        b.set_uncertainty("front_wheel.mass", 0.1).unwrap();
        let c = b.convert_to_benchmark();
        assert_eq!(c.dropped, vec!["rider.mass".to_string()]);
        assert_eq!(c.bike.uncertainty("mF"), Some(0.1));
        assert_eq!(c.bike.benchmark(), Jbike6::schwinn_crown().to_benchmark());
    }
}
