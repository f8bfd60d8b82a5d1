//! Peak heap of parsing a generated 10 MB SignSTEP script, measured with a counting
//! allocator (kept out of the throughput bench, whose timings it would distort).
//!
//! Run: `cargo bench -p gebaar-notation --bench signstep_heap`.

use notation::signstep::{synthetic_script, SignStep};
use notation::NotationParser;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Counts live and peak heap bytes.
struct Peak;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Peak {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let now = LIVE.fetch_add(l.size(), Ordering::Relaxed) + l.size();
        PEAK.fetch_max(now, Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        LIVE.fetch_sub(l.size(), Ordering::Relaxed);
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        if n > l.size() {
            let now = LIVE.fetch_add(n - l.size(), Ordering::Relaxed) + n - l.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        } else {
            LIVE.fetch_sub(l.size() - n, Ordering::Relaxed);
        }
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static ALLOC: Peak = Peak;

const SIZE: usize = 10 << 20;

fn main() {
    let text = synthetic_script(SIZE);
    // Peak heap of one parse, over what was live before it (the text itself).
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let score = SignStep.parse("synthetic", &text).unwrap();
    let peak = PEAK.load(Ordering::Relaxed) - base;
    let kept = LIVE.load(Ordering::Relaxed) - base;
    let mut actions = 0;
    for l in &score.libraries {
        for a in &l.actions {
            a.body.for_each_action(&mut |_| actions += 1);
        }
    }
    eprintln!(
        "signstep: {:.1} MB script, {actions} actions; parse peak heap {:.1} MB, of which the finished Score keeps {:.1} MB",
        text.len() as f64 / 1e6,
        peak as f64 / 1e6,
        kept as f64 / 1e6
    );
    drop(score);
}
