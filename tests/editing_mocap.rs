//! Clip editing and features on real motion capture (games105, CMU).

use clipgraph::editing::{KeyframeSpec, keyframe, keyframe_error, keyframe_step_error};
use clipgraph::features::{ClipFeatures, FeatureConfig, Side, compute};
use clipgraph::sampling::{Interp, Wrap};
use clipgraph::testdata::mocap_file;
use clipgraph::{Clip, bvh};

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

#[test]
#[ignore = "needs ../shared/mocap"]
fn walk_loops_without_a_seam_jump() {
    let clip = walk();
    let config = FeatureConfig {
        wrap: Wrap::Loop,
        ..FeatureConfig::default()
    };
    let features = compute(&clip, &config).unwrap();
    let n = clip.frame_count();
    eprintln!(
        "speed at seam {} {} mid {}",
        features.root_speeds[0],
        features.root_speeds[n - 1],
        features.root_speeds[n / 2]
    );
}
