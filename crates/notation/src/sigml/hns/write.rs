//! Writing a typed sign ([`GSign`]) as HamNoSys 4 symbols: the symbol names of its manual
//! part ([`sign_tokens`]), in the order the grammar of [`super::parse`] reads back to a
//! sign that lowers alike, and the forms they are written in: H-SiGML
//! ([`hns_document`], `<hns_sign>` with `<hamnosys_nonmanual>` and one `<hamX/>` per
//! symbol), HamNoSys text in the HamNoSys font's code points ([`code_points`]) or in ASCII
//! symbol names ([`ascii_names`]).
//!
//! The gestural form says some things no HamNoSys 4 symbol says (numeric bends and
//! speeds, the repetition's base shift, to-fro-to, directions between the eighteen
//! arrows, palms facing out or in, the tight cee opening, holdover, …).  Each is written
//! as the nearest value the symbols can say, with a warning at its element naming what
//! was dropped or approximated; nothing is changed silently.  Where two forms mean the
//! same movement (a palm letter whose orientation a palm symbol gives exactly, a change of
//! posture with nothing to change written as no motion, …) no warning is given.

use super::tokens::{Kind, SYMBOLS};
use crate::sigml::gsign::*;
use crate::sigml::lower::orientation;
use crate::sigml::write_gestural::Attrs;
use crate::target::{BaseShape, Bend, CeeOpening, Proximity, ThumbPos, WristMotion};
use diag::{Diagnostic, Span};
use hanim::{BodySide, Digits, Face, HandPart, Location, Vec3};
use std::sync::LazyLock;

/// The kind of the warnings, for summaries.
pub const WARNING_KIND: &str = "conversion";

/// The symbol names of a sign's manual part (empty for a sign without one), with a
/// warning for everything that had to be approximated.
pub fn sign_tokens(g: &GSign, warnings: &mut Vec<Diagnostic>) -> Vec<&'static str> {
    let Some(m) = &g.manual else {
        return Vec::new();
    };
    let mut w = Wr::new(warnings);
    w.manual(m);
    w.out
}

/// The symbols as HamNoSys text in the HamNoSys font's code points (no separators).
pub fn code_points(tokens: &[&str]) -> String {
    tokens
        .iter()
        .filter_map(|n| SYMBOLS.by_name(n).map(|id| SYMBOLS.get(id).code))
        .collect()
}

/// The symbols as ASCII names, separated by spaces (`hamflathand hamextfingeru …`).
pub fn ascii_names(tokens: &[&str]) -> String {
    tokens.join(" ")
}

/// A whole `<sigml>` document of H-SiGML signs.
pub fn hns_document(signs: &[GSign], warnings: &mut Vec<Diagnostic>) -> String {
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<sigml>\n");
    for g in signs {
        hns_sign(g, warnings, &mut out);
    }
    out.push_str("</sigml>\n");
    out
}

/// One `<hns_sign>` element (indented one level).
pub fn hns_sign(g: &GSign, warnings: &mut Vec<Diagnostic>, out: &mut String) {
    let mut a = Attrs::default();
    if let Some(gl) = &g.gloss {
        a.text("gloss", gl);
    }
    if let Some(s) = g.speed {
        a.num("speed", s);
    }
    out.push_str("  <hns_sign");
    a.render(out);
    out.push_str(">\n    <hamnosys_nonmanual>\n");
    for (name, a) in nonmanual_items(g, warnings) {
        out.push_str("      <");
        out.push_str(name);
        a.render(out);
        out.push_str("/>\n");
    }
    out.push_str("    </hamnosys_nonmanual>\n    <hamnosys_manual>\n");
    for t in sign_tokens(g, warnings) {
        out.push_str("      <");
        out.push_str(t);
        out.push_str("/>\n");
    }
    out.push_str("    </hamnosys_manual>\n  </hns_sign>\n");
}

/// The `hnm_*` elements of a sign's non-manual tiers, in the order the H-SiGML reader
/// puts them back on their tiers.  H-SiGML writes the items of a tier one after another:
/// items written together (`*_par`) and items on a tier that is not theirs are warned.
fn nonmanual_items(g: &GSign, warnings: &mut Vec<Diagnostic>) -> Vec<(&'static str, Attrs)> {
    let mut out = Vec::new();
    let mut notes: Vec<(Span, String)> = Vec::new();
    // The tiers as the H-SiGML reader puts them back: each item on its own kind's tier,
    // one after another.
    let mut back: Vec<(&'static str, Vec<Vec<&NonManualItem>>)> = Vec::new();
    for t in &g.nonmanual {
        for step in &t.steps {
            if step.is_empty() {
                notes.push((t.span, format!("an empty group of items on <{}> (a pause on the tier) has no H-SiGML form; left out", t.name)));
            } else if step.len() > 1 {
                notes.push((step[0].span, format!("H-SiGML writes the items of <{}> one after another: these {} items, made together, are written in turn", t.name, step.len())));
            }
            for i in step {
                let Some(name) = super::hnm_name(i.kind) else {
                    notes.push((
                        i.span,
                        format!("<{}> has no H-SiGML form; left out", i.kind),
                    ));
                    continue;
                };
                let tier = super::hnm_kind(name).map_or("", |k| k.0);
                if tier != t.name {
                    notes.push((
                        i.span,
                        format!(
                            "<{}> on <{}>: H-SiGML puts it on its own tier, <{tier}>",
                            i.kind, t.name
                        ),
                    ));
                }
                match back.iter_mut().find(|b| b.0 == tier) {
                    Some(b) => b.1.push(vec![i]),
                    None => back.push((tier, vec![vec![i]])),
                }
                let mut a = Attrs::default();
                a.text(
                    if i.kind == "mouth_picture" {
                        "picture"
                    } else {
                        "tag"
                    },
                    &i.code,
                );
                if let Some(x) = i.amount {
                    a.num("amount", x);
                }
                if let Some(x) = i.speed {
                    a.num("speed", x);
                }
                out.push((name, a));
            }
        }
    }
    // What is played: the tiers with steps, in order, each a row of groups of items.
    let key = |i: &NonManualItem| (i.kind, i.code.clone(), i.amount, i.speed);
    let played: Vec<Vec<Vec<_>>> = g
        .nonmanual
        .iter()
        .filter(|t| !t.steps.is_empty())
        .map(|t| {
            t.steps
                .iter()
                .map(|s| s.iter().map(&key).collect())
                .collect()
        })
        .collect();
    let again: Vec<Vec<Vec<_>>> = back
        .iter()
        .map(|(_, steps)| {
            steps
                .iter()
                .map(|s| s.iter().map(|i| key(i)).collect())
                .collect()
        })
        .collect();
    if played != again {
        for (span, m) in notes {
            warn(warnings, span, m);
        }
    }
    out
}

fn warn(warnings: &mut Vec<Diagnostic>, span: Span, msg: String) {
    warnings.push(Diagnostic::warning(span, msg).with_kind(WARNING_KIND));
}

// ---------------------------------------------------------------------------------------
// Symbols

/// A symbol name from the table (the canonical spelling of an alias).
fn sym(name: &str) -> &'static str {
    match SYMBOLS.by_name(name) {
        Some(id) => SYMBOLS.get(id).name,
        None => unreachable!("no HamNoSys symbol {name}"),
    }
}

/// Letter counts of a direction, reduced (`uuoo` and `uo` are one direction).
fn counts(letters: &str) -> [i32; 3] {
    let mut c = [0i32; 3];
    for b in letters.bytes() {
        match b {
            b'l' => c[0] += 1,
            b'r' => c[0] -= 1,
            b'u' => c[1] += 1,
            b'd' => c[1] -= 1,
            b'o' => c[2] += 1,
            b'i' => c[2] -= 1,
            _ => {}
        }
    }
    fn gcd(a: i32, b: i32) -> i32 {
        if b == 0 {
            a.abs()
        } else {
            gcd(b, a % b)
        }
    }
    let g = gcd(gcd(c[0], c[1]), c[2]).max(1);
    c.map(|x| x / g)
}

/// The direction symbols of one kind: name, direction.
struct DirSyms(Vec<(&'static str, Dir)>);

impl DirSyms {
    fn of(f: impl Fn(Kind) -> Option<&'static str>) -> DirSyms {
        DirSyms(
            SYMBOLS
                .symbols
                .iter()
                .filter_map(|s| f(s.kind).and_then(|l| Dir::parse(l).map(|d| (s.name, d))))
                .collect(),
        )
    }
    /// The symbol of a direction: `(name, exact)`, the nearest when none is exact.
    fn nearest(&self, d: &Dir) -> (&'static str, bool) {
        let c = counts(&d.letters);
        if let Some((n, _)) = self.0.iter().find(|(_, s)| counts(&s.letters) == c) {
            return (n, true);
        }
        let best = self
            .0
            .iter()
            .max_by(|a, b| a.1.v.dot(d.v).total_cmp(&b.1.v.dot(d.v)))
            .map_or("", |x| x.0);
        (best, false)
    }
    fn letters_of(&self, name: &str) -> &str {
        self.0
            .iter()
            .find(|(n, _)| *n == name)
            .map_or("", |(_, d)| d.letters.as_str())
    }
}

static EXT: LazyLock<DirSyms> = LazyLock::new(|| {
    DirSyms::of(|k| match k {
        Kind::ExtFinger(l) => Some(l),
        _ => None,
    })
});
static PALM: LazyLock<DirSyms> = LazyLock::new(|| {
    DirSyms::of(|k| match k {
        Kind::Palm(l) => Some(l),
        _ => None,
    })
});
static MOVE: LazyLock<DirSyms> = LazyLock::new(|| {
    DirSyms::of(|k| match k {
        Kind::Move(l) => Some(l),
        _ => None,
    })
});
static CIRCLE: LazyLock<DirSyms> = LazyLock::new(|| {
    DirSyms::of(|k| match k {
        Kind::Circle(l) => Some(l),
        _ => None,
    })
});
static CLOCK: LazyLock<DirSyms> = LazyLock::new(|| {
    DirSyms::of(|k| match k {
        Kind::Clock(l) => Some(l),
        _ => None,
    })
});
static ARC: LazyLock<DirSyms> = LazyLock::new(|| {
    DirSyms::of(|k| match k {
        Kind::Arc(l) => Some(l),
        _ => None,
    })
});
static ELLIPSE: LazyLock<DirSyms> = LazyLock::new(|| {
    DirSyms::of(|k| match k {
        // The reader turns `h` into `l` and `v` into `u`.
        Kind::Ellipse("h") => Some("l"),
        Kind::Ellipse("v") => Some("u"),
        Kind::Ellipse(l) => Some(l),
        _ => None,
    })
});

fn base_sym(b: BaseShape) -> &'static str {
    sym(match b {
        BaseShape::Fist => "hamfist",
        BaseShape::Flat => "hamflathand",
        BaseShape::Finger2 => "hamfinger2",
        BaseShape::Finger23 => "hamfinger23",
        BaseShape::Finger23Spread => "hamfinger23spread",
        BaseShape::Finger2345 => "hamfinger2345",
        BaseShape::Pinch12 => "hampinch12",
        BaseShape::PinchAll => "hampinchall",
        BaseShape::Pinch12Open => "hampinch12open",
        BaseShape::Cee12 => "hamcee12",
        BaseShape::CeeAll => "hamceeall",
        BaseShape::Cee12Open => "hamceeopen",
    })
}

fn digit_sym(d: u8) -> &'static str {
    sym(match d {
        1 => "hamthumb",
        2 => "hamindexfinger",
        3 => "hammiddlefinger",
        4 => "hamringfinger",
        _ => "hampinky",
    })
}

fn part_sym(p: HandPart) -> &'static str {
    sym(match p {
        HandPart::Tip => "hamfingertip",
        HandPart::Nail => "hamfingernail",
        HandPart::Pad => "hamfingerpad",
        HandPart::MidJoint => "hamfingermidjoint",
        HandPart::Base => "hamfingerbase",
        HandPart::Palm => "hampalm",
        HandPart::HandBack => "hamhandback",
        HandPart::ThumbSide => "hamthumbside",
        HandPart::PinkySide => "hampinkyside",
        HandPart::ThumbBall => "hamthumbball",
        HandPart::WristBack => "hamwristback",
        HandPart::WristPulse => "hamwristpulse",
    })
}

fn location_sym(l: Location) -> &'static str {
    sym(&format!("ham{}", l.name()))
}

fn contact_sym(c: Proximity) -> Option<&'static str> {
    Some(sym(match c {
        Proximity::Touch => "hamtouch",
        Proximity::Close => "hamclose",
        Proximity::ArmExtended => "hamarmextended",
        _ => return None,
    }))
}

/// The bends the modifiers write: one symbol, or two (straight + bent is half bent, bent +
/// hooked is round).
const BEND_SYMS: [([f32; 3], &[&str]); 7] = [
    ([0.0, 0.0, 0.0], &["hamfingerstraightmod"]),
    ([1.0, 0.0, 0.0], &["hamfingerbendmod"]),
    ([0.0, 1.0, 1.0], &["hamfingerhookmod"]),
    ([1.0, 1.0, 0.0], &["hamdoublebent"]),
    ([1.0, 1.0, 1.0], &["hamdoublehooked"]),
    (
        [0.5, 0.0, 0.0],
        &["hamfingerstraightmod", "hamfingerbendmod"],
    ),
    ([0.5, 0.5, 0.5], &["hamfingerbendmod", "hamfingerhookmod"]),
];

/// The symbols of a bend: `(symbols, exact)`, the nearest when none says it.
fn bend_syms(b: Bend) -> (&'static [&'static str], bool) {
    if let Some((_, s)) = BEND_SYMS.iter().find(|(v, _)| *v == b.0) {
        return (s, true);
    }
    let dist = |v: &[f32; 3]| -> f32 { v.iter().zip(b.0).map(|(x, y)| (x - y) * (x - y)).sum() };
    let best = BEND_SYMS
        .iter()
        .min_by(|x, y| dist(&x.0).total_cmp(&dist(&y.0)))
        .map_or(&BEND_SYMS[0].1, |x| &x.1);
    (best, false)
}

fn bend_text(b: Bend) -> String {
    crate::sigml::write_gestural::bend_name(b)
}

fn size_sym(s: Size) -> Option<&'static str> {
    match s {
        Size::Small => Some(sym("hamsmallmod")),
        Size::Big => Some(sym("hamlargemod")),
        Size::Normal => None,
    }
}

fn repeat_sym(r: Repetition) -> Option<&'static str> {
    Some(sym(match r {
        Repetition::FromStart => "hamrepeatfromstart",
        Repetition::FromStartSeveral => "hamrepeatfromstartseveral",
        Repetition::Continue => "hamrepeatcontinue",
        Repetition::ContinueSeveral => "hamrepeatcontinueseveral",
        Repetition::Reverse => "hamrepeatreverse",
        Repetition::ToFroTo => return None,
    }))
}

fn wrist_sym(m: WristMotion) -> &'static str {
    sym(match m {
        WristMotion::Swinging => "hamswinging",
        WristMotion::Nodding => "hamnodding",
        WristMotion::Twisting => "hamtwisting",
        WristMotion::StirCw => "hamstircw",
        WristMotion::StirCcw => "hamstirccw",
    })
}

fn is_cee(b: Option<BaseShape>) -> bool {
    matches!(
        b,
        Some(BaseShape::Cee12 | BaseShape::CeeAll | BaseShape::Cee12Open)
    )
}

// ---------------------------------------------------------------------------------------
// The writer

#[derive(Clone, Copy, PartialEq, Eq)]
enum Who {
    Dominant,
    Other,
    Both,
}

/// Where a list of postures is written: at the start of a part or after `hamreplace`
/// (the grammar's posture list), or after a movement (its target: locations only).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Ctx {
    Initial { two_handed: bool },
    Replace,
    After,
}

/// The orientation state of a hand, as the lowering keeps it (for palms without a
/// symbol: the symbol giving the same orientation).
#[derive(Clone, Copy)]
struct Orient {
    ext: Vec3,
    palm: Vec3,
    abs: bool,
}

struct Wr<'w> {
    out: Vec<&'static str>,
    warnings: &'w mut Vec<Diagnostic>,
    flags: Flags,
    who: Who,
    /// 0: the dominant hand, 1: the other.
    orient: [Orient; 2],
    /// The last handshape written for each hand (with its base), for shape changes that
    /// name no base.
    shape: [Option<HandConfig>; 2],
    /// What the lowering remembers of the last hand constellation.
    pair: Pair,
    /// The current part uses the other hand; some part so far has.
    uses_other: bool,
    ever_other: bool,
    /// The grammar reads the current part as two-handed.
    two_handed: bool,
}

/// The hand parts of the last hand constellation (a constellation that names none means
/// these).
#[derive(Clone, PartialEq)]
enum Pair {
    None,
    /// One naming no parts, with none before.
    Empty,
    Parts(Box<(HandLoc, HandLoc)>),
}

impl Pair {
    fn take(&mut self) -> Pair {
        std::mem::replace(self, Pair::None)
    }
}

fn orientation_config(h: &HandConfig) -> bool {
    h.extfidir.is_some() || h.palmor.is_some()
}

fn shape_only(h: &HandConfig) -> HandConfig {
    HandConfig {
        extfidir: None,
        second_extfidir: None,
        palmor: None,
        second_palmor: None,
        abs_palmor: false,
        ..h.clone()
    }
}

fn orient_only(h: &HandConfig) -> HandConfig {
    HandConfig {
        span: h.span,
        extfidir: h.extfidir.clone(),
        second_extfidir: h.second_extfidir.clone(),
        palmor: h.palmor.clone(),
        second_palmor: h.second_palmor.clone(),
        abs_palmor: h.abs_palmor,
        ..HandConfig::default()
    }
}

fn has_shape(h: &HandConfig) -> bool {
    !h.shape.is_empty()
        || !h.second.is_empty()
        || h.exempt.is_some()
        || h.opposed.is_some()
        || h.contact_pair.is_some()
        || h.successive
        || h.thumb_enclosed
}

/// A later orientation change over an earlier one: the fields it sets replace.
fn merge_orient(a: &HandConfig, b: &HandConfig) -> HandConfig {
    let mut m = a.clone();
    if b.extfidir.is_some() {
        m.extfidir = b.extfidir.clone();
        m.second_extfidir = b.second_extfidir.clone();
    }
    if b.palmor.is_some() {
        m.palmor = b.palmor.clone();
        m.second_palmor = b.second_palmor.clone();
        m.abs_palmor = b.abs_palmor;
    }
    m.span = b.span;
    m
}

fn mirror_letters(letters: &str, f: &Flags) -> String {
    letters
        .chars()
        .map(|c| match c {
            'l' if f.lr_symm => 'r',
            'r' if f.lr_symm => 'l',
            'u' if f.ud_symm => 'd',
            'd' if f.ud_symm => 'u',
            'o' if f.oi_symm => 'i',
            'i' if f.oi_symm => 'o',
            c => c,
        })
        .collect()
}

/// One hand-posture unit as written: a handconfig, or a split `( a + b )`.
#[allow(clippy::large_enum_variant)] // a few per posture, written at once
enum Unit {
    Plain(HandConfig),
    Split(HandConfig, HandConfig),
}

impl<'w> Wr<'w> {
    fn new(warnings: &'w mut Vec<Diagnostic>) -> Self {
        let ext = Vec3::new(0.0, 0.6, 1.0).normalize();
        let init = |s: f32| Orient {
            ext,
            palm: Vec3::new(-s, 0.0, 0.0),
            abs: false,
        };
        Wr {
            out: Vec::new(),
            warnings,
            flags: Flags::default(),
            who: Who::Both,
            orient: [init(BodySide::Right.sign()), init(BodySide::Left.sign())],
            shape: [None, None],
            pair: Pair::None,
            uses_other: false,
            ever_other: false,
            two_handed: false,
        }
    }

    fn push(&mut self, name: &str) {
        self.out.push(sym(name));
    }

    fn warn(&mut self, span: Span, msg: String) {
        warn(self.warnings, span, msg);
    }

    // -----------------------------------------------------------------------------------
    // Manual parts

    fn manual(&mut self, m: &Manual) {
        if m.parts.is_empty() {
            self.part(m);
            return;
        }
        let mut parts = Vec::new();
        fn flatten<'a>(m: &'a Manual, out: &mut Vec<&'a Manual>, nested: &mut bool) {
            for p in &m.parts {
                if p.parts.is_empty() {
                    out.push(p);
                } else {
                    *nested = true;
                    flatten(p, out, nested);
                }
            }
        }
        let mut nested = false;
        flatten(m, &mut parts, &mut nested);
        if nested {
            self.warn(
                m.span,
                "<sign_manual> parts nested in parts: HamNoSys writes a compound as one row of parts (joined by hamplus); the nesting is flattened".into(),
            );
        }
        if parts.len() == 1 {
            self.warn(
                m.span,
                "a compound <sign_manual> of one part: HamNoSys writes it as a simple sign".into(),
            );
        }
        for (i, p) in parts.iter().enumerate() {
            if i > 0 {
                self.push("hamplus");
            }
            self.part(p);
        }
    }

    fn part(&mut self, m: &Manual) {
        let f = m.flags;
        self.flags = f;
        self.who = Who::Both;
        self.uses_other = uses_other(m);
        self.ever_other |= self.uses_other;
        self.two_handed = f.both_hands;
        if f.holdover {
            self.warn(
                m.span,
                "<sign_manual holdover> (the other hand holds its place from the part before) has no HamNoSys symbol; left out".into(),
            );
        }
        if f.nondominant {
            self.push("hamnondominant");
        }
        if f.both_hands {
            self.push(if f.lr_symm { "hamsymmlr" } else { "hamsymmpar" });
            if f.outofphase {
                self.push("hamalternatingmotion");
            }
            if f.oi_symm {
                self.push("hamfingerstraightmod");
            }
            if f.ud_symm {
                self.push("hamlargemod");
            }
        } else if f.lr_symm || f.ud_symm || f.oi_symm || f.outofphase {
            self.warn(
                m.span,
                "symmetry flags on <sign_manual> without both_hands: HamNoSys writes symmetry only with a two-handed operator (hamsymmlr, hamsymmpar); left out".into(),
            );
        }
        self.postures(&m.postures, Ctx::Initial { two_handed: false });
        for mo in &m.motions {
            self.motion(mo);
        }
    }

    // -----------------------------------------------------------------------------------
    // Postures

    fn postures(&mut self, ps: &[Posture], mut ctx: Ctx) {
        let hands: Vec<&Posture> = ps
            .iter()
            .filter(|p| matches!(p, Posture::Hand(_) | Posture::SplitHand(..)))
            .collect();
        let locs: Vec<&Posture> = ps
            .iter()
            .filter(|p| !matches!(p, Posture::Hand(_) | Posture::SplitHand(..)))
            .collect();
        if !hands.is_empty() {
            if ctx == Ctx::After {
                for h in &hands {
                    self.warn(h.span(), "a handshape or orientation among the targets of a movement (<tgt_motion>) has no HamNoSys form (a location after a movement is where it goes); left out".into());
                }
            } else {
                let start = self.out.len();
                self.hand_postures(&hands);
                if let Ctx::Initial { two_handed } = &mut ctx {
                    // The grammar reads a part that begins with split handshapes as
                    // two-handed.
                    self.two_handed = self.flags.both_hands
                        || self.out.get(start) == Some(&"hamparbegin")
                            && self.out.get(start + 1).is_some_and(|n| {
                                SYMBOLS.by_name(n).is_some_and(|id| {
                                    matches!(
                                        SYMBOLS.get(id).kind,
                                        Kind::Shape(_) | Kind::ExtFinger(_) | Kind::Palm(_)
                                    )
                                })
                            });
                    *two_handed = self.two_handed;
                }
            }
        } else if let Ctx::Initial { two_handed } = &mut ctx {
            *two_handed = self.flags.both_hands;
        }
        self.loc_postures(&locs, ctx);
    }

    /// Handshapes and orientations: the shape changes first (in order), then one
    /// orientation change (the orientation a hand ends with depends only on the last
    /// finger direction and palm written for it; a change for both hands of a symmetric
    /// sign gives the other hand the mirror image of the dominant one).
    fn hand_postures(&mut self, hands: &[&Posture]) {
        let mut units: Vec<Unit> = Vec::new();
        // The orientation fields set in this posture, per hand (0 dominant, 1 other).
        let mut or: [Option<HandConfig>; 2] = [None, None];
        let mut split = false;
        // The other hand takes the mirror image of the dominant one.
        let mut mirrors = false;
        let both = self.who == Who::Both && self.flags.both_hands;
        let plain_hand = if self.who == Who::Other { 1 } else { 0 };
        let set = |slot: &mut Option<HandConfig>, o: HandConfig| {
            *slot = Some(match slot.take() {
                Some(a) => merge_orient(&a, &o),
                None => o,
            });
        };
        for p in hands {
            match p {
                Posture::Hand(h) => {
                    if has_shape(h) {
                        units.push(Unit::Plain(shape_only(h)));
                    }
                    if orientation_config(h) {
                        set(&mut or[plain_hand], orient_only(h));
                        if both {
                            mirrors = true;
                            or[1] = None;
                        }
                    }
                }
                Posture::SplitHand(a, b) => {
                    if has_shape(a) || has_shape(b) {
                        units.push(Unit::Split(shape_only(a), shape_only(b)));
                    }
                    if orientation_config(a) || orientation_config(b) {
                        let ob = orient_only(b);
                        if mirrors {
                            // The other hand's mirror image, made explicit: the letters of
                            // the dominant hand's, mirrored, where the split does not say.
                            let flags = self.flags;
                            let m = |d: &Option<Dir>| {
                                d.as_ref()
                                    .and_then(|d| Dir::parse(&mirror_letters(&d.letters, &flags)))
                            };
                            let dom = or[0].clone().unwrap_or_default();
                            if ob.extfidir.is_none() && dom.second_extfidir.is_some() {
                                self.warn(p.span(), "an orientation for both hands of a symmetric sign, then one for each hand (split): HamNoSys writes one orientation per posture, so the other hand's mirrored finger direction (a between direction) is written as letters, equal up to rounding".into());
                            }
                            if ob.palmor.is_none() && dom.palmor.is_some()
                                || ob.extfidir.is_none() && dom.extfidir.is_none()
                            {
                                self.warn(p.span(), "an orientation for both hands of a symmetric sign, then one for each hand (split) that leaves something unsaid: HamNoSys writes one orientation per posture; the split's is kept with the finger direction mirrored".into());
                            }
                            let mirrored = HandConfig {
                                extfidir: m(&dom.extfidir),
                                second_extfidir: m(&dom.second_extfidir),
                                palmor: None,
                                second_palmor: None,
                                abs_palmor: false,
                                ..dom
                            };
                            or[1] = Some(merge_orient(&mirrored, &ob));
                            mirrors = false;
                        } else {
                            set(&mut or[1], ob);
                        }
                        set(&mut or[0], orient_only(a));
                        split = true;
                    }
                }
                _ => {}
            }
        }
        // Attach the orientation to the last shape unit of its kind, else a unit of its own.
        let empty = |s: &HandConfig| HandConfig {
            span: s.span,
            ..HandConfig::default()
        };
        if split && !mirrors {
            let a = or[0].take();
            let b = or[1].take();
            let span = a
                .as_ref()
                .or(b.as_ref())
                .map_or(Span::default(), |x| x.span);
            let (a, b) = (
                a.unwrap_or_else(|| {
                    empty(&HandConfig {
                        span,
                        ..HandConfig::default()
                    })
                }),
                b.unwrap_or_else(|| {
                    empty(&HandConfig {
                        span,
                        ..HandConfig::default()
                    })
                }),
            );
            match units.last_mut() {
                Some(Unit::Split(x, y)) => {
                    *x = merge_orient(x, &a);
                    *y = merge_orient(y, &b);
                }
                _ => units.push(Unit::Split(a, b)),
            }
        } else if let Some(o) = or[plain_hand].take().or_else(|| or[0].take()) {
            match units.last_mut() {
                Some(Unit::Plain(h)) => *h = merge_orient(h, &o),
                _ => units.push(Unit::Plain(o)),
            }
        }
        for u in units {
            match u {
                Unit::Plain(h) => self.handconfig(&h, plain_hand, both),
                Unit::Split(a, b) => {
                    self.push("hamparbegin");
                    self.handconfig(&a, 0, false);
                    self.push("hamplus");
                    self.handconfig(&b, 1, false);
                    self.push("hamparend");
                }
            }
        }
    }

    /// A base-less shape change, written with the base and modifiers of the hand's last
    /// handshape.
    fn with_base(&mut self, h: &HandConfig, hand: usize) -> Option<HandConfig> {
        if h.shape.base.is_some() || !has_shape(h) {
            return Some(h.clone());
        }
        let Some(last) = self.shape[hand].clone() else {
            self.warn(h.span, "a handshape change that names no handshape (no `handshape`), before any handshape: HamNoSys writes modifiers after a handshape; left out".into());
            return None;
        };
        let mut m = last.clone();
        let f = &h.shape;
        m.shape.thumb = f.thumb.or(m.shape.thumb);
        m.shape.main_bend = f.main_bend.or(m.shape.main_bend);
        for (d, b) in f.bends.iter().enumerate() {
            if b.is_some() {
                m.shape.bends[d] = *b;
            }
        }
        m.shape.cee_opening = f.cee_opening.or(m.shape.cee_opening);
        m.shape.special = f.special.or(m.shape.special);
        m.second = h.second.clone();
        m.exempt = h.exempt.or(m.exempt);
        m.opposed = h.opposed.or(m.opposed);
        m.contact_pair = h.contact_pair.or(m.contact_pair);
        m.successive |= h.successive;
        m.thumb_enclosed |= h.thumb_enclosed;
        m.span = h.span;
        Some(m)
    }

    /// One handconfig: handshape, extended-finger direction, palm.  `hand`: 0 dominant,
    /// 1 other; `mirror`: the other hand takes the mirror image (a symmetric sign).
    fn handconfig(&mut self, h: &HandConfig, hand: usize, mirror: bool) {
        let start = self.out.len();
        if let Some(h2) = self.with_base(h, hand) {
            if h2.shape.base.is_some() {
                self.shape_tokens(&h2);
                let s = shape_only(&h2);
                self.shape[hand] = Some(s.clone());
                if mirror {
                    self.shape[1 - hand] = Some(s);
                }
            }
        }
        // Orientation.
        let mut o = self.orient[hand];
        if let Some(e) = &h.extfidir {
            let (n, exact) = EXT.nearest(e);
            let mut v = Dir::parse(EXT.letters_of(n)).map_or(e.v, |d| d.v);
            if !exact {
                self.warn(h.span, format!("extended-finger direction `{}` (extfidir) has no HamNoSys symbol; written as the nearest, <{n}/>", e.letters));
            }
            self.out.push(n);
            if let Some(e2) = &h.second_extfidir {
                let (n2, exact2) = EXT.nearest(e2);
                if !exact2 {
                    self.warn(h.span, format!("extended-finger direction `{}` (second_extfidir) has no HamNoSys symbol; written as the nearest, <{n2}/>", e2.letters));
                }
                self.push("hambetween");
                self.out.push(n2);
                if let Some(d2) = Dir::parse(EXT.letters_of(n2)) {
                    let m = v + d2.v;
                    if m.length_squared() > 1e-4 {
                        v = m.normalize();
                    }
                }
            }
            o.ext = v;
        }
        if let Some(p) = &h.palmor {
            // The palm the lowering takes: the letters, or between them and the second.
            let avg = |a: Vec3, b: Option<Vec3>| match b {
                Some(b) if (a + b).length_squared() > 1e-4 => (a + b).normalize(),
                _ => a,
            };
            let (n, exact) = PALM.nearest(p);
            let second = h.second_palmor.as_ref().map(|p2| (p2, PALM.nearest(p2)));
            let n2 = second.map(|(_, (n2, _))| n2);
            let v2 = n2
                .and_then(|n2| Dir::parse(PALM.letters_of(n2)))
                .map(|d| d.v);
            let exact2 = second.is_none_or(|(_, (_, e))| e);
            let n = if exact && exact2 && !h.abs_palmor {
                n
            } else {
                // The palm symbol that gives this hand the same orientation, or the nearest.
                let want = orientation(
                    o.ext,
                    avg(p.v, h.second_palmor.as_ref().map(|d| d.v)),
                    h.abs_palmor,
                );
                let mut best = (n, f32::MIN, false);
                for (name, d) in &PALM.0 {
                    let got = orientation(o.ext, avg(d.v, v2), false);
                    let same = got == want;
                    let score = got.1.dot(want.1) + if same { 10.0 } else { 0.0 };
                    if score > best.1 {
                        best = (name, score, same);
                    }
                }
                if !best.2 {
                    let what = if h.abs_palmor {
                        "an absolute palm orientation (abs_palmor: HamNoSys palms turn with the fingers)".to_string()
                    } else {
                        match second {
                            Some((p2, _)) => format!(
                                "palm orientation `{}` between `{}` (palmor, second_palmor)",
                                p.letters, p2.letters
                            ),
                            None => format!("palm orientation `{}` (palmor)", p.letters),
                        }
                    };
                    self.warn(
                        h.span,
                        format!(
                            "{what} has no HamNoSys symbol; written as the nearest, <{}/>{}",
                            best.0,
                            n2.map(|n2| format!(" between <{n2}/>")).unwrap_or_default()
                        ),
                    );
                }
                best.0
            };
            self.out.push(n);
            let v1 = Dir::parse(PALM.letters_of(n)).map_or(p.v, |d| d.v);
            o.palm = avg(v1, v2);
            o.abs = false;
            if let Some(n2) = n2 {
                self.push("hambetween");
                self.out.push(n2);
            }
        }
        self.orient[hand] = o;
        if mirror {
            let f = self.flags;
            let m = |v: Vec3| {
                Vec3::new(
                    if f.lr_symm { -v.x } else { v.x },
                    if f.ud_symm { -v.y } else { v.y },
                    if f.oi_symm { -v.z } else { v.z },
                )
            };
            let (fi, _) = orientation(o.ext, o.palm, o.abs);
            self.orient[1 - hand].ext = m(fi);
        }
        if self.out.len() == start {
            self.warn(
                h.span,
                "an empty <handconfig> has no HamNoSys form; left out".into(),
            );
        }
    }

    /// The handshape symbols: base, thumb, bends, per-finger bends, contact pair, special
    /// fingers, exempted digits, and `between` a second handshape.
    fn shape_tokens(&mut self, h: &HandConfig) {
        let f = &h.shape;
        let Some(base) = f.base else { return };
        self.out.push(base_sym(base));
        self.shape_modifiers(f, base, h.span, "");
        if let Some((a, b, part)) = h.contact_pair {
            if part.is_digit_part() {
                self.out.push(digit_sym(a));
                self.out.push(part_sym(part));
                self.out.push(digit_sym(b));
            } else {
                self.warn(
                    h.span,
                    format!(
                        "contact pair {a}{b} at `{}` (contactkind) has no HamNoSys form; left out",
                        part.name()
                    ),
                );
            }
        }
        if let Some(s) = f.special {
            for d in s.iter() {
                self.out.push(digit_sym(d));
            }
        }
        if let Some(e) = h.exempt {
            if e.is_empty() {
                self.warn(
                    h.span,
                    "an empty exempteddigits has no HamNoSys form; left out".into(),
                );
            } else {
                self.push("hametc");
                for d in e.iter() {
                    self.out.push(digit_sym(d));
                }
            }
        }
        if let Some(o) = h.opposed {
            self.warn(h.span, format!("the opposed finger {o} (opposedfinger) has no HamNoSys symbol; left out (the thumb opposes the index)"));
        }
        if h.successive {
            self.warn(
                h.span,
                "successive fingers (successivefingers) have no HamNoSys symbol; left out".into(),
            );
        }
        if h.thumb_enclosed {
            self.warn(
                h.span,
                "the enclosed thumb (thumbenclosed) has no HamNoSys symbol; left out".into(),
            );
        }
        if !h.second.is_empty() {
            let mut s = h.second.clone();
            if s.base.is_none() {
                // A second shape that names no base: the first shape with its changes.
                let mut m = f.clone();
                m.thumb = s.thumb.or(m.thumb);
                m.main_bend = s.main_bend.or(m.main_bend);
                for (d, b) in s.bends.iter().enumerate() {
                    if b.is_some() {
                        m.bends[d] = *b;
                    }
                }
                m.cee_opening = s.cee_opening.or(m.cee_opening);
                m.special = s.special.or(m.special);
                s = m;
            }
            if let Some(b2) = s.base {
                self.push("hambetween");
                self.out.push(base_sym(b2));
                self.shape_modifiers(&s, b2, h.span, "second_");
                if let Some(sp) = s.special {
                    for d in sp.iter() {
                        self.out.push(digit_sym(d));
                    }
                }
            }
        }
    }

    /// Thumb, cee opening, main bend and per-finger bends.
    fn shape_modifiers(&mut self, f: &ShapeFields, base: BaseShape, span: Span, prefix: &str) {
        let cee = is_cee(Some(base));
        let mut slack = false;
        match f.cee_opening {
            Some(CeeOpening::Slack) if cee => slack = true,
            Some(CeeOpening::Tight) if cee => self.warn(span, format!("the tight cee opening ({prefix}ceeopening=\"tight\") has no HamNoSys symbol; written with the cee's own opening")),
            Some(_) => self.warn(span, format!("a cee opening ({prefix}ceeopening) on a handshape that is not a cee has no HamNoSys form; left out")),
            None => {}
        }
        let main = f.main_bend.map(|b| {
            let (s, exact) = bend_syms(b);
            if !exact {
                self.warn(span, format!("the bend `{}` ({prefix}mainbend) has no HamNoSys symbol; written as the nearest, {}", bend_text(b), s.join(" + ")));
            }
            s
        });
        // The grammar reads a straight modifier on a cee (before any opening) as its slack
        // opening, and straight + bent as half bent: the main bend goes first, the opening
        // after it.
        if let Some(t) = f.thumb {
            self.push(thumb_name(t));
        }
        if let Some(m) = main {
            if cee && !slack && m == ["hamfingerstraightmod"] {
                self.warn(span, format!("a straight main bend ({prefix}mainbend) on a cee reads as its slack opening in HamNoSys; written so"));
            }
            for s in m {
                self.push(s);
            }
        }
        if slack {
            self.push("hamfingerstraightmod");
        }
        // Per-finger bends, grouped by bend.
        let mut done = [false; 5];
        for d in 0..5 {
            let Some(b) = f.bends[d] else { continue };
            if done[d] {
                continue;
            }
            let group: Vec<usize> = (d..5).filter(|&e| f.bends[e] == Some(b)).collect();
            for &e in &group {
                done[e] = true;
                self.out.push(digit_sym(e as u8 + 1));
            }
            let (s, exact) = bend_syms(b);
            if !exact {
                self.warn(span, format!("the bend `{}` ({prefix}bend{}) has no HamNoSys symbol; written as the nearest, {}", bend_text(b), d + 1, s.join(" + ")));
            }
            for x in s {
                self.push(x);
            }
        }
    }

    /// Locations and hand constellations.
    fn loc_postures(&mut self, locs: &[&Posture], ctx: Ctx) {
        if locs.is_empty() {
            return;
        }
        if ctx == Ctx::After {
            // After a movement each target is read in turn, as written.
            for p in locs {
                match p {
                    Posture::Loc(l) => self.loc(l),
                    Posture::SplitLoc(a, b) => self.split_loc(p.span(), a, b),
                    Posture::Constellation(c) => self.constellation(c, ctx),
                    _ => {}
                }
            }
            return;
        }
        // The grammar's posture list takes one plain location (or a contact standing for
        // the hands' constellation) and then split ones.  A later location replaces an
        // earlier one of the same hands, and the last constellation is the one that counts.
        let mut pair: Option<&ConstellationSpec> = None;
        let mut goals: Vec<&Posture> = Vec::new();
        for p in locs {
            match p {
                Posture::Constellation(c) => {
                    if pair.replace(c).is_some() {
                        self.warn(c.span, "two hand constellations in one posture: the last one counts; the first is left out".into());
                    }
                }
                _ => goals.push(p),
            }
        }
        let goals: Vec<&Posture> = match goals
            .iter()
            .rposition(|p| matches!(p, Posture::SplitLoc(..)))
        {
            Some(i) => {
                if i + 1 < goals.len() {
                    self.warn(goals[i + 1].span(), "a location after a split location in one posture: HamNoSys writes the plain location first; the split one is kept".into());
                }
                vec![goals[i]]
            }
            None => goals.last().copied().into_iter().collect(),
        };
        let mut pair_done = false;
        if let Some(c) = pair {
            if c.dominant.is_none() && c.other.is_none() {
                let first_ok = match ctx {
                    Ctx::Initial { two_handed } => two_handed,
                    _ => true,
                } && !goals.iter().any(|p| matches!(p, Posture::Loc(_)));
                if first_ok {
                    self.push(
                        contact_sym(c.contact.unwrap_or(Proximity::Touch)).unwrap_or("hamtouch"),
                    );
                    if let Some(b) = &c.at {
                        self.constellation_place(b);
                    }
                    self.after_pair(None);
                    pair_done = true;
                }
            }
        }
        for p in &goals {
            match p {
                Posture::Loc(l) => self.loc(l),
                Posture::SplitLoc(a, b) => self.split_loc(p.span(), a, b),
                _ => {}
            }
        }
        if let (Some(c), false) = (pair, pair_done) {
            self.constellation(c, ctx);
        }
    }

    fn split_loc(&mut self, span: Span, a: &Loc, b: &Loc) {
        if matches!((a, b), (Loc::Hand(_), Loc::Hand(_))) {
            self.warn(span, "a split location with both hands on hands (<split_location> of two <location_hand>) reads in HamNoSys as the two hands' touching parts (a hand constellation)".into());
        }
        self.push("hamparbegin");
        self.loc(a);
        self.push("hamplus");
        self.loc(b);
        self.push("hamparend");
    }

    /// What the lowering remembers of a constellation: the parts it names, or, for one
    /// naming none, those of the one before (none yet: none).
    fn after_pair(&mut self, parts: Option<(HandLoc, HandLoc)>) {
        self.pair = match (parts, self.pair.take()) {
            (Some(p), _) => Pair::Parts(Box::new(p)),
            (None, Pair::Parts(p)) => Pair::Parts(p),
            (None, _) => Pair::Empty,
        };
    }

    fn constellation_place(&mut self, b: &BodyLoc) {
        if b.location.is_some_and(|l| l.is_arm()) {
            self.warn(b.span, "an arm site as the place of a hand constellation has no HamNoSys form (an arm site after the hands' parts is the other arm); left out".into());
        } else {
            self.body_loc(b);
        }
    }

    /// A hand constellation written with the parts of the hands: its own, or (naming
    /// none) those of the constellation before, which the lowering uses for it.
    fn constellation(&mut self, c: &ConstellationSpec, ctx: Ctx) {
        if ctx == Ctx::After && c.dominant.is_none() && c.other.is_none() && c.at.is_none() {
            let contact = contact_sym(c.contact.unwrap_or(Proximity::Touch)).unwrap_or("hamtouch");
            if self.two_handed {
                // A contact alone after a movement of a two-handed sign: the hands'
                // constellation, naming no parts.
                self.push(contact);
                self.after_pair(None);
                return;
            }
            if self.pair == Pair::None && !self.ever_other {
                // A one-handed sign: the hand comes into contact where it is, as a
                // contact alone after a movement says (with the last location).
                self.push(contact);
                return;
            }
        }
        let parts = match (&c.dominant, &c.other, &self.pair) {
            (Some(d), Some(o), _) => Some((d.clone(), o.clone())),
            (_, _, Pair::Parts(p)) => Some((**p).clone()),
            _ => None,
        };
        let Some((d, o)) = parts else {
            self.warn(c.span, "a hand constellation naming no hand parts, where HamNoSys cannot write it by its contact alone (after a location, after a movement of two hands, or with a place), and no constellation before it names parts; left out".into());
            return;
        };
        for h in [&d, &o] {
            if h.contact.is_some() && c.contact.is_none() {
                self.warn(h.span, "a contact on a hand part of a constellation (rather than on the constellation) has no HamNoSys form; left out".into());
            }
        }
        self.push("hamparbegin");
        self.hand_loc(&HandLoc {
            contact: None,
            ..d.clone()
        });
        self.push("hamplus");
        self.hand_loc(&HandLoc {
            contact: None,
            ..o.clone()
        });
        self.push("hamparend");
        if let Some(x) = c.contact.and_then(contact_sym) {
            self.out.push(x);
        }
        if let Some(b) = &c.at {
            self.constellation_place(b);
        }
        self.after_pair(Some((d, o)));
    }

    fn loc(&mut self, l: &Loc) {
        match l {
            Loc::Body(b) => self.body_loc(b),
            Loc::Hand(h) => self.hand_loc(h),
        }
    }

    fn side_before(&mut self, s: Option<BodySideSpec>) {
        match s {
            Some(BodySideSpec::At(BodySide::Left)) => self.push("hamlrat"),
            Some(BodySideSpec::Beside(BodySide::Left)) => self.push("hamlrbeside"),
            _ => {}
        }
    }

    fn side_after(&mut self, s: Option<BodySideSpec>) {
        match s {
            Some(BodySideSpec::At(BodySide::Right)) => self.push("hamlrat"),
            Some(BodySideSpec::Beside(BodySide::Right)) => self.push("hamlrbeside"),
            _ => {}
        }
    }

    fn site(&mut self, l: Option<Location>) {
        match l {
            None => self.push("hamneutralspace"),
            Some(l) => self.out.push(location_sym(l)),
        }
    }

    fn body_loc(&mut self, b: &BodyLoc) {
        if let Some(l) = b.location.filter(|l| l.is_arm()) {
            // An arm site is a site of the other arm in HamNoSys.
            let exact =
                b.side.is_none() && b.second.is_none() && b.contact.is_some() && self.uses_other;
            if !exact {
                self.warn(b.span, format!("the arm site `{}` as a body location (<location_bodyarm>) is the other hand's arm in HamNoSys, with its own default contact and no side; written so", l.name()));
            }
            self.hand_loc(&HandLoc {
                span: b.span,
                spot: HandOrArm::Arm(l),
                digits: Digits::NONE,
                face: None,
                second: None,
                contact: b.contact,
                effector: b.effector.clone().map(Box::new),
            });
            return;
        }
        let start = self.out.len();
        self.side_before(b.side);
        self.site(b.location);
        self.side_after(b.side);
        if let Some((l2, s2)) = &b.second {
            if l2.is_none() && b.location.is_some() {
                self.warn(b.span, "a second location in neutral space after a body site (second_location=\"neutral\") has no HamNoSys form; written as between the sides of the first".into());
            }
            if matches!(s2, Some(BodySideSpec::Dorsal | BodySideSpec::Front)) {
                self.warn(
                    b.span,
                    "a second side behind or in front (second_side) has no HamNoSys form; left out"
                        .into(),
                );
            }
            self.push("hambetween");
            self.side_before(*s2);
            self.site(l2.or(b.location));
            self.side_after(*s2);
        }
        match b.side {
            Some(BodySideSpec::Dorsal) => self.push("hambehind"),
            Some(BodySideSpec::Front) => self.warn(b.span, "the front side of a site (side=\"front\") has no HamNoSys symbol; written at the site".into()),
            _ => {}
        }
        if let Some(e) = &b.effector {
            self.effector(e);
        }
        if let Some(c) = b.contact.and_then(contact_sym) {
            self.out.push(c);
        }
        debug_assert!(self.out.len() > start);
    }

    fn effector(&mut self, e: &HandLoc) {
        if e.contact.is_some() {
            self.warn(e.span, "a contact on the moving hand's part (a <location_hand> inside a location) has no HamNoSys form; the location's own contact is written".into());
        }
        if e.effector.is_some() {
            self.warn(
                e.span,
                "a hand part inside a hand part's effector has no HamNoSys form; left out".into(),
            );
        }
        self.push("hamseqbegin");
        self.hand_spot(e.spot, e.digits, e.face, e.span, true);
        if let Some((s2, d2, f2)) = &e.second {
            self.push("hambetween");
            self.hand_spot(*s2, *d2, *f2, e.span, false);
        }
        self.push("hamseqend");
    }

    /// A spot on a hand: `side? part digits side? (palm|handback)?`.
    fn hand_spot(
        &mut self,
        spot: HandOrArm,
        digits: Digits,
        face: Option<Face>,
        span: Span,
        first: bool,
    ) {
        if face == Some(Face::Left) {
            if first {
                self.push("hamlrbeside");
            } else {
                self.warn(span, "the left side of the second hand part (second_side) has no HamNoSys form after hambetween; written on the right".into());
            }
        }
        match spot {
            HandOrArm::Hand(p) => self.out.push(part_sym(p)),
            HandOrArm::Arm(l) => self.out.push(location_sym(l)),
        }
        for d in digits.iter() {
            self.out.push(digit_sym(d));
        }
        match face {
            Some(Face::Left) if !first => self.push("hamlrbeside"),
            Some(Face::Right) => self.push("hamlrbeside"),
            Some(Face::Palmar | Face::Dorsal) if matches!(spot, HandOrArm::Arm(_)) => {
                self.warn(
                    span,
                    "the palm or back side of an arm site has no HamNoSys form; left out".into(),
                );
            }
            Some(Face::Palmar) => self.push("hampalm"),
            Some(Face::Dorsal) => self.push("hamhandback"),
            _ => {}
        }
    }

    fn hand_loc(&mut self, h: &HandLoc) {
        self.hand_spot(h.spot, h.digits, h.face, h.span, true);
        if let Some((s2, d2, f2)) = &h.second {
            self.push("hambetween");
            self.hand_spot(*s2, *d2, *f2, h.span, false);
        }
        if let Some(e) = &h.effector {
            self.effector(e);
        }
        if let Some(c) = h.contact.and_then(contact_sym) {
            self.out.push(c);
        }
    }

    // -----------------------------------------------------------------------------------
    // Movements

    fn manner(&mut self, m: &Manner, span: Span, elem: &str, alternating_ok: bool) {
        if m.fast {
            self.push("hamfast");
        }
        if m.slow {
            self.push("hamslow");
        }
        if m.tense {
            self.push("hamtense");
        }
        if m.rest {
            self.push("hamrest");
        }
        if m.halt {
            self.push("hamhalt");
        }
        if let Some(s) = m.speed {
            // Durations are divided by the speed: fast is 1.5, slow 0.5.
            let flags = m.fast || m.slow || m.tense;
            let pick = [
                (1.0f32, None),
                (1.5, Some("hamfast")),
                (0.5, Some("hamslow")),
            ]
            .into_iter()
            .min_by(|a, b| {
                (a.0.ln() - s.ln())
                    .abs()
                    .total_cmp(&(b.0.ln() - s.ln()).abs())
            })
            .unwrap_or((1.0, None));
            if flags {
                self.warn(span, format!("the speed {s} of <{elem}>, with fast, slow or tense, has no HamNoSys symbol; left out"));
            } else {
                if let Some(n) = pick.1 {
                    self.push(n);
                }
                if pick.0 != s {
                    self.warn(span, format!("the speed {s} of <{elem}> has no HamNoSys symbol (HamNoSys has fast, 1.5, and slow, 0.5); written as the nearest, {}", pick.1.unwrap_or("the normal speed")));
                }
            }
        }
        if m.alternating && !alternating_ok {
            self.warn(span, format!("alternating on <{elem}> has no HamNoSys form (hamalternatingmotion follows a repetition or the symmetry); left out"));
        }
    }

    fn is_default(m: &Manner) -> bool {
        *m == Manner::default()
    }

    fn motion(&mut self, m: &Motion) {
        match m {
            Motion::Directed {
                span,
                direction,
                second,
                size,
                curve,
                wave,
                manner,
                target,
            } => {
                let (n, exact) = MOVE.nearest(direction);
                if !exact {
                    self.warn(*span, format!("the direction `{}` of <directedmotion> has no HamNoSys symbol; written as the nearest, <{n}/>", direction.letters));
                }
                self.out.push(n);
                if let Some(d2) = second {
                    let (n2, exact2) = MOVE.nearest(d2);
                    if !exact2 {
                        self.warn(*span, format!("the direction `{}` (second_direction) has no HamNoSys symbol; written as the nearest, <{n2}/>", d2.letters));
                    }
                    self.push("hambetween");
                    self.out.push(n2);
                }
                if let Some(s) = size_sym(*size) {
                    self.out.push(s);
                }
                if let Some((c, cs)) = curve {
                    let (n, exact) = ARC.nearest(c);
                    if !exact {
                        self.warn(*span, format!("the curve `{}` of <directedmotion> has no HamNoSys symbol; written as the nearest, <{n}/>", c.letters));
                    }
                    self.out.push(n);
                    if let Some(s) = size_sym(*cs) {
                        self.out.push(s);
                    }
                }
                if let Some((zig, ws)) = wave {
                    self.push(if *zig { "hamzigzag" } else { "hamwavy" });
                    if let Some(s) = size_sym(*ws) {
                        self.out.push(s);
                    }
                }
                self.manner(manner, *span, "directedmotion", false);
                if !target.is_empty() {
                    self.postures(target, Ctx::After);
                }
            }
            Motion::Circular {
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
            } => {
                let (n, exact) = CIRCLE.nearest(axis);
                if !exact {
                    self.warn(*span, format!("the axis `{}` of <circularmotion> has no HamNoSys symbol; written as the nearest, <{n}/>", axis.letters));
                }
                self.out.push(n);
                if let Some(a2) = second {
                    let (n2, exact2) = CIRCLE.nearest(a2);
                    if !exact2 {
                        self.warn(*span, format!("the axis `{}` (second_axis) has no HamNoSys symbol; written as the nearest, <{n2}/>", a2.letters));
                    }
                    self.push("hambetween");
                    self.out.push(n2);
                }
                let clock = |w: &mut Self, d: &Dir, what: &str| {
                    let (n, exact) = CLOCK.nearest(d);
                    if !exact {
                        w.warn(*span, format!("the clock position `{}` ({what}) has no HamNoSys symbol; written as the nearest, <{n}/>", d.letters));
                    }
                    w.out.push(n);
                };
                match (start, end) {
                    (Some(s), _) => clock(self, s, "start"),
                    // The first clock symbol is the start: the default start (the bottom of
                    // the circle) is written before an end.
                    (None, Some(_)) => self.push("hamclockd"),
                    (None, None) => {}
                }
                for _ in 0..*extra_turns {
                    self.push("hamclockfull");
                }
                if let Some(e) = end {
                    clock(self, e, "end");
                }
                if let Some((d, es)) = ellipse {
                    let (n, exact) = ELLIPSE.nearest(d);
                    if !exact {
                        self.warn(*span, format!("the ellipse `{}` of <circularmotion> has no HamNoSys symbol; written as the nearest, <{n}/>", d.letters));
                    }
                    self.out.push(n);
                    if let Some(s) = size_sym(*es) {
                        self.out.push(s);
                    } else if *size != Size::Normal {
                        self.warn(*span, "a circle with an ellipse of normal size and a size of its own: HamNoSys reads a size after the ellipse as the ellipse's; the circle's size is left out".into());
                    }
                }
                if ellipse.is_none() || ellipse.as_ref().is_some_and(|e| e.1 != Size::Normal) {
                    if let Some(s) = size_sym(*size) {
                        self.out.push(s);
                    }
                }
                self.manner(manner, *span, "circularmotion", false);
                if !target.is_empty() {
                    self.postures(target, Ctx::After);
                }
            }
            Motion::Wrist {
                span,
                motion,
                size,
                manner,
            } => {
                self.out.push(wrist_sym(*motion));
                if let Some(s) = size_sym(*size) {
                    self.out.push(s);
                }
                self.manner(manner, *span, "wristmotion", false);
            }
            Motion::FingerPlay {
                span,
                digits,
                size,
                manner,
            } => {
                self.push("hamfingerplay");
                if let Some(d) = digits {
                    for x in d.iter() {
                        self.out.push(digit_sym(x));
                    }
                }
                if let Some(s) = size_sym(*size) {
                    self.out.push(s);
                }
                self.manner(manner, *span, "fingerplay", false);
            }
            Motion::NoMotion { .. } => self.push("hamnomotion"),
            Motion::ChangePosture { span, manner } => {
                // Nothing to change: the hands hold still for the time of a change, as a
                // movement of no motion does.
                if !Self::is_default(manner) {
                    self.warn(*span, "a <changeposture> with no posture to change to and a manner has no HamNoSys form; written as no motion".into());
                }
                self.push("hamnomotion");
            }
            Motion::Par {
                parts,
                manner,
                span,
                ..
            } => {
                self.push("hamparbegin");
                for p in parts {
                    self.motion(p);
                }
                self.push("hamparend");
                self.manner(manner, *span, "par_motion", false);
            }
            Motion::Seq {
                parts,
                fused,
                manner,
                span,
            } => {
                self.push(if *fused {
                    "hamfusionbegin"
                } else {
                    "hamseqbegin"
                });
                for p in parts {
                    self.motion(p);
                }
                self.push(if *fused { "hamfusionend" } else { "hamseqend" });
                self.manner(manner, *span, "seq_motion", false);
            }
            Motion::Split {
                dominant,
                other,
                manner,
                span,
            } => {
                self.push("hamparbegin");
                let who = self.who;
                self.who = Who::Dominant;
                self.split_side(dominant);
                self.push("hamplus");
                self.who = Who::Other;
                self.split_side(other);
                self.who = who;
                self.push("hamparend");
                self.manner(manner, *span, "split_motion", false);
            }
            Motion::Repeat {
                span,
                motion,
                repetition,
                second,
                baseshift,
                manner,
            } => {
                self.motion(motion);
                if let Motion::Repeat {
                    second: None,
                    manner: im,
                    ..
                } = &**motion
                {
                    let written = Manner { speed: None, ..*im };
                    if written == Manner::default() {
                        self.warn(*span, "a repetition of a repetition: HamNoSys reads two repetition symbols in a row as one repetition for each hand".into());
                    }
                }
                match repeat_sym(*repetition) {
                    Some(s) => self.out.push(s),
                    None => {
                        self.warn(*span, "the repetition tofroto (there, back and there again) has no HamNoSys symbol; written as hamrepeatreverse (there and back)".into());
                        self.push("hamrepeatreverse");
                    }
                }
                if let Some(r2) = second {
                    match repeat_sym(*r2) {
                        Some(s) => self.out.push(s),
                        None => {
                            self.warn(*span, "the repetition tofroto (second_repetition) has no HamNoSys symbol; written as hamrepeatreverse".into());
                            self.push("hamrepeatreverse");
                        }
                    }
                }
                if let Some((d, _)) = baseshift {
                    self.warn(*span, format!("the base shift `{}` of <rpt_motion> (repetition_baseshift) has no HamNoSys symbol; left out (the repetitions start at one place)", d.letters));
                }
                if manner.alternating {
                    self.push("hamalternatingmotion");
                }
                self.manner(manner, *span, "rpt_motion", true);
            }
            Motion::Target {
                span,
                motion,
                target,
                manner,
            } => self.target(motion, target, manner, *span),
        }
    }

    /// One hand's movements in a split `( … + … )`: a plain sequence is written as the
    /// movements one after another.
    fn split_side(&mut self, m: &Motion) {
        match m {
            Motion::Seq {
                parts,
                fused: false,
                manner,
                ..
            } if parts.len() > 1 && Self::is_default(manner) => {
                for p in parts {
                    self.motion(p);
                }
            }
            other => self.motion(other),
        }
    }

    fn target(&mut self, inner: &Motion, target: &[Posture], manner: &Manner, span: Span) {
        match inner {
            Motion::ChangePosture { manner: cm, .. } => {
                if !Self::is_default(cm) {
                    self.warn(span, "a <changeposture> with its own manner inside a <tgt_motion>: HamNoSys writes the manner of the replacement; the changeposture's is left out".into());
                }
                self.push("hamreplace");
                self.postures(target, Ctx::Replace);
                self.manner(manner, span, "tgt_motion", false);
                return;
            }
            Motion::Circular { .. } => {
                self.warn(span, "a <circularmotion> inside a <tgt_motion>: HamNoSys writes the target after the circle, which is the circle's own target (a change of hand posture at its end)".into());
            }
            Motion::Target { .. } => {
                self.warn(
                    span,
                    "a <tgt_motion> inside a <tgt_motion>: HamNoSys writes both targets as one"
                        .into(),
                );
            }
            Motion::Repeat { .. } => {
                self.warn(span, "a repeated movement with a target (<rpt_motion> inside <tgt_motion>): HamNoSys writes the target before the repetition".into());
            }
            Motion::Par { manner: m, .. }
            | Motion::Seq { manner: m, .. }
            | Motion::Split { manner: m, .. }
                if !Self::is_default(m) =>
            {
                self.warn(span, "a group of movements with a manner, inside a <tgt_motion>: HamNoSys writes the target right after the group; the group's manner is left out".into());
            }
            _ => {}
        }
        if !Self::is_default(manner) {
            self.warn(span, "the manner of a <tgt_motion> around a movement has no HamNoSys form; left out (write it on the movement)".into());
        }
        match inner {
            Motion::Repeat { motion, .. } => {
                // The target after the repeated movement, then the repetition.
                self.motion(motion);
                self.postures(target, Ctx::After);
                self.repeat_tail(inner);
            }
            Motion::Par {
                parts, span: ps, ..
            } => {
                self.push("hamparbegin");
                for p in parts {
                    self.motion(p);
                }
                self.push("hamparend");
                let _ = ps;
                self.postures(target, Ctx::After);
            }
            Motion::Seq { parts, fused, .. } => {
                self.push(if *fused {
                    "hamfusionbegin"
                } else {
                    "hamseqbegin"
                });
                for p in parts {
                    self.motion(p);
                }
                self.push(if *fused { "hamfusionend" } else { "hamseqend" });
                self.postures(target, Ctx::After);
            }
            Motion::Split {
                dominant, other, ..
            } => {
                self.push("hamparbegin");
                let who = self.who;
                self.who = Who::Dominant;
                self.split_side(dominant);
                self.push("hamplus");
                self.who = Who::Other;
                self.split_side(other);
                self.who = who;
                self.push("hamparend");
                self.postures(target, Ctx::After);
            }
            Motion::Target {
                motion: m2,
                target: t2,
                manner: mm,
                span: s2,
            } => {
                let mut all = t2.clone();
                all.extend(target.iter().cloned());
                self.target(m2, &all, mm, *s2);
            }
            other => {
                self.motion(other);
                self.postures(target, Ctx::After);
            }
        }
    }

    /// The repetition symbols of a repeat (after its movement was written).
    fn repeat_tail(&mut self, m: &Motion) {
        if let Motion::Repeat {
            span,
            repetition,
            second,
            baseshift,
            manner,
            ..
        } = m
        {
            match repeat_sym(*repetition) {
                Some(s) => self.out.push(s),
                None => {
                    self.warn(*span, "the repetition tofroto has no HamNoSys symbol; written as hamrepeatreverse".into());
                    self.push("hamrepeatreverse");
                }
            }
            if let Some(r2) = second.and_then(repeat_sym) {
                self.out.push(r2);
            }
            if baseshift.is_some() {
                self.warn(
                    *span,
                    "the base shift of <rpt_motion> has no HamNoSys symbol; left out".into(),
                );
            }
            if manner.alternating {
                self.push("hamalternatingmotion");
            }
            self.manner(manner, *span, "rpt_motion", true);
        }
    }
}

/// Whether a part uses the other hand, as the lowering decides it (the other hand then
/// takes its place with the dominant one).
fn uses_other(m: &Manual) -> bool {
    fn scan(p: &Posture) -> bool {
        match p {
            Posture::SplitHand(..) | Posture::SplitLoc(..) | Posture::Loc(Loc::Hand(_)) => true,
            Posture::Constellation(c) => {
                c.dominant.is_some() || c.other.is_some() || c.at.is_some()
            }
            _ => false,
        }
    }
    fn any(m: &Motion) -> bool {
        match m {
            Motion::Split { .. } => true,
            Motion::Par { parts, .. } | Motion::Seq { parts, .. } => parts.iter().any(any),
            Motion::Repeat { motion, .. } => any(motion),
            Motion::Target { motion, target, .. } => target.iter().any(scan) || any(motion),
            Motion::Directed { target, .. } | Motion::Circular { target, .. } => {
                target.iter().any(scan)
            }
            _ => false,
        }
    }
    m.flags.both_hands || m.postures.iter().any(scan) || m.motions.iter().any(any)
}

fn thumb_name(t: ThumbPos) -> &'static str {
    match t {
        ThumbPos::Out => "hamthumboutmod",
        ThumbPos::Across => "hamthumbacrossmod",
        ThumbPos::Opposed => "hamthumbopenmod",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sigml::schema::parse_bend;
    use crate::sigml::write_gestural::bend_name;

    #[test]
    fn every_name_the_writer_makes_is_a_symbol() {
        for l in Location::ALL {
            assert!(
                SYMBOLS.by_name(&format!("ham{}", l.name())).is_some(),
                "{l}"
            );
            location_sym(l);
        }
        for p in HandPart::ALL {
            part_sym(p);
        }
        for b in BaseShape::ALL {
            base_sym(b);
        }
        for d in 1..=5 {
            digit_sym(d);
        }
        for m in [
            WristMotion::Swinging,
            WristMotion::Nodding,
            WristMotion::Twisting,
            WristMotion::StirCw,
            WristMotion::StirCcw,
        ] {
            wrist_sym(m);
        }
        for t in [ThumbPos::Out, ThumbPos::Across, ThumbPos::Opposed] {
            sym(thumb_name(t));
        }
        for (_, names) in BEND_SYMS {
            names.iter().for_each(|n| {
                sym(n);
            });
        }
        assert_eq!(EXT.0.len(), 18);
        assert_eq!(PALM.0.len(), 8);
        assert_eq!(MOVE.0.len(), 18);
        assert_eq!(CIRCLE.0.len(), 18);
        assert_eq!(CLOCK.0.len(), 8);
        assert_eq!(ARC.0.len(), 4);
        assert_eq!(ELLIPSE.0.len(), 4);
    }

    #[test]
    fn nearest_directions() {
        let d = |s: &str| Dir::parse(s).unwrap();
        assert_eq!(EXT.nearest(&d("ou")), ("hamextfingeruo", true));
        assert_eq!(EXT.nearest(&d("uuoo")), ("hamextfingeruo", true));
        assert!(!EXT.nearest(&d("uol")).1);
        assert_eq!(MOVE.nearest(&d("rd")), ("hammovedr", true));
        assert_eq!(ELLIPSE.nearest(&d("l")).0, "hamellipseh");
    }

    #[test]
    fn bends_read_back_as_written() {
        for b in [
            [0.0, 0.0, 0.0],
            [0.5, 0.5, 0.5],
            [1.0, 0.25, 0.0],
            [1.0, 0.3, 0.0],
            [0.3, 1.0, 1.0],
            [0.125, 0.5, 0.75],
        ] {
            let name = bend_name(Bend(b));
            assert_eq!(parse_bend(&name), Some(b), "{name}");
        }
        assert_eq!(bend_syms(Bend([0.5, 0.0, 0.0])), (BEND_SYMS[5].1, true));
        assert!(!bend_syms(Bend([0.25, 0.25, 0.25])).1);
    }

    #[test]
    fn a_simple_sign() {
        let mut e = Vec::new();
        let mut w = Vec::new();
        let toks = crate::sigml::hns::text_tokens(
            "hamsymmlr hamflathand hamextfingeru hampalml hamchest hamtouch hammoveo hamsmallmod hamrepeatfromstart",
            Span::new(0, 1, 1),
            &mut e,
        );
        let m = super::super::parse::parse_manual(
            &toks,
            Span::default(),
            Span::default(),
            &mut e,
            &mut w,
        )
        .unwrap();
        let g = GSign {
            span: Span::default(),
            gloss: None,
            speed: None,
            manual: Some(m),
            nonmanual: Vec::new(),
        };
        let mut warnings = Vec::new();
        let names = sign_tokens(&g, &mut warnings);
        assert!(warnings.is_empty(), "{warnings:?}");
        assert_eq!(
            ascii_names(&names),
            "hamsymmlr hamflathand hamextfingeru hampalml hamchest hamtouch hammoveo hamsmallmod hamrepeatfromstart"
        );
        assert_eq!(code_points(&names).chars().next(), Some('\u{E0E9}'));
    }
}
