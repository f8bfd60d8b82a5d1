//! Timing and rotation semantics of the animator, with exact expected values.

use animator::{compile, ease, CompileOptions, LimitTable, Timeline};
use hanim::{Quat, Skeleton, Vec3};
use notation::signstep::SignStep;
use notation::{NotationParser, Score};
use std::f32::consts::{FRAC_PI_2, PI};

fn score(body: &str) -> Score {
    let text =
        format!("<signstep>\n<library>\n<action>\n{body}\n</action>\n</library>\n</signstep>\n");
    SignStep
        .parse("t.signstep.xml", &text)
        .unwrap_or_else(|d| panic!("{}", d.render("t.signstep.xml", &text)))
}

fn timeline(body: &str, limits: bool) -> Timeline {
    let lt = LimitTable::anatomical();
    let opts = CompileOptions {
        limits: limits.then_some(&lt),
        action: None,
        ..Default::default()
    };
    compile(&score(body), &Skeleton::loa4(), &opts).unwrap()
}

fn turn(part: &str, axis: &str, angle: f32, speed: &str) -> String {
    format!(
        r#"<turn part="{part}"><rotation axis="{axis}" angle="{angle}"/><speed value="{speed}"/></turn>"#
    )
}

fn rot_at(tl: &Timeline, joint: &str, t: f64) -> Quat {
    let s = Skeleton::loa4();
    let mut pose = s.neutral_pose();
    tl.sample(t, &mut pose);
    pose.rotations[s.find(joint).unwrap()]
}

fn assert_quat_eq(a: Quat, b: Quat) {
    // q and -q are the same rotation.
    let d = a.dot(b).abs();
    assert!(d > 1.0 - 1e-5, "{a:?} != {b:?}");
}

#[test]
fn nested_seq_and_par_have_exact_start_and_end_times() {
    let body = format!(
        "<seq>\n{a}\n<par>\n{b}\n<seq>\n{c}\n{d}\n</seq>\n<par>\n{e}\n</par>\n</par>\n{f}\n</seq>",
        a = turn("l_shoulder", "x", -0.1, "fast"),
        b = turn("r_shoulder", "x", -0.1, "slow"),
        c = turn("l_elbow", "x", -0.1, "fast"),
        d = turn("l_elbow", "x", -0.1, "intermedia"),
        e = turn("l_wrist", "z", 0.1, "very_fast"),
        f = turn("skullbase", "y", 0.2, "very_slow"),
    );
    let tl = timeline(&body, true);
    let got: Vec<(&str, f64, f64, u32)> = tl
        .schedule()
        .iter()
        .map(|s| (s.joint.unwrap().name(), s.start, s.end, s.span.line))
        .collect();
    assert_eq!(
        got,
        vec![
            ("l_shoulder", 0.0, 0.5, 5),
            ("r_shoulder", 0.5, 2.5, 7),
            ("l_elbow", 0.5, 1.0, 9),
            ("l_radiocarpal", 0.5, 0.75, 13),
            ("l_elbow", 1.0, 2.0, 10),
            ("skullbase", 2.5, 6.5, 16),
        ]
    );
    assert_eq!(tl.duration(), 6.5);
}

#[test]
fn par_of_pars_ends_with_its_longest_child_and_holds_take_time() {
    let body = format!(
        "<seq><par><seq>{a}<hold><time value=\"3\" unit=\"second\"/></hold></seq>{b}</par>{c}</seq>",
        a = turn("l_elbow", "x", -0.1, "fast"),
        b = turn("r_elbow", "x", -0.1, "slow"),
        c = turn("l_elbow", "x", -0.1, "fast"),
    );
    let tl = timeline(&body, true);
    let s = tl.schedule();
    assert_eq!((s[0].start, s[0].end, s[0].kind), (0.0, 0.5, "turn"));
    assert_eq!((s[1].start, s[1].end), (0.0, 2.0));
    assert_eq!(
        (s[2].start, s[2].end, s[2].kind, s[2].joint),
        (0.5, 3.5, "hold", None)
    );
    assert_eq!((s[3].start, s[3].end), (3.5, 4.0));
    assert_eq!(tl.duration(), 4.0);
}

#[test]
fn relative_turns_compose_on_the_left_with_easing() {
    let body = format!(
        "<seq>{}{}</seq>",
        turn("l_shoulder", "x", -0.8, "intermedia"),
        turn("l_shoulder", "0 1 0", 0.6, "intermedia")
    );
    let tl = timeline(&body, false);
    let qx = Quat::from_rotation_x(-0.8);
    let qy = Quat::from_rotation_y(0.6);
    assert_quat_eq(rot_at(&tl, "l_shoulder", 0.0), Quat::IDENTITY);
    assert_quat_eq(rot_at(&tl, "l_shoulder", 1.0), qx);
    assert_quat_eq(rot_at(&tl, "l_shoulder", 2.0), qy * qx);
    // A quarter of the way through the first turn, eased.
    assert_quat_eq(
        rot_at(&tl, "l_shoulder", 0.25),
        Quat::from_rotation_x(-0.8 * ease(0.25)),
    );
    assert_quat_eq(
        rot_at(&tl, "l_shoulder", 1.5),
        Quat::from_rotation_y(0.6 * 0.5) * qx,
    );
    // Past the end the last pose holds; before the start, neutral.
    assert_quat_eq(rot_at(&tl, "l_shoulder", 99.0), qy * qx);
    assert_quat_eq(rot_at(&tl, "l_shoulder", -1.0), Quat::IDENTITY);
    assert_quat_eq(rot_at(&tl, "l_shoulder", f64::NAN), Quat::IDENTITY);
}

#[test]
fn absolute_turns_go_to_their_target_from_wherever_the_joint_is() {
    let body = format!(
        r#"<seq>{}<turn part="l_shoulder" mode="absolute"><rotation axis="z" angle="0.4"/><speed value="intermedia"/></turn>{}</seq>"#,
        turn("l_shoulder", "x", -0.8, "intermedia"),
        turn("l_shoulder", "x", -0.2, "intermedia"),
    );
    let tl = timeline(&body, false);
    let from = Quat::from_rotation_x(-0.8);
    let target = Quat::from_rotation_z(0.4);
    assert_quat_eq(rot_at(&tl, "l_shoulder", 1.5), from.slerp(target, 0.5));
    assert_quat_eq(rot_at(&tl, "l_shoulder", 2.0), target);
    // A relative turn after an absolute one builds on the target.
    assert_quat_eq(
        rot_at(&tl, "l_shoulder", 3.0),
        Quat::from_rotation_x(-0.2) * target,
    );
}

#[test]
fn rotations_are_not_commutative_and_order_follows_the_script() {
    // Thesis figure 5.1.4: a vector on +x turned about z then x ends on +z; about x then z,
    // on +y.
    let zx = timeline(
        &format!(
            "<seq>{}{}</seq>",
            turn("l_shoulder", "z", FRAC_PI_2, "fast"),
            turn("l_shoulder", "x", FRAC_PI_2, "fast")
        ),
        false,
    );
    let xz = timeline(
        &format!(
            "<seq>{}{}</seq>",
            turn("l_shoulder", "x", FRAC_PI_2, "fast"),
            turn("l_shoulder", "z", FRAC_PI_2, "fast")
        ),
        false,
    );
    let v1 = rot_at(&zx, "l_shoulder", 1.0) * Vec3::X;
    let v2 = rot_at(&xz, "l_shoulder", 1.0) * Vec3::X;
    assert!((v1 - Vec3::Z).length() < 1e-5, "{v1}");
    assert!((v2 - Vec3::Y).length() < 1e-5, "{v2}");
}

#[test]
fn overlapping_turns_on_one_joint_compose_in_document_order() {
    let a = turn("l_shoulder", "x", -0.6, "intermedia");
    let b = turn("l_shoulder", "y", 0.4, "intermedia");
    let ab = timeline(&format!("<par>{a}{b}</par>"), false);
    let ba = timeline(&format!("<par>{b}{a}</par>"), false);
    let (qx, qy) = (Quat::from_rotation_x(-0.6), Quat::from_rotation_y(0.4));
    assert_quat_eq(rot_at(&ab, "l_shoulder", 1.0), qy * qx);
    assert_quat_eq(rot_at(&ba, "l_shoulder", 1.0), qx * qy);
    let half = |q: f32| q * 0.5;
    assert_quat_eq(
        rot_at(&ab, "l_shoulder", 0.5),
        Quat::from_rotation_y(half(0.4)) * Quat::from_rotation_x(half(-0.6)),
    );
    // A later-written action that ends earlier still composes after the earlier-written one.
    let long = turn("l_shoulder", "x", -0.6, "slow");
    let short = turn("l_shoulder", "y", 0.4, "fast");
    let tl = timeline(&format!("<par>{long}{short}</par>"), false);
    assert_quat_eq(
        rot_at(&tl, "l_shoulder", 1.0),
        qy * Quat::from_rotation_x(-0.6 * 0.5),
    );
    assert_quat_eq(rot_at(&tl, "l_shoulder", 2.0), qy * qx);
}

#[test]
fn no_gimbal_lock_through_ninety_degrees_of_pitch() {
    // Euler angles lose a degree of freedom at 90° of pitch: afterwards yaw and roll turn
    // about the same axis.  With quaternions turns about x and about z after a 90° turn
    // about y stay distinct, and the path stays smooth.
    let pitch = turn("humanoid_root", "y", FRAC_PI_2, "intermedia");
    let tx = timeline(
        &format!(
            "<seq>{pitch}{}</seq>",
            turn("humanoid_root", "x", 0.7, "intermedia")
        ),
        false,
    );
    let tz = timeline(
        &format!(
            "<seq>{pitch}{}</seq>",
            turn("humanoid_root", "z", 0.7, "intermedia")
        ),
        false,
    );
    let qy = Quat::from_rotation_y(FRAC_PI_2);
    let rx = rot_at(&tx, "humanoid_root", 2.0);
    let rz = rot_at(&tz, "humanoid_root", 2.0);
    assert_quat_eq(rx, Quat::from_rotation_x(0.7) * qy);
    assert_quat_eq(rz, Quat::from_rotation_z(0.7) * qy);
    assert!(
        rx.angle_between(rz) > 0.5,
        "x and z turns collapsed into one"
    );
    // Smooth path: at 200 fps no frame jumps more than the peak eased angular speed allows.
    let three = timeline(
        &format!(
            "<seq>{pitch}{}{}</seq>",
            turn("humanoid_root", "x", PI, "intermedia"),
            turn("humanoid_root", "z", FRAC_PI_2, "intermedia")
        ),
        false,
    );
    let mut prev = rot_at(&three, "humanoid_root", 0.0);
    for i in 1..=600 {
        let q = rot_at(&three, "humanoid_root", i as f64 / 200.0);
        assert!((q.length() - 1.0).abs() < 1e-5);
        // smoothstep peaks at 1.5x the mean speed: π rad/s * 1.5 / 200 fps.
        assert!(
            q.angle_between(prev) < PI * 1.5 / 200.0 + 1e-3,
            "jump at frame {i}"
        );
        prev = q;
    }
    let expected = Quat::from_rotation_z(FRAC_PI_2) * Quat::from_rotation_x(PI) * qy;
    assert_quat_eq(rot_at(&three, "humanoid_root", 3.0), expected);
}

#[test]
fn a_long_way_turn_goes_the_long_way() {
    // 270° about y is not the same path as -90°, though it ends in the same place.
    let tl = timeline(&turn("humanoid_root", "y", 1.5 * PI, "intermedia"), false);
    assert_quat_eq(
        rot_at(&tl, "humanoid_root", 0.5),
        Quat::from_rotation_y(0.75 * PI),
    );
}

#[test]
fn limits_clamp_with_a_warning_naming_joint_limit_and_line() {
    let body = format!(
        "<seq>\n{}\n{}\n</seq>",
        turn("l_elbow", "x", -1.0, "fast"),
        turn("l_elbow", "x", -2.0, "fast")
    );
    let tl = timeline(&body, true);
    assert_eq!(tl.warnings().len(), 1, "{:?}", tl.warnings());
    let w = &tl.warnings()[0];
    assert_eq!(w.span.unwrap().line, 6);
    assert!(w.message.contains("l_elbow"), "{}", w.message);
    assert!(w.message.contains("lower limit about x"), "{}", w.message);
    assert!(w.message.contains("-2.618"), "{}", w.message);
    // Clamped to 150° of flexion.
    assert_quat_eq(
        rot_at(&tl, "l_elbow", 1.0),
        Quat::from_rotation_x(-150f32.to_radians()),
    );
    // The clamped pose is reached smoothly: halfway through the second action we are
    // halfway (eased) from -1.0 to -2.618 rad.
    let mid = rot_at(&tl, "l_elbow", 0.75);
    let expected = -1.0 + (-150f32.to_radians() + 1.0) * 0.5;
    assert_quat_eq(mid, Quat::from_rotation_x(expected));
    // Without limits nothing is clamped.
    let free = timeline(&body, false);
    assert!(free.warnings().is_empty());
    assert_quat_eq(rot_at(&free, "l_elbow", 1.0), Quat::from_rotation_x(-3.0));
}

#[test]
fn the_head_cannot_turn_all_the_way_round() {
    // Thesis §5.1.5: turning the head 360° about the vertical is impossible even though it
    // ends facing forward again.  2π - 0.1 about y ends at -0.1 rad, inside the ±90° limit,
    // but passes outside it: the animator warns and takes the short way round.
    let tl = timeline(&turn("skullbase", "y", 2.0 * PI - 0.1, "slow"), true);
    assert_eq!(tl.warnings().len(), 1, "{:?}", tl.warnings());
    assert!(tl.warnings()[0]
        .message
        .contains("skullbase would pass its limit about y on the way"));
    assert_quat_eq(rot_at(&tl, "skullbase", 2.0), Quat::from_rotation_y(-0.1));
    assert_quat_eq(rot_at(&tl, "skullbase", 1.0), Quat::from_rotation_y(-0.05));
    // Ending outside the limit is clamped.
    let tl = timeline(&turn("skullbase", "y", 2.5, "slow"), true);
    assert_eq!(tl.warnings().len(), 1);
    assert!(tl.warnings()[0]
        .message
        .contains("skullbase turned past its upper limit about y"));
    assert_quat_eq(
        rot_at(&tl, "skullbase", 2.0),
        Quat::from_rotation_y(FRAC_PI_2),
    );
}

#[test]
fn right_side_limits_mirror_the_left() {
    // Left finger flexion is -z; on the right hand it is +z.
    let l = timeline(&turn("l_index2", "z", -2.5, "fast"), true);
    let r = timeline(&turn("r_index2", "z", 2.5, "fast"), true);
    assert_eq!(l.warnings().len(), 1);
    assert_eq!(r.warnings().len(), 1);
    let ql = rot_at(&l, "l_index2", 1.0);
    let qr = rot_at(&r, "r_index2", 1.0);
    assert!((ql.to_scaled_axis().z + 110f32.to_radians()).abs() < 1e-4);
    assert!((qr.to_scaled_axis().z - 110f32.to_radians()).abs() < 1e-4);
    // Extension past the limit is clamped on both sides too.
    assert_eq!(
        timeline(&turn("r_index2", "z", -1.0, "fast"), true)
            .warnings()
            .len(),
        1
    );
}

#[test]
fn translations_add_up() {
    let body = r#"<seq>
      <trans part="humanoid_root"><dir axis="z" distance="0.1"/><speed value="fast"/></trans>
      <trans part="humanoid_root"><dir axis="0 1 0" distance="-0.05"/><speed value="fast"/></trans>
    </seq>"#;
    let tl = timeline(body, true);
    let s = Skeleton::loa4();
    let mut pose = s.neutral_pose();
    tl.sample(0.5, &mut pose);
    assert!((pose.translations[0] - Vec3::new(0.0, 0.0, 0.1)).length() < 1e-6);
    tl.sample(0.75, &mut pose);
    assert!((pose.translations[0] - Vec3::new(0.0, -0.025, 0.1)).length() < 1e-6);
    tl.sample(1.0, &mut pose);
    assert!((pose.translations[0] - Vec3::new(0.0, -0.05, 0.1)).length() < 1e-6);
}

#[test]
fn articulation_check_warns_once_per_missing_joint_with_the_loa() {
    let body = format!(
        "<seq>{}{}{}</seq>",
        turn("r_index1", "z", 0.5, "fast"),
        turn("r_index1", "z", 0.2, "fast"),
        turn("r_elbow", "x", -0.5, "fast")
    );
    let sc = score(&body);
    let loa1 = Skeleton::canonical(1);
    let tl = compile(&sc, &loa1, &CompileOptions::default()).unwrap();
    assert_eq!(tl.warnings().len(), 1, "{:?}", tl.warnings());
    let w = &tl.warnings()[0];
    assert!(
        w.message.contains("no joint r_metacarpophalangeal_2"),
        "{}",
        w.message
    );
    assert!(
        w.message.contains("level of articulation is 1"),
        "{}",
        w.message
    );
    assert_eq!(
        w.help[0],
        "its nearest ancestor in the avatar is r_radiocarpal"
    );
    assert_eq!(w.span.unwrap().line, 4);
    // The timing is kept; only the elbow moves.
    assert_eq!(tl.duration(), 1.5);
    let moved: Vec<&str> = tl.moved_joints().map(|j| loa1.name(j)).collect();
    assert_eq!(moved, vec!["r_elbow"]);
    assert!(!tl.schedule()[0].articulated);
    let mut pose = loa1.neutral_pose();
    tl.sample(1.5, &mut pose);
}

#[test]
fn frame_times_cover_the_whole_animation() {
    let tl = timeline(&turn("l_elbow", "x", -0.5, "intermedia"), true);
    let t: Vec<f64> = tl.frame_times(4.0).collect();
    assert_eq!(t, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    let t: Vec<f64> = tl.frame_times(3.0).collect();
    assert_eq!(t.len(), 4);
    assert!(*t.last().unwrap() >= 1.0 - 1e-6);
}

/// A flood of limit violations (issue 13, item 5): the first `MAX_WARNINGS` are kept in
/// full, the rest only counted by kind; the animation is clamped all the same.
#[test]
fn a_flood_of_limit_warnings_keeps_the_first_and_counts_the_rest() {
    let body = format!(
        "<seq>{}</seq>",
        turn("l_elbow", "x", 3.0, "very_fast").repeat(5000)
    );
    let tl = timeline(&body, true);
    assert_eq!(tl.warnings().len(), animator::MAX_WARNINGS);
    assert!(tl.warnings().iter().all(|w| w.kind == "joint limit"));
    let more: Vec<_> = tl.more_warnings().iter().collect();
    assert_eq!(more, [("joint limit", 5000 - animator::MAX_WARNINGS)]);
    // Clamped to the limit at the end, as when every warning was kept.
    let q = rot_at(&tl, "l_elbow", tl.duration());
    let lim = LimitTable::anatomical();
    assert!(lim
        .get(hanim::JointId::from_name("l_elbow").unwrap())
        .unwrap()
        .contains(q));
}
