//! `check`'s report of a motion-matching state: its database's size, each
//! feature group's weight, spread and means, and the search structures.

use clipgraph::machine::Definition;
use clipgraph::machine::motion_matching::MatchingState;
use clipgraph::motion_db::FeatureGroup;
use std::fmt::Write;

/// Appends the report of one matching state's database to `out`.
pub fn describe(out: &mut String, def: &Definition, m: &MatchingState) {
    let db = &m.database;
    let names: Vec<&str> = m
        .clips
        .iter()
        .map(|&c| def.clips()[c].name.as_str())
        .collect();
    let _ = writeln!(
        out,
        "               motion database: {} clips, {} frames ({} searchable, {:.1} s), {} bytes of features",
        db.clip_count(),
        db.frames(),
        db.searchable_count(),
        db.frames() as f64 * def.dt(),
        std::mem::size_of_val(db.rows())
    );
    let _ = writeln!(out, "                 clips: {}", names.join(", "));
    let _ = writeln!(
        out,
        "                 search every {} ticks, margin {}, force search {}, max speed {} m/s, halflives velocity {} s / facing {} s",
        m.interval,
        m.margin,
        if m.force_search.is_some() {
            "on"
        } else {
            "off"
        },
        m.max_speed,
        m.halflives.velocity,
        m.halflives.facing
    );
    let s = &m.steering;
    let _ = writeln!(
        out,
        "                 steering: position halflife {} s (at most {}× the clip's step), facing halflife {} s (at most {:.0}°/s more), simulation within {} m",
        s.position_halflife,
        s.speed_ratio,
        s.facing_halflife,
        s.turn_rate.to_degrees(),
        s.radius
    );
    let weights = db.config().weights;
    for group in FeatureGroup::ALL {
        let range = group.range();
        let scale = db.scales()[range.start];
        let w = weights.of(group);
        let spread = if scale > 0.0 {
            format!("{:.4}", w / scale)
        } else {
            "-".into()
        };
        let means: Vec<String> = db.means()[range]
            .iter()
            .map(|v| format!("{v:.3}"))
            .collect();
        let _ = writeln!(
            out,
            "                 {:<20} weight {:<5} spread {:<8} means ({})",
            group.name(),
            w,
            spread,
            means.join(", ")
        );
    }
    let boxes: Vec<String> = db
        .index()
        .sizes()
        .iter()
        .zip(db.index().box_counts())
        .map(|(size, n)| format!("{n} of {size}"))
        .collect();
    let _ = writeln!(
        out,
        "                 search: a tree of {} nodes; runs' boxes: {}",
        db.tree().node_count(),
        boxes.join(", ")
    );
}
