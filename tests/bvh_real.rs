//! Real-data checks of the BVH reader, writer and forward kinematics against
//! every file in the shared motion-capture folder.

use clipgraph::bvh::{self, WriteOptions};
use clipgraph::fk::{ModelPose, clip_frame_to_model};
use clipgraph::rotation::RotationOrder;
use clipgraph::testdata::all_mocap_files;
use clipgraph::units::{extent, guess};
use glam::{DMat3, DVec3, Quat};

/// A BVH joint as read by the independent reference reader below.
struct RefJoint {
    parent: Option<usize>,
    offset: DVec3,
    channels: Vec<String>,
}

/// A deliberately naive reader, written straight from the BVH definition:
/// whitespace tokens, recursion on braces, f64 everywhere.
fn reference_read(text: &str) -> (Vec<RefJoint>, Vec<DVec3>, Vec<Vec<f64>>) {
    let tokens: Vec<&str> = text.split_whitespace().collect();
    let mut joints = Vec::new();
    let mut sites = Vec::new();
    let mut stack: Vec<usize> = Vec::new();
    let mut i = 0;
    let mut in_site = false;
    let num = |s: &str| s.parse::<f64>().unwrap();
    while tokens[i] != "MOTION" {
        match tokens[i] {
            "ROOT" | "JOINT" => {
                joints.push(RefJoint {
                    parent: stack.last().copied(),
                    offset: DVec3::ZERO,
                    channels: Vec::new(),
                });
                i += 2;
            }
            "End" => {
                in_site = true;
                i += 2;
            }
            "{" => {
                if !in_site {
                    stack.push(joints.len() - 1);
                }
                i += 1;
            }
            "}" => {
                if in_site {
                    in_site = false;
                } else {
                    stack.pop();
                }
                i += 1;
            }
            "OFFSET" => {
                let v = DVec3::new(num(tokens[i + 1]), num(tokens[i + 2]), num(tokens[i + 3]));
                if in_site {
                    sites.push(v);
                } else {
                    joints.last_mut().unwrap().offset = v;
                }
                i += 4;
            }
            "CHANNELS" => {
                let n: usize = tokens[i + 1].parse().unwrap();
                joints.last_mut().unwrap().channels = tokens[i + 2..i + 2 + n]
                    .iter()
                    .map(|s| s.to_string())
                    .collect();
                i += 2 + n;
            }
            _ => i += 1,
        }
    }
    // MOTION Frames: N Frame Time: t
    let frames: usize = tokens[i + 2].parse().unwrap();
    let values: Vec<f64> = tokens[i + 6..].iter().map(|s| num(s)).collect();
    let per_frame = values.len() / frames;
    let rows = values.chunks(per_frame).map(<[f64]>::to_vec).collect();
    (joints, sites, rows)
}

/// World joint positions for one frame, by Euler matrices in f64.
fn reference_fk(joints: &[RefJoint], row: &[f64]) -> Vec<DVec3> {
    let mut rotations: Vec<DMat3> = Vec::with_capacity(joints.len());
    let mut positions: Vec<DVec3> = Vec::with_capacity(joints.len());
    let mut k = 0;
    for joint in joints {
        let mut local = DMat3::IDENTITY;
        let mut translation = joint.offset;
        for name in &joint.channels {
            let v = row[k];
            k += 1;
            match name.as_str() {
                "Xposition" => translation.x = v,
                "Yposition" => translation.y = v,
                "Zposition" => translation.z = v,
                "Xrotation" => local *= DMat3::from_rotation_x(v.to_radians()),
                "Yrotation" => local *= DMat3::from_rotation_y(v.to_radians()),
                "Zrotation" => local *= DMat3::from_rotation_z(v.to_radians()),
                other => panic!("unknown channel {other}"),
            }
        }
        match joint.parent {
            None => {
                rotations.push(local);
                positions.push(translation);
            }
            Some(p) => {
                rotations.push(rotations[p] * local);
                positions.push(positions[p] + rotations[p] * translation);
            }
        }
    }
    positions
}

fn body_height(clip: &clipgraph::Clip) -> f64 {
    guess(clip).height.max(
        extent(&clipgraph::fk::rest_pose(clip.skeleton()), clip.skeleton())
            .into_iter()
            .fold(0.0, f64::max),
    )
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn fk_matches_an_independent_f64_reference_on_every_file() {
    for path in all_mocap_files() {
        let text = std::fs::read_to_string(&path).unwrap();
        let clip = bvh::parse(&text, &path.display().to_string()).unwrap();
        let (joints, _, rows) = reference_read(&text);
        assert_eq!(rows.len(), clip.frame_count(), "{}", path.display());
        assert_eq!(joints.len(), clip.joint_count());
        let tolerance = 1e-4 * body_height(&clip);
        let mut pose = ModelPose::new(clip.joint_count());
        let mut worst = 0.0f64;
        for (frame, row) in rows.iter().enumerate() {
            clip_frame_to_model(&clip, frame, &mut pose);
            for (j, expected) in reference_fk(&joints, row).iter().enumerate() {
                worst = worst.max((pose.world_position(j) - *expected).length());
            }
        }
        assert!(
            worst <= tolerance,
            "{}: worst FK error {worst} > {tolerance}",
            path.display()
        );
    }
}

fn rotation_angle(a: Quat, b: Quat) -> f64 {
    let d = (a.as_dquat() * b.as_dquat().inverse()).normalize();
    2.0 * d.xyz().length().atan2(d.w.abs())
}

fn assert_round_trip(path: &std::path::Path, options: &WriteOptions) {
    let clip = bvh::read_file(path).unwrap();
    let written = bvh::write(&clip, options);
    let again = bvh::parse(&written, "written").unwrap();
    let name = path.display();
    assert_eq!(again.frame_count(), clip.frame_count(), "{name}");
    assert_eq!(
        again.frame_time().to_bits(),
        clip.frame_time().to_bits(),
        "{name}"
    );
    assert_eq!(again.skeleton().names, clip.skeleton().names, "{name}");
    let height = body_height(&clip);
    for f in 0..clip.frame_count() {
        assert!((again.root_position(f) - clip.root_position(f)).length() <= 1e-6 * height);
        for j in 0..clip.joint_count() {
            let angle = rotation_angle(clip.rotations(f)[j], again.rotations(f)[j]);
            assert!(angle <= 1e-5, "{name} frame {f} joint {j}: {angle} rad");
            let d = clip.local_translation(f, j) - again.local_translation(f, j);
            assert!(
                f64::from(d.length()) <= 1e-6 * height,
                "{name} frame {f} joint {j}"
            );
        }
    }
    for (a, b) in clip
        .skeleton()
        .channels
        .iter()
        .zip(&again.skeleton().channels)
    {
        let expected = options.order.or(a.rotation_order());
        assert_eq!(b.rotation_order(), expected, "{name}");
    }
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn read_write_read_round_trips_every_file() {
    for path in all_mocap_files() {
        assert_round_trip(&path, &WriteOptions::default());
    }
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn round_trip_with_another_rotation_order() {
    for path in all_mocap_files() {
        let options = WriteOptions {
            order: Some(RotationOrder::ZXY),
            ..WriteOptions::default()
        };
        assert_round_trip(&path, &options);
    }
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn unit_and_axis_guesses_match_the_sources() {
    use clipgraph::units::Unit;
    let expected = [
        ("bandai", Unit::Centimetres),
        ("cmu", Unit::Cmu),
        ("edinburgh", Unit::Cmu),
        ("games105", Unit::Metres),
    ];
    for path in all_mocap_files() {
        let clip = bvh::read_file(&path).unwrap();
        let g = guess(&clip);
        let group = path
            .parent()
            .unwrap()
            .file_name()
            .unwrap()
            .to_str()
            .unwrap();
        let unit = expected.iter().find(|(g, _)| *g == group).map(|(_, u)| *u);
        assert_eq!(g.unit, unit, "{}", path.display());
        assert_eq!(g.up, clipgraph::rotation::Axis::Y, "{}", path.display());
    }
}
