//! Sampling allocates nothing: counted with a global allocator in this test binary, per
//! thread (the test harness allocates on its own threads meanwhile).

use animator::{compile, CompileOptions, LimitTable};
use hanim::Skeleton;
use notation::signstep::SignStep;
use notation::NotationParser;
use std::alloc::{GlobalAlloc, Layout, System};

struct Counting;

thread_local! {
    /// Allocations made by this thread.
    static MINE: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

fn count() {
    let _ = MINE.try_with(|c| c.set(c.get() + 1));
}

/// This thread's allocations so far.
fn allocations() -> usize {
    MINE.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

#[test]
fn sampling_does_not_allocate() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/signs/home.signstep.xml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let score = SignStep.parse("home", &text).unwrap();
    let skeleton = Skeleton::loa4();
    let limits = LimitTable::anatomical();
    let tl = compile(
        &score,
        &skeleton,
        &CompileOptions {
            limits: Some(&limits),
            action: None,
            ..Default::default()
        },
    )
    .unwrap();
    let mut pose = skeleton.neutral_pose();
    let mut world = vec![hanim::Affine3A::IDENTITY; skeleton.len()];
    let before = allocations();
    for i in 0..1000 {
        tl.sample(i as f64 * 0.004, &mut pose);
        skeleton.world_transforms(&pose, &mut world);
    }
    let after = allocations();
    assert_eq!(after - before, 0, "sampling allocated");
}

/// A resolved SiGML sign (keyed curves from the goals) samples without allocating too.
#[test]
fn sampling_a_resolved_sigml_sign_does_not_allocate() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/signs/think.sigml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let score = notation::sigml::Sigml.parse("think", &text).unwrap();
    let a = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&a);
    let limits = LimitTable::anatomical();
    let tl = compile(
        &score,
        &a.skeleton,
        &CompileOptions {
            limits: Some(&limits),
            action: None,
            body: Some(&body),
        },
    )
    .unwrap();
    assert!(!tl.goal_report().contacts.is_empty());
    let mut pose = a.skeleton.neutral_pose();
    let mut world = vec![hanim::Affine3A::IDENTITY; a.skeleton.len()];
    let before = allocations();
    for i in 0..1000 {
        tl.sample(i as f64 * 0.0015, &mut pose);
        a.skeleton.world_transforms(&pose, &mut world);
    }
    let after = allocations();
    assert_eq!(after - before, 0, "sampling allocated");
}
