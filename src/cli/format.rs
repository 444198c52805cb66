//! Number formatting and speed-range arguments shared by the commands.

use std::fmt::Write;
use whipple::analysis::MAX_SPEED;

/// `x` in full precision: the shortest decimal that reads back as the same double (at most 17
/// significant digits, at least the 16 JBike6 printed), fixed notation for ordinary magnitudes,
/// scientific otherwise; NaN prints as `NaN`.
pub fn full(x: f64) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    if (-5..16).contains(&mag) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A speed or an absent one, for text output.
pub fn opt(x: Option<f64>) -> String {
    x.map(full).unwrap_or_else(|| "none".into())
}

/// A 2×2 matrix as two aligned rows, indented.
pub fn matrix(name: &str, m: &[[f64; 2]; 2], unit: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{name} ({unit}) =");
    for row in m {
        let _ = writeln!(s, "    {:>24} {:>24}", full(row[0]), full(row[1]));
    }
    s
}

/// A speed range `MIN:MAX` (m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedRange {
    /// Lowest speed (m/s).
    pub min: f64,
    /// Highest speed (m/s).
    pub max: f64,
}

fn number(s: &str, what: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{what} `{s}` is not a number"))?;
    if !x.is_finite() {
        return Err(format!("{what} `{s}` must be finite"));
    }
    if x.abs() > MAX_SPEED {
        return Err(format!(
            "{what} = {x} m/s is beyond the speed limit: speeds must be within ±{MAX_SPEED} m/s, \
             where the exact results are checked"
        ));
    }
    Ok(x)
}

/// Parses `MIN:MAX` with MIN < MAX.
pub fn parse_range(s: &str) -> Result<SpeedRange, String> {
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 2 {
        return Err(format!("`{s}` is not MIN:MAX (m/s), e.g. 0:10"));
    }
    let (min, max) = (number(parts[0], "MIN")?, number(parts[1], "MAX")?);
    if min >= max {
        return Err(format!("MIN = {min} must be below MAX = {max}"));
    }
    Ok(SpeedRange { min, max })
}

/// A speed list `MIN:MAX:COUNT` (m/s), values computed from their index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedList {
    /// First speed (m/s).
    pub min: f64,
    /// Last speed (m/s).
    pub max: f64,
    /// Number of speeds, at least 2 (1 when MIN = MAX).
    pub count: usize,
}

impl SpeedList {
    /// The speeds, `min + i (max − min)/(count − 1)` (`eig` streams them instead).
    #[cfg(test)]
    pub fn speeds(&self) -> Vec<f64> {
        whipple::grid::linspace(self.min, self.max, self.count)
    }
}

/// Parses `MIN:MAX:COUNT` with MIN ≤ MAX and COUNT ≥ 1 (COUNT = 1 needs MIN = MAX).
pub fn parse_list(s: &str) -> Result<SpeedList, String> {
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 3 {
        return Err(format!("`{s}` is not MIN:MAX:COUNT (m/s), e.g. 0:10:101"));
    }
    let (min, max) = (number(parts[0], "MIN")?, number(parts[1], "MAX")?);
    let count: usize = parts[2]
        .trim()
        .parse()
        .map_err(|_| format!("COUNT `{}` is not a whole number", parts[2]))?;
    if count == 0 || count > 10_000_000 {
        return Err(format!("COUNT = {count} must be between 1 and 10000000"));
    }
    if min > max || (count == 1 && min != max) || (count > 1 && min == max) {
        return Err(format!(
            "MIN = {min}, MAX = {max}, COUNT = {count}: need MIN < MAX with COUNT >= 2, or MIN = MAX with COUNT = 1"
        ));
    }
    Ok(SpeedList { min, max, count })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixteen_digits() {
        assert_eq!(full(5.276951579980138), "5.276951579980138");
        assert_eq!(full(-80.95), "-80.95");
        assert_eq!(full(9.80665), "9.80665");
        assert_eq!(full(0.0), "0");
        assert_eq!(full(1e-7), "1e-7");
        assert_eq!(full(1.5e20), "1.5e20");
    }

    #[test]
    fn ranges() {
        assert_eq!(
            parse_range("-10:10").unwrap(),
            SpeedRange {
                min: -10.0,
                max: 10.0
            }
        );
        assert!(parse_range("10:0").is_err());
        assert!(parse_range("a:1").is_err());
        assert!(parse_range("0:inf").is_err());
        let l = parse_list("0:10:11").unwrap();
        assert_eq!(l.speeds()[3], 3.0);
        assert_eq!(*l.speeds().last().unwrap(), 10.0);
        assert!(parse_list("0:10:0").is_err());
        assert!(parse_list("0:10:1").is_err());
        assert_eq!(parse_list("5:5:1").unwrap().speeds(), vec![5.0]);
    }
}
