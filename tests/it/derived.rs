//! The derived quantities (`whipple::derived`) of the shipped bikes against hand computations: the
//! benchmark bicycle's exact values, and for both bikes formulas written independently of the
//! library's (the offsets by projection onto the steer axis's direction vector, the centre of mass
//! as a sum over a list of bodies). Also the README's table of them.

use std::f64::consts::PI;

use whipple::bike::{Benchmark, Bike};
use whipple::derived::{self, NAMES, QUANTITIES};

use crate::support::root;

fn load(file: &str) -> Benchmark {
    Bike::load(root().join("bikes").join(file))
        .unwrap()
        .benchmark()
}

/// Points in (forward, up) coordinates.
type Point = (f64, f64);

/// The signed perpendicular distance of `p` from the steer axis, positive ahead of it: `p` minus
/// its projection onto the axis (through the ground point (w + c, 0), direction (−sin λ, cos λ)
/// upwards), its length signed by the side the remainder points to.
fn offset_by_projection(b: &Benchmark, p: Point) -> f64 {
    let ground = (b.w + b.c, 0.0);
    let up = (-b.lam.sin(), b.lam.cos());
    let d = (p.0 - ground.0, p.1 - ground.1);
    let along = d.0 * up.0 + d.1 * up.1;
    let rest = (d.0 - along * up.0, d.1 - along * up.1);
    let length = rest.0.hypot(rest.1);
    // Ahead of the axis: the remainder points forward (its cross product with `up` is negative).
    let cross = up.0 * rest.1 - up.1 * rest.0;
    if cross < 0.0 { length } else { -length }
}

/// The bodies as (mass, forward, up).
fn bodies(b: &Benchmark) -> [(f64, f64, f64); 4] {
    [
        (b.mR, 0.0, b.rR),
        (b.mB, b.xB, -b.zB),
        (b.mH, b.xH, -b.zH),
        (b.mF, b.w, b.rF),
    ]
}

/// The centre of mass of some bodies: (mass, forward, up).
fn centre(list: &[(f64, f64, f64)]) -> (f64, f64, f64) {
    let m: f64 = list.iter().map(|b| b.0).sum();
    let x: f64 = list.iter().map(|b| b.0 * b.1).sum();
    let h: f64 = list.iter().map(|b| b.0 * b.2).sum();
    (m, x / m, h / m)
}

/// Every quantity by an independent formula, in the order `want` lists it.
fn by_hand(b: &Benchmark) -> Vec<(&'static str, f64)> {
    let all = bodies(b);
    let (m, x, h) = centre(&all);
    let (mf, fx, fh) = centre(&all[2..]);
    vec![
        ("head_angle", PI / 2.0 - b.lam),
        ("head_angle_deg", 90.0 - b.lam * 180.0 / PI),
        ("trail", b.c),
        ("total_mass", m),
        ("total_com_x", x),
        ("total_com_height", h),
        ("front_offset", offset_by_projection(b, (b.xH, -b.zH))),
        ("front_assembly_offset", offset_by_projection(b, (fx, fh))),
        ("front_mass_fraction", mf / m),
        ("front_load_fraction", x / b.w),
        ("spin_momentum", b.IRyy / b.rR + b.IFyy / b.rF),
        ("R_height", b.rR),
        ("B_height", -b.zB),
        ("H_height", -b.zH),
        ("F_height", b.rF),
        // Meijaard et al. (2007), Appendix A: K0δδ = −S_A sin λ with S_A = m_A u_A + μ m_T x_T,
        // μ = (c/w) cos λ.
        (
            "steer_gravity_stiffness",
            -(mf * offset_by_projection(b, (fx, fh)) + b.c / b.w * b.lam.cos() * m * x)
                * b.lam.sin(),
        ),
    ]
}

#[track_caller]
fn check(b: &Benchmark, want: &[(&str, f64)], tol: f64, what: &str) {
    let values = derived::values(b);
    for &(name, v) in want {
        let q = derived::lookup(name).unwrap();
        let got = q.value(b);
        assert_eq!(
            got,
            values[q.index()],
            "{what}: values() and value() of {name}"
        );
        assert_eq!(got, derived::value(name, b).unwrap());
        assert!(
            (got - v).abs() <= tol * v.abs().max(1.0),
            "{what}: {name} = {got}, by hand {v} (diff {:e})",
            got - v
        );
    }
}

#[test]
fn every_quantity_is_checked_by_hand() {
    let b = load("benchmark.toml");
    let hand: Vec<&str> = by_hand(&b).iter().map(|p| p.0).collect();
    assert_eq!(hand, NAMES, "by_hand covers every quantity, in table order");
}

#[test]
fn the_benchmark_bicycle_by_hand() {
    let b = load("benchmark.toml");
    assert_eq!(b, Benchmark::meijaard2007());
    // Exact values from Table 1, worked on paper:
    // mass 2 + 85 + 4 + 3 = 94 kg; x = (85·0.3 + 4·0.9 + 3·1.02)/94 = 32.16/94;
    // height = (2·0.3 + 85·0.9 + 4·0.7 + 3·0.35)/94 = 80.95/94;
    // front offset = −0.2 cos 18° + 0.7 sin 18° = 0.0261006 m;
    // H+F at x = (3.6 + 3.06)/7, z = (−2.8 − 1.05)/7 = −0.55: offset 0.0286595 m;
    // spin = 0.12/0.3 + 0.28/0.35 = 0.4 + 0.8 = 1.2 kg m.
    let (s, c) = (PI / 10.0).sin_cos();
    let exact = [
        ("head_angle", 2.0 * PI / 5.0),
        ("head_angle_deg", 72.0),
        ("trail", 0.08),
        ("total_mass", 94.0),
        ("total_com_x", 32.16 / 94.0),
        ("total_com_height", 80.95 / 94.0),
        ("front_offset", -0.2 * c + 0.7 * s),
        ("front_assembly_offset", (6.66 / 7.0 - 1.1) * c + 0.55 * s),
        ("front_mass_fraction", 7.0 / 94.0),
        ("front_load_fraction", 32.16 / 94.0 / 1.02),
        ("spin_momentum", 1.2),
        ("R_height", 0.3),
        ("B_height", 0.9),
        ("H_height", 0.7),
        ("F_height", 0.35),
        // tests/data/reference/benchmark.toml (Meijaard et al. 2007, eq. 17): K0δδ.
        ("steer_gravity_stiffness", -0.803_294_884_586_176_9),
    ];
    check(&b, &exact, 1e-14, "benchmark, exact");
    check(&b, &by_hand(&b), 1e-14, "benchmark, independent formulas");
    // The numbers as printed to a few digits, so a wrong sign or axis cannot hide.
    check(
        &b,
        &[
            ("front_offset", 0.026100592803),
            ("front_assembly_offset", 0.028659521628),
            ("total_com_height", 0.861170212766),
            ("front_load_fraction", 0.335419274093),
        ],
        1e-11,
        "benchmark, digits",
    );
}

#[test]
fn the_schwinn_crown_by_hand() {
    let b = load("schwinn-crown-benchmark.toml");
    check(
        &b,
        &by_hand(&b),
        1e-13,
        "Schwinn Crown, independent formulas",
    );
    // In bikes/schwinn-crown.toml the front frame H is a fork (1.5 kg at u = 0, on the steer axis)
    // and a basket (1.5 kg at u = 0.15 m, u measured perpendicular to the axis, forward), so H's
    // centre of mass is u = 0.075 m ahead of the axis; the head angle is given as 70.977782°.
    check(
        &b,
        &[
            ("front_offset", 0.075),
            ("head_angle_deg", 70.977782),
            ("total_mass", 84.5 + 3.0 + 2.0 * 1.818182),
            ("spin_momentum", 2.0 * 0.171026 / 0.3429),
            ("front_assembly_offset", 0.056419845431),
            ("total_com_x", 0.320448150908),
            ("total_com_height", 1.122244028339),
        ],
        1e-10,
        "Schwinn Crown, digits",
    );
}

#[test]
fn the_readme_lists_every_derived_quantity() {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let start = text
        .find("### Derived quantities")
        .expect("README has `### Derived quantities`");
    let rows: Vec<(String, String)> = text[start..]
        .lines()
        .skip_while(|l| !l.starts_with("| name |"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            let cells: Vec<&str> = l.trim_matches('|').split('|').map(str::trim).collect();
            (cells[0].trim_matches('`').to_string(), cells[1].to_string())
        })
        .collect();
    let listed: Vec<&str> = rows.iter().map(|r| r.0.as_str()).collect();
    assert_eq!(
        listed, NAMES,
        "the README's derived quantities, in table order"
    );
    for (q, (_, unit)) in QUANTITIES.iter().zip(&rows) {
        assert_eq!(unit, q.unit, "unit of `{}` in the README", q.name);
    }
}
