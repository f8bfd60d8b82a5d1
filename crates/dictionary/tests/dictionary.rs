//! The dictionary on folders made here (temporary folders) and on the NGT corpus.

use dictionary::{
    parse_glosses, Cache, DictError, Dictionary, GlossRef, LookupError, Options, WalkError,
};
use notation::NotationParser;
use std::fs;
use std::path::{Path, PathBuf};

/// A fresh, empty folder under the system's temporary folder.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gebaar-dictionary-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// A dictionary folder `dict` and a cache folder `cache` side by side in a scratch folder.
struct Fixture {
    base: PathBuf,
    dict: PathBuf,
    cache: PathBuf,
}

impl Fixture {
    fn new(name: &str) -> Self {
        let base = scratch(name);
        let dict = base.join("dict");
        let cache = base.join("cache");
        fs::create_dir_all(&dict).unwrap();
        Fixture { base, dict, cache }
    }

    fn opts(&self) -> Options {
        Options {
            cache: Cache::Dir(self.cache.clone()),
            ..Options::default()
        }
    }

    fn open(&self) -> Dictionary {
        Dictionary::open(&self.dict, &self.opts()).unwrap()
    }

    fn write(&self, rel: &str, text: &str) -> PathBuf {
        let p = self.dict.join(rel);
        fs::create_dir_all(p.parent().unwrap()).unwrap();
        fs::write(&p, text).unwrap();
        p
    }
}

impl Drop for Fixture {
    fn drop(&mut self) {
        let _ = set_mode(&self.dict, 0o755);
        let _ = fs::remove_dir_all(&self.base);
    }
}

#[cfg(unix)]
fn set_mode(p: &Path, mode: u32) -> std::io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    fs::set_permissions(p, fs::Permissions::from_mode(mode))
}

#[cfg(not(unix))]
fn set_mode(_: &Path, _: u32) -> std::io::Result<()> {
    Ok(())
}

const MANUAL: &str = "<sign_manual><handconfig handshape=\"flat\"/><location_bodyarm location=\"chin\"/></sign_manual>";

/// A SiGML file of signs with these glosses (`None`: no gloss attribute).
fn sigml(glosses: &[Option<&str>]) -> String {
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<sigml>\n");
    for g in glosses {
        match g {
            Some(g) => s.push_str(&format!("  <hamgestural_sign gloss=\"{g}\">")),
            None => s.push_str("  <hamgestural_sign>"),
        }
        s.push_str(MANUAL);
        s.push_str("</hamgestural_sign>\n");
    }
    s.push_str("</sigml>\n");
    s
}

fn signstep(actions: &[&str]) -> String {
    let mut s = String::from("<signstep>\n<library name=\"woorden\">\n");
    for a in actions {
        s.push_str(&format!(
            "<action name=\"{a}\"><turn part=\"r_elbow\"><rotation axis=\"x\" angle=\"-1.5\"/><time value=\"0.8\" unit=\"second\"/></turn></action>\n"
        ));
    }
    s.push_str("</library>\n</signstep>\n");
    s
}

fn find<'a>(d: &'a Dictionary, text: &str) -> Result<&'a dictionary::Entry, LookupError> {
    let g = parse_glosses(text).unwrap();
    assert_eq!(g.len(), 1);
    d.lookup(&g[0])
}

/// Every entry plays: its file parses and the parser has an action of the entry's name.
fn assert_playable(d: &Dictionary) {
    for e in d.entries() {
        let text = fs::read_to_string(&e.path).unwrap();
        let name = e.path.display().to_string();
        let parser = notation::detect(Some(&e.path), &text).unwrap();
        let score = parser
            .parse(&name, &text)
            .unwrap_or_else(|err| panic!("{name}: {err:?}"));
        assert!(
            score.find_action(&e.action, e.library.as_deref()).is_some(),
            "{name}: no action `{}` in {:?}",
            e.action,
            score.action_names()
        );
    }
}

#[test]
fn glosses_are_found_case_insensitively_and_by_stem() {
    let f = Fixture::new("find");
    f.write("HUIS.sigml", &sigml(&[Some("HUIS")]));
    f.write("boom-1.sigml", &sigml(&[Some("Boom")]));
    f.write("7.sigml", &sigml(&[None]));
    f.write(
        "woorden.sigml",
        &sigml(&[Some("GAAN"), None, None, Some("GAAN")]),
    );
    f.write("café.sigml", &sigml(&[Some("CAFÉ")]));
    // A gloss wins over a stem: `X` is X.sigml's stem and Y.sigml's gloss.
    f.write("X.sigml", &sigml(&[Some("Z")]));
    f.write("Y.sigml", &sigml(&[Some("X")]));
    f.write("zinnen/zin.signstep.xml", &signstep(&["LOPEN", "ZITTEN"]));
    f.write("README.txt", "not a sign");
    let d = f.open();
    assert_eq!(d.skipped(), []);
    assert_eq!(d.files(), 8);
    assert_eq!(d.len(), 12);
    assert_eq!(d.skipped(), []);

    let e = find(&d, "huis").unwrap();
    assert_eq!(
        (e.gloss.as_str(), e.action.as_str(), e.stem.as_str()),
        ("HUIS", "HUIS", "HUIS")
    );
    assert_eq!(e.path, f.dict.join("HUIS.sigml"));
    assert_eq!(e.notation, "sigml");
    assert_eq!(find(&d, "BOOM").unwrap().gloss, "Boom");
    assert_eq!(find(&d, "Boom-1").unwrap().gloss, "Boom");
    assert_eq!(find(&d, "café").unwrap().gloss, "CAFÉ");
    // Empty gloss: the file stem names the sign, and is what users see.
    let e = find(&d, "7").unwrap();
    assert_eq!((e.gloss.as_str(), e.gloss_in_file), ("7", false));
    // Several signs: STEM#N for unglossed ones, GLOSS#2 for a repeated gloss.
    assert_eq!(find(&d, "woorden#2").unwrap().action, "woorden#2");
    assert_eq!(find(&d, "WOORDEN#3").unwrap().action, "woorden#3");
    assert_eq!(find(&d, "gaan#2").unwrap().action, "GAAN#2");
    assert!(matches!(
        find(&d, "woorden"),
        Err(LookupError::Missing { .. })
    ));
    assert_eq!(find(&d, "X").unwrap().path, f.dict.join("Y.sigml"));
    // SignSTEP: named actions, with their library.
    let e = find(&d, "zitten").unwrap();
    assert_eq!(
        (e.action.as_str(), e.library.as_deref(), e.notation),
        ("ZITTEN", Some("woorden"), "signstep")
    );
    assert_eq!(e.rel_stem, "zinnen/zin");
    assert_playable(&d);

    // A missing gloss suggests near ones.
    match find(&d, "HIUS") {
        Err(LookupError::Missing { gloss, suggestions }) => {
            assert_eq!(gloss, "HIUS");
            assert_eq!(suggestions[0], "HUIS");
        }
        other => panic!("{other:?}"),
    }
    let msg = find(&d, "ZITEN").unwrap_err().to_string();
    assert_eq!(
        msg,
        "no sign `ZITEN` in the dictionary; did you mean ZITTEN?"
    );
    let all = d
        .lookup_all(&parse_glosses("HUIS NOPE BOOM QQQQQQQQ").unwrap())
        .unwrap_err();
    assert_eq!(all.len(), 2);
    assert_eq!(all[0].0.column, 6);
    assert_eq!(
        d.lookup_all(&parse_glosses("HUIS boom 7").unwrap())
            .unwrap()
            .len(),
        3
    );
}

#[test]
fn a_gloss_in_several_files_needs_its_stem() {
    let f = Fixture::new("ambiguous");
    f.write("OP.sigml", &sigml(&[Some("OP")]));
    f.write("OP-2.sigml", &sigml(&[Some("OP")]));
    f.write("sub/OP.sigml", &sigml(&[Some("OP")]));
    f.write("twee.sigml", &sigml(&[Some("TWEE"), Some("TWEE")]));
    f.write("BOOM.sigml", &sigml(&[Some("BOOM")]));
    let d = f.open();
    match find(&d, "op") {
        Err(LookupError::Ambiguous { gloss, candidates }) => {
            assert_eq!(gloss, "op");
            let w: Vec<&str> = candidates.iter().map(|c| c.write.as_str()).collect();
            assert_eq!(w, ["OP@OP-2", "OP@OP", "OP@sub/OP"]);
        }
        other => panic!("{other:?}"),
    }
    let msg = find(&d, "OP").unwrap_err().to_string();
    assert!(
        msg.starts_with("3 signs have the gloss `OP`; write GLOSS@STEM to pick one: OP@OP-2 ("),
        "{msg}"
    );
    assert_eq!(find(&d, "OP@OP-2").unwrap().path, f.dict.join("OP-2.sigml"));
    assert_eq!(
        find(&d, "op@op-2.sigml").unwrap().path,
        f.dict.join("OP-2.sigml")
    );
    assert_eq!(find(&d, "OP@OP").unwrap().path, f.dict.join("OP.sigml"));
    assert_eq!(
        find(&d, "OP@sub/OP").unwrap().path,
        f.dict.join("sub/OP.sigml")
    );
    match find(&d, "OP@BOOM") {
        Err(e @ LookupError::NotInFile { .. }) => {
            assert!(
                e.to_string()
                    .starts_with("no sign `OP` in a file named `BOOM`; the gloss is in: "),
                "{e}"
            );
        }
        other => panic!("{other:?}"),
    }
    // Two signs of one file with one gloss: named by their actions.
    match find(&d, "TWEE") {
        Err(LookupError::Ambiguous { candidates, .. }) => {
            let w: Vec<&str> = candidates.iter().map(|c| c.write.as_str()).collect();
            assert_eq!(w, ["TWEE@twee", "TWEE#2@twee"]);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(find(&d, "TWEE#2@twee").unwrap().action, "TWEE#2");
    assert_eq!(find(&d, "twee#2").unwrap().action, "TWEE#2");
    assert_playable(&d);
}

#[test]
fn the_cache_is_used_and_invalidated() {
    let f = Fixture::new("cache");
    let huis = f.write("HUIS.sigml", &sigml(&[Some("HUIS")]));
    f.write("sub/BOOM.sigml", &sigml(&[Some("BOOM")]));
    let first = f.open();
    assert!(!first.from_cache());
    assert_eq!(first.notes(), [] as [String; 0]);
    let cache_file = first.cache_path().unwrap().to_path_buf();
    assert!(cache_file.starts_with(&f.cache), "{}", cache_file.display());
    assert!(cache_file.is_file());
    let second = f.open();
    assert!(second.from_cache());
    assert_eq!(second.entries(), first.entries());
    // Only the cache file is in the cache folder (the temporary file was renamed).
    assert_eq!(fs::read_dir(&f.cache).unwrap().count(), 1);

    // Touching a file.
    let t = fs::metadata(&huis).unwrap().modified().unwrap() + std::time::Duration::from_secs(5);
    fs::File::options()
        .write(true)
        .open(&huis)
        .unwrap()
        .set_modified(t)
        .unwrap();
    assert!(!f.open().from_cache());
    assert!(f.open().from_cache());
    // Changing a file's size.
    f.write("HUIS.sigml", &sigml(&[Some("HUIS"), Some("HUIS2")]));
    let d = f.open();
    assert!(!d.from_cache());
    assert!(find(&d, "HUIS2").is_ok());
    // Adding a file.
    f.write("sub/deeper/GAAN.sigml", &sigml(&[Some("GAAN")]));
    let d = f.open();
    assert!(!d.from_cache());
    assert!(find(&d, "gaan").is_ok());
    assert!(f.open().from_cache());
    // Removing one.
    fs::remove_file(f.dict.join("sub/BOOM.sigml")).unwrap();
    let d = f.open();
    assert!(!d.from_cache());
    assert!(find(&d, "BOOM").is_err());
    assert!(f.open().from_cache());
    // Files the index passes over do not matter.
    f.write("notes.txt", "x");
    assert!(f.open().from_cache());
    // Another limit on file size is another index.
    let mut o = f.opts();
    o.max_file_bytes = 1 << 20;
    assert!(!Dictionary::open(&f.dict, &o).unwrap().from_cache());
    assert!(Dictionary::open(&f.dict, &o).unwrap().from_cache());
    // No cache at all.
    o.cache = Cache::Off;
    let d = Dictionary::open(&f.dict, &o).unwrap();
    assert!(!d.from_cache() && d.cache_path().is_none() && d.notes().is_empty());
}

#[test]
fn a_damaged_cache_file_is_rebuilt() {
    let f = Fixture::new("corrupt");
    f.write("HUIS.sigml", &sigml(&[Some("HUIS")]));
    f.write("BOOM.sigml", &sigml(&[Some("BOOM")]));
    let good = f.open();
    let cache_file = good.cache_path().unwrap().to_path_buf();
    let bytes = fs::read(&cache_file).unwrap();
    let damaged: Vec<Vec<u8>> = vec![
        Vec::new(),
        bytes[..bytes.len() / 2].to_vec(),
        bytes[..bytes.len() - 1].to_vec(),
        {
            let mut b = bytes.clone();
            let i = b.len() / 3;
            b[i] ^= 0x20;
            b
        },
        vec![0xff; 1000],
        b"gebaar-dictionary-index\t1\n".to_vec(),
    ];
    for (n, bad) in damaged.iter().enumerate() {
        fs::write(&cache_file, bad).unwrap();
        let d = f.open();
        assert!(!d.from_cache(), "case {n}");
        assert_eq!(d.entries(), good.entries(), "case {n}");
        if !bad.is_empty() {
            assert!(
                d.notes().iter().any(|n| n.contains("is damaged")),
                "case {n}: {:?}",
                d.notes()
            );
        }
        // Rewritten: the next open uses it.
        assert!(f.open().from_cache(), "case {n}");
    }
    // A folder where the cache file should be.
    fs::remove_file(&cache_file).unwrap();
    fs::create_dir(&cache_file).unwrap();
    let d = f.open();
    assert!(!d.from_cache());
    assert_eq!(d.len(), 2);
    assert!(
        d.notes().iter().any(|n| n.contains("cannot")),
        "{:?}",
        d.notes()
    );
}

#[test]
fn read_only_folders_and_unwritable_caches_work() {
    let f = Fixture::new("readonly");
    f.write("HUIS.sigml", &sigml(&[Some("HUIS")]));
    let listing = |p: &Path| {
        let mut v: Vec<_> = fs::read_dir(p)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        v.sort();
        v
    };
    let before = listing(&f.dict);
    set_mode(&f.dict, 0o555).unwrap();
    let d = f.open();
    assert!(!d.from_cache());
    assert!(f.open().from_cache());
    assert_eq!(
        listing(&f.dict),
        before,
        "nothing is written inside the dictionary"
    );
    set_mode(&f.dict, 0o755).unwrap();

    // The cache folder cannot be made (its parent is a file): works, and says so.
    let file = f.base.join("a-file");
    fs::write(&file, "x").unwrap();
    let o = Options {
        cache: Cache::Dir(file.join("cache")),
        ..Options::default()
    };
    for _ in 0..2 {
        let d = Dictionary::open(&f.dict, &o).unwrap();
        assert!(!d.from_cache());
        assert_eq!(d.len(), 1);
        assert_eq!(d.notes().len(), 1, "{:?}", d.notes());
        assert!(
            d.notes()[0].contains("cannot write the cached index"),
            "{:?}",
            d.notes()
        );
    }
    // A cache folder inside the dictionary is not used.
    let o = Options {
        cache: Cache::Dir(f.dict.join("cache")),
        ..Options::default()
    };
    let d = Dictionary::open(&f.dict, &o).unwrap();
    assert!(
        d.notes()[0].contains("inside the dictionary folder"),
        "{:?}",
        d.notes()
    );
    assert!(!f.dict.join("cache").exists());
    assert_eq!(listing(&f.dict), before);
}

#[test]
fn files_that_cannot_be_indexed_are_skipped_with_why() {
    let f = Fixture::new("skipped");
    f.write("HUIS.sigml", &sigml(&[Some("HUIS")]));
    f.write(
        "broken.sigml",
        "<sigml><hamgestural_sign gloss=\"X\">\n</sigml>",
    );
    f.write("empty.sigml", "");
    f.write("nosigns.sigml", "<sigml></sigml>");
    f.write(
        "incl.sigml",
        "<sigml><signing_ref ref=\"HUIS.sigml\"/></sigml>",
    );
    f.write("other.xml", "<html/>");
    fs::write(f.dict.join("latin1.sigml"), b"<sigml gloss=\"\xe9\"/>").unwrap();
    let big = f.write("big.sigml", &sigml(&[Some("GROOT"); 20]));
    let o = Options {
        max_file_bytes: 1000,
        ..f.opts()
    };
    let d = Dictionary::open(&f.dict, &o).unwrap();
    assert_eq!(d.len(), 1);
    let why: Vec<(String, &str)> = d
        .skipped()
        .iter()
        .map(|s| {
            (
                s.path.file_name().unwrap().to_string_lossy().into_owned(),
                s.reason.as_str(),
            )
        })
        .collect();
    let reason = |name: &str| {
        why.iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("{name} not skipped: {why:?}"))
            .1
    };
    assert_eq!(why.len(), 7, "{why:?}");
    assert!(
        reason("big.sigml").starts_with(&format!(
            "the file is {} bytes, more than the limit of 1000 bytes per sign file",
            fs::metadata(&big).unwrap().len()
        )),
        "{why:?}"
    );
    assert!(
        reason("broken.sigml").starts_with("2:1: expected </hamgestural_sign>"),
        "{why:?}"
    );
    assert!(reason("empty.sigml").contains("no root element"), "{why:?}");
    assert!(reason("nosigns.sigml").contains("no signs"), "{why:?}");
    assert!(reason("incl.sigml").contains("signing_ref"), "{why:?}");
    assert!(reason("other.xml").contains("not a notation"), "{why:?}");
    assert!(
        reason("latin1.sigml").contains("not valid UTF-8"),
        "{why:?}"
    );
    // The same from the cache.
    let again = Dictionary::open(&f.dict, &o).unwrap();
    assert!(again.from_cache());
    assert_eq!(again.skipped(), d.skipped());
}

/// A sparse file larger than the whole-walk limit is skipped without reading and does not
/// count towards the total.
#[test]
fn a_huge_file_is_skipped_not_read() {
    let f = Fixture::new("huge");
    f.write("HUIS.sigml", &sigml(&[Some("HUIS")]));
    let huge = fs::File::create(f.dict.join("huge.sigml")).unwrap();
    huge.set_len(3 << 30).unwrap();
    let t = std::time::Instant::now();
    let d = f.open();
    assert!(t.elapsed().as_secs() < 5, "the huge file was read");
    assert_eq!(d.len(), 1);
    assert_eq!(d.skipped().len(), 1);
    assert!(
        d.skipped()[0]
            .reason
            .contains("more than the limit of 64 MiB per sign file"),
        "{:?}",
        d.skipped()
    );
}

#[cfg(unix)]
#[test]
fn symbolic_links_are_followed_and_loops_stop() {
    use std::os::unix::fs::symlink;
    let f = Fixture::new("links");
    f.write("HUIS.sigml", &sigml(&[Some("HUIS")]));
    let elsewhere = f.base.join("elsewhere");
    fs::create_dir_all(&elsewhere).unwrap();
    fs::write(elsewhere.join("b.sigml"), sigml(&[Some("BOOM")])).unwrap();
    symlink(elsewhere.join("b.sigml"), f.dict.join("BOOM.sigml")).unwrap();
    symlink(&elsewhere, f.dict.join("more")).unwrap();
    symlink(f.base.join("missing.sigml"), f.dict.join("gone.sigml")).unwrap();
    let d = f.open();
    assert_eq!(find(&d, "HUIS").unwrap().action, "HUIS");
    match find(&d, "BOOM") {
        // Through the file link and through the folder link: two paths, one gloss.
        Err(LookupError::Ambiguous { candidates, .. }) => assert_eq!(candidates.len(), 2),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        find(&d, "BOOM@more/b").unwrap().path,
        f.dict.join("more/b.sigml")
    );
    assert_eq!(d.skipped().len(), 1);
    assert_eq!(d.skipped()[0].reason, "broken symbolic link");

    symlink(&f.dict, f.dict.join("more2")).unwrap();
    let e = Dictionary::open(&f.dict, &f.opts()).unwrap_err();
    assert!(
        matches!(
            e,
            DictError::Walk {
                error: WalkError::SymlinkLoop { .. },
                ..
            }
        ),
        "{e}"
    );
    let msg = e.to_string();
    assert!(msg.contains("symbolic-link loop"), "{msg}");
    assert!(
        msg.starts_with(&format!("dictionary {}: ", f.dict.display())),
        "{msg}"
    );
}

#[test]
fn walk_limits_are_clear_errors() {
    let f = Fixture::new("limits");
    for g in ["A", "B", "C"] {
        f.write(&format!("x/y/{g}.sigml"), &sigml(&[Some(g)]));
    }
    let open = |change: fn(&mut Options)| {
        let mut o = f.opts();
        change(&mut o);
        Dictionary::open(&f.dict, &o)
    };
    let e = open(|o| o.walk.max_files = 2).unwrap_err();
    assert!(matches!(
        e,
        DictError::Walk {
            error: WalkError::TooManyFiles { limit: 2, .. },
            ..
        }
    ));
    assert!(
        e.to_string()
            .ends_with("more than 2 files in the walk (the limit)"),
        "{e}"
    );
    let e = open(|o| o.walk.max_depth = 2).unwrap_err();
    assert!(
        e.to_string()
            .contains("nested more than 2 deep (the limit)"),
        "{e}"
    );
    let e = open(|o| o.walk.max_total_bytes = 300).unwrap_err();
    assert!(e.to_string().contains("more than 300 bytes"), "{e}");
    let e = open(|o| o.max_signs = 2).unwrap_err();
    assert!(
        e.to_string().ends_with("more than 2 signs (the limit)"),
        "{e}"
    );
    assert!(open(|o| o.walk.max_files = 3).is_ok());
    // Not a folder, missing.
    let e = Dictionary::open(&f.dict.join("x/y/A.sigml"), &f.opts()).unwrap_err();
    assert!(e.to_string().contains("is not a folder"), "{e}");
    let e = Dictionary::open(&f.dict.join("nope"), &f.opts()).unwrap_err();
    assert!(e.to_string().contains("nope: cannot read: "), "{e}");
}

#[test]
fn gzip_files_are_indexed() {
    let f = Fixture::new("gzip");
    let gz = stored_gzip(sigml(&[Some("HUIS")]).as_bytes());
    fs::write(f.dict.join("HUIS.sigml.gz"), gz).unwrap();
    let d = f.open();
    let e = find(&d, "huis").unwrap();
    assert_eq!(e.stem, "HUIS");
}

/// A gzip stream with stored (uncompressed) blocks, so the test needs no compressor.
fn stored_gzip(data: &[u8]) -> Vec<u8> {
    let mut out = vec![0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 255];
    let chunks: Vec<&[u8]> = data.chunks(65535).collect();
    for (i, c) in chunks.iter().enumerate() {
        out.push(u8::from(i + 1 == chunks.len()));
        let n = c.len() as u16;
        out.extend(n.to_le_bytes());
        out.extend((!n).to_le_bytes());
        out.extend_from_slice(c);
    }
    out.extend(crc32(data).to_le_bytes());
    out.extend((data.len() as u32).to_le_bytes());
    out
}

fn crc32(data: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in data {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 {
                (c >> 1) ^ 0xedb8_8320
            } else {
                c >> 1
            };
        }
    }
    !c
}

fn testdata() -> Option<PathBuf> {
    let dir = std::env::var_os("GEBAAR_TESTDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/testdata")
        });
    let ngt = dir.join("notation/sigml/performs_NGT");
    if ngt.is_dir() {
        Some(ngt)
    } else {
        eprintln!(
            "SKIPPED the NGT corpus test: folder {} is missing (set GEBAAR_TESTDATA)",
            ngt.display()
        );
        None
    }
}

#[test]
fn the_ngt_corpus() {
    let Some(ngt) = testdata() else { return };
    let cache = scratch("ngt-cache");
    let o = Options {
        cache: Cache::Dir(cache.clone()),
        ..Options::default()
    };
    let t = std::time::Instant::now();
    let d = Dictionary::open(&ngt, &o).unwrap();
    let cold = t.elapsed();
    assert!(!d.from_cache());
    assert_eq!(d.files(), 2203, "skipped: {:?}", d.skipped());
    assert_eq!(d.len(), 2203);
    assert_eq!(d.skipped(), []);
    let e = find(&d, "huis").unwrap();
    assert_eq!(e.path, ngt.join("HUIS.sigml"));
    assert_eq!(e.gloss, "HUIS");
    assert_eq!(find(&d, "EEN_1").unwrap().path, ngt.join("1.sigml"));
    assert_eq!(find(&d, "1").unwrap().path, ngt.join("1.sigml"));
    match find(&d, "OP") {
        Err(LookupError::Ambiguous { candidates, .. }) => assert_eq!(candidates.len(), 15),
        other => panic!("{other:?}"),
    }
    let msg = find(&d, "GAAN").unwrap_err().to_string();
    assert_eq!(
        msg,
        "3 signs have the gloss `GAAN`; write GLOSS@STEM to pick one: GAAN@GAAN-DI{1_2} (GAAN-DI{1_2}.sigml), GAAN@GAAN-DI{1_3A} (GAAN-DI{1_3A}.sigml), GAAN@GAAN (GAAN.sigml)"
    );
    assert_eq!(find(&d, "GAAN@GAAN").unwrap().path, ngt.join("GAAN.sigml"));
    match find(&d, "HIUS") {
        Err(LookupError::Missing { suggestions, .. }) => assert_eq!(suggestions[0], "HUIS"),
        other => panic!("{other:?}"),
    }
    let t = std::time::Instant::now();
    let warm = Dictionary::open(&ngt, &o).unwrap();
    let warm_t = t.elapsed();
    assert!(warm.from_cache());
    assert_eq!(warm.entries(), d.entries());
    eprintln!(
        "NGT corpus: {} signs, cold {cold:?}, warm {warm_t:?}",
        d.len()
    );
    // The names agree with the parser's actions (a spread of the corpus).
    for e in d.entries().iter().step_by(37) {
        let text = fs::read_to_string(&e.path).unwrap();
        if let Ok(score) = notation::sigml::Sigml.parse(&e.path.display().to_string(), &text) {
            assert!(score.find_action(&e.action, None).is_some(), "{}", e.action);
        }
    }
    let _ = fs::remove_dir_all(&cache);
    let _ = GlossRef::new("x");
}
