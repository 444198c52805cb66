//! `--format json` of `whipple check` and `whipple run`: a machine-readable summary on standard
//! output, keys in snake_case, units in the key names (`_seconds`, `_bytes`, `_per_second`).

use super::estimate::Estimates;
use serde::Serialize;
use std::path::Path;
use whipple::output::manifest::Manifest;
use whipple::study::Study;

/// What `check` and `run` print on standard output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// For people (`check`: the lines on standard output; `run`: its summary on standard error)
    Text,
    /// One JSON object on standard output (snake_case keys, units in the names: `_seconds`,
    /// `_bytes`)
    Json,
}

/// `check --format json`: one entry per study file, in the order given.
#[derive(Debug, Serialize)]
pub struct CheckJson {
    pub studies: Vec<CheckedStudy>,
}

/// One study file of `check`: `ok` with what a run would do, or the error.
#[derive(Debug, Serialize)]
pub struct CheckedStudy {
    /// The study file as given (`<stdin>` for `-`).
    pub path: String,
    pub ok: bool,
    /// The error (its last line: for several, the line that counts them), where `ok` is false.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Every error of the file, each with its causes, where `ok` is false.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none", flatten)]
    pub study: Option<StudyJson>,
}

#[derive(Debug, Serialize)]
pub struct StudyJson {
    name: String,
    bike: String,
    bike_format: &'static str,
    designs: u64,
    parameters: Vec<ParamJson>,
    chunks: u64,
    chunk_designs: u64,
    /// `files` or `dataset`.
    layout: &'static str,
    /// The parts of the dataset layout (1 in the files layout).
    parts: u64,
    eigenvalue_rows: u64,
    estimate: EstimateJson,
    files: Vec<FileJson>,
    plots: Vec<PlotJson>,
    results_folder: String,
    free_bytes: Option<u64>,
    warnings: Vec<String>,
}

/// A parameter the study varies (an axis's or the sample's).
#[derive(Debug, Serialize)]
struct ParamJson {
    name: String,
    unit: String,
}

#[derive(Debug, Serialize)]
struct EstimateJson {
    wall_seconds: f64,
    designs_per_second: f64,
    threads: usize,
    designs_timed: u64,
    /// With the searches' bounds (absent without a search).
    #[serde(skip_serializing_if = "Option::is_none")]
    wall_seconds_with_searches: Option<f64>,
}

#[derive(Debug, Serialize)]
struct FileJson {
    /// Relative to the results folder; `designs/*.parquet` for the parts of the dataset layout.
    path: String,
    bytes: u64,
    /// Whether `bytes` is an upper bound (Parquet) rather than an estimate.
    upper_bound: bool,
    /// The Arrow copy in partial/ while a run writes Parquet without Arrow (gone at the end).
    while_running: bool,
}

#[derive(Debug, Serialize)]
struct PlotJson {
    kind: &'static str,
    /// Relative to the results folder.
    files: Vec<String>,
}

/// The JSON entry of a valid study.
pub fn study_json(study: &Study, e: &Estimates, out: Option<&Path>) -> StudyJson {
    let folder = out.map_or_else(|| Path::new("results").join(&study.name), Path::to_path_buf);
    let dataset = study.layout == whipple::output::Layout::Dataset;
    StudyJson {
        name: study.name.clone(),
        bike: study.bike_path.display().to_string(),
        bike_format: study.base.format(),
        designs: study.designs(),
        parameters: study
            .params()
            .map(|p| ParamJson {
                name: p.name.to_string(),
                unit: p.unit.to_string(),
            })
            .collect(),
        chunks: study.chunks(),
        chunk_designs: study.chunk,
        layout: if dataset { "dataset" } else { "files" },
        parts: whipple::run::part_count(study),
        eigenvalue_rows: study
            .designs()
            .saturating_mul(4 * study.analysis.eigen_speeds.len() as u64),
        estimate: EstimateJson {
            wall_seconds: e.time.wall_seconds,
            designs_per_second: e.time.designs_per_second,
            threads: e.time.threads,
            designs_timed: e.time.designs_timed,
            wall_seconds_with_searches: (!e.searches.is_empty()).then(|| e.with_searches()),
        },
        files: e
            .files
            .iter()
            .map(|f| FileJson {
                path: f.name.clone(),
                bytes: f.bytes,
                upper_bound: f.bound,
                while_running: f.resuming,
            })
            .collect(),
        plots: study
            .plots
            .iter()
            .map(|p| PlotJson {
                kind: p.kind.as_str(),
                files: p
                    .formats
                    .iter()
                    .map(|f| {
                        let ext = match f {
                            whipple::study::plot::ImageFormat::Png => "png",
                            whipple::study::plot::ImageFormat::Svg => "svg",
                            whipple::study::plot::ImageFormat::Pdf => "pdf",
                        };
                        format!("plots/{}.{ext}", p.name)
                    })
                    .collect(),
            })
            .collect(),
        results_folder: folder.display().to_string(),
        free_bytes: e.free.as_ref().ok().copied(),
        // The notes of the bike and rider readers (also on standard error), then the estimates'.
        warnings: study
            .base
            .file_notes()
            .iter()
            .map(|n| format!("{}: {n}", n.severity.word()))
            .chain(e.warnings(study))
            .collect(),
    }
}

/// `run --format json`: what the run did.
#[derive(Debug, Serialize)]
pub struct RunJson {
    /// The results folder.
    pub folder: String,
    /// `computed` (designs were computed), `up_to_date` (the complete results were there already),
    /// `moved_into_place` (an interrupted run had computed every design).
    pub outcome: &'static str,
    /// `complete`, `shard` or `pilot`.
    pub kind: &'static str,
    /// The designs of the results (all of a pilot's or shard's, resumed ones included).
    pub designs: u64,
    /// Those computed by this command (none when up to date).
    pub designs_computed: u64,
    pub ok: u64,
    pub invalid: u64,
    pub failed: u64,
    pub excluded: u64,
    /// The run's wall time as its manifest records it (of the session that finished it).
    pub wall_seconds: f64,
    pub designs_per_second: f64,
    pub threads: usize,
    /// This command's own wall time, from start to this summary.
    pub command_seconds: f64,
    /// The table files, relative to the folder, with their sizes.
    pub files: Vec<WrittenFile>,
    /// The pictures of the study's [[plot]]s this command drew, relative to the folder.
    pub plots: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<ShardJson>,
}

#[derive(Debug, Serialize)]
pub struct WrittenFile {
    pub path: String,
    pub bytes: u64,
}

#[derive(Debug, Serialize)]
pub struct ShardJson {
    pub index: u64,
    pub count: u64,
}

/// The summary of a run that ended with `m` in `folder`.
pub fn run_json(
    folder: &Path,
    outcome: &'static str,
    m: &Manifest,
    computed: u64,
    plots: &[std::path::PathBuf],
    started: std::time::Instant,
) -> RunJson {
    RunJson {
        folder: folder.display().to_string(),
        outcome,
        kind: match (&m.shard, &m.pilot) {
            (Some(_), _) => "shard",
            (None, Some(_)) => "pilot",
            (None, None) => "complete",
        },
        designs: m.designs,
        designs_computed: computed,
        ok: m.status.ok,
        invalid: m.status.invalid,
        failed: m.status.failed,
        excluded: m.status.excluded,
        wall_seconds: m.wall_seconds,
        designs_per_second: m.designs_per_second,
        threads: m.threads,
        command_seconds: started.elapsed().as_secs_f64(),
        files: m
            .table_files
            .iter()
            .map(|f| WrittenFile {
                path: f.path.clone(),
                bytes: f.bytes,
            })
            .collect(),
        plots: plots
            .iter()
            .map(|p| p.strip_prefix(folder).unwrap_or(p).display().to_string())
            .collect(),
        shard: m.shard.as_ref().map(|s| ShardJson {
            index: s.index,
            count: s.count,
        }),
    }
}

/// `value` as pretty JSON with a newline, for [`super::out`].
pub fn json(value: &impl Serialize) -> String {
    let mut s = serde_json::to_string_pretty(value).unwrap_or_default();
    s.push('\n');
    s
}
