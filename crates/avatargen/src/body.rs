//! The body: joint centres and the shapes of the surface around them.
//!
//! Proportions (docs/avatars.md cites the tables):
//! * stature 1.75 m, the figure of the H-Anim 2.0 default joint centres (its `skull_vertex`
//!   feature point is at 1.750 m): trunk, legs, spine and skull base use those centres,
//!   made left–right symmetric;
//! * arm segment lengths after Drillis & Contini (1966) as tabulated by Winter (2009,
//!   table 4.1): upper arm 0.186 H, forearm 0.146 H (skin landmarks), here 0.300 m and
//!   0.265 m between joint centres;
//! * the hand after Buchholz, Armstrong & Goldstein (1992, table 2): segment lengths as
//!   fractions of hand length (0.108 H = 0.189 m), breadths after the ANSUR II summary
//!   statistics (Gordon et al. 2014; between the female and male means);
//! * the head and face after Farkas (1994): head breadth 148 mm, head length 191 mm,
//!   biocular width 89 mm, nose width 33 mm, mouth width 52 mm, upper lip 21 mm.

use crate::sdf::{smax, smin, smoothstep, Shape};
use hanim::{Affine3A, Quat, Skeleton, SkeletonBuilder, Vec3};

/// Surface materials.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Mat {
    Skin,
    Shirt,
    Trousers,
    Shoes,
    Hair,
    Lips,
    Mouth,
    Nail,
}

pub const MATERIALS: [Mat; 8] = [
    Mat::Skin,
    Mat::Shirt,
    Mat::Trousers,
    Mat::Shoes,
    Mat::Hair,
    Mat::Lips,
    Mat::Mouth,
    Mat::Nail,
];

/// A shape of the surface, moving with a joint.
#[derive(Clone, Copy, Debug)]
pub struct Prim {
    pub shape: Shape,
    pub joint: usize,
    pub mat: Mat,
    /// Blend width with the part it joins.
    pub k: f32,
}

/// A group of shapes blended into one another in order.
#[derive(Clone, Debug, Default)]
pub struct Part {
    pub prims: Vec<usize>,
}

/// One side's limbs.
#[derive(Clone, Debug, Default)]
pub struct Side {
    pub arm: Part,
    pub palm: Part,
    /// Thumb, index, middle, ring, little: each blended with the palm on its own.
    pub digits: Vec<Part>,
    pub leg: Part,
    pub fissure: Shape,
    pub eye: Vec3,
    pub shoulder_y: f32,
}

impl Default for Shape {
    fn default() -> Shape {
        Shape::ellipsoid(Vec3::ZERO, Vec3::splat(1e-3))
    }
}

/// Which part of the body a primitive belongs to (for skin weights: shapes of parts that
/// only touch never share a vertex).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PartId {
    Core,
    Arm(u8),
    Palm(u8),
    Digit(u8, u8),
    Leg(u8),
}

pub struct Body {
    pub skeleton: Skeleton,
    pub prims: Vec<Prim>,
    pub core: Part,
    pub upper_lip: Part,
    pub lower_lip: Part,
    pub hair: usize,
    pub sides: [Side; 2],
    pub eye_radius: f32,
    /// The lips' meeting line: height at the midline, half width, and depth.
    pub stomion: (f32, f32, f32),
}

pub const EYE_RADIUS: f32 = 0.0122;

/// How far the eyeballs sit in front of where they were first placed, the opening between
/// the lids staying where it is: far enough that the eyeball fills the socket behind the
/// opening (its front was 9–13 mm behind the lids' rim, and seen from the side the
/// socket's inside showed as a pink hollow between the rim and the eyeball), near enough
/// that it stays behind the skin around the opening (the skin at the outer corner curves
/// back: 8 mm would reach it).
pub const EYE_FORWARD: f32 = 0.0075;

/// Joint centres (left side; the right mirrors x).
fn custom_centre(name: &str) -> Option<Vec3> {
    let v = |x, y, z| Some(Vec3::new(x, y, z));
    let hand = |u: f32, d: f32, w: f32| {
        // Hand frame of the left hand: u dorsal (+x), d down the fingers, w toward the
        // thumb (+z).
        let wrist = Vec3::new(0.222, 0.868, -0.045);
        Some(wrist + Vec3::new(u, -d, w))
    };
    let f = finger_layout();
    let digit_joint = |k: usize, n: usize| -> Option<Vec3> {
        let fl = &f[k];
        let mut p = fl.base;
        for s in 0..n {
            p += fl.dirs[s] * fl.lengths[s];
        }
        hand(p.x, p.y, p.z)
    };
    match name {
        "humanoid_root" => v(0.0, 0.90, 0.0),
        "sacroiliac" => v(0.0, 0.945, -0.02),
        "l_hip" => v(0.0905, 0.915, 0.0),
        "l_knee" => v(0.094, 0.489, 0.031),
        "l_talocrural" => v(0.097, 0.070, -0.070),
        "l_tarsometatarsal_2" => v(0.098, 0.030, 0.010),
        "l_metatarsophalangeal_2" => v(0.098, 0.020, 0.095),
        "l_tarsal_distal_interphalangeal_2" => v(0.098, 0.016, 0.130),
        "l_sternoclavicular" => v(0.025, 1.465, 0.030),
        "l_acromioclavicular" => v(0.150, 1.455, -0.035),
        "l_shoulder" => v(0.182, 1.432, -0.035),
        "l_elbow" => v(0.203, 1.133, -0.052),
        "l_radiocarpal" => hand(0.0, 0.0, 0.0),
        "l_carpometacarpal_1" => digit_joint(0, 0),
        "l_metacarpophalangeal_1" => digit_joint(0, 1),
        "l_carpal_interphalangeal_1" => digit_joint(0, 2),
        "l_carpometacarpal_2" => digit_joint(1, 0),
        "l_metacarpophalangeal_2" => digit_joint(1, 1),
        "l_carpal_proximal_interphalangeal_2" => digit_joint(1, 2),
        "l_carpal_distal_interphalangeal_2" => digit_joint(1, 3),
        "l_carpometacarpal_3" => digit_joint(2, 0),
        "l_metacarpophalangeal_3" => digit_joint(2, 1),
        "l_carpal_proximal_interphalangeal_3" => digit_joint(2, 2),
        "l_carpal_distal_interphalangeal_3" => digit_joint(2, 3),
        "l_carpometacarpal_4" => digit_joint(3, 0),
        "l_metacarpophalangeal_4" => digit_joint(3, 1),
        "l_carpal_proximal_interphalangeal_4" => digit_joint(3, 2),
        "l_carpal_distal_interphalangeal_4" => digit_joint(3, 3),
        "l_carpometacarpal_5" => digit_joint(4, 0),
        "l_metacarpophalangeal_5" => digit_joint(4, 1),
        "l_carpal_proximal_interphalangeal_5" => digit_joint(4, 2),
        "l_carpal_distal_interphalangeal_5" => digit_joint(4, 3),
        "skullbase" => v(0.0, 1.615, 0.0),
        "temporomandibular" => v(0.0, 1.612, 0.018),
        "l_eyeball_joint" | "l_eyelid_joint" => v(0.0320, 1.634, 0.061 + EYE_FORWARD),
        "l_eyebrow_joint" => v(0.0330, 1.652, 0.082),
        _ => None,
    }
}

/// A digit in the left hand's frame (u dorsal, d down, w toward the thumb): base joint
/// (carpometacarpal), segment directions and lengths (metacarpal, phalanges; the last
/// length runs to the fingertip's skin), and radii at the base of each segment and at the
/// tip.
pub struct Digit {
    pub base: Vec3,
    pub dirs: Vec<Vec3>,
    pub lengths: Vec<f32>,
    pub radii: Vec<f32>,
}

pub const HAND_LENGTH: f32 = 0.189;

pub fn finger_layout() -> Vec<Digit> {
    let hl = HAND_LENGTH;
    let dir = |u: f32, d: f32, w: f32| Vec3::new(u, d, w).normalize();
    // Buchholz et al. (1992), table 2: segment length / hand length.
    let fingers = [
        // (CMC w, MCP (u, d, w), fan angle, [proximal, middle, distal], radii)
        (
            0.020,
            (0.002, 0.079, 0.029),
            0.05,
            [0.265, 0.143, 0.097],
            [0.0092, 0.0085, 0.0078, 0.0068],
        ),
        (
            0.006,
            (0.002, 0.083, 0.009),
            0.0,
            [0.277, 0.170, 0.108],
            [0.0094, 0.0088, 0.0080, 0.0070],
        ),
        (
            -0.007,
            (0.002, 0.079, -0.010),
            -0.05,
            [0.259, 0.165, 0.107],
            [0.0088, 0.0083, 0.0076, 0.0066],
        ),
        (
            -0.019,
            (0.001, 0.072, -0.027),
            -0.11,
            [0.206, 0.117, 0.093],
            [0.0078, 0.0073, 0.0067, 0.0059],
        ),
    ];
    let mut out = vec![Digit {
        base: Vec3::new(-0.010, 0.020, 0.018),
        dirs: vec![
            dir(-0.26, 0.86, 0.43),
            dir(-0.06, 0.97, 0.23),
            dir(0.07, 1.0, 0.0),
        ],
        // Metacarpal 0.251, proximal 0.196, distal 0.158 (+ 3 mm of pad).
        lengths: vec![0.251 * hl, 0.196 * hl, 0.158 * hl + 0.003],
        radii: vec![0.0125, 0.0105, 0.0095, 0.0080],
    }];
    for (cmc_w, (mu, md, mw), fan, ph, radii) in fingers {
        let base = Vec3::new(0.0, 0.018, cmc_w);
        let mcp = Vec3::new(mu, md, mw);
        let fan: f32 = fan;
        let d = Vec3::new(0.0, fan.cos(), fan.sin());
        out.push(Digit {
            base,
            dirs: vec![(mcp - base).normalize(), d, d, d],
            lengths: vec![
                (mcp - base).length(),
                ph[0] * hl,
                ph[1] * hl,
                ph[2] * hl + 0.003,
            ],
            radii: vec![0.0105, radii[0], radii[1], radii[2], radii[3]],
        });
    }
    out
}

/// Symmetric H-Anim default centres for the joints the table above leaves out.
fn default_centre(name: &str) -> Vec3 {
    let info = |n: &str| {
        hanim::tables::JOINTS
            .iter()
            .find(|j| j.name == n)
            .map(|j| Vec3::from(j.centre))
    };
    let c = info(name).unwrap_or(Vec3::ZERO);
    if let Some(rest) = name.strip_prefix("l_").or_else(|| name.strip_prefix("r_")) {
        let l = info(&format!("l_{rest}")).unwrap_or(c);
        let r = info(&format!("r_{rest}")).unwrap_or(c);
        let x = (l.x.abs() + r.x.abs()) * 0.5;
        let m = (l + r) * 0.5;
        Vec3::new(if name.starts_with("l_") { x } else { -x }, m.y, m.z)
    } else {
        Vec3::new(0.0, c.y, c.z)
    }
}

pub fn centre(name: &str) -> Vec3 {
    if let Some(rest) = name.strip_prefix("r_") {
        if let Some(c) = custom_centre(&format!("l_{rest}")) {
            return Vec3::new(-c.x, c.y, c.z);
        }
    }
    custom_centre(name).unwrap_or_else(|| default_centre(name))
}

fn skeleton() -> Skeleton {
    let canon = Skeleton::canonical(3);
    let mut b = SkeletonBuilder::new();
    for i in 0..canon.len() {
        let name = canon.name(i);
        b.add(name, canon.parent(i), centre(name))
            .expect("canonical skeleton");
    }
    b.build()
}

/// How far the arms are turned out from the trunk, about the shoulder in the body's
/// frontal plane, in the pose the skin is modelled in (radians; 30°).
///
/// The skeleton is the H-Anim neutral pose (arms hanging, palms in), but a skin modelled
/// there has the arm's inside and the trunk's side fused into one surface along the
/// whole arm: raising the arm then pulls a web of skin from the elbow down the trunk.
/// Modelled with the arms out, the arm's inside and the trunk's side are each their own
/// surface, joined only in the armpit; the skin is then skinned there and posed back into
/// the neutral pose through its own weights ([`crate::generate`]).
pub const MODEL_ABDUCTION: f32 = std::f32::consts::FRAC_PI_6;

/// The turn of side `s`'s arm (0 left, 1 right) from the neutral pose to the modelling
/// pose: about +z for the left arm (the hand moves out, to +x), −z for the right.
pub fn model_turn(s: usize, amount: f32) -> Quat {
    let a = MODEL_ABDUCTION * amount;
    Quat::from_rotation_z(if s == 0 { a } else { -a })
}

/// Side `s`'s shoulder centre, about which the arm turns into the modelling pose.
fn shoulder(s: usize) -> Vec3 {
    centre(if s == 0 { "l_shoulder" } else { "r_shoulder" })
}

/// A point of side `s`'s arm, from the neutral pose to the modelling pose.
pub fn model_point(s: usize, p: Vec3) -> Vec3 {
    let sh = shoulder(s);
    sh + model_turn(s, 1.0) * (p - sh)
}

/// A point of side `s`'s arm from the modelling pose back toward the neutral pose, by
/// `amount` of the turn (1: all the way).
pub fn unmodel_point(s: usize, amount: f32, p: Vec3) -> Vec3 {
    let sh = shoulder(s);
    sh + model_turn(s, amount).inverse() * (p - sh)
}

/// The side whose arm moves `joint` (the shoulder and every joint below it), if any.
pub fn arm_side(skeleton: &Skeleton, joint: usize) -> Option<usize> {
    let mut j = Some(joint);
    while let Some(i) = j {
        match skeleton.name(i) {
            "l_shoulder" => return Some(0),
            "r_shoulder" => return Some(1),
            _ => j = skeleton.parent(i),
        }
    }
    None
}

/// A joint's centre in the modelling pose (the arms' turned out).
pub fn modelled_centre(name: &str) -> Vec3 {
    let c = centre(name);
    let sk = canonical();
    match sk.find(name).and_then(|j| arm_side(sk, j)) {
        Some(s) => model_point(s, c),
        None => c,
    }
}

fn canonical() -> &'static Skeleton {
    static SK: std::sync::OnceLock<Skeleton> = std::sync::OnceLock::new();
    SK.get_or_init(skeleton)
}

/// Hand frame → humanoid coordinates for side `s` (0 left, 1 right), in the modelling
/// pose.
pub fn hand_point(s: usize, p: Vec3) -> Vec3 {
    let wrist = centre("l_radiocarpal");
    let q = wrist + Vec3::new(p.x, -p.y, p.z);
    let q = if s == 0 { q } else { Vec3::new(-q.x, q.y, q.z) };
    model_point(s, q)
}

/// A direction of the hand frame, in the modelling pose.
pub fn hand_dir(s: usize, d: Vec3) -> Vec3 {
    let q = Vec3::new(d.x, -d.y, d.z);
    let q = if s == 0 { q } else { Vec3::new(-q.x, q.y, q.z) };
    model_turn(s, 1.0) * q
}

impl Default for Body {
    fn default() -> Body {
        Body::new()
    }
}

impl Body {
    pub fn new() -> Body {
        let skeleton = skeleton();
        let mut prims = Vec::new();
        let j = |n: &str| skeleton.find(n).unwrap_or_else(|| panic!("joint {n}"));
        let add = |prims: &mut Vec<Prim>, part: &mut Part, shape, joint, mat, k| {
            prims.push(Prim {
                shape,
                joint,
                mat,
                k,
            });
            part.prims.push(prims.len() - 1);
        };
        let v = Vec3::new;
        let mut core = Part::default();
        use Mat::*;
        // Trunk.
        let ell = Shape::ellipsoid;
        add(
            &mut prims,
            &mut core,
            ell(v(0.0, 0.935, -0.008), v(0.166, 0.118, 0.112)),
            j("sacroiliac"),
            Trousers,
            0.0,
        );
        add(
            &mut prims,
            &mut core,
            ell(v(0.0, 1.035, -0.006), v(0.150, 0.10, 0.106)),
            j("vl5"),
            Shirt,
            0.06,
        );
        add(
            &mut prims,
            &mut core,
            ell(v(0.0, 1.135, 0.0), v(0.140, 0.12, 0.104)),
            j("vl2"),
            Shirt,
            0.06,
        );
        add(
            &mut prims,
            &mut core,
            ell(v(0.0, 1.25, 0.002), v(0.145, 0.12, 0.108)),
            j("vt12"),
            Shirt,
            0.06,
        );
        add(
            &mut prims,
            &mut core,
            ell(v(0.0, 1.335, 0.0), v(0.156, 0.125, 0.116)),
            j("vt8"),
            Shirt,
            0.06,
        );
        add(
            &mut prims,
            &mut core,
            ell(v(0.0, 1.400, -0.018), v(0.160, 0.070, 0.095)),
            j("vt4"),
            Shirt,
            0.05,
        );
        for s in [1.0f32, -1.0] {
            let side = if s > 0.0 { "l" } else { "r" };
            // Shoulder slope (trapezius) to the acromion.
            add(
                &mut prims,
                &mut core,
                Shape::capsule(
                    v(0.035 * s, 1.452, -0.032),
                    v(0.160 * s, 1.430, -0.035),
                    0.030,
                    0.037,
                ),
                j(&format!("{side}_sternoclavicular")),
                Shirt,
                0.06,
            );
            // Pectoral and shoulder blade masses.
            add(
                &mut prims,
                &mut core,
                Shape::ellipsoid(v(0.075 * s, 1.37, 0.035), v(0.075, 0.06, 0.07)),
                j("vt6"),
                Shirt,
                0.05,
            );
        }
        // Neck.
        add(
            &mut prims,
            &mut core,
            Shape::flat_capsule(
                v(0.0, 1.47, -0.018),
                v(0.0, 1.60, -0.008),
                0.056,
                0.050,
                Vec3::Z,
                0.95,
            ),
            j("vc5"),
            Skin,
            0.03,
        );
        // Head: cranium, midface, jaw, chin.
        add(
            &mut prims,
            &mut core,
            ell(v(0.0, 1.664, -0.006), v(0.0745, 0.090, 0.096)),
            j("skullbase"),
            Skin,
            0.03,
        );
        add(
            &mut prims,
            &mut core,
            ell(v(0.0, 1.603, 0.030), v(0.064, 0.062, 0.058)),
            j("skullbase"),
            Skin,
            0.03,
        );
        add(
            &mut prims,
            &mut core,
            ell(v(0.0, 1.562, 0.032), v(0.047, 0.034, 0.050)),
            j("temporomandibular"),
            Skin,
            0.03,
        );
        add(
            &mut prims,
            &mut core,
            ell(v(0.0, 1.533, 0.066), v(0.021, 0.017, 0.019)),
            j("temporomandibular"),
            Skin,
            0.012,
        );
        for s in [1.0f32, -1.0] {
            // Jaw line, gonion to chin.
            add(
                &mut prims,
                &mut core,
                Shape::capsule(
                    v(0.052 * s, 1.570, 0.002),
                    v(0.016 * s, 1.528, 0.062),
                    0.011,
                    0.010,
                ),
                j("temporomandibular"),
                Skin,
                0.02,
            );
            // Cheek bones.
            add(
                &mut prims,
                &mut core,
                Shape::ellipsoid(v(0.046 * s, 1.612, 0.057), v(0.022, 0.015, 0.018)),
                j("skullbase"),
                Skin,
                0.012,
            );
            // Cheeks.
            add(
                &mut prims,
                &mut core,
                Shape::ellipsoid(v(0.032 * s, 1.592, 0.064), v(0.016, 0.017, 0.012)),
                j("skullbase"),
                Skin,
                0.02,
            );
            // Ears.
            add(
                &mut prims,
                &mut core,
                Shape::oriented_ellipsoid(
                    v(0.0765 * s, 1.632, 0.010),
                    v(0.007, 0.030, 0.016),
                    v(0.0, 1.0, -0.25),
                    v(0.4 * s, 0.0, 1.0),
                ),
                j("skullbase"),
                Skin,
                0.006,
            );
        }
        // Brow ridge and nose.
        add(
            &mut prims,
            &mut core,
            Shape::capsule(
                v(-0.040, 1.650, 0.074),
                v(0.040, 1.650, 0.074),
                0.011,
                0.011,
            ),
            j("skullbase"),
            Skin,
            0.012,
        );
        add(
            &mut prims,
            &mut core,
            Shape::flat_capsule(
                v(0.0, 1.634, 0.080),
                v(0.0, 1.598, 0.102),
                0.0065,
                0.008,
                Vec3::X,
                0.8,
            ),
            j("skullbase"),
            Skin,
            0.006,
        );
        add(
            &mut prims,
            &mut core,
            ell(v(0.0, 1.5955, 0.1025), v(0.0095, 0.0095, 0.0105)),
            j("skullbase"),
            Skin,
            0.006,
        );
        for s in [1.0f32, -1.0] {
            add(
                &mut prims,
                &mut core,
                ell(v(0.0098 * s, 1.5918, 0.0910), v(0.0068, 0.0064, 0.0080)),
                j("skullbase"),
                Skin,
                0.005,
            );
        }
        // Hair: a shell over the cranium, cut at the hairline.
        prims.push(Prim {
            shape: ell(v(0.0, 1.672, -0.012), v(0.0800, 0.0885, 0.1025)),
            joint: j("skullbase"),
            mat: Hair,
            k: 0.004,
        });
        let hair = prims.len() - 1;
        // Lips: each blended with the face on its own, so the line where they meet stays.
        let stomion = (1.5612f32, 0.0235f32, 0.090f32);
        let mut upper_lip = Part::default();
        let mut lower_lip = Part::default();
        for s in [1.0f32, -1.0] {
            add(
                &mut prims,
                &mut upper_lip,
                Shape::capsule(
                    v(0.0235 * s, 1.5620, 0.0770),
                    v(0.0, 1.5650, 0.0895),
                    0.0020,
                    0.0036,
                ),
                j("skullbase"),
                Lips,
                0.006,
            );
            add(
                &mut prims,
                &mut lower_lip,
                Shape::capsule(
                    v(0.0225 * s, 1.5608, 0.0765),
                    v(0.0, 1.5565, 0.0870),
                    0.0020,
                    0.0042,
                ),
                j("temporomandibular"),
                Lips,
                0.006,
            );
        }

        let mut sides: [Side; 2] = [Side::default(), Side::default()];
        for (si, side) in sides.iter_mut().enumerate() {
            let s = if si == 0 { 1.0f32 } else { -1.0 };
            let nm = |n: &str| format!("{}_{n}", if si == 0 { "l" } else { "r" });
            let c = |n: &str| modelled_centre(&nm(n));
            let jj = |n: &str| j(&nm(n));
            let (sh, el, wr) = (c("shoulder"), c("elbow"), c("radiocarpal"));
            side.shoulder_y = sh.y;
            // The arm's own frame in the modelling pose.
            let turn = model_turn(si, 1.0);
            let arm_pt = |p: Vec3| model_point(si, p);
            let dorsal = turn * Vec3::new(s, 0.0, 0.0);
            // Arm: deltoid, upper arm, forearm in the sleeve, bare wrist.
            add(
                &mut prims,
                &mut side.arm,
                Shape::oriented_ellipsoid(
                    arm_pt(sh + v(0.006 * s, -0.035, 0.0)),
                    v(0.045, 0.065, 0.050),
                    turn * Vec3::Y,
                    turn * Vec3::Z,
                ),
                jj("shoulder"),
                Shirt,
                0.0,
            );
            add(
                &mut prims,
                &mut side.arm,
                Shape::capsule(arm_pt(sh + v(0.004 * s, -0.03, 0.0)), el, 0.046, 0.036),
                jj("shoulder"),
                Shirt,
                0.03,
            );
            let cuff = wr + (el - wr).normalize() * 0.045;
            add(
                &mut prims,
                &mut side.arm,
                Shape::flat_capsule(el, cuff, 0.0375, 0.0325, dorsal, 0.84),
                jj("elbow"),
                Shirt,
                0.03,
            );
            add(
                &mut prims,
                &mut side.arm,
                Shape::flat_capsule(
                    cuff + (el - wr).normalize() * 0.01,
                    wr + v(0.0, -0.004, 0.0),
                    0.0305,
                    0.0275,
                    dorsal,
                    0.68,
                ),
                jj("elbow"),
                Skin,
                0.004,
            );
            // Palm: carpus, metacarpals, palm pad, hypothenar.
            let hp = |p: Vec3| hand_point(si, p);
            add(
                &mut prims,
                &mut side.palm,
                Shape::oriented_ellipsoid(
                    hp(v(0.0, 0.012, 0.0)),
                    v(0.0165, 0.020, 0.027),
                    turn * Vec3::Y,
                    turn * Vec3::Z,
                ),
                jj("radiocarpal"),
                Skin,
                0.0,
            );
            let digits = finger_layout();
            for (k, dg) in digits.iter().enumerate().skip(1) {
                let a = hp(dg.base);
                let b = hp(dg.base + dg.dirs[0] * dg.lengths[0]);
                add(
                    &mut prims,
                    &mut side.palm,
                    Shape::flat_capsule(a, b, 0.0115, dg.radii[1] + 0.0012, dorsal, 0.92),
                    jj(&format!("carpometacarpal_{}", k + 1)),
                    Skin,
                    0.012,
                );
            }
            add(
                &mut prims,
                &mut side.palm,
                Shape::oriented_ellipsoid(
                    hp(v(-0.006, 0.045, 0.0)),
                    v(0.0115, 0.034, 0.027),
                    turn * Vec3::Y,
                    turn * Vec3::Z,
                ),
                jj("radiocarpal"),
                Skin,
                0.012,
            );
            add(
                &mut prims,
                &mut side.palm,
                Shape::oriented_ellipsoid(
                    hp(v(-0.005, 0.040, -0.020)),
                    v(0.0115, 0.028, 0.0125),
                    turn * Vec3::Y,
                    turn * Vec3::Z,
                ),
                jj("radiocarpal"),
                Skin,
                0.010,
            );
            // Digits.
            for (k, dg) in digits.iter().enumerate() {
                let mut part = Part::default();
                let names: Vec<String> = if k == 0 {
                    vec![
                        nm("carpometacarpal_1"),
                        nm("metacarpophalangeal_1"),
                        nm("carpal_interphalangeal_1"),
                    ]
                } else {
                    vec![
                        nm(&format!("metacarpophalangeal_{}", k + 1)),
                        nm(&format!("carpal_proximal_interphalangeal_{}", k + 1)),
                        nm(&format!("carpal_distal_interphalangeal_{}", k + 1)),
                    ]
                };
                // Fingers: the phalanges (the metacarpal is in the palm); thumb: its
                // metacarpal too, as the thenar eminence, with the web to the index.
                let first = if k == 0 { 0 } else { 1 };
                let mut p = dg.base;
                for seg in 0..dg.dirs.len() {
                    let q = p + dg.dirs[seg] * dg.lengths[seg];
                    if seg >= first {
                        let (ra, rb) = (dg.radii[seg], dg.radii[seg + 1]);
                        let last = seg + 1 == dg.dirs.len();
                        let end = if last { q - dg.dirs[seg] * rb } else { q };
                        let shape = Shape::flat_capsule(
                            hp(p),
                            hp(end),
                            ra,
                            rb,
                            if k == 0 {
                                hand_dir(si, v(0.3, 0.0, -1.0))
                            } else {
                                dorsal
                            },
                            if k == 0 { 0.86 } else { 0.9 },
                        );
                        let joint = j(&names[seg - first]);
                        let kb = if seg == first { 0.010 } else { 0.004 };
                        add(&mut prims, &mut part, shape, joint, Skin, kb);
                    }
                    p = q;
                }
                if k == 0 {
                    // Thenar eminence and the first web space.
                    add(
                        &mut prims,
                        &mut part,
                        Shape::oriented_ellipsoid(
                            hp(v(-0.011, 0.036, 0.015)),
                            v(0.012, 0.026, 0.014),
                            turn * Vec3::Y,
                            turn * Vec3::Z,
                        ),
                        j(&names[0]),
                        Skin,
                        0.012,
                    );
                    let mcp1 = dg.base + dg.dirs[0] * dg.lengths[0];
                    let idx = &digits[1];
                    let mcp2 = idx.base + idx.dirs[0] * idx.lengths[0];
                    add(
                        &mut prims,
                        &mut part,
                        Shape::flat_capsule(
                            hp(mcp1 + v(0.004, -0.006, -0.004)),
                            hp(mcp2 + v(-0.002, -0.012, 0.004)),
                            0.0055,
                            0.0055,
                            dorsal,
                            0.7,
                        ),
                        j(&names[0]),
                        Skin,
                        0.010,
                    );
                }
                side.digits.push(part);
            }
            // Leg: thigh, knee, calf, ankle, shoe.
            let (hip, knee, ankle) = (c("hip"), c("knee"), c("talocrural"));
            add(
                &mut prims,
                &mut side.leg,
                Shape::capsule(hip + v(0.012 * s, 0.0, 0.0), knee, 0.083, 0.056),
                jj("hip"),
                Trousers,
                0.0,
            );
            add(
                &mut prims,
                &mut side.leg,
                Shape::capsule(knee, ankle + v(0.0, 0.03, 0.0), 0.054, 0.037),
                jj("knee"),
                Trousers,
                0.03,
            );
            add(
                &mut prims,
                &mut side.leg,
                Shape::ellipsoid(knee + v(0.003 * s, -0.13, -0.028), v(0.045, 0.09, 0.045)),
                jj("knee"),
                Trousers,
                0.03,
            );
            let ball = c("metatarsophalangeal_2");
            add(
                &mut prims,
                &mut side.leg,
                Shape::flat_capsule(
                    v(ankle.x, 0.040, -0.088),
                    v(ball.x, 0.030, ball.z),
                    0.040,
                    0.045,
                    Vec3::Y,
                    0.72,
                ),
                jj("talocrural"),
                Shoes,
                0.02,
            );
            add(
                &mut prims,
                &mut side.leg,
                Shape::ellipsoid(v(ankle.x, 0.075, -0.065), v(0.040, 0.05, 0.045)),
                jj("talocrural"),
                Shoes,
                0.02,
            );
            add(
                &mut prims,
                &mut side.leg,
                Shape::flat_capsule(
                    v(ball.x, 0.028, ball.z),
                    v(ball.x - 0.004 * s, 0.025, 0.158),
                    0.044,
                    0.030,
                    Vec3::Y,
                    0.62,
                ),
                jj("metatarsophalangeal_2"),
                Shoes,
                0.02,
            );
            // The eye's opening between the lids, tilted up to the outer corner.
            let eye = c("eyeball_joint");
            side.eye = eye;
            let tilt = 0.09f32;
            side.fissure = Shape::oriented_ellipsoid(
                eye + v(-0.0030 * s, 0.0008, 0.0130 - EYE_FORWARD),
                v(0.0150, 0.0072, 0.0120),
                v(-tilt.sin() * s, tilt.cos(), 0.0),
                v(0.12 * s, 0.0, 1.0),
            );
        }
        Body {
            skeleton,
            prims,
            core,
            upper_lip,
            lower_lip,
            hair,
            sides,
            eye_radius: EYE_RADIUS,
            stomion,
        }
    }

    /// The transform from the neutral pose to the pose primitive `i` is modelled in: the
    /// arms' turn about their shoulder for the arm's and hand's shapes, none for the rest.
    pub fn model_from_neutral(&self, i: usize) -> Affine3A {
        match arm_side(&self.skeleton, self.prims[i].joint) {
            Some(s) => {
                let sh = shoulder(s);
                Affine3A::from_translation(sh)
                    * Affine3A::from_quat(model_turn(s, 1.0))
                    * Affine3A::from_translation(-sh)
            }
            None => Affine3A::IDENTITY,
        }
    }

    /// The part each primitive belongs to.
    pub fn part_of(&self) -> Vec<PartId> {
        let mut out = vec![PartId::Core; self.prims.len()];
        for (si, side) in self.sides.iter().enumerate() {
            let s = si as u8;
            for &i in &side.arm.prims {
                out[i] = PartId::Arm(s);
            }
            for &i in &side.palm.prims {
                out[i] = PartId::Palm(s);
            }
            for (k, d) in side.digits.iter().enumerate() {
                for &i in &d.prims {
                    out[i] = PartId::Digit(s, k as u8);
                }
            }
            for &i in &side.leg.prims {
                out[i] = PartId::Leg(s);
            }
        }
        out
    }

    /// How much shapes of part `b` may weigh on a vertex of part `a` at `p` (0–1): as much
    /// as the surfaces blend there.
    pub fn shares(&self, a: PartId, b: PartId, p: Vec3) -> f32 {
        use PartId::*;
        match (a, b) {
            _ if a == b => 1.0,
            (Core, Arm(s)) | (Arm(s), Core) => {
                let y = self.sides[s as usize].shoulder_y;
                smoothstep(y - 0.10, y - 0.03, p.y)
            }
            (Arm(s), Palm(t)) | (Palm(t), Arm(s)) if s == t => 1.0,
            (Palm(s), Digit(t, _)) | (Digit(t, _), Palm(s)) if s == t => 1.0,
            (Core, Leg(_)) | (Leg(_), Core) => 1.0,
            _ => 0.0,
        }
    }

    /// The hairline cut: positive below the hairline (no hair there).  The line is given
    /// by its height at azimuths around the head (0 in front, π at the back).
    fn hairline(p: Vec3) -> f32 {
        const LINE: [(f32, f32); 7] = [
            (0.0, 1.704),
            (0.45, 1.707),
            (0.80, 1.700),
            (1.05, 1.672),
            (1.25, 1.662),
            (1.75, 1.672),
            (3.15, 1.590),
        ];
        let a = p.x.atan2(p.z + 0.006).abs();
        let mut y = LINE[LINE.len() - 1].1;
        for w in LINE.windows(2) {
            if a <= w[1].0 {
                let t = (a - w[0].0) / (w[1].0 - w[0].0);
                let t = t * t * (3.0 - 2.0 * t);
                y = w[0].1 + (w[1].1 - w[0].1) * t;
                break;
            }
        }
        y - p.y
    }

    /// The distance to primitive `i` (the huge value when it is switched off).
    #[inline]
    fn d(&self, i: usize, p: Vec3, active: Option<&[bool]>) -> f32 {
        if let Some(a) = active {
            if !a[i] {
                return 1.0;
            }
        }
        if i == self.hair {
            let d = self.prims[i].shape.distance(p);
            return smax(d, Body::hairline(p), 0.004);
        }
        self.prims[i].shape.distance(p)
    }

    fn part(&self, part: &Part, p: Vec3, active: Option<&[bool]>) -> f32 {
        let mut d = f32::INFINITY;
        for (n, &i) in part.prims.iter().enumerate() {
            let di = self.d(i, p, active);
            d = if n == 0 {
                di
            } else {
                smin(d, di, self.prims[i].k)
            };
        }
        d
    }

    /// Signed distance to the whole surface, evaluating only `active` primitives (the
    /// others are taken as far away).
    pub fn distance(&self, p: Vec3, active: Option<&[bool]>) -> f32 {
        let mut core = self.part(&self.core, p, active);
        core = smin(core, self.d(self.hair, p, active), self.prims[self.hair].k);
        // Lips, each on its own.
        let ul = smin(core, self.part(&self.upper_lip, p, active), 0.005);
        let ll = smin(core, self.part(&self.lower_lip, p, active), 0.005);
        core = ul.min(ll);
        for side in &self.sides {
            core = smax(core, -side.fissure.distance(p), 0.0025);
        }
        let mut body = f32::INFINITY;
        for side in &self.sides {
            let palm = self.part(&side.palm, p, active);
            let mut hand = f32::INFINITY;
            for (k, dg) in side.digits.iter().enumerate() {
                let k_web = if k == 0 { 0.012 } else { 0.007 };
                hand = hand.min(smin(palm, self.part(dg, p, active), k_web));
            }
            let arm = smin(self.part(&side.arm, p, active), hand, 0.012);
            // Smooth into the trunk around the shoulder only (not in the armpit).
            let k_sh = 0.05 * smoothstep(side.shoulder_y - 0.10, side.shoulder_y - 0.03, p.y);
            body = body.min(smin(core, arm, k_sh));
            let leg = self.part(&side.leg, p, active);
            body = body.min(smin(core, leg, 0.03));
        }
        body
    }

    /// The primitive nearest to `p` (which decides the material and the first guess of
    /// the skin weights).
    pub fn nearest(&self, p: Vec3) -> usize {
        let mut best = (f32::INFINITY, 0);
        for i in 0..self.prims.len() {
            let d = self.d(i, p, None);
            // Hair wins where it is the surface.
            let d = if i == self.hair { d - 0.0015 } else { d };
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }

    /// A box around every primitive.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for p in &self.prims {
            let (a, b) = p.shape.bounds();
            lo = lo.min(a);
            hi = hi.max(b);
        }
        (lo - Vec3::splat(0.01), hi + Vec3::splat(0.01))
    }

    pub fn gradient(&self, p: Vec3, active: Option<&[bool]>) -> Vec3 {
        let e = 2e-4;
        let dx = self.distance(p + Vec3::X * e, active) - self.distance(p - Vec3::X * e, active);
        let dy = self.distance(p + Vec3::Y * e, active) - self.distance(p - Vec3::Y * e, active);
        let dz = self.distance(p + Vec3::Z * e, active) - self.distance(p - Vec3::Z * e, active);
        Vec3::new(dx, dy, dz).normalize_or(Vec3::Y)
    }

    /// Moves `p` onto the surface (a few Newton steps along the gradient).
    pub fn project(&self, mut p: Vec3, active: Option<&[bool]>) -> Vec3 {
        for _ in 0..3 {
            let d = self.distance(p, active);
            if d.abs() < 1e-6 {
                break;
            }
            p -= self.gradient(p, active) * d;
        }
        p
    }

    /// Where a ray from `from` along unit `dir` first meets the surface.
    pub fn cast(&self, from: Vec3, dir: Vec3) -> Option<Vec3> {
        let mut t = 0.0;
        for _ in 0..400 {
            let p = from + dir * t;
            let d = self.distance(p, None);
            if d < 1e-5 {
                return Some(self.project(p, None));
            }
            t += d.max(1e-4) * 0.7;
            if t > 3.0 {
                return None;
            }
        }
        None
    }
}
