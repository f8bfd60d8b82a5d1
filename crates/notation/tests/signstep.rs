//! SignSTEP parsing: structure, timing words, tempo scopes, units, aliases, defaults.

use notation::signstep::SignStep;
use notation::{ActionKind, Node, NotationParser, Score, TurnMode, Vec3};

fn parse(text: &str) -> Score {
    match SignStep.parse("t.signstep.xml", text) {
        Ok(s) => s,
        Err(d) => panic!("{}", d.render("t.signstep.xml", text)),
    }
}

fn durations(node: &Node) -> Vec<f64> {
    let mut out = Vec::new();
    node.for_each_action(&mut |a| out.push(a.duration));
    out
}

const TURN_FAST: &str =
    r#"<turn part="l_elbow"><rotation axis="x" angle="0.5"/><speed value="fast"/></turn>"#;

#[test]
fn speed_words_are_beats_of_one_second() {
    let mut body = String::from("<seq>");
    for w in ["very_fast", "fast", "intermedia", "slow", "very_slow"] {
        body.push_str(&format!(
            r#"<turn part="r_shoulder"><speed value="{w}"/><rotation axis="0 0 1" angle="0.1"/></turn>"#
        ));
    }
    body.push_str("</seq>");
    let s = parse(&format!(
        "<signstep><library><action>{body}</action></library></signstep>"
    ));
    assert_eq!(durations(&s.played().body), vec![0.25, 0.5, 1.0, 2.0, 4.0]);
}

#[test]
fn tempo_in_head_and_blocks() {
    let s = parse(&format!(
        r#"<signstep>
  <head><set_tempo value="0.5"/></head>
  <library><action><seq>
    {TURN_FAST}
    <par>
      {TURN_FAST}
      <set_tempo value="2"/>
      {TURN_FAST}
      <seq>{TURN_FAST}</seq>
    </par>
    {TURN_FAST}
  </seq></action></library>
</signstep>"#
    ));
    // fast = 0.5 beat: 0.25 s at 0.5 s/beat; after set_tempo 2 inside the par: 1 s, also in
    // the nested seq; back outside the par the head tempo holds again.
    assert_eq!(
        durations(&s.played().body),
        vec![0.25, 0.25, 1.0, 1.0, 0.25]
    );
}

#[test]
fn time_units() {
    let s = parse(
        r#"<signstep><head><set_tempo value="0.25"/></head><library><action><seq>
        <turn part="l_elbow"><rotation axis="x" angle="0.1"/><time value="1.5" unit="second"/></turn>
        <turn part="l_elbow"><rotation axis="x" angle="0.1"/><time value="0.01" unit="minute"/></turn>
        <turn part="l_elbow"><time value="4" unit="beat"/><rotation axis="x" angle="0.1"/></turn>
        <hold><time value="2" unit="second"/></hold>
        </seq></action></library></signstep>"#,
    );
    let d = durations(&s.played().body);
    assert_eq!(d[0], 1.5);
    assert!((d[1] - 0.6).abs() < 1e-6);
    assert_eq!(d[2], 1.0);
    assert_eq!(d[3], 2.0);
}

#[test]
fn rotation_axis_forms_and_modes() {
    let s = parse(
        r#"<signstep><library><action><seq>
        <turn part="l_elbow"><rotation axis="0 3 4" angle="1"/><speed value="fast"/></turn>
        <turn part="l_elbow" mode="absolute"><rotation axis="-z" angle="-0.5"/><speed value="fast"/></turn>
        <trans part="HumanoidRoot"><dir axis="0 0 2" distance="0.1"/><speed value="fast"/></trans>
        </seq></action></library></signstep>"#,
    );
    let Node::Seq(b) = &s.played().body else {
        panic!()
    };
    let acts: Vec<_> = b
        .children
        .iter()
        .map(|c| match c {
            Node::Action(a) => a.clone(),
            _ => panic!(),
        })
        .collect();
    match acts[0].kind {
        ActionKind::Turn(t) => {
            assert!((t.axis - Vec3::new(0.0, 0.6, 0.8)).length() < 1e-6);
            assert_eq!(t.angle, 1.0);
            assert_eq!(t.mode, TurnMode::Relative);
        }
        _ => panic!(),
    }
    match acts[1].kind {
        ActionKind::Turn(t) => {
            assert_eq!(t.axis, Vec3::NEG_Z);
            assert_eq!(t.mode, TurnMode::Absolute);
        }
        _ => panic!(),
    }
    match acts[2].kind {
        ActionKind::Trans { displacement } => {
            assert!((displacement - Vec3::new(0.0, 0.0, 0.1)).length() < 1e-6)
        }
        _ => panic!(),
    }
    assert_eq!(acts[2].joint.unwrap().name(), "humanoid_root");
    assert_eq!(acts[0].span.line, 2);
}

#[test]
fn joint_names_accept_h_anim_1_and_2_and_the_dtd_spellings() {
    for (written, canonical) in [
        ("l_wrist", "l_radiocarpal"),
        ("l_radiocarpal", "l_radiocarpal"),
        ("r_thumb1", "r_carpometacarpal_1"),
        ("r_index3", "r_carpal_distal_interphalangeal_2"),
        ("humanoidRoot", "humanoid_root"),
        ("humanoid", "humanoid_root"),
        ("HumanoidRoot", "humanoid_root"),
        ("upper_neck", "vc2"),
        ("lower_neck", "vc4"),
    ] {
        let text = format!(
            r#"<signstep><library><action><turn part="{written}"><rotation axis="x" angle="0.1"/><speed value="fast"/></turn></action></library></signstep>"#
        );
        let s = SignStep.parse("t", &text).unwrap();
        let mut got = None;
        s.played().body.for_each_action(&mut |a| got = a.joint);
        assert_eq!(got.unwrap().name(), canonical, "{written}");
    }
}

#[test]
fn start_picks_the_action_and_world_is_kept() {
    let s = parse(&format!(
        r#"<?xml version="1.0"?>
<!-- a comment -->
<signstep>
  <head><world url="avatars/jin.wrl"/><start action="b" library="two"/></head>
  <library name="one"><action name="b">{TURN_FAST}</action></library>
  <library name="two"><action name="a">{TURN_FAST}</action><action name="b">{TURN_FAST}</action></library>
</signstep>"#
    ));
    assert_eq!(s.start, (1, 1));
    assert_eq!(s.world.as_deref(), Some("avatars/jin.wrl"));
    assert_eq!(s.find_action("b", None), Some((0, 0)));
    assert_eq!(s.find_action("b", Some("two")), Some((1, 1)));
    assert_eq!(s.action_names(), vec!["one/b", "two/a", "two/b"]);
    // Without <start>, the first action of the first library plays.
    let s = parse(&format!(
        r#"<signstep><library><action name="x">{TURN_FAST}</action><action name="y">{TURN_FAST}</action></library></signstep>"#
    ));
    assert_eq!(s.start, (0, 0));
}

#[test]
fn missing_part_uses_the_dtd_default_with_a_warning() {
    let s = parse(
        r#"<signstep><library><action><turn><rotation axis="x" angle="0.1"/><speed value="fast"/></turn></action></library></signstep>"#,
    );
    let mut j = None;
    s.played().body.for_each_action(&mut |a| j = a.joint);
    assert_eq!(j.unwrap().name(), "l_shoulder");
    assert_eq!(s.warnings.len(), 1);
    assert!(s.warnings[0].message.contains("DTD default l_shoulder"));
}

#[test]
fn recognises_by_content() {
    assert!(SignStep.recognises("<signstep>"));
    assert!(SignStep.recognises("\u{feff}<?xml version=\"1.0\"?>\n<!-- c -->\n<!DOCTYPE signstep SYSTEM \"s.dtd\">\n<signstep >"));
    assert!(!SignStep.recognises("<sigml>"));
    assert!(!SignStep.recognises("<signstepx>"));
    assert!(!SignStep.recognises(""));
    let p = notation::detect(None, "<signstep/>").unwrap();
    assert_eq!(p.name(), "signstep");
    assert_eq!(
        notation::detect(Some(std::path::Path::new("a.sigml")), "<sigml/>")
            .unwrap()
            .name(),
        "sigml"
    );
    assert!(notation::detect(Some(std::path::Path::new("a.xml")), "<html/>").is_none());
}

#[test]
fn size_and_action_limits_are_enforced() {
    let text = "<signstep>".to_string() + &" ".repeat(2000) + "</signstep>";
    let limits = notation::signstep::Limits {
        max_bytes: 1000,
        ..Default::default()
    };
    let e = notation::signstep::parse_with_limits("t", &text, limits).unwrap_err();
    assert!(
        e.to_string().contains("more than the limit of 1000 bytes"),
        "{e}"
    );
    let limits = notation::signstep::Limits {
        max_actions: 2,
        ..Default::default()
    };
    let text = format!("<signstep><library><action><seq>{TURN_FAST}{TURN_FAST}{TURN_FAST}</seq></action></library></signstep>");
    let e = notation::signstep::parse_with_limits("t", &text, limits).unwrap_err();
    assert!(e.to_string().contains("more than 2 actions"), "{e}");
}

#[test]
fn every_example_sign_parses() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/signs");
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.display().to_string();
        if !name.ends_with(".signstep.xml") {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        let s = SignStep
            .parse(&name, &text)
            .unwrap_or_else(|d| panic!("{}", d.render(&name, &text)));
        assert!(s.warnings.is_empty(), "{name}: {:?}", s.warnings);
        n += 1;
    }
    assert!(n >= 8, "only {n} example signs");
}

/// Found by the `signstep` fuzz target's neighbour check: detection looks at the first
/// 4 KiB, which may end inside a multi-byte character; it must not panic there.
#[test]
fn detection_cuts_the_head_at_a_character_boundary() {
    for pad in 4090..4100 {
        let text = format!(
            "<!--{}\u{feff}\u{20ac}-->\n<signstep/>",
            "x".repeat(pad - 4)
        );
        let _ = SignStep.recognises(&text);
        let _ = notation::detect(None, &text);
    }
}

/// A big script is read on two threads, its second half from an action, a block or a
/// leaf near its middle: the result must be the same as reading it on one thread, for
/// every place it could be split, in good scripts and broken ones (the second reader
/// stops at the first thing to report, and the first reads that itself).
#[test]
fn reading_on_two_threads_gives_what_one_thread_reads() {
    use notation::signstep::{parse_split_from, parse_with_limits, Limits};
    const T: &str =
        r#"<turn part="l_elbow"><rotation axis="x" angle="0.5"/><speed value="fast"/></turn>"#;
    let examples = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/signs");
    let mut scripts: Vec<(String, Limits)> = Vec::new();
    for e in std::fs::read_dir(examples).unwrap() {
        let p = e.unwrap().path();
        if p.to_string_lossy().ends_with(".signstep.xml") {
            scripts.push((std::fs::read_to_string(p).unwrap(), Limits::default()));
        }
    }
    scripts.push((
        notation::signstep::synthetic_script(6_000),
        Limits::default(),
    ));
    let wrap = |lib: &str| {
        format!(
            "<?xml version=\"1.0\"?>\n<signstep>\n<head><set_tempo value=\"0.8\"/><start action=\"b\"/></head>\n{lib}\n</signstep>\n"
        )
    };
    let good = format!(
        "<library name=\"x\">\n<action name=\"a\"><seq>\n{T}\n<!-- c -->\n<par>{T}<seq>{T}{T}</seq></par>\n{T}\n</seq></action>\n<action name=\"b\">{T}</action>\n</library>\n<library><action name=\"c\"><par>{T}\n{T}</par></action></library>"
    );
    scripts.push((wrap(&good), Limits::default()));
    let broken = [
        // An unknown joint, a missing speed, a bad attribute, text, an unknown element.
        good.replace("<par>", "<par><turn part=\"l_elbo\"><rotation axis=\"x\" angle=\"1\"/><speed value=\"fast\"/></turn>"),
        good.replacen("<speed value=\"fast\"/>", "", 3),
        good.replace("<seq>", "<seq foo=\"1\">"),
        good.replace("<!-- c -->", "stray text"),
        good.replace("<!-- c -->", "<turnn/>"),
        // Two actions of one name; an action with two children; an empty block.
        good.replace("name=\"b\"", "name=\"a\""),
        good.replace("<action name=\"b\">", "<action name=\"b\"><seq>{T}</seq>").replace("{T}", T),
        good.replace("<!-- c -->", "<par></par>"),
        // A tempo change in a block (such a file is not split), a missing close, CDATA.
        good.replace("<!-- c -->", "<set_tempo value=\"2\"/>"),
        good.replace("</seq></action>\n<action name=\"b\">", "</seq>\n<action name=\"b\">"),
        good.replace("<!-- c -->", "<![CDATA[x]]>"),
        // A turn without a part (a warning).
        good.replace("<par><turn part=\"l_elbow\">", "<par><turn>"),
    ];
    for b in broken {
        scripts.push((wrap(&b), Limits::default()));
    }
    // Limits met in the second half: actions and depth.
    let tight = Limits {
        max_actions: 5,
        ..Limits::default()
    };
    scripts.push((wrap(&good), tight));
    let shallow = Limits {
        max_depth: 5,
        ..Limits::default()
    };
    scripts.push((wrap(&good), shallow));
    // Every split a file can have: the reader splits at the first of these tags from
    // where it is asked to (each other place gives the same split as the next of them).
    let splits = |text: &str| -> Vec<usize> {
        text.match_indices('<')
            .map(|(i, _)| i)
            .filter(|&i| {
                ["<action", "<seq", "<par", "<turn", "<trans", "<hold"]
                    .iter()
                    .any(|t| {
                        text[i..].starts_with(t)
                            && text[i + t.len()..].starts_with([' ', '>', '/', '\n', '\t', '\r'])
                    })
            })
            .collect()
    };
    let mut compared = 0;
    for (text, limits) in &scripts {
        let one = parse_with_limits("t.signstep.xml", text, *limits);
        for from in splits(text) {
            if let Some(two) = parse_split_from("t.signstep.xml", text, *limits, from) {
                compared += 1;
                assert_eq!(one, two, "split from byte {from} of:\n{text}");
            }
        }
    }
    assert!(compared > 300, "{compared} splits compared");
}

/// A script over the size from which files are split is read on two threads where there
/// are two cores, as users' files are: the same score as one thread reads.
#[test]
fn a_big_script_reads_the_same_on_two_threads() {
    use notation::signstep::{parse_one_thread, synthetic_script, Limits};
    let text = synthetic_script(3 << 20);
    let two = SignStep.parse("big.signstep.xml", &text).unwrap();
    let one = parse_one_thread("big.signstep.xml", &text, Limits::default()).unwrap();
    assert!(two.libraries.iter().map(|l| l.actions.len()).sum::<usize>() > 1000);
    assert_eq!(one, two);
    // Broken near its end: the same diagnostics.
    let broken = text.replacen("very_slow", "verry_slow", 1);
    let at = text.rfind("very_slow").unwrap();
    let broken_late = format!("{}verry{}", &text[..at], &text[at + 4..]);
    for t in [broken, broken_late] {
        let two = SignStep.parse("big.signstep.xml", &t).unwrap_err();
        let one = parse_one_thread("big.signstep.xml", &t, Limits::default()).unwrap_err();
        assert_eq!(one, two);
    }
}
