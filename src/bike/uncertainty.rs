//! Parameter uncertainties and the spread of the critical speeds they imply.
//!
//! A bike may carry a standard uncertainty (one standard deviation, in the parameter's SI unit; radians
//! for angles) for any of its parameters, by the parameter names of its own description (`c`, `lam`,
//! `rider.mass`). They come from a BicycleParameters file (`c = 0.080+/-0.001`), from the
//! `[uncertainty]` table of a TOML bike file, or from [`Bike::set_uncertainty`]; they are written back by
//! every writer that has a place for them, and carried across a change of description only where that
//! is exact (see [`Bike::convert_to_benchmark`]).
//!
//! [`Bike::critical_speed_spread`] propagates them to the weave and capsize speeds to first order,
//! treating the parameters as independent: σ_v² = Σ (∂v/∂p · σ_p)², the derivatives ∂v/∂p by central
//! differences of the exact critical speeds (the Routh–Hurwitz roots of the README's "How the
//! speeds are found", no speed grid).

use std::sync::Arc;

use super::params::is_angle;
use super::{Bike, BikeError, Description};
use crate::benchmark::Benchmark;
use crate::linear::Matrices;
use crate::stability::{CharPoly, CriticalSpeeds, critical_speeds};

/// The relative step of the central differences, as a fraction of the parameter's uncertainty.
const STEP_OF_SIGMA: f64 = 1e-3;

/// The smallest step of the central differences, relative to max(|p|, 1): keeps the difference well
/// above the rounding of the parameter and of the critical speeds (about 1e-15 relative).
const MIN_STEP: f64 = 1e-8;

/// The first-order spread of the weave and capsize speeds implied by a bike's uncertainties.
#[derive(Debug, Clone, PartialEq)]
pub struct Spread {
    /// The nominal weave speed (m/s), if the design has one in the range.
    pub weave: Option<f64>,
    /// The nominal capsize speed (m/s), if the design has one in the range.
    pub capsize: Option<f64>,
    /// The standard deviation of the weave speed (m/s): `None` when there is no nominal weave speed, or
    /// when it disappears on both sides of some uncertain parameter.
    pub weave_sigma: Option<f64>,
    /// The standard deviation of the capsize speed (m/s), as `weave_sigma`.
    pub capsize_sigma: Option<f64>,
    /// One term per uncertain parameter, in slot order.
    pub terms: Vec<SpreadTerm>,
}

/// One uncertain parameter's part in a [`Spread`].
#[derive(Debug, Clone, PartialEq)]
pub struct SpreadTerm {
    /// The parameter name in the bike's description (radians for angles: no `_deg`).
    pub param: String,
    /// Its unit (`m`, `kg`, `kg m^2`, `rad`, `m/s^2`).
    pub unit: &'static str,
    /// Its nominal value (SI units).
    pub value: f64,
    /// Its standard uncertainty (SI units).
    pub sigma: f64,
    /// ∂(weave speed)/∂p ((m/s) per unit of p), when defined.
    pub d_weave: Option<f64>,
    /// ∂(capsize speed)/∂p ((m/s) per unit of p), when defined.
    pub d_capsize: Option<f64>,
}

/// The units of the JBike6 slots (see `params::JB_NAMES`).
fn jbike6_unit(slot: usize) -> &'static str {
    const BODY: [&str; 7] = ["kg", "m", "m", "kg m^2", "kg m^2", "kg m^2", "rad"];
    const WHEEL: [&str; 4] = ["m", "kg", "kg m^2", "kg m^2"];
    match slot {
        0 | 2 => "m",
        1 => "rad",
        3 => "m/s^2",
        4..=11 => WHEEL[(slot - 4) % 4],
        _ => BODY[(slot - 12) % 7],
    }
}

impl Description {
    /// The SI unit of a parameter slot.
    pub(crate) fn slot_unit(&self, slot: usize) -> &'static str {
        match self {
            Description::Benchmark(_) => Benchmark::UNITS.get(slot).copied().unwrap_or(""),
            Description::Jbike6(_) => jbike6_unit(slot),
        }
    }
}

impl Bike {
    /// The standard uncertainties by slot, ascending, each > 0.
    pub(crate) fn sigma_slots(&self) -> &[(usize, f64)] {
        self.sigmas.as_deref().unwrap_or(&[])
    }

    /// This bike with the given uncertainties by slot (zeros are dropped; the last of a repeated slot
    /// wins).
    pub(crate) fn with_sigma_slots(mut self, sigmas: Vec<(usize, f64)>) -> Bike {
        self.set_sigma_slots(sigmas);
        self
    }

    fn set_sigma_slots(&mut self, mut sigmas: Vec<(usize, f64)>) {
        sigmas.retain(|&(_, s)| s != 0.0);
        sigmas.reverse();
        sigmas.sort_by_key(|&(slot, _)| slot);
        sigmas.dedup_by_key(|&mut (slot, _)| slot);
        self.sigmas = (!sigmas.is_empty()).then(|| Arc::from(sigmas));
    }

    /// Whether any parameter has an uncertainty.
    pub fn has_uncertainties(&self) -> bool {
        !self.sigma_slots().is_empty()
    }

    /// The parameters that have an uncertainty, with it: names of the bike's own description (angles
    /// without `_deg`), standard uncertainties in SI units (radians for angles), in file order.
    pub fn uncertainties(&self) -> Vec<(String, f64)> {
        self.sigma_slots()
            .iter()
            .map(|&(slot, s)| (self.description.slot_name(slot).to_string(), s))
            .collect()
    }

    /// The standard uncertainty of a parameter by name (in degrees for a `_deg` name); `None` for an
    /// unknown name or a parameter without one.
    pub fn uncertainty(&self, name: &str) -> Option<f64> {
        let id = self.param_id(name).ok()?;
        let s = self
            .sigma_slots()
            .iter()
            .find(|&&(slot, _)| slot == id.slot())?
            .1;
        Some(if id.degrees() { s.to_degrees() } else { s })
    }

    /// Set the standard uncertainty of a parameter by name (in degrees for a `_deg` name); 0 removes it.
    ///
    /// # Errors
    ///
    /// An unknown name (with the closest valid one), or a value that is negative, NaN or infinite.
    pub fn set_uncertainty(&mut self, name: &str, sigma: f64) -> Result<(), BikeError> {
        let id = self.param_id(name)?;
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(BikeError::Uncertainty {
                name: name.to_string(),
                value: sigma,
            });
        }
        let sigma = if id.degrees() {
            sigma.to_radians()
        } else {
            sigma
        };
        let mut all = self.sigma_slots().to_vec();
        all.retain(|&(slot, _)| slot != id.slot());
        all.push((id.slot(), sigma));
        self.set_sigma_slots(all);
        Ok(())
    }

    /// Remove every uncertainty.
    pub fn clear_uncertainties(&mut self) {
        self.sigmas = None;
    }

    /// Whether the parameter at `slot` is an angle.
    pub(crate) fn slot_is_angle(&self, slot: usize) -> bool {
        is_angle(self.description.layout(), slot)
    }

    /// The first-order spread of the weave and capsize speeds in `[lo, hi]` (m/s) implied by the
    /// uncertainties; `None` when the bike has none.
    ///
    /// Method: linear propagation with independent parameters, σ_v² = Σ (∂v/∂p · σ_p)², in the bike's
    /// own description (so a JBike6 front body given in u, v moves with the steer axis, as in JBike6).
    /// Each ∂v/∂p is a central difference of the exact critical speeds ([`critical_speeds`]) with the
    /// step h = 1e-3 σ_p (at least 1e-8 max(|p|, 1)); where the speed is absent on one side, the
    /// one-sided difference is used; where it is absent on both, that derivative and the total are
    /// `None`. The perturbed designs are not validated: the spread describes the formulas near the
    /// nominal design. First order is accurate while σ is small against the scale on which the speed
    /// bends (checked against sampling in the tests); it is no confidence interval for a design near a
    /// bifurcation.
    pub fn critical_speed_spread(&self, lo: f64, hi: f64) -> Option<Spread> {
        if !self.has_uncertainties() {
            return None;
        }
        let speeds = |d: &Description| -> CriticalSpeeds {
            let m = Matrices::from_benchmark(&d.benchmark());
            critical_speeds(&CharPoly::new(&m), lo, hi)
        };
        let nominal = speeds(&self.description);
        let mut terms = Vec::new();
        let (mut var_w, mut var_c) = (Some(0.0), Some(0.0));
        for &(slot, sigma) in self.sigma_slots() {
            let value = self.description.slot_value(slot).unwrap_or(f64::NAN);
            let h = (STEP_OF_SIGMA * sigma).max(MIN_STEP * value.abs().max(1.0));
            let at = |x: f64| {
                let mut d = self.description.clone();
                if let Some(p) = d.slot_mut(slot) {
                    *p = x;
                }
                speeds(&d)
            };
            let (plus, minus) = (at(value + h), at(value - h));
            let derivative = |n: Option<f64>, p: Option<f64>, m: Option<f64>| -> Option<f64> {
                let n = n?;
                match (p, m) {
                    (Some(p), Some(m)) => Some((p - m) / (2.0 * h)),
                    (Some(p), None) => Some((p - n) / h),
                    (None, Some(m)) => Some((n - m) / h),
                    (None, None) => None,
                }
            };
            let d_weave = derivative(nominal.weave, plus.weave, minus.weave);
            let d_capsize = derivative(nominal.capsize, plus.capsize, minus.capsize);
            var_w = var_w.zip(d_weave).map(|(v, d)| v + (d * sigma).powi(2));
            var_c = var_c.zip(d_capsize).map(|(v, d)| v + (d * sigma).powi(2));
            terms.push(SpreadTerm {
                param: self.description.slot_name(slot).to_string(),
                unit: self.description.slot_unit(slot),
                value,
                sigma,
                d_weave,
                d_capsize,
            });
        }
        Some(Spread {
            weave: nominal.weave,
            capsize: nominal.capsize,
            weave_sigma: var_w.map(f64::sqrt),
            capsize_sigma: var_c.map(f64::sqrt),
            terms,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uncertainties_by_name_and_in_degrees() {
        let mut b = Bike::meijaard2007();
        assert!(!b.has_uncertainties());
        b.set_uncertainty("c", 0.001).unwrap();
        b.set_uncertainty("lam_deg", 0.5).unwrap();
        assert_eq!(b.uncertainty("c"), Some(0.001));
        assert!((b.uncertainty("lam").unwrap() - 0.5_f64.to_radians()).abs() < 1e-18);
        assert!((b.uncertainty("lam_deg").unwrap() - 0.5).abs() < 1e-14);
        assert_eq!(b.uncertainties()[0].0, "c");
        b.set_uncertainty("c", 0.0).unwrap();
        assert_eq!(b.uncertainty("c"), None);
        assert!(b.set_uncertainty("c", -1.0).is_err());
        assert!(b.set_uncertainty("cc", 1.0).is_err());
        b.clear_uncertainties();
        assert!(b.critical_speed_spread(0.0, 10.0).is_none());
    }

    #[test]
    fn units_of_jbike6_slots() {
        assert_eq!(jbike6_unit(1), "rad");
        assert_eq!(jbike6_unit(4), "m");
        assert_eq!(jbike6_unit(11), "kg m^2");
        assert_eq!(jbike6_unit(12), "kg");
        assert_eq!(jbike6_unit(18), "rad");
        assert_eq!(jbike6_unit(46), "rad");
        assert_eq!(jbike6_unit(33), "kg");
    }
}
