//! `clipgraph check STATES.ron`: validate a states file and print its graph.

use super::CliError;
use clipgraph::machine::bindings::ButtonInput;
use clipgraph::machine::blend_space::BlendSpace;
use clipgraph::machine::{BlendSpec, Definition, ParameterSource};
use clipgraph::machine::{SearchWindow, min_self_jump};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The states file, or a baked one (`clipgraph bake`).
    pub states: PathBuf,
}

/// Loads the file (reporting every problem with its position) and prints
/// the states (with their blend spaces), each clip's events, the clips that
/// are mirrors of others, the transitions and the best cost each can reach.
pub fn run(args: Args) -> Result<(), CliError> {
    let def = Definition::open(&args.states).map_err(|e| CliError::Input(e.to_string()))?;
    print!("{}", describe(&def));
    Ok(())
}

/// The report `check` prints.
/// A blend space's axis: its parameter, smoothing, and each clip's place
/// and sync markers.
fn describe_blend_space(out: &mut String, def: &Definition, space: &BlendSpace) {
    let name = |p: usize| def.parameters()[p].name.as_str();
    let axes = match space.parameter_y {
        Some(y) => format!(
            "2D blend space on (\"{}\", \"{}\"), {} triangles",
            name(space.parameter),
            name(y),
            space.triangles.len()
        ),
        None => format!("blend space on \"{}\"", name(space.parameter)),
    };
    let _ = writeln!(
        out,
        "               {axes} (smoothing {} s), synced on {} marker(s) per cycle:",
        space.smoothing,
        space.members[0].sync.segments()
    );
    for m in &space.members {
        let clip = &def.clips()[m.clip];
        let markers: Vec<String> = m.sync.markers().iter().map(|f| format!("{f:.0}")).collect();
        let at = match space.parameter_y {
            Some(_) => format!("({}, {})", m.position.x, m.position.y),
            None => m.position.x.to_string(),
        };
        let _ = writeln!(
            out,
            "                 at {at:<10} {:<20} {:>4} frames, markers at frames {}",
            clip.name,
            clip.frames(),
            markers.join(", ")
        );
    }
}

fn describe(def: &Definition) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{}: ok, {} joints, {} Hz, initial state \"{}\"",
        def.path().display(),
        def.skeleton().len(),
        def.tick_rate(),
        def.states()[def.initial()].name
    );
    let _ = writeln!(out, "states:");
    for s in def.states() {
        let clip = &def.clips()[s.clip];
        let _ = writeln!(
            out,
            "  {:<12} clip {:<20} {:>4} frames{}, speed {}, root motion {}, steer {}",
            s.name,
            if s.matching.is_some() {
                "(database below)"
            } else {
                clip.name.as_str()
            },
            clip.frames(),
            if clip.looping { ", looping" } else { "" },
            s.speed,
            on_off(s.root_motion),
            on_off(s.steer)
        );
        if let Some(space) = &s.blend {
            describe_blend_space(&mut out, def, space);
        }
        if let Some(m) = &s.matching {
            super::check_matching::describe(&mut out, def, m);
        }
    }
    let _ = writeln!(out, "clip events (notifies, at frame and second):");
    for clip in def.clips() {
        let markers: Vec<String> = clip
            .markers
            .iter()
            .map(|m| {
                format!(
                    "{}@{} ({:.3} s)",
                    m.name,
                    m.frame,
                    m.frame as f64 * def.dt()
                )
            })
            .collect();
        let listed = if markers.is_empty() {
            "none".to_string()
        } else {
            markers.join(", ")
        };
        let _ = writeln!(out, "  {:<20} {listed}", clip.name);
    }
    let mirrors: Vec<String> = def
        .clips()
        .iter()
        .filter_map(|c| Some(format!("{} (of {})", c.name, c.mirror_of.as_ref()?)))
        .collect();
    if !mirrors.is_empty() {
        let _ = writeln!(out, "mirrored clips: {}", mirrors.join(", "));
    }
    if !def.parameters().is_empty() {
        let _ = writeln!(out, "parameters:");
    }
    for (i, p) in def.parameters().iter().enumerate() {
        let _ = writeln!(
            out,
            "  {:<12} {:<7} {}{}",
            p.name,
            p.source.kind().to_string(),
            parameter_text(def, &p.source),
            parameter_keys(def, i)
        );
    }
    if let Some(f) = def.foot_locking() {
        let names: Vec<&str> = f.feet.iter().map(|k| k.name.as_str()).collect();
        let _ = writeln!(
            out,
            "foot locking: {} (release beyond {} m or {}% of the leg, blend out {} s)",
            names.join(", "),
            f.release_distance,
            f.reach * 100.0,
            f.blend_out
        );
    }
    write_layers(&mut out, def);
    let _ = writeln!(out, "transitions (in evaluation order):");
    for t in def.transitions() {
        let from = t.from.map_or("*", |f| def.states()[f].name.as_str());
        let to = &def.states()[t.to];
        let _ = writeln!(
            out,
            "  {from} -> {} priority {} blend {} max wait {} frames, entry {}..{}, wait penalty {} × matrix spread",
            to.name,
            t.priority,
            blend_text(&t.blend),
            t.max_wait_frames,
            t.entry.0,
            t.entry.1,
            t.wait_penalty
        );
        for (s, state) in def.states().iter().enumerate() {
            if !t.from.map_or(s != t.to, |f| f == s) {
                continue;
            }
            let Some(m) = def.matrix(state.clip, to.clip) else {
                continue;
            };
            let source = &def.clips()[state.clip];
            let last = source.frames() - 1;
            // The controller's own search, over every frame it may leave
            // from, waiting free: the best pair it can ever pick.
            let window = SearchWindow {
                first_source: 0,
                look_ahead: last.max(1) - 1,
                source_frames: last.max(1),
                source_looping: source.looping,
                entry: t.entry,
                seconds_per_frame: def.dt(),
                wait_penalty: 0.0,
                min_jump: if state.clip == to.clip {
                    min_self_jump(def.tick_rate(), source.frames())
                } else {
                    0
                },
            };
            let best = window
                .best(|i, j| m.cost(i, j).unwrap_or(f32::INFINITY))
                .filter(|c| c.matrix_cost.is_finite())
                .map(|c| (c.matrix_cost, c.source_frame, c.target_frame));
            if let Some((c, i, j)) = best {
                let _ = writeln!(
                    out,
                    "      from {:<12} best cost {c:.4} at {} frame {i} -> {} frame {j}",
                    state.name,
                    def.clips()[state.clip].name,
                    def.clips()[to.clip].name
                );
            }
        }
    }
    out
}

/// Where a parameter comes from, in words.
fn parameter_text(def: &Definition, source: &ParameterSource) -> String {
    match *source {
        ParameterSource::StickMagnitude => "stick magnitude".into(),
        ParameterSource::StickAngle => "stick angle from the facing, degrees".into(),
        ParameterSource::Button(b) => format!("button \"{}\"", def.button_names()[b]),
        ParameterSource::Float { default, min, max } => {
            let range = match (min.is_finite(), max.is_finite()) {
                (false, false) => String::new(),
                _ => format!(", range {min} to {max}"),
            };
            format!("set by the game, default {default}{range}")
        }
        ParameterSource::Bool { default } => {
            format!("set by the game, default {}", on_off(default))
        }
        ParameterSource::Trigger => "fired by the game".into(),
    }
}

/// The keys and gamepad buttons bound to parameter `index`, if any.
fn parameter_keys(def: &Definition, index: usize) -> String {
    let keys: Vec<String> = def
        .bindings()
        .parameters
        .iter()
        .filter(|b| b.parameter == index)
        .flat_map(|b| &b.sources)
        .map(|s| match s {
            ButtonInput::Key(k) => k.clone(),
            ButtonInput::Gamepad(g) => format!("{g:?}"),
        })
        .collect();
    if keys.is_empty() {
        String::new()
    } else {
        format!("; pressed by {}", keys.join(", "))
    }
}

fn on_off(b: bool) -> &'static str {
    if b { "on" } else { "off" }
}

fn blend_text(b: &BlendSpec) -> String {
    match b {
        BlendSpec::Cut => "cut".into(),
        BlendSpec::Crossfade { duration } => format!("crossfade {duration} s"),
        BlendSpec::Inertialize(c) => format!("inertialize {:?}/{:?}", c.root, c.joints),
        BlendSpec::Dead { duration, halflife } => {
            format!("dead blend {duration} s, velocity halflife {halflife} s")
        }
    }
}

/// The animation layers (`layers:`): mode, weight, states and mask (the
/// joints it moves, with their weights where not 1).
fn write_layers(out: &mut String, def: &Definition) {
    use clipgraph::machine::overlay::OverlayWeight;
    if def.overlays().is_empty() {
        return;
    }
    let _ = writeln!(out, "layers (bottom first):");
    for o in def.overlays() {
        let weight = match o.weight {
            OverlayWeight::Parameter(p) => format!("parameter {}", def.parameters()[p].name),
            OverlayWeight::Constant(w) => format!("constant {w}"),
        };
        let reference = o
            .reference
            .map(|c| format!(", reference {} frame 0", def.clips()[c].name))
            .unwrap_or_default();
        let _ = writeln!(
            out,
            "  {:<12} {}, weight {weight} (smoothing {} s){reference}",
            o.name,
            o.mode.name(),
            o.smoothing
        );
        for (k, s) in o.states.iter().enumerate() {
            let initial = if k == o.initial { " (initial)" } else { "" };
            let clip = &def.clips()[s.clip].name;
            let _ = writeln!(
                out,
                "      state {:<10} clip {clip}, speed {}{initial}",
                s.name, s.speed
            );
        }
        for t in &o.transitions {
            let from = t.from.map_or("*", |f| o.states[f].name.as_str());
            let blend = if t.duration > 0.0 {
                format!("crossfade {} s", t.duration)
            } else {
                "cut".to_owned()
            };
            let _ = writeln!(out, "      {from} -> {} {blend}", o.states[t.to].name);
        }
        let names: Vec<String> = o
            .mask
            .joints
            .iter()
            .map(|&j| {
                let name = &def.skeleton().names[j];
                match o.mask.weights[j] {
                    1.0 => name.clone(),
                    w => format!("{name} ×{w}"),
                }
            })
            .collect();
        let _ = writeln!(
            out,
            "      mask: {} joints: {}",
            o.mask.joints.len(),
            names.join(", ")
        );
    }
}
