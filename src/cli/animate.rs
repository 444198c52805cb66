//! `whipple animate`: a run of the nonlinear bicycle (the flags of `simulate`) drawn as an animated
//! GIF or numbered SVG or PNG frames ([`whipple::plot::animate`]).

use anyhow::{Context, Result, anyhow};
use std::path::PathBuf;
use whipple::linear::Matrices;
use whipple::nonlinear::Whipple;
use whipple::nonlinear::simulate::{End, Tolerances, simulate};
use whipple::plot::animate::{self, AnimateOptions, MAX_FRAMES, MIN_DELAY_CS, Target};
use whipple::plot::{self, Look, Title};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The bike file (TOML, JBini .m or BicycleParameters .txt, recognised by content), or `-` for
    /// standard input
    bike: PathBuf,
    /// A rider file (BicycleParameters' <Rider><Bike>Benchmark.txt), added to the rear frame B (`-`:
    /// standard input, when the bike file is not)
    #[arg(short = 'r', long, value_name = "FILE")]
    rider: Option<PathBuf>,
    #[command(flatten)]
    edits: super::input::Edits,
    #[command(flatten)]
    sim: super::simulate::SimArgs,
    /// The animation: NAME.gif (an animated GIF, looping), NAME.svg or NAME.png (numbered frames
    /// beside it: NAME-0001.svg, …), or DIR/ (frame-0001.svg, … in that folder, made if missing);
    /// files of those names are replaced
    #[arg(short = 'o', long, value_name = "PATH")]
    out: PathBuf,
    /// The animation's speed against real time: 1 is real time, 0.5 slow motion, 2 twice as fast
    /// (frames closer than 2 cs of playback are skipped)
    #[arg(long, value_name = "FACTOR", default_value_t = 1.0, value_parser = parse_playback)]
    playback: f64,
    /// Frame size: WIDTHxHEIGHT in pixels (a bare 800x600) or with a unit at 96 dpi [default:
    /// 800x600]
    #[arg(long, value_name = "SIZE", value_parser = parse_size)]
    size: Option<plot::Size>,
    /// A TrueType font file for the text [default: the embedded DejaVu Sans]
    #[arg(long)]
    font: Option<PathBuf>,
    /// The title line, instead of the bike's name (the subtitle stays)
    #[arg(long, value_name = "TEXT", conflicts_with = "no_title")]
    title: Option<String>,
    /// No title and no subtitle
    #[arg(long)]
    no_title: bool,
}

fn parse_playback(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 && x <= 1e3 => Ok(x),
        Ok(_) => Err(format!(
            "the playback speed `{s}` must be greater than 0 and at most 1000 (1 is real time)"
        )),
        Err(_) => Err(format!("the playback speed `{s}` is not a number")),
    }
}

fn parse_size(s: &str) -> Result<plot::Size, String> {
    s.parse::<plot::Size>().map_err(|e| e.to_string())
}

pub fn run(args: Args) -> Result<()> {
    // The path's form first: a wrong one is refused before anything is computed.
    Target::from_path(&args.out)?;
    let frames = (args.sim.duration
        / args
            .sim
            .step
            .max(0.01 * f64::from(MIN_DELAY_CS) * args.playback))
    .floor()
        + 1.0;
    if frames > MAX_FRAMES as f64 + 1.0 {
        anyhow::bail!(
            "--duration {} at --step {} and --playback {} gives about {frames} frames: at most \
             {MAX_FRAMES} (give a larger --step or --playback, or a shorter --duration)",
            args.sim.duration,
            args.sim.step,
            args.playback
        );
    }
    let bike = super::load_bike(&args.bike, args.rider.as_deref(), &args.edits)?;
    let benchmark = bike.benchmark();
    let (sim, _) = args.sim.prepare(&Matrices::from_benchmark(&benchmark))?;
    let model = Whipple::new(&benchmark);
    let run = simulate(&model, &sim, Tolerances::FINE).map_err(|e| {
        anyhow!(
            "--speed {} --duration {} --step {}: {e}",
            sim.speed,
            sim.duration,
            sim.step
        )
    })?;
    let sub = format!("{},  the nonlinear model", super::simulate::describe(&sim));
    let look = Look {
        size: args.size,
        title: match (&args.title, args.no_title) {
            (_, true) => Title::None,
            (Some(t), false) => Title::Text(t.clone()),
            (None, false) => Title::Default,
        },
        ..Look::default()
    };
    let opts = AnimateOptions {
        playback: args.playback,
        look,
        font: args.font.clone(),
    };
    let title = args.edits.titled(&bike.name);
    let done = animate::animate(&model, &run, &title, &sub, &opts, &args.out)
        .with_context(|| format!("animating into {}", args.out.display()))?;
    if let End::Fell { time, reason } = run.end {
        eprintln!("note: the bicycle fell at t = {time} s: {reason} (the last frame shows it)");
    }
    let list: String = done
        .files
        .iter()
        .map(|f| format!("{}\n", f.display()))
        .collect();
    super::out(&list)
}
