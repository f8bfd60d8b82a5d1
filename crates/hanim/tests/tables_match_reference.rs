//! Checks the generated tables against the reference TSV derived from X3DUOM 4.0 and the
//! H-Anim 2 ↔ 1 alias table in `../shared/reference` (or `$GEBAAR_REFERENCE`).

use hanim::tables::{CORRECTED_CENTRES, JOINTS, SEGMENTS, SITES};
use hanim::{CentreSource, JointId};
use std::path::PathBuf;

fn reference_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("GEBAAR_REFERENCE")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/reference")
        });
    if dir.join("hanim_names_from_X3DUOM4.0.tsv").is_file() {
        Some(dir)
    } else {
        eprintln!(
            "SKIPPED: reference folder {} is missing (set GEBAAR_REFERENCE)",
            dir.display()
        );
        None
    }
}

#[test]
fn tables_match_reference() {
    let Some(dir) = reference_dir() else { return };
    let text = std::fs::read_to_string(dir.join("hanim_names_from_X3DUOM4.0.tsv")).unwrap();
    let (mut j, mut s, mut f) = (0, 0, 0);
    for line in text.lines() {
        if line.starts_with('#') || line.starts_with("kind\t") {
            continue;
        }
        let cols: Vec<&str> = line.split('\t').collect();
        let get = |i: usize| cols.get(i).copied().unwrap_or("");
        let (kind, name, loa, parent, default, alias) =
            (get(0), get(2), get(3), get(4), get(5), get(6));
        let loa: u8 = loa.parse().unwrap();
        let aliases: Vec<&str> = alias.split(',').filter(|a| !a.is_empty()).collect();
        match kind {
            "Joint" => {
                let row = &JOINTS[j];
                assert_eq!(row.name, name);
                assert_eq!(row.loa, loa, "{name}");
                let p = if row.parent == u16::MAX {
                    ""
                } else {
                    JOINTS[row.parent as usize].name
                };
                assert_eq!(p, parent, "{name}");
                for a in &aliases {
                    assert!(row.aliases.contains(a), "{name} lacks alias {a}");
                }
                let given: Vec<f32> = default
                    .split_whitespace()
                    .map(|x| x.parse().unwrap())
                    .collect();
                if CORRECTED_CENTRES.iter().any(|(n, _)| *n == name) {
                    assert_eq!(row.centre_source, CentreSource::Derived, "{name}");
                    assert_eq!(
                        given.len(),
                        3,
                        "{name} is corrected but the table gives no centre"
                    );
                } else if given.is_empty() {
                    assert_eq!(row.centre_source, CentreSource::Derived, "{name}");
                } else {
                    assert_eq!(row.centre_source, CentreSource::Spec, "{name}");
                    for (a, b) in row.centre.iter().zip(&given) {
                        assert!((a - b).abs() < 1e-6, "{name}");
                    }
                }
                j += 1;
            }
            "Segment" => {
                let row = &SEGMENTS[s];
                assert_eq!(row.name, name);
                assert_eq!(row.loa, loa);
                assert_eq!(JOINTS[row.joint as usize].name, parent);
                s += 1;
            }
            "FeaturePoint" => {
                let row = &SITES[f];
                assert_eq!(row.name, name);
                assert_eq!(row.segment, parent);
                assert_eq!(row.position.is_some(), !default.trim().is_empty());
                f += 1;
            }
            other => panic!("unknown kind {other}"),
        }
    }
    assert_eq!((j, s, f), (JOINTS.len(), SEGMENTS.len(), SITES.len()));
}

/// Every H-Anim 1 alias in the Web3D alias table resolves to the H-Anim 2 name on its row.
#[test]
fn alias_table_resolves() {
    let Some(dir) = reference_dir() else { return };
    let text = std::fs::read_to_string(dir.join("HAnim2NameHanim1AliasTables.txt")).unwrap();
    // The joint part of the file ends where the segment table begins.
    let joints = text.split("HAnimSegment alias values").next().unwrap();
    let tokens: Vec<&str> = joints.split_whitespace().collect();
    let mut checked = 0;
    for w in tokens.windows(3) {
        let (num, name, alias) = (w[0], w[1], w[2]);
        if num.parse::<u32>().is_err() || JointId::from_name(name).map(|j| j.name()) != Some(name) {
            continue;
        }
        if alias.parse::<u32>().is_ok() || alias.starts_with('(') {
            continue;
        }
        // "SIJ,SI joint (CAESAR)": multi-word aliases are split by whitespace here; the
        // TSV test covers them whole.
        for a in alias.split(',').filter(|a| a.len() > 2) {
            let id = JointId::from_name(a).unwrap_or_else(|| panic!("alias {a} of {name}"));
            assert_eq!(id.name(), name, "alias {a}");
            checked += 1;
        }
    }
    assert!(checked > 40, "only {checked} aliases checked");
}

#[test]
fn derived_centres_are_plausible() {
    for j in &JOINTS {
        if j.parent == u16::MAX {
            continue;
        }
        let p = JOINTS[j.parent as usize].centre;
        let d: f32 = (0..3)
            .map(|k| (j.centre[k] - p[k]).powi(2))
            .sum::<f32>()
            .sqrt();
        // No bone is longer than a thigh (about 43 cm).
        assert!(d < 0.45, "{} is {d} m from its parent", j.name);
        // Left joints are left of the midline, right joints right of it.
        if j.name.starts_with("l_") {
            assert!(j.centre[0] > 0.0, "{}", j.name);
        }
        if j.name.starts_with("r_") {
            assert!(j.centre[0] < 0.0, "{}", j.name);
        }
    }
}
