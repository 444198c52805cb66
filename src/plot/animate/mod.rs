//! `whipple animate`: a run of the nonlinear bicycle ([`crate::nonlinear::simulate`]) drawn as an
//! animation ([`animate`]), as JBike6's thesis shows its simulations: each frame a 3-D view of the
//! four bodies from a fixed camera behind, to the right of and above the bicycle (orthographic,
//! following the point half a wheelbase ahead of the rear contact), on a ground grid with the tracks
//! of both contact points, the time and the state under it (`draw`; the geometry in `scene`).
//!
//! Each frame is an SVG scene on [`super::canvas::Canvas`], as every picture is; an animated GIF
//! rasterizes them with resvg (`pdf::rgba`) and quantizes each to its own palette (the `gif`
//! crate's NeuQuant), looping for ever. Where the animation goes is the form of its path
//! ([`Target`]): `NAME.gif` one GIF; `NAME.svg` or `NAME.png` numbered frames beside it
//! (`NAME-0001.svg`, …); a folder (a path ending in `/`, or one that exists) `frame-0001.svg`, … in
//! it. Every file is written under a temporary name and renamed once complete, over any file of
//! that name (as every picture is).
//!
//! Time: a frame shows a sample; `playback` is the speed of the animation against real time (1:
//! real time, 0.5: slow motion). A GIF counts its delays in centiseconds, at least 2 (browsers draw
//! shorter delays slower), so samples closer than 2 cs of playback are skipped, and the delays are
//! the differences of the rounded playback times, so that the animation keeps time over its length.
//! The last frame is held [`HOLD_CS`] longer before the loop starts again. A run that fell ends on
//! the state at the fall (integrated again from the last sample), which says when and why.

mod draw;
mod scene;

use super::font::Font;
use super::{DrawError, Look, Page, PlotError, pdf, scene as svg_scene};
use crate::nonlinear::Whipple;
use crate::nonlinear::simulate::{End, Run, State, Tolerances, index, integrate};
use rayon::prelude::*;
use scene::{Bike3d, Camera};
use std::path::{Path, PathBuf};

/// The page's size at the screen style (layout pixels: the GIF's pixels at 96 dpi).
pub const DEFAULT_SIZE: (u32, u32) = (800, 600);
/// The shortest delay between two frames (centiseconds).
pub const MIN_DELAY_CS: u16 = 2;
/// How much longer the last frame is shown (centiseconds).
pub const HOLD_CS: u16 = 150;
/// The most frames of one animation.
pub const MAX_FRAMES: usize = 3000;
/// The camera's angle from straight behind towards the right side (rad).
const AZIMUTH: f64 = 1.05;
/// The camera's angle above the ground (rad).
const ELEVATION: f64 = 0.42;
/// GIF frames quantized at once (in parallel), then written in order.
const BATCH: usize = 32;

/// Where an animation goes, by the form of its path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// One animated GIF (`NAME.gif`).
    Gif(PathBuf),
    /// Numbered frames `DIR/STEM-0001.EXT`, … (`NAME.svg`, `NAME.png`, or a folder: `frame-…svg`).
    Frames {
        /// The folder.
        dir: PathBuf,
        /// The name before the number.
        stem: String,
        /// PNG frames (else SVG).
        png: bool,
    },
}

impl Target {
    /// The target `out` names: a path ending in `/` or an existing folder, `.gif`, `.svg` or
    /// `.png` (case-insensitive); anything else is [`PlotError::AnimationFormat`].
    pub fn from_path(out: &Path) -> Result<Target, PlotError> {
        let text = out.as_os_str().to_string_lossy();
        if text.ends_with('/') || out.is_dir() {
            return Ok(Target::Frames {
                dir: out.to_path_buf(),
                stem: "frame".to_string(),
                png: false,
            });
        }
        let ext = out
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let stem = out.file_stem().map(|s| s.to_string_lossy().into_owned());
        let dir = out.parent().map_or_else(PathBuf::new, Path::to_path_buf);
        match (ext.as_deref(), stem) {
            (Some("gif"), _) => Ok(Target::Gif(out.to_path_buf())),
            (Some(e @ ("svg" | "png")), Some(stem)) => Ok(Target::Frames {
                dir,
                stem,
                png: e == "png",
            }),
            _ => Err(PlotError::AnimationFormat {
                path: out.to_path_buf(),
            }),
        }
    }

    /// The file of frame `k` (from 0) of `count`: numbered from 1, in at least four digits.
    pub fn frame_path(&self, k: usize, count: usize) -> PathBuf {
        match self {
            Target::Gif(p) => p.clone(),
            Target::Frames { dir, stem, png } => {
                let digits = count.to_string().len().max(4);
                let ext = if *png { "png" } else { "svg" };
                dir.join(format!("{stem}-{:0digits$}.{ext}", k + 1))
            }
        }
    }
}

/// Options of [`animate`].
#[derive(Debug, Clone, PartialEq)]
pub struct AnimateOptions {
    /// The animation's speed against real time (1: real time).
    pub playback: f64,
    /// The page: size, font size, line width, title (default: the screen style, 800 × 600 px).
    pub look: Look,
    /// The TrueType font file; `None` draws with the embedded DejaVu Sans.
    pub font: Option<PathBuf>,
}

impl Default for AnimateOptions {
    fn default() -> Self {
        AnimateOptions {
            playback: 1.0,
            look: Look::default(),
            font: None,
        }
    }
}

/// What [`animate`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Animated {
    /// The files: the GIF, or every frame in order.
    pub files: Vec<PathBuf>,
    /// The frames' times (s).
    pub times: Vec<f64>,
    /// Each frame's delay (cs; the last with [`HOLD_CS`]).
    pub delays: Vec<u16>,
    /// The frames' size (pixels).
    pub pixels: (u32, u32),
}

/// The frames to show of instants `times` (increasing) at `playback` times real time: their
/// indices (the first and the last always) and delays (cs), as the module documentation says.
pub fn timing(times: &[f64], playback: f64) -> (Vec<usize>, Vec<u16>) {
    let Some(&t0) = times.first() else {
        return (Vec::new(), Vec::new());
    };
    let shown = |t: f64| (t - t0) / playback * 100.0;
    let min = f64::from(MIN_DELAY_CS);
    let mut picked = vec![0];
    for (i, &t) in times.iter().enumerate().skip(1) {
        let last = picked[picked.len() - 1];
        // A tolerance of a millionth of a centisecond: samples at k DT are not exactly k DT apart.
        if shown(t) - shown(times[last]) >= min - 1e-6 {
            picked.push(i);
        }
    }
    let end = times.len() - 1;
    if picked[picked.len() - 1] != end {
        // The end replaces a frame too close before it.
        if picked.len() > 1 {
            picked.pop();
        }
        picked.push(end);
    }
    let mut delays: Vec<u16> = picked
        .windows(2)
        .map(|w| {
            let d = shown(times[w[1]]).round() - shown(times[w[0]]).round();
            d.clamp(min, f64::from(u16::MAX)) as u16
        })
        .collect();
    let last = delays.last().copied().unwrap_or(MIN_DELAY_CS);
    delays.push(last.saturating_add(HOLD_CS));
    (picked, delays)
}

/// The run shared by every frame: the instants, the bicycle at each, the view.
pub(super) struct Film<'a> {
    font: Font,
    page: Page,
    title: &'a str,
    sub: &'a str,
    camera: Camera,
    /// Layout pixels per metre.
    scale: f64,
    /// The picture's centre on the view plane, from the followed point (m).
    offset: (f64, f64),
    /// The ground grid's spacing (m).
    grid: f64,
    /// The wheelbase (m).
    wheelbase: f64,
    /// Every instant of the run: its time, state and bicycle.
    shots: Vec<(f64, State, Bike3d)>,
    /// The shots drawn, in order.
    frames: Vec<usize>,
    /// The fall: its time and reason.
    fell: Option<(f64, String)>,
    /// Decimals of the time stamp.
    decimals: usize,
}

/// Draws `run` of `model` as an animation into `out` (see [`Target`]), titled `title` with the
/// subtitle `sub` (the speed, the initial state, the input).
pub fn animate(
    model: &Whipple,
    run: &Run,
    title: &str,
    sub: &str,
    opts: &AnimateOptions,
    out: &Path,
) -> Result<Animated, PlotError> {
    let target = Target::from_path(out)?;
    if !(opts.playback.is_finite() && opts.playback > 0.0) {
        return Err(PlotError::Playback(opts.playback));
    }
    let font = Font::load(opts.font.as_deref())?;
    let page = opts.look.page(DEFAULT_SIZE, &font)?;
    super::check_size(&page, (640, 480))?;
    let pixels = page.pixels();
    if pixels.0 > u32::from(u16::MAX) || pixels.1 > u32::from(u16::MAX) {
        return Err(PlotError::Page {
            what: "size".to_string(),
            value: format!("{} x {} pixels", pixels.0, pixels.1),
            rule: "at most 65535 pixels each way for a GIF".to_string(),
        });
    }
    let film = Film::new(model, run, title, sub, page, font, opts.playback)?;
    let times: Vec<f64> = film.frames.iter().map(|&i| film.shots[i].0).collect();
    let (_, delays) = timing(&times, opts.playback);
    let wrap = |path: &Path| {
        let path = path.to_path_buf();
        move |reason: DrawError| PlotError::Draw { path, reason }
    };
    let write = |path: &Path| {
        let path = path.to_path_buf();
        move |source: std::io::Error| PlotError::Write { path, source }
    };
    let count = film.frames.len();
    let files = match &target {
        Target::Gif(path) => {
            film.gif(path, pixels, &delays)?;
            vec![path.clone()]
        }
        Target::Frames { dir, png, .. } => {
            if !dir.as_os_str().is_empty() && !dir.exists() {
                std::fs::create_dir_all(dir).map_err(write(dir))?;
            }
            (0..count)
                .into_par_iter()
                .map(|k| {
                    let path = target.frame_path(k, count);
                    let svg = film.svg(k).map_err(wrap(&path))?;
                    let bytes = if *png {
                        pdf::png(&svg, pixels, film.page.dpi).map_err(wrap(&path))?
                    } else {
                        svg.into_bytes()
                    };
                    crate::output::staged::write_whole(&path, &bytes).map_err(write(&path))?;
                    Ok(path)
                })
                .collect::<Result<Vec<_>, PlotError>>()?
        }
    };
    Ok(Animated {
        files,
        times,
        delays,
        pixels,
    })
}

impl<'a> Film<'a> {
    fn new(
        model: &Whipple,
        run: &Run,
        title: &'a str,
        sub: &'a str,
        page: Page,
        font: Font,
        playback: f64,
    ) -> Result<Film<'a>, PlotError> {
        let mut instants: Vec<(f64, State)> = run
            .t
            .iter()
            .copied()
            .zip(run.states.iter().copied())
            .collect();
        let fell = match run.end {
            End::Fell { time, reason } => {
                if let Some(&(t, y)) = instants.last()
                    && t < time
                {
                    instants.push((time, at_fall(model, run, t, y, time)));
                }
                Some((time, reason.to_string()))
            }
            End::Completed => None,
        };
        // The bicycle at each instant; one the model cannot place (past a fall) as the one before.
        let mut shots: Vec<(f64, State, Bike3d)> = Vec::with_capacity(instants.len());
        let upright = scene::place(model, &State::zeros()).ok_or(PlotError::Unplaceable)?;
        for (t, y) in instants {
            let bike = scene::place(model, &y)
                .or_else(|| shots.last().map(|s| s.2))
                .unwrap_or(upright);
            shots.push((t, y, bike));
        }
        let times: Vec<f64> = shots.iter().map(|s| s.0).collect();
        let (frames, _) = timing(&times, playback);
        if frames.len() > MAX_FRAMES {
            return Err(PlotError::Frames {
                count: frames.len(),
                max: MAX_FRAMES,
            });
        }
        let base = scene::sub(upright.front.contact, upright.rear.contact);
        let wheelbase = scene::dot(base, base).sqrt();
        let wheelbase = if wheelbase.is_finite() && wheelbase > 0.0 {
            wheelbase
        } else {
            1.0
        };
        let camera = Camera::new(AZIMUTH, ELEVATION);
        let (scale, offset) = draw::fit(&camera, &upright, &page, wheelbase);
        // The smallest frame interval sets the time stamp's decimals.
        let gap = frames
            .windows(2)
            .map(|w| times[w[1]] - times[w[0]])
            .fold(f64::INFINITY, f64::min);
        let decimals = if gap.is_finite() && gap > 0.0 {
            (-gap.log10()).ceil().clamp(2.0, 4.0) as usize
        } else {
            2
        };
        Ok(Film {
            font,
            page,
            title,
            sub,
            camera,
            scale,
            offset,
            grid: nice(wheelbase),
            wheelbase,
            shots,
            frames,
            fell,
            decimals,
        })
    }

    /// The SVG document of frame `k`.
    fn svg(&self, k: usize) -> Result<String, DrawError> {
        svg_scene(&draw::Shot { film: self, k }, &self.page)
    }

    /// Writes the animated GIF of every frame to `path` (staged).
    fn gif(&self, path: &Path, (w, h): (u32, u32), delays: &[u16]) -> Result<(), PlotError> {
        let draw = |reason: DrawError| PlotError::Draw {
            path: path.to_path_buf(),
            reason,
        };
        let write = |source: std::io::Error| PlotError::Write {
            path: path.to_path_buf(),
            source,
        };
        let encoding = |e: gif::EncodingError| match e {
            gif::EncodingError::Io(e) => write(e),
            e => draw(DrawError(e.to_string())),
        };
        let staged = crate::output::staged::Staged::new(path);
        let file = std::fs::File::create(staged.path()).map_err(write)?;
        let (w16, h16) = (w as u16, h as u16);
        let mut enc =
            gif::Encoder::new(std::io::BufWriter::new(file), w16, h16, &[]).map_err(encoding)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(encoding)?;
        let ks: Vec<usize> = (0..self.frames.len()).collect();
        for batch in ks.chunks(BATCH) {
            let frames = batch
                .par_iter()
                .map(|&k| {
                    let svg = self.svg(k)?;
                    let mut rgba = pdf::rgba(&svg, (w, h))?;
                    let mut frame = gif::Frame::from_rgba_speed(w16, h16, &mut rgba, 10);
                    frame.delay = delays[k];
                    Ok(frame)
                })
                .collect::<Result<Vec<_>, DrawError>>()
                .map_err(draw)?;
            for f in &frames {
                enc.write_frame(f).map_err(encoding)?;
            }
        }
        let mut file = enc.into_inner().map_err(encoding)?;
        std::io::Write::flush(&mut file).map_err(write)?;
        drop(file);
        staged.commit().map_err(write)
    }
}

/// The state at the fall `time` of `run`, from its last sample `y` at `t`: integrated again over
/// the gap, sampled 64 times (the run's own last state is its last sample's).
fn at_fall(model: &Whipple, run: &Run, t: f64, y: State, time: f64) -> State {
    let gap = time - t;
    integrate(model, y, run.inputs, gap, gap / 64.0, Tolerances::FINE)
        .ok()
        .and_then(|r| r.states.last().copied())
        .unwrap_or(y)
}

/// The followed point of state `y`: half a wheelbase ahead of the rear contact, on the ground.
fn followed(y: &State, wheelbase: f64) -> scene::P3 {
    let (s, c) = y[index::YAW].sin_cos();
    [
        y[index::X] + 0.5 * wheelbase * c,
        -(y[index::Y] + 0.5 * wheelbase * s),
        0.0,
    ]
}

/// A round spacing near `x`: 1, 2 or 5 times a power of ten.
fn nice(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor());
    let m = x / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else {
        5.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_follow_the_path() {
        let t = Target::from_path(Path::new("out/run.GIF")).unwrap();
        assert_eq!(t, Target::Gif(PathBuf::from("out/run.GIF")));
        let t = Target::from_path(Path::new("out/run.svg")).unwrap();
        assert_eq!(t.frame_path(6, 126), PathBuf::from("out/run-0007.svg"));
        assert_eq!(t.frame_path(6, 12_000), PathBuf::from("out/run-00007.svg"));
        let t = Target::from_path(Path::new("pics/")).unwrap();
        assert_eq!(t.frame_path(0, 3), PathBuf::from("pics/frame-0001.svg"));
        let t = Target::from_path(Path::new("f.png")).unwrap();
        assert_eq!(t.frame_path(0, 3), PathBuf::from("f-0001.png"));
        for bad in ["run.mp4", "run", "run.pdf"] {
            assert!(Target::from_path(Path::new(bad)).is_err(), "{bad}");
        }
    }

    #[test]
    fn timing_keeps_real_time_at_two_centiseconds_at_least() {
        let times: Vec<f64> = (0..=125).map(|k| f64::from(k) * 0.04).collect();
        let (k, d) = timing(&times, 1.0);
        assert_eq!(k.len(), 126);
        assert!(d[..125].iter().all(|&d| d == 4));
        assert_eq!(d[125], 4 + HOLD_CS);
        // A step of 5 ms: every fourth sample, 2 cs each; the end kept.
        let times: Vec<f64> = (0..=1000).map(|k| f64::from(k) * 0.005).collect();
        let (k, d) = timing(&times, 1.0);
        assert_eq!(k[1], 4);
        assert_eq!(*k.last().unwrap(), 1000);
        assert_eq!(k.len(), 251);
        let total: u32 = d[..d.len() - 1].iter().map(|&d| u32::from(d)).sum();
        assert_eq!(total, 500);
        // Half speed: 8 cs a sample of 40 ms; a step of 30 ms keeps time by alternate rounding.
        let times: Vec<f64> = (0..=10).map(|k| f64::from(k) * 0.04).collect();
        assert!(timing(&times, 0.5).1[..10].iter().all(|&d| d == 8));
        let times: Vec<f64> = (0..=100).map(|k| f64::from(k) * 0.025).collect();
        let (k, d) = timing(&times, 1.0);
        assert_eq!(k.len(), 101);
        let total: u32 = d[..100].iter().map(|&d| u32::from(d)).sum();
        assert_eq!(total, 250);
        // A fall 1 cs after the last sample replaces it.
        let mut times: Vec<f64> = (0..=10).map(|k| f64::from(k) * 0.04).collect();
        times.push(0.41);
        let (k, d) = timing(&times, 1.0);
        assert_eq!(k, [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 11]);
        assert_eq!(d[9], 5);
    }

    #[test]
    fn grid_spacings_are_round() {
        assert_eq!(nice(1.02), 1.0);
        assert_eq!(nice(2.9), 2.0);
        assert_eq!(nice(0.4), 0.5);
    }
}
