//! `[analysis] nonlinear` and `[analysis] basin`: the nonlinear bicycle's recovery from a kick and
//! the largest kick it recovers from (`nonlinear::recovery`), each key checked.

use super::response::{initial, speed};
use crate::control::kick::MAX_DURATION;
use crate::doc::{DocError, Item, Table};
use crate::nonlinear::recovery::{BasinSpec, Direction, RecoverySpec};
use std::f64::consts::FRAC_PI_2;

/// The recovery band where not given (a fraction of the run's largest |lean|).
pub const DEFAULT_BAND: f64 = 0.1;

/// A basin's bisection tolerance where not given (the direction's unit).
pub const DEFAULT_TOLERANCE: f64 = 1e-3;

/// A basin run's duration where not given (s).
pub const DEFAULT_DURATION: f64 = 10.0;

/// A number key of `t` (`default` when absent) that `rule` accepts, else `message`.
fn number(
    t: &Table<'_, '_>,
    key: &str,
    default: Option<f64>,
    rule: impl Fn(f64) -> bool,
    message: &str,
) -> Result<f64, DocError> {
    let item = match (t.get(key), default) {
        (Some(item), _) => item,
        (None, Some(d)) => return Ok(d),
        (None, None) => t.require(key)?,
    };
    let x = item.as_f64()?;
    if !(x.is_finite() && rule(x)) {
        return Err(item.error(message.to_string()));
    }
    Ok(x)
}

fn duration(t: &Table<'_, '_>, default: Option<f64>) -> Result<f64, DocError> {
    number(
        t,
        "duration",
        default,
        |d| d > 0.0 && d <= MAX_DURATION,
        &format!("must be greater than 0 and at most {MAX_DURATION} (s)"),
    )
}

fn band(t: &Table<'_, '_>) -> Result<f64, DocError> {
    number(
        t,
        "band",
        Some(DEFAULT_BAND),
        |b| b > 0.0 && b < 1.0,
        "must be greater than 0 and below 1: the fraction of its largest |lean| the run's |lean| must be back within over its last tenth",
    )
}

/// `nonlinear = { speed, initial = { … }, duration, band = 0.1 }`.
pub(super) fn parse_nonlinear(item: &Item<'_, '_>) -> Result<RecoverySpec, DocError> {
    let t = item.as_table()?;
    t.check_keys(&["speed", "initial", "duration", "band"])?;
    let v = speed(&t)?;
    let init_item = t.require("initial")?;
    let init = initial(&init_item)?;
    if init[0].is_nan() || init[0].abs() >= FRAC_PI_2 {
        return Err(init_item
            .error("the initial lean must be within ±pi/2 (rad): the bicycle has fallen there"));
    }
    Ok(RecoverySpec {
        speed: v,
        initial: init,
        duration: duration(&t, None)?,
        band: band(&t)?,
    })
}

/// `basin = { speed, direction = "lean_rate", max, tolerance = 0.001, duration = 10, band = 0.1 }`.
pub(super) fn parse_basin(item: &Item<'_, '_>) -> Result<BasinSpec, DocError> {
    let t = item.as_table()?;
    t.check_keys(&["speed", "direction", "max", "tolerance", "duration", "band"])?;
    let v = speed(&t)?;
    let direction = match t.get("direction") {
        None => Direction::LeanRate,
        Some(d) => {
            let name = d.as_str()?;
            let names: Vec<String> = Direction::NAMED
                .iter()
                .map(|(n, _)| format!("\"{n}\""))
                .collect();
            Direction::NAMED
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, x)| *x)
                .ok_or_else(|| d.error(format!("must be one of {}", names.join(", "))))?
        }
    };
    let angle = matches!(direction, Direction::Lean | Direction::Steer);
    let (default_max, rule): (f64, &str) = if angle {
        (
            1.5,
            "must be greater than 0 and below pi/2 (rad) for an angle",
        )
    } else {
        (
            10.0,
            "must be greater than 0 and at most 100 (rad/s) for a rate",
        )
    };
    let max = number(
        &t,
        "max",
        Some(default_max),
        |m| m > 0.0 && if angle { m < FRAC_PI_2 } else { m <= 100.0 },
        rule,
    )?;
    let tolerance = number(
        &t,
        "tolerance",
        Some(DEFAULT_TOLERANCE),
        |x| x > 0.0 && x < max && max / x <= 1e15,
        &format!(
            "must be greater than 0, below max = {max} and at least max/1e15 ({})",
            direction.unit()
        ),
    )?;
    Ok(BasinSpec {
        speed: v,
        direction,
        max,
        tolerance,
        duration: duration(&t, Some(DEFAULT_DURATION))?,
        band: band(&t)?,
    })
}
