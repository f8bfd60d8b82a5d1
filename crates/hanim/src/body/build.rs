//! Building a [`Body`] from a skeleton, the file's own sites and, where the avatar has
//! meshes, its surface.
//!
//! Each body location is found in this order: a Site node of the file with the H-Anim
//! feature point the location is defined by; the H-Anim default feature point, carried by
//! its joint and scaled to the avatar; a point derived from other sites and joint centres.
//! Where a [`SurfaceProbe`] is given, points are then moved onto the avatar's skin along
//! the location's outward direction (a ray from outside), so a hand touching "the chin"
//! touches this avatar's chin.  The rules are listed in `docs/sigml.md`.

use super::head_fit::HeadFit;
use super::volume::{Capsule, RadialBall, RadialStack, Volumes, AROUND, LATITUDES};
use super::*;
use crate::tables::{JOINTS, SEGMENTS, SITES};
use crate::JointId;

/// A group of an avatar's geometry, for surface queries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ProbePart {
    /// Skull and face (skullbase and the joints below it).
    Head,
    /// The cervical vertebrae.
    Neck,
    /// Pelvis, spine, shoulder girdle.
    Torso,
    /// Upper arm and forearm of one side.
    Arm(BodySide),
    /// Wrist, palm and digits of one side.
    Hand(BodySide),
}

/// Ray queries on an avatar's neutral-pose surface.
pub trait SurfaceProbe {
    /// The first surface of `part` met by the ray from `origin` along the unit vector `dir`
    /// within `max` metres: `(distance, unit normal facing the ray's origin)`.
    fn cast(&self, part: ProbePart, origin: Vec3, dir: Vec3, max: f32) -> Option<(f32, Vec3)>;
}

/// What a body is built from.
pub struct BodyInput<'a> {
    pub skeleton: &'a Skeleton,
    /// The file's Site nodes: `(name as written, skeleton joint, neutral position)`.
    pub sites: &'a [(&'a str, usize, Vec3)],
    /// The avatar's surface, when it has geometry.
    pub probe: Option<&'a dyn SurfaceProbe>,
}

/// A point with where it came from.
#[derive(Clone, Debug)]
struct Found {
    joint: usize,
    position: Vec3,
    source: SiteSource,
    from: String,
}

/// Normalises a file's site name to an H-Anim feature-point name (`l_tragion_pt`,
/// `Joe_l_tragion`, `hanim_sellion` → `l_tragion`, `sellion`).
fn site_key(name: &str) -> String {
    let mut s = name.to_ascii_lowercase();
    for suffix in ["_pt", "_site", "_loc", "_feature"] {
        if let Some(t) = s.strip_suffix(suffix) {
            s = t.to_string();
        }
    }
    for prefix in ["hanim_", "humanoid_"] {
        if let Some(t) = s.strip_prefix(prefix) {
            s = t.to_string();
        }
    }
    if SITES.iter().any(|x| x.name == s) {
        return s;
    }
    // A model-name prefix (`Joe_l_tragion`): keep the longest known suffix.
    let mut best = s.clone();
    for (i, c) in s.char_indices() {
        if c == '_' {
            let tail = &s[i + 1..];
            if SITES
                .iter()
                .any(|x| x.name == tail || x.aliases.contains(&tail))
            {
                best = tail.to_string();
                break;
            }
        }
    }
    if let Some(x) = SITES.iter().find(|x| x.aliases.contains(&best.as_str())) {
        return x.name.to_string();
    }
    best
}

struct Ctx<'a> {
    sk: &'a Skeleton,
    file: Vec<(String, usize, Vec3)>,
    probe: Option<&'a dyn SurfaceProbe>,
    /// Avatar size relative to the H-Anim default body (for default feature points).
    scale: f32,
    hand_scale: [f32; 2],
    /// The default head fitted to this avatar's head surface.
    head_fit: Option<HeadFit>,
}

impl Ctx<'_> {
    fn joint(&self, name: &str) -> Option<usize> {
        self.sk.find(name)
    }

    fn centre(&self, name: &str) -> Option<Vec3> {
        self.joint(name).map(|j| self.sk.centres()[j])
    }

    /// The nearest joint of the skeleton at or above the H-Anim joint `id`.
    fn present_ancestor(&self, id: JointId) -> Option<usize> {
        std::iter::successors(Some(id), |j| j.parent()).find_map(|j| self.sk.index_of(j))
    }

    /// An H-Anim feature point: from the file, else the scaled default.
    fn hanim_site(&self, name: &str) -> Option<Found> {
        if let Some((n, j, p)) = self.file.iter().find(|(n, _, _)| n == name) {
            return Some(Found {
                joint: *j,
                position: *p,
                source: SiteSource::File,
                from: n.clone(),
            });
        }
        let info = SITES.iter().find(|s| s.name == name)?;
        let pos = Vec3::from(info.position?);
        let seg = SEGMENTS.iter().find(|s| s.name == info.segment)?;
        let seg_joint = JointId::from_index(seg.joint as usize)?;
        let j = self.present_ancestor(seg_joint)?;
        let id = self.sk.joint_ids()[j]?;
        let default_centre = Vec3::from(JOINTS[id.index()].centre);
        if let (Some(fit), "skull" | "jaw") = (&self.head_fit, info.segment) {
            return Some(Found {
                joint: j,
                position: fit.map(pos),
                source: SiteSource::HanimDefault,
                from: format!("{name} (head fit)"),
            });
        }
        let scale = if name.contains("dactylion") || name.contains("carpal_distal_phalanx") {
            if name.starts_with("l_") {
                self.hand_scale[1]
            } else {
                self.hand_scale[0]
            }
        } else {
            self.scale
        };
        Some(Found {
            joint: j,
            position: self.sk.centres()[j] + (pos - default_centre) * scale,
            source: SiteSource::HanimDefault,
            from: name.to_string(),
        })
    }

    /// Moves `p` onto the surface of `part` along `normal` (a ray from outside toward
    /// it), when the surface is within `reach` of the estimate.
    fn snap(&self, part: ProbePart, p: Vec3, normal: Vec3, reach: f32) -> (Vec3, bool) {
        let Some(probe) = self.probe else {
            return (p, false);
        };
        let start = p + normal * 0.3;
        match probe.cast(part, start, -normal, 0.3 + reach) {
            Some((d, _)) if (d - 0.3).abs() <= reach => (start - normal * d, true),
            _ => (p, false),
        }
    }

    /// The farthest joint-centre height (for the stature).
    fn top(&self) -> f32 {
        self.sk
            .centres()
            .iter()
            .map(|c| c.y)
            .fold(f32::NEG_INFINITY, f32::max)
    }
}

/// The default head fitted to the avatar's head surface, when the head has geometry (the
/// file's own head sites are used as they are; the fit places the others).
fn head_fit(ctx: &Ctx) -> Option<HeadFit> {
    let probe = ctx.probe?;
    let skull = ctx.centre("skullbase")?;
    let eyes = ctx
        .centre("l_eyeball_joint")
        .zip(ctx.centre("r_eyeball_joint"));
    HeadFit::measure(probe, skull, ctx.scale, eyes)
}

fn default_centre(name: &str) -> Vec3 {
    let id = JointId::from_name(name).expect("H-Anim joint");
    Vec3::from(JOINTS[id.index()].centre)
}

impl Body {
    /// Builds the body of a skeleton with the given sites and surface.
    pub fn build(input: &BodyInput<'_>) -> Body {
        let sk = input.skeleton;
        let file: Vec<(String, usize, Vec3)> = input
            .sites
            .iter()
            .filter(|(_, j, p)| *j < sk.len() && p.is_finite())
            .map(|(n, j, p)| (site_key(n), *j, *p))
            .collect();
        // Body scale from the root-to-skullbase distance (the stature without the legs is
        // what notation sites depend on), falling back to the shoulder width.
        let mut ctx = Ctx {
            sk,
            file,
            probe: input.probe,
            scale: 1.0,
            hand_scale: [1.0, 1.0],
            head_fit: None,
        };
        let spine = |c: &Ctx| -> Option<f32> {
            let root = c
                .centre("humanoid_root")
                .or_else(|| c.centre("sacroiliac"))?;
            let head = c.centre("skullbase")?;
            Some(
                (head - root).length()
                    / (default_centre("skullbase") - default_centre("humanoid_root")).length(),
            )
        };
        let shoulders = |c: &Ctx| -> Option<f32> {
            let l = c.centre("l_shoulder")?;
            let r = c.centre("r_shoulder")?;
            Some(
                (l - r).length()
                    / (default_centre("l_shoulder") - default_centre("r_shoulder")).length(),
            )
        };
        ctx.scale = spine(&ctx)
            .or_else(|| shoulders(&ctx))
            .filter(|s| s.is_finite() && *s > 0.05 && *s < 20.0)
            .unwrap_or(1.0);
        ctx.head_fit = head_fit(&ctx);
        for side in [BodySide::Right, BodySide::Left] {
            let p = side.prefix();
            let w = ctx.centre(&format!("{p}wrist"));
            let m = ctx
                .centre(&format!("{p}metacarpophalangeal_3"))
                .or_else(|| ctx.centre(&format!("{p}metacarpophalangeal_2")));
            let s = match (w, m) {
                (Some(w), Some(m)) => {
                    let dw = default_centre(&format!("{p}wrist"));
                    let dm = default_centre(&format!("{p}metacarpophalangeal_3"));
                    (w - m).length() / (dw - dm).length()
                }
                _ => ctx.scale,
            };
            ctx.hand_scale[side.index()] = if s.is_finite() && s > 0.05 && s < 20.0 {
                s
            } else {
                ctx.scale
            };
        }

        let hands = [
            build_hand(&ctx, BodySide::Right),
            build_hand(&ctx, BodySide::Left),
        ];
        let measures = measures(&ctx, &hands);
        let torso_joint = [
            "vt6",
            "vt4",
            "vt1",
            "vl1",
            "vl3",
            "vl5",
            "sacroiliac",
            "humanoid_root",
        ]
        .iter()
        .find_map(|n| ctx.joint(n))
        .or_else(|| hands[0].chain.clavicle.and_then(|c| sk.parent(c)))
        .or_else(|| sk.parent(hands[0].chain.shoulder))
        .unwrap_or(0);
        let head_joint = ctx
            .joint("skullbase")
            .or_else(|| ctx.joint("vc2"))
            .or_else(|| ctx.joint("vc4"))
            .unwrap_or(torso_joint);
        let sites = body_sites(&ctx, &measures, torso_joint, head_joint, &hands);
        let volumes = volumes(&ctx, &measures, &sites, torso_joint, head_joint);
        Body {
            skeleton: sk.clone(),
            sites,
            hands,
            measures,
            volumes,
            torso_joint,
            head_joint,
        }
    }
}

fn measures(ctx: &Ctx, hands: &[Hand; 2]) -> Measures {
    let mut upper = 0.0;
    let mut fore = 0.0;
    for h in hands {
        let c = ctx.sk.centres();
        upper += (c[h.chain.elbow] - c[h.chain.shoulder]).length() * 0.5;
        fore += (c[h.chain.wrist] - c[h.chain.elbow]).length() * 0.5;
    }
    let shoulder_width = (ctx.sk.centres()[hands[0].chain.shoulder]
        - ctx.sk.centres()[hands[1].chain.shoulder])
        .length();
    let s = ctx.scale;
    let head_width = match (ctx.hanim_site("l_tragion"), ctx.hanim_site("r_tragion")) {
        (Some(l), Some(r)) => (l.position - r.position).length() + 0.02 * s,
        _ => 0.155 * s,
    };
    let head_height = match (
        ctx.hanim_site("skull_vertex"),
        ctx.hanim_site("supramenton"),
    ) {
        (Some(v), Some(m)) => (v.position.y - m.position.y) + 0.03 * s,
        _ => 0.24 * s,
    };
    let lowest = ctx
        .sk
        .centres()
        .iter()
        .map(|c| c.y)
        .fold(f32::INFINITY, f32::min);
    let top = ctx
        .hanim_site("skull_vertex")
        .map(|v| v.position.y)
        .unwrap_or(ctx.top() + 0.1 * s);
    Measures {
        arm_length: upper + fore,
        upper_arm: upper,
        forearm: fore,
        shoulder_width,
        head_height,
        head_width,
        hand_length: (hands[0].length + hands[1].length) * 0.5,
        stature: (top - lowest.min(top - 0.5 * s)).max(0.1),
    }
}

// ---------------------------------------------------------------------------------------
// Hands

const FINGER_JOINTS: [[&str; 4]; 4] = [
    [
        "carpometacarpal_2",
        "metacarpophalangeal_2",
        "carpal_proximal_interphalangeal_2",
        "carpal_distal_interphalangeal_2",
    ],
    [
        "carpometacarpal_3",
        "metacarpophalangeal_3",
        "carpal_proximal_interphalangeal_3",
        "carpal_distal_interphalangeal_3",
    ],
    [
        "carpometacarpal_4",
        "metacarpophalangeal_4",
        "carpal_proximal_interphalangeal_4",
        "carpal_distal_interphalangeal_4",
    ],
    [
        "carpometacarpal_5",
        "metacarpophalangeal_5",
        "carpal_proximal_interphalangeal_5",
        "carpal_distal_interphalangeal_5",
    ],
];
const THUMB_JOINTS: [&str; 3] = [
    "carpometacarpal_1",
    "metacarpophalangeal_1",
    "carpal_interphalangeal_1",
];

/// The H-Anim default position, relative to the wrist, of a digit's joints and tip, for
/// avatars that lack them (scaled by the hand size).
fn default_digit_points(side: BodySide, digit: u8) -> Vec<Vec3> {
    let p = side.prefix();
    let w = default_centre(&format!("{p}wrist"));
    let mut pts: Vec<Vec3> = if digit == 1 {
        THUMB_JOINTS
            .iter()
            .map(|n| default_centre(&format!("{p}{n}")) - w)
            .collect()
    } else {
        FINGER_JOINTS[digit as usize - 2]
            .iter()
            .map(|n| default_centre(&format!("{p}{n}")) - w)
            .collect()
    };
    let tip = SITES
        .iter()
        .find(|s| s.name == format!("{p}carpal_distal_phalanx_{digit}"))
        .and_then(|s| s.position)
        .map(|t| Vec3::from(t) - w);
    let last = *pts.last().unwrap();
    let prev = pts[pts.len() - 2];
    pts.push(tip.unwrap_or(last + (last - prev) * 0.9));
    pts
}

fn build_hand(ctx: &Ctx, side: BodySide) -> Hand {
    let p = side.prefix();
    let sk = ctx.sk;
    let c = sk.centres();
    let find = |n: &str| ctx.joint(&format!("{p}{n}"));
    let wrist = find("wrist").or_else(|| find("radiocarpal")).unwrap_or(0);
    let elbow = find("elbow").or_else(|| sk.parent(wrist)).unwrap_or(0);
    let shoulder = find("shoulder").or_else(|| sk.parent(elbow)).unwrap_or(0);
    let clavicle = find("sternoclavicular");
    let chain = ArmChain {
        clavicle,
        shoulder,
        elbow,
        wrist,
    };
    let wc = c[wrist];
    let hs = ctx.hand_scale[side.index()];

    // Digits: the joints the skeleton has, the tip from a file site, the surface or the
    // proportions of the default hand.
    let mut has_fingers = false;
    let digits: [DigitChain; 5] = std::array::from_fn(|i| {
        let digit = i as u8 + 1;
        let names: Vec<&str> = if digit == 1 {
            THUMB_JOINTS.to_vec()
        } else {
            FINGER_JOINTS[i - 1].to_vec()
        };
        let joints: Vec<usize> = names.iter().filter_map(|n| find(n)).collect();
        let defaults = default_digit_points(side, digit);
        if joints.len() >= 2 {
            has_fingers = true;
        }
        let mut points: Vec<Vec3> = joints.iter().map(|&j| c[j]).collect();
        // Tip: a file site, else extend the last phalanx.
        let tip_name = format!("{p}carpal_distal_phalanx_{digit}");
        let file_tip = ctx
            .file
            .iter()
            .find(|(n, _, _)| *n == tip_name)
            .map(|(_, _, p)| *p);
        let tip = match (file_tip, points.len()) {
            (Some(t), _) => t,
            (None, n) if n >= 2 => {
                let last = points[n - 1];
                let prev = points[n - 2];
                let dir = (last - prev).normalize_or(Vec3::NEG_Y);
                // How many phalanges lie beyond the last joint the avatar has.
                let missing = (defaults.len() - 1).saturating_sub(n) as f32;
                let seg = (last - prev).length();
                let mut len = seg * (0.9 + 0.8 * missing);
                // The surface along the finger tells the real length.
                if let Some(probe) = ctx.probe {
                    if let Some((d, _)) = probe.cast(
                        ProbePart::Hand(side),
                        last + dir * (len * 2.0 + 0.02),
                        -dir,
                        len * 2.0 + 0.02,
                    ) {
                        let l = len * 2.0 + 0.02 - d;
                        if l > seg * 0.3 && l < seg * 3.5 {
                            len = l;
                        }
                    }
                }
                last + dir * len
            }
            _ => wc + *defaults.last().unwrap() * hs,
        };
        if points.is_empty() {
            points = defaults[..defaults.len() - 1]
                .iter()
                .map(|d| wc + *d * hs)
                .collect();
        }
        points.push(tip);
        DigitChain {
            joints,
            points,
            radius: 0.0,
        }
    });

    // The hand's axes.
    let mcp = |d: usize| -> Vec3 {
        let dg = &digits[d - 1];
        if d == 1 {
            dg.points[0]
        } else if dg.points.len() >= 3 {
            // carpometacarpal, metacarpophalangeal, …: the knuckle is the second joint when
            // the avatar has the carpometacarpal joint.
            let names_present = dg.joints.len();
            if names_present >= 4 {
                dg.points[1]
            } else {
                dg.points[0]
            }
        } else {
            dg.points[0]
        }
    };
    let knuckle = |d: usize| -> Vec3 {
        let dg = &digits[d - 1];
        let idx = dg
            .joints
            .iter()
            .position(|&j| {
                sk.joint_ids()[j].is_some_and(|id| id.name().contains("metacarpophalangeal"))
            })
            .unwrap_or(0);
        if dg.joints.is_empty() {
            mcp(d)
        } else {
            dg.points[idx]
        }
    };
    let mut finger = (knuckle(3) - wc).normalize_or(Vec3::NEG_Y);
    if !finger.is_finite() || finger.length_squared() < 0.5 {
        finger = Vec3::NEG_Y;
    }
    let across = knuckle(2) - knuckle(5);
    let mut radial = (across - finger * across.dot(finger)).normalize_or(Vec3::Z);
    if radial.length_squared() < 0.5 {
        radial = Vec3::Z;
    }
    let palm = (finger.cross(radial) * side.sign()).normalize_or(Vec3::X * -side.sign());
    let frame = HandFrame {
        finger,
        palm,
        radial,
    };
    let length = (digits[2].points.last().copied().unwrap() - wc)
        .length()
        .max(0.05 * ctx.scale);
    let width = (knuckle(2) - knuckle(5)).length().max(length * 0.35);

    // Thickness of each digit: the surface, else from the hand's length.
    let mut digits = digits;
    for (i, dg) in digits.iter_mut().enumerate() {
        let base = if i == 0 { 0.052 } else { 0.044 } * length;
        let mut r = base;
        if let (Some(probe), true) = (ctx.probe, dg.points.len() >= 2) {
            let a = dg.points[dg.points.len() - 2];
            let b = dg.points[dg.points.len() - 1];
            let mid = a.lerp(b, 0.4);
            let mut found = Vec::new();
            for dir in [palm, -palm] {
                if let Some((d, _)) =
                    probe.cast(ProbePart::Hand(side), mid + dir * 0.05, -dir, 0.05)
                {
                    let t = 0.05 - d;
                    if t > 0.002 && t < base * 2.5 {
                        found.push(t);
                    }
                }
            }
            if !found.is_empty() {
                r = found.iter().sum::<f32>() / found.len() as f32;
            }
        }
        dg.radius = r;
    }

    let sites = hand_sites(ctx, side, &chain, &digits, &frame, length, width);
    Hand {
        side,
        chain,
        digits,
        frame,
        sites,
        length,
        width,
        has_fingers,
    }
}

#[allow(clippy::too_many_arguments)]
fn hand_sites(
    ctx: &Ctx,
    side: BodySide,
    chain: &ArmChain,
    digits: &[DigitChain; 5],
    frame: &HandFrame,
    length: f32,
    width: f32,
) -> Vec<HandSite> {
    let c = ctx.sk.centres();
    let wc = c[chain.wrist];
    let mut out = Vec::new();
    let face_dir = |face: Face| -> Vec3 {
        match face {
            Face::Palmar => frame.palm,
            Face::Dorsal => -frame.palm,
            Face::Right => {
                if side == BodySide::Right {
                    -frame.radial
                } else {
                    frame.radial
                }
            }
            Face::Left => {
                if side == BodySide::Right {
                    frame.radial
                } else {
                    -frame.radial
                }
            }
        }
    };
    let faces = [Face::Palmar, Face::Dorsal, Face::Right, Face::Left];
    let probe_hand = |p: Vec3, dir: Vec3, reach: f32| -> Vec3 {
        ctx.snap(ProbePart::Hand(side), p, dir, reach).0
    };
    for (i, dg) in digits.iter().enumerate() {
        let digit = i as u8 + 1;
        let n = dg.points.len();
        let joint_of = |k: usize| -> usize {
            if dg.joints.is_empty() {
                chain.wrist
            } else {
                dg.joints[k.min(dg.joints.len() - 1)]
            }
        };
        let tip = dg.points[n - 1];
        let last = dg.points[n - 2];
        let tip_joint = joint_of(dg.joints.len().saturating_sub(1));
        let dir = (tip - last).normalize_or(frame.finger);
        let r = dg.radius;
        out.push(HandSite {
            part: HandPart::Tip,
            digit,
            face: None,
            joint: tip_joint,
            position: tip,
            normal: dir,
        });
        let mid_last = last.lerp(tip, 0.55);
        let nail = probe_hand(mid_last - frame.palm * r, -frame.palm, r);
        let pad = probe_hand(mid_last + frame.palm * r, frame.palm, r);
        out.push(HandSite {
            part: HandPart::Nail,
            digit,
            face: None,
            joint: tip_joint,
            position: nail,
            normal: -frame.palm,
        });
        out.push(HandSite {
            part: HandPart::Pad,
            digit,
            face: None,
            joint: tip_joint,
            position: pad,
            normal: frame.palm,
        });
        for face in faces {
            let fd = face_dir(face);
            out.push(HandSite {
                part: HandPart::Tip,
                digit,
                face: Some(face),
                joint: tip_joint,
                position: probe_hand(last.lerp(tip, 0.8) + fd * r, fd, r),
                normal: fd,
            });
        }
        // Middle joint: the proximal interphalangeal joint (the thumb's metacarpophalangeal).
        // Base: the knuckle (the thumb's carpometacarpal).
        let (mid_k, base_k) = if digit == 1 {
            (n.saturating_sub(3).max(1).min(n - 2), 0)
        } else {
            (n.saturating_sub(3), n.saturating_sub(4))
        };
        for (part, k) in [(HandPart::MidJoint, mid_k), (HandPart::Base, base_k)] {
            let at = dg.points[k.min(n - 2)];
            let j = if part == HandPart::Base {
                // The knuckle does not move with the finger it is the base of.
                dg.joints
                    .get(k)
                    .and_then(|&j| ctx.sk.parent(j))
                    .unwrap_or(chain.wrist)
            } else {
                joint_of(k)
            };
            for face in faces {
                let fd = face_dir(face);
                out.push(HandSite {
                    part,
                    digit,
                    face: Some(face),
                    joint: j,
                    position: probe_hand(at + fd * r * 1.1, fd, r),
                    normal: fd,
                });
            }
            let default = if part == HandPart::MidJoint {
                Face::Dorsal
            } else {
                Face::Palmar
            };
            let fd = face_dir(default);
            out.push(HandSite {
                part,
                digit,
                face: None,
                joint: j,
                position: probe_hand(at + fd * r * 1.1, fd, r),
                normal: fd,
            });
        }
    }
    // Whole-hand parts.
    let k2 = digits[1].points[digits[1].points.len().saturating_sub(4)];
    let k5 = digits[4].points[digits[4].points.len().saturating_sub(4)];
    let knuckles = (k2 + k5) * 0.5;
    let palm_centre = wc.lerp(knuckles, 0.55);
    let thick = 0.11 * length;
    let palm_pt = probe_hand(palm_centre + frame.palm * thick, frame.palm, thick);
    let back_pt = probe_hand(palm_centre - frame.palm * thick, -frame.palm, thick);
    let w = chain.wrist;
    let mut add = |part, position, normal| {
        out.push(HandSite {
            part,
            digit: 0,
            face: None,
            joint: w,
            position,
            normal,
        })
    };
    add(HandPart::Palm, palm_pt, frame.palm);
    add(HandPart::HandBack, back_pt, -frame.palm);
    let ts = probe_hand(
        wc.lerp(k2, 0.8) + frame.radial * width * 0.5,
        frame.radial,
        width * 0.4,
    );
    add(HandPart::ThumbSide, ts, frame.radial);
    let ps = probe_hand(
        wc.lerp(k5, 0.55) - frame.radial * width * 0.5,
        -frame.radial,
        width * 0.4,
    );
    add(HandPart::PinkySide, ps, -frame.radial);
    let ball_dir = (frame.palm + frame.radial * 0.5).normalize();
    let ball = probe_hand(
        wc.lerp(k2, 0.3) + frame.radial * width * 0.25 + frame.palm * thick,
        ball_dir,
        thick,
    );
    add(HandPart::ThumbBall, ball, ball_dir);
    let wback = wc - frame.palm * thick * 0.9 - frame.finger * 0.01 * ctx.scale;
    add(
        HandPart::WristBack,
        probe_hand(wback, -frame.palm, thick),
        -frame.palm,
    );
    let wpulse = wc + frame.palm * thick * 0.9 - frame.finger * 0.01 * ctx.scale;
    add(
        HandPart::WristPulse,
        probe_hand(wpulse, frame.palm, thick),
        frame.palm,
    );
    out
}

// ---------------------------------------------------------------------------------------
// Body locations

fn body_sites(
    ctx: &Ctx,
    m: &Measures,
    torso: usize,
    head: usize,
    hands: &[Hand; 2],
) -> Vec<BodySite> {
    let s = ctx.scale;
    let sk = ctx.sk;
    let c = sk.centres();
    let mut out: Vec<BodySite> = Vec::new();
    let jaw = ctx.joint("temporomandibular").unwrap_or(head);
    let neck_joint = ["vc4", "vc5", "vc3", "vc6", "vc7", "vc2"]
        .iter()
        .find_map(|n| ctx.joint(n))
        .unwrap_or(head);

    // Head points: feature points, or estimates from the head joint.
    let skull = c[head];
    let est = |v: Vec3| match &ctx.head_fit {
        Some(fit) => fit.map(default_centre("skullbase") + v),
        None => skull + v * s,
    };
    let site_or = |name: &str, fallback: Vec3| -> Found {
        ctx.hanim_site(name).unwrap_or(Found {
            joint: head,
            position: fallback,
            source: SiteSource::Derived,
            from: "skullbase".into(),
        })
    };
    let sellion = site_or("sellion", est(Vec3::new(0.0, 0.011, 0.062)));
    let vertex = site_or("skull_vertex", est(Vec3::new(0.0, 0.13, -0.018)));
    let supramenton = site_or("supramenton", est(Vec3::new(0.0, -0.08, 0.057)));
    let tragion = |side: BodySide| {
        site_or(
            &format!("{}tragion", side.prefix()),
            est(Vec3::new(side.sign() * 0.068, 0.014, 0.006)),
        )
    };
    let infraorb = |side: BodySide| {
        site_or(
            &format!("{}infraorbitale", side.prefix()),
            est(Vec3::new(side.sign() * 0.029, -0.004, 0.052)),
        )
    };
    let gonion = |side: BodySide| {
        site_or(
            &format!("{}gonion", side.prefix()),
            est(Vec3::new(side.sign() * 0.058, -0.068, 0.01)),
        )
    };
    let face_h = (sellion.position.y - supramenton.position.y).max(0.04 * s);
    let fwd = Vec3::Z;
    let up = Vec3::Y;

    let push = |out: &mut Vec<BodySite>,
                location: Location,
                side: Option<BodySide>,
                joint: usize,
                pos: Vec3,
                normal: Vec3,
                source: SiteSource,
                from: String,
                part: Option<ProbePart>,
                reach: f32| {
        let (position, snapped) = match part {
            Some(p) => ctx.snap(p, pos, normal, reach),
            None => (pos, false),
        };
        let source = if snapped && source == SiteSource::HanimDefault {
            SiteSource::Derived
        } else {
            source
        };
        let from = if snapped {
            format!("{from}; on the surface")
        } else {
            from
        };
        out.push(BodySite {
            location,
            side,
            joint,
            position,
            normal,
            source,
            from,
        });
    };
    let derived = SiteSource::Derived;
    let hp = Some(ProbePart::Head);
    let tp = Some(ProbePart::Torso);

    // Top of the head.
    push(
        &mut out,
        Location::HeadTop,
        None,
        vertex.joint,
        vertex.position,
        up,
        vertex.source,
        vertex.from.clone(),
        hp,
        0.06 * s,
    );
    // Glabella: between the brows, above the sellion.
    let glabella = ctx.hanim_site("glabella").unwrap_or(Found {
        joint: sellion.joint,
        position: sellion.position + Vec3::new(0.0, 0.016 * s, 0.002 * s),
        source: SiteSource::Derived,
        from: "sellion".into(),
    });
    let up_face = |t: f32| glabella.position.lerp(vertex.position, t);
    push(
        &mut out,
        Location::Head,
        None,
        head,
        Vec3::new(up_face(0.5).x, up_face(0.5).y, glabella.position.z),
        fwd,
        derived,
        "skull_vertex, glabella".into(),
        hp,
        0.06 * s,
    );
    push(
        &mut out,
        Location::Forehead,
        None,
        head,
        Vec3::new(up_face(0.3).x, up_face(0.3).y, glabella.position.z),
        fwd,
        derived,
        "skull_vertex, glabella".into(),
        hp,
        0.05 * s,
    );
    push(
        &mut out,
        Location::Eyebrows,
        None,
        glabella.joint,
        glabella.position,
        fwd,
        glabella.source,
        glabella.from.clone(),
        hp,
        0.04 * s,
    );
    push(
        &mut out,
        Location::Eyes,
        None,
        sellion.joint,
        sellion.position,
        fwd,
        sellion.source,
        sellion.from.clone(),
        hp,
        0.04 * s,
    );
    let down_face = |t: f32| -> Vec3 {
        let y = sellion.position.y - face_h * t;
        Vec3::new(sellion.position.x, y, sellion.position.z + 0.01 * s)
    };
    push(
        &mut out,
        Location::Nose,
        None,
        head,
        down_face(0.45) + fwd * 0.02 * s,
        fwd,
        derived,
        "sellion, supramenton".into(),
        hp,
        0.05 * s,
    );
    push(
        &mut out,
        Location::Nostrils,
        None,
        head,
        down_face(0.58) + fwd * 0.01 * s,
        fwd,
        derived,
        "sellion, supramenton".into(),
        hp,
        0.05 * s,
    );
    push(
        &mut out,
        Location::Lips,
        None,
        jaw,
        down_face(0.75),
        fwd,
        derived,
        "sellion, supramenton".into(),
        hp,
        0.05 * s,
    );
    // Teeth and tongue lie just behind the lips.
    let lips_at = out.last().unwrap().position;
    out.push(BodySite {
        location: Location::Teeth,
        side: None,
        joint: jaw,
        position: lips_at - fwd * 0.006 * s,
        normal: fwd,
        source: derived,
        from: "lips".into(),
    });
    out.push(BodySite {
        location: Location::Tongue,
        side: None,
        joint: jaw,
        position: lips_at - fwd * 0.002 * s - up * 0.004 * s,
        normal: fwd,
        source: derived,
        from: "lips".into(),
    });
    let menton = ctx.hanim_site("menton").unwrap_or(Found {
        joint: supramenton.joint,
        position: supramenton.position + Vec3::new(0.0, -0.026 * s, -0.012 * s),
        source: SiteSource::Derived,
        from: "supramenton".into(),
    });
    let chin = supramenton.position.lerp(menton.position, 0.45);
    push(
        &mut out,
        Location::Chin,
        None,
        supramenton.joint.max(jaw.min(supramenton.joint)),
        chin,
        fwd,
        derived,
        "supramenton, menton".into(),
        hp,
        0.04 * s,
    );
    let under_n = Vec3::new(0.0, -0.85, 0.5).normalize();
    push(
        &mut out,
        Location::UnderChin,
        None,
        menton.joint,
        menton.position - fwd * 0.018 * s,
        under_n,
        derived,
        menton.from.to_string(),
        hp,
        0.04 * s,
    );
    for side in [BodySide::Right, BodySide::Left] {
        let t = tragion(side);
        let lat = Vec3::X * side.sign();
        push(
            &mut out,
            Location::Ear,
            Some(side),
            t.joint,
            t.position,
            lat,
            t.source,
            t.from.clone(),
            hp,
            0.03 * s,
        );
        push(
            &mut out,
            Location::Earlobe,
            Some(side),
            t.joint,
            t.position - up * 0.024 * s,
            lat,
            derived,
            t.from.clone(),
            hp,
            0.03 * s,
        );
        let io = infraorb(side);
        let go = gonion(side);
        let cheek_n = (lat * 0.75 + fwd * 0.66).normalize();
        let cheek = io.position.lerp(go.position, 0.45);
        push(
            &mut out,
            Location::Cheek,
            Some(side),
            head,
            cheek,
            cheek_n,
            derived,
            format!("{}, {}", io.from, go.from),
            hp,
            0.04 * s,
        );
    }

    // Neck and torso.
    let suprasternale = ctx.hanim_site("suprasternale").unwrap_or_else(|| {
        let l = c[hands[1].chain.shoulder];
        let r = c[hands[0].chain.shoulder];
        Found {
            joint: torso,
            position: (l + r) * 0.5 + Vec3::new(0.0, 0.03 * s, 0.09 * s),
            source: SiteSource::Derived,
            from: "l_shoulder, r_shoulder".into(),
        }
    });
    let neck_pt = suprasternale.position.lerp(menton.position, 0.42);
    push(
        &mut out,
        Location::Neck,
        None,
        neck_joint,
        Vec3::new(neck_pt.x, neck_pt.y, suprasternale.position.z),
        fwd,
        derived,
        format!("{}, menton", suprasternale.from),
        Some(ProbePart::Neck),
        0.05 * s,
    );
    push(
        &mut out,
        Location::Shoulders,
        None,
        suprasternale.joint,
        suprasternale.position,
        fwd,
        suprasternale.source,
        suprasternale.from.clone(),
        tp,
        0.04 * s,
    );
    let substernale = ctx.hanim_site("substernale").unwrap_or(Found {
        joint: torso,
        position: suprasternale.position + Vec3::new(0.0, -0.17 * s, 0.05 * s),
        source: SiteSource::Derived,
        from: "suprasternale".into(),
    });
    let chest = ctx
        .hanim_site("mesosternale")
        .map(|f| (f.position, f.joint, f.source, f.from))
        .unwrap_or((
            suprasternale.position.lerp(substernale.position, 0.5),
            substernale.joint,
            SiteSource::Derived,
            format!("{}, {}", suprasternale.from, substernale.from),
        ));
    push(
        &mut out,
        Location::Chest,
        None,
        chest.1,
        chest.0,
        fwd,
        chest.2,
        chest.3,
        tp,
        0.06 * s,
    );
    let navel = ctx.hanim_site("navel").unwrap_or(Found {
        joint: ctx
            .joint("vl3")
            .or_else(|| ctx.joint("vl5"))
            .unwrap_or(torso),
        position: substernale.position + Vec3::new(0.0, -0.2 * s, -0.01 * s),
        source: SiteSource::Derived,
        from: "substernale".into(),
    });
    push(
        &mut out,
        Location::Stomach,
        None,
        navel.joint,
        substernale.position.lerp(navel.position, 0.55),
        fwd,
        derived,
        format!("{}, {}", substernale.from, navel.from),
        tp,
        0.07 * s,
    );
    let below = navel.position + (navel.position - substernale.position) * 0.45;
    let below_joint = ctx
        .joint("vl5")
        .or_else(|| ctx.joint("sacroiliac"))
        .unwrap_or(navel.joint);
    push(
        &mut out,
        Location::BelowStomach,
        None,
        below_joint,
        below,
        fwd,
        derived,
        format!("{}, {}", navel.from, substernale.from),
        tp,
        0.08 * s,
    );
    for side in [BodySide::Right, BodySide::Left] {
        let lat = Vec3::X * side.sign();
        let h = &hands[side.index()];
        let acromion = ctx
            .hanim_site(&format!("{}acromion", side.prefix()))
            .unwrap_or(Found {
                joint: h.chain.clavicle.unwrap_or(h.chain.shoulder),
                position: c[h.chain.shoulder] + up * 0.04 * s,
                source: SiteSource::Derived,
                from: format!("{}shoulder", side.prefix()),
            });
        let neck_base = ctx
            .hanim_site(&format!("{}neck_base", side.prefix()))
            .map(|f| f.position)
            .unwrap_or(suprasternale.position + up * 0.04 * s + lat * 0.05 * s);
        let top = acromion.position.lerp(neck_base, 0.4);
        push(
            &mut out,
            Location::ShoulderTop,
            Some(side),
            acromion.joint,
            top,
            up,
            derived,
            format!("{}, neck base", acromion.from),
            tp,
            0.06 * s,
        );
        // The arm: on its outside, its back (elbow), its crook and the forearm's back.
        let ap = Some(ProbePart::Arm(side));
        let sh = c[h.chain.shoulder];
        let el = c[h.chain.elbow];
        let wr = c[h.chain.wrist];
        let arm_r = 0.055 * m.arm_length;
        push(
            &mut out,
            Location::UpperArm,
            Some(side),
            h.chain.shoulder,
            sh.lerp(el, 0.5) + lat * arm_r,
            lat,
            derived,
            format!("{0}shoulder, {0}elbow", side.prefix()),
            ap,
            arm_r,
        );
        let back = -fwd;
        push(
            &mut out,
            Location::Elbow,
            Some(side),
            h.chain.elbow,
            el + back * arm_r,
            back,
            derived,
            format!("{}elbow", side.prefix()),
            ap,
            arm_r,
        );
        push(
            &mut out,
            Location::ElbowInside,
            Some(side),
            h.chain.elbow,
            el + fwd * arm_r,
            fwd,
            derived,
            format!("{}elbow", side.prefix()),
            ap,
            arm_r,
        );
        let dorsal = -h.frame.palm;
        push(
            &mut out,
            Location::LowerArm,
            Some(side),
            h.chain.elbow,
            el.lerp(wr, 0.55) + dorsal * arm_r * 0.8,
            dorsal,
            derived,
            format!("{0}elbow, {0}wrist", side.prefix()),
            ap,
            arm_r,
        );
    }
    out
}

// ---------------------------------------------------------------------------------------
// Volumes

fn volumes(ctx: &Ctx, m: &Measures, sites: &[BodySite], torso: usize, head: usize) -> Volumes {
    let sk = ctx.sk;
    let c = sk.centres();
    let s = ctx.scale;
    let site = |l: Location| {
        sites
            .iter()
            .find(|x| x.location == l && x.side.is_none())
            .map(|x| x.position)
    };
    let shoulders = site(Location::Shoulders).unwrap_or(c[torso]);
    let below = site(Location::BelowStomach).unwrap_or(c[torso] - Vec3::Y * 0.4 * s);
    let chest = site(Location::Chest).unwrap_or(c[torso]);

    // Torso: sections from below the stomach to the shoulder line.  The axis runs through
    // the spine joints, moved forward to the middle of the body.
    let y0 = below.y - 0.03 * s;
    let y1 = shoulders.y - 0.005 * s;
    let n = 12;
    let spine: Vec<Vec3> = sk
        .joint_ids()
        .iter()
        .enumerate()
        .filter(|(_, id)| {
            id.is_some_and(|id| {
                let n = id.name();
                n.starts_with("vl")
                    || n.starts_with("vt")
                    || n == "sacroiliac"
                    || n == "humanoid_root"
            })
        })
        .map(|(i, _)| c[i])
        .collect();
    let axis_at = |y: f32| -> Vec3 {
        // The spine joint nearest in height, moved to a third of the way to the front.
        let sp = spine
            .iter()
            .min_by(|a, b| (a.y - y).abs().total_cmp(&(b.y - y).abs()))
            .copied()
            .unwrap_or(c[torso]);
        let front_z = chest.z;
        Vec3::new(sp.x, y, sp.z + (front_z - sp.z) * 0.4)
    };
    let half_w = m.shoulder_width * 0.42;
    let mut sections = Vec::with_capacity(n);
    for k in 0..n {
        let y = y0 + (y1 - y0) * k as f32 / (n - 1) as f32;
        let centre = axis_at(y);
        let front = (chest.z - centre.z).max(0.04 * s);
        let mut radii = [0.0f32; AROUND];
        for (a, r) in radii.iter_mut().enumerate() {
            let dir = RadialStack::direction(a);
            // Estimate: an ellipse, wide across, shallow front to back.
            let depth = if dir.z >= 0.0 { front } else { front * 1.05 };
            let est = 1.0 / ((dir.x / half_w).powi(2) + (dir.z / depth).powi(2)).sqrt();
            *r = est;
            if let Some(probe) = ctx.probe {
                let far = 0.6 * s;
                if let Some((d, _)) = probe.cast(ProbePart::Torso, centre + dir * far, -dir, far) {
                    let found = far - d;
                    if found > est * 0.3 && found < est * 2.2 {
                        *r = found;
                    }
                }
            }
        }
        sections.push((centre, radii));
    }
    let torso_v = RadialStack {
        joint: torso,
        sections,
    };

    // Head: around a centre between the ears.
    let ear_l = sites
        .iter()
        .find(|x| x.location == Location::Ear && x.side == Some(BodySide::Left))
        .map(|x| x.position);
    let ear_r = sites
        .iter()
        .find(|x| x.location == Location::Ear && x.side == Some(BodySide::Right))
        .map(|x| x.position);
    let top = site(Location::HeadTop).unwrap_or(c[head] + Vec3::Y * 0.13 * s);
    let chin = site(Location::Chin).unwrap_or(c[head] + Vec3::new(0.0, -0.08, 0.06) * s);
    let centre = match (ear_l, ear_r) {
        (Some(l), Some(r)) => {
            let mid = (l + r) * 0.5;
            Vec3::new(mid.x, (top.y + chin.y) * 0.5, mid.z + 0.01 * s)
        }
        _ => Vec3::new(c[head].x, (top.y + chin.y) * 0.5, c[head].z + 0.01 * s),
    };
    let rx = m.head_width * 0.5;
    let ry = (top.y - chin.y) * 0.5;
    let rz = (site(Location::Nose).map_or(0.1 * s, |p| p.z - centre.z)).max(0.06 * s);
    let mut radii = [[0.0f32; AROUND]; LATITUDES];
    for (la, row) in radii.iter_mut().enumerate() {
        for (a, r) in row.iter_mut().enumerate() {
            let dir = RadialBall::direction(la, a);
            let rzz = rz * 0.95;
            let est =
                1.0 / ((dir.x / rx).powi(2) + (dir.y / ry).powi(2) + (dir.z / rzz).powi(2)).sqrt();
            *r = est * 0.92;
            if let Some(probe) = ctx.probe {
                let far = 0.4 * s;
                if let Some((d, _)) = probe.cast(ProbePart::Head, centre + dir * far, -dir, far) {
                    let found = far - d;
                    if found > est * 0.4 && found < est * 1.8 {
                        *r = found;
                    }
                }
            }
        }
    }
    let head_v = RadialBall {
        joint: head,
        centre,
        radii,
    };

    // Neck: from the shoulder line to under the chin.
    let neck_joint = ["vc4", "vc5", "vc3", "vc6", "vc7", "vc2"]
        .iter()
        .find_map(|n| ctx.joint(n))
        .unwrap_or(head);
    let under = site(Location::UnderChin).unwrap_or(chin);
    let nb = Vec3::new(
        centre.x,
        shoulders.y,
        (shoulders.z + c[head].z) * 0.5 - 0.02 * s,
    );
    let nt = Vec3::new(centre.x, under.y, c[head].z - 0.005 * s);
    let mut radius = m.head_width * 0.36;
    if let Some(probe) = ctx.probe {
        let mid = nb.lerp(nt, 0.5);
        let mut found = Vec::new();
        for dir in [Vec3::X, -Vec3::X, Vec3::Z, -Vec3::Z] {
            if let Some((d, _)) = probe.cast(ProbePart::Neck, mid + dir * 0.3 * s, -dir, 0.3 * s) {
                let f = 0.3 * s - d;
                if f > radius * 0.4 && f < radius * 2.0 {
                    found.push(f);
                }
            }
        }
        if !found.is_empty() {
            radius = found.iter().sum::<f32>() / found.len() as f32;
        }
    }
    let neck_v = Capsule {
        joint: neck_joint,
        a: nb,
        b: nt,
        radius: radius * 0.9,
    };
    let mut torso_v = torso_v;
    if let Some(mid) = mirror_midline(sk) {
        symmetric_sections(&mut torso_v, mid, SYMMETRIC_GAP * s);
    }
    let mut v = Volumes {
        torso: Some(torso_v),
        head: Some(head_v),
        neck: Some(neck_v),
    };
    clip_to_sites(&mut v, sites);
    v
}

/// Where the two sides of a torso section found on the skin differ by less than this
/// (at the default scale), the skin is taken to be symmetric and the difference an
/// artefact of where the rays met its triangles.
const SYMMETRIC_GAP: f32 = 0.08;

/// The x of the skeleton's midline when its left and right joints mirror each other about
/// it (every pair within 2 mm, at least four pairs), or `None`.
fn mirror_midline(sk: &crate::Skeleton) -> Option<f32> {
    let c = sk.centres();
    let mid = c[sk.index_of(JointId::ROOT)?].x;
    let mut pairs = 0;
    for (i, id) in sk.joint_ids().iter().enumerate() {
        let Some(id) = id else { continue };
        if id.side() != crate::joint::Side::Left {
            continue;
        }
        let Some(j) = sk.index_of(id.mirror()) else {
            continue;
        };
        let (l, r) = (c[i], c[j]);
        let mirrored = Vec3::new(2.0 * mid - r.x, r.y, r.z);
        if (l - mirrored).length() > 0.002 {
            return None;
        }
        pairs += 1;
    }
    (pairs >= 4).then_some(mid)
}

/// Makes a torso found on the skin of a symmetric skeleton symmetric where its two sides
/// differ by less than `gap`: each direction takes the smaller radius of itself and its
/// mirror image.  A ray from outside that meets a triangle of the arm or the collar
/// counted as torso finds the torso too wide there, a spike between its neighbours; the
/// smaller radius is the one that fits them.  The top section, at the shoulders, met the
/// default signer's skin 10.6 cm out on its left 22.5° from the front and 4.4 cm on its
/// right (its neighbours 4.2 and 5.2 cm on both sides), and the left hand of a symmetric
/// sign touching the shoulders was pushed out where the right was not (GEDRAGEN's left
/// elbow 10 cm higher than its right); over the NGT corpus lr-symmetric signs mirrored
/// within 1 cm went from 151 to 162 of 175.
fn symmetric_sections(t: &mut RadialStack, mid: f32, gap: f32) {
    for (c, radii) in &mut t.sections {
        if (c.x - mid).abs() > 1e-4 {
            continue;
        }
        for k in 1..AROUND / 2 {
            let (a, b) = (radii[k], radii[AROUND - k]);
            if (a - b).abs() < gap {
                let m = a.min(b);
                radii[k] = m;
                radii[AROUND - k] = m;
            }
        }
    }
}

/// The two directions around a volume on either side of the fractional direction `a`
/// (in steps of the around table), or the one it lies on.  A midline site a hair off the
/// midline clipped the direction next to the front on its side only, and the two sides of
/// a symmetric body came out up to 6 cm apart in the head and 2 cm in the chest.
fn around_pair(a: f32) -> [usize; 2] {
    let r = a.round();
    if (a - r).abs() < 0.01 {
        let i = r as usize % AROUND;
        [i, i]
    } else {
        [a.floor() as usize % AROUND, a.ceil() as usize % AROUND]
    }
}

/// Sites are on the skin: no volume may contain one.  Where an estimate does, its radii
/// around that direction shrink to just inside the site.
fn clip_to_sites(v: &mut Volumes, sites: &[BodySite]) {
    const MARGIN: f32 = 0.003;
    let step = std::f32::consts::TAU / AROUND as f32;
    for s in sites {
        if matches!(s.location, Location::Teeth | Location::Tongue) || s.location.is_arm() {
            continue;
        }
        let p = s.position;
        if let Some(h) = &mut v.head {
            let d = p - h.centre;
            let len = d.length();
            if h.depth_neutral(p) > -MARGIN && len > 1e-4 {
                let phi = (d.y / len).clamp(-1.0, 1.0).asin();
                let la = (phi + std::f32::consts::FRAC_PI_2) / std::f32::consts::PI
                    * (LATITUDES - 1) as f32;
                let a = super::volume::around_angle(d).rem_euclid(std::f32::consts::TAU) / step;
                for li in [la.floor() as usize, la.ceil() as usize] {
                    for ai in around_pair(a) {
                        let r = &mut h.radii[li.min(LATITUDES - 1)][ai];
                        *r = r.min(len - MARGIN);
                    }
                }
            }
        }
        if let Some(t) = &mut v.torso {
            if t.depth_neutral(p) > -MARGIN {
                let k = t
                    .sections
                    .partition_point(|(c, _)| c.y <= p.y)
                    .clamp(1, t.sections.len() - 1);
                for kk in [k - 1, k] {
                    let (c, radii) = &mut t.sections[kk];
                    let d = Vec3::new(p.x - c.x, 0.0, p.z - c.z);
                    let a = super::volume::around_angle(d).rem_euclid(std::f32::consts::TAU) / step;
                    for ai in around_pair(a) {
                        radii[ai] = radii[ai].min(d.length() - MARGIN);
                    }
                }
            }
        }
        if let Some(n) = &mut v.neck {
            let depth = n.depth_neutral(p);
            if depth > -MARGIN {
                n.radius = (n.radius - depth - MARGIN).max(0.005);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric skeleton's torso takes the smaller radius of each mirrored pair of
    /// directions that differ by less than the gap; larger differences, and sections off
    /// the midline, are left as found.
    #[test]
    fn a_symmetric_skeletons_torso_is_made_symmetric() {
        // The H-Anim default centres made symmetric (the table's are not, by millimetres),
        // and then one joint moved off its mirror image.
        let canonical = crate::Skeleton::canonical(3);
        let root = canonical.find("humanoid_root").unwrap();
        let mid = canonical.centres()[root].x;
        let built = |shift: f32| {
            let sk = &canonical;
            let mut b = crate::SkeletonBuilder::new();
            for i in 0..sk.len() {
                let mut c = sk.centres()[i];
                if let Some(l) = sk.name(i).strip_prefix("r_") {
                    let m = sk.centres()[sk.find(&format!("l_{l}")).unwrap()];
                    c = Vec3::new(2.0 * mid - m.x, m.y, m.z);
                }
                if sk.name(i) == "l_shoulder" {
                    c.x += shift;
                }
                b.add(sk.name(i), sk.parent(i), c).unwrap();
            }
            b.build()
        };
        assert_eq!(mirror_midline(&built(0.0)), Some(mid));
        assert_eq!(mirror_midline(&built(0.01)), None);
        let mut r = [0.1f32; AROUND];
        r[1] = 0.106;
        r[AROUND - 1] = 0.044;
        r[3] = 0.30;
        r[AROUND - 3] = 0.12;
        let mut t = RadialStack {
            joint: 0,
            sections: vec![
                (Vec3::new(mid, 1.0, 0.0), r),
                (Vec3::new(mid + 0.01, 1.1, 0.0), r),
            ],
        };
        symmetric_sections(&mut t, mid, SYMMETRIC_GAP);
        let (s0, s1) = (t.sections[0].1, t.sections[1].1);
        assert_eq!((s0[1], s0[AROUND - 1]), (0.044, 0.044));
        assert_eq!((s0[3], s0[AROUND - 3]), (0.30, 0.12));
        assert_eq!(s1, r);
    }

    #[test]
    fn site_names_are_normalised() {
        assert_eq!(site_key("l_tragion_pt"), "l_tragion");
        assert_eq!(site_key("Joe_l_tragion"), "l_tragion");
        assert_eq!(site_key("hanim_sellion"), "sellion");
        assert_eq!(site_key("skull_tip"), "skull_vertex");
    }

    /// A ball of points that `reach` says cannot reach a volume has no point inside it,
    /// in a posed body: the hand queries that skip volumes give the same depths.
    /// The canonical LOA 3 skeleton, its estimated body, and its world transforms with
    /// the spine (vl1) turned by `spine`.
    fn bent_canonical_body(spine: glam::Quat) -> (Skeleton, Body, Vec<glam::Affine3A>) {
        let sk = Skeleton::canonical(3);
        let body = Body::build(&BodyInput {
            skeleton: &sk,
            sites: &[],
            probe: None,
        });
        let mut pose = sk.neutral_pose();
        if let Some(j) = sk.find("vl1") {
            pose.rotations[j] = spine;
        }
        let mut world = vec![glam::Affine3A::IDENTITY; sk.len()];
        sk.world_transforms(&pose, &mut world);
        (sk, body, world)
    }

    /// A deterministic sequence in [0, 1] (xorshift).
    fn scatter(mut seed: u32) -> impl FnMut() -> f32 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed as f32 / u32::MAX as f32
        }
    }

    #[test]
    fn balls_that_reach_no_volume_have_no_point_inside_one() {
        let (sk, body, world) = bent_canonical_body(
            glam::Quat::from_rotation_x(0.3) * glam::Quat::from_rotation_y(0.4),
        );
        let vols = body.volumes.posed(&sk, &world);
        // A deterministic scatter of balls over the upper body and points in each.
        let mut next = scatter(0x9e37_79b9);
        let (mut skipped, mut inside) = (0, 0);
        for _ in 0..4000 {
            let c = Vec3::new(next() - 0.5, 0.9 + next() * 0.9, next() - 0.5);
            let r = 0.02 + next() * 0.1;
            let reach = vols.reach(c, r);
            for _ in 0..8 {
                let d = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize_or_zero();
                let p = c + d * r * next();
                let all = vols.depth_and_exit(|_| glam::Quat::IDENTITY, p);
                let some = vols.depth_and_exit_in(reach, |_| glam::Quat::IDENTITY, p);
                assert_eq!(
                    all.map(|x| x.0),
                    some.map(|x| x.0),
                    "ball {c} {r}, point {p}"
                );
                inside += usize::from(all.is_some());
            }
            skipped += reach.iter().filter(|x| !**x).count();
        }
        assert!(skipped > 1000 && inside > 500, "{skipped} {inside}");
    }

    /// The posed volumes' shortcuts (bounding spheres, the torso's box, far points) give
    /// the depths the volumes' own definitions give, near the surface too.
    #[test]
    fn posed_depths_equal_the_volumes_own() {
        let (sk, body, world) = bent_canonical_body(
            glam::Quat::from_rotation_x(-0.2) * glam::Quat::from_rotation_y(0.5),
        );
        let vols = body.volumes.posed(&sk, &world);
        let mut next = scatter(0x2f6b_1d35);
        let (mut inside, mut near) = (0, 0);
        for _ in 0..40_000 {
            let p = Vec3::new(next() * 0.8 - 0.4, 0.8 + next(), next() * 0.8 - 0.4);
            let want = body.volumes.depth(&sk, &world, p).max(0.0);
            let got = vols.depth(p);
            assert!((want - got).abs() < 1e-6, "{p}: {want} {got}");
            inside += usize::from(want > 0.0);
            near += usize::from(want > 0.0 && want < 0.01);
        }
        assert!(inside > 1000 && near > 100, "{inside} {near}");
    }

    #[test]
    fn canonical_body_has_every_location_and_hand_part() {
        let sk = Skeleton::canonical(3);
        let body = Body::build(&BodyInput {
            skeleton: &sk,
            sites: &[],
            probe: None,
        });
        for l in Location::ALL {
            if l.is_bilateral() {
                for s in [BodySide::Left, BodySide::Right] {
                    assert!(body.site(l, Some(s)).is_some(), "{l} {s:?}");
                }
            } else {
                assert!(body.site(l, None).is_some(), "{l}");
            }
        }
        let m = body.measures;
        assert!((0.5..0.65).contains(&m.arm_length), "{m:?}");
        assert!((0.3..0.45).contains(&m.shoulder_width), "{m:?}");
        for h in &body.hands {
            assert!(h.has_fingers);
            for p in HandPart::ALL {
                let digits: &[u8] = if p.is_digit_part() {
                    &[1, 2, 3, 4, 5]
                } else {
                    &[0]
                };
                for &d in digits {
                    assert!(h.site(p, d, None).is_some(), "{p} {d}");
                }
            }
            // Fingers down, palm toward the thigh, thumb forward.
            assert!(h.frame.finger.y < -0.9, "{:?}", h.frame);
            assert!(h.frame.radial.z > 0.8, "{:?}", h.frame);
            assert!(h.frame.palm.x * h.side.sign() < -0.8, "{:?}", h.frame);
        }
        // The chin is below the nose, in front of the neck.
        let chin = body.site(Location::Chin, None).unwrap().position;
        let nose = body.site(Location::Nose, None).unwrap().position;
        let neck = body.site(Location::Neck, None).unwrap().position;
        assert!(chin.y < nose.y && chin.y > neck.y);
        // Sites are outside the volumes or on their surface.
        let world = {
            let mut w = vec![glam::Affine3A::IDENTITY; sk.len()];
            sk.world_transforms(&sk.neutral_pose(), &mut w);
            w
        };
        for s in &body.sites {
            if matches!(s.location, Location::Teeth | Location::Tongue) || s.location.is_arm() {
                continue;
            }
            let d = body.penetration(&world, s.position + s.normal * 0.01);
            assert!(d <= 0.0, "{} {:?} is {d} m inside", s.location, s.side);
        }
    }
}
