//! The nonlinear Whipple bicycle: the four rigid bodies of the benchmark (rear wheel R, rear frame
//! B with the rider, front frame H, front wheel F), two knife-edge wheels rolling without slip on
//! flat ground, no friction, derived here from the benchmark parameters by Kane's method.
//!
//! Coordinates as in Moore (2012) and Basu-Mandal, Chatterjee & Papadopoulos (2007): the rear
//! contact point (x, y), yaw ψ, roll φ, the rear frame's pitch θ, the rear wheel's angle, steer δ,
//! the front wheel's angle, with the benchmark's axes and signs (x forward, y right, z down; φ
//! positive leaning right, δ positive steering right). The holonomic constraint (the front wheel
//! touches the ground) is solved for the pitch by Newton's method; the nonholonomic ones (no slip
//! at either contact) give the yaw and pitch rates and the wheels' spins from the independent speeds
//! u = (φ̇, δ̇, v), v the speed of the rear contact point along its line (`kinematics.rs`). So the
//! state holds only independent quantities and nothing drifts off the constraints.
//!
//! Kane's equations for u: with the mass centres' partial velocities V_ik and the angular ones W_ik,
//! Σ_i V_ik·(m_i g − m_i a_i) − W_ik·(I_i α_i + ω_i × I_i ω_i) + Q_k = 0, where the accelerations
//! are those of u̇ (Σ V u̇) plus those of the configuration moving at fixed u, which a [`Tangent`]
//! evaluation of the same velocities gives exactly. Everything is written once over
//! [`Smooth`], so [`Dual`] gives the exact Jacobian of the right-hand side (`linearize.rs`).

mod kinematics;
pub mod linearize;
pub mod recovery;
pub mod simulate;
pub mod vec3;

pub use kinematics::{FRONT_FRAME, FRONT_WHEEL, Geometry, Pose, REAR_FRAME, REAR_WHEEL};

use crate::benchmark::Benchmark;
use crate::dual::{Dual, Real, Smooth, Tangent};
pub use kinematics::{Partials, combine, dot3};
use vec3::{V3, solve3};

/// Where the nonlinear bicycle has no motion: the run ends there (a fall).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Lost {
    /// No pitch puts the front wheel on the ground (Newton's method did not converge).
    #[error("no pitch of the rear frame puts the front wheel on the ground")]
    NoPitch,
    /// The front wheel's contact constraints do not fix the yaw and pitch rates (the front wheel
    /// lies flat, or the steer axis is vertical over the contact).
    #[error("the front wheel's contact constraints are singular")]
    Singular,
}

/// The torques applied (N m): a lean torque on the rear frame about the roll axis (from the
/// ground) and a steer torque between the frames (positive turning H to the right).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Torques<T> {
    /// T_φ (N m).
    pub lean: T,
    /// T_δ (N m).
    pub steer: T,
}

/// The motion at one state: the rates of every coordinate and the independent accelerations.
#[derive(Debug, Clone, Copy)]
pub struct Motion<T> {
    /// The rear frame's pitch θ (rad), from the holonomic constraint.
    pub pitch: T,
    /// (ψ̇, θ̇, φ̇, δ̇, v): yaw, pitch, roll, steer rates (rad/s) and the rear contact's speed (m/s).
    pub rates: [T; 5],
    /// The rear and front wheels' spins relative to their frames (rad/s).
    pub spin: [T; 2],
    /// u̇ = (φ̈, δ̈, v̇) (rad/s², m/s²).
    pub accel: [T; 3],
}

/// The nonlinear Whipple bicycle of one design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Whipple {
    /// Its constants.
    pub geometry: Geometry,
}

/// Newton's iterations on the pitch at most.
const NEWTON_STEPS: usize = 40;

impl Whipple {
    /// The model of the bike with benchmark parameters `p` (valid by the bike's rules: a wheel of
    /// radius zero has no spin inertia).
    pub fn new(p: &Benchmark) -> Self {
        let (sl, cl) = p.lam.sin_cos();
        Whipple {
            geometry: Geometry {
                g: p.g,
                r_r: p.rR,
                r_f: p.rF,
                mass: [p.mR, p.mB, p.mH, p.mF],
                rear_wheel: [p.IRxx, p.IRyy],
                front_wheel: [p.IFxx, p.IFyy],
                rear_body: [
                    [p.IBxx, 0.0, p.IBxz],
                    [0.0, p.IByy, 0.0],
                    [p.IBxz, 0.0, p.IBzz],
                ],
                front_body: [
                    [p.IHxx, 0.0, p.IHxz],
                    [0.0, p.IHyy, 0.0],
                    [p.IHxz, 0.0, p.IHzz],
                ],
                b_offset: [p.xB, 0.0, p.zB + p.rR],
                joint_offset: [p.w + p.c, 0.0, p.rR],
                h_offset: [p.xH - p.w - p.c, 0.0, p.zH],
                f_offset: [-p.c, 0.0, -p.rF],
                axis: [sl, 0.0, cl],
            },
        }
    }

    /// The rear frame's pitch θ (rad) that puts the front wheel on the ground at roll φ and steer
    /// δ: Newton's method in `f64` from θ = 0 until its step is below 1e-8, then one Newton step
    /// in `T` (quadratic convergence takes it to rounding), which carries the exact derivatives
    /// (the implicit function theorem) to any [`Dual`] inputs.
    pub fn pitch<T: Smooth>(&self, phi: T, delta: T) -> Result<T, Lost> {
        Ok(self.pitch_and_rate(phi, delta, None)?.0)
    }

    /// [`Whipple::pitch`], and its rate θ̇ = −(∂h/∂φ φ̇ + ∂h/∂δ δ̇)/(∂h/∂θ) where the rates
    /// `(φ̇, δ̇)` are given (h the front contact's height).
    fn pitch_and_rate<T: Smooth>(
        &self,
        phi: T,
        delta: T,
        rates: Option<(T, T)>,
    ) -> Result<(T, T), Lost> {
        let g = &self.geometry;
        let (p, d) = (phi.re(), delta.re());
        let mut theta = 0.0f64;
        let mut close = false;
        let fixed = |x: f64| Tangent::new(x, 0.0);
        let (sp, cp) = p.sin_cos();
        let steer = vec3::M3::rotation(g.axis, d.sin_cos());
        let steer = vec3::M3(steer.0.map(|r| r.map(fixed)));
        for _ in 0..NEWTON_STEPS {
            let z = g.front_height_at((fixed(sp), fixed(cp)), &steer, Tangent::new(theta, 1.0));
            let step = z.v / z.d;
            if !step.is_finite() {
                return Err(Lost::NoPitch);
            }
            theta -= step;
            if step.abs() < 1e-8 {
                close = true;
                break;
            }
        }
        if !close || theta.abs() > std::f64::consts::FRAC_PI_2 {
            return Err(Lost::NoPitch);
        }
        let zero = T::cst(0.0);
        let z = g.front_height(
            Tangent::new(phi, zero),
            Tangent::new(T::cst(theta), T::cst(1.0)),
            Tangent::new(delta, zero),
        );
        let theta = T::cst(theta) - z.v / z.d;
        let rate = match rates {
            None => zero,
            Some((phid, deltad)) => {
                let h = g.front_height(
                    Tangent::new(phi, phid),
                    Tangent::new(theta, zero),
                    Tangent::new(delta, deltad),
                );
                -(h.d / z.d)
            }
        };
        Ok((theta, rate))
    }

    /// The inertia tensors of the bodies about their mass centres at `pose`, in Y's axes.
    fn tensors<T: Smooth>(&self, pose: &Pose<T>) -> [vec3::M3<T>; 4] {
        let g = &self.geometry;
        let wheel = |[diametral, polar]: [f64; 2], a: V3<T>| {
            let k = polar - diametral;
            let entry = |i: usize, j: usize| {
                let e = a.0[i] * a.0[j] * k;
                if i == j { e + T::cst(diametral) } else { e }
            };
            vec3::M3([0, 1, 2].map(|i| [entry(i, 0), entry(i, 1), entry(i, 2)]))
        };
        [
            wheel(g.rear_wheel, pose.rear_axle),
            pose.rear_axes.congruence(&g.rear_body),
            pose.front_axes.congruence(&g.front_body),
            wheel(g.front_wheel, pose.front_axle),
        ]
    }

    /// The motion at roll φ, steer δ, independent speeds u = (φ̇, δ̇, v) under `torques`.
    pub fn motion<T: Smooth>(
        &self,
        phi: T,
        delta: T,
        u: [T; 3],
        torques: Torques<T>,
    ) -> Result<Motion<T>, Lost> {
        Ok(self.dynamics(phi, delta, u, torques)?.motion)
    }

    /// Kane's equations at one state, solved, with what the contact forces need.
    fn dynamics<T: Smooth>(
        &self,
        phi: T,
        delta: T,
        u: [T; 3],
        torques: Torques<T>,
    ) -> Result<Dynamics<T>, Lost> {
        let g = &self.geometry;
        let (theta, theta_rate) = self.pitch_and_rate(phi, delta, Some((u[0], u[1])))?;
        // The velocities with the configuration moving at (φ̇, θ̇, δ̇) and u held: their values are
        // the partial velocities, their derivatives the accelerations at u̇ = 0 (relative to Y,
        // which turns at ψ̇).
        let tangent = |x: T, rate: T| Tangent::new(x, rate);
        let tpose = g.pose(
            tangent(phi, u[0]),
            tangent(theta, theta_rate),
            tangent(delta, u[1]),
        );
        let tpart: Partials<Tangent<T>> = g.partials(&tpose).ok_or(Lost::Singular)?;
        let pose = tpose.value();
        let part = tpart.value();
        let tensors = self.tensors(&pose);
        let rates: [T; 5] = part.rates.map(|row| dot3(&row, &u));
        let ut = u.map(|x| Tangent::new(x, T::cst(0.0)));
        let yaw = V3::new(T::cst(0.0), T::cst(0.0), rates[0]);
        let mut mass = [[T::cst(0.0); 3]; 3];
        let mut force = [T::cst(0.0); 3];
        let mut bodies = [Body {
            a0: V3::zero(),
            alpha0: V3::zero(),
            omega: V3::zero(),
        }; 4];
        for (body, out) in bodies.iter_mut().enumerate() {
            let m = g.mass[body];
            let (v, dv) = split(combine(&tpart.linear[body], &ut));
            let (w, dw) = split(combine(&tpart.angular[body], &ut));
            let a0 = dv + yaw.cross(v);
            let alpha0 = dw + yaw.cross(w);
            let tensor = &tensors[body];
            let iw = tensor.apply(w);
            let torque = tensor.apply(alpha0) + w.cross(iw);
            let gravity_less_a0 = (V3::cst([0.0, 0.0, g.g]) - a0) * m;
            let iws = part.angular[body].map(|wk| tensor.apply(wk));
            for k in 0..3 {
                let (vk, wk) = (part.linear[body][k], part.angular[body][k]);
                force[k] = force[k] + vk.dot(gravity_less_a0) - wk.dot(torque);
                for l in 0..3 {
                    mass[k][l] = mass[k][l] + vk.dot(part.linear[body][l]) * m + wk.dot(iws[l]);
                }
            }
            *out = Body {
                a0,
                alpha0,
                omega: w,
            };
        }
        let generalized = self.generalized_torques(&pose, &part);
        for k in 0..3 {
            force[k] =
                force[k] + torques.lean * generalized[0][k] + torques.steer * generalized[1][k];
        }
        let (accel, _) = solve3(&mass, force);
        Ok(Dynamics {
            motion: Motion {
                pitch: theta,
                rates,
                spin: [dot3(&part.rear_spin, &u), dot3(&part.front_spin, &u)],
                accel,
            },
            pose,
            part,
            bodies,
            mass,
            generalized,
            tensors,
        })
    }

    /// The generalized forces of a unit lean torque (on B about the roll axis, from the ground)
    /// and a unit steer torque (on H about the steer axis, its reaction on B).
    fn generalized_torques<T: Smooth>(&self, pose: &Pose<T>, part: &Partials<T>) -> [[T; 3]; 2] {
        let ex = V3::cst([1.0, 0.0, 0.0]);
        let lean = part.angular[REAR_FRAME].map(|w| w.dot(ex));
        let steer: [T; 3] = std::array::from_fn(|k| {
            (part.angular[FRONT_FRAME][k] - part.angular[REAR_FRAME][k]).dot(pose.axis)
        });
        [lean, steer]
    }

    /// The jump of the independent speeds u = (φ̇, δ̇, v) that impulses of a lean and a steer
    /// torque (N m s) cause at roll φ and steer δ: M⁻¹ Q J, M the generalized mass.
    pub fn impulse(&self, phi: f64, delta: f64, lean: f64, steer: f64) -> Result<[f64; 3], Lost> {
        let d = self.dynamics(
            phi,
            delta,
            [0.0; 3],
            Torques {
                lean: 0.0,
                steer: 0.0,
            },
        )?;
        let q: [f64; 3] =
            std::array::from_fn(|k| lean * d.generalized[0][k] + steer * d.generalized[1][k]);
        Ok(solve3(&d.mass, q).0)
    }

    /// The normal forces of the ground on the rear and the front wheel (N, positive pushing up),
    /// from the moments about the rear contact point (the front's) and the vertical forces (the
    /// rear's) of the whole bicycle's motion.
    pub fn normal_forces(
        &self,
        phi: f64,
        delta: f64,
        u: [f64; 3],
        torques: Torques<f64>,
    ) -> Result<(Motion<f64>, [f64; 2]), Lost> {
        let d = self.dynamics(phi, delta, u, torques)?;
        Ok((d.motion, self.contact_forces(&d, torques)))
    }

    fn contact_forces(&self, d: &Dynamics<f64>, torques: Torques<f64>) -> [f64; 2] {
        let g = &self.geometry;
        let ez = V3::cst([0.0, 0.0, 1.0]);
        let mut moment = V3::cst([-torques.lean, 0.0, 0.0]);
        let mut weight_less_ma = 0.0;
        for body in 0..4 {
            let b = &d.bodies[body];
            let a = b.a0 + combine(&d.part.linear[body], &d.motion.accel);
            let alpha = b.alpha0 + combine(&d.part.angular[body], &d.motion.accel);
            let m = g.mass[body];
            let iw = d.tensors[body].apply(b.omega);
            moment = moment
                + d.pose.centre[body].cross((a - ez * g.g) * m)
                + d.tensors[body].apply(alpha)
                + b.omega.cross(iw);
            weight_less_ma += m * (g.g - a.0[2]);
        }
        let [x, y, _] = d.pose.front_contact.0;
        let front = (x * moment.0[1] - y * moment.0[0]) / (x * x + y * y);
        [weight_less_ma - front, front]
    }

    /// The total energy (J): kinetic plus gravitational, zero height at the ground.
    pub fn energy(&self, phi: f64, delta: f64, u: [f64; 3]) -> Result<f64, Lost> {
        let g = &self.geometry;
        let theta = self.pitch(phi, delta)?;
        let pose = g.pose(phi, theta, delta);
        let part = g.partials(&pose).ok_or(Lost::Singular)?;
        let tensors = self.tensors(&pose);
        let mut terms = [0.0; 12];
        for body in 0..4 {
            let v = combine(&part.linear[body], &u);
            let w = combine(&part.angular[body], &u);
            terms[3 * body] = 0.5 * g.mass[body] * v.dot(v);
            terms[3 * body + 1] = 0.5 * w.dot(tensors[body].apply(w));
            terms[3 * body + 2] = -g.mass[body] * g.g * pose.centre[body].0[2];
        }
        Ok(crate::dual::compensated(&terms))
    }

    /// The pitch, pose and partial velocities at roll φ and steer δ, for the checks, the
    /// residuals and the pictures.
    pub fn partials<T: Smooth>(&self, phi: T, delta: T) -> Result<(T, Pose<T>, Partials<T>), Lost> {
        let theta = self.pitch(phi, delta)?;
        let pose = self.geometry.pose(phi, theta, delta);
        let part = self.geometry.partials(&pose).ok_or(Lost::Singular)?;
        Ok((theta, pose, part))
    }

    /// The exact Jacobian of (φ̈, δ̈) with respect to (φ, δ, φ̇, δ̇) at upright, straight-ahead
    /// motion at speed `v`, under no torque, by [`Dual`] numbers.
    pub fn upright_jacobian(&self, v: f64) -> Result<[[f64; 4]; 2], Lost> {
        let x = |k| Dual::<4>::input(0.0, k);
        let none = Torques {
            lean: Dual::cst(0.0),
            steer: Dual::cst(0.0),
        };
        let m = self.motion(x(0), x(1), [x(2), x(3), <Dual<4> as Real>::cst(v)], none)?;
        Ok([m.accel[0].d, m.accel[1].d])
    }
}

/// One body's accelerations at u̇ = 0 and its angular velocity (Y's axes).
#[derive(Debug, Clone, Copy)]
struct Body<T> {
    a0: V3<T>,
    alpha0: V3<T>,
    omega: V3<T>,
}

/// Kane's equations at one state and their solution.
#[derive(Debug, Clone, Copy)]
struct Dynamics<T> {
    motion: Motion<T>,
    pose: Pose<T>,
    part: Partials<T>,
    bodies: [Body<T>; 4],
    mass: [[T; 3]; 3],
    generalized: [[T; 3]; 2],
    tensors: [vec3::M3<T>; 4],
}

/// A tangent vector's values and derivatives.
#[inline(always)]
fn split<T: Smooth>(v: V3<Tangent<T>>) -> (V3<T>, V3<T>) {
    (V3(v.0.map(|x| x.v)), V3(v.0.map(|x| x.d)))
}
