//! Shared helpers: the reference files and the bikes shipped with the project.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The project root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A reference file of `tests/data/reference/` (copies of `shared/reference/`), parsed.
pub fn reference(name: &str) -> toml::Value {
    let path = root().join("tests/data/reference").join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    toml::from_str(&text).unwrap()
}

/// A float from a reference value: a TOML float, or a string holding a high-precision decimal, or "nan".
pub fn num(v: &toml::Value) -> f64 {
    match v {
        toml::Value::Float(x) => *x,
        toml::Value::Integer(i) => *i as f64,
        toml::Value::String(s) => s.parse().unwrap(),
        other => panic!("not a number: {other:?}"),
    }
}

/// A 2×2 matrix from a reference value.
pub fn mat(v: &toml::Value) -> [[f64; 2]; 2] {
    let rows = v.as_array().unwrap();
    let row = |i: usize| {
        let r = rows[i].as_array().unwrap();
        [num(&r[0]), num(&r[1])]
    };
    [row(0), row(1)]
}

/// A list of floats from a reference value.
pub fn list(v: &toml::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(num).collect()
}

/// The `whipple` binary built for these tests.
pub fn whipple() -> Command {
    Command::new(env!("CARGO_BIN_EXE_whipple"))
}

/// Checks that a command succeeded, showing its output if not.
#[track_caller]
pub fn ok(out: Output) -> Output {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The tables a run of a study with every format and an eigenvalue table writes.
pub const TABLES: [&str; 6] = [
    "designs.arrow",
    "designs.csv",
    "designs.parquet",
    "eigenvalues.arrow",
    "eigenvalues.csv",
    "eigenvalues.parquet",
];

/// `tests/data/studies/grid.toml`: 36 designs in 8 chunks, every format.
pub fn grid_study() -> PathBuf {
    root().join("tests/data/studies/grid.toml")
}

/// A file's bytes, or a panic naming it.
pub fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A study file `<name>.toml` in `dir` over `bikes/benchmark.toml`, `body` after its name and bike.
pub fn benchmark_study(dir: &Path, name: &str, body: &str) -> PathBuf {
    let bike = root().join("bikes/benchmark.toml");
    let path = dir.join(format!("{name}.toml"));
    let text = format!("name = \"{name}\"\nbike = \"{}\"\n{body}", bike.display());
    std::fs::write(&path, text).unwrap();
    path
}

/// `whipple run STUDY --out OUT ARGS…`, checked to succeed.
#[track_caller]
pub fn run_study(study: &Path, out: &Path, args: &[&str]) -> Output {
    ok(whipple()
        .arg("run")
        .arg(study)
        .arg("--out")
        .arg(out)
        .args(args)
        .output()
        .unwrap())
}

/// The rows of a CSV table, each a map from the header's names to the fields.
pub fn csv_maps(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    r.records()
        .map(|rec| {
            header
                .iter()
                .cloned()
                .zip(rec.unwrap().iter().map(str::to_string))
                .collect()
        })
        .collect()
}

/// `whipple run STUDY --out OUT ARGS…`, whatever its exit status.
pub fn run_unchecked(study: &Path, out: &Path, args: &[&str]) -> Output {
    whipple()
        .arg("run")
        .arg(study)
        .arg("--out")
        .arg(out)
        .args(args)
        .output()
        .unwrap()
}

/// A command's standard error, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
