//! The figure of [`super::poles`]: the real parts of the eigenvalues against speed (dots in the
//! colours of their modes, as `plot eig` draws them), of the transfer function's poles over them
//! (crosses: they are the eigenvalues) and of its zeros (rings), the legend in a column beside.

use super::super::canvas::{Fine, Map2d};
use super::super::font::Font;
use super::super::frame::{Frame, Margins, Mesh};
use super::super::legend::{Entry, Symbol};
use super::super::marks::{self, Pen};
use super::super::style::{self, GRID_BOLD, GRID_LIGHT, INK, WARN, ZERO};
use super::super::{DrawResult, Figure, de};
use crate::control::{self, C64, ControlError, Input, Output};
use crate::eigen::{self, Mode};
use crate::linear::Matrices;
use crate::plot::Backend;
use crate::plot::Page;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The eigenvalue axis: as `plot eig`'s default window.
const WINDOW: (f64, f64) = (-10.0, 10.0);

/// What [`super::poles`] computes at each speed.
#[derive(Debug, Clone, PartialEq)]
pub struct PolesData {
    /// The speeds (m/s).
    pub speeds: Vec<f64>,
    /// The eigenvalues at each speed and their modes (from [`eigen::labelled_table`]).
    pub eigenvalues: Vec<([C64; 4], [Mode; 4])>,
    /// The transfer function's poles at each speed.
    pub poles: Vec<Vec<C64>>,
    /// The transfer function's zeros at each speed.
    pub zeros: Vec<Vec<C64>>,
}

impl PolesData {
    /// The data at `count` speeds from `lo` to `hi`.
    pub fn new(
        m: &Matrices,
        (lo, hi, count): (f64, f64, usize),
        input: Input,
        output: Output,
    ) -> Result<PolesData, ControlError> {
        let speeds = crate::grid::linspace(lo, hi, count);
        let table = eigen::labelled_table(m, &speeds);
        let mut poles = Vec::with_capacity(count);
        let mut zeros = Vec::with_capacity(count);
        for &v in &speeds {
            let tf = control::transfer_function(m, v, input, output)?;
            poles.push(tf.poles);
            zeros.push(tf.zeros);
        }
        Ok(PolesData {
            eigenvalues: table.iter().map(|t| (t.values, t.modes)).collect(),
            speeds,
            poles,
            zeros,
        })
    }

    /// How many real parts lie outside the window.
    fn hidden(&self) -> usize {
        let out = |z: &C64| !(WINDOW.0..=WINDOW.1).contains(&z.re);
        self.poles.iter().flatten().filter(|z| out(z)).count()
            + self.zeros.iter().flatten().filter(|z| out(z)).count()
    }
}

pub(super) struct PolesFigure<'a> {
    pub(super) font: &'a Font,
    /// The page it is drawn on.
    pub(super) page: &'a Page,
    pub(super) name: &'a str,
    pub(super) what: String,
    pub(super) data: &'a PolesData,
}

impl Figure for PolesFigure<'_> {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let d = self.data;
        let (lo, hi) = (d.speeds[0], d.speeds[d.speeds.len() - 1]);
        let sub = format!(
            "eigenvalues with the poles and zeros of {}, v = {} to {} m/s",
            self.what,
            style::sig4(lo),
            style::sig4(hi)
        );
        let hidden = d.hidden();
        let note = (hidden > 0).then(|| {
            format!(
                "{hidden} pole and zero values outside Re = {} to {} 1/s are not drawn",
                WINDOW.0, WINDOW.1
            )
        });
        let frame = Frame::open(root, self.font, self.page, self.name, &sub, note.as_slice())?;
        let legend_w = (320.0 * frame.s).max(280.0).round() as i32;
        let inside = |x: f64| (WINDOW.0..=WINDOW.1).contains(&x);
        let l = frame.font.lambda();
        let mut entries: Vec<Entry> = Mode::ALL
            .iter()
            .filter(|m| {
                d.eigenvalues
                    .iter()
                    .any(|(z, ms)| ms.iter().zip(z).any(|(x, z)| x == *m && inside(z.re)))
            })
            .map(|m| {
                Entry::new(
                    Symbol::Dot(style::mode_color(*m)),
                    format!("Re {l}, {}", m.as_str()),
                )
            })
            .collect();
        entries.push(Entry::new(Symbol::Cross(INK), "Re of the poles"));
        entries.push(Entry::new(Symbol::Ring(WARN), "Re of the zeros"));
        let (main, side) = frame.with_legend(legend_w, &entries)?;
        let margins = Margins::new([8, 28, 14, 10], frame.sz, (4.6, 3.8));
        let mut chart = margins.build(&main, (lo, hi), WINDOW)?;
        frame.draw_mesh(
            &mut chart,
            &Mesh {
                x_desc: "speed v (m/s)",
                y_desc: &format!("Re {l} (1/s)"),
                labels: (11, 9),
                grid: Some((GRID_LIGHT.into(), GRID_BOLD.into())),
            },
        )?;
        // The zero line on the grid line of the tick 0 (at plotters' whole pixels, as the grid);
        // the data at their unrounded layout pixels.
        chart
            .plotting_area()
            .draw(&PathElement::new(
                vec![(lo, 0.0), (hi, 0.0)],
                style::line(ZERO, 1),
            ))
            .map_err(de)?;
        let map = Map2d::of(chart.plotting_area());
        let r = f64::from(frame.sz.marker);
        for (k, &v) in d.speeds.iter().enumerate() {
            let (values, modes) = &d.eigenvalues[k];
            for (z, mode) in values.iter().zip(modes) {
                if inside(z.re) {
                    let c = style::mode_color(*mode);
                    let dot = Fine::circle(map.at((v, z.re)), r + 1.0, c, true, 1.0);
                    root.draw(&dot).map_err(de)?;
                }
            }
        }
        for (k, &v) in d.speeds.iter().enumerate() {
            for p in d.poles[k].iter().filter(|p| inside(p.re)) {
                marks::cross(root, map.at((v, p.re)), r + 1.0, Pen::new(INK, 1.0))?;
            }
            for z in d.zeros[k].iter().filter(|z| inside(z.re)) {
                let ring = Fine::circle(map.at((v, z.re)), r + 2.0, WARN, false, 2.0);
                root.draw(&ring).map_err(de)?;
            }
        }
        let (_, rows) = chart.plotting_area().get_pixel_range();
        frame.draw_side_legend(&side, &entries, rows.start)
    }
}
