//! The structure checks of a decoded payload: each kind of damage a file
//! with a good checksum can carry is refused with a message, not a panic.

use super::decode::{MAX_CONDITION_DEPTH, definition};
use super::encode::baked;
use super::format::{Baked, FootLockingRecord, FootRecord, MarkerRecord, Node};
use crate::machine::definition::Definition;
use glam::Quat;
use std::path::Path;

const STATES: &str = r#"Controller(
    clips: { "a": (file: "a", looping: true, events: [(name: "swing", time: 0.5)]), "b": (file: "b", looping: true) },
    parameters: { "go": Button("go"), "speed": StickMagnitude },
    states: { "a": (clip: "a"), "b": (clip: "b") },
    transitions: [
        (from: "a", to: "b", when: And([Held("go"), Not(Lt("speed", 0.5))])),
        (from: "b", to: "a", when: Not(Held("go")), blend: Crossfade(duration: 0.2)),
    ],
    initial: "a",
    bindings: (buttons: { "go": [Key("Space")] }),
)"#;

fn loaded() -> Definition {
    Definition::from_str(STATES, |written: &str| {
        let phase = if written == "a" { 0.0 } else { 1.0 };
        Ok(crate::synthetic::walk(61, 1.0, 0.0, phase, 0.3))
    })
    .unwrap()
}

/// The payload of the test definition, changed by `damage`, decoded.
fn decoded(damage: impl FnOnce(&mut Baked)) -> Result<Definition, String> {
    let mut b = baked(&loaded());
    damage(&mut b);
    definition(b, Path::new("t.cgb"))
}

/// Decoding the damaged payload fails with a message containing `words`.
fn refused(words: &str, damage: impl FnOnce(&mut Baked)) {
    match decoded(damage) {
        Ok(_) => panic!("accepted a payload that should fail with {words:?}"),
        Err(e) => assert!(e.contains(words), "{e:?} does not say {words:?}"),
    }
}

#[test]
fn an_undamaged_payload_decodes_to_the_same_bytes() {
    let def = loaded();
    let again = decoded(|_| {}).unwrap();
    assert_eq!(again.to_baked_bytes(), def.to_baked_bytes());
    assert_eq!(again.path(), Path::new("t.cgb"));
}

#[test]
fn indices_out_of_range_are_refused() {
    refused("initial state 9", |b| b.initial = 9);
    refused("a state's clip 5", |b| b.states[1].clip = 5);
    refused("target state 2", |b| b.transitions[0].to = 2);
    refused("source state 7", |b| b.transitions[0].from = Some(7));
    refused("a condition's parameter 3", |b| {
        b.transitions[1].condition = vec![Node::Held(3)];
    });
    refused("a parameter's button 1", |b| {
        b.parameters[0].source = super::format::SourceRecord::Button(1);
    });
    refused("end site parent", |b| {
        b.skeleton.end_sites.push((40, [0.0; 3]))
    });
}

#[test]
fn a_skeleton_whose_parents_loop_is_refused() {
    refused("is not an earlier joint", |b| {
        b.skeleton.parents[1] = Some(3)
    });
    refused("is not an earlier joint", |b| {
        b.skeleton.parents[0] = Some(0)
    });
    refused("disagree with its", |b| {
        b.skeleton.parents.pop();
    });
    refused("channel code 9", |b| b.skeleton.channels[0] = vec![9]);
}

#[test]
fn clip_arrays_must_agree_with_the_frames_and_be_finite_units() {
    refused("not a finite unit quaternion", |b| {
        b.clips[0].rotations.0[3] = Quat::from_xyzw(0.0, 0.0, 0.0, 2.0);
    });
    refused("not a finite unit quaternion", |b| {
        b.clips[0].rotations.0[0].x = f32::NAN;
    });
    refused("root position is not finite", |b| {
        b.clips[1].root_positions.0[2].y = f64::INFINITY;
    });
    // Finite but past a BVH file's ±1e9: FK overflowed to an infinite root
    // (found by the `baked` fuzz target).
    refused("root position is not finite within ±1e9", |b| {
        b.clips[1].root_positions.0[2].y = 1e30;
    });
    refused("a joint offset is not finite within ±1e9", |b| {
        b.skeleton.offsets.0[1].x = 3e38;
    });
    refused("root frame is not finite within ±1e9", |b| {
        b.clips[0].deltas.0[0].origin.z = -1e12;
    });
    refused("rotations for", |b| {
        b.clips[0].rotations.0.pop();
    });
    refused("root frames disagree", |b| {
        b.clips[0].deltas.0.pop();
    });
    refused("frame time is not one tick", |b| {
        b.clips[0].frame_time = 0.5
    });
    refused("frames, not 2", |b| {
        b.clips[0].root_positions.0.truncate(1);
    });
}

#[test]
fn matrices_must_fit_their_clips_and_serve_every_transition() {
    refused("does not cover", |b| b.matrices[0].rows = (0, 10));
    refused("do not fill", |b| {
        b.matrices[0].costs.0.pop();
    });
    refused("not a number", |b| b.matrices[0].costs.0[5] = f32::NAN);
    refused("no matrix for clips", |b| {
        let used = b.matrix_index.iter().position(Option::is_some).unwrap();
        b.matrix_index[used] = None;
        let spare = b.matrix_index.iter().position(Option::is_none).unwrap();
        b.matrix_index[spare] = Some(0);
    });
    refused("matrix index has", |b| {
        b.matrix_index.pop();
    });
    refused("spreads disagree", |b| {
        b.matrix_spreads.pop();
    });
}

#[test]
fn conditions_must_be_one_expression_of_bounded_depth() {
    refused("combines 3 operands but has 1", |b| {
        b.transitions[0].condition = vec![Node::Always, Node::And(3)];
    });
    refused("not one expression", |b| {
        b.transitions[0].condition = vec![Node::Always, Node::Always];
    });
    refused("not one expression", |b| b.transitions[0].condition.clear());
    refused("a Not has no operand", |b| {
        b.transitions[0].condition = vec![Node::Not];
    });
    refused("nested deeper", |b| {
        let mut deep = vec![Node::Always];
        deep.extend(std::iter::repeat_n(Node::Not, MAX_CONDITION_DEPTH));
        b.transitions[0].condition = deep;
    });
    refused("comparison code 4", |b| {
        b.transitions[0].condition = vec![Node::Compare(1, 4, 0.5)];
    });
    refused("time -1", |b| {
        b.transitions[0].condition = vec![Node::StateTime(-1.0)];
    });
}

#[test]
fn numbers_must_be_in_the_ranges_a_states_file_allows() {
    refused("tick rate", |b| b.tick_rate = 0.0);
    refused("speed", |b| b.states[0].speed = 0.0);
    refused("dead zone", |b| b.bindings.dead_zone = 1.0);
    refused("turn rate", |b| b.turn_rate = f32::NAN);
    refused("wait penalty", |b| b.transitions[0].wait_penalty = -1.0);
    refused("entry 3..3", |b| b.transitions[0].entry = (3, 3));
    refused("crossfade duration", |b| {
        b.transitions[1].blend = super::format::BlendRecord::Crossfade(0.0);
    });
}

#[test]
fn locked_feet_must_be_legs_with_contacts_for_every_frame() {
    // The test rig's legs are ankle → toe under the root: one joint short
    // of a leg, which is what the check looks for.
    let foot = |toe, ankle, knee, hip| FootRecord {
        name: "lToeJoint".into(),
        toe,
        ankle,
        knee,
        hip,
        chain: vec![0, 1, 2],
    };
    let locking = |feet: Vec<FootRecord>| FootLockingRecord {
        feet,
        release_distance: 0.1,
        reach: 0.9,
        blend_out: 0.2,
        contacts: vec![vec![false; 61]; 2],
        floors: vec![0.0],
        knee_rate: 0.2,
    };
    refused("has no feet", |b| b.foot_locking = Some(locking(vec![])));
    refused("not a toe → ankle → knee → hip chain", |b| {
        b.foot_locking = Some(locking(vec![foot(2, 1, 0, 0)]));
    });
    refused("a locked foot's toe 99", |b| {
        b.foot_locking = Some(locking(vec![foot(99, 1, 0, 0)]));
    });
}

#[test]
fn markers_travel_and_must_lie_in_their_clips_in_order() {
    let def = loaded();
    let again = decoded(|_| {}).unwrap();
    let markers = &def.clips()[0].markers;
    assert!(markers.iter().any(|m| m.name == "swing"), "{markers:?}");
    assert_eq!(&again.clips()[0].markers, markers);
    // Clip "a" loops with 61 frames: its markers lie in 0..60.
    refused("a marker is outside the clip", |b| {
        b.clips[0].markers[0].frame = 60;
    });
    refused("its markers are not in frame order", |b| {
        b.clips[0].markers.push(MarkerRecord {
            name: "late".into(),
            frame: 0,
        });
    });
}
