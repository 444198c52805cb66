//! `whipple simulate`: the time response of one bike at one speed as a table (CSV, JSON, Arrow):
//! of the linear model (the seed's integration cases A, B, C), exact from the matrix exponential,
//! or with `--model nonlinear` of the nonlinear Whipple bicycle (cases B and C, integrated by
//! DOP853), whose table has the linear one's columns first and the rest of its state, energy,
//! constraint residuals and normal forces after them, and ends at a fall.

use super::format::parse_speed;
use anyhow::{Context, Result, anyhow};
use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use clap::ValueEnum;
use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use whipple::benchmark::Benchmark;
use whipple::control::simulate::{Case, Response, ResponseError, Sample, Simulation, Torque};
use whipple::linear::Matrices;
use whipple::nonlinear::Whipple;
use whipple::nonlinear::simulate::{NonlinearRunError, Run, Tolerances};
use whipple::output::ipc::IpcFileWriter;

/// The simulation flags, shared with `plot simulate`.
#[derive(Debug, Clone, clap::Args)]
pub struct SimArgs {
    /// The forward speed v (m/s)
    #[arg(short = 's', long, value_name = "V", value_parser = parse_speed, allow_hyphen_values = true)]
    pub speed: f64,
    /// The initial state: KEY=VALUE pairs, comma-separated, of lean (rad), steer (rad), lean-rate
    /// (rad/s), steer-rate (rad/s); the others 0 (e.g. lean-rate=0.5)
    #[arg(long, value_name = "KEY=VALUE,…", value_parser = parse_initial, default_value = "lean=0")]
    pub initial: [f64; 4],
    /// Case B: a torque input at t = 0, KIND=step:SIZE (N m) or KIND=impulse:SIZE (N m s), KIND steer
    /// or lean; comma-separated or repeated (e.g. steer=step:1)
    #[arg(long, value_name = "KIND=step:SIZE|impulse:SIZE", value_parser = parse_torque, action = clap::ArgAction::Append)]
    pub torque: Vec<Vec<(bool, Torque)>>,
    /// Case B closed loop: the state feedback T_delta = -K x, K1,K2,K3,K4 over [phi, delta, phidot,
    /// deltadot]
    #[arg(long, value_name = "K1,K2,K3,K4", value_parser = parse_gain, allow_hyphen_values = true)]
    pub gain: Option<[f64; 4]>,
    /// Case A: the steer angle given, a step at t = 0: step:ANGLE (rad); only the lean is integrated
    #[arg(long, value_name = "step:ANGLE", value_parser = parse_steer_angle, allow_hyphen_values = true)]
    pub steer_angle: Option<f64>,
    /// The duration T (s)
    #[arg(long, value_name = "T", value_parser = parse_positive)]
    pub duration: f64,
    /// The sample step DT (s): samples at 0, DT, 2 DT, … up to T (at most 10^7 samples)
    #[arg(long, value_name = "DT", value_parser = parse_positive)]
    pub step: f64,
    /// The nonlinear model's integrator (DOP853): its relative tolerance, on every component of the
    /// state (--model nonlinear only) [default: 1e-12]
    #[arg(long, value_name = "RTOL", value_parser = parse_tolerance)]
    pub rtol: Option<f64>,
    /// The nonlinear model's integrator (DOP853): its absolute tolerance, in the state's units (rad,
    /// rad/s, m, m/s) (--model nonlinear only) [default: 1e-12]
    #[arg(long, value_name = "ATOL", value_parser = parse_tolerance)]
    pub atol: Option<f64>,
}

/// The model a response is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Model {
    /// The linear model (Meijaard et al. 2007), exact from the matrix exponential
    Linear,
    /// The nonlinear Whipple bicycle (Kane's method), integrated by DOP853 to --rtol and --atol;
    /// a fall (|lean| reaching π/2, a wheel leaving the ground) ends the table
    Nonlinear,
}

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
    sim: SimArgs,
    /// The model simulated
    #[arg(long, value_enum, default_value_t = Model::Linear)]
    model: Model,
    /// Output format
    #[arg(short = 'f', long, value_enum, default_value_t = Format::Csv)]
    format: Format,
    /// Write to this file instead of standard output (required for arrow)
    #[arg(short = 'o', long)]
    out: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    /// Comma-separated values with a header row, full precision
    Csv,
    /// A JSON array of rows, full precision
    Json,
    /// An Arrow IPC file (needs --out), units in the field metadata
    Arrow,
}

fn parse_f64(s: &str, what: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{what} `{s}` is not a number"))?;
    if !x.is_finite() {
        return Err(format!("{what} `{s}` must be a finite number"));
    }
    Ok(x)
}

/// The largest tolerance taken: a relative error of 1 is no error control.
const MAX_TOLERANCE: f64 = 0.1;

fn parse_tolerance(s: &str) -> Result<f64, String> {
    let x = parse_f64(s, "the tolerance")?;
    if !(x > 0.0 && x <= MAX_TOLERANCE) {
        return Err(format!(
            "the tolerance `{s}` must be greater than 0 and at most {MAX_TOLERANCE}"
        ));
    }
    Ok(x)
}

fn parse_positive(s: &str) -> Result<f64, String> {
    let x = parse_f64(s, "the time")?;
    if x <= 0.0 {
        return Err(format!("the time `{s}` must be greater than 0 s"));
    }
    Ok(x)
}

const INITIAL_KEYS: [&str; 4] = ["lean", "steer", "lean-rate", "steer-rate"];

fn parse_initial(s: &str) -> Result<[f64; 4], String> {
    let mut x = [0.0; 4];
    for pair in s.split(',') {
        let (key, value) = pair.split_once('=').ok_or_else(|| {
            format!(
                "`{pair}` is not KEY=VALUE (keys: {})",
                INITIAL_KEYS.join(", ")
            )
        })?;
        let i = INITIAL_KEYS
            .iter()
            .position(|k| *k == key.trim())
            .ok_or_else(|| {
                format!(
                    "unknown key `{key}`: the keys are {}",
                    INITIAL_KEYS.join(", ")
                )
            })?;
        x[i] = parse_f64(value, key.trim())?;
    }
    Ok(x)
}

fn parse_input(s: &str, what: &str) -> Result<Torque, String> {
    let (kind, size) = s
        .split_once(':')
        .ok_or_else(|| format!("`{s}` is not step:SIZE or impulse:SIZE"))?;
    let size = parse_f64(size, what)?;
    match kind.trim() {
        "step" => Ok(Torque::Step(size)),
        "impulse" => Ok(Torque::Impulse(size)),
        k => Err(format!(
            "unknown input `{k}`: use step:SIZE or impulse:SIZE"
        )),
    }
}

/// `steer=step:1,lean=impulse:0.5` → (is steer, torque) pairs.
fn parse_torque(s: &str) -> Result<Vec<(bool, Torque)>, String> {
    s.split(',')
        .map(|pair| {
            let (kind, input) = pair
                .split_once('=')
                .ok_or_else(|| format!("`{pair}` is not steer=… or lean=…"))?;
            let steer = match kind.trim() {
                "steer" => true,
                "lean" => false,
                k => {
                    return Err(format!(
                        "unknown torque `{k}`: the torques are steer and lean"
                    ));
                }
            };
            Ok((steer, parse_input(input, "the torque")?))
        })
        .collect()
}

fn parse_gain(s: &str) -> Result<[f64; 4], String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 4 {
        return Err(format!(
            "`{s}` has {} numbers: the gain is a 1×4 row K1,K2,K3,K4",
            parts.len()
        ));
    }
    let mut k = [0.0; 4];
    for (k, p) in k.iter_mut().zip(parts) {
        *k = parse_f64(p, "the gain entry")?;
    }
    Ok(k)
}

fn parse_steer_angle(s: &str) -> Result<f64, String> {
    match parse_input(s, "the steer angle")? {
        Torque::Step(x) => Ok(x),
        Torque::Impulse(_) => Err(format!(
            "`{s}`: the steer angle is given as step:ANGLE (an impulse of an angle has no meaning here)"
        )),
    }
}

impl SimArgs {
    /// The simulation the flags describe, prepared for the bike with matrices `m`.
    pub fn prepare(&self, m: &Matrices) -> Result<(Simulation, Response)> {
        let mut sim = Simulation {
            speed: self.speed,
            initial: self.initial,
            gain: self.gain,
            steer_angle: self.steer_angle,
            duration: self.duration,
            step: self.step,
            ..Default::default()
        };
        for (steer, t) in self.torque.iter().flatten() {
            let (slot, name) = if *steer {
                (&mut sim.steer_torque, "steer")
            } else {
                (&mut sim.lean_torque, "lean")
            };
            if slot.replace(*t).is_some() {
                return Err(anyhow!(
                    "--torque: the {name} torque is given twice: give each torque once"
                ));
            }
        }
        let response = sim.prepare(m).map_err(|e| {
            anyhow!(
                "--speed {} --duration {} --step {}: {e}",
                self.speed,
                self.duration,
                self.step
            )
        })?;
        Ok((sim, response))
    }

    /// The integrator's tolerances: `--rtol` and `--atol` for the nonlinear model, refused for the
    /// linear one (exact, nothing to tolerate).
    pub fn tolerances(&self, nonlinear: bool) -> Result<Tolerances> {
        if !nonlinear {
            for (flag, x) in [("--rtol", self.rtol), ("--atol", self.atol)] {
                if let Some(x) = x {
                    anyhow::bail!(
                        "{flag} {x:e}: the tolerances are the nonlinear integrator's; the linear model \
                         is exact (the matrix exponential) and takes none: give --model nonlinear, or \
                         leave out {flag}"
                    );
                }
            }
        }
        Ok(Tolerances {
            rtol: self.rtol.unwrap_or(Tolerances::FINE.rtol),
            atol: self.atol.unwrap_or(Tolerances::FINE.atol),
        })
    }

    /// Refuses case A for the nonlinear model, before the linear checks (which would take it).
    pub fn check_nonlinear(&self) -> Result<()> {
        if let Some(d) = self.steer_angle {
            anyhow::bail!(
                "--steer-angle step:{d} with --model nonlinear: {}",
                NonlinearRunError::CaseA
            );
        }
        Ok(())
    }

    /// The nonlinear run of `sim` (checked by [`SimArgs::prepare`]) on the bike `b`.
    pub fn nonlinear(&self, b: &Benchmark, sim: &Simulation) -> Result<(Whipple, Run)> {
        let shown: Vec<String> = INITIAL_KEYS
            .iter()
            .zip(self.initial)
            .filter(|(_, x)| *x != 0.0)
            .map(|(k, x)| format!("{k}={x}"))
            .collect();
        let initial = if shown.is_empty() {
            "lean=0".to_string()
        } else {
            shown.join(",")
        };
        super::nonlinear::run(b, sim, self.tolerances(true)?, &initial)
    }
}

/// The subtitle of `plot simulate`: the speed, the case and its input, the initial state.
pub fn describe(sim: &Simulation) -> String {
    let mut parts = vec![format!("v = {} m/s", sim.speed)];
    let init: Vec<String> = [
        ("lean", "rad"),
        ("steer", "rad"),
        ("lean rate", "rad/s"),
        ("steer rate", "rad/s"),
    ]
    .iter()
    .zip(sim.initial)
    .filter(|(_, x)| *x != 0.0)
    .map(|((k, unit), x)| format!("{k} {x} {unit}"))
    .collect();
    if !init.is_empty() {
        parts.push(format!("initial {}", init.join(", ")));
    }
    let torque = |name: &str, t: Option<Torque>| match t {
        Some(Torque::Step(x)) => Some(format!("{name} torque step {x} N m")),
        Some(Torque::Impulse(x)) => Some(format!("{name} torque impulse {x} N m s")),
        None => None,
    };
    parts.extend(torque("steer", sim.steer_torque));
    parts.extend(torque("lean", sim.lean_torque));
    if let Some(k) = sim.gain {
        parts.push(format!(
            "T_δ = −K x, K = [{}, {}, {}, {}]",
            k[0], k[1], k[2], k[3]
        ));
    }
    if let Some(d) = sim.steer_angle {
        parts.push(format!("case A: steer angle step {d} rad"));
    } else if sim.case() == Case::C {
        parts.push("case C: no input".to_string());
    }
    parts.join(",  ")
}

/// The table's columns: name, unit, description.
pub fn columns(sim: &Simulation) -> Vec<(&'static str, &'static str, &'static str)> {
    let case_a = sim.case() == Case::A;
    let mut c = vec![
        ("t", "s", "time"),
        ("phi", "rad", "lean angle"),
        (
            "delta",
            "rad",
            if case_a {
                "steer angle (the given input, case A)"
            } else {
                "steer angle"
            },
        ),
        ("phidot", "rad/s", "lean rate"),
        ("deltadot", "rad/s", "steer rate"),
    ];
    if !case_a {
        c.push((
            "T_delta",
            "N m",
            "steer torque: the step's size less K x (an impulse acts at t = 0 alone)",
        ));
        if sim.lean_torque.is_some() {
            c.push((
                "T_phi",
                "N m",
                "lean torque: the step's size (an impulse acts at t = 0 alone)",
            ));
        }
    }
    c
}

/// The nonlinear table's columns: the linear table's (cases B, C), then the rest of the state and
/// what a sample reports beyond it.
pub fn nonlinear_columns(sim: &Simulation) -> Vec<(&'static str, &'static str, &'static str)> {
    let mut c = columns(sim);
    c.extend(super::nonlinear::COLUMNS);
    c
}

/// The rows of a table, in order.
enum Rows<'a> {
    /// The linear response.
    Linear(&'a Response),
    /// A nonlinear run (T_phi a column where `lean`).
    Nonlinear {
        model: &'a Whipple,
        run: &'a Run,
        lean: bool,
    },
}

impl Rows<'_> {
    /// Calls `f` with each row's first `n` values, in order, stopping at its first error.
    fn for_each(&self, n: usize, mut f: impl FnMut(&[f64]) -> Result<()>) -> Result<()> {
        match self {
            Rows::Linear(r) => r.for_each(|s| f(&values(s, n)[..n])).map_err(sink),
            Rows::Nonlinear { model, run, lean } => {
                let mut row = Vec::with_capacity(n);
                for (t, y) in run.t.iter().zip(&run.states) {
                    super::nonlinear::row(model, run, *t, y, *lean, &mut row)?;
                    f(&row)?;
                }
                Ok(())
            }
        }
    }
}

fn values(s: &Sample, n: usize) -> [f64; 7] {
    let v = [
        s.t,
        s.x[0],
        s.x[1],
        s.x[2],
        s.x[3],
        s.steer_torque,
        s.lean_torque,
    ];
    debug_assert!(n <= 7);
    v.map(|x| x + 0.0)
}

const BATCH: usize = 65_536;

pub fn run(mut args: Args) -> Result<()> {
    // Written whole or not at all: to a temporary name beside --out, renamed once complete.
    let out = args.out.take();
    let fell = super::staged(out.as_deref(), |path| {
        args.out = path.map(Path::to_path_buf);
        run_to(args)
    })?;
    // A fall is a result, not an error: the table up to it is written, and this says so.
    if let Some(note) = fell {
        eprintln!("note: {note}");
    }
    Ok(())
}

/// Writes the table; returns the note of a fall, if the nonlinear bike fell.
fn run_to(args: Args) -> Result<Option<String>> {
    let bike = super::load_bike(&args.bike, args.rider.as_deref(), &args.edits)?;
    let b = bike.benchmark();
    let m = Matrices::from_benchmark(&b);
    if args.format == Format::Arrow && args.out.is_none() {
        anyhow::bail!("`--format arrow` writes a binary file: give it with `--out FILE`");
    }
    let nonlinear = args.model == Model::Nonlinear;
    args.sim.tolerances(nonlinear)?;
    if nonlinear {
        args.sim.check_nonlinear()?;
    }
    let (sim, response) = args.sim.prepare(&m)?;
    let name = args.edits.titled(&bike.name);
    let mut fell = None;
    let owned;
    let (rows, cols, schema) = if nonlinear {
        owned = args.sim.nonlinear(&b, &sim)?;
        let (model, run) = (&owned.0, &owned.1);
        fell = super::nonlinear::fall_note(run, "the table");
        let cols = nonlinear_columns(&sim);
        let mut schema = metadata(&name, &sim);
        schema.extend(super::nonlinear::metadata(run, args.sim.tolerances(true)?));
        let rows = Rows::Nonlinear {
            model,
            run,
            lean: sim.lean_torque.is_some(),
        };
        (rows, cols, schema)
    } else {
        (
            Rows::Linear(&response),
            columns(&sim),
            metadata(&name, &sim),
        )
    };
    write(&args, &rows, &cols, schema)?;
    Ok(fell)
}

/// Writes the table of `rows` in the format and to the place `args` ask.
fn write(
    args: &Args,
    rows: &Rows,
    cols: &[(&str, &str, &str)],
    meta: HashMap<String, String>,
) -> Result<()> {
    let n = cols.len();
    let target = match &args.out {
        Some(path) => path.display().to_string(),
        None => "to standard output".to_string(),
    };
    if let (Format::Arrow, Some(path)) = (args.format, &args.out) {
        let schema = schema(cols, meta);
        let mut w = IpcFileWriter::create(path, &schema)?;
        let mut buf: Vec<Vec<f64>> = vec![Vec::with_capacity(BATCH); n];
        let flush = |buf: &mut Vec<Vec<f64>>, w: &mut IpcFileWriter| -> Result<()> {
            let arrays: Vec<ArrayRef> = buf
                .iter_mut()
                .map(|c| Arc::new(Float64Array::from(std::mem::take(c))) as ArrayRef)
                .collect();
            w.write(&RecordBatch::try_new(schema.clone(), arrays)?)?;
            Ok(())
        };
        rows.for_each(n, |row| -> Result<()> {
            for (c, x) in buf.iter_mut().zip(row) {
                c.push(*x);
            }
            if buf[0].len() == BATCH {
                flush(&mut buf, &mut w)?;
            }
            Ok(())
        })?;
        if !buf[0].is_empty() {
            flush(&mut buf, &mut w)?;
        }
        w.finish()?;
        return Ok(());
    }
    let mut out: Box<dyn Write> = match &args.out {
        Some(path) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(path)
                .with_context(|| format!("cannot write {}", path.display()))?,
        )),
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    write_text(&mut out, rows, cols, args.format)
        .and_then(|()| Ok(out.flush()?))
        .with_context(|| format!("cannot write {target}"))
}

fn sink(e: ResponseError<anyhow::Error>) -> anyhow::Error {
    match e {
        ResponseError::Simulate(e) => anyhow!(e),
        ResponseError::Sink(e) => e,
    }
}

fn write_text(
    out: &mut dyn Write,
    rows: &Rows,
    cols: &[(&str, &str, &str)],
    format: Format,
) -> Result<()> {
    let n = cols.len();
    let mut line = String::new();
    match format {
        Format::Csv => {
            let names: Vec<&str> = cols.iter().map(|c| c.0).collect();
            writeln!(out, "{}", names.join(","))?;
        }
        _ => out.write_all(b"[")?,
    }
    let mut first = true;
    rows.for_each(n, |v| -> Result<()> {
        line.clear();
        if format == Format::Csv {
            for (i, x) in v.iter().enumerate() {
                if i > 0 {
                    line.push(',');
                }
                line.push_str(&x.to_string());
            }
            line.push('\n');
        } else {
            line.push_str(if first { "\n  {" } else { ",\n  {" });
            for (i, (c, x)) in cols.iter().zip(v).enumerate() {
                if i > 0 {
                    line.push_str(", ");
                }
                line.push_str(&format!("\"{}\": {}", c.0, serde_json::to_string(x)?));
            }
            line.push('}');
        }
        first = false;
        out.write_all(line.as_bytes())?;
        Ok(())
    })?;
    if format == Format::Json {
        out.write_all(b"\n]\n")?;
    }
    Ok(())
}

/// The schema metadata of every table: the bike, the speed, the case, whipple's version.
fn metadata(name: &str, sim: &Simulation) -> HashMap<String, String> {
    let case = match sim.case() {
        Case::A => "A",
        Case::B => "B",
        Case::C => "C",
    };
    HashMap::from([
        ("bike".to_string(), name.to_string()),
        ("speed".to_string(), sim.speed.to_string()),
        ("case".to_string(), case.to_string()),
        ("whipple".to_string(), env!("CARGO_PKG_VERSION").to_string()),
    ])
}

fn schema(cols: &[(&str, &str, &str)], meta: HashMap<String, String>) -> SchemaRef {
    let fields: Vec<Field> = cols
        .iter()
        .map(|(c, unit, desc)| {
            Field::new(*c, DataType::Float64, false).with_metadata(HashMap::from([
                ("unit".to_string(), unit.to_string()),
                ("description".to_string(), desc.to_string()),
            ]))
        })
        .collect();
    Arc::new(Schema::new_with_metadata(fields, meta))
}
