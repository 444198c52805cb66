//! The result columns of the designs table, declared once.
//!
//! Each entry of the `result_columns!` invocation below gives a column's name (also the field of
//! [`Record`]), its type, unit, when it is in a study's tables, its label in pictures, how it is taken
//! from a design's [`Summary`], and its description. From it follow the [`Record`] struct, [`Record::from_summary`] and
//! [`RESULT_COLUMNS`], from which the Arrow, CSV and Parquet schemas, the manifest's column list,
//! the `[[plot]]` checks and the test of the README's column table all follow. Adding a column is
//! adding one entry.
//!
//! Code that picks a column by name names it by its constant in [`col`], never by a string literal:
//! the macro declares `col::weave_speed = "weave_speed"` and so on, one per column, each named as
//! its column exactly (lower case, against the usual style of constants), so that renaming a column
//! in the macro makes every use of the old name fail to compile instead of silently matching
//! nothing. [`col`] also names the designs table's fixed columns (`design`, `status`, `reason`),
//! which are not result columns.

use super::{AnalysisSpec, Summary};
use crate::stability::Certified;

/// The outcome of one design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Status {
    /// Analysed.
    #[default]
    Ok,
    /// A validity rule is broken (the README's "Bike files"): not analysed; `reason` says which.
    Invalid,
    /// The analysis failed (non-finite coefficients, or an internal error): `reason` says why.
    Failed,
    /// A constraint of the study (`[constraints] where`) does not hold: not analysed; `reason` says
    /// which.
    Excluded,
}

impl Status {
    /// Every status.
    pub const ALL: [Status; 4] = [
        Status::Ok,
        Status::Invalid,
        Status::Failed,
        Status::Excluded,
    ];

    /// The value of the `status` column: `ok`, `invalid`, `failed`, `excluded`.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Invalid => "invalid",
            Status::Failed => "failed",
            Status::Excluded => "excluded",
        }
    }

    /// The status of a `status` column value.
    pub fn from_name(s: &str) -> Option<Status> {
        Status::ALL.into_iter().find(|x| x.as_str() == s)
    }
}

/// How a result column's values are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ValueType {
    /// A 64-bit float (Arrow `Float64`), written in shortest round-trip form in CSV.
    F64,
    /// An unsigned 32-bit count (Arrow `UInt32`).
    U32,
}

impl ValueType {
    /// The type as the README's column table writes it: `f64`, `u32`.
    pub fn as_str(self) -> &'static str {
        match self {
            ValueType::F64 => "f64",
            ValueType::U32 => "u32",
        }
    }
}

/// When a result column is in a study's tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Presence {
    /// Always.
    Always,
    /// With `margins = true`.
    Margins,
    /// With `double_roots = true`.
    DoubleRoots,
    /// With `control = { … }`.
    Control,
    /// With `control = { …, lean_acceleration_torque = true }`.
    ControlTorque,
    /// With `simulate = { … }`.
    Simulate,
    /// With `nonlinear = { … }`.
    Nonlinear,
    /// With `basin = { … }`.
    Basin,
}

/// A result column of the designs table (after `design`, the parameters, `status` and `reason`).
#[derive(Debug, Clone, Copy)]
pub struct ResultColumn {
    /// The column name (and the field of [`Record`]).
    pub name: &'static str,
    /// How its values are stored.
    pub value_type: ValueType,
    /// Its unit (empty for none).
    pub unit: &'static str,
    /// When it is in a study's tables.
    pub presence: Presence,
    /// Its name in words, for axis labels and colour bars (λ for the eigenvalue).
    pub label: &'static str,
    /// What it holds.
    pub description: &'static str,
    get: fn(&Record) -> Option<f64>,
}

impl PartialEq for ResultColumn {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl Eq for ResultColumn {}

impl ResultColumn {
    /// The value of this column in a record (a count converted to a float, exactly).
    #[inline]
    pub fn get(&self, r: &Record) -> Option<f64> {
        (self.get)(r)
    }

    /// The column's place in [`RESULT_COLUMNS`] (and in [`Record::values`]).
    pub fn index(&self) -> usize {
        RESULT_COLUMNS
            .iter()
            .position(|c| c.name == self.name)
            .unwrap_or(usize::MAX)
    }

    /// Whether a study with this analysis writes the column.
    pub fn is_in(&self, spec: &AnalysisSpec) -> bool {
        match self.presence {
            Presence::Always => true,
            Presence::Margins => spec.margins,
            Presence::DoubleRoots => spec.double_roots,
            Presence::Control => spec.control.is_some(),
            Presence::ControlTorque => spec.control.is_some_and(|c| c.lean_acceleration_torque),
            Presence::Simulate => spec.simulate.is_some(),
            Presence::Nonlinear => spec.nonlinear.is_some(),
            Presence::Basin => spec.basin.is_some(),
        }
    }

    /// The column's unit in a study with this analysis: [`ResultColumn::unit`], except `dc_gain`'s,
    /// which is the `control` output's unit over its input's (`rad/(N m)`, `rad/rad`, …).
    pub fn unit_in(&self, spec: &AnalysisSpec) -> &'static str {
        match (self.name, spec.control, spec.basin) {
            (col::dc_gain, Some(c), _) => c.dc_gain_unit(),
            (col::basin_kick, _, Some(b)) => b.direction.unit(),
            _ => self.unit,
        }
    }

    /// The columns a study with this analysis writes, in table order: all but the margin columns
    /// without `margins = true`, `double_root_speed` without `double_roots = true`, the control
    /// columns without `control` and the kick columns without `simulate`.
    pub fn of(spec: &AnalysisSpec) -> Vec<&'static ResultColumn> {
        RESULT_COLUMNS.iter().filter(|c| c.is_in(spec)).collect()
    }

    /// The result column of this name.
    pub fn named(name: &str) -> Option<&'static ResultColumn> {
        RESULT_COLUMNS.iter().find(|c| c.name == name)
    }
}

/// The [`ValueType`] of a field type.
macro_rules! value_type {
    (f64) => {
        ValueType::F64
    };
    (u32) => {
        ValueType::U32
    };
}

/// Declares the result columns: the fields of [`Record`], [`Record::from_summary`] and
/// [`RESULT_COLUMNS`], in table order.
macro_rules! result_columns {
    ($(
        $(#[doc = $doc:literal])*
        $field:ident: $ty:ident, unit $unit:literal, $presence:ident,
        label $label:literal,
        from |$s:ident| $from:expr,
        $description:literal;
    )*) => {
        /// The results of one design: one row of the designs table, less the index and parameter
        /// values.
        ///
        /// `None` is an absent value: not computed (margins or double roots not requested, invalid
        /// design), or not there (no weave speed in the range).
        #[derive(Debug, Clone, PartialEq, Default)]
        pub struct Record {
            /// The outcome.
            pub status: Status,
            /// Why the design is invalid or failed; for an analysed design, how its verdict was
            /// certified where the double-precision bounds did not decide it
            /// ([`certified_reason`]); `None` otherwise.
            pub reason: Option<String>,
            /// How an analysed design's verdicts were certified (not a column: `reason` says it,
            /// and the manifest counts it).
            pub certified: Certified,
            $(
                $(#[doc = $doc])*
                pub $field: Option<$ty>,
            )*
        }

        impl Record {
            /// The row of an analysed design, every column taken from its summary.
            pub fn from_summary(summary: &Summary) -> Record {
                Record {
                    status: Status::Ok,
                    reason: certified_reason(summary.certified),
                    certified: summary.certified,
                    $($field: { let $s = summary; $from },)*
                }
            }

            /// Every result column's value, in [`RESULT_COLUMNS`] order (a count converted to a
            /// float, exactly): [`ResultColumn::get`] of every column at once, for a writer's
            /// inner loop.
            #[inline]
            pub fn values(&self) -> [Option<f64>; RESULT_COLUMNS.len()] {
                [$(self.$field.map(f64::from),)*]
            }
        }

        /// The name of every column of the designs table that code picks by name: one constant per
        /// result column, named as the column (see the module documentation), and the fixed
        /// columns before and after the varied parameters.
        #[allow(non_upper_case_globals)]
        pub mod col {
            /// The design index (first column).
            pub const design: &str = "design";
            /// The outcome (after the varied parameters): `ok`, `invalid`, `failed`, `excluded`.
            pub const status: &str = "status";
            /// Why a design is not `ok`, or how its verdict was certified.
            pub const reason: &str = "reason";
            $(
                $(#[doc = $doc])*
                pub const $field: &str = stringify!($field);
            )*
        }

        /// Every result column, in table order.
        pub const RESULT_COLUMNS: &[ResultColumn] = &[$(
            ResultColumn {
                name: col::$field,
                value_type: value_type!($ty),
                unit: $unit,
                presence: Presence::$presence,
                label: $label,
                description: $description,
                get: |r: &Record| r.$field.map(f64::from),
            },
        )*];
    };
}

result_columns! {
    /// Weave speed (m/s).
    weave_speed: f64, unit "m/s", Always,
    label "weave speed",
    from |s| s.critical.weave,
    "lower end of the first stable interval where a complex pair (the weave) crosses; null if none";

    /// Capsize speed (m/s).
    capsize_speed: f64, unit "m/s", Always,
    label "capsize speed",
    from |s| s.critical.capsize,
    "upper end of the first stable interval where a real eigenvalue (the capsize) crosses; null if none";

    /// Lower end of the first stable interval (m/s).
    stable_from: f64, unit "m/s", Always,
    label "lowest stable speed",
    from |s| s.first.map(|i| i.from),
    "lower end of the first stable speed interval in the range; null if none";

    /// Upper end of the first stable interval (m/s).
    stable_to: f64, unit "m/s", Always,
    label "highest stable speed",
    from |s| s.first.map(|i| i.to),
    "upper end of the first stable speed interval in the range; null if none";

    /// Number of stable intervals in the speed range.
    stable_intervals: u32, unit "", Always,
    label "stable speed intervals",
    from |s| Some(s.count as u32),
    "number of stable speed intervals in the range";

    /// Total length of the stable set in the range (m/s).
    // + 0.0: an empty stable set has width 0, not the -0 of an empty sum.
    stable_width: f64, unit "m/s", Always,
    label "stable speed width",
    from |s| Some(s.width + 0.0),
    "total length of the stable speeds in the range";

    /// Minimum over the range of the largest real part of the eigenvalues (1/s).
    max_stability: f64, unit "1/s", Margins,
    label "max stability (min of max Re λ)",
    from |s| s.margins.map(|m| m.max_stability),
    "minimum over the range of the largest real part of the eigenvalues";

    /// Where `max_stability` is reached (m/s).
    max_stability_speed: f64, unit "m/s", Margins,
    label "speed of max stability",
    from |s| s.margins.map(|m| m.max_stability_speed),
    "speed where max_stability is reached";

    /// |Im λ| of the weave pair at the weave speed (rad/s).
    weave_frequency: f64, unit "rad/s", Always,
    label "weave frequency",
    from |s| s.weave_frequency,
    "|Im| of the weave pair at the weave speed; null without a weave speed";

    /// The lowest double-root speed in the range (m/s).
    double_root_speed: f64, unit "m/s", DoubleRoots,
    label "double-root speed",
    from |s| s.double_root.map(|d| d.speed),
    "lowest speed in the range where two real eigenvalues meet; null if none";

    /// Lower end of the first bounded-growth interval (m/s).
    bounded_from: f64, unit "m/s", Margins,
    label "bounded from",
    from |s| s.margins.and_then(|m| m.bounded).map(|b| b.0),
    "lower end of the first interval where every eigenvalue in the right half plane has |λ| <= bounded_radius; null if none";

    /// Upper end of the first bounded-growth interval (m/s).
    bounded_to: f64, unit "m/s", Margins,
    label "bounded to",
    from |s| s.margins.and_then(|m| m.bounded).map(|b| b.1),
    "upper end of that interval; null if none";

    /// Total length of the bounded-growth set (m/s).
    bounded_width: f64, unit "m/s", Margins,
    label "bounded width",
    from |s| s.margins.map(|m| m.bounded_width),
    "total length of the speeds in the range where every eigenvalue in the right half plane has |λ| <= bounded_radius";

    /// The number of right-half-plane zeros of the `control` transfer function.
    rhp_zeros: u32, unit "", Control,
    label "right-half-plane zeros",
    from |s| s.control.flatten().map(|c| c.rhp_zeros),
    "number of zeros of the control transfer function with a positive real part (non-minimum phase), with multiplicity";

    /// The largest real zero of the `control` transfer function (1/s).
    largest_real_zero: f64, unit "1/s", Control,
    label "largest real zero",
    from |s| s.control.flatten().and_then(|c| c.largest_real_zero),
    "largest real zero of the control transfer function; null if it has none";

    /// The DC gain of the `control` transfer function (output unit per input unit).
    dc_gain: f64, unit "output/input", Control,
    label "DC gain",
    from |s| s.control.flatten().and_then(|c| c.dc_gain),
    "num(0)/den(0) of the control transfer function (rad/(N m) for a torque to an angle); null where den(0) = 0";

    /// The steer torque of a 1 rad/s² lean acceleration (N m).
    lean_acceleration_torque: f64, unit "N m", ControlTorque,
    label "steer torque per lean acceleration",
    from |s| s.control.flatten().and_then(|c| c.lean_acceleration_torque),
    "steer torque whose step from upright straight running gives an initial lean acceleration of 1 rad/s^2 (-det M0 / M0[1][2]); null where M0[1][2] = 0";

    /// The weave period at the `control` speed (s).
    weave_period: f64, unit "s", Control,
    label "weave period",
    from |s| s.control.flatten().and_then(|c| c.weave_period),
    "2 pi / Im of the weave eigenvalue at the control speed; null without a weave pair there";

    /// The steer's phase lag behind the lean in the weave at the `control` speed (rad).
    weave_phase_lag: f64, unit "rad", Control,
    label "weave steer phase lag",
    from |s| s.control.flatten().and_then(|c| c.weave_phase_lag),
    "phase lag of the steer behind the lean in the weave eigenvector at the control speed, in (-pi, pi], positive when the steer lags; null without a weave pair";

    /// The largest |lean| of the kick response (rad).
    lean_peak: f64, unit "rad", Simulate,
    label "peak lean",
    from |s| s.kick.flatten().map(|k| k.peak),
    "largest |lean angle| of the simulate response over its duration; null where it overflows";

    /// The time after which |lean| stays at or below half its peak for ever (s).
    lean_halving_time: f64, unit "s", Simulate,
    label "lean halving time",
    from |s| s.kick.flatten().and_then(|k| k.halving_time),
    "time after which |lean angle| stays at or below half of lean_peak for ever (proved by a Lyapunov bound), where that is within the duration; null otherwise (unstable at the speed, or not yet halved)";

    /// The lean angle at the end of the kick response (rad).
    final_lean: f64, unit "rad", Simulate,
    label "final lean",
    from |s| s.kick.flatten().map(|k| k.final_lean),
    "lean angle at the end of the simulate response; null where it overflows";

    /// 1 where the lean recovers from the kick, else 0.
    lean_decays: u32, unit "", Simulate,
    label "lean decays",
    from |s| s.kick.map(|k| k.is_some_and(|k| k.decays) as u32),
    "1 where lean_halving_time is not null (the lean has halved for good within the duration), else 0";

    /// 1 where the nonlinear bicycle recovers from the `nonlinear` kick, else 0.
    nonlinear_recovers: u32, unit "", Nonlinear,
    label "recovers (nonlinear)",
    from |s| s.recovery.flatten().map(|r| r.recovers as u32),
    "1 where the nonlinear bicycle kicked as `nonlinear` says does not fall within the duration and its |lean| is within `band` (default 0.1) times its largest |lean| at every sample of the last tenth of it, else 0; null where the run could not be made";

    /// When the nonlinear bicycle fell (s).
    nonlinear_fall_time: f64, unit "s", Nonlinear,
    label "fall time (nonlinear)",
    from |s| s.recovery.flatten().and_then(|r| r.fall_time),
    "time at which the nonlinear run fell (|lean| reached pi/2, a wheel left the ground, or no contact); null where it did not fall";

    /// The largest |lean| of the nonlinear run (rad).
    nonlinear_max_lean: f64, unit "rad", Nonlinear,
    label "largest lean (nonlinear)",
    from |s| s.recovery.flatten().map(|r| r.max_lean),
    "largest |lean angle| of the nonlinear run (up to its fall)";

    /// The nonlinear run's heading change (rad).
    nonlinear_heading_change: f64, unit "rad", Nonlinear,
    label "heading change (nonlinear)",
    from |s| s.recovery.flatten().map(|r| r.heading_change),
    "yaw angle at the end of the nonlinear run (or at its fall), from straight ahead at the start, positive turning right";

    /// The nonlinear run's final lean (rad).
    nonlinear_final_lean: f64, unit "rad", Nonlinear,
    label "final lean (nonlinear)",
    from |s| s.recovery.flatten().map(|r| r.final_lean),
    "lean angle at the end of the nonlinear run (or at its fall)";

    /// The largest kick the nonlinear bicycle recovers from (rad/s or rad).
    basin_kick: f64, unit "rad/s", Basin,
    label "largest recovered kick",
    from |s| s.basin.flatten().map(|b| b.kick),
    "largest kick along `direction` (rad/s for a rate, rad for an angle) from which the nonlinear bicycle recovers (as nonlinear_recovers), by bisection to `tolerance`: a size that was simulated and recovered, one within tolerance above it that did not (or `max` itself); 0 where even `tolerance` does not recover; null where a run could not be made";

    /// 1 where the basin's kick is `max` itself.
    basin_at_max: u32, unit "", Basin,
    label "basin reaches max",
    from |s| s.basin.flatten().map(|b| b.at_max as u32),
    "1 where the kick `max` itself recovers (the basin may reach further), else 0";
}

/// The `reason` of an analysed design whose verdicts were not all decided by the double-precision
/// rounding bounds (`None` for the others: their rows are as before certification).
pub fn certified_reason(c: Certified) -> Option<String> {
    match c {
        Certified::Double => None,
        Certified::Exact => Some(CERTIFIED_EXACT.to_string()),
        Certified::Neutral => Some(CERTIFIED_NEUTRAL.to_string()),
    }
}

/// The `reason` of an analysed design where a sign needed exact arithmetic.
pub const CERTIFIED_EXACT: &str = "certified exactly: a sign the double-precision rounding bound left open was decided in exact arithmetic";

/// The `reason` of an analysed design where a stability condition is exactly zero in the range.
pub const CERTIFIED_NEUTRAL: &str = "neutral: a stability condition is exactly zero in the range (an eigenvalue on the imaginary axis); those speeds are not stable";

impl Record {
    /// A row for a design that breaks a validity rule.
    pub fn invalid(reason: String) -> Record {
        Record::not_analysed(Status::Invalid, reason)
    }

    /// A row for a design whose analysis failed.
    pub fn failed(reason: String) -> Record {
        Record::not_analysed(Status::Failed, reason)
    }

    /// A row for a design that breaks a constraint of the study.
    pub fn excluded(reason: String) -> Record {
        Record::not_analysed(Status::Excluded, reason)
    }

    fn not_analysed(status: Status, reason: String) -> Record {
        Record {
            status,
            reason: Some(reason),
            ..Record::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_statuses_round_trip() {
        for (i, c) in RESULT_COLUMNS.iter().enumerate() {
            assert!(RESULT_COLUMNS[..i].iter().all(|d| d.name != c.name));
            assert_eq!(ResultColumn::named(c.name), Some(c));
        }
        for s in Status::ALL {
            assert_eq!(Status::from_name(s.as_str()), Some(s));
        }
    }

    #[test]
    fn a_record_reads_back_through_its_columns() {
        let r = Record {
            weave_speed: Some(4.25),
            stable_intervals: Some(3),
            bounded_to: Some(10.0),
            ..Record::default()
        };
        let get = |n| ResultColumn::named(n).unwrap().get(&r);
        assert_eq!(get("weave_speed"), Some(4.25));
        assert_eq!(get("stable_intervals"), Some(3.0));
        assert_eq!(get("bounded_to"), Some(10.0));
        assert_eq!(get("capsize_speed"), None);
    }
}
