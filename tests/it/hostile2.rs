//! The second hostile review (issue 26): axes whose span overflows, a Slurm array index rerun
//! without its shard count, and a Parquet-only merge's needless warning.

use std::path::{Path, PathBuf};

use crate::support::{benchmark_study, csv_maps, run_study, stderr, whipple};

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("whipple-hostile2-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn column(out: &Path, name: &str) -> Vec<f64> {
    csv_maps(&out.join("designs.csv"))
        .iter()
        .map(|r| r[name].parse::<f64>().unwrap())
        .collect()
}

#[test]
fn axes_whose_span_overflows_give_finite_values() {
    let dir = scratch("spans");
    // linspace: the middle value of −1e308 … 1e308 is 0, and every value is finite.
    let study = benchmark_study(
        &dir,
        "wide-grid",
        r#"
[[axis]]
param = "IBxz"
linspace = { from = -1e308, to = 1e308, count = 5 }

[analysis]
speeds = { from = 0.0, to = 10.0 }

[output]
formats = ["csv"]
"#,
    );
    let out = dir.join("grid");
    run_study(&study, &out, &[]);
    assert_eq!(
        column(&out, "IBxz"),
        vec![-1e308, -5e307, 0.0, 5e307, 1e308]
    );
    // uniform −1e308 … 1e308 and loguniform 5e-324 … 1e308: finite, inside the ends, and the
    // loguniform values spread over the decades (their logarithms uniform: mean near the middle).
    let study = benchmark_study(
        &dir,
        "wide-sample",
        r#"
[sample]
method = "sobol"
count = 256

[[axis]]
param = "IBxz"
uniform = { from = -1e308, to = 1e308 }

[[axis]]
param = "IHxz"
loguniform = { from = 5e-324, to = 1e308 }

[analysis]
speeds = { from = 0.0, to = 10.0 }

[output]
formats = ["csv"]
"#,
    );
    let out = dir.join("sample");
    run_study(&study, &out, &[]);
    let u = column(&out, "IBxz");
    assert!(u.iter().all(|x| x.is_finite() && x.abs() <= 1e308), "{u:?}");
    assert!(u.iter().any(|&x| x < -1e307) && u.iter().any(|&x| x > 1e307));
    let l = column(&out, "IHxz");
    assert!(
        l.iter()
            .all(|x| x.is_finite() && *x >= 5e-324 && *x <= 1e308),
        "{l:?}"
    );
    let (a, b) = ((5e-324f64).ln(), (1e308f64).ln());
    let mean = l.iter().map(|x| (x.ln() - a) / (b - a)).sum::<f64>() / l.len() as f64;
    assert!(
        (mean - 0.5).abs() < 0.05,
        "mean of the unit log coordinate {mean}"
    );
}

/// A study in parts of 2 chunks of 2 designs: 12 designs, 3 parts.
fn parted(dir: &Path, name: &str, formats: &str) -> PathBuf {
    benchmark_study(
        dir,
        name,
        &format!(
            r#"
[[axis]]
param = "c"
linspace = {{ from = 0.0, to = 0.1, count = 12 }}

[analysis]
speeds = {{ from = 0.0, to = 10.0 }}

[output]
formats = {formats}
part_designs = 4

[run]
chunk = 2
"#
        ),
    )
}

#[test]
fn a_shard_refuses_a_folder_of_shards_of_another_count() {
    let dir = scratch("count");
    let study = parted(&dir, "split", r#"["csv"]"#);
    let out = dir.join("out");
    for k in 0..3 {
        run_study(&study, &out, &["--shard", &format!("{k}/3")]);
    }
    // `sbatch --array=3` of a 3-task array: Slurm says one task, from 3 to 3: shard 0 of 1.
    let o = whipple()
        .arg("run")
        .arg(&study)
        .arg("--out")
        .arg(&out)
        .args(["--shard", "auto"])
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_COUNT", "1")
        .env("SLURM_ARRAY_TASK_MIN", "2")
        .env("SLURM_ARRAY_TASK_MAX", "2")
        .output()
        .unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("shards/shard-0-of-3.json") && e.contains("--shard-count N"),
        "{e}"
    );
    assert!(!out.join("shards/shard-0-of-1.json").exists());
    // The merge of the three is unharmed.
    let o = whipple().arg("merge").arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // With the count, the rerun is shard 2 of 3, finished already.
    let again = dir.join("again");
    for k in 0..2 {
        run_study(&study, &again, &["--shard", &format!("{k}/3")]);
    }
    let o = whipple()
        .arg("run")
        .arg(&study)
        .arg("--out")
        .arg(&again)
        .args(["--shard", "auto", "--shard-count", "3"])
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_COUNT", "1")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(again.join("shards/shard-2-of-3.json").exists());
}

#[test]
fn a_parquet_only_merge_without_plots_says_nothing_of_plots() {
    let dir = scratch("parquet-merge");
    let study = parted(&dir, "pq", r#"["parquet"]"#);
    let out = dir.join("out");
    for k in 0..3 {
        run_study(&study, &out, &["--shard", &format!("{k}/3"), "--quiet"]);
    }
    let o = whipple()
        .arg("merge")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(stderr(&o), "");
    assert!(out.join("designs.parquet").is_file());
}

#[test]
fn check_of_a_huge_eigenvalue_table_stays_in_bounded_memory() {
    let dir = scratch("check-memory");
    let study = benchmark_study(
        &dir,
        "huge",
        r#"
[[axis]]
param = "c"
linspace = { from = 0.0, to = 0.1, count = 1000 }

[[axis]]
param = "w"
linspace = { from = 0.9, to = 1.2, count = 1000 }

[analysis]
speeds = { from = 0.0, to = 10.0 }
eigenvalues = { count = 100000 }

[output]
formats = ["arrow", "csv", "parquet"]
"#,
    );
    // Under 2 GB of address space (the estimate used to build 10⁸ eigenvalue rows per round).
    let o = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 2000000 && exec {} check {}",
            env!("CARGO_BIN_EXE_whipple"),
            study.display()
        ))
        .output()
        .unwrap();
    let (out, err) = (String::from_utf8_lossy(&o.stdout), stderr(&o));
    assert_eq!(o.status.code(), Some(0), "{out}{err}");
    assert!(out.contains("estimated time on this machine"), "{out}");
    // 4·10¹¹ eigenvalue rows cannot fit this disk: check says so, as run would refuse.
    assert!(
        out.contains("do not fit the free space") && out.contains("will refuse to start"),
        "{out}"
    );
}

#[test]
fn check_bounds_each_search_by_its_budget_and_warns_of_one_that_runs_for_days() {
    let dir = scratch("check-search");
    let study = |name: &str, count: u64, starts: u64, budget: u64| {
        benchmark_study(
            &dir,
            name,
            &format!(
                r#"
[[axis]]
param = "c"
linspace = {{ from = 0.0, to = 0.1, count = {count} }}

[[axis]]
param = "w"
linspace = {{ from = 0.9, to = 1.2, count = 5 }}

[analysis]
speeds = {{ from = 0.0, to = 10.0 }}

[[search]]
objective = "minimize weave_speed"
starts = {starts}
budget = {budget}
"#
            ),
        )
    };
    let check = |p: &Path| {
        let o = whipple().arg("check").arg(p).output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    // 4 starts × (budget 50 + 3 points of a 2-axis simplex) + the starts among 32 of the best.
    let small = check(&study("small", 20, 4, 50));
    assert!(
        small.contains("search `minimize weave_speed`: at most")
            && small.contains("(244 evaluations of")
            && small.contains("4 starts × budget 50, and the starts among the 32 best")
            && small.contains("estimated time with the searches: at most"),
        "{small}"
    );
    assert!(!small.contains("warning"), "{small}");
    // 10 000 starts of ten million evaluations each, and the starts among all 10 000 designs.
    let big = check(&study("big", 2000, 10_000, 10_000_000));
    assert!(
        big.contains("(100 000 040 000 evaluations of")
            && big.contains("among the 10000 best")
            && big.contains("warning: this search can run for"),
        "{big}"
    );
}

#[test]
fn the_size_estimates_count_the_study_text_each_part_file_carries() {
    let dir = scratch("text-in-parts");
    let description = "x".repeat(1_000_000);
    let study = benchmark_study(
        &dir,
        "described",
        &format!(
            r#"description = "{description}"

[[axis]]
param = "c"
linspace = {{ from = 0.0, to = 0.1, count = 40 }}

[analysis]
speeds = {{ from = 0.0, to = 10.0 }}

[output]
formats = ["arrow", "parquet"]
layout = "dataset"
part_designs = 10

[run]
chunk = 5
"#
        ),
    );
    let out = dir.join("out");
    run_study(&study, &out, &["--quiet"]);
    let held = |ext: &str| -> f64 {
        std::fs::read_dir(out.join("designs"))
            .unwrap()
            .map(|e| e.unwrap())
            .filter(|e| e.file_name().to_string_lossy().ends_with(ext))
            .map(|e| e.metadata().unwrap().len())
            .sum::<u64>() as f64
    };
    let o = whipple().arg("check").arg(&study).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let estimated = |file: &str| -> f64 {
        let line = text
            .lines()
            .find(|l| l.contains(&format!("estimated size of {file}:")))
            .unwrap_or_else(|| panic!("{text}"));
        let mb: f64 = line
            .split_whitespace()
            .rev()
            .nth(1)
            .unwrap()
            .parse()
            .unwrap();
        assert!(line.ends_with(" MB"), "{line}");
        mb * 1e6
    };
    // Four parts, each with the 1 MB text twice (Arrow) or about 2.3 times (Parquet).
    for (file, ext) in [
        ("designs/*.arrow", ".arrow"),
        ("designs/*.parquet", ".parquet"),
    ] {
        let (e, h) = (estimated(file), held(ext));
        assert!(h > 7e6, "{file}: {h} bytes");
        assert!(
            (e - h).abs() < 0.05 * h,
            "{file}: estimated {e}, written {h}"
        );
    }
}

#[test]
fn a_parquet_only_study_merged_from_shards_is_byte_identical_to_one_machine() {
    let dir = scratch("parquet-bytes");
    let study = benchmark_study(
        &dir,
        "pq-bytes",
        r#"
[sample]
method = "sobol"
count = 60000

[[axis]]
param = "c"
uniform = { from = -0.05, to = 0.15 }

[[axis]]
param = "w"
uniform = { from = 0.8, to = 1.3 }

[analysis]
speeds = { from = 0.0, to = 10.0 }

[output]
formats = ["parquet"]
part_designs = 16384
"#,
    );
    let one = dir.join("one");
    run_study(&study, &one, &["--quiet"]);
    let sharded = dir.join("sharded");
    for k in 0..3 {
        run_study(&study, &sharded, &["--shard", &format!("{k}/3"), "--quiet"]);
    }
    let o = whipple()
        .arg("merge")
        .arg(&sharded)
        .arg("--quiet")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        crate::support::read(&one.join("designs.parquet"))
            == crate::support::read(&sharded.join("designs.parquet")),
        "designs.parquet differs"
    );
}

#[test]
fn a_rider_that_overflows_the_rear_frame_is_blamed_on_the_rider_file() {
    let dir = scratch("rider");
    let data = crate::support::root().join("tests/data/bicycleparameters");
    let rider = dir.join("HugeRider.txt");
    let text = std::fs::read_to_string(data.join("JasonBrowserBenchmark.txt")).unwrap();
    let huge: String = text
        .lines()
        .map(|l| {
            if l.starts_with("mB = ") {
                "mB = 1e308"
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&rider, huge + "\n").unwrap();
    let bike = data.join("BrowserBenchmark.txt");
    let o = whipple()
        .arg("analyze")
        .arg(&bike)
        .arg("--rider")
        .arg(&rider)
        .output()
        .unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    let first = e.lines().next().unwrap();
    assert!(
        first.starts_with(&format!(
            "error: {}: the rear frame B with this rider",
            rider.display()
        )) && first.contains("must be a finite number"),
        "{e}"
    );
}

#[test]
fn a_bike_whose_terms_span_sixty_decades_is_analysed_at_once() {
    // IBxx = 1e60: rounding noise over a wide stretch kept every half of the root isolation's
    // intervals with sign changes, and `analyze` ran for minutes (found by the structured fuzzer).
    let dir = scratch("ibxx");
    let text =
        std::fs::read_to_string(crate::support::root().join("bikes/benchmark.toml")).unwrap();
    let bike = dir.join("ibxx1e60.toml");
    let huge: String = text
        .lines()
        .map(|l| {
            if l.starts_with("IBxx = ") {
                "IBxx = 1e60".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&bike, huge + "\n").unwrap();
    let start = std::time::Instant::now();
    let mut child = whipple()
        .arg("analyze")
        .arg(&bike)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    loop {
        if let Some(st) = child.try_wait().unwrap() {
            assert!(matches!(st.code(), Some(0 | 2)), "{st:?}");
            break;
        }
        if start.elapsed() > std::time::Duration::from_secs(60) {
            let _ = child.kill();
            panic!("analyze of IBxx = 1e60 hangs");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}
