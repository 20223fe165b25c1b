//! `clipgraph demo`: write a self-contained demo controller (procedural
//! clips, states file, trace) to try `play` and `render` without mocap.

use super::CliError;
use clap::Args as ClapArgs;
use std::path::PathBuf;

/// Write a demo controller (idle and walk clips, states file, trace) into a directory.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The directory to write into (created if missing).
    pub dir: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), CliError> {
    std::fs::create_dir_all(&args.dir)
        .map_err(|e| CliError::Input(format!("{}: {e}", args.dir.display())))?;
    let states = clipgraph::viewer::demo::write_demo(&args.dir)
        .map_err(|e| CliError::Input(e.to_string()))?;
    println!("{}", states.display());
    Ok(())
}
