//! The glTF reader on arbitrary bytes (JSON or binary): it never panics,
//! and every animation that reads has finite forward kinematics and unit
//! quaternions at its first, middle and last frames.
#![no_main]

use clipgraph::fk::{ModelPose, clip_frame_to_model};
use clipgraph_fuzz::check_model;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // No folder: a buffer named by a relative URI is an error, not a read.
    let Ok(clips) = clipgraph::gltf::parse(data, "fuzz.glb", None) else {
        return;
    };
    assert!(!clips.is_empty(), "a file that reads has an animation");
    for named in &clips {
        let clip = &named.clip;
        let frames = clip.frame_count();
        let mut model = ModelPose::new(clip.skeleton().len());
        for frame in [0, frames / 2, frames.saturating_sub(1)] {
            if frame < frames {
                clip_frame_to_model(clip, frame, &mut model);
                check_model(&model);
            }
        }
    }
});
