//! The generated clips: they load as BVH, keep their feet planted, loop
//! without a seam, and walk and run at the cadence, stride and speed of the
//! published gait data the generator cites.

use clipgraph::bvh;
use clipgraph::clip::Clip;
use clipgraph::fk::clip_positions;
use clipgraph::quality::{floor_height, foot_sliding, seam_raw, source_percentiles};
use clipgraph::synth::gait::{
    DEFAULT_FPS, RUN_CADENCE, RUN_SPEED, RUN_STRIDE, WALK_CADENCE, WALK_SPEED, WALK_STRIDE,
};
use clipgraph::synth::{ClipOptions, Gait, GaitParams, Timing, synthesize};
use glam::{DVec3, Vec3};
use std::path::PathBuf;

const FPS: f64 = DEFAULT_FPS;

fn asset(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(name)
}

/// A gait's asset as the reader loads it, with its cycle length in frames.
fn load(gait: Gait) -> (Clip, usize) {
    let name = match gait {
        Gait::Idle => "idle.bvh",
        Gait::Walk => "walk.bvh",
        Gait::Run => "run.bvh",
        Gait::Wave => "wave.bvh",
    };
    let clip = bvh::read_file(asset(name)).expect("asset loads through the BVH reader");
    let params = GaitParams::new(gait, None).unwrap();
    (clip, Timing::new(&params, FPS).cycle_frames)
}

/// The loop's root displacement: whole cycles of travel.
fn loop_shift(clip: &Clip, cycle: usize) -> DVec3 {
    let n = clip.frame_count();
    if cycle >= n {
        return DVec3::ZERO;
    }
    let d = clip.root_position(cycle) - clip.root_position(0);
    DVec3::new(d.x, 0.0, d.z) * (n / cycle) as f64
}

/// The clip followed by `extra` frames of its own start, moved on by the
/// loop's displacement: what a player looping it shows across the seam.
fn looped(clip: &Clip, cycle: usize, extra: usize) -> Clip {
    let shift = loop_shift(clip, cycle);
    let n = clip.frame_count();
    let poses: Vec<_> = (0..n + extra)
        .map(|f| {
            let mut p = clip.pose(f % n);
            p.root += shift * (f / n) as f64;
            p
        })
        .collect();
    Clip::from_poses(clip.skeleton().clone(), clip.frame_time(), &poses).unwrap()
}

fn world(clip: &Clip) -> Vec<Vec3> {
    let n = clip.joint_count();
    let mut p = clip_positions(clip);
    for (f, frame) in p.chunks_exact_mut(n).enumerate() {
        for q in frame {
            *q += clip.root_position(f).as_vec3();
        }
    }
    p
}

fn joint(clip: &Clip, name: &str) -> usize {
    clip.skeleton().find(name).unwrap()
}

/// Foot skating as the transition and assets issues define it: the horizontal
/// speed of a foot near the floor, weighted by (2 − 2^(h/H)), H = 2.5 cm,
/// averaged over the weight (`quality::foot_sliding`), in cm/s.
fn skating(clip: &Clip) -> f64 {
    foot_sliding(clip, 0, clip.frame_count() - 1, floor_height(&[clip]))
}

/// The loop seam's acceleration change over the clip's own 99th percentile.
fn seam_ratio(clip: &Clip, cycle: usize) -> f64 {
    let n = clip.frame_count();
    let seam = seam_raw(&looped(clip, cycle, 4), n - 3, n + 2);
    seam.acceleration_change / source_percentiles(&[clip]).acceleration_change
}

/// Frames where a toe joint lands: the first frame of each run of frames in
/// which it is on the floor and still, over three laps of the loop.
fn toe_plants(clip: &Clip, cycle: usize, toe: usize) -> Vec<(usize, Vec3)> {
    let laps = looped(clip, cycle, 2 * clip.frame_count());
    let p = world(&laps);
    let n = laps.joint_count();
    let floor = (0..laps.frame_count())
        .map(|f| p[f * n + toe].y)
        .fold(f32::MAX, f32::min);
    let down = |f: usize| {
        let (a, b) = (p[f * n + toe], p[(f + 1) * n + toe]);
        a.y - floor < 0.002 && Vec3::new(b.x - a.x, 0.0, b.z - a.z).length() < 1e-4
    };
    let mut plants = Vec::new();
    for f in 1..laps.frame_count() - 1 {
        if down(f) && !down(f - 1) {
            plants.push((f, p[f * n + toe]));
        }
    }
    plants
}

/// Measured (cadence steps/min, stride m, speed m/s) of a locomotion clip.
fn gait_figures(clip: &Clip, cycle: usize) -> (f64, f64, f64) {
    let mut strides = Vec::new();
    let mut times = Vec::new();
    for toe in ["LeftToeBase", "RightToeBase"] {
        let plants = toe_plants(clip, cycle, joint(clip, toe));
        assert!(plants.len() >= 3, "{toe}: {} plants", plants.len());
        for w in plants.windows(2) {
            times.push((w[1].0 - w[0].0) as f64 * clip.frame_time());
            strides.push(f64::from((w[1].1 - w[0].1).length()));
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let speed = loop_shift(clip, cycle).length() / clip.duration().max(1e-9)
        * (clip.frame_count() - 1) as f64
        / clip.frame_count() as f64;
    (120.0 / mean(&times), mean(&strides), speed)
}

/// The largest knee flexion over a clip, degrees.
fn max_knee_flexion(clip: &Clip) -> f32 {
    let p = world(clip);
    let n = clip.joint_count();
    let (hip, knee, ankle) = (
        joint(clip, "LeftUpLeg"),
        joint(clip, "LeftLeg"),
        joint(clip, "LeftFoot"),
    );
    (0..clip.frame_count())
        .map(|f| {
            let thigh = p[f * n + knee] - p[f * n + hip];
            let shank = p[f * n + ankle] - p[f * n + knee];
            thigh.angle_between(shank).to_degrees()
        })
        .fold(0.0, f32::max)
}

fn within(value: f64, target: f64, tolerance: f64) -> bool {
    (value - target).abs() <= tolerance * target
}

#[test]
fn assets_load_and_keep_their_feet_planted() {
    for gait in [Gait::Idle, Gait::Walk, Gait::Run, Gait::Wave] {
        let (clip, cycle) = load(gait);
        assert_eq!(clip.joint_count(), 22);
        let s = skating(&clip);
        let seam = seam_ratio(&clip, cycle);
        println!("{gait:?}: skating {s:.3} cm/s, seam acceleration change {seam:.3} x p99");
        assert!(s < 2.0, "{gait:?} skates at {s} cm/s");
        assert!(seam <= 1.0, "{gait:?} seam ratio {seam}");
    }
}

#[test]
fn walk_and_run_match_the_cited_gait_data() {
    for (gait, cadence, stride, speed) in [
        (Gait::Walk, WALK_CADENCE, WALK_STRIDE, WALK_SPEED),
        (Gait::Run, RUN_CADENCE, RUN_STRIDE, RUN_SPEED),
    ] {
        let (clip, cycle) = load(gait);
        let (c, l, v) = gait_figures(&clip, cycle);
        println!(
            "{gait:?}: cadence {c:.1} steps/min (target {cadence}), stride {l:.3} m \
             (target {stride:.3}), speed {v:.3} m/s (target {speed})"
        );
        assert!(within(c, cadence, 0.1), "{gait:?} cadence {c}");
        assert!(within(l, stride, 0.1), "{gait:?} stride {l}");
        assert!(within(v, speed, 0.1), "{gait:?} speed {v}");
    }
}

#[test]
fn run_has_flight_and_bends_the_knee_more_than_walk() {
    let (walk, _) = load(Gait::Walk);
    let (run, _) = load(Gait::Run);
    let airborne = |clip: &Clip| {
        let p = world(clip);
        let n = clip.joint_count();
        let feet = ["LeftToeBase", "RightToeBase", "LeftFoot", "RightFoot"].map(|j| joint(clip, j));
        let lows = feet.map(|j| {
            (0..clip.frame_count())
                .map(|f| p[f * n + j].y)
                .fold(f32::MAX, f32::min)
        });
        (0..clip.frame_count())
            .filter(|&f| {
                feet.iter()
                    .zip(lows)
                    .all(|(&j, low)| p[f * n + j].y > low + 0.01)
            })
            .count()
    };
    let flight = airborne(&run) as f64 / run.frame_count() as f64;
    println!(
        "run airborne {:.0}% of frames; walk {} frames",
        100.0 * flight,
        airborne(&walk)
    );
    assert!(flight > 0.1, "run has no flight phase");
    assert_eq!(airborne(&walk), 0, "walk leaves the ground");
    let (kw, kr) = (max_knee_flexion(&walk), max_knee_flexion(&run));
    println!("max knee flexion: walk {kw:.0} deg, run {kr:.0} deg");
    assert!((50.0..80.0).contains(&kw), "walk knee {kw}");
    assert!(kr > 80.0 && kr > kw + 15.0, "run knee {kr}");
}

/// The assets and how `assets/regenerate.sh` makes them.
fn asset_recipes() -> Vec<(&'static str, Gait, Option<f64>, ClipOptions)> {
    let turn = |turn: f64| ClipOptions {
        cycles: 8,
        fps: DEFAULT_FPS,
        turn: turn.to_radians(),
    };
    vec![
        (
            "idle.bvh",
            Gait::Idle,
            None,
            ClipOptions::straight(Gait::Idle),
        ),
        (
            "walk.bvh",
            Gait::Walk,
            None,
            ClipOptions::straight(Gait::Walk),
        ),
        ("run.bvh", Gait::Run, None, ClipOptions::straight(Gait::Run)),
        // The upper-body gesture of the wave layer (states/locomotion_wave.ron).
        (
            "wave.bvh",
            Gait::Wave,
            None,
            ClipOptions::straight(Gait::Wave),
        ),
        ("walk_turn_left.bvh", Gait::Walk, None, turn(360.0)),
        ("walk_turn_right.bvh", Gait::Walk, None, turn(-360.0)),
        // The blend space's slower walk and its jog.
        (
            "walk_slow.bvh",
            Gait::Walk,
            Some(0.8),
            ClipOptions::straight(Gait::Walk),
        ),
        (
            "jog.bvh",
            Gait::Run,
            Some(2.6),
            ClipOptions::straight(Gait::Run),
        ),
    ]
}

/// What `assets/regenerate.sh` writes (the CLI passes the same options), so
/// that the check does not depend on a built binary.
#[test]
fn committed_assets_equal_a_fresh_run() {
    for (name, gait, speed, options) in asset_recipes() {
        let params = GaitParams::new(gait, speed).unwrap();
        let clip = synthesize(&params, &options).unwrap();
        let fresh = bvh::write(&clip, &bvh::WriteOptions::default());
        let committed = std::fs::read_to_string(asset(name)).unwrap();
        assert!(
            fresh == committed,
            "assets/{name} differs from a fresh run: run `sh assets/regenerate.sh`"
        );
    }
}

/// The full-circle walks: planted feet, a seamless loop in place, and one
/// whole turn of heading.
#[test]
fn turning_walks_circle_once_and_keep_their_feet_planted() {
    use clipgraph::root_frame::{RootFrame, wrap_angle};
    for (name, sign) in [
        ("walk_turn_left.bvh", 1.0f32),
        ("walk_turn_right.bvh", -1.0),
    ] {
        let clip = bvh::read_file(asset(name)).unwrap();
        let n = clip.frame_count();
        let s = skating(&clip);
        let seam = seam_ratio(&clip, n);
        let mut turned = 0.0f32;
        let yaw = |f: usize| {
            RootFrame::from_hips(clip.root_position(f), clip.rotations(f)[0], Vec3::Z).yaw
        };
        for f in 1..n {
            turned += wrap_angle(yaw(f) - yaw(f - 1));
        }
        turned += wrap_angle(yaw(0) - yaw(n - 1));
        println!(
            "{name}: skating {s:.3} cm/s, seam {seam:.3} x p99, heading change {:.1} deg",
            turned.to_degrees()
        );
        assert!(s < 2.0, "{name} skates at {s}");
        assert!(seam <= 1.0, "{name} seam {seam}");
        assert!(
            (turned - sign * std::f32::consts::TAU).abs() < 1e-3,
            "{name} turned {turned}"
        );
    }
}

#[test]
fn generator_rejects_bad_settings() {
    assert!(GaitParams::new(Gait::Walk, Some(9.0)).is_err());
    assert!(GaitParams::new(Gait::Run, Some(f64::NAN)).is_err());
    let walk = GaitParams::new(Gait::Walk, None).unwrap();
    let options = |cycles, fps, turn| ClipOptions { cycles, fps, turn };
    assert!(synthesize(&walk, &options(0, FPS, 0.0)).is_err());
    assert!(synthesize(&walk, &options(1, 0.0, 0.0)).is_err());
    assert!(
        synthesize(&walk, &options(1, FPS, 6.0)).is_err(),
        "too tight a turn"
    );
    let idle = GaitParams::new(Gait::Idle, None).unwrap();
    assert!(
        synthesize(&idle, &options(1, FPS, 1.0)).is_err(),
        "idle cannot turn"
    );
}

#[test]
fn other_speeds_keep_feet_planted_and_loop() {
    for (gait, speed) in [
        (Gait::Walk, 0.8),
        (Gait::Walk, 1.9),
        (Gait::Run, 2.6),
        (Gait::Run, 4.8),
    ] {
        let params = GaitParams::new(gait, Some(speed)).unwrap();
        let options = ClipOptions {
            cycles: 2,
            fps: 30.0,
            turn: 0.0,
        };
        let clip = synthesize(&params, &options).unwrap();
        let cycle = Timing::new(&params, 30.0).cycle_frames;
        let s = skating(&clip);
        let (_, _, v) = gait_figures(&clip, cycle);
        println!("{gait:?} at {speed} m/s: skating {s:.3} cm/s, speed {v:.3}");
        assert!(s < 2.0, "{gait:?} at {speed}: {s} cm/s");
        assert!(within(v, speed, 0.01));
    }
}

#[test]
fn walk_to_run_similarity_has_low_cost_bands() {
    use clipgraph::matching::MatchConfig;
    use clipgraph::similarity::SimilarityMatrix;
    let (walk, walk_cycle) = load(Gait::Walk);
    let (run, _) = load(Gait::Run);
    let pose_only = MatchConfig::joint_positions();
    for (name, config, band) in [
        ("default", MatchConfig::default(), 0.5),
        ("pose only", pose_only, 0.4),
    ] {
        let m = SimilarityMatrix::between(
            &walk,
            0..walk.frame_count(),
            &run,
            0..run.frame_count(),
            &config,
        )
        .unwrap();
        let mut sorted = m.costs().to_vec();
        sorted.sort_by(f32::total_cmp);
        let median = sorted[sorted.len() / 2];
        let best = m.argmin();
        let minima = m.local_minima(band * median);
        println!(
            "walk->run ({name}): best cost {:.3} at walk {} -> run {}, median {median:.3}, max {:.3}, \
             {} local minima below {band} x median; cheapest: {:?}",
            best.cost,
            best.i,
            best.j,
            sorted[sorted.len() - 1],
            minima.len(),
            minima
                .iter()
                .take(4)
                .map(|x| (x.i, x.j, (x.cost * 1000.0).round() / 1000.0))
                .collect::<Vec<_>>()
        );
        assert!(best.cost < band * median, "{name}: no clear low-cost band");
        // The bands recur: every walk cycle has a good transition into the run.
        for c in 0..walk.frame_count() / walk_cycle {
            let rows = c * walk_cycle..(c + 1) * walk_cycle;
            assert!(
                minima.iter().any(|x| rows.contains(&x.i)),
                "{name}: walk cycle {c} has none"
            );
        }
    }
}

/// The same skating measure on the real motion capture of the same gaits,
/// for comparison: each generated clip skates far less than its real one.
#[test]
#[ignore = "needs ../shared/mocap"]
fn real_mocap_skates_more_than_the_assets() {
    for (gait, file) in [
        (Gait::Idle, "games105/idle.bvh"),
        (Gait::Walk, "games105/motion_walking.bvh"),
        (Gait::Run, "games105/motion_running.bvh"),
    ] {
        let real = skating(&bvh::read_file(clipgraph::testdata::mocap_file(file)).unwrap());
        let ours = skating(&load(gait).0);
        println!("{gait:?}: skating {ours:.3} cm/s; {file}: {real:.3} cm/s");
        assert!(ours < 0.5 * real, "{gait:?}: {ours} against {real}");
    }
}

/// The knees the leg IK produced bend one way only, about their hinge axis.
#[test]
fn knees_are_hinges_that_bend_forward() {
    for gait in [Gait::Idle, Gait::Walk, Gait::Run, Gait::Wave] {
        let (clip, _) = load(gait);
        for knee in ["LeftLeg", "RightLeg"].map(|n| joint(&clip, n)) {
            for f in 0..clip.frame_count() {
                let q = clip.rotations(f)[knee];
                let angle = clipgraph::ik::twist_angle(q, Vec3::X);
                let hinge = glam::Quat::from_rotation_x(angle);
                assert!(
                    q.angle_between(hinge) < 2e-3,
                    "{gait:?} frame {f}: knee leaves its hinge"
                );
                assert!(
                    (0.0..2.5).contains(&angle),
                    "{gait:?} frame {f}: knee at {angle} rad"
                );
            }
        }
    }
}

/// The fraction of frames with both feet on the floor, and with neither.
/// A foot is on the floor when its heel point touches it (0.1 mm) or its
/// toe joint is within 1 mm of its lowest.
fn support_fractions(clip: &Clip) -> (f64, f64) {
    use clipgraph::fk::{ModelPose, clip_frame_to_model};
    use clipgraph::synth::humanoid::{ANKLE_HEIGHT, HEEL_BACK};
    let skeleton = clip.skeleton();
    let mut model = ModelPose::new(skeleton.len());
    let heel = Vec3::new(0.0, -ANKLE_HEIGHT, -HEEL_BACK);
    let feet = [("LeftFoot", "LeftToeBase"), ("RightFoot", "RightToeBase")]
        .map(|(a, t)| (joint(clip, a), joint(clip, t)));
    let mut lows = [f32::MAX; 2];
    let mut samples = Vec::new();
    for f in 0..clip.frame_count() {
        clip_frame_to_model(clip, f, &mut model);
        let root = model.root.as_vec3();
        let per_foot = feet.map(|(ankle, toe)| {
            let heel_y = root.y + (model.positions[ankle] + model.rotations[ankle] * heel).y;
            (heel_y, root.y + model.positions[toe].y)
        });
        for (low, (_, toe)) in lows.iter_mut().zip(per_foot) {
            *low = low.min(toe);
        }
        samples.push(per_foot);
    }
    let down = |foot: usize, (heel, toe): (f32, f32)| heel < 1e-4 || toe < lows[foot] + 1e-3;
    let (mut both, mut neither) = (0, 0);
    for s in &samples {
        match (down(0, s[0]), down(1, s[1])) {
            (true, true) => both += 1,
            (false, false) => neither += 1,
            _ => {}
        }
    }
    let n = samples.len() as f64;
    (f64::from(both) / n, f64::from(neither) / n)
}

/// Walking has two double-support periods of ~10% of the cycle each
/// (Perry & Burnfield 2010) and no flight; running has no double support
/// and two float phases (Novacheck 1998).
#[test]
fn walk_has_double_support_and_run_has_float() {
    let (walk, _) = load(Gait::Walk);
    let (run, _) = load(Gait::Run);
    let (walk_both, walk_neither) = support_fractions(&walk);
    let (run_both, run_neither) = support_fractions(&run);
    println!(
        "walk: double support {:.1}% (target 20%), flight {:.1}%; run: double support {:.1}%, float {:.1}% (generator: {:.0}%)",
        100.0 * walk_both,
        100.0 * walk_neither,
        100.0 * run_both,
        100.0 * run_neither,
        100.0 * (1.0 - 2.0 * GaitParams::new(Gait::Run, None).unwrap().stance)
    );
    // Within 10%, plus the one frame per support period that counting whole
    // frames can add.
    let (_, cycle) = load(Gait::Walk);
    let slack = 0.1 * 0.20 + 2.0 / cycle as f64;
    assert!(
        (walk_both - 0.20).abs() <= slack,
        "walk double support {walk_both}"
    );
    assert_eq!(walk_neither, 0.0);
    assert_eq!(run_both, 0.0);
    assert!(run_neither > 0.2, "run float {run_neither}");
}

/// The horizontal speed above which a toe counts as swinging, m/s.
const SWING_SPEED: f64 = 1.0;

/// Each foot's toe joint and toe tip (the toe's end site) in world space,
/// frame by frame: left toe, left tip, right toe, right tip.
fn toe_tracks(clip: &Clip) -> [Vec<DVec3>; 4] {
    use clipgraph::fk::{ModelPose, clip_frame_to_model};
    let skeleton = clip.skeleton();
    let toes = ["LeftToeBase", "RightToeBase"].map(|n| joint(clip, n));
    let tips = toes.map(|t| {
        let tip = skeleton.end_sites.iter().position(|e| e.parent == t);
        tip.expect("each toe has an end site")
    });
    let mut model = ModelPose::new(skeleton.len());
    let mut tracks: [Vec<DVec3>; 4] = Default::default();
    for f in 0..clip.frame_count() {
        clip_frame_to_model(clip, f, &mut model);
        let sites: Vec<Vec3> = model.end_site_positions(skeleton).collect();
        for k in 0..2 {
            tracks[2 * k].push(model.world_position(toes[k]));
            tracks[2 * k + 1].push(model.root + sites[tips[k]].as_dvec3());
        }
    }
    tracks
}

/// A track's own floor: the lowest it goes (its height in stance).
fn own_floor(track: &[DVec3]) -> f64 {
    track.iter().map(|p| p.y).fold(f64::INFINITY, f64::min)
}

/// The horizontal speed of each frame step of a track, m/s.
fn step_speeds(track: &[DVec3], dt: f64) -> impl Iterator<Item = f64> + '_ {
    track
        .windows(2)
        .map(move |w| DVec3::new(w[1].x - w[0].x, 0.0, w[1].z - w[0].z).length() / dt)
}

/// The minimum toe clearance in swing, metres: the lowest the toe joints
/// and toe tips come above their own stance height on the frame steps where
/// they move faster than [`SWING_SPEED`].
fn min_toe_clearance(clip: &Clip) -> f64 {
    let dt = clip.frame_time();
    toe_tracks(clip)
        .iter()
        .flat_map(|track| {
            let floor = own_floor(track);
            step_speeds(track, dt)
                .zip(track.windows(2))
                .filter(|(v, _)| *v > SWING_SPEED)
                .map(move |(_, w)| w[0].y.min(w[1].y) - floor)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Foot skating with each toe joint over its own floor, in cm/s: the mean
/// over frame steps and both toes of `w(h)·|Δp_xz|/dt`, `w` as
/// `quality::contact_weight`, `h` the step's mean height above the toe's
/// own lowest.
fn stance_skating(clip: &Clip) -> f64 {
    use clipgraph::quality::contact_weight;
    let dt = clip.frame_time();
    let tracks = toe_tracks(clip);
    let (mut total, mut count) = (0.0, 0usize);
    for track in [&tracks[0], &tracks[2]] {
        let floor = own_floor(track);
        for (v, w) in step_speeds(track, dt).zip(track.windows(2)) {
            total += contact_weight(0.5 * (w[0].y + w[1].y) - floor) * v;
            count += 1;
        }
    }
    100.0 * total / count as f64
}

/// The walks and the run lift their swinging toes clear of the floor (Winter's
/// minimum toe clearance in walking is 1.3 ± 0.5 cm) while their stance
/// feet stay put, in freshly generated clips and in the shipped assets.
/// Before the walk's swing lift its toe tips came within 0.01 cm of the floor
/// at 6.5 m/s; its skating on this measure was 0.43 cm/s, the run's 0.41.
#[test]
fn swing_toes_clear_the_floor_and_stance_feet_stay_put() {
    for (name, gait, speed, options) in asset_recipes() {
        if matches!(gait, Gait::Idle | Gait::Wave) {
            continue;
        }
        let fresh = synthesize(&GaitParams::new(gait, speed).unwrap(), &options).unwrap();
        let shipped = bvh::read_file(asset(name)).unwrap();
        for (source, clip) in [("fresh", &fresh), ("shipped", &shipped)] {
            let clearance = min_toe_clearance(clip);
            let skating = stance_skating(clip);
            println!(
                "{name} ({source}): minimum toe clearance {:.2} cm, stance skating {skating:.3} cm/s",
                100.0 * clearance
            );
            assert!(
                clearance >= 0.01,
                "{name} ({source}): toe clearance {clearance} m"
            );
            assert!(skating < 0.5, "{name} ({source}): skating {skating} cm/s");
        }
    }
}
