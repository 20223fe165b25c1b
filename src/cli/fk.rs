//! `clipgraph fk`: world joint positions as CSV.

use super::{CliError, FrameRange};
use clipgraph::Clip;
use clipgraph::fk::{ModelPose, clip_frame_to_model, rest_pose};
use std::io::{BufWriter, Write};
use std::path::PathBuf;

/// Print world joint positions as CSV (`frame,joint,x,y,z`) in file units.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The clip file (BVH, or glTF: `FILE.glb#Animation`).
    file: PathBuf,
    /// A half-open frame range `A..B` (either end may be left out).
    #[arg(long)]
    frames: Option<FrameRange>,
    /// Print the rest pose (T-pose) as frame 0 instead of the motion.
    #[arg(long)]
    rest: bool,
    /// Also print end sites, as `PARENT/end`.
    #[arg(long)]
    end_sites: bool,
}

/// Runs `fk`.
pub fn run(args: Args) -> Result<(), CliError> {
    let clip = super::read_clip(&args.file)?;
    let stdout = std::io::stdout().lock();
    let mut out = BufWriter::new(stdout);
    let io = |e: std::io::Error| CliError::Input(format!("writing output: {e}"));
    writeln!(out, "frame,joint,x,y,z").map_err(io)?;
    if args.rest {
        let pose = rest_pose(clip.skeleton());
        write_pose(&mut out, &clip, 0, &pose, args.end_sites).map_err(io)?;
    } else {
        let range = args
            .frames
            .unwrap_or_default()
            .resolve(clip.frame_count())?;
        let mut pose = ModelPose::new(clip.joint_count());
        for frame in range {
            clip_frame_to_model(&clip, frame, &mut pose);
            write_pose(&mut out, &clip, frame, &pose, args.end_sites).map_err(io)?;
        }
    }
    out.flush().map_err(io)
}

fn write_pose(
    out: &mut impl Write,
    clip: &Clip,
    frame: usize,
    pose: &ModelPose,
    end_sites: bool,
) -> std::io::Result<()> {
    let skeleton = clip.skeleton();
    for (j, name) in skeleton.names.iter().enumerate() {
        let p = pose.world_position(j);
        writeln!(out, "{frame},{name},{},{},{}", p.x, p.y, p.z)?;
    }
    if end_sites {
        for (site, p) in skeleton
            .end_sites
            .iter()
            .zip(pose.end_site_positions(skeleton))
        {
            let w = pose.root + p.as_dvec3();
            let name = &skeleton.names[site.parent];
            writeln!(out, "{frame},{name}/end,{},{},{}", w.x, w.y, w.z)?;
        }
    }
    Ok(())
}
