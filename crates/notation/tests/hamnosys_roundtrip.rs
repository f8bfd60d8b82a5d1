//! Conversion round trips over the shared corpora.

use notation::sigml::gsign::GSign;
use notation::sigml::{lower, read_gsigns, write_gestural, Limits};
use notation::{Action, Block, Node, Span};
use std::path::PathBuf;

fn corpus(name: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("GEBAAR_TESTDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/testdata")
        })
        .join("notation/sigml")
        .join(name);
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "SKIPPED: {} is missing (set GEBAAR_TESTDATA to the shared test data folder)",
            dir.display()
        );
        None
    }
}

fn files(dir: &std::path::Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "sigml"))
        .collect();
    v.sort();
    v
}

/// Debug text with every `span: Span { … }` taken out.
fn no_spans(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(i) = rest.find("Span {") {
        out.push_str(&rest[..i]);
        let j = rest[i..].find('}').map_or(rest.len(), |j| i + j + 1);
        rest = &rest[j..];
    }
    out.push_str(rest);
    out
}

/// A copy of a node with every span set to the default, so that trees read from
/// different texts compare by what they do (floats by value: -0 equals 0).
fn erase_spans(n: &Node) -> Node {
    match n {
        Node::Seq(b) => Node::Seq(Block {
            children: b.children.iter().map(erase_spans).collect(),
            span: Span::default(),
        }),
        Node::Par(b) => Node::Par(Block {
            children: b.children.iter().map(erase_spans).collect(),
            span: Span::default(),
        }),
        Node::Action(a) => Node::Action(Action {
            span: Span::default(),
            ..a.clone()
        }),
    }
}

/// The interface notation of a sign, spans erased; `None` when it does not lower.
fn lowered(g: &GSign) -> Option<Node> {
    let mut w = Vec::new();
    let mut e = Vec::new();
    let mut lw = lower::Lowerer::new(&mut w, &mut e);
    let n = lower::lower_sign(g, &mut lw);
    lw.finish();
    if !e.is_empty() {
        return None;
    }
    n.map(|n| erase_spans(&n))
}

#[test]
fn gestural_to_gestural_is_exact() {
    let Some(dir) = corpus("performs_NGT") else {
        return;
    };
    let mut n = 0;
    let mut bad = Vec::new();
    for f in files(&dir) {
        let text = std::fs::read_to_string(&f).unwrap();
        let name = f.display().to_string();
        let Ok((signs, _)) =
            read_gsigns(&name, &text, &mut notation::NoIncludes, &Limits::default())
        else {
            continue;
        };
        let xml = write_gestural::document(&signs);
        let back = match read_gsigns(
            "back.sigml",
            &xml,
            &mut notation::NoIncludes,
            &Limits::default(),
        ) {
            Ok((b, _)) => b,
            Err(d) => {
                bad.push(format!(
                    "{name}: written text does not read: {:?}\n{xml}",
                    d.iter().next()
                ));
                continue;
            }
        };
        assert_eq!(back.len(), signs.len());
        for (a, b) in signs.iter().zip(&back) {
            n += 1;
            let (x, y) = (no_spans(&format!("{a:?}")), no_spans(&format!("{b:?}")));
            if x != y {
                bad.push(format!("{name}\n{x}\n{y}"));
            }
        }
    }
    for b in bad.iter().take(5) {
        eprintln!("{b}\n");
    }
    eprintln!("{n} signs, {} differ", bad.len());
    assert!(bad.is_empty());
    assert!(n >= 2190);
}

/// Signs of the NGT corpus the H-SiGML writer approximates (measured; it may only fall).
const NGT_APPROXIMATED: usize = 126;
/// Of them, signs approximated in their manual part (the rest only in non-manual tiers,
/// which H-SiGML writes one item after another, each on its own kind's tier).
const NGT_APPROXIMATED_MANUAL: usize = 75;

/// Gestural NGT signs → H-SiGML → read back: the interface notation (spans aside) is the
/// same for every sign the writer did not warn about.  `ROUNDTRIP_DUMP=DIR` writes the
/// typed signs and trees of any sign that differs to DIR.
#[test]
fn ngt_gestural_to_hns_and_back() {
    let Some(dir) = corpus("performs_NGT") else {
        return;
    };
    let mut exact = 0;
    let mut approx: Vec<(String, Vec<String>, bool)> = Vec::new();
    let mut silent = Vec::new();
    for f in files(&dir) {
        let text = std::fs::read_to_string(&f).unwrap();
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        let Ok((signs, _)) =
            read_gsigns(&name, &text, &mut notation::NoIncludes, &Limits::default())
        else {
            continue;
        };
        for g in &signs {
            // Only signs that compile today.
            let Some(orig) = lowered(g) else { continue };
            let mut warnings = Vec::new();
            let xml =
                notation::sigml::hns::write::hns_document(std::slice::from_ref(g), &mut warnings);
            let back = match read_gsigns(
                "back.sigml",
                &xml,
                &mut notation::NoIncludes,
                &Limits::default(),
            ) {
                Ok((b, _)) => lowered(&b[0]),
                Err(d) => {
                    silent.push(format!(
                        "{name}: does not read back: {}\n{xml}",
                        d.iter().next().unwrap().message
                    ));
                    continue;
                }
            };
            let same = back.as_ref() == Some(&orig);
            if !warnings.is_empty() {
                approx.push((
                    name.clone(),
                    warnings.iter().map(|w| w.message.clone()).collect(),
                    same,
                ));
            } else if same {
                exact += 1;
            } else {
                let toks = notation::sigml::hns::write::sign_tokens(g, &mut Vec::new()).join(" ");
                if let Ok(dump) = std::env::var("ROUNDTRIP_DUMP") {
                    let (b, _) = read_gsigns(
                        "back.sigml",
                        &xml,
                        &mut notation::NoIncludes,
                        &Limits::default(),
                    )
                    .unwrap();
                    let _ = std::fs::write(
                        format!("{dump}/{name}.a"),
                        format!(
                            "{}\n{}",
                            no_spans(&format!("{g:#?}")),
                            format!("{orig:?}").replace("Action(", "\nAction(")
                        ),
                    );
                    let _ = std::fs::write(
                        format!("{dump}/{name}.b"),
                        format!(
                            "{}\n{}",
                            no_spans(&format!("{:#?}", b[0])),
                            format!("{back:?}").replace("Action(", "\nAction(")
                        ),
                    );
                }
                silent.push(format!("{name}: differs without a warning\n{toks}"));
            }
        }
    }
    eprintln!("Signs the writer approximated, with its warnings:");
    for (n, w, same) in &approx {
        eprintln!(
            "  {n}{}",
            if *same {
                " (lowers alike all the same)"
            } else {
                ""
            }
        );
        for m in w {
            eprintln!("      {m}");
        }
    }
    let mut reasons = std::collections::BTreeMap::<String, usize>::new();
    for (_, w, _) in &approx {
        for m in w {
            let key: String = m.chars().take(90).collect();
            *reasons.entry(key).or_default() += 1;
        }
    }
    eprintln!("Warnings by kind:");
    for (k, v) in &reasons {
        eprintln!("{v:5} {k}");
    }
    for s in &silent {
        eprintln!("{s}\n");
    }
    let manual = approx
        .iter()
        .filter(|(_, w, _)| w.iter().any(|m| !m.contains("H-SiGML")))
        .count();
    eprintln!(
        "NGT gestural → H-SiGML → back: {exact} exact, {} approximated with warnings ({manual} in the manual part; {} of them lower alike all the same), {} differ without a warning",
        approx.len(),
        approx.iter().filter(|a| a.2).count(),
        silent.len()
    );
    assert!(silent.is_empty(), "signs differ without a warning");
    assert!(
        exact + approx.len() >= 2190,
        "the corpus's compiling signs are all tried"
    );
    assert!(
        approx.len() <= NGT_APPROXIMATED,
        "more signs approximated than before: {}",
        approx.len()
    );
    assert!(
        manual <= NGT_APPROXIMATED_MANUAL,
        "more signs approximated in the manual part than before: {manual}"
    );
}

/// The symbol names of each `<hamnosys_manual>` of a file, by gloss.
fn manual_symbols(text: &str) -> Vec<(String, Vec<String>)> {
    let root = notation::sigml::tree::parse(text, &Limits::default()).unwrap();
    let mut out = Vec::new();
    for s in root.children.iter().filter(|e| e.name == "hns_sign") {
        let gloss = s.value("gloss").unwrap_or("").to_string();
        for m in s.children.iter().filter(|e| e.name == "hamnosys_manual") {
            out.push((
                gloss.clone(),
                m.children.iter().map(|c| c.name.to_string()).collect(),
            ));
        }
    }
    out
}

#[test]
fn algerian_hns_sigml_to_text_and_back() {
    use notation::sigml::hns;
    let Some(dir) = corpus("algerian_ALSL") else {
        return;
    };
    let mut signs = 0;
    let mut same_gsign = 0;
    for f in files(&dir) {
        let text = std::fs::read_to_string(&f).unwrap();
        for (gloss, names) in manual_symbols(&text) {
            signs += 1;
            // Each name as the table spells it (aliases to their canonical names).
            let canon: Vec<&'static str> = names
                .iter()
                .map(|n| {
                    let id = hns::tokens::SYMBOLS
                        .by_name(n)
                        .unwrap_or_else(|| panic!("{}: unknown <{n}/>", f.display()));
                    hns::tokens::SYMBOLS.get(id).name
                })
                .collect();
            for form in [
                hns::write::code_points(&canon),
                hns::write::ascii_names(&canon),
            ] {
                let mut errors = Vec::new();
                let back: Vec<&str> =
                    hns::text_tokens(&form, notation::Span::new(0, 1, 1), &mut errors)
                        .iter()
                        .map(|t| t.name)
                        .collect();
                assert!(errors.is_empty(), "{}: {:?}", f.display(), errors);
                assert_eq!(
                    back,
                    canon,
                    "{} ({gloss}): the text form reads back other symbols",
                    f.display()
                );
            }
        }
        // Through the conversion API: the text's signs are the H-SiGML signs' manual parts.
        let name = f.display().to_string();
        if let Ok((gs, _)) = notation::sigml::convert::read_signs(&name, &text) {
            let mut w = Vec::new();
            let txt = notation::sigml::convert::to_hamnosys_text(&gs, &mut w);
            let (back, _) = notation::sigml::convert::read_signs("back.hns", &txt).unwrap();
            assert_eq!(back.len(), gs.len(), "{name}: {txt}");
            for (a, b) in gs.iter().zip(&back) {
                // The manual part: the text form has no non-manual tiers.
                let manual = |g: &GSign| GSign {
                    nonmanual: Vec::new(),
                    ..g.clone()
                };
                if let Some(x) = lowered(&manual(a)) {
                    assert_eq!(Some(x), lowered(b), "{name}: {txt}");
                    same_gsign += 1;
                }
            }
        }
    }
    eprintln!("{signs} Algerian signs: symbols → text → symbols identical; {same_gsign} lower alike through the text form (written by the converter)");
    assert_eq!(signs, 418);
    assert!(same_gsign >= 410);
}

/// The writer expresses what the grammar reads: every Algerian sign read from H-SiGML,
/// written again, reads back to a sign that lowers alike (or the writer said why not).
#[test]
fn algerian_hns_rewritten_lowers_alike() {
    let Some(dir) = corpus("algerian_ALSL") else {
        return;
    };
    let (mut exact, mut warned, mut n) = (0, Vec::new(), 0);
    let mut silent = Vec::new();
    for f in files(&dir) {
        let text = std::fs::read_to_string(&f).unwrap();
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        let Ok((signs, _)) =
            read_gsigns(&name, &text, &mut notation::NoIncludes, &Limits::default())
        else {
            continue;
        };
        for g in &signs {
            let Some(orig) = lowered(g) else { continue };
            n += 1;
            let mut warnings = Vec::new();
            let xml =
                notation::sigml::hns::write::hns_document(std::slice::from_ref(g), &mut warnings);
            let back = read_gsigns(
                "back.sigml",
                &xml,
                &mut notation::NoIncludes,
                &Limits::default(),
            )
            .ok()
            .and_then(|(b, _)| lowered(&b[0]));
            if !warnings.is_empty() {
                warned.push(format!(
                    "{name}: {}",
                    warnings
                        .iter()
                        .map(|w| w.message.as_str())
                        .collect::<Vec<_>>()
                        .join("; ")
                ));
            } else if back.as_ref() == Some(&orig) {
                exact += 1;
            } else {
                let toks = notation::sigml::hns::write::sign_tokens(g, &mut Vec::new()).join(" ");
                silent.push(format!("{name}: {toks}"));
            }
        }
    }
    for w in &warned {
        eprintln!("warned: {w}");
    }
    for s in &silent {
        eprintln!("differs: {s}");
    }
    eprintln!(
        "{n} Algerian signs lower; rewritten: {exact} exact, {} warned, {} silently different",
        warned.len(),
        silent.len()
    );
    assert!(silent.is_empty());
}

/// A sign using most gestural attributes, many of them beyond what HamNoSys symbols say.
const EVERYTHING: &str = r#"<sigml>
<hamgestural_sign gloss="A &amp; &quot;B&quot;" speed="1.25">
 <sign_nonmanual>
  <mouthing_tier><mouth_picture picture="a&lt;b" speed="0.8"/><mouthing_par><mouth_gesture movement="L06"/><mouth_picture picture="x"/></mouthing_par></mouthing_tier>
  <facialexpr_tier><eye_brows movement="RB" amount="0.4"/></facialexpr_tier>
  <head_tier><head_movement movement="NO"/></head_tier>
  <eyegaze_tier><eye_gaze direction="AD"/></eyegaze_tier>
 </sign_nonmanual>
 <sign_manual both_hands="true" lr_symm="true" outofphase="true" ud_symm="true">
  <handconfig handshape="cee12" thumbpos="opposed" mainbend="0.50.250.75" bend2="410" bend3="hooked" ceeopening="tight" specialfingers="23" second_handshape="fist" second_thumbpos="across" exempteddigits="5" opposedfinger="3" contactpair="13" contactkind="nail" successivefingers="towards_pinky" thumbenclosed="true" extfidir="uol" second_extfidir="o" palmor="d" second_palmor="dl" abs_palmor="true"/>
  <location_bodyarm location="cheek" side="left_beside" second_location="neutral" second_side="right_at" contact="armextended"><location_hand location="tip" digits="2" side="palmar" second_location="nail" second_digits="3" second_side="dorsal" contact="touch"/></location_bodyarm>
  <rpt_motion repetition="tofroto" second_repetition="continue_several" repetition_baseshift="ul" baseshift_size="big" speed="0.7" alternating="true">
   <seq_motion fused="true" slow="true">
    <directedmotion direction="uo" second_direction="l" size="big" curve="ur" curve_size="small" zigzag_style="wavy" zigzag_size="big" fast="true" tense="true" rest="true" halt="true" speed="2" alternating="true"><location_bodyarm location="chest"/></directedmotion>
    <circularmotion axis="ir" second_axis="i" size="small" start="ul" end="dr" clockplus="true" second_clockplus="true" ellipse_direction="v" ellipse_size="big"/>
    <wristmotion motion="stirccw" size="big"/>
    <fingerplay digits="234" size="small"/>
    <nomotion/>
    <split_motion><par_motion><directedmotion direction="d"/></par_motion><tgt_motion fast="true"><changeposture/><handconstellation contact="close"><location_hand location="thumbside"/><location_hand location="elbow"/><location_bodyarm location="stomach"/></handconstellation></tgt_motion></split_motion>
   </seq_motion>
  </rpt_motion>
 </sign_manual>
</hamgestural_sign>
<hamgestural_sign gloss="COMPOUND">
 <sign_manual nondominant="true">
  <sign_manual holdover="true"><handconfig handshape="flat"/><handconfig extfidir="o" palmor="u"/><location_bodyarm location="upperarm"/><nomotion/></sign_manual>
  <sign_manual><split_handconfig><handconfig handshape="pinch12open"/><handconfig handshape="finger23spread" mainbend="dblbent"/></split_handconfig><split_location><location_hand location="palm"/><location_bodyarm location="chest" side="dorsal"/></split_location><tgt_motion><directedmotion direction="o"/><handconstellation/></tgt_motion></sign_manual>
 </sign_manual>
</hamgestural_sign>
</sigml>
"#;

#[test]
fn every_gestural_attribute_survives_the_gestural_writer() {
    let (signs, _) = read_gsigns(
        "everything.sigml",
        EVERYTHING,
        &mut notation::NoIncludes,
        &Limits::default(),
    )
    .unwrap();
    assert_eq!(signs.len(), 2);
    let xml = write_gestural::document(&signs);
    let (back, _) = read_gsigns(
        "back.sigml",
        &xml,
        &mut notation::NoIncludes,
        &Limits::default(),
    )
    .unwrap_or_else(|d| panic!("{:?}\n{xml}", d.iter().next()));
    for (a, b) in signs.iter().zip(&back) {
        assert_eq!(
            no_spans(&format!("{a:?}")),
            no_spans(&format!("{b:?}")),
            "{xml}"
        );
    }
    assert_eq!(back[0].gloss.as_deref(), Some("A & \"B\""));
    assert!(xml.contains(r#"gloss="A &amp; &quot;B&quot;""#), "{xml}");
    assert!(xml.contains(r#"picture="a&lt;b""#), "{xml}");
}

#[test]
fn what_hamnosys_cannot_say_is_warned_and_the_rest_reads_back() {
    let (signs, _) = read_gsigns(
        "everything.sigml",
        EVERYTHING,
        &mut notation::NoIncludes,
        &Limits::default(),
    )
    .unwrap();
    let mut w = Vec::new();
    let xml = notation::sigml::convert::to_hns_sigml(&signs, &mut w);
    let messages: Vec<String> = w.iter().map(|d| d.message.clone()).collect();
    for want in [
        "the bend `213` (mainbend)",
        "the bend `410` (bend2)",
        "the tight cee opening",
        "the opposed finger 3",
        "successive fingers",
        "the enclosed thumb",
        "extended-finger direction `uol`",
        "an absolute palm orientation",
        "a second location in neutral space",
        "a contact on the moving hand's part",
        "the repetition tofroto",
        "the base shift `ul`",
        "the speed 0.7 of <rpt_motion>",
        "the speed 2 of <directedmotion>, with fast",
        "alternating on <directedmotion>",
        "<sign_manual holdover>",
        "the arm site `upperarm`",
        "H-SiGML writes the items of <mouthing_tier> one after another",
    ] {
        assert!(
            messages.iter().any(|m| m.contains(want)),
            "no warning `{want}` in {messages:#?}"
        );
    }
    // Every warning is at its element.
    assert!(
        w.iter().all(|d| d.span.is_some_and(|s| s.line > 1)),
        "{w:?}"
    );
    let (back, _) = read_gsigns(
        "back.sigml",
        &xml,
        &mut notation::NoIncludes,
        &Limits::default(),
    )
    .unwrap_or_else(|d| panic!("{:?}\n{xml}", d.iter().next()));
    assert_eq!(back.len(), 2);
    assert_eq!(back[0].gloss.as_deref(), Some("A & \"B\""));
    assert_eq!(back[0].speed, Some(1.25));
    // The text form: the manual part, one warning per sign with non-manual tiers or speed.
    let mut w = Vec::new();
    let text = notation::sigml::convert::to_hamnosys_text(&signs, &mut w);
    let dropped = w
        .iter()
        .filter(|d| {
            d.message
                .starts_with("the text form carries the manual part only")
        })
        .count();
    assert_eq!(dropped, 1, "{w:?}");
    assert_eq!(text.lines().count(), 2, "{text}");
    assert!(
        text.starts_with("A & \"B\"\t") && text.contains("\nCOMPOUND\t"),
        "{text}"
    );
    let (back, _) = notation::sigml::convert::read_signs("back.hns", &text).unwrap();
    assert_eq!(back.len(), 2);
    assert_eq!(back[1].manual.as_ref().map(|m| m.parts.len()), Some(2));
}

#[test]
fn read_signs_tells_the_form_by_the_content() {
    use notation::sigml::convert::read_signs;
    let (a, _) = read_signs("x", "LOOK\thamflathand hamextfingeru hampalml hamchest\n").unwrap();
    let (b, _) = read_signs(
        "x",
        "# a comment\n\nLOOK\t\u{E001}\u{E020}\u{E03E}\u{E052}\n",
    )
    .unwrap();
    assert_eq!(no_spans(&format!("{a:?}")), no_spans(&format!("{b:?}")));
    assert_eq!(a[0].gloss.as_deref(), Some("LOOK"));
    let e = read_signs("x", "hello world").unwrap_err();
    assert!(e
        .iter()
        .next()
        .unwrap()
        .message
        .contains("cannot tell which form"));
    let e = read_signs("x.hns", "X\thamflathand hamnonsense\n").unwrap_err();
    let d = e.iter().next().unwrap();
    assert_eq!(d.span.map(|s| (s.line, s.col)), Some((1, 15)), "{d:?}");
}

/// H-SiGML → gestural → read back: the gestural writer takes the grammar's signs too.
#[test]
fn algerian_hns_to_gestural_lowers_alike() {
    let Some(dir) = corpus("algerian_ALSL") else {
        return;
    };
    let (mut n, mut bad) = (0, Vec::new());
    for f in files(&dir) {
        let text = std::fs::read_to_string(&f).unwrap();
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        let Ok((signs, _)) =
            read_gsigns(&name, &text, &mut notation::NoIncludes, &Limits::default())
        else {
            continue;
        };
        for g in &signs {
            let Some(orig) = lowered(g) else { continue };
            n += 1;
            let xml = write_gestural::document(std::slice::from_ref(g));
            match read_gsigns(
                "back.sigml",
                &xml,
                &mut notation::NoIncludes,
                &Limits::default(),
            ) {
                Ok((b, _)) if lowered(&b[0]).as_ref() == Some(&orig) => {}
                Ok(_) => bad.push(format!("{name}: lowers otherwise\n{xml}")),
                Err(d) => bad.push(format!(
                    "{name}: {}\n{xml}",
                    d.iter().next().unwrap().message
                )),
            }
        }
    }
    for b in &bad {
        eprintln!("{b}");
    }
    eprintln!("{n} Algerian signs → gestural: {} differ", bad.len());
    assert!(bad.is_empty());
    assert!(n >= 410);
}

#[test]
fn a_split_location_after_a_movement_goes_to_gestural_as_a_target() {
    use notation::sigml::convert::{read_signs, to_gestural};
    let (a, _) = read_signs(
        "x.hns",
        "TWO\thamflathand hamextfingeru hampalml hamchest hammoveo hamparbegin hamchest hamplus hamstomach hamparend\n",
    )
    .unwrap();
    let xml = to_gestural(&a);
    assert!(xml.contains("<tgt_motion>"), "{xml}");
    let (b, _) = read_signs("back.sigml", &xml).unwrap();
    assert_eq!(lowered(&a[0]), lowered(&b[0]));
    assert!(lowered(&a[0]).is_some());
}
