//! Where each gestural SiGML element may stand and which attributes and values it takes,
//! as one table (the elements and values the NGT corpus and the HamNoSys 4 vocabulary
//! use).  The parser checks every element against it before interpreting it, so an unknown
//! element, attribute or value is an error at its line and column naming what is accepted.

use super::tree::Element;
use diag::{edit_distance, Diagnostic};

/// What an attribute's value may be.
#[derive(Clone, Copy, Debug)]
pub enum Domain {
    Enum(&'static [&'static str]),
    /// `true` or `false`.
    Bool,
    /// Direction letters `u d l r o i` (e.g. `uol`), not cancelling out.
    Dir,
    /// A clock position of a circle: `u ur r dr d dl l ul`.
    Clock,
    /// Digits 1–5 (`23`).
    Digits,
    /// A number in a range.
    Number(f32, f32),
    /// A finger bend: a name or three numbers.
    Bend,
    /// Free text (glosses, mouth pictures, references).
    Text,
}

pub const SIZES: &[&str] = &["small", "big"];
pub const HANDSHAPES: &[&str] = &[
    "fist",
    "flat",
    "finger2",
    "finger23",
    "finger23spread",
    "finger2345",
    "pinch12",
    "pinchall",
    "pinch12open",
    "cee12",
    "ceeall",
    "cee12open",
];
pub const THUMBPOS: &[&str] = &["out", "across", "opposed"];
pub const BENDS: &[&str] = &[
    "straight",
    "halfbent",
    "bent",
    "round",
    "hooked",
    "dblbent",
    "dblhooked",
];
pub const BODY_LOCATIONS: &[&str] = &[
    "headtop",
    "head",
    "forehead",
    "eyebrows",
    "eyes",
    "nose",
    "nostrils",
    "ear",
    "earlobe",
    "cheek",
    "lips",
    "tongue",
    "teeth",
    "chin",
    "underchin",
    "neck",
    "shouldertop",
    "shoulders",
    "chest",
    "stomach",
    "belowstomach",
    "upperarm",
    "elbow",
    "elbowinside",
    "lowerarm",
    "neutral",
];
pub const HAND_LOCATIONS: &[&str] = &[
    "tip",
    "nail",
    "pad",
    "midjoint",
    "base",
    "palm",
    "handback",
    "thumbside",
    "pinkyside",
    "thumbball",
    "wristback",
    "wristpulse",
    "upperarm",
    "elbow",
    "elbowinside",
    "lowerarm",
];
pub const BODY_SIDES: &[&str] = &[
    "right_at",
    "left_at",
    "right_beside",
    "left_beside",
    "dorsal",
    "front",
];
pub const HAND_SIDES: &[&str] = &[
    "palmar",
    "dorsal",
    "right_beside",
    "left_beside",
    "right_at",
    "left_at",
];
pub const CONTACTS: &[&str] = &["touch", "close", "armextended"];
pub const HAND_CONTACTS: &[&str] = &["touch", "close"];
pub const REPETITIONS: &[&str] = &[
    "fromstart",
    "fromstart_several",
    "continue",
    "continue_several",
    "reverse",
    "tofroto",
];
pub const WRIST_MOTIONS: &[&str] = &["swinging", "nodding", "twisting", "stircw", "stirccw"];
pub const CURVES: &[&str] = &["u", "d", "l", "r", "ul", "ur", "dl", "dr"];
pub const ZIGZAG: &[&str] = &["zigzag", "wavy"];
pub const ELLIPSES: &[&str] = &["h", "v", "ur", "ul"];

pub const HEAD_CODES: &[&str] = &[
    "NO", "SH", "SR", "SL", "TR", "TL", "NF", "NB", "PF", "PB", "LI", "ND", "NU",
];
pub const SHOULDER_CODES: &[&str] = &[
    "UL", "UR", "UB", "HL", "HR", "HB", "SL", "SR", "SB", "ND", "NU", "PB", "PF",
];
pub const BODY_CODES: &[&str] = &["RL", "RR", "TL", "TR", "TF", "TB", "SI", "HE", "ST", "RD"];
pub const BROW_CODES: &[&str] = &["RB", "RR", "RL", "FU", "DN"];
pub const LID_CODES: &[&str] = &[
    "WB", "WR", "WL", "SB", "SR", "SL", "CB", "CR", "CL", "TB", "TR", "TL", "BB",
];
pub const GAZE_CODES: &[&str] = &[
    "AD", "FR", "HD", "HI", "HC", "RO", "NO", "UP", "DN", "LE", "RI", "LU", "LD", "RU", "RD",
];

const POSTURES: &[&str] = &[
    "handconfig",
    "split_handconfig",
    "location_bodyarm",
    "split_location",
    "location_hand",
    "handconstellation",
];
const MOTIONS: &[&str] = &[
    "directedmotion",
    "circularmotion",
    "wristmotion",
    "fingerplay",
    "nomotion",
    "no_motion",
    "par_motion",
    "seq_motion",
    "split_motion",
    "rpt_motion",
    "tgt_motion",
];

/// Manner attributes every movement takes.
const MANNER: &[(&str, Domain)] = &[
    ("fast", Domain::Bool),
    ("slow", Domain::Bool),
    ("tense", Domain::Bool),
    ("rest", Domain::Bool),
    ("halt", Domain::Bool),
    ("speed", Domain::Number(0.05, 20.0)),
    ("alternating", Domain::Bool),
];

/// Children allowed: a list of names, or one of the groups.
#[derive(Clone, Copy, Debug)]
pub enum Children {
    None,
    Only(&'static [&'static str]),
    /// Postures, then movements (a `sign_manual` or a `tgt_motion`'s target).
    Manual,
    Motions,
    /// A movement (or `changeposture`) and the target postures (`tgt_motion`).
    Target,
    /// A simple movement may name a target location.
    MotionTarget,
}

pub struct Rule {
    pub name: &'static str,
    pub attrs: &'static [(&'static str, Domain)],
    /// Attributes shared with others (manner flags).
    pub more: &'static [(&'static str, Domain)],
    pub children: Children,
}

const NM_ATTRS: &[(&str, Domain)] = &[
    ("amount", Domain::Number(0.0, 10.0)),
    ("speed", Domain::Number(0.05, 20.0)),
    ("big", Domain::Bool),
    ("small", Domain::Bool),
];

const HANDCONFIG: &[(&str, Domain)] = &[
    ("handshape", Domain::Enum(HANDSHAPES)),
    ("second_handshape", Domain::Enum(HANDSHAPES)),
    ("thumbpos", Domain::Enum(THUMBPOS)),
    ("second_thumbpos", Domain::Enum(THUMBPOS)),
    ("mainbend", Domain::Bend),
    ("second_mainbend", Domain::Bend),
    ("bend1", Domain::Bend),
    ("bend2", Domain::Bend),
    ("bend3", Domain::Bend),
    ("bend4", Domain::Bend),
    ("bend5", Domain::Bend),
    ("second_bend1", Domain::Bend),
    ("second_bend2", Domain::Bend),
    ("second_bend3", Domain::Bend),
    ("second_bend4", Domain::Bend),
    ("second_bend5", Domain::Bend),
    ("ceeopening", Domain::Enum(&["slack", "tight"])),
    ("second_ceeopening", Domain::Enum(&["slack", "tight"])),
    ("specialfingers", Domain::Digits),
    ("second_specialfingers", Domain::Digits),
    ("exempteddigits", Domain::Digits),
    ("opposedfinger", Domain::Digits),
    (
        "contactkind",
        Domain::Enum(&["tip", "nail", "pad", "midjoint", "base", "side"]),
    ),
    ("contactpair", Domain::Digits),
    (
        "successivefingers",
        Domain::Enum(&["towards_pinky", "towards_thumb"]),
    ),
    (
        "thumbcontact",
        Domain::Enum(&["pad", "tip", "nail", "side"]),
    ),
    ("thumbenclosed", Domain::Bool),
    ("extfidir", Domain::Dir),
    ("second_extfidir", Domain::Dir),
    ("palmor", Domain::Dir),
    ("second_palmor", Domain::Dir),
    ("abs_palmor", Domain::Bool),
    ("rel_palmor", Domain::Bool),
];

pub static RULES: &[Rule] = &[
    Rule {
        name: "sigml",
        attrs: &[("xmlns", Domain::Text)],
        more: &[],
        children: Children::Only(&["hamgestural_sign", "hns_sign", "signing_ref"]),
    },
    Rule {
        name: "signing_ref",
        attrs: &[
            ("ref", Domain::Text),
            ("href", Domain::Text),
            ("base", Domain::Text),
        ],
        more: &[],
        children: Children::None,
    },
    Rule {
        name: "hamgestural_sign",
        attrs: &[
            ("gloss", Domain::Text),
            ("speed", Domain::Number(0.05, 20.0)),
        ],
        more: &[],
        children: Children::Only(&["sign_nonmanual", "sign_manual"]),
    },
    Rule {
        name: "hns_sign",
        attrs: &[
            ("gloss", Domain::Text),
            ("speed", Domain::Number(0.05, 20.0)),
        ],
        more: &[],
        children: Children::Only(&["hamnosys_nonmanual", "hamnosys_manual"]),
    },
    Rule {
        name: "sign_manual",
        attrs: &[
            ("both_hands", Domain::Bool),
            ("lr_symm", Domain::Bool),
            ("ud_symm", Domain::Bool),
            ("oi_symm", Domain::Bool),
            ("outofphase", Domain::Bool),
            ("nondominant", Domain::Bool),
            ("holdover", Domain::Bool),
            ("nonipsi", Domain::Bool),
        ],
        more: &[],
        children: Children::Manual,
    },
    Rule {
        name: "handconfig",
        attrs: HANDCONFIG,
        more: &[],
        children: Children::None,
    },
    Rule {
        name: "split_handconfig",
        attrs: &[],
        more: &[],
        children: Children::Only(&["handconfig"]),
    },
    Rule {
        name: "location_bodyarm",
        attrs: &[
            ("location", Domain::Enum(BODY_LOCATIONS)),
            ("second_location", Domain::Enum(BODY_LOCATIONS)),
            ("side", Domain::Enum(BODY_SIDES)),
            ("second_side", Domain::Enum(BODY_SIDES)),
            ("contact", Domain::Enum(CONTACTS)),
            ("approx_location", Domain::Bool),
        ],
        more: &[],
        children: Children::Only(&["location_hand"]),
    },
    Rule {
        name: "location_hand",
        attrs: &[
            ("location", Domain::Enum(HAND_LOCATIONS)),
            ("second_location", Domain::Enum(HAND_LOCATIONS)),
            ("digits", Domain::Digits),
            ("second_digits", Domain::Digits),
            ("side", Domain::Enum(HAND_SIDES)),
            ("second_side", Domain::Enum(HAND_SIDES)),
            ("contact", Domain::Enum(HAND_CONTACTS)),
            ("approx_location", Domain::Bool),
        ],
        more: &[],
        children: Children::Only(&["location_hand"]),
    },
    Rule {
        name: "split_location",
        attrs: &[],
        more: &[],
        children: Children::Only(&["location_bodyarm", "location_hand"]),
    },
    Rule {
        name: "handconstellation",
        attrs: &[("contact", Domain::Enum(HAND_CONTACTS))],
        more: &[],
        children: Children::Only(&["location_hand", "location_bodyarm"]),
    },
    Rule {
        name: "directedmotion",
        attrs: &[
            ("direction", Domain::Dir),
            ("second_direction", Domain::Dir),
            ("size", Domain::Enum(SIZES)),
            ("curve", Domain::Enum(CURVES)),
            ("curve_size", Domain::Enum(SIZES)),
            ("zigzag_style", Domain::Enum(ZIGZAG)),
            ("zigzag_size", Domain::Enum(SIZES)),
            ("ellipse_direction", Domain::Enum(ELLIPSES)),
        ],
        more: MANNER,
        children: Children::MotionTarget,
    },
    Rule {
        name: "circularmotion",
        attrs: &[
            ("axis", Domain::Dir),
            ("second_axis", Domain::Dir),
            ("size", Domain::Enum(SIZES)),
            ("start", Domain::Clock),
            ("end", Domain::Clock),
            ("clockplus", Domain::Bool),
            ("second_clockplus", Domain::Bool),
            ("ellipse_direction", Domain::Enum(ELLIPSES)),
            ("ellipse_size", Domain::Enum(SIZES)),
            ("zigzag_style", Domain::Enum(ZIGZAG)),
            ("zigzag_size", Domain::Enum(SIZES)),
        ],
        more: MANNER,
        children: Children::MotionTarget,
    },
    Rule {
        name: "wristmotion",
        attrs: &[
            ("motion", Domain::Enum(WRIST_MOTIONS)),
            ("size", Domain::Enum(SIZES)),
        ],
        more: MANNER,
        children: Children::None,
    },
    Rule {
        name: "fingerplay",
        attrs: &[("digits", Domain::Digits), ("size", Domain::Enum(SIZES))],
        more: MANNER,
        children: Children::None,
    },
    Rule {
        name: "nomotion",
        attrs: &[],
        more: MANNER,
        children: Children::None,
    },
    Rule {
        name: "no_motion",
        attrs: &[],
        more: MANNER,
        children: Children::None,
    },
    Rule {
        name: "changeposture",
        attrs: &[],
        more: MANNER,
        children: Children::None,
    },
    Rule {
        name: "par_motion",
        attrs: &[],
        more: MANNER,
        children: Children::Motions,
    },
    Rule {
        name: "seq_motion",
        attrs: &[("fused", Domain::Bool)],
        more: MANNER,
        children: Children::Motions,
    },
    Rule {
        name: "split_motion",
        attrs: &[],
        more: MANNER,
        children: Children::Motions,
    },
    Rule {
        name: "rpt_motion",
        attrs: &[
            ("repetition", Domain::Enum(REPETITIONS)),
            ("second_repetition", Domain::Enum(REPETITIONS)),
            ("repetition_baseshift", Domain::Dir),
            ("baseshift_size", Domain::Enum(SIZES)),
        ],
        more: MANNER,
        children: Children::Motions,
    },
    Rule {
        name: "tgt_motion",
        attrs: &[],
        more: MANNER,
        children: Children::Target,
    },
    // Non-manual tiers.
    Rule {
        name: "sign_nonmanual",
        attrs: &[],
        more: &[],
        children: Children::Only(&[
            "mouthing_tier",
            "facialexpr_tier",
            "head_tier",
            "body_tier",
            "shoulder_tier",
            "eyegaze_tier",
            "extra_tier",
        ]),
    },
    Rule {
        name: "mouthing_tier",
        attrs: &[
            ("fitpicturetomanual", Domain::Bool),
            ("postsynchronization", Domain::Text),
            ("presynchronization", Domain::Text),
        ],
        more: &[],
        children: Children::Only(&["mouth_picture", "mouth_gesture", "mouthing_par"]),
    },
    Rule {
        name: "mouthing_par",
        attrs: &[],
        more: &[],
        children: Children::Only(&["mouth_picture", "mouth_gesture"]),
    },
    Rule {
        name: "mouth_picture",
        attrs: &[("picture", Domain::Text)],
        more: NM_ATTRS,
        children: Children::None,
    },
    Rule {
        name: "mouth_gesture",
        attrs: &[("movement", Domain::Text)],
        more: NM_ATTRS,
        children: Children::None,
    },
    Rule {
        name: "facialexpr_tier",
        attrs: &[
            ("postsynchronization", Domain::Text),
            ("presynchronization", Domain::Text),
        ],
        more: &[],
        children: Children::Only(&[
            "eye_brows",
            "eye_lids",
            "eye_gaze",
            "nose",
            "facial_expr_par",
        ]),
    },
    Rule {
        name: "facial_expr_par",
        attrs: &[],
        more: &[],
        children: Children::Only(&["eye_brows", "eye_lids", "eye_gaze", "nose"]),
    },
    Rule {
        name: "eye_brows",
        attrs: &[("movement", Domain::Enum(BROW_CODES))],
        more: NM_ATTRS,
        children: Children::None,
    },
    Rule {
        name: "eye_lids",
        attrs: &[("movement", Domain::Enum(LID_CODES))],
        more: NM_ATTRS,
        children: Children::None,
    },
    Rule {
        name: "nose",
        attrs: &[("movement", Domain::Enum(&["WB", "TW", "WI"]))],
        more: NM_ATTRS,
        children: Children::None,
    },
    Rule {
        name: "eye_gaze",
        attrs: &[
            ("movement", Domain::Enum(GAZE_CODES)),
            ("direction", Domain::Enum(GAZE_CODES)),
        ],
        more: NM_ATTRS,
        children: Children::None,
    },
    Rule {
        name: "eyegaze_tier",
        attrs: &[
            ("postsynchronization", Domain::Text),
            ("presynchronization", Domain::Text),
        ],
        more: &[],
        children: Children::Only(&["eye_gaze", "eyegaze_par"]),
    },
    Rule {
        name: "eyegaze_par",
        attrs: &[],
        more: &[],
        children: Children::Only(&["eye_gaze"]),
    },
    Rule {
        name: "head_tier",
        attrs: &[
            ("postsynchronization", Domain::Text),
            ("presynchronization", Domain::Text),
        ],
        more: &[],
        children: Children::Only(&["head_movement", "head_par", "shoulder_movement"]),
    },
    Rule {
        name: "head_par",
        attrs: &[],
        more: &[],
        children: Children::Only(&["head_movement", "shoulder_movement"]),
    },
    Rule {
        name: "head_movement",
        attrs: &[("movement", Domain::Enum(HEAD_CODES))],
        more: NM_ATTRS,
        children: Children::None,
    },
    Rule {
        name: "shoulder_tier",
        attrs: &[
            ("postsynchronization", Domain::Text),
            ("presynchronization", Domain::Text),
        ],
        more: &[],
        children: Children::Only(&["shoulder_movement", "shoulder_par"]),
    },
    Rule {
        name: "shoulder_par",
        attrs: &[],
        more: &[],
        children: Children::Only(&["shoulder_movement"]),
    },
    Rule {
        name: "shoulder_movement",
        attrs: &[("movement", Domain::Enum(SHOULDER_CODES))],
        more: NM_ATTRS,
        children: Children::None,
    },
    Rule {
        name: "body_tier",
        attrs: &[
            ("postsynchronization", Domain::Text),
            ("presynchronization", Domain::Text),
        ],
        more: &[],
        children: Children::Only(&["body_movement", "body_par"]),
    },
    Rule {
        name: "body_par",
        attrs: &[],
        more: &[],
        children: Children::Only(&["body_movement"]),
    },
    Rule {
        name: "body_movement",
        attrs: &[("movement", Domain::Enum(BODY_CODES))],
        more: NM_ATTRS,
        children: Children::None,
    },
    Rule {
        name: "extra_tier",
        attrs: &[],
        more: &[],
        children: Children::Only(&["extra_movement"]),
    },
    Rule {
        name: "extra_movement",
        attrs: &[("movement", Domain::Text)],
        more: NM_ATTRS,
        children: Children::None,
    },
];

pub fn rule(name: &str) -> Option<&'static Rule> {
    RULES.iter().find(|r| r.name == name)
}

fn allowed_children(c: Children) -> Vec<&'static str> {
    match c {
        Children::None => Vec::new(),
        Children::Only(l) => l.to_vec(),
        Children::Manual => {
            let mut v = vec!["sign_manual"];
            v.extend_from_slice(POSTURES);
            v.extend_from_slice(MOTIONS);
            v
        }
        Children::Motions => MOTIONS.to_vec(),
        Children::Target => {
            let mut v = MOTIONS.to_vec();
            v.push("changeposture");
            v.extend_from_slice(POSTURES);
            v
        }
        Children::MotionTarget => vec!["location_bodyarm", "location_hand", "handconstellation"],
    }
}

pub fn is_posture(name: &str) -> bool {
    POSTURES.contains(&name)
}

pub fn is_motion(name: &str) -> bool {
    MOTIONS.contains(&name)
}

fn closest<'a>(word: &str, options: &[&'a str]) -> Option<&'a str> {
    options
        .iter()
        .map(|o| (edit_distance(word, o), *o))
        .filter(|(d, o)| *d <= (o.len() / 3).max(2))
        .min()
        .map(|(_, o)| o)
}

fn list(options: &[&str]) -> String {
    options.join(", ")
}

/// Checks a direction letter string.
pub fn check_dir(v: &str) -> Result<(), String> {
    if v.is_empty() || v.len() > 6 || !v.bytes().all(|b| b"udlroi".contains(&b)) {
        return Err(format!("`{v}` is not a direction; directions are written with the letters u (up), d (down), l (left), r (right), o (out, away from the body) and i (in), e.g. `uo` or `dl`"));
    }
    let (mut x, mut y, mut z) = (0i32, 0i32, 0i32);
    for b in v.bytes() {
        match b {
            b'l' => x += 1,
            b'r' => x -= 1,
            b'u' => y += 1,
            b'd' => y -= 1,
            b'o' => z += 1,
            _ => z -= 1,
        }
    }
    if x == 0 && y == 0 && z == 0 {
        return Err(format!(
            "the direction `{v}` cancels out (its letters point opposite ways)"
        ));
    }
    Ok(())
}

/// Parses a finger bend name or a numeric bend (three amounts: decimals 0–1 such as
/// `0.50.50.5`, or digits in quarters 0–4 such as `410`).
pub fn parse_bend(v: &str) -> Option<[f32; 3]> {
    let named = match v {
        "straight" => Some([0.0, 0.0, 0.0]),
        "halfbent" => Some([0.5, 0.0, 0.0]),
        "bent" => Some([1.0, 0.0, 0.0]),
        "round" => Some([0.5, 0.5, 0.5]),
        "hooked" => Some([0.0, 1.0, 1.0]),
        "dblbent" => Some([1.0, 1.0, 0.0]),
        "dblhooked" => Some([1.0, 1.0, 1.0]),
        _ => None,
    };
    if named.is_some() {
        return named;
    }
    if v.contains('.') {
        // Decimals run together: "0.50.50.5" is 0.5, 0.5, 0.5.
        let mut out = Vec::new();
        let b = v.as_bytes();
        let mut i = 0;
        while i < b.len() {
            if !b[i].is_ascii_digit() {
                return None;
            }
            let mut j = i + 1;
            if j < b.len() && b[j] == b'.' {
                j += 1;
                while j < b.len() && b[j].is_ascii_digit() && !(j + 1 < b.len() && b[j + 1] == b'.')
                {
                    j += 1;
                }
            }
            out.push(v[i..j].parse::<f32>().ok()?);
            i = j;
        }
        return match out.as_slice() {
            [a, b, c] if out.iter().all(|x| (0.0..=1.0).contains(x)) => Some([*a, *b, *c]),
            _ => None,
        };
    }
    if v.len() == 3 && v.bytes().all(|b| (b'0'..=b'4').contains(&b)) {
        let q: Vec<f32> = v.bytes().map(|b| (b - b'0') as f32 / 4.0).collect();
        return Some([q[0], q[1], q[2]]);
    }
    None
}

fn check_value(name: &str, v: &str, d: Domain) -> Result<(), String> {
    match d {
        Domain::Text => Ok(()),
        Domain::Bool => match v {
            "true" | "false" => Ok(()),
            _ => Err(format!(
                "`{v}` is not a flag value; {name} is `true` or `false`"
            )),
        },
        Domain::Enum(options) => {
            if options.contains(&v) {
                Ok(())
            } else {
                let hint = closest(v, options)
                    .map(|c| format!(" (did you mean `{c}`?)"))
                    .unwrap_or_default();
                Err(format!(
                    "unknown {name} `{v}`{hint}; accepted: {}",
                    list(options)
                ))
            }
        }
        Domain::Dir => check_dir(v),
        Domain::Clock => {
            const CLOCK: &[&str] = &["u", "ur", "r", "dr", "d", "dl", "l", "ul"];
            if CLOCK.contains(&v) {
                Ok(())
            } else {
                Err(format!(
                    "unknown clock position `{v}`; accepted: {}",
                    list(CLOCK)
                ))
            }
        }
        Domain::Digits => {
            if hanim::Digits::parse(v).is_some() {
                Ok(())
            } else {
                Err(format!(
                    "`{v}` is not a list of digits 1 (thumb) to 5 (little finger), like `23`"
                ))
            }
        }
        Domain::Number(lo, hi) => match v.trim().parse::<f64>() {
            Ok(x) if (f64::from(lo)..=f64::from(hi)).contains(&x) => Ok(()),
            // Finite, or written as a number too large for any float: out of range either
            // way (`1e39`, `1e400`), not "not a number".
            Ok(x) if !x.is_nan() && !v.trim().to_ascii_lowercase().contains("inf") => Err(format!(
                "{name} {v} is out of range; it must be from {lo} to {hi}"
            )),
            _ => Err(format!(
                "`{v}` is not a number; {name} is a number from {lo} to {hi}"
            )),
        },
        Domain::Bend => {
            if parse_bend(v).is_some() {
                Ok(())
            } else {
                Err(format!(
                    "unknown finger bend `{v}`; accepted: {}, or three amounts (decimals 0–1 such as `0.50.50.5`, or quarters 0–4 such as `410`)",
                    list(BENDS)
                ))
            }
        }
    }
}

/// Checks one element (its attributes, values and the names of its children), not its
/// descendants.
pub fn check(e: &Element<'_>, out: &mut Vec<Diagnostic>) {
    let Some(r) = rule(e.name) else {
        // The caller reports unknown elements with their context.
        return;
    };
    for a in &e.attrs {
        if a.name.starts_with("xmlns") || a.name.starts_with("xml:") {
            continue;
        }
        let dom = r
            .attrs
            .iter()
            .chain(r.more.iter())
            .find(|(n, _)| *n == a.name);
        match dom {
            None => {
                let start = out.len();
                let names: Vec<&str> = r
                    .attrs
                    .iter()
                    .chain(r.more.iter())
                    .map(|(n, _)| *n)
                    .collect();
                let hint = closest(a.name, &names)
                    .map(|c| format!(" (did you mean `{c}`?)"))
                    .unwrap_or_default();
                out.push(Diagnostic::error(
                    a.name_span,
                    if names.is_empty() {
                        format!(
                            "<{}> takes no attributes; `{}` is not accepted",
                            e.name, a.name
                        )
                    } else {
                        format!(
                            "unknown attribute `{}` on <{}>{hint}; accepted: {}",
                            a.name,
                            e.name,
                            list(&names)
                        )
                    },
                ));
                for d in &mut out[start..] {
                    d.kind = "unknown attribute";
                }
            }
            Some((name, d)) => {
                if let Err(m) = check_value(a.name, &a.value, *d) {
                    out.push(Diagnostic::error(a.value_span, m).with_kind(name));
                }
            }
        }
    }
    let allowed = allowed_children(r.children);
    for c in &e.children {
        if !allowed.contains(&c.name) {
            let what = if rule(c.name).is_some() {
                "cannot stand inside"
            } else {
                "is not a gestural SiGML element; it cannot stand inside"
            };
            let hint = closest(c.name, &allowed)
                .map(|x| format!(" (did you mean <{x}>?)"))
                .unwrap_or_default();
            out.push(Diagnostic::error(
                c.span,
                if allowed.is_empty() {
                    format!(
                        "<{}> {what} <{}>, which has no child elements",
                        c.name, e.name
                    )
                } else {
                    format!(
                        "<{}> {what} <{}>{hint}; accepted there: {}",
                        c.name,
                        e.name,
                        list(&allowed)
                    )
                },
            ));
            if let Some(d) = out.last_mut() {
                d.kind = rule(c.name).map_or("unknown element", |r| r.name);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bends() {
        assert_eq!(parse_bend("bent"), Some([1.0, 0.0, 0.0]));
        assert_eq!(parse_bend("0.50.50.5"), Some([0.5, 0.5, 0.5]));
        assert_eq!(parse_bend("410"), Some([1.0, 0.25, 0.0]));
        assert_eq!(parse_bend("111"), Some([0.25, 0.25, 0.25]));
        assert_eq!(parse_bend("5"), None);
        assert_eq!(parse_bend("0.5"), None);
        assert_eq!(parse_bend("1.50.50.5"), None);
    }

    #[test]
    fn directions() {
        assert!(check_dir("uol").is_ok());
        assert!(check_dir("ud").is_err());
        assert!(check_dir("x").is_err());
    }
}
