//! `location_bodyarm`, `location_hand`, `split_location` and `handconstellation`.

use super::gsign::{BodyLoc, BodySideSpec, ConstellationSpec, HandLoc, HandOrArm, Loc};
use super::tree::Element;
use crate::target::Proximity;
use hanim::{BodySide, Digits, Face, HandPart, Location};

pub fn contact(v: Option<&str>) -> Option<Proximity> {
    Some(match v? {
        "touch" => Proximity::Touch,
        "close" => Proximity::Close,
        "armextended" => Proximity::ArmExtended,
        _ => return None,
    })
}

pub fn body_side(v: &str) -> Option<BodySideSpec> {
    Some(match v {
        "right_at" => BodySideSpec::At(BodySide::Right),
        "left_at" => BodySideSpec::At(BodySide::Left),
        "right_beside" => BodySideSpec::Beside(BodySide::Right),
        "left_beside" => BodySideSpec::Beside(BodySide::Left),
        "dorsal" => BodySideSpec::Dorsal,
        "front" => BodySideSpec::Front,
        _ => return None,
    })
}

pub fn hand_face(v: &str) -> Option<Face> {
    Some(match v {
        "palmar" => Face::Palmar,
        "dorsal" => Face::Dorsal,
        "right_beside" | "right_at" => Face::Right,
        "left_beside" | "left_at" => Face::Left,
        _ => return None,
    })
}

fn body_location(v: &str) -> Option<Location> {
    if v == "neutral" {
        None
    } else {
        Location::from_name(v)
    }
}

pub fn hand_or_arm(v: &str) -> Option<HandOrArm> {
    HandPart::from_name(v).map(HandOrArm::Hand).or_else(|| {
        Location::from_name(v)
            .filter(|l| l.is_arm())
            .map(HandOrArm::Arm)
    })
}

/// Reads a `location_bodyarm`.
pub fn body(e: &Element<'_>) -> BodyLoc {
    let second = e
        .value("second_location")
        .map(|l| (body_location(l), e.value("second_side").and_then(body_side)));
    let second = second.or_else(|| {
        // A second side alone: between the two sides of the same location.
        e.value("second_side")
            .map(|s| (e.value("location").and_then(body_location), body_side(s)))
    });
    BodyLoc {
        span: e.span,
        location: e.value("location").and_then(body_location),
        side: e.value("side").and_then(body_side),
        second,
        contact: contact(e.value("contact")),
        effector: e
            .children
            .iter()
            .find(|c| c.name == "location_hand")
            .map(hand),
    }
}

/// Reads a `location_hand`.
pub fn hand(e: &Element<'_>) -> HandLoc {
    let digits = e
        .value("digits")
        .and_then(Digits::parse)
        .unwrap_or(Digits::NONE);
    let second = e.value("second_location").map(|l| {
        (
            hand_or_arm(l).unwrap_or(HandOrArm::Hand(HandPart::Palm)),
            e.value("second_digits")
                .and_then(Digits::parse)
                .unwrap_or(digits),
            e.value("second_side").and_then(hand_face),
        )
    });
    let second = second.or_else(|| {
        e.value("second_digits").map(|d| {
            (
                e.value("location")
                    .and_then(hand_or_arm)
                    .unwrap_or(HandOrArm::Hand(HandPart::Tip)),
                Digits::parse(d).unwrap_or(digits),
                e.value("second_side").and_then(hand_face),
            )
        })
    });
    HandLoc {
        span: e.span,
        spot: e
            .value("location")
            .and_then(hand_or_arm)
            .unwrap_or(HandOrArm::Hand(HandPart::Palm)),
        digits,
        face: e.value("side").and_then(hand_face),
        second,
        contact: contact(e.value("contact")),
        effector: e
            .children
            .iter()
            .find(|c| c.name == "location_hand")
            .map(|c| Box::new(hand(c))),
    }
}

/// Reads a location posture.
pub fn loc(e: &Element<'_>) -> Loc {
    if e.name == "location_hand" {
        Loc::Hand(hand(e))
    } else {
        Loc::Body(body(e))
    }
}

/// Reads a `handconstellation`.
pub fn constellation(e: &Element<'_>) -> ConstellationSpec {
    let hands: Vec<HandLoc> = e
        .children
        .iter()
        .filter(|c| c.name == "location_hand")
        .map(hand)
        .collect();
    ConstellationSpec {
        span: e.span,
        contact: contact(e.value("contact")),
        dominant: hands.first().cloned(),
        other: hands.get(1).cloned(),
        at: e
            .children
            .iter()
            .find(|c| c.name == "location_bodyarm")
            .map(body),
    }
}
