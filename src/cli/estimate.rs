//! `whipple check`'s estimates: the wall time on this machine, each file's size, the free space.

use anyhow::Result;
use std::fmt::Write as _;
use std::path::PathBuf;
use whipple::run;
use whipple::study::Study;

fn bytes(b: u64) -> String {
    run::short_bytes(b)
}

/// What `check` estimates of a valid study.
pub struct Estimates {
    /// The wall time on this machine, from timing some of its designs.
    pub time: run::Estimate,
    /// Each search's bound, in the order of the study's.
    pub searches: Vec<run::SearchEstimate>,
    /// Each file's expected size.
    pub files: Vec<FileEstimate>,
    /// The folder whose disk's free space is shown: the results folder or the nearest one above it
    /// that exists.
    pub disk: PathBuf,
    /// The free space of its disk (bytes), or why it is unknown.
    pub free: Result<u64, String>,
}

/// `check`'s estimates for a valid study: the wall time on this machine (timing some of its
/// designs), each table's size, the free space of the results folder's disk.
pub fn estimate(study: &Study, out: Option<&std::path::Path>) -> Result<Estimates> {
    let time = run::estimate(study)?;
    let folder = out.map_or_else(|| PathBuf::from("results").join(&study.name), PathBuf::from);
    let disk = folder
        .ancestors()
        .find(|a| !a.as_os_str().is_empty() && a.exists())
        .unwrap_or(std::path::Path::new("."))
        .to_path_buf();
    Ok(Estimates {
        searches: run::estimate_searches(study),
        files: files(study, &time),
        free: run::free_space(&disk).map_err(|e| e.to_string()),
        disk,
        time,
    })
}

impl Estimates {
    /// The wall time with the searches' bounds (seconds).
    pub fn with_searches(&self) -> f64 {
        self.time.wall_seconds + self.searches.iter().map(|x| x.wall_seconds).sum::<f64>()
    }

    /// The warning of a search that can run for more than a day.
    fn search_warning(se: &run::SearchEstimate) -> Option<String> {
        (se.wall_seconds > 86_400.0).then(|| {
            format!(
                "this search can run for {} on this machine: lower its `budget` or `starts`, or \
                 loosen its `tolerance`",
                duration(se.wall_seconds)
            )
        })
    }

    /// The warning where the tables do not fit the free space (`run` refuses to start there; by
    /// its own reckoning, the upper bound of [`run::expected_table_sizes`]).
    fn space_warning(&self, study: &Study) -> Option<String> {
        let free = *self.free.as_ref().ok()?;
        let total = run::expected_table_sizes(study)
            .iter()
            .fold(0u64, |a, (_, b)| a.saturating_add(*b));
        (total > free).then(|| {
            format!(
                "the tables (about {}) do not fit the free space of {} ({}): `whipple run` will \
                 refuse to start there; free space, choose another disk with --out, or ask for \
                 fewer designs, speeds or formats",
                bytes(total),
                self.disk.display(),
                bytes(free)
            )
        })
    }

    /// Every warning, for the JSON summary.
    pub fn warnings(&self, study: &Study) -> Vec<String> {
        let searches = self.searches.iter().filter_map(Self::search_warning);
        searches.chain(self.space_warning(study)).collect()
    }

    /// The lines `check` prints.
    pub fn text(&self, study: &Study) -> String {
        let e = &self.time;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "  estimated time on this machine: {} ({} designs/s on {} threads, timed on {} designs)",
            duration(e.wall_seconds),
            grouped(e.designs_per_second.round() as u64),
            e.threads,
            e.designs_timed
        );
        for (spec, se) in study.searches.iter().zip(&self.searches) {
            let _ = writeln!(
                s,
                "  search `{} {}`: at most {} ({} evaluations of {:.2} ms: {} starts × budget {}, \
                 and the starts among the {} best), less where it converges",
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
            if let Some(w) = Self::search_warning(se) {
                let _ = writeln!(s, "  warning: {w}");
            }
        }
        if !self.searches.is_empty() {
            let _ = writeln!(
                s,
                "  estimated time with the searches: at most {}",
                duration(self.with_searches())
            );
        }
        for f in &self.files {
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
        match &self.free {
            Ok(free) => {
                let _ = writeln!(
                    s,
                    "  free space on {}: {}",
                    self.disk.display(),
                    bytes(*free)
                );
                // `run` refuses to start where its tables cannot fit: say so here already.
                if let Some(w) = self.space_warning(study) {
                    let _ = writeln!(s, "  warning: {w}");
                }
            }
            Err(err) => {
                let _ = writeln!(
                    s,
                    "  free space on {}: unknown ({err})",
                    self.disk.display()
                );
            }
        }
        s
    }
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
