//! `clipgraph bake STATES.ron -o STATES.cgb`: load a states file (clips,
//! foot contacts, similarity matrices) and write it as a baked definition,
//! which `replay`, `check`, `render` and `play` load without recomputing.

use super::CliError;
use clipgraph::machine::Definition;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `bake`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The states file.
    pub states: PathBuf,
    /// The baked file to write (`.cgb` by convention).
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
}

/// Loads and validates the states file, then writes the baked file.
pub fn run(args: Args) -> Result<(), CliError> {
    if args.output == args.states {
        return Err(CliError::Usage(format!(
            "{}: the baked file would overwrite its states file",
            args.output.display()
        )));
    }
    let start = Instant::now();
    let def = Definition::load(&args.states).map_err(|e| CliError::Input(e.to_string()))?;
    let loaded = start.elapsed();
    def.write_baked(&args.output)
        .map_err(|e| CliError::Input(e.to_string()))?;
    let bytes = std::fs::metadata(&args.output).map_or(0, |m| m.len());
    println!(
        "baked {} into {}: {} clips, {} states, {} transitions, {} matrices, {:.1} MiB (loaded in {:.2} s)",
        args.states.display(),
        args.output.display(),
        def.clips().len(),
        def.states().len(),
        def.transitions().len(),
        def.matrices().len(),
        bytes as f64 / f64::from(1u32 << 20),
        loaded.as_secs_f64()
    );
    Ok(())
}
