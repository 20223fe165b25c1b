//! IK solve cost on the generator's humanoid, and the cost of generating a
//! clip. Run with `cargo bench --bench synth`.

use clipgraph::Pose;
use clipgraph::fk::ModelPose;
use clipgraph::ik::{CcdSolver, IkChain, TwoBone};
use clipgraph::synth::{ClipOptions, Gait, GaitParams, Joint, humanoid, synthesize};
use criterion::{Criterion, criterion_group, criterion_main};
use glam::{DVec3, Quat, Vec3};
use std::hint::black_box;

fn rest(skeleton: &clipgraph::Skeleton) -> Pose {
    let mut pose = Pose::identity(skeleton.len());
    pose.translations.copy_from_slice(&skeleton.offsets);
    pose.translations[0] = Vec3::ZERO;
    pose.root = DVec3::new(0.0, 0.93, 0.0);
    pose.rotations[Joint::LeftLeg.index()] = Quat::from_rotation_x(0.1);
    pose
}

fn ik(c: &mut Criterion) {
    let skeleton = humanoid();
    let mut model = ModelPose::new(skeleton.len());
    let leg = TwoBone::new(&skeleton, Joint::LeftFoot.index()).unwrap();
    let target = DVec3::new(0.1, 0.15, 0.3);
    let pole = DVec3::new(0.1, 0.5, 1.5);
    c.bench_function("two_bone_leg", |b| {
        b.iter(|| {
            let mut pose = rest(&skeleton);
            black_box(leg.solve(&skeleton, black_box(target), pole, &mut pose, &mut model))
        });
    });
    let arm = IkChain::new(&skeleton, Joint::Spine1.index(), Joint::LeftHand.index()).unwrap();
    let reach = DVec3::new(0.45, 1.35, 0.35);
    c.bench_function("ccd_spine_to_hand", |b| {
        b.iter(|| {
            let mut pose = rest(&skeleton);
            black_box(CcdSolver::default().solve(
                &skeleton,
                &arm,
                black_box(reach),
                &mut pose,
                &mut model,
            ))
        });
    });
}

fn generate(c: &mut Criterion) {
    let walk = GaitParams::new(Gait::Walk, None).unwrap();
    c.bench_function("synthesize_walk_2_cycles_60fps", |b| {
        let options = ClipOptions::straight(Gait::Walk);
        b.iter(|| synthesize(black_box(&walk), &options).unwrap());
    });
}

criterion_group!(benches, ik, generate);
criterion_main!(benches);
