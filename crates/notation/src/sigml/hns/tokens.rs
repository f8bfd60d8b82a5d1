//! The HamNoSys 4 symbols: their SiGML token names, their code points in the HamNoSys
//! font (Unicode Private Use Area) and what each one is to the parser.
//!
//! The names and code points are data (`crates/notation/data/hamnosys4.tsv`, checked
//! against the reference tables by `tests/hamnosys_table.rs`); what a symbol *is* (a
//! handshape, a direction, a site, a bracket …) follows from its name, by the rules of
//! [`classify`].

use crate::sigml::gsign::Repetition;
use crate::target::{BaseShape, ThumbPos, WristMotion};
use hanim::{HandPart, Location};
use std::collections::HashMap;
use std::sync::LazyLock;

/// The table, as shipped.
pub const TABLE: &str = include_str!("../../../data/hamnosys4.tsv");

/// A named finger bend (the handshape modifiers).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BendMod {
    Straight,
    Bent,
    Hooked,
    DoubleBent,
    DoubleHooked,
}

/// What a symbol is to the grammar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    Shape(BaseShape),
    Thumb(ThumbPos),
    Bend(BendMod),
    /// Extended-finger direction (letters `u d l r o i`).
    ExtFinger(&'static str),
    Palm(&'static str),
    /// A body site (`None`: neutral space).
    Body(Option<Location>),
    /// A site on the hand or arm of a hand.
    HandSite(HandSiteKind),
    /// A digit, 1 (thumb) to 5 (little finger).
    Digit(u8),
    LrBeside,
    LrAt,
    Behind,
    CorefTag,
    CorefRef,
    Move(&'static str),
    Circle(&'static str),
    /// A clock position of a circle's start or end (`u ul l …`), or a full extra turn.
    Clock(&'static str),
    ClockFull,
    Arc(&'static str),
    Wavy,
    Zigzag,
    /// Ellipse: `h`, `v`, `ur`, `ul`.
    Ellipse(&'static str),
    Increasing,
    Decreasing,
    Wrist(WristMotion),
    FingerPlay,
    Replace,
    NoMotion,
    MoveCross,
    MoveX,
    Small,
    Large,
    Fast,
    Slow,
    Tense,
    Rest,
    Halt,
    Close,
    Touch,
    Interlock,
    Cross,
    ArmExtended,
    Brushing,
    Repeat(Repetition),
    Alternating,
    SeqBegin,
    SeqEnd,
    ParBegin,
    ParEnd,
    FusionBegin,
    FusionEnd,
    Between,
    Plus,
    SymmPar,
    SymmLr,
    NonDominant,
    NonIpsi,
    Etc,
    OriRelative,
    Mime,
    Version,
    AltBegin,
    MetaAlt,
    AltEnd,
    /// Space, `!`, `,`, `.`, `?`: text punctuation between signs.
    Punct,
}

/// A site on a hand (or on the arm of a hand).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HandSiteKind {
    Part(HandPart),
    /// `hamfingerside`: the side of a finger.
    FingerSide,
    Arm(Location),
}

/// One symbol of the table.
#[derive(Debug)]
pub struct Symbol {
    pub name: &'static str,
    pub code: char,
    pub kind: Kind,
}

/// The symbols, with lookups by name (aliases included) and by code point.
pub struct Table {
    pub symbols: Vec<Symbol>,
    by_name: HashMap<&'static str, u16>,
    by_code: HashMap<char, u16>,
}

impl Table {
    pub fn by_name(&self, name: &str) -> Option<u16> {
        self.by_name.get(name).copied()
    }
    pub fn by_code(&self, c: char) -> Option<u16> {
        self.by_code.get(&c).copied()
    }
    pub fn get(&self, id: u16) -> &Symbol {
        &self.symbols[id as usize]
    }
    /// The symbol of a kind (the first in the table), for writing.
    pub fn of_kind(&self, kind: Kind) -> Option<u16> {
        self.symbols
            .iter()
            .position(|s| s.kind == kind)
            .map(|i| i as u16)
    }
    /// The names, for "did you mean" help.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.by_name.keys().copied()
    }
}

/// The table, read once.
pub static SYMBOLS: LazyLock<Table> = LazyLock::new(|| {
    let mut symbols = Vec::new();
    let mut by_name = HashMap::new();
    let mut by_code = HashMap::new();
    for line in TABLE.lines() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let mut f = line.split('\t');
        let (Some(name), Some(code)) = (f.next(), f.next()) else {
            panic!("hamnosys4.tsv: malformed line {line:?}");
        };
        let code = u32::from_str_radix(code, 16)
            .ok()
            .and_then(char::from_u32)
            .unwrap_or_else(|| panic!("hamnosys4.tsv: bad code point in {line:?}"));
        let kind = classify(name).unwrap_or_else(|| panic!("hamnosys4.tsv: {name} unclassified"));
        let id = symbols.len() as u16;
        symbols.push(Symbol { name, code, kind });
        by_name.insert(name, id);
        by_code.insert(code, id);
        for alias in f.next().unwrap_or("").split_whitespace() {
            by_name.insert(alias, id);
        }
    }
    Table {
        symbols,
        by_name,
        by_code,
    }
});

fn dir(s: &'static str) -> Option<&'static str> {
    (!s.is_empty() && s.bytes().all(|b| b"udlroi".contains(&b))).then_some(s)
}

/// What a symbol is, from its name.
pub fn classify(name: &'static str) -> Option<Kind> {
    use Kind::*;
    let n = name.strip_prefix("ham")?;
    if let Some(d) = n.strip_prefix("extfinger") {
        return dir(d).map(ExtFinger);
    }
    if let Some(d) = n.strip_prefix("palm").filter(|d| !d.is_empty()) {
        return dir(d).map(Palm);
    }
    if let Some(d) = n.strip_prefix("move").filter(|d| dir(d).is_some()) {
        return Some(Move(d));
    }
    if let Some(d) = n.strip_prefix("circle") {
        return dir(d).map(Circle);
    }
    if let Some(d) = n.strip_prefix("clock") {
        return Some(if d == "full" {
            ClockFull
        } else {
            Clock(dir(d)?)
        });
    }
    if let Some(d) = n.strip_prefix("arc") {
        return dir(d).map(Arc);
    }
    if let Some(d) = n.strip_prefix("ellipse") {
        return matches!(d, "h" | "v" | "ur" | "ul").then_some(Ellipse(d));
    }
    let base = |b: BaseShape| Some(Shape(b));
    let site = |l: Location| Some(Body(Some(l)));
    let part = |p: HandPart| Some(HandSite(HandSiteKind::Part(p)));
    let arm = |l: Location| Some(HandSite(HandSiteKind::Arm(l)));
    match n {
        "fist" => base(BaseShape::Fist),
        "flathand" => base(BaseShape::Flat),
        "finger2" => base(BaseShape::Finger2),
        "finger23" => base(BaseShape::Finger23),
        "finger23spread" => base(BaseShape::Finger23Spread),
        "finger2345" => base(BaseShape::Finger2345),
        "pinch12" => base(BaseShape::Pinch12),
        "pinchall" => base(BaseShape::PinchAll),
        "pinch12open" => base(BaseShape::Pinch12Open),
        "cee12" => base(BaseShape::Cee12),
        "ceeall" => base(BaseShape::CeeAll),
        "ceeopen" => base(BaseShape::Cee12Open),
        "thumboutmod" => Some(Thumb(ThumbPos::Out)),
        "thumbacrossmod" => Some(Thumb(ThumbPos::Across)),
        "thumbopenmod" => Some(Thumb(ThumbPos::Opposed)),
        "fingerstraightmod" => Some(Bend(BendMod::Straight)),
        "fingerbendmod" => Some(Bend(BendMod::Bent)),
        "fingerhookmod" => Some(Bend(BendMod::Hooked)),
        "doublebent" => Some(Bend(BendMod::DoubleBent)),
        "doublehooked" => Some(Bend(BendMod::DoubleHooked)),
        "head" => site(Location::Head),
        "headtop" => site(Location::HeadTop),
        "forehead" => site(Location::Forehead),
        "eyebrows" => site(Location::Eyebrows),
        "eyes" => site(Location::Eyes),
        "nose" => site(Location::Nose),
        "nostrils" => site(Location::Nostrils),
        "ear" => site(Location::Ear),
        "earlobe" => site(Location::Earlobe),
        "cheek" => site(Location::Cheek),
        "lips" => site(Location::Lips),
        "tongue" => site(Location::Tongue),
        "teeth" => site(Location::Teeth),
        "chin" => site(Location::Chin),
        "underchin" => site(Location::UnderChin),
        "neck" => site(Location::Neck),
        "shouldertop" => site(Location::ShoulderTop),
        "shoulders" => site(Location::Shoulders),
        "chest" => site(Location::Chest),
        "stomach" => site(Location::Stomach),
        "belowstomach" => site(Location::BelowStomach),
        "neutralspace" => Some(Body(None)),
        "upperarm" => arm(Location::UpperArm),
        "elbow" => arm(Location::Elbow),
        "elbowinside" => arm(Location::ElbowInside),
        "lowerarm" => arm(Location::LowerArm),
        "wristback" => part(HandPart::WristBack),
        "wristpulse" => part(HandPart::WristPulse),
        "thumbball" => part(HandPart::ThumbBall),
        "palm" => part(HandPart::Palm),
        "handback" => part(HandPart::HandBack),
        "thumbside" => part(HandPart::ThumbSide),
        "pinkyside" => part(HandPart::PinkySide),
        "fingertip" => part(HandPart::Tip),
        "fingernail" => part(HandPart::Nail),
        "fingerpad" => part(HandPart::Pad),
        "fingermidjoint" => part(HandPart::MidJoint),
        "fingerbase" => part(HandPart::Base),
        "fingerside" => Some(HandSite(HandSiteKind::FingerSide)),
        // The wrist-to-… sites: the wrist seen from that side.
        "wristtopulse" => part(HandPart::WristPulse),
        "wristtoback" => part(HandPart::WristBack),
        "wristtothumb" => part(HandPart::ThumbSide),
        "wristtopinky" => part(HandPart::PinkySide),
        "thumb" => Some(Digit(1)),
        "indexfinger" => Some(Digit(2)),
        "middlefinger" => Some(Digit(3)),
        "ringfinger" => Some(Digit(4)),
        "pinky" => Some(Digit(5)),
        "lrbeside" => Some(LrBeside),
        "lrat" => Some(LrAt),
        "behind" => Some(Behind),
        "coreftag" => Some(CorefTag),
        "corefref" => Some(CorefRef),
        "wavy" => Some(Wavy),
        "zigzag" => Some(Zigzag),
        "increasing" => Some(Increasing),
        "decreasing" => Some(Decreasing),
        "nodding" => Some(Wrist(WristMotion::Nodding)),
        "swinging" => Some(Wrist(WristMotion::Swinging)),
        "twisting" => Some(Wrist(WristMotion::Twisting)),
        "stircw" => Some(Wrist(WristMotion::StirCw)),
        "stirccw" => Some(Wrist(WristMotion::StirCcw)),
        "fingerplay" => Some(FingerPlay),
        "replace" => Some(Replace),
        "nomotion" => Some(NoMotion),
        "movecross" => Some(MoveCross),
        "moveX" => Some(MoveX),
        "smallmod" => Some(Small),
        "largemod" => Some(Large),
        "fast" => Some(Fast),
        "slow" => Some(Slow),
        "tense" => Some(Tense),
        "rest" => Some(Rest),
        "halt" => Some(Halt),
        "close" => Some(Close),
        "touch" => Some(Touch),
        "interlock" => Some(Interlock),
        "cross" => Some(Cross),
        "armextended" => Some(ArmExtended),
        "brushing" => Some(Brushing),
        "repeatfromstart" => Some(Repeat(Repetition::FromStart)),
        "repeatfromstartseveral" => Some(Repeat(Repetition::FromStartSeveral)),
        "repeatcontinue" => Some(Repeat(Repetition::Continue)),
        "repeatcontinueseveral" => Some(Repeat(Repetition::ContinueSeveral)),
        "repeatreverse" => Some(Repeat(Repetition::Reverse)),
        "alternatingmotion" => Some(Alternating),
        "seqbegin" => Some(SeqBegin),
        "seqend" => Some(SeqEnd),
        "parbegin" => Some(ParBegin),
        "parend" => Some(ParEnd),
        "fusionbegin" => Some(FusionBegin),
        "fusionend" => Some(FusionEnd),
        "between" => Some(Between),
        "plus" => Some(Plus),
        "symmpar" => Some(SymmPar),
        "symmlr" => Some(SymmLr),
        "nondominant" => Some(NonDominant),
        "nonipsi" => Some(NonIpsi),
        "etc" => Some(Etc),
        "orirelative" => Some(OriRelative),
        "mime" => Some(Mime),
        "version40" => Some(Version),
        "altbegin" => Some(AltBegin),
        "metaalt" => Some(MetaAlt),
        "altend" => Some(AltEnd),
        "space" | "exclaim" | "comma" | "fullstop" | "query" => Some(Punct),
        _ => None,
    }
}
