//! SignSTEP parse throughput on a generated 10 MB script (peak heap: `--bench signstep_heap`).
//!
//! Run: `cargo bench -p gebaar-notation --bench signstep`.  Target: >= 150 MB/s.

use notation::signstep::{synthetic_script, SignStep};
use notation::NotationParser;
const SIZE: usize = 10 << 20;

fn main() {
    divan::main();
}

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
