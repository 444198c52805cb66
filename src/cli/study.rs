//! `whipple run` (a study into its results folder, resumable) and `whipple check` (validate studies,
//! print what a run would do, run nothing).

use super::format::full;
use super::progress;
use super::signals::{Interrupted, catch_signals, stop_asked};
use super::summary::{Format, json as json_text, run_json};
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use whipple::run::{self, Options, Prepared};
use whipple::study::{DEFAULT_MAX_DESIGNS, Limits, Study};

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The study file (TOML), or `-` for standard input (its `bike` and `rider` paths are then
    /// relative to the current folder; the results folder is as for a file, results/<name>)
    study: PathBuf,
    /// The results folder [default: results/<study name>]
    #[arg(short = 'o', long)]
    out: Option<PathBuf>,
    /// Worker threads [default: SLURM_CPUS_PER_TASK when set, else all cores]
    #[arg(short = 'j', long, value_parser = clap::value_parser!(u64).range(1..=4096))]
    threads: Option<u64>,
    /// Refuse studies with more designs than this
    #[arg(long, default_value_t = DEFAULT_MAX_DESIGNS)]
    max_designs: u64,
    /// No progress bar and no summary (errors are still printed)
    #[arg(short = 'q', long)]
    quiet: bool,
    /// When stderr is not a terminal: a progress line every this many seconds (fractions allowed)
    #[arg(long, value_name = "SECONDS", default_value = "60", allow_negative_numbers = true,
          value_parser = progress::parse_period)]
    progress_every: std::time::Duration,
    /// Remove earlier results in the folder (of this or any study, complete or interrupted) first;
    /// with --shard, only that shard's own files
    #[arg(long)]
    fresh: bool,
    /// The TTF font for the study's [[plot]] pictures [default: the embedded DejaVu Sans]
    #[arg(long)]
    font: Option<PathBuf>,
    /// Compute nothing: read every table of the complete results and check its length and SHA-256
    /// against manifest.json
    #[arg(long, conflicts_with = "fresh")]
    verify: bool,
    /// Start even when the estimated size of the tables exceeds the free space of the disk
    #[arg(long)]
    no_space_check: bool,
    /// Compute one shard of the study, in the dataset layout: K/N (shard K of N, 0 ≤ K < N), or
    /// `auto` (from SLURM_ARRAY_TASK_ID, or JOB_COMPLETION_INDEX with --shard-count); put the
    /// shards together with `whipple merge`
    #[arg(long, value_name = "K/N|auto", conflicts_with = "verify")]
    shard: Option<String>,
    /// The number of shards for `--shard auto` (then the array index is the shard itself)
    #[arg(long, value_name = "N", requires = "shard", value_parser = clap::value_parser!(u64).range(1..))]
    shard_count: Option<u64>,
    /// A pilot: compute only N designs evenly spread over the study (design j is the study's
    /// ⌊j·D/N⌋), into results/<name>-pilot-<N> unless --out
    #[arg(long, value_name = "N", conflicts_with = "shard", value_parser = clap::value_parser!(u64).range(1..))]
    limit: Option<u64>,
    /// What to print at the end: text (the summary on standard error), or one JSON object on
    /// standard output: folder, outcome (computed, up_to_date, moved_into_place), kind (complete,
    /// shard, pilot), designs, designs_computed, ok, invalid, failed, excluded, wall_seconds,
    /// designs_per_second, threads, command_seconds, files (path, bytes), plots; the messages on
    /// standard error stay
    #[arg(short = 'f', long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

pub fn run(args: RunArgs) -> Result<()> {
    let started = std::time::Instant::now();
    catch_signals();
    let study = super::input::study(
        &args.study,
        Limits {
            max_designs: args.max_designs,
        },
    )?;
    print_notes(&study);
    let shard = match &args.shard {
        Some(text) => Some(super::shard::shard(
            text,
            args.shard_count,
            &super::shard::env_var,
        )?),
        None => None,
    };
    let study = match args.limit {
        Some(n) => study.pilot(n),
        None => study,
    };
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("results").join(match args.limit {
            Some(n) => format!("{}-pilot-{n}", study.name),
            None => study.name.clone(),
        })
    });
    let threads = match args.threads {
        Some(n) => n as usize,
        None => super::shard::default_threads(&super::shard::env_var),
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if threads > 2 * cores && !args.quiet {
        eprintln!(
            "note: {threads} worker threads on {cores} cores: more threads than cores only share \
             them (and each holds a chunk's rows); leave --threads out to use every core"
        );
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the worker threads")?;
    results_folder(&out)?;
    let json = args.format == Format::Json;
    let summary =
        |outcome, m: &whipple::output::manifest::Manifest, computed, plots: &[PathBuf]| {
            super::out(&json_text(&run_json(
                &out, outcome, m, computed, plots, started,
            )))
        };
    if args.verify && json {
        anyhow::bail!(
            "--format json is for what a run computes; --verify prints one line per table (ok or \
             damaged) and exits 2 on damage"
        );
    }
    if args.verify {
        return verify(&study, &out);
    }
    if !args.no_space_check {
        run::check_space(&study, &out, args.fresh, shard)?;
    }
    let opts = Options {
        fresh: args.fresh,
        fault: test_fault(),
        shard,
    };
    let mut plan = match run::prepare(&study, &out, opts)? {
        Prepared::UpToDate(m) if m.shard.is_some() => {
            if !args.quiet {
                eprintln!(
                    "{}: up to date: this shard is finished ({} designs, {}); use --fresh to \
                     compute it again",
                    out.display(),
                    m.designs,
                    shard.map(|s| s.manifest_file()).unwrap_or_default()
                );
            }
            return if json {
                summary("up_to_date", &m, 0, &[])
            } else {
                Ok(())
            };
        }
        Prepared::UpToDate(m) => {
            if !args.quiet {
                eprintln!(
                    "{}: up to date: the complete results of this study ({} designs) are there; \
                     use --fresh to compute them again",
                    out.display(),
                    m.designs
                );
            }
            return if json {
                summary("up_to_date", &m, 0, &[])
            } else {
                Ok(())
            };
        }
        Prepared::Completed(m) => {
            if !args.quiet {
                eprintln!(
                    "{}: the interrupted run there had computed every design ({}); its tables are \
                     moved into place, nothing was computed again",
                    out.display(),
                    m.designs
                );
            }
            let plots = draw_plots(&study, &out, &args)?;
            return if json {
                summary("moved_into_place", &m, 0, &plots)
            } else {
                Ok(())
            };
        }
        Prepared::Ready(plan) => plan,
    };
    if let Some(why) = &plan.restarted {
        eprintln!(
            "{}: the interrupted run there cannot be resumed ({why}); computing it again from the start",
            out.display()
        );
    }
    if !args.quiet && plan.resumed_chunks > 0 {
        eprintln!(
            "{}: resuming: {} of {} chunks ({} of {} designs) already complete",
            out.display(),
            plan.resumed_chunks,
            plan.chunks_in_all(),
            plan.resumed_designs,
            plan.designs_in_all()
        );
    }
    plan.invoked(super::shard::invocation());
    let computed = plan.designs_in_all() - plan.resumed_designs;
    quiet_panics();
    let bar = progress::Progress::start(
        plan.designs_in_all(),
        plan.resumed_designs,
        args.quiet,
        args.progress_every,
    );
    let result = pool.install(|| plan.execute_until(&|n| bar.inc(n), &stop_asked));
    bar.finish();
    let m = match result {
        Err(e @ (run::RunError::Stopped { .. } | run::RunError::StoppedFinishing { .. })) => {
            return Err(Interrupted::new(format!("{}: interrupted: {e}", out.display())).into());
        }
        r => r?,
    };
    let plots = if shard.is_none() && args.limit.is_none() {
        draw_plots(&study, &out, &args)?
    } else {
        Vec::new()
    };
    if let Some(s) = shard {
        let parts = run::part_count(&study);
        if s.count > parts {
            let none = match s.count - parts {
                1 => format!("shard {parts} has"),
                _ => format!("shards {parts} to {} have", s.count - 1),
            };
            eprintln!(
                "note: the study has {parts} part{}, fewer than the {} shards: {none} none; use at \
                 most {parts}, or a smaller `[output] part_designs`",
                if parts == 1 { "" } else { "s" },
                s.count
            );
        } else if !parts.is_multiple_of(s.count) && s.index == 0 && !args.quiet {
            eprintln!(
                "note: {parts} parts over {} shards: some shards have one part more than others; a \
                 shard count that divides {parts} evens them",
                s.count
            );
        }
    }
    if !args.quiet {
        let what = match (&m.shard, &m.pilot) {
            (Some(s), _) => format!(
                "shard {}/{} ({} parts; put the shards together with `whipple merge`)",
                s.index,
                s.count,
                s.parts.len()
            ),
            (None, Some(p)) => format!("pilot of {} of the study's {} designs", p.designs, p.of),
            (None, None) => "complete".to_string(),
        };
        eprintln!(
            "{}: {what}: {} designs ({} ok, {} invalid, {} failed{}) in {:.3} s, {:.0} designs/s on {} threads",
            out.display(),
            m.designs,
            m.status.ok,
            m.status.invalid,
            m.status.failed,
            match m.status.excluded {
                0 => String::new(),
                n => format!(", {n} excluded by the constraints"),
            },
            m.wall_seconds,
            m.designs_per_second,
            m.threads
        );
        eprint!("{}", best_designs(&study, &m));
    }
    if json {
        summary("computed", &m, computed, &plots)?;
    }
    Ok(())
}

/// The best few designs of each search, for the end of `whipple run`.
fn best_designs(study: &Study, m: &whipple::output::manifest::Manifest) -> String {
    let mut s = String::new();
    for (spec, found) in study.searches.iter().zip(&m.searches) {
        if found.starts == 0 {
            let _ = writeln!(
                s,
                "search: {}: no design to start from (none of the best is ok with a value of `{}` \
                 and max_stability <= -{} 1/s)",
                found.objective,
                spec.objective,
                super::format::full(spec.min_stability)
            );
            continue;
        }
        let fewer = if found.starts < spec.starts {
            format!(
                " (of the {} asked: only so many of the best have a value and the margin)",
                spec.starts
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            "search: {} from {} starts{fewer}: {} distinct optima (search.csv has every step)",
            found.objective,
            found.starts,
            found.best.len()
        );
        for b in found.best.iter().take(3) {
            let values: Vec<String> = study
                .params()
                .zip(&b.values)
                .map(|(p, x)| format!("{} = {}", p.name, full(*x)))
                .collect();
            let _ = writeln!(
                s,
                "  {}. {} = {}  {}  ({})",
                b.rank,
                spec.objective,
                full(b.objective),
                values.join(", "),
                b.file
            );
        }
    }
    s
}

/// `run --verify`: one line per table on standard output, an error if one is damaged.
fn verify(study: &Study, out: &std::path::Path) -> Result<()> {
    let checks = run::verify(study, out)?;
    let mut text = String::new();
    let mut damaged = Vec::new();
    for c in &checks {
        match &c.damage {
            None => {
                let _ = writeln!(
                    text,
                    "{}: ok ({} bytes, SHA-256 as recorded)",
                    c.path, c.bytes
                );
            }
            Some(d) => {
                let _ = writeln!(text, "{}: damaged: {d}", c.path);
                damaged.push(c.path.as_str());
            }
        }
    }
    super::out(&text)?;
    if damaged.is_empty() {
        return Ok(());
    }
    anyhow::bail!(
        "{}: {} damaged (not what manifest.json records); nothing was removed: run again with \
         --fresh to compute the results again, or restore the damaged tables from a copy",
        out.display(),
        damaged.join(", ")
    )
}

/// The write step at which the tests of interruptions abort a run (`WHIPPLE_TEST_ABORT_AT_STEP`, see
/// `run::Fault`); never set by a user, and read only by a build with debug assertions (the one
/// `cargo test` runs): a release binary ignores it.
fn test_fault() -> Option<run::Fault> {
    if !cfg!(debug_assertions) {
        return None;
    }
    let step = std::env::var("WHIPPLE_TEST_ABORT_AT_STEP").ok()?;
    Some(run::Fault {
        step: step.parse().ok()?,
        abort: true,
    })
}

/// Draws the study's `[[plot]]` pictures from its complete tables; the files drawn.
fn draw_plots(study: &Study, out: &std::path::Path, args: &RunArgs) -> Result<Vec<PathBuf>> {
    let mut drawn = Vec::new();
    if !study.plots.is_empty()
        && let Some(message) = super::plot::draw_plots_of(
            out,
            args.font.as_deref(),
            args.quiet,
            &stop_asked,
            &mut drawn,
        )
    {
        return Err(Interrupted::new(message).into());
    }
    Ok(drawn)
}

/// Refuses a results folder `out` that is a file, or lies under one (rather than "File exists").
fn results_folder(out: &std::path::Path) -> Result<()> {
    let existing = out
        .ancestors()
        .find(|a| !a.as_os_str().is_empty() && a.exists());
    match existing {
        Some(a) if !a.is_dir() => {
            let what = if a == out {
                String::new()
            } else {
                format!(" (for the results folder {})", out.display())
            };
            anyhow::bail!(
                "{}: the output of `run` (--out) must be a folder, and this is a file{what}",
                a.display()
            )
        }
        _ => Ok(()),
    }
}

/// Shows the first panic of a design (a bug: the design becomes a `failed` row) and hides the others.
fn quiet_panics() {
    let default = std::panic::take_hook();
    let seen = AtomicBool::new(false);
    std::panic::set_hook(Box::new(move |info| {
        if !seen.swap(true, Ordering::Relaxed) {
            default(info);
            eprintln!("(the design is a row with status `failed`; further panics are not shown)");
        }
    }));
}

/// The notes of the readers of the study's bike and rider files, on stderr.
pub(super) fn print_notes(study: &Study) {
    for n in study.base.file_notes() {
        eprintln!("{}: {n}", n.severity.word());
    }
}
