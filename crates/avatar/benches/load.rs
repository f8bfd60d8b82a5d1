//! Avatar load throughput (MB/s to the finished avatar model) and peak heap:
//! JinLOA4 in X3D XML, X3D classic and VRML97 (from `../shared/testdata`, skipped when
//! missing) and a generated 50 MB VRML97 H-Anim avatar with dense meshes.
//! Run: `cargo bench -p gebaar-avatar --bench load`.  Targets: >= 150 MB/s; the default
//! avatar in <= 10 ms.

use avatar::{load_path, Limits};
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Counts peak heap, only while `COUNTING` is set (so timings run at full speed).
struct Peak;
static COUNTING: AtomicBool = AtomicBool::new(false);
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Peak {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            let now = LIVE.fetch_add(l.size(), Ordering::Relaxed) + l.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        if COUNTING.load(Ordering::Relaxed) {
            LIVE.fetch_sub(
                l.size().min(LIVE.load(Ordering::Relaxed)),
                Ordering::Relaxed,
            );
        }
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static ALLOC: Peak = Peak;

fn testdata() -> PathBuf {
    std::env::var_os("GEBAAR_TESTDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/testdata")
        })
}

const JIN: [&str; 3] = [
    "avatars/x3d/jin/JinLOA4.x3d",
    "avatars/x3d/jin/JinLOA4.scaled1.x3dv",
    "avatars/vrml/jin_hybrid/JinLOA4_new_graal.wrl",
];

fn synthetic_path() -> PathBuf {
    let p = std::env::temp_dir().join("gebaar-bench-synthetic-50mb.wrl");
    if !p.is_file() {
        std::fs::write(&p, avatar::synthetic::vrml(50 << 20, 4)).unwrap();
    }
    p
}

fn main() {
    // Peak heap of one load of each file, over the file's own size.
    let mut files: Vec<PathBuf> = JIN
        .iter()
        .map(|p| testdata().join(p))
        .filter(|p| p.is_file())
        .collect();
    if files.is_empty() {
        eprintln!(
            "SKIPPED: JinLOA4 files: test data folder {} is missing",
            testdata().display()
        );
    }
    files.push(synthetic_path());
    for f in &files {
        let size = std::fs::metadata(f).unwrap().len();
        LIVE.store(0, Ordering::Relaxed);
        PEAK.store(0, Ordering::Relaxed);
        COUNTING.store(true, Ordering::Relaxed);
        let (a, _) =
            load_path(f, Limits::default()).unwrap_or_else(|(d, _)| panic!("{}: {d}", f.display()));
        COUNTING.store(false, Ordering::Relaxed);
        eprintln!(
            "{}: {:.2} MB, {} joints, {} triangles; peak heap {:.1} MB",
            f.file_name().unwrap().to_string_lossy(),
            size as f64 / 1e6,
            a.skeleton.len(),
            a.triangle_count(),
            PEAK.load(Ordering::Relaxed) as f64 / 1e6
        );
    }
    divan::main();
}

fn bench_file(bencher: divan::Bencher, path: PathBuf) {
    if !path.is_file() {
        eprintln!("SKIPPED: {} is missing", path.display());
        return;
    }
    let size = std::fs::metadata(&path).unwrap().len() as usize;
    bencher
        .counter(divan::counter::BytesCount::new(size))
        .bench(|| {
            load_path(&path, Limits::default())
                .map(|(a, _)| a.triangle_count())
                .unwrap_or(0)
        });
}

#[divan::bench(sample_count = 10, sample_size = 1)]
fn jin_x3d_xml(b: divan::Bencher) {
    bench_file(b, testdata().join(JIN[0]));
}

#[divan::bench(sample_count = 10, sample_size = 1)]
fn jin_x3d_classic(b: divan::Bencher) {
    bench_file(b, testdata().join(JIN[1]));
}

#[divan::bench(sample_count = 10, sample_size = 1)]
fn jin_vrml97(b: divan::Bencher) {
    bench_file(b, testdata().join(JIN[2]));
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn synthetic_vrml_50mb(b: divan::Bencher) {
    bench_file(b, synthetic_path());
}

/// The embedded default avatar, from its glTF asset to the finished model (target: at most
/// 10 ms, docs/performance.md).
#[divan::bench(sample_count = 20, sample_size = 1)]
fn default_avatar(b: divan::Bencher) {
    b.bench(|| divan::black_box(avatar::default_avatar::default_avatar()));
}
