//! HamNoSys and sentences on the command line: `--hamnosys`, `.hns` files, H-SiGML,
//! `--gloss` with `--dictionary` (timeline signs, fingerspelling, ambiguity, missing
//! glosses), and a clear error for an avatar without arms.

mod common;
use common::*;

fn ngt() -> Option<String> {
    testdata("the NGT dictionary")
        .map(|d| d.join("notation/sigml/performs_NGT").display().to_string())
}

/// Runs with a private cache folder (never the user's).
fn run(test: &str, args: &[&str]) -> std::process::Output {
    let cache = scratch(&format!("{test}-cache"));
    gebaar_cmd()
        .args(args)
        .env("XDG_CACHE_HOME", &cache)
        .output()
        .unwrap()
}

#[test]
fn a_hamnosys_string_plays_like_its_file() {
    let s = "hamfinger2 hamthumbacrossmod hamextfingeru hampalml hamforehead hamlrbeside hamseqbegin hamtouch hamfingertip hamindexfinger hamseqend hammoveo hamsmallmod";
    let a = json(&gebaar(&["timeline", "--json", "--hamnosys", s]));
    let b = json(&gebaar(&[
        "timeline",
        "--json",
        &example("signs.hns"),
        "--action",
        "THINK",
    ]));
    assert_eq!(a["duration"], b["duration"]);
    assert_eq!(
        a["actions"].as_array().unwrap().len(),
        b["actions"].as_array().unwrap().len()
    );
    // Code points read the same as names.
    let cp = "\u{E002}\u{E00D}\u{E020}\u{E03E}\u{E042}\u{E058}\u{E0E0}\u{E0D1}\u{E075}\u{E071}\u{E0E1}\u{E089}\u{E0C6}";
    let c = json(&gebaar(&["timeline", "--json", "--hamnosys", cp]));
    assert_eq!(a["duration"], c["duration"]);
    // A bad string: line:col and the symbol.
    let o = gebaar(&[
        "check",
        "--hamnosys",
        "hamflathand hamextfingeru hamchin hamflathand",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("--hamnosys:1:35: error: <hamflathand/> cannot stand here"),
        "{out}"
    );
}

#[test]
fn examples_hns_and_h_sigml_check() {
    let o = gebaar(&["check", &example("signs.hns")]);
    assert!(ok(&o).contains("4 actions"), "{}", ok(&o));
}

#[test]
fn a_sentence_lists_its_signs_in_order() {
    let Some(dir) = ngt() else { return };
    let o = run(
        "sentence-signs",
        &[
            "timeline",
            "--json",
            "--gloss",
            "HUIS BOOM GAAN@GAAN",
            "--dictionary",
            &dir,
        ],
    );
    let j = json(&o);
    let signs = j["signs"].as_array().expect("signs");
    let glosses: Vec<&str> = signs.iter().map(|s| s["gloss"].as_str().unwrap()).collect();
    assert_eq!(glosses, ["HUIS", "BOOM", "GAAN@GAAN"]);
    let mut last = 0.0;
    for s in signs {
        let (a, b) = (s["start"].as_f64().unwrap(), s["end"].as_f64().unwrap());
        assert!(a >= last - 1e-9 && b > a, "{s}");
        last = b;
    }
    assert!(j["duration"].as_f64().unwrap() > last);
    assert_eq!(j["action"], "(sentence)");
    // The same from a gloss file; the text table lists the signs too.
    let f = scratch("sentence-signs").join("s.txt");
    std::fs::write(&f, "# three signs\nHUIS\nBOOM\nGAAN@GAAN\n").unwrap();
    let o = run(
        "sentence-signs",
        &[
            "timeline",
            "--gloss-file",
            path_str(&f),
            "--dictionary",
            &dir,
        ],
    );
    let t = ok(&o);
    assert!(t.contains("HUIS") && t.contains("GAAN@GAAN"), "{t}");
}

#[test]
fn missing_glosses_are_fingerspelled_or_errors() {
    let Some(dir) = ngt() else { return };
    let o = run(
        "sentence-spell",
        &[
            "timeline",
            "--json",
            "--gloss",
            "HUIS qzxw",
            "--dictionary",
            &dir,
        ],
    );
    let j = json(&o);
    let signs = j["signs"].as_array().unwrap();
    assert_eq!(signs.len(), 2);
    let letters: Vec<&str> = signs[1]["letters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["letter"].as_str().unwrap())
        .collect();
    assert_eq!(letters, ["Q", "Z", "X", "W"]);
    assert!(stderr(&o).contains("fingerspelled"), "{}", stderr(&o));
    // --no-fingerspell: an error with suggestions; a character with no letter: an error.
    let o = run(
        "sentence-spell",
        &[
            "check",
            "--gloss",
            "HUIS HIUS2x",
            "--no-fingerspell",
            "--dictionary",
            &dir,
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("--gloss:1:6: error: no sign `HIUS2x`"),
        "{out}"
    );
    let o = run(
        "sentence-spell",
        &["check", "--gloss", "café", "--dictionary", &dir],
    );
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("`é`"), "{out}");
    // Without a dictionary every gloss is spelled.
    let o = run("sentence-spell", &["timeline", "--json", "--gloss", "AB"]);
    assert_eq!(json(&o)["signs"][0]["letters"].as_array().unwrap().len(), 2);
}

#[test]
fn an_ambiguous_gloss_lists_its_files() {
    let Some(dir) = ngt() else { return };
    let o = run(
        "sentence-ambiguous",
        &["check", "--gloss", "GAAN", "--dictionary", &dir],
    );
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("GLOSS@STEM") && out.contains("GAAN@GAAN"),
        "{out}"
    );
}

#[test]
fn an_avatar_without_arms_is_an_error_not_a_panic() {
    let Some(d) = testdata("the Alien glTF avatar") else {
        return;
    };
    let alien = d.join("avatars/gltf/Alien_quaternius/Alien_Scolitex.gltf");
    if !alien.is_file() {
        eprintln!("SKIPPED: {} is missing", alien.display());
        return;
    }
    let o = gebaar(&[
        "timeline",
        &example("think.sigml"),
        "--avatar",
        path_str(&alien),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains("the avatar has no right arm"), "{err}");
}

#[test]
fn convert_takes_a_hamnosys_string_and_a_sentence() {
    let o = gebaar(&[
        "convert",
        "--hamnosys",
        "flathand extfingeru palml chest touch moveo",
        "-o",
        "-",
        "--to",
        "gestural",
    ]);
    let x = ok(&o);
    assert!(
        x.contains(r#"<location_bodyarm location="chest" contact="touch"/>"#),
        "{x}"
    );
    let Some(dir) = ngt() else { return };
    let o = run(
        "convert-sentence",
        &[
            "convert",
            "--gloss",
            "HUIS ab",
            "--dictionary",
            &dir,
            "-o",
            "-",
            "--to",
            "hamnosys-ascii",
        ],
    );
    let x = ok(&o);
    let glosses: Vec<&str> = x.lines().map(|l| l.split('\t').next().unwrap()).collect();
    assert_eq!(glosses, ["HUIS", "A", "B"], "{x}");
}

#[test]
fn a_sentence_check_counts_the_warnings_it_printed() {
    let Some(dir) = ngt() else { return };
    // HUIS and BOOM each carry a mouth picture (a warning when their files are read); the
    // unknown gloss is fingerspelled with a warning.
    let o = run(
        "sentence-warnings",
        &["check", "--gloss", "HUIS BOOM qzxw", "--dictionary", &dir],
    );
    let all = String::from_utf8_lossy(&o.stdout).into_owned() + &stderr(&o);
    assert!(o.status.success(), "{all}");
    let printed = all.matches(": warning: ").count();
    assert!(printed >= 3, "{all}");
    assert!(
        all.contains(&format!("{printed} warnings")),
        "the summary should count the {printed} warnings printed: {all}"
    );
}
