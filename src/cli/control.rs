//! `whipple control`: the control view of one bike at one speed (the seed's JBike6Control): the state
//! space, the transfer function from one input to one output, its poles, zeros and DC gain, and the
//! weave's period and lean–steer phase lag.

use super::format::{full, parse_speed};
use anyhow::Result;
use clap::ValueEnum;
use serde::Serialize;
use std::fmt::Write;
use std::path::{Path, PathBuf};
use whipple::control::{self, C64, DcGain, Input, Output, TransferFunction};
use whipple::linear::Matrices;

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
    /// The forward speed v (m/s)
    #[arg(short = 's', long, value_name = "V", value_parser = parse_speed, allow_hyphen_values = true)]
    speed: f64,
    /// The input: a torque of the state space u = [T_phi, T_delta], or the steer angle (case A: the
    /// lean equation alone, the steer angle given)
    #[arg(long, value_enum, default_value_t = InputArg::SteerTorque)]
    input: InputArg,
    /// The output
    #[arg(long, value_enum, default_value_t = OutputArg::Lean)]
    output: OutputArg,
    /// Output format (csv and arrow only with --bode; arrow needs --out)
    #[arg(short = 'f', long, value_enum, default_value_t = Format::Text)]
    format: Format,
    /// The frequency response instead: FROM:TO:COUNT frequencies in rad/s (not Hz), log-spaced,
    /// FROM > 0; a table omega (rad/s), magnitude_db (dB), phase_deg (deg, continuous along
    /// frequency)
    #[arg(long, value_name = "FROM:TO:COUNT", value_parser = super::bode::parse_bode, allow_hyphen_values = true)]
    bode: Option<super::bode::BodeList>,
    /// With --bode: write the table to this file instead of standard output
    #[arg(short = 'o', long, value_name = "FILE", requires = "bode")]
    out: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum InputArg {
    /// The steer torque T_delta (N m)
    SteerTorque,
    /// The lean torque T_phi (N m)
    LeanTorque,
    /// The steer angle delta (rad): case A, state [phi, phidot], input [delta, deltadot, deltaddot]
    SteerAngle,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OutputArg {
    /// The lean angle phi (rad)
    Lean,
    /// The steer angle delta (rad)
    Steer,
    /// The lean rate phidot (rad/s)
    LeanRate,
    /// The steer rate deltadot (rad/s)
    SteerRate,
}

impl InputArg {
    /// The engine's input.
    pub fn input(self) -> Input {
        match self {
            InputArg::SteerTorque => Input::SteerTorque,
            InputArg::LeanTorque => Input::LeanTorque,
            InputArg::SteerAngle => Input::SteerAngle,
        }
    }
}

impl OutputArg {
    /// The engine's output.
    pub fn output(self) -> Output {
        match self {
            OutputArg::Lean => Output::Lean,
            OutputArg::Steer => Output::Steer,
            OutputArg::LeanRate => Output::LeanRate,
            OutputArg::SteerRate => Output::SteerRate,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    /// Aligned text, full precision
    Text,
    /// One JSON object, full precision (with --bode: an array of rows)
    Json,
    /// With --bode: comma-separated values with a header row, full precision
    Csv,
    /// With --bode: an Arrow IPC file (needs --out), units in the field metadata
    Arrow,
}

#[derive(Debug, Serialize)]
struct Complex {
    re: f64,
    im: f64,
}

fn complex(z: &C64) -> Complex {
    Complex {
        re: z.re + 0.0,
        im: z.im + 0.0,
    }
}

#[derive(Debug, Serialize)]
#[serde(untagged)]
enum JsonGain {
    Finite(f64),
    Word(&'static str),
}

#[derive(Debug, Serialize)]
#[allow(non_snake_case)]
struct Report {
    name: String,
    /// The parameters `--set` changed from the bike file's values (absent without `--set`).
    #[serde(skip_serializing_if = "Option::is_none")]
    set: Option<std::collections::BTreeMap<String, f64>>,
    /// The same for the text output: `c = 0.1, lam_deg = 20`.
    #[serde(skip)]
    changed: Option<String>,
    speed: f64,
    input: Input,
    output: Output,
    state: &'static [&'static str],
    inputs: &'static [&'static str],
    A: Vec<Vec<f64>>,
    B: Vec<Vec<f64>>,
    C: Vec<Vec<f64>>,
    D: Vec<Vec<f64>>,
    numerator: Vec<f64>,
    denominator: Vec<f64>,
    poles: Vec<Complex>,
    zeros: Vec<Complex>,
    dc_gain: JsonGain,
    right_half_plane_zeros: Vec<Complex>,
    #[serde(skip_serializing_if = "Option::is_none")]
    weave_period: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    weave_phase_lag_deg: Option<f64>,
}

pub fn run(mut args: Args) -> Result<()> {
    // Written whole or not at all: to a temporary name beside --out, renamed once complete.
    let out = args.out.take();
    super::staged(out.as_deref(), |path| {
        args.out = path.map(Path::to_path_buf);
        run_to(args)
    })
}

fn run_to(args: Args) -> Result<()> {
    if args.bode.is_none() && matches!(args.format, Format::Csv | Format::Arrow) {
        anyhow::bail!(
            "`--format {}` is a table format: give it with `--bode FROM:TO:COUNT` (the control view itself is text or json)",
            if args.format == Format::Csv {
                "csv"
            } else {
                "arrow"
            }
        );
    }
    let bike = super::load_bike(&args.bike, args.rider.as_deref(), &args.edits)?;
    let m = Matrices::from_benchmark(&bike.benchmark());
    let (input, output) = (args.input.input(), args.output.output());
    let tf = control::transfer_function(&m, args.speed, input, output)?;
    if let Some(list) = args.bode {
        use super::bode::BodeFormat;
        let format = match args.format {
            Format::Text => BodeFormat::Text,
            Format::Json => BodeFormat::Json,
            Format::Csv => BodeFormat::Csv,
            Format::Arrow => BodeFormat::Arrow,
        };
        return super::bode::write(
            &tf,
            &args.edits.titled(&bike.name),
            list,
            format,
            args.out.as_deref(),
        );
    }
    let weave = control::weave(&m, args.speed);
    let case_a = input == Input::SteerAngle;
    let ss = tf.state_space.clone();
    let report = Report {
        name: bike.name.clone(),
        set: args.edits.json(),
        changed: args.edits.describe(),
        speed: args.speed + 0.0,
        input,
        output,
        state: if case_a {
            &["phi", "phidot"]
        } else {
            &["phi", "delta", "phidot", "deltadot"]
        },
        inputs: if case_a {
            &["delta", "deltadot", "deltaddot"]
        } else {
            &["T_phi", "T_delta"]
        },
        A: ss.A,
        B: ss.B,
        C: ss.C,
        D: ss.D,
        numerator: tf.numerator.clone(),
        denominator: tf.denominator.clone(),
        poles: tf.poles.iter().map(complex).collect(),
        zeros: tf.zeros.iter().map(complex).collect(),
        dc_gain: match tf.dc_gain() {
            DcGain::Finite(x) => JsonGain::Finite(x),
            DcGain::Infinite => JsonGain::Word("infinite"),
            DcGain::Undefined => JsonGain::Word("undefined"),
        },
        right_half_plane_zeros: tf.right_half_plane_zeros().iter().map(complex).collect(),
        weave_period: weave.map(|w| w.period),
        weave_phase_lag_deg: weave.map(|w| w.phase_lag.to_degrees() + 0.0),
    };
    match args.format {
        Format::Json => super::out(&format!(
            "{}\n",
            super::format::without_negative_zeros(&serde_json::to_string_pretty(&report)?)
        )),
        Format::Text => super::out(&text(&report, &tf)),
        Format::Csv | Format::Arrow => unreachable!("refused above without --bode"),
    }
}

fn name_of_input(i: Input) -> &'static str {
    match i {
        Input::SteerTorque => "steer-torque (T_delta, N m)",
        Input::LeanTorque => "lean-torque (T_phi, N m)",
        Input::SteerAngle => "steer-angle (delta, rad; case A: the lean equation alone)",
    }
}

fn name_of_output(o: Output) -> &'static str {
    match o {
        Output::Lean => "lean (phi, rad)",
        Output::Steer => "steer (delta, rad)",
        Output::LeanRate => "lean-rate (phidot, rad/s)",
        Output::SteerRate => "steer-rate (deltadot, rad/s)",
    }
}

fn rows(name: &str, m: &[Vec<f64>]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{name} =");
    for row in m {
        let cells: Vec<String> = row.iter().map(|x| format!("{:>24}", full(*x))).collect();
        let _ = writeln!(s, "    {}", cells.join(" "));
    }
    s
}

fn complex_list(s: &mut String, title: &str, zs: &[Complex]) {
    let _ = writeln!(s, "{title}:");
    if zs.is_empty() {
        let _ = writeln!(s, "    none");
    }
    for z in zs {
        let _ = writeln!(s, "    {:>24} {:>24}i", full(z.re), sign_full(z.im));
    }
}

fn sign_full(x: f64) -> String {
    if x < 0.0 {
        format!("- {}", full(-x))
    } else {
        format!("+ {}", full(x))
    }
}

fn coefficients(c: &[f64]) -> String {
    let cells: Vec<String> = c.iter().map(|x| full(*x)).collect();
    format!("[{}]", cells.join(", "))
}

fn text(r: &Report, tf: &TransferFunction) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "name = {}", super::format::shown(&r.name));
    if let Some(d) = &r.changed {
        let _ = writeln!(s, "set = {d} (by --set: not the bike file's values)");
    }
    let _ = writeln!(s, "speed = {} m/s", full(r.speed));
    let _ = writeln!(s, "input = {}", name_of_input(r.input));
    let _ = writeln!(s, "output = {}", name_of_output(r.output));
    let _ = writeln!(
        s,
        "convention: benchmark (lean and steer right positive); x' = A x + B u, y = C x + D u"
    );
    let _ = writeln!(
        s,
        "state x = [{}], input u = [{}]",
        r.state.join(", "),
        r.inputs.join(", ")
    );
    let _ = writeln!(s);
    s += &rows("A", &r.A);
    s += &rows("B", &r.B);
    s += &rows("C", &r.C);
    s += &rows("D", &r.D);
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "transfer function = numerator(s) / denominator(s), coefficients in ascending powers of s:"
    );
    let _ = writeln!(s, "    numerator   = {}", coefficients(&r.numerator));
    let _ = writeln!(s, "    denominator = {}", coefficients(&r.denominator));
    complex_list(&mut s, "poles (1/s)", &r.poles);
    complex_list(&mut s, "zeros (1/s)", &r.zeros);
    let _ = writeln!(
        s,
        "dc gain = {}",
        match tf.dc_gain() {
            DcGain::Finite(x) => full(x),
            DcGain::Infinite => "infinite (a pole at s = 0)".into(),
            DcGain::Undefined => "undefined (a pole and a zero at s = 0)".into(),
        }
    );
    let _ = writeln!(
        s,
        "right-half-plane zeros = {}",
        match r.right_half_plane_zeros.len() {
            0 => "none".to_string(),
            n => format!("{n} (non-minimum phase)"),
        }
    );
    match (r.weave_period, r.weave_phase_lag_deg) {
        (Some(t), Some(lag)) => {
            let _ = writeln!(s, "weave period = {} s", full(t));
            let _ = writeln!(
                s,
                "weave phase lag = {} deg (the steer behind the lean; positive: the steer lags)",
                full(lag)
            );
        }
        _ => {
            let _ = writeln!(
                s,
                "weave period = none (no oscillatory weave at this speed)"
            );
        }
    }
    s
}
