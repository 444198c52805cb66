//! The margins' polynomial conditions in u = v², built from the depressed quartic of p(s, v): where a
//! real eigenvalue equals a pair's real part (a kink), where a real eigenvalue is stationary in v,
//! where a pair's real part is stationary in v ([`super::extremes`] isolates their roots). Every
//! polynomial is fixed-size; the resultants are determinants of polynomial matrices, each sum of
//! products accumulated in place.

use crate::charpoly::CharPoly;
use crate::poly::Poly;

/// The depressed quartic t⁴ + p t² + q t + r of p(s, v)/a4, s = t − β v/4, as polynomials in u = v²
/// (q = v q̂(u)).
pub(super) struct Depressed {
    pub(super) beta: f64,
    pub(super) p: Poly,
    pub(super) qh: Poly,
    pub(super) r: Poly,
}

impl Depressed {
    pub(super) fn of(cp: &CharPoly) -> Depressed {
        let a4 = cp.a4;
        let beta = cp.a3 / a4;
        let [c0, c2] = cp.a2.map(|x| x / a4);
        let [d0, d2] = cp.a1.map(|x| x / a4);
        let [e0, e2, e4] = cp.a0.map(|x| x / a4);
        let b2 = beta * beta;
        Depressed {
            beta,
            p: Poly::new(&[c0, c2 - 3.0 * b2 / 8.0]),
            qh: Poly::new(&[d0 - 0.5 * beta * c0, d2 - 0.5 * beta * c2 + b2 * beta / 8.0]),
            r: Poly::new(&[
                e0,
                e2 - 0.25 * beta * d0 + b2 * c0 / 16.0,
                e4 - 0.25 * beta * d2 + b2 * c2 / 16.0 - 3.0 * b2 * b2 / 256.0,
            ]),
        }
    }

    /// ∏ over ordered pairs k ≠ l of (3 tₖ + tₗ) = ∏ (2λₖ − λᵢ − λⱼ): zero where a root equals the
    /// mean of two others (a real eigenvalue at the real part of a pair), as a polynomial in u:
    /// 1296 p⁴r + 972 p³q² − 28800 p²r² − 5040 p q² r + 9261 q⁴ + 160000 r³, with q² = u q̂².
    pub(super) fn kink_poly(&self) -> Poly {
        let (p, r) = (&self.p, &self.r);
        let q2 = self.qh.mul(&self.qh).times_x();
        let p2 = p.mul(p);
        let r2 = r.mul(r);
        let terms = [
            p2.mul(&p2).mul(r).scale(1296.0),
            p2.mul(p).mul(&q2).scale(972.0),
            p2.mul(&r2).scale(-28800.0),
            p.mul(&q2).mul(r).scale(-5040.0),
            q2.mul(&q2).scale(9261.0),
            r2.mul(r).scale(160000.0),
        ];
        terms.iter().fold(Poly::default(), |acc, t| acc.add(t))
    }

    /// The resultant of the depressed quartic and K(t) = β t³ + p′ t² + (β p/2 + q′) t + (β q/4 + r′)
    /// (′ = d/dv), as a polynomial in u: zero where a root s = t − β v/4 has ds/dv = 0. Every
    /// coefficient is even or odd in v, and so is every entry of the resultant's matrix: they are
    /// carried as polynomials in u with a parity ([`Graded`]), which is the same arithmetic as in v
    /// without the zero coefficients.
    pub(super) fn stationary_real_poly(&self) -> Poly {
        let p = Graded::even(self.p);
        let q = Graded::odd(self.qh);
        let r = Graded::even(self.r);
        let b = self.beta;
        let k = [
            q.scale(0.25 * b).add(&r.dv()),
            p.scale(0.5 * b).add(&q.dv()),
            p.dv(),
            Graded::even(Poly::constant(b)),
        ];
        let res = resultant_monic(&[r, q, p, Graded::default()], &k);
        debug_assert!(!res.odd || res.p.is_zero());
        res.p
    }

    /// The condition of a stationary real part of a pair, as a polynomial in u (degree ≤ 15).
    ///
    /// With y a root of the resolvent cubic R(y, u) = y³ − s₁y² + s₂y − s₃ (the three values of
    /// (λᵢ + λⱼ)(λₖ + λₗ)), the real part of the pair i, j is stationary where
    /// 4u ẏ² − 2β²u ẏ + β² y = 0 (ẏ = dy/du = −R_u/R_y); times R_y² this is
    /// M = 4u R_u² + 2β²u R_u R_y + β² y R_y², and the condition is the resultant of R and M in y.
    pub(super) fn stationary_pair_poly(&self) -> Poly {
        // The elementary symmetric functions of the roots of p(s, v)/a4: e1 = −β v, e2 = C,
        // e3 = −v D̂, e4 = E, with C, D̂, E recovered from p, q̂, r.
        let b = self.beta;
        let b2 = b * b;
        let u = Poly::new(&[0.0, 1.0]);
        // Undepressed: C = p + 3β²u/8, D̂ = q̂ + βC/2 − β³u/8, E = r + βuD̂/4 − β²uC/16 + 3β⁴u²/256.
        let cc = self.p.add(&u.scale(3.0 * b2 / 8.0));
        let dd = self.qh.add(&cc.scale(0.5 * b)).sub(&u.scale(b2 * b / 8.0));
        let ee = self
            .r
            .add(&dd.times_x().scale(0.25 * b))
            .sub(&cc.times_x().scale(b2 / 16.0))
            .add(&Poly::new(&[0.0, 0.0, 3.0 * b2 * b2 / 256.0]));
        let s1 = cc.scale(2.0);
        let s2 = cc.mul(&cc).add(&dd.times_x().scale(b)).sub(&ee.scale(4.0));
        let s3 = cc
            .mul(&dd)
            .scale(b)
            .sub(&ee.scale(b2))
            .sub(&dd.mul(&dd))
            .times_x();
        let ru = [
            s3.derivative().scale(-1.0),
            s2.derivative(),
            s1.derivative().scale(-1.0),
        ];
        let ry = [s2, s1.scale(-2.0), Poly::constant(3.0)];
        // M = 4u R_u² + 2β²u R_u R_y + β² y R_y², each product of quadratics in y accumulated
        // coefficient by coefficient (the squares' cross terms once, doubled).
        let mut m = [Poly::default(); 6];
        for i in 0..3 {
            for j in 0..3 {
                m[i + j].add_product(&ru[i], &ry[j], 1, 2.0 * b2);
                if j >= i {
                    let twice = if i == j { 1.0 } else { 2.0 };
                    m[i + j].add_product(&ru[i], &ru[j], 1, 4.0 * twice);
                    m[i + j + 1].add_product(&ry[i], &ry[j], 0, b2 * twice);
                }
            }
        }
        resultant_monic(&[s3.scale(-1.0), s2, s1.scale(-1.0)], &m)
    }
}

/// The arithmetic the resultants need, on polynomials ([`Poly`]) and on polynomials with a parity
/// in v ([`Graded`]).
pub(super) trait Ring: Copy + Default {
    /// `self += sign · a · b` in place.
    fn add_product(&mut self, a: &Self, b: &Self, sign: f64);
}

impl Ring for Poly {
    #[inline]
    fn add_product(&mut self, a: &Self, b: &Self, sign: f64) {
        Poly::add_product(self, a, b, 0, sign)
    }
}

/// v^odd · p(u), u = v²: a polynomial in v that is even or odd, held by its nonzero coefficients.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Graded {
    p: Poly,
    odd: bool,
}

impl Graded {
    fn even(p: Poly) -> Graded {
        Graded { p, odd: false }
    }

    fn odd(p: Poly) -> Graded {
        Graded { p, odd: true }
    }

    /// d/dv: v^{2j} → 2j v^{2j−1}, v^{2j+1} → (2j + 1) v^{2j}, each coefficient times its power of v
    /// as the polynomial in v would have it.
    fn dv(&self) -> Graded {
        let c = self.p.coeffs();
        let mut out = [0.0; crate::poly::CAPACITY];
        if self.odd {
            for (j, x) in c.iter().enumerate() {
                out[j] = x * (2 * j + 1) as f64;
            }
            Graded::even(Poly::new(&out[..c.len()]))
        } else {
            for (j, x) in c.iter().enumerate().skip(1) {
                out[j - 1] = x * (2 * j) as f64;
            }
            Graded::odd(Poly::new(&out[..c.len().saturating_sub(1)]))
        }
    }

    /// The sum of two of the same parity (or with a zero).
    fn add(&self, o: &Graded) -> Graded {
        if o.p.is_zero() {
            return *self;
        }
        if self.p.is_zero() {
            return *o;
        }
        debug_assert_eq!(self.odd, o.odd, "adding an even and an odd polynomial in v");
        Graded {
            p: self.p.add(&o.p),
            odd: self.odd,
        }
    }

    fn scale(&self, k: f64) -> Graded {
        Graded {
            p: self.p.scale(k),
            odd: self.odd,
        }
    }
}

impl Ring for Graded {
    #[inline]
    fn add_product(&mut self, a: &Self, b: &Self, sign: f64) {
        if a.p.is_zero() || b.p.is_zero() {
            return;
        }
        let odd = a.odd != b.odd;
        debug_assert!(self.p.is_zero() || self.odd == odd);
        if self.p.is_zero() {
            self.odd = odd;
        }
        // v · v = u: an odd times an odd is shifted by one power of u.
        self.p
            .add_product(&a.p, &b.p, usize::from(a.odd && b.odd), sign);
    }
}

/// ∏ g(xₖ) over the roots xₖ of the monic polynomial xⁿ + f[n−1] xⁿ⁻¹ + … + f[0] (n = `f.len()` ≤ 4),
/// for g = Σ g[j] xʲ: the resultant of f and g, as the determinant of multiplication by g modulo f.
/// The coefficients are themselves polynomials (in the speed), so the result is one too.
pub(super) fn resultant_monic<R: Ring>(f: &[R], g: &[R]) -> R {
    let n = f.len();
    debug_assert!((1..=4).contains(&n) && g.len() <= 8);
    // g mod f.
    let mut r = [R::default(); 8];
    r[..g.len()].copy_from_slice(g);
    for m in (n..g.len()).rev() {
        let top = r[m];
        for i in 0..n {
            r[m - n + i].add_product(&top, &f[i], -1.0);
        }
        r[m] = R::default();
    }
    // Columns: g xʲ mod f, each from the one before in place (column j + 1 is x times column j,
    // reduced by its top entry times f).
    let mut a = [[R::default(); 4]; 4];
    for (row, x) in a.iter_mut().zip(&r[..n]) {
        row[0] = *x;
    }
    for j in 1..n {
        let top = a[n - 1][j - 1];
        a[0][j].add_product(&top, &f[0], -1.0);
        for i in 1..n {
            a[i][j] = a[i - 1][j - 1];
            a[i][j].add_product(&top, &f[i], -1.0);
        }
    }
    det(&a, n)
}

/// The determinant of the leading n × n block (n ≤ 4) of a matrix of polynomials, by cofactors
/// along the first row, the 2 × 2 minors of the last two rows shared, each sum of products
/// accumulated in place.
fn det<R: Ring>(a: &[[R; 4]; 4], n: usize) -> R {
    // The 2 × 2 minor of rows r0, r1 and columns c0 < c1.
    let d2 = |r0: usize, r1: usize, c0: usize, c1: usize| {
        let mut out = R::default();
        out.add_product(&a[r0][c0], &a[r1][c1], 1.0);
        out.add_product(&a[r0][c1], &a[r1][c0], -1.0);
        out
    };
    match n {
        1 => a[0][0],
        2 => d2(0, 1, 0, 1),
        3 => {
            let mut out = R::default();
            out.add_product(&a[0][0], &d2(1, 2, 1, 2), 1.0);
            out.add_product(&a[0][1], &d2(1, 2, 0, 2), -1.0);
            out.add_product(&a[0][2], &d2(1, 2, 0, 1), 1.0);
            out
        }
        _ => {
            // m[c0][c1]: the minor of rows 2, 3 and columns c0 < c1.
            let mut m = [[R::default(); 4]; 4];
            for (c0, row) in m.iter_mut().enumerate() {
                for (c1, x) in row.iter_mut().enumerate().skip(c0 + 1) {
                    *x = d2(2, 3, c0, c1);
                }
            }
            // The 3 × 3 minor of rows 1, 2, 3 without column j.
            let minor = |j: usize| {
                const OTHERS: [[usize; 3]; 4] = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]];
                let [x, y, z] = OTHERS[j];
                let mut out = R::default();
                out.add_product(&a[1][x], &m[y][z], 1.0);
                out.add_product(&a[1][y], &m[x][z], -1.0);
                out.add_product(&a[1][z], &m[x][y], 1.0);
                out
            };
            let mut out = R::default();
            for (j, x) in a[0].iter().enumerate() {
                out.add_product(x, &minor(j), if j % 2 == 0 { 1.0 } else { -1.0 });
            }
            out
        }
    }
}
