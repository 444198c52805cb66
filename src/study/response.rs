//! `[analysis] control` and `[analysis] simulate`: the control and kick-response columns of a study
//! (`control::ControlSpec`, `control::KickSpec`), each key checked.

use crate::analysis::MAX_SPEED;
use crate::control::kick::MAX_DURATION;
use crate::control::{ControlSpec, Input, KickSpec, Output};
use crate::doc::{DocError, Item, Table};

/// A speed within ±[`MAX_SPEED`].
pub(super) fn speed(t: &Table<'_, '_>) -> Result<f64, DocError> {
    let v = t.f64("speed")?;
    if v.abs() > MAX_SPEED {
        return Err(t.require("speed")?.error(format!(
            "speeds must be within ±{MAX_SPEED} m/s, where the exact results are checked"
        )));
    }
    Ok(v)
}

/// The name `key` of `t` among `named` (`default` when absent).
fn named<T: Copy>(
    t: &Table<'_, '_>,
    key: &str,
    named: &[(&str, T)],
    default: T,
) -> Result<T, DocError> {
    let Some(item) = t.get(key) else {
        return Ok(default);
    };
    let name = item.as_str()?;
    named
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, x)| *x)
        .ok_or_else(|| {
            let names: Vec<String> = named.iter().map(|(n, _)| format!("\"{n}\"")).collect();
            item.error(format!("must be one of {}", names.join(", ")))
        })
}

/// `control = { speed, input = "steer-torque", output = "lean", lean_acceleration_torque = false }`.
pub(super) fn parse_control(item: &Item<'_, '_>) -> Result<ControlSpec, DocError> {
    let t = item.as_table()?;
    t.check_keys(&["speed", "input", "output", "lean_acceleration_torque"])?;
    let spec = ControlSpec {
        speed: speed(&t)?,
        input: named(&t, "input", &Input::NAMED, Input::SteerTorque)?,
        output: named(&t, "output", &Output::NAMED, Output::Lean)?,
        lean_acceleration_torque: match t.get("lean_acceleration_torque") {
            Some(i) => i.as_bool()?,
            None => false,
        },
    };
    if spec.input == Input::SteerAngle && matches!(spec.output, Output::Steer | Output::SteerRate) {
        let item = t.require("output")?;
        return Err(item.error(
            "the steer angle is the input of case A (`input = \"steer-angle\"`), whose outputs are \"lean\" and \"lean-rate\"",
        ));
    }
    Ok(spec)
}

/// The keys of `simulate.initial`, in state order [φ, δ, φ̇, δ̇] (`-` also accepted for `_`).
const INITIAL_KEYS: [&str; 4] = ["lean", "steer", "lean_rate", "steer_rate"];

/// `simulate = { speed, initial = { lean, steer, lean_rate, steer_rate }, duration }`.
pub(super) fn parse_simulate(item: &Item<'_, '_>) -> Result<KickSpec, DocError> {
    let t = item.as_table()?;
    t.check_keys(&["speed", "initial", "duration"])?;
    let v = speed(&t)?;
    let init_item = t.require("initial")?;
    let initial = initial(&init_item)?;
    let d_item = t.require("duration")?;
    let duration = d_item.as_f64()?;
    if !(duration > 0.0 && duration <= MAX_DURATION) {
        return Err(d_item.error(format!(
            "must be greater than 0 and at most {MAX_DURATION} (s)"
        )));
    }
    Ok(KickSpec {
        speed: v,
        initial,
        duration,
    })
}

/// `initial = { lean, steer, lean_rate, steer_rate }` ([φ, δ, φ̇, δ̇], rad and rad/s; the others 0),
/// not all zero.
pub(super) fn initial(init_item: &Item<'_, '_>) -> Result<[f64; 4], DocError> {
    let init = init_item.as_table()?;
    let dashed = ["lean", "steer", "lean-rate", "steer-rate"];
    let mut allowed: Vec<&str> = INITIAL_KEYS.to_vec();
    allowed.extend(&dashed[2..]);
    init.check_keys(&allowed)?;
    let mut initial = [0.0; 4];
    for (k, x) in initial.iter_mut().enumerate() {
        let (a, b) = (init.get(INITIAL_KEYS[k]), init.get(dashed[k]));
        if let (Some(_), Some(b)) = (&a, &b)
            && INITIAL_KEYS[k] != dashed[k]
        {
            return Err(b.error(format!("`{}` is given twice", INITIAL_KEYS[k])));
        }
        if let Some(i) = a.or(b) {
            *x = i.as_f64()?;
        }
    }
    if initial.iter().all(|&x| x == 0.0) {
        return Err(init_item.error(
            "the initial state must not be all zero (give a kick, e.g. `initial = { lean_rate = 0.5 }` in rad/s)",
        ));
    }
    Ok(initial)
}
