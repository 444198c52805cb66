//! Rigid bodies in the bicycle's plane of symmetry and their combination by the parallel-axis theorem,
//! with first-order uncertainties: a rider added to the rear frame B, the split front frame G + S
//! checked against H.
//!
//! A [`PlanarBody`] is a body symmetric about the bicycle's plane, in the benchmark frame (origin at the
//! rear contact, x forward, z down): its mass, its centre of mass (x, z) and its inertia tensor about
//! that centre (Ixx, Ixz, Iyy, Izz; Ixz the tensor element, as the benchmark's IBxz). Two such bodies
//! combine into one with the total mass at the mass-weighted centre, and with the tensors summed about
//! it, each moved by the parallel-axis theorem (BicycleParameters' `inertia.combine_bike_rider` and
//! `parallel_axis`): with μ = m1 m2 / (m1 + m2) and Δ = p1 − p2,
//! Ixx = I1xx + I2xx + μ Δz², Ixz = I1xz + I2xz − μ Δx Δz, Iyy = I1yy + I2yy + μ (Δx² + Δz²),
//! Izz = I1zz + I2zz + μ Δx².
//!
//! [`combine_uncertain`] also propagates standard uncertainties to first order with independent inputs,
//! σ_q² = Σ (∂q/∂p σ_p)², the derivatives carried exactly through the formulas (forward-mode
//! differentiation), as Python's `uncertainties` does for BicycleParameters.

use std::ops::{Add, Div, Mul, Sub};

/// A rigid body symmetric about the bicycle's plane (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarBody {
    /// Mass (kg).
    pub m: f64,
    /// Centre of mass, forward of the rear contact (m).
    pub x: f64,
    /// Centre of mass, down (negative above the ground) (m).
    pub z: f64,
    /// Moment of inertia about the x axis through the centre of mass (kg m²).
    pub ixx: f64,
    /// Product of inertia, the tensor element xz (kg m²).
    pub ixz: f64,
    /// Moment of inertia about the y axis, out of the plane (kg m²).
    pub iyy: f64,
    /// Moment of inertia about the z axis (kg m²).
    pub izz: f64,
}

impl PlanarBody {
    /// The number of values of a body.
    pub const COUNT: usize = 7;

    /// The values in the order m, x, z, Ixx, Ixz, Iyy, Izz.
    pub fn to_array(self) -> [f64; 7] {
        [
            self.m, self.x, self.z, self.ixx, self.ixz, self.iyy, self.izz,
        ]
    }

    /// A body from its values in the order of [`PlanarBody::to_array`].
    pub fn from_array([m, x, z, ixx, ixz, iyy, izz]: [f64; 7]) -> Self {
        PlanarBody {
            m,
            x,
            z,
            ixx,
            ixz,
            iyy,
            izz,
        }
    }

    /// The two bodies as one rigid body (see the module documentation). Two massless bodies give a
    /// massless body at `other`'s centre with the tensors summed.
    pub fn combine(self, other: PlanarBody) -> PlanarBody {
        PlanarBody::from_array(combine_uncertain(self, &[0.0; 7], other, &[0.0; 7]).0)
    }
}

/// A value with its derivatives by the 14 inputs of a combination (forward-mode differentiation).
#[derive(Debug, Clone, Copy)]
struct Lin {
    v: f64,
    d: [f64; 14],
}

impl Lin {
    fn input(v: f64, i: usize) -> Lin {
        let mut d = [0.0; 14];
        d[i] = 1.0;
        Lin { v, d }
    }

    fn map(self, other: Lin, v: f64, da: f64, db: f64) -> Lin {
        let mut d = [0.0; 14];
        for (k, x) in d.iter_mut().enumerate() {
            *x = da * self.d[k] + db * other.d[k];
        }
        Lin { v, d }
    }
}

impl Add for Lin {
    type Output = Lin;
    fn add(self, o: Lin) -> Lin {
        self.map(o, self.v + o.v, 1.0, 1.0)
    }
}

impl Sub for Lin {
    type Output = Lin;
    fn sub(self, o: Lin) -> Lin {
        self.map(o, self.v - o.v, 1.0, -1.0)
    }
}

impl Mul for Lin {
    type Output = Lin;
    fn mul(self, o: Lin) -> Lin {
        self.map(o, self.v * o.v, o.v, self.v)
    }
}

impl Div for Lin {
    type Output = Lin;
    fn div(self, o: Lin) -> Lin {
        let q = self.v / o.v;
        self.map(o, q, 1.0 / o.v, -q / o.v)
    }
}

/// The combination of `a` and `b` (see the module documentation), in the order of
/// [`PlanarBody::to_array`], with the standard uncertainties that the inputs' give (`sa`, `sb` in the
/// same order), to first order.
pub fn combine_uncertain(
    a: PlanarBody,
    sa: &[f64; 7],
    b: PlanarBody,
    sb: &[f64; 7],
) -> ([f64; 7], [f64; 7]) {
    let va = a.to_array();
    let vb = b.to_array();
    let p: [Lin; 14] = std::array::from_fn(|i| {
        let v = if i < 7 { va[i] } else { vb[i - 7] };
        Lin::input(v, i)
    });
    let [m1, x1, z1, xx1, xz1, yy1, zz1] = std::array::from_fn(|i| p[i]);
    let [m2, x2, z2, xx2, xz2, yy2, zz2] = std::array::from_fn(|i| p[i + 7]);
    let m = m1 + m2;
    let out: [Lin; 7] = if m.v == 0.0 {
        [m, x2, z2, xx1 + xx2, xz1 + xz2, yy1 + yy2, zz1 + zz2]
    } else {
        let (dx, dz) = (x1 - x2, z1 - z2);
        let mu = m1 * m2 / m;
        [
            m,
            (m1 * x1 + m2 * x2) / m,
            (m1 * z1 + m2 * z2) / m,
            xx1 + xx2 + mu * dz * dz,
            xz1 + xz2 - mu * dx * dz,
            yy1 + yy2 + mu * (dx * dx + dz * dz),
            zz1 + zz2 + mu * dx * dx,
        ]
    };
    let sigma: [f64; 14] = std::array::from_fn(|i| if i < 7 { sa[i] } else { sb[i - 7] });
    let values = out.map(|q| q.v);
    let sigmas = out.map(|q| {
        q.d.iter()
            .zip(sigma)
            .map(|(d, s)| (d * s) * (d * s))
            .sum::<f64>()
            .sqrt()
    });
    (values, sigmas)
}

/// A rider on a bike: what [`Bike::with_rider`](super::Bike::with_rider) combined.
#[derive(Debug, Clone, PartialEq)]
pub struct Mounted {
    /// The rider's name, as in the bike's name.
    pub name: String,
    /// The rider's body.
    pub rider: PlanarBody,
    /// The bike's rear frame B before the rider was added.
    pub frame: PlanarBody,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(m: f64, x: f64, z: f64) -> PlanarBody {
        PlanarBody::from_array([m, x, z, 0.3, -0.05, 0.5, 0.25])
    }

    #[test]
    fn point_masses_combine_about_their_centre() {
        // Two point masses 1 kg at x = 0 and 3 kg at x = 2: centre at 1.5, Izz = 1·1.5² + 3·0.5².
        let p = |m, x| PlanarBody::from_array([m, x, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let c = p(1.0, 0.0).combine(p(3.0, 2.0));
        assert_eq!((c.m, c.x, c.z), (4.0, 1.5, 0.0));
        assert!((c.izz - 3.0).abs() < 1e-15 && (c.iyy - 3.0).abs() < 1e-15);
        assert_eq!((c.ixx, c.ixz), (0.0, 0.0));
        // Diagonal: the product of inertia is −Σ m x z about the centre.
        let q = |m, x, z| PlanarBody::from_array([m, x, z, 0.0, 0.0, 0.0, 0.0]);
        let c = q(1.0, -1.0, -1.0).combine(q(1.0, 1.0, 1.0));
        assert!((c.ixz + 2.0).abs() < 1e-15 && (c.ixx - 2.0).abs() < 1e-15);
    }

    #[test]
    fn uncertainties_are_the_first_order_propagation() {
        // Against central differences of the combination, input by input.
        let (a, b) = (body(72.0, 0.29, -1.11), body(9.9, 0.28, -0.54));
        let sa = [2.0, 0.01, 0.02, 0.1, 0.05, 0.1, 0.03];
        let sb = [0.02, 0.003, 0.0027, 0.0025, 0.0011, 0.004, 0.0033];
        let (_, sigmas) = combine_uncertain(a, &sa, b, &sb);
        let mut expected = [0.0; 7];
        for i in 0..14 {
            let shift = |h: f64| {
                let (mut va, mut vb) = (a.to_array(), b.to_array());
                if i < 7 {
                    va[i] += h
                } else {
                    vb[i - 7] += h
                }
                PlanarBody::from_array(va)
                    .combine(PlanarBody::from_array(vb))
                    .to_array()
            };
            let s = if i < 7 { sa[i] } else { sb[i - 7] };
            let h = 1e-6 * s;
            let (hi, lo) = (shift(h), shift(-h));
            for k in 0..7 {
                expected[k] += ((hi[k] - lo[k]) / (2.0 * h) * s).powi(2);
            }
        }
        for k in 0..7 {
            let e = expected[k].sqrt();
            assert!(
                (sigmas[k] - e).abs() <= 1e-6 * e,
                "{k}: {} vs {e}",
                sigmas[k]
            );
        }
    }

    #[test]
    fn massless_bodies_keep_the_second_centre() {
        let c = body(0.0, 1.0, -1.0).combine(body(0.0, 0.5, -0.2));
        assert_eq!((c.m, c.x, c.z), (0.0, 0.5, -0.2));
        assert_eq!(c.ixx, 0.6);
    }
}
