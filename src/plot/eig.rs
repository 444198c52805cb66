//! The eigenvalue plots: [`eig`] (Re λ against speed) and [`eig4`] (four views in one figure).

use super::font::Font;
use super::legend::{self, Entry, Symbol};
use super::marks::{self, Mark};
use super::style::{self, CAPSIZE, DOUBLE, GRID_BOLD, GRID_LIGHT, INK, NOTE, STABLE, WEAVE, ZERO};
use super::{DrawResult, Figure, Format, PlotError, check_size, de, render};
use crate::eigen::{self, C64, Mode};
use crate::linear::Matrices;
use crate::stability::{self, CharPoly, CriticalSpeeds, DoubleRoot, Interval};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

/// The speeds to compute eigenvalues at: `count` equally spaced speeds from `min` to `max` (m/s),
/// both included.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedRange {
    /// Lowest speed (m/s).
    pub min: f64,
    /// Highest speed (m/s).
    pub max: f64,
    /// Number of speeds (at least 2).
    pub count: usize,
}

impl Default for SpeedRange {
    /// 0 to 10 m/s, 201 speeds (every 0.05 m/s).
    fn default() -> Self {
        SpeedRange {
            min: 0.0,
            max: 10.0,
            count: 201,
        }
    }
}

impl SpeedRange {
    /// A checked speed range: `min < max`, both finite, `count >= 2`, else [`PlotError::Speeds`].
    pub fn new(min: f64, max: f64, count: usize) -> Result<Self, PlotError> {
        let r = SpeedRange { min, max, count };
        r.check()?;
        Ok(r)
    }

    fn check(&self) -> Result<(), PlotError> {
        if !(self.min.is_finite() && self.max.is_finite() && self.min < self.max && self.count >= 2)
        {
            return Err(PlotError::Speeds {
                min: self.min,
                max: self.max,
                count: self.count,
            });
        }
        Ok(())
    }

    /// The speeds, ascending; the first is exactly `min` and the last exactly `max`.
    pub fn values(&self) -> Vec<f64> {
        crate::grid::linspace(self.min, self.max, self.count.max(2))
    }
}

/// Options of [`eig`] and [`eig4`].
#[derive(Debug, Clone, PartialEq)]
pub struct EigOptions {
    /// [`eig`] only: also draw |Im λ| of each complex pair (rad/s), as dashed curves in the mode's
    /// colour ([`eig4`] always shows Im λ).
    pub imag: bool,
    /// The window (lo, hi) the eigenvalue axes are clipped to (1/s for Re λ, rad/s for Im λ):
    /// an axis spans the data with a margin, but no further than the window; what lies outside is not
    /// drawn and the subtitle says so. `None` shows everything, as JBike6 did. Default: −10 to 10,
    /// which shows the weave and capsize region of an ordinary bicycle while the castor mode, far
    /// below at higher speeds, would squash it.
    pub window: Option<(f64, f64)>,
    /// Picture size in pixels (width, height); `None`: 1200 × 800 for [`eig`], 1600 × 1200 for
    /// [`eig4`]. Text scales with the size.
    pub size: Option<(u32, u32)>,
    /// The TrueType font file; `None` searches [`super::FONT_SEARCH_PATHS`].
    pub font: Option<PathBuf>,
}

impl Default for EigOptions {
    fn default() -> Self {
        EigOptions {
            imag: false,
            window: Some((-10.0, 10.0)),
            size: None,
            font: None,
        }
    }
}

/// What a plot function drew.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotInfo {
    /// The file format written.
    pub format: Format,
    /// Picture size in pixels (width, height).
    pub size: (u32, u32),
    /// The font file the text was drawn with.
    pub font: PathBuf,
    /// The range of the Re λ axis (for [`eig`] with `imag`, the axis shared with |Im λ|).
    pub value_range: (f64, f64),
    /// How many eigenvalue values fell outside the axes (the window) and were not drawn: for [`eig`]
    /// Re λ and |Im λ| values, for [`eig4`] eigenvalues with Re λ or Im λ outside.
    pub hidden: usize,
}

/// The eigenvalue plot of JBike6: the real parts of the eigenvalues against speed, written to `out`
/// (`.png` or `.svg`), titled `name`.
///
/// Each mode (weave, capsize, castor, labelled along its branch by [`eigen::labelled_table`], each
/// sign of speed on its own) has a colour; a real eigenvalue is a filled dot at every speed (dense
/// enough to read as a dark curve), the real part of a complex pair a light line with hollow rings
/// spaced along it. With `opts.imag`, |Im λ| of each pair is a dashed curve in the mode's colour.
/// The stable speeds are shaded light green; the weave, capsize and double-root speeds are vertical
/// lines labelled with their values ("weave 4.2924 m/s") in a strip above the plot area, and the
/// double eigenvalues are diamonds. The legend is a column to the right of the plot area, the
/// subtitle gives the speed range, the stable speeds and what the window clipped.
pub fn eig(
    m: &Matrices,
    name: &str,
    speeds: &SpeedRange,
    opts: &EigOptions,
    out: &Path,
) -> Result<PlotInfo, PlotError> {
    let size = opts.size.unwrap_or((1200, 800));
    let Prepared {
        format,
        window,
        font,
        data,
    } = prepare(m, speeds, opts, out, size, (640, 420))?;

    // The value axis: Re λ and, with imag, |Im λ|; zero is always in range (the stability boundary).
    let mut vals: Vec<f64> = data.pts.iter().filter(|p| p.rep).map(|p| p.z.re).collect();
    if opts.imag {
        vals.extend(
            data.pts
                .iter()
                .filter(|p| p.rep && !p.real)
                .map(|p| p.z.im.abs()),
        );
    }
    let yr = value_axis(&vals, window, false);
    let mut clip = Clip::new(yr);
    for p in data.pts.iter().filter(|p| p.rep) {
        clip.check(p.mode, Quantity::Re, p.z.re);
        if opts.imag && !p.real {
            clip.check(p.mode, Quantity::AbsIm, p.z.im.abs());
        }
    }
    let fig = EigFigure {
        data: &data,
        font: &font,
        name,
        imag: opts.imag,
        yr,
        clip: &clip,
        window,
    };
    render(&fig, out, size)?;
    Ok(PlotInfo {
        format,
        size,
        font: font.path().to_path_buf(),
        value_range: yr,
        hidden: clip.hidden,
    })
}

/// JBike6's four eigenvalue views in one 2 × 2 figure, written to `out` (`.png` or `.svg`), titled
/// `name`: v–Re λ, v–Im λ, Re λ–Im λ (the eigenvalues in the complex plane, traced over speed) and
/// the 3-D curve (v, Re λ, Im λ).
///
/// Markers as in [`eig`]: mode colours, filled dots for real eigenvalues, rings on light lines for
/// the members of complex pairs (both members in the Im views). The v–Im view shows only the complex
/// pairs (a real eigenvalue would sit on Im λ = 0); the complex-plane and 3-D views show all. The v
/// views shade the stable speeds and draw the critical-speed lines, whose values are in the legend
/// below the views. Both eigenvalue axes use `opts.window` (Im λ symmetric about 0).
/// `opts.imag` is ignored.
pub fn eig4(
    m: &Matrices,
    name: &str,
    speeds: &SpeedRange,
    opts: &EigOptions,
    out: &Path,
) -> Result<PlotInfo, PlotError> {
    let size = opts.size.unwrap_or((1600, 1200));
    let Prepared {
        format,
        window,
        font,
        data,
    } = prepare(m, speeds, opts, out, size, (900, 700))?;

    let re: Vec<f64> = data.pts.iter().map(|p| p.z.re).collect();
    let im: Vec<f64> = data.pts.iter().map(|p| p.z.im).collect();
    let rer = value_axis(&re, window, false);
    let imr = value_axis(&im, window, true);
    let mut clip = Clip::new(rer);
    let mut clip_im = Clip::new((f64::NEG_INFINITY, imr.1));
    for p in &data.pts {
        clip.check(p.mode, Quantity::Re, p.z.re);
        clip_im.check(p.mode, Quantity::AbsIm, p.z.im.abs());
    }
    let hidden = data
        .pts
        .iter()
        .filter(|p| !inside(p.z.re, rer) || !inside(p.z.im, imr))
        .count();
    clip.notes.extend(clip_im.notes);
    clip.hidden = hidden;
    let fig = Eig4Figure {
        data: &data,
        font: &font,
        name,
        rer,
        imr,
        clip: &clip,
        window,
    };
    render(&fig, out, size)?;
    Ok(PlotInfo {
        format,
        size,
        font: font.path().to_path_buf(),
        value_range: rer,
        hidden,
    })
}

/// What both eigenvalue plots need once their inputs are checked.
struct Prepared {
    format: Format,
    window: Option<(f64, f64)>,
    font: Font,
    data: Data,
}

/// The checks both eigenvalue plots make before drawing, in their documented order (size, format,
/// speeds, window, font, data), so an error writes nothing.
fn prepare(
    m: &Matrices,
    speeds: &SpeedRange,
    opts: &EigOptions,
    out: &Path,
    size: (u32, u32),
    min_size: (u32, u32),
) -> Result<Prepared, PlotError> {
    check_size(size, min_size)?;
    let format = Format::from_path(out)?;
    speeds.check()?;
    let window = checked_window(opts.window)?;
    let font = Font::load(opts.font.as_deref())?;
    let data = Data::new(m, speeds)?;
    Ok(Prepared {
        format,
        window,
        font,
        data,
    })
}

fn checked_window(w: Option<(f64, f64)>) -> Result<Option<(f64, f64)>, PlotError> {
    match w {
        Some((lo, hi)) if !(lo.is_finite() && hi.is_finite() && lo < hi) => {
            Err(PlotError::Window { lo, hi })
        }
        w => Ok(w),
    }
}

/// One eigenvalue at one speed.
#[derive(Debug, Clone, Copy)]
struct Pt {
    /// Index of the speed in the speed list (one more from v = 0 on, when the range has negative
    /// speeds too: curves are broken there).
    k: usize,
    v: f64,
    z: C64,
    mode: Mode,
    /// Im λ is exactly zero.
    real: bool,
    /// Stands for its conjugate pair in the Re λ and |Im λ| views: real, or the member with positive
    /// imaginary part of a pair within one mode (a pair split between two modes keeps both).
    rep: bool,
}

/// Everything the eigenvalue pictures show, computed from the matrices.
struct Data {
    speeds: SpeedRange,
    pts: Vec<Pt>,
    stable: Vec<Interval>,
    critical: CriticalSpeeds,
    doubles: Vec<DoubleRoot>,
}

impl Data {
    fn new(m: &Matrices, speeds: &SpeedRange) -> Result<Data, PlotError> {
        speeds.check()?;
        let det = m.det_m0();
        if !(det.is_finite() && det > 0.0) {
            return Err(PlotError::Singular { det_m0: det });
        }
        let vs = speeds.values();
        let mut pts = Vec::with_capacity(4 * vs.len());
        // Mode labels are continuous along each branch, and the branches connect differently across
        // v = 0 (the weave pair of forward speeds continues into two real eigenvalues that become
        // capsize and castor backwards), so each sign of speed is labelled on its own.
        let split = vs.partition_point(|&v| v < 0.0);
        let mut table = eigen::labelled_table(m, &vs[..split]);
        table.extend(eigen::labelled_table(m, &vs[split..]));
        for (n, row) in table.into_iter().enumerate() {
            // A gap in the index at the split, so no curve joins the two labellings.
            let k = n + usize::from(n >= split && split > 0);
            for i in 0..4 {
                let z = row.values[i];
                if !(z.re.is_finite() && z.im.is_finite()) {
                    continue;
                }
                let partner = (0..4)
                    .any(|j| j != i && row.modes[j] == row.modes[i] && row.values[j] == z.conj());
                pts.push(Pt {
                    k,
                    v: row.speed,
                    z,
                    mode: row.modes[i],
                    real: z.im == 0.0,
                    rep: !(z.im < 0.0 && partner),
                });
            }
        }
        if pts.is_empty() {
            return Err(PlotError::NoData);
        }
        let cp = CharPoly::new(m);
        let (lo, hi) = (speeds.min, speeds.max);
        Ok(Data {
            speeds: *speeds,
            pts,
            stable: stability::stable_intervals(&cp, lo, hi),
            critical: stability::critical_speeds(&cp, lo, hi),
            doubles: stability::double_roots(&cp, lo, hi),
        })
    }

    /// The speed axis: the range with a 1 % margin so edge markers are not cut.
    fn speed_axis(&self) -> (f64, f64) {
        let pad = 0.01 * (self.speeds.max - self.speeds.min);
        (self.speeds.min - pad, self.speeds.max + pad)
    }

    /// "v from 0 to 10 m/s, 201 speeds; stable 4.2924 to 6.0243 m/s".
    fn subtitle(&self) -> String {
        let s = &self.speeds;
        let stable = if self.stable.is_empty() {
            "no stable speed in this range".to_string()
        } else {
            let parts: Vec<String> = self
                .stable
                .iter()
                .map(|i| format!("{} to {}", style::speed4(i.from), style::speed4(i.to)))
                .collect();
            format!("stable {} m/s", parts.join(" and "))
        };
        format!(
            "v from {} to {} m/s, {} speeds; {stable}",
            style::tick(s.min),
            style::tick(s.max),
            s.count
        )
    }

    /// The critical speeds with their labels and line colours, ascending.
    fn marked_speeds(&self) -> Vec<(f64, String, Symbol)> {
        let mut out = Vec::new();
        if let Some(v) = self.critical.weave {
            out.push((
                v,
                format!("weave {} m/s", style::speed4(v)),
                Symbol::Vertical(WEAVE),
            ));
        }
        if let Some(v) = self.critical.capsize {
            out.push((
                v,
                format!("capsize {} m/s", style::speed4(v)),
                Symbol::Vertical(CAPSIZE),
            ));
        }
        for d in &self.doubles {
            out.push((
                d.speed,
                format!("double root {} m/s", style::speed4(d.speed)),
                Symbol::DoubleRoot(DOUBLE),
            ));
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out
    }

    /// The legend entries shared by both figures.
    fn legend(&self, font: &Font, imag: bool, with_values: bool) -> Vec<Entry> {
        let l = font.lambda();
        let mut e = vec![
            Entry::new(Symbol::DotRing(WEAVE), "weave"),
            Entry::new(Symbol::DotRing(CAPSIZE), "capsize"),
            Entry::new(Symbol::DotRing(style::CASTOR), "castor"),
            Entry::new(Symbol::Dot(INK), "real eigenvalue"),
            Entry::new(Symbol::Ring(INK), format!("complex pair (Re {l})")),
        ];
        if imag {
            e.push(Entry::new(
                Symbol::Dashed(INK),
                format!("|Im {l}| of a pair"),
            ));
        }
        if !self.stable.is_empty() {
            e.push(Entry::new(Symbol::Swatch(STABLE), "stable speeds"));
        }
        if with_values {
            e.extend(
                self.marked_speeds()
                    .into_iter()
                    .map(|(_, text, sym)| Entry::new(sym, text)),
            );
        } else {
            if self.critical.weave.is_some() {
                e.push(Entry::new(Symbol::Vertical(WEAVE), "weave speed"));
            }
            if self.critical.capsize.is_some() {
                e.push(Entry::new(Symbol::Vertical(CAPSIZE), "capsize speed"));
            }
            if !self.doubles.is_empty() {
                e.push(Entry::new(Symbol::DoubleRoot(DOUBLE), "double root"));
            }
        }
        e
    }
}

fn inside(x: f64, (lo, hi): (f64, f64)) -> bool {
    x >= lo && x <= hi
}

/// A value axis for `vals`: their range (and 0), with a 6 % margin, but no wider than `window`;
/// `symmetric` makes it symmetric about 0.
fn value_axis(vals: &[f64], window: Option<(f64, f64)>, symmetric: bool) -> (f64, f64) {
    let (mut lo, mut hi) = vals
        .iter()
        .fold((0.0f64, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    if symmetric {
        let m = lo.abs().max(hi.abs());
        (lo, hi) = (-m, m);
    }
    let (wlo, whi) = window.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    // The margin is taken on what is shown, so a clipped castor mode does not widen the other end.
    let (slo, shi) = (lo.max(wlo), hi.min(whi));
    if slo >= shi {
        // Nothing but zero, or the data wholly outside the window: show the window (or ±1).
        return if window.is_some() {
            (wlo, whi)
        } else {
            (lo - 1.0, hi + 1.0)
        };
    }
    let pad = 0.06 * (shi - slo);
    let lo = if lo < wlo { wlo } else { (lo - pad).max(wlo) };
    let hi = if hi > whi { whi } else { (hi + pad).min(whi) };
    (lo, hi)
}

/// Which value of an eigenvalue a view shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    Re,
    AbsIm,
}

/// The eigenvalues that fall outside a view's range, for the subtitle's note.
struct Clip {
    range: (f64, f64),
    /// (mode, quantity, most extreme value below, most extreme value above), first seen first.
    notes: Vec<(Mode, Quantity, Option<f64>, Option<f64>)>,
    hidden: usize,
}

impl Clip {
    fn new(range: (f64, f64)) -> Self {
        Clip {
            range,
            notes: Vec::new(),
            hidden: 0,
        }
    }

    /// Records `x` if it lies outside the range.
    fn check(&mut self, mode: Mode, q: Quantity, x: f64) {
        let (lo, hi) = self.range;
        if x >= lo && x <= hi {
            return;
        }
        self.hidden += 1;
        let i = match self.notes.iter().position(|n| n.0 == mode && n.1 == q) {
            Some(i) => i,
            None => {
                self.notes.push((mode, q, None, None));
                self.notes.len() - 1
            }
        };
        let n = &mut self.notes[i];
        if x < lo {
            n.2 = Some(n.2.map_or(x, |y: f64| y.min(x)));
        } else {
            n.3 = Some(n.3.map_or(x, |y: f64| y.max(x)));
        }
    }

    /// "clipped (window -10 to 10): castor Re λ down to -24.62 1/s"; None when nothing is hidden.
    fn note(&self, font: &Font, window: Option<(f64, f64)>) -> Option<String> {
        if self.notes.is_empty() {
            return None;
        }
        let l = font.lambda();
        let parts: Vec<String> = self
            .notes
            .iter()
            .map(|&(mode, q, below, above)| {
                let (what, unit) = match q {
                    Quantity::Re => (format!("Re {l}"), "1/s"),
                    Quantity::AbsIm => (format!("|Im {l}|"), "rad/s"),
                };
                let mut ext = Vec::new();
                if let Some(b) = below {
                    ext.push(format!("down to {}", style::short(b)));
                }
                if let Some(a) = above {
                    ext.push(format!("up to {}", style::short(a)));
                }
                format!("{} {what} {} {unit}", mode.as_str(), ext.join(" and "))
            })
            .collect();
        let win = match window {
            Some((lo, hi)) => format!(" (window {} to {})", style::tick(lo), style::tick(hi)),
            None => String::new(),
        };
        Some(format!("clipped{win}: {}", parts.join("; ")))
    }
}

/// Font sizes (px) for a picture scaled by `s` (shared by every picture).
#[derive(Clone, Copy)]
pub(super) struct Sizes {
    pub(super) title: f64,
    pub(super) sub: f64,
    pub(super) desc: f64,
    pub(super) tick: f64,
    pub(super) legend: f64,
    pub(super) label: f64,
    pub(super) marker: i32,
}

impl Sizes {
    pub(super) fn new(s: f64) -> Self {
        let px = |x: f64| (x * s).max(16.0).round();
        Sizes {
            title: px(28.0),
            sub: px(18.0),
            desc: px(20.0),
            tick: px(17.0),
            legend: px(17.0),
            label: px(17.0),
            marker: ((3.0 * s).round() as i32).max(2),
        }
    }
}

/// Draws the title, subtitle and optional note centred at the top of `root`; returns the height used.
pub(super) fn draw_titles<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    font: &Font,
    sz: Sizes,
    title: &str,
    sub: &str,
    note: Option<&str>,
) -> Result<i32, String> {
    let (w, _) = root.dim_in_pixel();
    let cx = w as i32 / 2;
    let top = Pos::new(HPos::Center, VPos::Top);
    let mut y = (sz.title * 0.45).round() as i32;
    root.draw_text(title, &font.text(sz.title, INK).pos(top), (cx, y))
        .map_err(de)?;
    y += (sz.title * 1.35).round() as i32;
    root.draw_text(sub, &font.text(sz.sub, NOTE).pos(top), (cx, y))
        .map_err(de)?;
    y += (sz.sub * 1.45).round() as i32;
    if let Some(n) = note {
        root.draw_text(n, &font.text(sz.sub, style::WARN).pos(top), (cx, y))
            .map_err(de)?;
        y += (sz.sub * 1.45).round() as i32;
    }
    Ok(y)
}

/// The label areas and margins of a 2-D chart, in pixels.
#[derive(Clone, Copy)]
struct ChartFrame {
    left: i32,
    right: i32,
    top: i32,
    bottom: i32,
    y_labels: i32,
    x_labels: i32,
}

impl ChartFrame {
    fn build<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
        x: (f64, f64),
        y: (f64, f64),
    ) -> Result<Chart2d<'a, DB>, String> {
        ChartBuilder::on(area)
            .margin_left(self.left)
            .margin_right(self.right)
            .margin_top(self.top)
            .margin_bottom(self.bottom)
            .y_label_area_size(self.y_labels)
            .x_label_area_size(self.x_labels)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .map_err(de)
    }

    /// The pixel columns of the plotting area of a chart built on `area` (absolute pixels).
    fn plot_columns<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> (i32, i32) {
        let (x0, _) = area.get_base_pixel();
        let (w, _) = area.dim_in_pixel();
        (x0 + self.left + self.y_labels, x0 + w as i32 - self.right)
    }
}

type Chart2d<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Grid, tick labels and axis descriptions.
fn draw_mesh<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    font: &Font,
    sz: Sizes,
    x_desc: &str,
    y_desc: &str,
) -> DrawResult {
    let fmt = |x: &f64| style::tick(*x);
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_labels(12)
        .y_labels(12)
        .x_label_formatter(&fmt)
        .y_label_formatter(&fmt)
        .label_style(font.text(sz.tick, INK))
        .axis_desc_style(font.text(sz.desc, INK))
        .max_light_lines(1)
        .light_line_style(GRID_LIGHT)
        .bold_line_style(GRID_BOLD)
        .axis_style(style::line(INK, 1))
        .draw()
        .map_err(de)
}

/// Shading of the stable speeds, clipped to the chart.
fn draw_stable<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    data: &Data,
    x: (f64, f64),
    y: (f64, f64),
) -> DrawResult {
    let rects = data.stable.iter().filter_map(|i| {
        let (a, b) = (i.from.max(x.0), i.to.min(x.1));
        (a < b).then(|| Rectangle::new([(a, y.0), (b, y.1)], STABLE.filled()))
    });
    chart.draw_series(rects).map_err(de)?;
    Ok(())
}

/// Horizontal line y = 0 (when in range).
fn draw_hzero<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    x: (f64, f64),
    y: (f64, f64),
) -> DrawResult {
    if y.0 < 0.0 && y.1 > 0.0 {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x.0, 0.0), (x.1, 0.0)],
                style::line(ZERO, 1),
            )))
            .map_err(de)?;
    }
    Ok(())
}

/// The weave, capsize and double-root speeds as vertical lines over the chart's height.
fn draw_speed_lines<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    data: &Data,
    y: (f64, f64),
    sz: Sizes,
) -> DrawResult {
    let w = (sz.marker - 1).max(2) as u32;
    for d in &data.doubles {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(d.speed, y.0), (d.speed, y.1)],
                7,
                6,
                style::line(DOUBLE, w),
            ))
            .map_err(de)?;
    }
    for (v, c) in [
        (data.critical.weave, WEAVE),
        (data.critical.capsize, CAPSIZE),
    ] {
        if let Some(v) = v {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(v, y.0), (v, y.1)],
                    style::line(c, w),
                )))
                .map_err(de)?;
        }
    }
    Ok(())
}

/// The markers of the points `pts` (those for which `keep` holds) at `at(p)`, where inside the chart.
fn marks_of<C>(
    pts: &[Pt],
    keep: impl Fn(&Pt) -> bool,
    at: impl Fn(&Pt) -> Option<C>,
) -> Vec<Mark<C>> {
    pts.iter()
        .filter(|p| keep(p))
        .filter_map(|p| {
            let sign = if p.real {
                0
            } else if p.z.im > 0.0 {
                1
            } else {
                -1
            };
            at(p).map(|c| Mark {
                at: c,
                mode: p.mode,
                real: p.real,
                sign,
                k: p.k,
            })
        })
        .collect()
}

/// `Some((x, y))` when both are inside their ranges.
fn in2(x: f64, y: f64, xr: (f64, f64), yr: (f64, f64)) -> Option<(f64, f64)> {
    (inside(x, xr) && inside(y, yr)).then_some((x, y))
}

/// Diamonds at the double roots (v, s) shown in the chart.
fn draw_double_markers<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart2d<'_, DB>,
    pts: impl Iterator<Item = (f64, f64)>,
    x: (f64, f64),
    y: (f64, f64),
    r: i32,
) -> DrawResult {
    for (px, py) in pts {
        if inside(px, x) && inside(py, y) {
            let (bx, by) = chart.backend_coord(&(px, py));
            let (ox, oy) = root.get_base_pixel();
            legend::diamond(root, (bx - ox, by - oy), r, DOUBLE)?;
        }
    }
    Ok(())
}

/// |Im λ| of each mode's complex pairs as dashed curves, broken where the pair is real or clipped.
fn draw_abs_im<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart2d<'_, DB>,
    data: &Data,
    y: (f64, f64),
    sz: Sizes,
) -> DrawResult {
    let width = (sz.marker - 1).max(2) as u32;
    for mode in [Mode::Castor, Mode::Capsize, Mode::Weave] {
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        // The points come grouped by speed, ascending.
        for at_speed in data.pts.chunk_by(|a, b| a.v == b.v) {
            let pair = at_speed.iter().find(|p| p.mode == mode && p.rep && !p.real);
            match pair {
                Some(p) if inside(p.z.im.abs(), y) => runs
                    .last_mut()
                    .into_iter()
                    .for_each(|r| r.push((p.v, p.z.im.abs()))),
                _ => {
                    if runs.last().is_some_and(|r| !r.is_empty()) {
                        runs.push(Vec::new());
                    }
                }
            }
        }
        let style = style::line(style::mode_color(mode), width);
        for r in runs.into_iter().filter(|r| r.len() > 1) {
            let px: Vec<(i32, i32)> = r.iter().map(|p| chart.backend_coord(p)).collect();
            marks::dashed(root, &px, 9.0, 6.0, style)?;
        }
    }
    Ok(())
}

/// The eigenvalue plot.
struct EigFigure<'a> {
    data: &'a Data,
    font: &'a Font,
    name: &'a str,
    imag: bool,
    yr: (f64, f64),
    clip: &'a Clip,
    window: Option<(f64, f64)>,
}

impl Figure for EigFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (w, h) = root.dim_in_pixel();
        let s = (f64::from(w) / 1200.0).min(f64::from(h) / 800.0);
        let sz = Sizes::new(s);
        let font = self.font;
        let data = self.data;
        let note = self.clip.note(font, self.window);
        let top_h = draw_titles(root, font, sz, self.name, &data.subtitle(), note.as_deref())?;

        let legend_w = (300.0 * s).max(260.0).round() as i32;
        let frame = ChartFrame {
            left: 8,
            right: 28,
            top: 6,
            bottom: 10,
            y_labels: (sz.tick * 4.6).round() as i32,
            x_labels: (sz.tick * 3.8).round() as i32,
        };
        let main_w = w as i32 - legend_w;
        let (_, rest) = root.split_vertically(top_h);
        let (main, side) = rest.split_horizontally(main_w);

        // The labels of the critical speeds, in rows above the plot area (leader lines down to it).
        let xr = data.speed_axis();
        let marked = data.marked_speeds();
        let label_style = |c: RGBColor| font.text(sz.label, c);
        let (px0, px1) = frame.plot_columns(&main);
        let to_px = |v: f64| px0 as f64 + (v - xr.0) / (xr.1 - xr.0) * f64::from(px1 - px0);
        let mut labels = Vec::with_capacity(marked.len());
        for (v, text, sym) in &marked {
            let c = match sym {
                Symbol::Vertical(c) | Symbol::DoubleRoot(c) => *c,
                _ => INK,
            };
            let (tw, _) = root.estimate_text_size(text, &label_style(c)).map_err(de)?;
            labels.push(Label {
                v: *v,
                text: text.clone(),
                color: c,
                w: tw as i32,
                x: 0,
                row: 0,
            });
        }
        let rows = place_labels(
            &mut labels,
            &to_px,
            6,
            w as i32 - 6,
            (sz.label * 0.9).round() as i32,
        );
        let row_h = (sz.label * 1.5).round() as i32;
        let lead = (sz.label * 0.7).round() as i32;
        let strip_h = if labels.is_empty() {
            4
        } else {
            rows * row_h + lead
        };
        let (_, chart_area) = main.split_vertically(strip_h);

        let mut chart = frame.build(&chart_area, xr, self.yr)?;
        draw_stable(&mut chart, data, xr, self.yr)?;
        let l = font.lambda();
        let y_desc = if self.imag {
            format!("Re {l} (1/s),  |Im {l}| (rad/s)")
        } else {
            format!("Re {l} (1/s)")
        };
        draw_mesh(&mut chart, font, sz, "speed v (m/s)", &y_desc)?;
        draw_hzero(&mut chart, xr, self.yr)?;
        draw_speed_lines(&mut chart, data, self.yr, sz)?;
        if self.imag {
            draw_abs_im(root, &chart, data, self.yr, sz)?;
        }
        let yr = self.yr;
        marks::draw(
            &mut chart,
            &marks_of(&data.pts, |p| p.rep, |p| in2(p.v, p.z.re, xr, yr)),
            sz.marker,
        )?;
        draw_double_markers(
            root,
            &chart,
            data.doubles.iter().map(|d| (d.speed, d.eigenvalue)),
            xr,
            self.yr,
            sz.marker + 4,
        )?;

        // Labels and their leaders (absolute pixels on root).
        let (_, plot_rows) = chart.plotting_area().get_pixel_range();
        let plot_top = plot_rows.start;
        let strip_top = plot_top - frame.top - strip_h;
        for lab in &labels {
            let (lx, _) = chart.backend_coord(&(lab.v, self.yr.1));
            let ty = strip_top + (rows - 1 - lab.row) * row_h + 2;
            let bottom = ty + row_h - 4;
            // The leader leaves the label's lower edge at the point nearest its line.
            let cx = lx.clamp(lab.x + 4, lab.x + lab.w - 4);
            let pts = vec![(cx, bottom), (lx, plot_top - lead / 2), (lx, plot_top)];
            root.draw(&PathElement::new(pts, style::line(lab.color, 1)))
                .map_err(de)?;
            root.draw_text(
                &lab.text,
                &label_style(lab.color).pos(Pos::new(HPos::Left, VPos::Top)),
                (lab.x, ty),
            )
            .map_err(de)?;
        }

        // The legend, in its column beside the plot area.
        let entries = data.legend(font, self.imag, false);
        let (sx, _) = side.get_base_pixel();
        legend::draw(root, font, &entries, sz.legend, (sx + 4, plot_top), 0)?;
        Ok(())
    }
}

/// A critical-speed label above the plot.
struct Label {
    v: f64,
    text: String,
    color: RGBColor,
    w: i32,
    /// Left edge (px).
    x: i32,
    /// Row, 0 nearest the plot.
    row: i32,
}

/// Places the labels (sorted by speed) in rows between `left` and `right` pixels, each as close to
/// centred on its line as the others allow, at least `gap` apart; returns the number of rows.
fn place_labels(
    labels: &mut [Label],
    to_px: &dyn Fn(f64) -> f64,
    left: i32,
    right: i32,
    gap: i32,
) -> i32 {
    if labels.is_empty() {
        return 0;
    }
    // Split into rows greedily: a row holds consecutive labels as long as they fit side by side.
    let mut rows: Vec<Vec<usize>> = vec![Vec::new()];
    let mut used = 0;
    for (i, l) in labels.iter().enumerate() {
        if used > 0 && used + gap + l.w > right - left {
            rows.push(Vec::new());
            used = 0;
        }
        used += if used > 0 { gap + l.w } else { l.w };
        if let Some(r) = rows.last_mut() {
            r.push(i);
        }
    }
    let n = rows.len() as i32;
    for (r, idx) in rows.iter().enumerate() {
        let mut prev_end = left - gap;
        for &i in idx {
            let centre = to_px(labels[i].v).round() as i32;
            let x = (centre - labels[i].w / 2).max(left).max(prev_end + gap);
            labels[i].x = x;
            labels[i].row = r as i32;
            prev_end = x + labels[i].w;
        }
        // Push back from the right edge.
        let mut next_start = right + gap;
        for &i in idx.iter().rev() {
            let x = labels[i].x.min(next_start - gap - labels[i].w);
            labels[i].x = x;
            next_start = x;
        }
    }
    n
}

/// The four views.
struct Eig4Figure<'a> {
    data: &'a Data,
    font: &'a Font,
    name: &'a str,
    rer: (f64, f64),
    imr: (f64, f64),
    clip: &'a Clip,
    window: Option<(f64, f64)>,
}

impl Figure for Eig4Figure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (w, h) = root.dim_in_pixel();
        let s = (f64::from(w) / 1600.0).min(f64::from(h) / 1200.0);
        let sz = Sizes::new(s);
        let font = self.font;
        let data = self.data;
        let l = font.lambda();
        let note = self.clip.note(font, self.window);
        let top_h = draw_titles(root, font, sz, self.name, &data.subtitle(), note.as_deref())?;

        let entries = data.legend(font, false, true);
        let legend_w = w as i32 - 40;
        let legend_h = legend::height(root, font, &entries, sz.legend, legend_w)? + 16;
        let (_, rest) = root.split_vertically(top_h);
        let (grid, _) = rest.split_vertically(h as i32 - top_h - legend_h);
        let panels = grid.split_evenly((2, 2));
        let frame = ChartFrame {
            left: 10,
            right: 30,
            top: 4,
            bottom: 8,
            y_labels: (sz.tick * 4.6).round() as i32,
            x_labels: (sz.tick * 3.6).round() as i32,
        };
        let xr = data.speed_axis();
        let (rer, imr) = (self.rer, self.imr);
        let cap = font.text(sz.desc, INK);
        let r = (sz.marker - 1).max(2);

        // 1: v - Re.
        {
            let area = caption_split(&panels[0], &format!("Re {l} against speed"), &cap, sz)?;
            let mut chart = frame.build(&area, xr, rer)?;
            draw_stable(&mut chart, data, xr, rer)?;
            draw_mesh(
                &mut chart,
                font,
                sz,
                "speed v (m/s)",
                &format!("Re {l} (1/s)"),
            )?;
            draw_hzero(&mut chart, xr, rer)?;
            draw_speed_lines(&mut chart, data, rer, sz)?;
            marks::draw(
                &mut chart,
                &marks_of(&data.pts, |p| p.rep, |p| in2(p.v, p.z.re, xr, rer)),
                r,
            )?;
            draw_double_markers(
                root,
                &chart,
                data.doubles.iter().map(|d| (d.speed, d.eigenvalue)),
                xr,
                rer,
                r + 4,
            )?;
        }
        // 2: v - Im.
        {
            let area = caption_split(
                &panels[1],
                &format!("Im {l} of the complex pairs against speed"),
                &cap,
                sz,
            )?;
            let mut chart = frame.build(&area, xr, imr)?;
            draw_stable(&mut chart, data, xr, imr)?;
            draw_mesh(
                &mut chart,
                font,
                sz,
                "speed v (m/s)",
                &format!("Im {l} (rad/s)"),
            )?;
            draw_hzero(&mut chart, xr, imr)?;
            draw_speed_lines(&mut chart, data, imr, sz)?;
            marks::draw(
                &mut chart,
                &marks_of(&data.pts, |p| !p.real, |p| in2(p.v, p.z.im, xr, imr)),
                r,
            )?;
            draw_double_markers(
                root,
                &chart,
                data.doubles.iter().map(|d| (d.speed, 0.0)),
                xr,
                imr,
                r + 4,
            )?;
        }
        // 3: Re - Im (the complex plane).
        {
            let area = caption_split(&panels[2], "the eigenvalues in the complex plane", &cap, sz)?;
            let mut chart = frame.build(&area, rer, imr)?;
            draw_mesh(
                &mut chart,
                font,
                sz,
                &format!("Re {l} (1/s)"),
                &format!("Im {l} (rad/s)"),
            )?;
            draw_hzero(&mut chart, rer, imr)?;
            if rer.0 < 0.0 && rer.1 > 0.0 {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(0.0, imr.0), (0.0, imr.1)],
                        style::line(ZERO, 2),
                    )))
                    .map_err(de)?;
            }
            marks::draw(
                &mut chart,
                &marks_of(&data.pts, |_| true, |p| in2(p.z.re, p.z.im, rer, imr)),
                r,
            )?;
            draw_double_markers(
                root,
                &chart,
                data.doubles.iter().map(|d| (d.eigenvalue, 0.0)),
                rer,
                imr,
                r + 4,
            )?;
            // Where the speed range starts and ends, next to the weave branch.
            let end_style = font.text(sz.tick, NOTE);
            for (v, at_start) in [(data.speeds.min, true), (data.speeds.max, false)] {
                let start = data
                    .pts
                    .iter()
                    .find(|p| p.v == v && p.mode == Mode::Weave && p.z.im >= 0.0)
                    .filter(|p| inside(p.z.re, rer) && inside(p.z.im, imr));
                if let Some(p) = start {
                    let (bx, by) = chart.backend_coord(&(p.z.re, p.z.im));
                    let (dx, anchor) = if at_start {
                        (10, HPos::Left)
                    } else {
                        (-10, HPos::Right)
                    };
                    root.draw_text(
                        &format!("v = {}", style::tick(v)),
                        &end_style.clone().pos(Pos::new(anchor, VPos::Bottom)),
                        (bx + dx, by - 6),
                    )
                    .map_err(de)?;
                }
            }
        }
        // 4: 3-D (v, Re, Im).
        {
            let area = caption_split(
                &panels[3],
                &format!("3-D: v, Re {l} (up), Im {l} (depth)"),
                &cap,
                sz,
            )?;
            let mut chart = ChartBuilder::on(&area)
                .margin(10)
                .build_cartesian_3d(xr.0..xr.1, rer.0..rer.1, imr.0..imr.1)
                .map_err(de)?;
            chart.with_projection(|mut pb| {
                pb.yaw = 0.55;
                pb.pitch = 0.3;
                pb.scale = 0.84;
                pb.into_matrix()
            });
            // Axis names beside the edges plotters puts the tick labels on: the lowest edges on screen.
            let px = |p: (f64, f64, f64)| chart.as_coord_spec().translate(&p);
            let lower =
                |a: (f64, f64, f64), b: (f64, f64, f64)| if px(a).1 >= px(b).1 { a } else { b };
            let vm = 0.5 * (xr.0 + xr.1);
            let zm = 0.5 * (imr.0 + imr.1);
            let v_edge = lower((vm, rer.0, imr.0), (vm, rer.0, imr.1));
            let z_edge = lower((xr.0, rer.0, zm), (xr.1, rer.0, zm));
            let x_left = if px((xr.0, rer.1, v_edge.2)).0 <= px((xr.1, rer.1, v_edge.2)).0 {
                xr.0
            } else {
                xr.1
            };
            let (v_px, z_px, re_px) = (px(v_edge), px(z_edge), px((x_left, rer.1, v_edge.2)));
            let fmt = |x: &f64| style::tick(*x);
            // No Im tick label at the corner shared with the speed axis (the labels would overlap).
            let corner = v_edge.2;
            let zfmt = |x: &f64| {
                if (x - corner).abs() <= 1e-9 * (1.0 + corner.abs()) {
                    String::new()
                } else {
                    style::tick(*x)
                }
            };
            chart
                .configure_axes()
                .label_style(font.text(sz.tick, INK))
                .light_grid_style(GRID_LIGHT)
                .bold_grid_style(GRID_BOLD)
                .max_light_lines(2)
                .x_labels(6)
                .y_labels(6)
                .z_labels(5)
                .x_formatter(&fmt)
                .y_formatter(&fmt)
                .z_formatter(&zfmt)
                .draw()
                .map_err(de)?;
            // The plane Re λ = 0, the stability boundary.
            if rer.0 < 0.0 && rer.1 > 0.0 {
                let plane = vec![
                    (xr.0, 0.0, imr.0),
                    (xr.1, 0.0, imr.0),
                    (xr.1, 0.0, imr.1),
                    (xr.0, 0.0, imr.1),
                ];
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        plane,
                        ZERO.mix(0.05).filled(),
                    )))
                    .map_err(de)?;
            }
            let at = |p: &Pt| {
                (inside(p.z.re, rer) && inside(p.z.im, imr)).then_some((p.v, p.z.re, p.z.im))
            };
            marks::draw(&mut chart, &marks_of(&data.pts, |_| true, at), r)?;
            let ax = font
                .text(sz.desc, INK)
                .pos(Pos::new(HPos::Center, VPos::Top));
            let gap = (sz.tick * 2.4).round() as i32;
            let (vx, vy) = v_px;
            root.draw_text("speed v (m/s)", &ax, (vx - gap / 2, vy + gap))
                .map_err(de)?;
            let (zx, zy) = z_px;
            root.draw_text(&format!("Im {l} (rad/s)"), &ax, (zx + gap, zy + gap))
                .map_err(de)?;
            let (rx, ry) = re_px;
            root.draw_text(
                &format!("Re {l} (1/s)"),
                &ax.pos(Pos::new(HPos::Center, VPos::Bottom)),
                (rx, ry - gap / 3),
            )
            .map_err(de)?;
        }

        legend::draw(
            root,
            font,
            &entries,
            sz.legend,
            (20, h as i32 - legend_h + 8),
            legend_w,
        )?;
        Ok(())
    }
}

/// Draws a panel's caption, centred in a strip at its top; returns the rest of the panel.
fn caption_split<DB: DrawingBackend>(
    panel: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle<'_>,
    sz: Sizes,
) -> Result<DrawingArea<DB, Shift>, String> {
    let ch = (sz.desc * 1.7).round() as i32;
    let (cap, rest) = panel.split_vertically(ch);
    let (w, _) = cap.dim_in_pixel();
    cap.draw_text(
        text,
        &style.pos(Pos::new(HPos::Center, VPos::Center)),
        (w as i32 / 2, ch / 2),
    )
    .map_err(de)?;
    Ok(rest)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_axis_pads_what_is_shown_and_clips_to_the_window() {
        // Within the window: a 6 % margin each side, zero included.
        let (lo, hi) = value_axis(&[1.0, 3.0], Some((-10.0, 10.0)), false);
        assert!(
            (lo - -0.18).abs() < 1e-12 && (hi - 3.18).abs() < 1e-12,
            "{lo} {hi}"
        );
        // Clipped below: the window's end, and the margin above is taken on the shown span only.
        let (lo, hi) = value_axis(&[-25.0, 5.0], Some((-10.0, 10.0)), false);
        assert_eq!(lo, -10.0);
        assert!((hi - 5.9).abs() < 1e-12, "{hi}");
        // No window: everything.
        assert_eq!(value_axis(&[-25.0, 5.0], None, false), (-26.8, 6.8));
        // Symmetric.
        let (lo, hi) = value_axis(&[0.0, 4.0, -1.0], None, true);
        assert_eq!(lo, -hi);
        // Nothing but zero.
        assert_eq!(value_axis(&[0.0], None, false), (-1.0, 1.0));
        assert_eq!(value_axis(&[0.0], Some((-2.0, 2.0)), false), (-2.0, 2.0));
    }

    #[test]
    fn labels_never_overlap_and_stay_inside() {
        let mk = |v: f64, w: i32| Label {
            v,
            text: String::new(),
            color: INK,
            w,
            x: 0,
            row: 0,
        };
        // Three labels whose lines are close together, one near each edge.
        let mut labels = vec![
            mk(0.0, 150),
            mk(0.1, 150),
            mk(0.2, 150),
            mk(9.9, 160),
            mk(10.0, 160),
        ];
        let to_px = |v: f64| 100.0 + v * 80.0;
        let rows = place_labels(&mut labels, &to_px, 6, 1194, 14);
        assert_eq!(rows, 1);
        for l in &labels {
            assert!(l.x >= 6 && l.x + l.w <= 1194, "{} {}", l.x, l.w);
        }
        for p in labels.windows(2) {
            assert!(
                p[0].x + p[0].w + 14 <= p[1].x,
                "{} + {} vs {}",
                p[0].x,
                p[0].w,
                p[1].x
            );
        }
        // More than fit in one row: wrapped, and still no overlap within a row.
        let mut many: Vec<Label> = (0..12).map(|i| mk(f64::from(i) * 0.8, 200)).collect();
        let rows = place_labels(&mut many, &to_px, 6, 1194, 14);
        assert!(rows >= 2);
        for r in 0..rows {
            let row: Vec<&Label> = many.iter().filter(|l| l.row == r).collect();
            for p in row.windows(2) {
                assert!(p[0].x + p[0].w + 14 <= p[1].x);
            }
        }
    }
}
