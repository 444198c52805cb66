//! One design: validity, then the analysis of the README's "What `whipple analyze` prints" as the
//! study asks for it ([`Summary::of`]), as a row ([`Record::from_summary`]).
//!
//! The speeds-only path (no margins, no double roots, no eigenvalues) allocates nothing for a valid
//! design: benchmark parameters → matrices → characteristic polynomial → closed-form stable intervals.
//! An invalid design (a broken rule, or equations that overflow double precision) is a row with the
//! broken rules as its reason; a failed analysis (a panic, which is caught) is a row with status
//! `failed`. Nothing escapes a design.

use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::analysis::{AnalysisSpec, EigenRow, Record, Summary};
use crate::bike::Bike;
use crate::charpoly::CharPoly;
use crate::eigen;
use crate::linear::Matrices;
use crate::study::{Study, slots_into};

/// Evaluates design `design` of `study` (its bike `bike`, its varied parameters' `values`) with
/// `analysis` (the study's, or one without eigenvalues for a search): a design that breaks a
/// constraint is `excluded` and not analysed, any other as [`evaluate`]; its extra columns (the
/// derived quantities of `[output] derived`, then the sensitivities) appended to `extra` (`None`:
/// not computed, as in a search). A panic anywhere becomes a `failed` row.
pub fn evaluate_design(
    study: &Study,
    analysis: &AnalysisSpec,
    bike: &Bike,
    values: &[f64],
    design: u64,
    eigen: &mut Vec<EigenRow>,
    mut extra: Option<&mut Vec<f64>>,
) -> Record {
    let (n0, e0) = (eigen.len(), extra.as_ref().map_or(0, |e| e.len()));
    let run = || {
        design_record(
            study,
            analysis,
            bike,
            values,
            design,
            eigen,
            extra.as_deref_mut(),
        )
    };
    match catch_unwind(AssertUnwindSafe(run)) {
        Ok(r) => r,
        Err(panic) => {
            eigen.truncate(n0);
            if let Some(e) = extra {
                e.truncate(e0);
                let n = study.derived.len() + 3 * study.sensitivities.len();
                e.extend(std::iter::repeat_n(f64::NAN, n));
            }
            Record::failed(format!("internal error: {}", panic_message(panic.as_ref())))
        }
    }
}

fn design_record(
    study: &Study,
    analysis: &AnalysisSpec,
    bike: &Bike,
    values: &[f64],
    design: u64,
    eigen: &mut Vec<EigenRow>,
    mut extra: Option<&mut Vec<f64>>,
) -> Record {
    let columns = extra.is_some();
    let needs_benchmark = !study.constraints.is_empty()
        || columns && (!study.derived.is_empty() || !study.sensitivities.is_empty());
    let b = needs_benchmark.then(|| bike.benchmark());
    if let (Some(b), Some(extra)) = (&b, extra.as_deref_mut()) {
        let all = crate::derived::values(b);
        extra.extend(study.derived.iter().map(|q| all[q.index()]));
    }
    let sensitivities = |extra: Option<&mut Vec<f64>>, r: &Record| {
        let Some(extra) = extra else { return };
        if study.sensitivities.is_empty() {
            return;
        }
        if r.status == crate::analysis::Status::Ok {
            let b = b.unwrap_or_else(|| bike.benchmark());
            let s = crate::stability::sensitivities(&b, analysis.speed_from, analysis.speed_to);
            for &p in &study.sensitivities {
                extra.extend(s.get(p).values());
            }
        } else {
            extra.extend(std::iter::repeat_n(f64::NAN, 3 * study.sensitivities.len()));
        }
    };
    if let Some(b) = &b
        && !study.constraints.is_empty()
    {
        thread_local! {
            static SLOTS: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        let broken = SLOTS.with(|s| {
            let mut s = s.borrow_mut();
            slots_into(values, b, &mut s);
            study.constraints.iter().find(|c| !c.compiled.holds(&s))
        });
        if let Some(c) = broken {
            let r = Record::excluded(format!("the constraint `{}` does not hold", c.text));
            sensitivities(extra, &r);
            return r;
        }
    }
    let r = evaluate(bike, analysis, design, eigen);
    sensitivities(extra, &r);
    r
}

/// The message of a caught panic.
fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

/// Evaluates the design `bike` (index `design`), appending its eigenvalue rows (if the study asks for
/// them) to `eigen`.
pub fn evaluate(
    bike: &Bike,
    spec: &AnalysisSpec,
    design: u64,
    eigen: &mut Vec<EigenRow>,
) -> Record {
    let n0 = eigen.len();
    match catch_unwind(AssertUnwindSafe(|| {
        evaluate_inner(bike, spec, design, eigen)
    })) {
        Ok(r) => r,
        Err(panic) => {
            eigen.truncate(n0);
            Record::failed(format!("internal error: {}", panic_message(panic.as_ref())))
        }
    }
}

fn evaluate_inner(
    bike: &Bike,
    spec: &AnalysisSpec,
    design: u64,
    eigen: &mut Vec<EigenRow>,
) -> Record {
    let b = bike.benchmark();
    let m = Matrices::from_benchmark(&b);
    if !bike.is_valid_with(&m) {
        return Record::invalid(invalid_reason(bike));
    }
    let cp = CharPoly::new(&m);
    if !cp.is_finite() {
        // The equations overflow: a validity rule, which names the parameters responsible.
        return Record::invalid(invalid_reason(bike));
    }
    let mut summary = Summary::of(&m, &cp, spec);
    summary.nonlinear(&b, spec);
    let r = Record::from_summary(&summary);
    if !spec.eigen_speeds.is_empty() {
        for t in eigen::labelled_table(&m, &spec.eigen_speeds) {
            for k in 0..4 {
                eigen.push(EigenRow {
                    design,
                    speed: t.speed,
                    mode: t.modes[k],
                    re: t.values[k].re,
                    im: t.values[k].im,
                });
            }
        }
    }
    r
}

/// The broken rules of an invalid design, without file locations (a row must not depend on where the
/// files were).
fn invalid_reason(bike: &Bike) -> String {
    match bike.validate() {
        Err(violations) => violations
            .into_iter()
            .map(|mut v| {
                v.location = None;
                v.to_string()
            })
            .collect::<Vec<_>>()
            .join("; "),
        Ok(_) => "invalid design".to_string(),
    }
}
