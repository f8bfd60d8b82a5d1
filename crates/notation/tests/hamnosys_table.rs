//! The HamNoSys 4 symbol table (`crates/notation/data/hamnosys4.tsv`) against the reference
//! tables in `../shared/reference` (`GEBAAR_REFERENCE`): every symbol of the HamNoSys-to-SiGML
//! conversion table with its code point, and the TeX package's command names as aliases.

use notation::sigml::hns::tokens::{classify, SYMBOLS};
use std::collections::HashMap;
use std::path::PathBuf;

fn reference() -> Option<PathBuf> {
    let d = std::env::var_os("GEBAAR_REFERENCE")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/reference")
        });
    if d.is_dir() {
        Some(d)
    } else {
        eprintln!(
            "SKIPPED: the reference folder {} is missing (set GEBAAR_REFERENCE)",
            d.display()
        );
        None
    }
}

#[test]
fn every_symbol_is_classified_and_unique() {
    assert_eq!(SYMBOLS.symbols.len(), 209);
    let mut codes = std::collections::HashSet::new();
    for s in &SYMBOLS.symbols {
        assert!(classify(s.name).is_some(), "{}", s.name);
        assert!(codes.insert(s.code), "{} repeats a code point", s.name);
        assert_eq!(
            SYMBOLS.by_code(s.code).map(|i| SYMBOLS.get(i).name),
            Some(s.name)
        );
    }
}

#[test]
fn the_table_matches_the_conversion_spreadsheet() {
    let Some(dir) = reference() else { return };
    let text =
        std::fs::read_to_string(dir.join("HamNoSys2SiGML_conversionSpreadSheet.txt")).unwrap();
    let mut n = 0;
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let (name, rest) = line.split_once(',').unwrap();
        let code = u32::from_str_radix(rest.split_whitespace().next().unwrap(), 16).unwrap();
        let id = SYMBOLS
            .by_name(name.trim())
            .unwrap_or_else(|| panic!("{name} missing"));
        assert_eq!(SYMBOLS.get(id).code as u32, code, "{name}");
        n += 1;
    }
    assert_eq!(n, SYMBOLS.symbols.len());
}

#[test]
fn the_tex_names_are_aliases() {
    let Some(dir) = reference() else { return };
    let sty = std::fs::read_to_string(dir.join("HamNoSys4TeX_hamnosys.sty")).unwrap();
    let mut seen = HashMap::new();
    for line in sty.lines().filter(|l| l.contains("DeclareTextCommand")) {
        let name = line
            .split("Command{\\")
            .nth(1)
            .and_then(|r| r.split('}').next())
            .unwrap();
        let code = line
            .split("\\char \"")
            .nth(1)
            .and_then(|r| r.split('}').next())
            .unwrap();
        let code = char::from_u32(u32::from_str_radix(code, 16).unwrap()).unwrap();
        let id = SYMBOLS
            .by_name(name)
            .unwrap_or_else(|| panic!("TeX name {name} is not accepted"));
        assert_eq!(SYMBOLS.get(id).code, code, "{name}");
        seen.insert(name.to_string(), code);
    }
    assert_eq!(seen.len(), 209);
}
