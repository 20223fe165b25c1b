//! The two curves inertialization decays an offset with, printed as CSV:
//! a critically damped spring (Holden) and Bollo's quintic, from the same
//! start (offset 1, moving away from zero at 2 per second).
//!
//! ```text
//! cargo run --example inertialize_curve > curves.csv
//! ```

use clipgraph_runtime::blend::decay::{critical_spring, polynomial, quintic, spring_damping};
use glam::Vec3;

fn main() {
    let (x0, v0) = (1.0f32, 2.0f32);
    let halflife = 0.1;
    let duration = 0.4;
    let damping = spring_damping(halflife);
    // The quintic's coefficients, `x(t) = Σ c[k] tᵏ`, ending at `duration`.
    let (coefficients, ends) = quintic(x0, v0, 0.0, duration, false);
    let c = coefficients.map(Vec3::splat);
    println!("t,spring,quintic");
    for step in 0..=50 {
        let t = step as f32 * 0.01;
        let (spring, _, _) = critical_spring(Vec3::splat(x0), Vec3::splat(v0), damping, t);
        let quintic = polynomial(&c, t, Vec3::splat(ends));
        println!("{t:.2},{:.6},{:.6}", spring.x, quintic.x);
    }
}
