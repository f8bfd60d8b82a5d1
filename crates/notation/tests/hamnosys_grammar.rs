//! Hand-checked HamNoSys 4 strings and the structure the grammar must give them (written
//! from the HamNoSys 4 documentation's descriptions of symmetry, brackets, split hands,
//! replacement, repetition, between, sites and contact).

use diag::{Diagnostic, Span};
use hanim::{BodySide, Digits, HandPart, Location};
use notation::sigml::gsign::*;
use notation::target::{BaseShape, Proximity, ThumbPos};

fn read(s: &str) -> (Manual, Vec<Diagnostic>) {
    let mut errors = Vec::new();
    let mut warnings = Vec::new();
    let g =
        notation::hamnosys::read_string(None, s, Span::new(0, 1, 1), &mut errors, &mut warnings);
    assert!(errors.is_empty(), "{s}: {errors:?}");
    (g.unwrap().manual.unwrap(), warnings)
}

fn errors(s: &str) -> Vec<Diagnostic> {
    let mut errors = Vec::new();
    let mut warnings = Vec::new();
    let g =
        notation::hamnosys::read_string(None, s, Span::new(0, 1, 1), &mut errors, &mut warnings);
    assert!(g.is_none() && !errors.is_empty(), "{s} should fail");
    errors
}

fn hand(p: &Posture) -> &HandConfig {
    match p {
        Posture::Hand(h) => h,
        other => panic!("not a handconfig: {other:?}"),
    }
}

fn body(p: &Posture) -> &BodyLoc {
    match p {
        Posture::Loc(Loc::Body(b)) => b,
        other => panic!("not a body location: {other:?}"),
    }
}

fn letters(d: &Option<Dir>) -> &str {
    d.as_ref().map_or("", |d| d.letters.as_str())
}

#[test]
fn mirrored_symmetry_handshape_orientation_site_and_movement() {
    let (m, w) = read("hamsymmlr hamflathand hamextfingeru hampalml hamchest hammoveo");
    assert!(w.is_empty(), "{w:?}");
    assert!(m.flags.both_hands && m.flags.lr_symm && !m.flags.outofphase);
    assert_eq!(m.postures.len(), 2);
    let h = hand(&m.postures[0]);
    assert_eq!(h.shape.base, Some(BaseShape::Flat));
    assert_eq!(letters(&h.extfidir), "u");
    assert_eq!(letters(&h.palmor), "l");
    assert_eq!(body(&m.postures[1]).location, Some(Location::Chest));
    assert!(
        matches!(&m.motions[..], [Motion::Directed { direction, size: Size::Normal, .. }] if direction.letters == "o")
    );
}

#[test]
fn symmetry_modifiers() {
    let (m, _) = read("hamsymmpar hamalternatingmotion hamfist hamextfingero hampalmd hammoveu");
    assert!(m.flags.both_hands && !m.flags.lr_symm && m.flags.outofphase);
    let (m, _) =
        read("hamsymmlr hamfingerstraightmod hamlargemod hamfist hamextfingero hampalmd hammoveu");
    assert!(m.flags.lr_symm && m.flags.oi_symm && m.flags.ud_symm);
    let (m, _) = read("hamnondominant hamfist hamextfingero hampalmd");
    assert!(m.flags.nondominant && !m.flags.both_hands);
}

#[test]
fn handshape_modifiers() {
    let (m, _) = read("hamfinger2 hamthumbacrossmod hamfingerbendmod hamextfingero hampalmd");
    let h = hand(&m.postures[0]);
    assert_eq!(h.shape.base, Some(BaseShape::Finger2));
    assert_eq!(h.shape.thumb, Some(ThumbPos::Across));
    assert_eq!(h.shape.main_bend.map(|b| b.0), Some([1.0, 0.0, 0.0]));
    // A bend for one finger; a finger alone takes the base's role.
    let (m, _) = read("hamfinger2345 hammiddlefinger hamfingerhookmod hamextfingeru hampalml");
    let h = hand(&m.postures[0]);
    assert_eq!(h.shape.bends[2].map(|b| b.0), Some([0.0, 1.0, 1.0]));
    let (m, _) = read("hamfinger2 hampinky hamextfingeru hampalml");
    assert_eq!(hand(&m.postures[0]).shape.special, Some(Digits(0b10000)));
    // Two handshapes with `between`; two directions with `between`.
    let (m, _) =
        read("hamfist hambetween hamflathand hamextfingeru hambetween hamextfingerul hampalml");
    let h = hand(&m.postures[0]);
    assert_eq!(h.shape.base, Some(BaseShape::Fist));
    assert_eq!(h.second.base, Some(BaseShape::Flat));
    assert_eq!(letters(&h.second_extfidir), "ul");
}

#[test]
fn sites_with_sides_between_and_contact() {
    let (m, _) = read("hamflathand hamextfingeru hampalml hamchin hambetween hamlips hamtouch");
    let b = body(&m.postures[1]);
    assert_eq!(b.location, Some(Location::Chin));
    assert_eq!(b.second, Some((Some(Location::Lips), None)));
    assert_eq!(b.contact, Some(Proximity::Touch));
    // A side after the site is the dominant side, before it the other.
    let (m, _) = read("hamflathand hamextfingeru hampalml hamshoulders hamlrat hamclose");
    let b = body(&m.postures[1]);
    assert_eq!(b.side, Some(BodySideSpec::At(BodySide::Right)));
    assert_eq!(b.contact, Some(Proximity::Close));
    let (m, _) = read("hamflathand hamextfingeru hampalml hamlrbeside hamcheek");
    assert_eq!(
        body(&m.postures[1]).side,
        Some(BodySideSpec::Beside(BodySide::Left))
    );
    // The part of the hand that touches: `[ touch fingertip indexfinger ]`.
    let (m, _) = read("hamfinger2 hamextfingeru hampalml hamchin hamseqbegin hamtouch hamfingertip hamindexfinger hamseqend");
    let b = body(&m.postures[1]);
    assert_eq!(b.contact, Some(Proximity::Touch));
    let e = b.effector.as_ref().unwrap();
    assert_eq!(e.spot, HandOrArm::Hand(HandPart::Tip));
    assert_eq!(e.digits, Digits(0b00010));
}

#[test]
fn split_hands_locations_and_movements() {
    let (m, _) = read(
        "hamparbegin hamfist hamextfingeru hampalml hamplus hamflathand hamextfingerr hampalmd hamparend \
         hamparbegin hamshoulders hamlrat hamplus hamlrat hamshoulders hamparend \
         hamparbegin hammoveo hamplus hammovei hamparend",
    );
    match &m.postures[0] {
        Posture::SplitHand(a, b) => {
            assert_eq!(a.shape.base, Some(BaseShape::Fist));
            assert_eq!(b.shape.base, Some(BaseShape::Flat));
            assert_eq!(letters(&b.palmor), "d");
        }
        p => panic!("{p:?}"),
    }
    match &m.postures[1] {
        Posture::SplitLoc(Loc::Body(a), Loc::Body(b)) => {
            assert_eq!(a.side, Some(BodySideSpec::At(BodySide::Right)));
            assert_eq!(b.side, Some(BodySideSpec::At(BodySide::Left)));
        }
        p => panic!("{p:?}"),
    }
    match &m.motions[..] {
        [Motion::Split {
            dominant, other, ..
        }] => {
            assert!(
                matches!(&**dominant, Motion::Directed { direction, .. } if direction.letters == "o")
            );
            assert!(
                matches!(&**other, Motion::Directed { direction, .. } if direction.letters == "i")
            );
        }
        mo => panic!("{mo:?}"),
    }
}

#[test]
fn hand_constellation() {
    let (m, _) = read(
        "hamsymmlr hamflathand hamextfingero hampalmd hamparbegin hampalm hamplus hamhandback hamparend hamtouch hamchest",
    );
    match &m.postures[1] {
        Posture::Constellation(c) => {
            assert_eq!(c.contact, Some(Proximity::Touch));
            assert_eq!(
                c.dominant.as_ref().unwrap().spot,
                HandOrArm::Hand(HandPart::Palm)
            );
            assert_eq!(
                c.other.as_ref().unwrap().spot,
                HandOrArm::Hand(HandPart::HandBack)
            );
            assert_eq!(c.at.as_ref().unwrap().location, Some(Location::Chest));
        }
        p => panic!("{p:?}"),
    }
}

#[test]
fn nested_brackets_and_replacement() {
    let (m, _) = read(
        "hamflathand hamextfingero hampalmd hamparbegin hamseqbegin hammoveu hammoved hamseqend hamreplace hamfist hamparend",
    );
    match &m.motions[..] {
        [Motion::Par { parts, .. }] => {
            assert!(
                matches!(&parts[0], Motion::Seq { parts, fused: false, .. } if parts.len() == 2)
            );
            match &parts[1] {
                Motion::Target { motion, target, .. } => {
                    assert!(matches!(**motion, Motion::ChangePosture { .. }));
                    assert_eq!(hand(&target[0]).shape.base, Some(BaseShape::Fist));
                }
                p => panic!("{p:?}"),
            }
        }
        mo => panic!("{mo:?}"),
    }
    // Fusion brackets: one fused sequence.
    let (m, _) =
        read("hamfist hamextfingero hampalmd hamfusionbegin hammoveu hammovel hamfusionend");
    assert!(matches!(&m.motions[..], [Motion::Seq { fused: true, .. }]));
}

#[test]
fn repetition_and_circles() {
    let (m, _) = read("hamfist hamextfingero hampalmd hammoveo hamsmallmod hamfast hamrepeatfromstartseveral hamalternatingmotion");
    match &m.motions[..] {
        [Motion::Repeat {
            motion,
            repetition,
            manner,
            ..
        }] => {
            assert_eq!(*repetition, Repetition::FromStartSeveral);
            assert!(manner.alternating);
            assert!(
                matches!(&**motion, Motion::Directed { size: Size::Small, manner, .. } if manner.fast)
            );
        }
        mo => panic!("{mo:?}"),
    }
    let (m, _) = read("hamfist hamextfingero hampalmd hamcircleo hamclocku hamclockd hamellipseh hamsmallmod hamlargemod");
    match &m.motions[..] {
        [Motion::Circular {
            axis,
            start,
            end,
            ellipse,
            size,
            ..
        }] => {
            assert_eq!(axis.letters, "o");
            assert_eq!(letters(start), "u");
            assert_eq!(letters(end), "d");
            assert_eq!(
                ellipse.as_ref().map(|e| (e.0.letters.as_str(), e.1)),
                Some(("l", Size::Small))
            );
            assert_eq!(*size, Size::Big);
        }
        mo => panic!("{mo:?}"),
    }
    // An arc and its size, a movement ending in contact at the last site.
    let (m, _) =
        read("hamfist hamextfingero hampalmd hamchest hammoveu hamarcl hamlargemod hamtouch");
    match &m.motions[..] {
        [Motion::Directed { curve, target, .. }] => {
            assert_eq!(
                curve.as_ref().map(|c| (c.0.letters.as_str(), c.1)),
                Some(("l", Size::Big))
            );
            assert_eq!(body(&target[0]).contact, Some(Proximity::Touch));
            assert_eq!(body(&target[0]).location, Some(Location::Chest));
        }
        mo => panic!("{mo:?}"),
    }
}

#[test]
fn real_corpus_defects_are_warnings() {
    // `+` outside brackets: a compound of two parts.
    let (m, w) = read("hamflathand hamextfingeru hampalml hamchest hamplus hamfist hamextfingero hampalmd hamchin");
    assert_eq!(m.parts.len(), 2);
    assert!(w.iter().any(|d| d.message.contains("compound")), "{w:?}");
    // A bracket left open at the end.
    let (m, w) = read("hamflathand hamextfingeru hampalml hamparbegin hammoveo hamreplace hamfist");
    assert!(matches!(&m.motions[..], [Motion::Par { .. }]));
    assert!(w.iter().any(|d| d.message.contains("not closed")), "{w:?}");
}

#[test]
fn errors_name_the_token_and_what_was_expected() {
    let e = errors("hamflathand hamextfingeru hampalml hamparend");
    assert!(
        e[0].message.contains("<hamparend/>") && e[0].message.contains("no bracket is open"),
        "{e:?}"
    );
    let e = errors("hamextfingeru hampalml hammoveo hamchin hamflathand");
    assert!(
        e[0].message.contains("<hamflathand/> cannot stand here"),
        "{e:?}"
    );
    assert_eq!(e[0].span.map(|s| s.col), Some(41));
    let e = errors("hamflathand hamextfingeruu");
    assert!(
        e[0].message.contains("did you mean `hamextfingeru`"),
        "{e:?}"
    );
    let e = errors("\u{E001}\u{E020}\u{1F600}");
    assert!(e[0].message.contains("U+1F600"), "{e:?}");
    let e = errors("  ");
    assert!(e[0].message.contains("no HamNoSys symbols"), "{e:?}");
}

#[test]
fn code_points_and_names_read_alike() {
    let (a, _) = read("\u{E001}\u{E020}\u{E03E}\u{E052}\u{E0D1}\u{E089}");
    let (b, _) = read("flathand,extfingeru,palml,chest,touch,moveo");
    let strip = |m: &Manual| format!("{m:?}").split("span:").count();
    assert_eq!(strip(&a), strip(&b));
    assert_eq!(hand(&a.postures[0]).shape.base, Some(BaseShape::Flat));
    assert_eq!(body(&b.postures[1]).contact, Some(Proximity::Touch));
}
