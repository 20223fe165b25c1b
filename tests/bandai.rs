//! The Bandai walk (`bandai/` in the shared mocap, CC BY-NC 4.0, so used in
//! tests only): a rig whose static ROOT stays at the origin while its Hips
//! carry the travel. Concatenation must blend the Hips' travel as one
//! motion, and a controller on it must travel and steer. Run with
//! `cargo test --release --test bandai -- --ignored --nocapture` to see the
//! figures.

mod common;

use clipgraph::Clip;
use clipgraph::blend::BlendKind;
use clipgraph::blend::motion_root::world_transform;
use clipgraph::fk::clip_world_positions as world_positions;
use clipgraph::machine::{Controller, InputFrame};
use clipgraph::matching::MatchConfig;
use clipgraph::quality::percentile;
use clipgraph::root_frame::wrap_angle;
use clipgraph::testdata::mocap_file;
use clipgraph::transition::{TransitionReport, concatenate, conform};
use clipgraph::units::{Conversion, convert};
use std::f32::consts::FRAC_PI_2;
use std::ops::Range;
use std::path::PathBuf;

const WALK: &str = "bandai/dataset-2_walk_normal_001.bvh";

/// The walk in metres.
fn walk() -> Clip {
    let clip = clipgraph::bvh::read_file(mocap_file(WALK)).expect("the Bandai walk parses");
    convert(
        clip,
        Conversion {
            scale: 0.01,
            ..Conversion::default()
        },
    )
}

/// Every frame step of the hips' world position, in metres.
fn hip_steps(clip: &Clip, frames: Range<usize>) -> Vec<f64> {
    let n = clip.joint_count();
    let hips = clip.skeleton().hips();
    let p = world_positions(clip);
    let last = frames.end.min(clip.frame_count() - 1);
    (frames.start..last)
        .map(|f| (p[(f + 1) * n + hips] - p[f * n + hips]).length())
        .collect()
}

/// The walk concatenated with itself, searching A in `window_a` and B in
/// `window_b`; the report, and the largest hip step of the transition
/// relative to the walk's own 99th percentile of hip steps.
fn concat(
    window_a: Range<usize>,
    window_b: Range<usize>,
    blend: &BlendKind,
) -> (TransitionReport, f64) {
    let a = walk();
    let b = conform(&a, &walk()).unwrap();
    let metric = MatchConfig::named("features").unwrap();
    let (cat, report) = concatenate(&a, window_a, &b, window_b, &metric, blend).unwrap();
    let [first, last] = report.transition;
    // The steps into, through and out of the transition: later frames are
    // B's own.
    let around = hip_steps(&cat.clip, first.saturating_sub(1)..last + 1);
    let worst = around.into_iter().fold(0.0, f64::max);
    let own = percentile(hip_steps(&a, 0..a.frame_count()), 0.99);
    (report, worst / own)
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn inertialized_concat_moves_the_hips_as_smoothly_as_the_clip() {
    assert_eq!(walk().skeleton().hips(), 1, "the Hips sit below joint_Root");
    let crossfade = BlendKind::Crossfade { duration: 0.3 };
    for (window_a, window_b) in [(150..250, 20..120), (200..273, 0..70), (100..273, 0..100)] {
        let (report, hip) = concat(window_a.clone(), window_b.clone(), &BlendKind::default());
        let (fade, _) = concat(window_a, window_b, &crossfade);
        let seam = report.quality.seam;
        println!(
            "A {} → B {}: inertialize seam step ×{:.2} velocity ×{:.2} acceleration ×{:.2}, \
             hip step ×{hip:.2} of the clip's p99; crossfade acceleration ×{:.2}",
            report.i,
            report.j,
            seam.position_step,
            seam.velocity_change,
            seam.acceleration_change,
            fade.quality.seam.acceleration_change
        );
        for figure in [
            seam.position_step,
            seam.velocity_change,
            seam.acceleration_change,
        ] {
            assert!(figure <= 2.5, "{seam:?}");
        }
        // Late in the blend the output is B's own step plus an offset of
        // well under a millimetre, and B's own steps reach the p99 itself
        // (A 230 → B 66: 1.0013 × at B's frame 81).
        assert!(hip <= 1.01, "hip step {hip} × the clip's p99");
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn inputs(c: &Controller, trace: &str) -> Vec<InputFrame> {
    common::trace_inputs(c, trace)
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn the_walk_controller_travels_the_clip_and_steers() {
    let mut c = Controller::load(root().join("tests/states/bandai.ron")).unwrap();
    let data = &c.definition().clips()[0];
    let (first, last) = (data.root_frames[0], *data.root_frames.last().unwrap());
    let expected = (last.origin - first.origin).length();
    let straight = data.frames() - 1;
    let frames = inputs(&c, "bandai_turn.ron");
    assert!(
        frames[..straight]
            .iter()
            .all(|f| f.stick == glam::Vec2::ZERO)
    );
    let start = c.root_frame();
    let own = percentile(hip_steps(&data.clip, 0..data.frames()), 0.99);
    let mut hips = world_transform(c.pose(), c.skeleton().hips()).0;
    let mut worst_step = 0.0f64;
    for input in &frames[..straight] {
        c.tick(input);
        let now = world_transform(c.pose(), c.skeleton().hips()).0;
        worst_step = worst_step.max((now - hips).length());
        hips = now;
    }
    println!("largest hip step {:.2} × the clip's p99", worst_step / own);
    let walked = c.root_frame();
    let travelled = (walked.origin - start.origin).length();
    println!(
        "walked {travelled:.3} m straight in {straight} ticks; the clip covers {expected:.3} m"
    );
    assert!(
        (travelled / expected - 1.0).abs() < 0.05,
        "{travelled} m against {expected} m"
    );
    assert!(
        walked.yaw.abs() < 0.05,
        "kept its heading: {} rad",
        walked.yaw
    );
    let loops = c.events().iter().filter(|e| e.to == e.from).count();
    assert!(loops >= 1, "the walk looped through the matrix");
    let mut turned = 0.0;
    let mut yaw = walked.yaw;
    let mut before = c.root_frame();
    for (k, input) in frames[straight..].iter().enumerate() {
        c.tick(input);
        let now = c.root_frame();
        turned += wrap_angle(now.yaw - yaw);
        yaw = now.yaw;
        if k + 60 == frames.len() - straight {
            before = now;
        }
    }
    let heading = {
        let d = c.root_frame().origin - before.origin;
        d.x.atan2(d.z) as f32
    };
    println!("the stick turned it {turned:.3} rad; it now walks at {heading:.3} rad");
    // The clip's sway from step to step leaves a few hundredths of a radian
    // in the heading, which the steering keeps correcting.
    assert!((turned - FRAC_PI_2).abs() < 0.1, "turned {turned} rad");
    let error = wrap_angle(c.root_frame().yaw - FRAC_PI_2);
    assert!(error.abs() < 0.1, "faces {error} rad off the stick");
    assert!((heading - FRAC_PI_2).abs() < 0.15, "walks at {heading} rad");
}
