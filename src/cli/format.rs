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

/// A name or other text from a file as the terminal shows it: its control characters (ESC, BEL,
/// newlines…) written `\x1b`, `\x07`, `\x0a`, so that no escape sequence reaches the terminal.
pub fn shown(text: &str) -> std::borrow::Cow<'_, str> {
    whipple::doc::visible_controls(text, false)
}

/// JSON text with every number `-0.0` written `0.0` (strings left alone): no output shows a negative
/// zero.
pub fn without_negative_zeros(json: &str) -> String {
    let b = json.as_bytes();
    let mut out = String::with_capacity(json.len());
    let (mut in_string, mut escaped, mut from) = (false, false, 0);
    for (i, &c) in b.iter().enumerate() {
        if in_string {
            match c {
                _ if escaped => escaped = false,
                b'\\' => escaped = true,
                b'"' => in_string = false,
                _ => {}
            }
            continue;
        }
        if c == b'"' {
            in_string = true;
        } else if c == b'-' && b[i..].starts_with(b"-0.0") {
            let before = i.checked_sub(1).map(|j| b[j]);
            let after = b.get(i + 4).copied();
            let delimits = |x: Option<u8>, extra: &[u8]| {
                x.is_none_or(|x| x.is_ascii_whitespace() || extra.contains(&x))
            };
            if delimits(before, b"[:,") && delimits(after, b",]}") {
                out.push_str(&json[from..i]);
                from = i + 1;
            }
        }
    }
    out.push_str(&json[from..]);
    out
}

/// A speed or an absent one, for text output.
pub fn opt(x: Option<f64>) -> String {
    x.map(full).unwrap_or_else(|| "none".into())
}

/// A value with its unit, or `none` alone.
pub fn opt_unit(x: Option<f64>, unit: &str) -> String {
    x.map_or_else(|| "none".into(), |x| format!("{} {unit}", full(x)))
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
    /// A COUNT given after them (`MIN:MAX:COUNT`, the form of `eig` and `plot`), which a range does not
    /// use.
    pub count: Option<usize>,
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

/// Parses one speed (m/s): a finite number within ±`MAX_SPEED`.
pub fn parse_speed(s: &str) -> Result<f64, String> {
    number(s, "speed")
}

/// Parses `MIN:MAX` with MIN < MAX, or `MIN:MAX:COUNT` (the form of a speed list) with its COUNT
/// kept aside.
pub fn parse_range(s: &str) -> Result<SpeedRange, String> {
    let parts: Vec<&str> = s.split(':').collect();
    let count = match parts.len() {
        2 => None,
        3 => Some(parse_list(s)?.count),
        _ => return Err(format!("`{s}` is not MIN:MAX (m/s), e.g. 0:10")),
    };
    let (min, max) = (number(parts[0], "MIN")?, number(parts[1], "MAX")?);
    if min >= max {
        return Err(format!("MIN = {min} must be below MAX = {max}"));
    }
    Ok(SpeedRange { min, max, count })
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

/// Parses `MIN:MAX:COUNT` with MIN ≤ MAX and COUNT ≥ 1 (COUNT = 1 needs MIN = MAX), or `MIN:MAX`
/// (the form of a range) with `default` speeds (one where MIN = MAX).
fn parse_list_or(s: &str, default: usize) -> Result<SpeedList, String> {
    let parts: Vec<&str> = s.split(':').collect();
    let count = match parts.len() {
        2 => None,
        3 => Some(
            parts[2]
                .trim()
                .parse::<usize>()
                .map_err(|_| format!("COUNT `{}` is not a whole number", parts[2]))?,
        ),
        _ => {
            return Err(format!(
                "`{s}` is not MIN:MAX:COUNT (m/s), e.g. 0:10:101, or MIN:MAX"
            ));
        }
    };
    let (min, max) = (number(parts[0], "MIN")?, number(parts[1], "MAX")?);
    let count = count.unwrap_or(if min == max { 1 } else { default });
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

/// Parses `MIN:MAX:COUNT`, or `MIN:MAX` with 11 speeds (`eig`'s default count).
pub fn parse_list(s: &str) -> Result<SpeedList, String> {
    parse_list_or(s, 11)
}

/// Parses `MIN:MAX:COUNT`, or `MIN:MAX` with 201 speeds (`plot eig`'s default count).
pub fn parse_plot_list(s: &str) -> Result<SpeedList, String> {
    parse_list_or(s, 201)
}

#[cfg(test)]
mod tests {
    #[test]
    fn negative_zeros_leave_json() {
        let json = "{\n  \"a\": -0.0,\n  \"b\": [\n    -0.0,\n    -0.05\n  ],\n  \"-0.0\": \"x -0.0 \\\" -0.0\",\n  \"c\": [-0.0]\n}";
        let want = "{\n  \"a\": 0.0,\n  \"b\": [\n    0.0,\n    -0.05\n  ],\n  \"-0.0\": \"x -0.0 \\\" -0.0\",\n  \"c\": [0.0]\n}";
        assert_eq!(super::without_negative_zeros(json), want);
        let parsed: serde_json::Value = serde_json::from_str(want).unwrap();
        assert_eq!(parsed["b"][1], -0.05);
    }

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
                max: 10.0,
                count: None
            }
        );
        // The form of a speed list: its count kept aside, and still checked.
        assert_eq!(parse_range("0:10:11").unwrap().count, Some(11));
        assert!(parse_range("0:10:0").is_err());
        assert!(parse_range("10:0").is_err());
        assert!(parse_range("0:1:2:3").is_err());
        assert!(parse_range("a:1").is_err());
        assert!(parse_range("0:inf").is_err());
        let l = parse_list("0:10:11").unwrap();
        assert_eq!(l.speeds()[3], 3.0);
        assert_eq!(*l.speeds().last().unwrap(), 10.0);
        assert!(parse_list("0:10:0").is_err());
        assert!(parse_list("0:10:1").is_err());
        assert_eq!(parse_list("5:5:1").unwrap().speeds(), vec![5.0]);
        // The form of a range: the command's default count (one speed where MIN = MAX).
        assert_eq!(parse_list("0:10").unwrap().count, 11);
        assert_eq!(parse_plot_list("0:10").unwrap().count, 201);
        assert_eq!(parse_list("-3:-3").unwrap().speeds(), vec![-3.0]);
        assert!(parse_list("3:1").is_err());
    }
}
