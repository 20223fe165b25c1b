fn main() {
    for name in ["motion_walking", "motion_running", "idle"] {
        let clip = clipgraph::bvh::read_file(format!("../shared/mocap/games105/{name}.bvh")).unwrap();
        let n = clip.frame_count();
        let d = |a: usize, b: usize| -> f32 {
            clip.rotations(a).iter().zip(clip.rotations(b)).skip(1).map(|(p, q)| p.angle_between(*q)).fold(0.0, f32::max)
        };
        let best = (1..n).map(|k| (d(0, k), k)).filter(|x| x.1 > n / 2).fold((f32::MAX, 0), |a, b| if b.0 < a.0 { b } else { a });
        println!("{name}: n={n} d(0,n-1)={:.3} d(0,n-2)={:.3} best match of frame 0 in 2nd half: frame {} ({:.3}); d(1, n-1)={:.3}", d(0, n - 1), d(0, n - 2), best.1, best.0, d(1, n-1));
    }
}
