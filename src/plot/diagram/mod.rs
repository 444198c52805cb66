//! The bike diagram of JBike6 ([`diagram`]): the bicycle drawn to scale in its plane of symmetry, with
//! each body's mass and inertia shown as a six-disk dumbbell or ([`Inertia::Ellipse`]) an inertia ellipse.
//!
//! What is drawn (the JBike6 thesis, "The Bike Diagram" and "More on the Bike Diagram"), in JBike6's
//! frame (origin at the rear contact, x forward, y up; metres both ways, equal scales):
//!
//! - the ground (y = 0; what lies below it is shaded, so a body under the ground shows at a glance);
//! - the wheels: the outer circle at the rim radius r, the inner one at √(r² − m/(400π)) (the rim made of
//!   2-inch steel, density 7874 kg/m³: 400π R² kg per m² of face; drawn at least 4 px deep), a cross at
//!   the hub; a wheel of radius 0 (a skate) as a dot at its contact;
//! - the steer axis, dotted, from the ground up, and the fork offset (from the front hub,
//!   perpendicular to the axis; drawn where it is not 0, its value on a leader line);
//! - every body with mass at its centre of mass, as a dumbbell on its principal axes: the mass split into
//!   six point masses m/6 at ±L1 along axis 1, ±L2 along axis 2 and ±Lz along z (out of the plane), so
//!   that I11 = (m/3)(L2² + Lz²), I22 = (m/3)(L1² + Lz²) and Izz = (m/3)(L1² + L2²) ([`dumbbell_arms`]),
//!   each point mass a disk of radius √((m/6)/(400π)) (five are visible: the two on z overlap at the
//!   centre), all disks scaled down together so the largest is 4.5% of the wheelbase. Or, with
//!   [`Inertia::Ellipse`], the body's inertia ellipse (see [`Inertia`]). A jbike6 bike shows its rider, frame, rack, fork and basket; a benchmark bike its bodies B
//!   and H (from the in-plane tensors, the README's "Bike files", through
//!   [`Jbike6::from_benchmark`](crate::bike::Jbike6::from_benchmark));
//! - the total centre of mass (wheels included), the wheelbase and the trail as dimension lines below
//!   the ground (a trail too short for a line as a labelled point), the head angle beside the steer
//!   axis; every label placed clear of the others and of the marks (`labels`);
//! - optionally ([`DiagramOptions::axes`]) the xy frame at the rear contact and the steer-axis frame uv
//!   where the axis meets the ground.
//!
//! Implausible inputs are named in red under the title and their bodies labelled in red: a centre of
//! mass under the ground, a body ahead of the front wheel or behind the rear one, the total centre of
//! mass outside the wheelbase (the bike tips over), inertias that break the triangle inequality.
//! What lies or reaches beyond 10 wheelbases from the rear contact (a wheel radius, a body's centre,
//! arm or disk, the total centre of mass) is drawn at that distance, with a warning that names it.
//!
//! This file owns the public items: the options, what is reported, the dumbbell and rim formulas and
//! [`diagram`] itself. The submodules: `scene` (the geometry of the bike and its bodies), `warnings`
//! (what is implausible), `draw` (the figure, in named steps), `annotate` (its labels), `labels`
//! (their placement) and `shapes` (its pixel shapes).

mod annotate;
mod draw;
mod labels;
mod scene;
mod shapes;
#[cfg(test)]
mod tests;
mod warnings;

use super::font::Font;
use super::{Format, Look, PlotError, check_size, render};
use crate::bike::Bike;
use draw::DiagramFigure;
use scene::Scene;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// How a body's mass and inertia are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Inertia {
    /// JBike6's dumbbell: six equal disks on the principal axes ([`dumbbell_arms`]).
    #[default]
    Disks,
    /// BicycleParameters' inertia ellipse: centred on the centre of mass, turned with the in-plane
    /// principal axes, semi-axes the radii of gyration √(I22/m) along axis 1 and √(I11/m) along axis 2
    /// (each about the other in-plane axis: the ellipse is long where the body is long).
    Ellipse,
}

/// Options of [`diagram`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DiagramOptions {
    /// How each body's inertia is drawn.
    pub inertia: Inertia,
    /// Also draw the xy frame (at the rear contact) and the steer-axis frame uv (where the steer axis
    /// meets the ground), as JBike6's "show axes" setting did.
    pub axes: bool,
    /// The page: size, dpi, font size, line width, title (default: the screen style, 1200 × 800
    /// px).
    pub look: Look,
    /// The TrueType font file; `None` draws with the embedded DejaVu Sans.
    pub font: Option<PathBuf>,
}

/// What [`diagram`] drew.
#[derive(Debug, Clone, PartialEq)]
pub struct DiagramInfo {
    /// The file format written.
    pub format: Format,
    /// The PNG's size in pixels (width, height) at the page's dpi.
    pub size: (u32, u32),
    /// The font file the text was drawn with; `None` for the embedded DejaVu Sans.
    pub font: Option<PathBuf>,
    /// The implausible inputs named on the picture (empty for an ordinary bike).
    pub warnings: Vec<String>,
}

/// The half-lengths `[L1, L2, Lz]` (m) of the dumbbell arms of a body of mass `m` (kg) with principal
/// moments `I11`, `I22` (in the plane) and `Izz` (out of it) (kg m²): six point masses m/6 at ±L1 on
/// axis 1, ±L2 on axis 2 and ±Lz on z have these moments, I11 = (m/3)(L2² + Lz²) and so on, so
/// L1² = 3 (I22 + Izz − I11) / (2m), L2² = 3 (I11 + Izz − I22) / (2m), Lz² = 3 (I11 + I22 − Izz) / (2m).
///
/// The triangle inequalities make every square ≥ 0; a negative one (inertias that break them, or
/// rounding) is taken as 0. `None` when the mass is not positive.
#[allow(non_snake_case)]
pub fn dumbbell_arms(m: f64, I11: f64, I22: f64, Izz: f64) -> Option<[f64; 3]> {
    if !(m > 0.0 && m.is_finite()) {
        return None;
    }
    let k = 3.0 / (2.0 * m);
    let arm = |sq: f64| (k * sq).max(0.0).sqrt();
    Some([
        arm(I22 + Izz - I11),
        arm(I11 + Izz - I22),
        arm(I11 + I22 - Izz),
    ])
}

/// The radius (m) of each of the six disks of a body of mass `m` (kg): a 2-inch steel disk of mass
/// m/6, √((m/6)/(400π)).
pub fn disk_radius(m: f64) -> f64 {
    (m.max(0.0) / 6.0 / (400.0 * PI)).sqrt()
}

/// The inner radius (m) of the rim of a wheel of radius `r` (m) and mass `m` (kg): √(r² − m/(400π)),
/// 0 when the mass would fill the whole disk.
pub fn rim_inner_radius(r: f64, m: f64) -> f64 {
    (r * r - m.max(0.0) / (400.0 * PI)).max(0.0).sqrt()
}

/// The bike diagram of `bike`, written to `out` (`.png` or `.svg`), titled with the bike's name (see the
/// module documentation for what it shows).
///
/// Errors: [`PlotError::Format`], [`PlotError::Size`] (smaller than 420 × 280 layout pixels: 29 × 19 ems of the text), [`PlotError::NoFont`] or
/// [`PlotError::BadFont`], [`PlotError::NoData`] for a bike whose wheelbase or steer-axis tilt is not
/// finite, [`PlotError::Draw`].
pub fn diagram(bike: &Bike, opts: &DiagramOptions, out: &Path) -> Result<DiagramInfo, PlotError> {
    let format = Format::from_path(out)?;
    let font = Font::load(opts.font.as_deref())?;
    let page = opts.look.page((1200, 800), &font)?;
    check_size(&page, (420, 280))?;
    let scene = Scene::new(bike);
    if !(scene.wheelbase.is_finite() && scene.lam.is_finite() && scene.trail.is_finite()) {
        return Err(PlotError::NoData);
    }
    let fig = DiagramFigure {
        scene: &scene,
        font: &font,
        name: &bike.name,
        axes: opts.axes,
        inertia: opts.inertia,
        labels: Default::default(),
        page: &page,
    };
    render(&fig, out, &page)?;
    Ok(DiagramInfo {
        format,
        size: page.pixels(),
        font: font.path().map(Path::to_path_buf),
        warnings: scene.warnings.clone(),
    })
}
