//! The `whipple` binary: parse the arguments, run the command, map errors to exit status 2 (a closed
//! standard output: exit 0, quietly; a run stopped by a signal: 130).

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
            // Control characters from a file (in a quoted line or name) are shown, not sent raw.
            eprintln!(
                "error: {}",
                whipple::doc::visible_controls(&format!("{err:#}"), true)
            );
            ExitCode::from(2)
        }
    }
}
