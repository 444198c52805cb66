//! Benchmark parameters → the matrices of the linearized equations of motion
//!
//! `M0 q̈ + v C1 q̇ + (g K0 + v² K2) q = f`, q = [φ, δ] (lean, steer), in the benchmark convention of
//! Meijaard, Papadopoulos, Ruina & Schwab (2007), Appendix A, eqs. (A1)–(A27).
//! K0 is returned without g, as in the paper.

use crate::benchmark::Benchmark;
use crate::charpoly::CharPoly;
pub use crate::charpoly::Mat2;
use crate::dual::Real;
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
}

impl Matrices {
    /// The matrices of the benchmark equations for the parameters `p` (Meijaard et al. 2007, Appendix A).
    ///
    /// Sums of several terms are accumulated with compensation (Neumaier), so the large entries
    /// (ITxx ≈ 81 kg m² for the benchmark) come out correctly rounded rather than an ulp off.
    #[allow(non_snake_case)]
    pub fn from_benchmark(p: &Benchmark) -> Self {
        let ([M0, C1, K0, K2], g) = appendix_a(&p.to_array());
        Matrices { M0, C1, K0, K2, g }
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
    /// The characteristic polynomial of the equations with matrices `m` (and their g).
    pub fn new(m: &Matrices) -> Self {
        CharPoly::from_matrices(&m.M0, &m.C1, &m.K0, &m.K2, m.g)
    }
}

/// Appendix A of Meijaard et al. (2007): the matrices `[M0, C1, K0, K2]` and g from the parameters
/// in [`Benchmark::NAMES`] order, in any [`Real`] arithmetic: `f64` for the numbers
/// ([`Matrices::from_benchmark`]), [`crate::dual::Dual`] for their exact partial derivatives
/// (`stability::sensitivity`). (IByy and IHyy do not enter the lateral equations.)
#[allow(non_snake_case)]
pub fn appendix_a<T: Real>(p: &[T; Benchmark::COUNT]) -> ([[[T; 2]; 2]; 4], T) {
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

    // (A24)-(A27).
    let M0_12 = T::sum(&[IAlx, mu * ITxz]);
    let M0 = [
        [ITxx, M0_12],
        [M0_12, T::sum(&[IAll, mu * 2.0 * IAlz, mu * mu * ITzz])],
    ];
    let K0 = [[zT_mT, -SA], [-SA, -SA * sl]];
    let K2 = [
        [T::cst(0.0), (ST - zT_mT) / w * cl],
        [T::cst(0.0), (SA + SF * sl) / w * cl],
    ];
    let C1 = [
        [
            T::cst(0.0),
            T::sum(&[mu * ST, SF * cl, ITxz / w * cl, -mu * zT_mT]),
        ],
        [
            -(mu * ST + SF * cl),
            T::sum(&[IAlz / w * cl, mu * SA, mu * ITzz / w * cl]),
        ],
    ];
    ([M0, C1, K0, K2], g)
}
