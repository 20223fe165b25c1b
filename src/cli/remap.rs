//! `clipgraph remap`: reorder a clip's joints to match another file's.

use super::CliError;
use super::clip_output::{self, Units};
use clipgraph::remap::{Renames, remap};
use std::path::PathBuf;

/// Reorder a clip's joints to a target skeleton by name.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The clip to reorder.
    input: PathBuf,
    /// A BVH file whose skeleton gives the target joint order.
    #[arg(long)]
    to: PathBuf,
    /// The output file: .bvh, or .glb/.gltf (glTF in metres, Y-up).
    #[arg(short, long)]
    output: PathBuf,
    /// A rename, `FROM=TO`, from the input's joint names to the target's; repeatable.
    #[arg(long = "rename", value_parser = parse_rename)]
    renames: Vec<(String, String)>,
}

fn parse_rename(text: &str) -> Result<(String, String), String> {
    let (from, to) = text
        .split_once('=')
        .ok_or_else(|| format!("`{text}` is not a rename of the form FROM=TO"))?;
    Ok((from.trim().to_owned(), to.trim().to_owned()))
}

/// Runs `remap`.
pub fn run(args: Args) -> Result<(), CliError> {
    clip_output::check(&args.output)?;
    let clip = super::read_clip(&args.input)?;
    let target = super::read_clip(&args.to)?;
    let renames: Renames = args.renames.into_iter().collect();
    let out = remap(&clip, target.skeleton(), &renames)
        .map_err(|e| CliError::Input(format!("{}: {e}", args.input.display())))?;
    clip_output::write(&out, &args.output, &Default::default(), Units::Guess)
}
