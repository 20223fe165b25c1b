//! `Controller::tick` does not allocate: a counting global allocator sees no
//! allocation over thousands of ticks with crossfades, inertialization, cuts,
//! interruptions, loops through the matrix and steering, notifies (clip
//! markers and footsteps) fired, animation layers (additive and masked
//! override) fading in and out, nor once the event logs are full; nor does
//! setting the game's parameters and firing triggers, by name or by handle,
//! or a trace player applying them; nor does a motion-matching state's
//! tick (its simulation, searches and inertialized jumps).

mod common;
mod counting;

use clipgraph::machine::{Controller, EVENT_CAPACITY, InputFrame, Trace};
use counting::{ALLOCATIONS, BYTES, COUNTING};
use std::sync::atomic::Ordering;

#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;

/// Ticks through `frames`, counting allocations inside `tick` only, and in
/// the root-motion read and `teleport` a game calls between ticks; returns
/// them with the transition events and the notifies seen.
fn allocations_in_ticks(c: &mut Controller, frames: &[InputFrame]) -> (usize, usize, usize) {
    let mut transitions = 0;
    let mut notifies = 0;
    for input in frames {
        COUNTING.store(true, Ordering::SeqCst);
        c.tick(input);
        let body = c.root_frame().compose(&c.root_motion().scaled(0.01));
        c.teleport(body);
        COUNTING.store(false, Ordering::SeqCst);
        transitions += c.events().len();
        notifies += c.notifies().len();
        c.clear_events();
    }
    (ALLOCATIONS.load(Ordering::SeqCst), transitions, notifies)
}

#[test]
fn ticks_never_allocate() {
    // One test function, so that no other test allocates while counting.
    let (_dir, path) = common::controller_dir(common::STATES);
    let mut c = Controller::load(&path).unwrap();
    let def = c.definition().clone();
    let frames: Vec<InputFrame> = Trace::parse(common::TOGGLE_TRACE, "t")
        .unwrap()
        .player(&def.button_names(), def.tick_rate())
        .unwrap()
        .collect();
    let (count, events, _) = allocations_in_ticks(&mut c, &frames);
    assert!(events > 10, "only {events} events");
    assert_eq!(count, 0, "tick allocated {count} times");

    let states = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("states/locomotion.ron");
    let mut c = Controller::load(states).unwrap();
    let def = c.definition().clone();
    let trace = Trace::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/traces/toggling.ron"),
    )
    .unwrap();
    let frames: Vec<InputFrame> = trace
        .player(&def.button_names(), def.tick_rate())
        .unwrap()
        .collect();
    // Footsteps fire on every clip that steps.
    let (count, events, notifies) = allocations_in_ticks(&mut c, &frames);
    assert!(events > 50, "only {events} events");
    assert!(notifies > 20, "only {notifies} notifies");
    assert_eq!(count, 0, "tick allocated {count} times");

    // A blend space (walk to run on the stick), swept up and down, turning.
    let blend =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("states/locomotion_blend.ron");
    let mut b = Controller::load(blend).unwrap();
    let sweep: Vec<InputFrame> = (0..1200)
        .map(|t| {
            let a = t as f32 / 150.0;
            let m = if t % 400 < 350 {
                0.5 + 0.5 * a.sin().abs()
            } else {
                0.0
            };
            InputFrame {
                stick: glam::Vec2::new(a.cos(), 1.0).normalize() * m,
                ..InputFrame::default()
            }
        })
        .collect();
    let (count, events, _) = allocations_in_ticks(&mut b, &sweep);
    assert!(events > 5, "only {events} events");
    assert_eq!(count, 0, "a blend-space tick allocated {count} times");

    // A motion-matching state, entered from and left for a clip state: it
    // searches every few ticks and when the stick swings, and jumps
    // through the inertializer, with foot locking on.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut m = Controller::load(root.join("states/locomotion_matched.ron")).unwrap();
    let matched_def = m.definition().clone();
    let (mut searches, mut jumps) = (0, 0);
    ALLOCATIONS.store(0, Ordering::SeqCst);
    for trace in ["square.ron", "reversals.ron", "figure_eight.ron"] {
        let frames: Vec<InputFrame> = Trace::load(&root.join("tests/traces").join(trace))
            .unwrap()
            .player(&matched_def.button_names(), matched_def.tick_rate())
            .unwrap()
            .collect();
        for input in &frames {
            COUNTING.store(true, Ordering::SeqCst);
            m.tick(input);
            let body = m.root_frame().compose(&m.root_motion().scaled(0.01));
            m.teleport(body);
            COUNTING.store(false, Ordering::SeqCst);
            searches += m.match_searches().len();
            jumps += m.match_searches().iter().filter(|s| s.jumped).count();
            m.clear_events();
        }
    }
    assert!(
        searches > 300 && jumps > 100,
        "{searches} searches, {jumps} jumps"
    );
    let count = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(count, 0, "a matching state's tick allocated {count} times");

    // Animation layers (an additive one and a masked override, each on a
    // button) fading in and out over locomotion, with foot locking.
    let wave = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("states/locomotion_wave.ron");
    let mut w = Controller::load(wave).unwrap();
    let def = w.definition().clone();
    let (wave_bit, look_bit) = (
        def.bindings().button_index("wave").unwrap(),
        def.bindings().button_index("look").unwrap(),
    );
    let layered: Vec<InputFrame> = frames
        .iter()
        .enumerate()
        .map(|(t, f)| {
            let buttons = f
                .buttons
                .with(wave_bit, t % 300 < 200)
                .with(look_bit, t % 170 > 40);
            InputFrame::new(f.stick, buttons)
        })
        .collect();
    let (count, events, _) = allocations_in_ticks(&mut w, &layered);
    assert!(events > 50, "only {events} events");
    assert!(w.overlays().iter().any(|o| o.weight > 0.0));
    assert_eq!(count, 0, "a layered tick allocated {count} times");

    // A caller that never clears the logs: they fill, then it counts what
    // they drop.
    let mut ticks = 0;
    COUNTING.store(true, Ordering::SeqCst);
    let full = |c: &Controller| c.dropped_events() > 0 && c.notifies().len() == EVENT_CAPACITY;
    while !full(&c) && ticks < 10_000_000 {
        for input in &frames {
            c.tick(input);
        }
        ticks += frames.len();
    }
    COUNTING.store(false, Ordering::SeqCst);
    assert_eq!(c.events().len(), EVENT_CAPACITY);
    assert_eq!(c.notifies().len(), EVENT_CAPACITY);
    assert!(c.dropped_events() > 0, "{ticks} ticks never filled the log");
    let count = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(count, 0, "a full log allocated {count} times");
    c.clear_events();
    assert_eq!((c.events().len(), c.dropped_events()), (0, 0));

    // The game's parameters: a trace that sets them, played through its
    // player, and every setter by name and by handle between ticks.
    let mut p = Controller::load(root.join("tests/states/params.ron")).unwrap();
    let params_def = p.definition().clone();
    let mut player = Trace::load(&root.join("tests/traces/params.ron"))
        .unwrap()
        .player_for(&params_def, "params.ron")
        .unwrap();
    let pace = params_def.float_parameter("pace").unwrap();
    let sprint = params_def.bool_parameter("sprint").unwrap();
    let turn = params_def.trigger("turn").unwrap();
    let mut events = 0;
    ALLOCATIONS.store(0, Ordering::SeqCst);
    COUNTING.store(true, Ordering::SeqCst);
    while let Some(input) = player.next_tick(&mut p).unwrap() {
        p.tick(&input);
        events += p.events().len();
        p.clear_events();
    }
    for k in 0..600u32 {
        let on = (k / 50).is_multiple_of(2);
        p.set_float(pace, if on { 0.9 } else { 0.1 }).unwrap();
        p.set_float("pace", if on { 0.95 } else { 0.05 }).unwrap();
        p.set_bool(sprint, !on).unwrap();
        p.set_bool("sprint", on).unwrap();
        if k.is_multiple_of(90) {
            p.fire_trigger(turn).unwrap();
            p.fire_trigger("turn").unwrap();
        }
        p.tick(&InputFrame::new(glam::Vec2::Y, Default::default()));
        events += p.events().len();
        p.clear_events();
    }
    COUNTING.store(false, Ordering::SeqCst);
    assert!(events > 20, "only {events} events");
    let count = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(count, 0, "parameters and triggers allocated {count} times");

    // What one more character costs on a shared definition: its buffers
    // and event logs (21 joints, two locked feet, nine transitions).
    BYTES.store(0, Ordering::SeqCst);
    COUNTING.store(true, Ordering::SeqCst);
    let another = Controller::new(std::sync::Arc::clone(&def));
    COUNTING.store(false, Ordering::SeqCst);
    let bytes = BYTES.load(Ordering::SeqCst) + std::mem::size_of::<Controller>();
    println!(
        "one controller of {} joints: {bytes} bytes",
        another.skeleton().len()
    );
    assert!(bytes < 96 * 1024, "a controller costs {bytes} bytes");
}
