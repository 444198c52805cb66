//! The JBike6 description: JBike6's bodies in its own frames, and their conversion to [`Benchmark`].
//!
//! Frame (JBike6's): origin at the rear contact point, x forward, y up, z out of the plane (to the left).
//! Rear bodies (rider, frame, rack) have their centre of mass at (x, y). Front bodies (fork, basket) have
//! theirs at (u, v) in the steer-axis frame — origin where the steer axis meets the ground
//! (x = wheelbase + trail, y = 0), v up along the steer axis, u perpendicular to it, forward — or, when
//! the file says so, at (x, y):
//!
//! ```text
//! x = w + c + u cos(lam) - v sin(lam),   y = u sin(lam) + v cos(lam),   lam = pi/2 - head_angle
//! ```
//!
//! A body's inertia is given by its in-plane principal moments `I11`, `I22` and the out-of-plane moment
//! `Izz`, all about its own centre of mass; axis 1 is rotated counter-clockwise from +x by `alpha`
//! (always measured from the xy axes, also for front bodies). Wheels have a diameter, a mass, the
//! diametral moment `Ixx` (= Iyy) and the polar moment `Izz`.
//!
//! Conversion ([`Jbike6::to_benchmark`]): benchmark z = −y; the rear bodies combine into B and the front
//! bodies into H by the parallel-axis theorem about the combined centre of mass (JBike6's `JBaddb`); the
//! benchmark's tensor element `Ixz` is minus JBike6's `Ixy`, because z points down.
//! SI units throughout; angles in radians.

#![allow(non_snake_case)]

use std::f64::consts::FRAC_PI_2;

use serde::{Deserialize, Serialize};

use super::Benchmark;

/// A wheel in the JBike6 description.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Wheel {
    /// Diameter (m).
    pub diameter: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Diametral moment of inertia, `Ixx` = `Iyy` (kg m²).
    pub Ixx: f64,
    /// Polar (spin) moment of inertia about the axle, `Izz` (kg m²).
    pub Izz: f64,
}

/// A rear body (rider, frame, rack) in the JBike6 description.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Body {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass, forward of the rear contact (m).
    pub x: f64,
    /// Centre of mass, height above the ground (m).
    pub y: f64,
    /// First in-plane principal moment of inertia about the centre of mass (kg m²).
    pub I11: f64,
    /// Second in-plane principal moment of inertia about the centre of mass (kg m²).
    pub I22: f64,
    /// Out-of-plane moment of inertia about the centre of mass (kg m²).
    pub Izz: f64,
    /// Angle of principal axis 1, counter-clockwise from +x (rad).
    pub alpha: f64,
}

/// Where a front body's centre of mass is given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum FrontPosition {
    /// In the steer-axis frame: `u` perpendicular to the steer axis (forward), `v` up along it (m),
    /// origin where the steer axis meets the ground. The body moves with the axis when the head angle,
    /// wheelbase or trail change.
    SteerAxis {
        /// Perpendicular to the steer axis, forward (m).
        u: f64,
        /// Along the steer axis, up (m).
        v: f64,
    },
    /// In the ground frame, like a rear body: `x` forward of the rear contact, `y` up (m).
    Ground {
        /// Forward of the rear contact (m).
        x: f64,
        /// Height above the ground (m).
        y: f64,
    },
}

/// A front body (fork, basket) in the JBike6 description.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrontBody {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass.
    pub position: FrontPosition,
    /// First in-plane principal moment of inertia about the centre of mass (kg m²).
    pub I11: f64,
    /// Second in-plane principal moment of inertia about the centre of mass (kg m²).
    pub I22: f64,
    /// Out-of-plane moment of inertia about the centre of mass (kg m²).
    pub Izz: f64,
    /// Angle of principal axis 1, counter-clockwise from +x (not from the steer axis) (rad).
    pub alpha: f64,
}

impl Default for FrontBody {
    /// A body of zero mass and inertia at the origin of the steer-axis frame.
    fn default() -> Self {
        FrontBody {
            mass: 0.0,
            position: FrontPosition::SteerAxis { u: 0.0, v: 0.0 },
            I11: 0.0,
            I22: 0.0,
            Izz: 0.0,
            alpha: 0.0,
        }
    }
}

/// A bicycle in JBike6's description. SI units; angles in radians.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Jbike6 {
    /// Wheelbase (m).
    pub wheelbase: f64,
    /// Head angle, from the ground to the steer axis (rad); the benchmark's λ = π/2 − head angle.
    pub head_angle: f64,
    /// Trail (m).
    pub trail: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
    /// Rear wheel.
    pub rear_wheel: Wheel,
    /// Front wheel.
    pub front_wheel: Wheel,
    /// Rider (rear body).
    pub rider: Body,
    /// Rear frame (rear body).
    pub frame: Body,
    /// Rear rack (rear body).
    pub rack: Body,
    /// Fork with handlebar (front body).
    pub fork: FrontBody,
    /// Front basket (front body).
    pub basket: FrontBody,
}

/// The in-plane inertia tensor of a body in the JBike6 xy frame, `[Ixx, Iyy, Ixy]` (kg m²), from its
/// principal moments `I11`, `I22` with axis 1 rotated counter-clockwise from +x by `alpha` (rad):
///
/// `Ixx = I11 cos²α + I22 sin²α`, `Iyy = I11 sin²α + I22 cos²α`, `Ixy = (I11 − I22) sinα cosα`,
///
/// where `Ixy` is the tensor element (R diag(I11, I22) Rᵀ), not the product of inertia.
pub fn planar_tensor(I11: f64, I22: f64, alpha: f64) -> [f64; 3] {
    let (s, c) = alpha.sin_cos();
    [
        I11 * c * c + I22 * s * s,
        I11 * s * s + I22 * c * c,
        (I11 - I22) * s * c,
    ]
}

/// The in-plane principal moments and axis angle of a tensor given in the JBike6 xy frame:
/// `(I11, I22, alpha)` with [`planar_tensor`]`(I11, I22, alpha) = [ixx, iyy, ixy]` (kg m², rad).
///
/// This is the inverse of [`planar_tensor`], by one Jacobi rotation: `t = tan(alpha)` is the root of
/// `t² + 2τt − 1 = 0`, `τ = (ixx − iyy) / (2 ixy)`, of smaller magnitude, so |alpha| ≤ π/4 and axis 1 is
/// the principal axis nearer to x (I11 need not be the larger moment, as JBike6 allows); then
/// `I11 = ixx + t ixy` and `I22 = iyy − t ixy`. A diagonal tensor (ixy = 0) gives alpha = 0 and the
/// moments unchanged, exactly.
pub fn principal_moments(ixx: f64, iyy: f64, ixy: f64) -> (f64, f64, f64) {
    if ixy == 0.0 {
        return (ixx, iyy, 0.0);
    }
    let tau = (ixx - iyy) / (2.0 * ixy);
    let t = if tau.is_finite() {
        1.0_f64.copysign(tau) / (tau.abs() + tau.hypot(1.0))
    } else {
        0.0
    };
    (ixx + t * ixy, iyy - t * ixy, t.atan())
}

/// A body ready to be combined: mass, centre (x, y) in the JBike6 frame, and its inertia tensor about
/// its own centre: in-plane `[Ixx, Iyy, Ixy]` (tensor elements) and out-of-plane `Izz`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Lump {
    m: f64,
    x: f64,
    y: f64,
    xx: f64,
    yy: f64,
    xy: f64,
    zz: f64,
}

impl Lump {
    fn new(m: f64, x: f64, y: f64, I11: f64, I22: f64, Izz: f64, alpha: f64) -> Self {
        let [xx, yy, xy] = planar_tensor(I11, I22, alpha);
        Lump {
            m,
            x,
            y,
            xx,
            yy,
            xy,
            zz: Izz,
        }
    }
}

/// Combine bodies by the parallel-axis theorem about their common centre of mass (JBike6's `JBaddb`).
/// With zero total mass the centre is the origin and the inertia the sum of the bodies' own inertias.
fn combine(parts: &[Lump]) -> Lump {
    let m: f64 = parts.iter().map(|p| p.m).sum();
    let (x, y) = if m != 0.0 {
        (
            parts.iter().map(|p| p.m * p.x).sum::<f64>() / m,
            parts.iter().map(|p| p.m * p.y).sum::<f64>() / m,
        )
    } else {
        (0.0, 0.0)
    };
    let mut out = Lump {
        m,
        x,
        y,
        xx: 0.0,
        yy: 0.0,
        xy: 0.0,
        zz: 0.0,
    };
    for p in parts {
        let (dx, dy) = (p.x - x, p.y - y);
        out.xx += p.xx + p.m * dy * dy;
        out.yy += p.yy + p.m * dx * dx;
        out.xy += p.xy - p.m * dx * dy;
        out.zz += p.zz + p.m * (dx * dx + dy * dy);
    }
    out
}

impl Jbike6 {
    /// A bicycle with every parameter zero except `g`.
    pub fn zero(g: f64) -> Self {
        Jbike6 {
            wheelbase: 0.0,
            head_angle: 0.0,
            trail: 0.0,
            g,
            rear_wheel: Wheel::default(),
            front_wheel: Wheel::default(),
            rider: Body::default(),
            frame: Body::default(),
            rack: Body::default(),
            fork: FrontBody::default(),
            basket: FrontBody::default(),
        }
    }

    /// The steer axis tilt from the vertical, λ = π/2 − head angle (rad).
    pub fn lam(&self) -> f64 {
        FRAC_PI_2 - self.head_angle
    }

    /// The centre of mass `(x, y)` of a front body in the JBike6 ground frame (m).
    pub fn front_xy(&self, body: &FrontBody) -> (f64, f64) {
        match body.position {
            FrontPosition::Ground { x, y } => (x, y),
            FrontPosition::SteerAxis { u, v } => {
                let (sl, cl) = self.lam().sin_cos();
                (
                    self.wheelbase + self.trail + u * cl - v * sl,
                    u * sl + v * cl,
                )
            }
        }
    }

    /// The centre of mass `(u, v)` of a front body in the steer-axis frame (m): the inverse of
    /// [`Jbike6::front_xy`], with the same sine and cosine of λ.
    pub fn front_uv(&self, body: &FrontBody) -> (f64, f64) {
        match body.position {
            FrontPosition::SteerAxis { u, v } => (u, v),
            FrontPosition::Ground { x, y } => self.uv_of(x, y),
        }
    }

    /// The steer-axis coordinates `(u, v)` of the point `(x, y)` of the JBike6 ground frame (m).
    fn uv_of(&self, x: f64, y: f64) -> (f64, f64) {
        let (sl, cl) = self.lam().sin_cos();
        let dx = x - (self.wheelbase + self.trail);
        (dx.mul_add(cl, y * sl), y.mul_add(cl, -(dx * sl)))
    }

    /// The same bicycle with every front body given in the steer-axis frame (u, v), as JBike6 saves
    /// bikes; a body already in (u, v) is unchanged.
    pub fn with_front_in_uv(&self) -> Jbike6 {
        let mut j = *self;
        for body in [&mut j.fork, &mut j.basket] {
            if let FrontPosition::Ground { x, y } = body.position {
                let (u, v) = self.uv_of(x, y);
                body.position = FrontPosition::SteerAxis { u, v };
            }
        }
        j
    }

    /// The JBike6 description of benchmark parameters: body B becomes the rider and body H the fork
    /// (in the steer-axis frame u, v); the frame, rack and basket are empty (zero mass and inertia).
    ///
    /// Each body's in-plane tensor (benchmark `Ixx`, `Izz` and `Ixz`, which is minus JBike6's `Ixy`) is
    /// diagonalised by [`principal_moments`] into `I11`, `I22` and `alpha`; the benchmark `Iyy` is
    /// JBike6's `Izz`. Wheels: diameter `2 r`, `Ixx` the diametral moment, `Izz` the polar one; the head
    /// angle is π/2 − λ. [`Jbike6::to_benchmark`] of the result gives back `b` to rounding (a few
    /// 1e-16 relative: the diagonalisation and the u, v rotation are undone with the same sines and
    /// cosines).
    pub fn from_benchmark(b: &Benchmark) -> Jbike6 {
        let mut j = Jbike6::zero(b.g);
        j.wheelbase = b.w;
        j.head_angle = FRAC_PI_2 - b.lam;
        j.trail = b.c;
        j.rear_wheel = Wheel {
            diameter: 2.0 * b.rR,
            mass: b.mR,
            Ixx: b.IRxx,
            Izz: b.IRyy,
        };
        j.front_wheel = Wheel {
            diameter: 2.0 * b.rF,
            mass: b.mF,
            Ixx: b.IFxx,
            Izz: b.IFyy,
        };
        let (I11, I22, alpha) = principal_moments(b.IBxx, b.IBzz, -b.IBxz);
        j.rider = Body {
            mass: b.mB,
            x: b.xB,
            y: -b.zB,
            I11,
            I22,
            Izz: b.IByy,
            alpha,
        };
        let (I11, I22, alpha) = principal_moments(b.IHxx, b.IHzz, -b.IHxz);
        let (u, v) = j.uv_of(b.xH, -b.zH);
        j.fork = FrontBody {
            mass: b.mH,
            position: FrontPosition::SteerAxis { u, v },
            I11,
            I22,
            Izz: b.IHyy,
            alpha,
        };
        j
    }

    /// The Schwinn Crown, JBike6's default bicycle, as in `reference/schwinn_crown_jbike6.toml`
    /// (angles given there in degrees, converted with [`f64::to_radians`]; g = 9.80665 m/s²).
    pub fn schwinn_crown() -> Self {
        let wheel = Wheel {
            diameter: 0.6858,
            mass: 1.818182,
            Ixx: 0.085513,
            Izz: 0.171026,
        };
        let body = |mass, x, y, I11, I22, Izz, alpha_deg: f64| Body {
            mass,
            x,
            y,
            I11,
            I22,
            Izz,
            alpha: alpha_deg.to_radians(),
        };
        let front = |mass, u, v, I11, I22, Izz, alpha_deg: f64| FrontBody {
            mass,
            position: FrontPosition::SteerAxis { u, v },
            I11,
            I22,
            Izz,
            alpha: alpha_deg.to_radians(),
        };
        Jbike6 {
            wheelbase: 1.016,
            head_angle: 70.977782_f64.to_radians(),
            trail: 0.090968,
            g: 9.80665,
            rear_wheel: wheel,
            front_wheel: wheel,
            rider: body(80.0, 0.3, 1.2, 10.531129, 2.468871, 12.0, -14.872437),
            frame: body(2.5, 0.3, 0.5, 0.058579, 0.341421, 0.4, 22.499995),
            rack: body(2.0, -0.1, 0.8, 0.02, 0.02, 0.02, 0.0),
            fork: front(1.5, 0.0, 0.6858, 0.05879, 0.000588, 0.05879, 19.022199),
            basket: front(1.5, 0.15, 0.8, 0.01, 0.01, 0.01, 0.0),
        }
    }

    /// The 25 benchmark parameters and g for this bicycle (see the module documentation).
    pub fn to_benchmark(&self) -> Benchmark {
        let rear = |b: &Body| Lump::new(b.mass, b.x, b.y, b.I11, b.I22, b.Izz, b.alpha);
        let front = |b: &FrontBody| {
            let (x, y) = self.front_xy(b);
            Lump::new(b.mass, x, y, b.I11, b.I22, b.Izz, b.alpha)
        };
        let b = combine(&[rear(&self.rider), rear(&self.frame), rear(&self.rack)]);
        let h = combine(&[front(&self.fork), front(&self.basket)]);
        // Benchmark axes: x forward, y right (= −z of JBike6), z down (= −y of JBike6). About the x and z
        // axes the moments are JBike6's Ixx and Iyy; about y, its Izz; the xz tensor element is −Ixy.
        Benchmark {
            w: self.wheelbase,
            c: self.trail,
            lam: self.lam(),
            g: self.g,
            rR: self.rear_wheel.diameter / 2.0,
            mR: self.rear_wheel.mass,
            IRxx: self.rear_wheel.Ixx,
            IRyy: self.rear_wheel.Izz,
            xB: b.x,
            zB: -b.y,
            mB: b.m,
            IBxx: b.xx,
            IByy: b.zz,
            IBzz: b.yy,
            IBxz: -b.xy,
            xH: h.x,
            zH: -h.y,
            mH: h.m,
            IHxx: h.xx,
            IHyy: h.zz,
            IHzz: h.yy,
            IHxz: -h.xy,
            rF: self.front_wheel.diameter / 2.0,
            mF: self.front_wheel.mass,
            IFxx: self.front_wheel.Ixx,
            IFyy: self.front_wheel.Izz,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combining_one_body_keeps_it() {
        let l = Lump::new(2.0, 0.3, 0.5, 1.0, 2.0, 3.0, 0.4);
        let c = combine(&[l]);
        assert_eq!(c.m, 2.0);
        assert!((c.x - 0.3).abs() < 1e-15 && (c.y - 0.5).abs() < 1e-15);
        assert!((c.xx - l.xx).abs() < 1e-15 && (c.xy - l.xy).abs() < 1e-15);
        assert!((c.zz - 3.0).abs() < 1e-15);
    }

    #[test]
    fn two_point_masses_follow_the_parallel_axis_theorem() {
        // 1 kg at (0, 0) and 1 kg at (2, 2): centre (1, 1); each is 1 m off in x and y.
        let c = combine(&[
            Lump::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            Lump::new(1.0, 2.0, 2.0, 0.0, 0.0, 0.0, 0.0),
        ]);
        assert_eq!((c.x, c.y), (1.0, 1.0));
        assert_eq!((c.xx, c.yy, c.zz), (2.0, 2.0, 4.0));
        // Tensor element −Σ m dx dy: both bodies have dx dy = +1.
        assert_eq!(c.xy, -2.0);
    }
}
