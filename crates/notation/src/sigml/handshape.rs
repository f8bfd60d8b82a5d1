//! `handconfig`: handshape, thumb, bends, special fingers, extended-finger direction and
//! palm orientation (with their `second_*` "between" forms).

use super::gsign::{Dir, HandConfig, ShapeFields};
use super::schema::parse_bend;
use super::tree::Element;
use crate::target::{BaseShape, Bend, CeeOpening, ThumbPos};
use hanim::{Digits, HandPart};

fn thumb(v: &str) -> Option<ThumbPos> {
    Some(match v {
        "out" => ThumbPos::Out,
        "across" => ThumbPos::Across,
        "opposed" => ThumbPos::Opposed,
        _ => return None,
    })
}

fn shape_fields(e: &Element<'_>, prefix: &str) -> ShapeFields {
    let get = |n: &str| e.value(&format!("{prefix}{n}"));
    let mut f = ShapeFields {
        base: get("handshape").and_then(BaseShape::from_name),
        thumb: get("thumbpos").and_then(thumb),
        main_bend: get("mainbend").and_then(parse_bend).map(Bend),
        bends: [None; 5],
        cee_opening: get("ceeopening").map(|v| {
            if v == "tight" {
                CeeOpening::Tight
            } else {
                CeeOpening::Slack
            }
        }),
        special: get("specialfingers").and_then(Digits::parse),
    };
    for (d, b) in f.bends.iter_mut().enumerate() {
        *b = get(&format!("bend{}", d + 1))
            .and_then(parse_bend)
            .map(Bend);
    }
    f
}

/// Reads a `handconfig` (already checked against the schema).
pub fn read(e: &Element<'_>) -> HandConfig {
    let digits = |n: &str| e.value(n).and_then(Digits::parse);
    let contact_pair = match (digits("contactpair"), e.value("contactkind")) {
        (Some(d), kind) => {
            let mut it = d.iter();
            let part = match kind {
                Some("nail") => HandPart::Nail,
                Some("midjoint") => HandPart::MidJoint,
                Some("pad") => HandPart::Pad,
                Some("base") => HandPart::Base,
                _ => HandPart::Tip,
            };
            match (it.next(), it.next()) {
                (Some(a), Some(b)) => Some((a, b, part)),
                _ => None,
            }
        }
        _ => None,
    };
    HandConfig {
        span: e.span,
        shape: shape_fields(e, ""),
        second: shape_fields(e, "second_"),
        exempt: digits("exempteddigits"),
        opposed: digits("opposedfinger").and_then(|d| d.first()),
        contact_pair,
        successive: e.value("successivefingers").is_some(),
        thumb_enclosed: e.flag("thumbenclosed"),
        extfidir: e.value("extfidir").and_then(Dir::parse),
        second_extfidir: e.value("second_extfidir").and_then(Dir::parse),
        palmor: e.value("palmor").and_then(Dir::parse),
        second_palmor: e.value("second_palmor").and_then(Dir::parse),
        abs_palmor: e.flag("abs_palmor"),
    }
}
