//! `whipple check`'s estimates: the wall time on this machine, each file's size, the free space.

use anyhow::Result;
use std::fmt::Write as _;
use std::path::PathBuf;
use whipple::run;
use whipple::study::Study;

fn bytes(b: u64) -> String {
    run::short_bytes(b)
}

/// `check`'s estimates for a valid study: the wall time on this machine (timing some of its
/// designs), each table's size, the free space of the results folder's disk.
pub fn estimates(study: &Study, out: Option<&std::path::Path>) -> Result<String> {
    let e = run::estimate(study)?;
    let searches = run::estimate_searches(study);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "  estimated time on this machine: {} ({} designs/s on {} threads, timed on {} designs)",
        duration(e.wall_seconds),
        grouped(e.designs_per_second.round() as u64),
        e.threads,
        e.designs_timed
    );
    for (spec, se) in study.searches.iter().zip(&searches) {
        let _ = writeln!(
            s,
            "  search `{} {}`: at most {} ({} evaluations of {:.2} ms: {} starts × budget {}, and \
             the starts among the {} best), less where it converges",
            match spec.direction {
                whipple::study::Direction::Maximize => "maximize",
                whipple::study::Direction::Minimize => "minimize",
            },
            spec.objective,
            duration(se.wall_seconds),
            grouped(se.evaluations),
            se.seconds_each * 1e3,
            spec.starts.min(study.designs()),
            spec.budget,
            spec.starts.saturating_mul(8).min(study.designs())
        );
        if se.wall_seconds > 86_400.0 {
            let _ = writeln!(
                s,
                "  warning: this search can run for {} on this machine: lower its `budget` or \
                 `starts`, or loosen its `tolerance`",
                duration(se.wall_seconds)
            );
        }
    }
    if !searches.is_empty() {
        let all = e.wall_seconds + searches.iter().map(|x| x.wall_seconds).sum::<f64>();
        let _ = writeln!(
            s,
            "  estimated time with the searches: at most {}",
            duration(all)
        );
    }
    for f in files(study, &e) {
        let _ = writeln!(
            s,
            "  estimated size of {}{}: {} {}",
            f.name,
            if f.resuming {
                " (in partial/ while it runs, for resuming)"
            } else {
                ""
            },
            if f.bound { "≤" } else { "≈" },
            bytes(f.bytes)
        );
    }
    let folder = out.map_or_else(|| PathBuf::from("results").join(&study.name), PathBuf::from);
    let disk = folder
        .ancestors()
        .find(|a| !a.as_os_str().is_empty() && a.exists())
        .unwrap_or(std::path::Path::new("."))
        .to_path_buf();
    match run::free_space(&disk) {
        Ok(free) => {
            let _ = writeln!(s, "  free space on {}: {}", disk.display(), bytes(free));
            // `run` refuses to start where its tables cannot fit: say so here already.
            let total = run::expected_table_sizes(study)
                .iter()
                .fold(0u64, |a, (_, b)| a.saturating_add(*b));
            if total > free {
                let _ = writeln!(
                    s,
                    "  warning: the tables (about {}) do not fit the free space of {} ({}): `whipple \
                     run` will refuse to start there; free space, choose another disk with --out, \
                     or ask for fewer designs, speeds or formats",
                    bytes(total),
                    disk.display(),
                    bytes(free)
                );
            }
        }
        Err(err) => {
            let _ = writeln!(s, "  free space on {}: unknown ({err})", disk.display());
        }
    }
    Ok(s)
}

/// One file a run writes, as `check` estimates it.
pub struct FileEstimate {
    /// `designs.csv`, or `designs/*.csv` for the parts of the dataset layout.
    pub name: String,
    /// Its expected size (all the parts together).
    pub bytes: u64,
    /// Whether `bytes` is an upper bound (Parquet: it depends on how well the values compress)
    /// rather than an estimate.
    pub bound: bool,
    /// Whether it is the Arrow copy that partial/ holds while a run writes Parquet without Arrow.
    pub resuming: bool,
}

/// The files of a run of `study` with their expected sizes: Arrow from its row layout, CSV from the
/// CSV text of the designs `e` timed (as many bytes per design), Parquet bounded by Arrow.
pub fn files(study: &Study, e: &run::Estimate) -> Vec<FileEstimate> {
    run::expected_table_sizes(study)
        .into_iter()
        .map(|(name, b)| {
            let measured = if name.ends_with(".csv") {
                match name.starts_with("designs") {
                    true => e.csv_designs_bytes,
                    false => e.csv_eigen_bytes,
                }
            } else {
                None
            };
            let resuming = name.ends_with(".arrow")
                && !study.formats.contains(&whipple::output::Format::Arrow);
            FileEstimate {
                bound: name.ends_with(".parquet"),
                bytes: measured.unwrap_or(b),
                resuming,
                name,
            }
        })
        .collect()
}

/// Seconds for people: `12 s`, `5 min 03 s`, `2 h 03 min`.
fn duration(secs: f64) -> String {
    let s = if secs.is_finite() && secs > 0.0 {
        secs.round().min(u64::MAX as f64) as u64
    } else {
        0
    };
    match s {
        0 => "under 1 s".to_string(),
        1..60 => format!("{s} s"),
        60..3600 => format!("{} min {:02} s", s / 60, s % 60),
        3600..172_800 => format!("{} h {:02} min", s / 3600, s / 60 % 60),
        _ => format!("{} days {} h", s / 86_400, s / 3600 % 24),
    }
}

/// An integer with its thousands apart: `131 000`.
fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}
