//! Colours, marker styles and number formats shared by the pictures.

use crate::eigen::Mode;
use plotters::style::{RGBColor, ShapeStyle};

/// Weave: blue (Okabe–Ito), for its eigenvalues and its critical-speed line.
pub const WEAVE: RGBColor = RGBColor(0, 114, 178);
/// Capsize: vermillion (Okabe–Ito).
pub const CAPSIZE: RGBColor = RGBColor(213, 94, 0);
/// Castor: dark purple.
pub const CASTOR: RGBColor = RGBColor(128, 48, 150);
/// The capsize-castor pair: bluish green (Okabe–Ito).
pub const CAPSIZE_CASTOR: RGBColor = RGBColor(0, 158, 115);
/// A weave-capsize pair: orange (Okabe–Ito).
pub const WEAVE_CAPSIZE: RGBColor = RGBColor(230, 159, 0);
/// A weave-castor pair: sky blue (Okabe–Ito).
pub const WEAVE_CASTOR: RGBColor = RGBColor(86, 180, 233);
/// Double-root lines and markers.
pub const DOUBLE: RGBColor = RGBColor(70, 70, 70);
/// The shading of the stable speeds.
pub const STABLE: RGBColor = RGBColor(208, 240, 208);
/// Text.
pub const INK: RGBColor = RGBColor(20, 20, 20);
/// Secondary text (subtitles, notes).
pub const NOTE: RGBColor = RGBColor(90, 90, 90);
/// Warnings in the subtitle (values clipped).
pub const WARN: RGBColor = RGBColor(150, 40, 40);
/// Fine grid lines.
pub const GRID_LIGHT: RGBColor = RGBColor(236, 236, 236);
/// Major grid lines.
pub const GRID_BOLD: RGBColor = RGBColor(205, 205, 205);
/// The zero lines (Re λ = 0 is the stability boundary).
pub const ZERO: RGBColor = RGBColor(60, 60, 60);
/// The zero line of the eigenvalue plots, lighter than [`ZERO`]: it lies under the data, so a
/// real part on it stays visible.
pub const ZERO_UNDER: RGBColor = RGBColor(140, 140, 140);

/// The colour of a mode's branch.
pub fn mode_color(m: Mode) -> RGBColor {
    match m {
        Mode::Weave => WEAVE,
        Mode::Capsize => CAPSIZE,
        Mode::Castor => CASTOR,
        Mode::CapsizeCastor => CAPSIZE_CASTOR,
        Mode::WeaveCapsize => WEAVE_CAPSIZE,
        Mode::WeaveCastor => WEAVE_CASTOR,
    }
}

/// The colour at `t` in [0, 1] (NaN: 0) of a sequential scale through `stops`, evenly spaced,
/// interpolated linearly in RGB.
pub fn ramp(stops: &[(u8, u8, u8)], t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (stops.len() - 1) as f64;
    let k = (x.floor() as usize).min(stops.len() - 2);
    let f = x - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * f).round() as u8;
    let (a, b) = (stops[k], stops[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// `c` mixed with white: `t` = 0 is `c`, 1 is white.
pub fn lighten(c: RGBColor, t: f64) -> RGBColor {
    let f = |x: u8| (f64::from(x) + (255.0 - f64::from(x)) * t).round() as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

/// `c` mixed with black: `t` = 0 is `c`, 1 is black.
pub fn darken(c: RGBColor, t: f64) -> RGBColor {
    let f = |x: u8| (f64::from(x) * (1.0 - t)).round() as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

/// The marker of an eigenvalue: filled and dark for a real one, hollow and lighter for a member of a
/// complex pair.
pub fn marker(c: RGBColor, real: bool) -> ShapeStyle {
    if real {
        ShapeStyle {
            color: c.into(),
            filled: true,
            stroke_width: 1,
        }
    } else {
        ShapeStyle {
            color: lighten(c, 0.2).into(),
            filled: false,
            stroke_width: 2,
        }
    }
}

/// A solid line of `width` pixels.
pub fn line(c: RGBColor, width: u32) -> ShapeStyle {
    ShapeStyle {
        color: c.into(),
        filled: false,
        stroke_width: width,
    }
}

/// A speed with four decimals, as the critical-speed labels print it.
pub fn speed4(v: f64) -> String {
    format!("{v:.4}")
}

/// A compact number for notes: 4 significant digits, no exponent for usual magnitudes.
pub fn short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    if x.abs() >= 1e15 {
        // Not 51 digits for 1e50 kg: a mantissa and an exponent.
        return format!("{x:.3e}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 8) as usize;
    format!("{x:.digits$}")
}

/// A number with 4 significant digits, trailing zeros dropped ("80", "2.5", "0.09097").
pub fn sig4(x: f64) -> String {
    let s = short(x);
    if s.contains('e') { s } else { tick_trim(&s) }
}

fn tick_trim(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// Tick label text: no trailing zeros, no "-0".
pub fn tick(x: f64) -> String {
    let x = if x.abs() < 1e-12 { 0.0 } else { x };
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}
