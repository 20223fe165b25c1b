//! `clipgraph inspect`: what a BVH file holds.

use super::CliError;
use clipgraph::Clip;
use clipgraph::fk::rest_pose;
use clipgraph::units::{Guess, Unit, extent, guess};
use serde::Serialize;
use std::path::PathBuf;

/// Print a BVH file's joint tree, timing, size and unit/axis guesses.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The clip file (BVH, or glTF: `FILE.glb#Animation`).
    file: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct JointReport {
    name: String,
    parent: Option<String>,
    channels: Vec<&'static str>,
    order: Option<String>,
}

#[derive(Serialize)]
struct Report {
    file: String,
    joints: Vec<JointReport>,
    end_sites: Vec<String>,
    frames: usize,
    frame_time: f64,
    fps: f64,
    duration: f64,
    /// Rest-pose height in file units.
    height: f64,
    /// Posed height along the guessed up axis, in file units.
    posed_height: f64,
    up_guess: String,
    unit_guess: Option<Unit>,
    metres_per_unit: Option<f64>,
}

/// Runs `inspect`.
pub fn run(args: Args) -> Result<(), CliError> {
    let clip = super::read_clip(&args.file)?;
    let report = build(&clip, &args.file.display().to_string());
    if args.json {
        let text =
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Input(e.to_string()))?;
        println!("{text}");
    } else {
        print_text(&clip, &report);
    }
    Ok(())
}

fn build(clip: &Clip, file: &str) -> Report {
    let skeleton = clip.skeleton();
    let joints = (0..skeleton.len())
        .map(|j| JointReport {
            name: skeleton.names[j].clone(),
            parent: skeleton.parents[j].map(|p| skeleton.names[p].clone()),
            channels: skeleton.channels[j].0.iter().map(|c| c.name()).collect(),
            order: skeleton.channels[j].rotation_order().map(|o| o.name()),
        })
        .collect();
    let end_sites = skeleton
        .end_sites
        .iter()
        .map(|e| format!("{}/end", skeleton.names[e.parent]))
        .collect();
    let Guess { up, height, unit } = guess(clip);
    Report {
        file: file.to_owned(),
        joints,
        end_sites,
        frames: clip.frame_count(),
        frame_time: clip.frame_time(),
        fps: clip.fps(),
        duration: clip.duration(),
        height: rest_height(clip, up.index()),
        posed_height: height,
        up_guess: up.letter().to_ascii_lowercase().to_string(),
        unit_guess: unit,
        metres_per_unit: unit.map(Unit::metres),
    }
}

/// The rest pose's extent along the up axis, or along its longest axis when
/// the rest pose is not upright (Bandai rigs lie on their side at rest).
fn rest_height(clip: &Clip, up: usize) -> f64 {
    let e = extent(&rest_pose(clip.skeleton()), clip.skeleton());
    let longest = e.iter().copied().fold(0.0, f64::max);
    if e[up] < 0.5 * longest {
        longest
    } else {
        e[up]
    }
}

fn print_text(clip: &Clip, report: &Report) {
    let skeleton = clip.skeleton();
    println!("{}", report.file);
    println!(
        "joints: {} ({} end sites)",
        skeleton.len(),
        skeleton.end_sites.len()
    );
    for (j, joint) in report.joints.iter().enumerate() {
        let indent = "  ".repeat(skeleton.depth(j) + 1);
        println!("{indent}{} [{}]", joint.name, joint.channels.join(" "));
    }
    println!(
        "frames: {}  fps: {:.3}  frame time: {}  duration: {:.3} s",
        report.frames, report.fps, report.frame_time, report.duration
    );
    println!(
        "rest height: {:.4}  posed height: {:.4}  up guess: {}  unit guess: {}",
        report.height,
        report.posed_height,
        report.up_guess,
        report.unit_guess.map_or("unknown".to_owned(), |u| format!(
            "{u:?} ({} m per unit)",
            u.metres()
        )
        .to_lowercase())
    );
}
