//! The roots of a real quartic in closed form (Ferrari's resolvent cubic), polished by Newton's method
//! on the quartic itself, so simple roots are accurate to a few units in the last place; two roots
//! that the closed form cannot tell apart (closer than a small fraction of the largest) are refined
//! together as a quadratic factor by Bairstow's method. Every iteration has a fixed number of steps
//! and keeps a result only where it is better, so nothing can fail to converge.

use nalgebra::Complex;

/// A complex number (for eigenvalues: real part the growth rate 1/s, imaginary part the frequency
/// rad/s).
pub type C64 = Complex<f64>;

/// Orders roots by descending real part, a conjugate pair with the positive imaginary part first.
pub fn sort_roots(r: &mut [C64; 4]) {
    r.sort_by(|x, y| y.re.total_cmp(&x.re).then(y.im.total_cmp(&x.im)));
}

/// The roots of `a[4] s⁴ + a[3] s³ + a[2] s² + a[1] s + a[0]` (`a[4] ≠ 0`).
///
/// Real roots have an imaginary part of exactly zero and complex roots come in exact conjugate pairs.
pub fn quartic_roots(a: [f64; 5]) -> [C64; 4] {
    let mut roots = quartic_roots_unpolished(a);
    polish(&a, &mut roots);
    refine_clusters(&a, &mut roots);
    roots
}

/// The roots of `a[4] s⁴ + … + a[0]` from the closed form alone, without the Newton polish: about a
/// third of the cost, accurate to ~1e-12 relative for simple roots (~1e-8 near a double root); for
/// ranking candidates, classifying intervals, never for a reported value.
pub fn quartic_roots_unpolished(a: [f64; 5]) -> [C64; 4] {
    let inv = 1.0 / a[4];
    let (b, c, d, e) = (a[3] * inv, a[2] * inv, a[1] * inv, a[0] * inv);
    // Depressed quartic y⁴ + p y² + q y + r = 0 with s = y − b/4.
    let b4 = 0.25 * b;
    let b4s = b4 * b4;
    let p = c - 6.0 * b4s;
    let q = d - 2.0 * c * b4 + 8.0 * b4s * b4;
    let r = e - d * b4 + c * b4s - 3.0 * b4s * b4s;

    let mut roots = [C64::new(0.0, 0.0); 4];
    // Resolvent: (y² + m)² = (2m − p) y² − q y + (m² − r) is a perfect square when
    // 8m³ − 4p m² − 8r m + 4pr − q² = 0; its largest root has 2m − p ≥ 0.
    let m = largest_cubic_root(-0.5 * p, -r, 0.5 * p * r - 0.125 * q * q);
    let alpha2 = 2.0 * m - p;
    let scale = p.abs().max(r.abs().sqrt()).max(f64::MIN_POSITIVE);
    if alpha2 > 1e-12 * scale {
        let alpha = alpha2.sqrt();
        let k = q / (2.0 * alpha);
        let (r1, r2) = quadratic_complex(-alpha, m + k);
        let (r3, r4) = quadratic_complex(alpha, m - k);
        roots = [r1, r2, r3, r4];
    } else {
        // q ≈ 0: biquadratic y⁴ + p y² + r = 0.
        let (z1, z2) = quadratic_complex(p, r);
        let mut i = 0;
        for z in [z1, z2] {
            let w = z.sqrt();
            roots[i] = w;
            roots[i + 1] = -w;
            i += 2;
        }
    }
    for x in roots.iter_mut() {
        *x -= b4;
    }
    roots
}

/// The roots of the monic quadratic `y² + bb y + cc`, real ones with zero imaginary part.
fn quadratic_complex(bb: f64, cc: f64) -> (C64, C64) {
    let disc = bb * bb - 4.0 * cc;
    if disc >= 0.0 {
        let qq = -0.5 * (bb + disc.sqrt().copysign(bb));
        if qq == 0.0 {
            return (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
        }
        (C64::new(qq, 0.0), C64::new(cc / qq, 0.0))
    } else {
        let re = -0.5 * bb;
        let im = 0.5 * (-disc).sqrt();
        (C64::new(re, im), C64::new(re, -im))
    }
}

/// The largest real root of the monic cubic `x³ + a x² + b x + c`.
fn largest_cubic_root(a: f64, b: f64, c: f64) -> f64 {
    let a3 = a / 3.0;
    let pp = b - a * a3;
    let qq = 2.0 * a3 * a3 * a3 - a3 * b + c;
    let disc = 0.25 * qq * qq + pp * pp * pp / 27.0;
    let t = if disc > 0.0 {
        let s = disc.sqrt();
        let big = -(0.5 * qq + s.copysign(qq)).cbrt();
        if big == 0.0 {
            0.0
        } else {
            big - pp / (3.0 * big)
        }
    } else if pp == 0.0 {
        0.0
    } else {
        let rad = (-pp / 3.0).sqrt();
        let cos_phi = (-0.5 * qq / (rad * rad * rad)).clamp(-1.0, 1.0);
        2.0 * rad * (cos_phi.acos() / 3.0).cos()
    };
    let mut x = t - a3;
    // Two Newton steps on the cubic itself, kept only where they improve the residual.
    for _ in 0..2 {
        let f = ((x + a) * x + b) * x + c;
        let df = (3.0 * x + 2.0 * a) * x + b;
        if df == 0.0 {
            break;
        }
        let nx = x - f / df;
        let nf = ((nx + a) * nx + b) * nx + c;
        if nf.abs() < f.abs() {
            x = nx;
        } else {
            break;
        }
    }
    x
}

/// The most Newton steps spent polishing one root (each is kept only while it lowers the residual).
const POLISH_STEPS: usize = 12;

/// Newton polishing of each root on the quartic itself; a step is kept only if it lowers the residual.
/// Real roots stay real and complex roots are re-paired as exact conjugates.
fn polish(a: &[f64; 5], roots: &mut [C64; 4]) {
    // Pair each root of negative imaginary part with its partner before polishing: the root of positive
    // imaginary part closest to its conjugate (the closed form gives exact conjugates).
    let mut partner = [None; 4];
    for i in 0..4 {
        if roots[i].im < 0.0 {
            let target = roots[i].conj();
            partner[i] = (0..4).filter(|&j| roots[j].im > 0.0).min_by(|&j, &k| {
                (roots[j] - target)
                    .norm()
                    .total_cmp(&(roots[k] - target).norm())
            });
        }
    }
    for x in roots.iter_mut() {
        if x.im < 0.0 {
            continue;
        }
        // A simple root needs one or two steps and then stops improving; near a double root Newton
        // only halves the error each step, so the closed form's sqrt(eps)-size error there needs more.
        for _ in 0..POLISH_STEPS {
            let (f, df) = eval_complex(a, *x);
            if f.norm_sqr() == 0.0 || df.norm_sqr() == 0.0 {
                break;
            }
            let mut nx = *x - f / df;
            if x.im == 0.0 {
                nx.im = 0.0;
            } else if nx.im < 0.0 {
                // Near a double real root a step can cross the real axis; the conjugate is an equally
                // good root and keeps this member of the pair in the upper half plane.
                nx = nx.conj();
            }
            let (nf, _) = eval_complex(a, nx);
            if nf.norm_sqr() < f.norm_sqr() {
                *x = nx;
            } else {
                break;
            }
        }
    }
    // Restore exact conjugates for the pairs (the negative member takes the polished positive one).
    for i in 0..4 {
        if let Some(j) = partner[i] {
            roots[i] = roots[j].conj();
        }
    }
}

/// Two roots closer than this fraction of the largest root's modulus are a cluster that the closed
/// form may not resolve (its error there is about √eps times the polynomial's scale, not the
/// cluster's): they are refined together as a quadratic factor.
const CLUSTER: f64 = 1e-4;

/// The most Bairstow steps spent refining one cluster's quadratic factor.
const BAIRSTOW_STEPS: usize = 16;

/// Refines each cluster of two roots (a conjugate pair, or two real roots, closer than [`CLUSTER`]
/// times the largest modulus) as the quadratic factor s² − r s − t of the quartic, by Bairstow's
/// method, and takes the factor's two roots where they are closer to roots of the quartic than the
/// polished ones (by the Newton correction |p/p′|, twice as small at least).
///
/// Newton's method on single roots cannot do this: at a pair the closed form placed between two
/// real roots, p′ is near zero and every step is rejected. That happens where the eigenvalues span
/// many orders of magnitude, as a neutral capsize mode (an eigenvalue of −5e-9 1/s beside one of
/// −2.3e-5 1/s and a castor mode of −86 1/s) does; Bairstow's iteration works on the factor's
/// coefficients, whose Jacobian is singular only where the factor shares a root with the cofactor.
fn refine_clusters(a: &[f64; 5], roots: &mut [C64; 4]) {
    let big = roots.iter().map(|z| z.norm()).fold(0.0, f64::max);
    if !big.is_finite() || big == 0.0 {
        return;
    }
    for i in 0..4 {
        for j in i + 1..4 {
            let (x, y) = (roots[i], roots[j]);
            let pair = x.im != 0.0 && y == x.conj();
            let reals = x.im == 0.0 && y.im == 0.0;
            if !(pair || reals) || (x - y).norm() > CLUSTER * big {
                continue;
            }
            let before = newton_size(a, x).max(newton_size(a, y));
            let Some((u, v)) = bairstow(a, x.re + y.re, -(x * y).re) else {
                continue;
            };
            let mut z = [u, v];
            if u.im == 0.0 {
                for r in z.iter_mut() {
                    polish_real(a, r);
                }
            }
            let after = newton_size(a, z[0]).max(newton_size(a, z[1]));
            if after < 0.5 * before {
                roots[i] = z[0];
                roots[j] = z[1];
            }
        }
    }
}

/// The size of the Newton correction |p(z)/p′(z)| at `z`: about its distance to the nearest simple
/// root (infinite where p′ = 0).
fn newton_size(a: &[f64; 5], z: C64) -> f64 {
    let (f, df) = eval_complex(a, z);
    if df.norm_sqr() == 0.0 {
        return if f.norm_sqr() == 0.0 {
            0.0
        } else {
            f64::INFINITY
        };
    }
    (f / df).norm()
}

/// Bairstow's iteration for a quadratic factor s² − r s − t of the quartic `a`, from (r, t); the
/// factor's two roots (a conjugate pair with the positive imaginary part first, or two reals), or
/// `None` where the iteration meets a singular Jacobian or leaves the finite numbers.
fn bairstow(a: &[f64; 5], mut r: f64, mut t: f64) -> Option<(C64, C64)> {
    for _ in 0..BAIRSTOW_STEPS {
        // b: the quotient and remainder of a by the factor; c: of b by it again (the derivatives).
        let mut b = [0.0; 5];
        let mut c = [0.0; 5];
        b[4] = a[4];
        b[3] = a[3] + r * b[4];
        c[4] = b[4];
        c[3] = b[3] + r * c[4];
        for k in (0..3).rev() {
            b[k] = a[k] + r * b[k + 1] + t * b[k + 2];
            c[k] = b[k] + r * c[k + 1] + t * c[k + 2];
        }
        // c2 dr + c3 dt = −b1, c1 dr + c2 dt = −b0.
        let det = c[2] * c[2] - c[3] * c[1];
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let dr = (-b[1] * c[2] + b[0] * c[3]) / det;
        let dt = (-b[0] * c[2] + b[1] * c[1]) / det;
        r += dr;
        t += dt;
        if !(r.is_finite() && t.is_finite()) {
            return None;
        }
        if dr.abs() <= 4.0 * f64::EPSILON * r.abs() && dt.abs() <= 4.0 * f64::EPSILON * t.abs() {
            break;
        }
    }
    // The roots of s² − r s − t.
    let (z1, z2) = quadratic_complex(-r, -t);
    Some(if z1.im < 0.0 { (z2, z1) } else { (z1, z2) })
}

/// Newton's method on one real root, a step kept only while it lowers the residual.
fn polish_real(a: &[f64; 5], x: &mut C64) {
    for _ in 0..POLISH_STEPS {
        let (f, df) = eval_complex(a, *x);
        if f.re == 0.0 || df.re == 0.0 {
            break;
        }
        let nx = C64::new(x.re - f.re / df.re, 0.0);
        if eval_complex(a, nx).0.re.abs() < f.re.abs() {
            *x = nx;
        } else {
            break;
        }
    }
}

/// The quartic and its derivative at a complex point.
fn eval_complex(a: &[f64; 5], x: C64) -> (C64, C64) {
    let mut p = C64::new(a[4], 0.0);
    let mut dp = C64::new(0.0, 0.0);
    for k in (0..4).rev() {
        dp = dp * x + p;
        p = p * x + a[k];
    }
    (p, dp)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_roots(expect: [C64; 4]) {
        // Build the monic quartic from its roots.
        let mut c = [
            C64::new(1.0, 0.0),
            C64::new(0.0, 0.0),
            C64::new(0.0, 0.0),
            C64::new(0.0, 0.0),
            C64::new(0.0, 0.0),
        ];
        // c holds descending coefficients of the product so far.
        let mut deg = 0;
        for r in expect {
            deg += 1;
            for k in (1..=deg).rev() {
                c[k] -= r * c[k - 1];
            }
        }
        let a = [c[4].re, c[3].re, c[2].re, c[1].re, c[0].re];
        let mut got = quartic_roots(a);
        let mut want = expect;
        sort_roots(&mut got);
        sort_roots(&mut want);
        for (g, w) in got.iter().zip(want) {
            assert!(
                (g - w).norm() < 1e-12 * (1.0 + w.norm()),
                "{got:?} vs {want:?}"
            );
        }
    }

    #[test]
    fn quartic_roots_of_known_products() {
        let c = |re, im| C64::new(re, im);
        check_roots([c(1.0, 0.0), c(2.0, 0.0), c(-3.0, 0.0), c(-24.0, 0.0)]);
        check_roots([c(0.4, 3.0), c(0.4, -3.0), c(-1.4, 0.0), c(-12.1, 0.0)]);
        check_roots([c(0.4, 3.0), c(0.4, -3.0), c(-1.0, 0.5), c(-1.0, -0.5)]);
        check_roots([c(0.0, 0.0), c(0.16, 0.0), c(-3.7, 10.9), c(-3.7, -10.9)]);
        check_roots([c(5.5, 0.0), c(-5.5, 0.0), c(3.1, 0.0), c(-3.1, 0.0)]);
        check_roots([c(0.0, 2.0), c(0.0, -2.0), c(0.0, 1.0), c(0.0, -1.0)]);
    }

    #[test]
    fn largest_cubic_root_three_real() {
        // (x - 1)(x - 2)(x + 3) = x³ - 7x + 6
        assert!((largest_cubic_root(0.0, -7.0, 6.0) - 2.0).abs() < 1e-14);
        // (x - 5)(x² + 1) = x³ - 5x² + x - 5
        assert!((largest_cubic_root(-5.0, 1.0, -5.0) - 5.0).abs() < 1e-14);
    }

    #[test]
    fn nearly_real_pair_keeps_exact_conjugates() {
        // The quartic of a design at a double-root speed, where the closed form gives a complex pair
        // with an imaginary part of about 1e-7: Newton polishing used to step the upper member across
        // the real axis, leaving two roots of negative imaginary part and no exact conjugates.
        let a = [
            -4532.558886137357,
            17133.366465461193,
            -16564.441470082063,
            582.9002142426056,
            220.59363274780304,
        ];
        let r = quartic_roots(a);
        for z in r {
            assert!(
                z.im == 0.0 || r.contains(&z.conj()),
                "{z} has no exact conjugate in {r:?}"
            );
            let (f, _) = eval_complex(&a, z);
            assert!(f.norm() < 1e-9, "|p({z})| = {}", f.norm());
        }
        assert_eq!(
            r.iter().filter(|z| z.im > 0.0).count(),
            r.iter().filter(|z| z.im < 0.0).count()
        );
    }

    #[test]
    fn clustered_small_roots_beside_a_large_one_are_resolved() {
        // A neutral capsize mode: eigenvalues of −5.03e-9 and −2.34e-5 1/s beside −0.0165 and a
        // castor mode of −85.8 1/s (a two-mass-skate design at 0.4 m/s). The closed form put a
        // complex pair −1.17e-5 ± 6.6e-7i between the two small ones, and Newton's steps from
        // there were all rejected. Built from the roots, so each is known to about 1e-15 relative.
        let want = [-5.03394e-9, -2.33854e-5, -0.0165184, -85.753];
        let mut c = [2.584e-4, 0.0, 0.0, 0.0, 0.0]; // descending
        for (deg, r) in want.iter().enumerate() {
            for k in (1..=deg + 1).rev() {
                c[k] -= r * c[k - 1];
            }
        }
        let a = [c[4], c[3], c[2], c[1], c[0]];
        let mut got = quartic_roots(a);
        sort_roots(&mut got);
        for (g, w) in got.iter().zip(want) {
            assert!(g.im == 0.0, "{got:?}");
            assert!((g.re - w).abs() < 1e-9 * w.abs(), "{got:?} vs {want:?}");
        }
        // The same with the two small roots a close complex pair instead (−1e-5 ± 1e-7i): it stays
        // one. (s² + 2e-5 s + 1.0001e-10)(s + 0.02)(s + 90), expanded by hand.
        let (p1, p0) = (2e-5, 1.0001e-10);
        let (q1, q0) = (90.02, 1.8);
        let a = [p0 * q0, p1 * q0 + p0 * q1, q0 + p1 * q1 + p0, q1 + p1, 1.0];
        let mut got = quartic_roots(a);
        sort_roots(&mut got);
        let want = [
            C64::new(-1e-5, 1e-7),
            C64::new(-1e-5, -1e-7),
            C64::new(-0.02, 0.0),
            C64::new(-90.0, 0.0),
        ];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).norm() < 1e-9 * w.norm(), "{got:?} vs {want:?}");
        }
    }
}
