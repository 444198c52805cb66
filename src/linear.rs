//! Benchmark parameters → the matrices of the linearized equations of motion
//!
//! `M0 q̈ + v C1 q̇ + (g K0 + v² K2) q = f`, q = [φ, δ] (lean, steer), in the benchmark convention of
//! Meijaard, Papadopoulos, Ruina & Schwab (2007), Appendix A, eqs. (A1)–(A27).
//! K0 is returned without g, as in the paper.

use crate::benchmark::Benchmark;
use crate::charpoly::CharPoly;
pub use crate::charpoly::Mat2;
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

/// The sum of `terms`, compensated (Neumaier): the rounding error of each addition is carried along.
///
/// The error of each addition is found by Knuth's branch-free TwoSum rather than Neumaier's
/// branch on |s| ≥ |x| (Fast2Sum): both give the exact rounding error for finite sums, so the result
/// is the same to the bit, without a data-dependent branch in the hot loop of a sweep.
#[inline(always)]
fn sum<const N: usize>(terms: &[f64; N]) -> f64 {
    let mut s = 0.0;
    let mut c = 0.0;
    for &x in terms {
        let t = s + x;
        let z = t - s;
        c += (s - (t - z)) + (x - z);
        s = t;
    }
    s + c
}

/// The spin-momentum coefficient I/r of a wheel (kg m), zero by continuity when I = 0 (skates).
fn spin_over_radius(i: f64, r: f64) -> f64 {
    if i == 0.0 { 0.0 } else { i / r }
}

impl Matrices {
    /// The matrices of the benchmark equations for the parameters `p` (Meijaard et al. 2007, Appendix A).
    ///
    /// Sums of several terms are accumulated with compensation (Neumaier), so the large entries
    /// (ITxx ≈ 81 kg m² for the benchmark) come out correctly rounded rather than an ulp off.
    #[allow(non_snake_case)]
    pub fn from_benchmark(p: &Benchmark) -> Self {
        let (sl, cl) = p.lam.sin_cos();
        let w = p.w;

        // (A1)-(A6): centre of mass (times the total mass) and inertia of the whole bicycle about the
        // rear contact; the wheels are axisymmetric, IRzz = IRxx and IFzz = IFxx.
        let xT_mT = sum(&[p.xB * p.mB, p.xH * p.mH, w * p.mF]);
        let zT_mT = sum(&[-p.rR * p.mR, p.zB * p.mB, p.zH * p.mH, -p.rF * p.mF]);
        let ITxx = sum(&[
            p.IRxx,
            p.IBxx,
            p.IHxx,
            p.IFxx,
            p.mR * p.rR * p.rR,
            p.mB * p.zB * p.zB,
            p.mH * p.zH * p.zH,
            p.mF * p.rF * p.rF,
        ]);
        let ITxz = sum(&[
            p.IBxz,
            p.IHxz,
            -p.mB * p.xB * p.zB,
            -p.mH * p.xH * p.zH,
            p.mF * w * p.rF,
        ]);
        let ITzz = sum(&[
            p.IRxx,
            p.IBzz,
            p.IHzz,
            p.IFxx,
            p.mB * p.xB * p.xB,
            p.mH * p.xH * p.xH,
            p.mF * w * w,
        ]);

        // (A9)-(A14): the front assembly A = H + F.
        let mA = p.mH + p.mF;
        let (xA, zA) = if mA > 0.0 {
            (
                sum(&[p.xH * p.mH, w * p.mF]) / mA,
                sum(&[p.zH * p.mH, -p.rF * p.mF]) / mA,
            )
        } else {
            (0.0, 0.0)
        };
        let IAxx = sum(&[
            p.IHxx,
            p.IFxx,
            p.mH * (p.zH - zA).powi(2),
            p.mF * (p.rF + zA).powi(2),
        ]);
        let IAxz = sum(&[
            p.IHxz,
            -p.mH * (p.xH - xA) * (p.zH - zA),
            p.mF * (w - xA) * (p.rF + zA),
        ]);
        let IAzz = sum(&[
            p.IHzz,
            p.IFxx,
            p.mH * (p.xH - xA).powi(2),
            p.mF * (w - xA).powi(2),
        ]);

        // (A15)-(A19): the front assembly about the steer axis.
        let uA = sum(&[(xA - w - p.c) * cl, -zA * sl]);
        let IAll = sum(&[
            mA * uA * uA,
            IAxx * sl * sl,
            2.0 * IAxz * sl * cl,
            IAzz * cl * cl,
        ]);
        let IAlx = sum(&[-mA * uA * zA, IAxx * sl, IAxz * cl]);
        let IAlz = sum(&[mA * uA * xA, IAxz * sl, IAzz * cl]);

        // (A20)-(A23): trail ratio and gyrostatic coefficients.
        let mu = p.c / w * cl;
        let SR = spin_over_radius(p.IRyy, p.rR);
        let SF = spin_over_radius(p.IFyy, p.rF);
        let ST = SR + SF;
        let SA = sum(&[mA * uA, mu * xT_mT]);

        // (A24)-(A27).
        let M0_12 = sum(&[IAlx, mu * ITxz]);
        let M0 = [
            [ITxx, M0_12],
            [M0_12, sum(&[IAll, 2.0 * mu * IAlz, mu * mu * ITzz])],
        ];
        let K0 = [[zT_mT, -SA], [-SA, -SA * sl]];
        let K2 = [[0.0, (ST - zT_mT) / w * cl], [0.0, (SA + SF * sl) / w * cl]];
        let C1 = [
            [0.0, sum(&[mu * ST, SF * cl, ITxz / w * cl, -mu * zT_mT])],
            [
                -(mu * ST + SF * cl),
                sum(&[IAlz / w * cl, mu * SA, mu * ITzz / w * cl]),
            ],
        ];
        Matrices {
            M0,
            C1,
            K0,
            K2,
            g: p.g,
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
    /// The characteristic polynomial of the equations with matrices `m` (and their g).
    pub fn new(m: &Matrices) -> Self {
        CharPoly::from_matrices(&m.M0, &m.C1, &m.K0, &m.K2, m.g)
    }
}
