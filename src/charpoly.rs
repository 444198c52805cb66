//! The characteristic polynomial of the linearized bicycle as polynomials in the speed v
//! (the README's "What `whipple analyze` prints"), and its roots, the eigenvalues, at a speed.
//!
//! det(M0 s² + v C1 s + g K0 + v² K2) = a4 s⁴ + a3 s³ + a2 s² + a1 s + a0, with
//! a4 = det M0, a3 = A v, a2 = c0 + c2 v², a1 = v (d0 + d2 v²), a0 = e0 + e2 v² + e4 v⁴, and the
//! Hurwitz determinant Δ3 = a3 a2 a1 − a4 a1² − a3² a0 = v² (h0 + h1 v² + h2 v⁴).
//!
//! Numbers only: it is built from the four 2×2 matrices and g (`CharPoly::new` in [`crate::linear`]
//! takes them from a [`crate::linear::Matrices`]), and imports nothing but [`crate::poly`],
//! [`crate::dual`], [`crate::ball`] and [`crate::exact`].

use crate::ball::{Ball, Dd};
use crate::dual::Real;
use crate::exact::{Exact, Value};
use crate::poly::{C64, Poly, quartic_roots, sort_roots};

/// The largest speed magnitude (m/s) any command or study accepts. Far beyond it the polynomials in
/// v² of degree up to 15 lose the small roots to rounding (a range to 1e15 m/s loses the benchmark
/// bike's 0.68 m/s double root), so a wider range is refused rather than answered wrongly; the tests
/// check the benchmark bikes up to it (random designs up to 30 m/s).
pub const MAX_SPEED: f64 = 1e4;

/// A real 2×2 matrix, row-major: `[[a11, a12], [a21, a22]]`.
pub type Mat2 = [[f64; 2]; 2];

/// The characteristic polynomial of the linearized bicycle, as polynomials in the speed v.
///
/// Each coefficient carries a rigorous bound on its distance from the exact value of the design
/// ([`CharPoly::ball`]), and the design's exact inputs ([`Source`]) for the exact arithmetic that
/// certifies a sign the bound leaves open (`stability::certify`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CharPoly {
    /// a4 = det M0 (kg² m⁴).
    pub a4: f64,
    /// a3 = A v.
    pub a3: f64,
    /// a2 = c0 + c2 v²: [c0, c2].
    pub a2: [f64; 2],
    /// a1 = v (d0 + d2 v²): [d0, d2].
    pub a1: [f64; 2],
    /// a0 = e0 + e2 v² + e4 v⁴: [e0, e2, e4].
    pub a0: [f64; 3],
    /// Δ3 = v² (h0 + h1 v² + h2 v⁴): [h0, h1, h2].
    pub delta3: [f64; 3],
    /// A bound on each coefficient's rounding error, in [`coefficients_of`] order.
    pub radius: [f64; 12],
    /// What the coefficients are exactly the characteristic polynomial of.
    pub source: Source,
    /// Whether a coefficient's sign needed exact arithmetic (its bound, from the matrices and from
    /// the cancelled forms, did not decide it).
    pub exact: bool,
    /// Whether every coefficient's bound is at most [`SETTLED`] of it.
    pub settled: bool,
}

/// The exact inputs of a [`CharPoly`]: the design its coefficients are certified for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Source {
    /// The 25 benchmark parameters and g (`Benchmark::NAMES` order) of `linear::appendix_a`: the
    /// coefficients are those of the exact matrices of these `f64` numbers, with the exact sine and
    /// cosine of λ.
    Params([f64; 26]),
    /// Four 2×2 matrices `[M0, C1, K0, K2]` and g, exact as given.
    Matrices([Mat2; 4], f64),
}

/// The coefficients `[a4, A, c0, c2, d0, d2, e0, e2, e4]` of a [`CharPoly`], less Δ3's.
pub const BASE: usize = 9;

/// Where a coefficient's bound is at most this fraction of its value, it is kept as computed;
/// otherwise it is computed again from the cancelled forms, or exactly (`CharPoly::settle`). The
/// coefficients are then good to at least 30 bits, so the interval ends (their roots) are too.
pub const SETTLED: f64 = 1.0 / (1u64 << 30) as f64;

#[inline(always)]
fn det<T: Real>(m: &[[T; 2]; 2]) -> T {
    m[0][0] * m[1][1] - m[0][1] * m[1][0]
}

/// The mixed determinant det(X + Y) − det X − det Y of two 2×2 matrices.
#[inline(always)]
fn mixed<T: Real>(x: &[[T; 2]; 2], y: &[[T; 2]; 2]) -> T {
    x[0][0] * y[1][1] + y[0][0] * x[1][1] - x[0][1] * y[1][0] - y[0][1] * x[1][0]
}

/// The coefficients of the characteristic polynomial of M0 s² + v C1 s + g K0 + v² K2 in any
/// [`Real`] arithmetic (`f64`, [`crate::dual::Dual`] for their partial derivatives, [`Ball`] for
/// their rounding bounds), in the order `[a4, A, c0, c2, d0, d2, e0, e2, e4, h0, h1, h2]` of the
/// fields of [`CharPoly`].
#[inline(always)]
pub fn coefficients_of<T: Real>(m: &[[[T; 2]; 2]; 4], g: T) -> [T; 12] {
    let base = base_coefficients_of(m, g);
    let [h0, h1, h2] = delta3_of(&base);
    let [a4, a3, c0, c2, d0, d2, e0, e2, e4] = base;
    [a4, a3, c0, c2, d0, d2, e0, e2, e4, h0, h1, h2]
}

/// The coefficients `[a4, A, c0, c2, d0, d2, e0, e2, e4]` of det(M0 s² + v C1 s + g K0 + v² K2) as
/// determinants and mixed determinants of the four matrices (any matrices: no cancellation of
/// their structure; `linear::cancelled_coefficients` has the bicycle's).
#[inline(always)]
pub fn base_coefficients_of<T: Real>(m: &[[[T; 2]; 2]; 4], g: T) -> [T; BASE] {
    let [m0, c1, k0, k2] = m;
    let k0 = [[g * k0[0][0], g * k0[0][1]], [g * k0[1][0], g * k0[1][1]]];
    let a4 = det(m0);
    let a3 = mixed(m0, c1);
    let c0 = mixed(m0, &k0);
    let c2 = mixed(m0, k2) + det(c1);
    let d0 = mixed(c1, &k0);
    let d2 = mixed(c1, k2);
    let e0 = det(&k0);
    let e2 = mixed(&k0, k2);
    let e4 = det(k2);
    [a4, a3, c0, c2, d0, d2, e0, e2, e4]
}

/// Δ3's coefficients `[h0, h1, h2]` from `[a4, A, c0, c2, d0, d2, e0, e2, e4]`:
/// Δ3 = a3 a2 a1 − a4 a1² − a3² a0 = v² (h0 + h1 v² + h2 v⁴).
#[inline(always)]
pub fn delta3_of<T: Real>(base: &[T; BASE]) -> [T; 3] {
    let [a4, a3, c0, c2, d0, d2, e0, e2, e4] = *base;
    let h0 = a3 * c0 * d0 - a4 * d0 * d0 - a3 * a3 * e0;
    let h1 = a3 * (c0 * d2 + c2 * d0) - a4 * 2.0 * d0 * d2 - a3 * a3 * e2;
    let h2 = a3 * c2 * d2 - a4 * d2 * d2 - a3 * a3 * e4;
    [h0, h1, h2]
}

/// A value computed on first use (`None` when its computation gives none).
struct Lazy<T, F: FnOnce() -> Option<T>> {
    make: Option<F>,
    value: Option<T>,
}

impl<T, F: FnOnce() -> Option<T>> Lazy<T, F> {
    fn new(make: F) -> Self {
        Lazy {
            make: Some(make),
            value: None,
        }
    }

    fn get(&mut self) -> Option<&T> {
        if let Some(f) = self.make.take() {
            self.value = f();
        }
        self.value.as_ref()
    }
}

impl Source {
    /// The twelve coefficients in double-double with their bounds, from the matrices as given (a
    /// [`Source::Params`] has its own, from the cancelled forms: `linear::precise_coefficients`).
    pub fn precise(&self) -> [Dd; 12] {
        match self {
            Source::Matrices(m, g) => {
                let e = m.map(|x| x.map(|r| r.map(Dd::exact)));
                coefficients_of(&e, Dd::exact(*g))
            }
            Source::Params(_) => [Dd::exact(f64::NAN); 12],
        }
    }

    /// The twelve coefficients exactly, from the matrices as given (a [`Source::Params`] has its
    /// own: `linear::exact_coefficients`).
    pub fn exact_coefficients(&self) -> Option<[Value; 12]> {
        match self {
            Source::Matrices(m, g) => crate::exact::scope(|| {
                let e = m.map(|x| x.map(|r| r.map(Exact::of)));
                coefficients_of(&e, Exact::of(*g)).map(Exact::value)
            })
            .ok(),
            Source::Params(_) => None,
        }
    }
}

/// Whether a coefficient's ball is good enough to keep (see [`SETTLED`]).
#[inline(always)]
fn is_settled(b: Ball) -> bool {
    b.r <= SETTLED * b.v.abs()
}

/// The ball of an exact value: its nearest `f64` and an ulp (0 for an exact zero).
fn ball_of_exact(x: &Value) -> Ball {
    let v = x.to_f64();
    Ball {
        v,
        r: if x.is_zero() {
            0.0
        } else {
            2.0 * f64::EPSILON * v.abs() + 5e-324
        },
    }
}

impl CharPoly {
    /// The characteristic polynomial of M0 s² + v C1 s + g K0 + v² K2, certified for these matrices
    /// as exact numbers.
    pub fn from_matrices(m0: &Mat2, c1: &Mat2, k0: &Mat2, k2: &Mat2, g: f64) -> Self {
        let m = [*m0, *c1, *k0, *k2];
        let exact = |k: &[[[f64; 2]; 2]; 4]| k.map(|x| x.map(|r| r.map(Ball::exact)));
        let base = base_coefficients_of(&exact(&m), Ball::exact(g));
        let source = Source::Matrices(m, g);
        CharPoly::settle(
            base,
            source,
            || None,
            || Some(source.precise()),
            || source.exact_coefficients(),
        )
    }

    /// The characteristic polynomial from its coefficients `[a4, A, c0, c2, d0, d2, e0, e2, e4]` as
    /// computed, with their bounds: each coefficient whose bound is more than [`SETTLED`] of its
    /// value is taken instead from `cancelled` (the same coefficients by formulas that cancel the
    /// structure's terms, where they settle it), else from `precise` (all twelve in double-double,
    /// [`coefficients_of`] order), else exactly (`exact`); then Δ3's, from them, and the same for
    /// each of those.
    pub fn settle(
        mut base: [Ball; BASE],
        source: Source,
        cancelled: impl FnOnce() -> Option<[Ball; BASE]>,
        precise: impl FnOnce() -> Option<[Dd; 12]>,
        exact: impl FnOnce() -> Option<[Value; 12]>,
    ) -> Self {
        let mut used_exact = false;
        let mut precise = Lazy::new(precise);
        let mut exact = Lazy::new(exact);
        // The coefficient k from double-double, else exactly.
        let mut better = |k: usize, used_exact: &mut bool| -> Option<Ball> {
            if let Some(b) = precise.get().map(|d| d[k].to_ball())
                && is_settled(b)
            {
                return Some(b);
            }
            let b = exact.get().map(|x| ball_of_exact(&x[k]));
            *used_exact |= b.is_some();
            b
        };
        if base.iter().any(|b| !is_settled(*b)) {
            let mut cancelled = Lazy::new(cancelled);
            for k in 0..BASE {
                if is_settled(base[k]) {
                    continue;
                }
                match cancelled.get().map(|c| c[k]) {
                    Some(b) if is_settled(b) => base[k] = b,
                    _ => {
                        if let Some(b) = better(k, &mut used_exact) {
                            base[k] = b;
                        }
                    }
                }
            }
        }
        let mut h = delta3_of(&base);
        for (k, hk) in h.iter_mut().enumerate() {
            if !is_settled(*hk)
                && let Some(b) = better(BASE + k, &mut used_exact)
            {
                *hk = b;
            }
        }
        CharPoly::from_balls(&base, &h, source, used_exact)
    }

    /// The characteristic polynomial of these coefficients and bounds.
    pub fn from_balls(base: &[Ball; BASE], h: &[Ball; 3], source: Source, exact: bool) -> Self {
        let [a4, a3, c0, c2, d0, d2, e0, e2, e4] = base.map(|b| b.v);
        let [h0, h1, h2] = h.map(|b| b.v);
        let mut radius = [0.0; 12];
        for (r, b) in radius.iter_mut().zip(base.iter().chain(h)) {
            *r = b.r;
        }
        CharPoly {
            a4,
            a3,
            a2: [c0, c2],
            a1: [d0, d2],
            a0: [e0, e2, e4],
            delta3: [h0, h1, h2],
            radius,
            source,
            exact,
            settled: base.iter().chain(h).all(|b| is_settled(*b)),
        }
    }

    /// Whether every ball is settled as it is: its bound at most [`SETTLED`] of its value.
    pub fn all_settled(balls: &[Ball]) -> bool {
        balls.iter().all(|b| is_settled(*b))
    }

    /// The coefficients in [`coefficients_of`] order.
    pub fn values(&self) -> [f64; 12] {
        let [c0, c2] = self.a2;
        let [d0, d2] = self.a1;
        let [e0, e2, e4] = self.a0;
        let [h0, h1, h2] = self.delta3;
        [self.a4, self.a3, c0, c2, d0, d2, e0, e2, e4, h0, h1, h2]
    }

    /// The coefficients with their bounds, in [`coefficients_of`] order.
    pub fn balls(&self) -> [Ball; 12] {
        let v = self.values();
        std::array::from_fn(|k| Ball {
            v: v[k],
            r: self.radius[k],
        })
    }

    /// The coefficients `[a0, a1, a2, a3, a4]` at speed `v` (m/s).
    #[inline]
    pub fn coefficients(&self, v: f64) -> [f64; 5] {
        let u = v * v;
        [
            self.a0[0] + u * (self.a0[1] + u * self.a0[2]),
            v * (self.a1[0] + u * self.a1[1]),
            self.a2[0] + u * self.a2[1],
            self.a3 * v,
            self.a4,
        ]
    }

    /// The coefficients `[a0, …, a4]` as polynomials in v.
    pub fn coefficient_polys(&self) -> [Poly; 5] {
        [
            Poly::new(&[self.a0[0], 0.0, self.a0[1], 0.0, self.a0[2]]),
            Poly::new(&[0.0, self.a1[0], 0.0, self.a1[1]]),
            Poly::new(&[self.a2[0], 0.0, self.a2[1]]),
            Poly::new(&[0.0, self.a3]),
            Poly::constant(self.a4),
        ]
    }

    /// The Hurwitz determinant Δ3 at speed `v`.
    #[inline]
    pub fn delta3_at(&self, v: f64) -> f64 {
        let u = v * v;
        u * (self.delta3[0] + u * (self.delta3[1] + u * self.delta3[2]))
    }

    /// The discriminant of the quartic in s, as a polynomial in u = v² (degree ≤ 6).
    ///
    /// It vanishes where the quartic has a repeated root; it changes sign where two real eigenvalues
    /// meet and become a complex pair (or back).
    pub fn discriminant_in_u(&self) -> Poly {
        let a = self.a4;
        let bb = self.a3; // b = v bb
        let c = Poly::new(&[self.a2[0], self.a2[1]]);
        let dd = Poly::new(&[self.a1[0], self.a1[1]]); // d = v dd
        let e = Poly::new(&[self.a0[0], self.a0[1], self.a0[2]]);
        let c2 = c.mul(&c);
        let c3 = c2.mul(&c);
        let d2 = dd.mul(&dd);
        let d3 = d2.mul(&dd);
        let e2 = e.mul(&e);
        let one = Poly::constant(1.0);
        let (a2, a3) = (a * a, a * a * a);
        let (b2, b3, b4) = (bb * bb, bb * bb * bb, bb * bb * bb * bb);
        // The classical discriminant of a s⁴ + b s³ + c s² + d s + e, with every b^i d^j (i + j even)
        // written as u^((i+j)/2) bb^i dd^j: a sum of (factor, X, Y, power of u) for factor X Y uᵏ.
        let terms = [
            (256.0 * a3, &e2, &e, 0),
            (-192.0 * a2 * bb, &dd, &e2, 1),
            (-128.0 * a2, &c2, &e2, 0),
            (144.0 * a2, &c.mul(&d2), &e, 1),
            (-27.0 * a2, &d2, &d2, 2),
            (144.0 * a * b2, &c, &e2, 1),
            (-6.0 * a * b2, &d2, &e, 2),
            (-80.0 * a * bb, &c2.mul(&dd), &e, 1),
            (18.0 * a * bb, &c, &d3, 2),
            (16.0 * a, &c2.mul(&c2), &e, 0),
            (-4.0 * a, &c3, &d2, 1),
            (-27.0 * b4, &e2, &one, 2),
            (18.0 * b3, &c.mul(&dd), &e, 2),
            (-4.0 * b3, &d3, &one, 3),
            (-4.0 * b2, &c3, &e, 1),
            (b2, &c2, &d2, 2),
        ];
        let mut disc = Poly::default();
        for (factor, x, y, k) in terms {
            disc.add_product(x, y, k, factor);
        }
        disc
    }

    /// The eigenvalues at speed `v` (m/s): the roots of the quartic, complex pairs adjacent (positive
    /// imaginary part first), otherwise in descending real part.
    #[inline]
    pub fn eigenvalues(&self, v: f64) -> [C64; 4] {
        let mut r = quartic_roots(self.coefficients(v));
        sort_roots(&mut r);
        r
    }

    /// Whether every coefficient (and Δ3's) is a finite number.
    pub fn is_finite(&self) -> bool {
        self.values().iter().all(|x| x.is_finite())
    }

    /// p(s, v) and ∂p/∂s(s, v) at a real `s` and speed `v`, with their rounding sizes: the sums of the
    /// absolute values of every monomial in s and v of each (the coefficients of p are themselves sums
    /// of terms in v), so that |p| ≤ a few eps × size means p is zero to rounding.
    pub fn eval_with_size(&self, s: f64, v: f64) -> ([f64; 2], [f64; 2]) {
        let u = v * v;
        let a = self.coefficients(v);
        let asize = [
            self.a0[0].abs() + u * (self.a0[1].abs() + u * self.a0[2].abs()),
            v.abs() * (self.a1[0].abs() + u * self.a1[1].abs()),
            self.a2[0].abs() + u * self.a2[1].abs(),
            (self.a3 * v).abs(),
            self.a4.abs(),
        ];
        let (mut p, mut ps, mut size, mut dsize) = (0.0, 0.0, 0.0, 0.0);
        for k in (0..5).rev() {
            ps = ps * s + p;
            dsize = dsize * s.abs() + size;
            p = p * s + a[k];
            size = size * s.abs() + asize[k];
        }
        ([p, ps], [size, dsize])
    }
}
