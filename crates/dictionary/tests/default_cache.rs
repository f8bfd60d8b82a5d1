//! The default cache folder from `XDG_CACHE_HOME` and `HOME`.  One test in its own binary:
//! it changes the process's environment.

use dictionary::{Cache, Dictionary, Options};
use std::fs;

#[test]
fn the_default_cache_folder_follows_the_environment() {
    let base = std::env::temp_dir().join(format!("gebaar-dictionary-env-{}", std::process::id()));
    let _ = fs::remove_dir_all(&base);
    let dict = base.join("dict");
    fs::create_dir_all(&dict).unwrap();
    fs::write(
        dict.join("HUIS.sigml"),
        "<sigml><hamgestural_sign gloss=\"HUIS\"><sign_manual><handconfig handshape=\"flat\"/></sign_manual></hamgestural_sign></sigml>",
    )
    .unwrap();
    let opts = Options {
        cache: Cache::Default,
        ..Options::default()
    };

    std::env::set_var("XDG_CACHE_HOME", base.join("xdg"));
    std::env::set_var("HOME", base.join("home"));
    let d = Dictionary::open(&dict, &opts).unwrap();
    assert!(d.cache_path().unwrap().starts_with(base.join("xdg/gebaar")));
    assert!(Dictionary::open(&dict, &opts).unwrap().from_cache());

    // A relative XDG_CACHE_HOME is ignored (the XDG rules): $HOME/.cache.
    std::env::set_var("XDG_CACHE_HOME", "relative");
    let d = Dictionary::open(&dict, &opts).unwrap();
    assert!(d
        .cache_path()
        .unwrap()
        .starts_with(base.join("home/.cache/gebaar")));
    assert!(!d.from_cache());
    assert!(Dictionary::open(&dict, &opts).unwrap().from_cache());

    // Neither: no cache, and a note says so.
    std::env::remove_var("XDG_CACHE_HOME");
    std::env::remove_var("HOME");
    let d = Dictionary::open(&dict, &opts).unwrap();
    assert!(d.cache_path().is_none() && !d.from_cache());
    assert_eq!(d.len(), 1);
    assert!(
        d.notes()[0].starts_with("no cache folder"),
        "{:?}",
        d.notes()
    );
    fs::remove_dir_all(&base).unwrap();
}
