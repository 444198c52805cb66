//! Derived quantities of one design: numbers that follow from the benchmark parameters
//! ([`Benchmark`]) alone, for study constraints and objectives (`front_offset > 0`).
//!
//! Geometry in the benchmark's axes: x forward from the rear contact point, z down, so a height is
//! −z. The rear wheel's centre is at (0, −rR), the front wheel's at (w, −rF); the steer axis meets
//! the ground at x = w + c and is tilted back by `lam` from the vertical, so its upward direction is
//! (−sin lam, −cos lam) and the unit normal that points ahead of it is (cos lam, −sin lam).
//!
//! The table below ([`QUANTITIES`], declared once by `derived_quantities!`) gives each quantity's
//! name, unit, description and formula; [`NAMES`], [`index_of`], [`named`], [`lookup`] (with the
//! closest name when one is misspelt) and [`values`] follow from it. Every formula is plain IEEE
//! arithmetic: a design that breaks a validity rule (zero wheelbase, zero total mass) gives ±∞ or
//! NaN where it divides by zero, never a panic.

use crate::benchmark::Benchmark;

/// One derived quantity: a row of [`QUANTITIES`].
#[derive(Debug, Clone, Copy)]
pub struct Quantity {
    /// Its name, as studies write it (`front_offset`).
    pub name: &'static str,
    /// Its SI unit (`m`; `1` for a ratio; `deg` only for the `_deg` name).
    pub unit: &'static str,
    /// What it is, in one line (the README's table says the same).
    pub description: &'static str,
    value: fn(&Benchmark) -> f64,
}

impl PartialEq for Quantity {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl Eq for Quantity {}

impl Quantity {
    /// Its value for a design.
    #[inline]
    pub fn value(&self, b: &Benchmark) -> f64 {
        (self.value)(b)
    }

    /// Its place in [`QUANTITIES`] and [`NAMES`].
    pub fn index(&self) -> usize {
        index_of(self.name).unwrap_or(usize::MAX)
    }
}

/// A name that is no derived quantity.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown derived quantity `{name}`{}", .suggestion.map(|s| format!("; did you mean `{s}`?")).unwrap_or_default())]
pub struct UnknownQuantity {
    /// The name asked for.
    pub name: String,
    /// The closest derived quantity's name, when it is a plausible misspelling.
    pub suggestion: Option<&'static str>,
}

/// Declares [`QUANTITIES`] and [`NAMES`]: one row per quantity,
/// `name: "unit", "description", |b| formula;`, in table order.
macro_rules! derived_quantities {
    ($($name:ident: $unit:literal, $description:literal, |$b:ident| $value:expr;)*) => {
        /// Every derived quantity, in table order.
        pub const QUANTITIES: &[Quantity] = &[$(Quantity {
            name: stringify!($name),
            unit: $unit,
            description: $description,
            value: |$b: &Benchmark| $value,
        }),*];

        /// The number of derived quantities.
        pub const COUNT: usize = [$(stringify!($name)),*].len();

        /// The names of the derived quantities, in [`QUANTITIES`] order.
        pub const NAMES: [&str; COUNT] = [$(stringify!($name)),*];
    };
}

derived_quantities! {
    head_angle: "rad", "the head angle, π/2 − lam", |b| std::f64::consts::FRAC_PI_2 - b.lam;
    head_angle_deg: "deg", "the head angle in degrees", |b| (std::f64::consts::FRAC_PI_2 - b.lam).to_degrees();
    trail: "m", "the trail, c", |b| b.c;
    total_mass: "kg", "mR + mB + mH + mF", |b| total_mass(b);
    total_com_x: "m", "the whole bicycle's centre of mass, forward of the rear contact", |b| total_com(b).0;
    total_com_height: "m", "the whole bicycle's centre of mass, above the ground", |b| total_com(b).1;
    front_offset: "m",
        "H's centre of mass from the steer axis, perpendicular to it, positive ahead: (xH − w − c) cos lam − zH sin lam",
        |b| offset(b, b.xH, b.zH);
    front_assembly_offset: "m",
        "the same for the centre of mass of H and F together (F at x = w, z = −rF)",
        |b| front_assembly_offset(b);
    front_mass_fraction: "1", "(mH + mF) / total_mass", |b| (b.mH + b.mF) / total_mass(b);
    front_load_fraction: "1", "total_com_x / w: the static share of the weight on the front wheel", |b| total_com(b).0 / b.w;
    spin_momentum: "kg m",
        "IRyy/rR + IFyy/rF: the wheels' spin angular momentum per unit speed (a wheel with IRyy = 0 adds 0)",
        |b| spin(b.IRyy, b.rR) + spin(b.IFyy, b.rF);
    R_height: "m", "the rear wheel's centre of mass height, rR", |b| b.rR;
    B_height: "m", "the rear body's centre of mass height, −zB", |b| -b.zB;
    H_height: "m", "the front frame's centre of mass height, −zH", |b| -b.zH;
    F_height: "m", "the front wheel's centre of mass height, rF", |b| b.rF;
    steer_gravity_stiffness: "kg m",
        "K0δδ, the gravitational steer stiffness per g (Meijaard et al. 2007, Appendix A: −S_A sin lam, S_A = (mH + mF) front_assembly_offset + (c cos lam / w) total_mass total_com_x): negative when gravity turns the steer into a lean",
        |b| crate::linear::Matrices::from_benchmark(b).K0[1][1];
}

/// mR + mB + mH + mF.
fn total_mass(b: &Benchmark) -> f64 {
    b.mR + b.mB + b.mH + b.mF
}

/// The whole bicycle's centre of mass: (forward, height); NaN for a massless bicycle.
fn total_com(b: &Benchmark) -> (f64, f64) {
    let m = total_mass(b);
    let x = b.mB * b.xB + b.mH * b.xH + b.mF * b.w;
    let h = b.mR * b.rR - b.mB * b.zB - b.mH * b.zH + b.mF * b.rF;
    (x / m, h / m)
}

/// The signed distance of a point (x, z) from the steer axis, perpendicular to it, positive ahead.
fn offset(b: &Benchmark, x: f64, z: f64) -> f64 {
    let (s, c) = b.lam.sin_cos();
    (x - b.w - b.c) * c - z * s
}

/// [`offset`] of the centre of mass of H and F; NaN when both are massless.
fn front_assembly_offset(b: &Benchmark) -> f64 {
    let m = b.mH + b.mF;
    let x = (b.mH * b.xH + b.mF * b.w) / m;
    let z = (b.mH * b.zH - b.mF * b.rF) / m;
    offset(b, x, z)
}

/// A wheel's spin angular momentum per unit speed, Iyy / r. A wheel without spin inertia
/// (Iyy = 0) adds 0 whatever its radius (skates: r = 0 too). A zero radius with Iyy ≠ 0 (a
/// validity error: the wheel would spin infinitely fast) gives ±∞ with the sign of Iyy, the limit
/// as r → 0+; NaN stays NaN.
fn spin(iyy: f64, r: f64) -> f64 {
    if iyy == 0.0 { 0.0 } else { iyy / r }
}

/// The index of a quantity in [`QUANTITIES`] and [`NAMES`].
pub fn index_of(name: &str) -> Option<usize> {
    NAMES.iter().position(|n| *n == name)
}

/// The quantity of this name.
pub fn named(name: &str) -> Option<&'static Quantity> {
    QUANTITIES.iter().find(|q| q.name == name)
}

/// The derived quantity closest to a misspelt name, by [`crate::doc::closest`].
pub fn closest(name: &str) -> Option<&'static str> {
    crate::doc::closest(name, NAMES)
}

/// The quantity of this name, or an error with the closest name.
pub fn lookup(name: &str) -> Result<&'static Quantity, UnknownQuantity> {
    named(name).ok_or_else(|| UnknownQuantity {
        name: name.to_string(),
        suggestion: closest(name),
    })
}

/// The value of the quantity of this name for a design.
pub fn value(name: &str, b: &Benchmark) -> Result<f64, UnknownQuantity> {
    lookup(name).map(|q| q.value(b))
}

/// Every quantity's value for a design, in [`NAMES`] order. Allocates nothing.
pub fn values(b: &Benchmark) -> [f64; COUNT] {
    std::array::from_fn(|i| QUANTITIES[i].value(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_follow_the_table() {
        for (i, q) in QUANTITIES.iter().enumerate() {
            assert_eq!(NAMES[i], q.name);
            assert_eq!(q.index(), i);
            assert_eq!(index_of(q.name), Some(i));
            assert!(!q.description.is_empty() && !q.unit.is_empty());
        }
        assert_eq!(COUNT, QUANTITIES.len());
    }

    #[test]
    fn lookup_suggests_the_closest_name() {
        let e = lookup("front_ofset").unwrap_err();
        assert_eq!(e.suggestion, Some("front_offset"));
        assert_eq!(
            e.to_string(),
            "unknown derived quantity `front_ofset`; did you mean `front_offset`?"
        );
        let e = lookup("zzzzzzzzzzzz").unwrap_err();
        assert_eq!(e.suggestion, None);
        assert_eq!(e.to_string(), "unknown derived quantity `zzzzzzzzzzzz`");
        assert_eq!(lookup("trail").unwrap().name, "trail");
    }

    #[test]
    fn the_benchmark_front_offset_is_about_26_mm() {
        let b = Benchmark::meijaard2007();
        let v = value("front_offset", &b).unwrap();
        assert!((v - 0.0261).abs() < 5e-5, "{v}");
    }

    #[test]
    fn skates_and_degenerate_wheels() {
        let mut b = Benchmark::meijaard2007();
        (b.rR, b.IRyy, b.rF, b.IFyy) = (0.0, 0.0, 0.0, 0.0);
        assert_eq!(value("spin_momentum", &b).unwrap(), 0.0);
        b.IFyy = 0.28;
        assert_eq!(value("spin_momentum", &b).unwrap(), f64::INFINITY);
        b.IFyy = 0.0;
        b.rF = 0.35;
        assert_eq!(value("spin_momentum", &b).unwrap(), 0.0);
        // A massless bicycle, a zero wheelbase: NaN and ∞, no panic.
        let mut b = Benchmark::meijaard2007();
        (b.mR, b.mB, b.mH, b.mF, b.w) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let v = values(&b);
        assert!(v[index_of("total_com_x").unwrap()].is_nan());
        assert!(v[index_of("front_assembly_offset").unwrap()].is_nan());
        assert_eq!(v[index_of("total_mass").unwrap()], 0.0);
    }
}
