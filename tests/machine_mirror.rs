//! Mirrored clips in a states file: `mirror_of` makes a clip the mirror
//! image of another at load, and what can go wrong with it is reported at
//! its place.

mod common;

use clipgraph::machine::load::load_source;
use clipgraph::machine::{Controller, Definition};
use clipgraph::mirror::{MirrorMap, mirror_clip};
use common::{STATES, assert_reported, controller_dir, position};

/// The test file with a mirrored walk and a state that plays it.
fn with_mirror(clip: &str) -> String {
    STATES
        .replace(
            "\"run\": (file: \"run.bvh\", looping: true),",
            &format!("\"run\": (file: \"run.bvh\", looping: true),\n        {clip}"),
        )
        .replace(
            "\"run\": (clip: \"run\"),",
            "\"run\": (clip: \"run\"),\n        \"walk_mirrored\": (clip: \"walk_mirrored\"),",
        )
        .replace(
            "    ],\n    initial: \"idle\",",
            "        (from: \"walk\", to: \"walk_mirrored\", when: Held(\"run\"), priority: 2),\n        (from: \"walk_mirrored\", to: \"walk\", when: Always),\n    ],\n    initial: \"idle\",",
        )
}

fn load(text: &str) -> Result<Definition, Vec<(usize, usize, String)>> {
    let (_dir, path) = controller_dir(text);
    load_source(&path, text).map_err(|e| {
        e.0.into_iter()
            .map(|d| (d.line, d.column, d.message))
            .collect()
    })
}

#[test]
fn a_mirrored_clip_is_the_mirror_of_its_source() {
    let text = with_mirror("\"walk_mirrored\": (mirror_of: \"walk\"),");
    let def = load(&text).unwrap_or_else(|e| panic!("{e:#?}\n{text}"));
    let clip = |name: &str| def.clips().iter().find(|c| c.name == name).unwrap();
    let (walk, mirrored) = (clip("walk"), clip("walk_mirrored"));
    assert_eq!(mirrored.mirror_of.as_deref(), Some("walk"));
    assert_eq!(walk.mirror_of, None);
    // It loops as its source does, and it is the source mirrored.
    assert!(mirrored.looping);
    assert_eq!(mirrored.file, walk.file);
    let map = MirrorMap::for_clip(&walk.clip, &[]).unwrap();
    assert_eq!(mirrored.clip, mirror_clip(&walk.clip, &map));
    // Its root motion is the source's, reflected: as far, the other way round.
    let travel =
        |c: &clipgraph::machine::ClipData| c.deltas.iter().map(|d| d.origin.length()).sum::<f64>();
    assert!((travel(walk) - travel(mirrored)).abs() < 1e-9);
    let turn = |c: &clipgraph::machine::ClipData| c.deltas.iter().map(|d| d.yaw).sum::<f32>();
    assert!((turn(walk) + turn(mirrored)).abs() < 1e-4);
    // It plays.
    let (_dir, path) = controller_dir(&text);
    let mut c = Controller::load(&path).unwrap();
    c.tick(&Default::default());
}

#[test]
fn a_mirror_may_say_it_does_not_loop_and_take_a_pair_table() {
    let text = with_mirror(
        "\"walk_mirrored\": (mirror_of: \"walk\", looping: false, mirror_pairs: {\"lKnee\": \"rKnee\"}),",
    );
    let def = load(&text).unwrap_or_else(|e| panic!("{e:#?}"));
    let mirrored = def
        .clips()
        .iter()
        .find(|c| c.name == "walk_mirrored")
        .unwrap();
    assert!(!mirrored.looping);
}

#[test]
fn unknown_sources_chains_and_fields_of_the_source_are_reported_at_their_place() {
    let text = with_mirror(
        "\"walk_mirrored\": (mirror_of: \"wlak\", trim: (0.0, 1.0)),\n        \"again\": (mirror_of: \"walk_mirrored\"),\n        \"both\": (file: \"walk.bvh\", mirror_of: \"walk\"),",
    );
    let found = load(&text).unwrap_err();
    assert_reported(
        &found,
        position(&text, "\"wlak\"", 0),
        "unknown clip \"wlak\"; did you mean \"walk\"?",
    );
    assert_reported(
        &found,
        position(&text, "0.0, 1.0)", 0),
        "clip walk_mirrored is a mirror: its trim is its source's (wlak); write it there",
    );
    assert_reported(
        &found,
        position(&text, "\"walk_mirrored\")", 0),
        "clip walk_mirrored is itself a mirror (of wlak), and a mirror of a mirror is the clip itself: use wlak instead",
    );
    assert_reported(
        &found,
        position(&text, "\"walk.bvh\", mirror_of", 0),
        "clip both is a mirror: its file is its source's (walk)",
    );
}

#[test]
fn unknown_and_mismatched_joints_in_a_pair_table_are_reported_at_their_place() {
    let text = with_mirror(
        "\"walk_mirrored\": (mirror_of: \"walk\", mirror_pairs: {\"lKnee\": \"rKnea\"}),",
    );
    let found = load(&text).unwrap_err();
    assert_reported(
        &found,
        position(&text, "\"rKnea\"", 0),
        "unknown joint \"rKnea\"; did you mean \"rKnee\"?",
    );
    // lHip with rKnee: their parents are not a pair.
    let text = with_mirror(
        "\"walk_mirrored\": (mirror_of: \"walk\", mirror_pairs: {\"lHip\": \"rKnee\"}),",
    );
    let found = load(&text).unwrap_err();
    assert_reported(
        &found,
        position(&text, "\"lHip\": \"rKnee\"", 0),
        "mirror pair lHip/rKnee does not match: their parents RootJoint and rHip are not a mirror pair",
    );
    // Pairs on a clip that mirrors nothing.
    let text = STATES.replace(
        "\"walk\": (file: \"walk.bvh\", looping: true),",
        "\"walk\": (file: \"walk.bvh\", looping: true, mirror_pairs: {\"lHip\": \"rHip\"}),",
    );
    let found = load(&text).unwrap_err();
    assert_reported(
        &found,
        position(&text, "\"lHip\": \"rHip\"", 0),
        "mirror_pairs belong to a clip with mirror_of",
    );
}

#[test]
fn bones_that_are_not_mirror_images_are_reported_at_the_mirror() {
    // A rig whose right shin is 30% longer than the left.
    let (dir, _) = controller_dir(STATES);
    let walk = common::locomotion(121, 60.0, 1.2, 1.0, 0.4);
    let mut skeleton = (**walk.skeleton()).clone();
    skeleton.offsets[4] *= 1.3;
    let (_, dt, roots, rotations, translations) = walk.into_parts();
    let lame = clipgraph::Clip::new(
        std::sync::Arc::new(skeleton),
        dt,
        roots,
        rotations,
        translations,
    )
    .unwrap();
    clipgraph::bvh::write_file(&lame, dir.path().join("lame.bvh"), &Default::default()).unwrap();
    let text = with_mirror("\"walk_mirrored\": (mirror_of: \"walk\"),").replace(
        "\"idle\": (file: \"idle.bvh\", looping: true),",
        "\"lame\": (file: \"lame.bvh\", looping: true),\n        \"idle\": (file: \"idle.bvh\", looping: true),",
    );
    let path = dir.path().join("lame.ron");
    let found: Vec<_> = load_source(&path, &text)
        .unwrap_err()
        .0
        .into_iter()
        .map(|d| (d.line, d.column, d.message))
        .collect();
    assert_reported(
        &found,
        position(&text, "\"walk\"),", 0),
        "mirror pair lKnee/rKnee does not match: their offsets (0.0000 -0.4000 0.0000) from lHip and (0.0000 -0.5200 0.0000) from rHip are not mirror images",
    );
}

/// The README's example of mirrored clips loads from `states/` and turns
/// both ways.
#[test]
fn the_readme_example_loads() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let section = &readme[readme.find("### Mirrored clips").unwrap()..];
    let start = section.find("```ron\n").unwrap() + "```ron\n".len();
    let text = &section[start..start + section[start..].find("```").unwrap()];
    let def =
        load_source(&root.join("states/readme_mirror.ron"), text).unwrap_or_else(|e| panic!("{e}"));
    let right = def.clips().iter().find(|c| c.name == "turn_right").unwrap();
    let left = def.clips().iter().find(|c| c.name == "turn_left").unwrap();
    assert_eq!(right.mirror_of.as_deref(), Some("turn_left"));
    assert!(right.looping);
    let turn = |c: &clipgraph::machine::ClipData| c.deltas.iter().map(|d| d.yaw).sum::<f32>();
    assert!(turn(left) > 6.0, "{}", turn(left));
    assert!((turn(left) + turn(right)).abs() < 1e-3);
}

/// A definition built in code can mirror a clip too.
#[test]
fn a_builder_mirrors_a_clip() {
    use clipgraph::machine::{BlendSpec, DefinitionBuilder, When};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let asset = |name: &str| {
        clipgraph::bvh::read_file(root.join("assets").join(name)).map_err(|e| e.to_string())
    };
    let def = DefinitionBuilder::new("left")
        .clip("left", "walk_turn_left.bvh", true)
        .mirrored_clip("right", "left")
        .button("switch")
        .state("left", "left")
        .state("right", "right")
        .transition(
            Some("left"),
            "right",
            When::Held("switch".into()),
            BlendSpec::Cut,
        )
        .transition(
            Some("right"),
            "left",
            When::Held("switch".into()),
            BlendSpec::Cut,
        )
        .build(asset)
        .unwrap_or_else(|e| panic!("{e}"));
    let right = &def.clips()[1];
    assert_eq!(right.mirror_of.as_deref(), Some("left"));
    assert!(right.looping);
}
