//! SignSTEP parse throughput on a generated 10 MB script (peak heap: `--bench signstep_heap`),
//! read as `gebaar` reads it (on two threads where there are two cores) and on one thread.
//!
//! Run: `cargo bench -p gebaar-notation --bench signstep`.  Target: >= 150 MB/s.

use notation::signstep::{parse_one_thread, synthetic_script, Limits, SignStep};
use notation::NotationParser;
const SIZE: usize = 10 << 20;

fn main() {
    divan::main();
}

/// As a user's file is read: split in two where the machine has two cores.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn parse_10mb(bencher: divan::Bencher) {
    let text = synthetic_script(SIZE);
    bencher
        .counter(divan::counter::BytesCount::new(text.len()))
        .bench_local(|| {
            SignStep
                .parse("synthetic", divan::black_box(&text))
                .unwrap()
        });
}

/// On one thread.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn parse_10mb_one_thread(bencher: divan::Bencher) {
    let text = synthetic_script(SIZE);
    bencher
        .counter(divan::counter::BytesCount::new(text.len()))
        .bench_local(|| {
            parse_one_thread("synthetic", divan::black_box(&text), Limits::default()).unwrap()
        });
}
