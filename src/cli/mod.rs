//! Subcommands of the `clipgraph` binary, one module each.
//!
//! Exit codes: 0 for success, 1 for bad input (a file that does not parse, a
//! clip that cannot be processed), 2 for a usage error (clap reports those).

use clap::{Parser, Subcommand};

mod synth;

/// Data-driven character animation: inspect, edit and play motion clips.
#[derive(Debug, Parser)]
#[command(name = "clipgraph", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Generate a procedural idle, walk or run clip as BVH.
    Synth(synth::Args),
}

/// An error a subcommand reports to the user.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The input could not be read or processed; exit code 1.
    #[error("{0}")]
    Input(String),
    /// The arguments make no sense together; exit code 2.
    #[error("{0}")]
    Usage(String),
}

impl CliError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Input(_) => 1,
            CliError::Usage(_) => 2,
        }
    }
}

/// Wraps any displayable library error as bad input.
impl From<clipgraph::clip::ClipError> for CliError {
    fn from(err: clipgraph::clip::ClipError) -> Self {
        CliError::Input(err.to_string())
    }
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Synth(args) => synth::run(args),
    }
}
