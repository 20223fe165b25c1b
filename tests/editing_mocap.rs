//! Clip editing and features on real motion capture (games105, CMU).

use clipgraph::editing::{KeyframeSpec, keyframe, keyframe_error, keyframe_step_error, trim};
use clipgraph::features::{ClipFeatures, FeatureConfig, Side, compute};
use clipgraph::fk::{ModelPose, local_to_model};
use clipgraph::sampling::sample;
use clipgraph::sampling::{Interp, Wrap};
use clipgraph::testdata::mocap_file;
use clipgraph::{Clip, Pose, bvh};

fn walk() -> Clip {
    bvh::read_file(mocap_file("games105/motion_walking.bvh")).expect("walk parses")
}

/// The frames at which each side's foot touches down (either of its
/// joints going from no contact to contact), merged and sorted.
fn touchdowns(features: &ClipFeatures) -> Vec<(usize, Side)> {
    let mut events = Vec::new();
    for side in [Side::Left, Side::Right] {
        let down = |f: usize| {
            features
                .feet
                .iter()
                .zip(features.frame_contacts(f))
                .any(|(foot, &c)| foot.side == side && c)
        };
        for f in 1..features.frames {
            if down(f) && !down(f - 1) {
                events.push((f, side));
            }
        }
    }
    events.sort_by_key(|e| e.0);
    events
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn walk_contacts_alternate_with_walking_cadence() {
    let clip = walk();
    let features = compute(&clip, &FeatureConfig::default()).unwrap();
    let names: Vec<&str> = features
        .feet
        .iter()
        .map(|f| clip.skeleton().names[f.joint].as_str())
        .collect();
    assert_eq!(names.len(), 4, "feet found: {names:?}");
    let events = touchdowns(&features);
    eprintln!("touchdowns: {events:?}");
    assert!(events.len() >= 3, "too few steps: {events:?}");
    for pair in events.windows(2) {
        assert_ne!(
            pair[0].1, pair[1].1,
            "two touchdowns on one side: {events:?}"
        );
        let gap = (pair[1].0 - pair[0].0) as f64 * clip.frame_time();
        // Walking cadence: 80–140 steps a minute.
        assert!((0.4..=0.8).contains(&gap), "step of {gap:.2} s: {events:?}");
    }
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn walk_root_speed_matches_travel_over_duration() {
    let clip = walk();
    let features = compute(&clip, &FeatureConfig::default()).unwrap();
    let n = clip.frame_count();
    let travel = (features.root_frames[n - 1].origin - features.root_frames[0].origin).length();
    let expected = travel / clip.duration();
    let mean = features
        .root_speeds
        .iter()
        .map(|&s| f64::from(s))
        .sum::<f64>()
        / n as f64;
    eprintln!(
        "travel {travel:.3} m over {:.3} s = {expected:.3} m/s; mean speed {mean:.3}",
        clip.duration()
    );
    assert!((1.0..1.4).contains(&expected));
    assert!(
        (mean - expected).abs() < 0.05 * expected,
        "mean speed {mean} vs {expected}"
    );
    // Walking straight: little turning on average.
    let mean_turn = features.turning_rates.iter().map(|t| t.abs()).sum::<f32>() / n as f32;
    assert!(mean_turn < 0.5, "mean |turning| {mean_turn} rad/s");
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn walk_keyframe_report_and_table() {
    let clip = walk();
    let spec = KeyframeSpec {
        step: 10,
        between: 9,
        interp: Interp::Slerp,
    };
    let edited = keyframe(&clip, &spec).unwrap();
    let error = keyframe_error(&clip, &edited, &spec);
    eprintln!(
        "K=10 N=9 slerp: mean {:.5} max {:.5} over {} frames",
        error.mean, error.max, error.frames
    );
    assert_eq!(edited.frame_count(), 181);
    assert!(error.mean > 0.0 && error.mean < 0.05, "mean {}", error.mean);
    let mut previous = 0.0;
    for k in [5, 10, 20, 30] {
        let row: Vec<_> = [Interp::Linear, Interp::Slerp, Interp::Cubic]
            .into_iter()
            .map(|i| keyframe_step_error(&clip, k, i).unwrap())
            .collect();
        eprintln!(
            "K={k}: linear {:.4}/{:.4} slerp {:.4}/{:.4} cubic {:.4}/{:.4}",
            row[0].mean, row[0].max, row[1].mean, row[1].max, row[2].mean, row[2].max
        );
        assert!(row[1].mean > previous, "error should grow with key spacing");
        previous = row[1].mean;
    }
}

/// The largest joint displacement between two poses, in world space.
fn largest_move(clip: &Clip, a: &Pose, b: &Pose) -> f64 {
    let (mut ma, mut mb) = (ModelPose::new(a.len()), ModelPose::new(b.len()));
    local_to_model(clip.skeleton(), a, &mut ma);
    local_to_model(clip.skeleton(), b, &mut mb);
    (0..a.len())
        .map(|j| (ma.world_position(j) - mb.world_position(j)).length())
        .fold(0.0, f64::max)
}

/// The games105 walk repeats a 72-frame cycle: frames 0, 72 and 144 are
/// the same pose, and the clip stops 37 frames into its third cycle.
const WALK_CYCLE: usize = 72;

#[test]
#[ignore = "needs ../shared/mocap"]
fn walk_cycle_loops_across_its_seam() {
    let clip = walk();
    let positions = clipgraph::fk::clip_positions(&clip);
    let n = clip.joint_count();
    let pose_gap = (0..n)
        .map(|j| (positions[j] - positions[WALK_CYCLE * n + j]).length())
        .fold(0.0f32, f32::max);
    assert!(
        pose_gap < 1e-4,
        "frame {WALK_CYCLE} is not frame 0: {pose_gap}"
    );
    let cycle = trim(&clip, 0..WALK_CYCLE + 1).unwrap();
    let (mut a, mut b) = (Pose::identity(n), Pose::identity(n));
    let dt = cycle.frame_time();
    let mut step = |t: f64| {
        sample(&cycle, t - 0.5 * dt, Interp::Slerp, Wrap::Loop, &mut a);
        sample(&cycle, t + 0.5 * dt, Interp::Slerp, Wrap::Loop, &mut b);
        largest_move(&cycle, &a, &b)
    };
    let at_seam = step(cycle.duration());
    let typical = (1..WALK_CYCLE)
        .map(|f| step(f as f64 * dt))
        .fold(0.0, f64::max);
    eprintln!(
        "largest joint move over one frame: {at_seam:.4} at the seam, {typical:.4} elsewhere"
    );
    assert!(
        at_seam <= 1.01 * typical,
        "seam jump {at_seam} vs {typical}"
    );
    // Three cycles on, the root has travelled three cycles forward.
    let mut p = Pose::identity(n);
    sample(
        &cycle,
        3.0 * cycle.duration() + 0.2,
        Interp::Cubic,
        Wrap::Loop,
        &mut p,
    );
    let travel = cycle.root_position(WALK_CYCLE).z - cycle.root_position(0).z;
    assert!(p.root.z > cycle.root_position(0).z + 3.0 * travel);
    // And the seam's velocity agrees with the one a cycle earlier.
    let features = compute(
        &cycle,
        &FeatureConfig {
            wrap: Wrap::Loop,
            ..FeatureConfig::default()
        },
    )
    .unwrap();
    let (first, last) = (features.root_speeds[0], features.root_speeds[WALK_CYCLE]);
    assert!((first - last).abs() < 1e-3, "{first} vs {last}");
}
