//! The benchmark description: the 25 parameters of Meijaard, Papadopoulos, Ruina & Schwab (2007),
//! Table 1, plus the gravity `g`.
//!
//! Conventions (the paper's): origin at the rear contact point, x forward, y right, z down.
//! Body B is the rear frame with the rider, H the front frame with the handlebar, R and F the wheels.
//! SI units throughout; `lam` in radians.
//!
//! This file owns the one table of the parameters ([`Benchmark::PARAMS`]): each parameter's symbol,
//! unit and meanings, in file order. The struct's fields, [`Benchmark::NAMES`], [`Benchmark::UNITS`] and
//! the accessors by index all follow from it, so no other place lists the parameters again.

#![allow(non_snake_case)]

use serde::{Deserialize, Serialize};

/// One benchmark parameter: a row of [`Benchmark::PARAMS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Param {
    /// The symbol: the field name of [`Benchmark`], and the key in bike and study files (`IBxz`).
    pub symbol: &'static str,
    /// The SI unit as files and messages write it (`kg m^2`).
    pub unit: &'static str,
    /// What it is, in the paper's terms, as written bike files say in their comments
    /// (`rear body inertia tensor element xz`).
    pub meaning: &'static str,
    /// A shorter meaning, in the terms of BicycleParameters (`frame/rider product of inertia xz`), for
    /// messages.
    pub short: &'static str,
}

/// Declares [`Benchmark`] and everything that follows from the table of its parameters: one row per
/// parameter, `symbol: "unit", "meaning", "short meaning";` after the field's documentation, in file
/// order.
macro_rules! benchmark_parameters {
    ($($(#[$doc:meta])* $field:ident: $unit:literal, $meaning:literal, $short:literal;)*) => {
        /// Benchmark parameters of Meijaard et al. (2007), Table 1, plus gravity. SI units throughout.
        ///
        /// The field names are the paper's symbols, so that bike files and study files read like the
        /// paper.
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
        pub struct Benchmark {
            $($(#[$doc])* pub $field: f64,)*
        }

        impl Benchmark {
            /// The number of parameters (25 and g).
            pub const COUNT: usize = [$(stringify!($field)),*].len();

            /// The parameters in file order: symbol, unit and meanings.
            pub const PARAMS: [Param; Self::COUNT] = [$(Param {
                symbol: stringify!($field),
                unit: $unit,
                meaning: $meaning,
                short: $short,
            }),*];

            /// The parameter symbols in file order, as used for keys in bike and study files.
            pub const NAMES: [&'static str; Self::COUNT] = [$(stringify!($field)),*];

            /// The unit of each parameter in [`Benchmark::NAMES`] order.
            pub const UNITS: [&'static str; Self::COUNT] = [$($unit),*];

            /// The parameters as an array in [`Benchmark::NAMES`] order.
            pub fn to_array(&self) -> [f64; Self::COUNT] {
                [$(self.$field),*]
            }

            /// The parameters from an array in [`Benchmark::NAMES`] order.
            pub fn from_array(a: [f64; Self::COUNT]) -> Self {
                let [$($field),*] = a;
                Benchmark { $($field),* }
            }

            /// A mutable reference to the parameter at `index` in [`Benchmark::NAMES`] order, `None`
            /// past the end.
            pub fn get_mut(&mut self, index: usize) -> Option<&mut f64> {
                [$(&mut self.$field),*].into_iter().nth(index)
            }
        }
    };
}

benchmark_parameters! {
    /// Wheelbase `w` (m).
    w: "m", "wheelbase", "wheelbase";
    /// Trail `c` (m).
    c: "m", "trail", "trail";
    /// Steer axis tilt `λ` from the vertical (rad); λ = π/2 − head angle.
    lam: "rad", "steer axis tilt from the vertical", "steer axis tilt";
    /// Gravitational acceleration `g` (m/s²).
    g: "m/s^2", "gravitational acceleration", "gravity";
    /// Rear wheel radius `rR` (m).
    rR: "m", "rear wheel radius", "rear wheel radius";
    /// Rear wheel mass `mR` (kg).
    mR: "kg", "rear wheel mass", "rear wheel mass";
    /// Rear wheel diametral moment of inertia `IRxx` (= IRzz) (kg m²).
    IRxx: "kg m^2",
        "rear wheel diametral moment of inertia",
        "rear wheel diametral moment of inertia";
    /// Rear wheel polar (spin) moment of inertia `IRyy` (kg m²).
    IRyy: "kg m^2", "rear wheel polar moment of inertia", "rear wheel polar moment of inertia";
    /// Rear body centre of mass, forward coordinate `xB` (m).
    xB: "m", "rear body centre of mass, forward", "frame/rider centre of mass x";
    /// Rear body centre of mass, downward coordinate `zB` (m); negative above the ground.
    zB: "m",
        "rear body centre of mass, down (negative: above the ground)",
        "frame/rider centre of mass z";
    /// Rear body (frame and rider) mass `mB` (kg).
    mB: "kg", "rear body mass", "frame/rider mass";
    /// Rear body moment of inertia about its centre of mass `IBxx` (kg m²).
    IBxx: "kg m^2",
        "rear body moment of inertia about x (about its centre of mass)",
        "frame/rider moment of inertia xx";
    /// Rear body moment of inertia `IByy` (kg m²).
    IByy: "kg m^2", "rear body moment of inertia about y", "frame/rider moment of inertia yy";
    /// Rear body moment of inertia `IBzz` (kg m²).
    IBzz: "kg m^2", "rear body moment of inertia about z", "frame/rider moment of inertia zz";
    /// Rear body inertia tensor element `IBxz` (kg m²).
    IBxz: "kg m^2", "rear body inertia tensor element xz", "frame/rider product of inertia xz";
    /// Front frame (fork and handlebar) centre of mass, forward coordinate `xH` (m).
    xH: "m", "front frame centre of mass, forward", "handlebar/fork centre of mass x";
    /// Front frame centre of mass, downward coordinate `zH` (m).
    zH: "m", "front frame centre of mass, down", "handlebar/fork centre of mass z";
    /// Front frame mass `mH` (kg).
    mH: "kg", "front frame mass", "handlebar/fork mass";
    /// Front frame moment of inertia `IHxx` (kg m²).
    IHxx: "kg m^2",
        "front frame moment of inertia about x (about its centre of mass)",
        "handlebar/fork moment of inertia xx";
    /// Front frame moment of inertia `IHyy` (kg m²).
    IHyy: "kg m^2", "front frame moment of inertia about y", "handlebar/fork moment of inertia yy";
    /// Front frame moment of inertia `IHzz` (kg m²).
    IHzz: "kg m^2", "front frame moment of inertia about z", "handlebar/fork moment of inertia zz";
    /// Front frame inertia tensor element `IHxz` (kg m²).
    IHxz: "kg m^2", "front frame inertia tensor element xz", "handlebar/fork product of inertia xz";
    /// Front wheel radius `rF` (m).
    rF: "m", "front wheel radius", "front wheel radius";
    /// Front wheel mass `mF` (kg).
    mF: "kg", "front wheel mass", "front wheel mass";
    /// Front wheel diametral moment of inertia `IFxx` (= IFzz) (kg m²).
    IFxx: "kg m^2",
        "front wheel diametral moment of inertia",
        "front wheel diametral moment of inertia";
    /// Front wheel polar (spin) moment of inertia `IFyy` (kg m²).
    IFyy: "kg m^2", "front wheel polar moment of inertia", "front wheel polar moment of inertia";
}

impl Benchmark {
    /// The index of a parameter symbol in [`Benchmark::NAMES`].
    pub fn index_of(name: &str) -> Option<usize> {
        Self::NAMES.iter().position(|n| *n == name)
    }

    /// The parameter at `index` in [`Benchmark::NAMES`] order, `None` past the end.
    pub fn get(&self, index: usize) -> Option<f64> {
        self.to_array().get(index).copied()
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
