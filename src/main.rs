//! The `whipple` binary: parse the arguments, run the command, map errors to exit status 2 (a closed
//! standard output: exit 0, quietly; a run stopped by a signal: 130).

/// `eprintln!` that never panics: a failed write to standard error (a closed pipe, `2>/dev/full`, a
/// Slurm log on a full disk) is ignored, as the messages are for people and the exit status says
/// what happened. std's `eprintln!` panics instead, and a panic inside the panic hook or a worker
/// aborts the run. This definition shadows std's for every module below (textual scope).
macro_rules! eprintln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// `eprint!` that never panics (see `eprintln!` above).
macro_rules! eprint {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stderr(), $($arg)*);
    }};
}

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        // A closed pipe (`whipple … | head -1`) ends the command quietly, as grep and ripgrep do.
        Err(err) if cli::is_broken_pipe(&err) => ExitCode::SUCCESS,
        Err(err) if err.is::<cli::Interrupted>() => {
            eprintln!("{err}");
            ExitCode::from(130)
        }
        Err(err) => {
            // The message and its causes, each once; control characters from a file (in a quoted
            // line or name) are shown, not sent raw.
            eprintln!(
                "error: {}",
                whipple::doc::visible_controls(&cli::message(&err), true)
            );
            ExitCode::from(2)
        }
    }
}
