//! The example signs put the hands where their comments say: checked with forward
//! kinematics on the canonical LOA-4 skeleton at the sign's key moments.

use animator::{compile, CompileOptions, LimitTable, Timeline};
use hanim::{Skeleton, Vec3};
use notation::signstep::SignStep;
use notation::NotationParser;

struct Sign {
    tl: Timeline,
    skeleton: Skeleton,
}

fn sign(name: &str) -> Sign {
    let path = format!(
        "{}/../../examples/signs/{name}.signstep.xml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let score = SignStep.parse(&path, &text).unwrap();
    let skeleton = Skeleton::loa4();
    let limits = LimitTable::anatomical();
    let tl = compile(
        &score,
        &skeleton,
        &CompileOptions {
            limits: Some(&limits),
            action: None,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(tl.warnings().is_empty(), "{name}: {:?}", tl.warnings());
    Sign { tl, skeleton }
}

impl Sign {
    fn at(&self, t: f64, joint: &str) -> Vec3 {
        let mut pose = self.skeleton.neutral_pose();
        self.tl.sample(t, &mut pose);
        self.skeleton.world_positions(&pose)[self.skeleton.find(joint).unwrap()]
    }
    /// Wrist-to-`joint` distance relative to the open hand's: 1 straight, smaller curled.
    fn curl(&self, t: f64, joint: &str) -> f32 {
        let neutral = self.skeleton.centres();
        let (j, w) = (
            self.skeleton.find(joint).unwrap(),
            self.skeleton.find("r_wrist").unwrap(),
        );
        let open = (neutral[j] - neutral[w]).length();
        (self.at(t, joint) - self.at(t, "r_wrist")).length() / open
    }

    /// Outward normal of the palm (from the back of the hand through the palm), from the
    /// hand's rotation: in the neutral pose the left palm faces -x, the right +x.
    fn palm(&self, t: f64, side: char) -> Vec3 {
        let mut pose = self.skeleton.neutral_pose();
        self.tl.sample(t, &mut pose);
        let mut m = vec![hanim::Affine3A::IDENTITY; self.skeleton.len()];
        self.skeleton.world_transforms(&pose, &mut m);
        let j = self.skeleton.find(&format!("{side}_wrist")).unwrap();
        let n = if side == 'l' { Vec3::NEG_X } else { Vec3::X };
        m[j].transform_vector3(n).normalize()
    }
}

fn near(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).length() < tol
}

#[test]
fn home_fingertips_meet_in_front_of_the_chest_and_tap() {
    let s = sign("home");
    let (l, r) = (s.at(0.8, "l_middle3"), s.at(0.8, "r_middle3"));
    assert!(near(l, r, 0.03), "{l} {r}");
    assert!(
        l.x.abs() < 0.03 && (1.25..1.40).contains(&l.y) && l.z > 0.3,
        "{l}"
    );
    assert!(s.palm(0.8, 'r').x > 0.4 && s.palm(0.8, 'l').x < -0.4);
    // They part a little, then touch again.
    assert!((s.at(1.2, "l_middle3") - s.at(1.2, "r_middle3")).length() > 0.08);
    assert!(near(s.at(1.6, "l_middle3"), s.at(1.6, "r_middle3"), 0.03));
    // And the arms come down at the end.
    assert!(near(
        s.at(3.5, "r_middle3"),
        Skeleton::loa4().centres()[s.skeleton.find("r_middle3").unwrap()],
        1e-4
    ));
}

#[test]
fn thank_you_starts_at_the_chin_and_ends_forward_palm_up() {
    let s = sign("thank-you");
    let tip = s.at(1.0, "r_middle3");
    assert!(near(tip, Vec3::new(0.0, 1.56, 0.09), 0.08), "{tip}");
    assert!(s.palm(1.0, 'r').z < -0.8, "palm faces the signer");
    let end = s.at(2.2, "r_middle3");
    assert!(end.z > 0.45 && end.y < tip.y, "{end}");
    let up = s.palm(2.2, 'r').y;
    assert!(up > 0.6, "palm up: {up}");
}

#[test]
fn hello_salutes_from_the_temple() {
    let s = sign("hello");
    let tip = s.at(0.9, "r_middle3");
    assert!(tip.y > 1.58 && (-0.15..-0.07).contains(&tip.x), "{tip}");
    assert!(s.palm(0.9, 'r').z > 0.7, "palm forward");
    let out = s.at(1.35, "r_middle3");
    assert!(out.x < tip.x && out.z > tip.z + 0.05, "{out}");
}

#[test]
fn yes_is_a_nodding_fist() {
    let s = sign("yes");
    let wrist = s.at(1.0, "r_wrist");
    for f in ["r_index3", "r_middle3", "r_ring3", "r_pinky3"] {
        assert!(s.curl(1.0, f) < 0.7, "{f} not curled");
    }
    assert!(wrist.y > 1.2 && wrist.z > 0.2, "{wrist}");
    assert!(
        (s.at(1.5, "r_middle3") - s.at(1.0, "r_middle3")).length() > 0.03,
        "no nod"
    );
}

#[test]
fn no_snaps_index_and_middle_onto_the_thumb() {
    let s = sign("no");
    assert!(s.curl(1.0, "r_index3") > 0.95 && s.curl(1.0, "r_middle3") > 0.95);
    assert!(s.curl(1.0, "r_ring3") < 0.7 && s.curl(1.0, "r_pinky3") < 0.7);
    assert!(s.curl(1.25, "r_index3") < 0.85, "index did not snap shut");
    assert!(
        (s.at(1.25, "skullbase") - s.at(1.0, "skullbase")).length() < 1e-6,
        "the skull base stays put"
    );
}

#[test]
fn weight_and_maybe_differ_only_in_the_non_manual_part() {
    let w = sign("weight");
    let m = sign("maybe");
    assert!(
        w.palm(0.8, 'l').y > 0.9 && w.palm(0.8, 'r').y > 0.9,
        "palms up"
    );
    assert!(w.at(1.2, "l_middle3").y > w.at(1.2, "r_middle3").y + 0.1);
    assert!(w.at(2.0, "r_middle3").y > w.at(2.0, "l_middle3").y + 0.1);
    for t in [0.8, 1.2, 2.0, 2.8] {
        for j in ["l_middle3", "r_middle3"] {
            // The shoulders rise in MAYBE, lifting the hands a little; otherwise the same.
            assert!(near(w.at(t, j), m.at(t, j), 0.05), "{j} at {t}");
        }
    }
    let mut pose = m.skeleton.neutral_pose();
    m.tl.sample(1.0, &mut pose);
    let head = m.skeleton.find("skullbase").unwrap();
    assert!(
        pose.rotations[head].angle_between(hanim::Quat::IDENTITY) > 0.25,
        "head tilts"
    );
    let brow = m.skeleton.find("l_eyebrow_joint").unwrap();
    assert!(pose.translations[brow].y > 0.005, "eyebrows rise");
}

#[test]
fn dont_know_touches_the_forehead_then_moves_away() {
    let s = sign("dont-know");
    let tip = s.at(1.0, "r_middle3");
    // The fingertips on the right side of the forehead (not the palm over the eye).
    assert!(near(tip, Vec3::new(-0.05, 1.69, 0.05), 0.05), "{tip}");
    let end = s.at(2.15, "r_middle3");
    assert!(end.x < -0.3, "{end}");
    assert!(s.palm(2.15, 'r').y < -0.8, "palm down");
}
