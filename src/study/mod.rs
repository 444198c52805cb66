//! Study files: a design space around a base bike, the analysis of each design and the outputs
//! (the README's "Studies").
//!
//! A study file is TOML. Every key (`*` marks the required ones):
//!
//! | key | meaning |
//! | --- | --- |
//! | `name`* | the study's name, a folder name: results go to `results/<name>/` unless `--out` |
//! | `description` | free text, copied to the manifest |
//! | `bike`* | the base bike file, relative to the study file |
//! | `rider` | a rider file (BicycleParameters' `<Rider><Bike>Benchmark.txt`), relative to the study file: the rider is added to the base bike's rear frame B ([`Bike::with_rider`]) before `[set]`, and the parameters address the combined B |
//! | `[set]` | fixed overrides for every design, `param = value`; dotted names (`rider.mass = 80`) work |
//! | `[[axis]]` | one axis of the design space; designs are the cartesian product, last axis fastest |
//! | `axis.param` | the parameter varied, in the base bike's own names, `_deg` for angles in degrees |
//! | `axis.params` | several parameters varied together, e.g. `["IRyy", "IFyy"]` |
//! | `axis.values` | the values: numbers, or for `params` arrays of one number per parameter |
//! | `axis.linspace` | `{ from, to, count }`: `from + i (to − from)/(count − 1)`, count ≥ 2 |
//! | `axis.logspace` | `{ from, to, count }`: `from (to/from)^(i/(count − 1))`, same sign, nonzero |
//! | `axis.range` | `{ from, to, step }`: `from + i step` up to `to` (reached despite rounding) |
//! | `[analysis] speeds` | `{ from, to }`: the speed range of everything computed (m/s); default 0 to 10 |
//! | `[analysis] margins` | `true`: also max_stability and the bounded-growth speeds; default `false` |
//! | `[analysis] double_roots` | `true`: also the lowest double-root speed; default `false` |
//! | `[analysis] eigenvalues` | `{ count, from, to }`: the eigenvalue table at `count` speeds per design (0: none; `from`, `to` default to the speed range) |
//! | `[analysis] margin_scan` | speeds scanned by the margins (default 200) |
//! | `[analysis] bounded_radius` | the rideability radius of the bounded-growth speeds (1/s, default 4) |
//! | `[analysis] control` | `{ speed, input, output, lean_acceleration_torque }`: the transfer function's zeros and DC gain, the weave period and phase lag at `speed` |
//! | `[analysis] simulate` | `{ speed, initial, duration }`: the lean's recovery from a kick (no input) at `speed` |
//! | `[output] formats` | any of `"arrow"`, `"csv"`, `"parquet"`; default `["arrow", "csv"]` |
//! | `[run] chunk` | designs per chunk, the unit of resuming (default 65536; 2^18 / (4 count) with eigenvalues) |
//! | `[[plot]]` | pictures of the finished run, see [`plot`] |
//!
//! With `params`, `linspace`, `logspace` and `range` take a number (the same for every parameter) or
//! an array of one number per parameter for `from`, `to` and `step`; the parameters must then have
//! the same number of values. Axis values are computed from their index, never accumulated, and the
//! last value of `linspace` and `logspace` is exactly `to`.
//!
//! [`Study::load`] reads and checks the file and its bike. Every problem is an error with the file, the
//! line, the key, the value as written and the rule broken, with the closest valid name for a
//! misspelling: unknown keys and parameters, empty ranges, zero steps, a parameter set or varied twice,
//! more designs than [`Limits::max_designs`]. Every independent error of the file is found: a section
//! is checked unless one it needs has failed (`[set]` and the axes' parameters need the bike,
//! `[[plot]]` the axes and `[analysis]`), each `[[axis]]` and `[[plot]]` table on its own; several
//! errors are one [`StudyError::Several`], in file order, at most [`MAX_ERRORS`]. Designs are numbered densely, row-major (last axis
//! fastest); [`Study::cursor`] decodes an index and [`Study::step`] moves to the next design, setting
//! only the parameters that change, so the grid is never held in memory. For a JBike6 base bike the
//! parameters change the JBike6 description, which is converted for each design, so front bodies given
//! in (u, v) move with the steer axis.

mod axis;
mod derive;
mod error;
mod grid;
mod keys;
mod line;
mod load;
mod map_options;
mod nonlinear;
mod parse;
mod pilot;
mod plot_spec;
mod response;
mod sample;
mod scatter;
mod search;

pub use error::{MAX_ERRORS, StudyError};
pub use parse::Outline;
pub mod look;
pub mod plot;

use std::path::{Path, PathBuf};

pub use derive::{StudyConstraint, slot_of, slots_into};
pub use grid::{Grid, range_count};
pub use pilot::spread;
pub use sample::{Dist, Sample, SampledAxis};
pub use search::{Direction, SearchSpec};

pub use crate::analysis::AnalysisSpec;
use crate::bike::{Bike, ParamId};
use crate::doc::DocError;
use crate::output::{Format, Layout};

/// The default limit on the number of designs of a study (`--max-designs`).
pub const DEFAULT_MAX_DESIGNS: u64 = 1_000_000_000;

/// The default number of designs per chunk without an eigenvalue table: 65536 rows are about 9 MB of
/// table, a few seconds of work with margins, and 15 259 chunk files for 10⁹ designs.
pub const DEFAULT_CHUNK: u64 = 65_536;

/// The largest chunk a study may ask for: two chunks are in memory at once, about 300 bytes a design.
pub const MAX_CHUNK: u64 = 1_000_000;

/// Eigenvalue rows per chunk by default (the chunk is at least one design): with a chunk computed
/// while the last is written, a few tens of MB of eigenvalue rows in memory.
pub const DEFAULT_EIGEN_ROWS: u64 = 262_144;

/// The most eigenvalue rows a study's `[run] chunk` may ask for (a design's own rows, at most
/// 4 × [`MAX_EIGEN_SPEEDS`], always fit).
pub const MAX_EIGEN_ROWS: u64 = 1 << 22;

/// The most chunks a study may have (one line of the progress log each).
pub const MAX_CHUNKS: u64 = 10_000_000;

/// Above this many designs a study is written in the dataset layout unless `[output] layout` says
/// otherwise: single files of more rows are unwieldy, and resuming one keeps a second copy.
pub const DATASET_ABOVE: u64 = 100_000_000;

/// Chunks per part of the dataset layout by default (`[output] part_designs` sets it): 2^23
/// designs with the default chunk, a few hundred MB of Parquet.
pub const DEFAULT_PART_CHUNKS: u64 = 128;

/// The largest number of eigenvalue speeds per design.
pub const MAX_EIGEN_SPEEDS: i64 = 100_000;

/// The top-level keys of a study file.
const TOP_KEYS: [&str; 13] = [
    "name",
    "description",
    "bike",
    "rider",
    "set",
    "axis",
    "sample",
    "search",
    "constraints",
    "analysis",
    "output",
    "run",
    "plot",
];

/// Misspellings of top-level keys, with the key meant.
const TOP_ALIASES: [(&str, &str); 2] = [("axes", "axis"), ("sweep", "axis")];

/// A parameter varied by an axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Its name as written in the study (also its column name), e.g. `head_angle_deg`, `rider.mass`.
    pub name: String,
    /// The resolved handle on the base bike.
    pub id: ParamId,
    /// Its unit in the tables (the file's units: `deg` for a `_deg` name).
    pub unit: &'static str,
}

/// One axis of the design space: one or more parameters varied together.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The parameters, in the order of the file.
    pub params: Vec<Param>,
    /// Their values.
    pub grid: Grid,
    /// The line of the axis in the study file.
    pub line: usize,
}

impl Axis {
    /// The number of values.
    pub fn len(&self) -> u64 {
        self.grid.len()
    }

    /// Whether the axis has no values (never, for a loaded study).
    pub fn is_empty(&self) -> bool {
        self.grid.is_empty()
    }
}

/// Limits applied while loading a study.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// The most designs a study may have.
    pub max_designs: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_designs: DEFAULT_MAX_DESIGNS,
        }
    }
}

/// A loaded and checked study.
#[derive(Debug, Clone)]
pub struct Study {
    /// The study's name (`name`): a plain folder name.
    pub name: String,
    /// Free text (`description`), if any.
    pub description: Option<String>,
    /// The study file, as given.
    pub path: PathBuf,
    /// The study file's text.
    pub text: String,
    /// The bike file, resolved relative to the study file.
    pub bike_path: PathBuf,
    /// The bike file's text.
    pub bike_text: String,
    /// The rider file (`rider =`), if any.
    pub rider: Option<RiderFile>,
    /// The base bike with the `[set]` overrides applied.
    pub base: Bike,
    /// The `[set]` overrides, by parameter name, in file order.
    pub set: Vec<(String, f64)>,
    /// The grid axes, slowest first.
    pub axes: Vec<Axis>,
    /// The sample (`[sample]` and the `uniform`/`loguniform` axes), if any: slower than the grid.
    pub sample: Option<Sample>,
    /// The analysis of each design.
    pub analysis: AnalysisSpec,
    /// The table formats to write.
    pub formats: Vec<Format>,
    /// Designs per chunk (`[run] chunk`).
    pub chunk: u64,
    /// How the tables are laid out (`[output] layout`; by default [`Layout::Dataset`] above
    /// [`DATASET_ABOVE`] designs).
    pub layout: Layout,
    /// Chunks per part of the dataset layout (`[output] part_designs`, rounded up to whole chunks).
    pub part_chunks: u64,
    /// The `[[plot]]` tables, checked ([`plot::parse_plots`]).
    pub plots: Vec<plot::PlotSpec>,
    /// The `[search]` tables, in file order.
    pub searches: Vec<SearchSpec>,
    /// The derived quantities written as columns (`[output] derived`), after the results.
    pub derived: Vec<&'static crate::derived::Quantity>,
    /// The constraints (`[constraints] where`): a design that breaks one is `excluded`.
    pub constraints: Vec<StudyConstraint>,
    /// The parameters of `[analysis] sensitivities`, whose derivatives are written as columns.
    pub sensitivities: Vec<crate::stability::SensParam>,
    designs: u64,
    /// The designs of the grid alone (1 without grid axes).
    grid_designs: u64,
    /// A pilot's study: the design count of the whole study, whose designs `⌊j·D/n⌋` are the
    /// pilot's (`Study::pilot`).
    pilot_of: Option<u64>,
}

/// The rider file of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct RiderFile {
    /// The file, resolved relative to the study file.
    pub path: PathBuf,
    /// Its text.
    pub text: String,
}

/// The bike and rider files' texts to use instead of reading them (a run's recorded texts), each with
/// the path it was read from; `None` reads the file from disk.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Recorded<'a> {
    /// The bike file's path and text.
    pub bike: Option<(&'a Path, &'a str)>,
    /// The rider file's path and text (used only when the study names a rider).
    pub rider: Option<(&'a Path, &'a str)>,
}

/// The position of a design: its sample point and one digit per grid axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Cursor {
    /// The design index.
    pub index: u64,
    digits: Vec<u64>,
    /// The sample point (`index / grid designs`; 0 without a sample).
    point: u64,
    /// Its coordinates, one per sampled axis.
    coords: Vec<f64>,
    /// The sampled parameters' values at it, in column order.
    sampled: Vec<f64>,
}

impl Cursor {
    /// The step of each axis.
    pub fn digits(&self) -> &[u64] {
        &self.digits
    }
}

impl Study {
    /// Read and check a study file and its bike file.
    ///
    /// # Errors
    ///
    /// Every problem of the study file (see the module documentation) or of its bike file.
    pub fn load(path: impl AsRef<Path>, limits: Limits) -> Result<Study, StudyError> {
        let path = path.as_ref();
        let text =
            crate::doc::read_text(path).map_err(|e| DocError::io(path, "read the file", e))?;
        Study::from_toml_str(&text, path, limits)
    }

    /// Check the text of a study file; `path` is used in messages and to resolve the bike file, which
    /// is read from disk.
    ///
    /// # Errors
    ///
    /// As [`Study::load`].
    pub fn from_toml_str(text: &str, path: &Path, limits: Limits) -> Result<Study, StudyError> {
        Study::from_recorded(text, path, Recorded::default(), limits)
    }

    /// Check the text of a study file whose bike and rider texts are given where `recorded` has them
    /// (what a run's `manifest.json` recorded), instead of reading the files named by `bike =` and
    /// `rider =`; a file not given is read from disk, resolved relative to `path`. A recorded rider is
    /// used only when the study names one.
    ///
    /// # Errors
    ///
    /// As [`Study::load`].
    pub fn from_recorded(
        text: &str,
        path: &Path,
        recorded: Recorded<'_>,
        limits: Limits,
    ) -> Result<Study, StudyError> {
        load::from_recorded(text, path, recorded, limits)
    }

    /// The number of designs: the product of the axis lengths (1 without axes).
    pub fn designs(&self) -> u64 {
        self.designs
    }

    /// The number of chunks.
    pub fn chunks(&self) -> u64 {
        self.designs.div_ceil(self.chunk)
    }

    /// The designs of chunk `c`: a range of indices.
    pub fn chunk_range(&self, c: u64) -> std::ops::Range<u64> {
        let start = c * self.chunk;
        start..(start + self.chunk).min(self.designs)
    }

    /// The varied parameters, in column order: the sampled axes' (in file order), then the grid
    /// axes', each axis's parameters in order.
    pub fn params(&self) -> impl Iterator<Item = &Param> {
        let sampled = self.sample.iter().flat_map(|s| &s.axes);
        sampled
            .flat_map(|a| a.params.iter())
            .chain(self.axes.iter().flat_map(|a| a.params.iter()))
    }

    /// The number of varied parameters.
    pub fn param_count(&self) -> usize {
        self.params().count()
    }

    /// The number of designs of the grid alone (1 without grid axes).
    pub fn grid_designs(&self) -> u64 {
        self.grid_designs
    }

    /// The cursor of design `index` (`index < designs`): sample point `index / grid designs`, grid
    /// design `index % grid designs` decoded row-major, last axis fastest.
    pub fn cursor(&self, index: u64) -> Cursor {
        let mut digits = vec![0; self.axes.len()];
        let mut rest = index % self.grid_designs;
        for (d, a) in digits.iter_mut().zip(&self.axes).rev() {
            *d = rest % a.len();
            rest /= a.len();
        }
        let mut cursor = Cursor {
            index,
            digits,
            point: index / self.grid_designs,
            coords: Vec::new(),
            sampled: Vec::new(),
        };
        if let Some(s) = &self.sample {
            cursor.coords = vec![0.0; s.axes.len()];
            s.values_into(cursor.point, &mut cursor.coords, &mut cursor.sampled);
        }
        cursor
    }

    /// Set every varied parameter of `bike` (a clone of [`Study::base`]) to its value at `cursor`.
    pub fn apply(&self, cursor: &Cursor, bike: &mut Bike) {
        self.apply_sampled(cursor, bike);
        for (a, &d) in self.axes.iter().zip(&cursor.digits) {
            for (j, p) in a.params.iter().enumerate() {
                bike.set(p.id, a.grid.value(j, d));
            }
        }
    }

    /// Set the sampled parameters of `bike` to their values at `cursor`.
    fn apply_sampled(&self, cursor: &Cursor, bike: &mut Bike) {
        let params = self.sample.iter().flat_map(|s| &s.axes);
        for (p, &x) in params.flat_map(|a| &a.params).zip(&cursor.sampled) {
            bike.set(p.id, x);
        }
    }

    /// Move `cursor` to the next design and set the parameters that change on `bike` (which must be
    /// at `cursor`, by [`Study::apply`] or earlier steps).
    #[inline]
    pub fn step(&self, cursor: &mut Cursor, bike: &mut Bike) {
        cursor.index += 1;
        for k in (0..self.axes.len()).rev() {
            let a = &self.axes[k];
            let d = &mut cursor.digits[k];
            *d += 1;
            let wrapped = *d == a.len();
            if wrapped {
                *d = 0;
            }
            for (j, p) in a.params.iter().enumerate() {
                bike.set(p.id, a.grid.value(j, *d));
            }
            if !wrapped {
                return;
            }
        }
        // The grid wrapped (or there is none): the next sample point.
        cursor.point += 1;
        if let Some(s) = &self.sample
            && cursor.point < s.count()
        {
            s.values_into(cursor.point, &mut cursor.coords, &mut cursor.sampled);
            self.apply_sampled(cursor, bike);
        }
    }

    /// Append the values of the varied parameters at `cursor` to `out`, in column order (the file's
    /// units: degrees for `_deg` names).
    #[inline]
    pub fn values_into(&self, cursor: &Cursor, out: &mut Vec<f64>) {
        out.extend_from_slice(&cursor.sampled);
        for (a, &d) in self.axes.iter().zip(&cursor.digits) {
            for j in 0..a.params.len() {
                out.push(a.grid.value(j, d));
            }
        }
    }

    /// The bike of design `index` (a clone of the base bike with the varied parameters set).
    pub fn design(&self, index: u64) -> Bike {
        let mut bike = self.base.clone();
        self.apply(&self.cursor(index), &mut bike);
        bike
    }

    /// The varied parameters' values of design `index`, in column order.
    pub fn values(&self, index: u64) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.param_count());
        self.values_into(&self.cursor(index), &mut v);
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn study(body: &str) -> Result<Study, StudyError> {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/unit.toml");
        let text = format!("name = \"unit\"\nbike = \"../bikes/benchmark.toml\"\n{body}");
        Study::from_toml_str(&text, &path, Limits::default())
    }

    const AXES: &str = "[[axis]]\nparam = \"c\"\nlinspace = { from = 0.0, to = 0.1, count = 3 }\n\
        [[axis]]\nparams = [\"IRyy\", \"IFyy\"]\nvalues = [[0.12, 0.28], [0.0, 0.0]]\n\
        [[axis]]\nparam = \"lam_deg\"\nrange = { from = 10.0, to = 20.0, step = 2.5 }\n";

    #[test]
    fn the_design_count_is_the_product_of_the_axis_lengths() {
        let s = study(AXES).unwrap();
        assert_eq!(s.designs(), 3 * 2 * 5);
        assert_eq!(s.param_count(), 4);
        let names: Vec<&str> = s.params().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["c", "IRyy", "IFyy", "lam_deg"]);
        assert_eq!(s.values(0), [0.0, 0.12, 0.28, 10.0]);
        assert_eq!(s.values(29), [0.1, 0.0, 0.0, 20.0]);
        // Last axis fastest.
        assert_eq!(s.values(1), [0.0, 0.12, 0.28, 12.5]);
        assert_eq!(s.values(5), [0.0, 0.0, 0.0, 10.0]);
        assert_eq!(study("").unwrap().designs(), 1);
    }

    #[test]
    fn stepping_gives_the_designs_that_decoding_gives() {
        let s = study(AXES).unwrap();
        let mut bike = s.base.clone();
        let mut cursor = s.cursor(0);
        s.apply(&cursor, &mut bike);
        for i in 0..s.designs() {
            if i > 0 {
                s.step(&mut cursor, &mut bike);
            }
            assert_eq!(cursor, s.cursor(i));
            assert_eq!(bike.description, s.design(i).description, "design {i}");
        }
        // From the middle too.
        let mut cursor = s.cursor(13);
        let mut bike = s.design(13);
        s.step(&mut cursor, &mut bike);
        assert_eq!(bike.description, s.design(14).description);
    }

    #[test]
    fn set_applies_to_the_base_bike_and_degrees_convert() {
        let s = study("[set]\ng = 9.80665\nlam_deg = 20.0\n").unwrap();
        let b = s.base.benchmark();
        assert_eq!(b.g, 9.80665);
        assert_eq!(b.lam, 20.0_f64.to_radians());
        assert_eq!(
            s.set,
            [("g".to_string(), 9.80665), ("lam_deg".to_string(), 20.0)]
        );
    }

    #[test]
    fn recorded_texts_are_used_instead_of_the_files() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/unit.toml");
        let text = "name = \"unit\"\nbike = \"no-such-bike.toml\"\n";
        assert!(Study::from_toml_str(text, &path, Limits::default()).is_err());
        let bike = Bike::meijaard2007()
            .to_toml_string()
            .replace("w = 1.02", "w = 1.1");
        let recorded = Recorded {
            bike: Some((Path::new("recorded.toml"), &bike)),
            rider: None,
        };
        let s = Study::from_recorded(text, &path, recorded, Limits::default()).unwrap();
        assert_eq!(s.base.benchmark().w, 1.1);
        assert_eq!(
            (s.bike_path.as_path(), s.bike_text.as_str()),
            (Path::new("recorded.toml"), bike.as_str())
        );
    }

    #[test]
    fn defaults() {
        let s = study(AXES).unwrap();
        assert_eq!((s.analysis.speed_from, s.analysis.speed_to), (0.0, 10.0));
        assert!(!s.analysis.margins && !s.analysis.double_roots);
        assert!(s.analysis.eigen_speeds.is_empty());
        assert_eq!(s.formats, [Format::Arrow, Format::Csv]);
        assert_eq!(s.chunk, DEFAULT_CHUNK);
        assert_eq!(s.chunks(), 1);
        let e = study("[analysis]\neigenvalues = { count = 5, from = 1.0, to = 3.0 }\n").unwrap();
        assert_eq!(e.analysis.eigen_speeds, [1.0, 1.5, 2.0, 2.5, 3.0]);
        assert_eq!(e.chunk, 262_144 / 20);
    }

    #[test]
    fn chunks_hold_a_bounded_number_of_eigenvalue_rows() {
        // By default: one design when a design alone has more than 2^18 rows.
        let e = study("[analysis]\neigenvalues = { count = 100000 }\n").unwrap();
        assert_eq!(e.chunk, 1);
        let e = study("[analysis]\neigenvalues = { count = 5000 }\n").unwrap();
        assert_eq!(e.chunk, 13);
        // As asked, up to 2^22 rows a chunk.
        let asked = |chunk: u64| {
            study(&format!(
                "[analysis]\neigenvalues = {{ count = 1000 }}\n[run]\nchunk = {chunk}\n"
            ))
        };
        assert_eq!(asked(1048).unwrap().chunk, 1048);
        let err = asked(1049).unwrap_err().to_string();
        assert!(
            err.contains("run.chunk") && err.contains("at most 1048 designs"),
            "{err}"
        );
    }

    #[test]
    fn errors_name_the_file_line_and_key() {
        let e = study("[[axis]]\nparam = \"c\"\nrange = { from = 0.0, to = 0.1, step = 0.0 }\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("unit.toml:5: key `axis[0].range.step` = 0.0"),
            "{e}"
        );
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/u.toml");
        let text = format!("name = \"u\"\nbike = \"../bikes/benchmark.toml\"\n{AXES}");
        let e = Study::from_toml_str(&text, &path, Limits { max_designs: 29 })
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("u.toml:3: the study has 3 × 2 × 5 = 30 designs"),
            "{e}"
        );
    }
}
