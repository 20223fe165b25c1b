//! Renders a replayed trace offscreen and checks the pictures: the character
//! is drawn where the camera looks, it moves as it walks, and the ground is
//! drawn. Skips (with a note) where no graphics adapter exists.
#![cfg(feature = "viewer")]

use clipgraph::machine::trace::TraceEvent;
use clipgraph::machine::{Trace, TracePlayer};
use clipgraph::viewer::{Gpu, HeadlessRun, Image, Simulation, demo};

const SIZE: (u32, u32) = (320, 180);

fn gpu_or_skip() -> Option<Gpu> {
    match Gpu::headless() {
        Ok(gpu) => Some(gpu),
        Err(err) => {
            skip(&format!("no GPU adapter: {err}"));
            None
        }
    }
}

/// The variable CI sets so that a test that would skip for want of a GPU,
/// Xvfb or a screenshot fails instead.
const REQUIRE_GPU: &str = "CLIPGRAPH_REQUIRE_GPU";

/// Notes that a test skips, or fails when [`REQUIRE_GPU`] is set (to
/// anything but `0`).
fn skip(why: &str) {
    let required = std::env::var(REQUIRE_GPU).is_ok_and(|v| !v.is_empty() && v != "0");
    assert!(!required, "{REQUIRE_GPU} is set, but {why}");
    eprintln!("note: skipping the rendering test: {why}");
}

/// The demo controller with `count` characters, and a trace that walks
/// along world +X for `ticks` ticks.
fn demo_run(gpu: Gpu, count: usize, ticks: u64) -> (tempfile::TempDir, HeadlessRun) {
    let dir = tempfile::tempdir().unwrap();
    let states = demo::write_demo(dir.path()).unwrap();
    let simulation = Simulation::load(&states, count).unwrap();
    let trace = Trace {
        tick_rate: 60,
        ticks,
        events: vec![TraceEvent {
            tick: 0,
            stick: (1.0, 0.0),
            buttons: vec![],
            ..TraceEvent::default()
        }],
    };
    let names = simulation.bindings().button_names();
    let player: TracePlayer = trace.player(&names, 60.0).unwrap();
    (dir, HeadlessRun::new(gpu, simulation, player, SIZE))
}

/// Whether a pixel has the bones' warm orange-brown colour.
fn is_character(p: [u8; 4]) -> bool {
    let [r, g, b, _] = p.map(i32::from);
    r > g + 20 && g > b + 15 && r > 60
}

/// The centroid and count of character pixels.
fn character_pixels(image: &Image) -> (f32, f32, usize) {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0);
    for y in 0..image.height {
        for x in 0..image.width {
            if is_character(image.pixel(x, y)) {
                sx += x as f32;
                sy += y as f32;
                n += 1;
            }
        }
    }
    (sx / n.max(1) as f32, sy / n.max(1) as f32, n)
}

#[test]
fn replayed_trace_draws_a_walking_character_on_the_ground() {
    let Some(gpu) = gpu_or_skip() else { return };
    eprintln!("rendering on {}", gpu.describe());
    let (_dir, mut run) = demo_run(gpu, 1, 120);
    run.set_follow(false);
    let first = run.render().unwrap();
    run.advance_to(60);
    let later = run.render().unwrap();

    let (x0, y0, n0) = character_pixels(&first);
    let (x1, y1, n1) = character_pixels(&later);
    let (w, h) = (SIZE.0 as f32, SIZE.1 as f32);
    assert!(
        n0 > 200 && n1 > 200,
        "character drawn: {n0} and {n1} pixels"
    );
    // The camera looks at the starting point: the character starts in the middle.
    assert!((x0 - w / 2.0).abs() < w / 6.0, "centred horizontally: {x0}");
    assert!(y0 > h * 0.2 && y0 < h * 0.8, "centred vertically: {y0}");
    // After a second of walking along +X it has moved across the screen.
    assert!(
        (x1 - x0).abs() > w / 20.0,
        "moved: {x0} -> {x1} (y {y0} -> {y1})"
    );

    // The ground: the bottom rows are neither sky nor character, and the grid
    // makes them vary.
    let sky = first.pixel(w as u32 / 2, 2);
    let bottom: Vec<[u8; 4]> = (0..SIZE.0).map(|x| first.pixel(x, SIZE.1 - 3)).collect();
    let ground = bottom
        .iter()
        .filter(|p| !is_character(**p) && **p != sky)
        .count();
    assert!(
        ground > bottom.len() * 9 / 10,
        "ground covers the bottom row"
    );
    let lightness = |p: &[u8; 4]| i32::from(p[0]) + i32::from(p[1]) + i32::from(p[2]);
    let (lo, hi) = bottom
        .iter()
        .map(lightness)
        .fold((i32::MAX, 0), |(lo, hi), l| (lo.min(l), hi.max(l)));
    assert!(
        hi - lo > 30,
        "grid lines visible on the ground ({lo}..{hi})"
    );
    assert!(sky[2] > sky[0], "sky is bluish: {sky:?}");
}

#[test]
fn many_characters_are_all_drawn() {
    let Some(gpu) = gpu_or_skip() else { return };
    let one = {
        let (_dir, mut run) = demo_run(gpu, 1, 1);
        run.camera_mut().zoom(3.0);
        character_pixels(&run.render().unwrap()).2
    };
    let Some(gpu) = gpu_or_skip() else { return };
    let (_dir, mut run) = demo_run(gpu, 9, 1);
    run.camera_mut().zoom(3.0);
    let nine = character_pixels(&run.render().unwrap()).2;
    assert!(
        nine > one * 4,
        "nine characters cover more than four times one: {one} vs {nine}"
    );
}

/// Asserts a `play --screenshot` picture is not blank: it has the
/// character, varied colours, and the overlay's dark panel.
fn assert_screenshot_not_blank(path: &std::path::Path) {
    let shown = path.display();
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{shown}: {e}"));
    let decoder = png::Decoder::new(std::io::BufReader::new(file));
    let mut reader = decoder.read_info().unwrap();
    let mut rgba = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut rgba).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgba, "{shown}");
    rgba.truncate(info.buffer_size());
    let image = Image {
        width: info.width,
        height: info.height,
        rgba,
    };
    let (_, _, character) = character_pixels(&image);
    let total = (image.width * image.height) as usize;
    assert!(
        character > total / 1000,
        "{shown}: character drawn ({character} pixels)"
    );
    let distinct: std::collections::BTreeSet<[u8; 4]> = image
        .rgba
        .chunks_exact(4)
        .map(|p| [p[0], p[1], p[2], p[3]])
        .collect();
    assert!(
        distinct.len() > 100,
        "{shown}: not a flat picture ({} colours)",
        distinct.len()
    );
    let dark = image
        .rgba
        .chunks_exact(4)
        .filter(|p| p[0] < 50 && p[1] < 50 && p[2] < 50)
        .count();
    assert!(dark > total / 200, "{shown}: the overlay panel is drawn");
}

/// Checks the screenshot named by `CLIPGRAPH_SCREENSHOT`; unset, one that
/// `clipgraph render --at` makes here of the demo (which needs a GPU).
#[test]
#[ignore = "renders with the built binary (needs a GPU adapter)"]
fn given_screenshot_is_not_blank() {
    if let Some(path) = std::env::var_os("CLIPGRAPH_SCREENSHOT") {
        assert_screenshot_not_blank(std::path::Path::new(&path));
        return;
    }
    if gpu_or_skip().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let states = demo::write_demo(dir.path()).unwrap();
    let shot = dir.path().join("render.png");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_clipgraph"))
        .arg("render")
        .arg(&states)
        .arg(dir.path().join("demo_trace.ron"))
        .args(["--at", "60", "--overlay", "-o"])
        .arg(&shot)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "clipgraph render failed: {err}");
    assert_screenshot_not_blank(&shot);
}

/// Starts Xvfb, runs `clipgraph play` on the demo with a replayed trace,
/// and checks its screenshot. Skips with a note where Xvfb is not installed.
#[test]
#[ignore = "starts Xvfb and a window (needs xvfb and Mesa)"]
fn play_under_xvfb_exits_after_ticks_with_a_screenshot() {
    use std::io::BufRead;
    use std::process::{Command, Stdio};
    let xvfb = Command::new("Xvfb")
        .args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            "1280x800x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn();
    let Ok(mut xvfb) = xvfb else {
        skip("Xvfb is not installed");
        return;
    };
    let mut display = String::new();
    let stdout = xvfb.stdout.take().unwrap();
    std::io::BufReader::new(stdout)
        .read_line(&mut display)
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let states = demo::write_demo(dir.path()).unwrap();
    let shot = dir.path().join("play.png");
    let status = Command::new(env!("CARGO_BIN_EXE_clipgraph"))
        .arg("play")
        .arg(&states)
        .arg("--replay")
        .arg(dir.path().join("demo_trace.ron"))
        .args(["--exit-after-ticks", "120", "--screenshot"])
        .arg(&shot)
        .env("DISPLAY", format!(":{}", display.trim()))
        .env("XDG_RUNTIME_DIR", dir.path())
        .status();
    xvfb.kill().unwrap();
    xvfb.wait().unwrap();
    assert!(status.unwrap().success(), "clipgraph play failed");
    assert_screenshot_not_blank(&shot);
}
