//! Subcommands of the `clipgraph` binary, one module each.
//!
//! Exit codes: 0 for success, 1 for bad input (a file that does not parse, a
//! clip that cannot be processed), 2 for a usage error (clap reports those).

#[cfg(feature = "viewer")]
mod play;
#[cfg(feature = "viewer")]
mod render;

use clap::{Parser, Subcommand};

/// Data-driven character animation: inspect, edit and play motion clips.
///
/// With no subcommand, runs `play` with its defaults.
#[derive(Debug, Parser)]
#[command(name = "clipgraph", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Open a window and steer the character (the default command).
    #[cfg(feature = "viewer")]
    Play(play::Args),
    /// Render a replayed trace to PNG frames, without a window.
    #[cfg(feature = "viewer")]
    Render(render::Args),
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
        #[cfg(feature = "viewer")]
        Some(Command::Play(args)) => play::run(args),
        #[cfg(feature = "viewer")]
        Some(Command::Render(args)) => render::run(args),
        #[cfg(feature = "viewer")]
        None => play::run(play::Args::default()),
        #[cfg(not(feature = "viewer"))]
        None => Err(CliError::Usage(
            "no subcommand given (build with the `viewer` feature for `play`)".into(),
        )),
    }
}
