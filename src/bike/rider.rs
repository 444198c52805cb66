//! Riders: BicycleParameters' `data/riders/<Rider>/Parameters/<Rider><Bike>Benchmark.txt` files, which
//! hold the rider's body alone in the benchmark frame of one bicycle (`mB`, `xB`, `zB`, `IBxx`, `IBxz`,
//! `IByy`, `IBzz`, and `yB` within 1e-6 of 0), and their addition to a bike's rear frame B.
//!
//! [`Bike::with_rider`] adds the rider to B by the parallel-axis theorem ([`PlanarBody::combine`]), as
//! BicycleParameters' `Bicycle.add_rider` does with such a file (`inertia.combine_bike_rider`); the
//! uncertainties of B combine to first order with the rider's. The bike keeps the rider and its bare
//! frame ([`Bike::rider`]) for the bike diagram.

use std::path::Path;
use std::sync::Arc;

use super::bicycleparameters::{BODY_B, is_rider_symbol, name_from_path, read_entries};
use super::inertia::{Mounted, PlanarBody, combine_uncertain};
use super::validate::check_body;
use super::warning::{FileNote, Severity, num};
use super::{Benchmark, Bike, BikeError, Description, FileFormat};
use crate::doc::Location;

/// A rider read from a BicycleParameters rider file.
#[derive(Debug, Clone, PartialEq)]
pub struct Rider {
    /// The rider's name: the file's `# name:` comment, else the file name without `Benchmark.txt`
    /// (`JasonBrowserBenchmark.txt` is `JasonBrowser`; [`Bike::with_rider`] drops the bike's name from
    /// its end).
    pub name: String,
    /// The rider's body.
    pub body: PlanarBody,
    /// The standard uncertainties of the body's values, in the order of [`PlanarBody::to_array`].
    pub sigmas: [f64; 7],
    /// The file.
    pub path: String,
    /// What the reader had to say: values read as 0, broken triangle inequalities.
    pub notes: Vec<FileNote>,
}

impl Rider {
    /// Read a rider file (see the module documentation).
    ///
    /// # Errors
    ///
    /// An unreadable file; a file that is not a BicycleParameters file; any error of the
    /// BicycleParameters reader (a bad line, an unknown or repeated symbol, an out-of-plane value
    /// farther than 1e-6 from 0); a symbol that is not the rider's body's (a whole bicycle given as a
    /// rider); missing values; and the validity rules of a body (mass and principal moments >= 0,
    /// [`BikeError::Invalid`] with the file and line). A broken triangle inequality is a warning in
    /// [`Rider::notes`].
    pub fn load(path: impl AsRef<Path>) -> Result<Rider, BikeError> {
        let path = path.as_ref();
        let text = crate::doc::read_text(path).map_err(|e| {
            BikeError::from(crate::doc::DocError::io(path, "read the rider file", e))
        })?;
        Rider::parse(&text, path)
    }

    /// Parse the text of a rider file; `path` is used in messages and for the name (see
    /// [`Rider::load`]).
    pub fn parse(text: &str, path: impl AsRef<Path>) -> Result<Rider, BikeError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let format = FileFormat::detect(text, path);
        if format != FileFormat::BicycleParameters {
            return Err(BikeError::NotARider {
                location: Location::new(file, None),
                why: format!(
                    "it reads as a {} bike file; a rider file is a BicycleParameters file",
                    format.name()
                ),
            });
        }
        let e = read_entries(text, path)?;
        if let Some(x) = e.list.iter().find(|x| !is_rider_symbol(&x.symbol)) {
            return Err(BikeError::NotARider {
                location: e.at(Some(x.line)),
                why: format!(
                    "`{}` is not a parameter of the rider's body; this looks like a bicycle file, to be \
                     given as the bike",
                    x.symbol
                ),
            });
        }
        let missing: Vec<String> = BODY_B
            .iter()
            .filter(|s| **s != "IByy" && e.get(s).is_none())
            .map(|s| format!("`{s}`"))
            .collect();
        if !missing.is_empty() {
            return Err(BikeError::Missing {
                location: e.at(None),
                what: "values of the rider's body".into(),
                missing,
            });
        }
        let values = BODY_B.map(|s| e.get(s).map_or((0.0, 0.0), |x| (x.value, x.sigma)));
        let body = PlanarBody::from_array(values.map(|v| v.0));
        let lines = BODY_B.map(|s| e.get(s).map(|x| x.line));
        let (violations, warnings) = check_body(&BODY_B, &body);
        if !violations.is_empty() {
            let located = violations
                .into_iter()
                .map(|mut v| {
                    let line = BODY_B
                        .iter()
                        .position(|s| *s == v.param)
                        .and_then(|k| lines[k]);
                    v.location = Some(e.at(line));
                    v
                })
                .collect();
            return Err(BikeError::Invalid(located));
        }
        let mut notes = e.notes.clone();
        for w in warnings {
            let line = w
                .param()
                .and_then(|p| BODY_B.iter().position(|s| *s == p))
                .and_then(|k| lines[k]);
            notes.push(FileNote::new(
                Severity::Warning,
                e.at(line),
                format!("rider: {w}"),
            ));
        }
        Ok(Rider {
            name: e.name.clone().unwrap_or_else(|| name_from_path(path)),
            body,
            sigmas: values.map(|v| v.1),
            path: file,
            notes,
        })
    }
}

/// The benchmark slots of B's values, in the order of [`PlanarBody::to_array`].
fn b_slots() -> [usize; 7] {
    BODY_B.map(|s| Benchmark::index_of(s).expect("a benchmark symbol"))
}

impl Bike {
    /// This bike with `rider` added to its rear frame B (see the module documentation), in the
    /// benchmark description (a JBike6 bike is converted first, with a note), named `<bike> with rider
    /// <rider>`. The uncertainties of B become the first-order combination of the bike's and the
    /// rider's, treated as independent of each other; the bike's file notes, the rider's, and a note of
    /// the addition become the new bike's [`Bike::file_notes`]. The lines of B no longer point into the
    /// bike file.
    pub fn with_rider(&self, rider: &Rider) -> Bike {
        let mut notes = self.file_notes().to_vec();
        notes.extend(rider.notes.iter().cloned());
        let path = self.source_path().unwrap_or("").to_string();
        let here = |line: Option<usize>| Location::new(path.clone(), line);
        if let Description::Jbike6(j) = &self.description {
            if j.rider.mass > 0.0 {
                notes.push(FileNote::new(
                    Severity::Warning,
                    here(self.location_of("rider.mass").and_then(|l| l.line)),
                    format!(
                        "the bike already has a rider body (`rider.mass` = {} kg); the rider of {} is \
                         added to it",
                        num(j.rider.mass),
                        rider.path
                    ),
                ));
            }
            notes.push(FileNote::new(
                Severity::Note,
                here(None),
                "the JBike6 bike is converted to the benchmark parameters, whose rear frame B the rider \
                 is added to",
            ));
        }
        let converted = self.convert_to_benchmark();
        if !converted.dropped.is_empty() {
            notes.push(FileNote::new(
                Severity::Note,
                here(None),
                format!(
                    "the uncertainties of {} have no exact counterpart in the benchmark description and \
                     are left out",
                    converted
                        .dropped
                        .iter()
                        .map(|n| format!("`{n}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        let base = converted.bike;
        let slots = b_slots();
        let mut values = base.benchmark().to_array();
        let frame = PlanarBody::from_array(slots.map(|s| values[s]));
        let sigma_of = |slot: usize| {
            base.sigma_slots()
                .iter()
                .find(|&&(s, _)| s == slot)
                .map_or(0.0, |&(_, s)| s)
        };
        let frame_sigmas = slots.map(sigma_of);
        let (combined, combined_sigmas) =
            combine_uncertain(rider.body, &rider.sigmas, frame, &frame_sigmas);
        for (k, &s) in slots.iter().enumerate() {
            values[s] = combined[k];
        }
        let mut sigmas: Vec<(usize, f64)> = base
            .sigma_slots()
            .iter()
            .filter(|(s, _)| !slots.contains(s))
            .copied()
            .collect();
        sigmas.extend(slots.iter().copied().zip(combined_sigmas));
        let name = rider
            .name
            .strip_suffix(self.name.as_str())
            .filter(|n| !n.is_empty())
            .unwrap_or(&rider.name)
            .to_string();
        notes.push(FileNote::new(
            Severity::Note,
            Location::new(rider.path.clone(), None),
            format!(
                "the rider {name} ({} kg) is added to the rear frame B ({} kg) by the parallel-axis \
                 theorem: mB = {} kg, xB = {} m, zB = {} m",
                num(rider.body.m),
                num(frame.m),
                num(combined[0]),
                num(combined[1]),
                num(combined[2])
            ),
        ));
        let mut lines: Vec<Option<usize>> = match (&self.description, &self.origin) {
            (Description::Benchmark(_), Some(o)) => o.lines.clone(),
            _ => vec![None; Benchmark::COUNT],
        };
        for &s in &slots {
            lines[s] = None;
        }
        let mut bike = Bike::new(
            format!("{} with rider {name}", self.name),
            Description::Benchmark(Benchmark::from_array(values)),
        )
        .with_sigma_slots(sigmas);
        bike.about = self.about.clone();
        if !path.is_empty() {
            bike = bike.with_origin(path, lines).with_notes(notes);
        }
        bike.rider = Some(Arc::new(Mounted {
            name,
            rider: rider.body,
            frame,
        }));
        bike
    }

    /// The rider added by [`Bike::with_rider`], with the bare rear frame, as they were added (a
    /// parameter set since changes the combined B, not these).
    pub fn rider(&self) -> Option<&Mounted> {
        self.rider.as_deref()
    }
}
