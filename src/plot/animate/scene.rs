//! The 3-D scene of an animation: the bicycle of one state placed in the world ([`place`]), and the
//! fixed oblique camera that draws it ([`Camera`], orthographic).
//!
//! The world's axes are the ground frame's turned up, so that the view's sums read naturally: x
//! forward (the ground frame's x), y to the left, z up, metres. The nonlinear model gives the
//! bicycle's shape in its yaw frame (origin at the rear contact, x forward, y right, z down,
//! `nonlinear::kinematics`); a yaw-frame vector p is at (x, y, 0) + Rz(ψ) p in the ground frame.

use crate::nonlinear::Whipple;
use crate::nonlinear::simulate::{State, index};
use crate::nonlinear::vec3::V3;

/// A world point or direction: x forward, y left, z up (m).
pub(super) type P3 = [f64; 3];

pub(super) fn add(a: P3, b: P3) -> P3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(super) fn sub(a: P3, b: P3) -> P3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(super) fn mul(a: P3, k: f64) -> P3 {
    [a[0] * k, a[1] * k, a[2] * k]
}

pub(super) fn dot(a: P3, b: P3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: P3, b: P3) -> P3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: P3) -> P3 {
    let n = dot(a, a).sqrt();
    if n > 0.0 { mul(a, 1.0 / n) } else { a }
}

/// A wheel placed in the world.
#[derive(Debug, Clone, Copy)]
pub(super) struct Wheel {
    /// Its centre (its contact point for a skate).
    pub(super) centre: P3,
    /// Its radius (m; 0 for a skate).
    pub(super) radius: f64,
    /// The first spoke's direction (unit, in the wheel plane): the frame's x axis turned by the
    /// wheel's angle about the axle, so it turns with the wheel's absolute angle.
    pub(super) spoke: P3,
    /// axle × spoke (unit, in the wheel plane).
    pub(super) across: P3,
    /// Its contact point.
    pub(super) contact: P3,
    /// Its line on the ground, forward (unit).
    pub(super) heading: P3,
}

impl Wheel {
    /// The point of the rim at angle `a` from the first spoke.
    pub(super) fn rim(&self, a: f64) -> P3 {
        let (s, c) = a.sin_cos();
        add(
            self.centre,
            mul(add(mul(self.spoke, c), mul(self.across, s)), self.radius),
        )
    }
}

/// The bicycle of one state in the world.
#[derive(Debug, Clone, Copy)]
pub(super) struct Bike3d {
    /// The rear wheel (or skate).
    pub(super) rear: Wheel,
    /// The front wheel (or skate).
    pub(super) front: Wheel,
    /// The rear frame's mass centre (B, with the rider).
    pub(super) b: P3,
    /// The front frame's mass centre (H).
    pub(super) h: P3,
    /// The steer axis's point that is on the ground in the reference configuration.
    pub(super) joint: P3,
    /// The steer axis (unit, down and forward).
    pub(super) axis: P3,
    /// The front frame's lateral axis (unit): the handlebar's direction, turned by the steer.
    pub(super) bar: P3,
}

impl Bike3d {
    /// The point of the steer axis at `s` metres from the joint along the axis (down positive).
    pub(super) fn on_axis(&self, s: f64) -> P3 {
        add(self.joint, mul(self.axis, s))
    }

    /// Where `p`'s foot on the steer axis is (m from the joint, down positive).
    pub(super) fn along_axis(&self, p: P3) -> f64 {
        dot(sub(p, self.joint), self.axis)
    }
}

/// The bicycle at state `y` in the world, `None` where no pitch puts the front wheel on the
/// ground (past a fall).
pub(super) fn place(model: &Whipple, y: &State) -> Option<Bike3d> {
    let g = &model.geometry;
    let (phi, delta) = (y[index::ROLL], y[index::STEER]);
    let theta = model.pitch(phi, delta).ok()?;
    let p = g.pose(phi, theta, delta);
    let (s, c) = y[index::YAW].sin_cos();
    let dir = |v: V3<f64>| {
        let [a, b, z] = v.re();
        [c * a - s * b, -(s * a + c * b), -z]
    };
    let at = |v: V3<f64>| add(dir(v), [y[index::X], -y[index::Y], 0.0]);
    // A wheel's spokes turn with its angle relative to its frame about the frame's y axis (the
    // axle): x ↦ x cos β − z sin β; the frame's own pitch is in its axes.
    let wheel = |axes: &crate::nonlinear::vec3::M3<f64>,
                 angle: f64,
                 centre: V3<f64>,
                 contact: V3<f64>,
                 radius: f64| {
        let (sb, cb) = angle.sin_cos();
        let spoke = unit(dir(axes.col(0) * cb - axes.col(2) * sb));
        let axle = unit(dir(axes.col(1)));
        // The line on the ground: the axle's horizontal part turned a right angle (forward).
        let heading = unit([-axle[1], axle[0], 0.0]);
        let heading = if dot(heading, dir(axes.col(0))) < 0.0 {
            mul(heading, -1.0)
        } else {
            heading
        };
        Wheel {
            centre: at(centre),
            radius,
            spoke,
            across: unit(cross(axle, spoke)),
            contact: at(contact),
            heading,
        }
    };
    let rear = wheel(
        &p.rear_axes,
        y[index::REAR_WHEEL],
        p.centre[0],
        V3::zero(),
        g.r_r,
    );
    let front = wheel(
        &p.front_axes,
        y[index::FRONT_WHEEL],
        p.centre[3],
        p.front_contact,
        g.r_f,
    );
    Some(Bike3d {
        rear,
        front,
        b: at(p.centre[1]),
        h: at(p.centre[2]),
        joint: at(p.joint),
        axis: unit(dir(p.axis)),
        bar: unit(dir(p.front_axes.col(1))),
    })
}

/// A fixed orthographic camera: its view's right and up directions and the direction towards it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Camera {
    right: P3,
    up: P3,
    toward: P3,
}

impl Camera {
    /// The camera `azimuth` radians round from straight behind towards the bicycle's right side,
    /// `elevation` radians above the ground (both in (0, π/2)).
    pub(super) fn new(azimuth: f64, elevation: f64) -> Camera {
        let (sa, ca) = azimuth.sin_cos();
        let (se, ce) = elevation.sin_cos();
        // Behind is −x, the right side −y (the world's y is to the left).
        let toward = [-ce * ca, -ce * sa, se];
        let right = unit(cross(mul(toward, -1.0), [0.0, 0.0, 1.0]));
        let up = cross(right, mul(toward, -1.0));
        Camera { right, up, toward }
    }

    /// `p` on the view plane (m; right, up).
    pub(super) fn view(&self, p: P3) -> (f64, f64) {
        (dot(p, self.right), dot(p, self.up))
    }

    /// How near `p` is to the camera (m; larger is nearer).
    pub(super) fn depth(&self, p: P3) -> f64 {
        dot(p, self.toward)
    }

    /// The ground point (z = 0) seen at `(a, b)` on the view plane.
    pub(super) fn on_ground(&self, (a, b): (f64, f64)) -> P3 {
        let p = add(mul(self.right, a), mul(self.up, b));
        add(p, mul(self.toward, -p[2] / self.toward[2]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::benchmark::Benchmark;

    #[test]
    fn the_upright_bicycle_stands_on_its_wheels() {
        let model = Whipple::new(&Benchmark::meijaard2007());
        let mut y = State::zeros();
        y[index::X] = 2.0;
        y[index::YAW] = 0.3;
        let bike = place(&model, &y).unwrap();
        let g = &model.geometry;
        for (w, r) in [(bike.rear, g.r_r), (bike.front, g.r_f)] {
            assert!(w.contact[2].abs() < 1e-12, "{:?}", w.contact);
            assert!((w.centre[2] - r).abs() < 1e-12);
            // The rim's lowest point is the contact, whatever the spokes' angle.
            let low = (0..3600)
                .map(|k| w.rim(f64::from(k) * std::f64::consts::TAU / 3600.0)[2])
                .fold(f64::INFINITY, f64::min);
            assert!(low.abs() < 1e-6, "{low}");
            assert!((dot(w.heading, [0.3f64.cos(), -0.3f64.sin(), 0.0]) - 1.0).abs() < 1e-12);
        }
        assert_eq!(bike.rear.contact, [2.0, 0.0, 0.0]);
        let base = sub(bike.front.contact, bike.rear.contact);
        assert!((dot(base, base).sqrt() - 1.02).abs() < 1e-12);
        // The steer axis meets the ground at the joint, in front of the front contact by the trail.
        assert!(bike.joint[2].abs() < 1e-12);
        assert!((dot(sub(bike.joint, bike.front.contact), bike.rear.heading) - 0.08).abs() < 1e-12);
    }

    #[test]
    fn the_wheels_roll_their_rims_through_the_contacts() {
        use crate::control::simulate::Simulation;
        use crate::nonlinear::simulate::{Tolerances, simulate};
        let model = Whipple::new(&Benchmark::meijaard2007());
        let sim = Simulation {
            speed: 4.6,
            initial: [0.0, 0.0, 0.5, 0.0],
            duration: 1.0,
            step: 1e-4,
            ..Default::default()
        };
        let run = simulate(&model, &sim, Tolerances::FINE).unwrap();
        for k in [0, 2000, 7000] {
            let (a, b) = (
                place(&model, &run.states[k]).unwrap(),
                place(&model, &run.states[k + 1]).unwrap(),
            );
            for (wa, wb) in [(a.rear, b.rear), (a.front, b.front)] {
                // The material point of the rim at the contact at t moves by O(dt²), the centre by v dt.
                let down = sub(wa.contact, wa.centre);
                let angle = dot(down, wa.across).atan2(dot(down, wa.spoke));
                let slip = sub(wb.rim(angle), wa.rim(angle));
                let moved = sub(wb.centre, wa.centre);
                let (slip, moved) = (dot(slip, slip).sqrt(), dot(moved, moved).sqrt());
                assert!(moved > 4e-4 && slip < 1e-3 * moved, "{slip} {moved}");
            }
        }
    }

    #[test]
    fn the_camera_sees_from_behind_right_above() {
        let cam = Camera::new(1.0, 0.4);
        // Forward is to the right on the screen, up is up, and the rear is nearer than the front.
        assert!(cam.view([1.0, 0.0, 0.0]).0 > 0.0);
        assert!(cam.view([0.0, 0.0, 1.0]).1 > 0.0);
        assert!(cam.depth([-1.0, 0.0, 0.0]) > cam.depth([1.0, 0.0, 0.0]));
        assert!(cam.depth([0.0, -1.0, 0.0]) > cam.depth([0.0, 1.0, 0.0]));
        let p = cam.on_ground((0.3, -0.2));
        assert!(p[2].abs() < 1e-12);
        let v = cam.view(p);
        assert!((v.0 - 0.3).abs() < 1e-12 && (v.1 + 0.2).abs() < 1e-12);
    }
}
