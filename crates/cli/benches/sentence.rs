//! A 20-sign NGT sentence from gloss text to its first sampled pose on the default avatar,
//! as `--gloss … --dictionary` runs it (one thread): the glosses parsed, each looked up in
//! the dictionary (opened with a valid cache, or already open as an embedding program
//! holds it), its file read and parsed, the sentence composed, its transitions measured
//! and the sentence compiled again, and the pose at time 0 sampled.  Needs the NGT corpus
//! ($GEBAAR_TESTDATA, default ../shared/testdata).
//!
//! ```sh
//! cargo bench -p gebaar --bench sentence
//! ```

use animator::{CompileOptions, LimitTable};
use notation::sentence::Part;
use std::path::PathBuf;

const SENTENCE: &str = "HUIS BOOM GAAN@GAAN AUTO FIETS KOFFIE HALLO WERKEN MOEDER VADER WATER BOEK SCHOOL ETEN@ETEN DRINKEN@DRINKEN SLAPEN LOPEN HOND MORGEN VANDAAG";

fn ngt() -> Option<PathBuf> {
    let d = std::env::var_os("GEBAAR_TESTDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/testdata")
        })
        .join("notation/sigml/performs_NGT");
    d.is_dir().then_some(d)
}

fn options(cache: &std::path::Path) -> dictionary::Options {
    dictionary::Options {
        cache: dictionary::Cache::Dir(cache.to_path_buf()),
        ..Default::default()
    }
}

fn sentence(
    dict: &dictionary::Dictionary,
    avatar: &avatar::Avatar,
    body: &hanim::Body,
    limits: &LimitTable,
) -> f32 {
    use notation::NotationParser;
    let glosses = dictionary::parse_glosses(SENTENCE).unwrap();
    let mut parts = Vec::new();
    for (word, g) in glosses.iter().enumerate() {
        let e = dict.lookup(g).unwrap();
        let text = std::fs::read_to_string(&e.path).unwrap();
        let name = e.path.display().to_string();
        let score = notation::sigml::Sigml.parse(&name, &text).unwrap();
        let (li, ai) = score.find_action(&e.action, e.library.as_deref()).unwrap();
        parts.push(Part {
            gloss: g.to_string(),
            word,
            body: score.libraries[li].actions[ai].body.clone(),
        });
    }
    let opts = CompileOptions {
        limits: Some(limits),
        action: None,
        body: Some(body),
    };
    let s =
        animator::sentence::compile_sentence(&parts, "--gloss", &avatar.skeleton, &opts).unwrap();
    let mut pose = avatar.skeleton.neutral_pose();
    s.timeline.sample(0.0, &mut pose);
    pose.rotations[0].w
}

fn main() {
    let Some(dir) = ngt() else {
        eprintln!("SKIPPED: the NGT corpus is missing (set GEBAAR_TESTDATA)");
        return;
    };
    let cache = std::env::temp_dir().join(format!("gebaar-bench-cache-{}", std::process::id()));
    // Warm the cache.
    dictionary::Dictionary::open(&dir, &options(&cache)).unwrap();
    let avatar = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&avatar);
    let limits = LimitTable::anatomical();
    let runs = 15;
    // Where the time goes: the parts read, and one compile of the composed sentence.
    let glosses = dictionary::parse_glosses(SENTENCE).unwrap();
    let held0 = dictionary::Dictionary::open(&dir, &options(&cache)).unwrap();
    let mut read_ms = Vec::new();
    let mut compile_ms = Vec::new();
    for _ in 0..runs {
        use notation::NotationParser;
        let t = std::time::Instant::now();
        let mut parts = Vec::new();
        for (word, g) in glosses.iter().enumerate() {
            let e = held0.lookup(g).unwrap();
            let text = std::fs::read_to_string(&e.path).unwrap();
            let score = notation::sigml::Sigml
                .parse(&e.path.display().to_string(), &text)
                .unwrap();
            let (li, ai) = score.find_action(&e.action, e.library.as_deref()).unwrap();
            parts.push(Part {
                gloss: g.to_string(),
                word,
                body: score.libraries[li].actions[ai].body.clone(),
            });
        }
        read_ms.push(t.elapsed().as_secs_f64() * 1e3);
        let t = std::time::Instant::now();
        let (score, _) = notation::sentence::compose(&parts, None, "s");
        let opts = CompileOptions {
            limits: Some(&limits),
            action: None,
            body: Some(&body),
        };
        std::hint::black_box(animator::compile(&score, &avatar.skeleton, &opts).unwrap());
        compile_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let mut open_and_play = Vec::new();
    let mut play = Vec::new();
    let mut open_only = Vec::new();
    let held = dictionary::Dictionary::open(&dir, &options(&cache)).unwrap();
    assert!(held.from_cache());
    for _ in 0..runs {
        let t = std::time::Instant::now();
        let d = dictionary::Dictionary::open(&dir, &options(&cache)).unwrap();
        open_only.push(t.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(sentence(&d, &avatar, &body, &limits));
        open_and_play.push(t.elapsed().as_secs_f64() * 1e3);
        let t = std::time::Instant::now();
        std::hint::black_box(sentence(&held, &avatar, &body, &limits));
        play.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("20-sign sentence, gloss text to first sampled pose (median of {runs}, one thread, load {}):", load.split_whitespace().next().unwrap_or("?"));
    println!(
        "  dictionary opened (valid cache) + sentence: {:8.1} ms  (target ≤ 30 ms)",
        med(&mut open_and_play)
    );
    println!(
        "  dictionary already open + sentence:        {:8.1} ms",
        med(&mut play)
    );
    println!(
        "  of which opening the dictionary:           {:8.1} ms",
        med(&mut open_only)
    );
    println!(
        "  reading the 20 signs (lookup, read, parse): {:7.1} ms",
        med(&mut read_ms)
    );
    println!(
        "  one compile of the composed sentence:      {:8.1} ms",
        med(&mut compile_ms)
    );
    let _ = std::fs::remove_dir_all(&cache);
}
