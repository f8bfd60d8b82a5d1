//! `gebaar convert`: gestural SiGML, H-SiGML and HamNoSys text into each other.

mod common;
use common::*;

const GESTURAL: &str = r#"<?xml version="1.0" encoding="utf-8"?>
<sigml>
  <hamgestural_sign gloss="CHIN_TAP">
    <sign_nonmanual>
      <mouthing_tier>
        <mouth_picture picture="tap"/>
      </mouthing_tier>
    </sign_nonmanual>
    <sign_manual>
      <handconfig handshape="finger2" thumbpos="across"/>
      <handconfig extfidir="u" palmor="l"/>
      <location_bodyarm contact="touch" location="chin">
        <location_hand digits="2" location="tip"/>
      </location_bodyarm>
      <directedmotion direction="o" size="small" speed="1.2"/>
    </sign_manual>
  </hamgestural_sign>
</sigml>
"#;

const HNS_SIGML: &str = r#"<sigml>
  <hns_sign gloss="LOOK">
    <hamnosys_nonmanual>
      <hnm_eyebrows tag="RB"/>
    </hamnosys_nonmanual>
    <hamnosys_manual>
      <hamfinger23spread/><hamextfingeruo/><hampalmd/><hameyes/><hamclose/>
      <hammoveo/><hamsmallmod/>
    </hamnosys_manual>
  </hns_sign>
</sigml>
"#;

fn write(dir: &std::path::Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

fn err(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn gestural_to_hamnosys_text_and_back_to_gestural() {
    let dir = scratch("convert_text");
    let input = write(&dir, "tap.sigml", GESTURAL);
    let hns = dir.join("tap.hns");
    let hns = hns.to_str().unwrap();
    // The form from the ending; warnings at their elements; exit 0.
    let o = gebaar(&["convert", &input, "-o", hns]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let e = err(&o);
    assert!(
        e.contains("tap.sigml:3:3: warning: the text form carries the manual part only"),
        "{e}"
    );
    assert!(
        e.contains("tap.sigml:15:7: warning: the speed 1.2 of <directedmotion>"),
        "{e}"
    );
    let text = std::fs::read_to_string(hns).unwrap();
    let (gloss, string) = text.trim_end().split_once('\t').expect(&text);
    assert_eq!(gloss, "CHIN_TAP");
    // Twelve symbols in the HamNoSys font's code points ...
    assert_eq!(string.chars().count(), 12, "{text:?}");
    assert!(
        string
            .chars()
            .all(|c| ('\u{E000}'..='\u{E0FF}').contains(&c)),
        "{text:?}"
    );
    // ... these (read back from the text file).
    let o = gebaar(&["convert", hns, "-o", "-", "--to", "hamnosys-ascii"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert_eq!(
        String::from_utf8(o.stdout).unwrap(),
        "CHIN_TAP\thamfinger2 hamthumbacrossmod hamextfingeru hampalml hamchin hamseqbegin hamfingertip hamindexfinger hamseqend hamtouch hammoveo hamsmallmod\n"
    );
    // Back to gestural: it compiles.
    let back = dir.join("back.sigml");
    let back = back.to_str().unwrap();
    let o = gebaar(&["convert", hns, "-o", back, "--to", "gestural"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let xml = std::fs::read_to_string(back).unwrap();
    assert!(
        xml.contains(r#"<hamgestural_sign gloss="CHIN_TAP">"#),
        "{xml}"
    );
    assert!(
        xml.contains(r#"<location_bodyarm location="chin" contact="touch">"#),
        "{xml}"
    );
    let o = gebaar(&["check", back]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        err(&o)
    );
}

#[test]
fn hns_sigml_to_gestural_and_gestural_to_hns_sigml() {
    let dir = scratch("convert_hns");
    let input = write(&dir, "look.sigml", HNS_SIGML);
    let g = dir.join("look-gestural.sigml");
    let g = g.to_str().unwrap();
    let o = gebaar(&["convert", &input, "-o", g, "--to", "gestural"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    // The gestural form is exact: no warnings.
    assert!(!err(&o).contains("warning"), "{}", err(&o));
    let xml = std::fs::read_to_string(g).unwrap();
    for want in [
        r#"<eye_brows movement="RB"/>"#,
        r#"<handconfig handshape="finger23spread" extfidir="uo" palmor="d"/>"#,
        r#"<location_bodyarm location="eyes" contact="close"/>"#,
        r#"<directedmotion direction="o" size="small"/>"#,
    ] {
        assert!(xml.contains(want), "{want} in\n{xml}");
    }
    // And back to H-SiGML: the same symbols.
    let h = dir.join("look-hns.sigml");
    let h = h.to_str().unwrap();
    let o = gebaar(&["convert", g, "-o", h, "--to", "hns-sigml"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let hx = std::fs::read_to_string(h).unwrap();
    let symbols: Vec<&str> = hx
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with("<ham") && !l.starts_with("<hamnosys"))
        .collect();
    assert_eq!(
        symbols,
        [
            "<hamfinger23spread/>",
            "<hamextfingeruo/>",
            "<hampalmd/>",
            "<hameyes/>",
            "<hamclose/>",
            "<hammoveo/>",
            "<hamsmallmod/>"
        ]
    );
    assert!(hx.contains(r#"<hnm_eyebrows tag="RB"/>"#), "{hx}");
    let o = gebaar(&["check", h]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
}

#[test]
fn the_form_must_be_known() {
    let dir = scratch("convert_form");
    let input = write(&dir, "tap.sigml", GESTURAL);
    // A .sigml OUT needs --to: a command-line error naming the forms.
    let out = dir.join("out.sigml");
    let o = gebaar(&["convert", &input, "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = err(&o);
    assert!(
        e.contains("--to gestural or --to hns-sigml") && e.contains("hamnosys-ascii"),
        "{e}"
    );
    assert!(!out.exists());
    // Standard output needs --to too.
    let o = gebaar(&["convert", &input, "-o", "-"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("needs --to"), "{}", err(&o));
    // An unknown form is named with the choices.
    let o = gebaar(&["convert", &input, "-o", "-", "--to", "ascii"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("unknown form `ascii`"), "{}", err(&o));
    // An ending that names no form.
    let o = gebaar(&["convert", &input, "-o", dir.join("x.txt").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("cannot tell the form"), "{}", err(&o));
}

#[test]
fn writes_standard_output() {
    let dir = scratch("convert_stdout");
    let input = write(&dir, "tap.sigml", GESTURAL);
    let o = gebaar(&["convert", &input, "-o", "-", "--to", "hns-sigml"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(
        out.starts_with("<?xml") && out.contains(r#"<hns_sign gloss="CHIN_TAP">"#),
        "{out}"
    );
    assert!(
        out.contains(r#"<hnm_mouthpicture picture="tap"/>"#),
        "{out}"
    );
    let o = gebaar(&["convert", &input, "-o", "-", "--to", "hamnosys-ascii"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert_eq!(
        String::from_utf8(o.stdout).unwrap(),
        "CHIN_TAP\thamfinger2 hamthumbacrossmod hamextfingeru hampalml hamchin hamseqbegin hamfingertip hamindexfinger hamseqend hamtouch hammoveo hamsmallmod\n"
    );
}

#[test]
fn input_errors_exit_1_at_their_place() {
    let dir = scratch("convert_bad");
    let bad = write(
        &dir,
        "bad.sigml",
        "<sigml>\n  <hns_sign gloss=\"X\">\n    <hamnosys_manual><hamflathnd/></hamnosys_manual>\n  </hns_sign>\n</sigml>\n",
    );
    let o = gebaar(&["convert", &bad, "-o", dir.join("x.hns").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err(&o).contains("bad.sigml:3:22: error: <hamflathnd/> is not a HamNoSys 4 symbol"),
        "{}",
        err(&o)
    );
    assert!(!dir.join("x.hns").exists());
    let text = write(&dir, "bad.hns", "X\thamflathand hammoveq\n");
    let o = gebaar(&["convert", &text, "-o", "-", "--to", "gestural"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(err(&o).contains("bad.hns:1:15: error:"), "{}", err(&o));
}
