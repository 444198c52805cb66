//! Mutated bike files (all three formats) and study files through the commands: every case exits
//! with 0 or 2, never a panic (101), an abort (134) or a hang, and nothing is written outside the
//! run's `--out` folder.
//!
//! The seeds are the shipped bikes, a JBini file and a BicycleParameters file written by `convert`,
//! and a small study. The mutations: bit flips, byte deletions and insertions, truncation, a line
//! repeated, a number replaced by a huge, tiny, negative or non-finite one, control characters, and
//! deep nesting. `WHIPPLE_FUZZ_CASES` sets the number of cases (default 2000).

use crate::support::root;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// SplitMix64: a deterministic stream of cases (also `fuzz_structured.rs`'s).
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    pub(crate) fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    pub(crate) fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const NUMBERS: [&str; 12] = [
    "1e308",
    "-1e308",
    "5e-324",
    "1e-300",
    "0",
    "-0",
    "nan",
    "inf",
    "1e23",
    "-85",
    "1e200",
    "123456789012345678901234567890",
];

const INSERTS: [&str; 8] = [
    "\u{1b}[31m",
    "\u{7}",
    "\0",
    "'",
    "%",
    "\"",
    "[[[[[[[[[[[[[[[[[[[[[[[[",
    "\u{feff}",
];

/// One mutation of `text`.
fn mutate(rng: &mut Rng, text: &[u8]) -> Vec<u8> {
    let mut t = text.to_vec();
    let rounds = 1 + rng.below(3);
    for _ in 0..rounds {
        let at = rng.below(t.len() + 1);
        match rng.below(8) {
            0 if !t.is_empty() => {
                let i = at.min(t.len() - 1);
                t[i] ^= 1 << rng.below(8);
            }
            1 if !t.is_empty() => {
                let n = (1 + rng.below(8)).min(t.len() - at.min(t.len()));
                t.drain(at.min(t.len())..at.min(t.len()) + n);
            }
            2 => t.truncate(at),
            3 => {
                // A number replaced.
                let starts: Vec<usize> = (1..t.len())
                    .filter(|&i| t[i].is_ascii_digit() && !t[i - 1].is_ascii_alphanumeric())
                    .collect();
                if let Some(&s) = starts.get(rng.below(starts.len())) {
                    let e = (s..t.len())
                        .find(|&i| !(t[i].is_ascii_digit() || b".eE+-".contains(&t[i])))
                        .unwrap_or(t.len());
                    let n = NUMBERS[rng.below(NUMBERS.len())].as_bytes();
                    t.splice(s..e, n.iter().copied());
                }
            }
            4 => {
                let s = INSERTS[rng.below(INSERTS.len())].as_bytes();
                t.splice(at..at, s.iter().copied());
            }
            5 => {
                // A line repeated.
                let lines: Vec<&[u8]> = t.split(|&c| c == b'\n').collect();
                let k = rng.below(lines.len());
                let mut out = Vec::new();
                for (i, l) in lines.iter().enumerate() {
                    out.extend_from_slice(l);
                    out.push(b'\n');
                    if i == k {
                        out.extend_from_slice(l);
                        out.push(b'\n');
                    }
                }
                t = out;
            }
            6 => {
                // Deep nesting around a number.
                let depth = [10, 300, 20_000][rng.below(3)];
                let mut s = "(".repeat(depth).into_bytes();
                s.extend_from_slice(b"1");
                s.extend(")".repeat(depth).into_bytes());
                t.splice(at..at, s);
            }
            7 if rng.below(2) == 0 => {
                // A long chain of unary minus signs or powers.
                let s = if rng.below(2) == 0 {
                    "-".repeat(30_000) + "1"
                } else {
                    "2^".repeat(30_000) + "1"
                };
                t.splice(at..at, s.into_bytes());
            }
            _ => {
                let byte = rng.next() as u8;
                t.insert(at, byte);
            }
        }
    }
    t
}

/// Runs the binary with `args` in `cwd`; its exit code, or a failure for a panic or a hang. Its
/// stderr goes to a file beside `cwd` (a pipe would fill and block a long message).
fn run(cwd: &Path, args: &[&str]) -> Result<Option<i32>, String> {
    let log = cwd.with_extension("stderr");
    let (status, err, _) = run_bounded(cwd, &log, args, Duration::from_secs(30))?;
    if err.contains("panicked") {
        let shown: String = err.chars().take(2000).collect();
        return Err(format!("panic: {shown}"));
    }
    Ok(status.code())
}

/// Runs the binary with `args` in `cwd`, without the schedulers' variables, its stderr into `log`:
/// its exit status, its stderr and how long it ran, or `Err` when it gave no answer within `limit`
/// (it is then killed). The fuzzers' runner (`tests/it/fuzz_structured.rs` too).
pub(crate) fn run_bounded(
    cwd: &Path,
    log: &Path,
    args: &[&str],
    limit: Duration,
) -> Result<(std::process::ExitStatus, String, f64), String> {
    let err_file = std::fs::File::create(log).map_err(|e| e.to_string())?;
    let mut child = Command::new(env!("CARGO_BIN_EXE_whipple"))
        .args(args)
        .current_dir(cwd)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_CPUS_PER_TASK")
        .env_remove("JOB_COMPLETION_INDEX")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(err_file)
        .spawn()
        .map_err(|e| e.to_string())?;
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            break status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("no answer in {} s", limit.as_secs()));
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let seconds = start.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&std::fs::read(log).unwrap_or_default()).into_owned();
    Ok((status, err, seconds))
}

/// Every file below `dir`, relative to it (links are not followed into).
pub(crate) fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn mutated_bikes_and_studies_exit_0_or_2() {
    let cases: usize = std::env::var("WHIPPLE_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bench = root().join("bikes/benchmark.toml");
    // Seeds in the three formats, written by the tool itself.
    let mut seeds: Vec<(String, Vec<u8>)> = Vec::new();
    for b in ["benchmark.toml", "schwinn-crown.toml", "tms.toml"] {
        seeds.push((
            b.to_string(),
            std::fs::read(root().join("bikes").join(b)).unwrap(),
        ));
    }
    for (to, name) in [
        ("jbini", "JBiniSeed.m"),
        ("bicycleparameters", "SeedBenchmark.txt"),
    ] {
        let out = d.join(name);
        let crown = root().join("bikes/schwinn-crown.toml");
        let r = run(
            d,
            &[
                "convert",
                crown.to_str().unwrap(),
                "--to",
                to,
                "--out",
                out.to_str().unwrap(),
            ],
        );
        assert_eq!(r, Ok(Some(0)));
        seeds.push((name.to_string(), std::fs::read(&out).unwrap()));
    }
    let study = format!(
        "name = \"fuzz\"\nbike = {:?}\n[set]\ng = 9.81\n[[axis]]\nparam = \"c\"\n\
         linspace = {{ from = -0.02, to = 0.2, count = 4 }}\n[[axis]]\nparam = \"lam_deg\"\n\
         values = [0.0, 18.0]\n[analysis]\nspeeds = {{ from = 0.0, to = 10.0 }}\nmargins = true\n\
         double_roots = true\neigenvalues = {{ count = 2 }}\n[output]\nformats = [\"arrow\", \"csv\"]\n\
         [run]\nchunk = 3\n",
        bench.to_str().unwrap()
    );
    let work = d.join("work");
    std::fs::create_dir(&work).unwrap();
    let mut rng = Rng(2011);
    let mut exits = [0usize; 2];
    for case in 0..cases {
        let is_study = case % 4 == 3;
        let (name, seed) = if is_study {
            ("fuzz.toml".to_string(), study.clone().into_bytes())
        } else {
            seeds[case % seeds.len()].clone()
        };
        let file = work.join(&name);
        let bytes = mutate(&mut rng, &seed);
        std::fs::write(&file, &bytes).unwrap();
        let f = file.to_str().unwrap().to_string();
        let out = d.join(format!("out{case}"));
        let commands: Vec<Vec<&str>> = if is_study {
            vec![
                vec!["check", &f, "--max-designs", "2000"],
                vec![
                    "run",
                    &f,
                    "--out",
                    out.to_str().unwrap(),
                    "--quiet",
                    "--max-designs",
                    "2000",
                ],
            ]
        } else {
            vec![
                vec!["analyze", &f],
                vec!["convert", &f, "--to", "benchmark"],
                vec!["eig", &f, "--speeds", "0:10:5"],
            ]
        };
        let before = files(&work);
        for args in &commands {
            let what = format!(
                "case {case} `{}` on {:?}",
                args.join(" "),
                String::from_utf8_lossy(&bytes)
            );
            let keep = || {
                // The failing case, kept for a rerun by hand.
                let kept = std::env::temp_dir().join(format!("whipple-fuzz-case-{case}-{name}"));
                let _ = std::fs::write(&kept, &bytes);
                kept.display().to_string()
            };
            match run(&work, args) {
                Ok(Some(0)) => exits[0] += 1,
                Ok(Some(2)) => exits[1] += 1,
                Ok(code) => panic!("exit {code:?} (case kept as {})\n{what}", keep()),
                Err(e) => panic!("{e} (case kept as {})\n{what}", keep()),
            }
        }
        assert_eq!(
            files(&work),
            before,
            "case {case}: a file written beside the input"
        );
        let _ = std::fs::remove_dir_all(&out);
    }
    eprintln!(
        "{cases} cases: {} commands exited 0, {} exited 2",
        exits[0], exits[1]
    );
    assert!(exits[0] > 0 && exits[1] > 0, "{exits:?}");
}
