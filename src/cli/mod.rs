//! The command line: clap commands that call the engine and print its results.
//!
//! Only this module (compiled into the binary, never the library) prints or reads the terminal.

mod analyze;
mod eig;
mod format;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};
use whipple::bike::Bike;

/// whipple: exact self-stability of bicycles, one bike or a whole design space.
#[derive(Debug, Parser)]
#[command(name = "whipple", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
#[command(rename_all = "kebab-case")]
enum Command {
    /// Matrices, stable speed intervals, weave and capsize speeds, double roots and margins of one bike
    Analyze(analyze::Args),
    /// The eigenvalue table of one bike over a range of speeds
    Eig(eig::Args),
    /// Write a bike file in another description (full precision; round-trips exactly)
    Convert(ConvertArgs),
}

/// The sign convention of printed matrices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Convention {
    /// Meijaard et al. (2007): steer right positive, K0 without g
    Benchmark,
    /// JBike6: steer left positive (off-diagonal entries negated), K0 multiplied by g
    Jbike6,
}

#[derive(Debug, clap::Args)]
struct ConvertArgs {
    /// The bike file (TOML, any description)
    bike: PathBuf,
    /// The description to write
    #[arg(long, value_enum)]
    to: Target,
    /// Write to this file instead of standard output
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Target {
    /// The 25 parameters of Meijaard et al. (2007) plus g
    Benchmark,
}

/// Runs the command line; an error means bad input or a failed write (exit status 2).
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Analyze(args) => analyze::run(args),
        Command::Eig(args) => eig::run(args),
        Command::Convert(args) => convert(args),
    }
}

/// Loads and validates a bike file, printing its warnings on stderr.
pub fn load_bike(path: &Path) -> Result<Bike> {
    let bike = Bike::load(path)?;
    match bike.validate() {
        Ok(warnings) => {
            for w in warnings {
                eprintln!("warning: {w}");
            }
            Ok(bike)
        }
        Err(violations) => {
            let lines: Vec<String> = violations.iter().map(|v| v.to_string()).collect();
            anyhow::bail!("{}", lines.join("\n"))
        }
    }
}

fn convert(args: ConvertArgs) -> Result<()> {
    let bike = load_bike(&args.bike)?;
    let text = match args.to {
        Target::Benchmark => bike.to_benchmark_bike().to_toml_string(),
    };
    match args.out {
        Some(path) => {
            std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))
        }
        None => {
            print!("{text}");
            Ok(())
        }
    }
}
