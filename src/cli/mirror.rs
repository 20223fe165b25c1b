//! `clipgraph mirror`: a clip's mirror image, left and right swapped.

use super::resample::write_clip;
use super::{CliError, ClipIo};
use clipgraph::mirror::{MirrorMap, Reference, mirror_clip, pairs, reference_for};

/// Mirror a clip: left and right joints swapped (paired by name: Left/Right,
/// l/r and L/R prefixes, _L/_R and .L/.R suffixes; or by `--pairs`) and the
/// motion reflected across the character's sagittal plane at the first
/// frame, so that a left turn becomes a right turn.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    io: ClipIo,
    /// Left/right joint pairs the names do not say, as `LEFT=RIGHT`,
    /// separated by commas or given again.
    #[arg(long, value_name = "LEFT=RIGHT", value_delimiter = ',')]
    pairs: Vec<String>,
}

/// Runs `mirror`: writes the mirror and prints the pairs it used.
pub fn run(args: Args) -> Result<(), CliError> {
    let table = args
        .pairs
        .iter()
        .map(|p| {
            p.split_once('=')
                .map(|(a, b)| (a.trim().to_owned(), b.trim().to_owned()))
                .filter(|(a, b)| !a.is_empty() && !b.is_empty())
                .ok_or_else(|| {
                    CliError::Usage(format!("--pairs takes LEFT=RIGHT joint names, found {p:?}"))
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    super::clip_output::check(&args.io.output)?;
    let clip = super::read_clip(&args.io.input)?;
    let input = |e: clipgraph::mirror::MirrorError| {
        CliError::Input(format!("{}: {e}", args.io.input.display()))
    };
    let skeleton = clip.skeleton();
    let partners = pairs(skeleton, &table).map_err(input)?;
    let reference = reference_for(&clip, &partners).map_err(input)?;
    let rest = reference == Reference::rest(skeleton);
    let map = MirrorMap::new(skeleton, partners, &reference).map_err(input)?;
    write_clip(&mirror_clip(&clip, &map), &args.io.output)?;
    let names: Vec<String> = map
        .pairs()
        .map(|(a, b)| format!("{}/{}", skeleton.names[a], skeleton.names[b]))
        .collect();
    println!(
        "{} pairs: {}; joint frames matched in the {}",
        names.len(),
        names.join(", "),
        if rest {
            "rest pose"
        } else {
            "first frame (the rest pose is not symmetric)"
        }
    );
    Ok(())
}
