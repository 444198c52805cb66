//! `whipple plot`: pictures as PNG, SVG or PDF files (the `--out` file's extension chooses), from the
//! engine's results for one bike or from the results table of a finished study run.
//!
//! - `plot eig BIKE`: the eigenvalue plot (Re λ against speed) of JBike6;
//! - `plot eig4 BIKE`: the four eigenvalue views in one figure;
//! - `plot bike BIKE`: the bike diagram;
//! - `plot nonlinear-check BIKE`: the nonlinear model's eigenvalues against the linear equations';
//! - `plot bode BIKE`, `plot root-locus BIKE`, `plot poles BIKE`: the control pictures (frequency
//!   response, root locus of u = −k·y, the poles and zeros over speed);
//! - `plot study DIR`: the `[[plot]]`s of a finished run, redrawn into `DIR/plots/`.
//!
//! The files written are printed on stdout, one per line; notes (values outside the window, warnings
//! about the bike) go to stderr.

use super::bode::{BodeList, parse_bode};
use super::control::{InputArg, OutputArg};
use super::format::{SpeedList, parse_plot_list, parse_speed};
use super::input::Edits;
use anyhow::{Context, Result};
use clap::Subcommand;
use std::path::{Path, PathBuf};
use whipple::bike::Bike;
use whipple::linear::Matrices;
use whipple::nonlinear::simulate::End;
use whipple::plot::{self, DiagramOptions, EigOptions, SpeedRange};

#[derive(Debug, Subcommand)]
#[command(rename_all = "kebab-case")]
pub enum PlotCommand {
    /// The eigenvalue plot: Re λ against speed, critical speeds marked (PNG, SVG or PDF by the extension
    /// of --out) [default out: <bike>-eig.png]
    Eig(EigArgs),
    /// Four eigenvalue views: v-Re, v-Im, Re-Im and the 3-D curve (PNG, SVG or PDF by the extension of
    /// --out) [default out: <bike>-eig4.png]
    Eig4(EigArgs),
    /// The bike diagram: wheels, steer axis, each body's mass and inertia as a dumbbell (PNG, SVG or
    /// PDF by the extension of --out) [default out: <bike>-bike.png]
    Bike(BikeArgs),
    /// A time response: lean and steer against time (`whipple simulate`'s flags; PNG, SVG or PDF by the
    /// extension of --out) [default out: <bike>-simulate.png]
    Simulate(SimulateArgs),
    /// Redraw the [[plot]]s of a finished study run into DIR/plots/ (PNG, SVG or PDF, as each
    /// [[plot]]'s `formats` asks)
    Study(StudyArgs),
    /// Bode plot: magnitude (dB) and phase (deg) against frequency (rad/s, log), one line per
    /// --speed (PNG, SVG or PDF by the extension of --out) [default out: <bike>-bode.png]
    Bode(BodeArgs),
    /// Root locus of u = -k*y (the output fed back to the input), one panel per --speed (PNG, SVG or
    /// PDF by the extension of --out) [default out: <bike>-root-locus.png]
    RootLocus(LocusArgs),
    /// The eigenvalues' real parts against speed with the transfer function's poles and zeros (PNG,
    /// SVG or PDF by the extension of --out) [default out: <bike>-poles.png]
    Poles(PolesArgs),
    /// The nonlinear model against the linear equations: both methods' Re λ and Im λ against speed
    /// (the nonlinear model linearized by automatic differentiation, as rings over the linear
    /// lines) and log10 of their largest difference (PNG, SVG or PDF by the extension of --out)
    /// [default out: <bike>-nonlinear-check.png]
    NonlinearCheck(NonlinearArgs),
}

#[derive(Debug, clap::Args)]
pub struct NonlinearArgs {
    /// The bike file (TOML, JBini .m or BicycleParameters .txt, recognised by content), or `-` for
    /// standard input
    bike: PathBuf,
    /// A rider file (BicycleParameters' <Rider><Bike>Benchmark.txt), added to the rear frame B (`-`:
    /// standard input, when the bike file is not)
    #[arg(short = 'r', long, value_name = "FILE")]
    rider: Option<PathBuf>,
    #[command(flatten)]
    edits: Edits,
    /// Speeds MIN:MAX:COUNT (m/s), evenly spaced (MIN:MAX: 201 speeds); every eigenvalue is shown
    /// (no window)
    #[arg(short = 's', long, default_value = "0:10:201", value_parser = parse_plot_list, allow_hyphen_values = true)]
    speeds: SpeedList,
    #[command(flatten)]
    common: Common,
}

/// The bike and the transfer function of a control picture.
#[derive(Debug, clap::Args)]
pub struct ControlPick {
    /// The bike file (TOML, JBini .m or BicycleParameters .txt, recognised by content), or `-` for
    /// standard input
    bike: PathBuf,
    /// A rider file (BicycleParameters' <Rider><Bike>Benchmark.txt), added to the rear frame B (`-`:
    /// standard input, when the bike file is not)
    #[arg(short = 'r', long, value_name = "FILE")]
    rider: Option<PathBuf>,
    #[command(flatten)]
    edits: Edits,
    /// The input of the transfer function
    #[arg(long, value_enum, default_value_t = InputArg::SteerTorque)]
    input: InputArg,
    /// The output of the transfer function (for root-locus: the quantity fed back)
    #[arg(long, value_enum, default_value_t = OutputArg::Lean)]
    output: OutputArg,
}

#[derive(Debug, clap::Args)]
pub struct BodeArgs {
    #[command(flatten)]
    pick: ControlPick,
    /// A speed v (m/s), one line each; repeat the flag for several (at most 8)
    #[arg(short = 's', long, value_name = "V", required = true, value_parser = parse_speed, allow_hyphen_values = true)]
    speed: Vec<f64>,
    /// Frequencies FROM:TO:COUNT in rad/s (not Hz), log-spaced, FROM > 0
    #[arg(long, value_name = "FROM:TO:COUNT", default_value = "0.1:100:400", value_parser = parse_bode, allow_hyphen_values = true)]
    frequencies: BodeList,
    #[command(flatten)]
    common: Common,
}

#[derive(Debug, clap::Args)]
pub struct LocusArgs {
    #[command(flatten)]
    pick: ControlPick,
    /// A speed v (m/s), one panel each; repeat the flag for several (at most 8)
    #[arg(short = 's', long, value_name = "V", required = true, value_parser = parse_speed, allow_hyphen_values = true)]
    speed: Vec<f64>,
    #[command(flatten)]
    common: Common,
}

#[derive(Debug, clap::Args)]
pub struct PolesArgs {
    #[command(flatten)]
    pick: ControlPick,
    /// Speeds MIN:MAX:COUNT (m/s), evenly spaced (MIN:MAX: 201 speeds)
    #[arg(short = 's', long, default_value = "0:10:101", value_parser = parse_plot_list, allow_hyphen_values = true)]
    speeds: SpeedList,
    #[command(flatten)]
    common: Common,
}

/// Options shared by every picture of one bike.
#[derive(Debug, clap::Args)]
pub struct Common {
    /// The picture file: .png, .svg or .pdf [default: <bike file stem>-<command>.png in the current folder]
    #[arg(short = 'o', long)]
    out: Option<PathBuf>,
    /// A TrueType font file for the text [default: the embedded DejaVu Sans]
    #[arg(long)]
    font: Option<PathBuf>,
    /// Picture size: a width (89mm, 3.5in, 8.9cm, 252pt, 1200px; the height by the figure's aspect)
    /// or WIDTHxHEIGHT with a unit (180x120mm; a bare 1200x800 is pixels) [default: the style's:
    /// screen 1200x800px (eig4 1600x1200px, nonlinear-check 1200x900px), paper 3.5in (eig4 and
    /// nonlinear-check 7in)]
    #[arg(long, value_name = "SIZE", value_parser = parse_size)]
    size: Option<plot::Size>,
    /// PNG resolution in pixels per inch (also the inch of a size in px) [default: screen 96, paper 300]
    #[arg(long, value_name = "DPI", value_parser = parse_positive)]
    dpi: Option<f64>,
    /// Tick-label size in pt, the same at any picture size (titles, axis names and legends in
    /// proportion) [default: screen 10.95 (the 17 px labels of a 96 dpi screen), paper 8]
    #[arg(long, value_name = "PT", value_parser = parse_positive)]
    font_size: Option<f64>,
    /// Width of the data curves in pt (every other line in proportion) [default: screen 1.5,
    /// paper 1.1]
    #[arg(long, value_name = "PT", value_parser = parse_positive)]
    line_width: Option<f64>,
    /// The title line, instead of the bike's name (the subtitle stays)
    #[arg(long, value_name = "TEXT", conflicts_with = "no_title")]
    title: Option<String>,
    /// No title and no subtitle (warnings stay)
    #[arg(long)]
    no_title: bool,
    /// Preset: screen (1200x800 px, 96 dpi, 10.95 pt text, a title) or paper (one journal column,
    /// 3.5 in wide, 300 dpi, 8 pt text, no title) [default: paper for a --size in mm, cm, in or pt,
    /// else screen]
    #[arg(long, value_name = "STYLE", value_parser = ["screen", "paper"])]
    style: Option<String>,
}

impl Common {
    /// The page the options describe.
    fn look(&self) -> plot::Look {
        plot::Look {
            style: self.style.as_deref().and_then(|s| s.parse().ok()),
            size: self.size,
            dpi: self.dpi,
            font_size: self.font_size,
            line_width: self.line_width,
            title: match (&self.title, self.no_title) {
                (_, true) => plot::Title::None,
                (Some(t), false) => plot::Title::Text(t.clone()),
                (None, false) => plot::Title::Default,
            },
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct EigArgs {
    /// The bike file (TOML, JBini .m or BicycleParameters .txt, recognised by content), or `-` for
    /// standard input; eig: several bikes are drawn in one plot, one line style each
    #[arg(required = true, num_args = 1..)]
    bikes: Vec<PathBuf>,
    /// A rider file (BicycleParameters' <Rider><Bike>Benchmark.txt), added to the rear frame B (`-`:
    /// standard input, when the bike file is not)
    #[arg(short = 'r', long, value_name = "FILE")]
    rider: Option<PathBuf>,
    #[command(flatten)]
    edits: Edits,
    /// Speeds MIN:MAX:COUNT (m/s), evenly spaced (MIN:MAX: 201 speeds)
    #[arg(short = 's', long, default_value = "0:10:201", value_parser = parse_plot_list, allow_hyphen_values = true)]
    speeds: SpeedList,
    /// eig: also draw |Im λ| of the complex pairs (rad/s), dashed (eig4 always shows Im λ)
    #[arg(long)]
    imag: bool,
    /// Clip the eigenvalue axes to LO:HI (1/s, rad/s), or `none` to show every eigenvalue
    #[arg(long, default_value = "-10:10", value_parser = parse_window, allow_hyphen_values = true)]
    window: Window,
    /// A marker at every sample (without it, only where the samples are sparse)
    #[arg(long)]
    markers: bool,
    /// eig: a legend of the symbols below the plot (the curves carry their modes' names)
    #[arg(long)]
    legend: bool,
    /// A subtitle under the title line
    #[arg(long, value_name = "TEXT")]
    subtitle: Option<String>,
    #[command(flatten)]
    common: Common,
}

#[derive(Debug, clap::Args)]
pub struct BikeArgs {
    /// The bike file (TOML, JBini .m or BicycleParameters .txt, recognised by content), or `-` for
    /// standard input
    bike: PathBuf,
    /// A rider file (BicycleParameters' <Rider><Bike>Benchmark.txt), added to the rear frame B (`-`:
    /// standard input, when the bike file is not)
    #[arg(short = 'r', long, value_name = "FILE")]
    rider: Option<PathBuf>,
    #[command(flatten)]
    edits: Edits,
    /// Also draw the xy frame (at the rear contact) and the steer-axis frame uv
    #[arg(long)]
    axes: bool,
    /// How each body's inertia is drawn: JBike6's six-disk dumbbells, or BicycleParameters' inertia
    /// ellipses (semi-axes the radii of gyration of the in-plane principal moments)
    #[arg(long, value_enum, default_value_t = InertiaStyle::Disks)]
    inertia: InertiaStyle,
    #[command(flatten)]
    common: Common,
}

/// `--inertia` of `plot bike`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum InertiaStyle {
    Disks,
    Ellipse,
}

#[derive(Debug, clap::Args)]
pub struct StudyArgs {
    /// The results folder of a finished run (holding designs.arrow), e.g. results/jbike6-batch/
    dir: PathBuf,
    /// Draw the [[plot]]s of this study file instead of those of the run's own study text (its axes
    /// must be the run's)
    #[arg(long)]
    study: Option<PathBuf>,
    /// A TrueType font file for the text [default: the embedded DejaVu Sans]
    #[arg(long)]
    font: Option<PathBuf>,
}

/// An eigenvalue window, or none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window(Option<(f64, f64)>);

fn parse_window(s: &str) -> Result<Window, String> {
    if s.trim() == "none" {
        return Ok(Window(None));
    }
    let parts: Vec<&str> = s.split(':').collect();
    let num = |t: &str| -> Result<f64, String> {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("`{t}` is not a finite number"))
    };
    if parts.len() != 2 {
        return Err(format!("`{s}` is not LO:HI (e.g. -10:10) or `none`"));
    }
    let (lo, hi) = (num(parts[0])?, num(parts[1])?);
    if lo >= hi {
        return Err(format!("LO = {lo} must be below HI = {hi}"));
    }
    Ok(Window(Some((lo, hi))))
}

fn parse_size(s: &str) -> Result<plot::Size, String> {
    s.parse()
        .map_err(|e: whipple::study::look::LookError| e.to_string())
}

fn parse_positive(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("`{s}` is not a positive number")),
    }
}

/// `<bike stem>-<what>.png` in the current folder (`stdin-<what>.png` for a bike from standard input).
fn default_out(bike: &Path, what: &str) -> PathBuf {
    if super::input::is_stdin(bike) {
        return PathBuf::from(format!("stdin-{what}.png"));
    }
    let stem = bike
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "bike".to_string());
    PathBuf::from(format!("{stem}-{what}.png"))
}

/// Loads a bike file for a picture: a bike that breaks a validity rule is still drawn by `plot bike`
/// (that is what the diagram is for), with the violations as warnings.
fn load_for_diagram(path: &Path, rider: Option<&Path>, edits: &Edits) -> Result<Bike> {
    let bike = super::read_bike(path, rider, edits)?;
    match bike.validate() {
        Ok(warnings) => super::print_warnings(&bike, &warnings),
        Err(violations) => {
            super::print_warnings(&bike, &[]);
            for v in violations {
                eprintln!("warning: invalid bike: {v}");
            }
        }
    }
    Ok(bike)
}

pub fn run(cmd: PlotCommand) -> Result<()> {
    match cmd {
        PlotCommand::Eig(args) => eig(args, false),
        PlotCommand::Simulate(args) => simulate(args),
        PlotCommand::Eig4(args) => eig(args, true),
        PlotCommand::Bike(args) => bike(args),
        PlotCommand::Study(args) => study(args),
        PlotCommand::Bode(args) => {
            control_plot(&args.pick, &args.common, "bode", |m, name, o, out| {
                let f = args.frequencies;
                plot::control::bode(m, name, &args.speed, (f.from, f.to, f.count), o, out)
            })
        }
        PlotCommand::RootLocus(args) => {
            control_plot(&args.pick, &args.common, "root-locus", |m, name, o, out| {
                plot::control::root_locus(m, name, &args.speed, o, out)
            })
        }
        PlotCommand::NonlinearCheck(args) => nonlinear_check(args),
        PlotCommand::Poles(args) => {
            control_plot(&args.pick, &args.common, "poles", |m, name, o, out| {
                let s = args.speeds;
                plot::control::poles(m, name, (s.min, s.max, s.count), o, out).map(|(info, _)| info)
            })
        }
    }
}

/// Loads the bike of a control picture, draws it with `draw`, prints the file.
fn control_plot(
    pick: &ControlPick,
    common: &Common,
    what: &str,
    draw: impl FnOnce(
        &Matrices,
        &str,
        &plot::control::ControlOptions,
        &Path,
    ) -> Result<plot::control::ControlInfo, plot::PlotError>,
) -> Result<()> {
    let bike = super::load_bike(&pick.bike, pick.rider.as_deref(), &pick.edits)?;
    let m = Matrices::from_benchmark(&bike.benchmark());
    let opts = plot::control::ControlOptions {
        input: pick.input.input(),
        output: pick.output.output(),
        look: common.look(),
        font: common.font.clone(),
    };
    let out = common
        .out
        .clone()
        .unwrap_or_else(|| default_out(&pick.bike, what));
    drawing(draw(&m, &pick.edits.titled(&bike.name), &opts, &out), &out)?;
    super::out(&format!("{}\n", out.display()))
}

fn eig(args: EigArgs, four: bool) -> Result<()> {
    if four && args.bikes.len() > 1 {
        anyhow::bail!(
            "plot eig4 draws one bike, {} were given (plot eig overlays several)",
            args.bikes.len()
        );
    }
    let mut bikes = Vec::with_capacity(args.bikes.len());
    for path in &args.bikes {
        // The errors of standard input name `<stdin>` already.
        let bike = super::load_bike(path, args.rider.as_deref(), &args.edits);
        let bike = match super::input::is_stdin(path) {
            true => bike?,
            false => bike.with_context(|| format!("bike file {}", path.display()))?,
        };
        bikes.push((
            Matrices::from_benchmark(&bike.benchmark()),
            args.edits.titled(&bike.name),
        ));
    }
    let speeds = SpeedRange::new(args.speeds.min, args.speeds.max, args.speeds.count)?;
    let opts = EigOptions {
        imag: args.imag,
        window: args.window.0,
        look: args.common.look(),
        font: args.common.font.clone(),
        markers: args.markers,
        legend: args.legend,
        subtitle: args.subtitle.clone(),
    };
    let what = if four { "eig4" } else { "eig" };
    let out = args
        .common
        .out
        .clone()
        .unwrap_or_else(|| default_out(&args.bikes[0], what));
    let refs: Vec<(&Matrices, &str)> = bikes.iter().map(|(m, n)| (m, n.as_str())).collect();
    let drawn = if four {
        plot::eig4(refs[0].0, refs[0].1, &speeds, &opts, &out)
    } else if refs.len() == 1 {
        plot::eig(refs[0].0, refs[0].1, &speeds, &opts, &out)
    } else {
        let names: Vec<&str> = refs.iter().map(|r| r.1).collect();
        plot::eig_overlay(&refs, &names.join(" and "), &speeds, &opts, &out)
    };
    let info = drawing(drawn, &out)?;
    if info.hidden > 0 {
        eprintln!(
            "note: {} eigenvalue values lie outside the window and are not drawn (the note under the \
             plot says which; --window none shows them all)",
            info.hidden
        );
    }
    super::out(&format!("{}\n", out.display()))
}

fn nonlinear_check(args: NonlinearArgs) -> Result<()> {
    let bike = super::load_bike(&args.bike, args.rider.as_deref(), &args.edits)?;
    let speeds = SpeedRange::new(args.speeds.min, args.speeds.max, args.speeds.count)?;
    let opts = plot::NonlinearOptions {
        look: args.common.look(),
        font: args.common.font.clone(),
    };
    let out = args
        .common
        .out
        .clone()
        .unwrap_or_else(|| default_out(&args.bike, "nonlinear-check"));
    let title = args.edits.titled(&bike.name);
    let drawn = plot::nonlinear_check(&bike.benchmark(), &title, &speeds, &opts, &out);
    let drawn =
        match drawn {
            Err(e @ plot::PlotError::Nonlinear(_)) => Err(anyhow::Error::new(e)
                .context(format!("bike file {}", super::input::named(&args.bike)))),
            r => drawing(r, &out),
        };
    drawn?;
    super::out(&format!("{}\n", out.display()))
}

#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// The bike file (TOML, JBini .m or BicycleParameters .txt, recognised by content), or `-` for
    /// standard input
    bike: PathBuf,
    /// A rider file (BicycleParameters' <Rider><Bike>Benchmark.txt), added to the rear frame B (`-`:
    /// standard input, when the bike file is not)
    #[arg(short = 'r', long, value_name = "FILE")]
    rider: Option<PathBuf>,
    #[command(flatten)]
    edits: Edits,
    #[command(flatten)]
    sim: super::simulate::SimArgs,
    /// The model drawn: linear, nonlinear, or both overlaid (linear solid, nonlinear dashed)
    #[arg(long, value_enum, default_value_t = PlotModel::Linear)]
    model: PlotModel,
    /// Also draw the lean and steer rates (dashed; in their own colours with --model both)
    #[arg(long)]
    rates: bool,
    #[command(flatten)]
    common: Common,
}

/// The models `plot simulate` draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum PlotModel {
    /// The linear model, exact from the matrix exponential
    Linear,
    /// The nonlinear Whipple bicycle, integrated (a fall is marked)
    Nonlinear,
    /// Both, overlaid: the linear response solid, the nonlinear one dashed
    Both,
}

fn simulate(args: SimulateArgs) -> Result<()> {
    let bike = super::load_bike(&args.bike, args.rider.as_deref(), &args.edits)?;
    let b = bike.benchmark();
    let m = Matrices::from_benchmark(&b);
    let (linear, nonlinear) = match args.model {
        PlotModel::Linear => (true, false),
        PlotModel::Nonlinear => (false, true),
        PlotModel::Both => (true, true),
    };
    args.sim.tolerances(nonlinear)?;
    if nonlinear {
        args.sim.check_nonlinear()?;
    }
    let (sim, response) = args.sim.prepare(&m)?;
    let lin = if linear {
        response.samples()?
    } else {
        Vec::new()
    };
    let run = if nonlinear {
        Some(args.sim.nonlinear(&b, &sim)?.1)
    } else {
        None
    };
    let nl = run.as_ref().map(|r| r.samples()).unwrap_or_default();
    let out = args
        .common
        .out
        .clone()
        .unwrap_or_else(|| default_out(&args.bike, "simulate"));
    let mut sub = super::simulate::describe(&sim);
    match args.model {
        PlotModel::Linear => {}
        PlotModel::Nonlinear => sub.insert_str(0, "nonlinear model,  "),
        PlotModel::Both => sub.insert_str(0, "linear (solid) and nonlinear (dashed) models,  "),
    }
    // The weave of the open loop at this speed, to read the picture against.
    if sim.case() != whipple::control::simulate::Case::A
        && sim.gain.is_none()
        && let Some(w) = whipple::control::weave(&m, sim.speed)
    {
        sub.push_str(&format!(
            ",  weave: period {:.4} s, steer lags lean {:.1}°",
            w.period,
            w.phase_lag.to_degrees()
        ));
    }
    let opts = plot::SimulateOptions {
        rates: args.rates,
        look: args.common.look(),
        font: args.common.font.clone(),
    };
    let mut traces = Vec::new();
    if linear {
        traces.push(plot::Trace {
            samples: &lin,
            nonlinear: false,
        });
    }
    if nonlinear {
        traces.push(plot::Trace {
            samples: &nl,
            nonlinear: true,
        });
    }
    let fall = run.as_ref().and_then(|r| match r.end {
        End::Fell { time, reason } => Some(plot::FallMark {
            time,
            reason: super::nonlinear::fall_short(reason).to_string(),
        }),
        End::Completed => None,
    });
    let title = args.edits.titled(&bike.name);
    drawing(
        plot::simulate(&traces, fall.as_ref(), &title, &sub, &opts, &out),
        &out,
    )?;
    if let Some(note) = run
        .as_ref()
        .and_then(|r| super::nonlinear::fall_note(r, "the nonlinear response drawn"))
    {
        eprintln!("note: {note}");
    }
    super::out(&format!("{}\n", out.display()))
}

fn bike(args: BikeArgs) -> Result<()> {
    let mut bike = load_for_diagram(&args.bike, args.rider.as_deref(), &args.edits)?;
    bike.name = args.edits.titled(&bike.name);
    let opts = DiagramOptions {
        inertia: match args.inertia {
            InertiaStyle::Disks => plot::Inertia::Disks,
            InertiaStyle::Ellipse => plot::Inertia::Ellipse,
        },
        axes: args.axes,
        look: args.common.look(),
        font: args.common.font.clone(),
    };
    let out = args
        .common
        .out
        .clone()
        .unwrap_or_else(|| default_out(&args.bike, "bike"));
    let info = drawing(plot::diagram(&bike, &opts, &out), &out)?;
    for w in &info.warnings {
        eprintln!("warning: {w}");
    }
    super::out(&format!("{}\n", out.display()))
}

fn study(args: StudyArgs) -> Result<()> {
    let files = match &args.study {
        Some(path) => {
            let text = whipple::doc::read_text(path)
                .with_context(|| format!("reading {}", path.display()))?;
            plot::study::plot_study_text(&args.dir, &text, path, args.font.as_deref())
        }
        None => plot::study::plot_study_dir(&args.dir, args.font.as_deref()),
    }
    .with_context(|| format!("plotting {}", args.dir.display()))?;
    if files.is_empty() {
        eprintln!(
            "note: the study has no [[plot]] tables: nothing drawn (add some, or pass --study FILE)"
        );
    }
    let list: String = files.iter().map(|f| format!("{}\n", f.display())).collect();
    super::out(&list)
}

/// Draws the `[[plot]]` pictures of the complete results in `out`, if its study has any.
///
/// Stopped by a signal (`stop`), it returns the message to end with (exit status 130).
pub fn draw_plots_of(
    out: &std::path::Path,
    font: Option<&std::path::Path>,
    quiet: bool,
    stop: &dyn Fn() -> bool,
    drawn: &mut Vec<PathBuf>,
) -> Option<String> {
    // The tables are complete and on disk, so the run has completed whatever happens to the pictures
    // (drawn from the tables, never recomputed): a picture that cannot be drawn is a warning that
    // says how to draw it later, not a failed run.
    match whipple::plot::study::plot_study_dir_until(out, font, stop) {
        Err(e @ whipple::plot::PlotError::Stopped { .. }) => {
            return Some(format!(
                "{}: interrupted: {e}; the tables are complete: draw the pictures with `whipple \
                 plot study {}`",
                out.display(),
                out.display()
            ));
        }
        Ok(written) => {
            if !quiet {
                for path in &written {
                    eprintln!("wrote {}", path.display());
                }
            }
            drawn.extend(written);
        }
        Err(e) => eprintln!(
            "warning: {}: the tables are complete, but the study's plots were not drawn: {e}; \
             draw them with `whipple plot study {}`",
            out.display(),
            out.display()
        ),
    };
    None
}

/// `r`, its error said as `drawing OUT: …` unless the error names `out` itself (`cannot write OUT`).
fn drawing<T>(r: Result<T, plot::PlotError>, out: &Path) -> Result<T> {
    r.map_err(|e| {
        let named = e.to_string().contains(&out.display().to_string());
        let e = anyhow::Error::new(e);
        if named {
            e
        } else {
            e.context(format!("drawing {}", out.display()))
        }
    })
}
