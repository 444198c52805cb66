//! What `whipple run` and `whipple merge` share about signals: the handler of Ctrl-C, SIGTERM and
//! SIGHUP, the flag it sets, and the error of a run it stopped (exit status 130).

use std::sync::atomic::{AtomicBool, Ordering};

/// Set by the first SIGINT, SIGTERM or SIGHUP: the run stops once the chunk being written is safe.
static STOP: AtomicBool = AtomicBool::new(false);

/// Whether a signal asked the run (or merge) to stop.
pub fn stop_asked() -> bool {
    STOP.load(Ordering::Relaxed)
}

/// Ctrl-C (and SIGTERM, SIGHUP) ask the run to stop after the current chunk; a second one ends it at
/// once (the run resumes after a kill all the same).
pub fn catch_signals() {
    // Without a handler (it cannot be set), a signal kills the run, which resumes as well.
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::Relaxed) {
            std::process::exit(130);
        }
    });
}

/// A run stopped by a signal, its chunks kept: exit status 130, the message without `error:`.
#[derive(Debug)]
pub struct Interrupted(String);

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Interrupted {}

impl Interrupted {
    /// The message to end with.
    pub fn new(message: String) -> Self {
        Interrupted(message)
    }
}
