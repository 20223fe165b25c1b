use clipgraph::machine::{Controller, Trace};
fn main() {
    let mut c = Controller::load("states/games105.ron").unwrap();
    let def = c.definition().clone();
    let trace = Trace::load(std::path::Path::new("tests/traces/walk_run.ron")).unwrap();
    let mut prev = c.pose().clone();
    for (t, input) in trace.player(&def.button_names(), 60.0).unwrap().enumerate() {
        c.tick(&input);
        let p = c.pose();
        if (266..=276).contains(&t) {
            let mut line = format!("{t} {} root {:.4?} |", c.state_name(), p.root - prev.root);
            for j in 0..p.len() {
                let d = (p.rotations[j] * prev.rotations[j].inverse()).to_axis_angle().1;
                let d = if d > std::f32::consts::PI { 2.0 * std::f32::consts::PI - d } else { d };
                if j == 0 || def.skeleton.names[j].contains("torso") || def.skeleton.names[j].contains("lowerback") { line += &format!(" {}:{:.4}", def.skeleton.names[j], d); }
            }
            let mut m = clipgraph::fk::ModelPose::new(p.len());
            clipgraph::fk::local_to_model(&def.skeleton, p, &mut m);
            let h = def.skeleton.find("torso_head").unwrap();
            println!("{line} head {:.4?}", m.world_position(h));
        }
        prev = p.clone();
    }
}
