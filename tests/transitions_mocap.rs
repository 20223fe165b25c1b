//! Transitions on real motion capture: games105 walk → run and Edinburgh
//! walk → run (plus games105 idle → walk for the seam table). Run with
//! `cargo test --release --test transitions_mocap -- --ignored --nocapture`
//! to see the figures.

use clipgraph::Clip;
use clipgraph::alignment::{RootAlignment, align_clip};
use clipgraph::blend::{BlendKind, InertializeConfig, MotionState};
use clipgraph::fk::{ModelPose, local_to_model};
use clipgraph::interp::slerp;
use clipgraph::matching::MatchConfig;
use clipgraph::quality::{TransitionQuality, transition_quality};
use clipgraph::similarity::SimilarityMatrix;
use clipgraph::testdata::mocap_file;
use clipgraph::transition::{TransitionReport, concatenate, conform};
use clipgraph::units::{Conversion, convert, guess};
use std::ops::Range;

/// A clip in metres, Y-up.
fn load(relative: &str) -> Clip {
    let clip = clipgraph::bvh::read_file(mocap_file(relative)).expect("mocap parses");
    let g = guess(&clip);
    let unit = g.unit.expect("a human-sized unit");
    convert(
        clip,
        Conversion {
            scale: unit.metres(),
            up: g.up,
        },
    )
}

struct Case {
    name: &'static str,
    a: Clip,
    b: Clip,
    window_a: Range<usize>,
    window_b: Range<usize>,
}

fn case(
    name: &'static str,
    a: &str,
    b: &str,
    window_a: Range<usize>,
    window_b: Range<usize>,
) -> Case {
    let a = load(a);
    let b = conform(&a, &load(b)).expect("B conforms to A");
    Case {
        name,
        a,
        b,
        window_a,
        window_b,
    }
}

fn games105_walk_run() -> Case {
    case(
        "games105 walk→run",
        "games105/motion_walking.bvh",
        "games105/motion_running.bvh",
        20..60,
        0..20,
    )
}

fn edinburgh_walk_run() -> Case {
    case(
        "edinburgh walk→run",
        "edinburgh/locomotion_walk_001_000.bvh",
        "edinburgh/locomotion_run_000_000.bvh",
        100..400,
        100..400,
    )
}

fn run(c: &Case, metric: &MatchConfig, blend: &BlendKind) -> (Clip, TransitionReport) {
    let (cat, report) = concatenate(
        &c.a,
        c.window_a.clone(),
        &c.b,
        c.window_b.clone(),
        metric,
        blend,
    )
    .expect("concatenates");
    (cat.clip, report)
}

/// Every blend but the cut, with the Python reference's top figure for it
/// and the fraction of the cut's figure we state and check.
fn blends() -> Vec<(&'static str, BlendKind, f64, f64)> {
    vec![
        (
            "interpolate 8",
            BlendKind::Interpolate { frames: 8 },
            6.7,
            0.05,
        ),
        (
            "crossfade 0.3 s",
            BlendKind::Crossfade { duration: 0.3 },
            1.5,
            0.05,
        ),
        (
            "spring 0.1 s",
            BlendKind::Inertialize(InertializeConfig::spring(0.1)),
            2.3,
            0.07,
        ),
        (
            "quintic 0.3 s",
            BlendKind::Inertialize(InertializeConfig::quintic(0.3, false)),
            5.4,
            0.08,
        ),
        (
            "quintic 0.3 s (clamped)",
            BlendKind::Inertialize(InertializeConfig::quintic(0.3, true)),
            5.4,
            0.12,
        ),
        ("inertialize (default)", BlendKind::default(), 2.3, 0.07),
        (
            "dead blend 0.3 s",
            BlendKind::DeadBlend {
                duration: 0.3,
                halflife: 0.1,
            },
            1.5,
            0.07,
        ),
    ]
}

fn print_row(name: &str, r: &TransitionReport, cut: f64) {
    let q: &TransitionQuality = &r.quality;
    println!(
        "  {name:26} i {:4} j {:4} frames {:?}  acc {:5.2} (floor {:5.2}, {:5.3} of cut)  step {:4.2} vel {:5.2}  skate {:5.1} cm/s (floor {:5.1}) whole {:5.1} sources {:5.1}  sliding whole {:5.1} sources {:5.1}",
        r.i,
        r.j,
        r.transition,
        q.seam.acceleration_change,
        q.seam_floor.acceleration_change,
        q.seam.acceleration_change / cut,
        q.seam.position_step,
        q.seam.velocity_change,
        q.skating,
        q.skating_floor,
        q.skating_whole,
        q.skating_sources,
        q.sliding_whole,
        q.sliding_sources,
    );
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn every_blend_smooths_the_seam_far_below_a_cut() {
    let idle_walk = case(
        "games105 idle→walk",
        "games105/idle.bvh",
        "games105/motion_walking.bvh",
        0..150,
        0..100,
    );
    for c in [games105_walk_run(), edinburgh_walk_run(), idle_walk] {
        for (metric_name, metric) in [
            ("features", MatchConfig::default()),
            ("rotations", MatchConfig::joint_rotations()),
        ] {
            let (_, cut) = run(&c, &metric, &BlendKind::Cut);
            let cut_acc = cut.quality.seam.acceleration_change;
            println!("{} ({metric_name} metric)", c.name);
            print_row("cut", &cut, cut_acc);
            assert!(cut_acc > 10.0, "a cut is a visible seam: {cut_acc}");
            for (name, kind, reference_top, fraction) in blends() {
                let (_, r) = run(&c, &metric, &kind);
                print_row(name, &r, cut_acc);
                let acc = r.quality.seam.acceleration_change;
                assert!(
                    acc <= fraction * cut_acc,
                    "{}: {name} {acc} > {fraction} × cut {cut_acc}",
                    c.name
                );
                assert!(
                    acc < reference_top,
                    "{}: {name} {acc} ≥ reference {reference_top}",
                    c.name
                );
            }
        }
    }
}

/// The world positions of every joint of a pose.
fn joint_positions(clip: &Clip, pose: &clipgraph::Pose) -> Vec<glam::DVec3> {
    let mut model = ModelPose::new(clip.joint_count());
    local_to_model(clip.skeleton(), pose, &mut model);
    (0..clip.joint_count())
        .map(|j| model.world_position(j))
        .collect()
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn inertialization_has_no_jump_ends_on_b_and_stays_on_the_floor() {
    for c in [games105_walk_run(), edinburgh_walk_run()] {
        for config in [InertializeConfig::default(), InertializeConfig::spring(0.1)] {
            let kind = BlendKind::Inertialize(config);
            let metric = MatchConfig::default();
            let (cat, report) = concatenate(
                &c.a,
                c.window_a.clone(),
                &c.b,
                c.window_b.clone(),
                &metric,
                &kind,
            )
            .unwrap();
            let (i, j) = (report.i, report.j);
            let out = &cat.clip;
            // No jump at the switch: the switch frame is A's frame.
            let jump = joint_positions(out, &out.pose(i))
                .iter()
                .zip(joint_positions(&c.a, &c.a.pose(i)))
                .map(|(p, q)| (*p - q).length())
                .fold(0.0, f64::max);
            assert!(jump <= 1e-6, "{}: jump {jump} m", c.name);
            // It ends exactly on B (aligned).
            let aligned = align_clip(&c.b, &cat.alignment);
            let end = report.transition[1] + 1;
            assert!(
                end < out.frame_count(),
                "{}: transition runs to the end",
                c.name
            );
            for f in end..out.frame_count() {
                assert_eq!(
                    out.pose(f),
                    aligned.pose(j + f - i),
                    "{}: frame {f}",
                    c.name
                );
            }
            // Within 10% of the sources' own roughness over the same frames.
            let q = report.quality;
            assert!(
                q.seam.acceleration_change <= 1.1 * q.seam_floor.acceleration_change,
                "{} {config:?}: {} against floor {}",
                c.name,
                q.seam.acceleration_change,
                q.seam_floor.acceleration_change
            );
        }
    }
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn a_clip_against_itself_has_a_zero_diagonal() {
    let walk = load("games105/motion_walking.bvh");
    let n = walk.frame_count();
    for metric in [
        MatchConfig::default(),
        MatchConfig::joint_rotations(),
        MatchConfig::point_cloud(10),
    ] {
        let m = SimilarityMatrix::between(&walk, 0..n, &walk, 0..n, &metric).unwrap();
        for f in 0..n {
            assert!(
                m.cost(f, f).unwrap() <= 1e-6,
                "{metric:?} {f}: {}",
                m.cost(f, f).unwrap()
            );
        }
        let best = m.argmin();
        assert_eq!(best.i, best.j, "{metric:?}");
    }
}

/// The course's seed method as the course writes it: B aligned so that its
/// frame j lands where A's root would be after the in-betweens at A's speed,
/// the root lerped in a straight line, joints slerped, `frames` in-betweens.
fn course_seed(a: &Clip, i: usize, b: &Clip, j: usize, frames: usize) -> (Clip, [usize; 2]) {
    let base = clipgraph::alignment::alignment_between(a, i, b, j);
    let ahead = MotionState::from_clip(a, i).velocity.root.as_dvec3()
        * a.frame_time()
        * (frames + 1) as f64;
    let shifted = RootAlignment {
        shift: base.shift + glam::DVec3::new(ahead.x, 0.0, ahead.z),
        ..base
    };
    let b = align_clip(b, &shifted);
    let (pa, pb) = (a.pose(i), b.pose(j));
    let mut poses: Vec<_> = (0..=i).map(|f| a.pose(f)).collect();
    for k in 1..=frames {
        let t = k as f32 / (frames + 1) as f32;
        let mut p = pa.clone();
        p.root = pa.root.lerp(pb.root, f64::from(t));
        for (q, (qa, qb)) in p
            .rotations
            .iter_mut()
            .zip(pa.rotations.iter().zip(&pb.rotations))
        {
            *q = slerp(*qa, *qb, t);
        }
        poses.push(p);
    }
    poses.extend((j..b.frame_count()).map(|f| b.pose(f)));
    (
        Clip::from_poses(a.skeleton().clone(), a.frame_time(), &poses).unwrap(),
        [i + 1, i + frames],
    )
}

#[test]
#[ignore = "needs ../shared/mocap"]
fn our_blends_beat_the_course_seed_method() {
    let c = games105_walk_run();
    let matrix =
        SimilarityMatrix::between(&c.a, 20..60, &c.b, 0..20, &MatchConfig::joint_rotations())
            .unwrap();
    let best = matrix.argmin();
    let (seed, span) = course_seed(&c.a, best.i, &c.b, best.j, 8);
    let seed_q = transition_quality(&seed, span, (&c.a, best.i), (&c.b, best.j));
    println!(
        "course seed (rotations metric, i {} j {}): acc {:.2} skating whole {:.1} cm/s, window {:.1}, sources {:.1}; sliding whole {:.1}, sources {:.1}",
        best.i,
        best.j,
        seed_q.seam.acceleration_change,
        seed_q.skating_whole,
        seed_q.skating,
        seed_q.skating_sources,
        seed_q.sliding_whole,
        seed_q.sliding_sources
    );
    assert!(
        seed_q.seam.acceleration_change > 1.0,
        "the seed's seam shows"
    );
    // Ours search with our default metric (root-frame positions and velocities).
    let metric = MatchConfig::default();
    let (_, cut) = run(&c, &metric, &BlendKind::Cut);
    for (name, kind, _, _) in blends() {
        let (_, r) = run(&c, &metric, &kind);
        print_row(name, &r, cut.quality.seam.acceleration_change);
        if matches!(kind, BlendKind::Inertialize(cfg) if cfg == InertializeConfig::quintic(0.3, true))
        {
            // Bollo's clamp drops velocity: reported, not claimed.
            continue;
        }
        assert!(
            r.quality.seam.acceleration_change < seed_q.seam.acceleration_change,
            "{name}"
        );
        assert!(r.quality.skating_whole < seed_q.skating_whole, "{name}");
        assert!(r.quality.sliding_whole < seed_q.sliding_whole, "{name}");
    }
}
