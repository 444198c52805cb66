//! The progress of `whipple run` on stderr: a bar on a terminal (hidden with `--quiet`, as
//! hyperfine's `get_progress_bar`), and when stderr is not a terminal (`nohup`, a batch scheduler's
//! log) one line every `--progress-every` seconds from a background thread:
//!
//! ```text
//! progress: 1234567 of 1000000000 designs (0.1%), 131000 designs/s, elapsed 0:09:25, ETA 2:07:03
//! ```
//!
//! The rate is over this session (the designs of a resumed run's earlier sessions are not counted in
//! it), the elapsed time this session's.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The progress of a run: a bar, log lines, or nothing.
pub enum Progress {
    /// The bar on a terminal (hidden with `--quiet`).
    Bar(ProgressBar),
    /// Log lines from a thread.
    Lines(Lines),
}

/// The thread that prints the progress lines, and the count it reads.
pub struct Lines {
    done: Arc<AtomicU64>,
    stop: mpsc::Sender<()>,
    thread: Option<JoinHandle<()>>,
}

impl Progress {
    /// The progress of a run of `total` designs of which `done` were done before this session: the
    /// bar on a terminal, a line every `every` when stderr is not one, nothing with `quiet`.
    pub fn start(total: u64, done: u64, quiet: bool, every: Duration) -> Progress {
        if quiet || std::io::stderr().is_terminal() {
            return Progress::Bar(bar(total, done, quiet));
        }
        let count = Arc::new(AtomicU64::new(0));
        let (stop, stopped) = mpsc::channel::<()>();
        let seen = Arc::clone(&count);
        let start = Instant::now();
        let thread = std::thread::Builder::new()
            .name("progress".to_string())
            .spawn(move || {
                // Until the run ends (a message, or the sender dropped).
                while let Err(mpsc::RecvTimeoutError::Timeout) = stopped.recv_timeout(every) {
                    let session = seen.load(Ordering::Relaxed);
                    eprintln!("{}", line(total, done, session, start.elapsed()));
                }
            })
            .ok();
        Progress::Lines(Lines {
            done: count,
            stop,
            thread,
        })
    }

    /// `n` more designs done.
    pub fn inc(&self, n: u64) {
        match self {
            Progress::Bar(b) => b.inc(n),
            Progress::Lines(l) => {
                l.done.fetch_add(n, Ordering::Relaxed);
            }
        }
    }

    /// The run has ended: the bar cleared, the thread stopped (its lines end here).
    pub fn finish(self) {
        match self {
            Progress::Bar(b) => b.finish_and_clear(),
            Progress::Lines(mut l) => {
                let _ = l.stop.send(());
                if let Some(t) = l.thread.take() {
                    let _ = t.join();
                }
            }
        }
    }
}

/// A progress line: `before` designs of `total` done by earlier sessions, `session` by this one in
/// `elapsed`.
pub fn line(total: u64, before: u64, session: u64, elapsed: Duration) -> String {
    let done = before.saturating_add(session).min(total);
    let percent = if total == 0 {
        100.0
    } else {
        done as f64 / total as f64 * 100.0
    };
    let secs = elapsed.as_secs_f64();
    let rate = if secs > 0.0 {
        session as f64 / secs
    } else {
        0.0
    };
    let eta = if rate > 0.0 {
        clock((total - done) as f64 / rate)
    } else {
        "unknown".to_string()
    };
    format!(
        "progress: {done} of {total} designs ({percent:.1}%), {rate:.0} designs/s, elapsed {}, ETA {eta}",
        clock(secs)
    )
}

/// Seconds as `h:mm:ss` (rounded down to the second).
fn clock(secs: f64) -> String {
    let s = if secs.is_finite() && secs > 0.0 {
        secs.min(u64::MAX as f64) as u64
    } else {
        0
    };
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

/// A bar over `total` designs starting at `done`, or a hidden one.
pub fn bar(total: u64, done: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "{bar:40.cyan/blue} {human_pos}/{human_len} designs  {rate:>16}  ETA {eta}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar())
    .with_key("rate", |s: &ProgressState, w: &mut dyn std::fmt::Write| {
        let _ = write!(w, "{:.0} designs/s", s.per_sec());
    });
    bar.set_style(style);
    bar.set_position(done);
    bar.reset_eta();
    bar
}

/// `--progress-every`: seconds, a finite number above 0 (fractions allowed).
pub fn parse_period(text: &str) -> Result<Duration, String> {
    let secs: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number of seconds"))?;
    if secs.is_nan() || secs <= 0.0 {
        return Err(format!("`{text}`: the period must be above 0 seconds"));
    }
    // A line takes a write and a lock: more than a hundred a second is noise, not progress.
    if secs < 0.01 {
        return Err(format!(
            "`{text}`: the period must be at least 0.01 seconds (a line every 10 ms)"
        ));
    }
    Duration::try_from_secs_f64(secs)
        .ok()
        .filter(|d| *d <= Duration::from_secs(1_000_000_000))
        .ok_or_else(|| format!("`{text}`: the period must be at most 10^9 seconds"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_counts_resumed_designs_as_done_but_not_in_the_rate() {
        let l = line(1_000_000_000, 234_567, 1_000_000, Duration::from_secs(565));
        assert_eq!(
            l,
            "progress: 1234567 of 1000000000 designs (0.1%), 1770 designs/s, elapsed 0:09:25, \
             ETA 156:45:02"
        );
        assert_eq!(
            line(10, 0, 0, Duration::ZERO),
            "progress: 0 of 10 designs (0.0%), 0 designs/s, elapsed 0:00:00, ETA unknown"
        );
    }

    #[test]
    fn the_period_is_a_positive_number_of_seconds() {
        assert_eq!(parse_period("0.2"), Ok(Duration::from_millis(200)));
        assert_eq!(parse_period("60"), Ok(Duration::from_secs(60)));
        for bad in ["0", "-1", "nan", "inf", "1e300", "x", ""] {
            assert!(parse_period(bad).is_err(), "{bad}");
        }
    }
}
