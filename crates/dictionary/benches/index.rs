//! The sign dictionary on the NGT corpus (2,203 SiGML files, from `GEBAAR_TESTDATA`,
//! default `../shared/testdata`; skipped when missing): building the index with no cache,
//! rebuilding it and writing the cache, opening it from a valid cache, and looking glosses
//! up.
//!
//! Run: `cargo bench -p gebaar-dictionary --bench index`.

use dictionary::{parse_glosses, Cache, Dictionary, GlossRef, Options};
use std::path::PathBuf;
use std::sync::OnceLock;

fn ngt() -> Option<&'static PathBuf> {
    static DIR: OnceLock<Option<PathBuf>> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::var_os("GEBAAR_TESTDATA")
            .map(PathBuf::from)
            .unwrap_or_else(|| {
                PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/testdata")
            })
            .join("notation/sigml/performs_NGT");
        dir.is_dir().then_some(dir)
    })
    .as_ref()
}

fn cache_dir() -> PathBuf {
    std::env::temp_dir().join(format!("gebaar-dictionary-bench-{}", std::process::id()))
}

fn with_cache() -> Options {
    Options {
        cache: Cache::Dir(cache_dir()),
        ..Options::default()
    }
}

fn main() {
    if ngt().is_none() {
        eprintln!("SKIPPED: the NGT corpus is missing (set GEBAAR_TESTDATA)");
        return;
    }
    divan::main();
    let _ = std::fs::remove_dir_all(cache_dir());
}

/// Walk, read and name every file; no cache read or written.
#[divan::bench(sample_count = 20)]
fn build_cold(bencher: divan::Bencher) {
    let dir = ngt().unwrap();
    let opts = Options {
        cache: Cache::Off,
        ..Options::default()
    };
    bencher.bench_local(|| {
        let d = Dictionary::open(dir, &opts).unwrap();
        assert_eq!(d.len(), 2203);
        d
    });
}

/// A stale cache: build and write the cache file (atomically).
#[divan::bench(sample_count = 20)]
fn rebuild_and_write_cache(bencher: divan::Bencher) {
    let dir = ngt().unwrap();
    let opts = with_cache();
    bencher.bench_local(|| {
        // Not a valid cache: rebuilt every time.
        let _ = std::fs::remove_dir_all(cache_dir());
        let d = Dictionary::open(dir, &opts).unwrap();
        assert!(!d.from_cache());
        d
    });
}

/// A valid cache: the stat walk, reading and checking the cache file, the lookup tables.
#[divan::bench(sample_count = 50)]
fn open_warm(bencher: divan::Bencher) {
    let dir = ngt().unwrap();
    let opts = with_cache();
    Dictionary::open(dir, &opts).unwrap();
    bencher.bench_local(|| {
        let d = Dictionary::open(dir, &opts).unwrap();
        assert!(d.from_cache());
        d
    });
}

fn dict() -> &'static Dictionary {
    static D: OnceLock<Dictionary> = OnceLock::new();
    D.get_or_init(|| {
        let opts = Options {
            cache: Cache::Off,
            ..Options::default()
        };
        Dictionary::open(ngt().unwrap(), &opts).unwrap()
    })
}

/// One gloss found.
#[divan::bench]
fn lookup_hit(bencher: divan::Bencher) {
    let d = dict();
    let g = GlossRef::new("huis");
    bencher.bench_local(|| {
        d.lookup(divan::black_box(&g))
            .unwrap()
            .path
            .as_os_str()
            .len()
    });
}

/// A three-gloss sentence parsed and looked up (GAAN is in three files of the corpus).
#[divan::bench]
fn lookup_sentence(bencher: divan::Bencher) {
    let d = dict();
    bencher.bench_local(|| {
        let g = parse_glosses(divan::black_box("HUIS BOOM GAAN@GAAN")).unwrap();
        d.lookup_all(&g).unwrap().len()
    });
}

/// A gloss not found: suggestions by edit distance over every name.
#[divan::bench]
fn lookup_miss_with_suggestions(bencher: divan::Bencher) {
    let d = dict();
    let g = GlossRef::new("HIUSWERK");
    bencher.bench_local(|| d.lookup(divan::black_box(&g)).unwrap_err());
}
