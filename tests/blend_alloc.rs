//! The per-step blend calls a controller makes allocate nothing: a counting
//! global allocator watches them.

use clipgraph::Pose;
use clipgraph::alignment::RootAlignment;
use clipgraph::blend::{
    Crossfade, DeadBlend, InertializeConfig, Inertializer, Interpolation, MotionState,
};
use glam::{DVec3, Quat, Vec3};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: defers to the system allocator, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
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

fn pose(joints: usize, angle: f32) -> Pose {
    let mut p = Pose::identity(joints);
    p.root = DVec3::new(0.3, 0.9, -1.0);
    for (j, q) in p.rotations.iter_mut().enumerate() {
        *q = Quat::from_rotation_x(angle + 0.1 * j as f32);
    }
    for t in p.translations.iter_mut().skip(1) {
        *t = Vec3::Y * 0.1;
    }
    p
}

#[test]
fn per_step_blend_calls_do_not_allocate() {
    let joints = 31;
    let mut src = MotionState::new(joints);
    let mut dst = MotionState::new(joints);
    let (a0, a1, a2) = (pose(joints, 0.0), pose(joints, 0.05), pose(joints, 0.1));
    let (b0, b1, b2) = (pose(joints, 1.0), pose(joints, 1.02), pose(joints, 1.04));
    let mut inert = Inertializer::new(joints, InertializeConfig::default()).unwrap();
    let mut interp = Interpolation::new(joints);
    let mut fade = Crossfade::new(0.3).unwrap();
    let mut dead = DeadBlend::new(joints, 0.3, 0.1).unwrap();
    let mut out = Pose::identity(joints);
    let align = RootAlignment {
        yaw: 0.7,
        pivot: DVec3::ZERO,
        shift: DVec3::X,
    };
    let mut moved = b1.clone();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    src.set_from_samples(&a0, &a1, &a2, 1.0 / 60.0);
    dst.set_from_samples(&b0, &b1, &b2, 1.0 / 60.0);
    inert.start(&src, &dst);
    for _ in 0..100 {
        inert.update(1.0 / 60.0, &b1, &mut out);
    }
    interp.start(&src, &dst, 8, 1.0 / 60.0).unwrap();
    while interp.update(&mut out) {}
    fade.start();
    while fade.update(1.0 / 60.0, &a1, &b1, &mut out) {}
    dead.start(&src);
    while dead.update(1.0 / 60.0, &b1, &mut out) {}
    out.copy_from(&b2);
    align.apply_pose(&mut moved);
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert_eq!(after, before, "per-step calls allocated");
}
