//! Joint rotation limits and clamping.
//!
//! A limit bounds a joint's rotation *vector* (the axis times the angle of its local
//! rotation, in the parent's axes: the logarithm of the quaternion), one interval per axis,
//! like H-Anim's `llimit`/`ulimit`.  For a rotation about a single axis the component is
//! simply the angle about that axis; combined rotations are bounded without any Euler
//! decomposition, so no gimbal lock can occur.
//!
//! The anatomical table ([`LimitTable::anatomical`]) is documented in `docs/joint-limits.md`
//! with its sources.  Following the thesis (§5.1.5), ranges are relaxed rather than tight:
//! they stop impossible rotations (a head turned 360°, a knee bent forward) without getting
//! in the way of transcription.

use hanim::tables::JOINT_COUNT;
use hanim::{JointId, Quat, Side, Vec3};

/// Lower and upper bounds of a joint's rotation vector, radians per parent axis.
///
/// A joint with a `twist` (shoulder, elbow, wrist: the long axis of the limb, +y in the
/// neutral pose) is bounded as swing and twist: the rotation is split into a twist about
/// that axis and a swing perpendicular to it; the twist angle is bounded by `twist`, the
/// swing's rotation vector by `lower`/`upper` (whose y range is then unused).  Flexing an
/// elbow and turning the forearm are then bounded each by its own range, however they
/// combine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimit {
    pub lower: Vec3,
    pub upper: Vec3,
    /// Bounds of the twist about +y (radians), for swing–twist joints.
    pub twist: Option<(f32, f32)>,
}

/// What clamping found: which axis was out of range (0–2: x, y, z of the rotation vector,
/// or of the swing of a swing–twist joint; 3: its twist), by how much, and the bound used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Violation {
    pub axis: usize,
    pub value: f32,
    pub bound: f32,
}

/// `q` split as a swing–twist limit splits it: swing · twist, the twist about +y.  Returns
/// the swing (the one with w ≥ 0) and the twist's angle in (−π, π].
pub(crate) fn swing_twist_y(q: Quat) -> (Quat, f32) {
    let q = if q.w < 0.0 { -q } else { q };
    let t = Quat::from_xyzw(0.0, q.y, 0.0, q.w);
    let t = if t.length_squared() < 1e-12 {
        Quat::IDENTITY
    } else {
        t.normalize()
    };
    let swing = (q * t.inverse()).normalize();
    let swing = if swing.w < 0.0 { -swing } else { swing };
    let mut angle = 2.0 * hanim::math::fast_atan2(t.y, t.w);
    if angle > std::f32::consts::PI {
        angle -= std::f32::consts::TAU;
    }
    (swing, angle)
}

impl JointLimit {
    pub const fn new(lower: [f32; 3], upper: [f32; 3]) -> Self {
        JointLimit {
            lower: Vec3::from_array(lower),
            upper: Vec3::from_array(upper),
            twist: None,
        }
    }

    /// A swing–twist limit: the swing's rotation vector within `lower`/`upper` (x and z),
    /// the twist about +y within `twist`.
    pub const fn swing_twist(lower: [f32; 3], upper: [f32; 3], twist: (f32, f32)) -> Self {
        JointLimit {
            lower: Vec3::from_array(lower),
            upper: Vec3::from_array(upper),
            twist: Some(twist),
        }
    }

    /// The same limit for the joint on the other side of the body: mirroring in the
    /// x = 0 plane keeps the x component of a rotation vector and negates y and z.
    pub fn mirrored(self) -> Self {
        JointLimit {
            lower: Vec3::new(self.lower.x, -self.upper.y, -self.upper.z),
            upper: Vec3::new(self.upper.x, -self.lower.y, -self.lower.z),
            twist: self.twist.map(|(lo, hi)| (-hi, -lo)),
        }
    }

    /// How far inside this limit `q` is: the least distance (radians) from its rotation
    /// vector to a bound, for a limit without twist and a rotation of at most 2 rad;
    /// `None` otherwise (outside, a swing–twist limit, or a larger rotation).  Near the
    /// identity the rotation vector moves no faster than (θ/2)/sin(θ/2) ≤ 1.31 times the
    /// rotation (θ ≤ 2.5 rad), so a rotation within d of one with margin m is inside
    /// while 1.31·d < m.
    pub fn inner_margin(&self, q: Quat) -> Option<f32> {
        if self.twist.is_some() {
            return None;
        }
        let v = hanim::math::fast_scaled_axis(q);
        if v.length() > 2.0 {
            return None;
        }
        let m = (v - self.lower).min(self.upper - v).min_element();
        (m >= 0.0).then_some(m)
    }

    /// The twist of `q` about +y (radians, in (−π, π]) as this limit splits a rotation
    /// (swing · twist), for a limit that bounds its twist; `None` for one that does not.
    pub fn twist_of(&self, q: Quat) -> Option<f32> {
        self.twist.map(|_| swing_twist_y(q).1)
    }

    /// Clamps `q` into the limit.  Returns the clamped rotation and the worst violation, or
    /// `None` when `q` is within the limit (a small tolerance absorbs rounding).
    pub fn clamp(&self, q: Quat) -> Option<(Quat, Violation)> {
        const TOLERANCE: f32 = 1e-3;
        // q and -q are one rotation; the one with w >= 0 has the rotation vector of length
        // at most π.
        let q = if q.w < 0.0 { -q } else { q };
        if let Some((tlo, thi)) = self.twist {
            let (swing, angle) = swing_twist_y(q);
            let sv = hanim::math::fast_scaled_axis(swing);
            let lo = Vec3::new(self.lower.x, f32::NEG_INFINITY, self.lower.z);
            let hi = Vec3::new(self.upper.x, f32::INFINITY, self.upper.z);
            let sc = sv.clamp(lo, hi);
            let tc = angle.clamp(tlo, thi);
            let ex = (sv - sc).abs();
            let et = (angle - tc).abs();
            let (axis, excess, value, bound) = if et >= ex.x && et >= ex.z {
                (3, et, angle, tc)
            } else if ex.x >= ex.z {
                (0, ex.x, sv.x, sc.x)
            } else {
                (2, ex.z, sv.z, sc.z)
            };
            if excess <= TOLERANCE {
                return None;
            }
            let clamped = (Quat::from_scaled_axis(sc) * Quat::from_rotation_y(tc)).normalize();
            return Some((clamped, Violation { axis, value, bound }));
        }
        let v = hanim::math::fast_scaled_axis(q);
        let clamped = v.clamp(self.lower, self.upper);
        let excess = (v - clamped).abs();
        let axis = if excess.x >= excess.y && excess.x >= excess.z {
            0
        } else if excess.y >= excess.z {
            1
        } else {
            2
        };
        if excess[axis] <= TOLERANCE {
            return None;
        }
        let bound = clamped[axis];
        Some((
            Quat::from_scaled_axis(clamped).normalize(),
            Violation {
                axis,
                value: v[axis],
                bound,
            },
        ))
    }
}

impl JointLimit {
    /// Whether `q` is within the limit (with the same tolerance as [`JointLimit::clamp`]).
    pub fn contains(&self, q: Quat) -> bool {
        self.clamp(q).is_none()
    }
}

/// Per-joint limits for the H-Anim joints; joints without an entry are free.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitTable {
    limits: Vec<Option<JointLimit>>,
}

impl Default for LimitTable {
    fn default() -> Self {
        LimitTable::anatomical()
    }
}

const DEG: f32 = std::f32::consts::PI / 180.0;

/// Left-side (and central) anatomical limits in degrees, `[lower xyz], [upper xyz]`, in
/// H-Anim axes (x to the humanoid's left, y up, z forward).  Sources and derivations:
/// `docs/joint-limits.md`.  Right-side joints use the mirror image.
#[rustfmt::skip]
const ANATOMICAL: &[(&str, [f32; 3], [f32; 3])] = &[
    // Spine: each vertebra a share of the whole column's range; relaxed.
    ("sacroiliac", [-60.0, -60.0, -45.0], [60.0, 60.0, 45.0]),
    ("vl5", [-45.0, -30.0, -30.0], [45.0, 30.0, 30.0]),
    ("vl4", [-30.0, -20.0, -20.0], [30.0, 20.0, 20.0]),
    ("vl3", [-30.0, -20.0, -20.0], [30.0, 20.0, 20.0]),
    ("vl2", [-30.0, -20.0, -20.0], [30.0, 20.0, 20.0]),
    ("vl1", [-30.0, -20.0, -20.0], [30.0, 20.0, 20.0]),
    ("vt12", [-20.0, -20.0, -20.0], [20.0, 20.0, 20.0]),
    ("vt11", [-20.0, -20.0, -20.0], [20.0, 20.0, 20.0]),
    ("vt10", [-20.0, -20.0, -20.0], [20.0, 20.0, 20.0]),
    ("vt9", [-20.0, -20.0, -20.0], [20.0, 20.0, 20.0]),
    ("vt8", [-20.0, -20.0, -20.0], [20.0, 20.0, 20.0]),
    ("vt7", [-20.0, -20.0, -20.0], [20.0, 20.0, 20.0]),
    ("vt6", [-20.0, -60.0, -20.0], [20.0, 60.0, 20.0]),
    ("vt5", [-20.0, -20.0, -20.0], [20.0, 20.0, 20.0]),
    ("vt4", [-20.0, -20.0, -20.0], [20.0, 20.0, 20.0]),
    ("vt3", [-20.0, -20.0, -20.0], [20.0, 20.0, 20.0]),
    ("vt2", [-20.0, -20.0, -20.0], [20.0, 20.0, 20.0]),
    ("vt1", [-40.0, -60.0, -40.0], [40.0, 60.0, 40.0]),
    // Neck: the cervical column together flexes ~50°, extends ~60°, rotates ~80°, bends ~45°.
    ("vc7", [-30.0, -30.0, -25.0], [30.0, 30.0, 25.0]),
    ("vc6", [-30.0, -30.0, -25.0], [30.0, 30.0, 25.0]),
    ("vc5", [-30.0, -30.0, -25.0], [30.0, 30.0, 25.0]),
    ("vc4", [-50.0, -60.0, -40.0], [60.0, 60.0, 40.0]),
    ("vc3", [-30.0, -30.0, -25.0], [30.0, 30.0, 25.0]),
    ("vc2", [-50.0, -60.0, -40.0], [60.0, 60.0, 40.0]),
    ("vc1", [-30.0, -45.0, -25.0], [30.0, 45.0, 25.0]),
    // Head on the neck (thesis §5.1.5: never more than 90° each way about the vertical).
    ("skullbase", [-60.0, -90.0, -45.0], [60.0, 90.0, 45.0]),
    // Face.
    ("temporomandibular", [-3.0, -10.0, -10.0], [35.0, 10.0, 10.0]),
    ("l_eyeball_joint", [-35.0, -45.0, -10.0], [35.0, 45.0, 10.0]),
    ("l_eyelid_joint", [-30.0, -5.0, -5.0], [80.0, 5.0, 5.0]),
    ("l_eyebrow_joint", [-20.0, -10.0, -20.0], [20.0, 10.0, 20.0]),
    // Shoulder girdle.
    ("l_sternoclavicular", [-30.0, -30.0, -15.0], [30.0, 30.0, 45.0]),
    ("l_acromioclavicular", [-20.0, -20.0, -20.0], [20.0, 20.0, 20.0]),
    // Shoulder: flexion (arm forward) is -x up to 180°, extension +x 60°; abduction +z
    // 180°, adduction -z 45° (across the body); rotation about the arm ±90°.
    ("l_shoulder", [-180.0, -100.0, -45.0], [60.0, 100.0, 180.0]),
    // Elbow: flexion -x up to 150°, a little hyperextension; forearm pronation/supination
    // about y (H-Anim has no radioulnar joint); the relaxed z range lets a bent elbow
    // swing (thesis §5.1.5, figure 5.1.9).
    ("l_elbow", [-150.0, -90.0, -30.0], [10.0, 90.0, 30.0]),
    // Wrist: palm faces the thigh (-x for the left hand) in the neutral pose, so flexion is
    // -z (80°), extension +z (70°); radial deviation -x (20°), ulnar +x (35°); twist ±90°.
    ("l_radiocarpal", [-35.0, -90.0, -80.0], [35.0, 90.0, 70.0]),
    ("l_midcarpal_1", [-20.0, -20.0, -20.0], [20.0, 20.0, 20.0]),
    ("l_midcarpal_2", [-10.0, -10.0, -10.0], [10.0, 10.0, 10.0]),
    ("l_midcarpal_3", [-10.0, -10.0, -10.0], [10.0, 10.0, 10.0]),
    ("l_midcarpal_4_5", [-15.0, -15.0, -15.0], [15.0, 15.0, 15.0]),
    // Thumb: carpometacarpal is a saddle joint with a wide range; relaxed.
    ("l_carpometacarpal_1", [-70.0, -70.0, -70.0], [70.0, 70.0, 70.0]),
    ("l_metacarpophalangeal_1", [-40.0, -30.0, -80.0], [40.0, 30.0, 20.0]),
    ("l_carpal_interphalangeal_1", [-15.0, -15.0, -90.0], [15.0, 15.0, 20.0]),
    // Fingers: flexion toward the palm is -z.  Metacarpals barely move (4th, 5th a little);
    // MCP flexes 90° and extends 45°, spreads ±25° about x; PIP flexes 110°; DIP 90°.
    ("l_carpometacarpal_2", [-5.0, -5.0, -10.0], [5.0, 5.0, 5.0]),
    ("l_metacarpophalangeal_2", [-25.0, -20.0, -90.0], [25.0, 20.0, 45.0]),
    ("l_carpal_proximal_interphalangeal_2", [-10.0, -10.0, -110.0], [10.0, 10.0, 5.0]),
    ("l_carpal_distal_interphalangeal_2", [-10.0, -10.0, -90.0], [10.0, 10.0, 15.0]),
    ("l_carpometacarpal_3", [-5.0, -5.0, -10.0], [5.0, 5.0, 5.0]),
    ("l_metacarpophalangeal_3", [-25.0, -20.0, -90.0], [25.0, 20.0, 45.0]),
    ("l_carpal_proximal_interphalangeal_3", [-10.0, -10.0, -110.0], [10.0, 10.0, 5.0]),
    ("l_carpal_distal_interphalangeal_3", [-10.0, -10.0, -90.0], [10.0, 10.0, 15.0]),
    ("l_carpometacarpal_4", [-10.0, -10.0, -20.0], [10.0, 10.0, 5.0]),
    ("l_metacarpophalangeal_4", [-25.0, -20.0, -90.0], [25.0, 20.0, 45.0]),
    ("l_carpal_proximal_interphalangeal_4", [-10.0, -10.0, -110.0], [10.0, 10.0, 5.0]),
    ("l_carpal_distal_interphalangeal_4", [-10.0, -10.0, -90.0], [10.0, 10.0, 15.0]),
    ("l_carpometacarpal_5", [-15.0, -15.0, -30.0], [15.0, 15.0, 5.0]),
    ("l_metacarpophalangeal_5", [-30.0, -20.0, -90.0], [30.0, 20.0, 45.0]),
    ("l_carpal_proximal_interphalangeal_5", [-10.0, -10.0, -110.0], [10.0, 10.0, 5.0]),
    ("l_carpal_distal_interphalangeal_5", [-10.0, -10.0, -90.0], [10.0, 10.0, 15.0]),
    // Legs: hip flexion (thigh forward) -x 125°, extension +x 30°; abduction +z 45°,
    // adduction -z 30°; rotation ±45°.  Knee flexion brings the shank back: +x up to 150°.
    ("l_hip", [-125.0, -45.0, -30.0], [30.0, 45.0, 45.0]),
    ("l_knee", [-5.0, -30.0, -5.0], [150.0, 30.0, 5.0]),
    // Ankle: dorsiflexion (toes up) -x 20°, plantar flexion +x 50°; inversion/eversion.
    ("l_talocrural", [-20.0, -30.0, -35.0], [50.0, 30.0, 35.0]),
    ("l_talocalcaneonavicular", [-10.0, -20.0, -25.0], [10.0, 20.0, 25.0]),
    ("l_tarsometatarsal_2", [-20.0, -10.0, -10.0], [20.0, 10.0, 10.0]),
    ("l_metatarsophalangeal_2", [-70.0, -10.0, -10.0], [40.0, 10.0, 10.0]),
];

/// Joints bounded as swing and twist about their limb's long axis (+y); their table's y
/// range is the twist range.
const SWING_TWIST: &[&str] = &["l_shoulder", "l_elbow", "l_radiocarpal"];

impl LimitTable {
    /// No limits at all.
    pub fn unlimited() -> Self {
        LimitTable {
            limits: vec![None; JOINT_COUNT],
        }
    }

    /// The built-in anatomical table (see `docs/joint-limits.md`).
    pub fn anatomical() -> Self {
        let mut t = LimitTable::unlimited();
        for &(name, lo, hi) in ANATOMICAL {
            let id = JointId::from_name(name).expect("limit table names are H-Anim names");
            let (lo, hi) = (lo.map(|d| d * DEG), hi.map(|d| d * DEG));
            let limit = if SWING_TWIST.contains(&name) {
                JointLimit::swing_twist(lo, hi, (lo[1], hi[1]))
            } else {
                JointLimit::new(lo, hi)
            };
            t.set(id, Some(limit));
            if id.side() == Side::Left {
                t.set(id.mirror(), Some(limit.mirrored()));
            }
        }
        t
    }

    pub fn get(&self, joint: JointId) -> Option<&JointLimit> {
        self.limits[joint.index()].as_ref()
    }

    pub fn set(&mut self, joint: JointId, limit: Option<JointLimit>) {
        self.limits[joint.index()] = limit;
    }

    /// Number of joints with a limit.
    pub fn len(&self) -> usize {
        self.limits.iter().filter(|l| l.is_some()).count()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The claim `within_limit` relies on: two rotations with margins m₁, m₂ whose half
    /// angle d satisfies 1.6·d < min(m₁, m₂) have every slerp between them inside.
    #[test]
    fn arcs_between_rotations_well_inside_stay_inside() {
        let l = JointLimit::new([-0.3, -1.2, 0.0], [1.4, 0.4, 1.9]);
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 40) as f32 / (1u64 << 24) as f32
        };
        let mut tried = 0;
        for _ in 0..200_000 {
            let v = |r: &mut dyn FnMut() -> f32| {
                Vec3::new(-0.3 + 1.7 * r(), -1.2 + 1.6 * r(), 1.9 * r())
            };
            let (a, b) = (
                Quat::from_scaled_axis(v(&mut rnd)),
                Quat::from_scaled_axis(v(&mut rnd)),
            );
            let (Some(ma), Some(mb)) = (l.inner_margin(a), l.inner_margin(b)) else {
                continue;
            };
            let half = a.angle_between(b) * 0.5;
            if !(half <= 0.5 && half * 1.6 < ma.min(mb)) {
                continue;
            }
            tried += 1;
            for k in 1..16 {
                let q = a.slerp(b, k as f32 / 16.0);
                assert!(l.clamp(q).is_none(), "{a:?} {b:?} at {k}/16");
            }
        }
        assert!(tried > 1000, "only {tried} pairs qualified");
        // The margin itself: the least distance to a bound, none outside or for twists.
        let m = l.inner_margin(Quat::from_scaled_axis(Vec3::new(0.2, 0.1, 0.5)));
        assert!((m.unwrap() - 0.3).abs() < 1e-3, "{m:?}");
        assert_eq!(
            l.inner_margin(Quat::from_scaled_axis(Vec3::new(1.5, 0.0, 0.5))),
            None
        );
        assert_eq!(
            l.inner_margin(Quat::from_scaled_axis(Vec3::new(0.0, 0.0, -0.1))),
            None
        );
        let t = JointLimit::swing_twist([-1.0; 3], [1.0; 3], (-1.0, 1.0));
        assert_eq!(t.inner_margin(Quat::IDENTITY), None);
    }

    #[test]
    fn mirrored_limits_swap_y_and_z() {
        let l = JointLimit::new([-1.0, -2.0, -3.0], [4.0, 5.0, 6.0]);
        let m = l.mirrored();
        assert_eq!(m.lower, Vec3::new(-1.0, -5.0, -6.0));
        assert_eq!(m.upper, Vec3::new(4.0, 2.0, 3.0));
        assert_eq!(m.mirrored(), l);
    }

    #[test]
    fn clamp_single_axis() {
        let l = JointLimit::new([-1.0, -0.5, -0.5], [1.0, 0.5, 0.5]);
        assert!(l.clamp(Quat::from_rotation_x(0.9)).is_none());
        let (q, v) = l.clamp(Quat::from_rotation_x(1.5)).unwrap();
        assert!(q.angle_between(Quat::from_rotation_x(1.0)) < 1e-5);
        assert_eq!(v.axis, 0);
        assert!((v.value - 1.5).abs() < 1e-5);
        assert!((v.bound - 1.0).abs() < 1e-6);
    }

    #[test]
    fn table_covers_both_sides() {
        let t = LimitTable::anatomical();
        let l = *t.get(JointId::from_name("l_elbow").unwrap()).unwrap();
        let r = *t.get(JointId::from_name("r_elbow").unwrap()).unwrap();
        assert_eq!(r, l.mirrored());
        assert!(t.get(JointId::ROOT).is_none());
        // Every finger joint is limited.
        for f in ["r_index1", "r_index2", "r_index3", "l_pinky3", "l_thumb2"] {
            assert!(t.get(JointId::from_name(f).unwrap()).is_some(), "{f}");
        }
        // The ranges contain the neutral pose.
        for j in JointId::all() {
            if let Some(l) = t.get(j) {
                assert!(l.clamp(Quat::IDENTITY).is_none(), "{j}");
            }
        }
    }
}
