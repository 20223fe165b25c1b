//! Inverse kinematics on small chains: CCD and the two-bone solver, with
//! reachable and unreachable targets and the degenerate cases.

use clipgraph::fk::{ModelPose, local_to_model};
use clipgraph::ik::{CcdSolver, IkChain, JointLimit, TwoBone};
use clipgraph::skeleton::{ChannelLayout, Skeleton};
use clipgraph::{Pose, rotation::RotationOrder};
use glam::{DVec3, Quat, Vec3};
use proptest::prelude::*;

/// A single chain: joint 0 at the origin, then one joint per offset.
fn chain_skeleton(offsets: &[Vec3]) -> Skeleton {
    let n = offsets.len() + 1;
    let mut all = vec![Vec3::ZERO];
    all.extend_from_slice(offsets);
    Skeleton {
        names: (0..n).map(|j| format!("j{j}")).collect(),
        parents: (0..n).map(|j| j.checked_sub(1)).collect(),
        offsets: all,
        end_sites: Vec::new(),
        channels: (0..n)
            .map(|j| ChannelLayout::standard(j == 0, RotationOrder::ZXY))
            .collect(),
    }
}

fn rest(skeleton: &Skeleton, root: DVec3) -> Pose {
    let mut pose = Pose::identity(skeleton.len());
    pose.translations.copy_from_slice(&skeleton.offsets);
    pose.translations[0] = Vec3::ZERO;
    pose.root = root;
    pose
}

fn world(model: &ModelPose, joint: usize) -> DVec3 {
    model.world_position(joint)
}

fn all_finite(pose: &Pose) -> bool {
    pose.rotations.iter().all(|q| q.is_finite())
}

fn euler(angles: &[f32]) -> Quat {
    Quat::from_euler(glam::EulerRot::ZXY, angles[0], angles[1], angles[2])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// A target made by posing the chain is reached within 1e-4 of its length.
    #[test]
    fn ccd_reaches_reachable_targets(
        lengths in prop::collection::vec(0.1f32..0.6, 3..6),
        goal in prop::collection::vec(-1.2f32..1.2, 18),
        start in prop::collection::vec(-0.6f32..0.6, 18),
    ) {
        let offsets: Vec<Vec3> = lengths.iter().map(|&l| Vec3::new(0.0, l, 0.0)).collect();
        let skeleton = chain_skeleton(&offsets);
        let n = skeleton.len();
        let root = DVec3::new(3.0, 1.0, -2.0);
        let mut posed = rest(&skeleton, root);
        for j in 0..n - 1 {
            posed.rotations[j] = euler(&goal[3 * j..3 * j + 3]);
        }
        let mut model = ModelPose::new(n);
        local_to_model(&skeleton, &posed, &mut model);
        let target = world(&model, n - 1);

        let mut pose = rest(&skeleton, root);
        for j in 0..n - 1 {
            pose.rotations[j] = euler(&start[3 * j..3 * j + 3]);
        }
        let chain = IkChain::new(&skeleton, 0, n - 1).unwrap();
        let length = chain.length(&pose);
        // CCD turns one joint at a time, so a chain started straight creeps
        // towards a target at its full reach (the saved regression case
        // stops at 2e-3 of its length after 1,000 passes): the property is
        // stated short of full extension.
        let reach = (target - root).length() as f32 / length;
        prop_assume!(reach < 0.99);
        let report = CcdSolver::default()
            .solve(&skeleton, &chain, target, &mut pose, &mut model);
        prop_assert!(all_finite(&pose));
        prop_assert!(report.error <= 1e-4 * length, "error {} of {length}", report.error);
        prop_assert!((world(&model, n - 1) - target).length() as f32 <= 1e-4 * length);
    }

    /// Two-bone: any target within reach is reached, the middle joint lies in
    /// the plane of base, target and pole, on the pole's side.
    #[test]
    fn two_bone_reaches_and_bends_towards_pole(
        l1 in 0.2f32..0.6, l2 in 0.2f32..0.6,
        dir in prop::collection::vec(-1.0f32..1.0, 3),
        frac in 0.05f32..0.999,
        pole in prop::collection::vec(-1.0f32..1.0, 3),
        start in prop::collection::vec(-0.5f32..0.5, 6),
    ) {
        let skeleton = chain_skeleton(&[Vec3::new(0.0, -l1, 0.0), Vec3::new(0.0, -l2, 0.0)]);
        let dir = Vec3::from_slice(&dir);
        prop_assume!(dir.length() > 0.1);
        let min = (l1 - l2).abs();
        let d = min + frac * (l1 + l2 - min);
        let target = (dir.normalize() * d).as_dvec3();
        let pole = Vec3::from_slice(&pole).as_dvec3() * 2.0;
        let along = pole.normalize_or_zero().dot(target.normalize());
        prop_assume!(pole.length() > 0.2 && along.abs() < 0.95);

        let mut pose = rest(&skeleton, DVec3::ZERO);
        pose.rotations[0] = euler(&start[0..3]);
        pose.rotations[1] = euler(&start[3..6]);
        let mut model = ModelPose::new(3);
        let solver = TwoBone::new(&skeleton, 2).unwrap();
        let report = solver.solve(&skeleton, target, pole, &mut pose, &mut model);
        prop_assert!(all_finite(&pose));
        prop_assert!(report.reachable);
        prop_assert!(report.error <= 1e-4 * (l1 + l2), "error {}", report.error);
        let knee = model.positions[1].as_dvec3();
        let normal = target.cross(pole).normalize();
        prop_assert!(knee.dot(normal).abs() < 1e-4, "knee leaves the pole plane");
        let perp = |v: DVec3| v - target.normalize() * v.dot(target.normalize());
        prop_assert!(perp(knee).dot(perp(pole)) >= -1e-6, "knee bends away from the pole");
    }
}

#[test]
fn ccd_stretches_straight_towards_unreachable_target() {
    let skeleton = chain_skeleton(&[Vec3::Y * 0.4, Vec3::Y * 0.3, Vec3::Y * 0.2]);
    let mut pose = rest(&skeleton, DVec3::ZERO);
    pose.rotations[1] = Quat::from_rotation_z(0.8);
    pose.rotations[2] = Quat::from_rotation_x(-0.6);
    let target = DVec3::new(2.0, 1.0, 1.5);
    let chain = IkChain::new(&skeleton, 0, 3).unwrap();
    let mut model = ModelPose::new(4);
    let report = CcdSolver::default().solve(&skeleton, &chain, target, &mut pose, &mut model);
    assert!(all_finite(&pose));
    assert!(!report.converged);
    let dir = target.normalize().as_vec3();
    for j in 1..4 {
        let p = model.positions[j];
        assert!(
            p.normalize().dot(dir) > 1.0 - 1e-5,
            "joint {j} is off the line"
        );
    }
    let expected = target.length() as f32 - 0.9;
    assert!((report.error - expected).abs() < 1e-4);
}

#[test]
fn two_bone_stretches_straight_towards_unreachable_target() {
    let skeleton = chain_skeleton(&[Vec3::NEG_Y * 0.45, Vec3::NEG_Y * 0.4]);
    let mut pose = rest(&skeleton, DVec3::new(0.0, 1.0, 0.0));
    pose.rotations[1] = Quat::from_rotation_x(0.5);
    let target = DVec3::new(0.3, -1.0, 0.6);
    let mut model = ModelPose::new(3);
    let report = TwoBone::new(&skeleton, 2).unwrap().solve(
        &skeleton,
        target,
        DVec3::new(0.0, 1.0, 5.0),
        &mut pose,
        &mut model,
    );
    assert!(all_finite(&pose) && !report.reachable);
    let dir = (target - pose.root).normalize().as_vec3();
    assert!(model.positions[1].normalize().dot(dir) > 1.0 - 1e-5);
    assert!((model.positions[2].length() - 0.85).abs() < 1e-5);
    assert!(model.positions[2].normalize().dot(dir) > 1.0 - 1e-5);
}

#[test]
fn target_at_the_base_gives_no_nan() {
    let skeleton = chain_skeleton(&[Vec3::Y * 0.4, Vec3::Y * 0.3]);
    let chain = IkChain::new(&skeleton, 0, 2).unwrap();
    let mut model = ModelPose::new(3);
    let mut pose = rest(&skeleton, DVec3::new(1.0, 2.0, 3.0));
    pose.rotations[1] = Quat::from_rotation_x(0.3);
    let report = CcdSolver::default().solve(&skeleton, &chain, pose.root, &mut pose, &mut model);
    assert!(all_finite(&pose) && report.error.is_finite());
    // The closest a 0.4 + 0.3 chain can fold to its base is 0.1.
    assert!(report.error < 0.1 + 1e-3, "error {}", report.error);

    let mut pose = rest(&skeleton, DVec3::new(1.0, 2.0, 3.0));
    let target = pose.root;
    let report = TwoBone::new(&skeleton, 2).unwrap().solve(
        &skeleton,
        target,
        pose.root + DVec3::Z,
        &mut pose,
        &mut model,
    );
    assert!(all_finite(&pose));
    assert!((report.error - 0.1).abs() < 1e-5, "error {}", report.error);
}

#[test]
fn straight_chain_bends_to_a_target_off_its_line() {
    let skeleton = chain_skeleton(&[Vec3::Y * 0.5, Vec3::Y * 0.5, Vec3::Y * 0.5]);
    let chain = IkChain::new(&skeleton, 0, 3).unwrap();
    let mut model = ModelPose::new(4);
    let mut pose = rest(&skeleton, DVec3::ZERO);
    let target = DVec3::new(0.5, 1.0, 0.2);
    let report = CcdSolver::default().solve(&skeleton, &chain, target, &mut pose, &mut model);
    assert!(report.converged && report.error <= 1.5e-4);

    // A straight two-bone limb and a target on its own line: the pole decides.
    let skeleton = chain_skeleton(&[Vec3::NEG_Y * 0.45, Vec3::NEG_Y * 0.45]);
    let mut pose = rest(&skeleton, DVec3::ZERO);
    let mut model = ModelPose::new(3);
    let target = DVec3::new(0.0, -0.7, 0.0);
    let report = TwoBone::new(&skeleton, 2).unwrap().solve(
        &skeleton,
        target,
        DVec3::new(0.0, -0.4, 1.0),
        &mut pose,
        &mut model,
    );
    assert!(all_finite(&pose) && report.error < 1e-5);
    assert!(
        model.positions[1].z > 0.1,
        "knee must bend towards the pole"
    );
}

#[test]
fn straight_chain_with_target_on_its_line_stays_finite() {
    // Every CCD step has parallel vectors: all are skipped, nothing moves.
    let skeleton = chain_skeleton(&[Vec3::Y * 0.5, Vec3::Y * 0.5]);
    let chain = IkChain::new(&skeleton, 0, 2).unwrap();
    let mut model = ModelPose::new(3);
    let mut pose = rest(&skeleton, DVec3::ZERO);
    let report = CcdSolver::default().solve(
        &skeleton,
        &chain,
        DVec3::new(0.0, 0.6, 0.0),
        &mut pose,
        &mut model,
    );
    assert!(all_finite(&pose));
    assert_eq!(report.iterations, 1);
    assert!((report.error - 0.4).abs() < 1e-5);
}

#[test]
fn zero_length_bone_is_harmless() {
    let skeleton = chain_skeleton(&[Vec3::Y * 0.4, Vec3::ZERO, Vec3::Y * 0.3]);
    let chain = IkChain::new(&skeleton, 0, 3).unwrap();
    let mut model = ModelPose::new(4);
    let mut pose = rest(&skeleton, DVec3::ZERO);
    pose.rotations[1] = Quat::from_rotation_x(0.4);
    let target = DVec3::new(0.2, 0.3, 0.4);
    let report = CcdSolver::default().solve(&skeleton, &chain, target, &mut pose, &mut model);
    assert!(all_finite(&pose));
    assert!(report.converged && report.error <= 1e-4 * 0.7);

    for lengths in [[0.0, 0.4], [0.4, 0.0]] {
        let skeleton = chain_skeleton(&[Vec3::NEG_Y * lengths[0], Vec3::NEG_Y * lengths[1]]);
        let mut pose = rest(&skeleton, DVec3::ZERO);
        let mut model = ModelPose::new(3);
        let target = DVec3::new(0.3, -0.2, 0.1);
        let report = TwoBone::new(&skeleton, 2).unwrap().solve(
            &skeleton,
            target,
            DVec3::Z,
            &mut pose,
            &mut model,
        );
        assert!(all_finite(&pose));
        let expected = (target.length() as f32 - 0.4).abs();
        assert!(
            (report.error - expected).abs() < 1e-5,
            "{lengths:?}: {}",
            report.error
        );
        let dir = target.normalize().as_vec3();
        assert!(model.positions[2].normalize().dot(dir) > 1.0 - 1e-5);
    }
}

#[test]
fn hinge_limited_knee_bends_one_way_only() {
    // A leg hanging down from joint 0; the knee (joint 1) may only flex
    // about +X, between 0 and 150 degrees.
    let skeleton = chain_skeleton(&[Vec3::NEG_Y * 0.45, Vec3::NEG_Y * 0.45]);
    let knee = JointLimit::Hinge {
        axis: Vec3::X,
        min: 0.0,
        max: 150f32.to_radians(),
    };
    let chain = IkChain::new(&skeleton, 0, 2).unwrap().with_limit(1, knee);
    let mut model = ModelPose::new(3);
    // A target in the sagittal plane, pulled up: reachable with knee flexion.
    let mut pose = rest(&skeleton, DVec3::ZERO);
    pose.rotations[1] = Quat::from_rotation_x(0.1);
    let target = DVec3::new(0.0, -0.6, -0.2);
    let report = CcdSolver::default().solve(&skeleton, &chain, target, &mut pose, &mut model);
    assert!(report.converged, "error {}", report.error);
    let angle = clipgraph::ik::twist_angle(pose.rotations[1], Vec3::X);
    assert!(pose.rotations[1].abs_diff_eq(Quat::from_rotation_x(angle), 1e-5));
    assert!(angle >= 0.0);
    // The same solve with the knee pushed the wrong way never hyperextends.
    let mut pose = rest(&skeleton, DVec3::ZERO);
    pose.rotations[1] = Quat::from_rotation_x(-0.3);
    CcdSolver::default().solve(&skeleton, &chain, target, &mut pose, &mut model);
    assert!(clipgraph::ik::twist_angle(pose.rotations[1], Vec3::X) >= -1e-6);
}

#[test]
fn chain_rejects_joints_that_are_not_ancestors() {
    let skeleton = chain_skeleton(&[Vec3::Y, Vec3::Y]);
    assert!(IkChain::new(&skeleton, 2, 0).is_err());
    assert!(IkChain::new(&skeleton, 0, 9).is_err());
    assert!(IkChain::new(&skeleton, 1, 1).is_err());
    assert!(TwoBone::new(&skeleton, 1).is_err());
}

#[test]
fn ccd_stops_at_its_iteration_limit_and_its_tolerance() {
    let skeleton = chain_skeleton(&[Vec3::Y * 0.3, Vec3::Y * 0.3, Vec3::Y * 0.3, Vec3::Y * 0.3]);
    let chain = IkChain::new(&skeleton, 0, 4).unwrap();
    let mut model = ModelPose::new(5);
    // Folding back towards the base takes CCD many passes.
    let target = DVec3::new(0.05, 0.1, 0.02);
    let mut pose = rest(&skeleton, DVec3::ZERO);
    pose.rotations[1] = Quat::from_rotation_z(0.2);
    let limited = CcdSolver {
        max_iterations: 2,
        tolerance: 1e-6,
    };
    let report = limited.solve(&skeleton, &chain, target, &mut pose, &mut model);
    assert_eq!(report.iterations, 2);
    assert!(!report.converged);
    let loose = CcdSolver {
        max_iterations: 1000,
        tolerance: 0.05,
    };
    let mut pose = rest(&skeleton, DVec3::ZERO);
    pose.rotations[1] = Quat::from_rotation_z(0.2);
    let report = loose.solve(&skeleton, &chain, target, &mut pose, &mut model);
    assert!(report.converged && report.error <= 0.05 * 1.2);
    let strict = CcdSolver::default().solve(&skeleton, &chain, target, &mut pose, &mut model);
    assert!(strict.iterations > 0 && strict.error <= 1e-4 * 1.2);
}
