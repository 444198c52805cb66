//! `whipple run` (a study into its results folder, resumable) and `whipple check` (validate studies,
//! print what a run would do, run nothing).

use super::format::full;
use super::progress;
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use whipple::linear::Matrices;
use whipple::output::Format;
use whipple::run::{self, Options, Prepared};
use whipple::study::{DEFAULT_MAX_DESIGNS, Limits, Study, StudyError};

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The study file (TOML)
    study: PathBuf,
    /// The results folder [default: results/<study name>]
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads [default: all cores]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=4096))]
    threads: Option<u64>,
    /// Refuse studies with more designs than this
    #[arg(long, default_value_t = DEFAULT_MAX_DESIGNS)]
    max_designs: u64,
    /// No progress bar and no summary (errors are still printed)
    #[arg(long)]
    quiet: bool,
    /// When stderr is not a terminal: a progress line every this many seconds (fractions allowed)
    #[arg(long, value_name = "SECONDS", default_value = "60", allow_negative_numbers = true,
          value_parser = progress::parse_period)]
    progress_every: std::time::Duration,
    /// Remove earlier results in the folder (of this or any study, complete or interrupted) first
    #[arg(long)]
    fresh: bool,
    /// The TTF font for the study's [[plot]] pictures [default: a system font such as DejaVu Sans]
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
}

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The study files (TOML)
    #[arg(required = true)]
    studies: Vec<PathBuf>,
    /// Refuse studies with more designs than this
    #[arg(long, default_value_t = DEFAULT_MAX_DESIGNS)]
    max_designs: u64,
    /// The results folder whose disk's free space is shown [default: results/<study name>]
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(args: RunArgs) -> Result<()> {
    catch_signals();
    let study = Study::load(
        &args.study,
        Limits {
            max_designs: args.max_designs,
        },
    )
    .map_err(last_line)?;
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
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the worker threads")?;
    results_folder(&out)?;
    if args.verify {
        return verify(&study, &out);
    }
    if !args.no_space_check {
        run::check_space(&study, &out, args.fresh)?;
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
            return Ok(());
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
            return Ok(());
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
            return draw_plots(&study, &out, &args);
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
    quiet_panics();
    let bar = progress::Progress::start(
        plan.designs_in_all(),
        plan.resumed_designs,
        args.quiet,
        args.progress_every,
    );
    let result =
        pool.install(|| plan.execute_until(&|n| bar.inc(n), &|| STOP.load(Ordering::Relaxed)));
    bar.finish();
    let m = match result {
        Err(e @ run::RunError::Stopped { .. }) => {
            return Err(Interrupted(format!("{}: interrupted: {e}", out.display())).into());
        }
        r => r?,
    };
    if shard.is_none() && args.limit.is_none() {
        draw_plots(&study, &out, &args)?;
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
    Ok(())
}

/// The best few designs of each search, for the end of `whipple run`.
fn best_designs(study: &Study, m: &whipple::output::manifest::Manifest) -> String {
    let mut s = String::new();
    for (spec, found) in study.searches.iter().zip(&m.searches) {
        if found.starts == 0 {
            let _ = writeln!(
                s,
                "search: {}: no design to start from (none is ok with a value of `{}`)",
                found.objective, spec.objective
            );
            continue;
        }
        let fewer = if found.starts < spec.starts {
            format!(
                " (of the {} asked: only so many designs have a value)",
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

/// Set by the first SIGINT, SIGTERM or SIGHUP: the run stops once the chunk being written is safe.
static STOP: AtomicBool = AtomicBool::new(false);

/// Ctrl-C (and SIGTERM, SIGHUP) ask the run to stop after the current chunk; a second one ends it at
/// once (the run resumes after a kill all the same).
fn catch_signals() {
    // Without a handler (it cannot be set), a signal kills the run, which resumes as well.
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::Relaxed) {
            std::process::exit(130);
        }
    });
}

/// A run stopped by a signal, its chunks kept: exit status 130, the message without `error:`.
#[derive(Debug)]
pub struct Interrupted(String);

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Interrupted {}

/// The write step at which the tests of interruptions abort a run (`WHIPPLE_TEST_ABORT_AT_STEP`, see
/// `run::Fault`); never set by a user.
fn test_fault() -> Option<run::Fault> {
    let step = std::env::var("WHIPPLE_TEST_ABORT_AT_STEP").ok()?;
    Some(run::Fault {
        step: step.parse().ok()?,
        abort: true,
    })
}

/// Draws the study's `[[plot]]` pictures from its complete tables.
fn draw_plots(study: &Study, out: &std::path::Path, args: &RunArgs) -> Result<()> {
    if !study.plots.is_empty() {
        super::plot::draw_plots_of(out, args.font.as_deref(), args.quiet);
    }
    Ok(())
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

pub fn check(args: CheckArgs) -> Result<()> {
    let mut failed = 0;
    for path in &args.studies {
        match Study::load(
            path,
            Limits {
                max_designs: args.max_designs,
            },
        ) {
            Ok(study) => {
                print_notes(&study);
                super::out(&describe(&study))?;
                super::out(&super::estimate::estimates(&study, args.out.as_deref())?)?;
            }
            // One study: its last line is the command's error.
            Err(e) if args.studies.len() == 1 => return Err(last_line(e)),
            Err(e) => {
                let last = last_line(e);
                eprintln!(
                    "error: {}",
                    whipple::doc::visible_controls(&last.to_string(), true)
                );
                failed += 1;
            }
        }
    }
    match failed {
        0 => Ok(()),
        n => Err(anyhow::anyhow!(
            "{n} of {} studies have errors",
            args.studies.len()
        )),
    }
}

/// Prints the errors of a study file, each on its own `error:` line, but the last line: the error
/// itself when there is one, else the line that counts them, which is returned (`main` prints it).
fn last_line(e: StudyError) -> anyhow::Error {
    match e.count_line() {
        None => anyhow::anyhow!("{e}"),
        Some(count) => {
            // Control characters of the file (in a quoted expression) are shown, not sent raw.
            for e in e.errors() {
                eprintln!(
                    "error: {}",
                    whipple::doc::visible_controls(&e.to_string(), true)
                );
            }
            anyhow::anyhow!(count)
        }
    }
}

/// The notes of the readers of the study's bike and rider files, on stderr.
fn print_notes(study: &Study) {
    for n in study.base.file_notes() {
        eprintln!("{}: {n}", n.severity.word());
    }
}

/// What `check` prints for a valid study.
fn describe(study: &Study) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{}: ok", study.path.display());
    let _ = writeln!(s, "  name        {}", super::format::shown(&study.name));
    if let Some(d) = &study.description {
        let d = whipple::doc::visible_controls(d, true);
        let _ = writeln!(s, "  description {d}");
    }
    let _ = writeln!(
        s,
        "  bike        {} ({}, \"{}\")",
        study.bike_path.display(),
        study.base.format(),
        super::format::shown(&study.base.name)
    );
    if let Some(r) = &study.rider {
        let _ = writeln!(s, "  rider       {}", r.path.display());
    }
    if !study.set.is_empty() {
        let set: Vec<String> = study
            .set
            .iter()
            .map(|(n, x)| format!("{n} = {}", full(*x)))
            .collect();
        let _ = writeln!(s, "  set         {}", set.join(", "));
    }
    let width = study.params().map(|p| p.name.len()).max().unwrap_or(0);
    if let Some(sample) = &study.sample {
        let _ = writeln!(
            s,
            "  sample      {} points, {}, seed {} (slower than the grid)",
            sample.count(),
            sample.sampler.method().name(),
            sample.sampler.seed()
        );
        for a in &sample.axes {
            for (j, p) in a.params.iter().enumerate() {
                let unit = if p.unit.is_empty() {
                    String::new()
                } else {
                    format!("[{}]", p.unit)
                };
                let (lo, hi) = a.dist.bounds(j);
                let _ = writeln!(
                    s,
                    "    {:<width$} {:<9} {:<10} {} … {}",
                    p.name,
                    unit,
                    a.dist.kind(),
                    full(lo),
                    full(hi),
                );
            }
        }
    }
    if study.axes.is_empty() && study.sample.is_some() {
        let _ = writeln!(s, "  axes        none: the sample alone");
    } else {
        let _ = writeln!(
            s,
            "  axes        {} (the last varies fastest)",
            study.axes.len()
        );
    }
    for a in &study.axes {
        for (j, p) in a.params.iter().enumerate() {
            let unit = if p.unit.is_empty() {
                String::new()
            } else {
                format!("[{}]", p.unit)
            };
            let _ = writeln!(
                s,
                "    {:<width$} {:<9} {:<8} {:>8} values  {} … {}",
                p.name,
                unit,
                a.grid.kind(),
                a.len(),
                full(a.grid.value(j, 0)),
                full(a.grid.value(j, a.len() - 1)),
            );
        }
    }
    let n = study.designs();
    let counts = study.sample.iter().map(|s| s.count());
    let counts: Vec<u64> = counts.chain(study.axes.iter().map(|a| a.len())).collect();
    let product = if counts.len() > 1 {
        let f: Vec<String> = counts.iter().map(u64::to_string).collect();
        format!("{} = {n}", f.join(" × "))
    } else {
        n.to_string()
    };
    let _ = writeln!(s, "  designs     {product}");
    for (label, i) in [("first", 0), ("last", n - 1)] {
        let values: Vec<String> = study
            .params()
            .zip(study.values(i))
            .map(|(p, x)| format!("{} = {}", p.name, full(x)))
            .collect();
        let bike = study.design(i);
        let m = Matrices::from_benchmark(&bike.benchmark());
        let mut slots = Vec::new();
        whipple::study::slots_into(&study.values(i), &bike.benchmark(), &mut slots);
        let broken = study.constraints.iter().find(|c| !c.compiled.holds(&slots));
        let validity = if let Some(c) = broken {
            format!("excluded: the constraint `{}` does not hold", c.text)
        } else if bike.is_valid_with(&m) {
            "valid".to_string()
        } else {
            let reasons: Vec<String> = match bike.validate() {
                Err(v) => v
                    .into_iter()
                    .map(|mut v| {
                        v.location = None;
                        v.to_string()
                    })
                    .collect(),
                Ok(_) => Vec::new(),
            };
            format!("invalid: {}", reasons.join("; "))
        };
        let values = if values.is_empty() {
            "the base bike".to_string()
        } else {
            values.join(", ")
        };
        let _ = writeln!(s, "  {label:<11} design {i}: {values} ({validity})");
    }
    let a = &study.analysis;
    let mut what = vec![format!(
        "speeds {} to {} m/s",
        full(a.speed_from),
        full(a.speed_to)
    )];
    if a.margins {
        what.push(format!(
            "margins (scan {}, bounded radius {} 1/s)",
            a.margin_options.scan,
            full(a.margin_options.bounded_radius)
        ));
    }
    if a.double_roots {
        what.push("double roots".to_string());
    }
    if !a.eigen_speeds.is_empty() {
        what.push(format!(
            "eigenvalues at {} speeds per design",
            a.eigen_speeds.len()
        ));
    }
    if !study.sensitivities.is_empty() {
        let names: Vec<String> = study.sensitivities.iter().map(|p| p.name()).collect();
        what.push(format!("sensitivities to {}", names.join(", ")));
    }
    let _ = writeln!(s, "  analysis    {}", what.join("; "));
    if !study.derived.is_empty() {
        let names: Vec<&str> = study.derived.iter().map(|q| q.name).collect();
        let _ = writeln!(s, "  derived     {}", names.join(", "));
    }
    for c in &study.constraints {
        let _ = writeln!(
            s,
            "  constraint  {} (a design that breaks it is excluded)",
            c.text
        );
    }
    for q in &study.searches {
        let _ = writeln!(
            s,
            "  search      {} from the {} best designs, Nelder–Mead, {} evaluations each",
            q.describe(),
            q.starts,
            q.budget
        );
    }
    let _ = writeln!(
        s,
        "  chunks      {} of {} designs",
        study.chunks(),
        study.chunk
    );
    let dataset = study.layout == whipple::output::Layout::Dataset;
    let sizes: Vec<String> = whipple::run::expected_sizes(study)
        .into_iter()
        .filter(|(f, _)| study.formats.contains(f))
        .map(|(f, b)| {
            let approx = if f == Format::Arrow { "≈ " } else { "≤ " };
            let file = match dataset {
                true => format!("designs/*.{}", f.extension()),
                false => format!("designs.{}", f.extension()),
            };
            format!("{file} {approx}{}", bytes(b))
        })
        .collect();
    let mut tables = sizes.join(", ");
    if !a.eigen_speeds.is_empty() {
        let rows = n * 4 * a.eigen_speeds.len() as u64;
        let _ = write!(tables, ", eigenvalues.* ({rows} rows)");
    }
    let _ = writeln!(s, "  output      results/{}/: {tables}", study.name);
    if dataset {
        let _ = writeln!(
            s,
            "  layout      dataset: {} parts of {} chunks ({} designs), Parquet parts zstd",
            whipple::run::part_count(study),
            study.part_chunks,
            study.part_chunks * study.chunk
        );
    }
    if !study.plots.is_empty() {
        let _ = writeln!(s, "  plots       {}", study.plots.len());
    }
    if study.formats.contains(&Format::Parquet)
        && !study.formats.contains(&Format::Arrow)
        && !dataset
    {
        let arrow = whipple::run::expected_sizes(study)
            .into_iter()
            .find(|(f, _)| *f == Format::Arrow)
            .map_or(0, |(_, b)| b);
        let _ = writeln!(
            s,
            "              (while it runs, partial/ also holds an Arrow copy for resuming: ≈ {})",
            bytes(arrow)
        );
    }
    s
}

/// A byte count for people: kB, MB, GB, TB (powers of 1000).
fn bytes(b: u64) -> String {
    run::short_bytes(b)
}
