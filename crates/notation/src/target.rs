//! Goals in the interface notation: actions that say *where and how* a hand goes rather
//! than which joint turns.  They know no avatar: places are named body locations and hand
//! parts, directions are unit vectors in the signer's body frame, and sizes are fractions
//! of the signer's arm length, so one score means the same on every avatar.
//!
//! The contract (see `docs/interface-notation.md`):
//! * **Frames.** Directions are in the body frame of the neutral pose: +x the signer's
//!   left, +y up, +z forward (out from the chest).  A "left" movement of the right hand is
//!   +x.
//! * **Units.** Lengths are fractions of the avatar's arm length (shoulder to wrist);
//!   angles are radians; times (in [`crate::Action::duration`]) are seconds.
//! * **Timing.** A goal action moves its hand over its duration, eased, from wherever the
//!   hand is when it starts; the goal is reached when it ends and holds until another
//!   action of the same kind for that hand changes it.  Actions of different kinds run
//!   together: a hand can change shape while it moves.  Paths add to where the hand is.
//! * **Both hands.** Every goal names its hand (`Hand::Right` or `Hand::Left`); the parser
//!   has resolved dominance and symmetry.

use hanim::{BodySide, Digits, Face, HandPart, Location, Vec3};

/// A hand of the signer.
pub type Hand = BodySide;

/// A lateral placement next to a body location.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lateral {
    /// Slightly to that side of the location.
    At(BodySide),
    /// Further to that side, beside it.
    Beside(BodySide),
    /// Behind the body part (`dorsal`).
    Behind,
    /// In front of it (`front`).
    Front,
}

/// A place on the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyPoint {
    pub location: Location,
    /// For bilateral locations, whose (an ear of which side); `None` means the hand's own
    /// side.  For midline locations, ignored.
    pub side: Option<BodySide>,
    pub lateral: Option<Lateral>,
}

/// A part of a hand: a digit part with its digits, or a whole-hand part; `second` is the
/// other end of a "between" (the point half way).
#[derive(Clone, Debug, PartialEq)]
pub struct HandSpot {
    pub part: HandPart,
    /// Digits for digit parts (several: the point between them); empty otherwise.
    pub digits: Digits,
    pub face: Option<Face>,
    pub second: Option<Box<HandSpot>>,
}

/// How near the hand comes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Proximity {
    Touch,
    Close,
    /// No contact written: the usual signing distance.
    Default,
    ArmExtended,
}

impl Proximity {
    pub fn name(self) -> &'static str {
        match self {
            Proximity::Touch => "touch",
            Proximity::Close => "close",
            Proximity::Default => "default",
            Proximity::ArmExtended => "armextended",
        }
    }
}

/// Where a reach goes.
#[derive(Clone, Debug, PartialEq)]
pub enum Place {
    /// A body location (`second`: the point half way to another).
    Body {
        at: BodyPoint,
        second: Option<BodyPoint>,
    },
    /// A part of the other hand or of its arm (`arm`: an arm location of the other arm).
    OtherHand {
        spot: HandSpot,
    },
    OtherArm {
        at: BodyPoint,
    },
    /// Neutral signing space in front of the body.
    Neutral,
    /// Back where the hand was this many seconds before the action starts: location,
    /// orientation and handshape (a repetition's return).
    Earlier {
        seconds: f32,
    },
    /// The neutral pose of the arm and hand (arms down, fingers straight).
    Rest,
}

/// An arc a movement bulges along: toward `toward` (a body-frame unit vector
/// perpendicular to the movement), by `size` × the movement's length at its middle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arc {
    pub toward: Vec3,
    pub size: f32,
}

/// Reach a place.
#[derive(Clone, Debug, PartialEq)]
pub struct Reach {
    pub hand: Hand,
    pub place: Place,
    pub proximity: Proximity,
    /// The part of the hand that goes there; `None`: the part facing the place.
    pub effector: Option<HandSpot>,
    /// The path there bulges (a `tgt_motion` with a curved movement).
    pub arc: Option<Arc>,
    /// Stop abruptly at the end (HamNoSys *halt*: no easing out).
    pub halt: bool,
}

/// One of the twelve HamNoSys basic handshapes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BaseShape {
    Fist,
    Flat,
    Finger2,
    Finger23,
    Finger23Spread,
    Finger2345,
    Pinch12,
    PinchAll,
    Pinch12Open,
    Cee12,
    CeeAll,
    Cee12Open,
}

impl BaseShape {
    pub const ALL: [BaseShape; 12] = [
        BaseShape::Fist,
        BaseShape::Flat,
        BaseShape::Finger2,
        BaseShape::Finger23,
        BaseShape::Finger23Spread,
        BaseShape::Finger2345,
        BaseShape::Pinch12,
        BaseShape::PinchAll,
        BaseShape::Pinch12Open,
        BaseShape::Cee12,
        BaseShape::CeeAll,
        BaseShape::Cee12Open,
    ];

    /// The SiGML name.
    pub fn name(self) -> &'static str {
        match self {
            BaseShape::Fist => "fist",
            BaseShape::Flat => "flat",
            BaseShape::Finger2 => "finger2",
            BaseShape::Finger23 => "finger23",
            BaseShape::Finger23Spread => "finger23spread",
            BaseShape::Finger2345 => "finger2345",
            BaseShape::Pinch12 => "pinch12",
            BaseShape::PinchAll => "pinchall",
            BaseShape::Pinch12Open => "pinch12open",
            BaseShape::Cee12 => "cee12",
            BaseShape::CeeAll => "ceeall",
            BaseShape::Cee12Open => "cee12open",
        }
    }

    pub fn from_name(s: &str) -> Option<BaseShape> {
        BaseShape::ALL.iter().copied().find(|b| b.name() == s)
    }
}

/// Where the thumb is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ThumbPos {
    Out,
    Across,
    Opposed,
}

impl ThumbPos {
    pub fn name(self) -> &'static str {
        match self {
            ThumbPos::Out => "out",
            ThumbPos::Across => "across",
            ThumbPos::Opposed => "opposed",
        }
    }
}

/// How a finger bends: flexion of its base, middle and end joints, each 0 (straight) to
/// 1 (fully bent).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bend(pub [f32; 3]);

impl Bend {
    pub const STRAIGHT: Bend = Bend([0.0, 0.0, 0.0]);
}

/// How wide a cee opens.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CeeOpening {
    Tight,
    Slack,
}

/// Take a handshape.
#[derive(Clone, Debug, PartialEq)]
pub struct HandShape {
    pub hand: Hand,
    pub shape: ShapeSpec,
}

/// A handshape in HamNoSys terms.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeSpec {
    pub base: BaseShape,
    pub thumb: Option<ThumbPos>,
    /// Bend of the selected fingers.
    pub main_bend: Option<Bend>,
    /// Per-digit bends (index 0 thumb … 4 little finger).
    pub bends: [Option<Bend>; 5],
    pub cee_opening: Option<CeeOpening>,
    /// Fingers that take the base's role instead of its usual ones (`finger2` with `5`:
    /// the little finger is the extended one).
    pub special: Digits,
    /// Digits left out of the base shape (they take the opposite state).
    pub exempt: Digits,
    /// The finger the thumb opposes in pinch and cee shapes (default the index).
    pub opposed: Option<u8>,
    pub thumb_enclosed: bool,
    /// Two digits that touch each other.
    pub contact_pair: Option<(u8, u8, HandPart)>,
    /// The fingers bend more and more toward the little finger.
    pub successive: bool,
    /// Half way to another shape (HamNoSys *between*).
    pub between: Option<Box<ShapeSpec>>,
}

impl ShapeSpec {
    pub fn base(base: BaseShape) -> ShapeSpec {
        ShapeSpec {
            base,
            thumb: None,
            main_bend: None,
            bends: [None; 5],
            cee_opening: None,
            special: Digits::NONE,
            exempt: Digits::NONE,
            opposed: None,
            thumb_enclosed: false,
            contact_pair: None,
            successive: false,
            between: None,
        }
    }
}

/// Take a hand orientation: the extended fingers point along `finger` and the palm faces
/// `palm` (unit vectors, body frame, perpendicular).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orient {
    pub hand: Hand,
    pub finger: Vec3,
    pub palm: Vec3,
}

/// Oscillations of the wrist.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WristMotion {
    /// Side to side (about the palm's normal).
    Swinging,
    /// Up and down (flexion and extension).
    Nodding,
    /// Turning about the forearm.
    Twisting,
    /// Circling clockwise or anticlockwise (stirring).
    StirCw,
    StirCcw,
}

/// Zigzag or wavy overlay on a straight movement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wave {
    pub zigzag: bool,
    /// Half the peak-to-peak size, arm lengths.
    pub amplitude: f32,
    pub cycles: f32,
}

/// The shape of a path.
#[derive(Clone, Debug, PartialEq)]
pub enum PathKind {
    /// A straight (or arced, or wavy) movement by `length` along `direction`.
    Straight {
        direction: Vec3,
        length: f32,
        arc: Option<Arc>,
        wave: Option<Wave>,
    },
    /// A circle (or ellipse) about `axis` (right-hand rule: positive `sweep` turns
    /// counter-clockwise seen from the axis's tip), starting where the hand is, which lies
    /// `start` (a unit vector perpendicular to the axis) from the centre.
    Circle {
        axis: Vec3,
        radius: f32,
        start: Vec3,
        sweep: f32,
        /// An ellipse: its long axis (a unit vector perpendicular to `axis`) and the length
        /// of its short axis relative to the long one.
        ellipse: Option<(Vec3, f32)>,
        /// Whether `start` is only the default (no start or end written): a realiser may
        /// then turn the circle about its axis, so that a circle made at a touch passes in
        /// front of the body instead of through it.
        start_free: bool,
    },
    /// The wrist oscillates `cycles` times by `amplitude` radians.
    Wrist {
        motion: WristMotion,
        amplitude: f32,
        cycles: f32,
    },
    /// The fingers wiggle one after the other.
    FingerPlay { digits: Digits, cycles: f32 },
}

/// Follow a path from where the hand is.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    pub hand: Hand,
    pub kind: PathKind,
    /// Starts this far (0–1) along the path; a later part of the path comes first (used
    /// for out-of-phase hands: a circle starting half way round).
    pub phase: f32,
    pub halt: bool,
}

/// Bring a spot of the dominant hand to a spot of the other hand.
#[derive(Clone, Debug, PartialEq)]
pub struct Constellation {
    pub dominant: Hand,
    pub dominant_spot: Option<HandSpot>,
    pub other_spot: Option<HandSpot>,
    pub proximity: Proximity,
    /// Where the pair is held (with its proximity to the body); neutral space when `None`.
    pub place: Option<(BodyPoint, Option<BodyPoint>, Proximity)>,
    /// Both hands move to meet (else the other hand stays and the dominant one comes).
    pub both_move: bool,
}
