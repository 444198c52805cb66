//! Writing a bike as a JBini file ([`Bike::to_jbini_string`]): the header, the variables in JBike6's
//! order and groups, g and the critical speeds as comments, and the uncertainties as
//! `% uncertainty:` comments.

use std::fmt::Write as _;

use super::Precision;
use super::vars::{VARS, group_comment, sigma_name};
use crate::bike::{Bike, Description};
use crate::linear::Matrices;
use crate::stability::{CharPoly, critical_speeds};

impl Bike {
    /// The bike as a JBini file (see the module documentation of [`crate::bike::jbini`]), converted to the JBike6 description if
    /// needed, front bodies in u, v. [`Precision::Full`] writes every number so that it reads back
    /// bit-identically; [`Precision::Jbike6`] writes eight decimals, as JBike6 does.
    ///
    /// The uncertainties go into `% uncertainty:` comments; use [`Bike::export`] to learn which ones a
    /// conversion could not carry.
    pub fn to_jbini_string(&self, precision: Precision) -> String {
        let c = self.front_in_uv();
        let bike = &c.bike;
        let Description::Jbike6(j) = &bike.description else {
            return String::new();
        };
        let num = |x: f64| match precision {
            Precision::Full => format!("{x:?}"),
            Precision::Jbike6 => format!("{:.8}", if x == 0.0 { 0.0 } else { x }),
        };
        let slots = j.slots();
        let mut s = String::new();
        let _ = writeln!(
            s,
            "% JBini file: bike parameters for JBike6, written by whipple {}.\n\
             % Units are meters, kilograms, and radians. x forward and y up from the rear wheel contact;\n\
             % fork and basket centres of mass in the uv (steer axis) frame; alpha counter-clockwise from x.",
            env!("CARGO_PKG_VERSION")
        );
        let _ = writeln!(s, "name = {};", matlab_string(&bike.name));
        if let Some(about) = &bike.about {
            let _ = writeln!(s, "description = {};", matlab_string(about));
        }
        let _ = writeln!(s);
        for (i, var) in VARS.iter().enumerate() {
            if let Some(c) = group_comment(i) {
                let _ = writeln!(s, "\n{c}");
            }
            let _ = writeln!(s, "{} = {};", var.names[0], var.written(&slots, num));
        }
        let _ = writeln!(
            s,
            "\n% Gravity and critical speeds (0 to 10 m/s), as comments: JBike6 does not read them back.\n% g = {};",
            num(j.g)
        );
        let cs = critical_speeds(
            &CharPoly::new(&Matrices::from_benchmark(&j.to_benchmark())),
            0.0,
            10.0,
        );
        if let Some(w) = cs.weave {
            let _ = writeln!(s, "% vweave = {};", num(w));
        }
        if let Some(c) = cs.capsize {
            let _ = writeln!(s, "% vcapsize = {};", num(c));
        }
        if bike.has_uncertainties() {
            let _ = writeln!(
                s,
                "\n% Standard uncertainties (one standard deviation), read by whipple, not by JBike6."
            );
            for &(slot, sigma) in bike.sigma_slots() {
                if let Some(name) = sigma_name(slot) {
                    let _ = writeln!(s, "% uncertainty: {name} = {sigma:?};");
                }
            }
        }
        s
    }
}

/// A MATLAB string literal in single quotes.
fn matlab_string(s: &str) -> String {
    let one_line: String = s.replace(['\n', '\r'], " ");
    format!("'{}'", one_line.replace('\'', "''"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strings_are_quoted_on_one_line() {
        assert_eq!(matlab_string("It's\ntwo"), "'It''s two'");
    }
}
