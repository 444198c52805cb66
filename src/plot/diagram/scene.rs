//! The geometry of the bike diagram, in JBike6's frame (m): the wheels, each body's dumbbell, the
//! total centre of mass, the steer axis and fork offset, and the extent of it all ([`Scene`]).

use super::super::style;
use super::warnings::{self, BodyMass};
use super::{disk_radius, dumbbell_arms, rim_inner_radius};
use crate::bike::{Benchmark, Bike, Body, Description, FrontBody, Jbike6, PlanarBody};
use plotters::style::RGBColor;

/// Body colours (Okabe–Ito): rider, frame, rack, fork, basket.
const RIDER: RGBColor = RGBColor(204, 121, 167);
const FRAME: RGBColor = RGBColor(96, 96, 96);
const RACK: RGBColor = RGBColor(230, 159, 0);
/// The fork (and the fork offset).
pub(super) const FORK: RGBColor = RGBColor(0, 158, 115);
const BASKET: RGBColor = RGBColor(86, 180, 233);

/// The largest disk drawn, in wheelbases: JBike6's 2-inch steel disks of an 80 kg rider (10 cm)
/// cover the rear wheel and the steer axis, so all disks are scaled down together to this.
const MAX_DISK: f64 = 0.045;

/// How far from the rear contact, in wheelbases (or metres, for a wheelbase under 1 m), the
/// diagram draws anything ([`Scene::bound`]).
const REACH: f64 = 10.0;

/// One body of the diagram.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct BodyShape {
    /// Its name ("rider", "B").
    pub(super) name: String,
    /// The legend text ("rider, 80 kg").
    pub(super) label: String,
    pub(super) mass: f64,
    /// Centre of mass (m).
    pub(super) at: (f64, f64),
    /// Angle of principal axis 1 from +x, counter-clockwise (rad).
    pub(super) alpha: f64,
    /// Half-lengths of the arms (m): axis 1, axis 2, z.
    pub(super) arms: [f64; 3],
    /// Radius of each disk (m), as drawn (JBike6's radius times [`Scene::disk_scale`]).
    pub(super) disk: f64,
    /// The semi-axes of its inertia ellipse (m), along axis 1 and axis 2: the radii of gyration
    /// √(I22/m) and √(I11/m), each about the other in-plane axis, so the ellipse is long where the
    /// body is.
    pub(super) gyration: [f64; 2],
    pub(super) color: RGBColor,
    /// Something about it is implausible (drawn in red).
    pub(super) odd: bool,
}

impl BodyShape {
    /// The ends of the in-plane arms: axis 1 (−, +) and axis 2 (−, +).
    pub(super) fn ends(&self) -> [(f64, f64); 4] {
        let (s, c) = self.alpha.sin_cos();
        let (x, y) = self.at;
        let [l1, l2, _] = self.arms;
        [
            (x - l1 * c, y - l1 * s),
            (x + l1 * c, y + l1 * s),
            (x + l2 * s, y - l2 * c),
            (x - l2 * s, y + l2 * c),
        ]
    }
}

/// A wheel of the diagram.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct WheelShape {
    /// Contact point x (m); the hub is at (x, r).
    pub(super) x: f64,
    pub(super) r: f64,
    pub(super) inner: f64,
}

/// Everything the diagram shows, in the JBike6 frame (m).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Scene {
    pub(super) wheelbase: f64,
    pub(super) trail: f64,
    /// Steer axis tilt from the vertical (rad).
    pub(super) lam: f64,
    pub(super) wheels: [WheelShape; 2],
    pub(super) bodies: Vec<BodyShape>,
    /// Total centre of mass and total mass.
    pub(super) com: Option<((f64, f64), f64)>,
    pub(super) warnings: Vec<String>,
    /// The factor (≤ 1) every disk radius is drawn at (area ∝ mass still holds between bodies).
    pub(super) disk_scale: f64,
}

impl Scene {
    /// The scene of `bike`, with the warnings on what is implausible in it.
    pub(super) fn new(bike: &Bike) -> Scene {
        let (j, names) = described(bike);
        let w = j.wheelbase;
        let (rr, rf) = (j.rear_wheel.diameter / 2.0, j.front_wheel.diameter / 2.0);
        let wheels = [
            WheelShape {
                x: 0.0,
                r: rr,
                inner: rim_inner_radius(rr, j.rear_wheel.mass),
            },
            WheelShape {
                x: w,
                r: rf,
                inner: rim_inner_radius(rf, j.front_wheel.mass),
            },
        ];
        let masses = body_masses(&j);
        let mut warnings = Vec::new();
        let mut bodies = Vec::new();
        let edges = (w.max(0.0) + rf, w.min(0.0) - rr);
        for (r, (name, label, color)) in masses.iter().zip(names) {
            let Some(arms) = dumbbell_arms(r.m, r.I11, r.I22, r.Izz) else {
                continue;
            };
            let found = warnings::of_body(name, r, edges);
            let odd = !found.is_empty();
            warnings.extend(found);
            bodies.push(BodyShape {
                name: name.to_string(),
                label: format!("{label}, {} kg", style::sig4(r.m)),
                mass: r.m,
                at: r.at,
                alpha: r.alpha,
                arms,
                disk: disk_radius(r.m),
                gyration: [(r.I22 / r.m).max(0.0).sqrt(), (r.I11 / r.m).max(0.0).sqrt()],
                color,
                odd,
            });
        }
        // The total centre of mass, wheels at their hubs.
        let parts = [
            (j.rear_wheel.mass, (0.0, rr)),
            (j.front_wheel.mass, (w, rf)),
        ];
        let com = centre_of_mass(parts.into_iter().chain(masses.iter().map(|r| (r.m, r.at))));
        warnings.extend(warnings::of_total(com, w));
        let largest = bodies.iter().map(|b| b.disk).fold(0.0, f64::max);
        let disk_scale = if largest > 0.0 && w.abs() > 0.0 {
            (MAX_DISK * w.abs() / largest).min(1.0)
        } else {
            1.0
        };
        for b in &mut bodies {
            b.disk *= disk_scale;
        }
        let mut scene = Scene {
            disk_scale,
            wheelbase: w,
            trail: j.trail,
            lam: j.lam(),
            wheels,
            bodies,
            com,
            warnings,
        };
        scene.bound();
        scene
    }

    /// Draws what lies beyond [`REACH`] wheelbases (at least [`REACH`] m) from the rear contact, or
    /// is that large, at that distance or size, and says so in a warning: a wheel's radius, a body's
    /// centre, arms and disks, the total centre of mass. (A bike of absurd sizes is drawn on purpose;
    /// unbounded, its picture would ask for billions of grid lines.)
    fn bound(&mut self) {
        let lim = REACH * self.wheelbase.abs().max(1.0);
        let mut over: Vec<String> = Vec::new();
        let mut clip = |what: String, v: &mut f64| {
            if v.abs() > lim {
                over.push(format!("{what} ({:.3e} m)", *v));
                *v = lim.copysign(*v);
            }
        };
        for (wh, name) in self.wheels.iter_mut().zip(["rear", "front"]) {
            clip(format!("the {name} wheel's radius"), &mut wh.r);
            wh.inner = wh.inner.min(wh.r.abs());
        }
        for b in &mut self.bodies {
            clip(format!("{}'s centre x", b.name), &mut b.at.0);
            clip(format!("{}'s centre y", b.name), &mut b.at.1);
            for (arm, axis) in b.arms.iter_mut().zip(["1", "2", "z"]) {
                clip(format!("{}'s dumbbell arm {axis}", b.name), arm);
            }
            clip(format!("{}'s disks", b.name), &mut b.disk);
            for (k, axis) in b.gyration.iter_mut().zip(["1", "2"]) {
                clip(format!("{}'s inertia ellipse {axis}", b.name), k);
            }
        }
        if let Some(((x, y), _)) = &mut self.com {
            clip("the total centre of mass x".to_string(), x);
            clip("the total centre of mass y".to_string(), y);
        }
        if !over.is_empty() {
            self.warnings.push(format!(
                "drawn out of scale, at {} m ({REACH} wheelbases): {}",
                style::sig4(lim),
                over.join(", ")
            ));
        }
    }

    /// The point where the steer axis meets the ground, and the unit vector up the axis.
    pub(super) fn steer_axis(&self) -> ((f64, f64), (f64, f64)) {
        let (s, c) = self.lam.sin_cos();
        ((self.wheelbase + self.trail, 0.0), (-s, c))
    }

    /// The steer axis as drawn, from the ground up to the height `top` (m): its two ends, the lower on
    /// the ground. An axis that does not rise (a tilt of 90° or more) is drawn along its direction
    /// from the ground point, `top` metres long, on the side above the ground.
    pub(super) fn steer_axis_line(&self, top: f64) -> ((f64, f64), (f64, f64)) {
        let (p0, d) = self.steer_axis();
        let d = if d.1 < 0.0 { (-d.0, -d.1) } else { d };
        let t = if d.1 > 1e-9 { top / d.1 } else { top };
        (p0, (p0.0 + t * d.0, p0.1 + t * d.1))
    }

    /// The fork offset (m): the distance from the front hub to the steer axis, positive ahead of it.
    pub(super) fn fork_offset(&self) -> f64 {
        let (p0, d) = self.steer_axis();
        let hub = (self.wheels[1].x, self.wheels[1].r);
        // The normal ahead of the axis (d turned clockwise).
        (hub.0 - p0.0) * d.1 - (hub.1 - p0.1) * d.0
    }

    /// Whether the fork offset is drawn: a front wheel with a radius and an offset not zero.
    pub(super) fn fork_offset_drawn(&self) -> bool {
        self.wheels[1].r > 0.0 && self.fork_offset().abs() > 1e-9
    }

    /// The foot of the perpendicular from the front hub to the steer axis.
    pub(super) fn fork_foot(&self) -> (f64, f64) {
        let (p0, d) = self.steer_axis();
        let hub = (self.wheels[1].x, self.wheels[1].r);
        let t = (hub.0 - p0.0) * d.0 + (hub.1 - p0.1) * d.1;
        (p0.0 + t * d.0, p0.1 + t * d.1)
    }

    /// The bounding box of everything drawn (m): (x0, x1, y0, y1), the bodies as dumbbells or, with
    /// `ellipses`, as their inertia ellipses.
    pub(super) fn extent(&self, ellipses: bool) -> (f64, f64, f64, f64) {
        let mut b = (0.0f64, self.wheelbase, 0.0f64, 0.0f64);
        let mut add = |x: f64, y: f64| {
            if x.is_finite() && y.is_finite() {
                b.0 = b.0.min(x);
                b.1 = b.1.max(x);
                b.2 = b.2.min(y);
                b.3 = b.3.max(y);
            }
        };
        for wh in &self.wheels {
            add(wh.x - wh.r, 0.0);
            add(wh.x + wh.r, 2.0 * wh.r);
        }
        for body in &self.bodies {
            if ellipses {
                let r = body.gyration[0].max(body.gyration[1]);
                add(body.at.0 - r, body.at.1 - r);
                add(body.at.0 + r, body.at.1 + r);
                continue;
            }
            for (x, y) in body.ends().into_iter().chain([body.at]) {
                add(x - body.disk, y - body.disk);
                add(x + body.disk, y + body.disk);
            }
        }
        let (p0, _) = self.steer_axis();
        add(p0.0, p0.1);
        let foot = self.fork_foot();
        add(foot.0, foot.1);
        if let Some(((x, y), _)) = self.com {
            add(x, y);
        }
        b
    }
}

/// The bike in JBike6's description, and the (name, legend text, colour) of its five bodies: a
/// benchmark bike's rider and fork are its bodies B and H.
fn described(bike: &Bike) -> (Jbike6, [(&'static str, &'static str, RGBColor); 5]) {
    match &bike.description {
        Description::Jbike6(j) => (
            *j,
            [
                ("rider", "rider", RIDER),
                ("frame", "frame", FRAME),
                ("rack", "rack", RACK),
                ("fork", "fork", FORK),
                ("basket", "basket", BASKET),
            ],
        ),
        Description::Benchmark(b) if bike.rider().is_some() => {
            // A rider added to B (`--rider`): the bare rear frame and the rider, each its own body.
            let mounted = bike.rider().expect("a rider");
            let with_b = |body: PlanarBody| {
                let mut v = b.to_array();
                for (symbol, x) in ["mB", "xB", "zB", "IBxx", "IBxz", "IByy", "IBzz"]
                    .iter()
                    .zip(body.to_array())
                {
                    v[Benchmark::index_of(symbol).expect("a benchmark symbol")] = x;
                }
                Jbike6::from_benchmark(&Benchmark::from_array(v))
            };
            let mut j = with_b(mounted.frame);
            j.frame = j.rider;
            j.rider = with_b(mounted.rider).rider;
            (
                j,
                [
                    ("rider", "rider", RIDER),
                    ("B", "B: rear frame", FRAME),
                    ("rack", "rack", RACK),
                    ("H", "H: front frame and handlebar", FORK),
                    ("basket", "basket", BASKET),
                ],
            )
        }
        Description::Benchmark(b) => (
            Jbike6::from_benchmark(b),
            [
                ("B", "B: rear frame and rider", RIDER),
                ("frame", "frame", FRAME),
                ("rack", "rack", RACK),
                ("H", "H: front frame and handlebar", FORK),
                ("basket", "basket", BASKET),
            ],
        ),
    }
}

/// The five bodies' masses and inertias: rider, frame, rack, fork, basket.
fn body_masses(j: &Jbike6) -> [BodyMass; 5] {
    let rear = |b: &Body| BodyMass {
        m: b.mass,
        at: (b.x, b.y),
        I11: b.I11,
        I22: b.I22,
        Izz: b.Izz,
        alpha: b.alpha,
    };
    let front = |b: &FrontBody| BodyMass {
        m: b.mass,
        at: j.front_xy(b),
        I11: b.I11,
        I22: b.I22,
        Izz: b.Izz,
        alpha: b.alpha,
    };
    [
        rear(&j.rider),
        rear(&j.frame),
        rear(&j.rack),
        front(&j.fork),
        front(&j.basket),
    ]
}

/// The centre of mass and total mass of the point masses `(m, at)` of positive mass; `None` when
/// there are none.
fn centre_of_mass(parts: impl Iterator<Item = (f64, (f64, f64))>) -> Option<((f64, f64), f64)> {
    let mut m_t = 0.0;
    let (mut sx, mut sy) = (0.0, 0.0);
    for (m, (x, y)) in parts.filter(|(m, _)| *m > 0.0) {
        m_t += m;
        sx += m * x;
        sy += m * y;
    }
    (m_t > 0.0).then(|| ((sx / m_t, sy / m_t), m_t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scene_of_the_benchmark_and_of_an_implausible_bike() {
        let bike = Bike::meijaard2007();
        let sc = Scene::new(&bike);
        let names: Vec<&str> = sc.bodies.iter().map(|b| b.name.as_str()).collect();
        assert_eq!(names, ["B", "H"]);
        assert!(sc.warnings.is_empty(), "{:?}", sc.warnings);
        assert!((sc.bodies[0].at.0 - 0.3).abs() < 1e-12 && (sc.bodies[0].at.1 - 0.9).abs() < 1e-12);
        assert!((sc.bodies[1].at.0 - 0.9).abs() < 1e-12 && (sc.bodies[1].at.1 - 0.7).abs() < 1e-12);
        let ((x, y), m) = sc.com.unwrap();
        assert!((m - 94.0).abs() < 1e-12);
        let want_x = (85.0 * 0.3 + 4.0 * 0.9 + 3.0 * 1.02) / 94.0;
        let want_y = (2.0 * 0.3 + 85.0 * 0.9 + 4.0 * 0.7 + 3.0 * 0.35) / 94.0;
        assert!((x - want_x).abs() < 1e-12 && (y - want_y).abs() < 1e-12);
        // The steer axis meets the ground at w + c.
        assert!((sc.steer_axis().0.0 - 1.1).abs() < 1e-12);

        // A rider under the ground and a fork ahead of the front wheel are named.
        let mut j = Jbike6::schwinn_crown();
        j.rider.y = -0.3;
        j.fork.position = crate::bike::FrontPosition::Ground { x: 1.8, y: 0.5 };
        let odd = Bike::new("odd", Description::Jbike6(j));
        let sc = Scene::new(&odd);
        let text = sc.warnings.join("\n");
        assert!(
            text.contains("rider: centre of mass under the ground"),
            "{text}"
        );
        assert!(
            text.contains("fork: centre of mass ahead of the front wheel"),
            "{text}"
        );
        assert!(sc.bodies.iter().filter(|b| b.odd).count() == 2);
    }
}
