//! The motion-matching database and search: both accelerated searches (the
//! box tree and Holden's runs of frames) are the brute force bit for bit, features read right on the project's own gaits,
//! the margin decides as documented, and on games105 a frame's own
//! features find it.
//!
//! The 100,000-query exactness test searches brute force 100,000 times, so
//! it runs in release builds only:
//! `cargo test --release --no-default-features --test motion_db`.

use clipgraph::Clip;
use clipgraph::alignment::{clip_root_frame, model_root_frame};
use clipgraph::fk::{ModelPose, clip_frame_to_model};
use clipgraph::motion_db::{
    DIMS, Database, DatabaseClip, DatabaseConfig, Decision, Halflives, PoseFeatures, Query, STRIDE,
    TrajectoryFeatures, TrajectoryGoal, TrajectoryPoint, TrajectoryState, Visits,
};
use clipgraph::sampling::{Wrap, cycle_displacement, frame_ref};
use clipgraph::synth::{ClipOptions, Gait, GaitParams, synthesize};
use glam::{DVec3, Vec2, Vec3};
use std::f64::consts::PI;

/// A small deterministic generator (xorshift64*), for the queries.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [−1, 1).
    fn signed(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 23) as f32 - 1.0
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// One synthetic gait clip: `cycles` cycles at `speed`, turning `turn`
/// radians over the clip.
fn gait(gait: Gait, speed: Option<f64>, cycles: usize, turn: f64) -> Clip {
    let params = GaitParams::new(gait, speed).unwrap();
    let options = ClipOptions {
        cycles,
        turn,
        ..ClipOptions::straight(gait)
    };
    synthesize(&params, &options).unwrap()
}

/// A locomotion set of the project's own gaits: idle, walks and runs at
/// several speeds, straight and turning either way by half a radian a
/// cycle.
fn synth_clips(speeds: &[f64], cycles: usize) -> Vec<Clip> {
    let mut clips = vec![gait(Gait::Idle, None, 1, 0.0)];
    for &speed in speeds {
        let kind = if speed < 2.25 { Gait::Walk } else { Gait::Run };
        for turn in [0.0, 0.5, -0.5] {
            clips.push(gait(kind, Some(speed), cycles, turn * cycles as f64));
        }
    }
    clips
}

fn build(clips: &[Clip], wrap: Wrap) -> Database {
    let entries: Vec<DatabaseClip> = clips.iter().map(|c| DatabaseClip::new(c, wrap)).collect();
    Database::build(&entries, &DatabaseConfig::default()).unwrap()
}

/// A random query of one of four kinds: a database row (exact, or with
/// noise from 1% to 100% of a feature's spread), a database pose with a
/// trajectory predicted from a random stick, or uniform noise.
fn random_query(db: &Database, rng: &mut Rng) -> Query {
    let frame = rng.below(db.frames());
    match rng.below(4) {
        0 => Query::from_normalised(*db.row(frame)),
        1 => {
            let mut row = *db.row(frame);
            let scale = [0.01, 0.1, 1.0][rng.below(3)];
            for v in row.iter_mut().take(DIMS) {
                *v += scale * rng.signed();
            }
            Query::from_normalised(row)
        }
        2 => {
            let state = TrajectoryState {
                velocity: Vec3::new(rng.signed(), 0.0, 2.0 * rng.signed()),
                yaw: 3.0 * rng.signed(),
                ..TrajectoryState::default()
            };
            let goal = TrajectoryGoal {
                velocity: Vec3::new(3.0 * rng.signed(), 0.0, 3.0 * rng.signed()),
                yaw: 3.0 * rng.signed(),
            };
            let ticks = db.config().trajectory_ticks;
            let points = state.predict(&goal, &Halflives::default(), &ticks, 1.0 / 60.0);
            let frame_now = clipgraph::root_frame::RootFrame {
                origin: DVec3::ZERO,
                yaw: state.yaw,
            };
            db.query_from_frame(frame, &TrajectoryFeatures::relative_to(&frame_now, &points))
        }
        _ => {
            let mut row = [0.0; STRIDE];
            for v in row.iter_mut().take(DIMS) {
                *v = 3.0 * rng.signed();
            }
            Query::from_normalised(row)
        }
    }
}

/// Searches `count` random queries both ways and compares frame and cost
/// bits; returns how many had their answer tied with a later frame.
fn compare_searches(db: &Database, count: usize, seed: u64) -> usize {
    let mut rng = Rng(seed);
    let mut ties = 0;
    for q in 0..count {
        let query = random_query(db, &mut rng);
        let brute = db
            .search_brute(&query)
            .expect("a finite query finds a frame");
        let fast = db.search(&query).expect("a finite query finds a frame");
        assert_eq!(
            (fast.frame, fast.cost.to_bits()),
            (brute.frame, brute.cost.to_bits()),
            "query {q}: {:?}",
            query.values()
        );
        let runs = db.search_runs_below(&query, f32::INFINITY, &mut Visits::default());
        assert_eq!(
            runs.map(|m| (m.frame, m.cost.to_bits())),
            Some((brute.frame, brute.cost.to_bits())),
            "query {q} by the runs of frames"
        );
        assert!(db.is_searchable(brute.frame));
        // With a margin: a limit just above the best keeps it, one at the
        // best finds nothing, in both searches.
        if q % 8 == 0 {
            let above = f32::from_bits(brute.cost.to_bits() + 1);
            assert_eq!(db.search_below(&query, above), Some(brute));
            assert_eq!(db.search_brute_below(&query, above), Some(brute));
            assert_eq!(db.search_below(&query, brute.cost), None);
            assert_eq!(db.search_brute_below(&query, brute.cost), None);
            let mut v = Visits::default();
            assert_eq!(db.search_runs_below(&query, above, &mut v), Some(brute));
            assert_eq!(db.search_runs_below(&query, brute.cost, &mut v), None);
        }
        let (first, copy) = (db.clip_range(1), db.clip_range(db.clip_count() - 1));
        if first.contains(&brute.frame)
            && db.cost(&query, brute.frame - first.start + copy.start) == brute.cost
        {
            ties += 1;
        }
    }
    ties
}

/// The synthetic database with its second clip repeated at the end, so
/// that exact ties occur, and a few ranges excluded.
fn tied_database(speeds: &[f64], cycles: usize) -> Database {
    let mut clips = synth_clips(speeds, cycles);
    clips.push(clips[1].clone());
    let mut entries: Vec<DatabaseClip> = clips
        .iter()
        .map(|c| DatabaseClip::new(c, Wrap::Loop))
        .collect();
    entries[2].excluded = vec![0..10, 30..45];
    entries[3].wrap = Wrap::Clamp;
    Database::build(&entries, &DatabaseConfig::default()).unwrap()
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "100,000 brute-force searches: run with cargo test --release"
)]
fn both_accelerated_searches_are_brute_force_on_100k_queries() {
    // About 17,700 frames: the size of a locomotion database.
    let speeds = [0.7, 0.9, 1.1, 1.3, 1.5, 1.7, 1.9, 2.6, 3.2, 3.8, 4.4, 5.0];
    let db = tied_database(&speeds, 8);
    eprintln!(
        "{} frames, {} searchable",
        db.frames(),
        db.searchable_count()
    );
    assert!(db.frames() >= 15_000, "{} frames", db.frames());
    let ties = compare_searches(&db, 100_000, 0x5EED);
    eprintln!("{ties} queries tied with the repeated clip");
    assert!(ties > 1000, "only {ties} ties exercised");
}

#[test]
fn both_accelerated_searches_are_brute_force_on_a_small_database() {
    let db = tied_database(&[1.0, 1.6, 3.0], 2);
    let ties = compare_searches(&db, 3000, 7);
    assert!(ties > 50, "only {ties} ties exercised");
    // A NaN anywhere makes every cost NaN: nothing is found, by any search.
    let mut row = *db.row(5);
    row[20] = f32::NAN;
    let nan = Query::from_normalised(row);
    assert_eq!(db.search(&nan), None);
    assert_eq!(db.search_brute(&nan), None);
    let runs = db.search_runs_below(&nan, f32::INFINITY, &mut Visits::default());
    assert_eq!(runs, None);
}

/// The raw value of a row's dimension.
fn raw(db: &Database, frame: usize, d: usize) -> f32 {
    db.row(frame)[d] / db.scales()[d] + db.means()[d]
}

#[test]
fn features_of_the_project_gaits_read_right() {
    let clips = [
        gait(Gait::Walk, Some(1.4), 4, 0.0),
        gait(Gait::Walk, Some(1.4), 4, PI),
        gait(Gait::Walk, Some(1.4), 4, -PI),
        gait(Gait::Run, Some(3.5), 4, 0.0),
    ];
    let db = build(&clips, Wrap::Loop);
    let at_60 = |clip: usize, f: usize| {
        let frame = db.clip_range(clip).start + f;
        Vec2::new(raw(&db, frame, 19), raw(&db, frame, 20))
    };
    let facing_60 = |clip: usize, f: usize| {
        let frame = db.clip_range(clip).start + f;
        Vec2::new(raw(&db, frame, 25), raw(&db, frame, 26))
    };
    for f in [0, 25, 50] {
        // One second ahead at the gait's speed; a turn bends the path
        // towards its side (+X is the character's left) and turns the facing.
        let straight = at_60(0, f);
        assert!(
            (straight.length() - 1.4).abs() < 0.1 && straight.x.abs() < 0.1,
            "{straight}"
        );
        let (left, right) = (at_60(1, f), at_60(2, f));
        assert!(left.x > 0.1 && right.x < -0.1, "{left} {right}");
        assert!(facing_60(1, f).x > 0.2 && facing_60(2, f).x < -0.2);
        assert!(facing_60(0, f).y > 0.99);
        let run = at_60(3, f);
        assert!((run.length() - 3.5).abs() < 0.25, "{run}");
        // The hips move ahead at the gait's speed.
        let hips = raw(&db, db.clip_range(3).start + f, 14);
        assert!((hips - 3.5).abs() < 0.5, "{hips}");
    }
    // The feet alternate: over a cycle each is ahead of the other in turn.
    let range = db.clip_range(0);
    let ahead = |f: usize| raw(&db, f, 2) > raw(&db, f, 5);
    assert!(range.clone().any(ahead) && !range.clone().all(ahead));
}

#[test]
fn the_margin_decides_between_playing_on_and_jumping() {
    let clips = synth_clips(&[1.0, 3.0], 2);
    let db = build(&clips, Wrap::Loop);
    let current = db.clip_range(1).start + 20;
    // Asking for what the current frame already has: play on.
    let own = Query::from_normalised(*db.row(current));
    assert_eq!(db.decide(&own, current, 0.0), Decision::Stay { cost: 0.0 });
    // Asking for the run while walking: jump, unless the margin is larger
    // than what the jump saves.
    let run = db.clip_range(4).start + 30;
    let query = Query::from_normalised(*db.row(run));
    let stay = db.cost(&query, current);
    match db.decide(&query, current, 0.0) {
        Decision::Jump(m) => assert_eq!((m.frame, m.cost), (run, 0.0)),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        db.decide(&query, current, stay * 1.01),
        Decision::Stay { cost: stay }
    );
}

/// The games105 locomotion clips at 60 fps; the loopable walk loops.
fn games105() -> (Vec<Clip>, Vec<Wrap>, Database) {
    let clips = clipgraph::testdata::games105_locomotion(60.0);
    let wraps: Vec<Wrap> = (0..clips.len())
        .map(|k| if k == 1 { Wrap::Loop } else { Wrap::Clamp })
        .collect();
    let entries: Vec<DatabaseClip> = clips
        .iter()
        .zip(&wraps)
        .map(|(c, &w)| DatabaseClip::new(c, w))
        .collect();
    let db = Database::build(&entries, &DatabaseConfig::default()).unwrap();
    (clips, wraps, db)
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn a_games105_frame_finds_itself() {
    let (clips, wraps, db) = games105();
    eprintln!(
        "games105: {} frames, {} searchable",
        db.frames(),
        db.searchable_count()
    );
    assert_eq!(db.clip_count(), 6);
    let mut found_near = 0;
    let mut tried = 0;
    for frame in (0..db.frames()).filter(|&f| db.is_searchable(f)).step_by(7) {
        // Its own row: found at cost 0, and the boxes agree.
        let own = Query::from_normalised(*db.row(frame));
        let found = db.search(&own).unwrap();
        assert_eq!((found.frame, found.cost), (frame, 0.0));
        assert_eq!(db.search_brute(&own), Some(found));
        // The runtime path: the pose from forward kinematics (velocities by
        // a backward difference) and the clip's own future root.
        let (clip_index, f) = db.locate(frame);
        if f == 0 {
            continue;
        }
        let clip = &clips[clip_index];
        let (mut previous, mut current) = (
            ModelPose::new(clip.joint_count()),
            ModelPose::new(clip.joint_count()),
        );
        clip_frame_to_model(clip, f - 1, &mut previous);
        clip_frame_to_model(clip, f, &mut current);
        let root = model_root_frame(db.joints().hips, &current);
        let dt = db.frame_time() as f32;
        let pose = PoseFeatures::from_model_poses(db.joints(), &root, &previous, &current, dt);
        let ticks = db.config().trajectory_ticks;
        let wrap = wraps[clip_index];
        let cycle = cycle_displacement(clip);
        let points = ticks.map(|t| {
            let r = frame_ref(clip, (f + t as usize) as isize, wrap, cycle);
            let then = clip_root_frame(clip, r.index);
            TrajectoryPoint {
                position: then.origin + r.root_offset,
                yaw: then.yaw,
            }
        });
        let query = db.query(&pose, &TrajectoryFeatures::relative_to(&root, &points));
        let best = db.search(&query).unwrap();
        assert_eq!(db.search_brute(&query), Some(best));
        tried += 1;
        // The looping walk repeats a 72-frame cycle: a frame a whole
        // number of cycles away is the same pose.
        let offset = best.frame.abs_diff(frame);
        let near = if clip_index == 1 {
            (offset % 72).min(72 - offset % 72) <= 3
        } else {
            offset <= 3
        };
        if db.locate(best.frame).0 == clip_index && near {
            found_near += 1;
        } else {
            eprintln!(
                "frame {frame} {:?} finds {:?} at {} (its own cost {})",
                db.locate(frame),
                db.locate(best.frame),
                best.cost,
                db.cost(&query, frame)
            );
        }
    }
    eprintln!(
        "{found_near} of {tried} poses found within 3 frames of themselves (or of a whole walk cycle away)"
    );
    assert!(found_near * 20 >= tried * 19, "{found_near} of {tried}");
}
