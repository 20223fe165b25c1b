//! Motion-matching search benchmarks: one query on one thread against
//! databases of 10k, 100k and 1M frames: brute force, the box tree
//! (`Database::search`) and Holden's boxes over runs of frames (as he
//! has them, 64 and 16, and with 256 on top), each also seeded by the cost
//! of the frame being played (the margin check a controller makes).
//!
//! `cargo bench --no-default-features --bench motion_search -- --warm-up-time 1 --measurement-time 4`
//!
//! The databases stack the games105 walk, run, turns and idle (from
//! `CLIPGRAPH_MOCAP_DIR`, else the project's own `assets/*.bvh`), mirrored
//! and retimed to speeds from 0.75 to 1.3 so that no two copies are alike.
//! The queries keep a random database frame's pose and ask for a
//! trajectory predicted from a random stick, as a controller would.
//!
//! Times are the benchmark thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`),
//! not wall time: on a machine shared with other work, wall time counts
//! the time spent waiting to run. Caches are still shared, so a busy
//! machine still slows the searches that reach memory.

use clipgraph::editing::{resample, retime, trim};
use clipgraph::motion_db::{
    Database, DatabaseClip, DatabaseConfig, Halflives, Query, TrajectoryFeatures, TrajectoryGoal,
    TrajectoryState, Visits,
};
use clipgraph::root_frame::RootFrame;
use clipgraph::sampling::{Interp, Wrap};
use clipgraph::{Clip, Skeleton};
use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::{DVec3, Quat, Vec3};
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

const FPS: f64 = 60.0;

/// The clips to stack: games105's locomotion where the shared mocap is,
/// else the project's own clips.
fn base_clips() -> (Vec<Clip>, &'static str) {
    let games105 = clipgraph::testdata::mocap_dir().join("games105");
    if games105.join("motion_walking.bvh").exists() {
        return (clipgraph::testdata::games105_locomotion(FPS), "games105");
    }
    let assets = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets");
    let clips = ["idle", "walk", "run", "walk_turn_left", "walk_turn_right"]
        .iter()
        .map(|n| clipgraph::bvh::read_file(assets.join(format!("{n}.bvh"))).unwrap())
        .collect();
    (clips, "assets")
}

/// A simple mirror through the YZ plane: x negated on the root path and the
/// offsets, rotations reflected (`(x, y, z, w) → (x, −y, −z, w)`). The
/// joints keep their names, so "left" is on the right: a different motion,
/// which is all a benchmark needs.
fn mirror(clip: &Clip) -> Clip {
    let (skeleton, frame_time, roots, rotations, translations) = clip.clone().into_parts();
    let flip = |v: Vec3| Vec3::new(-v.x, v.y, v.z);
    let skeleton = Arc::new(Skeleton {
        offsets: skeleton.offsets.iter().map(|&o| flip(o)).collect(),
        ..(*skeleton).clone()
    });
    Clip::new(
        skeleton,
        frame_time,
        roots.iter().map(|r| DVec3::new(-r.x, r.y, r.z)).collect(),
        rotations
            .iter()
            .map(|q| Quat::from_xyzw(q.x, -q.y, -q.z, q.w))
            .collect(),
        translations.map(|t| t.into_iter().map(flip).collect()),
    )
    .unwrap()
}

/// `frames` frames of the base clips, mirrored every other copy and retimed
/// by a different speed each copy; the last clip trimmed to fit.
fn stacked(base: &[Clip], frames: usize) -> Vec<Clip> {
    let mut out: Vec<Clip> = Vec::new();
    let mut total = 0;
    for copy in 0usize.. {
        // Speeds spread by the golden ratio over 0.75..1.3, never 1 exactly.
        let speed = 0.75 + 0.55 * ((copy as f64 * 0.618_033_988_75 + 0.1) % 1.0);
        for clip in base {
            let retimed = resample(&retime(clip, speed).unwrap(), FPS, Interp::Slerp).unwrap();
            let clip = if copy.is_multiple_of(2) {
                retimed
            } else {
                mirror(&retimed)
            };
            let take = clip.frame_count().min(frames - total);
            total += take;
            out.push(if take < clip.frame_count() {
                trim(&clip, 0..take).unwrap()
            } else {
                clip
            });
            if total == frames {
                return out;
            }
        }
    }
    unreachable!("the loop returns once the frames are reached")
}

/// A small deterministic generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn signed(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40) as f32 / (1u64 << 23) as f32 - 1.0
    }
}

/// `count` controller-like queries: a random searchable frame's pose (also
/// the frame being played), and the trajectory a stick asks for from
/// there: the simulated root moving at that frame's hips velocity, asked to
/// stand, walk (1.2 m/s) or run (2.6 m/s), ±20%, in any direction, facing
/// where it goes.
fn queries(db: &Database, count: usize) -> Vec<(usize, Query)> {
    let mut rng = Rng(0xB0B);
    let ticks = db.config().trajectory_ticks;
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let frame = ((rng.signed() * 0.5 + 0.5) * (db.frames() - 1) as f32) as usize;
        if !db.is_searchable(frame) {
            continue;
        }
        let raw = |d: usize| db.row(frame)[d] / db.scales()[d] + db.means()[d];
        let state = TrajectoryState {
            velocity: Vec3::new(raw(12), 0.0, raw(14)),
            ..TrajectoryState::default()
        };
        let speed = [0.0, 1.2, 2.6][((rng.signed() * 0.5 + 0.5) * 2.999) as usize];
        let direction = std::f32::consts::PI * rng.signed();
        let goal = TrajectoryGoal {
            velocity: speed
                * (1.0 + 0.2 * rng.signed())
                * Vec3::new(direction.sin(), 0.0, direction.cos()),
            yaw: if speed > 0.0 { direction } else { 0.0 },
        };
        let points = state.predict(&goal, &Halflives::default(), &ticks, (1.0 / FPS) as f32);
        let trajectory = TrajectoryFeatures::relative_to(&RootFrame::IDENTITY, &points);
        out.push((frame, db.query_from_frame(frame, &trajectory)));
    }
    out
}

/// The mean boxes and frames a search visits, from scratch and from the
/// current frame's cost.
fn report_visits(db: &Database, queries: &[(usize, Query)]) {
    let (mut fresh, mut seeded) = (Visits::default(), Visits::default());
    for (current, query) in queries {
        let _ = db.search_runs_below(query, f32::INFINITY, &mut fresh);
        let _ = db.search_runs_below(query, db.cost(query, *current), &mut seeded);
    }
    let n = queries.len();
    for (name, v) in [("from scratch", fresh), ("from the current frame", seeded)] {
        eprintln!(
            "  runs {:?}, {name}: {} boxes tested, {} frames costed",
            db.index().sizes(),
            v.boxes / n,
            v.frames / n
        );
    }
}

fn search(c: &mut Criterion<ThreadTime>) {
    let (base, source) = base_clips();
    let mut group = c.benchmark_group(format!("motion_search_{source}"));
    for frames in [10_000usize, 100_000, 1_000_000] {
        let clips = stacked(&base, frames);
        let entries: Vec<DatabaseClip> = clips
            .iter()
            .map(|c| DatabaseClip::new(c, Wrap::Clamp))
            .collect();
        let mut db = Database::build(&entries, &DatabaseConfig::default()).unwrap();
        drop(entries);
        drop(clips);
        let queries = queries(&db, 512);
        eprintln!(
            "{frames} frames ({} searchable, {} clips)",
            db.searchable_count(),
            db.clip_count(),
        );
        group.throughput(Throughput::Elements(frames as u64));
        group.sample_size(if frames >= 1_000_000 { 10 } else { 30 });
        let mut k = 0;
        let count = queries.len();
        let mut next = move || {
            k = (k + 1) % count;
            k
        };
        group.bench_function(BenchmarkId::new("brute_force", frames), |b| {
            b.iter(|| db.search_brute(black_box(&queries[next()].1)));
        });
        let mut visits = Visits::default();
        for (_, query) in &queries {
            let _ = db.search_counting(query, f32::INFINITY, &mut visits);
        }
        eprintln!(
            "  tree of {} nodes: {} boxes tested, {} frames costed",
            db.tree().node_count(),
            visits.boxes / queries.len(),
            visits.frames / queries.len()
        );
        group.bench_function(BenchmarkId::new("tree", frames), |b| {
            b.iter(|| db.search(black_box(&queries[next()].1)));
        });
        group.bench_function(BenchmarkId::new("tree_from_current", frames), |b| {
            b.iter(|| {
                let (current, query) = &queries[next()];
                db.decide(black_box(query), *current, 0.0)
            });
        });
        for (name, sizes) in [
            ("runs_256_64_16", &[256, 64, 16][..]),
            ("runs_64_16", &[64, 16]),
        ] {
            db.set_box_sizes(sizes).unwrap();
            report_visits(&db, &queries);
            group.bench_function(BenchmarkId::new(name, frames), |b| {
                b.iter(|| {
                    let query = black_box(&queries[next()].1);
                    db.search_runs_below(query, f32::INFINITY, &mut Visits::default())
                });
            });
            let seeded = format!("{name}_from_current");
            group.bench_function(BenchmarkId::new(seeded, frames), |b| {
                b.iter(|| {
                    let (current, query) = &queries[next()];
                    let stay = db.cost(query, *current);
                    db.search_runs_below(black_box(query), stay, &mut Visits::default())
                });
            });
        }
    }
    group.finish();
}

/// The calling thread's CPU time so far.
fn thread_cpu_time() -> Duration {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid, writable timespec, and the clock id is one
    // Linux defines; clock_gettime writes only through the pointer.
    let status = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    assert_eq!(status, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    Duration::new(t.tv_sec as u64, t.tv_nsec as u32)
}

/// Criterion measuring the benchmark thread's CPU time.
struct ThreadTime;

impl Measurement for ThreadTime {
    type Intermediate = Duration;
    type Value = Duration;

    fn start(&self) -> Duration {
        thread_cpu_time()
    }

    fn end(&self, start: Duration) -> Duration {
        thread_cpu_time() - start
    }

    fn add(&self, a: &Duration, b: &Duration) -> Duration {
        *a + *b
    }

    fn zero(&self) -> Duration {
        Duration::ZERO
    }

    fn to_f64(&self, value: &Duration) -> f64 {
        value.as_nanos() as f64
    }

    fn formatter(&self) -> &dyn ValueFormatter {
        // Durations print as wall time's do.
        static WALL: WallTime = WallTime;
        WALL.formatter()
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(ThreadTime);
    targets = search
}
criterion_main!(benches);
