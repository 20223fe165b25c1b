//! Mirroring real motion capture: games105 (joint frames aligned to the
//! world at rest, `lHip`/`rHip` names), the CMU 3ds Max conversion
//! (`LeftHip`/`RightHip`, `LHipJoint`, `lhand`), Edinburgh (CMU-MB names) and
//! Bandai (`Foot_L`/`Foot_R`, a rest pose that lies folded, every joint
//! frame along its bone). Each clip mirrored twice is the clip again; its
//! mirror's joints are the reflections of the clip's partners, and its
//! footsteps change sides.

use clipgraph::Clip;
use clipgraph::features::{FeatureConfig, compute};
use clipgraph::fk::clip_world_positions;
use clipgraph::mirror::{MirrorMap, Reference, mirror_clip, sagittal_plane};
use clipgraph::testdata::mocap_file;
use clipgraph::units::{Conversion, convert};

fn read(relative: &str, scale: f64) -> Clip {
    let clip = clipgraph::bvh::read_file(mocap_file(relative)).expect("the clip parses");
    convert(
        clip,
        Conversion {
            scale,
            ..Conversion::default()
        },
    )
}

/// The largest difference between two clips' rotations (as numbers, so a
/// flipped sign counts) and root positions.
fn difference(a: &Clip, b: &Clip) -> (f32, f64) {
    let rotations = a
        .all_rotations()
        .iter()
        .zip(b.all_rotations())
        .map(|(x, y)| (*x - *y).length())
        .fold(0.0, f32::max);
    let roots = a
        .root_positions()
        .iter()
        .zip(b.root_positions())
        .map(|(x, y)| x.distance(*y))
        .fold(0.0, f64::max);
    (rotations, roots)
}

/// The largest distance of a mirror's joint from the reflection of its
/// partner in the clip, in metres.
fn reflection_error(clip: &Clip, mirrored: &Clip, map: &MirrorMap) -> f64 {
    let (point, normal) = sagittal_plane(clip, map);
    let normal = normal.as_dvec3();
    let n = clip.joint_count();
    let (a, b) = (clip_world_positions(clip), clip_world_positions(mirrored));
    let mut worst = 0.0f64;
    for f in 0..clip.frame_count() {
        for k in 0..n {
            let p = a[f * n + k];
            let reflected = p - 2.0 * (p - point).dot(normal) * normal;
            worst = worst.max(b[f * n + map.partners()[k]].distance(reflected));
        }
    }
    worst
}

/// Each foot's contact frames in the mirror equal its partner's in the
/// clip, but for `slack` frames (where the rig's two legs differ in
/// length); returns how many contact frames the clip's left feet have.
fn assert_footsteps_swap(clip: &Clip, mirrored: &Clip, map: &MirrorMap, slack: usize) -> usize {
    let config = FeatureConfig::default();
    let (a, b) = (
        compute(clip, &config).unwrap(),
        compute(mirrored, &config).unwrap(),
    );
    assert_eq!(a.feet.len(), b.feet.len());
    assert!(a.feet.len() >= 2, "feet: {:?}", a.feet);
    let mut left_down = 0;
    for (i, foot) in a.feet.iter().enumerate() {
        let partner = map.partners()[foot.joint];
        assert_ne!(partner, foot.joint, "a foot is a centre joint");
        let m = b.feet.iter().position(|f| f.joint == partner).unwrap();
        assert_ne!(b.feet[m].side, foot.side);
        let original: Vec<bool> = (0..a.frames).map(|f| a.frame_contacts(f)[i]).collect();
        let mirror: Vec<bool> = (0..b.frames).map(|f| b.frame_contacts(f)[m]).collect();
        let differ = original.iter().zip(&mirror).filter(|(a, b)| a != b).count();
        assert!(differ <= slack, "{foot:?}: {differ} frames differ");
        if foot.side == clipgraph::features::Side::Left {
            left_down += original.iter().filter(|d| **d).count();
        }
    }
    left_down
}

/// How closely a rig's mirror can match: metres of reflection error and
/// frames of contact that may differ, both zero but for float rounding on a
/// symmetric rig.
struct Slack {
    reflection: f64,
    contact_frames: usize,
}

/// A rig whose pairs of bones are equal in the file.
const SYMMETRIC: Slack = Slack {
    reflection: 1e-5,
    contact_frames: 0,
};

/// Mirrors a clip and checks it, printing the figures.
fn check(relative: &str, scale: f64, expect_rest: bool, slack: &Slack) {
    let clip = read(relative, scale);
    let map = MirrorMap::for_clip(&clip, &[]).unwrap_or_else(|e| panic!("{relative}: {e}"));
    let partners = map.partners();
    let rest = clipgraph::mirror::reference_for(&clip, partners).unwrap()
        == Reference::rest(clip.skeleton());
    assert_eq!(rest, expect_rest, "{relative}: reference is the rest pose");
    let mirrored = mirror_clip(&clip, &map);
    let (rotations, roots) = difference(&mirror_clip(&mirrored, &map), &clip);
    assert!(
        rotations < 1e-5 && roots < 1e-5,
        "{relative}: {rotations} {roots}"
    );
    let reflection = reflection_error(&clip, &mirrored, &map);
    assert!(
        reflection < slack.reflection,
        "{relative}: reflection error {reflection} m"
    );
    let left_down = assert_footsteps_swap(&clip, &mirrored, &map, slack.contact_frames);
    println!(
        "{relative}: {} pairs, reference {}, mirrored twice off by {rotations:.2e} (rotations) {roots:.2e} m (root), reflection off by {reflection:.2e} m, {left_down} left-foot contact frames swapped",
        map.pairs().count(),
        if rest { "rest pose" } else { "first frame" },
    );
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn games105_walks_and_turns_mirror() {
    for clip in [
        "games105/motion_walking.bvh",
        "games105/walk_and_turn_left.bvh",
        "games105/motion_running.bvh",
    ] {
        check(clip, 1.0, true, &SYMMETRIC);
    }
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn cmu_and_edinburgh_mirror() {
    // Both rigs' bones differ side to side by up to 7% (subject 131: 1.2 cm
    // at the elbow, 9 mm at the toes, so the mirror's hand is 3.0 cm from
    // the reflection, and its left toe, the captured right toe's mirror,
    // skims the contact height on 48 of 1247 frames where the right toe
    // does not).
    let measured = Slack {
        reflection: 0.04,
        contact_frames: 60,
    };
    check("cmu/131_02.bvh", 0.056444, true, &measured);
    check(
        "edinburgh/locomotion_walk_001_000.bvh",
        0.056444,
        true,
        &measured,
    );
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn bandai_mirrors_from_its_first_frame() {
    check(
        "bandai/dataset-2_walk_normal_001.bvh",
        0.01,
        false,
        &SYMMETRIC,
    );
}

/// The games105 right turn is a capture of its own (GAMES-105 calls it a
/// mirror of the left turn): the mirrored left turn turns right by about as
/// much as the left turn turns left, and the same way as the captured one.
#[test]
#[ignore = "needs ../shared/mocap"]
fn games105_mirrored_left_turn_turns_right() {
    let left = read("games105/walk_and_turn_left.bvh", 1.0);
    let right = read("games105/walk_and_turn_right.bvh", 1.0);
    let map = MirrorMap::for_clip(&left, &[]).unwrap();
    let mirrored = mirror_clip(&left, &map);
    let config = FeatureConfig::default();
    let heading = |c: &Clip| {
        let f = compute(c, &config).unwrap();
        let (first, last) = (f.root_frames[0], f.root_frames[f.frames - 1]);
        clipgraph::root_frame::wrap_angle(last.yaw - first.yaw).to_degrees()
    };
    let (l, m, r) = (heading(&left), heading(&mirrored), heading(&right));
    println!("turned: left {l:.1}°, mirrored left {m:.1}°, captured right {r:.1}°");
    assert!(l > 60.0, "{l}");
    assert!((m + l).abs() < 0.5, "{m} vs {l}");
    assert!(r < -60.0, "{r}");
}
