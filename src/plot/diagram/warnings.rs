//! The implausible inputs the bike diagram names in red under its title: a centre of mass under the
//! ground, a body ahead of the front wheel or behind the rear one, inertias that break the triangle
//! inequality, the total centre of mass outside the wheelbase.

use super::super::style;

/// A body's mass and inertia as the bike gives them.
#[allow(non_snake_case)]
pub(super) struct BodyMass {
    pub(super) m: f64,
    /// Centre of mass (m).
    pub(super) at: (f64, f64),
    pub(super) I11: f64,
    pub(super) I22: f64,
    pub(super) Izz: f64,
    pub(super) alpha: f64,
}

/// What is implausible about the body `name` of mass and inertia `r`, for wheels whose outer edges are
/// at x = `front_edge` and `rear_edge` (m); empty for a plausible body.
pub(super) fn of_body(
    name: &str,
    r: &BodyMass,
    (front_edge, rear_edge): (f64, f64),
) -> Vec<String> {
    let mut out = Vec::new();
    let (x, y) = r.at;
    if y < 0.0 {
        out.push(format!(
            "{name}: centre of mass under the ground (y = {} m)",
            style::sig4(y)
        ));
    }
    if x > front_edge {
        out.push(format!(
            "{name}: centre of mass ahead of the front wheel (x = {} m)",
            style::sig4(x)
        ));
    } else if x < rear_edge {
        out.push(format!(
            "{name}: centre of mass behind the rear wheel (x = {} m)",
            style::sig4(x)
        ));
    }
    let tol = 1e-9 * (r.I11.abs() + r.I22.abs() + r.Izz.abs());
    if r.I11 + r.I22 < r.Izz - tol || r.I22 + r.Izz < r.I11 - tol || r.Izz + r.I11 < r.I22 - tol {
        out.push(format!(
            "{name}: inertias break the triangle inequality (an arm drawn as 0)"
        ));
    }
    out
}

/// The warning on the total centre of mass `com` (position, mass) of a bike of wheelbase `w` (m),
/// when it lies outside the wheelbase.
pub(super) fn of_total(com: Option<((f64, f64), f64)>, w: f64) -> Option<String> {
    let ((x, _), _) = com?;
    let (lo, hi) = if w >= 0.0 { (0.0, w) } else { (w, 0.0) };
    (x < lo || x > hi).then(|| {
        format!(
            "the total centre of mass (x = {} m) is outside the wheelbase: the bike tips over",
            style::sig4(x)
        )
    })
}
