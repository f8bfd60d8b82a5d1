//! Writing typed signs ([`GSign`]) as gestural SiGML: the inverse of the gestural reader
//! ([`super::read_gsigns`]), attribute for attribute, so that reading the text back gives
//! the same sign (spans aside).  Text values (glosses, mouth pictures) are XML-escaped.

use super::gsign::*;
use crate::target::{Bend, CeeOpening, Proximity, WristMotion};
use hanim::{BodySide, Digits, Face, HandPart};
use std::fmt::Write;

/// A whole `<sigml>` document holding the signs, one after another.
pub fn document(signs: &[GSign]) -> String {
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<sigml>\n");
    for g in signs {
        sign(g, 1, &mut out);
    }
    out.push_str("</sigml>\n");
    out
}

/// One `<hamgestural_sign>` element, indented by `level` steps of two spaces.
pub fn sign(g: &GSign, level: usize, out: &mut String) {
    let mut w = W { out, level };
    let mut a = Attrs::default();
    if let Some(gl) = &g.gloss {
        a.text("gloss", gl);
    }
    if let Some(s) = g.speed {
        a.num("speed", s);
    }
    w.open("hamgestural_sign", &a);
    w.open("sign_nonmanual", &Attrs::default());
    for t in &g.nonmanual {
        tier(t, &mut w);
    }
    w.close("sign_nonmanual");
    if let Some(m) = &g.manual {
        manual(m, &mut w);
    }
    w.close("hamgestural_sign");
}

/// Escapes a text for an XML attribute value in double quotes.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            '\n' => o.push_str("&#10;"),
            '\r' => o.push_str("&#13;"),
            '\t' => o.push_str("&#9;"),
            c => o.push(c),
        }
    }
    o
}

/// Attributes of an element, in writing order.
#[derive(Default)]
pub(crate) struct Attrs(Vec<(&'static str, String)>);

impl Attrs {
    pub(crate) fn text(&mut self, name: &'static str, v: &str) {
        self.0.push((name, v.to_string()));
    }
    fn flag(&mut self, name: &'static str, on: bool) {
        if on {
            self.0.push((name, "true".into()));
        }
    }
    pub(crate) fn num(&mut self, name: &'static str, v: f32) {
        // The shortest decimal that reads back as the same f32.
        self.0.push((name, format!("{v}")));
    }
    fn size(&mut self, name: &'static str, s: Size) {
        match s {
            Size::Small => self.text(name, "small"),
            Size::Big => self.text(name, "big"),
            Size::Normal => {}
        }
    }
    fn dir(&mut self, name: &'static str, d: &Option<Dir>) {
        if let Some(d) = d {
            self.text(name, &d.letters);
        }
    }
    fn manner(&mut self, m: &Manner) {
        self.flag("fast", m.fast);
        self.flag("slow", m.slow);
        self.flag("tense", m.tense);
        self.flag("rest", m.rest);
        self.flag("halt", m.halt);
        if let Some(s) = m.speed {
            self.num("speed", s);
        }
        self.flag("alternating", m.alternating);
    }
    pub(crate) fn render(&self, out: &mut String) {
        for (n, v) in &self.0 {
            let _ = write!(out, " {n}=\"{}\"", escape(v));
        }
    }
}

/// An indenting element writer.
struct W<'a> {
    out: &'a mut String,
    level: usize,
}

impl W<'_> {
    fn indent(&mut self) {
        for _ in 0..self.level {
            self.out.push_str("  ");
        }
    }
    fn open(&mut self, name: &str, a: &Attrs) {
        self.indent();
        let _ = write!(self.out, "<{name}");
        a.render(self.out);
        self.out.push_str(">\n");
        self.level += 1;
    }
    fn close(&mut self, name: &str) {
        self.level -= 1;
        self.indent();
        let _ = writeln!(self.out, "</{name}>");
    }
    fn empty(&mut self, name: &str, a: &Attrs) {
        self.indent();
        let _ = write!(self.out, "<{name}");
        a.render(self.out);
        self.out.push_str("/>\n");
    }
}

fn par_name(tier: &str) -> Option<&'static str> {
    Some(match tier {
        "mouthing_tier" => "mouthing_par",
        "facialexpr_tier" => "facial_expr_par",
        "eyegaze_tier" => "eyegaze_par",
        "head_tier" => "head_par",
        "shoulder_tier" => "shoulder_par",
        "body_tier" => "body_par",
        _ => return None,
    })
}

fn item(i: &NonManualItem, w: &mut W<'_>) {
    let mut a = Attrs::default();
    let attr = if i.kind == "mouth_picture" {
        "picture"
    } else {
        "movement"
    };
    a.text(attr, &i.code);
    if let Some(x) = i.amount {
        a.num("amount", x);
    }
    if let Some(x) = i.speed {
        a.num("speed", x);
    }
    w.empty(i.kind, &a);
}

fn tier(t: &Tier, w: &mut W<'_>) {
    w.open(t.name, &Attrs::default());
    for step in &t.steps {
        match (step.len(), par_name(t.name)) {
            (1, _) | (_, None) => step.iter().for_each(|i| item(i, w)),
            (_, Some(p)) if step.is_empty() => w.empty(p, &Attrs::default()),
            (_, Some(p)) => {
                w.open(p, &Attrs::default());
                step.iter().for_each(|i| item(i, w));
                w.close(p);
            }
        }
    }
    w.close(t.name);
}

fn manual(m: &Manual, w: &mut W<'_>) {
    let f = &m.flags;
    let mut a = Attrs::default();
    a.flag("both_hands", f.both_hands);
    a.flag("lr_symm", f.lr_symm);
    a.flag("ud_symm", f.ud_symm);
    a.flag("oi_symm", f.oi_symm);
    a.flag("outofphase", f.outofphase);
    a.flag("nondominant", f.nondominant);
    a.flag("holdover", f.holdover);
    w.open("sign_manual", &a);
    for p in &m.parts {
        manual(p, w);
    }
    for p in &m.postures {
        posture(p, w);
    }
    for mo in &m.motions {
        motion(mo, w);
    }
    w.close("sign_manual");
}

/// The SiGML name of a finger bend: a named one, or quarters (`410`) or decimals.
pub fn bend_name(b: Bend) -> String {
    const NAMED: [(&str, [f32; 3]); 7] = [
        ("straight", [0.0, 0.0, 0.0]),
        ("halfbent", [0.5, 0.0, 0.0]),
        ("bent", [1.0, 0.0, 0.0]),
        ("round", [0.5, 0.5, 0.5]),
        ("hooked", [0.0, 1.0, 1.0]),
        ("dblbent", [1.0, 1.0, 0.0]),
        ("dblhooked", [1.0, 1.0, 1.0]),
    ];
    if let Some((n, _)) = NAMED.iter().find(|(_, v)| *v == b.0) {
        return n.to_string();
    }
    let quarters =
        b.0.iter()
            .all(|x| (0.0..=1.0).contains(x) && (x * 4.0).fract() == 0.0);
    if quarters {
        b.0.iter()
            .map(|x| ((x * 4.0) as u8 + b'0') as char)
            .collect()
    } else {
        // Decimals run together, each with its point (`1.00.30.0`: a whole number
        // without one would run into the next).
        b.0.iter().map(|x| format!("{x:?}")).collect()
    }
}

fn shape_fields(f: &ShapeFields, prefix: &'static str, a: &mut Attrs) {
    // Attribute names with the prefix, as static strings.
    let n = |base: &'static str| -> &'static str {
        if prefix.is_empty() {
            base
        } else {
            match base {
                "handshape" => "second_handshape",
                "thumbpos" => "second_thumbpos",
                "mainbend" => "second_mainbend",
                "bend1" => "second_bend1",
                "bend2" => "second_bend2",
                "bend3" => "second_bend3",
                "bend4" => "second_bend4",
                "bend5" => "second_bend5",
                "ceeopening" => "second_ceeopening",
                _ => "second_specialfingers",
            }
        }
    };
    if let Some(b) = f.base {
        a.text(n("handshape"), b.name());
    }
    if let Some(t) = f.thumb {
        a.text(n("thumbpos"), t.name());
    }
    if let Some(b) = f.main_bend {
        a.text(n("mainbend"), &bend_name(b));
    }
    const BENDS: [&str; 5] = ["bend1", "bend2", "bend3", "bend4", "bend5"];
    for (i, b) in f.bends.iter().enumerate() {
        if let Some(b) = b {
            a.text(n(BENDS[i]), &bend_name(*b));
        }
    }
    if let Some(c) = f.cee_opening {
        a.text(
            n("ceeopening"),
            match c {
                CeeOpening::Tight => "tight",
                CeeOpening::Slack => "slack",
            },
        );
    }
    if let Some(s) = f.special {
        if !s.is_empty() {
            a.text(n("specialfingers"), &s.to_string());
        }
    }
}

fn digits_attr(a: &mut Attrs, name: &'static str, d: Digits) {
    if !d.is_empty() {
        a.text(name, &d.to_string());
    }
}

fn handconfig(h: &HandConfig, w: &mut W<'_>) {
    let mut a = Attrs::default();
    shape_fields(&h.shape, "", &mut a);
    shape_fields(&h.second, "second_", &mut a);
    if let Some(e) = h.exempt {
        digits_attr(&mut a, "exempteddigits", e);
    }
    if let Some(o) = h.opposed {
        if (1..=5).contains(&o) {
            a.text("opposedfinger", &o.to_string());
        }
    }
    if let Some((x, y, part)) = h.contact_pair {
        a.text("contactpair", &format!("{x}{y}"));
        if part != HandPart::Tip {
            a.text("contactkind", part.name());
        }
    }
    if h.successive {
        a.text("successivefingers", "towards_pinky");
    }
    a.flag("thumbenclosed", h.thumb_enclosed);
    a.dir("extfidir", &h.extfidir);
    a.dir("second_extfidir", &h.second_extfidir);
    a.dir("palmor", &h.palmor);
    a.dir("second_palmor", &h.second_palmor);
    a.flag("abs_palmor", h.abs_palmor);
    w.empty("handconfig", &a);
}

fn contact(a: &mut Attrs, c: Option<Proximity>) {
    let v = match c {
        Some(Proximity::Touch) => "touch",
        Some(Proximity::Close) => "close",
        Some(Proximity::ArmExtended) => "armextended",
        _ => return,
    };
    a.text("contact", v);
}

fn body_side(s: BodySideSpec) -> &'static str {
    match s {
        BodySideSpec::At(BodySide::Right) => "right_at",
        BodySideSpec::At(BodySide::Left) => "left_at",
        BodySideSpec::Beside(BodySide::Right) => "right_beside",
        BodySideSpec::Beside(BodySide::Left) => "left_beside",
        BodySideSpec::Dorsal => "dorsal",
        BodySideSpec::Front => "front",
    }
}

fn hand_face(f: Face) -> &'static str {
    match f {
        Face::Palmar => "palmar",
        Face::Dorsal => "dorsal",
        Face::Right => "right_beside",
        Face::Left => "left_beside",
    }
}

fn spot_name(s: HandOrArm) -> &'static str {
    match s {
        HandOrArm::Hand(p) => p.name(),
        HandOrArm::Arm(l) => l.name(),
    }
}

fn body_loc(b: &BodyLoc, w: &mut W<'_>) {
    let mut a = Attrs::default();
    a.text("location", b.location.map_or("neutral", |l| l.name()));
    if let Some(s) = b.side {
        a.text("side", body_side(s));
    }
    if let Some((l2, s2)) = &b.second {
        a.text("second_location", l2.map_or("neutral", |l| l.name()));
        if let Some(s2) = s2 {
            a.text("second_side", body_side(*s2));
        }
    }
    contact(&mut a, b.contact);
    match &b.effector {
        None => w.empty("location_bodyarm", &a),
        Some(e) => {
            w.open("location_bodyarm", &a);
            hand_loc(e, w);
            w.close("location_bodyarm");
        }
    }
}

fn hand_loc(h: &HandLoc, w: &mut W<'_>) {
    let mut a = Attrs::default();
    a.text("location", spot_name(h.spot));
    digits_attr(&mut a, "digits", h.digits);
    if let Some(f) = h.face {
        a.text("side", hand_face(f));
    }
    if let Some((s2, d2, f2)) = &h.second {
        a.text("second_location", spot_name(*s2));
        digits_attr(&mut a, "second_digits", *d2);
        if let Some(f2) = f2 {
            a.text("second_side", hand_face(*f2));
        }
    }
    contact(&mut a, h.contact);
    match &h.effector {
        None => w.empty("location_hand", &a),
        Some(e) => {
            w.open("location_hand", &a);
            hand_loc(e, w);
            w.close("location_hand");
        }
    }
}

fn loc(l: &Loc, w: &mut W<'_>) {
    match l {
        Loc::Body(b) => body_loc(b, w),
        Loc::Hand(h) => hand_loc(h, w),
    }
}

fn posture(p: &Posture, w: &mut W<'_>) {
    match p {
        Posture::Hand(h) => handconfig(h, w),
        Posture::SplitHand(x, y) => {
            w.open("split_handconfig", &Attrs::default());
            handconfig(x, w);
            handconfig(y, w);
            w.close("split_handconfig");
        }
        Posture::Loc(l) => loc(l, w),
        Posture::SplitLoc(x, y) => {
            w.open("split_location", &Attrs::default());
            loc(x, w);
            loc(y, w);
            w.close("split_location");
        }
        Posture::Constellation(c) => {
            let mut a = Attrs::default();
            contact(&mut a, c.contact);
            if c.dominant.is_none() && c.other.is_none() && c.at.is_none() {
                w.empty("handconstellation", &a);
                return;
            }
            w.open("handconstellation", &a);
            if let (Some(d), Some(o)) = (&c.dominant, &c.other) {
                hand_loc(d, w);
                hand_loc(o, w);
            }
            if let Some(b) = &c.at {
                body_loc(b, w);
            }
            w.close("handconstellation");
        }
    }
}

fn repetition(r: Repetition) -> &'static str {
    match r {
        Repetition::FromStart => "fromstart",
        Repetition::FromStartSeveral => "fromstart_several",
        Repetition::Continue => "continue",
        Repetition::ContinueSeveral => "continue_several",
        Repetition::Reverse => "reverse",
        Repetition::ToFroTo => "tofroto",
    }
}

fn ellipse_name(d: &Dir) -> &str {
    match d.letters.as_str() {
        "l" => "h",
        "u" => "v",
        other => other,
    }
}

/// Whether a movement element holds this target itself (`location_bodyarm`,
/// `location_hand`, `handconstellation`).
fn motion_target(p: &Posture) -> bool {
    matches!(p, Posture::Loc(_) | Posture::Constellation(_))
}

/// An element with its attributes and, when there are any, its children.
fn element(name: &str, a: &Attrs, w: &mut W<'_>, children: &mut dyn FnMut(&mut W<'_>)) {
    let mark = w.out.len();
    w.open(name, a);
    let inner = w.out.len();
    children(w);
    if w.out.len() == inner {
        // No children: the empty-element form.
        w.out.truncate(mark);
        w.level -= 1;
        w.empty(name, a);
    } else {
        w.close(name);
    }
}

fn motion(m: &Motion, w: &mut W<'_>) {
    match m {
        Motion::Directed {
            direction,
            second,
            size,
            curve,
            wave,
            manner,
            target,
            ..
        } => {
            let mut a = Attrs::default();
            a.text("direction", &direction.letters);
            a.dir("second_direction", second);
            a.size("size", *size);
            if let Some((c, s)) = curve {
                a.text("curve", &c.letters);
                a.size("curve_size", *s);
            }
            if let Some((zig, s)) = wave {
                a.text("zigzag_style", if *zig { "zigzag" } else { "wavy" });
                a.size("zigzag_size", *s);
            }
            a.manner(manner);
            if target.iter().all(motion_target) {
                element("directedmotion", &a, w, &mut |w| {
                    target.iter().for_each(|p| posture(p, w))
                });
            } else {
                // Targets a movement element does not hold (a split location): the same
                // movement to them, as a `tgt_motion`.
                w.open("tgt_motion", &Attrs::default());
                w.empty("directedmotion", &a);
                target.iter().for_each(|p| posture(p, w));
                w.close("tgt_motion");
            }
        }
        Motion::Circular {
            axis,
            second,
            size,
            start,
            end,
            extra_turns,
            ellipse,
            manner,
            target,
            ..
        } => {
            let mut a = Attrs::default();
            a.text("axis", &axis.letters);
            a.dir("second_axis", second);
            a.size("size", *size);
            a.dir("start", start);
            a.dir("end", end);
            a.flag("clockplus", *extra_turns >= 1);
            a.flag("second_clockplus", *extra_turns >= 2);
            if let Some((d, s)) = ellipse {
                a.text("ellipse_direction", ellipse_name(d));
                a.size("ellipse_size", *s);
            }
            a.manner(manner);
            element("circularmotion", &a, w, &mut |w| {
                target.iter().for_each(|p| posture(p, w))
            });
        }
        Motion::Wrist {
            motion,
            size,
            manner,
            ..
        } => {
            let mut a = Attrs::default();
            a.text(
                "motion",
                match motion {
                    WristMotion::Swinging => "swinging",
                    WristMotion::Nodding => "nodding",
                    WristMotion::Twisting => "twisting",
                    WristMotion::StirCw => "stircw",
                    WristMotion::StirCcw => "stirccw",
                },
            );
            a.size("size", *size);
            a.manner(manner);
            w.empty("wristmotion", &a);
        }
        Motion::FingerPlay {
            digits,
            size,
            manner,
            ..
        } => {
            let mut a = Attrs::default();
            if let Some(d) = digits {
                digits_attr(&mut a, "digits", *d);
            }
            a.size("size", *size);
            a.manner(manner);
            w.empty("fingerplay", &a);
        }
        Motion::NoMotion { .. } => w.empty("nomotion", &Attrs::default()),
        Motion::ChangePosture { manner, .. } => {
            let mut a = Attrs::default();
            a.manner(manner);
            w.empty("changeposture", &a);
        }
        Motion::Par { parts, manner, .. } => {
            let mut a = Attrs::default();
            a.manner(manner);
            w.open("par_motion", &a);
            parts.iter().for_each(|p| motion(p, w));
            w.close("par_motion");
        }
        Motion::Seq {
            parts,
            fused,
            manner,
            ..
        } => {
            let mut a = Attrs::default();
            a.flag("fused", *fused);
            a.manner(manner);
            w.open("seq_motion", &a);
            parts.iter().for_each(|p| motion(p, w));
            w.close("seq_motion");
        }
        Motion::Split {
            dominant,
            other,
            manner,
            ..
        } => {
            let mut a = Attrs::default();
            a.manner(manner);
            w.open("split_motion", &a);
            motion(dominant, w);
            motion(other, w);
            w.close("split_motion");
        }
        Motion::Repeat {
            motion: inner,
            repetition: r,
            second,
            baseshift,
            manner,
            ..
        } => {
            let mut a = Attrs::default();
            a.text("repetition", repetition(*r));
            if let Some(r2) = second {
                a.text("second_repetition", repetition(*r2));
            }
            if let Some((d, s)) = baseshift {
                a.text("repetition_baseshift", &d.letters);
                a.size("baseshift_size", *s);
            }
            a.manner(manner);
            w.open("rpt_motion", &a);
            motion(inner, w);
            w.close("rpt_motion");
        }
        Motion::Target {
            motion: inner,
            target,
            manner,
            ..
        } => {
            let mut a = Attrs::default();
            a.manner(manner);
            w.open("tgt_motion", &a);
            motion(inner, w);
            target.iter().for_each(|p| posture(p, w));
            w.close("tgt_motion");
        }
    }
}
