//! A motion-matching search does not allocate: a counting global allocator
//! sees nothing while predicting the trajectory, building queries from a
//! posed character and from a database frame, and searching every way.

mod counting;

use clipgraph::alignment::model_root_frame;
use clipgraph::fk::{ModelPose, clip_frame_to_model};
use clipgraph::motion_db::{
    Database, DatabaseClip, DatabaseConfig, Decision, Halflives, PoseFeatures, TrajectoryFeatures,
    TrajectoryGoal, TrajectoryState, Visits,
};
use clipgraph::sampling::Wrap;
use clipgraph::synthetic::walk;
use counting::{ALLOCATIONS, COUNTING};
use glam::{DVec3, Vec3};
use std::sync::atomic::Ordering;

#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;

#[test]
fn predicting_querying_and_searching_do_not_allocate() {
    let clips = [
        walk(300, 1.2, 0.0, 0.0, 0.5),
        walk(300, 2.5, 0.8, 1.0, 0.8),
        walk(300, 0.6, -0.5, 2.0, 0.3),
    ];
    let entries: Vec<DatabaseClip> = clips
        .iter()
        .map(|c| DatabaseClip::new(c, Wrap::Loop))
        .collect();
    let db = Database::build(&entries, &DatabaseConfig::default()).unwrap();
    let clip = &clips[1];
    let (mut previous, mut current) = (
        ModelPose::new(clip.joint_count()),
        ModelPose::new(clip.joint_count()),
    );
    let ticks = db.config().trajectory_ticks;
    let tick = db.frame_time() as f32;
    let mut state = TrajectoryState::at_rest(DVec3::ZERO, 0.0);
    let mut jumps = 0;
    for f in 1..200 {
        clip_frame_to_model(clip, f - 1, &mut previous);
        clip_frame_to_model(clip, f, &mut current);
        let goal = TrajectoryGoal {
            velocity: Vec3::new((f as f32 * 0.05).sin(), 0.0, 2.0),
            yaw: (f as f32 * 0.03).sin(),
        };
        COUNTING.store(true, Ordering::SeqCst);
        state = state.after(&goal, &Halflives::default(), tick);
        let points = state.predict(&goal, &Halflives::default(), &ticks, tick);
        let root = model_root_frame(db.joints().hips, &current);
        let trajectory = TrajectoryFeatures::relative_to(&root, &points);
        let pose = PoseFeatures::from_model_poses(db.joints(), &root, &previous, &current, tick);
        let query = db.query(&pose, &trajectory);
        let best = db.search(&query).unwrap();
        let runs = db.search_runs_below(&query, f32::INFINITY, &mut Visits::default());
        let brute = db.search_brute(&query);
        let played = db.clip_range(1).start + f;
        let from_frame = db.query_from_frame(played, &trajectory);
        if let Decision::Jump(_) = db.decide(&from_frame, played, 0.1) {
            jumps += 1;
        }
        COUNTING.store(false, Ordering::SeqCst);
        assert_eq!(runs, Some(best));
        assert_eq!(brute, Some(best));
    }
    assert_eq!(
        ALLOCATIONS.load(Ordering::SeqCst),
        0,
        "allocations in the search path"
    );
    assert!(jumps > 0, "the margin check never jumped");
}
