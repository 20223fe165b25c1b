//! The BVH reader on arbitrary bytes: an error names a line and column inside
//! the text; a clip that reads has finite forward kinematics and unit
//! quaternions at its frames and between them, clamped and looped.
#![no_main]

use clipgraph::Pose;
use clipgraph::fk::{ModelPose, clip_frame_to_model};
use clipgraph::sampling::{Interp, Wrap, sample};
use clipgraph_fuzz::{check_model, check_pose};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let clip = match clipgraph::bvh::parse_bytes(data, "fuzz.bvh") {
        Ok(clip) => clip,
        Err(e) => {
            let pos = e.position().expect("a syntax error has a position");
            let lines = data.split(|&b| b == b'\n').count();
            assert!(
                pos.line >= 1 && pos.line <= lines && pos.column >= 1,
                "{e}: outside the {lines} lines"
            );
            return;
        }
    };
    let frames = clip.frame_count();
    if frames == 0 {
        return;
    }
    let skeleton = clip.skeleton();
    let mut model = ModelPose::new(skeleton.len());
    let mut pose = Pose::identity(skeleton.len());
    for frame in [0, frames / 2, frames - 1] {
        clip_frame_to_model(&clip, frame, &mut model);
        check_model(&model);
    }
    let duration = clip.duration();
    for (k, interp) in [Interp::Linear, Interp::Slerp, Interp::Cubic]
        .into_iter()
        .enumerate()
    {
        for wrap in [Wrap::Clamp, Wrap::Loop] {
            for time in [
                0.37 * duration,
                -0.5 * duration - 0.01,
                2.61 * duration + 0.003 * k as f64,
            ] {
                sample(&clip, time, interp, wrap, &mut pose);
                check_pose(skeleton, &pose, &mut model);
            }
        }
    }
});
