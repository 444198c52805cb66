//! Property tests of the engine against an independent eigenvalue computation.
//!
//! Random valid bicycles are drawn around real ones (see [`bike`]) and the engine's exact answers
//! (stable speed intervals, weave and capsize speeds, double-root speeds, eigenvalues and eigenvectors)
//! are compared with what the 4×4 state matrix
//!
//!     A(v) = [[0, I], [−M0⁻¹ (g K0 + v² K2), −M0⁻¹ v C1]]
//!
//! says, its eigenvalues computed by nalgebra's real Schur decomposition ([`crate::schur`]). That
//! computation shares nothing with the engine beyond the matrices M0, C1, K0, K2 (which
//! `tests/it/benchmark.rs` checks against the published values): no characteristic polynomial, no
//! Routh–Hurwitz conditions, no closed-form quartic.
//!
//! A design on which the capped Schur decomposition fails is skipped (`prop_assume!`), never counted
//! as a pass or a failure.
//!
//! The case counts keep this file near 40 s of CPU in a debug build. For a soak, raise them and run
//! `cargo test --release --test it properties` (the Schur scan is about 100 times faster there): these
//! properties have passed with 400 000, 30 000 and 600 000 cases.

use crate::schur::schur;
use crate::support::{num, reference};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use std::f64::consts::PI;
use whipple::bike::Benchmark;
use whipple::eigen::{self, C64};
use whipple::linear::Matrices;
use whipple::stability::{self, CharPoly, EndKind, Interval};

// ---------------------------------------------------------------------------------------------------
// The independent eigenvalue computation.
// ---------------------------------------------------------------------------------------------------

/// The largest real part of the Schur eigenvalues at `v` and a noise level for it.
///
/// The noise level is what backward-stable rounding allows for a well-conditioned eigenvalue,
/// a generous 1e4 ulps of ‖A‖: below it the sign of the largest real part means nothing.
fn schur_max_re(m: &Matrices, v: f64) -> Result<(f64, f64), TestCaseError> {
    let Some((e, norm)) = schur(m, v) else {
        return Err(TestCaseError::reject("capped Schur decomposition failed"));
    };
    let max = e.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    Ok((max, 1e4 * f64::EPSILON * (1.0 + norm)))
}

/// The number of real Schur eigenvalues at `v`, or None where the count is ambiguous: where two
/// eigenvalues lie within 1e-5 (relative) of each other the Schur form may show a near-double pair
/// either as two close reals or as a complex pair with a tiny imaginary part.
fn schur_real_count(m: &Matrices, v: f64) -> Result<Option<usize>, TestCaseError> {
    let Some((e, _)) = schur(m, v) else {
        return Err(TestCaseError::reject("capped Schur decomposition failed"));
    };
    Ok(real_count(&e))
}

/// The number of real values among `e`, or None where two lie within 1e-5 (relative) of each other.
fn real_count(e: &[C64; 4]) -> Option<usize> {
    let scale = 1.0 + e.iter().map(|z| z.norm()).fold(0.0, f64::max);
    (min_pair_distance(e) >= 1e-5 * scale)
        .then(|| e.iter().filter(|z| z.im.abs() <= 1e-12 * scale).count())
}

/// The smallest distance between two of the four values.
fn min_pair_distance(e: &[C64; 4]) -> f64 {
    let mut d = f64::INFINITY;
    for i in 0..4 {
        for j in i + 1..4 {
            d = d.min((e[i] - e[j]).norm());
        }
    }
    d
}

// ---------------------------------------------------------------------------------------------------
// The generator.
// ---------------------------------------------------------------------------------------------------

/// An in-plane inertia tensor (Ixx, Iyy, Izz, Ixz) about a body's centre of mass: principal moments
/// I1 and I3 in [lo, hi] along axes turned by an angle in the xz plane, and I2 (about y) drawn between
/// |I1 − I3| and I1 + I3, so the tensor is positive definite and obeys the triangle inequalities.
fn planar_inertia(lo: f64, hi: f64) -> impl Strategy<Value = (f64, f64, f64, f64)> {
    (lo..hi, lo..hi, 0.0..1.0f64, -PI / 2.0..PI / 2.0).prop_map(|(i1, i3, t, alpha)| {
        let d = (i1 - i3).abs();
        let i2 = d + t * (i1 + i3 - d);
        let (s, c) = alpha.sin_cos();
        (
            i1 * c * c + i3 * s * s,
            i2,
            i1 * s * s + i3 * c * c,
            (i1 - i3) * s * c,
        )
    })
}

/// A wheel (radius, mass, Ixx = Izz, Iyy): usually a real wheel (Iyy between 0.3 and 1 times m r²,
/// Ixx between Iyy/2 and 0.8 Iyy, which keeps Iyy ≤ Ixx + Izz), sometimes massless (m = I = 0), and
/// sometimes with zero spin inertia but some diametral inertia (no gyroscopic effect).
fn wheel() -> impl Strategy<Value = (f64, f64, f64, f64)> {
    (
        0.15..0.45f64,
        0.5..6.0f64,
        0.3..1.0f64,
        0.5..0.8f64,
        0..10u8,
    )
        .prop_map(|(r, m, k, ratio, kind)| {
            let iyy = k * m * r * r;
            match kind {
                0 => (r, 0.0, 0.0, 0.0),
                1 => (r, m, ratio * 0.5 * m * r * r, 0.0),
                _ => (r, m, ratio * iyy, iyy),
            }
        })
}

/// A valid bicycle around real ones: wheelbase 0.5–1.6 m, trail −0.1–0.2 m, steer axis tilt −0.2 (steep,
/// leaning back) to 0.8 rad (slack), wheels as [`wheel`], a rear body of 20–120 kg with its centre of mass
/// between 10 and 70 % of the wheelbase and 0.4–1.3 m up, a front frame of 0.5–8 kg near the front axle,
/// and g within 0.03 m/s² of 9.81. Inertias as [`planar_inertia`].
#[allow(non_snake_case)]
pub(crate) fn bike() -> impl Strategy<Value = Benchmark> {
    let frame = (0.5..1.6f64, -0.1..0.2f64, -0.2..0.8f64, 9.78..9.84f64);
    let rear = (
        wheel(),
        0.1..0.7f64,
        -1.3..-0.4f64,
        20.0..120.0f64,
        planar_inertia(0.5, 12.0),
    );
    let front = (
        wheel(),
        -0.35..0.05f64,
        -1.1..-0.3f64,
        0.5..8.0f64,
        planar_inertia(0.003, 0.25),
    );
    (frame, rear, front).prop_map(|((w, c, lam, g), rear, front)| {
        let ((rR, mR, IRxx, IRyy), xb, zB, mB, (IBxx, IByy, IBzz, IBxz)) = rear;
        let ((rF, mF, IFxx, IFyy), dxh, zH, mH, (IHxx, IHyy, IHzz, IHxz)) = front;
        Benchmark {
            w,
            c,
            lam,
            g,
            rR,
            mR,
            IRxx,
            IRyy,
            xB: xb * w,
            zB,
            mB,
            IBxx,
            IByy,
            IBzz,
            IBxz,
            xH: w + dxh,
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
    })
}

/// A speed range: mostly [0, 10] and [−10, 10], sometimes all negative, sometimes random.
fn speed_range() -> impl Strategy<Value = (f64, f64)> {
    prop_oneof![
        3 => Just((0.0, 10.0)),
        2 => Just((-10.0, 10.0)),
        1 => Just((-10.0, 0.0)),
        2 => (-10.0..6.0f64, 1.0..10.0f64).prop_map(|(lo, len)| (lo, lo + len)),
    ]
}

/// The matrices and characteristic polynomial of `b`, rejecting the few draws with det M0 ≤ 0
/// (invalid designs, which the engine refuses).
fn prepare(b: &Benchmark) -> Result<(Matrices, CharPoly), TestCaseError> {
    let m = Matrices::from_benchmark(b);
    prop_assume!(m.det_m0() > 0.0, "det M0 = {} ≤ 0", m.det_m0());
    let cp = CharPoly::new(&m);
    Ok((m, cp))
}

// ---------------------------------------------------------------------------------------------------
// (a), (b), and the completeness half of (e): the exact lists against a fine scan.
// ---------------------------------------------------------------------------------------------------

/// The ends of `iv` that are not range ends, each with whether the stable side is above it.
fn stability_ends(iv: &[Interval]) -> Vec<(f64, bool)> {
    let mut ends = Vec::new();
    for i in iv {
        if i.from_kind != EndKind::Range {
            ends.push((i.from, true));
        }
        if i.to_kind != EndKind::Range {
            ends.push((i.to, false));
        }
    }
    ends
}

/// (a) Every end of the exact stable intervals over `[lo, hi]` that is not a range end is a sign
/// change of the largest real part of the Schur eigenvalues, and bisection on that sign to 1e-9 m/s
/// lands on it. Returns the number of ends resolved by bisection.
///
/// The bracket is ±h around the end (h the scan step), shrunk to 0.4 of the distance to the nearest
/// other stability change (taken from the exact list over a range 1 m/s wider, so a narrow window does
/// not fall inside the bracket). The largest real part must be below −noise on the stable side and
/// above +noise on the other. Where it is not, the scan cannot resolve the crossing (a tangency: the real
/// part grazes zero, |f| < noise at a whole step away); the end is then accepted only if |f| is within
/// noise on both sides, which is all an eigenvalue scan can say there.
///
/// The honest tolerance of the bisection: the computed largest real part f is the true one plus an error
/// of at most `noise`, so its sign change lies within noise / |f'| of the true root. The secant slope over
/// the bracket stands for |f'| (it underestimates it near a tangency, which only loosens the check), and
/// the tolerance is 1e-9 (the bisection's resolution) + 4 noise / slope m/s. For a transversal crossing
/// that is a few 1e-9; it grows (to a few 1e-7 in the designs drawn) only where the crossing really is
/// slow. In practice every end agrees with the bisection to within half its final bracket, 5e-10 m/s.
fn check_ends_against_scan(
    m: &Matrices,
    cp: &CharPoly,
    lo: f64,
    hi: f64,
    h: f64,
) -> Result<usize, TestCaseError> {
    let iv = stability::stable_intervals(cp, lo, hi);
    let wide: Vec<f64> = stability_ends(&stability::stable_intervals(cp, lo - 1.0, hi + 1.0))
        .into_iter()
        .map(|(e, _)| e)
        .collect();
    let mut resolved = 0;
    for (e, stable_above) in stability_ends(&iv) {
        let gap = wide
            .iter()
            .filter(|&&x| x != e)
            .map(|&x| (x - e).abs())
            .fold(f64::INFINITY, f64::min);
        let r = h.min(0.4 * gap);
        prop_assert!(r > 0.0, "end {e} coincides with another stability change");
        // `s` is the stable side, `u` the unstable one.
        let (vs, vu) = if stable_above {
            (e + r, e - r)
        } else {
            (e - r, e + r)
        };
        let (fs, ns) = schur_max_re(m, vs)?;
        let (fu, nu) = schur_max_re(m, vu)?;
        if fs.abs() <= ns || fu.abs() <= nu {
            // A tangency the scan cannot resolve: the exact end must at least not be contradicted.
            prop_assert!(
                fs <= ns && fu >= -nu,
                "end {e} (stable {}): largest real part {fs:e} on the stable side, {fu:e} on the other",
                if stable_above { "above" } else { "below" }
            );
            continue;
        }
        prop_assert!(
            fs < 0.0 && fu > 0.0,
            "end {e} of {iv:?}: largest real part {fs:e} at {vs} (should be stable), {fu:e} at {vu}"
        );
        // Bisection on the sign of the largest real part, from the bracket to 1e-9 m/s.
        let (mut a, mut b) = (vs, vu);
        while (b - a).abs() > 1e-9 {
            let mid = 0.5 * (a + b);
            if schur_max_re(m, mid)?.0 < 0.0 {
                a = mid;
            } else {
                b = mid;
            }
        }
        let vb = 0.5 * (a + b);
        let slope = (fu - fs) / (2.0 * r);
        let tol = 1e-9 + 4.0 * ns.max(nu) / slope;
        prop_assert!(
            (vb - e).abs() <= tol,
            "end {e}: bisection on the Schur eigenvalues gives {vb} (diff {:e}, tol {tol:e}, slope {slope:e})",
            vb - e
        );
        resolved += 1;
    }
    Ok(resolved)
}

/// (b) and the completeness half of (e): a scan of `n` speeds over `[lo, hi]` finds no change of
/// stability that the exact intervals lack, and no change of the number of real eigenvalues that the
/// double-root list lacks.
///
/// Stability at a scan speed is "largest real part < 0"; speeds where it is within 1e-9 of zero say
/// nothing and are skipped. Between two consecutive conclusive speeds that differ, an exact end must lie
/// (with 1e-7 m/s of slack). Every conclusive speed farther than 1e-6 m/s from every exact end must also
/// agree with membership of the exact intervals: this catches an exact list that is wrong as a whole (an
/// interval missing or invented over the full range) which no local check of ends could see.
/// Real-eigenvalue counts are compared the same way, skipping speeds where two eigenvalues nearly meet.
fn check_scan(
    m: &Matrices,
    cp: &CharPoly,
    lo: f64,
    hi: f64,
    n: usize,
) -> Result<(), TestCaseError> {
    let iv = stability::stable_intervals(cp, lo, hi);
    let ends: Vec<f64> = stability_ends(&iv).into_iter().map(|(e, _)| e).collect();
    let doubles = stability::double_roots(cp, lo, hi);
    let inside = |v: f64| iv.iter().any(|i| i.from <= v && v <= i.to);
    let mut last_stable: Option<(f64, bool)> = None;
    let mut last_count: Option<(f64, usize)> = None;
    for k in 0..n {
        // The last speed is `hi` itself: lo + (hi − lo) · 1 can round past it.
        let v = if k == n - 1 {
            hi
        } else {
            lo + (hi - lo) * k as f64 / (n - 1) as f64
        };
        let Some((e, _)) = schur(m, v) else {
            return Err(TestCaseError::reject("capped Schur decomposition failed"));
        };
        let f = e.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
        if f.abs() > 1e-9 {
            let stable = f < 0.0;
            if let Some((v0, s0)) = last_stable
                && s0 != stable
            {
                prop_assert!(
                    ends.iter().any(|&e| e >= v0 - 1e-7 && e <= v + 1e-7),
                    "the scan sees stability change between {v0} and {v}; exact intervals {iv:?}"
                );
            }
            if ends.iter().all(|&e| (e - v).abs() > 1e-6) {
                prop_assert_eq!(
                    stable,
                    inside(v),
                    "at {} the largest real part is {:e}; exact intervals {:?}",
                    v,
                    f,
                    iv
                );
            }
            last_stable = Some((v, stable));
        }
        if let Some(count) = real_count(&e) {
            if let Some((v0, c0)) = last_count
                && c0 != count
            {
                prop_assert!(
                    doubles
                        .iter()
                        .any(|d| d.speed >= v0 - 1e-7 && d.speed <= v + 1e-7),
                    "{c0} real eigenvalues at {v0}, {count} at {v}; double roots {doubles:?}"
                );
            }
            last_count = Some((v, count));
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------------
// (c)-(f): pointwise checks.
// ---------------------------------------------------------------------------------------------------

/// (c) The engine's eigenvalues at `v` match the Schur eigenvalues and are roots of the quartic.
///
/// Matching is the permutation of least total squared distance. The tolerance is relative to
/// scale = 1 + max |λ|: 1e-9 for an eigenvalue more than 1e-4 scale away from the others, where both
/// methods are accurate to a modest multiple of eps ‖A‖; 1e-6 for one closer to another, since a double
/// eigenvalue is only determined to about sqrt(eps) relative by either method. The residual |p(λ)| must
/// be within 64 eps of Σ |a_i| |λ|^i (a backward error of 64 eps, the rounding of evaluating p itself)
/// for a simple eigenvalue, since every root is polished. Near a double root the closed form is only
/// good to about 20 sqrt(eps) scale (seen: 1.5e-6 on a pair of scale 5), Newton converges only linearly,
/// and whether the pair is real or complex is decided at rounding level: the closed form may return two
/// close reals for a pair that is complex by 1e-7, and Newton on a real root cannot leave the real axis.
/// So there the residual may be that of a point `tol` (the forward tolerance) from the root,
/// |p''(λ)| tol² / 2: near a double root the residual check says no more than the distance check.
/// Real eigenvalues are exactly real and complex ones come in exact conjugate pairs.
fn check_eigenvalues(m: &Matrices, cp: &CharPoly, v: f64) -> Result<(), TestCaseError> {
    let got = eigen::eigenvalues(cp, v);
    let Some((want, _)) = schur(m, v) else {
        return Err(TestCaseError::reject("capped Schur decomposition failed"));
    };
    let scale = 1.0 + want.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let mut best = (f64::INFINITY, [0usize; 4]);
    for p in permutations() {
        let cost: f64 = (0..4).map(|i| (got[p[i]] - want[i]).norm_sqr()).sum();
        if cost < best.0 {
            best = (cost, p);
        }
    }
    let perm = best.1;
    let a = cp.coefficients(v);
    for i in 0..4 {
        let z = got[perm[i]];
        let gap = (0..4)
            .filter(|&j| j != i)
            .map(|j| (want[i] - want[j]).norm())
            .fold(f64::INFINITY, f64::min);
        let near_double = gap <= 1e-4 * scale;
        let tol = if near_double { 1e-6 } else { 1e-9 } * scale;
        let d = (z - want[i]).norm();
        prop_assert!(
            d <= tol,
            "v = {v}: engine {z:?} vs Schur {:?} (diff {d:e}, tol {tol:e})\nengine {got:?}\nSchur {want:?}",
            want[i]
        );
        // The residual, its rounding size Σ|a_i||λ|^i (their ratio is the backward error) and p''(λ).
        let zero = C64::new(0.0, 0.0);
        let (mut p, mut dp, mut ddp, mut size) = (zero, zero, zero, 0.0);
        for k in (0..5).rev() {
            ddp = ddp * z + 2.0 * dp;
            dp = dp * z + p;
            p = p * z + a[k];
            size = size * z.norm() + a[k].abs();
        }
        // Near a double root: the residual of a point `tol` from the root, |p''| tol² / 2.
        let allowance = if near_double {
            0.5 * ddp.norm() * tol * tol
        } else {
            0.0
        };
        prop_assert!(
            p.norm() <= 64.0 * f64::EPSILON * size + allowance,
            "v = {v}: |p({z})| = {:e}, Σ|a_i||λ|^i = {size:e}, near-double allowance {allowance:e}",
            p.norm()
        );
        if z.im != 0.0 {
            prop_assert!(
                got.contains(&z.conj()),
                "v = {v}: {z} has no exact conjugate in {got:?}"
            );
        }
    }
    Ok(())
}

/// The 24 permutations of four indices.
fn permutations() -> Vec<[usize; 4]> {
    let mut out = Vec::new();
    for a in 0..4 {
        for b in 0..4 {
            for c in 0..4 {
                for d in 0..4 {
                    let p = [a, b, c, d];
                    if (0..4).all(|i| p.contains(&i)) {
                        out.push(p);
                    }
                }
            }
        }
    }
    out
}

/// (d) The weave and capsize speeds are the first stable interval's weave and capsize ends.
fn check_critical(cp: &CharPoly, lo: f64, hi: f64) -> Result<(), TestCaseError> {
    let crit = stability::critical_speeds(cp, lo, hi);
    let iv = stability::stable_intervals(cp, lo, hi);
    let (weave, capsize) = match iv.first() {
        Some(i) => (
            (i.from_kind == EndKind::Weave).then_some(i.from),
            (i.to_kind == EndKind::Capsize).then_some(i.to),
        ),
        None => (None, None),
    };
    prop_assert_eq!(crit.weave, weave, "weave: {:?} vs intervals {:?}", crit, iv);
    prop_assert_eq!(
        crit.capsize,
        capsize,
        "capsize: {:?} vs intervals {:?}",
        crit,
        iv
    );
    Ok(())
}

/// (e) Each double-root speed is where the number of real eigenvalues changes (Schur eigenvalues at
/// the speed ± 1e-6 m/s), and its eigenvalue is a near-double root of the quartic there.
///
/// A double root that is within 1e-5 m/s of another, or where the count at ±1e-6 is ambiguous (another
/// pair of eigenvalues close too), is not checked for the count. The pair (s, v) solves p = ∂p/∂s = 0,
/// a regular system (Newton converges quadratically), so both must vanish to rounding level: within
/// 64 eps of their sizes as polynomials in s and v (see `CharPoly::eval_with_size`). Sizes in s alone would not
/// do: near s = 0 they are tiny, while rounding v to a double still moves p by eps |v ∂p/∂v|. And two
/// Schur eigenvalues must lie within 1e-6 scale of s: a double eigenvalue is known to about sqrt(eps)
/// relative.
fn check_double_roots(m: &Matrices, cp: &CharPoly, lo: f64, hi: f64) -> Result<(), TestCaseError> {
    let d = stability::double_roots(cp, lo, hi);
    for (k, r) in d.iter().enumerate() {
        prop_assert!(r.speed >= lo && r.speed <= hi, "{r:?} outside [{lo}, {hi}]");
        if k > 0 {
            prop_assert!(
                r.speed > d[k - 1].speed,
                "double roots not ascending: {d:?}"
            );
        }
        let isolated = d
            .iter()
            .all(|o| o.speed == r.speed || (o.speed - r.speed).abs() > 1e-5);
        if isolated {
            let below = schur_real_count(m, r.speed - 1e-6)?;
            let above = schur_real_count(m, r.speed + 1e-6)?;
            if let (Some(b), Some(a)) = (below, above) {
                prop_assert!(b != a, "{r:?}: {b} real eigenvalues on both sides");
            }
        }
        let s = r.eigenvalue;
        let ([p, dp], [size, dsize]) = cp.eval_with_size(s, r.speed);
        prop_assert!(
            p.abs() <= 64.0 * f64::EPSILON * size,
            "{r:?}: p(s) = {p:e} of size {size:e}"
        );
        prop_assert!(
            dp.abs() <= 64.0 * f64::EPSILON * dsize,
            "{r:?}: p'(s) = {dp:e} of size {dsize:e}"
        );
        let Some((e, _)) = schur(m, r.speed) else {
            return Err(TestCaseError::reject("capped Schur decomposition failed"));
        };
        let scale = 1.0 + e.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let near = e
            .iter()
            .filter(|z| (**z - C64::new(s, 0.0)).norm() <= 1e-6 * scale)
            .count();
        prop_assert!(near >= 2, "{r:?}: Schur eigenvalues there {e:?}");
    }
    Ok(())
}

/// (f) The eigenvector of each eigenvalue at `v` is a null vector of P(s) = M0 s² + v C1 s + g K0 + v² K2
/// on its [φ, δ] part, its velocity part is s times that, and its largest component is exactly 1.
///
/// The residual |P x| is measured against Σ_j S_ij |x_j|, with S the matrix of the absolute values of the
/// terms of P: the rounding in forming P, plus |det P(s)| = |p(s)|, itself at rounding level, for the
/// row not used to form x. 1e-10 of that is far above rounding and far below any real error.
fn check_eigenvectors(m: &Matrices, cp: &CharPoly, v: f64) -> Result<(), TestCaseError> {
    for s in eigen::eigenvalues(cp, v) {
        let x = eigen::eigenvector(m, v, s);
        let one = C64::new(1.0, 0.0);
        prop_assert!(
            x.contains(&one),
            "v = {v}, s = {s}: no component is exactly 1 in {x:?}"
        );
        prop_assert!(
            x.iter().all(|z| z.norm() <= 1.0 + 1e-15),
            "v = {v}, s = {s}: a component exceeds 1 in {x:?}"
        );
        for i in 0..2 {
            let d = (x[2 + i] - s * x[i]).norm();
            prop_assert!(
                d <= 1e-13 * (1.0 + s.norm()),
                "v = {v}, s = {s}: velocity part {x:?}"
            );
        }
        for i in 0..2 {
            let (mut r, mut size) = (C64::new(0.0, 0.0), 0.0);
            for (j, xj) in x.iter().take(2).enumerate() {
                let p = s * s * m.M0[i][j]
                    + s * (v * m.C1[i][j])
                    + (m.g * m.K0[i][j] + v * v * m.K2[i][j]);
                let sij = s.norm_sqr() * m.M0[i][j].abs()
                    + s.norm() * (v * m.C1[i][j]).abs()
                    + (m.g * m.K0[i][j]).abs()
                    + (v * v * m.K2[i][j]).abs();
                r += p * xj;
                size += sij * xj.norm();
            }
            // The eigenvalues are the roots of the characteristic polynomial of the exact
            // parameters (coefficients whose rounding bound fails are repaired: the certified
            // verdicts), while P(s) is evaluated here from the rounded matrices. Where det P
            // cancels the two differ: in the design of tests/proptest-regressions a0 is
            // 1.1552277442126805e-2 exactly and 1.1552277438689374e-2 from the rounded matrices
            // (3e-10 apart), and the residual of the eigenvalue −7.6e-5 is 1.4e-10 of the size
            // (8e-17 with the rounded matrices' own polynomial): the bound is 1e-9 of it.
            prop_assert!(
                r.norm() <= 1e-9 * size.max(f64::MIN_POSITIVE),
                "v = {v}, s = {s}: row {i} of P(s) x is {r} (size {size:e}); x = {x:?}"
            );
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------------
// The properties.
// ---------------------------------------------------------------------------------------------------

/// Speeds scanned over a range for (a) and (b).
const SCAN: usize = 2000;

/// Everything in (a)–(f) for one design over one range, with eigenvalue and eigenvector checks at the
/// speeds `at` (fractions of the range).
fn check_design(
    b: &Benchmark,
    lo: f64,
    hi: f64,
    at: &[f64],
    scan: usize,
) -> Result<(), TestCaseError> {
    let (m, cp) = prepare(b)?;
    check_ends_against_scan(&m, &cp, lo, hi, (hi - lo) / (scan - 1) as f64)?;
    check_scan(&m, &cp, lo, hi, scan)?;
    check_pointwise(&m, &cp, lo, hi, at)
}

/// (c)–(f) for one design over one range, eigenvalues checked at the fractions `at` of the range and
/// at every exact interval end and double-root speed (the ill-conditioned places).
fn check_pointwise(
    m: &Matrices,
    cp: &CharPoly,
    lo: f64,
    hi: f64,
    at: &[f64],
) -> Result<(), TestCaseError> {
    check_critical(cp, lo, hi)?;
    check_double_roots(m, cp, lo, hi)?;
    let mut speeds: Vec<f64> = at.iter().map(|t| lo + t * (hi - lo)).collect();
    for i in stability::stable_intervals(cp, lo, hi) {
        speeds.push(i.from);
        speeds.push(i.to);
    }
    speeds.extend(stability::double_roots(cp, lo, hi).iter().map(|d| d.speed));
    for v in speeds {
        check_eigenvalues(m, cp, v)?;
        check_eigenvectors(m, cp, v)?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, max_shrink_iters: 2000, ..ProptestConfig::default() })]

    /// (a): every exact interval end is a sign change of the largest real part of the Schur eigenvalues.
    #[test]
    fn interval_ends_are_eigenvalue_sign_changes(b in bike(), (lo, hi) in speed_range()) {
        let (m, cp) = prepare(&b)?;
        check_ends_against_scan(&m, &cp, lo, hi, (hi - lo) / (SCAN - 1) as f64)?;
    }
}

proptest! {
    // A 2000-speed Schur scan costs about 0.3 s in a debug build, so this property gets fewer cases.
    #![proptest_config(ProptestConfig { cases: 80, max_shrink_iters: 200, ..ProptestConfig::default() })]

    /// (b), with the scan's completeness check of double roots: the exact stable intervals and
    /// double-root speeds against a fine Schur eigenvalue scan.
    #[test]
    fn an_eigenvalue_scan_finds_no_change_the_exact_lists_lack(b in bike(), (lo, hi) in speed_range()) {
        let (m, cp) = prepare(&b)?;
        check_scan(&m, &cp, lo, hi, SCAN)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, max_shrink_iters: 2000, ..ProptestConfig::default() })]

    /// (c)–(f): eigenvalues, eigenvectors, critical speeds and double roots, pointwise.
    #[test]
    fn eigenvalues_and_speeds_are_consistent(
        b in bike(),
        (lo, hi) in speed_range(),
        at in prop::collection::vec(0.0..=1.0f64, 4),
    ) {
        let (m, cp) = prepare(&b)?;
        check_pointwise(&m, &cp, lo, hi, &at)?;
    }
}

// ---------------------------------------------------------------------------------------------------
// Pinned edge cases.
// ---------------------------------------------------------------------------------------------------

/// The fractions of a range at which pinned designs check eigenvalues and eigenvectors.
const PINNED_AT: [f64; 7] = [0.0, 0.1, 0.25, 0.5, 0.62, 0.9, 1.0];

/// The two-mass-skate bicycle of `reference/tms.toml`.
fn tms() -> Benchmark {
    let r = reference("tms.toml");
    let p = &r["parameters"];
    let mut a = [0.0; 26];
    for (i, name) in Benchmark::NAMES.iter().enumerate() {
        a[i] = num(&p[*name]);
    }
    Benchmark::from_array(a)
}

/// The lower end of the first stable stretch of the Schur scan over `[lo, hi]`, bisected to 1e-10 m/s.
fn scan_first_stable(m: &Matrices, lo: f64, hi: f64, n: usize) -> Option<f64> {
    let f = |v: f64| schur_max_re(m, v).expect("Schur converges").0;
    let mut prev = lo;
    for k in 1..n {
        let v = lo + (hi - lo) * k as f64 / (n - 1) as f64;
        if f(prev) > 0.0 && f(v) < 0.0 {
            let (mut a, mut b) = (prev, v);
            while b - a > 1e-10 {
                let mid = 0.5 * (a + b);
                if f(mid) < 0.0 { b = mid } else { a = mid }
            }
            return Some(0.5 * (a + b));
        }
        prev = v;
    }
    None
}

#[test]
fn two_mass_skate_has_a_weave_speed_and_no_capsize_speed() {
    let b = tms();
    assert_eq!(b.lam, 5f64.to_radians(), "λ is 5° exactly");
    assert_eq!((b.rR, b.rF, b.IRyy, b.IFyy, b.c), (0.0, 0.0, 0.0, 0.0, 0.0));
    let m = Matrices::from_benchmark(&b);
    assert!(
        m.M0.iter()
            .flatten()
            .chain(m.C1.iter().flatten())
            .all(|x| x.is_finite())
    );
    let cp = CharPoly::new(&m);
    for (lo, hi) in [(0.0, 10.0), (0.0, 100.0)] {
        let crit = stability::critical_speeds(&cp, lo, hi);
        let vw = crit.weave.expect("the TMS bicycle has a weave speed");
        assert_eq!(
            crit.capsize, None,
            "the TMS bicycle has no capsize speed in [{lo}, {hi}]"
        );
        let iv = stability::stable_intervals(&cp, lo, hi);
        assert_eq!(iv.len(), 1, "{iv:?}");
        assert_eq!(
            (iv[0].from, iv[0].to_kind),
            (vw, EndKind::Range),
            "stable from the weave speed on: {iv:?}"
        );
        // The weave speed from an independent scan and bisection to 1e-10 m/s.
        let scanned = scan_first_stable(&m, lo, hi, 4001).expect("the scan finds a stable stretch");
        assert!(
            (scanned - vw).abs() < 1e-9,
            "weave speed {vw} vs scan {scanned}"
        );
    }
    check_design(&b, 0.0, 10.0, &PINNED_AT, SCAN).unwrap();
    check_design(&b, -10.0, 10.0, &PINNED_AT, SCAN).unwrap();
}

#[test]
fn zero_trail_bike_passes_every_check() {
    let b = Benchmark {
        c: 0.0,
        ..Benchmark::meijaard2007()
    };
    check_design(&b, 0.0, 10.0, &PINNED_AT, SCAN).unwrap();
    check_design(&b, -10.0, 10.0, &PINNED_AT, SCAN).unwrap();
}

#[test]
fn zero_front_wheel_mass_bike_passes_every_check() {
    let b = Benchmark {
        mF: 0.0,
        IFxx: 0.0,
        IFyy: 0.0,
        ..Benchmark::meijaard2007()
    };
    let m = Matrices::from_benchmark(&b);
    assert!(m.det_m0() > 0.0);
    check_design(&b, 0.0, 10.0, &PINNED_AT, SCAN).unwrap();
    check_design(&b, -10.0, 10.0, &PINNED_AT, SCAN).unwrap();
}

#[test]
fn benchmark_bike_is_unstable_at_every_negative_speed() {
    let b = Benchmark::meijaard2007();
    let m = Matrices::from_benchmark(&b);
    let cp = CharPoly::new(&m);
    let forward = stability::stable_intervals(&cp, 0.0, 10.0);
    let both = stability::stable_intervals(&cp, -10.0, 10.0);
    // Backwards, a3 = A v < 0: the eigenvalues sum to a positive number, so nothing is stable below 0.
    assert_eq!(
        both, forward,
        "the stable set over [−10, 10] is the forward weave–capsize interval"
    );
    assert_eq!(both.len(), 1);
    assert_eq!(
        (both[0].from_kind, both[0].to_kind),
        (EndKind::Weave, EndKind::Capsize)
    );
    assert!(stability::stable_intervals(&cp, -10.0, 0.0).is_empty());
    assert_eq!(
        stability::critical_speeds(&cp, -10.0, 10.0),
        stability::critical_speeds(&cp, 0.0, 10.0)
    );
    check_design(&b, -10.0, 10.0, &PINNED_AT, SCAN).unwrap();
    check_design(&b, -10.0, 0.0, &PINNED_AT, SCAN).unwrap();
}

/// The double roots over `[lo, hi]` by the Schur eigenvalues alone: the speeds where the number of
/// real Schur eigenvalues (those with zero imaginary part in the real Schur form) changes on a scan of
/// `n` speeds, each bisected on that count to adjacent doubles, with the mean of the two eigenvalues
/// closest to each other there (a cluster's mean is well conditioned, each of its members is not).
fn schur_double_roots(m: &Matrices, lo: f64, hi: f64, n: usize) -> Vec<(f64, f64)> {
    let eig = |v: f64| schur(m, v).expect("Schur converges").0;
    let count = |v: f64| eig(v).iter().filter(|z| z.im == 0.0).count();
    let mut out = Vec::new();
    let mut prev = (lo, count(lo));
    for k in 1..n {
        let v = lo + (hi - lo) * k as f64 / (n - 1) as f64;
        let c = count(v);
        if c != prev.1 {
            let (mut a, mut b) = (prev.0, v);
            loop {
                let mid = 0.5 * (a + b);
                if mid <= a || mid >= b {
                    break;
                }
                if count(mid) == prev.1 {
                    a = mid
                } else {
                    b = mid
                }
            }
            let e = eig(b);
            let mut best = (f64::INFINITY, 0.0);
            for i in 0..4 {
                for j in i + 1..4 {
                    let d = (e[i] - e[j]).norm();
                    if d < best.0 {
                        best = (d, 0.5 * (e[i].re + e[j].re));
                    }
                }
            }
            out.push((b, best.1));
        }
        prev = (v, c);
    }
    out
}

/// The double roots over 0..10 m/s are those of [`schur_double_roots`] (on 2001 speeds), speed and
/// eigenvalue. The pair's split grows as √|v − v₀| and Schur's rounding of it is about √(eps ‖A‖),
/// so the count of real Schur eigenvalues is decided correctly except where |v − v₀| is of the order
/// of eps ‖A‖ divided by the split's rate (seen: the bisection within 3e-14 m/s of the engine); a
/// cluster's mean is good to a few eps ‖A‖ (seen: 6e-15). The tolerance is 1e-12 on both.
#[track_caller]
fn check_against_schur_double_roots(m: &Matrices, d: &[stability::DoubleRoot]) {
    let want = schur_double_roots(m, 0.0, 10.0, 2001);
    assert_eq!(d.len(), want.len(), "{d:?} vs the Schur scan's {want:?}");
    for (r, &(speed, eigenvalue)) in d.iter().zip(&want) {
        assert!(
            (r.speed - speed).abs() <= 1e-12 && (r.eigenvalue - eigenvalue).abs() <= 1e-12,
            "{r:?} vs the Schur scan's double root {eigenvalue} at {speed}"
        );
    }
}

/// A design found by the properties, with a double real eigenvalue near s = 0.5365 at v ≈ 6.0814 m/s.
/// Newton polishing of the nearly real complex pair used to step across the real axis and leave two
/// roots of negative imaginary part (no exact conjugates), and the double root was then lost.
fn near_double_root_bike() -> Benchmark {
    Benchmark {
        w: 0.5204338206841236,
        c: 0.17730748541557087,
        lam: -0.10300662668781778,
        g: 9.79103898596582,
        rR: 0.3883377490567935,
        mR: 2.688943930320223,
        IRxx: 0.2080378767943243,
        IRyy: 0.3714810806117254,
        xB: 0.23624773941475682,
        zB: -1.2758373718108613,
        mB: 96.61880056650598,
        IBxx: 4.7363056720103724,
        IByy: 3.6785380866209474,
        IBzz: 1.9871457608739753,
        IBxz: 1.222064057007796,
        xH: 0.19462874527393287,
        zH: -0.3212442256877977,
        mH: 3.7282225575028534,
        IHxx: 0.13253584791952158,
        IHyy: 0.05178753573802457,
        IHzz: 0.08875893484940504,
        IHxz: 0.013834113089286143,
        rF: 0.40222240268504295,
        mF: 0.5424774696305762,
        IFxx: 0.04824226075969338,
        IFyy: 0.0716687105989516,
    }
}

#[test]
fn nearly_real_pairs_stay_exact_conjugates_and_double_roots_are_found() {
    let b = near_double_root_bike();
    let m = Matrices::from_benchmark(&b);
    let cp = CharPoly::new(&m);
    // The speed where the discriminant vanishes (its root in u = v², as the engine finds it).
    let v = 36.98372366809329f64.sqrt();
    let e = eigen::eigenvalues(&cp, v);
    for z in e {
        assert!(
            z.im == 0.0 || e.contains(&z.conj()),
            "{z} has no exact conjugate in {e:?}"
        );
    }
    let d = stability::double_roots(&cp, 0.0, 10.0);
    assert_eq!(d.len(), 1, "{d:?}");
    check_against_schur_double_roots(&m, &d);
    check_design(&b, 0.0, 10.0, &PINNED_AT, SCAN).unwrap();
}

/// A design found by the properties where a complex pair passes close by a real eigenvalue near
/// v = 4.0551 m/s (three eigenvalues within 0.02 of −0.70) without any change in the number of real
/// eigenvalues. The discriminant nearly touches zero there and its rounding noise changes sign twice;
/// double_roots used to report both noise roots as double roots (with |p(s)| ≈ 3e-9 of its size).
fn discriminant_noise_bike() -> Benchmark {
    Benchmark {
        w: 0.9674827310761249,
        c: -0.009542635167448637,
        lam: 0.08585249490964333,
        g: 9.781657777988158,
        rR: 0.42258584168855734,
        mR: 1.9493116701038562,
        IRxx: 0.13881895937169977,
        IRyy: 0.20762515779003046,
        xB: 0.29454142933009303,
        zB: -0.5277470873749484,
        mB: 60.54835347533905,
        IBxx: 11.522930024388682,
        IByy: 2.212570096276302,
        IBzz: 9.312753577900635,
        IBxz: 0.051445374732796895,
        xH: 1.0072143462198895,
        zH: -0.3751382665866984,
        mH: 6.930949477270649,
        IHxx: 0.23084161800751019,
        IHyy: 0.20497153168909993,
        IHzz: 0.028699727994255034,
        IHxz: 0.016970453034942493,
        rF: 0.4026785341948322,
        mF: 1.4224706883257563,
        IFxx: 0.059681317525969245,
        IFyy: 0.09867624086851859,
    }
}

#[test]
fn double_roots_ignore_sign_changes_of_discriminant_noise() {
    let b = discriminant_noise_bike();
    let m = Matrices::from_benchmark(&b);
    let cp = CharPoly::new(&m);
    let d = stability::double_roots(&cp, 0.0, 10.0);
    assert_eq!(d.len(), 1, "{d:?}");
    check_against_schur_double_roots(&m, &d);
    // The number of real eigenvalues is 2 all through the window around the noise.
    for k in 0..=40 {
        let v = 4.055104 + k as f64 * 5e-8;
        let (e, _) = schur(&m, v).expect("Schur converges");
        assert_eq!(
            e.iter().filter(|z| z.im == 0.0).count(),
            2,
            "v = {v}: {e:?}"
        );
    }
    check_design(&b, 0.0, 10.0, &PINNED_AT, SCAN).unwrap();
}
