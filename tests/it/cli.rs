//! The one-bike commands through the binary: JBike6's own printout for its Schwinn Crown, the jbike6
//! sign convention, the eigenvalue table, and exit status 2 (never a panic) on bad input.

use crate::support::{list, mat, num, reference, root};
use std::path::Path;
use std::process::{Command, Output};
use whipple::bike::Bike;
use whipple::linear::Matrices;
use whipple::stability::{self, CharPoly};

fn whipple(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_whipple"))
        .args(args)
        .output()
        .unwrap()
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn schwinn_crown_gives_the_weave_and_capsize_speeds_jbike6_printed() {
    let r = reference("schwinn_crown_jbike6.toml");
    let p = &r["jbike6_printed"];
    let bike = Bike::load(root().join("bikes/schwinn-crown.toml")).unwrap();
    assert_eq!(bike.benchmark().g, 9.80665);
    let cp = CharPoly::new(&Matrices::from_benchmark(&bike.benchmark()));
    let c = stability::critical_speeds(&cp, 0.0, 10.0);
    let (w, k) = (c.weave.unwrap(), c.capsize.unwrap());
    assert!((w - num(&p["weave_speed"])).abs() < 1e-12, "weave {w}");
    assert!((k - num(&p["capsize_speed"])).abs() < 1e-12, "capsize {k}");
    // JBike6 interpolated its double root from a speed grid; the exact one is near it.
    let d = stability::double_roots(&cp, 0.0, 10.0);
    assert_eq!(d.len(), 1);
    assert!(
        (d[0].speed - num(&p["double_root_speed_interpolated"])).abs() < 1e-3,
        "{d:?}"
    );
    assert!(
        (d[0].eigenvalue - num(&p["double_root_eigenvalue_interpolated"])).abs() < 1e-3,
        "{d:?}"
    );

    // The same through the CLI, and in JBike6's convention with the signs JBike6 printed.
    let out = json(&whipple(&[
        "analyze",
        path(&root().join("bikes/schwinn-crown.toml")),
        "--convention",
        "jbike6",
        "--format",
        "json",
    ]));
    assert!((out["weave_speed"].as_f64().unwrap() - num(&p["weave_speed"])).abs() < 1e-12);
    assert!((out["capsize_speed"].as_f64().unwrap() - num(&p["capsize_speed"])).abs() < 1e-12);
    for (key, printed) in [
        ("M0", "M0"),
        ("C1", "C1"),
        ("K0", "K0_times_g"),
        ("K2", "K2"),
    ] {
        let want = mat(&p[printed]);
        let got = &out["matrices"][key];
        for i in 0..2 {
            for j in 0..2 {
                let g = got[i][j].as_f64().unwrap();
                // JBike6 printed 4 decimals (g K0 to 0.1 after its 1e3 scale factor).
                let tol = if key == "K0" { 0.05 } else { 0.5e-4 };
                assert!(
                    (g - want[i][j]).abs() <= tol * (1.0 + 1e-9),
                    "{key}[{i}][{j}] {g} vs {}",
                    want[i][j]
                );
            }
        }
    }
}

#[test]
fn jbike6_convention_of_the_benchmark_bike_matches_jbike6_at_4_6_m_per_s() {
    let r = reference("schwinn_crown_jbike6.toml");
    let p = &r["jbike6_printed_benchmark_bike_at_4_6"];
    let bench = path(&root().join("bikes/benchmark.toml")).to_string();
    let out = json(&whipple(&[
        "analyze",
        &bench,
        "--convention",
        "jbike6",
        "--format",
        "json",
    ]));
    for (key, printed) in [
        ("M0", "M0"),
        ("C1", "C1"),
        ("K0", "K0_times_g"),
        ("K2", "K2"),
    ] {
        let want = mat(&p[printed]);
        for i in 0..2 {
            for j in 0..2 {
                let g = out["matrices"][key][i][j].as_f64().unwrap();
                assert!(
                    (g - want[i][j]).abs() < 1e-11,
                    "{key}[{i}][{j}] {g} vs {}",
                    want[i][j]
                );
            }
        }
    }
    assert!((out["weave_speed"].as_f64().unwrap() - num(&p["weave_speed"])).abs() < 1e-12);
    assert!((out["capsize_speed"].as_f64().unwrap() - num(&p["capsize_speed"])).abs() < 1e-12);
    // The eigenvalue table at 4.6 m/s, against JBike6's printout.
    let eig = json(&whipple(&[
        "eig",
        &bench,
        "--speeds",
        "4.6:4.6:1",
        "--format",
        "json",
    ]));
    let rows = eig.as_array().unwrap();
    assert_eq!(rows.len(), 4);
    let want = p["eigenvalues_at_4_6"].as_array().unwrap();
    for w in want {
        let w = list(w);
        assert!(
            rows.iter()
                .any(|row| (row["re"].as_f64().unwrap() - w[0]).abs() < 1e-12
                    && (row["im"].as_f64().unwrap() - w[1]).abs() < 1e-12),
            "{w:?} not in {rows:?}"
        );
    }
}

#[test]
fn the_eigenvalue_table_has_four_labelled_rows_per_speed() {
    let out = whipple(&[
        "eig",
        path(&root().join("bikes/benchmark.toml")),
        "--speeds",
        "0:10:11",
        "--format",
        "csv",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("speed,mode,re,im"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 44);
    for chunk in rows.chunks(4) {
        let modes: Vec<&str> = chunk.iter().map(|r| r[1]).collect();
        assert_eq!(modes, ["weave", "weave", "capsize", "castor"]);
    }
}

#[test]
fn eig_arrow_to_a_pipe_is_the_file_and_a_closed_pipe_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let bike = root().join("bikes/benchmark.toml");
    let file = dir.path().join("eig.arrow");
    let run = |out: &str| {
        let speeds = ["--speeds", "-10:10:2001"];
        let format = ["--format", "arrow", "--vectors", "--out", out];
        whipple(&[&["eig", path(&bike)][..], &speeds, &format].concat())
    };
    let out = run(path(&file));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Standard output is a pipe here: rows cannot be placed out of order in it.
    let piped = run("/dev/stdout");
    assert!(
        piped.status.success(),
        "{}",
        String::from_utf8_lossy(&piped.stderr)
    );
    assert!(piped.stdout == std::fs::read(&file).unwrap());
    let batches = whipple::output::ipc::read_file(&file).unwrap();
    let rows: usize = batches.iter().map(|b| b.num_rows()).sum();
    assert_eq!(rows, 4 * 2001);

    // A reader that goes away early: a quiet end, as grep and ripgrep, not a panic.
    let mut child = Command::new(env!("CARGO_BIN_EXE_whipple"))
        .args(["eig", path(&bike), "--speeds", "0:10:200001"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(child.stdout.take().unwrap()),
        &mut first,
    )
    .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(first.contains("speed (m/s)"), "{first}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.is_empty(), "{err}");
}

/// The commands that print their results on standard output, with arguments that print a lot.
fn printing_commands() -> Vec<Vec<String>> {
    let bike = root().join("bikes/benchmark.toml");
    let bike = path(&bike).to_string();
    let study = root().join("studies/smoke.toml");
    let study = path(&study).to_string();
    let v = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    vec![
        v(&["analyze", &bike]),
        v(&["analyze", &bike, "--format", "json"]),
        v(&["check", &study, &study]),
        v(&["convert", &bike, "--to", "jbini"]),
        v(&["eig", &bike, "--speeds", "0:10:200001"]),
    ]
}

#[test]
fn a_full_disk_on_standard_output_is_an_error_never_a_panic() {
    for args in printing_commands() {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_whipple"))
            .args(&args)
            .stdout(full)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("error: cannot write to standard output: No space left on device")
                && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn a_closed_pipe_ends_every_command_quietly() {
    for (n, args) in (0..2).flat_map(|_| printing_commands()).enumerate() {
        let mut child = Command::new(env!("CARGO_BIN_EXE_whipple"))
            .args(&args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let stdout = child.stdout.take().unwrap();
        // Closed at once (before a small output is written), then after the first line.
        if n >= printing_commands().len() {
            let mut first = String::new();
            std::io::BufRead::read_line(&mut std::io::BufReader::new(stdout), &mut first).unwrap();
        } else {
            drop(stdout);
        }
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
        assert!(
            !err.contains("panicked") && !err.contains("error"),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn bad_input_exits_2_with_the_reason_and_never_panics() {
    let dir = tempfile::tempdir().unwrap();
    let bench = std::fs::read_to_string(root().join("bikes/benchmark.toml")).unwrap();
    let cases: Vec<(&str, String, &str)> = vec![
        ("empty", String::new(), "empty"),
        (
            "wrong-type",
            bench.replace("mB = 85.0", "mB = \"heavy\""),
            "mB",
        ),
        ("nan", bench.replace("mB = 85.0", "mB = nan"), "finite"),
        ("inf", bench.replace("mB = 85.0", "mB = inf"), "finite"),
        (
            "negative-mass",
            bench.replace("mB = 85.0", "mB = -85.0"),
            "mB",
        ),
        (
            "misspelt",
            bench.replace("IBxz = 2.4", "IBxy = 2.4"),
            "did you mean `IBxz`",
        ),
        ("syntax", bench.replace("mB = 85.0", "mB = = 85.0"), ":"),
        ("zero-g", bench.replace("g = 9.81", "g = 0.0"), "g"),
    ];
    for (name, text, needle) in cases {
        let file = dir.path().join(format!("{name}.toml"));
        std::fs::write(&file, text).unwrap();
        for cmd in [
            vec!["analyze"],
            vec!["eig"],
            vec!["convert", "--to", "benchmark"],
        ] {
            let mut args = cmd.clone();
            args.insert(1, path(&file));
            let out = whipple(&args);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{name} {cmd:?}: {err}");
            assert!(err.contains(needle), "{name} {cmd:?}: {err}");
            assert!(
                err.contains(&format!("{name}.toml")),
                "{name}: the file is named: {err}"
            );
            assert!(!err.contains("panicked"), "{name}: {err}");
            assert!(out.stdout.is_empty(), "{name}: nothing on stdout");
        }
    }
    // Bad arguments are errors too.
    let out = whipple(&[
        "analyze",
        path(&root().join("bikes/benchmark.toml")),
        "--speeds",
        "10:0",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let out = whipple(&[
        "eig",
        path(&root().join("bikes/benchmark.toml")),
        "--speeds",
        "0:10:0",
    ]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn the_shipped_benchmark_conversion_is_what_convert_writes() {
    let out = whipple(&[
        "convert",
        path(&root().join("bikes/schwinn-crown.toml")),
        "--to",
        "benchmark",
    ]);
    assert!(out.status.success());
    let shipped =
        std::fs::read_to_string(root().join("bikes/schwinn-crown-benchmark.toml")).unwrap();
    assert_eq!(String::from_utf8(out.stdout).unwrap(), shipped);
}

/// Any speed range a user can type gives exact results or a clear error: up to ±1e4 m/s the
/// benchmark bike keeps its stable interval, double root and kink optimum (the old scan gave
/// max_stability = +0.000237 1/s over 0..1e4 m/s); beyond, every command refuses with exit 2.
#[test]
fn wide_speed_ranges_are_exact_up_to_the_limit_and_refused_beyond() {
    let bike = root().join("bikes/benchmark.toml");
    let b = path(&bike);
    for range in [
        "--speeds=0:1e4",
        "--speeds=-1e4:1e4",
        "--speeds=-10000:10000",
    ] {
        let j = json(&whipple(&["analyze", b, range, "--format", "json"]));
        let m = &j["margins"];
        let x = m["max_stability"].as_f64().unwrap();
        assert!((x - -0.5107544757270567).abs() < 1e-12, "{range}: {x}");
        assert_eq!(m["max_stability_kind"], "kink", "{range}");
        let w = j["weave_speed"].as_f64().unwrap();
        assert!((w - 4.292382536341103).abs() < 1e-12, "{range}: {w}");
        let c = j["capsize_speed"].as_f64().unwrap();
        assert!((c - 6.024262015388353).abs() < 1e-12, "{range}: {c}");
        let d = j["double_roots"]
            .as_array()
            .unwrap()
            .iter()
            .map(|d| d["speed"].as_f64().unwrap())
            .filter(|v| *v > 0.0)
            .fold(f64::INFINITY, f64::min);
        assert!((d - 0.6842830788924559).abs() < 1e-12, "{range}: {d}");
    }
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("wide.toml");
    std::fs::write(
        &study,
        "name = \"wide\"\nbike = \"BIKE\"\n[[axis]]\nparam = \"c\"\nvalues = [0.08]\n[analysis]\nspeeds = { from = 0.0, to = 1e5 }\n"
            .replace("BIKE", b),
    )
    .unwrap();
    for args in [
        vec!["analyze", b, "--speeds", "0:1e5"],
        vec!["analyze", b, "--speeds=-1e15:0"],
        vec!["eig", b, "--speeds", "0:1e5:3"],
        vec!["plot", "eig", b, "--speeds", "0:2e4:11"],
        vec!["check", path(&study)],
        vec!["run", path(&study), "--out", path(dir.path())],
    ] {
        let out = whipple(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("10000 m/s"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

/// The first-hour findings: `none` without a unit, no negative zero in JSON or CSV, and both speed
/// forms in every command (a range's count is not used and `analyze` says so).
#[test]
fn absent_values_negative_zeros_and_both_speed_forms() {
    let tms = root().join("bikes/tms.toml");
    let bench = root().join("bikes/benchmark.toml");
    let out = whipple(&["analyze", path(&tms)]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("capsize speed = none\n"), "{text}");
    assert!(
        !text.contains("none m/s") && !text.contains("none rad/s"),
        "{text}"
    );
    // The tms bike's C1 has a negative zero entry; JSON shows it as 0.0.
    let out = whipple(&["analyze", path(&tms), "--format", "json"]);
    let text = String::from_utf8(out.stdout.clone()).unwrap();
    assert!(
        !text.contains("-0.0,") && !text.contains("-0.0\n"),
        "{text}"
    );
    assert_eq!(json(&out)["matrices"]["C1"][1][0], 0.0);
    // Real eigenvalues mirrored to negative speeds, and eigenvector components, are +0.
    let out = whipple(&[
        "eig",
        path(&bench),
        "--speeds=-10:10:21",
        "--format",
        "csv",
        "--vectors",
    ]);
    assert!(out.status.success());
    let csv = String::from_utf8(out.stdout).unwrap();
    let fields = csv.lines().skip(1).flat_map(|l| l.split(','));
    assert_eq!(fields.filter(|f| *f == "-0" || *f == "-0.0").count(), 0);
    let json_rows = whipple(&[
        "eig",
        path(&bench),
        "--speeds=-10:10:21",
        "--format",
        "json",
    ]);
    let text = String::from_utf8(json_rows.stdout).unwrap();
    assert!(
        !text.contains("-0.0,") && !text.contains("-0.0\n"),
        "{text}"
    );
    // MIN:MAX for eig (11 speeds), MIN:MAX:COUNT for analyze (a note, the same analysis).
    let short = whipple(&["eig", path(&bench), "--speeds", "0:10", "--format", "csv"]);
    let long = whipple(&[
        "eig",
        path(&bench),
        "--speeds",
        "0:10:11",
        "--format",
        "csv",
    ]);
    assert!(short.status.success() && short.stdout == long.stdout);
    let a = whipple(&["analyze", path(&bench), "--speeds", "0:10:11"]);
    let b = whipple(&["analyze", path(&bench), "--speeds", "0:10"]);
    assert!(a.status.success() && a.stdout == b.stdout);
    let note = String::from_utf8(a.stderr).unwrap();
    assert!(note.contains("COUNT = 11 is not used"), "{note}");
    for bad in ["0:10:0", "1:2:3:4", "10:0", "0:1e5"] {
        let out = whipple(&["analyze", path(&bench), "--speeds", bad]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        let out = whipple(&["eig", path(&bench), "--speeds", bad]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
    }
}
