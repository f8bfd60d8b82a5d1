//! Movements: `directedmotion`, `circularmotion`, `wristmotion`, `fingerplay`,
//! `nomotion`, `par_motion`, `seq_motion`, `split_motion`, `rpt_motion`, `tgt_motion`.

use super::gsign::{Dir, Manner, Motion, Posture, Repetition, Size};
use super::read_posture;
use super::schema::{is_motion, is_posture};
use super::tree::Element;
use crate::target::WristMotion;
use diag::Diagnostic;
use hanim::Digits;

pub fn manner(e: &Element<'_>) -> Manner {
    Manner {
        fast: e.flag("fast"),
        slow: e.flag("slow"),
        tense: e.flag("tense"),
        rest: e.flag("rest"),
        halt: e.flag("halt"),
        speed: e.value("speed").and_then(|v| v.trim().parse().ok()),
        alternating: e.flag("alternating"),
    }
}

fn size(v: Option<&str>) -> Size {
    match v {
        Some("small") => Size::Small,
        Some("big") => Size::Big,
        _ => Size::Normal,
    }
}

fn targets(e: &Element<'_>, out: &mut Vec<Diagnostic>) -> Vec<Posture> {
    e.children
        .iter()
        .filter(|c| is_posture(c.name))
        .filter_map(|c| read_posture(c, out))
        .collect()
}

fn motions(e: &Element<'_>, out: &mut Vec<Diagnostic>) -> Vec<Motion> {
    e.children
        .iter()
        .filter(|c| is_motion(c.name) || c.name == "changeposture")
        .filter_map(|c| read(c, out))
        .collect()
}

/// Reads a movement element; `None` after reporting an error.
pub fn read(e: &Element<'_>, out: &mut Vec<Diagnostic>) -> Option<Motion> {
    let span = e.span;
    let m = manner(e);
    Some(match e.name {
        "directedmotion" => {
            let Some(direction) = e.value("direction").and_then(Dir::parse) else {
                out.push(Diagnostic::error(span, "<directedmotion> needs a direction (attribute `direction`, e.g. `direction=\"o\"`)"));
                return None;
            };
            Motion::Directed {
                span,
                direction,
                second: e.value("second_direction").and_then(Dir::parse),
                size: size(e.value("size")),
                curve: e
                    .value("curve")
                    .and_then(Dir::parse)
                    .map(|c| (c, size(e.value("curve_size")))),
                wave: e
                    .value("zigzag_style")
                    .map(|z| (z == "zigzag", size(e.value("zigzag_size")))),
                manner: m,
                target: targets(e, out),
            }
        }
        "circularmotion" => {
            let Some(axis) = e.value("axis").and_then(Dir::parse) else {
                out.push(Diagnostic::error(span, "<circularmotion> needs an axis (attribute `axis`, e.g. `axis=\"o\"`: the circle turns about that direction)"));
                return None;
            };
            let extra = e.flag("clockplus") as u32 + e.flag("second_clockplus") as u32;
            Motion::Circular {
                span,
                axis,
                second: e.value("second_axis").and_then(Dir::parse),
                size: size(e.value("size")),
                start: e.value("start").and_then(Dir::parse),
                end: e.value("end").and_then(Dir::parse),
                extra_turns: extra,
                ellipse: e
                    .value("ellipse_direction")
                    .and_then(|d| match d {
                        "h" => Dir::parse("l"),
                        "v" => Dir::parse("u"),
                        other => Dir::parse(other),
                    })
                    .map(|d| (d, size(e.value("ellipse_size")))),
                manner: m,
                target: targets(e, out),
            }
        }
        "wristmotion" => {
            let motion = match e.value("motion") {
                Some("swinging") => WristMotion::Swinging,
                Some("nodding") => WristMotion::Nodding,
                Some("twisting") => WristMotion::Twisting,
                Some("stircw") => WristMotion::StirCw,
                Some("stirccw") => WristMotion::StirCcw,
                _ => {
                    out.push(Diagnostic::error(span, "<wristmotion> needs a motion (attribute `motion`: swinging, nodding, twisting, stircw or stirccw)"));
                    return None;
                }
            };
            Motion::Wrist {
                span,
                motion,
                size: size(e.value("size")),
                manner: m,
            }
        }
        "fingerplay" => Motion::FingerPlay {
            span,
            digits: e.value("digits").and_then(Digits::parse),
            size: size(e.value("size")),
            manner: m,
        },
        "nomotion" | "no_motion" => Motion::NoMotion { span },
        "changeposture" => Motion::ChangePosture { span, manner: m },
        "par_motion" | "seq_motion" => {
            let parts = motions(e, out);
            if parts.is_empty() {
                out.push(Diagnostic::error(
                    span,
                    format!("<{}> holds no movement; it needs at least one", e.name),
                ));
                return None;
            }
            if e.name == "par_motion" {
                Motion::Par {
                    span,
                    parts,
                    manner: m,
                }
            } else {
                Motion::Seq {
                    span,
                    parts,
                    fused: e.flag("fused"),
                    manner: m,
                }
            }
        }
        "split_motion" => {
            let mut parts = motions(e, out);
            if parts.len() != 2 {
                if e.children.len() == parts.len() {
                    out.push(Diagnostic::error(span, format!("<split_motion> needs exactly two movements (the dominant hand's, then the other hand's), not {}", parts.len())));
                }
                return None;
            }
            let other = parts.pop().unwrap();
            let dominant = parts.pop().unwrap();
            Motion::Split {
                span,
                dominant: Box::new(dominant),
                other: Box::new(other),
                manner: m,
            }
        }
        "rpt_motion" => {
            let mut parts = motions(e, out);
            if parts.len() != 1 {
                if e.children.len() == parts.len() {
                    out.push(Diagnostic::error(span, format!("<rpt_motion> repeats exactly one movement, not {} (wrap several in <seq_motion>)", parts.len())));
                }
                return None;
            }
            let rep = |v: &str| match v {
                "fromstart" => Repetition::FromStart,
                "fromstart_several" => Repetition::FromStartSeveral,
                "continue" => Repetition::Continue,
                "continue_several" => Repetition::ContinueSeveral,
                "reverse" => Repetition::Reverse,
                _ => Repetition::ToFroTo,
            };
            let Some(repetition) = e.value("repetition").map(rep) else {
                out.push(Diagnostic::error(span, "<rpt_motion> needs a repetition (attribute `repetition`: fromstart, fromstart_several, continue, continue_several, reverse or tofroto)"));
                return None;
            };
            Motion::Repeat {
                span,
                motion: Box::new(parts.pop().unwrap()),
                repetition,
                second: e.value("second_repetition").map(rep),
                baseshift: e
                    .value("repetition_baseshift")
                    .and_then(Dir::parse)
                    .map(|d| (d, size(e.value("baseshift_size")))),
                manner: m,
            }
        }
        "tgt_motion" => {
            let mut parts = motions(e, out);
            let target = targets(e, out);
            if parts.len() > 1 {
                out.push(Diagnostic::error(span, format!("<tgt_motion> has {} movements; it takes one movement (or <changeposture/>) and its target postures", parts.len())));
                return None;
            }
            let motion = match parts.pop() {
                Some(p) => p,
                None if !target.is_empty() => Motion::ChangePosture {
                    span,
                    manner: Manner::default(),
                },
                None => {
                    out.push(Diagnostic::error(span, "<tgt_motion> is empty; it takes a movement (or <changeposture/>) and the posture to reach"));
                    return None;
                }
            };
            Motion::Target {
                span,
                motion: Box::new(motion),
                target,
                manner: m,
            }
        }
        _ => return None,
    })
}
