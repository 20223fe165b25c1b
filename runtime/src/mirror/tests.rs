use super::*;
use crate::fk::clip_world_positions;
use crate::synthetic;
use proptest::prelude::*;

fn names(list: &[&str]) -> Skeleton {
    let n = list.len();
    Skeleton {
        names: list.iter().map(|s| (*s).to_owned()).collect(),
        parents: (0..n).map(|j| (j > 0).then_some(0)).collect(),
        offsets: vec![Vec3::ZERO; n],
        end_sites: vec![],
        channels: vec![Default::default(); n],
    }
}

fn partner_of<'a>(s: &'a Skeleton, p: &[usize], name: &str) -> &'a str {
    &s.names[p[s.find(name).unwrap()]]
}

#[test]
fn names_pair_in_every_convention_of_the_test_data() {
    let s = names(&[
        "Hips",
        "lHip",
        "rHip",
        "lShldr",
        "rShldr",
        "LeftUpLeg",
        "RightUpLeg",
        "LHipJoint",
        "RHipJoint",
        "lhand",
        "rhand",
        "Foot_L",
        "Foot_R",
        "hand.l",
        "hand.r",
        "L_arm",
        "R_arm",
        "upper_leftArm",
        "upper_rightArm",
        "lowerback",
        "Left",
        "Right",
    ]);
    let p = pair_by_name(&s);
    for (a, b) in [
        ("lHip", "rHip"),
        ("lShldr", "rShldr"),
        ("LeftUpLeg", "RightUpLeg"),
        ("LHipJoint", "RHipJoint"),
        ("lhand", "rhand"),
        ("Foot_L", "Foot_R"),
        ("hand.l", "hand.r"),
        ("L_arm", "R_arm"),
        ("upper_leftArm", "upper_rightArm"),
        ("Left", "Right"),
    ] {
        assert_eq!(partner_of(&s, &p, a), b);
        assert_eq!(partner_of(&s, &p, b), a);
    }
    // No "rowerback", and the hips are in the middle.
    assert_eq!(partner_of(&s, &p, "lowerback"), "lowerback");
    assert_eq!(partner_of(&s, &p, "Hips"), "Hips");
}

#[test]
fn names_pair_only_when_both_exist_and_case_matters() {
    // `LeftArm` has no `RightArm`; `leftLeg` is not `LeftLeg`'s partner.
    let s = names(&[
        "Hips", "LeftArm", "rightArm", "LeftLeg", "rightLeg", "leftLeg",
    ]);
    let p = pair_by_name(&s);
    assert_eq!(partner_of(&s, &p, "LeftArm"), "LeftArm");
    assert_eq!(partner_of(&s, &p, "leftLeg"), "rightLeg");
    assert_eq!(partner_of(&s, &p, "LeftLeg"), "LeftLeg");
}

#[test]
fn a_table_overrides_the_names_and_unknown_names_are_refused() {
    let s = names(&["Hips", "lHip", "rHip", "armA", "armB"]);
    let table = [("armA".to_owned(), "armB".to_owned())];
    let p = pairs(&s, &table).unwrap();
    assert_eq!(partner_of(&s, &p, "armA"), "armB");
    assert_eq!(partner_of(&s, &p, "lHip"), "rHip");
    // Pairing lHip with armA leaves rHip alone.
    let p = pairs(&s, &[("lHip".into(), "armA".into())]).unwrap();
    assert_eq!(partner_of(&s, &p, "lHip"), "armA");
    assert_eq!(partner_of(&s, &p, "rHip"), "rHip");
    let e = pairs(&s, &[("lHipp".into(), "rHip".into())]).unwrap_err();
    assert_eq!(
        e,
        MirrorError::UnknownJoint {
            name: "lHipp".into(),
            suggestion: Some("lHip".into())
        }
    );
    assert!(e.to_string().contains("did you mean \"lHip\""), "{e}");
    let e = pairs(
        &s,
        &[
            ("lHip".into(), "armA".into()),
            ("lHip".into(), "armB".into()),
        ],
    );
    assert_eq!(e, Err(MirrorError::PairedTwice("lHip".into())));
}

fn assert_same_clip(a: &Clip, b: &Clip, tolerance: f32) {
    assert_eq!(a.frame_count(), b.frame_count());
    for (x, y) in a.all_rotations().iter().zip(b.all_rotations()) {
        assert!(x.abs_diff_eq(*y, tolerance), "{x} vs {y}");
    }
    for (x, y) in a.root_positions().iter().zip(b.root_positions()) {
        assert!(x.abs_diff_eq(*y, f64::from(tolerance)), "{x} vs {y}");
    }
}

/// World positions of the mirror are the reflections of the partners'.
fn assert_reflected(clip: &Clip, mirrored: &Clip, map: &MirrorMap, tolerance: f64) {
    let (point, normal) = sagittal_plane(clip, map);
    let normal = normal.as_dvec3();
    let n = clip.joint_count();
    let a = clip_world_positions(clip);
    let b = clip_world_positions(mirrored);
    for f in 0..clip.frame_count() {
        for k in 0..n {
            let p = a[f * n + k];
            let reflected = p - 2.0 * (p - point).dot(normal) * normal;
            let got = b[f * n + map.partners()[k]];
            assert!(
                got.distance(reflected) < tolerance,
                "frame {f} joint {k}: {got} vs {reflected}"
            );
        }
    }
}

#[test]
fn mirroring_twice_gives_back_the_clip() {
    let clip = synthetic::walk(90, 1.3, 0.4, 0.3, 0.6);
    let map = MirrorMap::for_clip(&clip, &[]).unwrap();
    let once = mirror_clip(&clip, &map);
    assert_ne!(once, clip);
    assert_same_clip(&mirror_clip(&once, &map), &clip, 1e-5);
}

#[test]
fn the_mirror_is_the_reflection_of_the_clip() {
    let clip = synthetic::walk(60, 1.3, 0.4, 0.3, 0.6);
    let map = MirrorMap::for_clip(&clip, &[]).unwrap();
    let mirrored = mirror_clip(&clip, &map);
    assert_reflected(&clip, &mirrored, &map, 1e-5);
    // The plane is the character's own: the mirror starts where the clip
    // starts and heads the way it heads (a straight walk stays straight).
    assert!(mirrored.root_position(0).distance(clip.root_position(0)) < 1e-6);
    let facing = |c: &Clip| {
        crate::root_frame::RootFrame::from_hips(c.root_position(0), c.rotations(0)[0], Vec3::Z).yaw
    };
    assert!((facing(&mirrored) - facing(&clip)).abs() < 1e-5);
    let last = clip.frame_count() - 1;
    let travel = |c: &Clip| c.root_position(last).distance(c.root_position(0));
    assert!((travel(&mirrored) - travel(&clip)).abs() < 1e-6);
}

#[test]
fn a_turn_becomes_the_opposite_turn() {
    // Turn the walk's hips by a growing yaw: a left turn.
    let mut clip = synthetic::walk(60, 1.0, 0.0, 0.0, 0.5);
    for f in 0..clip.frame_count() {
        let r = &mut clip.rotations_mut(f)[0];
        *r = Quat::from_rotation_y(0.02 * f as f32) * *r;
    }
    let map = MirrorMap::for_clip(&clip, &[]).unwrap();
    let mirrored = mirror_clip(&clip, &map);
    let yaw = |c: &Clip, f: usize| {
        let forward = c.rotations(f)[0] * Vec3::Z;
        forward.x.atan2(forward.z)
    };
    let last = clip.frame_count() - 1;
    let turned = yaw(&clip, last) - yaw(&clip, 0);
    let mirror_turned = yaw(&mirrored, last) - yaw(&mirrored, 0);
    assert!(turned > 1.0);
    assert!(
        (turned + mirror_turned).abs() < 1e-4,
        "{turned} {mirror_turned}"
    );
}

/// The synthetic rig with the right leg's joint frames turned by a fixed
/// rotation each (as a rig whose right side is built from the left by a
/// half turn, like the Bandai files), and the walk re-expressed in them: the
/// same motion, but a rest pose that is not symmetric.
fn turned_frames(clip: &Clip) -> Clip {
    let s = clip.skeleton();
    let turn = [
        Quat::IDENTITY,
        Quat::IDENTITY,
        Quat::IDENTITY,
        Quat::from_rotation_z(std::f32::consts::PI),
        Quat::from_axis_angle(Vec3::new(1.0, 2.0, 0.5).normalize(), 2.0),
    ];
    let mut skeleton = (**s).clone();
    for k in 1..s.len() {
        let p = s.parents[k].unwrap();
        skeleton.offsets[k] = turn[p].conjugate() * s.offsets[k];
    }
    let skeleton = Arc::new(skeleton);
    let mut rotations = Vec::new();
    for f in 0..clip.frame_count() {
        let r = clip.rotations(f);
        for k in 0..s.len() {
            let parent = s.parents[k].map_or(Quat::IDENTITY, |p| turn[p]);
            rotations.push(parent.conjugate() * r[k] * turn[k]);
        }
    }
    Clip::new(
        skeleton,
        clip.frame_time(),
        clip.root_positions().to_vec(),
        rotations,
        None,
    )
    .unwrap()
}

#[test]
fn joint_frames_that_are_not_the_worlds_mirror_exactly() {
    let plain = synthetic::walk(60, 1.3, 0.4, 0.3, 0.6);
    let clip = turned_frames(&plain);
    // The world positions are the plain walk's.
    let (a, b) = (clip_world_positions(&plain), clip_world_positions(&clip));
    assert!(a.iter().zip(&b).all(|(x, y)| x.distance(*y) < 1e-5));
    // A rest-pose reflection alone does not fit this rig.
    let partners = pair_by_name(clip.skeleton());
    let rest = MirrorMap::new(
        clip.skeleton(),
        partners.clone(),
        &Reference::rest(clip.skeleton()),
    );
    let reference = reference_for(&clip, &partners).unwrap();
    assert_ne!(reference, Reference::rest(clip.skeleton()));
    let map = MirrorMap::new(clip.skeleton(), partners, &reference).unwrap();
    let mirrored = mirror_clip(&clip, &map);
    assert_reflected(&clip, &mirrored, &map, 1e-5);
    assert_same_clip(&mirror_clip(&mirrored, &map), &clip, 1e-5);
    // And it is the plain rig's mirror, re-expressed: the same positions.
    let plain_map = MirrorMap::for_clip(&plain, &[]).unwrap();
    let plain_mirror = clip_world_positions(&mirror_clip(&plain, &plain_map));
    let turned_mirror = clip_world_positions(&mirrored);
    assert!(
        plain_mirror
            .iter()
            .zip(&turned_mirror)
            .all(|(x, y)| x.distance(*y) < 1e-5)
    );
    // The rest map, where it loads, is a different (wrong) one.
    if let Ok(rest) = rest {
        assert_ne!(rest, map);
    }
}

#[test]
fn bones_that_are_not_mirror_images_are_reported() {
    let clip = synthetic::walk(10, 1.0, 0.0, 0.0, 0.5);
    let mut skeleton = (**clip.skeleton()).clone();
    skeleton.offsets[3] = Vec3::new(-0.1, -1.0, 0.0); // the right leg is 20 cm longer
    let e = MirrorMap::new(
        &skeleton,
        pair_by_name(&skeleton),
        &Reference::rest(&skeleton),
    )
    .unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, MirrorError::Mismatch(_)));
    eprintln!("{text}");
    assert!(text.contains("mirror pair lAnkle/rAnkle does not match: their offsets (0.1000 -0.8000 0.0000) from RootJoint and (-0.1000 -1.0000 0.0000) from RootJoint are not mirror images (0.2000 apart once mirrored)"), "{text}");
}

#[test]
fn pairs_whose_parents_are_not_partners_are_refused() {
    let clip = synthetic::walk(10, 1.0, 0.0, 0.0, 0.5);
    let s = clip.skeleton();
    // lToeJoint with rAnkle: parents lAnkle and RootJoint.
    let mut partners = pair_by_name(s);
    partners[2] = 3;
    partners[3] = 2;
    partners[1] = 1;
    partners[4] = 4;
    let e = MirrorMap::new(s, partners, &Reference::rest(s)).unwrap_err();
    assert!(matches!(e, MirrorError::Hierarchy { .. }), "{e}");
    let e = MirrorMap::new(s, vec![0, 1, 2, 3, 4], &Reference::rest(s)).unwrap_err();
    assert_eq!(e, MirrorError::NoPairs);
}

#[test]
fn animated_translations_mirror_too() {
    let clip = synthetic::walk(30, 1.0, 0.3, 0.0, 0.5);
    let n = clip.joint_count();
    let mut translations = Vec::new();
    for f in 0..clip.frame_count() {
        for k in 0..n {
            let wobble = Vec3::new(0.01, 0.02, -0.03) * (f as f32 * 0.2 + k as f32).sin();
            translations.push(if k == 0 {
                Vec3::ZERO
            } else {
                clip.skeleton().offsets[k] + wobble
            });
        }
    }
    let (s, dt, roots, rotations, _) = clip.into_parts();
    let clip = Clip::new(s, dt, roots, rotations, Some(translations)).unwrap();
    let map = MirrorMap::for_clip(&clip, &[]).unwrap();
    let mirrored = mirror_clip(&clip, &map);
    assert_reflected(&clip, &mirrored, &map, 1e-5);
    let twice = mirror_clip(&mirrored, &map);
    for f in 0..clip.frame_count() {
        let (a, b) = (
            clip.translations(f).unwrap(),
            twice.translations(f).unwrap(),
        );
        assert!(a.iter().zip(b).all(|(x, y)| x.abs_diff_eq(*y, 1e-6)));
    }
}

fn any_quat() -> impl Strategy<Value = Quat> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter("not zero", |(x, y, z, w)| {
            x * x + y * y + z * z + w * w > 0.01
        })
        .prop_map(|(x, y, z, w)| Quat::from_xyzw(x, y, z, w).normalize())
}

proptest! {
    /// Any poses, anywhere on the floor, on either rig: mirrored twice they
    /// are back, and mirrored once they are the reflection.
    #[test]
    fn any_clip_mirrors_back(
        rotations in proptest::collection::vec(any_quat(), 15),
        x in -50.0f64..50.0, z in -50.0f64..50.0,
        turned in any::<bool>(),
    ) {
        let mut clip = synthetic::walk(3, 1.0, 0.0, 0.0, 0.5);
        for f in 0..3 {
            clip.rotations_mut(f).copy_from_slice(&rotations[f * 5..(f + 1) * 5]);
            clip.root_positions_mut()[f] += DVec3::new(x, 0.0, z);
        }
        let clip = if turned { turned_frames(&clip) } else { clip };
        let map = MirrorMap::new(
            clip.skeleton(),
            pair_by_name(clip.skeleton()),
            &if turned { Reference::frame(&turned_frames(&synthetic::walk(3, 1.0, 0.0, 0.0, 0.5)), 0) } else { Reference::rest(clip.skeleton()) },
        ).unwrap();
        let once = mirror_clip(&clip, &map);
        assert_reflected(&clip, &once, &map, 1e-4);
        let twice = mirror_clip(&once, &map);
        for (a, b) in clip.all_rotations().iter().zip(twice.all_rotations()) {
            prop_assert!(a.abs_diff_eq(*b, 1e-5), "{} vs {}", a, b);
        }
        for (a, b) in clip.root_positions().iter().zip(twice.root_positions()) {
            prop_assert!(a.distance(*b) < 1e-5);
        }
    }
}
