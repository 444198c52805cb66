//! An independent oracle for the certified signs: the linearized bicycle of Meijaard et al. (2007),
//! Appendix A, transcribed again here from the paper and evaluated in 320-bit floating point
//! (`astro-float`, about 96 digits, with its own sine and cosine) on the same `f64` inputs. It shares
//! no code with the engine: the characteristic polynomial at a speed is expanded directly from the
//! 2×2 determinant det(M0 s² + v C1 s + g K0 + v² K2), not from the engine's polynomials in v.
//!
//! A value whose magnitude is below 2⁻²⁰⁰ of its size (the sum of the magnitudes of its terms) is
//! zero to 60 digits: the oracle calls it zero.

use std::cmp::Ordering;
use std::ops::{Add, Div, Mul, Neg, Sub};

use astro_float::{BigFloat, Consts, RoundingMode};

/// Bits of the oracle's arithmetic.
const P: usize = 320;
const RM: RoundingMode = RoundingMode::ToEven;

/// A 320-bit number with the standard operators.
#[derive(Clone, Debug)]
pub struct B(BigFloat);

impl B {
    pub fn of(x: f64) -> B {
        B(BigFloat::from_f64(x, P))
    }
    fn abs(&self) -> B {
        B(self.0.abs())
    }
    fn sign(&self) -> Ordering {
        if self.0.is_zero() {
            Ordering::Equal
        } else if self.0.is_negative() {
            Ordering::Less
        } else {
            Ordering::Greater
        }
    }
    fn lt(&self, o: &B) -> bool {
        self.0.cmp(&o.0) == Some(-1)
    }
    /// The sign, zero where |self| < 2⁻²⁰⁰ `size`.
    pub fn sign_at(&self, size: &B) -> Ordering {
        let tiny = size.clone() * B(BigFloat::from_f64(2f64.powi(-200), P));
        if self.abs().lt(&tiny) || self.0.is_zero() {
            Ordering::Equal
        } else {
            self.sign()
        }
    }
    pub fn to_f64(&self) -> f64 {
        format!("{}", self.0).parse().unwrap_or(f64::NAN)
    }
}

impl Add for B {
    type Output = B;
    fn add(self, o: B) -> B {
        B(self.0.add(&o.0, P, RM))
    }
}
impl Sub for B {
    type Output = B;
    fn sub(self, o: B) -> B {
        B(self.0.sub(&o.0, P, RM))
    }
}
impl Mul for B {
    type Output = B;
    fn mul(self, o: B) -> B {
        B(self.0.mul(&o.0, P, RM))
    }
}
impl Div for B {
    type Output = B;
    fn div(self, o: B) -> B {
        B(self.0.div(&o.0, P, RM))
    }
}
impl Neg for B {
    type Output = B;
    fn neg(self) -> B {
        B(self.0.neg())
    }
}

fn b(x: f64) -> B {
    B::of(x)
}

/// The four matrices of the benchmark equations, each entry as the oracle's number, and g.
pub struct Model {
    m0: [[B; 2]; 2],
    c1: [[B; 2]; 2],
    k0: [[B; 2]; 2],
    k2: [[B; 2]; 2],
    g: B,
}

/// Appendix A of Meijaard et al. (2007), eqs. (A1)–(A27), for the 25 parameters and g in the
/// order w, c, λ, g, rR, mR, IRxx, IRyy, xB, zB, mB, IBxx, IByy, IBzz, IBxz, xH, zH, mH, IHxx, IHyy,
/// IHzz, IHxz, rF, mF, IFxx, IFyy.
#[allow(non_snake_case)]
pub fn model(p: &[f64; 26]) -> Model {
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
        _,
        IBzz,
        IBxz,
        xH,
        zH,
        mH,
        IHxx,
        _,
        IHzz,
        IHxz,
        rF,
        mF,
        IFxx,
        IFyy,
    ] = p.map(b);
    let mut cc = Consts::new().unwrap();
    let sl = B(lam.0.sin(P, RM, &mut cc));
    let cl = B(lam.0.cos(P, RM, &mut cc));
    let zero = || b(0.0);
    // (A1)–(A8): the whole bicycle about the rear contact.
    let mT = mR.clone() + mB.clone() + mH.clone() + mF.clone();
    let xT =
        (xB.clone() * mB.clone() + xH.clone() * mH.clone() + w.clone() * mF.clone()) / mT.clone();
    let zT = (-(rR.clone() * mR.clone()) + zB.clone() * mB.clone() + zH.clone() * mH.clone()
        - rF.clone() * mF.clone())
        / mT.clone();
    let ITxx = IRxx.clone()
        + IBxx.clone()
        + IHxx.clone()
        + IFxx.clone()
        + mR.clone() * rR.clone() * rR.clone()
        + mB.clone() * zB.clone() * zB.clone()
        + mH.clone() * zH.clone() * zH.clone()
        + mF.clone() * rF.clone() * rF.clone();
    let ITxz = IBxz.clone() + IHxz.clone()
        - mB.clone() * xB.clone() * zB.clone()
        - mH.clone() * xH.clone() * zH.clone()
        + mF.clone() * w.clone() * rF.clone();
    let ITzz = IRxx.clone()
        + IBzz.clone()
        + IHzz.clone()
        + IFxx.clone()
        + mB.clone() * xB.clone() * xB.clone()
        + mH.clone() * xH.clone() * xH.clone()
        + mF.clone() * w.clone() * w.clone();
    // (A9)–(A14): the front assembly.
    let mA = mH.clone() + mF.clone();
    let xA = (xH.clone() * mH.clone() + w.clone() * mF.clone()) / mA.clone();
    let zA = (zH.clone() * mH.clone() - rF.clone() * mF.clone()) / mA.clone();
    let sq = |x: B| x.clone() * x;
    let IAxx = IHxx.clone()
        + IFxx.clone()
        + mH.clone() * sq(zH.clone() - zA.clone())
        + mF.clone() * sq(rF.clone() + zA.clone());
    let IAxz = IHxz - mH.clone() * (xH.clone() - xA.clone()) * (zH.clone() - zA.clone())
        + mF.clone() * (w.clone() - xA.clone()) * (rF.clone() + zA.clone());
    let IAzz =
        IHzz + IFxx + mH.clone() * sq(xH - xA.clone()) + mF.clone() * sq(w.clone() - xA.clone());
    // (A15)–(A19): about the steer axis.
    let uA = (xA.clone() - w.clone() - c.clone()) * cl.clone() - zA.clone() * sl.clone();
    let IAll = mA.clone() * uA.clone() * uA.clone()
        + IAxx.clone() * sl.clone() * sl.clone()
        + b(2.0) * IAxz.clone() * sl.clone() * cl.clone()
        + IAzz.clone() * cl.clone() * cl.clone();
    let IAlx =
        -(mA.clone() * uA.clone() * zA.clone()) + IAxx * sl.clone() + IAxz.clone() * cl.clone();
    let IAlz = mA.clone() * uA.clone() * xA.clone() + IAxz * sl.clone() + IAzz * cl.clone();
    // (A20)–(A23).
    let mu = c / w.clone() * cl.clone();
    let spin = |i: B, r: B| if i.0.is_zero() { zero() } else { i / r };
    let SR = spin(IRyy, rR);
    let SF = spin(IFyy, rF);
    let ST = SR + SF.clone();
    let SA = mA * uA + mu.clone() * mT.clone() * xT;
    // (A24)–(A27).
    let m12 = IAlx + mu.clone() * ITxz.clone();
    let m0 = [
        [ITxx, m12.clone()],
        [
            m12,
            IAll + b(2.0) * mu.clone() * IAlz.clone() + mu.clone() * mu.clone() * ITzz.clone(),
        ],
    ];
    let k0 = [
        [mT.clone() * zT.clone(), -SA.clone()],
        [-SA.clone(), -(SA.clone() * sl.clone())],
    ];
    let k2 = [
        [
            zero(),
            (ST.clone() - mT.clone() * zT.clone()) / w.clone() * cl.clone(),
        ],
        [
            zero(),
            (SA.clone() + SF.clone() * sl) / w.clone() * cl.clone(),
        ],
    ];
    let c1 = [
        [
            zero(),
            mu.clone() * ST.clone() + SF.clone() * cl.clone() + ITxz / w.clone() * cl.clone()
                - mu.clone() * mT * zT,
        ],
        [
            -(mu.clone() * ST.clone() + SF * cl.clone()),
            IAlz / w.clone() * cl.clone() + mu.clone() * SA + mu * ITzz / w * cl,
        ],
    ];
    Model { m0, c1, k0, k2, g }
}

impl Model {
    /// The coefficients a0 … a4 of det(M0 s² + v C1 s + g K0 + v² K2) at `v`, with their sizes.
    pub fn charpoly_at(&self, v: f64) -> ([B; 5], [B; 5]) {
        let v = b(v);
        // Each entry as a polynomial in s: [s⁰, s¹, s²].
        let entry = |i: usize, j: usize| -> [B; 3] {
            [
                self.g.clone() * self.k0[i][j].clone()
                    + v.clone() * v.clone() * self.k2[i][j].clone(),
                v.clone() * self.c1[i][j].clone(),
                self.m0[i][j].clone(),
            ]
        };
        let (p11, p12, p21, p22) = (entry(0, 0), entry(0, 1), entry(1, 0), entry(1, 1));
        let mut a: [B; 5] = std::array::from_fn(|_| b(0.0));
        let mut size: [B; 5] = std::array::from_fn(|_| b(0.0));
        for i in 0..3 {
            for j in 0..3 {
                let x = p11[i].clone() * p22[j].clone();
                let y = p12[i].clone() * p21[j].clone();
                size[i + j] = size[i + j].clone() + x.abs() + y.abs();
                a[i + j] = a[i + j].clone() + x - y;
            }
        }
        (a, size)
    }

    /// The signs of the five Hurwitz conditions at `v` (v ≠ 0), in the order a3, a2, a1, a0, Δ3,
    /// zero where zero to 60 digits.
    pub fn hurwitz_signs(&self, v: f64) -> [Ordering; 5] {
        let (a, s) = self.charpoly_at(v);
        conditions(&a, &s)
    }

    /// The signs of the Hurwitz conditions of p(s + σ) at `v`: b4, b3, b2, b1, b0 and
    /// b3 b2 b1 − b4 b1² − b3² b0 (all positive: every eigenvalue's real part is below σ).
    pub fn shifted_signs(&self, v: f64, sigma: f64) -> [Ordering; 6] {
        let (a, s) = self.charpoly_at(v);
        let sig = b(sigma);
        let abs_sig = sig.abs();
        let (mut c, mut cs) = (a.clone(), s.clone());
        for k in 0..4 {
            for i in (k..4).rev() {
                c[i] = c[i].clone() + sig.clone() * c[i + 1].clone();
                cs[i] = cs[i].clone() + abs_sig.clone() * cs[i + 1].clone();
            }
        }
        let [b0, b1, b2, b3, b4] = c;
        let [s0, s1, s2, s3, s4] = cs;
        let d = b3.clone() * b2.clone() * b1.clone()
            - b4.clone() * b1.clone() * b1.clone()
            - b3.clone() * b3.clone() * b0.clone();
        let ds = s3.clone() * s2.clone() * s1.clone()
            + s4.clone() * s1.clone() * s1.clone()
            + s3.clone() * s3.clone() * s0.clone();
        [
            b4.sign_at(&s4),
            b3.sign_at(&s3),
            b2.sign_at(&s2),
            b1.sign_at(&s1),
            b0.sign_at(&s0),
            d.sign_at(&ds),
        ]
    }
}

/// The signs of a3, a2, a1, a0 and Δ3 = a3 a2 a1 − a4 a1² − a3² a0 from the coefficients and sizes.
fn conditions(a: &[B; 5], s: &[B; 5]) -> [Ordering; 5] {
    let d = a[3].clone() * a[2].clone() * a[1].clone()
        - a[4].clone() * a[1].clone() * a[1].clone()
        - a[3].clone() * a[3].clone() * a[0].clone();
    let ds = s[3].clone() * s[2].clone() * s[1].clone()
        + s[4].clone() * s[1].clone() * s[1].clone()
        + s[3].clone() * s[3].clone() * s[0].clone();
    [
        a[3].sign_at(&s[3]),
        a[2].sign_at(&s[2]),
        a[1].sign_at(&s[1]),
        a[0].sign_at(&s[0]),
        d.sign_at(&ds),
    ]
}

/// The first bits of the oracle against the published benchmark values: the matrices of
/// `shared`'s reference to 14 digits (checked in `certify.rs`).
pub fn matrices_f64(p: &[f64; 26]) -> [[[f64; 2]; 2]; 4] {
    let m = model(p);
    let f = |x: &[[B; 2]; 2]| -> [[f64; 2]; 2] {
        [
            [x[0][0].to_f64(), x[0][1].to_f64()],
            [x[1][0].to_f64(), x[1][1].to_f64()],
        ]
    };
    [f(&m.m0), f(&m.c1), f(&m.k0), f(&m.k2)]
}
