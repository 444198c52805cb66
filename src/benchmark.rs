//! The benchmark description: the 25 parameters of Meijaard, Papadopoulos, Ruina & Schwab (2007),
//! Table 1, plus the gravity `g`.
//!
//! Conventions (the paper's): origin at the rear contact point, x forward, y right, z down.
//! Body B is the rear frame with the rider, H the front frame with the handlebar, R and F the wheels.
//! SI units throughout; `lam` in radians.

#![allow(non_snake_case)]

use serde::{Deserialize, Serialize};

/// Benchmark parameters of Meijaard et al. (2007), Table 1, plus gravity. SI units throughout.
///
/// The field names are the paper's symbols, so that bike files and study files read like the paper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Benchmark {
    /// Wheelbase `w` (m).
    pub w: f64,
    /// Trail `c` (m).
    pub c: f64,
    /// Steer axis tilt `λ` from the vertical (rad); λ = π/2 − head angle.
    pub lam: f64,
    /// Gravitational acceleration `g` (m/s²).
    pub g: f64,
    /// Rear wheel radius `rR` (m).
    pub rR: f64,
    /// Rear wheel mass `mR` (kg).
    pub mR: f64,
    /// Rear wheel diametral moment of inertia `IRxx` (= IRzz) (kg m²).
    pub IRxx: f64,
    /// Rear wheel polar (spin) moment of inertia `IRyy` (kg m²).
    pub IRyy: f64,
    /// Rear body centre of mass, forward coordinate `xB` (m).
    pub xB: f64,
    /// Rear body centre of mass, downward coordinate `zB` (m); negative above the ground.
    pub zB: f64,
    /// Rear body (frame and rider) mass `mB` (kg).
    pub mB: f64,
    /// Rear body moment of inertia about its centre of mass `IBxx` (kg m²).
    pub IBxx: f64,
    /// Rear body moment of inertia `IByy` (kg m²).
    pub IByy: f64,
    /// Rear body moment of inertia `IBzz` (kg m²).
    pub IBzz: f64,
    /// Rear body inertia tensor element `IBxz` (kg m²).
    pub IBxz: f64,
    /// Front frame (fork and handlebar) centre of mass, forward coordinate `xH` (m).
    pub xH: f64,
    /// Front frame centre of mass, downward coordinate `zH` (m).
    pub zH: f64,
    /// Front frame mass `mH` (kg).
    pub mH: f64,
    /// Front frame moment of inertia `IHxx` (kg m²).
    pub IHxx: f64,
    /// Front frame moment of inertia `IHyy` (kg m²).
    pub IHyy: f64,
    /// Front frame moment of inertia `IHzz` (kg m²).
    pub IHzz: f64,
    /// Front frame inertia tensor element `IHxz` (kg m²).
    pub IHxz: f64,
    /// Front wheel radius `rF` (m).
    pub rF: f64,
    /// Front wheel mass `mF` (kg).
    pub mF: f64,
    /// Front wheel diametral moment of inertia `IFxx` (= IFzz) (kg m²).
    pub IFxx: f64,
    /// Front wheel polar (spin) moment of inertia `IFyy` (kg m²).
    pub IFyy: f64,
}

impl Benchmark {
    /// The parameter symbols in file order, as used for keys in bike and study files.
    pub const NAMES: [&'static str; 26] = [
        "w", "c", "lam", "g", "rR", "mR", "IRxx", "IRyy", "xB", "zB", "mB", "IBxx", "IByy", "IBzz",
        "IBxz", "xH", "zH", "mH", "IHxx", "IHyy", "IHzz", "IHxz", "rF", "mF", "IFxx", "IFyy",
    ];

    /// The unit of each parameter in [`Benchmark::NAMES`] order.
    pub const UNITS: [&'static str; 26] = [
        "m", "m", "rad", "m/s^2", "m", "kg", "kg m^2", "kg m^2", "m", "m", "kg", "kg m^2",
        "kg m^2", "kg m^2", "kg m^2", "m", "m", "kg", "kg m^2", "kg m^2", "kg m^2", "kg m^2", "m",
        "kg", "kg m^2", "kg m^2",
    ];

    /// The parameters as an array in [`Benchmark::NAMES`] order.
    pub fn to_array(&self) -> [f64; 26] {
        [
            self.w, self.c, self.lam, self.g, self.rR, self.mR, self.IRxx, self.IRyy, self.xB,
            self.zB, self.mB, self.IBxx, self.IByy, self.IBzz, self.IBxz, self.xH, self.zH,
            self.mH, self.IHxx, self.IHyy, self.IHzz, self.IHxz, self.rF, self.mF, self.IFxx,
            self.IFyy,
        ]
    }

    /// The parameters from an array in [`Benchmark::NAMES`] order.
    pub fn from_array(a: [f64; 26]) -> Self {
        let [
            w,
            c,
            lam,
            g,
            rR,
            mR,
            IRxx,
            IRyy,
            xB,
            zB,
            mB,
            IBxx,
            IByy,
            IBzz,
            IBxz,
            xH,
            zH,
            mH,
            IHxx,
            IHyy,
            IHzz,
            IHxz,
            rF,
            mF,
            IFxx,
            IFyy,
        ] = a;
        Benchmark {
            w,
            c,
            lam,
            g,
            rR,
            mR,
            IRxx,
            IRyy,
            xB,
            zB,
            mB,
            IBxx,
            IByy,
            IBzz,
            IBxz,
            xH,
            zH,
            mH,
            IHxx,
            IHyy,
            IHzz,
            IHxz,
            rF,
            mF,
            IFxx,
            IFyy,
        }
    }

    /// The index of a parameter symbol in [`Benchmark::NAMES`].
    pub fn index_of(name: &str) -> Option<usize> {
        Self::NAMES.iter().position(|n| *n == name)
    }

    /// The parameter at `index` in [`Benchmark::NAMES`] order, `None` past the end.
    pub fn get(&self, index: usize) -> Option<f64> {
        self.to_array().get(index).copied()
    }

    /// A mutable reference to the parameter at `index` in [`Benchmark::NAMES`] order, `None` past the end.
    pub fn get_mut(&mut self, index: usize) -> Option<&mut f64> {
        Some(match index {
            0 => &mut self.w,
            1 => &mut self.c,
            2 => &mut self.lam,
            3 => &mut self.g,
            4 => &mut self.rR,
            5 => &mut self.mR,
            6 => &mut self.IRxx,
            7 => &mut self.IRyy,
            8 => &mut self.xB,
            9 => &mut self.zB,
            10 => &mut self.mB,
            11 => &mut self.IBxx,
            12 => &mut self.IByy,
            13 => &mut self.IBzz,
            14 => &mut self.IBxz,
            15 => &mut self.xH,
            16 => &mut self.zH,
            17 => &mut self.mH,
            18 => &mut self.IHxx,
            19 => &mut self.IHyy,
            20 => &mut self.IHzz,
            21 => &mut self.IHxz,
            22 => &mut self.rF,
            23 => &mut self.mF,
            24 => &mut self.IFxx,
            25 => &mut self.IFyy,
            _ => return None,
        })
    }

    /// The benchmark bicycle of Meijaard et al. (2007), Table 1 (exact values, g = 9.81 m/s²).
    pub fn meijaard2007() -> Self {
        Benchmark {
            w: 1.02,
            c: 0.08,
            lam: std::f64::consts::PI / 10.0,
            g: 9.81,
            rR: 0.3,
            mR: 2.0,
            IRxx: 0.0603,
            IRyy: 0.12,
            xB: 0.3,
            zB: -0.9,
            mB: 85.0,
            IBxx: 9.2,
            IByy: 11.0,
            IBzz: 2.8,
            IBxz: 2.4,
            xH: 0.9,
            zH: -0.7,
            mH: 4.0,
            IHxx: 0.05892,
            IHyy: 0.06,
            IHzz: 0.00708,
            IHxz: -0.00756,
            rF: 0.35,
            mF: 3.0,
            IFxx: 0.1405,
            IFyy: 0.28,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_round_trip_keeps_names_in_order() {
        let b = Benchmark::meijaard2007();
        assert_eq!(Benchmark::from_array(b.to_array()), b);
        assert_eq!(b.to_array()[Benchmark::index_of("IBxz").unwrap()], 2.4);
        assert_eq!(b.to_array()[Benchmark::index_of("g").unwrap()], 9.81);
    }

    #[test]
    fn get_mut_matches_names_order() {
        let b = Benchmark::meijaard2007();
        let mut c = b;
        for (i, x) in b.to_array().iter().enumerate() {
            assert_eq!(b.get(i), Some(*x));
            *c.get_mut(i).unwrap() = i as f64;
        }
        assert_eq!(c.to_array(), std::array::from_fn(|i| i as f64));
        assert!(c.get_mut(26).is_none() && c.get(26).is_none());
    }
}
