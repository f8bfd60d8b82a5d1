//! The names a sign-language notation uses for places on the body and on the hand
//! (HamNoSys 4 / SiGML), independent of any avatar.  The realiser finds each of them on the
//! avatar at hand (`Body`).

use std::fmt;

/// A body location: where a hand goes on or near the head, torso or an arm.
///
/// The names are the SiGML `location` values (HamNoSys 4 location symbols).  Arm locations
/// (`UpperArm` … `LowerArm`) are on an arm: the other hand's arm when a hand goes there.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Location {
    HeadTop,
    Head,
    Forehead,
    Eyebrows,
    Eyes,
    Nose,
    Nostrils,
    Ear,
    Earlobe,
    Cheek,
    Lips,
    Tongue,
    Teeth,
    Chin,
    UnderChin,
    Neck,
    ShoulderTop,
    Shoulders,
    Chest,
    Stomach,
    BelowStomach,
    UpperArm,
    Elbow,
    ElbowInside,
    LowerArm,
}

impl Location {
    /// Every location, in the order of the table above.
    pub const ALL: [Location; 25] = [
        Location::HeadTop,
        Location::Head,
        Location::Forehead,
        Location::Eyebrows,
        Location::Eyes,
        Location::Nose,
        Location::Nostrils,
        Location::Ear,
        Location::Earlobe,
        Location::Cheek,
        Location::Lips,
        Location::Tongue,
        Location::Teeth,
        Location::Chin,
        Location::UnderChin,
        Location::Neck,
        Location::ShoulderTop,
        Location::Shoulders,
        Location::Chest,
        Location::Stomach,
        Location::BelowStomach,
        Location::UpperArm,
        Location::Elbow,
        Location::ElbowInside,
        Location::LowerArm,
    ];

    /// The SiGML name (`chin`, `shouldertop`, …).
    pub fn name(self) -> &'static str {
        match self {
            Location::HeadTop => "headtop",
            Location::Head => "head",
            Location::Forehead => "forehead",
            Location::Eyebrows => "eyebrows",
            Location::Eyes => "eyes",
            Location::Nose => "nose",
            Location::Nostrils => "nostrils",
            Location::Ear => "ear",
            Location::Earlobe => "earlobe",
            Location::Cheek => "cheek",
            Location::Lips => "lips",
            Location::Tongue => "tongue",
            Location::Teeth => "teeth",
            Location::Chin => "chin",
            Location::UnderChin => "underchin",
            Location::Neck => "neck",
            Location::ShoulderTop => "shouldertop",
            Location::Shoulders => "shoulders",
            Location::Chest => "chest",
            Location::Stomach => "stomach",
            Location::BelowStomach => "belowstomach",
            Location::UpperArm => "upperarm",
            Location::Elbow => "elbow",
            Location::ElbowInside => "elbowinside",
            Location::LowerArm => "lowerarm",
        }
    }

    pub fn from_name(name: &str) -> Option<Location> {
        Location::ALL.iter().copied().find(|l| l.name() == name)
    }

    /// Locations that exist once on each side of the body (an ear, a cheek, a shoulder top,
    /// an arm); the others lie on the midline.
    pub fn is_bilateral(self) -> bool {
        matches!(
            self,
            Location::Ear
                | Location::Earlobe
                | Location::Cheek
                | Location::ShoulderTop
                | Location::UpperArm
                | Location::Elbow
                | Location::ElbowInside
                | Location::LowerArm
        )
    }

    /// On the head or face (sizes of side offsets follow the head, not the shoulders).
    pub fn is_head(self) -> bool {
        (self as u8) <= (Location::UnderChin as u8)
    }

    /// On an arm.
    pub fn is_arm(self) -> bool {
        matches!(
            self,
            Location::UpperArm | Location::Elbow | Location::ElbowInside | Location::LowerArm
        )
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A body side in the signer's own terms.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum BodySide {
    Left,
    Right,
}

impl BodySide {
    pub fn name(self) -> &'static str {
        match self {
            BodySide::Left => "left",
            BodySide::Right => "right",
        }
    }

    pub fn other(self) -> BodySide {
        match self {
            BodySide::Left => BodySide::Right,
            BodySide::Right => BodySide::Left,
        }
    }

    /// +1 for left (H-Anim +x is the humanoid's left), −1 for right.
    pub fn sign(self) -> f32 {
        match self {
            BodySide::Left => 1.0,
            BodySide::Right => -1.0,
        }
    }

    /// The H-Anim joint-name prefix (`l_`, `r_`).
    pub fn prefix(self) -> &'static str {
        match self {
            BodySide::Left => "l_",
            BodySide::Right => "r_",
        }
    }

    /// Index for per-hand arrays: right 0, left 1.
    pub fn index(self) -> usize {
        match self {
            BodySide::Right => 0,
            BodySide::Left => 1,
        }
    }
}

/// A part of a hand (or of its arm) that can touch or be touched.  Digit parts
/// (`Tip` … `Base`) name a digit (1 thumb … 5 little finger).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum HandPart {
    /// The end of the digit.
    Tip,
    /// The back of the last phalanx.
    Nail,
    /// The palm side of the last phalanx.
    Pad,
    /// The middle joint (PIP; the thumb's MCP).
    MidJoint,
    /// The base of the digit (MCP knuckle; the thumb's CMC).
    Base,
    /// The middle of the palm.
    Palm,
    /// The middle of the back of the hand.
    HandBack,
    /// The thumb edge of the hand (at the index knuckle).
    ThumbSide,
    /// The little-finger edge of the hand.
    PinkySide,
    /// The ball of the thumb (thenar).
    ThumbBall,
    /// The back of the wrist.
    WristBack,
    /// The inside of the wrist.
    WristPulse,
}

impl HandPart {
    pub const ALL: [HandPart; 12] = [
        HandPart::Tip,
        HandPart::Nail,
        HandPart::Pad,
        HandPart::MidJoint,
        HandPart::Base,
        HandPart::Palm,
        HandPart::HandBack,
        HandPart::ThumbSide,
        HandPart::PinkySide,
        HandPart::ThumbBall,
        HandPart::WristBack,
        HandPart::WristPulse,
    ];

    /// The SiGML name (`location_hand location`).
    pub fn name(self) -> &'static str {
        match self {
            HandPart::Tip => "tip",
            HandPart::Nail => "nail",
            HandPart::Pad => "pad",
            HandPart::MidJoint => "midjoint",
            HandPart::Base => "base",
            HandPart::Palm => "palm",
            HandPart::HandBack => "handback",
            HandPart::ThumbSide => "thumbside",
            HandPart::PinkySide => "pinkyside",
            HandPart::ThumbBall => "thumbball",
            HandPart::WristBack => "wristback",
            HandPart::WristPulse => "wristpulse",
        }
    }

    pub fn from_name(name: &str) -> Option<HandPart> {
        HandPart::ALL.iter().copied().find(|p| p.name() == name)
    }

    /// Parts that belong to one digit.
    pub fn is_digit_part(self) -> bool {
        matches!(
            self,
            HandPart::Tip | HandPart::Nail | HandPart::Pad | HandPart::MidJoint | HandPart::Base
        )
    }
}

impl fmt::Display for HandPart {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which face of a hand part: the palm side, the back, or an edge.  Edges are named as the
/// signer sees the hand held palm down: on the right hand `Right` is the little-finger edge
/// (ulnar), on the left hand the thumb edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Face {
    Palmar,
    Dorsal,
    Right,
    Left,
}

impl Face {
    pub fn name(self) -> &'static str {
        match self {
            Face::Palmar => "palmar",
            Face::Dorsal => "dorsal",
            Face::Right => "right",
            Face::Left => "left",
        }
    }
}

/// A set of digits (1 thumb … 5 little finger), as a bit set.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Digits(pub u8);

impl Digits {
    pub const NONE: Digits = Digits(0);
    pub const FINGERS: Digits = Digits(0b11110);
    pub const ALL: Digits = Digits(0b11111);

    pub fn one(d: u8) -> Digits {
        debug_assert!((1..=5).contains(&d));
        Digits(1 << (d - 1))
    }

    pub fn contains(self, d: u8) -> bool {
        (1..=5).contains(&d) && self.0 & (1 << (d - 1)) != 0
    }

    pub fn insert(&mut self, d: u8) {
        if (1..=5).contains(&d) {
            self.0 |= 1 << (d - 1);
        }
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// The digits in increasing order.
    pub fn iter(self) -> impl Iterator<Item = u8> {
        (1..=5u8).filter(move |&d| self.contains(d))
    }

    /// The smallest digit, if any.
    pub fn first(self) -> Option<u8> {
        self.iter().next()
    }

    /// Parses `"23"`, `"1"`, `"2345"` (each digit once, 1–5).
    pub fn parse(s: &str) -> Option<Digits> {
        if s.is_empty() || s.len() > 5 {
            return None;
        }
        let mut d = Digits::NONE;
        for c in s.bytes() {
            if !(b'1'..=b'5').contains(&c) {
                return None;
            }
            d.insert(c - b'0');
        }
        Some(d)
    }
}

impl fmt::Display for Digits {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for d in self.iter() {
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for l in Location::ALL {
            assert_eq!(Location::from_name(l.name()), Some(l));
        }
        for p in HandPart::ALL {
            assert_eq!(HandPart::from_name(p.name()), Some(p));
        }
        assert!(Location::Chin.is_head() && !Location::Neck.is_head());
        assert!(Location::Ear.is_bilateral() && !Location::Chin.is_bilateral());
    }

    #[test]
    fn digits() {
        let d = Digits::parse("32").unwrap();
        assert_eq!(d.to_string(), "23");
        assert_eq!(d.first(), Some(2));
        assert!(Digits::parse("6").is_none() && Digits::parse("").is_none());
        assert_eq!(Digits::FINGERS.len(), 4);
    }
}
