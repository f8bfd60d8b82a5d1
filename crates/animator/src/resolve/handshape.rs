//! Handshapes as finger-joint rotations on a particular hand: the HamNoSys basic shapes
//! from the data table `data/handshapes.tsv`, with thumb positions, bends, special
//! fingers and "between" forms, mapped onto the joints each avatar's hand has.  Fingers
//! flex about axes found from the avatar's own joint centres and palm; the thumb is placed
//! by a small damped CCD search toward its position (beside the index, across the curled
//! fingers, on the selected fingertips, …) within its joint limits.

use crate::limits::LimitTable;
use hanim::body::{Body, Hand};
use hanim::{Quat, Vec3};
use notation::target::{BaseShape, Bend, CeeOpening, ShapeSpec, ThumbPos};
use std::sync::OnceLock;

/// Joint ranges that the table's amounts are fractions of (radians).
pub const KNUCKLE: f32 = 90.0 * DEG;
pub const MIDDLE: f32 = 100.0 * DEG;
pub const END: f32 = 80.0 * DEG;
pub const SPREAD: f32 = 20.0 * DEG;
const DEG: f32 = std::f32::consts::PI / 180.0;

/// Where the thumb goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Thumb {
    Out,
    Across,
    Opposed,
    Along,
    Pinch,
    Cee,
    Enclosed,
}

/// One base handshape of the table.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseRow {
    /// Fingers 2–5: spread, knuckle, middle, end (fractions).
    pub fingers: [[f32; 4]; 4],
    pub thumb: Thumb,
    pub selected: hanim::Digits,
}

/// The parsed handshape table.
pub fn table() -> &'static [(BaseShape, BaseRow)] {
    static T: OnceLock<Vec<(BaseShape, BaseRow)>> = OnceLock::new();
    T.get_or_init(|| {
        parse_table(include_str!("../../data/handshapes.tsv"))
            .expect("the handshape table is valid")
    })
}

/// Parses the handshape table (see its header).
pub fn parse_table(text: &str) -> Result<Vec<(BaseShape, BaseRow)>, String> {
    let mut rows: Vec<(BaseShape, BaseRow)> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let cols: Vec<&str> = line.split_whitespace().collect();
        let err = |m: &str| format!("handshapes.tsv line {}: {m}", n + 1);
        let base = BaseShape::from_name(cols[0]).ok_or_else(|| err("unknown base"))?;
        let i = match rows.iter().position(|(b, _)| *b == base) {
            Some(i) => i,
            None => {
                rows.push((
                    base,
                    BaseRow {
                        fingers: [[f32::NAN; 4]; 4],
                        thumb: Thumb::Out,
                        selected: hanim::Digits::NONE,
                    },
                ));
                rows.len() - 1
            }
        };
        let row = &mut rows[i].1;
        match cols.get(1).copied() {
            Some("thumb") => {
                row.thumb = match cols.get(2).copied() {
                    Some("out") => Thumb::Out,
                    Some("across") => Thumb::Across,
                    Some("opposed") => Thumb::Opposed,
                    Some("along") => Thumb::Along,
                    Some("pinch") => Thumb::Pinch,
                    Some("cee") => Thumb::Cee,
                    Some("enclosed") => Thumb::Enclosed,
                    _ => return Err(err("unknown thumb position")),
                }
            }
            Some("selected") => {
                row.selected = match cols.get(2).copied() {
                    Some("-") => hanim::Digits::NONE,
                    Some(d) => hanim::Digits::parse(d).ok_or_else(|| err("bad digits"))?,
                    None => return Err(err("missing digits")),
                }
            }
            Some(d) => {
                let digit: usize = d.parse().map_err(|_| err("bad digit"))?;
                if !(2..=5).contains(&digit) || cols.len() != 6 {
                    return Err(err("expected: base digit spread knuckle middle end"));
                }
                let mut v = [0.0; 4];
                for (k, c) in cols[2..6].iter().enumerate() {
                    v[k] = c.parse::<f32>().map_err(|_| err("bad number"))?;
                    if !(-1.0..=1.0).contains(&v[k]) {
                        return Err(err("amounts are from -1 to 1"));
                    }
                }
                row.fingers[digit - 2] = v;
            }
            None => return Err(err("expected more columns")),
        }
    }
    for (b, r) in &rows {
        if r.fingers.iter().flatten().any(|x| x.is_nan()) {
            return Err(format!("handshapes.tsv: {} lacks a finger", b.name()));
        }
    }
    if rows.len() != BaseShape::ALL.len() {
        return Err(format!("handshapes.tsv has {} bases, not 12", rows.len()));
    }
    Ok(rows)
}

fn row(base: BaseShape) -> &'static BaseRow {
    &table()
        .iter()
        .find(|(b, _)| *b == base)
        .expect("every base is in the table")
        .1
}

/// What each joint of a digit chain is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    Cmc,
    Mcp,
    Pip,
    Dip,
    Other,
}

fn role(body: &Body, j: usize) -> Role {
    let Some(id) = body.skeleton.joint_ids()[j] else {
        return Role::Other;
    };
    let n = id.name();
    if n.contains("carpometacarpal") {
        Role::Cmc
    } else if n.contains("metacarpophalangeal") {
        Role::Mcp
    } else if n.contains("proximal_interphalangeal") || n.ends_with("carpal_interphalangeal_1") {
        Role::Pip
    } else if n.contains("distal_interphalangeal") {
        Role::Dip
    } else {
        Role::Other
    }
}

/// A hand's digit joints and their flexion and spread axes (neutral pose).
#[derive(Clone, Debug)]
pub struct HandRig {
    /// `(skeleton joint, digit 1–5, role)` for every digit joint, digits in order.
    pub joints: Vec<(usize, u8)>,
    roles: Vec<Role>,
    flex_axis: Vec<Vec3>,
    spread_axis: Vec<Vec3>,
    /// Index of each digit's first joint in `joints`, and one past its last.
    ranges: [(usize, usize); 5],
}

impl HandRig {
    pub fn new(body: &Body, hand: &Hand) -> HandRig {
        let mut joints = Vec::new();
        let mut roles = Vec::new();
        let mut flex_axis = Vec::new();
        let mut spread_axis = Vec::new();
        let mut ranges = [(0, 0); 5];
        let palm = hand.frame.palm;
        for (d, dg) in hand.digits.iter().enumerate() {
            let start = joints.len();
            for (k, &j) in dg.joints.iter().enumerate() {
                let p = dg.points[k];
                let next = dg.points[k + 1];
                let dir = (next - p).normalize_or(hand.frame.finger);
                let mut flex = dir.cross(palm).normalize_or(hand.frame.radial);
                let mut spread = dir.cross(hand.frame.radial).normalize_or(palm);
                if d == 0 {
                    // The thumb flexes across the palm, about an axis between the palm's
                    // normal and the hand's length.
                    flex = dir
                        .cross((palm * 0.6 - hand.frame.radial * 0.4).normalize())
                        .normalize_or(flex);
                    spread = dir.cross(palm).normalize_or(spread);
                }
                joints.push((j, d as u8 + 1));
                roles.push(role(body, j));
                flex_axis.push(flex);
                spread_axis.push(spread);
            }
            ranges[d] = (start, joints.len());
        }
        HandRig {
            joints,
            roles,
            flex_axis,
            spread_axis,
            ranges,
        }
    }

    /// The flexion axis of rig joint `i` (neutral pose).
    pub fn flex_axis(&self, i: usize) -> Vec3 {
        self.flex_axis[i]
    }

    /// The neutral hand: every digit joint at identity.
    pub fn neutral(&self) -> Vec<Quat> {
        vec![Quat::IDENTITY; self.joints.len()]
    }
}

/// Flexion per digit joint of a finger for amounts `[spread, knuckle, middle, end]`,
/// spread over the joints the avatar has.
fn finger_rotations(rig: &HandRig, d: usize, v: [f32; 4], out: &mut [Quat]) {
    let (a, b) = rig.ranges[d];
    if a == b {
        return;
    }
    let roles = &rig.roles[a..b];
    let has = |r: Role| roles.contains(&r);
    let mut knuckle = v[1] * KNUCKLE;
    let mut middle = v[2] * MIDDLE;
    let mut end = v[3] * END;
    // Joints the avatar lacks pass their flexion to the nearest one it has.
    if !has(Role::Dip) {
        middle += end * 0.7;
        end = 0.0;
    }
    if !has(Role::Pip) {
        knuckle += middle * 0.6;
        middle = 0.0;
    }
    if !has(Role::Mcp) {
        knuckle = 0.0;
    }
    for (k, r) in roles.iter().enumerate() {
        let i = a + k;
        let q = match r {
            Role::Mcp => {
                Quat::from_axis_angle(rig.flex_axis[i], knuckle)
                    * Quat::from_axis_angle(rig.spread_axis[i], v[0] * SPREAD)
            }
            Role::Pip => Quat::from_axis_angle(rig.flex_axis[i], middle),
            Role::Dip => Quat::from_axis_angle(rig.flex_axis[i], end),
            // The metacarpals of the ring and little fingers cup a closed hand a little.
            Role::Cmc if d >= 3 => {
                Quat::from_axis_angle(rig.flex_axis[i], v[1] * (d as f32 - 2.0) * 4.0 * DEG)
            }
            _ => Quat::IDENTITY,
        };
        out[i] = q;
    }
}

/// Hand-local forward kinematics of one digit: positions of its joints and tip relative
/// to the neutral skeleton (wrist at its neutral centre, unrotated).
fn digit_fk(
    body: &Body,
    hand: &Hand,
    rig: &HandRig,
    d: usize,
    rot: &[Quat],
) -> (Vec<Vec3>, Vec<Quat>, Vec3) {
    let dg = &hand.digits[d];
    let (a, _) = rig.ranges[d];
    let c = body.skeleton.centres();
    let mut pos = Vec::with_capacity(dg.joints.len());
    let mut wrot = Vec::with_capacity(dg.joints.len());
    let mut parent_pos = c[hand.chain.wrist];
    let mut parent_rot = Quat::IDENTITY;
    let mut parent_c = c[hand.chain.wrist];
    for (k, &j) in dg.joints.iter().enumerate() {
        let p = parent_pos + parent_rot * (c[j] - parent_c);
        let r = parent_rot * rot[a + k];
        pos.push(p);
        wrot.push(r);
        parent_pos = p;
        parent_rot = r;
        parent_c = c[j];
    }
    let tip = parent_pos + parent_rot * (*dg.points.last().unwrap() - parent_c);
    (pos, wrot, tip)
}

/// The posed tip and palm-side normal of a digit's end (hand-local).
fn tip_and_pad(body: &Body, hand: &Hand, rig: &HandRig, d: usize, rot: &[Quat]) -> (Vec3, Vec3) {
    let (_, wrot, tip) = digit_fk(body, hand, rig, d, rot);
    let last = wrot.last().copied().unwrap_or(Quat::IDENTITY);
    (tip, last * hand.frame.palm)
}

fn middle_of_phalanx(body: &Body, hand: &Hand, rig: &HandRig, d: usize, rot: &[Quat]) -> Vec3 {
    let (pos, _, tip) = digit_fk(body, hand, rig, d, rot);
    match pos.len() {
        0 => tip,
        1 => pos[0].lerp(tip, 0.5),
        n => {
            let a = pos[n.saturating_sub(2).max(1).min(n - 1)];
            let b = if n >= 3 { pos[n - 1] } else { tip };
            a.lerp(b, 0.5)
        }
    }
}

/// Places the thumb tip at `target` (hand-local) with a damped CCD over its joints,
/// within their limits.
fn thumb_ccd(
    body: &Body,
    hand: &Hand,
    rig: &HandRig,
    rot: &mut [Quat],
    target: Vec3,
    limits: Option<&LimitTable>,
) {
    let (a, b) = rig.ranges[0];
    if b - a == 0 {
        return;
    }
    for _ in 0..16 {
        for k in (0..b - a).rev() {
            let (pos, wrot, tip) = digit_fk(body, hand, rig, 0, rot);
            let p = pos[k];
            let v1 = tip - p;
            let v2 = target - p;
            if v1.length_squared() < 1e-10 || v2.length_squared() < 1e-10 {
                continue;
            }
            let mut delta = Quat::from_rotation_arc(v1.normalize(), v2.normalize());
            // Damping: at most 25° a step.
            let (axis, angle) = delta.to_axis_angle();
            if angle > 25.0 * DEG {
                delta = Quat::from_axis_angle(axis, 25.0 * DEG);
            }
            let parent = if k == 0 { Quat::IDENTITY } else { wrot[k - 1] };
            let mut local = (parent.inverse() * delta * parent * rot[a + k]).normalize();
            if let Some(l) = limits.and_then(|l| {
                body.skeleton.joint_ids()[rig.joints[a + k].0].and_then(|id| l.get(id))
            }) {
                if let Some((q, _)) = l.clamp(local) {
                    local = q;
                }
            }
            rot[a + k] = local;
        }
        let (_, _, tip) = digit_fk(body, hand, rig, 0, rot);
        if (tip - target).length() < 0.002 {
            break;
        }
    }
}

fn bend_amounts(b: Bend) -> [f32; 3] {
    b.0
}

/// The digit-joint rotations (in [`HandRig::joints`] order) of a handshape on this hand.
pub fn pose(
    body: &Body,
    hand: &Hand,
    rig: &HandRig,
    shape: &ShapeSpec,
    limits: Option<&LimitTable>,
) -> Vec<Quat> {
    let mut out = single(body, hand, rig, shape, limits);
    if let Some(second) = &shape.between {
        let other = single(body, hand, rig, second, limits);
        for (q, o) in out.iter_mut().zip(other) {
            *q = q.slerp(o, 0.5).normalize();
        }
    }
    out
}

fn single(
    body: &Body,
    hand: &Hand,
    rig: &HandRig,
    shape: &ShapeSpec,
    limits: Option<&LimitTable>,
) -> Vec<Quat> {
    let base = row(shape.base);
    let mut rot = rig.neutral();
    // The selected fingers: the base's, or the special ones in their place.
    let selected = if shape.special.is_empty() {
        base.selected
    } else {
        shape.special
    };
    let closed = [0.0, 1.0, 1.0, 0.85];
    for d in 1..5usize {
        let digit = d as u8 + 1;
        let mut v = base.fingers[d - 1];
        if !shape.special.is_empty() && base.selected != shape.special {
            // Special fingers take the role of the base's selected ones: a selected finger
            // takes the first selected finger's form, the others close.
            if selected.contains(digit) {
                let model = base.selected.first().unwrap_or(2);
                let mut m = base.fingers[model as usize - 2];
                // Spread keeps its direction relative to the group.
                if selected.len() >= 2 {
                    let rank = selected.iter().position(|x| x == digit).unwrap_or(0) as f32;
                    m[0] = 0.5 - rank * 0.5;
                } else {
                    m[0] = 0.0;
                }
                v = m;
            } else if base.selected.contains(digit)
                || matches!(shape.base, BaseShape::Flat | BaseShape::Finger2345)
            {
                v = closed;
            }
        }
        let bend = shape.bends[d].or_else(|| {
            if selected.contains(digit) && !shape.exempt.contains(digit) {
                shape.main_bend
            } else {
                None
            }
        });
        if let Some(b) = bend {
            let [kn, mi, en] = bend_amounts(b);
            v[1] = kn;
            v[2] = mi;
            v[3] = en;
        }
        if shape.successive {
            v[1] = (v[1] + 0.15 * (d as f32 - 1.0)).min(1.0);
        }
        if let Some(CeeOpening::Slack) = shape.cee_opening {
            if matches!(
                shape.base,
                BaseShape::Cee12 | BaseShape::CeeAll | BaseShape::Cee12Open
            ) && selected.contains(digit)
            {
                v[1] *= 0.6;
                v[2] *= 0.7;
            }
        }
        finger_rotations(rig, d, v, &mut rot);
    }
    if let Some((a, b, _)) = shape.contact_pair {
        // Two fingers touch: the second leans onto the first (crossed for middle on index).
        for (digit, toward) in [(b, a), (a, b)] {
            if (2..=5).contains(&digit) && (2..=5).contains(&toward) {
                let d = digit as usize - 1;
                let (s, e) = rig.ranges[d];
                if let Some(i) = (s..e).find(|&i| rig.roles[i] == Role::Mcp) {
                    let dir = if toward < digit { 1.0 } else { -1.0 };
                    rot[i] *= Quat::from_axis_angle(rig.spread_axis[i], dir * 10.0 * DEG);
                }
            }
        }
    }
    // The thumb.
    let thumb = match shape.thumb {
        Some(ThumbPos::Out) => Thumb::Out,
        Some(ThumbPos::Across) => Thumb::Across,
        Some(ThumbPos::Opposed) => match base.thumb {
            Thumb::Pinch | Thumb::Cee => base.thumb,
            _ => Thumb::Opposed,
        },
        None => base.thumb,
    };
    let thumb = if shape.thumb_enclosed {
        Thumb::Enclosed
    } else {
        thumb
    };
    if shape.bends[0].is_some() || !hand.digits[0].joints.is_empty() {
        place_thumb(body, hand, rig, &mut rot, thumb, shape, selected, limits);
    }
    if let Some(b) = shape.bends[0] {
        // A bend written for the thumb itself.
        let (s, e) = rig.ranges[0];
        let [kn, mi, en] = bend_amounts(b);
        let amounts = [kn * 40.0 * DEG, mi * 50.0 * DEG, en * 70.0 * DEG];
        for (k, i) in (s..e).enumerate() {
            rot[i] *= Quat::from_axis_angle(rig.flex_axis[i], amounts[k.min(2)]);
        }
    }
    rot
}

#[allow(clippy::too_many_arguments)]
fn place_thumb(
    body: &Body,
    hand: &Hand,
    rig: &HandRig,
    rot: &mut [Quat],
    thumb: Thumb,
    shape: &ShapeSpec,
    selected: hanim::Digits,
    limits: Option<&LimitTable>,
) {
    let f = hand.frame;
    let c = body.skeleton.centres();
    let dg = &hand.digits[0];
    if dg.joints.is_empty() {
        return;
    }
    let thumb_len: f32 = dg.points.windows(2).map(|w| (w[1] - w[0]).length()).sum();
    let r = hand.digits[1].radius.max(0.004);
    let knuckle = |d: usize| -> Vec3 {
        let p = &hand.digits[d - 1].points;
        p[p.len().saturating_sub(4)]
    };
    let wrist = c[hand.chain.wrist];
    let palm_centre = wrist.lerp((knuckle(2) + knuckle(5)) * 0.5, 0.55);
    let opposite = shape
        .opposed
        .filter(|d| (2..=5).contains(d))
        .map(|d| d as usize - 1);
    let target = match thumb {
        Thumb::Out => {
            knuckle(2)
                + f.radial * 0.9 * thumb_len
                + f.finger * 0.25 * thumb_len
                + f.palm * 0.15 * thumb_len
        }
        Thumb::Along => {
            let p = &hand.digits[1].points;
            let pip = p[p.len().saturating_sub(3)];
            knuckle(2).lerp(pip, 0.6) + f.radial * (r * 2.0) + f.palm * (r * 0.6)
        }
        Thumb::Across => {
            // Over the curled fingers' middle phalanges, or across the palm.
            let curled: Vec<usize> = [2usize, 1, 3, 4]
                .into_iter()
                .filter(|&d| !selected.contains(d as u8 + 1) || shape.base == BaseShape::Fist)
                .take(2)
                .collect();
            if curled.len() >= 2 && shape.base != BaseShape::Flat {
                let a = middle_of_phalanx(body, hand, rig, curled[0], rot);
                let b = middle_of_phalanx(body, hand, rig, curled[1], rot);
                (a + b) * 0.5 + f.palm * (r * 1.6)
            } else {
                knuckle(4) + f.palm * (r * 1.8) - f.finger * (0.1 * thumb_len)
            }
        }
        Thumb::Opposed => {
            palm_centre + f.palm * (hand.width * 0.55) + f.finger * (0.25 * hand.length)
                - f.radial * (0.1 * hand.width)
        }
        Thumb::Enclosed => palm_centre + f.palm * (r * 0.8) - f.radial * (hand.width * 0.1),
        Thumb::Pinch => {
            let fingers: Vec<usize> = match opposite {
                Some(d) => vec![d],
                None => selected
                    .iter()
                    .filter(|&d| d >= 2)
                    .map(|d| d as usize - 1)
                    .collect(),
            };
            let fingers = if fingers.is_empty() { vec![1] } else { fingers };
            let mut t = Vec3::ZERO;
            for &d in &fingers {
                let (tip, pad) = tip_and_pad(body, hand, rig, d, rot);
                t += tip + pad * r * 1.6 - (tip - knuckle(d + 1)).normalize_or(f.finger) * r * 0.8;
            }
            t / fingers.len() as f32
        }
        Thumb::Cee => {
            let d = opposite.unwrap_or(1);
            let (tip, pad) = tip_and_pad(body, hand, rig, d, rot);
            let gap = match shape.cee_opening {
                Some(CeeOpening::Tight) => 0.2,
                Some(CeeOpening::Slack) => 0.5,
                None => 0.35,
            } * hand.length;
            tip + pad * gap
        }
    };
    thumb_ccd(body, hand, rig, rot, target, limits);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_complete() {
        assert_eq!(table().len(), 12);
        assert!(parse_table("fist 2 0 1 1").is_err());
        assert!(parse_table("nonsense 2 0 1 1 1").is_err());
    }
}
