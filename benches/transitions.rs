//! Transition benchmarks: similarity-matrix cells per second for 20- and
//! 31-joint clips on one thread and on all threads, and one inertialization
//! update of a whole pose.
//!
//! `cargo bench --bench transitions -- --warm-up-time 1 --measurement-time 3`

use clipgraph::blend::{InertializeConfig, Inertializer, MotionState};
use clipgraph::matching::{JointSelection, MatchConfig, MatchFeatures};
use clipgraph::similarity::SimilarityMatrix;
use clipgraph::{Clip, Pose, Skeleton};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::{DVec3, Quat, Vec3};
use std::hint::black_box;
use std::sync::Arc;

/// A chain-and-branches rig of `joints` joints whose every joint swings, so
/// features vary from frame to frame.
fn clip(joints: usize, frames: usize, phase: f32) -> Clip {
    let skeleton = Arc::new(Skeleton {
        names: (0..joints).map(|j| format!("j{j}")).collect(),
        parents: (0..joints).map(|j| (j > 0).then(|| (j - 1) / 2)).collect(),
        offsets: (0..joints)
            .map(|j| Vec3::new(0.05 * (j % 3) as f32, -0.1, 0.02 * (j % 5) as f32))
            .collect(),
        end_sites: vec![],
        channels: vec![Default::default(); joints],
    });
    let mut rotations = Vec::with_capacity(frames * joints);
    let mut roots = Vec::with_capacity(frames);
    for f in 0..frames {
        let t = f as f32 / 60.0;
        roots.push(DVec3::new(0.0, 0.9, 1.2 * f64::from(t)));
        for j in 0..joints {
            let w = 6.0 * t + phase + j as f32;
            rotations.push(Quat::from_euler(
                glam::EulerRot::XYZ,
                0.4 * w.sin(),
                0.2 * w.cos(),
                0.1 * (2.0 * w).sin(),
            ));
        }
    }
    Clip::new(skeleton, 1.0 / 60.0, roots, rotations, None).unwrap()
}

fn all_positions() -> MatchConfig {
    MatchConfig {
        joints: JointSelection::All,
        ..MatchConfig::joint_positions()
    }
}

fn matrix(c: &mut Criterion) {
    let frames = 1000;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut group = c.benchmark_group("similarity_matrix");
    group.throughput(Throughput::Elements((frames * frames) as u64));
    group.sample_size(10);
    for joints in [20, 31] {
        let a = clip(joints, frames, 0.0);
        let b = clip(joints, frames, 1.3);
        for (name, config) in [
            ("positions", all_positions()),
            (
                "features",
                MatchConfig {
                    joints: JointSelection::All,
                    ..MatchConfig::default()
                },
            ),
            (
                "point-cloud10",
                MatchConfig {
                    joints: JointSelection::All,
                    ..MatchConfig::point_cloud(10)
                },
            ),
        ] {
            let feats = MatchFeatures::build(&[&a, &b], &config).unwrap();
            for t in [1, threads] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .unwrap();
                let id = BenchmarkId::new(
                    format!("{joints}j/{name}/dims{}", feats[0].stride()),
                    format!("{t}t"),
                );
                group.bench_function(id, |bench| {
                    bench.iter(|| {
                        pool.install(|| {
                            SimilarityMatrix::compute(&feats[0], 0..frames, &feats[1], 0..frames)
                                .unwrap()
                        })
                    })
                });
            }
        }
    }
    group.finish();
}

/// The yardstick: a 2,000 × 2,000 matrix at 31 joints, positions,
/// on every thread.
fn matrix_2000(c: &mut Criterion) {
    let frames = 2000;
    let mut group = c.benchmark_group("similarity_matrix_2000x2000");
    group.throughput(Throughput::Elements((frames * frames) as u64));
    group.sample_size(10);
    let (a, b) = (clip(31, frames, 0.0), clip(31, frames, 1.3));
    let feats = MatchFeatures::build(&[&a, &b], &all_positions()).unwrap();
    group.bench_function("31j/positions/all_threads", |bench| {
        bench
            .iter(|| SimilarityMatrix::compute(&feats[0], 0..frames, &feats[1], 0..frames).unwrap())
    });
    group.finish();
}

fn inertialize(c: &mut Criterion) {
    let mut group = c.benchmark_group("inertialize_update");
    for joints in [20, 31] {
        let a = clip(joints, 10, 0.0);
        let b = clip(joints, 10, 2.0);
        let (src, dst) = (MotionState::from_clip(&a, 5), MotionState::from_clip(&b, 5));
        for (name, config) in [
            ("spring", InertializeConfig::spring(0.1)),
            ("quintic", InertializeConfig::quintic(0.3, false)),
        ] {
            let mut inert = Inertializer::new(joints, config).unwrap();
            let mut out = Pose::identity(joints);
            group.bench_function(format!("{joints}j/{name}"), |bench| {
                inert.start(&src, &dst);
                bench.iter(|| {
                    // Stay inside the transition: restart when it ends.
                    if !inert.update(black_box(1e-5), &dst.pose, &mut out) {
                        inert.start(&src, &dst);
                    }
                    black_box(&out);
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, matrix, matrix_2000, inertialize);
criterion_main!(benches);
