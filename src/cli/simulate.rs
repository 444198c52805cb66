//! `whipple simulate`: the time response of the linear model of one bike at one speed (the seed's
//! integration cases A, B, C), exact from the matrix exponential, as a table (CSV, JSON, Arrow).

use super::format::parse_speed;
use anyhow::{Context, Result, anyhow};
use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use clap::ValueEnum;
use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use whipple::control::simulate::{Case, Response, ResponseError, Sample, Simulation, Torque};
use whipple::linear::Matrices;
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
    super::staged(out.as_deref(), |path| {
        args.out = path.map(Path::to_path_buf);
        run_to(args)
    })
}

fn run_to(args: Args) -> Result<()> {
    let bike = super::load_bike(&args.bike, args.rider.as_deref(), &args.edits)?;
    let m = Matrices::from_benchmark(&bike.benchmark());
    if args.format == Format::Arrow && args.out.is_none() {
        anyhow::bail!("`--format arrow` writes a binary file: give it with `--out FILE`");
    }
    let (sim, response) = args.sim.prepare(&m)?;
    let cols = columns(&sim);
    let n = cols.len();
    let target = match &args.out {
        Some(path) => path.display().to_string(),
        None => "to standard output".to_string(),
    };
    if let (Format::Arrow, Some(path)) = (args.format, &args.out) {
        let schema = schema(&cols, &args.edits.titled(&bike.name), &sim);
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
        response
            .for_each(|s| -> Result<()> {
                for (c, x) in buf.iter_mut().zip(values(s, n)) {
                    c.push(x);
                }
                if buf[0].len() == BATCH {
                    flush(&mut buf, &mut w)?;
                }
                Ok(())
            })
            .map_err(sink)?;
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
    write_text(&mut out, &response, &cols, args.format)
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
    response: &Response,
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
    response
        .for_each(|s| -> Result<()> {
            line.clear();
            let v = values(s, n);
            if format == Format::Csv {
                for (i, x) in v[..n].iter().enumerate() {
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
                    line.push_str(&format!("\"{}\": {}", c.0, serde_json::to_string(&x)?));
                }
                line.push('}');
            }
            first = false;
            out.write_all(line.as_bytes())?;
            Ok(())
        })
        .map_err(sink)?;
    if format == Format::Json {
        out.write_all(b"\n]\n")?;
    }
    Ok(())
}

fn schema(cols: &[(&str, &str, &str)], name: &str, sim: &Simulation) -> SchemaRef {
    let fields: Vec<Field> = cols
        .iter()
        .map(|(c, unit, desc)| {
            Field::new(*c, DataType::Float64, false).with_metadata(HashMap::from([
                ("unit".to_string(), unit.to_string()),
                ("description".to_string(), desc.to_string()),
            ]))
        })
        .collect();
    let case = match sim.case() {
        Case::A => "A",
        Case::B => "B",
        Case::C => "C",
    };
    Arc::new(Schema::new_with_metadata(
        fields,
        HashMap::from([
            ("bike".to_string(), name.to_string()),
            ("speed".to_string(), sim.speed.to_string()),
            ("case".to_string(), case.to_string()),
            ("whipple".to_string(), env!("CARGO_PKG_VERSION").to_string()),
        ]),
    ))
}
