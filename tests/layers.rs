//! Animation layers (`layers:`): masked override and additive layers over
//! the locomotion graph (`states/locomotion_wave.ron`) leave the root and
//! the legs to the base, give the base pose bit for bit at weight 0, add
//! the clip's difference at weight 1 and override to the clip's own
//! rotations; a layer's own state machine crossfades; validation reports
//! every problem with a position; baked definitions and replays keep the
//! hash.

use clipgraph::body_parts::contact_joints;
use clipgraph::machine::overlay::base_joints;
use clipgraph::machine::replay::{ReplayOptions, replay};
use clipgraph::machine::{Buttons, Controller, Definition, FileClips, InputFrame, Trace};
use glam::{Quat, Vec2};
use std::path::PathBuf;
use std::sync::Arc;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn states(name: &str) -> PathBuf {
    root().join("states").join(name)
}

/// `states/locomotion_wave.ron` with `edit` applied to its text, loaded as
/// if it sat in `states/`.
fn wave_edited(edit: impl Fn(String) -> String) -> Result<Definition, String> {
    let path = states("locomotion_wave.ron");
    let text = edit(std::fs::read_to_string(&path).unwrap());
    let at = states("edited.ron");
    Definition::from_str_named(&at, &text, FileClips::new(&at)).map_err(|e| e.to_string())
}

/// The inputs of a trace for a definition's buttons.
fn trace(def: &Definition, name: &str) -> Vec<InputFrame> {
    Trace::load(&root().join("tests/traces").join(name))
        .unwrap()
        .player(&def.button_names(), def.tick_rate())
        .unwrap()
        .collect()
}

/// `frames` with the named buttons held from tick `from` on.
fn holding(
    def: &Definition,
    frames: &[InputFrame],
    names: &[&str],
    from: usize,
) -> Vec<InputFrame> {
    let bits: Vec<usize> = names
        .iter()
        .map(|n| def.bindings().button_index(n).unwrap())
        .collect();
    frames
        .iter()
        .enumerate()
        .map(|(t, f)| {
            let buttons = bits.iter().fold(f.buttons, |b, &i| b.with(i, t >= from));
            InputFrame::new(f.stick, buttons)
        })
        .collect()
}

/// The angle between two rotations, radians (from the sine of the half
/// angle, which keeps tiny angles exact where `acos` of the dot does not).
fn angle(a: Quat, b: Quat) -> f32 {
    let d = a.conjugate() * b;
    2.0 * d.xyz().length().atan2(d.w.abs())
}

#[test]
fn released_layers_replay_locomotion_bit_for_bit() {
    for name in ["walk_run.ron", "sharp_turns.ron"] {
        let plain = Controller::load(states("locomotion.ron")).unwrap();
        let layered = Controller::load(states("locomotion_wave.ron")).unwrap();
        let hash = |mut c: Controller| {
            let frames = trace(c.definition(), name);
            replay(&mut c, frames, ReplayOptions::default()).hash.hex()
        };
        assert_eq!(hash(plain), hash(layered), "{name}");
    }
}

#[test]
fn masked_layers_leave_the_root_and_legs_alone() {
    let mut plain = Controller::load(states("locomotion.ron")).unwrap();
    let mut layered = Controller::load(states("locomotion_wave.ron")).unwrap();
    let def = Arc::clone(layered.definition());
    let skeleton = def.skeleton();
    let base = base_joints(skeleton, &contact_joints(skeleton));
    let right_arm = skeleton.find("RightArm").unwrap();
    let frames = holding(&def, &trace(&def, "walk_run.ron"), &["wave", "look"], 30);
    let (mut worst_base, mut most_arm) = (0.0f32, 0.0f32);
    for input in &frames {
        // The plain controller binds no wave or look button.
        plain.tick(input);
        layered.tick(input);
        let (a, b) = (plain.pose(), layered.pose());
        assert_eq!(a.root, b.root, "tick {}", layered.ticks());
        for j in (0..skeleton.len()).filter(|&j| base[j]) {
            worst_base = worst_base.max(angle(a.rotations[j], b.rotations[j]));
            worst_base = worst_base.max((a.translations[j] - b.translations[j]).length());
        }
        most_arm = most_arm.max(angle(a.rotations[right_arm], b.rotations[right_arm]));
        for k in 0..2 {
            assert_eq!(plain.foot_locked(k), layered.foot_locked(k));
        }
        assert_eq!(plain.blended_pose(), layered.blended_pose());
    }
    println!("base joints differ by {worst_base:e} at most, the right arm by {most_arm} rad");
    assert!(worst_base <= 1e-6, "a base joint moved by {worst_base}");
    assert!(most_arm > 0.5, "the wave moved the arm only {most_arm} rad");
}

/// Ticks a controller standing still for `ticks` ticks, calling `check`
/// after each with the tick count.
fn stand(c: &mut Controller, ticks: usize, mut check: impl FnMut(&Controller, usize)) {
    for t in 1..=ticks {
        c.tick(&InputFrame::NEUTRAL);
        check(c, t);
    }
}

#[test]
fn an_additive_layer_adds_its_difference_at_weight_one() {
    let def = wave_edited(|s| {
        s.replace(
            "weight: Parameter(\"look\"),\n            smoothing: 0.15",
            "weight: Constant(1.0),\n            smoothing: 0.0",
        )
    })
    .unwrap();
    let def = Arc::new(def);
    let look = &def.overlays()[0];
    let idle = &def.clips()[look.states[0].clip];
    let period = idle.frames() - 1;
    let reference = idle.clip.rotations(0).to_vec();
    let mut c = Controller::new(Arc::clone(&def));
    let mut checked = 0;
    stand(&mut c, 300, |c, t| {
        let frame = t % period;
        for &j in &look.mask.joints {
            let delta = reference[j].conjugate() * idle.clip.rotations(frame)[j];
            let w = look.mask.weights[j];
            let expected = c.blended_pose().rotations[j] * Quat::IDENTITY.slerp(delta, w);
            let got = c.layered_pose().rotations[j];
            assert!(
                angle(got, expected) < 1e-5,
                "tick {t} joint {j}: {}",
                angle(got, expected)
            );
            checked += 1;
        }
        // Outside the mask, the base pose exactly.
        let neck = def.skeleton().find("Neck").unwrap();
        for j in (0..def.skeleton().len()).filter(|&j| look.mask.weights[j] == 0.0 && j != neck) {
            assert_eq!(c.layered_pose().rotations[j], c.blended_pose().rotations[j]);
        }
    });
    assert_eq!(checked, 300 * 3);
    // The difference is there: the idle clip's head moves from its frame 0.
    let head = def.skeleton().find("Head").unwrap();
    let moved = (0..period)
        .map(|f| angle(reference[head], idle.clip.rotations(f)[head]))
        .fold(0.0, f32::max);
    assert!(moved > 0.02, "the idle clip's head moves only {moved} rad");
}

#[test]
fn an_additive_layer_at_weight_zero_is_the_base_pose_bit_for_bit() {
    let def =
        wave_edited(|s| s.replace("weight: Parameter(\"look\")", "weight: Constant(0.0)")).unwrap();
    let mut c = Controller::new(Arc::new(def));
    let frames = trace(c.definition(), "walk_run.ron");
    for input in &frames {
        c.tick(input);
        assert_eq!(c.layered_pose(), c.blended_pose());
    }
}

#[test]
fn an_override_layer_at_weight_one_plays_its_clip_inside_the_mask() {
    let def = wave_edited(|s| {
        s.replace(
            "weight: Parameter(\"wave\"),\n            smoothing: 0.15",
            "weight: Constant(1.0),\n            smoothing: 0.0",
        )
    })
    .unwrap();
    let def = Arc::new(def);
    let wave = &def.overlays()[1];
    let clip = &def.clips()[wave.states[0].clip];
    let period = clip.frames() - 1;
    let mut c = Controller::new(Arc::clone(&def));
    let walk = InputFrame::new(Vec2::new(0.0, 1.0), Buttons::NONE);
    for t in 1..=400 {
        c.tick(&walk);
        for &j in &wave.mask.joints {
            let want = clip.clip.rotations(t % period)[j];
            let got = c.pose().rotations[j];
            assert!(angle(got, want) < 1e-6, "tick {t} joint {j}");
        }
    }
    assert_eq!(c.state_name(), "walk");
}

#[test]
fn a_layer_state_machine_crossfades_between_its_states() {
    let def = wave_edited(|s| {
        s.replace(
            "            clip: \"wave\",\n            weight: Parameter(\"wave\"),",
            "            states: {\"down\": (clip: \"idle\"), \"up\": (clip: \"wave\")},\n            transitions: [\n                (from: \"down\", to: \"up\", when: Held(\"wave\"), blend: Crossfade(duration: 0.25)),\n                (from: \"up\", to: \"down\", when: Not(Held(\"wave\")), blend: Cut),\n            ],\n            weight: Constant(1.0),",
        )
    })
    .unwrap();
    let def = Arc::new(def);
    let layer = &def.overlays()[1];
    assert_eq!(layer.states.len(), 2);
    let bit = def.bindings().button_index("wave").unwrap();
    let forearm = def.skeleton().find("RightForeArm").unwrap();
    let mut c = Controller::new(Arc::clone(&def));
    let press = InputFrame::new(Vec2::ZERO, Buttons::NONE.with(bit, true));
    stand(&mut c, 30, |c, _| assert_eq!(c.overlays()[1].state(), 0));
    let before = c.pose().rotations[forearm];
    let mut turned = Vec::new();
    for _ in 0..30 {
        c.tick(&press);
        turned.push(angle(before, c.pose().rotations[forearm]));
    }
    assert_eq!(c.overlays()[1].state(), 1);
    // The fade takes 15 ticks: the forearm rises over them, not at once.
    assert!(turned[0] < 0.5 * turned[20], "{turned:?}");
    assert!(turned[20] > 1.0, "{turned:?}");
    c.tick(&InputFrame::NEUTRAL);
    assert_eq!(c.overlays()[1].state(), 0);
}

#[test]
fn bad_layers_are_all_reported_with_positions() {
    let err = wave_edited(|s| {
        s.replace("include: [\"Neck\"]", "include: [\"Nek\", \"Hips\"]")
            .replace("{\"Spine2\": 0.5}", "{\"Spine2\": 1.5, \"LeftLeg\": 0.5}")
            .replace("weight: Parameter(\"wave\")", "weight: Parameter(\"wav\")")
            .replace(
                "clip: \"wave\",\n            weight",
                "clip: \"wavy\",\n            weight",
            )
            .replace(
                "mask: (include: [\"RightShoulder\"])",
                "mask: (include: [\"RightShoulder\"], weights: {\"Head\": -0.1})",
            )
            .replace("reference: \"idle\"", "reference: \"idel\"")
    })
    .unwrap_err();
    println!("{err}");
    let lines: Vec<&str> = err.lines().collect();
    for want in [
        "unknown joint \"Nek\"",
        "mask weight must be 0 to 1, found 1.5",
        "mask weight must be 0 to 1, found -0.1",
        "unknown parameter \"wav\"",
        "unknown clip \"wavy\"",
        "unknown clip \"idel\"",
        "reaches Hips, which belongs to the base graph",
        "reaches LeftLeg",
    ] {
        let line = lines
            .iter()
            .find(|l| l.contains(want))
            .unwrap_or_else(|| panic!("no {want} in\n{err}"));
        assert!(
            line.starts_with(&format!("{}:", states("edited.ron").display())),
            "{line}"
        );
        let position: Vec<&str> = line.splitn(4, ':').skip(1).take(2).collect();
        assert!(
            position
                .iter()
                .all(|p| p.parse::<usize>().is_ok_and(|n| n > 0)),
            "{line}"
        );
    }
    // A mask reaching the hips or a leg is refused even when all its names
    // are known.
    let err = wave_edited(|s| {
        s.replace(
            "include: [\"RightShoulder\"]",
            "include: [\"Spine\", \"Hips\"]",
        )
    })
    .unwrap_err();
    assert!(
        err.contains("reaches Hips, which belongs to the base graph"),
        "{err}"
    );
    let err =
        wave_edited(|s| s.replace("include: [\"RightShoulder\"]", "include: [\"RightUpLeg\"]"))
            .unwrap_err();
    assert!(err.contains("reaches RightUpLeg"), "{err}");
    let err = wave_edited(|s| s.replace("weight: Parameter(\"wave\")", "weight: Constant(2.0)"))
        .unwrap_err();
    assert!(
        err.contains("layer weight must be 0 to 1, found 2"),
        "{err}"
    );
}

fn hash_with_layers(def: &Arc<Definition>) -> String {
    let mut c = Controller::new(Arc::clone(def));
    let frames = holding(def, &trace(def, "toggling.ron"), &["wave", "look"], 100);
    // Let go of the wave halfway: it fades out.
    let half = frames.len() / 2;
    let bit = def.bindings().button_index("wave").unwrap();
    let frames: Vec<InputFrame> = frames
        .iter()
        .enumerate()
        .map(|(t, f)| InputFrame::new(f.stick, f.buttons.with(bit, t < half && t >= 100)))
        .collect();
    replay(&mut c, frames, ReplayOptions::default()).hash.hex()
}

#[test]
fn layered_replays_are_deterministic_and_survive_baking() {
    let ron = Arc::new(Definition::load(states("locomotion_wave.ron")).unwrap());
    let bytes = ron.to_baked_bytes();
    let baked = Definition::from_baked_bytes(&bytes).unwrap();
    assert_eq!(baked.to_baked_bytes(), bytes, "a bake round trip is exact");
    assert_eq!(baked.overlays(), ron.overlays());
    let baked = Arc::new(baked);
    let h = hash_with_layers(&ron);
    assert_eq!(hash_with_layers(&ron), h, "a second replay");
    assert_eq!(hash_with_layers(&baked), h, "the baked definition");
    let plain = Arc::new(Definition::load(states("locomotion.ron")).unwrap());
    let mut c = Controller::new(plain);
    let frames = trace(c.definition(), "toggling.ron");
    let unlayered = replay(&mut c, frames, ReplayOptions::default()).hash.hex();
    assert_ne!(h, unlayered, "the layers show in the hash");
}

#[test]
fn base_joints_are_the_root_hips_and_legs() {
    let def = Definition::load(states("locomotion_wave.ron")).unwrap();
    let s = def.skeleton();
    let base = base_joints(s, &contact_joints(s));
    let named: Vec<&str> = (0..s.len())
        .filter(|&j| base[j])
        .map(|j| s.names[j].as_str())
        .collect();
    assert_eq!(
        named,
        [
            "Hips",
            "LeftUpLeg",
            "LeftLeg",
            "LeftFoot",
            "LeftToeBase",
            "RightUpLeg",
            "RightLeg",
            "RightFoot",
            "RightToeBase"
        ]
    );
}

#[test]
fn the_readme_example_loads_and_waves() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let section = readme
        .split("### Animation layers")
        .nth(1)
        .expect("the README has the layers section");
    let ron = section
        .split("```ron\n")
        .nth(1)
        .and_then(|s| s.split("```").next())
        .unwrap();
    let at = states("readme.ron");
    let def =
        Definition::from_str_named(&at, ron, FileClips::new(&at)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(def.overlays().len(), 2);
    let def = Arc::new(def);
    let bit = def.bindings().button_index("wave").unwrap();
    let mut c = Controller::new(Arc::clone(&def));
    let press = InputFrame::new(Vec2::ZERO, Buttons::NONE.with(bit, true));
    for _ in 0..30 {
        c.tick(&press);
    }
    assert_eq!(c.overlays()[1].state(), 1, "the wave layer is up");
}

/// The games105 controller (real mocap, 20 joints) under a masked override
/// of the torso by the run and an additive arm layer: the root and the legs
/// stay the base graph's through a replay, and the layers show.
#[test]
#[ignore = "needs ../shared/mocap"]
fn masked_layers_leave_the_games105_legs_alone() {
    let path = states("games105.ron");
    let text = std::fs::read_to_string(&path).unwrap().replacen(
        "    transitions: [",
        r#"    layers: [
        (name: "torso", clip: "run", weight: Constant(1.0), mode: Override,
         mask: (include: ["lowerback_torso"], weights: {"pelvis_lowerback": 0.5})),
        (name: "arm", clip: "walk_and_turn_left", weight: Constant(0.5), mode: Additive,
         reference: "idle", mask: (include: ["rTorso_Clavicle"])),
    ],
    transitions: ["#,
        1,
    );
    let layered = Definition::from_str_named(&path, &text, FileClips::new(&path)).unwrap();
    let mut layered = Controller::new(Arc::new(layered));
    let mut plain = Controller::load(&path).unwrap();
    let def = Arc::clone(layered.definition());
    let skeleton = def.skeleton();
    let base = base_joints(skeleton, &contact_joints(skeleton));
    let torso = skeleton.find("lowerback_torso").unwrap();
    let (mut worst_base, mut most_torso) = (0.0f32, 0.0f32);
    for input in trace(&def, "walk_run.ron") {
        plain.tick(&input);
        layered.tick(&input);
        let (a, b) = (plain.pose(), layered.pose());
        assert_eq!(a.root, b.root);
        for j in (0..skeleton.len()).filter(|&j| base[j]) {
            worst_base = worst_base.max(angle(a.rotations[j], b.rotations[j]));
        }
        most_torso = most_torso.max(angle(a.rotations[torso], b.rotations[torso]));
    }
    println!(
        "games105: base joints differ by {worst_base:e} at most, the torso by {most_torso} rad"
    );
    assert!(worst_base <= 1e-6, "a base joint moved by {worst_base}");
    assert!(
        most_torso > 0.05,
        "the torso layer moved it only {most_torso} rad"
    );
}
