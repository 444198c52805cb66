//! Bike files, descriptions, the JBike6 conversion, parameters by name and validation.

use crate::support::{mat, num, ok, reference, root, whipple};
use whipple::bike::jbike6::planar_tensor;
use whipple::bike::{
    Benchmark, Bike, BikeError, Body, Description, FrontBody, FrontPosition, Jbike6, Violation,
    Warning, Wheel, validate_benchmark,
};
use whipple::linear::Matrices;

/// The fake path used for in-memory bike files.
const PATH: &str = "bikes/x.toml";

fn parse(text: &str) -> Result<Bike, BikeError> {
    Bike::from_toml_str(text, PATH)
}

/// The error message of a file that must fail to parse.
#[track_caller]
fn parse_err(text: &str) -> String {
    match parse(text) {
        Ok(b) => panic!("parsed, but should not have: {b:?}"),
        Err(e) => e.to_string(),
    }
}

#[track_caller]
fn assert_contains(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "message {msg:?} lacks {p:?}");
    }
}

/// The 1-based line of the first line of `text` that starts with `prefix`.
fn line_of(text: &str, prefix: &str) -> usize {
    text.lines()
        .position(|l| l.trim_start().starts_with(prefix))
        .unwrap_or_else(|| panic!("no line starts with {prefix:?}"))
        + 1
}

fn shipped(name: &str) -> String {
    let path = root().join("bikes").join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The benchmark bike file with the line `key = …` replaced by `replacement` (or removed when empty).
fn benchmark_with(key: &str, replacement: &str) -> String {
    replace_line(&shipped("benchmark.toml"), key, replacement)
}

fn tms_with(key: &str, replacement: &str) -> String {
    replace_line(&shipped("tms.toml"), key, replacement)
}

fn schwinn_with(table: &str, key: &str, replacement: &str) -> String {
    let text = shipped("schwinn-crown.toml");
    let mut in_table = table.is_empty();
    let mut out = Vec::new();
    let mut done = false;
    for l in text.lines() {
        if l.starts_with('[') {
            in_table = l.trim() == format!("[{table}]");
        }
        if in_table && !done && is_key_line(l, key) {
            done = true;
            if !replacement.is_empty() {
                out.push(replacement.to_string());
            }
        } else {
            out.push(l.to_string());
        }
    }
    assert!(done, "no key {key} in [{table}]");
    out.join("\n") + "\n"
}

fn is_key_line(line: &str, key: &str) -> bool {
    line.split('=').next().map(str::trim) == Some(key) && line.contains('=')
}

fn replace_line(text: &str, key: &str, replacement: &str) -> String {
    let mut done = false;
    let mut out = Vec::new();
    for l in text.lines() {
        if !done && is_key_line(l, key) {
            done = true;
            if !replacement.is_empty() {
                out.push(replacement.to_string());
            }
        } else {
            out.push(l.to_string());
        }
    }
    assert!(done, "no key {key}");
    out.join("\n") + "\n"
}

/// The violations of a bike file that parses but must not validate.
#[track_caller]
fn violations(text: &str) -> Vec<Violation> {
    let bike = parse(text).unwrap_or_else(|e| panic!("{e}"));
    match bike.validate() {
        Ok(w) => panic!("valid, but should not be (warnings {w:?})"),
        Err(v) => v,
    }
}

/// The message of the violation on `param`, which must exist.
#[track_caller]
fn violation_msg(text: &str, param: &str) -> String {
    let v = violations(text);
    v.iter()
        .find(|v| v.param == param)
        .unwrap_or_else(|| panic!("no violation on {param}: {v:?}"))
        .to_string()
}

// ---------------------------------------------------------------------------------------------------
// The shipped bikes

#[test]
fn shipped_benchmark_bike_is_table_1_exactly() {
    let bike = Bike::load(root().join("bikes/benchmark.toml")).unwrap();
    assert_eq!(bike.format(), "benchmark");
    assert_eq!(bike.benchmark(), Benchmark::meijaard2007());
    let r = reference("benchmark.toml");
    for (name, x) in Benchmark::NAMES.iter().zip(bike.benchmark().to_array()) {
        assert_eq!(x, num(&r["parameters"][*name]), "{name}");
    }
    assert_eq!(bike.validate(), Ok(vec![]));
}

#[test]
fn shipped_tms_bike_matches_the_reference_and_validates() {
    let bike = Bike::load(root().join("bikes/tms.toml")).unwrap();
    let r = reference("tms.toml");
    for (name, x) in Benchmark::NAMES.iter().zip(bike.benchmark().to_array()) {
        assert_eq!(x, num(&r["parameters"][*name]), "{name}");
    }
    assert_eq!(bike.benchmark().lam, 5.0_f64.to_radians());
    // Valid; its rear mass is ahead of the front contact, which is only a warning.
    let warnings = bike.validate().unwrap();
    assert!(
        warnings
            .iter()
            .all(|w| matches!(w, Warning::TipsOver { .. })),
        "{warnings:?}"
    );
    assert!(validate_benchmark(&bike.benchmark()).is_ok());
}

/// The JBike6 description of the Schwinn Crown from the reference file's `[jbike6_inputs]`.
fn schwinn_from_reference() -> Jbike6 {
    let r = reference("schwinn_crown_jbike6.toml");
    let i = &r["jbike6_inputs"];
    let arr = |k: &str| -> Vec<f64> { i[k].as_array().unwrap().iter().map(num).collect() };
    let wheel = |k: &str| {
        let a = arr(k);
        Wheel {
            diameter: a[0],
            mass: a[1],
            Ixx: a[2],
            Izz: a[3],
        }
    };
    let body = |k: &str| {
        let a = arr(k);
        Body {
            mass: a[0],
            x: a[1],
            y: a[2],
            I11: a[3],
            I22: a[4],
            Izz: a[5],
            alpha: a[6].to_radians(),
        }
    };
    let front = |k: &str| {
        let a = arr(k);
        FrontBody {
            mass: a[0],
            position: FrontPosition::SteerAxis { u: a[1], v: a[2] },
            I11: a[3],
            I22: a[4],
            Izz: a[5],
            alpha: a[6].to_radians(),
        }
    };
    Jbike6 {
        wheelbase: num(&i["wheelbase"]),
        head_angle: num(&i["head_angle_deg"]).to_radians(),
        trail: num(&i["trail"]),
        g: num(&i["gravity"]),
        rear_wheel: wheel("rear_wheel"),
        front_wheel: wheel("front_wheel"),
        rider: body("rider"),
        frame: body("rear_frame"),
        rack: body("rear_rack"),
        fork: front("fork"),
        basket: front("front_basket"),
    }
}

#[test]
fn shipped_schwinn_crown_is_the_reference_input() {
    let bike = Bike::load(root().join("bikes/schwinn-crown.toml")).unwrap();
    assert_eq!(bike.name, "Schwinn Crown");
    let Description::Jbike6(j) = bike.description else {
        panic!("not jbike6")
    };
    assert_eq!(j, schwinn_from_reference());
    assert_eq!(j, Jbike6::schwinn_crown());
    assert!(bike.validate().is_ok());
}

/// Half a unit in the last place JBike6 printed for a matrix: MATLAB's `format short` prints 4 decimals,
/// after dividing the whole matrix by a common power of ten when its largest entry is 1000 or more (so
/// g K0, printed as `1.0e+03 * [-1.0030 0.0269; …]`, is known to 0.05).
fn printed_tolerance(m: &[[f64; 2]; 2]) -> f64 {
    let max = m.iter().flatten().fold(0.0_f64, |a, x| a.max(x.abs()));
    let scale = if max >= 1000.0 {
        10f64.powf(max.log10().floor())
    } else {
        1.0
    };
    0.5e-4 * scale * (1.0 + 1e-9)
}

#[test]
fn schwinn_crown_conversion_reproduces_jbike6_matrices() {
    let r = reference("schwinn_crown_jbike6.toml");
    let p = &r["jbike6_printed"];
    let b = schwinn_from_reference().to_benchmark();
    let m = Matrices::from_benchmark(&b);
    let [m0, c1, gk0, k2] = m.jbike6_convention();
    for (name, got) in [("M0", m0), ("C1", c1), ("K0_times_g", gk0), ("K2", k2)] {
        let want = mat(&p[name]);
        let tol = printed_tolerance(&want);
        for i in 0..2 {
            for j in 0..2 {
                let d = (got[i][j] - want[i][j]).abs();
                assert!(
                    d <= tol,
                    "{name}[{i}][{j}]: {} vs printed {} (tol {tol:e})",
                    got[i][j],
                    want[i][j]
                );
            }
        }
    }
    // The file and the reference arrays give the same bits.
    let file = Bike::load(root().join("bikes/schwinn-crown.toml")).unwrap();
    assert_eq!(file.benchmark(), b);
}

/// `bikes/schwinn-crown-benchmark.toml` (shipped: a missing file fails) and the file that
/// `whipple convert bikes/schwinn-crown.toml --to benchmark --out FILE` writes into a scratch folder
/// are both the exact conversion of the JBike6 description: every parameter to the bit.
#[test]
fn schwinn_crown_benchmark_files_are_the_exact_conversion() {
    let dir = tempfile::tempdir().unwrap();
    let written = dir.path().join("schwinn-crown-benchmark.toml");
    ok(whipple()
        .arg("convert")
        .arg(root().join("bikes/schwinn-crown.toml"))
        .args(["--to", "benchmark", "--out"])
        .arg(&written)
        .output()
        .unwrap());
    let want = Jbike6::schwinn_crown().to_benchmark();
    for path in [root().join("bikes/schwinn-crown-benchmark.toml"), written] {
        let converted = Bike::load(&path).unwrap();
        assert_eq!(converted.format(), "benchmark", "{}", path.display());
        let got = converted.benchmark().to_array();
        for (i, (a, b)) in got.iter().zip(want.to_array()).enumerate() {
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "{}: {} is {a}, the conversion gives {b}",
                path.display(),
                Benchmark::NAMES[i]
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------------
// The inertia rotation and the combination of bodies

#[test]
fn principal_moments_rotate_into_the_schwinn_frame_tensor() {
    let [xx, yy, xy] = planar_tensor(0.058579, 0.341421, 22.499995_f64.to_radians());
    assert!((xx - 0.1).abs() < 1e-6, "{xx}");
    assert!((yy - 0.3).abs() < 1e-6, "{yy}");
    assert!((xy + 0.1).abs() < 1e-6, "{xy}");
}

#[test]
fn rotation_by_zero_and_right_angles() {
    assert_eq!(planar_tensor(1.0, 2.0, 0.0), [1.0, 2.0, 0.0]);
    let [xx, yy, xy] = planar_tensor(1.0, 2.0, std::f64::consts::FRAC_PI_2);
    assert!((xx - 2.0).abs() < 1e-15 && (yy - 1.0).abs() < 1e-15 && xy.abs() < 1e-15);
    let [xx, yy, xy] = planar_tensor(1.0, 2.0, std::f64::consts::PI);
    assert!((xx - 1.0).abs() < 1e-15 && (yy - 2.0).abs() < 1e-15 && xy.abs() < 1e-15);
}

#[test]
fn rotation_keeps_the_invariants() {
    for &(i11, i22, a) in &[(0.3, 1.7, 0.4), (2.0, 0.5, -1.1), (5.0, 5.0, 2.0)] {
        let [xx, yy, xy] = planar_tensor(i11, i22, a);
        assert!((xx + yy - i11 - i22).abs() < 1e-14);
        assert!((xx * yy - xy * xy - i11 * i22).abs() < 1e-13);
    }
}

#[test]
fn a_rod_along_y_equals_x_has_a_negative_tensor_element() {
    // A thin rod on the line y = x: moment 0 about its own axis (axis 1 at +45°), I about the other.
    let [xx, yy, xy] = planar_tensor(0.0, 4.0, std::f64::consts::FRAC_PI_4);
    assert!((xx - 2.0).abs() < 1e-15 && (yy - 2.0).abs() < 1e-15);
    // The tensor element is −∫xy dm < 0 for mass along y = x.
    assert!((xy + 2.0).abs() < 1e-15);
}

fn point(mass: f64, x: f64, y: f64) -> Body {
    Body {
        mass,
        x,
        y,
        I11: 0.0,
        I22: 0.0,
        Izz: 0.0,
        alpha: 0.0,
    }
}

fn bare_jbike6() -> Jbike6 {
    let mut j = Jbike6::zero(9.81);
    j.wheelbase = 1.0;
    j.head_angle = 70_f64.to_radians();
    j.trail = 0.05;
    j.fork = FrontBody {
        mass: 1.0,
        ..FrontBody::default()
    };
    j
}

#[test]
fn two_point_masses_combine_like_the_equivalent_rod() {
    // Point masses 1 kg at (0.2, 0.6) and (0.4, 0.8): a rod on y = x through (0.3, 0.7), 2 kg, with
    // moment 2 · 0.1² · 2 = 0.04 about the perpendicular in-plane axis and about z.
    let mut split = bare_jbike6();
    split.rider = point(1.0, 0.2, 0.6);
    split.frame = point(1.0, 0.4, 0.8);
    let mut rod = bare_jbike6();
    rod.rider = Body {
        mass: 2.0,
        x: 0.3,
        y: 0.7,
        I11: 0.0,
        I22: 0.04,
        Izz: 0.04,
        alpha: std::f64::consts::FRAC_PI_4,
    };
    let (a, b) = (split.to_benchmark(), rod.to_benchmark());
    for (name, (x, y)) in Benchmark::NAMES
        .iter()
        .zip(a.to_array().into_iter().zip(b.to_array()))
    {
        assert!((x - y).abs() < 1e-15, "{name}: {x} vs {y}");
    }
    assert!((a.xB - 0.3).abs() < 1e-15 && (a.zB + 0.7).abs() < 1e-15);
    // Mass from rear-low to front-high lies along (1, -1) in the benchmark xz plane: ∫xz dm < 0, so
    // the tensor element IBxz = −∫xz dm is positive (minus JBike6's Ixy).
    assert!((a.IBxz - 0.02).abs() < 1e-15, "{}", a.IBxz);
    assert!((a.IBxx - 0.02).abs() < 1e-15 && (a.IBzz - 0.02).abs() < 1e-15);
    assert!((a.IByy - 0.04).abs() < 1e-15);
}

#[test]
fn front_bodies_in_uv_follow_the_steer_axis() {
    let mut j = bare_jbike6();
    j.fork.position = FrontPosition::SteerAxis { u: 0.1, v: 0.5 };
    let lam = j.lam();
    let b = j.to_benchmark();
    let x = 1.0 + 0.05 + 0.1 * lam.cos() - 0.5 * lam.sin();
    let y = 0.1 * lam.sin() + 0.5 * lam.cos();
    assert!((b.xH - x).abs() < 1e-15 && (b.zH + y).abs() < 1e-15);
    assert_eq!(b.lam, std::f64::consts::FRAC_PI_2 - j.head_angle);
}

#[test]
fn zero_mass_bodies_sit_at_the_origin() {
    let mut j = bare_jbike6();
    j.fork.mass = 0.0;
    j.front_wheel = Wheel {
        diameter: 0.6,
        mass: 1.0,
        Ixx: 0.05,
        Izz: 0.1,
    };
    let b = j.to_benchmark();
    assert_eq!(
        (b.mB, b.xB, b.zB, b.IBxx, b.IByy, b.IBzz, b.IBxz),
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    );
    assert_eq!((b.mH, b.xH, b.zH), (0.0, 0.0, 0.0));
    assert_eq!((b.rF, b.mF, b.IFxx, b.IFyy), (0.3, 1.0, 0.05, 0.1));
}

// ---------------------------------------------------------------------------------------------------
// Parse errors

#[test]
fn unknown_key_names_the_line_and_the_closest_key() {
    let text = benchmark_with("IBxz", "IBxy = 2.4");
    let msg = parse_err(&text);
    let line = line_of(&text, "IBxy");
    assert_contains(
        &msg,
        &[
            &format!("{PATH}:{line}:"),
            "unknown key `IBxy`",
            "did you mean `IBxz`?",
        ],
    );
}

#[test]
fn unknown_key_in_a_jbike6_table() {
    let text = schwinn_with("rider", "mass", "mas = 80.0");
    let msg = parse_err(&text);
    let line = line_of(&text, "mas =");
    assert_contains(
        &msg,
        &[
            &format!("{PATH}:{line}:"),
            "unknown key `rider.mas`",
            "did you mean `mass`?",
        ],
    );
    let msg = parse_err(&schwinn_with(
        "",
        "wheelbase",
        "wheelbase = 1.0\nhead_angel_deg = 3",
    ));
    assert_contains(
        &msg,
        &["`head_angel_deg`", "did you mean `head_angle_deg`?"],
    );
    // JBike6's own names point at ours.
    let msg = parse_err(&schwinn_with("", "g", "gravity = 9.80665"));
    assert_contains(&msg, &["unknown key `gravity`", "did you mean `g`?"]);
    // A far-off key gets no suggestion.
    let msg = parse_err(&benchmark_with("w", "w = 1.02\ncompletely_different = 1"));
    assert!(!msg.contains("did you mean"), "{msg}");
}

#[test]
fn both_an_angle_and_its_degrees_form_are_an_error() {
    let text = benchmark_with("lam", "lam = 0.3141592653589793\nlam_deg = 18.0");
    let msg = parse_err(&text);
    let line = line_of(&text, "lam_deg");
    assert_contains(
        &msg,
        &[
            &format!("{PATH}:{line}:"),
            "`lam_deg` = 18.0",
            "`lam`",
            "not both",
        ],
    );
    let msg = parse_err(&schwinn_with(
        "fork",
        "alpha_deg",
        "alpha_deg = 19.0\nalpha = 0.3",
    ));
    assert_contains(&msg, &["fork.alpha_deg", "not both"]);
}

#[test]
fn degrees_are_converted_to_radians() {
    let bike = parse(&benchmark_with("lam", "lam_deg = 18")).unwrap();
    assert_eq!(bike.benchmark().lam, 18_f64.to_radians());
    let Description::Jbike6(j) = parse(&shipped("schwinn-crown.toml")).unwrap().description else {
        panic!()
    };
    assert_eq!(j.head_angle, 70.977782_f64.to_radians());
    assert_eq!(j.rider.alpha, (-14.872437_f64).to_radians());
    let text = schwinn_with("", "head_angle_deg", "head_angle = 1.25");
    let Description::Jbike6(j) = parse(&text).unwrap().description else {
        panic!()
    };
    assert_eq!(j.head_angle, 1.25);
}

#[test]
fn a_front_body_in_both_uv_and_xy_is_an_error() {
    let text = schwinn_with("fork", "u", "u = 0.0\nx = 1.0");
    let msg = parse_err(&text);
    let line = line_of(&text, "x = 1.0");
    assert_contains(
        &msg,
        &[
            &format!("{PATH}:{line}:"),
            "fork.x",
            "`u`, `v`",
            "`x`, `y`",
            "not both",
        ],
    );
    // x, y alone is fine, and the names become fork.x, fork.y.
    let text = schwinn_with("fork", "u", "x = 1.0");
    let text = schwinn_with_text(&text, "fork", "v", "y = 0.7");
    let bike = parse(&text).unwrap();
    let Description::Jbike6(j) = bike.description else {
        panic!()
    };
    assert_eq!(j.fork.position, FrontPosition::Ground { x: 1.0, y: 0.7 });
    assert!(bike.param_names().contains(&"fork.x".to_string()));
    // u without v.
    let msg = parse_err(&schwinn_with("fork", "v", ""));
    assert_contains(&msg, &["missing key `fork.v`"]);
}

#[test]
fn empty_files_are_an_error() {
    for text in ["", "\n\n", "# only a comment\n"] {
        let msg = parse_err(text);
        assert_contains(&msg, &[PATH, "empty", "format"]);
    }
}

#[test]
fn missing_or_unknown_format_is_an_error() {
    let msg = parse_err("name = \"x\"\nw = 1.0\n");
    assert_contains(&msg, &[PATH, "missing key `format`", "benchmark", "jbike6"]);
    let text = benchmark_with("format", "format = \"meijaard\"");
    let msg = parse_err(&text);
    let line = line_of(&text, "format");
    assert_contains(
        &msg,
        &[
            &format!("{PATH}:{line}:"),
            "`format` = \"meijaard\"",
            "must be",
        ],
    );
    let msg = parse_err(&benchmark_with("name", ""));
    assert_contains(&msg, &["missing key `name`"]);
}

#[test]
fn wrong_types_are_errors() {
    for (value, found) in [
        ("\"heavy\"", "a string"),
        ("[85.0]", "an array"),
        ("true", "a boolean"),
        ("1979-05-27", "a datetime"),
        ("{ a = 1 }", "a table"),
    ] {
        let text = benchmark_with("mB", &format!("mB = {value}"));
        let msg = parse_err(&text);
        let line = line_of(&text, "mB");
        assert_contains(
            &msg,
            &[
                &format!("{PATH}:{line}:"),
                "`mB`",
                "must be a finite number",
                found,
            ],
        );
    }
    let msg = parse_err(
        "name = \"x\"\nformat = \"jbike6\"\nwheelbase = 1\nhead_angle = 1\ntrail = 0\ng = 9.81\nrider = 3\n",
    );
    assert_contains(&msg, &["`rider` = 3", "must be a table, found an integer"]);
    let msg = parse_err(&benchmark_with("name", "name = 3"));
    assert_contains(&msg, &["`name` = 3", "must be a string"]);
}

#[test]
fn integers_are_accepted_as_numbers() {
    let bike = parse(&benchmark_with("mB", "mB = 85")).unwrap();
    assert_eq!(bike.benchmark().mB, 85.0);
    let bike = parse(&benchmark_with("mB", "mB = 0x55")).unwrap();
    assert_eq!(bike.benchmark().mB, 85.0);
}

#[test]
fn nan_and_infinities_are_errors() {
    for value in ["nan", "+nan", "-nan", "inf", "+inf", "-inf", "1e400"] {
        let text = benchmark_with("IBxx", &format!("IBxx = {value}"));
        let msg = parse_err(&text);
        let line = line_of(&text, "IBxx");
        assert_contains(
            &msg,
            &[
                &format!("{PATH}:{line}:"),
                &format!("`IBxx` = {value}"),
                "must be a finite number",
            ],
        );
    }
    let msg = parse_err(&schwinn_with("rack", "Izz", "Izz = inf"));
    assert_contains(&msg, &["`rack.Izz` = inf", "must be a finite number"]);
}

#[test]
fn missing_keys_are_errors() {
    let msg = parse_err(&benchmark_with("IBxz", ""));
    assert_contains(&msg, &[PATH, "missing key `IBxz`"]);
    let msg = parse_err(&benchmark_with("lam", ""));
    assert_contains(&msg, &["missing key `lam`", "lam_deg"]);
    let text = schwinn_with("rider", "Izz", "");
    let msg = parse_err(&text);
    let line = line_of(&text, "[rider]");
    assert_contains(
        &msg,
        &[&format!("{PATH}:{line}:"), "missing key `rider.Izz`"],
    );
    let msg = parse_err(&schwinn_with("", "g", ""));
    assert_contains(&msg, &["missing key `g`"]);
}

#[test]
fn missing_body_tables_are_zero_bodies() {
    let text = shipped("schwinn-crown.toml");
    let cut = text.find("[rack]").unwrap();
    let rest = &text[cut..];
    let end = rest[1..].find('[').map_or(rest.len(), |i| i + 1);
    let text = format!("{}{}", &text[..cut], &rest[end..]);
    let Description::Jbike6(j) = parse(&text).unwrap().description else {
        panic!()
    };
    assert_eq!(j.rack, Body::default());
    assert_eq!(j.rider, Jbike6::schwinn_crown().rider);
}

#[test]
fn toml_syntax_errors_name_the_file_and_line() {
    let text = benchmark_with("mB", "mB = = 85");
    let msg = parse_err(&text);
    let line = line_of(&text, "mB");
    assert_contains(&msg, &[&format!("{PATH}:{line}:"), "TOML syntax error"]);
    let text = benchmark_with("mB", "mB = 85\nmB = 86");
    let msg = parse_err(&text);
    assert_contains(&msg, &[&format!("{PATH}:{}:", line + 1), "duplicate key"]);
    let msg = parse_err("format = \"benchmark\"\n[rider\n");
    assert_contains(&msg, &[&format!("{PATH}:2:"), "TOML syntax error"]);
}

#[test]
fn unreadable_files_are_errors() {
    let e = Bike::load(root().join("bikes/no-such-bike.toml")).unwrap_err();
    assert_contains(&e.to_string(), &["no-such-bike.toml", "cannot read"]);
}

#[test]
fn arbitrary_text_never_panics() {
    use proptest::prelude::*;
    let base = shipped("schwinn-crown.toml");
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases: 256,
        ..ProptestConfig::default()
    });
    runner
        .run(
            &(any::<String>(), 0..base.len(), 0usize..20),
            |(s, at, cut)| {
                let _ = parse(&s);
                // Splice random text into a real file, at a char boundary.
                let at = (0..=at)
                    .rev()
                    .find(|&i| base.is_char_boundary(i))
                    .unwrap_or(0);
                let end = (at + cut).min(base.len());
                let end = (end..=base.len())
                    .find(|&i| base.is_char_boundary(i))
                    .unwrap_or(base.len());
                let text = format!("{}{}{}", &base[..at], s, &base[end..]);
                if let Ok(b) = parse(&text) {
                    let _ = b.validate();
                    let _ = b.to_toml_string();
                }
                Ok(())
            },
        )
        .unwrap();
}

// ---------------------------------------------------------------------------------------------------
// Validation: one test per rule

#[test]
fn zero_wheelbase_is_invalid() {
    let text = benchmark_with("w", "w = 0");
    let line = line_of(&text, "w =");
    let msg = violation_msg(&text, "w");
    assert_contains(
        &msg,
        &[
            &format!("{PATH}:{line}:"),
            "parameter `w` = 0",
            "wheelbase must not be 0",
        ],
    );
    let msg = violation_msg(
        &schwinn_with("", "wheelbase", "wheelbase = 0.0"),
        "wheelbase",
    );
    assert_contains(&msg, &["`wheelbase` = 0", "must not be 0"]);
}

#[test]
fn negative_wheel_radius_is_invalid() {
    let msg = violation_msg(&benchmark_with("rR", "rR = -0.3"), "rR");
    assert_contains(&msg, &["parameter `rR` = -0.3", "radius must be >= 0"]);
    let msg = violation_msg(
        &schwinn_with("front_wheel", "diameter", "diameter = -0.5"),
        "front_wheel.diameter",
    );
    assert_contains(
        &msg,
        &["`front_wheel.diameter` = -0.5", "diameter must be >= 0"],
    );
}

#[test]
fn zero_wheel_radius_needs_zero_spin_inertia() {
    let text = benchmark_with("rF", "rF = 0.0");
    let line = line_of(&text, "rF");
    let msg = violation_msg(&text, "rF");
    assert_contains(
        &msg,
        &[
            &format!("{PATH}:{line}:"),
            "parameter `rF` = 0",
            "must be > 0 unless",
            "`IFyy`",
            "0.28",
        ],
    );
    let msg = violation_msg(
        &schwinn_with("rear_wheel", "diameter", "diameter = 0"),
        "rear_wheel.diameter",
    );
    assert_contains(
        &msg,
        &[
            "`rear_wheel.diameter` = 0",
            "> 0 unless",
            "`rear_wheel.Izz`",
        ],
    );
    // Skates: zero radius and zero spin inertia.
    let text = benchmark_with("rF", "rF = 0.0");
    let text = replace_line(&text, "IFyy", "IFyy = 0.0");
    assert!(parse(&text).unwrap().validate().is_ok());
}

#[test]
fn negative_masses_are_invalid() {
    let text = benchmark_with("mB", "mB = -1");
    let line = line_of(&text, "mB");
    let msg = violation_msg(&text, "mB");
    assert_eq!(
        msg,
        format!("{PATH}:{line}: parameter `mB` = -1: masses must be >= 0")
    );
    let msg = violation_msg(
        &schwinn_with("basket", "mass", "mass = -2.5"),
        "basket.mass",
    );
    assert_contains(&msg, &["`basket.mass` = -2.5", "masses must be >= 0"]);
    let msg = violation_msg(
        &schwinn_with("rear_wheel", "mass", "mass = -1"),
        "rear_wheel.mass",
    );
    assert_contains(&msg, &["masses must be >= 0"]);
}

#[test]
fn some_front_mass_is_required() {
    let text = benchmark_with("mH", "mH = 0.0");
    let text = replace_line(&text, "mF", "mF = 0");
    let msg = violation_msg(&text, "mH, mF");
    assert_contains(
        &msg,
        &["parameter `mH, mF` = 0", "at least one front mass", "> 0"],
    );
    let text = schwinn_with("fork", "mass", "mass = 0");
    let text = schwinn_with_text(&text, "basket", "mass", "mass = 0");
    let text = schwinn_with_text(&text, "front_wheel", "mass", "mass = 0");
    let msg = violation_msg(&text, "fork.mass, basket.mass, front_wheel.mass");
    assert_contains(
        &msg,
        &["at least one front mass (fork, basket or front wheel) must be > 0"],
    );
    // The front wheel alone is enough.
    let text = schwinn_with("fork", "mass", "mass = 0");
    let text = schwinn_with_text(&text, "basket", "mass", "mass = 0");
    assert!(parse(&text).unwrap().validate().is_ok());
}

/// Like [`schwinn_with`], on a given text.
fn schwinn_with_text(text: &str, table: &str, key: &str, replacement: &str) -> String {
    let mut in_table = false;
    let mut done = false;
    let mut out = Vec::new();
    for l in text.lines() {
        if l.starts_with('[') {
            in_table = l.trim() == format!("[{table}]");
        }
        if in_table && !done && is_key_line(l, key) {
            done = true;
            out.push(replacement.to_string());
        } else {
            out.push(l.to_string());
        }
    }
    assert!(done);
    out.join("\n") + "\n"
}

#[test]
fn some_mass_must_be_above_the_ground() {
    let text = tms_with("zB", "zB = 0.1");
    let text = replace_line(&text, "zH", "zH = 0.0");
    let line = line_of(&text, "zH");
    let msg = violation_msg(&text, "zH");
    assert_contains(
        &msg,
        &[
            &format!("{PATH}:{line}:"),
            "parameter `zH` = 0",
            "some mass must be above the ground",
        ],
    );
}

#[test]
fn negative_principal_inertias_are_invalid() {
    let msg = violation_msg(&benchmark_with("IByy", "IByy = -1.0"), "IByy");
    assert_contains(
        &msg,
        &[
            "parameter `IByy` = -1",
            "principal moments of inertia must be >= 0",
        ],
    );
    let msg = violation_msg(&benchmark_with("IFxx", "IFxx = -0.1"), "IFxx");
    assert_contains(&msg, &["`IFxx` = -0.1", "must be >= 0"]);
    // IBxx IBzz = 25.76 < IBxz² = 36: a negative in-plane principal moment.
    let msg = violation_msg(&benchmark_with("IBxz", "IBxz = 6.0"), "IBxz");
    assert_contains(
        &msg,
        &[
            "parameter `IBxz` = 6",
            "principal moments of inertia must be >= 0",
        ],
    );
    let msg = violation_msg(&schwinn_with("rider", "I11", "I11 = -10.5"), "rider.I11");
    assert_contains(
        &msg,
        &[
            "`rider.I11` = -10.5",
            "principal moments of inertia must be >= 0",
        ],
    );
}

/// The warnings of a bike file that must parse and validate.
#[track_caller]
fn warnings_of(text: &str) -> (Bike, Vec<Warning>) {
    let bike = parse(text).unwrap_or_else(|e| panic!("{e}"));
    let w = bike
        .validate()
        .unwrap_or_else(|v| panic!("invalid, but should be valid: {v:?}"));
    (bike, w)
}

/// The one warning of a bike file, as text, and the line it points to.
#[track_caller]
fn one_warning(text: &str) -> (String, Option<usize>) {
    let (bike, w) = warnings_of(text);
    assert_eq!(w.len(), 1, "{w:?}");
    let line = w[0]
        .param()
        .and_then(|p| bike.location_of(p))
        .and_then(|l| l.line);
    (w[0].to_string(), line)
}

#[test]
fn broken_triangle_inequalities_are_warnings() {
    // Measured bodies break them by a few percent (issue 10): the equations are formed all the same.
    // IBxx + IBzz = 12 < IByy.
    let text = benchmark_with("IByy", "IByy = 12.5");
    let (msg, line) = one_warning(&text);
    assert_eq!(
        msg,
        "parameter `IByy` = 12.5: principal moments of inertia should obey the triangle inequality \
         IByy <= IBxx + IBzz = 12 (off by 4.17 %); IByy does not enter the linearized equations, which \
         are formed all the same"
    );
    assert_eq!(line, Some(line_of(&text, "IByy = 12.5")));
    // The in-plane principal moments differ by sqrt((9.2 - 2.8)^2 + 4 2.4^2) = 8 > IByy.
    let (msg, _) = one_warning(&benchmark_with("IByy", "IByy = 7.5"));
    assert_contains(
        &msg,
        &[
            "parameter `IByy` = 7.5: principal moments of inertia should obey the triangle inequality \
             IByy >= the difference of the in-plane principal moments, sqrt((IBxx - IBzz)^2 + 4 IBxz^2) \
             = 7.99999999", // 8 but for rounding
            "(off by 6.25 %); IByy does not enter the linearized equations",
        ],
    );
    let text = schwinn_with("rider", "Izz", "Izz = 13.5");
    let (msg, line) = one_warning(&text);
    assert_eq!(line, Some(line_of(&text, "Izz = 13.5")));
    assert_contains(
        &msg,
        &[
            "parameter `rider.Izz` = 13.5",
            "triangle inequality rider.Izz <= rider.I11 + rider.I22 = 13 (off by 3.85 %)",
            "; the linearized equations are formed all the same",
        ],
    );
    let (msg, _) = one_warning(&schwinn_with("fork", "I11", "I11 = 0.07"));
    assert_contains(
        &msg,
        &["`fork.I11` = 0.07", "fork.I11 <= fork.I22 + fork.Izz"],
    );
    // Wheels: polar <= 2 diametral.
    let (msg, _) = one_warning(&benchmark_with("IRyy", "IRyy = 0.13"));
    assert_contains(
        &msg,
        &[
            "`IRyy` = 0.13",
            "triangle inequality IRyy <= 2 IRxx = 0.1206",
        ],
    );
    let (msg, _) = one_warning(&schwinn_with("rear_wheel", "Izz", "Izz = 0.2"));
    assert_contains(&msg, &["rear_wheel.Izz <= 2 rear_wheel.Ixx"]);
    // A design that breaks one is valid in a sweep too.
    let (bike, _) = warnings_of(&benchmark_with("IByy", "IByy = 12.5"));
    assert!(bike.is_valid_with(&Matrices::from_benchmark(&bike.benchmark())));
    // What makes the model meaningless stays an error: a negative principal moment.
    let msg = violation_msg(&benchmark_with("IByy", "IByy = -1.0"), "IByy");
    assert_contains(&msg, &["principal moments of inertia must be >= 0"]);
}

#[test]
fn bodies_exactly_on_the_triangle_limit_are_valid() {
    // A thin disk wheel (polar = 2 diametral, as the Schwinn's), a thin rod, a lamina.
    let mut b = Benchmark::meijaard2007();
    b.IRxx = 0.1;
    b.IRyy = 0.2;
    // A thin rod, tilted in the xz plane: in-plane moments 0 and I, out of plane I.
    let (s, c) = 0.3_f64.sin_cos();
    let i = 0.7;
    b.IHxx = i * s * s;
    b.IHzz = i * c * c;
    b.IHxz = i * s * c;
    b.IHyy = i;
    assert_eq!(validate_benchmark(&b), Ok(vec![]));
    // A lamina in the jbike6 plane: Izz = I11 + I22.
    let mut j = Jbike6::schwinn_crown();
    j.rider.I11 = 0.1;
    j.rider.I22 = 0.2;
    j.rider.Izz = 0.1 + 0.2;
    let bike = Bike::new("lamina", Description::Jbike6(j));
    assert_eq!(bike.validate(), Ok(vec![]));
}

#[test]
fn gravity_must_be_positive() {
    let msg = violation_msg(&benchmark_with("g", "g = 0.0"), "g");
    assert_contains(&msg, &["parameter `g` = 0", "g must be > 0"]);
    let msg = violation_msg(&schwinn_with("", "g", "g = -9.81"), "g");
    assert_contains(&msg, &["parameter `g` = -9.81", "g must be > 0"]);
}

#[test]
fn a_singular_mass_matrix_is_invalid() {
    // TMS with a vertical steer axis through the front point mass, no trail and no inertia: the front
    // assembly has no steer inertia, so M0 is singular.
    let text = tms_with("lam_deg", "lam = 0.0");
    let text = replace_line(&text, "xH", "xH = 1.0");
    let msg = violation_msg(&text, "det M0");
    assert_contains(
        &msg,
        &[PATH, "parameter `det M0` = 0", "det M0 must be > 0"],
    );
}

#[test]
fn every_violation_is_reported() {
    let text = benchmark_with("mB", "mB = -1");
    let text = replace_line(&text, "g", "g = 0");
    let v = violations(&text);
    let params: Vec<&str> = v.iter().map(|v| v.param.as_str()).collect();
    assert!(
        params.contains(&"mB") && params.contains(&"g"),
        "{params:?}"
    );
}

#[test]
fn benchmark_validation_works_without_a_file() {
    let mut b = Benchmark::meijaard2007();
    assert_eq!(validate_benchmark(&b), Ok(vec![]));
    assert_eq!(b.validate(), Ok(vec![]));
    b.mB = -1.0;
    let v = validate_benchmark(&b).unwrap_err();
    assert_eq!(v.len(), 1);
    assert_eq!(v[0].location, None);
    assert_eq!(v[0].to_string(), "parameter `mB` = -1: masses must be >= 0");
    b.mB = f64::NAN;
    let v = validate_benchmark(&b).unwrap_err();
    assert!(v.iter().any(|v| v.rule.contains("finite")), "{v:?}");
}

#[test]
fn centre_of_mass_behind_the_rear_contact_tips_over() {
    let bike = parse(&benchmark_with("xB", "xB = -0.3")).unwrap();
    let w = bike.validate().unwrap();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(matches!(w[0], Warning::TipsOver { x_t, w } if x_t < 0.0 && w == 1.02));
    assert_contains(&w[0].to_string(), &["behind the rear contact", "tips over"]);
    let bike = parse(&benchmark_with("xB", "xB = 1.5")).unwrap();
    let w = bike.validate().unwrap();
    assert_contains(
        &w[0].to_string(),
        &["ahead of the front contact", "tips over"],
    );
}

#[test]
fn overlapping_wheels_are_a_warning() {
    let bike = parse(&benchmark_with("w", "w = 0.6")).unwrap();
    let w = bike.validate().unwrap();
    assert!(
        w.iter().any(|w| matches!(w, Warning::WheelsOverlap { .. })),
        "{w:?}"
    );
    assert!(w.iter().any(|w| w.to_string().contains("wheels overlap")));
}

// ---------------------------------------------------------------------------------------------------
// Parameters by name

#[test]
fn benchmark_parameters_by_name() {
    let mut bike = Bike::meijaard2007();
    assert_eq!(
        bike.param_names(),
        Benchmark::NAMES.map(String::from).to_vec()
    );
    assert_eq!(bike.get_param("mB"), Some(85.0));
    bike.set_param("mB", 90.0).unwrap();
    assert_eq!(bike.benchmark().mB, 90.0);
    bike.set_param("lam_deg", 20.0).unwrap();
    assert_eq!(bike.benchmark().lam, 20_f64.to_radians());
    assert!((bike.get_param("lam_deg").unwrap() - 20.0).abs() < 1e-13);
    let id = bike.param_id("IBxz").unwrap();
    bike.set(id, 1.5);
    assert_eq!(bike.get(id), 1.5);
    assert_eq!(bike.benchmark().IBxz, 1.5);
    assert_eq!(bike.get_param("nope"), None);
}

#[test]
fn unknown_parameter_names_suggest_the_closest() {
    let mut bike = Bike::meijaard2007();
    let msg = bike.set_param("IBxy", 1.0).unwrap_err().to_string();
    assert_contains(&msg, &["unknown parameter `IBxy`", "did you mean `IBxz`?"]);
    // `_deg` only on angles.
    assert!(bike.set_param("mB_deg", 1.0).is_err());
    let mut bike = Bike::load(root().join("bikes/schwinn-crown.toml")).unwrap();
    let msg = bike.set_param("rider.mas", 1.0).unwrap_err().to_string();
    assert_contains(
        &msg,
        &["`rider.mas`", "jbike6", "did you mean `rider.mass`?"],
    );
    let msg = bike.set_param("fork.x", 1.0).unwrap_err().to_string();
    assert_contains(&msg, &["`fork.x`", "did you mean `fork.u`?"]);
    let msg = bike
        .set_param("head_angel_deg", 1.0)
        .unwrap_err()
        .to_string();
    assert_contains(&msg, &["did you mean `head_angle_deg`?"]);
}

#[test]
fn non_finite_values_are_refused_by_name() {
    let mut bike = Bike::meijaard2007();
    let e = bike.set_param("mB", f64::NAN).unwrap_err();
    assert_contains(&e.to_string(), &["`mB`", "must be a finite number"]);
    // The handle does no checks; validation catches it.
    let id = bike.param_id("mB").unwrap();
    bike.set(id, f64::INFINITY);
    let v = bike.validate().unwrap_err();
    assert!(
        v.iter()
            .any(|v| v.param == "mB" && v.rule.contains("finite")),
        "{v:?}"
    );
}

#[test]
fn jbike6_parameters_by_name() {
    let mut bike = Bike::load(root().join("bikes/schwinn-crown.toml")).unwrap();
    let names = bike.param_names();
    assert_eq!(names.len(), 47);
    for n in [
        "wheelbase",
        "head_angle",
        "trail",
        "g",
        "rear_wheel.diameter",
        "front_wheel.Izz",
        "rider.mass",
        "rider.x",
        "frame.alpha",
        "rack.y",
        "fork.u",
        "fork.v",
        "fork.alpha",
        "basket.I22",
    ] {
        assert!(names.contains(&n.to_string()), "{n}");
    }
    // Every name reads back its own value through get_param and set_param.
    for (i, n) in names.iter().enumerate() {
        let x = bike.get_param(n).unwrap();
        bike.set_param(n, x + i as f64).unwrap();
        assert_eq!(bike.get_param(n), Some(x + i as f64), "{n}");
    }
    let mut bike = Bike::load(root().join("bikes/schwinn-crown.toml")).unwrap();
    assert!((bike.get_param("head_angle_deg").unwrap() - 70.977782).abs() < 1e-12);
    bike.set_param("rider.mass", 70.0).unwrap();
    bike.set_param("fork.alpha_deg", 10.0).unwrap();
    let Description::Jbike6(j) = &bike.description else {
        panic!()
    };
    assert_eq!(j.rider.mass, 70.0);
    assert_eq!(j.fork.alpha, 10_f64.to_radians());
    assert_eq!(bike.benchmark().mB, 70.0 + 2.5 + 2.0);
}

#[test]
fn a_fork_in_uv_turns_with_the_head_angle_and_one_in_xy_does_not() {
    let base = Bike::new("t", Description::Jbike6(Jbike6::schwinn_crown()));
    let mut steeper = base.clone();
    steeper.set_param("head_angle_deg", 75.0).unwrap();
    assert_ne!(steeper.benchmark().xH, base.benchmark().xH);
    assert_ne!(steeper.benchmark().zH, base.benchmark().zH);
    let mut j = Jbike6::schwinn_crown();
    for body in [&mut j.fork, &mut j.basket] {
        let (x, y) = Jbike6::schwinn_crown().front_xy(body);
        body.position = FrontPosition::Ground { x, y };
    }
    let fixed = Bike::new("t", Description::Jbike6(j));
    assert!((fixed.benchmark().xH - base.benchmark().xH).abs() < 1e-15);
    let mut fixed_steeper = fixed.clone();
    fixed_steeper.set_param("head_angle_deg", 75.0).unwrap();
    assert_eq!(fixed_steeper.benchmark().xH, fixed.benchmark().xH);
    assert_eq!(fixed_steeper.benchmark().zH, fixed.benchmark().zH);
    assert!(fixed.get_param("fork.x").is_some() && fixed.get_param("fork.u").is_none());
}

#[test]
#[should_panic(expected = "another layout")]
fn a_handle_from_another_layout_panics() {
    let bench = Bike::meijaard2007();
    let id = bench.param_id("w").unwrap();
    let mut jb = Bike::new("t", Description::Jbike6(Jbike6::schwinn_crown()));
    jb.set(id, 1.0);
}

#[test]
fn a_changed_parameter_no_longer_points_at_its_file_line() {
    let mut bike = parse(&shipped("benchmark.toml")).unwrap();
    bike.set_param("mB", -5.0).unwrap();
    let v = bike.validate().unwrap_err();
    assert_eq!(v[0].param, "mB");
    assert_eq!(v[0].location, None);
    assert_eq!(v[0].to_string(), "parameter `mB` = -5: masses must be >= 0");
    // Another parameter still does.
    let mut bike = parse(&benchmark_with("mH", "mH = -4")).unwrap();
    bike.set_param("mB", 80.0).unwrap();
    let v = bike.validate().unwrap_err();
    assert!(v[0].to_string().starts_with(PATH), "{}", v[0]);
}

// ---------------------------------------------------------------------------------------------------
// Writing and round trips

fn assert_bit_identical(a: &Bike, b: &Bike) {
    assert_eq!(a.name, b.name);
    assert_eq!(a.about, b.about);
    assert_eq!(a.format(), b.format());
    assert_eq!(a.param_names(), b.param_names());
    for n in a.param_names() {
        let (x, y) = (a.get_param(&n).unwrap(), b.get_param(&n).unwrap());
        assert_eq!(x.to_bits(), y.to_bits(), "{n}: {x:?} vs {y:?}");
    }
    assert_eq!(a.description, b.description);
}

#[test]
fn every_shipped_bike_round_trips_bit_identically() {
    let mut count = 0;
    for entry in std::fs::read_dir(root().join("bikes")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        count += 1;
        let bike = Bike::load(&path).unwrap();
        let text = bike.to_toml_string();
        let back = parse(&text).unwrap_or_else(|e| panic!("{}: {e}\n{text}", path.display()));
        assert_bit_identical(&bike, &back);
        // Its benchmark conversion too.
        let bench = bike.to_benchmark_bike();
        assert_eq!(bench.format(), "benchmark");
        assert_eq!(bench.name, bike.name);
        let back = parse(&bench.to_toml_string()).unwrap();
        assert_bit_identical(&bench, &back);
        for (x, y) in bike
            .benchmark()
            .to_array()
            .iter()
            .zip(back.benchmark().to_array())
        {
            assert_eq!(x.to_bits(), y.to_bits());
        }
    }
    assert!(count >= 3);
}

#[test]
fn awkward_values_round_trip() {
    let mut j = Jbike6::schwinn_crown();
    j.trail = -0.0;
    j.rider.I11 = 1e-7;
    j.rider.I22 = 1.0 / 3.0;
    j.rider.Izz = 1e300;
    j.frame.x = 5e-324;
    j.rack.alpha = 7.0_f64.to_radians();
    j.basket.position = FrontPosition::Ground {
        x: 1.1,
        y: 2.0 / 3.0,
    };
    let mut bike = Bike::new("a \"quoted\" name", Description::Jbike6(j));
    bike.about = Some("two\nlines".to_string());
    let back = parse(&bike.to_toml_string()).unwrap();
    assert_bit_identical(&bike, &back);
    let mut b = Benchmark::meijaard2007();
    b.lam = 0.1 + 0.2;
    b.IBxz = -1.23456789012345e-12;
    let bike = Bike::new("b", Description::Benchmark(b));
    let back = parse(&bike.to_toml_string()).unwrap();
    assert_bit_identical(&bike, &back);
}

#[test]
fn written_files_have_the_expected_shape() {
    let text = Bike::meijaard2007().to_toml_string();
    assert!(text.contains("format = \"benchmark\""));
    assert!(text.contains("lam = 0.3141592653589793"));
    assert!(text.contains("IBxz = 2.4"));
    let text = Bike::new("s", Description::Jbike6(Jbike6::schwinn_crown())).to_toml_string();
    assert!(text.contains("format = \"jbike6\""));
    assert!(text.contains("[fork]") && text.contains("\nu = 0.0 "));
}
