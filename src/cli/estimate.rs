//! `whipple check`'s estimates: the wall time on this machine, each file's size, the free space.

use anyhow::Result;
use std::fmt::Write as _;
use std::path::PathBuf;
use whipple::run;
use whipple::study::Study;

fn bytes(b: u64) -> String {
    run::short_bytes(b)
}

/// `check`'s estimates for a valid study: the wall time on this machine (timing some of its
/// designs), each table's size, the free space of the results folder's disk.
pub fn estimates(study: &Study, out: Option<&std::path::Path>) -> Result<String> {
    let e = run::estimate(study)?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "  estimated time on this machine: {} ({} designs/s on {} threads, timed on {} designs)",
        duration(e.wall_seconds),
        grouped(e.designs_per_second.round() as u64),
        e.threads,
        e.designs_timed
    );
    for (file, b) in run::expected_table_sizes(study) {
        let approx = if file.ends_with(".parquet") {
            "≤"
        } else {
            "≈"
        };
        let _ = writeln!(s, "  estimated size of {file}: {approx} {}", bytes(b));
    }
    let folder = out.map_or_else(|| PathBuf::from("results").join(&study.name), PathBuf::from);
    let disk = folder
        .ancestors()
        .find(|a| !a.as_os_str().is_empty() && a.exists())
        .unwrap_or(std::path::Path::new("."))
        .to_path_buf();
    match run::free_space(&disk) {
        Ok(free) => {
            let _ = writeln!(s, "  free space on {}: {}", disk.display(), bytes(free));
        }
        Err(err) => {
            let _ = writeln!(s, "  free space on {}: unknown ({err})", disk.display());
        }
    }
    Ok(s)
}

/// Seconds for people: `12 s`, `5 min 03 s`, `2 h 03 min`.
fn duration(secs: f64) -> String {
    let s = if secs.is_finite() && secs > 0.0 {
        secs.round().min(u64::MAX as f64) as u64
    } else {
        0
    };
    match s {
        0 => "under 1 s".to_string(),
        1..60 => format!("{s} s"),
        60..3600 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, s / 60 % 60),
    }
}

/// An integer with its thousands apart: `131 000`.
fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}
