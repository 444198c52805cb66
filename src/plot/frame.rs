//! The frame every figure shares (the eigenvalue plots, the bike diagram, the study maps and
//! surfaces): the text sizes from the picture's size ([`Sizes`]), the title lines at the top, the
//! split of the rest into the plotting area and a legend column beside it or a legend band below it,
//! the legend drawn there, and the axes: a 2-D chart's margins, label areas, grid and tick labels
//! ([`Margins`], [`Mesh`]), a 3-D chart's view, axes and axis names ([`Box3d`]).
//!
//! A figure opens its [`Frame`] on the root area (which draws the title lines), asks it for the areas
//! it draws in, and draws its own content there in named steps.

use super::font::Font;
use super::legend::{self, Entry};
use super::style::{self, GRID_BOLD, GRID_LIGHT, INK, NOTE, WARN};
use super::{DrawResult, de};
use crate::plot::Backend;
use crate::plot::DrawError;
use crate::plot::page::{Page, Title};
use plotters::coord::Shift;
use plotters::coord::cartesian::Cartesian3d;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Font sizes (px) for a picture scaled by `s` (shared by every picture).
#[derive(Clone, Copy)]
pub(crate) struct Sizes {
    /// The title.
    pub(crate) title: f64,
    /// The subtitle and the warning lines under it.
    pub(crate) sub: f64,
    /// Axis descriptions and panel captions.
    pub(crate) desc: f64,
    /// Tick labels.
    pub(crate) tick: f64,
    /// Legend text.
    pub(crate) legend: f64,
    /// Labels in the plot (critical speeds, body names, dimensions).
    pub(crate) label: f64,
    /// The radius of an eigenvalue marker (px).
    pub(crate) marker: i32,
}

impl Sizes {
    /// The sizes at scale `s` (layout pixels per reference pixel; 1 for every figure now, since the
    /// layout pixel follows the font size); text is never under 16 px.
    pub(crate) fn new(s: f64) -> Self {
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

/// A figure's frame on the root area: its scale and text sizes, and the title lines already drawn.
pub(crate) struct Frame<'a, DB: Backend> {
    /// The whole picture.
    pub(crate) root: &'a DrawingArea<DB, Shift>,
    /// The font of all text.
    pub(crate) font: &'a Font,
    /// The scale of the drawing code's sizes: 1 (a layout pixel is the font size / 17).
    pub(crate) s: f64,
    /// The text sizes at that scale.
    pub(crate) sz: Sizes,
    /// The picture's width (px).
    pub(crate) w: i32,
    /// The picture's height (px).
    pub(crate) h: i32,
    /// The height of the title lines (px): where the rest of the picture begins.
    pub(crate) top: i32,
}

impl<'a, DB: Backend> Frame<'a, DB> {
    /// Opens the frame of a figure on `page` and draws its title lines centred at the top: `title`,
    /// the subtitle `sub`, then each of `warnings` on a line of its own in red. The page's title
    /// replaces `title`, or removes it and the subtitle (the warnings stay).
    pub(crate) fn open(
        root: &'a DrawingArea<DB, Shift>,
        font: &'a Font,
        page: &Page,
        title: &str,
        sub: &str,
        warnings: &[String],
    ) -> Result<Self, DrawError> {
        let mut frame = Frame::bare(root, font);
        let (title, sub) = match &page.title {
            Title::Default => (Some(title), Some(sub)),
            Title::Text(t) => (Some(t.as_str()), Some(sub)),
            Title::None => (None, None),
        };
        frame.top = frame.draw_title_lines(title, sub, warnings)?;
        Ok(frame)
    }

    /// As [`Frame::open`], with one title line and the subtitle `sub` only if there is one.
    pub(crate) fn open_lines(
        root: &'a DrawingArea<DB, Shift>,
        font: &'a Font,
        page: &Page,
        title: &str,
        sub: Option<&str>,
    ) -> Result<Self, DrawError> {
        let mut frame = Frame::bare(root, font);
        let (title, sub) = match &page.title {
            Title::Default => (Some(title), sub),
            Title::Text(t) => (Some(t.as_str()), sub),
            Title::None => (None, None),
        };
        frame.top = frame.draw_title_lines(title, sub, &[])?;
        Ok(frame)
    }

    /// The frame of the whole of `root`, with no title lines yet. Text is [`Sizes::new`]`(1)`:
    /// a layout pixel is the page's font size / 17 (`page.rs`), so the drawing code's sizes are
    /// the same at any page size.
    fn bare(root: &'a DrawingArea<DB, Shift>, font: &'a Font) -> Self {
        let (w, h) = root.dim_in_pixel();
        Frame {
            root,
            font,
            s: 1.0,
            sz: Sizes::new(1.0),
            w: w as i32,
            h: h as i32,
            top: 0,
        }
    }

    /// Draws the title, subtitle and warning lines that are there; returns the height they take
    /// (a small margin when there is none).
    fn draw_title_lines(
        &self,
        title: Option<&str>,
        sub: Option<&str>,
        warnings: &[String],
    ) -> Result<i32, DrawError> {
        let (root, font, sz) = (self.root, self.font, self.sz);
        let cx = self.w / 2;
        let top = Pos::new(HPos::Center, VPos::Top);
        let mut y = if title.is_some() {
            (sz.title * 0.45).round() as i32
        } else {
            (sz.sub * 0.5).round() as i32
        };
        let lines = title
            .map(|t| (t, sz.title, INK, 1.35))
            .into_iter()
            .chain(sub.map(|t| (t, sz.sub, NOTE, 1.45)))
            .chain(warnings.iter().map(|t| (t.as_str(), sz.sub, WARN, 1.45)));
        for (text, size, color, step) in lines {
            let style = font.text(size, color).pos(top);
            for line in self.wrap(text, size, self.w - 20)? {
                root.draw_text(&line, &style, (cx, y)).map_err(de)?;
                y += (size * step).round() as i32;
            }
        }
        Ok(y)
    }

    /// `text` in `size` px broken at spaces into lines at most `width` px wide (a word wider than
    /// that is a line of its own).
    pub(crate) fn wrap(&self, text: &str, size: f64, width: i32) -> Result<Vec<String>, DrawError> {
        let style = self.font.text(size, INK);
        let fits = |t: &str| -> Result<bool, DrawError> {
            let (w, _) = self.root.estimate_text_size(t, &style).map_err(de)?;
            Ok(w as i32 <= width)
        };
        if fits(text)? {
            return Ok(vec![text.to_string()]);
        }
        let mut lines: Vec<String> = Vec::new();
        let mut line = String::new();
        for word in text.split(' ') {
            let longer = if line.is_empty() {
                word.to_string()
            } else {
                format!("{line} {word}")
            };
            if line.is_empty() || fits(&longer)? {
                line = longer;
            } else {
                lines.push(std::mem::replace(&mut line, word.to_string()));
            }
        }
        lines.push(line);
        Ok(lines)
    }

    /// Below the title lines: the plotting area, and the legend column `legend_w` px wide right of it.
    pub(crate) fn with_column(
        &self,
        legend_w: i32,
    ) -> (DrawingArea<DB, Shift>, DrawingArea<DB, Shift>) {
        let (_, rest) = self.root.split_vertically(self.top);
        rest.split_horizontally(self.w - legend_w)
    }

    /// Below the title lines: the plotting area and where the legend `entries` go. A page at least
    /// [`NARROW`] px wide has them in a column `legend_w` px wide right of the plotting area; a
    /// narrower one (a journal column) wrapped in a band across the bottom.
    pub(crate) fn with_legend(
        &self,
        legend_w: i32,
        entries: &[Entry],
    ) -> Result<(DrawingArea<DB, Shift>, Side<DB>), DrawError> {
        if self.w >= NARROW {
            let (main, side) = self.with_column(legend_w);
            return Ok((
                main,
                Side {
                    area: side,
                    band: None,
                },
            ));
        }
        let band = self.band_legend_height(entries)? + 8;
        let (_, rest) = self.root.split_vertically(self.top);
        let (main, side) = rest.split_vertically(self.h - self.top - band);
        Ok((
            main,
            Side {
                area: side,
                band: Some(band),
            },
        ))
    }

    /// Draws `entries` where [`Frame::with_legend`] put them: one per row from the pixel row `top`
    /// (the top of the plotting area) in a column, or wrapped in the band.
    pub(crate) fn draw_side_legend(
        &self,
        side: &Side<DB>,
        entries: &[Entry],
        top: i32,
    ) -> DrawResult {
        match side.band {
            None => self.draw_column_legend(&side.area, entries, top),
            Some(h) => self.draw_band_legend(entries, h, 4),
        }
    }

    /// Below the title lines and above a band `band_h` px high across the bottom: the plotting area.
    pub(crate) fn above_band(&self, band_h: i32) -> DrawingArea<DB, Shift> {
        let (_, rest) = self.root.split_vertically(self.top);
        let (body, _) = rest.split_vertically(self.h - self.top - band_h);
        body
    }

    /// The width of a legend across the bottom: the picture's, less 20 px each side.
    pub(crate) fn band_width(&self) -> i32 {
        self.w - 40
    }

    /// The height (px) of `entries` wrapped within [`Frame::band_width`].
    pub(crate) fn band_legend_height(&self, entries: &[Entry]) -> Result<i32, DrawError> {
        self.legend_height(entries, self.band_width())
    }

    /// The height (px) of `entries` wrapped within `max_w` px (0: one entry per row).
    pub(crate) fn legend_height(&self, entries: &[Entry], max_w: i32) -> Result<i32, DrawError> {
        legend::height(self.root, self.font, entries, self.sz.legend, max_w)
    }

    /// Draws `entries` wrapped across the band `band_h` px high at the bottom, `inset` px below its
    /// top.
    pub(crate) fn draw_band_legend(
        &self,
        entries: &[Entry],
        band_h: i32,
        inset: i32,
    ) -> DrawResult {
        let at = (20, self.h - band_h + inset);
        legend::draw(
            self.root,
            self.font,
            entries,
            self.sz.legend,
            at,
            self.band_width(),
        )
    }

    /// Draws `entries` one per row in the legend column `side`, from the pixel row `top` (the top of
    /// the plotting area beside it).
    pub(crate) fn draw_column_legend(
        &self,
        side: &DrawingArea<DB, Shift>,
        entries: &[Entry],
        top: i32,
    ) -> DrawResult {
        let (sx, _) = side.get_base_pixel();
        legend::draw(
            self.root,
            self.font,
            entries,
            self.sz.legend,
            (sx + 4, top),
            0,
        )
    }

    /// Draws the grid, tick labels and axis descriptions of a 2-D chart.
    pub(crate) fn draw_mesh(&self, chart: &mut Chart2d<'_, DB>, mesh: &Mesh<'_>) -> DrawResult {
        let fmt = |x: &f64| style::tick(*x);
        let (labels, desc) = self.fit_mesh(chart, mesh.labels, mesh.x_desc, mesh.y_desc)?;
        let mut m = chart.configure_mesh();
        m.x_desc(mesh.x_desc)
            .y_desc(mesh.y_desc)
            .x_labels(labels.0)
            .y_labels(labels.1)
            .x_label_formatter(&fmt)
            .y_label_formatter(&fmt)
            .label_style(self.font.text(self.sz.tick, INK))
            .axis_desc_style(self.font.text(desc, INK))
            .axis_style(style::line(INK, 1));
        match mesh.grid {
            Some((light, bold)) => m
                .max_light_lines(1)
                .light_line_style(light)
                .bold_line_style(bold),
            None => m.disable_mesh(),
        };
        m.draw().map_err(de)
    }

    /// What fits a small chart (a journal column's): at most `labels` tick labels on x and y, fewer
    /// where they would crowd (plotters takes a count as a bound and keeps round steps, so a label
    /// every 1.2 label heights up the y axis and 2.5 across x leave them about twice that apart),
    /// and the axis descriptions' size, smaller than [`Sizes::desc`] (down to 0.7 of it) where
    /// `x_desc` is longer than the plot is wide or `y_desc` than it is high.
    pub(crate) fn fit_mesh(
        &self,
        chart: &Chart2d<'_, DB>,
        labels: (usize, usize),
        x_desc: &str,
        y_desc: &str,
    ) -> Result<((usize, usize), f64), DrawError> {
        let (cols, rows) = chart.plotting_area().get_pixel_range();
        let (w, h) = (cols.end - cols.start, rows.end - rows.start);
        let fit = |len: i32, per: f64| ((f64::from(len) / (self.sz.tick * per)) as usize).max(2);
        let labels = (labels.0.min(fit(w, 2.5)), labels.1.min(fit(h, 1.0).max(4)));
        let style = self.font.text(self.sz.desc, INK);
        let width = |t: &str| -> Result<f64, DrawError> {
            Ok(f64::from(
                self.root.estimate_text_size(t, &style).map_err(de)?.0,
            ))
        };
        let room = |t: &str, len: i32| -> Result<f64, DrawError> {
            let need = width(t)?;
            Ok(if need > 0.0 {
                (f64::from(len) / need).min(1.0)
            } else {
                1.0
            })
        };
        let k = room(x_desc, w)?.min(room(y_desc, h)?).max(0.7);
        Ok((labels, (self.sz.desc * k).round()))
    }

    /// Draws the axes of a 3-D chart: grid lines (`light_lines` fine ones between the bold), `labels`
    /// tick labels at most on x, y and z, no depth tick label within `tol` of `corner` (where the
    /// depth and x axes meet, their labels would overlap).
    pub(crate) fn draw_axes_3d(
        &self,
        chart: &mut Chart3d<'_, DB>,
        light_lines: usize,
        labels: (usize, usize, usize),
        (corner, tol): (f64, f64),
    ) -> DrawResult {
        let fmt = |x: &f64| style::tick(*x);
        let z_fmt = |z: &f64| {
            if (z - corner).abs() <= tol {
                String::new()
            } else {
                style::tick(*z)
            }
        };
        chart
            .configure_axes()
            .label_style(self.font.text(self.sz.tick, INK))
            .light_grid_style(GRID_LIGHT)
            .bold_grid_style(GRID_BOLD)
            .max_light_lines(light_lines)
            .x_labels(labels.0)
            .y_labels(labels.1)
            .z_labels(labels.2)
            .x_formatter(&fmt)
            .y_formatter(&fmt)
            .z_formatter(&z_fmt)
            .draw()
            .map_err(de)
    }

    /// Draws the names of a 3-D chart's axes beside the edges `at` (pixels, see [`Edges3d::pixels`]):
    /// x below its edge, `x_back` px back to the left, and depth below its edge, `gap` px out (from
    /// its middle, or with `HPos::Left` starting there and running away from the chart on the right,
    /// clear of the depth axis's tick labels); the vertical axis above its top.
    pub(crate) fn name_axes_3d_anchored(
        &self,
        at: [(i32, i32); 3],
        [x, z, up]: [&str; 3],
        gap: i32,
        x_back: i32,
        depth: HPos,
    ) -> DrawResult {
        let root = self.root;
        let ax = self
            .font
            .text(self.sz.desc, INK)
            .pos(Pos::new(HPos::Center, VPos::Top));
        let [(vx, vy), (zx, zy), (rx, ry)] = at;
        root.draw_text(x, &ax, (vx - x_back, vy + gap))
            .map_err(de)?;
        let (dx, ax_z) = match depth {
            HPos::Center => (gap, ax.pos(Pos::new(HPos::Center, VPos::Top))),
            HPos::Left => (gap, ax.pos(Pos::new(HPos::Left, VPos::Top))),
            HPos::Right => (-gap, ax.pos(Pos::new(HPos::Right, VPos::Top))),
        };
        root.draw_text(z, &ax_z, (zx + dx, zy + gap)).map_err(de)?;
        root.draw_text(
            up,
            &ax.pos(Pos::new(HPos::Center, VPos::Bottom)),
            (rx, ry - 2 * gap / 3),
        )
        .map_err(de)
    }
}

/// Pages narrower than this (layout px, 53 ems of the text) have their legend below the plot, not
/// beside it.
pub(crate) const NARROW: i32 = 900;

/// Where [`Frame::with_legend`] puts a legend: its area, and the band's height when it is a band
/// across the bottom (`None`: a column beside the plot).
pub(crate) struct Side<DB: Backend> {
    /// The area.
    pub(crate) area: DrawingArea<DB, Shift>,
    /// The band's height (px), or `None` for a column.
    pub(crate) band: Option<i32>,
}

/// A 2-D chart with `f64` axes.
pub(crate) type Chart2d<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A 3-D chart with `f64` axes.
pub(crate) type Chart3d<'a, DB> =
    ChartContext<'a, DB, Cartesian3d<RangedCoordf64, RangedCoordf64, RangedCoordf64>>;

/// The margins and label areas of a 2-D chart (px).
#[derive(Clone, Copy)]
pub(crate) struct Margins {
    /// Margin left of the y tick labels.
    pub(crate) left: i32,
    /// Margin right of the plotting area.
    pub(crate) right: i32,
    /// Margin above the plotting area.
    pub(crate) top: i32,
    /// Margin below the x tick labels.
    pub(crate) bottom: i32,
    /// Width of the y tick labels and description.
    pub(crate) y_labels: i32,
    /// Height of the x tick labels and description.
    pub(crate) x_labels: i32,
}

impl Margins {
    /// Margins `[left, right, top, bottom]` (px), and label areas `(y, x)` as many tick-label sizes of
    /// `sz` wide (y) and high (x).
    pub(crate) fn new(
        [left, right, top, bottom]: [i32; 4],
        sz: Sizes,
        (y, x): (f64, f64),
    ) -> Margins {
        Margins {
            left,
            right,
            top,
            bottom,
            y_labels: (sz.tick * y).round() as i32,
            x_labels: (sz.tick * x).round() as i32,
        }
    }

    /// Builds the chart of x range `x` and y range `y` on `area`.
    pub(crate) fn build<'a, DB: Backend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
        x: (f64, f64),
        y: (f64, f64),
    ) -> Result<Chart2d<'a, DB>, DrawError> {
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
    pub(crate) fn plot_columns<DB: Backend>(&self, area: &DrawingArea<DB, Shift>) -> (i32, i32) {
        let (x0, _) = area.get_base_pixel();
        let (w, _) = area.dim_in_pixel();
        (x0 + self.left + self.y_labels, x0 + w as i32 - self.right)
    }

    /// The width and height (px) of the plotting area of a chart built on `area`.
    pub(crate) fn plot_size<DB: Backend>(&self, area: &DrawingArea<DB, Shift>) -> (i32, i32) {
        let (w, h) = area.dim_in_pixel();
        (
            w as i32 - self.left - self.right - self.y_labels,
            h as i32 - self.top - self.bottom - self.x_labels,
        )
    }
}

/// The grid and labels of a 2-D chart.
pub(crate) struct Mesh<'t> {
    /// The x axis description.
    pub(crate) x_desc: &'t str,
    /// The y axis description.
    pub(crate) y_desc: &'t str,
    /// At most this many tick labels on x and y.
    pub(crate) labels: (usize, usize),
    /// The light and bold grid lines; `None`: no grid.
    pub(crate) grid: Option<(ShapeStyle, ShapeStyle)>,
}

/// The box of a 3-D chart: x across, y up, z in depth.
#[derive(Clone, Copy)]
pub(crate) struct Box3d {
    /// The x range.
    pub(crate) x: (f64, f64),
    /// The vertical range.
    pub(crate) y: (f64, f64),
    /// The depth range.
    pub(crate) z: (f64, f64),
}

/// The points of a 3-D chart beside which its axis names go: the edges plotters puts the tick labels
/// on, the lowest on screen.
#[derive(Clone, Copy)]
pub(crate) struct Edges3d {
    /// The middle of the lower x edge.
    pub(crate) x: (f64, f64, f64),
    /// The middle of the lower depth edge.
    pub(crate) z: (f64, f64, f64),
    /// The top of the vertical edge on the left, at the depth of the x edge.
    pub(crate) up: (f64, f64, f64),
}

impl Box3d {
    /// Builds the 3-D chart of this box on `area`, `margin` px in from its edges.
    pub(crate) fn build<'a, DB: Backend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
        margin: i32,
    ) -> Result<Chart3d<'a, DB>, DrawError> {
        ChartBuilder::on(area)
            .margin(margin)
            .build_cartesian_3d(self.x.0..self.x.1, self.y.0..self.y.1, self.z.0..self.z.1)
            .map_err(de)
    }

    /// The edges for the axis names of `chart` (a chart of this box, its view already set).
    pub(crate) fn edges<DB: Backend>(&self, chart: &Chart3d<'_, DB>) -> Edges3d {
        let (xr, yr, zr) = (self.x, self.y, self.z);
        let px = |p: (f64, f64, f64)| chart.as_coord_spec().translate(&p);
        let lower = |a: (f64, f64, f64), b: (f64, f64, f64)| if px(a).1 >= px(b).1 { a } else { b };
        let xm = 0.5 * (xr.0 + xr.1);
        let zm = 0.5 * (zr.0 + zr.1);
        let x = lower((xm, yr.0, zr.0), (xm, yr.0, zr.1));
        let z = lower((xr.0, yr.0, zm), (xr.1, yr.0, zm));
        let left = if px((xr.0, yr.1, x.2)).0 <= px((xr.1, yr.1, x.2)).0 {
            xr.0
        } else {
            xr.1
        };
        Edges3d {
            x,
            z,
            up: (left, yr.1, x.2),
        }
    }
}

impl Edges3d {
    /// The edges in pixels on `chart`: x, depth, vertical.
    pub(crate) fn pixels<DB: Backend>(&self, chart: &Chart3d<'_, DB>) -> [(i32, i32); 3] {
        let px = |p: &(f64, f64, f64)| chart.as_coord_spec().translate(p);
        [px(&self.x), px(&self.z), px(&self.up)]
    }
}

/// Sets the view of a 3-D chart: `yaw` and `pitch` (rad), `scale` of the box.
pub(crate) fn set_view<DB: Backend>(chart: &mut Chart3d<'_, DB>, yaw: f64, pitch: f64, scale: f64) {
    chart.with_projection(|mut pb| {
        pb.yaw = yaw;
        pb.pitch = pitch;
        pb.scale = scale;
        pb.into_matrix()
    });
}
