//! Sampling, features and keyframing on real clips, on one thread.
//!
//! Needs the shared motion capture (`CLIPGRAPH_MOCAP_DIR`, default
//! `../shared/mocap`); benchmarks whose clip is missing print a note and are
//! skipped.

use clipgraph::editing::{KeyframeSpec, keyframe, keyframe_error};
use clipgraph::features::{FeatureConfig, compute};
use clipgraph::sampling::{Interp, Wrap, sample};
use clipgraph::{Clip, Pose, bvh, testdata};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

/// A clip from the shared mocap folder, or `None` with a note on stderr.
fn load(relative: &str) -> Option<Clip> {
    let path = testdata::mocap_dir().join(relative);
    match bvh::read_file(&path) {
        Ok(clip) => Some(clip),
        Err(e) => {
            eprintln!("note: skipping benchmarks on {relative}: {e}");
            None
        }
    }
}

/// The 20-joint games105 walk and the 31-joint CMU 01_01.
fn clips() -> Vec<(&'static str, Clip)> {
    [
        ("games105_walk", "games105/motion_walking.bvh"),
        ("cmu_01_01", "cmu/01_01.bvh"),
    ]
    .into_iter()
    .filter_map(|(name, path)| load(path).map(|c| (name, c)))
    .collect()
}

fn sampling(c: &mut Criterion) {
    let mut group = c.benchmark_group("sample_pose");
    for (name, clip) in clips() {
        let joints = clip.joint_count();
        group.throughput(Throughput::Elements(joints as u64));
        let mut pose = Pose::identity(joints);
        // Times between frames, walking through the clip.
        let step = clip.frame_time() * 7.37;
        for interp in [Interp::Linear, Interp::Slerp, Interp::Cubic] {
            let id = BenchmarkId::new(format!("{interp:?}"), format!("{name}_{joints}j"));
            let mut t = 0.0;
            group.bench_function(id, |b| {
                b.iter(|| {
                    t += step;
                    if t > clip.duration() {
                        t -= clip.duration();
                    }
                    sample(&clip, black_box(t), interp, Wrap::Loop, &mut pose);
                    black_box(&pose);
                });
            });
        }
    }
    group.finish();
}

fn features(c: &mut Criterion) {
    let mut group = c.benchmark_group("features");
    group.sample_size(20);
    for (name, clip) in clips() {
        let config = FeatureConfig::default();
        group.bench_function(format!("{name}_{}f", clip.frame_count()), |b| {
            b.iter(|| black_box(compute(&clip, &config).unwrap()));
        });
    }
    group.finish();
}

fn keyframing(c: &mut Criterion) {
    let Some(clip) = load("cmu/01_01.bvh") else {
        return;
    };
    let path = testdata::mocap_dir().join("cmu/01_01.bvh");
    let spec = KeyframeSpec {
        step: 10,
        between: 9,
        interp: Interp::Slerp,
    };
    let mut group = c.benchmark_group("keyframe_cmu_01_01");
    group.sample_size(20);
    group.bench_function("keyframe", |b| {
        b.iter(|| black_box(keyframe(&clip, &spec).unwrap()))
    });
    group.bench_function("keyframe_and_error", |b| {
        b.iter(|| {
            let out = keyframe(&clip, &spec).unwrap();
            black_box(keyframe_error(&clip, &out, &spec))
        });
    });
    group.bench_function("read_keyframe_write", |b| {
        b.iter(|| {
            let clip = bvh::read_file(&path).unwrap();
            let out = keyframe(&clip, &spec).unwrap();
            black_box(bvh::write(&out, &bvh::WriteOptions::default()))
        });
    });
    group.finish();
}

criterion_group!(benches, sampling, features, keyframing);
criterion_main!(benches);
