//! The command line: clap commands that call the engine and print its results.
//!
//! Only this module (compiled into the binary, never the library) prints or reads the terminal.

mod analyze;
mod animate;
mod bode;
mod check;
mod control;
mod design;
mod eig;
mod estimate;
mod format;
mod input;
mod manual;
mod nonlinear;
mod plot;
mod progress;
mod shard;
mod signals;
mod simulate;
mod study;
mod summary;

pub use signals::Interrupted;

use anyhow::{Context, Result};
use clap::{CommandFactory, Parser, Subcommand, ValueEnum};
use input::Edits;
use std::path::{Path, PathBuf};
use whipple::bike::{Bike, Warning};

/// whipple: exact self-stability of bicycles, one bike or a whole design space.
#[derive(Debug, Parser)]
#[command(name = "whipple", version = version_text(), about, long_about = None, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The text of `--version` after the name: `0.x.y`, and `(commit <12 digits>[-dirty])` when built
/// from a git checkout.
fn version_text() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| match whipple::output::manifest::GIT_COMMIT {
        Some(commit) => {
            let (hash, dirty) = commit.split_at(commit.len().min(40));
            format!(
                "{} (commit {}{dirty})",
                env!("CARGO_PKG_VERSION"),
                &hash[..hash.len().min(12)]
            )
        }
        None => env!("CARGO_PKG_VERSION").to_string(),
    })
}

#[derive(Debug, Subcommand)]
#[command(rename_all = "kebab-case")]
enum Command {
    /// Matrices, stable speed intervals, weave and capsize speeds, double roots and margins of one bike
    /// (text or JSON on standard output)
    Analyze(analyze::Args),
    /// The eigenvalue table of one bike over a range of speeds (text, CSV, JSON, JBike6's text or
    /// Arrow, on standard output or into --out)
    Eig(eig::Args),
    /// The control view of one bike at a speed: state space, transfer function, poles, zeros, weave
    /// (text or JSON on standard output; --bode: a table in text, CSV, JSON or Arrow)
    Control(control::Args),
    /// The time response at a speed of the linear model (cases A, B, C), exact, or with --model
    /// nonlinear of the nonlinear one (cases B, C) up to any fall, as a table (CSV, JSON or Arrow, on
    /// standard output or into --out)
    Simulate(simulate::Args),
    /// A run of the nonlinear bicycle (the flags of `simulate`) as an animation: a 3-D view of the
    /// four bodies with the contacts' tracks, as an animated GIF or numbered SVG or PNG frames
    Animate(animate::Args),
    /// Write a bike file in another description or format: TOML, JBike6's JBini .m, BicycleParameters
    /// .txt (on standard output or into --out)
    Convert(ConvertArgs),
    /// Run a study: every design of its design space, in parallel, into results/<name>/ (resumable):
    /// the designs and eigenvalue tables in its formats (Arrow, CSV, Parquet), manifest.json, and its
    /// [[plot]] pictures (PNG, SVG or PDF) in plots/
    Run(study::RunArgs),
    /// Check study files and print their design count, axes, first and last designs, the estimated
    /// time and each output file's size (text or JSON); writes nothing
    Check(check::CheckArgs),
    /// Put the shards of a study (`whipple run --shard K/N`) together into one results folder (its
    /// manifest.json, the single tables of the files layout, the [[plot]] pictures)
    Merge(shard::MergeArgs),
    /// Write one design of a finished study run as a bike file (by default in the base bike's
    /// description; on standard output or into --out)
    Design(design::Args),
    /// Pictures (PNG, SVG or PDF by the extension of --out): eigenvalue, control and time-response
    /// plots and the bike diagram of one bike, a study's plots
    #[command(subcommand)]
    Plot(plot::PlotCommand),
    /// Print the shell completion script for bash, zsh, fish, elvish or powershell on standard output
    Completions(manual::CompletionsArgs),
    /// Print the man page (roff) of whipple, or of one command (`whipple man run`, `whipple man plot
    /// eig`), on standard output; --dir writes every page
    Man(manual::ManArgs),
}

/// The sign convention of printed matrices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Convention {
    /// Meijaard et al. (2007): steer right positive, K0 without g
    Benchmark,
    /// JBike6: steer left positive (off-diagonal entries negated), K0 multiplied by g
    Jbike6,
}

#[derive(Debug, clap::Args)]
struct ConvertArgs {
    /// The bike file (TOML, JBini .m or BicycleParameters .txt, recognised by content), or `-` for
    /// standard input
    bike: PathBuf,
    /// A rider file (BicycleParameters' <Rider><Bike>Benchmark.txt), added to the rear frame B (`-`:
    /// standard input, when the bike file is not)
    #[arg(short = 'r', long, value_name = "FILE")]
    rider: Option<PathBuf>,
    #[command(flatten)]
    edits: Edits,
    /// The description or format to write
    #[arg(long, value_enum)]
    to: Target,
    /// Digits of a JBini file: full (shortest round-trip decimals) or jbike6 (eight decimals, as JBike6)
    #[arg(long, value_enum, default_value_t = Digits::Full)]
    precision: Digits,
    /// Write to this file instead of standard output
    #[arg(short = 'o', long)]
    out: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Target {
    /// TOML, the 25 parameters of Meijaard et al. (2007) plus g
    Benchmark,
    /// TOML, JBike6's bodies (a benchmark bike becomes one rear and one front body)
    Jbike6,
    /// A JBike6 JBini*.m file (MATLAB assignments)
    Jbini,
    /// A BicycleParameters <Name>Benchmark.txt file (value+/-uncertainty)
    Bicycleparameters,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Digits {
    /// Shortest round-trip decimals: reading the file back gives bit-identical parameters
    Full,
    /// Eight decimals, as JBike6 writes JBini files (JBini only)
    Jbike6,
}

/// Runs the command line; an error means bad input or a failed write (exit status 2).
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Analyze(args) => analyze::run(args),
        Command::Eig(args) => eig::run(args),
        Command::Control(args) => control::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Animate(args) => animate::run(args),
        Command::Convert(args) => convert(args),
        Command::Design(args) => design::run(args),
        Command::Run(args) => study::run(args),
        Command::Check(args) => check::check(args),
        Command::Merge(args) => shard::merge(args),
        Command::Plot(cmd) => plot::run(cmd),
        Command::Completions(args) => manual::completions(Cli::command(), args),
        Command::Man(args) => manual::man(Cli::command(), args),
    }
}

/// Prints a bike's file notes and the warnings of its validation on stderr (`warning: file:line: …`
/// where the warning is about one parameter of the file).
pub fn print_warnings(bike: &Bike, warnings: &[Warning]) {
    for n in bike.file_notes() {
        eprintln!("{}: {n}", n.severity.word());
    }
    for w in warnings {
        let param = w.param();
        match param.and_then(|p| bike.location_of(p)) {
            Some(loc) => eprintln!("warning: {loc}: {w}"),
            None if bike.rider().is_some() && param.is_some_and(|p| p.starts_with("IB")) => {
                eprintln!("warning: the rear frame B with the rider: {w}")
            }
            None => eprintln!("warning: {w}"),
        }
    }
}

/// Loads a bike file (standard input for `-`) and, with `rider`, adds the rider of that file to its
/// rear frame B; then sets the parameters of `edits` (`--set`).
pub fn read_bike(path: &Path, rider: Option<&Path>, edits: &Edits) -> Result<Bike> {
    Ok(read_parts(path, rider, edits)?.1)
}

/// The bike of [`read_bike`] without its rider (`--set` applied), and with it.
fn read_parts(path: &Path, rider: Option<&Path>, edits: &Edits) -> Result<(Bike, Bike)> {
    if rider.is_some_and(input::is_stdin) && input::is_stdin(path) {
        anyhow::bail!(
            "the bike file and the rider file cannot both come from standard input (`-`): give \
             one of them as a path"
        );
    }
    let mut alone = input::bike(path)?;
    let mut bike = match rider {
        Some(r) => alone.with_rider(&input::rider(r)?),
        None => alone.clone(),
    };
    edits.apply(&mut alone)?;
    edits.apply(&mut bike)?;
    Ok((alone, bike))
}

/// Loads and validates a bike file (with its rider, if any, and `--set`), printing its warnings on
/// stderr.
pub fn load_bike(path: &Path, rider: Option<&Path>, edits: &Edits) -> Result<Bike> {
    let (alone, bike) = read_parts(path, rider, edits)?;
    match bike.validate() {
        Ok(warnings) => {
            print_warnings(&bike, &warnings);
            Ok(bike)
        }
        Err(violations) => {
            // A value of the rear frame B that only the rider made bad (a rider of 1e308 kg) is the
            // rider file's, not the bike file's: the bike's own B was valid when it loaded.
            let alone: Vec<String> = match rider {
                Some(_) => alone
                    .validate()
                    .err()
                    .unwrap_or_default()
                    .into_iter()
                    .map(|v| v.param)
                    .collect(),
                None => Vec::new(),
            };
            let of_b = |p: &str| {
                !alone.iter().any(|a| a == p)
                    && ["mB", "xB", "zB", "IBxx", "IBxz", "IByy", "IBzz"]
                        .iter()
                        .any(|b| p.split(", ").any(|q| q == *b))
            };
            let shown = |p: &Path| match input::is_stdin(p) {
                true => input::STDIN.to_string(),
                false => p.display().to_string(),
            };
            let lines: Vec<String> = violations
                .iter()
                .map(|v| match (rider, bike.rider()) {
                    (Some(r), Some(_)) if of_b(&v.param) => {
                        let mut v = v.clone();
                        v.location = None;
                        format!(
                            "{}: the rear frame B with this rider added (to {}): {v}",
                            shown(r),
                            shown(path)
                        )
                    }
                    _ if edits.changes(&v.param) => format!("{v} (as --set made it)"),
                    _ => v.to_string(),
                })
                .collect();
            anyhow::bail!("{}", lines.join("\n"))
        }
    }
}

fn convert(args: ConvertArgs) -> Result<()> {
    let bike = load_bike(&args.bike, args.rider.as_deref(), &args.edits)?;
    write_bike(&bike, args.to, args.precision, args.out.as_deref())
}

/// Writes `bike` as a file of `to` (with `precision` for JBini) to `out`, or to standard output
/// without; a warning names the uncertainties the format cannot hold.
fn write_bike(bike: &Bike, to: Target, precision: Digits, out: Option<&Path>) -> Result<()> {
    use whipple::bike::{OutputFormat, Precision};
    let format = match to {
        Target::Benchmark => OutputFormat::Benchmark,
        Target::Jbike6 => OutputFormat::Jbike6,
        Target::Jbini => OutputFormat::Jbini,
        Target::Bicycleparameters => OutputFormat::BicycleParameters,
    };
    let precision = match (precision, format) {
        (Digits::Full, _) => Precision::Full,
        (Digits::Jbike6, OutputFormat::Jbini) => Precision::Jbike6,
        (Digits::Jbike6, _) => anyhow::bail!("`--precision jbike6` applies only to `--to jbini`"),
    };
    let exported = bike.export(format, precision);
    if !exported.dropped.is_empty() {
        eprintln!(
            "warning: the uncertainties of {} have no exact counterpart in the {} description and are not written",
            exported
                .dropped
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", "),
            match format {
                OutputFormat::Benchmark | OutputFormat::BicycleParameters => "benchmark",
                OutputFormat::Jbike6 | OutputFormat::Jbini => "jbike6",
            }
        );
    }
    let text = exported.text;
    match out {
        Some(path) => whipple::output::staged::write_whole(path, text.as_bytes())
            .with_context(|| format!("cannot write {}", path.display())),
        None => self::out(&text),
    }
}

/// Runs `f` with the path to write the file `out` through, a temporary name beside it
/// ([`whipple::output::staged::Staged`]), and renames it over `out` once `f` succeeds: a kill, a full
/// disk or an error leaves the old file (or none), never part of a new one. An error's message names
/// `out`, not the temporary name.
pub fn staged<T>(out: Option<&Path>, f: impl FnOnce(Option<&Path>) -> Result<T>) -> Result<T> {
    let Some(out) = out else {
        return f(None);
    };
    let s = whipple::output::staged::Staged::new(out);
    if s.is_direct() {
        return f(Some(out));
    }
    let temp = s.path().display().to_string();
    let r = f(Some(s.path()))
        .map_err(|e| anyhow::anyhow!(message(&e).replace(&temp, &out.display().to_string())))?;
    s.commit()
        .with_context(|| format!("cannot write {}", out.display()))?;
    Ok(r)
}

/// An error as the one line `main` prints: its message and its causes, each once
/// ([`whipple::doc::join_causes`]).
pub fn message(err: &anyhow::Error) -> String {
    whipple::doc::join_causes(err.chain().map(ToString::to_string))
}

/// Writes `text` to standard output, locked, and flushes it: the one way the commands print their
/// results. An error keeps its `std::io::Error` (`main` ends quietly on a broken pipe and reports any
/// other, a full disk say, as `error: cannot write to standard output: …`).
pub fn out(text: &str) -> Result<()> {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
        .context("cannot write to standard output")
}

/// Whether an error is a closed pipe (the reader went away: `whipple … | head -1`), which ends a
/// command quietly, as grep and ripgrep do.
pub fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|e| {
        e.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
