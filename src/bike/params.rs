//! Parameters by name, for studies: `Bike::param_names`, `get_param`, `set_param`, and resolved
//! [`ParamId`] handles for the hot path of a sweep.
//!
//! Names are those of the bike's own description: the benchmark symbols (`mB`, `lam`), or JBike6 paths
//! (`head_angle`, `rear_wheel.diameter`, `rider.mass`, `fork.u`, or `fork.x` for a front body given in
//! x, y). Any angle name (`lam`, `head_angle`, `*.alpha`) also takes the suffix `_deg`, with the value in
//! degrees. Internally every parameter is a numbered *slot* of its description.

use super::jbike6::{Body, FrontBody, FrontPosition, Jbike6, Wheel};
use super::{Benchmark, Bike, BikeError, Description};
use crate::doc::closest;
use crate::stability::SensParam;

/// Number of parameter slots of a JBike6 description.
pub(crate) const JB_SLOTS: usize = 47;

/// JBike6 parameter names by slot, for front bodies given in u, v.
const JB_NAMES: [&str; JB_SLOTS] = [
    "wheelbase",
    "head_angle",
    "trail",
    "g",
    "rear_wheel.diameter",
    "rear_wheel.mass",
    "rear_wheel.Ixx",
    "rear_wheel.Izz",
    "front_wheel.diameter",
    "front_wheel.mass",
    "front_wheel.Ixx",
    "front_wheel.Izz",
    "rider.mass",
    "rider.x",
    "rider.y",
    "rider.I11",
    "rider.I22",
    "rider.Izz",
    "rider.alpha",
    "frame.mass",
    "frame.x",
    "frame.y",
    "frame.I11",
    "frame.I22",
    "frame.Izz",
    "frame.alpha",
    "rack.mass",
    "rack.x",
    "rack.y",
    "rack.I11",
    "rack.I22",
    "rack.Izz",
    "rack.alpha",
    "fork.mass",
    "fork.u",
    "fork.v",
    "fork.I11",
    "fork.I22",
    "fork.Izz",
    "fork.alpha",
    "basket.mass",
    "basket.u",
    "basket.v",
    "basket.I11",
    "basket.I22",
    "basket.Izz",
    "basket.alpha",
];

/// First slots of the bodies, in [`JB_NAMES`] order.
pub(crate) const REAR_WHEEL: usize = 4;
pub(crate) const FRONT_WHEEL: usize = 8;
pub(crate) const RIDER: usize = 12;
pub(crate) const FRAME: usize = 19;
pub(crate) const RACK: usize = 26;
pub(crate) const FORK: usize = 33;
pub(crate) const BASKET: usize = 40;

/// The benchmark slot of `lam`.
const LAM: usize = 2;

/// A resolved parameter of a bike: set it with [`Bike::set`] without any string work.
///
/// A handle is valid for the bike it was resolved on and for its clones (any bike with the same
/// description kind and, for JBike6, the same choice of u, v or x, y for each front body).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ParamId {
    layout: u8,
    slot: u8,
    degrees: bool,
}

impl ParamId {
    /// The parameter slot in the description (benchmark: the index in [`Benchmark::NAMES`]).
    pub fn slot(&self) -> usize {
        self.slot as usize
    }

    /// Whether values for this handle are in degrees (the name had the `_deg` suffix).
    pub fn degrees(&self) -> bool {
        self.degrees
    }
}

impl Wheel {
    fn slot_mut(&mut self, k: usize) -> &mut f64 {
        match k {
            0 => &mut self.diameter,
            1 => &mut self.mass,
            2 => &mut self.Ixx,
            _ => &mut self.Izz,
        }
    }
}

impl Body {
    fn slot_mut(&mut self, k: usize) -> &mut f64 {
        match k {
            0 => &mut self.mass,
            1 => &mut self.x,
            2 => &mut self.y,
            3 => &mut self.I11,
            4 => &mut self.I22,
            5 => &mut self.Izz,
            _ => &mut self.alpha,
        }
    }
}

impl FrontBody {
    fn slot_mut(&mut self, k: usize) -> &mut f64 {
        match (k, &mut self.position) {
            (0, _) => &mut self.mass,
            (1, FrontPosition::SteerAxis { u: a, .. } | FrontPosition::Ground { x: a, .. }) => a,
            (2, FrontPosition::SteerAxis { v: b, .. } | FrontPosition::Ground { y: b, .. }) => b,
            (3, _) => &mut self.I11,
            (4, _) => &mut self.I22,
            (5, _) => &mut self.Izz,
            _ => &mut self.alpha,
        }
    }

    fn in_ground_frame(&self) -> bool {
        matches!(self.position, FrontPosition::Ground { .. })
    }
}

impl Jbike6 {
    /// Every parameter, by slot.
    pub(crate) fn slots(&self) -> [f64; JB_SLOTS] {
        let mut j = *self;
        std::array::from_fn(|s| j.slot_mut(s).map_or(f64::NAN, |x| *x))
    }

    /// The parameter at `slot`, `None` past the end.
    pub(crate) fn slot_mut(&mut self, slot: usize) -> Option<&mut f64> {
        Some(match slot {
            0 => &mut self.wheelbase,
            1 => &mut self.head_angle,
            2 => &mut self.trail,
            3 => &mut self.g,
            REAR_WHEEL..FRONT_WHEEL => self.rear_wheel.slot_mut(slot - REAR_WHEEL),
            FRONT_WHEEL..RIDER => self.front_wheel.slot_mut(slot - FRONT_WHEEL),
            RIDER..FRAME => self.rider.slot_mut(slot - RIDER),
            FRAME..RACK => self.frame.slot_mut(slot - FRAME),
            RACK..FORK => self.rack.slot_mut(slot - RACK),
            FORK..BASKET => self.fork.slot_mut(slot - FORK),
            BASKET..JB_SLOTS => self.basket.slot_mut(slot - BASKET),
            _ => return None,
        })
    }
}

/// The name of a JBike6 slot, given whether the fork and the basket are in x, y.
pub(crate) fn jb_name(slot: usize, fork_xy: bool, basket_xy: bool) -> &'static str {
    match slot {
        s if s == FORK + 1 && fork_xy => "fork.x",
        s if s == FORK + 2 && fork_xy => "fork.y",
        s if s == BASKET + 1 && basket_xy => "basket.x",
        s if s == BASKET + 2 && basket_xy => "basket.y",
        s => JB_NAMES.get(s).copied().unwrap_or("?"),
    }
}

/// Whether a slot of a layout is an angle (takes the `_deg` suffix).
pub(crate) fn is_angle(layout: u8, slot: usize) -> bool {
    if layout == 0 {
        slot == LAM
    } else {
        slot == 1
            || [RIDER, FRAME, RACK, FORK, BASKET]
                .iter()
                .any(|b| slot == b + 6)
    }
}

impl Description {
    /// The layout code: 0 for benchmark; 1 + (fork in x, y) + 2 (basket in x, y) for JBike6.
    pub(crate) fn layout(&self) -> u8 {
        match self {
            Description::Benchmark(_) => 0,
            Description::Jbike6(j) => {
                1 + u8::from(j.fork.in_ground_frame()) + 2 * u8::from(j.basket.in_ground_frame())
            }
        }
    }

    /// The number of parameter slots.
    pub(crate) fn slot_count(&self) -> usize {
        match self {
            Description::Benchmark(_) => Benchmark::NAMES.len(),
            Description::Jbike6(_) => JB_SLOTS,
        }
    }

    /// The name of a parameter slot.
    pub(crate) fn slot_name(&self, slot: usize) -> &'static str {
        match self {
            Description::Benchmark(_) => Benchmark::NAMES.get(slot).copied().unwrap_or("?"),
            Description::Jbike6(j) => {
                jb_name(slot, j.fork.in_ground_frame(), j.basket.in_ground_frame())
            }
        }
    }

    /// The slot of a parameter name (without `_deg`).
    pub(crate) fn slot_of(&self, name: &str) -> Option<usize> {
        (0..self.slot_count()).find(|&s| self.slot_name(s) == name)
    }

    /// The value at a slot (radians for angles); `None` past the end.
    pub(crate) fn slot_value(&self, slot: usize) -> Option<f64> {
        match self {
            Description::Benchmark(b) => b.get(slot),
            Description::Jbike6(j) => j.slots().get(slot).copied(),
        }
    }

    /// The value at a slot, to change it (radians for angles); `None` past the end.
    pub(crate) fn slot_mut(&mut self, slot: usize) -> Option<&mut f64> {
        match self {
            Description::Benchmark(b) => b.get_mut(slot),
            Description::Jbike6(j) => j.slot_mut(slot),
        }
    }

    /// Every accepted parameter name: the slot names and `_deg` forms of the angles.
    fn all_names(&self) -> Vec<String> {
        let layout = self.layout();
        let mut names = Vec::with_capacity(self.slot_count() + 6);
        for s in 0..self.slot_count() {
            names.push(self.slot_name(s).to_string());
            if is_angle(layout, s) {
                names.push(format!("{}_deg", self.slot_name(s)));
            }
        }
        names
    }
}

impl Bike {
    /// The names of this bike's parameters, in file order (angles without the `_deg` suffix, which
    /// [`Bike::set_param`] and [`Bike::get_param`] also accept).
    pub fn param_names(&self) -> Vec<String> {
        (0..self.description.slot_count())
            .map(|s| self.description.slot_name(s).to_string())
            .collect()
    }

    /// Resolve a parameter name (see the module documentation) to a handle for [`Bike::set`] and
    /// [`Bike::get`]. An unknown name is an error that suggests the closest valid one.
    pub fn param_id(&self, name: &str) -> Result<ParamId, BikeError> {
        let layout = self.description.layout();
        let (base, degrees) = match name.strip_suffix("_deg") {
            Some(b) => (b, true),
            None => (name, false),
        };
        match self.description.slot_of(base) {
            Some(slot) if !degrees || is_angle(layout, slot) => Ok(ParamId {
                layout,
                slot: slot as u8,
                degrees,
            }),
            _ => {
                let names = self.description.all_names();
                Err(BikeError::UnknownParam {
                    name: name.to_string(),
                    format: self.format(),
                    suggestion: closest(name, names.iter().map(String::as_str)).map(str::to_string),
                })
            }
        }
    }

    /// The value of a resolved parameter (in degrees when the handle is a `_deg` one).
    ///
    /// # Panics
    ///
    /// If `id` was resolved on a bike of another layout (see [`ParamId`]).
    pub fn get(&self, id: ParamId) -> f64 {
        self.check_layout(id);
        let x = self.description.slot_value(id.slot()).unwrap_or(f64::NAN);
        if id.degrees { x.to_degrees() } else { x }
    }

    /// Set a resolved parameter (in degrees when the handle is a `_deg` one). No string work, no checks
    /// of the value: call [`Bike::validate`] afterwards. The parameter no longer refers to its file line.
    ///
    /// # Panics
    ///
    /// If `id` was resolved on a bike of another layout (see [`ParamId`]).
    pub fn set(&mut self, id: ParamId, value: f64) {
        self.check_layout(id);
        let value = if id.degrees {
            value.to_radians()
        } else {
            value
        };
        if let Some(x) = self.description.slot_mut(id.slot()) {
            *x = value;
            self.modified |= 1 << id.slot;
        }
    }

    fn check_layout(&self, id: ParamId) {
        assert_eq!(
            id.layout,
            self.description.layout(),
            "ParamId resolved on a bike of another layout"
        );
    }

    /// The value of a parameter by name (degrees for a `_deg` name); `None` for an unknown name.
    pub fn get_param(&self, name: &str) -> Option<f64> {
        self.param_id(name).ok().map(|id| self.get(id))
    }

    /// Set a parameter by name (degrees for a `_deg` name). Errors: an unknown name (with the closest
    /// valid one), or a value that is not finite.
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<(), BikeError> {
        let id = self.param_id(name)?;
        if !value.is_finite() {
            return Err(BikeError::NotFinite {
                name: name.to_string(),
                value,
            });
        }
        self.set(id, value);
        Ok(())
    }

    /// Whether the parameter at `slot` was set after loading (so no longer refers to its file line).
    pub(crate) fn is_modified(&self, slot: usize) -> bool {
        slot < 64 && self.modified & (1 << slot) != 0
    }

    /// Whether any parameter was set after loading.
    pub(crate) fn any_modified(&self) -> bool {
        self.modified != 0
    }
}

impl Bike {
    /// Resolve a parameter name for [`crate::stability::sensitivities`]: a benchmark symbol (`c`,
    /// `mH`) or `lam_deg`, for a bike of either description (of a JBike6 bike: its benchmark
    /// equivalent's parameters). A JBike6 path (`fork.u`) is refused with the rule, an unknown name
    /// suggests the closest benchmark name.
    pub fn sensitivity_param(&self, name: &str) -> Result<SensParam, BikeError> {
        if let Some(p) = SensParam::by_name(name) {
            return Ok(p);
        }
        if matches!(self.description, Description::Jbike6(_)) && self.param_id(name).is_ok() {
            return Err(BikeError::NotBenchmarkParam {
                name: name.to_string(),
            });
        }
        let names = Benchmark::NAMES.iter().copied().chain(["lam_deg"]);
        Err(BikeError::UnknownParam {
            name: name.to_string(),
            format: self.format(),
            suggestion: closest(name, names).map(str::to_string),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jbike6_slots_are_distinct_fields() {
        let mut j = Jbike6::zero(0.0);
        for s in 0..JB_SLOTS {
            *j.slot_mut(s).unwrap() = s as f64 + 1.0;
        }
        let d = Description::Jbike6(j);
        for s in 0..JB_SLOTS {
            assert_eq!(d.slot_value(s), Some(s as f64 + 1.0), "{}", d.slot_name(s));
            let name = d.slot_name(s);
            assert_eq!(
                is_angle(1, s),
                name.ends_with("angle") || name.ends_with("alpha")
            );
        }
        assert!(j.slot_mut(JB_SLOTS).is_none());
    }
}
