//! A soak: 1,000 controllers on one shared definition (`states/locomotion.ron`,
//! foot locking on), each run for 10 simulated minutes over seeded random
//! input, run button presses and hot reloads. Nothing may become NaN, bones
//! may not drift from their lengths, ticks may not allocate (memory stays
//! flat), and a controller replayed again gives the same pose stream.
//!
//! It takes about a minute in release, so it is ignored in `cargo test` and
//! run by `.ci/run` with the other ignored tests (`--release -- --ignored`).

use clipgraph::fk::{ModelPose, local_to_model};
use clipgraph::machine::{Buttons, Controller, Definition, InputFrame, PoseHash};
use glam::Vec2;
use rayon::prelude::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Allocations made inside `Controller::tick` (counted per thread by a flag).
static TICK_ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static IN_TICK: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

struct Counting;

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if IN_TICK.with(std::cell::Cell::get) {
            TICK_ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Characters in the crowd.
const CONTROLLERS: u64 = 1_000;

/// Ticks each runs: 10 minutes at 60 Hz.
const TICKS: u64 = 10 * 60 * 60;

fn definition() -> Arc<Definition> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("states/locomotion.ron");
    Arc::new(clipgraph::machine::load::load(&path).unwrap())
}

/// A small seeded generator (SplitMix64), so that every run is the same.
struct Seeded(u64);

impl Seeded {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A number in [0, 1).
    fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// What one controller's run found.
struct Run {
    hash: String,
    worst_bone_drift: f32,
    reloads: u32,
}

/// Runs controller `seed` for [`TICKS`]: the stick changes every 0.5–3 s
/// (a random direction and length, or let go), run is pressed now and then,
/// and about every 2 simulated minutes the definition is hot-reloaded.
fn run(def: &Arc<Definition>, seed: u64) -> Run {
    let mut rng = Seeded(seed);
    let mut c = Controller::new(Arc::clone(def));
    let mut hash = PoseHash::new();
    let mut model = ModelPose::new(def.skeleton().len());
    let mut input = InputFrame::default();
    let mut next_change = 0;
    let (mut worst_bone_drift, mut reloads) = (0.0f32, 0);
    for tick in 0..TICKS {
        if tick == next_change {
            input = random_input(&mut rng);
            next_change = tick + 30 + rng.next() % 150;
        }
        if rng.next().is_multiple_of(7_200) {
            c.swap_definition(Arc::clone(def));
            reloads += 1;
        }
        IN_TICK.with(|f| f.set(true));
        c.tick(&input);
        IN_TICK.with(|f| f.set(false));
        c.clear_events();
        hash.add(c.pose());
        if tick.is_multiple_of(600) {
            worst_bone_drift = worst_bone_drift.max(check_pose(def, &c, &mut model, tick));
        }
    }
    Run {
        hash: hash.hex(),
        worst_bone_drift,
        reloads,
    }
}

fn random_input(rng: &mut Seeded) -> InputFrame {
    let stick = if rng.unit() < 0.2 {
        Vec2::ZERO
    } else {
        let angle = rng.unit() * std::f32::consts::TAU;
        let length = 0.3 + 0.7 * rng.unit();
        Vec2::new(angle.sin(), angle.cos()) * length
    };
    InputFrame::new(stick, Buttons::NONE.with(0, rng.unit() < 0.3))
}

/// Checks one pose: finite, unit quaternions, and every bone as long as the
/// skeleton says (returns the worst drift of a bone length, metres).
fn check_pose(def: &Definition, c: &Controller, model: &mut ModelPose, tick: u64) -> f32 {
    let pose = c.pose();
    assert!(pose.root.is_finite(), "tick {tick}: root {}", pose.root);
    for q in &pose.rotations {
        assert!(
            q.is_finite() && (q.length() - 1.0).abs() < 1e-4,
            "tick {tick}: {q:?}"
        );
    }
    local_to_model(def.skeleton(), pose, model);
    let mut worst = 0.0f32;
    for (j, parent) in def.skeleton().parents.iter().enumerate() {
        let Some(p) = *parent else { continue };
        let bone = model.positions[j].distance(model.positions[p]);
        worst = worst.max((bone - pose.translations[j].length()).abs());
    }
    worst
}

#[test]
#[ignore = "a minute in release: run by .ci/run with --release -- --ignored"]
fn a_thousand_characters_run_ten_minutes_each_without_a_fault() {
    let def = definition();
    let runs: Vec<Run> = (0..CONTROLLERS)
        .into_par_iter()
        .map(|seed| run(&def, seed))
        .collect();
    let drift = runs.iter().map(|r| r.worst_bone_drift).fold(0.0, f32::max);
    let reloads: u32 = runs.iter().map(|r| r.reloads).sum();
    println!(
        "{CONTROLLERS} controllers × {TICKS} ticks: worst bone drift {drift:.2e} m, {reloads} hot reloads, {} allocations in ticks",
        TICK_ALLOCATIONS.load(Ordering::Relaxed)
    );
    assert!(drift < 1e-4, "a bone drifted by {drift} m");
    assert!(reloads > 1_000, "only {reloads} reloads");
    assert_eq!(
        TICK_ALLOCATIONS.load(Ordering::Relaxed),
        0,
        "ticks allocated: memory would grow"
    );
    // The same seeds again, one thread: the same pose streams.
    for seed in [0, 1, 499, 999] {
        assert_eq!(
            run(&def, seed).hash,
            runs[seed as usize].hash,
            "seed {seed}"
        );
    }
}
