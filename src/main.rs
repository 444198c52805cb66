//! The `whipple` binary: parse the arguments, run the command, map errors to exit status 2.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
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
