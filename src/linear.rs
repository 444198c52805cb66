//! Benchmark parameters → the matrices of the linearized equations of motion
//!
//! `M0 q̈ + v C1 q̇ + (g K0 + v² K2) q = f`, q = [φ, δ] (lean, steer), in the benchmark convention of
//! Meijaard, Papadopoulos, Ruina & Schwab (2007), Appendix A, eqs. (A1)–(A27).
//! K0 is returned without g, as in the paper.

use crate::ball::{Ball, Dd, Mag, radius};
use crate::benchmark::Benchmark;
pub use crate::charpoly::Mat2;
use crate::charpoly::{BASE, CharPoly, Source, base_coefficients_of, coefficients_of, delta3_of};
use crate::dual::Real;
use crate::exact::{self, Exact, Unsupported, Value};
use serde::Serialize;

/// The four matrices of the linearized bicycle, benchmark convention (steer right positive, K0 without g).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct Matrices {
    /// Mass matrix M0 (kg m², kg m², kg m²).
    pub M0: Mat2,
    /// Velocity-dependent damping-like matrix C1, multiplied by v (kg m).
    pub C1: Mat2,
    /// Gravity-dependent stiffness matrix K0, multiplied by g (kg m).
    pub K0: Mat2,
    /// Velocity-dependent stiffness matrix K2, multiplied by v² (kg).
    pub K2: Mat2,
    /// Gravitational acceleration g (m/s²), carried along so the matrices fully describe the equations.
    pub g: f64,
    /// Where the matrices come from, for the certified signs of their characteristic polynomial.
    #[serde(skip)]
    provenance: Provenance,
}

/// The exact inputs of a [`Matrices`] and the rounding bounds of its entries.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Provenance {
    /// The benchmark parameters and g they were computed from; `None` for matrices given as they
    /// are ([`Matrices::given`]), which are then their own exact inputs.
    params: Option<[f64; Benchmark::COUNT]>,
    /// Each entry's size ([`Mag`]: the a-priori bound of its rounding is `ball::radius` of it),
    /// `[M0, C1, K0, K2]`.
    size: [Mat2; 4],
}

impl Matrices {
    /// The matrices of the benchmark equations for the parameters `p` (Meijaard et al. 2007, Appendix A).
    ///
    /// Sums of several terms are accumulated with compensation (Neumaier), so the large entries
    /// (ITxx ≈ 81 kg m² for the benchmark) come out correctly rounded rather than an ulp off.
    #[allow(non_snake_case)]
    pub fn from_benchmark(p: &Benchmark) -> Self {
        let params = p.to_array();
        let ([M0, C1, K0, K2], g) = appendix_a(&params);
        // The sizes of the same formulas, for the a-priori bound of their rounding.
        let (size, _) = appendix_a(&params.map(|x| Mag(x.abs())));
        Matrices {
            M0,
            C1,
            K0,
            K2,
            g,
            provenance: Provenance {
                params: Some(params),
                size: size.map(|x| x.map(|r| r.map(|m| m.0))),
            },
        }
    }

    /// Matrices given as they are (not from benchmark parameters): their characteristic
    /// polynomial's signs are certified for these numbers.
    #[allow(non_snake_case)]
    pub fn given(M0: Mat2, C1: Mat2, K0: Mat2, K2: Mat2, g: f64) -> Self {
        Matrices {
            M0,
            C1,
            K0,
            K2,
            g,
            provenance: Provenance {
                params: None,
                size: [[[0.0; 2]; 2]; 4],
            },
        }
    }

    /// The matrices in JBike6's printed convention: steer left positive (off-diagonal entries negated)
    /// and K0 multiplied by g. Returns `[M0, C1, g K0, K2]`.
    pub fn jbike6_convention(&self) -> [Mat2; 4] {
        let flip = |m: &Mat2| [[m[0][0], -m[0][1]], [-m[1][0], m[1][1]]];
        let gk0 = [
            [self.g * self.K0[0][0], self.g * self.K0[0][1]],
            [self.g * self.K0[1][0], self.g * self.K0[1][1]],
        ];
        [flip(&self.M0), flip(&self.C1), flip(&gk0), flip(&self.K2)]
    }

    /// The determinant of the mass matrix (kg² m⁴); the equations are regular only where it is positive.
    pub fn det_m0(&self) -> f64 {
        self.M0[0][0] * self.M0[1][1] - self.M0[0][1] * self.M0[1][0]
    }
}

impl CharPoly {
    /// The characteristic polynomial of the equations with matrices `m` (and their g), certified
    /// for the benchmark parameters they come from (or for the matrices themselves, where given).
    ///
    /// The coefficients are the matrices' determinants and mixed determinants
    /// ([`base_coefficients_of`]), with the a-priori bounds of their rounding ([`Mag`]); a
    /// coefficient whose bound is not small
    /// beside it (a residue of terms that cancel) is computed again by [`cancelled_coefficients`],
    /// whose structural zeros are exact, or else in exact arithmetic ([`exact_coefficients`]).
    pub fn new(m: &Matrices) -> Self {
        let Some(params) = m.provenance.params else {
            return CharPoly::from_matrices(&m.M0, &m.C1, &m.K0, &m.K2, m.g);
        };
        // The coefficients as the matrices give them, with the a-priori bound of their rounding
        // from their sizes (the matrices' formulas and these, at most `ball::DEPTH` deep); where
        // that leaves a coefficient unsettled, the running bound of the same formulas (`Ball`),
        // tighter and dearer, before the cancelled forms and more precision.
        let values = base_coefficients_of(&[m.M0, m.C1, m.K0, m.K2], m.g);
        let sizes = base_coefficients_of(
            &m.provenance.size.map(|x| x.map(|r| r.map(Mag))),
            Mag(m.g.abs()),
        );
        let mut base: [Ball; BASE] = std::array::from_fn(|k| Ball {
            v: values[k],
            r: radius(sizes[k].0),
        });
        let source = Source::Params(params);
        let h = delta3_of(&base);
        if CharPoly::all_settled(&base) && CharPoly::all_settled(&h) {
            return CharPoly::from_balls(&base, &h, source, false);
        }
        // The running bound: Appendix A's parts once, for the matrices' determinants and, where
        // those leave a residue, the cancelled forms.
        let q = parts(&params.map(Ball::exact));
        base = base_coefficients_of(&q.matrices(), q.g);
        CharPoly::settle(
            base,
            source,
            || Some(cancelled_coefficients(&q)),
            || Some(precise_coefficients(&source)),
            || exact_coefficients(&source).ok(),
        )
    }
}

/// The twelve coefficients of the characteristic polynomial of `source` in double-double with
/// rigorous bounds ([`Dd`]), from the cancelled forms, in [`coefficients_of`] order.
pub fn precise_coefficients(source: &Source) -> [Dd; 12] {
    match source {
        Source::Params(p) => {
            let base = cancelled_coefficients(&parts(&p.map(Dd::exact)));
            let [h0, h1, h2] = delta3_of(&base);
            let [a4, a3, c0, c2, d0, d2, e0, e2, e4] = base;
            [a4, a3, c0, c2, d0, d2, e0, e2, e4, h0, h1, h2]
        }
        Source::Matrices(..) => source.precise(),
    }
}

/// The twelve coefficients of the characteristic polynomial of `source`, exactly (see
/// [`crate::exact`]), in [`coefficients_of`] order.
///
/// # Errors
///
/// [`Unsupported`] only if the formulas divided by a number that depends on λ or is zero (a
/// design with no front mass, say, which the validity rules refuse).
pub fn exact_coefficients(source: &Source) -> Result<[Value; 12], Unsupported> {
    exact::scope(|| match source {
        Source::Params(p) => {
            let base = cancelled_coefficients(&parts(&p.map(Exact::of)));
            let [h0, h1, h2] = delta3_of(&base);
            let [a4, a3, c0, c2, d0, d2, e0, e2, e4] = base;
            [a4, a3, c0, c2, d0, d2, e0, e2, e4, h0, h1, h2].map(Exact::value)
        }
        Source::Matrices(m, g) => {
            let e = |k: &[Mat2; 4]| k.map(|x| x.map(|r| r.map(Exact::of)));
            coefficients_of(&e(m), Exact::of(*g)).map(Exact::value)
        }
    })
}

/// Appendix A of Meijaard et al. (2007): the matrices `[M0, C1, K0, K2]` and g from the parameters
/// in [`Benchmark::NAMES`] order, in any [`Real`] arithmetic: `f64` for the numbers
/// ([`Matrices::from_benchmark`], with [`Ball`] for their rounding bounds), [`crate::dual::Dual`]
/// for their exact partial derivatives (`stability::sensitivity`). (IByy and IHyy do not enter the
/// lateral equations.)
pub fn appendix_a<T: Real>(p: &[T; Benchmark::COUNT]) -> ([[[T; 2]; 2]; 4], T) {
    let q = parts(p);
    (q.matrices(), q.g)
}

/// The quantities of Appendix A that the matrices are made of.
#[allow(non_snake_case)]
pub struct Parts<T> {
    w: T,
    g: T,
    sl: T,
    cl: T,
    ITxx: T,
    zT_mT: T,
    SF: T,
    ST: T,
    SA: T,
    M0_12: T,
    M0_22: T,
    /// C1's entries; C1₁₁ = 0.
    C1_12: T,
    C1_21: T,
    C1_22: T,
    /// K2's second column; its first is zero.
    K2_12: T,
    K2_22: T,
    /// The terms of C1₁₂ that C1₂₁ does not cancel: C1₁₂ + C1₂₁ = ITxz cos λ / w − μ zT mT, the
    /// gyroscopic terms μ ST + SF cos λ dropped.
    C1_sum: T,
}

/// The quantities of Appendix A, eqs. (A1)–(A27), from the parameters in [`Benchmark::NAMES`] order.
#[allow(non_snake_case)]
pub fn parts<T: Real>(p: &[T; Benchmark::COUNT]) -> Parts<T> {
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
        _IByy,
        IBzz,
        IBxz,
        xH,
        zH,
        mH,
        IHxx,
        _IHyy,
        IHzz,
        IHxz,
        rF,
        mF,
        IFxx,
        IFyy,
    ] = *p;
    let (sl, cl) = lam.sin_cos();

    // (A1)-(A6): centre of mass (times the total mass) and inertia of the whole bicycle about the
    // rear contact; the wheels are axisymmetric, IRzz = IRxx and IFzz = IFxx.
    let xT_mT = T::sum(&[xB * mB, xH * mH, w * mF]);
    let zT_mT = T::sum(&[-rR * mR, zB * mB, zH * mH, -rF * mF]);
    let ITxx = T::sum(&[
        IRxx,
        IBxx,
        IHxx,
        IFxx,
        mR * rR * rR,
        mB * zB * zB,
        mH * zH * zH,
        mF * rF * rF,
    ]);
    let ITxz = T::sum(&[IBxz, IHxz, -mB * xB * zB, -mH * xH * zH, mF * w * rF]);
    let ITzz = T::sum(&[
        IRxx,
        IBzz,
        IHzz,
        IFxx,
        mB * xB * xB,
        mH * xH * xH,
        mF * w * w,
    ]);

    // (A9)-(A14): the front assembly A = H + F.
    let mA = mH + mF;
    let (xA, zA) = if mA.re() > 0.0 {
        (
            T::sum(&[xH * mH, w * mF]) / mA,
            T::sum(&[zH * mH, -rF * mF]) / mA,
        )
    } else {
        (T::cst(0.0), T::cst(0.0))
    };
    let IAxx = T::sum(&[IHxx, IFxx, mH * (zH - zA).sq(), mF * (rF + zA).sq()]);
    let IAxz = T::sum(&[IHxz, -mH * (xH - xA) * (zH - zA), mF * (w - xA) * (rF + zA)]);
    let IAzz = T::sum(&[IHzz, IFxx, mH * (xH - xA).sq(), mF * (w - xA).sq()]);

    // (A15)-(A19): the front assembly about the steer axis.
    let uA = T::sum(&[(xA - w - c) * cl, -zA * sl]);
    let IAll = T::sum(&[
        mA * uA * uA,
        IAxx * sl * sl,
        IAxz * 2.0 * sl * cl,
        IAzz * cl * cl,
    ]);
    let IAlx = T::sum(&[-mA * uA * zA, IAxx * sl, IAxz * cl]);
    let IAlz = T::sum(&[mA * uA * xA, IAxz * sl, IAzz * cl]);

    // (A20)-(A23): trail ratio and gyrostatic coefficients.
    let mu = c / w * cl;
    let SR = T::spin_over_radius(IRyy, rR);
    let SF = T::spin_over_radius(IFyy, rF);
    let ST = SR + SF;
    let SA = T::sum(&[mA * uA, mu * xT_mT]);

    // (A24)-(A27): the entries that are not zero.
    let M0_12 = T::sum(&[IAlx, mu * ITxz]);
    let M0_22 = T::sum(&[IAll, mu * 2.0 * IAlz, mu * mu * ITzz]);
    let C1_12 = T::sum(&[mu * ST, SF * cl, ITxz / w * cl, -mu * zT_mT]);
    let C1_21 = -(mu * ST + SF * cl);
    let C1_22 = T::sum(&[IAlz / w * cl, mu * SA, mu * ITzz / w * cl]);
    let K2_12 = (ST - zT_mT) / w * cl;
    let K2_22 = (SA + SF * sl) / w * cl;
    let C1_sum = T::sum(&[ITxz / w * cl, -mu * zT_mT]);
    Parts {
        w,
        g,
        sl,
        cl,
        ITxx,
        zT_mT,
        SF,
        ST,
        SA,
        M0_12,
        M0_22,
        C1_12,
        C1_21,
        C1_22,
        K2_12,
        K2_22,
        C1_sum,
    }
}

impl<T: Real> Parts<T> {
    /// `[M0, C1, K0, K2]`, (A24)–(A27).
    #[allow(non_snake_case)]
    fn matrices(&self) -> [[[T; 2]; 2]; 4] {
        let zero = T::cst(0.0);
        let M0 = [[self.ITxx, self.M0_12], [self.M0_12, self.M0_22]];
        let K0 = [[self.zT_mT, -self.SA], [-self.SA, -self.SA * self.sl]];
        let K2 = [[zero, self.K2_12], [zero, self.K2_22]];
        let C1 = [[zero, self.C1_12], [self.C1_21, self.C1_22]];
        [M0, C1, K0, K2]
    }
}

/// The coefficients `[a4, A, c0, c2, d0, d2, e0, e2, e4]` of det(M0 s² + v C1 s + g K0 + v² K2)
/// written with the cancellations that the structure of Appendix A's matrices makes exact, so that
/// a coefficient that is zero for a class of designs is computed as 0.0 there, not as a residue:
///
/// - C1₁₁ = K2₁₁ = K2₂₁ = 0 and K0₁₂ = K0₂₁ = −SA, K0₂₂ = −SA sin λ: the products with the zero
///   entries are dropped; e4 = det K2 = 0 for every design.
/// - C1₁₂ + C1₂₁ = ITxz cos λ / w − μ mT zT: the gyroscopic terms μ ST + SF cos λ cancel, in
///   A = ITxx C1₂₂ − M0₁₂ (C1₁₂ + C1₂₁) and d0 = g (mT zT C1₂₂ + SA (C1₁₂ + C1₂₁)).
/// - e2 = g (K0₁₁ K2₂₂ − K2₁₂ K0₂₁) = g (cos λ / w) (mT zT SF sin λ + SA ST): the terms mT zT SA
///   cancel, so e2 = 0 without spin (ST = SF = 0), the two-mass skates and every design without
///   gyroscopic effect.
/// - e0 = g² det K0 = −g² SA (SA + mT zT sin λ), zero with SA; d2 = −K2₁₂ C1₂₁ = (ST − mT zT)
///   (cos λ / w)(μ ST + SF cos λ), zero without spin.
#[allow(non_snake_case)]
pub fn cancelled_coefficients<T: Real>(q: &Parts<T>) -> [T; BASE] {
    let g = q.g;
    let a4 = q.ITxx * q.M0_22 - q.M0_12 * q.M0_12;
    let A = q.ITxx * q.C1_22 - q.M0_12 * q.C1_sum;
    let c0 = (q.zT_mT * q.M0_22 + (q.M0_12 * 2.0 - q.ITxx * q.sl) * q.SA) * g;
    let c2 = q.ITxx * q.K2_22 - q.M0_12 * q.K2_12 - q.C1_12 * q.C1_21;
    let d0 = (q.zT_mT * q.C1_22 + q.SA * q.C1_sum) * g;
    let d2 = -(q.K2_12 * q.C1_21);
    let e0 = -(g * g * q.SA * (q.SA + q.zT_mT * q.sl));
    let e2 = g * (q.cl / q.w) * (q.zT_mT * q.SF * q.sl + q.SA * q.ST);
    let e4 = T::cst(0.0);
    [a4, A, c0, c2, d0, d2, e0, e2, e4]
}
