//! BVH parse throughput and forward-kinematics cost, on one thread.
//!
//! Run with `cargo bench --bench bvh`. Needs the shared motion capture
//! (`CLIPGRAPH_MOCAP_DIR`, default `../shared/mocap`); without it the
//! benchmarks print a note and measure nothing.

use clipgraph::fk::{ModelPose, clip_positions, local_to_model};
use clipgraph::testdata::mocap_dir;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

const FILES: [&str; 3] = [
    "cmu/01_01.bvh",
    "cmu/131_02.bvh",
    "edinburgh/locomotion_walk_001_000.bvh",
];

fn parse(c: &mut Criterion) {
    let mut group = c.benchmark_group("bvh_parse");
    for name in FILES {
        let path = mocap_dir().join(name);
        let Ok(text) = std::fs::read_to_string(&path) else {
            eprintln!("skipping {name}: {} not found", path.display());
            continue;
        };
        group.throughput(Throughput::Bytes(text.len() as u64));
        group.bench_with_input(BenchmarkId::from_parameter(name), &text, |b, text| {
            b.iter(|| clipgraph::bvh::parse(black_box(text), name).unwrap());
        });
    }
    group.finish();
}

fn fk(c: &mut Criterion) {
    let path = mocap_dir().join(FILES[0]);
    let Ok(clip) = clipgraph::bvh::read_file(&path) else {
        eprintln!("skipping FK benchmarks: {} not found", path.display());
        return;
    };
    let joints = clip.joint_count() as u64;
    let mut group = c.benchmark_group("fk");
    let pose = clip.pose(clip.frame_count() / 2);
    let mut out = ModelPose::new(clip.joint_count());
    group.throughput(Throughput::Elements(joints));
    group.bench_function("single_pose_31_joints", |b| {
        b.iter(|| local_to_model(clip.skeleton(), black_box(&pose), &mut out));
    });
    group.throughput(Throughput::Elements(joints * clip.frame_count() as u64));
    group.bench_function("whole_clip_31_joints", |b| {
        b.iter(|| clip_positions(black_box(&clip)));
    });
    group.finish();
}

criterion_group!(benches, parse, fk);
criterion_main!(benches);
