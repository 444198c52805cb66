//! Validity of a design (the README's "Validation", from the JBike6 thesis's "Parameter
//! Limitations").
//!
//! Errors ([`Violation`]): every value finite; wheelbase ≠ 0; each wheel radius ≥ 0, and > 0 unless the
//! wheel's spin inertia is 0; all masses ≥ 0; at least one front mass > 0; some mass above the ground;
//! principal moments of inertia ≥ 0 (for a benchmark body, the smaller in-plane one too); g > 0;
//! det M0 > 0.
//! Warnings ([`Warning`]): principal moments breaking a triangle inequality (I11 + I22 ≥ Izz and the two
//! others, a wheel's polar moment at most twice its diametral one, a benchmark body's Iyy at least the
//! difference of its in-plane principal moments; with a relative tolerance of 1e-12 of the largest
//! moment, so that thin rods and disks pass): measured bodies break them by a few percent, and the
//! equations are formed all the same (issue 10); the total centre of mass ahead of the front contact or
//! behind the rear one (the bike tips over); wheels overlapping (|w| < rR + rF).
//!
//! Violations name the parameter in the description's own terms (`mB`, `rider.I11`), its value and the
//! rule, and, for a bike loaded from a file, the file and line.

pub use super::error::Violation;
use super::inertia::PlanarBody;
use super::jbike6::{Body, FrontBody, FrontPosition, Jbike6, Wheel};
use super::params::{BASKET, FORK, FRAME, FRONT_WHEEL, RACK, REAR_WHEEL, RIDER, jb_name};
pub(crate) use super::warning::num;
use super::warning::{TriangleBound, Warning};
use super::{Benchmark, Bike, Description, numeric};
use crate::doc::Location;
use crate::linear::Matrices;

/// Relative tolerance of the inequalities between moments of inertia.
const INERTIA_RTOL: f64 = 1e-12;

/// Collects violations and, when `collect` is set, warnings.
#[derive(Default)]
struct Checks {
    out: Vec<Violation>,
    warnings: Vec<Warning>,
    collect: bool,
}

impl Checks {
    /// Checks that collect the warnings too.
    fn collecting() -> Checks {
        Checks {
            collect: true,
            ..Checks::default()
        }
    }

    fn warn(&mut self, w: Warning) {
        if self.collect {
            self.warnings.push(w);
        }
    }

    /// A broken triangle inequality: a warning (see [`Warning::Triangle`]).
    fn triangle_warning(
        &mut self,
        param: &'static str,
        value: f64,
        bound: TriangleBound,
        limit: f64,
    ) {
        self.warn(Warning::Triangle {
            param,
            value,
            bound,
            limit,
        });
    }

    fn push(&mut self, param: &str, value: f64, rule: impl Into<String>) {
        self.out.push(Violation {
            param: param.to_string(),
            value,
            rule: rule.into(),
            location: None,
        });
    }

    fn finite(&mut self, param: &str, x: f64) {
        if !x.is_finite() {
            self.push(param, x, "must be a finite number");
        }
    }

    fn wheelbase(&mut self, param: &str, w: f64) {
        if w == 0.0 {
            self.push(param, w, "the wheelbase must not be 0");
        }
    }

    fn gravity(&mut self, param: &str, g: f64) {
        if g.is_nan() || g <= 0.0 {
            self.push(param, g, "g must be > 0");
        }
    }

    fn mass(&mut self, param: &str, m: f64) {
        if m.is_nan() || m < 0.0 {
            self.push(param, m, "masses must be >= 0");
        }
    }

    fn moment(&mut self, param: &str, i: f64) {
        if i.is_nan() || i < 0.0 {
            self.push(param, i, "principal moments of inertia must be >= 0");
        }
    }

    /// Wheel size (radius or diameter) with the wheel's spin inertia.
    fn wheel_size(&mut self, param: &str, what: &str, r: f64, spin: (&str, f64)) {
        if r.is_nan() || r < 0.0 {
            self.push(param, r, format!("a wheel {what} must be >= 0"));
        } else if r == 0.0 && spin.1 != 0.0 {
            self.push(
                param,
                r,
                format!(
                    "a wheel {what} must be > 0 unless its spin inertia `{}` is 0 (it is {})",
                    spin.0,
                    num(spin.1)
                ),
            );
        }
    }

    /// The triangle inequalities on three principal moments (names and values): warnings.
    fn triangle(&mut self, m: [(&'static str, f64); 3]) {
        let tol = INERTIA_RTOL * m.iter().fold(0.0_f64, |a, (_, x)| a.max(x.abs()));
        for i in 0..3 {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let sum = m[j].1 + m[k].1;
            if m[i].1 > sum + tol {
                self.triangle_warning(m[i].0, m[i].1, TriangleBound::Sum(m[j].0, m[k].0), sum);
            }
        }
    }

    /// A wheel: diametral moment twice and the polar one form the principal moments; the triangle
    /// inequality polar <= 2 diametral is a warning.
    fn wheel_inertia(&mut self, diametral: (&'static str, f64), polar: (&'static str, f64)) {
        self.moment(diametral.0, diametral.1);
        self.moment(polar.0, polar.1);
        let tol = INERTIA_RTOL * diametral.1.abs().max(polar.1.abs());
        if polar.1 > 2.0 * diametral.1 + tol {
            self.triangle_warning(
                polar.0,
                polar.1,
                TriangleBound::TwiceDiametral(diametral.0),
                2.0 * diametral.1,
            );
        }
    }

    /// A benchmark body (B or H, or a rider): in-plane Ixx, Izz, Ixz and the out-of-plane Iyy. A
    /// negative principal moment is a violation, a broken triangle inequality a warning.
    pub(crate) fn benchmark_body(
        &mut self,
        n: [&'static str; 4],
        xx: f64,
        yy: f64,
        zz: f64,
        xz: f64,
    ) {
        let [nxx, nyy, nzz, nxz] = n;
        self.moment(nxx, xx);
        self.moment(nyy, yy);
        self.moment(nzz, zz);
        // The in-plane principal moments are (xx + zz ± diff) / 2.
        let diff = ((xx - zz).powi(2) + 4.0 * xz * xz).sqrt();
        let (i1, i2) = (0.5 * (xx + zz + diff), 0.5 * (xx + zz - diff));
        let tol = INERTIA_RTOL * i1.abs().max(yy.abs());
        if xx >= 0.0 && zz >= 0.0 && i2 < -tol {
            self.push(
                nxz,
                xz,
                format!(
                    "principal moments of inertia must be >= 0: the smaller in-plane one, \
                     ({nxx} + {nzz})/2 - sqrt((({nxx} - {nzz})/2)^2 + {nxz}^2) = {}, is negative",
                    num(i2)
                ),
            );
        }
        if yy > xx + zz + tol {
            self.triangle_warning(nyy, yy, TriangleBound::Sum(nxx, nzz), xx + zz);
        }
        if yy < diff - tol {
            self.triangle_warning(
                nyy,
                yy,
                TriangleBound::InPlaneDifference(nxx, nzz, nxz),
                diff,
            );
        }
    }

    /// At least one front mass > 0.
    fn front_mass(&mut self, names: &str, masses: &[f64], what: &str) {
        if !masses.iter().any(|&m| m > 0.0) {
            self.push(
                names,
                masses.iter().sum(),
                format!("at least one front mass ({what}) must be > 0"),
            );
        }
    }

    /// Some mass above the ground: among the bodies with mass > 0, given as (name of the height parameter,
    /// its value, the height it gives, the mass), the highest must be above the ground.
    fn above_ground<'n>(&mut self, bodies: impl IntoIterator<Item = (&'n str, f64, f64, f64)>) {
        let best = bodies.into_iter().filter(|b| b.3 > 0.0).fold(
            None,
            |b: Option<(&str, f64, f64, f64)>, c| match b {
                Some(b) if b.2 >= c.2 => Some(b),
                _ => Some(c),
            },
        );
        if let Some((name, value, height, _)) = best
            && height.is_finite()
            && height <= 0.0
        {
            self.push(
                name,
                value,
                format!(
                    "some mass must be above the ground (a body with mass > 0 at height > 0, or a wheel \
                     with mass > 0 and radius > 0); the highest centre of mass is at height {} m",
                    num(height)
                ),
            );
        }
    }
}

fn check_benchmark(b: &Benchmark, collect: bool) -> Checks {
    let mut c = Checks {
        collect,
        ..Checks::default()
    };
    for (name, x) in Benchmark::NAMES.iter().zip(b.to_array()) {
        c.finite(name, x);
    }
    c.wheelbase("w", b.w);
    c.gravity("g", b.g);
    c.wheel_size("rR", "radius", b.rR, ("IRyy", b.IRyy));
    c.wheel_size("rF", "radius", b.rF, ("IFyy", b.IFyy));
    for (name, m) in [("mR", b.mR), ("mB", b.mB), ("mH", b.mH), ("mF", b.mF)] {
        c.mass(name, m);
    }
    c.front_mass("mH, mF", &[b.mH, b.mF], "mH or mF");
    c.above_ground([
        ("zB", b.zB, -b.zB, b.mB),
        ("zH", b.zH, -b.zH, b.mH),
        ("rR", b.rR, b.rR, b.mR),
        ("rF", b.rF, b.rF, b.mF),
    ]);
    c.wheel_inertia(("IRxx", b.IRxx), ("IRyy", b.IRyy));
    c.wheel_inertia(("IFxx", b.IFxx), ("IFyy", b.IFyy));
    c.benchmark_body(
        ["IBxx", "IByy", "IBzz", "IBxz"],
        b.IBxx,
        b.IByy,
        b.IBzz,
        b.IBxz,
    );
    c.benchmark_body(
        ["IHxx", "IHyy", "IHzz", "IHxz"],
        b.IHxx,
        b.IHyy,
        b.IHzz,
        b.IHxz,
    );
    c
}

fn check_jbike6(j: &Jbike6, collect: bool) -> Checks {
    let mut c = Checks {
        collect,
        ..Checks::default()
    };
    let (fork_xy, basket_xy) = (
        matches!(j.fork.position, FrontPosition::Ground { .. }),
        matches!(j.basket.position, FrontPosition::Ground { .. }),
    );
    let n = |slot: usize| jb_name(slot, fork_xy, basket_xy);
    for (slot, x) in j.slots().into_iter().enumerate() {
        c.finite(n(slot), x);
    }
    c.wheelbase(n(0), j.wheelbase);
    c.gravity(n(3), j.g);
    let wheels: [(usize, &Wheel); 2] = [(REAR_WHEEL, &j.rear_wheel), (FRONT_WHEEL, &j.front_wheel)];
    for &(s, w) in &wheels {
        // Slots: diameter, mass, Ixx, Izz.
        c.wheel_size(n(s), "diameter", w.diameter, (n(s + 3), w.Izz));
        c.mass(n(s + 1), w.mass);
        c.wheel_inertia((n(s + 2), w.Ixx), (n(s + 3), w.Izz));
    }
    // Slots of a body: mass, x (u), y (v), I11, I22, Izz, alpha.
    let body = |c: &mut Checks, s: usize, m: f64, [i11, i22, izz]: [f64; 3]| {
        c.mass(n(s), m);
        c.moment(n(s + 3), i11);
        c.moment(n(s + 4), i22);
        c.moment(n(s + 5), izz);
        c.triangle([(n(s + 3), i11), (n(s + 4), i22), (n(s + 5), izz)]);
    };
    let rear: [(usize, &Body); 3] = [(RIDER, &j.rider), (FRAME, &j.frame), (RACK, &j.rack)];
    for &(s, b) in &rear {
        body(&mut c, s, b.mass, [b.I11, b.I22, b.Izz]);
    }
    let front: [(usize, &FrontBody); 2] = [(FORK, &j.fork), (BASKET, &j.basket)];
    for &(s, b) in &front {
        body(&mut c, s, b.mass, [b.I11, b.I22, b.Izz]);
    }
    c.front_mass(
        "fork.mass, basket.mass, front_wheel.mass",
        &[j.fork.mass, j.basket.mass, j.front_wheel.mass],
        "fork, basket or front wheel",
    );
    let height_param = |s: usize, b: &FrontBody| match b.position {
        FrontPosition::SteerAxis { v, .. } => (n(s + 2), v),
        FrontPosition::Ground { y, .. } => (n(s + 2), y),
    };
    let wheel_heights = wheels.map(|(s, w)| (n(s), w.diameter, w.diameter / 2.0, w.mass));
    let rear_heights = rear.map(|(s, b)| (n(s + 2), b.y, b.y, b.mass));
    let front_heights = front.map(|(s, b)| {
        let (name, value) = height_param(s, b);
        (name, value, j.front_xy(b).1, b.mass)
    });
    c.above_ground(
        wheel_heights
            .into_iter()
            .chain(rear_heights)
            .chain(front_heights),
    );
    c
}

/// The rules of a description in its own terms, all but det M0 > 0; the triangle inequalities'
/// warnings too when `collect`.
fn check_description(d: &Description, collect: bool) -> Checks {
    match d {
        Description::Benchmark(b) => check_benchmark(b, collect),
        Description::Jbike6(j) => check_jbike6(j, collect),
    }
}

/// The rules of a lone body such as a rider (names in the order of [`PlanarBody::to_array`]): the
/// violations (without locations) and the warnings.
pub(crate) fn check_body(n: &[&'static str; 7], b: &PlanarBody) -> (Vec<Violation>, Vec<Warning>) {
    let mut c = Checks::collecting();
    for (name, x) in n.iter().zip(b.to_array()) {
        c.finite(name, x);
    }
    c.mass(n[0], b.m);
    c.benchmark_body([n[3], n[5], n[6], n[4]], b.ixx, b.iyy, b.izz, b.ixz);
    (c.out, c.warnings)
}

/// Whether det M0 breaks the rule det M0 > 0.
fn bad_det(det: f64) -> bool {
    det.is_nan() || det <= 0.0
}

/// det M0 > 0 and equations that double precision holds, checked once the other rules hold: the
/// matrices and the characteristic polynomial finite, det M0 not cancelled to rounding; the
/// parameters responsible named ([`numeric::culprits`]).
fn check_mass_matrix(c: &mut Checks, b: &Benchmark) {
    if !c.out.is_empty() {
        return;
    }
    let listed = |v: &[(&str, f64)]| {
        let names: Vec<&str> = v.iter().map(|p| p.0).collect();
        let values: Vec<String> = v
            .iter()
            .map(|p| format!("{} = {}", p.0, num(p.1)))
            .collect();
        (names.join(", "), values.join(", "))
    };
    let overflows = |b: &Benchmark| !numeric::equations_finite(&Matrices::from_benchmark(b));
    if overflows(b) {
        let who = numeric::culprits(b, overflows);
        let (names, values) = listed(&who);
        c.push(
            &names,
            who[0].1,
            format!(
                "the equations overflow double precision (the matrices or the characteristic \
                 polynomial are not finite numbers): {values} too large (benchmark parameters)"
            ),
        );
        return;
    }
    let m = Matrices::from_benchmark(b);
    if numeric::det_cancels(&m) {
        let who = numeric::culprits(b, |b| numeric::det_cancels(&Matrices::from_benchmark(b)));
        let (names, values) = listed(&who);
        c.push(
            &names,
            who[0].1,
            format!(
                "det M0 = {} is zero to rounding (its two products cancel): the mass matrix cannot be \
                 formed in double precision with {values} (benchmark parameters)",
                num(m.det_m0())
            ),
        );
        return;
    }
    let det = m.det_m0();
    if bad_det(det) {
        c.push(
            "det M0",
            det,
            "the mass matrix M0 must be positive definite: det M0 must be > 0",
        );
    }
}

/// The warnings for benchmark parameters (see [`Warning`]): the broken triangle inequalities, in
/// parameter order, then the bike tipping over and the wheels overlapping; no validity check.
pub fn warnings(b: &Benchmark) -> Vec<Warning> {
    let mut out = check_benchmark(b, true).warnings;
    out.extend(layout_warnings(b));
    out
}

/// The warnings on where the masses and wheels are: tipping over, overlapping wheels.
fn layout_warnings(b: &Benchmark) -> Vec<Warning> {
    let mut out = Vec::new();
    let m_t = b.mR + b.mB + b.mH + b.mF;
    if m_t > 0.0 {
        let x_t = (b.mB * b.xB + b.mH * b.xH + b.mF * b.w) / m_t;
        let (lo, hi) = if b.w >= 0.0 { (0.0, b.w) } else { (b.w, 0.0) };
        if x_t < lo || x_t > hi {
            out.push(Warning::TipsOver { x_t, w: b.w });
        }
    }
    if b.w.abs() < b.rR + b.rF {
        out.push(Warning::WheelsOverlap {
            w: b.w,
            radii: b.rR + b.rF,
        });
    }
    out
}

/// Check benchmark parameters against every rule (see the module documentation).
///
/// Returns the warnings when the design is valid, and every violation (with no location, the names being
/// benchmark symbols) otherwise. Cheap enough to call per design in a sweep.
pub fn validate_benchmark(b: &Benchmark) -> Result<Vec<Warning>, Vec<Violation>> {
    let mut c = check_benchmark(b, true);
    check_mass_matrix(&mut c, b);
    if c.out.is_empty() {
        c.warnings.extend(layout_warnings(b));
        Ok(c.warnings)
    } else {
        Err(c.out)
    }
}

impl Benchmark {
    /// Check the parameters against the rules of the README's "Validation" (see
    /// [`validate_benchmark`]): the warnings when valid, every violation otherwise.
    pub fn validate(&self) -> Result<Vec<Warning>, Vec<Violation>> {
        validate_benchmark(self)
    }
}

impl Bike {
    /// The file and line of parameter `name` (in the description's own names), when the bike was
    /// loaded from a file that gives it on a line and it was not set since: where a warning about it
    /// points.
    pub fn location_of(&self, name: &str) -> Option<Location> {
        let origin = self.origin.as_ref()?;
        let slot = self.description.slot_of(name)?;
        if self.is_modified(slot) {
            return None;
        }
        let line = origin.lines.get(slot).copied().flatten()?;
        Some(Location::new(origin.path.clone(), Some(line)))
    }

    /// Whether the bike breaks no validity rule: the same answer as `self.validate().is_ok()` where the
    /// characteristic polynomial of `m` is finite (the caller builds it next and checks
    /// [`crate::charpoly::CharPoly::is_finite`]; an overflowing one is invalid too), but
    /// without building messages or warnings, so it allocates nothing for a valid bike (the hot path of
    /// a sweep). `m` must be the matrices of this bike (`Matrices::from_benchmark(&self.benchmark())`),
    /// which the caller has computed anyway; they give det M0.
    pub fn is_valid_with(&self, m: &Matrices) -> bool {
        check_description(&self.description, false).out.is_empty()
            && !bad_det(m.det_m0())
            && !numeric::det_cancels(m)
    }

    /// Check the bike against every rule (see the module documentation), in the terms of its own
    /// description: the warnings when valid, every violation otherwise.
    ///
    /// Violations of a bike loaded from a file carry the file and the line of the parameter, unless the
    /// parameter was set since ([`Bike::set_param`]).
    pub fn validate(&self) -> Result<Vec<Warning>, Vec<Violation>> {
        let b = self.benchmark();
        let mut c = check_description(&self.description, true);
        check_mass_matrix(&mut c, &b);
        if c.out.is_empty() {
            c.warnings.extend(layout_warnings(&b));
            return Ok(c.warnings);
        }
        if let Some(origin) = &self.origin {
            for v in &mut c.out {
                let first = v.param.split(", ").next().unwrap_or("");
                v.location = match self.description.slot_of(first) {
                    Some(s) if self.is_modified(s) => None,
                    Some(s) => Some(Location::new(
                        origin.path.clone(),
                        origin.lines.get(s).copied().flatten(),
                    )),
                    None if self.any_modified() => None,
                    None => Some(Location::new(origin.path.clone(), None)),
                };
            }
        }
        Err(c.out)
    }
}
