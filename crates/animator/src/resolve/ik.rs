//! Analytic arm inverse kinematics: shoulder girdle raise, two-bone shoulder–elbow–wrist
//! with an elbow swivel, forearm twist taking the hand's roll, within the joint limits.
//! A solution that a limit clamps is searched again over the swivel before it is kept.
//! Pure functions over the caller's world transforms; nothing is allocated.

use crate::limits::LimitTable;
use hanim::body::{Body, Hand, PosedVolumes, Volume};
use hanim::{Affine3A, JointId, Quat, Vec3};

const DEG: f32 = std::f32::consts::PI / 180.0;

/// An arm's joints and neutral geometry, set up once per body.
#[derive(Clone, Debug)]
pub struct ArmRig {
    pub side_sign: f32,
    /// Joints from the first joint below the anchor down to the wrist (parent before child).
    pub chain: Vec<usize>,
    /// Parent of `chain[0]` (its world transform comes from the body's pose).
    pub anchor: usize,
    pub clavicle: Option<usize>,
    pub shoulder: usize,
    pub elbow: usize,
    pub wrist: usize,
    /// Positions in `chain` of the shoulder, elbow and wrist.
    ks: usize,
    ke: usize,
    kw: usize,
    kc: Option<usize>,
    l1: f32,
    l2: f32,
    u0: Vec3,
    f0: Vec3,
    h0: Vec3,
    beta0: f32,
    /// The neutral forearm's tilt out of the hinge's plane (sine).
    sin_alpha: f32,
    fp: Vec3,
    pub(crate) ids: [Option<JointId>; 4],
}

fn signed_angle(a: Vec3, b: Vec3, axis: Vec3) -> f32 {
    a.cross(b).dot(axis).atan2(a.dot(b))
}

impl ArmRig {
    pub fn new(body: &Body, hand: &Hand) -> ArmRig {
        let sk = &body.skeleton;
        let c = sk.centres();
        let ch = hand.chain;
        let top = ch.clavicle.unwrap_or(ch.shoulder);
        let mut chain = vec![ch.wrist];
        let mut j = ch.wrist;
        while j != top {
            match sk.parent(j) {
                Some(p) => {
                    chain.push(p);
                    j = p;
                }
                None => break,
            }
        }
        chain.reverse();
        let anchor = sk.parent(chain[0]).unwrap_or(chain[0]);
        let pos = |x: usize| chain.iter().position(|&y| y == x);
        let ks = pos(ch.shoulder).unwrap_or(0);
        let ke = pos(ch.elbow).unwrap_or(ks);
        let kw = chain.len() - 1;
        let kc = ch.clavicle.and_then(pos);
        let u = c[ch.elbow] - c[ch.shoulder];
        let f = c[ch.wrist] - c[ch.elbow];
        let l1 = u.length().max(1e-3);
        let l2 = f.length().max(1e-3);
        let u0 = u / l1;
        let f0 = f / l2;
        // The elbow's hinge: across the body, perpendicular to the upper arm (flexion
        // brings the forearm forward), whatever small bend the neutral pose has.
        let h0 = u0.cross(Vec3::Z).normalize_or(Vec3::NEG_X);
        let fp = (f0 - h0 * f0.dot(h0)).normalize_or(u0);
        let beta0 = signed_angle(u0, fp, h0);
        let sin_alpha = f0.dot(h0).clamp(-0.5, 0.5);
        let ids = [
            ch.clavicle.and_then(|x| sk.joint_ids()[x]),
            sk.joint_ids()[ch.shoulder],
            sk.joint_ids()[ch.elbow],
            sk.joint_ids()[ch.wrist],
        ];
        ArmRig {
            side_sign: hand.side.sign(),
            chain,
            anchor,
            clavicle: ch.clavicle,
            shoulder: ch.shoulder,
            elbow: ch.elbow,
            wrist: ch.wrist,
            ks,
            ke,
            kw,
            kc,
            l1,
            l2,
            u0,
            f0,
            h0,
            beta0,
            sin_alpha,
            fp,
            ids,
        }
    }

    /// Longest reach from the shoulder.
    pub fn reach(&self) -> f32 {
        self.l1 + self.l2
    }
}

/// The joint rotations an arm solve produced (local, parents' axes) and how well it did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmPose {
    pub clavicle: Quat,
    pub shoulder: Quat,
    pub elbow: Quat,
    pub wrist: Quat,
    /// Where the shoulder, the elbow and the wrist ended up, and the hand's world rotation.
    pub shoulder_pos: Vec3,
    pub elbow_pos: Vec3,
    pub wrist_pos: Vec3,
    pub hand_rot: Quat,
    /// Distance from the asked wrist position (0 when reached).
    pub miss: f32,
    /// Angle from the asked hand rotation (radians).
    pub turn_miss: f32,
    /// A joint limit changed the solution.
    pub clamped: bool,
    pub out_of_reach: f32,
}

/// What the caller's pose gives the solver: world transforms of every joint with the arm
/// joints at their base-pose rotations, and those rotations.
pub struct Frame<'a> {
    pub world: &'a [Affine3A],
    pub local: &'a [Quat],
}

fn clamp_to(limits: Option<&LimitTable>, id: Option<JointId>, q: Quat) -> (Quat, bool) {
    match limits.zip(id).and_then(|(l, id)| l.get(id)) {
        Some(l) => match l.clamp(q) {
            Some((c, v)) if (v.value - v.bound).abs() > 0.5 * DEG => (c, true),
            Some((c, _)) => (c, false),
            None => (q, false),
        },
        None => (q, false),
    }
}

/// Arm rotations (clavicle, shoulder, elbow, wrist) each clamped into its joint's limit.
pub fn within_limits(rig: &ArmRig, limits: Option<&LimitTable>, rots: [Quat; 4]) -> [Quat; 4] {
    std::array::from_fn(|i| clamp_to(limits, rig.ids[i], rots[i]).0)
}

/// The twist of an elbow rotation about the forearm (what [`solve_prepared`] takes as
/// `twist_near`).
pub fn forearm_twist(rig: &ArmRig, elbow: Quat) -> f32 {
    twist_angle(elbow, rig.f0)
}

/// Swing-twist decomposition: the angle of `q`'s twist about the unit `axis`.
fn twist_angle(q: Quat, axis: Vec3) -> f32 {
    let p = Vec3::new(q.x, q.y, q.z).dot(axis);
    let t = Quat::from_xyzw(axis.x * p, axis.y * p, axis.z * p, q.w);
    if t.length_squared() < 1e-12 {
        return 0.0;
    }
    let t = t.normalize();
    let a = 2.0 * t.w.clamp(-1.0, 1.0).acos();
    let a = if a > std::f32::consts::PI {
        a - std::f32::consts::TAU
    } else {
        a
    };
    if Vec3::new(t.x, t.y, t.z).dot(axis) < 0.0 {
        -a
    } else {
        a
    }
}

/// The natural elbow swivel (radians, 0 = elbow straight down, positive outward) for a
/// wrist at `rel` (from the shoulder, torso axes, in arm lengths: x outward, y up, z
/// forward).
pub fn natural_swivel(rel: Vec3) -> f32 {
    let across = (-rel.x).clamp(0.0, 1.0);
    let up = (rel.y + 0.25).clamp(0.0, 1.2);
    let fwd = rel.z.clamp(0.0, 1.0);
    (12.0 + 40.0 * across + 32.0 * up + 8.0 * fwd).clamp(0.0, 100.0) * DEG
}

/// Forward kinematics down `rig`'s chain from the anchor (world `anchor`, rotation
/// `torso_rot`) with the local rotations `locals(k)`, up to chain index `upto`: each
/// joint's world position and the world rotation of its frame (after its own rotation),
/// written into `pos` and `rot` (indexed like the chain).
#[inline]
fn fk_walk(
    rig: &ArmRig,
    centres: &[Vec3],
    anchor: &Affine3A,
    torso_rot: Quat,
    locals: impl Fn(usize) -> Quat,
    upto: usize,
    mut visit: impl FnMut(usize, Vec3, Quat),
) {
    let mut rot = torso_rot;
    let mut pos = Vec3::from(anchor.translation);
    let mut parent_c = centres[rig.anchor];
    for (k, &j) in rig.chain.iter().enumerate().take(upto + 1) {
        pos += rot * (centres[j] - parent_c);
        visit(k, pos, rot);
        rot *= locals(k);
        parent_c = centres[j];
    }
}

/// The part of an arm solve that does not depend on the elbow's swivel or the hand's
/// rotation: the shoulder girdle and the shoulder–wrist line for one wrist target
/// ([`prepare`]); [`solve_prepared`] finishes it for a swivel.  Solving many swivels for
/// one target ([`solve`] for each) repeats this part; preparing once gives the same
/// results.
#[derive(Clone, Copy, Debug)]
pub struct Reach {
    target: Vec3,
    up: Vec3,
    fwd: Vec3,
    out: Vec3,
    clav: Quat,
    s_pos: Vec3,
    parent_rot: Quat,
    d_vec: Vec3,
    d: f32,
    out_of_reach: f32,
    /// Swivels turn the elbow the other way (see [`Reach::mirrored`]).
    mirror: bool,
}

impl Reach {
    /// The wrist target it was prepared for.
    pub fn target(&self) -> Vec3 {
        self.target
    }

    /// The same goal with the swivel's sense reversed.  A positive swivel turns the elbow
    /// outward, judged for each goal by whether the direction it turns to points out of
    /// the body; for a wrist in the shoulder's frontal plane that direction points neither
    /// out nor in, and the sense flips from one side of the plane to the other (for a
    /// hand on top of the head, the same swivel put the elbow in front on one sample and
    /// behind the back on the next).  Solved with the reversed sense, the previous
    /// sample's swivel puts the elbow where it was.
    pub fn mirrored(self) -> Reach {
        Reach {
            mirror: !self.mirror,
            ..self
        }
    }
}

/// Solves the arm for the wrist at `target` (world) with the hand's world rotation
/// `hand_rot`, the elbow swivelled by `swivel` (radians from hanging down, positive out).
/// `clavicle_free` lets the solver raise the shoulder girdle.
#[allow(clippy::too_many_arguments)]
pub fn solve(
    rig: &ArmRig,
    frame: &Frame<'_>,
    centres: &[Vec3],
    target: Vec3,
    hand_rot: Quat,
    swivel: f32,
    limits: Option<&LimitTable>,
    clavicle_free: bool,
) -> ArmPose {
    let reach = prepare(rig, frame, centres, target, limits, clavicle_free);
    solve_prepared(rig, frame, centres, &reach, hand_rot, swivel, limits, None)
}

/// The swivel-independent part of [`solve`] for the wrist at `target`.
pub fn prepare(
    rig: &ArmRig,
    frame: &Frame<'_>,
    centres: &[Vec3],
    target: Vec3,
    limits: Option<&LimitTable>,
    clavicle_free: bool,
) -> Reach {
    let anchor = frame.world[rig.anchor];
    let torso_rot = crate::resolve::rot_of(&anchor);
    let up = torso_rot * Vec3::Y;
    let fwd = torso_rot * Vec3::Z;
    let out = torso_rot * (Vec3::X * rig.side_sign);
    let base_local = |k: usize| frame.local[rig.chain[k]];

    // 1. Shoulder girdle: raised for high targets, brought forward for far and crossing ones.
    let mut clav = rig.kc.map(base_local).unwrap_or(Quat::IDENTITY);
    if let (Some(_), true) = (rig.kc, clavicle_free) {
        let mut s0 = Vec3::ZERO;
        fk_walk(
            rig,
            centres,
            &anchor,
            torso_rot,
            |k| {
                if Some(k) == rig.kc {
                    Quat::IDENTITY
                } else {
                    base_local(k)
                }
            },
            rig.ks,
            |k, p, _| {
                if k == rig.ks {
                    s0 = p;
                }
            },
        );
        let rel = (target - s0) / rig.reach();
        let raise = (rel.dot(up) + 0.05).clamp(0.0, 1.0);
        let across = (-rel.dot(out)).clamp(0.0, 1.0);
        let forward = rel.dot(fwd).clamp(0.0, 1.0);
        let elev = (22.0 * raise * raise + 4.0 * raise) * DEG;
        let prot = (8.0 * forward * forward + 10.0 * across) * DEG;
        // Left: elevation about +z, protraction about −y; mirrored on the right.
        clav = Quat::from_rotation_z(elev * rig.side_sign)
            * Quat::from_rotation_y(-prot * rig.side_sign);
        clav = clamp_to(limits, rig.ids[0], clav).0;
    }
    let local_with_clav = |k: usize| {
        if Some(k) == rig.kc {
            clav
        } else {
            base_local(k)
        }
    };
    // World rotation of the shoulder's parent and the shoulder's position.
    let (mut s_pos, mut parent_rot) = (Vec3::ZERO, torso_rot);
    fk_walk(
        rig,
        centres,
        &anchor,
        torso_rot,
        local_with_clav,
        rig.ks,
        |k, p, r| {
            if k == rig.ks {
                s_pos = p;
                parent_rot = r;
            }
        },
    );

    // 2. Two bones.
    let mut d_vec = target - s_pos;
    let mut d = d_vec.length();
    let max = rig.reach() * 0.999;
    let min = (rig.l1 - rig.l2).abs() + 0.01;
    let mut out_of_reach = 0.0;
    if d > max {
        out_of_reach = d - max;
        d_vec *= max / d;
        d = max;
    } else if d < min {
        d_vec = if d > 1e-5 {
            d_vec * (min / d)
        } else {
            fwd * min
        };
        d = min;
    }
    Reach {
        target,
        up,
        fwd,
        out,
        clav,
        s_pos,
        parent_rot,
        d_vec,
        d,
        out_of_reach,
        mirror: false,
    }
}

/// [`solve`] for a prepared wrist target; `twist_near`, the forearm's twist at the previous
/// sample, keeps a roll past the twist range on the side the forearm came from.
#[allow(clippy::too_many_arguments)]
pub fn solve_prepared(
    rig: &ArmRig,
    frame: &Frame<'_>,
    centres: &[Vec3],
    reach: &Reach,
    hand_rot: Quat,
    swivel: f32,
    limits: Option<&LimitTable>,
    twist_near: Option<f32>,
) -> ArmPose {
    let &Reach {
        target,
        up,
        fwd,
        out,
        clav,
        s_pos,
        parent_rot,
        d_vec,
        d,
        out_of_reach,
        mirror,
    } = reach;
    let uh = d_vec / d;
    let down = -up;
    let mut a = down - uh * down.dot(uh);
    if a.length_squared() < 1e-4 {
        a = -fwd - uh * (-fwd).dot(uh);
    }
    let a = a.normalize();
    let mut c = uh.cross(a);
    if (c.dot(out) < 0.0) != mirror {
        c = -c;
    }
    let e_dir = a * swivel.cos() + c * swivel.sin();
    let cos_a = ((rig.l1 * rig.l1 + d * d - rig.l2 * rig.l2) / (2.0 * rig.l1 * d)).clamp(-1.0, 1.0);
    let sin_a = (1.0 - cos_a * cos_a).max(0.0).sqrt();
    let e_pos = s_pos + (uh * cos_a + e_dir * sin_a) * rig.l1;
    let w_pos = s_pos + d_vec;
    let u = (e_pos - s_pos) / rig.l1;
    let f = ((w_pos - e_pos) / rig.l2).normalize_or(u);
    // The hinge: perpendicular to the upper arm, tilted so that the neutral forearm's own
    // small tilt out of the hinge plane is kept.
    let hc = u.cross(f);
    let h_perp = if hc.length() > 1e-4 {
        hc.normalize()
    } else {
        e_dir.cross(u).normalize_or(rig.h0)
    };
    let w_dir = f - u * u.dot(f);
    let sin_theta = w_dir.length();
    let h = if sin_theta > 1e-3 {
        let sd = (rig.sin_alpha / sin_theta).clamp(-1.0, 1.0);
        h_perp * (1.0 - sd * sd).sqrt() + (w_dir / sin_theta) * sd
    } else {
        h_perp
    };

    // 3. Rotations: the upper arm maps (u0, h0) to (u, h).
    let frame_of = |x: Vec3, y: Vec3| {
        let y = (y - x * y.dot(x)).normalize_or(x.any_orthonormal_vector());
        hanim::Mat3::from_cols(x, y, x.cross(y))
    };
    let r_s_world =
        Quat::from_mat3(&(frame_of(u, h) * frame_of(rig.u0, rig.h0).transpose())).normalize();
    let mut shoulder = (parent_rot.inverse() * r_s_world).normalize();
    // The hinge angle that brings the neutral forearm onto f.
    let cos_alpha = (1.0 - rig.sin_alpha * rig.sin_alpha).sqrt();
    let fp_target = r_s_world.inverse() * ((f - h * rig.sin_alpha) / cos_alpha.max(1e-3));
    let gamma = signed_angle(rig.fp, fp_target, rig.h0);
    let flex = Quat::from_axis_angle(rig.h0, gamma);
    let _ = rig.beta0;
    // Forearm twist takes the hand's roll about the forearm.
    let elbow_world_untwisted = r_s_world * flex;
    let wrist_need = elbow_world_untwisted.inverse() * hand_rot;
    let mut tw = twist_angle(wrist_need, rig.f0);
    // The roll is limited to the elbow's twist range about the forearm itself, so that
    // the hinge angle (the forearm's direction) is kept: the limit's own clamp decomposes
    // about the joint's +y, a few degrees off the forearm, and clamping the twist there
    // bent the forearm too.  A roll past the range is taken to the bound on the side the
    // forearm came from (the roll's angle unwrapped next to the previous twist), not to
    // the bound nearest the wrapped angle: a roll passing ±180° flipped the forearm from
    // one bound to the other between two samples (BANKETLETTER's forearm turned 170° in a
    // frame, its interpolation passing beyond the limit).
    if let Some(near) = twist_near {
        for c in [tw - std::f32::consts::TAU, tw + std::f32::consts::TAU] {
            if (c - near).abs() < (tw - near).abs() {
                tw = c;
            }
        }
    }
    let bounds = limits
        .zip(rig.ids[2])
        .and_then(|(l, id)| l.get(id))
        .and_then(|l| l.twist);
    tw = match bounds {
        Some((lo, hi)) if rig.f0.y.abs() > 0.99 => {
            let s = rig.f0.y.signum();
            s * (s * tw).clamp(lo, hi)
        }
        _ => tw.clamp(-std::f32::consts::PI, std::f32::consts::PI),
    };
    let mut elbow = (flex * Quat::from_axis_angle(rig.f0, tw)).normalize();
    let mut clamped = false;
    let (q, cl) = clamp_to(limits, rig.ids[1], shoulder);
    shoulder = q;
    clamped |= cl;
    let (q, cl) = clamp_to(limits, rig.ids[2], elbow);
    elbow = q;
    clamped |= cl;
    // The wrist takes what is left.  One walk down the chain: the elbow's position, and the
    // wrist's position and the rotation of its parent frame (the wrist's own rotation, left
    // at identity, is needed for neither).
    let walked = arm_points(
        rig,
        frame,
        centres,
        &[clav, shoulder, elbow, Quat::IDENTITY],
        true,
    );
    let (sp, ep, wp, elbow_parent_rot) = (
        walked.shoulder_pos,
        walked.elbow_pos,
        walked.wrist_pos,
        walked.hand_rot,
    );
    let mut wrist = (elbow_parent_rot.inverse() * hand_rot).normalize();
    let (q, cl) = clamp_to(limits, rig.ids[3], wrist);
    wrist = q;
    clamped |= cl;
    let wr = elbow_parent_rot * wrist;
    ArmPose {
        shoulder_pos: sp,
        elbow_pos: ep,
        clavicle: clav,
        shoulder,
        elbow,
        wrist,
        wrist_pos: wp,
        hand_rot: wr,
        miss: (wp - target).length(),
        turn_miss: wr.angle_between(hand_rot),
        clamped,
        out_of_reach,
    }
}

/// A touch the analytic solve cannot land (the wrist's and forearm's limits hold the hand
/// turned away from the contact), or a hand left in the body: the shoulder's, elbow's and
/// wrist's rotations (and the clavicle's where it is free) of `start` (clavicle, shoulder,
/// elbow, wrist locals) are each turned a little about their parent's axes, kept within
/// their limits, while that lowers `score` (of the arm's points: the caller's distance of
/// the touching part from its contact, what a turn from the written orientation and a hand
/// in the body cost).  Steps of 8° halving to 0.5°.  Returns the refined rotations and
/// where they put the arm, or `None` when no step helped.
pub fn refine_contact(
    rig: &ArmRig,
    frame: &Frame<'_>,
    centres: &[Vec3],
    (limits, clavicle_free): (Option<&LimitTable>, bool),
    start: [Quat; 4],
    score: impl Fn(&ArmPoints) -> f32,
) -> Option<([Quat; 4], ArmPoints)> {
    let mut rots = start;
    let mut at = arm_points(rig, frame, centres, &rots, clavicle_free);
    let first = score(&at);
    let mut best = first;
    let axes = [Vec3::X, Vec3::Y, Vec3::Z];
    let mut step = 8.0 * DEG;
    while step >= 0.5 * DEG - 1e-6 {
        for _sweep in 0..4 {
            let mut improved = false;
            for j in usize::from(!clavicle_free)..4 {
                for ax in axes {
                    for sign in [1.0f32, -1.0] {
                        let q = (Quat::from_axis_angle(ax, sign * step) * rots[j]).normalize();
                        let (q, _) = clamp_to(limits, rig.ids[j], q);
                        let mut trial = rots;
                        trial[j] = q;
                        let a = arm_points(rig, frame, centres, &trial, clavicle_free);
                        let sc = score(&a);
                        if sc < best - 1e-5 {
                            (best, rots, at) = (sc, trial, a);
                            improved = true;
                            break;
                        }
                    }
                }
            }
            if !improved {
                break;
            }
        }
        step *= 0.5;
    }
    (best < first - 1e-4).then_some((rots, at))
}

/// Where an arm posed with `rots` (clavicle, shoulder, elbow, wrist locals; the clavicle
/// only when `clavicle_free`, else the base pose's) puts its joints.
#[derive(Clone, Copy, Debug)]
pub struct ArmPoints {
    pub shoulder_pos: Vec3,
    pub elbow_pos: Vec3,
    pub wrist_pos: Vec3,
    /// The hand's world rotation (after the wrist's own).
    pub hand_rot: Quat,
    /// The world rotation of the shoulder's parent frame.
    pub shoulder_parent_rot: Quat,
}

/// Forward kinematics of the arm with the rotations `rots` (see [`ArmPoints`]).
pub fn arm_points(
    rig: &ArmRig,
    frame: &Frame<'_>,
    centres: &[Vec3],
    rots: &[Quat; 4],
    clavicle_free: bool,
) -> ArmPoints {
    let anchor = frame.world[rig.anchor];
    let torso_rot = crate::resolve::rot_of(&anchor);
    let locals = |k: usize| {
        if k == rig.ks {
            rots[1]
        } else if k == rig.ke {
            rots[2]
        } else if k == rig.kw {
            rots[3]
        } else if Some(k) == rig.kc && clavicle_free {
            rots[0]
        } else {
            frame.local[rig.chain[k]]
        }
    };
    let mut out = ArmPoints {
        shoulder_pos: Vec3::ZERO,
        elbow_pos: Vec3::ZERO,
        wrist_pos: Vec3::ZERO,
        hand_rot: Quat::IDENTITY,
        shoulder_parent_rot: torso_rot,
    };
    fk_walk(
        rig,
        centres,
        &anchor,
        torso_rot,
        locals,
        rig.kw,
        |k, p, r| {
            if k == rig.ks {
                out.shoulder_pos = p;
                out.shoulder_parent_rot = r;
            }
            if k == rig.ke {
                out.elbow_pos = p;
            }
            if k == rig.kw {
                out.wrist_pos = p;
                out.hand_rot = r * rots[3];
            }
        },
    );
    out
}

/// A hand's collision points, wrist-relative in the hand's frame, with the ball around
/// them (hand-local centre, radius) for skipping the volumes it cannot reach.
pub struct HandPoints {
    pub points: Vec<Vec3>,
    pub centre: Vec3,
    pub radius: f32,
}

impl HandPoints {
    pub fn new(points: Vec<Vec3>) -> HandPoints {
        let mut h = HandPoints {
            points,
            centre: Vec3::ZERO,
            radius: 0.0,
        };
        h.bound();
        h
    }

    /// The same hand's points again, in the buffer it has (no allocation).
    pub fn refill(&mut self, points: impl Iterator<Item = Vec3>) {
        self.points.clear();
        self.points.extend(points);
        self.bound();
    }

    fn bound(&mut self) {
        let points = &self.points;
        let centre = points.iter().copied().sum::<Vec3>() / points.len().max(1) as f32;
        self.radius = points
            .iter()
            .map(|p| (*p - centre).length())
            .fold(0.0f32, f32::max);
        self.centre = centre;
    }
}

/// The deepest point inside the body (`vols`, whose joints turn as `world_rot` says) of
/// an arm posed with `rots` (as for [`arm_points`]): three points along the forearm and
/// the hand's points.  Its depth, way out and position, and the arm's points.
#[allow(clippy::too_many_arguments)]
pub fn deepest(
    rig: &ArmRig,
    frame: &Frame<'_>,
    centres: &[Vec3],
    rots: &[Quat; 4],
    clavicle_free: bool,
    hand: &HandPoints,
    vols: &PosedVolumes<'_>,
    world_rot: impl Fn(usize) -> Quat,
) -> (Option<(f32, Vec3, Vec3)>, ArmPoints) {
    let a = arm_points(rig, frame, centres, rots, clavicle_free);
    let worst = deepest_at(&a, hand, vols).map(|(d, v, p)| (d, vols.exit_from(v, world_rot, p), p));
    (worst, a)
}

/// The deepest of an arm's hand and forearm points (the arm's points `a`, as for
/// [`deepest`]) inside the body: its depth, volume and position; `None` when all are out.
/// The volumes out of reach of the hand's ball and of the forearm's are skipped.
pub fn deepest_at(
    a: &ArmPoints,
    hand: &HandPoints,
    vols: &PosedVolumes<'_>,
) -> Option<(f32, Volume, Vec3)> {
    let mut worst: Option<(f32, Volume, Vec3)> = None;
    let mut consider = |reach: [bool; 3], p: Vec3| {
        if let Some((d, v)) = vols.deepest_in(reach, p) {
            if d > worst.map_or(0.0, |w| w.0) {
                worst = Some((d, v, p));
            }
        }
    };
    let fc = a.elbow_pos.lerp(a.wrist_pos, 0.625);
    let reach = vols.reach(fc, (a.wrist_pos - a.elbow_pos).length() * 0.3);
    if reach != [false; 3] {
        for f in [0.35f32, 0.65, 0.9] {
            consider(reach, a.elbow_pos.lerp(a.wrist_pos, f));
        }
    }
    let reach = vols.reach(a.wrist_pos + a.hand_rot * hand.centre, hand.radius);
    if reach != [false; 3] {
        for l in &hand.points {
            consider(reach, a.wrist_pos + a.hand_rot * *l);
        }
    }
    worst
}

/// An arm posed in joint space (`rots`, as for [`arm_points`]) taken out of the body: while
/// its deepest point ([`deepest`]) is inside, the upper arm turns about the shoulder by the
/// angle that carries that point out along its way out, a few rounds.  The turn shrinks
/// to nothing as the point comes out, so a move corrected this way stays continuous from
/// sample to sample.  Near a touch a point may be `allowance` deep.  With the rotations,
/// the deepest point's depth where it is known to be within the allowance (`None`: it may
/// still be deeper).
#[allow(clippy::too_many_arguments)]
pub fn keep_out(
    rig: &ArmRig,
    frame: &Frame<'_>,
    centres: &[Vec3],
    mut rots: [Quat; 4],
    clavicle_free: bool,
    limits: Option<&LimitTable>,
    hand: &HandPoints,
    allowance: f32,
    vols: &PosedVolumes<'_>,
    world_rot: impl Fn(usize) -> Quat,
) -> ([Quat; 4], Option<f32>) {
    /// Taken out this far past the surface, so that rounding leaves it out.
    const MARGIN: f32 = 0.002;
    const ROUNDS: usize = 4;
    for _ in 0..ROUNDS {
        let (worst, a) = deepest(
            rig,
            frame,
            centres,
            &rots,
            clavicle_free,
            hand,
            vols,
            &world_rot,
        );
        let Some((d, dir, p)) = worst.filter(|w| w.0 > allowance) else {
            return (rots, Some(worst.map_or(0.0, |w| w.0)));
        };
        // Out by a margin where nothing may be inside; to the allowance where it may.
        let d = if allowance > 0.0 {
            d - allowance
        } else {
            d + MARGIN
        };
        let r = p - a.shoulder_pos;
        // A point in front of the shoulder leaves forward, sideways or up, never backward
        // (as the solved arm's wrist does): the shortest way out of a point deep in the
        // hip can be through the back, and RUG's arm on its way down to rest swung the
        // wrist behind the hip for a sample.
        let fwd = crate::resolve::rot_of(&frame.world[rig.anchor]) * Vec3::Z;
        let dir = if r.dot(fwd) > 0.0 {
            not_backward(dir, fwd)
        } else {
            dir
        };
        let axis = r.cross(dir);
        let (len, sin) = (r.length(), axis.length() / r.length().max(1e-6));
        if sin < 0.2 || len < 1e-3 {
            break;
        }
        let angle = (d / (len * sin)).min(20.0 * DEG);
        let turn = Quat::from_axis_angle(axis / axis.length(), angle);
        let p_rot = a.shoulder_parent_rot;
        let shoulder = (p_rot.inverse() * turn * p_rot * rots[1]).normalize();
        let (q, _) = clamp_to(limits, rig.ids[1], shoulder);
        if q.angle_between(rots[1]) < 1e-4 {
            break;
        }
        rots[1] = q;
    }
    (rots, None)
}

/// A way out of the body `dir` without its part backward (along `-fwd`): a point in front
/// of the body leaves it forward, sideways or up.
pub fn not_backward(dir: Vec3, fwd: Vec3) -> Vec3 {
    if dir.dot(fwd) < 0.0 {
        (dir - fwd * dir.dot(fwd)).normalize_or(fwd)
    } else {
        dir
    }
}

/// The torso-frame position of a wrist target relative to the shoulder, in arm lengths
/// (x outward, y up, z forward).
pub fn relative(rig: &ArmRig, frame: &Frame<'_>, centres: &[Vec3], target: Vec3) -> Vec3 {
    let anchor = frame.world[rig.anchor];
    let rot = crate::resolve::rot_of(&anchor);
    let s = frame.world[rig.shoulder].translation;
    let _ = centres;
    let v = rot.inverse() * (target - Vec3::from(s)) / rig.reach();
    Vec3::new(v.x * rig.side_sign, v.y, v.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use hanim::body::BodyInput;
    use hanim::{BodySide, Skeleton};

    fn setup() -> (Body, Vec<Affine3A>, Vec<Quat>) {
        let sk = Skeleton::canonical(3);
        let body = Body::build(&BodyInput {
            skeleton: &sk,
            sites: &[],
            probe: None,
        });
        let mut w = vec![Affine3A::IDENTITY; sk.len()];
        sk.world_transforms(&sk.neutral_pose(), &mut w);
        (body, w, vec![Quat::IDENTITY; sk.len()])
    }

    #[test]
    fn reaches_in_front_of_the_chest_palm_in() {
        let (body, world, local) = setup();
        let hand = body.hand(BodySide::Right);
        let rig = ArmRig::new(&body, hand);
        let frame = Frame {
            world: &world,
            local: &local,
        };
        let limits = LimitTable::anatomical();
        let s = body.skeleton.centres()[hand.chain.shoulder];
        let target = s + Vec3::new(0.12, -0.15, 0.3);
        // Fingers forward and a little left, palm facing left (toward the middle).
        let finger = Vec3::new(0.3, 0.0, 1.0).normalize();
        let palm = Vec3::new(1.0, 0.0, -0.3).normalize();
        let f = hand.frame;
        let from = hanim::Mat3::from_cols(f.finger, f.palm, f.finger.cross(f.palm));
        let to = hanim::Mat3::from_cols(finger, palm, finger.cross(palm));
        let q = Quat::from_mat3(&(to * from.transpose()));
        for sw in [0.0f32, 20.0, 40.0] {
            let ap = solve(
                &rig,
                &frame,
                body.skeleton.centres(),
                target,
                q,
                sw * DEG,
                Some(&limits),
                true,
            );
            eprintln!(
                "swivel {sw}: miss {:.4} turn {:.1} clamped {} sh {:?} el {:?} wr {:?}",
                ap.miss,
                ap.turn_miss.to_degrees(),
                ap.clamped,
                ap.shoulder.to_scaled_axis() * 57.3,
                ap.elbow.to_scaled_axis() * 57.3,
                ap.wrist.to_scaled_axis() * 57.3
            );
        }
        let ap = solve(
            &rig,
            &frame,
            body.skeleton.centres(),
            target,
            q,
            20.0 * DEG,
            Some(&limits),
            true,
        );
        assert!(ap.miss < 1e-3 && ap.turn_miss < 3.0 * DEG, "{ap:?}");
        // The mirror image on the left hand.
        let hand = body.hand(BodySide::Left);
        let rig = ArmRig::new(&body, hand);
        let s = body.skeleton.centres()[hand.chain.shoulder];
        let target = s + Vec3::new(-0.12, -0.15, 0.3);
        let finger = Vec3::new(-0.3, 0.0, 1.0).normalize();
        let palm = Vec3::new(-1.0, 0.0, -0.3).normalize();
        let f = hand.frame;
        let from = hanim::Mat3::from_cols(f.finger, f.palm, f.finger.cross(f.palm));
        let to = hanim::Mat3::from_cols(finger, palm, finger.cross(palm));
        let q = Quat::from_mat3(&(to * from.transpose()));
        for sw in [0.0f32, 20.0, 40.0] {
            let ap = solve(
                &rig,
                &frame,
                body.skeleton.centres(),
                target,
                q,
                sw * DEG,
                Some(&limits),
                true,
            );
            eprintln!(
                "left swivel {sw}: miss {:.4} turn {:.1} clamped {} sh {:?} el {:?} wr {:?}",
                ap.miss,
                ap.turn_miss.to_degrees(),
                ap.clamped,
                ap.shoulder.to_scaled_axis() * 57.3,
                ap.elbow.to_scaled_axis() * 57.3,
                ap.wrist.to_scaled_axis() * 57.3
            );
        }
        let ap = solve(
            &rig,
            &frame,
            body.skeleton.centres(),
            target,
            q,
            20.0 * DEG,
            Some(&limits),
            true,
        );
        assert!(ap.miss < 1e-3 && ap.turn_miss < 3.0 * DEG, "{ap:?}");
        // High and close: a fist pointing across at the top of the chest.
        let target = Vec3::new(0.039, 1.457, 0.185);
        let finger = Vec3::new(-0.707, 0.0, 0.707).normalize();
        let palm = Vec3::new(-0.707, 0.0, -0.707).normalize();
        let to = hanim::Mat3::from_cols(finger, palm, finger.cross(palm));
        let q = Quat::from_mat3(&(to * from.transpose()));
        for sw in (-30..=120).step_by(15) {
            let ap = solve(
                &rig,
                &frame,
                body.skeleton.centres(),
                target,
                q,
                sw as f32 * DEG,
                Some(&limits),
                true,
            );
            eprintln!(
                "high swivel {sw}: miss {:.4} turn {:.1} clamped {} sh {:.0} el {:.0} wr {:.0}",
                ap.miss,
                ap.turn_miss.to_degrees(),
                ap.clamped,
                ap.shoulder.to_scaled_axis() * 57.3,
                ap.elbow.to_scaled_axis() * 57.3,
                ap.wrist.to_scaled_axis() * 57.3
            );
        }
    }

    /// A touch whose written orientation the wrist cannot take (the fingers bent back far
    /// past its limit): the analytic solve leaves the fingertip off its contact; refining
    /// the joints together lands it, every joint within its limit.
    #[test]
    fn refinement_lands_a_contact_the_limits_kept_off() {
        let (body, world, local) = setup();
        let hand = body.hand(BodySide::Right);
        let rig = ArmRig::new(&body, hand);
        let frame = Frame {
            world: &world,
            local: &local,
        };
        let limits = LimitTable::anatomical();
        let centres = body.skeleton.centres();
        let s = centres[hand.chain.shoulder];
        let f = hand.frame;
        let from = hanim::Mat3::from_cols(f.finger, f.palm, f.finger.cross(f.palm));
        // Fingers up and back over the forearm, palm forward: far past the wrist's range
        // for a hand in front of the chest.
        let finger = Vec3::new(0.0, 0.4, -1.0).normalize();
        let palm = Vec3::new(0.0, -1.0, -0.4).normalize();
        let to = hanim::Mat3::from_cols(finger, palm, finger.cross(palm));
        let want = Quat::from_mat3(&(to * from.transpose()));
        let part = f.finger * 0.09;
        let wrist_target = s + Vec3::new(0.1, -0.2, 0.3);
        let contact = wrist_target + want * part;
        let ap = solve(
            &rig,
            &frame,
            centres,
            wrist_target,
            want,
            20.0 * DEG,
            Some(&limits),
            true,
        );
        let off = |wp: Vec3, r: Quat| (contact - (wp + r * part)).length();
        let before = off(ap.wrist_pos, ap.hand_rot);
        assert!(
            ap.clamped && before > 0.03,
            "the set-up must miss: {before}"
        );
        let (rots, refined) = refine_contact(
            &rig,
            &frame,
            centres,
            (Some(&limits), true),
            [ap.clavicle, ap.shoulder, ap.elbow, ap.wrist],
            |a: &ArmPoints| off(a.wrist_pos, a.hand_rot) + 0.01 * a.hand_rot.angle_between(want),
        )
        .expect("a refinement");
        let after = off(refined.wrist_pos, refined.hand_rot);
        assert!(after < 0.005, "fingertip {after} m off (was {before})");
        for (k, q) in rots[1..].iter().enumerate() {
            let id = rig.ids[k + 1].unwrap();
            let v = limits.get(id).and_then(|l| l.clamp(*q)).map(|(_, v)| v);
            assert!(
                v.is_none_or(|v| (v.value - v.bound).abs() < 1e-3),
                "joint {k} outside its limit: {v:?}"
            );
        }
        // The points it reports are the arm's.
        let p = arm_points(&rig, &frame, centres, &rots, true);
        assert!((p.wrist_pos - refined.wrist_pos).length() < 1e-5);
    }
}
