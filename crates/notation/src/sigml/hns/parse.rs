//! The HamNoSys 4 grammar: a token string into the typed sign ([`Manual`]) that the
//! gestural parser produces, so both forms share one lowering.
//!
//! ```text
//! manual    := part ("+" part)*                 a "+" outside brackets: a compound (warning)
//! part      := nondominant? symm? posture* action*
//! symm      := (symmlr | symmpar) alternatingmotion? nonipsi?
//! posture   := handconfig | "(" handconfig "+" handconfig ")"
//!            | location | "(" location "+" location ")"
//!            | "(" handsite "+" handsite ")" contact? location?     hand constellation
//! handconfig:= handshape? extfinger ("between" extfinger)? palm? ("between" palm)?
//! handshape := base thumb? bend* (digit+ bend?)* ("between" handshape)?
//! location  := side? site side? ("between" side? site side?)? behind? effector? contact?
//!            | handsite …                                          on the other hand
//! effector  := "[" contact? handsite "]"                           the part that goes there
//! action    := simple repeat* alternatingmotion?
//!            | "(" action+ ")" | "[" action+ "]" | "{" action+ "}" | "(" action+ "+" action+ ")"
//! simple    := (move ("between" move)? | circle clock* ellipse? | wristmotion | fingerplay digit*
//!              | nomotion | replace handconfig-or-split location?)
//!              (arc | wavy | zigzag | small | large | fast | slow | tense | rest | halt)* location?
//! ```
//!
//! `side` before a site is the non-dominant side, after it the dominant side; `behind`
//! after a site is its back (the gestural `side="dorsal"`); `hampalm` or `hamhandback`
//! after a part of the hand is that part's palm or back side.  After a movement, a
//! location is its target, and a contact alone is, in a two-handed part, the hands'
//! constellation (naming no parts: those of the last one), in a one-handed part the
//! contact at the last location.  A straight modifier on a cee before any opening is its
//! slack opening (also after the cee's bend).  Defects
//! common in real corpora are warnings that say what was assumed (a `+` outside
//! brackets, brackets left open at the end); anything else is an error at the token,
//! naming it and what the grammar expects there.

use super::tokens::{BendMod, HandSiteKind, Kind};
use crate::sigml::gsign::*;
use crate::target::{Bend, CeeOpening, Proximity};
use diag::{Diagnostic, Span};
use hanim::{BodySide, Digits, Face, HandPart};

/// A token with where it was written.
#[derive(Clone, Copy, Debug)]
pub struct Tok {
    pub kind: Kind,
    pub name: &'static str,
    pub span: Span,
}

/// Most nesting of brackets.
const MAX_NESTING: usize = 32;

struct P<'a, 'd> {
    t: &'a [Tok],
    i: usize,
    end: Span,
    errors: &'d mut Vec<Diagnostic>,
    warnings: &'d mut Vec<Diagnostic>,
    depth: usize,
    /// The last location written (a contact after a movement lands there).
    last_loc: Option<Loc>,
    /// The part being read is two-handed (a symmetry operator, or split handshapes first).
    two_handed: bool,
}

type R<T> = Result<T, ()>;

fn dir(letters: &str) -> Dir {
    Dir::parse(letters).expect("token letters are directions")
}

fn bend_of(m: BendMod) -> [f32; 3] {
    match m {
        BendMod::Straight => [0.0, 0.0, 0.0],
        BendMod::Bent => [1.0, 0.0, 0.0],
        BendMod::Hooked => [0.0, 1.0, 1.0],
        BendMod::DoubleBent => [1.0, 1.0, 0.0],
        BendMod::DoubleHooked => [1.0, 1.0, 1.0],
    }
}

/// Two modifiers written together: straight + bent is half bent, bent + hooked is round.
fn bend_pair(a: BendMod, b: BendMod) -> Option<[f32; 3]> {
    match (a, b) {
        (BendMod::Straight, BendMod::Bent) => Some([0.5, 0.0, 0.0]),
        (BendMod::Bent, BendMod::Hooked) => Some([0.5, 0.5, 0.5]),
        _ => None,
    }
}

fn is_contact(k: Kind) -> bool {
    matches!(
        k,
        Kind::Touch
            | Kind::Close
            | Kind::ArmExtended
            | Kind::Brushing
            | Kind::Interlock
            | Kind::Cross
    )
}

fn is_hand_site(k: Kind) -> bool {
    matches!(k, Kind::HandSite(_) | Kind::Digit(_))
}

fn is_site_start(k: Kind) -> bool {
    matches!(k, Kind::Body(_) | Kind::LrAt | Kind::LrBeside) || is_hand_site(k)
}

fn is_handconfig_start(k: Kind) -> bool {
    matches!(k, Kind::Shape(_) | Kind::ExtFinger(_) | Kind::Palm(_))
}

fn is_action_start(k: Kind) -> bool {
    matches!(
        k,
        Kind::Move(_)
            | Kind::Circle(_)
            | Kind::Wrist(_)
            | Kind::FingerPlay
            | Kind::NoMotion
            | Kind::Replace
            | Kind::MoveCross
            | Kind::MoveX
            | Kind::ParBegin
            | Kind::SeqBegin
            | Kind::FusionBegin
    )
}

impl<'a, 'd> P<'a, 'd> {
    fn peek(&self) -> Option<Tok> {
        self.t.get(self.i).copied()
    }
    fn peek_kind(&self) -> Option<Kind> {
        self.peek().map(|t| t.kind)
    }
    fn peek_at(&self, n: usize) -> Option<Kind> {
        self.t.get(self.i + n).map(|t| t.kind)
    }
    fn here(&self) -> Span {
        self.peek().map_or(self.end, |t| t.span)
    }
    fn bump(&mut self) -> Tok {
        let t = self.t[self.i];
        self.i += 1;
        t
    }
    fn eat(&mut self, k: Kind) -> Option<Tok> {
        (self.peek_kind() == Some(k)).then(|| self.bump())
    }
    fn err<T>(&mut self, span: Span, msg: impl Into<String>) -> R<T> {
        self.errors
            .push(Diagnostic::error(span, msg.into()).with_kind("hamnosys"));
        Err(())
    }
    fn unexpected<T>(&mut self, expected: &str) -> R<T> {
        match self.peek() {
            Some(t) => {
                let span = t.span;
                self.err(
                    span,
                    format!("<{}/> cannot stand here; expected {expected}", t.name),
                )
            }
            None => {
                let end = self.end;
                self.err(end, format!("the sign ends here; expected {expected}"))
            }
        }
    }
    /// `between` and a second value of the same kind (`f` says which): both taken.
    fn between<T>(&mut self, f: impl Fn(Kind) -> Option<T>) -> Option<T> {
        if self.peek_kind() != Some(Kind::Between) {
            return None;
        }
        let v = self.peek_at(1).and_then(f)?;
        self.i += 2;
        Some(v)
    }
    fn warn(&mut self, span: Span, msg: impl Into<String>) {
        self.warnings
            .push(Diagnostic::warning(span, msg.into()).with_kind("hamnosys"));
    }
    fn enter(&mut self, span: Span) -> R<()> {
        self.depth += 1;
        if self.depth > MAX_NESTING {
            return self.err(span, format!("brackets nest more than {MAX_NESTING} deep"));
        }
        Ok(())
    }
    /// A closing bracket, or the end of the sign (a bracket left open: warning).
    fn close(&mut self, k: Kind, open: Tok) -> R<()> {
        self.depth -= 1;
        if self.eat(k).is_some() {
            return Ok(());
        }
        if self.peek().is_none() {
            let close = match k {
                Kind::ParEnd => "hamparend",
                Kind::SeqEnd => "hamseqend",
                _ => "hamfusionend",
            };
            self.warn(
                open.span,
                format!(
                    "<{}/> is not closed; assumed closed at the end of the sign (<{close}/>)",
                    open.name
                ),
            );
            return Ok(());
        }
        let what = match k {
            Kind::ParEnd => "<hamparend/> closing the <hamparbegin/>",
            Kind::SeqEnd => "<hamseqend/> closing the <hamseqbegin/>",
            _ => "<hamfusionend/> closing the <hamfusionbegin/>",
        };
        self.unexpected(&format!("{what} at {}:{}", open.span.line, open.span.col))
    }

    // -----------------------------------------------------------------------------------
    // Handshapes and orientation

    fn shape_fields(&mut self, f: &mut ShapeFields, hc: &mut HandConfig) -> R<()> {
        let Some(Kind::Shape(b)) = self.peek_kind() else {
            return Ok(());
        };
        self.bump();
        f.base = Some(b);
        let is_cee = matches!(
            b,
            crate::target::BaseShape::Cee12
                | crate::target::BaseShape::CeeAll
                | crate::target::BaseShape::Cee12Open
        );
        loop {
            match self.peek_kind() {
                Some(Kind::Thumb(t)) => {
                    let tok = self.bump();
                    if f.thumb.is_some() {
                        self.warn(
                            tok.span,
                            format!(
                                "a second thumb modifier <{}/>: the last one is taken",
                                tok.name
                            ),
                        );
                    }
                    f.thumb = Some(t);
                }
                Some(Kind::Bend(m)) => {
                    self.bump();
                    if let Some(Kind::Bend(m2)) = self.peek_kind() {
                        if let Some(v) = bend_pair(m, m2) {
                            self.bump();
                            f.main_bend = Some(Bend(v));
                            continue;
                        }
                    }
                    if is_cee && m == BendMod::Straight && f.cee_opening.is_none() {
                        // A cee written open: its opening is slack (also after the cee's
                        // bend, `hamceeall hamfingerbendmod hamfingerstraightmod`).
                        f.cee_opening = Some(CeeOpening::Slack);
                    } else {
                        f.main_bend = Some(Bend(bend_of(m)));
                    }
                }
                Some(Kind::Digit(_)) => {
                    // Digits, then a bend for them, or alone: the fingers that take the
                    // base's role.
                    let mut d = Digits::NONE;
                    while let Some(Kind::Digit(n)) = self.peek_kind() {
                        self.bump();
                        d.insert(n);
                    }
                    if let (Some(Kind::HandSite(HandSiteKind::Part(part))), Some(Kind::Digit(b))) =
                        (self.peek_kind(), self.peek_at(1))
                    {
                        if part.is_digit_part() && d.len() == 1 {
                            // `digit part digit`: the first digit touches that part of the
                            // second.
                            self.bump();
                            self.bump();
                            hc.contact_pair = d.first().map(|a| (a, b, part));
                            continue;
                        }
                    }
                    match self.peek_kind() {
                        Some(Kind::Bend(m)) => {
                            self.bump();
                            let mut v = bend_of(m);
                            if let Some(Kind::Bend(m2)) = self.peek_kind() {
                                if let Some(p) = bend_pair(m, m2) {
                                    self.bump();
                                    v = p;
                                }
                            }
                            for n in d.iter() {
                                f.bends[n as usize - 1] = Some(Bend(v));
                            }
                        }
                        _ => {
                            let mut s = f.special.unwrap_or(Digits::NONE);
                            for n in d.iter() {
                                s.insert(n);
                            }
                            f.special = Some(s);
                        }
                    }
                }
                Some(Kind::Etc) => {
                    // `etc`: the digits that follow are left out of the shape.
                    self.bump();
                    let mut d = Digits::NONE;
                    while let Some(Kind::Digit(n)) = self.peek_kind() {
                        self.bump();
                        d.insert(n);
                    }
                    hc.exempt = Some(d);
                }
                _ => break,
            }
        }
        Ok(())
    }

    /// `handconfig`: handshape (with `between`), extended-finger direction and palm.
    fn handconfig(&mut self) -> R<HandConfig> {
        let span = self.here();
        let mut hc = HandConfig {
            span,
            ..HandConfig::default()
        };
        let mut shape = ShapeFields::default();
        self.shape_fields(&mut shape, &mut hc)?;
        if shape.base.is_some() && self.peek_kind() == Some(Kind::Between) {
            if let Some(Kind::Shape(_)) = self.peek_at(1) {
                self.bump();
                let mut second = ShapeFields::default();
                self.shape_fields(&mut second, &mut hc)?;
                hc.second = second;
            } else if self
                .peek_at(1)
                .is_some_and(|k| matches!(k, Kind::ExtFinger(_) | Kind::Palm(_)))
            {
                let t = self.bump();
                self.warn(
                    t.span,
                    "<hambetween/> after a handshape needs a second handshape; ignored",
                );
            }
        }
        hc.shape = shape;
        if let Some(Kind::ExtFinger(d)) = self.peek_kind() {
            self.bump();
            hc.extfidir = Some(dir(d));
            if let Some(d2) = self.between(|k| match k {
                Kind::ExtFinger(d) => Some(d),
                _ => None,
            }) {
                hc.second_extfidir = Some(dir(d2));
            }
        }
        if self.eat(Kind::OriRelative).is_some() {
            hc.abs_palmor = false;
        }
        if let Some(Kind::Palm(d)) = self.peek_kind() {
            self.bump();
            hc.palmor = Some(dir(d));
            if let Some(d2) = self.between(|k| match k {
                Kind::Palm(d) => Some(d),
                _ => None,
            }) {
                hc.second_palmor = Some(dir(d2));
            }
        }
        if hc.shape.is_empty() && hc.extfidir.is_none() && hc.palmor.is_none() {
            return self.unexpected("a handshape (e.g. <hamflathand/>), an extended-finger direction or a palm orientation");
        }
        Ok(hc)
    }

    // -----------------------------------------------------------------------------------
    // Locations

    fn side(&mut self) -> Option<Kind> {
        match self.peek_kind() {
            Some(k @ (Kind::LrAt | Kind::LrBeside)) => {
                self.bump();
                Some(k)
            }
            _ => None,
        }
    }

    fn contact(&mut self) -> Option<Proximity> {
        let k = self.peek_kind()?;
        if !is_contact(k) {
            return None;
        }
        let t = self.bump();
        Some(match k {
            Kind::Touch => Proximity::Touch,
            Kind::Close => Proximity::Close,
            Kind::ArmExtended => Proximity::ArmExtended,
            _ => {
                let m = match k {
                    Kind::Brushing => "brushing contact",
                    Kind::Interlock => "interlocking",
                    _ => "crossing",
                };
                self.warn(
                    t.span,
                    format!("<{}/> ({m}) is realised as touching", t.name),
                );
                Proximity::Touch
            }
        })
    }

    /// A site on a hand: digits and a part in either order, with a side.
    fn hand_site(&mut self) -> R<HandLoc> {
        let span = self.here();
        let (spot, digits, face) = self.hand_spot()?;
        let mut hl = HandLoc {
            span,
            spot,
            digits,
            face,
            second: None,
            contact: None,
            effector: None,
        };
        if self.peek_kind() == Some(Kind::Between) && self.peek_at(1).is_some_and(is_hand_site) {
            self.bump();
            let s = self.hand_spot()?;
            hl.second = Some(s);
        }
        Ok(hl)
    }

    fn hand_spot(&mut self) -> R<(HandOrArm, Digits, Option<Face>)> {
        let mut digits = Digits::NONE;
        let mut spot = None;
        let mut face = None;
        if self.side().is_some() {
            face = Some(Face::Left);
        }
        loop {
            match self.peek_kind() {
                Some(Kind::Digit(n)) => {
                    self.bump();
                    digits.insert(n);
                }
                Some(Kind::HandSite(s)) if spot.is_none() => {
                    self.bump();
                    spot = Some(match s {
                        HandSiteKind::Part(p) => HandOrArm::Hand(p),
                        HandSiteKind::FingerSide => {
                            face = Some(Face::Right);
                            HandOrArm::Hand(HandPart::MidJoint)
                        }
                        HandSiteKind::Arm(l) => HandOrArm::Arm(l),
                    });
                }
                _ => break,
            }
        }
        if self.side().is_some() {
            face = Some(Face::Right);
        }
        // The palm or back side of a part of the hand (of a finger part, or of another
        // part such as the wrist: `hamwristback hampalm`, the gestural
        // `location="wristback" side="palmar"`).
        if matches!(spot, Some(HandOrArm::Hand(_))) {
            match self.peek_kind() {
                Some(Kind::HandSite(HandSiteKind::Part(HandPart::Palm))) => {
                    self.bump();
                    face = Some(Face::Palmar);
                }
                Some(Kind::HandSite(HandSiteKind::Part(HandPart::HandBack))) => {
                    self.bump();
                    face = Some(Face::Dorsal);
                }
                _ => {}
            }
        }
        let spot = match spot {
            Some(s) => s,
            None if !digits.is_empty() => HandOrArm::Hand(HandPart::Tip),
            None => {
                return self.unexpected("a part of the hand (e.g. <hamfingertip/>, <hampalm/>)")
            }
        };
        Ok((spot, digits, face))
    }

    /// `[ contact? handsite contact? ]` after a location: the part of the moving hand
    /// that goes there.
    fn effector(&mut self) -> R<Option<(HandLoc, Option<Proximity>)>> {
        if self.peek_kind() != Some(Kind::SeqBegin) {
            return Ok(None);
        }
        let starts = |k: Option<Kind>| {
            k.is_some_and(|k| {
                is_contact(k) || is_hand_site(k) || matches!(k, Kind::LrAt | Kind::LrBeside)
            })
        };
        if !starts(self.peek_at(1)) {
            return Ok(None);
        }
        let open = self.bump();
        self.enter(open.span)?;
        let mut c = self.contact();
        let h = self.hand_site()?;
        if let Some(c2) = self.contact() {
            c = Some(c2);
        }
        self.close(Kind::SeqEnd, open)?;
        Ok(Some((h, c)))
    }

    fn body_side(k: Kind, after: bool) -> BodySideSpec {
        let s = if after {
            BodySide::Right
        } else {
            BodySide::Left
        };
        if k == Kind::LrAt {
            BodySideSpec::At(s)
        } else {
            BodySideSpec::Beside(s)
        }
    }

    /// `side? site side?`
    fn body_point(&mut self) -> R<(Option<hanim::Location>, Option<BodySideSpec>)> {
        let before = self.side();
        let Some(Kind::Body(l)) = self.peek_kind() else {
            if let Some(k) = before {
                // A side alone: beside/at the neutral space on that side.
                return Ok((None, Some(Self::body_side(k, false))));
            }
            return self.unexpected("a location (e.g. <hamchin/>, <hamchest/>)");
        };
        self.bump();
        let after = self.side();
        let side = match (before, after) {
            (_, Some(k)) => Some(Self::body_side(k, true)),
            (Some(k), None) => Some(Self::body_side(k, false)),
            _ => None,
        };
        Ok((l, side))
    }

    /// A location: on the body, on the arm, or on the other hand.
    fn location(&mut self) -> R<Loc> {
        let span = self.here();
        let lead_contact = self.contact();
        let k = self.peek_kind();
        let mut loc = if k.is_some_and(is_hand_site)
            || (matches!(k, Some(Kind::LrAt | Kind::LrBeside))
                && self.peek_at(1).is_some_and(is_hand_site))
        {
            let mut h = self.hand_site()?;
            h.span = span;
            if let Some((e, c)) = self.effector()? {
                h.effector = Some(Box::new(e));
                if c.is_some() {
                    h.contact = c;
                }
            }
            Loc::Hand(h)
        } else {
            let (location, side) = self.body_point()?;
            let mut b = BodyLoc {
                span,
                location,
                side,
                second: None,
                contact: None,
                effector: None,
            };
            if self.peek_kind() == Some(Kind::Between)
                && self
                    .peek_at(1)
                    .is_some_and(|k| matches!(k, Kind::Body(_) | Kind::LrAt | Kind::LrBeside))
            {
                self.bump();
                let (l2, s2) = self.body_point()?;
                b.second = Some((l2.or(location), s2));
            }
            if let Some(t) = self.eat(Kind::Behind) {
                // Behind the site: the gestural `side="dorsal"`.
                if b.side.is_none() {
                    b.side = Some(BodySideSpec::Dorsal);
                } else {
                    self.warn(
                        t.span,
                        "<hambehind/> after a side of the site: the side is kept, behind is not shown",
                    );
                }
            }
            if let Some((e, c)) = self.effector()? {
                b.effector = Some(e);
                if c.is_some() {
                    b.contact = c;
                }
            }
            Loc::Body(b)
        };
        if let Some(c) = self.contact().or(lead_contact) {
            match &mut loc {
                Loc::Body(b) => b.contact = Some(c),
                Loc::Hand(h) => h.contact = Some(c),
            }
        }
        Ok(loc)
    }

    // -----------------------------------------------------------------------------------
    // Postures

    /// After `(`: is this a split of two hands (`( … + … )` at this level)?
    fn has_plus_at_level(&self) -> bool {
        let mut depth = 0usize;
        for t in &self.t[self.i..] {
            match t.kind {
                Kind::ParBegin | Kind::SeqBegin | Kind::FusionBegin => depth += 1,
                Kind::ParEnd | Kind::SeqEnd | Kind::FusionEnd => {
                    if depth == 0 {
                        return false;
                    }
                    depth -= 1;
                }
                Kind::Plus if depth == 0 => return true,
                _ => {}
            }
        }
        false
    }

    /// The postures at the start of a part (and the targets of a replacement).
    fn postures(&mut self, out: &mut Vec<Posture>, two_handed: bool) -> R<()> {
        let mut seen_hand = false;
        let mut seen_loc = false;
        while let Some(k) = self.peek_kind() {
            if k == Kind::ParBegin {
                // A split handconfig, split location or a constellation?
                let Some(k1) = self.peek_at(1) else { break };
                let open_i = self.i;
                self.i += 1;
                let split = self.has_plus_at_level();
                self.i = open_i;
                if !split || is_action_start(k1) && !is_handconfig_start(k1) {
                    break;
                }
                if is_handconfig_start(k1) && !seen_hand {
                    let open = self.bump();
                    self.enter(open.span)?;
                    let a = self.handconfig()?;
                    if self.eat(Kind::Plus).is_none() {
                        return self.unexpected("<hamplus/> between the two hands' handshapes");
                    }
                    let b = self.handconfig()?;
                    self.close(Kind::ParEnd, open)?;
                    seen_hand = a.extfidir.is_some() || a.palmor.is_some();
                    out.push(Posture::SplitHand(a, b));
                    continue;
                }
                if is_site_start(k1) || is_contact(k1) {
                    let open = self.bump();
                    self.enter(open.span)?;
                    let a = self.location()?;
                    if self.eat(Kind::Plus).is_none() {
                        return self.unexpected("<hamplus/> between the two hands' locations");
                    }
                    let b = self.location()?;
                    self.close(Kind::ParEnd, open)?;
                    if let (Loc::Hand(h1), Loc::Hand(h2)) = (&a, &b) {
                        // The parts of the two hands that meet: a constellation.
                        let contact = self.contact().or(h1.contact).or(h2.contact);
                        let at = match self.peek_kind() {
                            Some(Kind::Body(_) | Kind::LrAt | Kind::LrBeside) => {
                                match self.location()? {
                                    Loc::Body(b) => Some(b),
                                    Loc::Hand(_) => None,
                                }
                            }
                            _ => None,
                        };
                        let mut h1 = h1.clone();
                        let mut h2 = h2.clone();
                        h1.contact = None;
                        h2.contact = None;
                        out.push(Posture::Constellation(ConstellationSpec {
                            span: open.span,
                            contact,
                            dominant: Some(h1),
                            other: Some(h2),
                            at,
                        }));
                    } else {
                        self.last_loc = Some(a.clone());
                        out.push(Posture::SplitLoc(a, b));
                    }
                    seen_loc = true;
                    continue;
                }
                break;
            }
            if is_handconfig_start(k) && !seen_hand && !seen_loc {
                let hc = self.handconfig()?;
                seen_hand = hc.extfidir.is_some() || hc.palmor.is_some();
                out.push(Posture::Hand(hc));
                continue;
            }
            if is_contact(k) && two_handed && !seen_loc {
                // A contact before the location in a two-handed sign: the hands touch
                // each other (there).
                let span = self.here();
                let contact = self.contact();
                let at = match self.peek_kind() {
                    Some(Kind::Body(_) | Kind::LrAt | Kind::LrBeside) => match self.location()? {
                        Loc::Body(b) => Some(b),
                        Loc::Hand(_) => None,
                    },
                    _ => None,
                };
                out.push(Posture::Constellation(ConstellationSpec {
                    span,
                    contact,
                    dominant: None,
                    other: None,
                    at,
                }));
                seen_loc = true;
                continue;
            }
            if (is_site_start(k) || is_contact(k)) && !seen_loc {
                let l = self.location()?;
                self.last_loc = Some(l.clone());
                out.push(Posture::Loc(l));
                seen_loc = true;
                continue;
            }
            break;
        }
        Ok(())
    }

    // -----------------------------------------------------------------------------------
    // Movements

    /// Manner and size modifiers after a movement.
    fn modifiers(
        &mut self,
        size: &mut Size,
        manner: &mut Manner,
        mut curve: Option<&mut Option<(Dir, Size)>>,
        mut wave: Option<&mut Option<(bool, Size)>>,
    ) {
        // What a size modifier applies to: 0 the movement, 1 its arc, 2 its wave.
        let mut last = 0;
        while let Some(t) = self.peek() {
            match t.kind {
                Kind::Small | Kind::Large => {
                    self.bump();
                    let s = if t.kind == Kind::Small {
                        Size::Small
                    } else {
                        Size::Big
                    };
                    match last {
                        1 => {
                            if let Some(Some(c)) = curve.as_deref_mut() {
                                c.1 = s;
                            }
                        }
                        2 => {
                            if let Some(Some(w)) = wave.as_deref_mut() {
                                w.1 = s;
                            }
                        }
                        _ => *size = s,
                    }
                }
                Kind::Arc(d) if curve.is_some() => {
                    self.bump();
                    if let Some(c) = curve.as_deref_mut() {
                        *c = Some((dir(d), Size::Normal));
                    }
                    last = 1;
                }
                Kind::Wavy | Kind::Zigzag if wave.is_some() => {
                    self.bump();
                    if let Some(w) = wave.as_deref_mut() {
                        *w = Some((t.kind == Kind::Zigzag, Size::Normal));
                    }
                    last = 2;
                }
                Kind::Fast => {
                    self.bump();
                    manner.fast = true;
                }
                Kind::Slow => {
                    self.bump();
                    manner.slow = true;
                }
                Kind::Tense => {
                    self.bump();
                    manner.tense = true;
                }
                Kind::Rest => {
                    self.bump();
                    manner.rest = true;
                }
                Kind::Halt => {
                    self.bump();
                    manner.halt = true;
                }
                Kind::Ellipse(_) => {
                    self.bump();
                    self.warn(
                        t.span,
                        format!(
                            "<{}/> shapes a circle; after this movement it is ignored",
                            t.name
                        ),
                    );
                }
                Kind::Increasing | Kind::Decreasing => {
                    self.bump();
                    self.warn(t.span, format!("<{}/> (growing or shrinking repetitions) is not shown: the movements keep their size", t.name));
                }
                _ => break,
            }
        }
    }

    /// A location written after a movement: where it ends.
    fn motion_target(&mut self) -> R<Vec<Posture>> {
        let mut v = Vec::new();
        if let Some(k) = self.peek_kind() {
            if is_site_start(k) || (is_contact(k) && self.peek_at(1).is_some_and(is_site_start)) {
                v.push(Posture::Loc(self.location()?));
            }
        }
        Ok(v)
    }

    fn simple(&mut self) -> R<Motion> {
        let t = self
            .peek()
            .ok_or(())
            .or_else(|_| self.unexpected("a movement"))?;
        let span = t.span;
        let mut manner = Manner::default();
        let mut size = Size::Normal;
        Ok(match t.kind {
            Kind::Move(d) => {
                self.bump();
                let mut second = None;
                if let Some(d2) = self.between(|k| match k {
                    Kind::Move(d) => Some(d),
                    _ => None,
                }) {
                    second = Some(dir(d2));
                }
                let mut curve = None;
                let mut wave = None;
                self.modifiers(&mut size, &mut manner, Some(&mut curve), Some(&mut wave));
                let target = self.motion_target()?;
                Motion::Directed {
                    span,
                    direction: dir(d),
                    second,
                    size,
                    curve,
                    wave,
                    manner,
                    target,
                }
            }
            Kind::Circle(d) => {
                self.bump();
                let mut second = None;
                if let Some(d2) = self.between(|k| match k {
                    Kind::Circle(d) => Some(d),
                    _ => None,
                }) {
                    second = Some(dir(d2));
                }
                let mut start = None;
                let mut end = None;
                let mut extra = 0;
                loop {
                    match self.peek_kind() {
                        Some(Kind::Clock(c)) => {
                            self.bump();
                            if start.is_none() {
                                start = Some(dir(c));
                            } else {
                                end = Some(dir(c));
                            }
                        }
                        Some(Kind::ClockFull) => {
                            self.bump();
                            extra += 1;
                        }
                        _ => break,
                    }
                }
                let mut ellipse = None;
                if let Some(Kind::Ellipse(e)) = self.peek_kind() {
                    self.bump();
                    let d = match e {
                        "h" => "l",
                        "v" => "u",
                        x => x,
                    };
                    let mut es = Size::Normal;
                    if let Some(Kind::Small | Kind::Large) = self.peek_kind() {
                        es = if self.bump().kind == Kind::Small {
                            Size::Small
                        } else {
                            Size::Big
                        };
                    }
                    ellipse = Some((dir(d), es));
                }
                self.modifiers(&mut size, &mut manner, None, None);
                while let Some(Kind::Clock(c)) = self.peek_kind() {
                    self.bump();
                    if start.is_none() {
                        start = Some(dir(c));
                    } else {
                        end = Some(dir(c));
                    }
                    self.modifiers(&mut size, &mut manner, None, None);
                }
                let target = self.motion_target()?;
                Motion::Circular {
                    span,
                    axis: dir(d),
                    second,
                    size,
                    start,
                    end,
                    extra_turns: extra,
                    ellipse,
                    manner,
                    target,
                }
            }
            Kind::Wrist(m) => {
                self.bump();
                self.modifiers(&mut size, &mut manner, None, None);
                Motion::Wrist {
                    span,
                    motion: m,
                    size,
                    manner,
                }
            }
            Kind::FingerPlay => {
                self.bump();
                let mut d = Digits::NONE;
                while let Some(Kind::Digit(n)) = self.peek_kind() {
                    self.bump();
                    d.insert(n);
                }
                self.modifiers(&mut size, &mut manner, None, None);
                Motion::FingerPlay {
                    span,
                    digits: (!d.is_empty()).then_some(d),
                    size,
                    manner,
                }
            }
            Kind::NoMotion => {
                self.bump();
                Motion::NoMotion { span }
            }
            Kind::MoveCross | Kind::MoveX => {
                return self.err(span, format!("<{}/> (a movement crossing or meeting the other hand's) is not realised by this version", t.name));
            }
            Kind::Replace => {
                self.bump();
                let mut target = Vec::new();
                self.postures(&mut target, true)?;
                if target.is_empty() {
                    return self.unexpected(
                        "the handshape, orientation or location that <hamreplace/> changes to",
                    );
                }
                self.modifiers(&mut size, &mut manner, None, None);
                Motion::Target {
                    span,
                    motion: Box::new(Motion::ChangePosture {
                        span,
                        manner: Manner::default(),
                    }),
                    target,
                    manner,
                }
            }
            _ => {
                return self
                    .unexpected("a movement (e.g. <hammoveo/>, <hamcircleo/>, <hamreplace/>)")
            }
        })
    }

    /// Where a movement ends, written after it: a location, the two hands' parts that
    /// meet `( … + … )`, a contact alone (at the last location) or the moving hand's part
    /// `[ … ]`.
    fn targets_after(&mut self, m: Motion) -> R<Motion> {
        let mut target = Vec::new();
        while let Some(k) = self.peek_kind() {
            if k == Kind::ParBegin
                && self
                    .peek_at(1)
                    .is_some_and(|k1| is_site_start(k1) || is_contact(k1))
            {
                let open_i = self.i;
                self.i += 1;
                let split = self.has_plus_at_level();
                self.i = open_i;
                if !split {
                    break;
                }
                self.postures(&mut target, true)?;
                continue;
            }
            if is_site_start(k) {
                let l = self.location()?;
                self.last_loc = Some(l.clone());
                target.push(Posture::Loc(l));
                continue;
            }
            let bracket = k == Kind::SeqBegin
                && self.peek_at(1).is_some_and(|k1| {
                    is_contact(k1) || is_hand_site(k1) || matches!(k1, Kind::LrAt | Kind::LrBeside)
                });
            if is_contact(k) && !bracket && self.two_handed {
                // A contact alone after a movement of a two-handed sign: the hands'
                // constellation (naming no parts: those of the last one), as a contact
                // before the location is in a two-handed sign's postures.
                let span = self.here();
                let contact = self.contact();
                let at = match self.peek_kind() {
                    Some(Kind::Body(_) | Kind::LrAt | Kind::LrBeside)
                        if !self.peek_at(1).is_some_and(is_hand_site) =>
                    {
                        match self.location()? {
                            Loc::Body(b) => Some(b),
                            Loc::Hand(_) => None,
                        }
                    }
                    _ => None,
                };
                target.push(Posture::Constellation(ConstellationSpec {
                    span,
                    contact,
                    dominant: None,
                    other: None,
                    at,
                }));
                continue;
            }
            if is_contact(k) || bracket {
                let span = self.here();
                let mut l = self.last_loc.clone().unwrap_or(Loc::Body(BodyLoc {
                    span,
                    location: None,
                    side: None,
                    second: None,
                    contact: None,
                    effector: None,
                }));
                if let Some((e, c)) = self.effector()? {
                    match &mut l {
                        Loc::Body(b) => {
                            b.effector = Some(e);
                            b.contact = c.or(b.contact);
                        }
                        Loc::Hand(h) => {
                            h.effector = Some(Box::new(e));
                            h.contact = c.or(h.contact);
                        }
                    }
                }
                if let Some(c) = self.contact() {
                    match &mut l {
                        Loc::Body(b) => b.contact = Some(c),
                        Loc::Hand(h) => h.contact = Some(c),
                    }
                }
                target.push(Posture::Loc(l));
                continue;
            }
            break;
        }
        if target.is_empty() {
            return Ok(m);
        }
        Ok(match m {
            Motion::Directed {
                target: t,
                span,
                direction,
                second,
                size,
                curve,
                wave,
                manner,
            } if t.is_empty() => Motion::Directed {
                span,
                direction,
                second,
                size,
                curve,
                wave,
                manner,
                target,
            },
            Motion::Circular {
                target: t,
                span,
                axis,
                second,
                size,
                start,
                end,
                extra_turns,
                ellipse,
                manner,
            } if t.is_empty() => Motion::Circular {
                span,
                axis,
                second,
                size,
                start,
                end,
                extra_turns,
                ellipse,
                manner,
                target,
            },
            Motion::Target {
                span,
                motion,
                target: mut t,
                manner,
            } => {
                t.extend(target);
                Motion::Target {
                    span,
                    motion,
                    target: t,
                    manner,
                }
            }
            other => Motion::Target {
                span: other.span(),
                motion: Box::new(other),
                target,
                manner: Manner::default(),
            },
        })
    }

    /// An action with its repetitions.
    fn action(&mut self) -> R<Motion> {
        let t = self
            .peek()
            .ok_or(())
            .or_else(|_| self.unexpected("a movement"))?;
        let mut m = match t.kind {
            Kind::ParBegin | Kind::SeqBegin | Kind::FusionBegin => {
                let open = self.bump();
                self.enter(open.span)?;
                let close = match t.kind {
                    Kind::ParBegin => Kind::ParEnd,
                    Kind::SeqBegin => Kind::SeqEnd,
                    _ => Kind::FusionEnd,
                };
                let split = t.kind == Kind::ParBegin && self.has_plus_at_level();
                let mut parts = Vec::new();
                let mut other = Vec::new();
                let mut in_other = false;
                loop {
                    match self.peek_kind() {
                        None => break,
                        Some(Kind::ParEnd | Kind::SeqEnd | Kind::FusionEnd) => break,
                        Some(Kind::Plus) if split && !in_other => {
                            self.bump();
                            in_other = true;
                        }
                        Some(_) => {
                            let a = self.action()?;
                            if in_other {
                                other.push(a);
                            } else {
                                parts.push(a);
                            }
                        }
                    }
                }
                self.close(close, open)?;
                let one = |mut v: Vec<Motion>, span: Span| {
                    if v.len() == 1 {
                        v.pop().expect("one")
                    } else {
                        Motion::Seq {
                            span,
                            parts: v,
                            fused: false,
                            manner: Manner::default(),
                        }
                    }
                };
                if split {
                    if parts.is_empty() || other.is_empty() {
                        return self.err(
                            open.span,
                            "a split movement ( … <hamplus/> … ) needs a movement for each hand",
                        );
                    }
                    Motion::Split {
                        span: open.span,
                        dominant: Box::new(one(parts, open.span)),
                        other: Box::new(one(other, open.span)),
                        manner: Manner::default(),
                    }
                } else if parts.is_empty() {
                    return self.err(open.span, format!("<{}/> … holds no movement", open.name));
                } else if t.kind == Kind::ParBegin {
                    Motion::Par {
                        span: open.span,
                        parts,
                        manner: Manner::default(),
                    }
                } else {
                    Motion::Seq {
                        span: open.span,
                        parts,
                        fused: t.kind == Kind::FusionBegin,
                        manner: Manner::default(),
                    }
                }
            }
            _ => self.simple()?,
        };
        m = self.targets_after(m)?;
        // A bracket group's own manner and size.
        if let Motion::Par { manner, .. }
        | Motion::Seq { manner, .. }
        | Motion::Split { manner, .. } = &mut m
        {
            let mut s = Size::Normal;
            let mut mm = *manner;
            self.modifiers(&mut s, &mut mm, None, None);
            *manner = mm;
        }
        while let Some(Kind::Repeat(r)) = self.peek_kind() {
            let rt = self.bump();
            let mut second = None;
            if let Some(Kind::Repeat(r2)) = self.peek_kind() {
                self.bump();
                second = Some(r2);
            }
            let mut manner = Manner::default();
            if self.eat(Kind::Alternating).is_some() {
                manner.alternating = true;
            }
            let mut s = Size::Normal;
            self.modifiers(&mut s, &mut manner, None, None);
            if self.eat(Kind::Alternating).is_some() {
                manner.alternating = true;
            }
            m = Motion::Repeat {
                span: rt.span,
                motion: Box::new(m),
                repetition: r,
                second,
                baseshift: None,
                manner,
            };
        }
        Ok(m)
    }

    // -----------------------------------------------------------------------------------
    // Parts

    fn part(&mut self, span: Span) -> R<Manual> {
        let mut flags = Flags::default();
        if self.eat(Kind::NonDominant).is_some() {
            flags.nondominant = true;
        }
        match self.peek_kind() {
            Some(Kind::SymmLr) => {
                self.bump();
                flags.both_hands = true;
                flags.lr_symm = true;
            }
            Some(Kind::SymmPar) => {
                self.bump();
                flags.both_hands = true;
            }
            _ => {}
        }
        if flags.both_hands {
            loop {
                match self.peek_kind() {
                    Some(Kind::Alternating) => {
                        self.bump();
                        flags.outofphase = true;
                    }
                    // The symmetry's plane: in–out (the straight stroke) and up–down (the
                    // large stroke) mirror the other hand's movements those ways too.
                    Some(Kind::Bend(BendMod::Straight)) => {
                        self.bump();
                        flags.oi_symm = true;
                    }
                    Some(Kind::Large) => {
                        self.bump();
                        flags.ud_symm = true;
                    }
                    Some(Kind::NonIpsi) => {
                        let t = self.bump();
                        self.warn(t.span, "<hamnonipsi/> (symmetry not about the body's midline) is realised as ordinary symmetry");
                    }
                    _ => break,
                }
            }
        }
        if self.eat(Kind::NonDominant).is_some() {
            flags.nondominant = true;
        }
        let mut m = Manual {
            span,
            flags,
            parts: Vec::new(),
            postures: Vec::new(),
            motions: Vec::new(),
        };
        let split_hands = self.peek_kind() == Some(Kind::ParBegin)
            && self.peek_at(1).is_some_and(is_handconfig_start);
        self.two_handed = flags.both_hands || split_hands;
        self.postures(&mut m.postures, self.two_handed)?;
        while let Some(k) = self.peek_kind() {
            if k == Kind::Plus {
                break;
            }
            if matches!(k, Kind::ParEnd | Kind::SeqEnd | Kind::FusionEnd) {
                let t = self.bump();
                return self.err(
                    t.span,
                    format!("<{}/> cannot stand here: no bracket is open", t.name),
                );
            }
            if !is_action_start(k) {
                return self.unexpected("a movement (e.g. <hammoveo/>, <hamcircleo/>, <hamreplace/>, brackets), or the end of the sign");
            }
            let a = self.action()?;
            m.motions.push(a);
        }
        if m.postures.is_empty() && m.motions.is_empty() {
            return self.unexpected("a handshape (e.g. <hamflathand/>) to begin the sign");
        }
        Ok(m)
    }
}

/// Parses the tokens of a `hamnosys_manual` (or a HamNoSys string).  `span`: where the
/// manual part starts; `end`: where it ends (for "ends here" messages).
pub fn parse_manual(
    toks: &[Tok],
    span: Span,
    end: Span,
    errors: &mut Vec<Diagnostic>,
    warnings: &mut Vec<Diagnostic>,
) -> Option<Manual> {
    let toks: Vec<Tok> = toks
        .iter()
        .copied()
        .filter(|t| !matches!(t.kind, Kind::Version | Kind::Punct))
        .collect();
    if toks.is_empty() {
        errors.push(
            Diagnostic::error(span, "the sign has no HamNoSys symbols; a sign begins with a handshape (e.g. <hamflathand/>)")
                .with_kind("hamnosys"),
        );
        return None;
    }
    for t in &toks {
        let unsupported = match t.kind {
            Kind::CorefTag | Kind::CorefRef => Some("co-reference"),
            Kind::AltBegin | Kind::MetaAlt | Kind::AltEnd => Some("alternatives"),
            Kind::Mime => Some("mime"),
            _ => None,
        };
        if let Some(u) = unsupported {
            errors.push(
                Diagnostic::error(
                    t.span,
                    format!("<{}/> ({u}) is not realised by this version", t.name),
                )
                .with_kind("hamnosys"),
            );
            return None;
        }
    }
    let mut p = P {
        t: &toks,
        i: 0,
        end,
        errors,
        warnings,
        depth: 0,
        last_loc: None,
        two_handed: false,
    };
    let mut parts = Vec::new();
    let mut plus_at = None;
    loop {
        let s = p.here();
        let Ok(m) = p.part(s) else { return None };
        parts.push(m);
        match p.peek() {
            None => break,
            Some(t) if t.kind == Kind::Plus => {
                p.bump();
                plus_at.get_or_insert(t.span);
                if p.peek().is_none() {
                    p.warn(t.span, "<hamplus/> ends the sign; ignored");
                    break;
                }
            }
            Some(t) => {
                // Closing brackets without an opening one.
                let _ = p.err::<()>(
                    t.span,
                    format!("<{}/> cannot stand here: no bracket is open", t.name),
                );
                return None;
            }
        }
    }
    if parts.len() == 1 {
        return parts.pop();
    }
    if let Some(s) = plus_at {
        p.warn(
            s,
            format!("<hamplus/> outside brackets: read as a compound of {} parts played one after the other", parts.len()),
        );
    }
    Some(Manual {
        span,
        flags: Flags::default(),
        parts,
        postures: Vec::new(),
        motions: Vec::new(),
    })
}
