//! `clipgraph check` and `clipgraph replay` on the project's own controller.

mod common;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn os(p: &Path) -> &std::ffi::OsStr {
    p.as_os_str()
}

#[test]
fn check_prints_states_transitions_and_best_costs() {
    let states = root().join("states/locomotion.ron");
    let (code, out, err) = common::run_cli(&["check".as_ref(), os(&states)]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("ok, 22 joints, 60 Hz, initial state \"idle\""),
        "{out}"
    );
    for line in [
        "idle         clip idle",
        "walk         clip walk",
        "run          clip run",
        "turn_left    clip walk_turn_left",
    ] {
        assert!(out.contains(line), "{out}");
    }
    assert!(
        out.contains("walk -> run priority 1 blend inertialize"),
        "{out}"
    );
    assert!(out.contains("* -> idle priority 2"), "{out}");
    // Each clip's events: the footsteps its contacts make, at frame and
    // second; the idle stands and has none.
    assert!(out.contains("clip events (notifies"), "{out}");
    assert!(out.contains("  idle                 none"), "{out}");
    assert!(
        out.contains(
            "  walk                 footstep_right@16 (0.267 s), footstep_left@48 (0.800 s)"
        ),
        "{out}"
    );
    let costs = out.matches(" best cost ").count();
    // One line per (source state, transition): 4 for "*" → idle (walk, run
    // and the two turns), 7 others.
    assert_eq!(costs, 11, "{out}");
}

#[test]
fn replay_writes_motion_timeline_and_hash() {
    let dir = tempfile::tempdir().unwrap();
    let (bvh, json) = (dir.path().join("out.bvh"), dir.path().join("timeline.json"));
    let states = root().join("states/locomotion.ron");
    let trace = root().join("tests/traces/walk_run.ron");
    let (code, out, err) = common::run_cli(&[
        "replay".as_ref(),
        os(&states),
        os(&trace),
        "-o".as_ref(),
        os(&bvh),
        "--timeline".as_ref(),
        os(&json),
    ]);
    assert_eq!(code, 0, "{err}");
    let hash_line = out.lines().last().unwrap();
    assert!(
        hash_line.starts_with("hash: ") && hash_line.len() == 6 + 16,
        "{out}"
    );
    // --hash prints the same line alone.
    let (_, only, _) = common::run_cli(&[
        "replay".as_ref(),
        os(&states),
        os(&trace),
        "--hash".as_ref(),
    ]);
    assert_eq!(only.trim(), hash_line);

    // The motion: one frame per tick, and the world root walks its path.
    let clip = clipgraph::bvh::read_file(&bvh).unwrap();
    assert_eq!(clip.frame_count(), 900);
    let travel = clip.root_position(899) - clip.root_position(0);
    assert!(travel.z > 10.0, "walked {travel:?}");

    // The timeline: the keys the issue names, seams on finished transitions.
    let timeline: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let all = timeline.as_array().unwrap();
    // Foot locks and releases: their own three keys, in tick order with the
    // rest.
    let feet: Vec<&serde_json::Value> = all
        .iter()
        .filter(|e| e["event"] == "foot_lock" || e["event"] == "foot_unlock")
        .collect();
    assert!(feet.len() >= 4, "the feet lock as the character walks");
    for e in &feet {
        assert!(e["tick"].is_u64() && e["foot"].is_string(), "{e}");
    }
    // Notifies: the footsteps, with their clip and frame.
    let notifies: Vec<&serde_json::Value> = all.iter().filter(|e| e["event"] == "notify").collect();
    assert!(notifies.len() >= 10, "the character steps as it walks");
    for e in &notifies {
        assert_eq!(e.as_object().unwrap().len(), 6, "{e}");
        assert!(e["tick"].is_u64() && e["frame"].is_u64(), "{e}");
        assert!(e["name"].as_str().unwrap().starts_with("footstep_"), "{e}");
        assert!(e["state"].is_string() && e["clip"].is_string(), "{e}");
    }
    assert!(
        notifies
            .iter()
            .any(|e| e["name"] == "footstep_left" && e["clip"] == "walk")
    );
    let ticks: Vec<u64> = all.iter().map(|e| e["tick"].as_u64().unwrap()).collect();
    assert!(ticks.windows(2).all(|w| w[0] <= w[1]), "in tick order");
    let entries: Vec<&serde_json::Value> = all
        .iter()
        .filter(|e| !feet.contains(e) && !notifies.contains(e))
        .collect();
    assert!(entries.len() >= 12);
    for e in &entries {
        for key in [
            "tick",
            "event",
            "from",
            "to",
            "source_frame",
            "target_frame",
            "cost",
            "blend",
        ] {
            assert!(e.get(key).is_some(), "{key} missing in {e}");
        }
        if e["event"] == "finished" {
            let seam = &e["seam"];
            assert!(seam["acceleration_change"].as_f64().unwrap() > 0.0, "{e}");
            assert!(e["floor"]["acceleration_change"].is_number(), "{e}");
        }
    }
    let events: Vec<&str> = entries
        .iter()
        .map(|e| e["event"].as_str().unwrap())
        .collect();
    assert_eq!(&events[..3], ["requested", "started", "finished"]);
}

#[test]
fn replay_rejects_unknown_buttons_in_traces() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("t.ron");
    std::fs::write(&trace, "Trace(tick_rate: 60, ticks: 10, events: [(tick: 0, stick: (0.0, 1.0), buttons: [\"jump\"])])").unwrap();
    let states = root().join("states/locomotion.ron");
    let (code, _, err) = common::run_cli(&["replay".as_ref(), os(&states), os(&trace)]);
    assert_eq!(code, 1);
    assert!(
        err.contains("unknown button \"jump\"; the states file binds: run"),
        "{err}"
    );
}

/// glibc picks its `sin`, `exp`, `atan` code at run time (FMA or SSE2);
/// `GLIBC_TUNABLES` can switch the FMA and AVX2 paths off, as on an older
/// processor. The replay gives the same poses either way. (Elsewhere than
/// glibc the variable is ignored and the two runs are the same run.)
#[test]
fn replay_hash_is_the_same_on_glibcs_fma_and_sse2_paths() {
    let states = root().join("states/locomotion.ron");
    let trace = root().join("tests/traces/toggling.ron");
    let hash = |tunables: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_clipgraph"))
            .arg("replay")
            .args([os(&states), os(&trace)])
            .arg("--hash")
            .env("GLIBC_TUNABLES", tunables)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let native = hash("");
    assert!(native.starts_with("hash: "), "{native}");
    assert_eq!(hash("glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F"), native);
}

/// `check` prints for every self-transition a pair the controller could
/// pick: never closer than the shortest jump, counted around the loop.
#[test]
#[ignore = "needs ../shared/mocap"]
fn check_prints_only_pairs_the_controller_could_pick() {
    let states = Path::new(env!("CARGO_MANIFEST_DIR")).join("states/games105.ron");
    let (code, out, err) = common::run_cli(&[os(Path::new("check")), os(&states)]);
    assert_eq!(code, 0, "{err}");
    let def = clipgraph::machine::load::load(&states).unwrap();
    let mut self_pairs = 0;
    for line in out.lines().filter(|l| l.contains("best cost")) {
        // "from S best cost C at A frame I -> B frame J"
        let words: Vec<&str> = line.split_whitespace().collect();
        let (a, i, b, j) = (words[6], words[8], words[10], words[12]);
        if a != b {
            continue;
        }
        self_pairs += 1;
        let clip = def.clips().iter().find(|c| c.name == a).unwrap();
        let period = clip.frames() - 1;
        let (i, j): (usize, usize) = (i.parse().unwrap(), j.parse().unwrap());
        let apart = if clip.looping {
            i.abs_diff(j).min(period - i.abs_diff(j) % period)
        } else {
            i.abs_diff(j)
        };
        let shortest = clipgraph::machine::min_self_jump(def.tick_rate(), clip.frames());
        assert!(
            apart >= shortest,
            "{line}: {apart} < {shortest} frames apart"
        );
    }
    assert!(self_pairs >= 2, "games105 has self-loops:\n{out}");
}
