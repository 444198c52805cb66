//! The configuration and the velocities of the four bodies, over any [`Smooth`] number.
//!
//! Everything is expressed in the axes of the *yaw frame* Y: the ground frame turned by the yaw
//! ψ about the vertical, origin at the rear contact point, x forward along the rear wheel's line
//! on the ground, y right, z down (the benchmark's axes). The bicycle's shape in Y depends on the
//! roll φ, the rear frame's pitch θ and the steer δ alone; yaw, position and wheel angles are
//! ignorable. The rear frame's axes are `Rx(φ) Ry(θ)` of the benchmark's reference axes (θ = 0 in
//! the reference configuration, positive nose up); the front frame's are those turned by δ about
//! the steer axis, which points down and forward, (sin λ, 0, cos λ), in the rear frame.
//!
//! The rates are r = (ψ̇, θ̇, φ̇, δ̇, v), v the speed of the rear contact point along its line; every
//! velocity is linear in them, so each is kept as its five columns (a Jacobian), and the contact
//! constraints of the front wheel (no lateral slip, no vertical motion of its contact point) give
//! ψ̇ and θ̇ as linear in the independent speeds u = (φ̇, δ̇, v). A wheel of radius zero (a skate) is
//! its contact point: it may slide along its line but not across it, and it has no spin (its spin
//! inertia is zero by the bike's validity rules).

use super::vec3::{M3, V3};
use crate::dual::Smooth;

/// The bicycle's constants for the nonlinear model, from the benchmark parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Gravity (m/s²).
    pub g: f64,
    /// The rear wheel's radius (m).
    pub r_r: f64,
    /// The front wheel's radius (m).
    pub r_f: f64,
    /// The masses of R, B, H, F (kg).
    pub mass: [f64; 4],
    /// The rear wheel's diametral and polar moments (kg m²).
    pub rear_wheel: [f64; 2],
    /// The front wheel's diametral and polar moments (kg m²).
    pub front_wheel: [f64; 2],
    /// B's inertia tensor about its mass centre in the reference axes (kg m²).
    pub rear_body: [[f64; 3]; 3],
    /// H's inertia tensor about its mass centre in the reference axes (kg m²).
    pub front_body: [[f64; 3]; 3],
    /// B's mass centre from the rear wheel centre, reference axes (m).
    pub b_offset: [f64; 3],
    /// The steer axis's point on the ground in the reference configuration (the frames' joint
    /// point), from the rear wheel centre (m).
    pub joint_offset: [f64; 3],
    /// H's mass centre from the joint point, reference axes (m).
    pub h_offset: [f64; 3],
    /// The front wheel centre from the joint point, reference axes (m).
    pub f_offset: [f64; 3],
    /// The steer axis's unit vector in the reference axes, pointing down and forward.
    pub axis: [f64; 3],
}

/// Indices of the bodies.
pub const REAR_WHEEL: usize = 0;
/// The rear frame B (with the rider).
pub const REAR_FRAME: usize = 1;
/// The front frame H.
pub const FRONT_FRAME: usize = 2;
/// The front wheel F.
pub const FRONT_WHEEL: usize = 3;

/// The configuration in Y for one (φ, θ, δ).
#[derive(Debug, Clone, Copy)]
pub struct Pose<T> {
    /// The rear wheel's axle (unit).
    pub rear_axle: V3<T>,
    /// From the rear wheel centre towards its contact point (unit, in the wheel plane).
    pub rear_down: V3<T>,
    /// The rear frame's axes (columns) in Y.
    pub rear_axes: M3<T>,
    /// The front frame's axes (columns) in Y.
    pub front_axes: M3<T>,
    /// The steer axis (unit) in Y.
    pub axis: V3<T>,
    /// The front wheel's axle (unit).
    pub front_axle: V3<T>,
    /// From the front wheel centre towards its contact point (unit, in the wheel plane).
    pub front_down: V3<T>,
    /// |horizontal part of the front axle|: sin of the angle between the axle and the vertical.
    pub front_cos_lean: T,
    /// The mass centres of R, B, H, F.
    pub centre: [V3<T>; 4],
    /// The joint point (on the steer axis).
    pub joint: V3<T>,
    /// The front contact point.
    pub front_contact: V3<T>,
}

impl Geometry {
    /// The pose at roll φ, pitch θ, steer δ.
    pub fn pose<T: Smooth>(&self, phi: T, theta: T, delta: T) -> Pose<T> {
        let (sp, cp) = phi.sin_cos();
        let (st, ct) = theta.sin_cos();
        let zero = T::cst(0.0);
        let one = T::cst(1.0);
        let rx = M3([[one, zero, zero], [zero, cp, -sp], [zero, sp, cp]]);
        let ry = M3([[ct, zero, st], [zero, one, zero], [-st, zero, ct]]);
        let rear_axes = rx.mul(&ry);
        let front_axes = rear_axes.mul(&M3::rotation(self.axis, delta.sin_cos()));
        let rear_axle = V3::new(zero, cp, sp);
        let rear_down = V3::new(zero, -sp, cp);
        let rear_centre = rear_down * -self.r_r;
        let joint = rear_centre + rear_axes.apply_cst(self.joint_offset);
        let b = rear_centre + rear_axes.apply_cst(self.b_offset);
        let h = joint + front_axes.apply_cst(self.h_offset);
        let f = joint + front_axes.apply_cst(self.f_offset);
        let front_axle = front_axes.col(1);
        let s = front_axle.0[2];
        let front_cos_lean = (one - s.sq()).sqrt();
        let front_down =
            (V3::cst([0.0, 0.0, 1.0]) - front_axle.scale(s)).scale(one / front_cos_lean);
        let front_contact = f + front_down * self.r_f;
        Pose {
            rear_axle,
            rear_down,
            rear_axes,
            front_axes,
            axis: rear_axes.apply_cst(self.axis),
            front_axle,
            front_down,
            front_cos_lean,
            centre: [rear_centre, b, h, f],
            joint,
            front_contact,
        }
    }
}

/// Five columns: a velocity's coefficients of (ψ̇, θ̇, φ̇, δ̇, v).
pub type Columns<T> = [V3<T>; 5];

/// The velocities of the bodies per unit independent speed u = (φ̇, δ̇, v).
#[derive(Debug, Clone, Copy)]
pub struct Partials<T> {
    /// The mass centres' partial velocities: `linear[body][k]`.
    pub linear: [[V3<T>; 3]; 4],
    /// The angular partial velocities: `angular[body][k]`.
    pub angular: [[V3<T>; 3]; 4],
    /// The rates (ψ̇, θ̇, φ̇, δ̇, v) per unit independent speed: `rates[j][k]`.
    pub rates: [[T; 3]; 5],
    /// The front wheel's spin relative to the front frame per unit independent speed (rad/s).
    pub front_spin: [T; 3],
    /// The rear wheel's spin relative to the rear frame per unit independent speed (rad/s).
    pub rear_spin: [T; 3],
    /// The front contact point's velocity if the front wheel did not spin relative to H, per unit
    /// independent speed: its lateral and vertical parts vanish, its part along the wheel's line
    /// is what the spin takes away (the residual check rebuilds the contact's velocity from it).
    pub contact: [V3<T>; 3],
}

/// The determinant below which the front wheel's contact constraints are taken as singular
/// (relative to the squared size of their coefficients).
const SINGULAR: f64 = 1e-12;

impl Geometry {
    /// The partial velocities at `pose`, `None` where the front contact's constraints do not fix
    /// the yaw and pitch rates.
    pub fn partials<T: Smooth>(&self, p: &Pose<T>) -> Option<Partials<T>> {
        let zero = V3::zero();
        let ex = V3::cst([1.0, 0.0, 0.0]);
        let ez = V3::cst([0.0, 0.0, 1.0]);
        // Angular velocities' columns.
        let w_b: Columns<T> = [ez, p.rear_axle, ex, zero, zero];
        let w_h: Columns<T> = [ez, p.rear_axle, ex, p.axis, zero];
        let w_r: Columns<T> = if self.r_r > 0.0 {
            [ez, zero, ex, zero, p.rear_axle * (-1.0 / self.r_r)]
        } else {
            w_b
        };
        // The rear wheel centre: the rear contact moves along x at v; the wheel rolls on it.
        let rc = p.centre[0];
        let v_rc: Columns<T> = [
            ez.cross(p.rear_down) * -self.r_r,
            zero,
            ex.cross(p.rear_down) * -self.r_r,
            zero,
            ex,
        ];
        let on = |base: &Columns<T>, w: &Columns<T>, arm: V3<T>| -> Columns<T> {
            std::array::from_fn(|j| base[j] + w[j].cross(arm))
        };
        let v_b = on(&v_rc, &w_b, p.centre[1] - rc);
        let v_s = on(&v_rc, &w_b, p.joint - rc);
        let v_h = on(&v_s, &w_h, p.centre[2] - p.joint);
        let v_f = on(&v_s, &w_h, p.centre[3] - p.joint);
        let w_contact = on(&v_f, &w_h, p.front_down * self.r_f);
        // No lateral slip (along the axle's horizontal part) and no vertical motion at the front
        // contact: two equations for ψ̇ and θ̇.
        let ya = p.front_axle.0;
        let lat: [T; 5] =
            std::array::from_fn(|j| ya[0] * w_contact[j].0[0] + ya[1] * w_contact[j].0[1]);
        let ver: [T; 5] = std::array::from_fn(|j| w_contact[j].0[2]);
        let det = lat[0] * ver[1] - lat[1] * ver[0];
        let size = lat
            .iter()
            .chain(&ver)
            .fold(0.0f64, |m, x| m.max(x.re().abs()));
        let d = det.re().abs();
        if d.is_nan() || d <= SINGULAR * size * size {
            return None;
        }
        let mut rates = [[T::cst(0.0); 3]; 5];
        for k in 0..3 {
            let (a, b) = (lat[2 + k], ver[2 + k]);
            rates[0][k] = -(ver[1] * a - lat[1] * b) / det;
            rates[1][k] = -(lat[0] * b - ver[0] * a) / det;
            rates[2 + k][k] = T::cst(1.0);
        }
        let reduce = |c: &Columns<T>| -> [V3<T>; 3] {
            std::array::from_fn(|k| (0..5).fold(V3::zero(), |s, j| s + c[j].scale(rates[j][k])))
        };
        let contact = reduce(&w_contact);
        // The front wheel spins so that its material contact point is at rest along its line.
        let front_spin: [T; 3] = if self.r_f > 0.0 {
            let line = p.front_axle.cross(ez).scale(T::cst(1.0) / p.front_cos_lean);
            contact.map(|c| -line.dot(c) / T::cst(self.r_f))
        } else {
            [T::cst(0.0); 3]
        };
        let rear_spin: [T; 3] = std::array::from_fn(|k| {
            if self.r_r > 0.0 {
                -(rates[4][k] * (1.0 / self.r_r)) - rates[1][k]
            } else {
                T::cst(0.0)
            }
        });
        let w_hr = reduce(&w_h);
        let w_f: [V3<T>; 3] = std::array::from_fn(|k| w_hr[k] + p.front_axle.scale(front_spin[k]));
        Some(Partials {
            linear: [reduce(&v_rc), reduce(&v_b), reduce(&v_h), reduce(&v_f)],
            angular: [reduce(&w_r), reduce(&w_b), w_hr, w_f],
            rates,
            front_spin,
            rear_spin,
            contact,
        })
    }
}

/// `Σ_k columns[k] u_k`.
#[inline(always)]
pub fn combine<T: Smooth>(columns: &[V3<T>; 3], u: &[T; 3]) -> V3<T> {
    columns[0].scale(u[0]) + columns[1].scale(u[1]) + columns[2].scale(u[2])
}

/// `Σ_k row[k] u_k`.
#[inline(always)]
pub fn dot3<T: Smooth>(row: &[T; 3], u: &[T; 3]) -> T {
    row[0] * u[0] + row[1] * u[1] + row[2] * u[2]
}
