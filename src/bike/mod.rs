//! Bicycle descriptions, their files and their validation.
//!
//! Two descriptions (the README's "Bike files"): `benchmark` (the 25 parameters of Meijaard et al.
//! 2007 plus g) and `jbike6` (JBike6's bodies, in its own frames). Every description converts to
//! [`Benchmark`], the only form the equations use.
//!
//! - the spanned TOML layer every file error goes through is [`crate::doc`], shared with study files;
//! - [`Bike`]: a named description, loaded from a bike file ([`Bike::load`], [`Bike::from_toml_str`]) and
//!   written back at full precision ([`Bike::to_toml_string`]);
//! - parameters by name for studies ([`Bike::param_names`], [`Bike::set_param`], [`Bike::param_id`]);
//! - validation ([`Bike::validate`], [`validate_benchmark`]).
//!
//! - files of the other tools: JBike6's `JBini*.m` ([`jbini`]) and BicycleParameters' `*Benchmark.txt`
//!   ([`bicycleparameters`]), recognised by their content ([`FileFormat::detect`], [`Bike::parse`]) and
//!   written back ([`Bike::export`]);
//! - conversion between the descriptions ([`Bike::convert_to_benchmark`], [`Bike::convert_to_jbike6`]);
//! - parameter uncertainties ([`Bike::uncertainties`]) and the spread of the critical speeds they imply
//!   ([`Bike::critical_speed_spread`]).
//!
//! Files: `mod.rs` the [`Bike`] and its [`Description`]; `io.rs` TOML bike files and the recognition of
//! formats; `jbini/` JBike6's files (MATLAB reader, variable table, reader, writer);
//! `bicycleparameters.rs` BicycleParameters' files; `rider.rs` their riders and [`Bike::with_rider`];
//! `inertia.rs` bodies combined by the parallel-axis theorem; `jbike6.rs` the JBike6 description and its
//! conversion to [`Benchmark`]; `convert.rs` changes of description and [`Bike::export`]; `params.rs`
//! parameters by name and slot; `uncertainty.rs` uncertainties and the critical-speed spread;
//! `validate.rs` the validity rules; `warning.rs` [`Warning`] and [`FileNote`]; `error.rs` [`BikeError`]. The table of the benchmark parameters
//! themselves is [`crate::benchmark`]'s.
//!
//! Bike files are TOML. `format = "benchmark"`: the keys are [`Benchmark::NAMES`]. `format = "jbike6"`:
//! `wheelbase`, `head_angle`, `trail`, `g` and the tables `[rear_wheel]`, `[front_wheel]` (`diameter`,
//! `mass`, `Ixx`, `Izz`), `[rider]`, `[frame]`, `[rack]` (`mass`, `x`, `y`, `I11`, `I22`, `Izz`, `alpha`)
//! and `[fork]`, `[basket]` (the same with `u`, `v`, or `x`, `y`); a missing table is a body of zero
//! mass. Both formats also have `name` and an optional free-text `description`. Any angle (`lam`,
//! `head_angle`, `alpha`) may be given in degrees with the suffix `_deg` instead. An optional
//! `[uncertainty]` table gives standard uncertainties (one standard deviation, in the parameter's unit)
//! by parameter name (`c = 0.001`, `lam_deg = 0.2`, `rider.mass = 1.0`).

use std::sync::Arc;

pub mod bicycleparameters;
mod convert;

mod error;
mod inertia;
mod io;
pub mod jbike6;
pub mod jbini;
mod numeric;
mod params;
mod rider;
mod uncertainty;
mod validate;
mod warning;

pub use crate::benchmark::Benchmark;
pub use convert::{Converted, Exported, OutputFormat};
pub use error::BikeError;
pub use inertia::Mounted;
pub use inertia::{PlanarBody, combine_uncertain};
pub use io::FileFormat;
pub use jbike6::{Body, FrontBody, FrontPosition, Jbike6, Wheel};
pub use jbini::Precision;
pub use params::ParamId;
pub use rider::Rider;
pub use uncertainty::{Spread, SpreadTerm};
pub use validate::{Violation, validate_benchmark, warnings};
pub use warning::{FileNote, Severity, TriangleBound, Warning};

/// A bicycle description in one of the supported forms.
#[derive(Debug, Clone, PartialEq)]
pub enum Description {
    /// The benchmark parameters (Meijaard et al. 2007, Table 1, plus g).
    Benchmark(Benchmark),
    /// JBike6's description (bodies in JBike6's frames).
    Jbike6(Jbike6),
}

impl Description {
    /// The `format` key of a bike file in this description: `"benchmark"` or `"jbike6"`.
    pub fn format(&self) -> &'static str {
        match self {
            Description::Benchmark(_) => "benchmark",
            Description::Jbike6(_) => "jbike6",
        }
    }

    /// The benchmark parameters (converting when needed).
    pub fn benchmark(&self) -> Benchmark {
        match self {
            Description::Benchmark(b) => *b,
            Description::Jbike6(j) => j.to_benchmark(),
        }
    }
}

/// Where a bike was loaded from: the file, and the line of each parameter (by parameter slot).
#[derive(Debug, Clone)]
pub(crate) struct Origin {
    pub(crate) path: String,
    pub(crate) lines: Vec<Option<usize>>,
    /// What the file's reader had to say ([`Bike::file_notes`]).
    pub(crate) notes: Vec<FileNote>,
}

/// A named bicycle: its description and, when loaded from a file, where each parameter came from.
///
/// `Bike` is cheap to clone (the file information is shared) and `Send + Sync`, for parallel sweeps.
/// Two bikes are equal when their name, free text, description and uncertainties are; where they came
/// from does not count.
#[derive(Debug, Clone)]
pub struct Bike {
    /// The bike's name (`name` in the file).
    pub name: String,
    /// Free text about the bike (`description` in the file), if any.
    pub about: Option<String>,
    /// The parameters.
    pub description: Description,
    origin: Option<Arc<Origin>>,
    /// Standard uncertainties by parameter slot, ascending, each > 0 (see [`Bike::uncertainties`]);
    /// shared, so that cloning stays cheap.
    sigmas: Option<Arc<[(usize, f64)]>>,
    /// One bit per parameter slot: set by [`Bike::set`] once a value no longer comes from the file.
    modified: u64,
    /// The rider added to B ([`Bike::with_rider`]), for the bike diagram.
    rider: Option<Arc<Mounted>>,
}

impl PartialEq for Bike {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
            && self.about == other.about
            && self.description == other.description
            && self.sigma_slots() == other.sigma_slots()
    }
}

impl Bike {
    /// A bike with the given name and description, not from a file.
    pub fn new(name: impl Into<String>, description: Description) -> Self {
        Bike {
            name: name.into(),
            about: None,
            description,
            origin: None,
            sigmas: None,
            modified: 0,
            rider: None,
        }
    }

    /// The benchmark bicycle of Meijaard et al. (2007), Table 1 (g = 9.81 m/s²).
    pub fn meijaard2007() -> Self {
        Bike::new(
            "Benchmark bicycle (Meijaard et al. 2007)",
            Description::Benchmark(Benchmark::meijaard2007()),
        )
    }

    /// The file this bike was loaded from, if any.
    pub fn source_path(&self) -> Option<&str> {
        self.origin.as_deref().map(|o| o.path.as_str())
    }

    /// The `format` of this bike's description: `"benchmark"` or `"jbike6"`.
    pub fn format(&self) -> &'static str {
        self.description.format()
    }

    /// The benchmark parameters of this bike (converted from JBike6's description when needed).
    pub fn benchmark(&self) -> Benchmark {
        self.description.benchmark()
    }

    /// The same bike in the benchmark description (same name and free text; not tied to a file), with
    /// the uncertainties that carry over exactly (see [`Bike::convert_to_benchmark`]).
    pub fn to_benchmark_bike(&self) -> Bike {
        self.convert_to_benchmark().bike
    }

    pub(crate) fn with_origin(mut self, path: String, lines: Vec<Option<usize>>) -> Self {
        self.origin = Some(Arc::new(Origin {
            path,
            lines,
            notes: Vec::new(),
        }));
        self.modified = 0;
        self
    }

    /// The same bike with `notes` added to what its file's reader had to say (a bike not from a file
    /// keeps none).
    pub(crate) fn with_notes(mut self, notes: Vec<FileNote>) -> Self {
        if let Some(o) = &mut self.origin {
            Arc::make_mut(o).notes.extend(notes);
        }
        self
    }

    /// What the reader of this bike's file had to say about it: values read as 0, redundant values
    /// that disagree with the ones used, a rider added ([`FileNote`]); empty for most files. The CLI
    /// prints them on stderr.
    pub fn file_notes(&self) -> &[FileNote] {
        self.origin.as_deref().map_or(&[], |o| o.notes.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bike_is_send_sync_clone() {
        fn check<T: Send + Sync + Clone>() {}
        check::<Bike>();
        check::<BikeError>();
    }
}
