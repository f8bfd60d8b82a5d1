//! A short, deterministic fuzz run of the HamNoSys grammar for CI (the long runs use the
//! `hamnosys` cargo-fuzz target, see docs/fuzzing.md): symbol strings from our examples
//! and the Algerian corpus are mutated symbol by symbol (inserted, deleted, replaced,
//! duplicated, brackets added, cut short), read as HamNoSys text, compiled on a body and
//! sampled; nothing may panic, every failure carries an error with a line and column, and
//! every sampled rotation is finite.

use animator::{compile, CompileOptions, LimitTable};
use notation::sigml::hns::tokens::SYMBOLS;
use notation::NotationParser;
use std::path::{Path, PathBuf};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Symbol strings (names) to start from.
fn seeds() -> Vec<Vec<String>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut out = Vec::new();
    let text = std::fs::read_to_string(root.join("examples/signs/signs.hns")).unwrap();
    for l in notation::hamnosys::lines(&text) {
        out.push(
            l.string
                .split([' ', ','])
                .filter(|w| !w.is_empty())
                .map(|w| {
                    if w.starts_with("ham") {
                        w.to_string()
                    } else {
                        format!("ham{w}")
                    }
                })
                .collect(),
        );
    }
    let alsl = std::env::var_os("GEBAAR_TESTDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("../shared/testdata"))
        .join("notation/sigml/algerian_ALSL");
    if let Ok(dir) = std::fs::read_dir(&alsl) {
        let mut files: Vec<PathBuf> = dir.map(|e| e.unwrap().path()).collect();
        files.sort();
        for f in files
            .iter()
            .filter(|f| f.extension().is_some_and(|e| e == "sigml"))
            .take(120)
        {
            let t = std::fs::read_to_string(f).unwrap();
            let manual = t
                .split("<hamnosys_manual>")
                .nth(1)
                .and_then(|m| m.split("</hamnosys_manual>").next())
                .unwrap_or("");
            out.push(
                manual
                    .split('<')
                    .filter_map(|e| e.split("/>").next())
                    .map(str::trim)
                    .filter(|n| n.starts_with("ham"))
                    .map(str::to_string)
                    .collect(),
            );
        }
    } else {
        eprintln!(
            "note: {} is missing; mutating our examples only",
            alsl.display()
        );
    }
    out
}

fn mutate(rng: &mut Rng, s: &[String]) -> Vec<String> {
    let names: Vec<&str> = SYMBOLS.symbols.iter().map(|s| s.name).collect();
    let brackets = [
        "hamparbegin",
        "hamparend",
        "hamseqbegin",
        "hamseqend",
        "hamplus",
        "hambetween",
        "hamfusionbegin",
        "hamfusionend",
    ];
    let mut v = s.to_vec();
    for _ in 0..1 + rng.below(4) {
        let i = rng.below(v.len() + 1);
        match rng.below(6) {
            0 => v.insert(i, names[rng.below(names.len())].to_string()),
            1 if !v.is_empty() => {
                v.remove(i.min(v.len() - 1));
            }
            2 if !v.is_empty() => {
                let j = i.min(v.len() - 1);
                v[j] = names[rng.below(names.len())].to_string();
            }
            3 if !v.is_empty() => {
                let j = i.min(v.len() - 1);
                let n = rng.below(4);
                let x = v[j].clone();
                for _ in 0..n {
                    v.insert(j, x.clone());
                }
            }
            4 => v.insert(i, brackets[rng.below(brackets.len())].to_string()),
            _ => v.truncate(i),
        }
    }
    v
}

#[test]
fn mutated_hamnosys_never_panics() {
    let seeds = seeds();
    let skeleton = hanim::Skeleton::canonical(3);
    let body = hanim::Body::build(&hanim::body::BodyInput {
        skeleton: &skeleton,
        sites: &[],
        probe: None,
    });
    let limits = LimitTable::anatomical();
    let opts = CompileOptions {
        limits: Some(&limits),
        action: None,
        body: Some(&body),
    };
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut pose = skeleton.neutral_pose();
    let (mut ok, mut failed) = (0, 0);
    for n in 0..2000 {
        let seed = &seeds[n % seeds.len()];
        let m = mutate(&mut rng, seed);
        // Every other one as code points.
        let string = if n % 2 == 0 {
            m.join(" ")
        } else {
            m.iter()
                .filter_map(|x| SYMBOLS.by_name(x).map(|id| SYMBOLS.get(id).code))
                .collect()
        };
        let text = format!("M{n}\t{string}\n");
        match notation::hamnosys::HamNoSys.parse("mutant.hns", &text) {
            Ok(score) => match compile(&score, &skeleton, &opts) {
                Ok(tl) => {
                    ok += 1;
                    for t in [0.0, tl.duration() * 0.5, tl.duration()] {
                        tl.sample(t, &mut pose);
                        assert!(pose.rotations.iter().all(|q| q.is_finite()), "{text}");
                    }
                }
                Err(d) => {
                    assert!(d.has_errors(), "{text}");
                    failed += 1;
                }
            },
            Err(d) => {
                assert!(d.has_errors(), "{text}");
                let e = d.iter().find(|e| e.is_error()).unwrap();
                assert!(
                    e.span.is_some(),
                    "{text}: an error without line and column: {}",
                    e.message
                );
                let _ = d.render("mutant.hns", &text);
                failed += 1;
            }
        }
    }
    eprintln!("{ok} mutants compiled, {failed} refused with errors");
    assert!(
        ok > 100 && failed > 100,
        "{ok} / {failed}: the mutants should exercise both"
    );
}
