//! A standard error that cannot be written (issue 26): `2>/dev/full` (a Slurm log on a full disk)
//! and a closed pipe (`2>&1 >/dev/null | head -c 1`). Every command ends with the exit status it
//! would have had, 0 or 2, never a panic (101) or an abort (SIGABRT) from a failed message.

use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Command, Stdio};

use crate::support::{benchmark_study, grid_study, root, whipple};

/// `whipple ARGS` in `dir` with stderr `to` ("full": /dev/full; "closed": a pipe closed at once).
fn status_with_stderr(dir: &Path, args: &[String], to: &str) -> std::process::ExitStatus {
    let mut cmd: Command = whipple();
    cmd.current_dir(dir).args(args).stdout(Stdio::null());
    match to {
        "full" => {
            cmd.stderr(std::fs::File::create("/dev/full").unwrap());
            cmd.status().unwrap()
        }
        _ => {
            cmd.stderr(Stdio::piped());
            let mut child = cmd.spawn().unwrap();
            drop(child.stderr.take());
            child.wait().unwrap()
        }
    }
}

#[test]
fn every_command_survives_a_stderr_it_cannot_write() {
    let dir = std::env::temp_dir().join(format!("whipple-stderr-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let bike = root().join("bikes/benchmark.toml").display().to_string();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "w = \n").unwrap();
    let bad = bad.display().to_string();
    // A study with a search (its messages: the best designs) and progress lines.
    let study = benchmark_study(
        &dir,
        "searched",
        r#"
[[axis]]
param = "c"
linspace = { from = 0.0, to = 0.1, count = 40 }

[analysis]
speeds = { from = 0.0, to = 10.0 }
margins = true

[[search]]
objective = "minimize weave_speed"
starts = 2
budget = 40
"#,
    )
    .display()
    .to_string();
    let grid = grid_study().display().to_string();
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<String>>();
    for to in ["full", "closed"] {
        let out = dir.join(format!("out-{to}")).display().to_string();
        let sharded = dir.join(format!("shards-{to}")).display().to_string();
        let cases: Vec<(Vec<String>, i32)> = vec![
            (s(&["analyze", &bike]), 0),
            (s(&["analyze", &bad]), 2),
            (s(&["eig", &bike, "--speeds", "0:10:11"]), 0),
            (s(&["eig", &bad]), 2),
            (s(&["control", &bike, "--speed", "5"]), 0),
            (
                s(&[
                    "simulate",
                    &bike,
                    "--speed",
                    "5",
                    "--duration",
                    "1",
                    "--step",
                    "0.1",
                ]),
                0,
            ),
            (s(&["convert", &bike, "--to", "jbike6"]), 0),
            (s(&["convert", &bad, "--to", "jbike6"]), 2),
            (s(&["check", &study]), 0),
            (s(&["check", &bad]), 2),
            (
                s(&["run", &study, "--out", &out, "--progress-every", "0.01"]),
                0,
            ),
            (s(&["run", &study, "--out", &out, "--verify"]), 0),
            (s(&["design", &out, "0"]), 0),
            (s(&["design", &out, "100000"]), 2),
            (s(&["run", &grid, "--out", &sharded, "--shard", "0/2"]), 0),
            (s(&["run", &grid, "--out", &sharded, "--shard", "1/2"]), 0),
            (s(&["merge", &sharded]), 0),
            (s(&["merge", &bad]), 2),
            (
                s(&["plot", "eig", &bike, "--out", &format!("{out}.png")]),
                0,
            ),
            (s(&["plot", "study", &bad]), 2),
        ];
        for (args, want) in cases {
            let st = status_with_stderr(&dir, &args, to);
            assert_eq!(
                (st.code(), st.signal()),
                (Some(want), None),
                "whipple {} with stderr {to}",
                args.join(" ")
            );
        }
    }
}
