//! The typed form of a gestural sign (`GSign`): what the gestural parser reads from the
//! XML tree, and (later) what the HamNoSys token parser produces, so both share one
//! lowering.  Values are HamNoSys notions, already checked; nothing here knows an avatar.

use crate::target::{BaseShape, Bend, CeeOpening, Proximity, ThumbPos, WristMotion};
use diag::Span;
use hanim::{BodySide, Digits, Face, HandPart, Location, Vec3};

/// A direction written with letters (`uo`), as a unit vector in the body frame (+x left,
/// +y up, +z out), with the letters kept for messages and conversion.
#[derive(Clone, Debug, PartialEq)]
pub struct Dir {
    pub letters: String,
    pub v: Vec3,
}

impl Dir {
    /// The vector of direction letters: x = #l − #r, y = #u − #d, z = #o − #i (normalised).
    pub fn parse(letters: &str) -> Option<Dir> {
        let mut v = Vec3::ZERO;
        for b in letters.bytes() {
            match b {
                b'l' => v.x += 1.0,
                b'r' => v.x -= 1.0,
                b'u' => v.y += 1.0,
                b'd' => v.y -= 1.0,
                b'o' => v.z += 1.0,
                b'i' => v.z -= 1.0,
                _ => return None,
            }
        }
        (v.length_squared() > 0.0).then(|| Dir {
            letters: letters.to_string(),
            v: v.normalize(),
        })
    }
}

/// Manner of a movement.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Manner {
    pub fast: bool,
    pub slow: bool,
    pub tense: bool,
    pub rest: bool,
    pub halt: bool,
    pub speed: Option<f32>,
    pub alternating: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Size {
    Small,
    Normal,
    Big,
}

/// Handshape fields of a `handconfig` (any may be absent: they change the current shape).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ShapeFields {
    pub base: Option<BaseShape>,
    pub thumb: Option<ThumbPos>,
    pub main_bend: Option<Bend>,
    pub bends: [Option<Bend>; 5],
    pub cee_opening: Option<CeeOpening>,
    pub special: Option<Digits>,
}

impl ShapeFields {
    pub fn is_empty(&self) -> bool {
        *self == ShapeFields::default()
    }
}

/// A `handconfig`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HandConfig {
    pub span: Span,
    pub shape: ShapeFields,
    /// The `second_*` fields: a handshape between this one and that.
    pub second: ShapeFields,
    pub exempt: Option<Digits>,
    pub opposed: Option<u8>,
    pub contact_pair: Option<(u8, u8, HandPart)>,
    pub successive: bool,
    pub thumb_enclosed: bool,
    pub extfidir: Option<Dir>,
    pub second_extfidir: Option<Dir>,
    pub palmor: Option<Dir>,
    pub second_palmor: Option<Dir>,
    /// The palm orientation is absolute (a body direction), not relative to the fingers.
    pub abs_palmor: bool,
}

/// A side next to a body location.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodySideSpec {
    At(BodySide),
    Beside(BodySide),
    Dorsal,
    Front,
}

/// A location on the body or an arm (`location_bodyarm`).
#[derive(Clone, Debug, PartialEq)]
pub struct BodyLoc {
    pub span: Span,
    /// `None`: neutral space.
    pub location: Option<Location>,
    pub side: Option<BodySideSpec>,
    pub second: Option<(Option<Location>, Option<BodySideSpec>)>,
    pub contact: Option<Proximity>,
    /// The part of the hand that goes there.
    pub effector: Option<HandLoc>,
}

/// A part of a hand or arm (`location_hand`).
#[derive(Clone, Debug, PartialEq)]
pub struct HandLoc {
    pub span: Span,
    pub spot: HandOrArm,
    pub digits: Digits,
    pub face: Option<Face>,
    pub second: Option<(HandOrArm, Digits, Option<Face>)>,
    pub contact: Option<Proximity>,
    /// The part of the moving hand that goes to this spot of the other hand.
    pub effector: Option<Box<HandLoc>>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HandOrArm {
    Hand(HandPart),
    Arm(Location),
}

/// A location posture: on the body or on the other hand.
#[derive(Clone, Debug, PartialEq)]
pub enum Loc {
    Body(BodyLoc),
    Hand(HandLoc),
}

/// A `handconstellation`.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstellationSpec {
    pub span: Span,
    pub contact: Option<Proximity>,
    pub dominant: Option<HandLoc>,
    pub other: Option<HandLoc>,
    pub at: Option<BodyLoc>,
}

/// A posture element.
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)] // short-lived parse values; boxing buys nothing
pub enum Posture {
    Hand(HandConfig),
    SplitHand(HandConfig, HandConfig),
    Loc(Loc),
    SplitLoc(Loc, Loc),
    Constellation(ConstellationSpec),
}

impl Posture {
    pub fn span(&self) -> Span {
        match self {
            Posture::Hand(h) | Posture::SplitHand(h, _) => h.span,
            Posture::Loc(l) | Posture::SplitLoc(l, _) => l.span(),
            Posture::Constellation(c) => c.span,
        }
    }
}

impl Loc {
    pub fn span(&self) -> Span {
        match self {
            Loc::Body(b) => b.span,
            Loc::Hand(h) => h.span,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Repetition {
    FromStart,
    FromStartSeveral,
    Continue,
    ContinueSeveral,
    Reverse,
    ToFroTo,
}

/// A movement.
#[derive(Clone, Debug, PartialEq)]
pub enum Motion {
    Directed {
        span: Span,
        direction: Dir,
        second: Option<Dir>,
        size: Size,
        curve: Option<(Dir, Size)>,
        wave: Option<(bool, Size)>,
        manner: Manner,
        target: Vec<Posture>,
    },
    Circular {
        span: Span,
        axis: Dir,
        second: Option<Dir>,
        size: Size,
        start: Option<Dir>,
        end: Option<Dir>,
        extra_turns: u32,
        ellipse: Option<(Dir, Size)>,
        manner: Manner,
        target: Vec<Posture>,
    },
    Wrist {
        span: Span,
        motion: WristMotion,
        size: Size,
        manner: Manner,
    },
    FingerPlay {
        span: Span,
        digits: Option<Digits>,
        size: Size,
        manner: Manner,
    },
    NoMotion {
        span: Span,
    },
    ChangePosture {
        span: Span,
        manner: Manner,
    },
    Par {
        span: Span,
        parts: Vec<Motion>,
        manner: Manner,
    },
    Seq {
        span: Span,
        parts: Vec<Motion>,
        fused: bool,
        manner: Manner,
    },
    Split {
        span: Span,
        dominant: Box<Motion>,
        other: Box<Motion>,
        manner: Manner,
    },
    Repeat {
        span: Span,
        motion: Box<Motion>,
        repetition: Repetition,
        second: Option<Repetition>,
        baseshift: Option<(Dir, Size)>,
        manner: Manner,
    },
    Target {
        span: Span,
        motion: Box<Motion>,
        target: Vec<Posture>,
        manner: Manner,
    },
}

impl Motion {
    pub fn span(&self) -> Span {
        match self {
            Motion::Directed { span, .. }
            | Motion::Circular { span, .. }
            | Motion::Wrist { span, .. }
            | Motion::FingerPlay { span, .. }
            | Motion::NoMotion { span }
            | Motion::ChangePosture { span, .. }
            | Motion::Par { span, .. }
            | Motion::Seq { span, .. }
            | Motion::Split { span, .. }
            | Motion::Repeat { span, .. }
            | Motion::Target { span, .. } => *span,
        }
    }
}

/// Flags of a `sign_manual`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Flags {
    pub both_hands: bool,
    pub lr_symm: bool,
    pub ud_symm: bool,
    pub oi_symm: bool,
    pub outofphase: bool,
    pub nondominant: bool,
    pub holdover: bool,
}

/// A `sign_manual`: postures then movements, or a sequence of nested parts.
#[derive(Clone, Debug, PartialEq)]
pub struct Manual {
    pub span: Span,
    pub flags: Flags,
    pub parts: Vec<Manual>,
    pub postures: Vec<Posture>,
    pub motions: Vec<Motion>,
}

/// One non-manual item on a tier.
#[derive(Clone, Debug, PartialEq)]
pub struct NonManualItem {
    pub span: Span,
    /// The element name (`head_movement`, `eye_brows`, `mouth_picture`, …).
    pub kind: &'static str,
    /// The HamNoSys code (`NO`, `RB`) or the mouth picture.
    pub code: String,
    pub amount: Option<f32>,
    pub speed: Option<f32>,
}

/// A tier: items one after another; each step a group of items together (`*_par`).
#[derive(Clone, Debug, PartialEq)]
pub struct Tier {
    pub span: Span,
    pub name: &'static str,
    pub steps: Vec<Vec<NonManualItem>>,
}

/// A sign.
#[derive(Clone, Debug, PartialEq)]
pub struct GSign {
    pub span: Span,
    pub gloss: Option<String>,
    pub speed: Option<f32>,
    pub manual: Option<Manual>,
    pub nonmanual: Vec<Tier>,
}
