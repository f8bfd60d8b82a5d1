//! Single NGT signs whose realisation was wrong in a way a signer sees, each held to what
//! the fix made of it (the corpus test holds the figures over all signs; these say which
//! sign and why).  They need the shared test data and say so when it is missing.

use animator::{LimitTable, Timeline};
use hanim::{Affine3A, Body, BodySide, Vec3};
use notation::NotationParser;

mod common;

struct Realised {
    avatar: avatar::Avatar,
    body: Body,
    tl: Timeline,
}

/// A path's mean distance from its centroid (the corpus test's circle radius).
fn mean_radius(path: &[Vec3]) -> f32 {
    let c = path.iter().copied().sum::<Vec3>() / path.len() as f32;
    path.iter().map(|q| (*q - c).length()).sum::<f32>() / path.len() as f32
}

fn realise(gloss: &str) -> Option<Realised> {
    let dir = common::testdata(gloss)?;
    let path = dir.join(format!("notation/sigml/performs_NGT/{gloss}.sigml"));
    let text = std::fs::read_to_string(&path).expect("the corpus sign");
    let score = notation::sigml::Sigml
        .parse(&path.to_string_lossy(), &text)
        .expect("it parses");
    let avatar = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&avatar);
    let tl = common::realise(&score, &avatar.skeleton, &body, &LimitTable::anatomical())
        .expect("it realises");
    Some(Realised { avatar, body, tl })
}

impl Realised {
    /// A joint's positions at `fps` between `t0` and `t1`, in the torso's frame.
    fn track(&self, joint: usize, (t0, t1): (f32, f32), fps: f32) -> Vec<Vec3> {
        let sk = &self.avatar.skeleton;
        let mut pose = sk.neutral_pose();
        let mut world = vec![Affine3A::IDENTITY; sk.len()];
        let n = (((t1 - t0) * fps).ceil() as usize).max(1);
        (0..=n)
            .map(|k| {
                let t = t0 + (t1 - t0) * k as f32 / n as f32;
                self.tl.sample(f64::from(t), &mut pose);
                sk.world_transforms(&pose, &mut world);
                let torso = world[self.body.torso_joint];
                torso
                    .inverse()
                    .transform_point3(Vec3::from(world[joint].translation))
            })
            .collect()
    }

    fn wrist(&self, side: BodySide) -> usize {
        self.body.hand(side).chain.wrist
    }

    /// The greatest distance over the sign (60 samples a second) between the left hand's
    /// `joint` and the mirror image of the right hand's.
    fn mirror_error(&self, joint: impl Fn(BodySide) -> usize) -> f32 {
        let span = (0.0, self.tl.duration() as f32);
        let right = self.track(joint(BodySide::Right), span, 60.0);
        let left = self.track(joint(BodySide::Left), span, 60.0);
        right
            .iter()
            .zip(&left)
            .map(|(p, q)| (Vec3::new(-p.x, p.y, p.z) - *q).length())
            .fold(0.0f32, f32::max)
    }

    /// That the sign has `n` straight moves and each moves its wrist within ±20 % of the
    /// written chord (the corpus test's tolerance).
    fn straight_moves_as_written(&self, n: usize) {
        let straight = self.straight_moves();
        assert_eq!(straight.len(), n, "straight moves");
        for (p, moved) in straight {
            let want = p.chord.length();
            assert!(
                (moved - want).abs() <= 0.2 * want,
                "the {:?} hand's move at {:.2} s moved {:.1} cm of {:.1}",
                p.hand,
                p.start,
                moved * 100.0,
                want * 100.0
            );
        }
    }

    /// `of` the body's world transforms at each of the frames a 30 fps video shows.
    fn at_frames<T>(&self, of: impl Fn(&[Affine3A]) -> T) -> Vec<T> {
        let sk = &self.avatar.skeleton;
        let mut pose = sk.neutral_pose();
        let mut world = vec![Affine3A::IDENTITY; sk.len()];
        self.tl
            .frame_times(30.0)
            .map(|t| {
                self.tl.sample(t, &mut pose);
                sk.world_transforms(&pose, &mut world);
                of(&world)
            })
            .collect()
    }

    /// A joint's largest move between two of the frames a 30 fps video shows (the corpus
    /// test's elbow-jump measure).
    fn largest_frame_step(&self, joint: usize) -> f32 {
        let path = self.at_frames(|world| Vec3::from(world[joint].translation));
        path.windows(2)
            .map(|w| (w[1] - w[0]).length())
            .fold(0.0f32, f32::max)
    }

    /// A joint's largest change of velocity between two frames at 30 fps (the second
    /// difference of its positions: the corpus test's wrist-snap measure), in metres a frame.
    fn largest_frame_snap(&self, joint: usize) -> f32 {
        let path = self.at_frames(|world| Vec3::from(world[joint].translation));
        path.windows(3)
            .map(|w| (w[2] - w[1] * 2.0 + w[0]).length())
            .fold(0.0f32, f32::max)
    }

    /// A joint's largest turn (of its world rotation) between two frames at 30 fps.
    fn largest_frame_turn(&self, joint: usize) -> f32 {
        let rots =
            self.at_frames(|world| hanim::Quat::from_mat3a(&world[joint].matrix3).normalize());
        rots.windows(2)
            .map(|w| w[1].angle_between(w[0]))
            .fold(0.0f32, f32::max)
    }

    /// That the `side` wrist never moves `most` metres or more between two frames at 30 fps.
    fn steps_within(&self, side: BodySide, most: f32) {
        let step = self.largest_frame_step(self.wrist(side));
        assert!(
            step < most,
            "the {side:?} wrist moved {:.1} cm in a frame",
            step * 100.0
        );
    }

    /// That the `side` wrist's velocity never changes by `most` metres a frame or more
    /// between two frames at 30 fps.
    fn snaps_within(&self, side: BodySide, most: f32) {
        let snap = self.largest_frame_snap(self.wrist(side));
        assert!(
            snap < most,
            "the {side:?} wrist's velocity changed by {:.1} cm a frame",
            snap * 100.0
        );
    }

    /// That the `side` hand never turns by `deg` or more between two frames at 30 fps.
    fn turns_within(&self, side: BodySide, deg: f32) {
        let worst = self.largest_frame_turn(self.wrist(side));
        assert!(
            worst < deg.to_radians(),
            "the {side:?} hand turned {:.0}° in a frame",
            worst.to_degrees()
        );
    }

    /// When the hands' rise from rest (the reach that starts at 0) ends.
    fn rise_end(&self) -> f32 {
        self.tl
            .schedule()
            .iter()
            .filter(|s| s.joint.is_none() && s.kind == "reach" && s.start < 1e-3)
            .map(|s| s.end as f32)
            .fold(0.0f32, f32::max)
    }

    /// How deep either upper arm's axis (halfway and three quarters of the way from the
    /// shoulder to the elbow, and the elbow) goes into the body, at 30 fps.
    fn upper_arm_depth(&self) -> f32 {
        let sk = &self.avatar.skeleton;
        let mut pose = sk.neutral_pose();
        let mut world = vec![Affine3A::IDENTITY; sk.len()];
        let mut worst = 0.0f32;
        for t in self.tl.frame_times(30.0) {
            self.tl.sample(t, &mut pose);
            sk.world_transforms(&pose, &mut world);
            for h in &self.body.hands {
                let s = Vec3::from(world[h.chain.shoulder].translation);
                let e = Vec3::from(world[h.chain.elbow].translation);
                for f in [0.5, 0.75, 1.0] {
                    worst = worst.max(self.body.penetration(&world, s.lerp(e, f)));
                }
            }
        }
        worst
    }

    /// Each straight move, with how far its wrist moved from the move's start to its end.
    fn straight_moves(&self) -> Vec<(animator::resolve::PathCheck, f32)> {
        self.tl
            .goal_report()
            .paths
            .iter()
            .filter(|p| p.kind == "straight")
            .map(|p| {
                let path = self.track(self.wrist(p.hand), (p.start, p.end), 60.0);
                (p.clone(), (*path.last().unwrap() - path[0]).length())
            })
            .collect()
    }
}

/// VERKIEZING's hands, close to the shoulders, move in and out by 6.5 cm four times; the
/// first move in ran into the chest after 5 mm and the sign showed hands held still.  Room
/// is now left for the movements made at a place near the body.
#[test]
fn verkiezing_moves_in_and_out_as_written() {
    let Some(r) = realise("VERKIEZING") else {
        return;
    };
    let straight = r.straight_moves();
    assert!(straight.len() >= 8, "{} moves", straight.len());
    for (p, moved) in straight {
        assert!(
            moved >= 0.8 * p.chord.length(),
            "{:?} hand at {:.2} s moved {:.1} cm of {:.1}",
            p.hand,
            p.start,
            moved * 100.0,
            p.chord.length() * 100.0
        );
    }
}

/// PLAS's wrist touches the chest and circles about an axis to the side; started at the
/// bottom of its circle, half of it went through the chest (0.73 of its radius).  A circle
/// made at the body with no start written now starts nearest the body and passes in front.
#[test]
fn plas_circles_in_front_of_the_chest() {
    let Some(r) = realise("PLAS") else {
        return;
    };
    let report = r.tl.goal_report();
    let first = report
        .paths
        .iter()
        .find(|p| p.kind == "circle")
        .expect("a circle");
    let path = r.track(r.wrist(first.hand), (first.start, first.end), 60.0);
    let radius = mean_radius(&path);
    assert!(
        radius >= 0.75 * first.size,
        "radius {:.1} cm of {:.1}",
        radius * 100.0,
        first.size * 100.0
    );
}

/// SLAGER's fist comes down from beside the ear to the chest; near the shoulder the
/// swivel's rate did not bound the elbow, which swung 18 cm in a frame.
#[test]
fn slager_elbow_moves_smoothly() {
    right_elbow_moves_smoothly("SLAGER");
}

/// KOPTELEFOON's hands leave their touches by the ears together and go back to rest; the
/// second hand's return was planned from another state and the paths parted by 1.3 cm.
#[test]
fn koptelefoon_hands_mirror_each_other() {
    let Some(r) = realise("KOPTELEFOON") else {
        return;
    };
    let worst = r.mirror_error(|side| r.wrist(side));
    assert!(worst < 0.005, "{:.1} mm from mirror images", worst * 1000.0);
}

/// CORONA's two hands nod at the wrists, lr-symmetric.  The same turn about each hand's
/// own axes flexed the right wrist while the left one extended (the left hand's frame is
/// the right's mirror image): the fingertips were up to 14 cm from each other's mirror
/// image, though the wrists mirrored.  Each hand now makes the same movement of its own.
#[test]
fn corona_nods_both_hands_as_mirror_images() {
    let Some(r) = realise("CORONA") else {
        return;
    };
    let worst = r.mirror_error(|side| *r.body.hand(side).digits[2].joints.last().unwrap());
    assert!(worst < 0.005, "{:.1} mm from mirror images", worst * 1000.0);
}

/// KLETSEN's two hands, side by side at the left shoulder with their palms facing left
/// (both hands, no symmetry), twist at the wrists together.  Parallel hands point their
/// fingers the same way, so the same twist of each hand's own turned them opposite ways in
/// the room: the left wrist's turn was 21° from the right one's (now 3.6°).
#[test]
fn kletsen_twists_both_hands_the_same_way() {
    let Some(r) = realise("KLETSEN-AM{GEBARENTAAL}") else {
        return;
    };
    let twist =
        r.tl.schedule()
            .iter()
            .find(|s| s.joint.is_none() && s.kind == "path")
            .map(|s| (s.start as f32, s.end as f32))
            .expect("the twisting is a path");
    let sk = &r.avatar.skeleton;
    let mut pose = sk.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; sk.len()];
    let mut turns = |t: f32| {
        r.tl.sample(f64::from(t), &mut pose);
        sk.world_transforms(&pose, &mut world);
        [BodySide::Right, BodySide::Left]
            .map(|side| hanim::Quat::from_mat3a(&world[r.wrist(side)].matrix3).normalize())
    };
    let start = turns(twist.0);
    let mut worst = 0.0f32;
    for k in 0..=30 {
        let now = turns(twist.0 + (twist.1 - twist.0) * k as f32 / 30.0);
        let [right, left] = [0, 1].map(|i| (now[i] * start[i].inverse()).normalize());
        worst = worst.max(right.angle_between(left).to_degrees());
    }
    assert!(worst < 10.0, "the hands' turns are {worst:.1}° apart");
}

/// ONGEHOORZAAM's fingers, their nail at the cheek, move out and in by 6.5 cm seven times.
/// The touch held the hand 4.8 cm out of the cheek by a turn about the nail, and that
/// correction faded over the first move: every move in was planned back into the face,
/// and the hand moved out by 2 cm of the 6.5 written.  The correction is now carried over
/// the movements made from the touch.
#[test]
fn ongehoorzaam_moves_out_from_the_cheek_as_written() {
    let Some(r) = realise("ONGEHOORZAAM") else {
        return;
    };
    r.straight_moves_as_written(7);
}

/// TEST's hands, close together in front of the chest, go up and down by 6.5 cm out of
/// phase, like a pair of scales.  The left hand's moves up were 4.3 cm: its wrist's limit
/// kept the hand 8° short of its written turn, and the correction about the close part,
/// made again at every sample for the turn then, held the fingertip on its path and the
/// wrist short of it.  The place's corrections are now carried over its movements.
#[test]
fn test_scales_move_up_and_down_as_written() {
    let Some(r) = realise("TEST") else {
        return;
    };
    r.straight_moves_as_written(8);
}

/// WATER's fingers tap the lips and WEEK's hand moves across in front of the chest.  The
/// swivel search weighed the forearm's depth in the body but not the upper arm's: WATER's
/// elbow was drawn in in front of the breastbone, the upper arm 4.7 cm inside the chest, and
/// WEEK's 6.1 cm, its forearm hanging down the middle of the chest.  The upper arm is now
/// weighed too.
#[test]
fn water_and_week_keep_the_upper_arm_out_of_the_chest() {
    for gloss in ["WATER", "WEEK"] {
        let Some(r) = realise(gloss) else {
            continue;
        };
        let deepest = r.upper_arm_depth();
        assert!(
            deepest < 0.01,
            "{gloss}: the upper arm is {:.1} cm inside the body",
            deepest * 100.0
        );
    }
}

/// DENKEN's index finger goes up to the forehead from rest.  The pose halfway up was solved
/// for the hand's turn there, which the wrist could only take with the elbow raised out to
/// the side: the wrist swung 23 cm out beyond where it started and arrived, like a throw.
/// It is now solved with a natural elbow, and the move bends smoothly about it (11 cm out,
/// as an arm lifted forward from the hip goes).
#[test]
fn denken_rises_in_front_of_the_body() {
    let Some(r) = realise("DENKEN") else {
        return;
    };
    let rise = r.rise_end();
    assert!(rise > 0.0, "DENKEN rises from rest");
    let path = r.track(r.wrist(BodySide::Right), (0.0, rise), 60.0);
    let ends = path[0].x.abs().max(path.last().unwrap().x.abs());
    let far = path.iter().map(|p| p.x.abs()).fold(0.0f32, f32::max);
    assert!(
        far - ends < 0.15,
        "the wrist swung {:.1} cm out to the side on the way up",
        (far - ends) * 100.0
    );
}

/// VORIG's index finger points back over the shoulder; on its way back to rest the elbow
/// jumped 21 cm in a frame, where the move in joint space turned from one half to the other
/// at its fastest and the keep-out pass turned the upper arm out of the head differently at
/// each sample.  The move is now one curve.
#[test]
fn vorig_elbow_comes_down_smoothly() {
    right_elbow_moves_smoothly("VORIG");
}

/// That a sign's right elbow moves less than 15 cm between frames at 30 fps (the corpus
/// test's elbow jump).
fn right_elbow_moves_smoothly(gloss: &str) {
    let Some(r) = realise(gloss) else {
        return;
    };
    let worst = r.largest_frame_step(r.body.hand(BodySide::Right).chain.elbow);
    assert!(
        worst < 0.15,
        "{gloss}: the elbow moved {:.1} cm in a frame",
        worst * 100.0
    );
}

/// GEDULD's fist touches the shoulders and circles three times from there
/// (`fromstart_several`).  The return before each repetition went back to where the touch
/// was planned, not to where its corrections had held the fist: 3 cm below and in front of
/// it, where the chest flattened the repeated circles to 0.72 of their radius.  Each
/// repetition now starts where the first did and makes the same circle; the contact is
/// made again each time and lands where the written one did.
#[test]
fn geduld_repeats_its_circle_from_where_it_touched() {
    let Some(r) = realise("GEDULD") else {
        return;
    };
    let report = r.tl.goal_report();
    let circles: Vec<_> = report.paths.iter().filter(|p| p.kind == "circle").collect();
    assert_eq!(circles.len(), 3);
    let paths: Vec<Vec<Vec3>> = circles
        .iter()
        .map(|p| r.track(r.wrist(p.hand), (p.start, p.end), 60.0))
        .collect();
    for (p, path) in circles.iter().zip(&paths) {
        let radius = mean_radius(path);
        assert!(
            (radius / p.size - 1.0).abs() <= 0.25,
            "circle at {:.2}: radius {:.1} cm of {:.1}",
            p.start,
            radius * 100.0,
            p.size * 100.0
        );
    }
    for (k, path) in paths.iter().enumerate().skip(1) {
        let off = (path[0] - paths[0][0]).length();
        assert!(
            off < 0.01,
            "repetition {k} starts {:.1} cm from the first",
            off * 100.0
        );
    }
    // And with the elbow where the first circle had it: a clamp that cost the hand
    // nothing it could see swivelled the elbow 2° a sample away from the natural one, so
    // that the repetitions were made with it out at shoulder height (25 cm from the first
    // circle's; now within 5 cm, where the circle's lower back pushes the fist out of the
    // chest).
    let elbows: Vec<Vec<Vec3>> = circles
        .iter()
        .map(|p| r.track(r.body.hand(p.hand).chain.elbow, (p.start, p.end), 60.0))
        .collect();
    for (k, path) in elbows.iter().enumerate().skip(1) {
        let off = path
            .iter()
            .zip(&elbows[0])
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0f32, f32::max);
        assert!(
            off < 0.06,
            "repetition {k}'s elbow goes {:.1} cm from the first circle's",
            off * 100.0
        );
    }
    let sk = &r.avatar.skeleton;
    let mut pose = sk.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; sk.len()];
    let written: Vec<_> = report.contacts.iter().filter(|c| !c.again).collect();
    let again: Vec<_> = report.contacts.iter().filter(|c| c.again).collect();
    assert_eq!((written.len(), again.len()), (1, 2));
    for c in written.iter().chain(&again) {
        r.tl.sample(f64::from(c.time), &mut pose);
        sk.world_transforms(&pose, &mut world);
        let d = c.distance(&r.body, &world);
        assert!(d < 0.005, "contact at {:.2}: {:.1} cm", c.time, d * 100.0);
    }
}

/// WOEDEND's fingertips leave the chest moving up and out.  Between two samples of that
/// move the keys put a finger a millimetre into the chest, so a sample was solved halfway,
/// and it turned the hand another way about the fingertip than the samples either side:
/// both wrists flicked 9 cm up for a frame (a snap of 16 cm a frame).  A halfway sample
/// that far off the two samples' wrists is now keyed as they interpolate, kept out of the
/// body; NIEREN's right hand (a snap of 23 cm, the wrist 10 cm out to the side for a
/// frame) is the same case.
#[test]
fn woedend_and_nieren_leave_the_body_without_a_flick() {
    for (gloss, most) in [("WOEDEND", 0.10), ("NIEREN", 0.12)] {
        let Some(r) = realise(gloss) else {
            return;
        };
        for side in [BodySide::Right, BodySide::Left] {
            let snap = r.largest_frame_snap(r.wrist(side));
            assert!(
                snap < most,
                "{gloss}: the {side:?} wrist's velocity changed by {:.1} cm a frame",
                snap * 100.0
            );
        }
    }
}

/// CORONA_B places the left fist at the right thumb, then moves the right hand to the left
/// index finger while the left does not move.  Each hand's place was solved from the
/// other's: the right hand reached for the left index finger where the left arm hung at
/// rest, the left followed the right thumb, and both hands went down behind the hips in
/// two frames.  The hand whose place was reached first now holds while the other moves to
/// it.
#[test]
fn corona_b_keeps_its_fists_together_in_front_of_the_chest() {
    let Some(r) = realise("CORONA_B") else {
        return;
    };
    let back_to_rest =
        r.tl.schedule()
            .iter()
            .filter(|s| s.joint.is_none() && s.kind == "reach")
            .map(|s| s.start as f32)
            .fold(0.0f32, f32::max);
    let span = (r.rise_end(), back_to_rest);
    for side in [BodySide::Right, BodySide::Left] {
        let path = r.track(r.wrist(side), span, 30.0);
        let behind = path.iter().map(|p| p.z).fold(f32::INFINITY, f32::min);
        assert!(
            behind > 0.1,
            "the {side:?} wrist came within {:.1} cm of the torso's centre, front to back",
            behind * 100.0
        );
        r.snaps_within(side, 0.1);
    }
}

/// DOCHTER's flat hand, its palm facing right at the shoulders, closes to a pinch with the
/// palm facing left: a roll of 180°, which the short way round takes past the forearm's
/// twist range.  The forearm stayed at its bound while the hand fell 79° behind its
/// orientation, then turned through 180° between two frames, at each of the sign's three
/// executions.  The hand now rolls the other way round, within the range.
#[test]
fn dochter_rolls_its_palm_over_without_a_flip() {
    let Some(r) = realise("DOCHTER") else {
        return;
    };
    r.turns_within(BodySide::Right, 60.0);
}

/// OF's flat hands go back to rest from the chest.  Blended as whole rotations, their
/// elbows' twist passed 180° on the way, where the limit's clamp takes it from one bound
/// to the other: both forearms turned through 174° in a frame.  Such a way back blends the
/// twist apart, from the one end's to the other's.
#[test]
fn of_goes_back_to_rest_without_a_flip() {
    let Some(r) = realise("OF") else {
        return;
    };
    for side in [BodySide::Right, BodySide::Left] {
        r.turns_within(side, 90.0);
    }
}

/// BLAAS's hooked middle fingertip touches the belly below the navel, the fingers written
/// pointing down and to the left.  The wrist's limits keep the hand from that turn; turned
/// about the fingertip to bring the hand out of the body, it stayed in at the elbow swivel
/// the search was tried at, and was pushed out with the fingertip 8.8 cm in front of its
/// place.  Such a contact is solved again with the turns tried at other swivels.
#[test]
fn blaas_touches_the_belly() {
    let Some(r) = realise("BLAAS") else {
        return;
    };
    let sk = &r.avatar.skeleton;
    let mut pose = sk.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; sk.len()];
    let contacts = &r.tl.goal_report().contacts;
    assert!(!contacts.is_empty(), "a contact");
    for c in contacts {
        r.tl.sample(f64::from(c.time), &mut pose);
        sk.world_transforms(&pose, &mut world);
        let d = c.distance(&r.body, &world);
        assert!(
            d < 0.01,
            "the fingertip is {:.1} cm off the belly",
            d * 100.0
        );
    }
}

/// JEUK scratches the back of the left forearm, held across the chest, with the right
/// hand's clawed fingertips.  The forearm's back (`side="dorsal"`) was taken as a torso's
/// back is, through the middle of the body part to the other side: 20 cm behind the
/// forearm, where the right hand reached in between it and the chest, its wrist 40 cm in a
/// frame on the way.  An arm's back is where its sites are, on the arm.
#[test]
fn jeuk_scratches_the_top_of_the_forearm() {
    let Some(r) = realise("JEUK") else {
        return;
    };
    let sk = &r.avatar.skeleton;
    let mut pose = sk.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; sk.len()];
    let c = &r.tl.goal_report().contacts[0];
    r.tl.sample(f64::from(c.time), &mut pose);
    sk.world_transforms(&pose, &mut world);
    let left = &r.body.hand(BodySide::Left).chain;
    let (e, w) = (
        Vec3::from(world[left.elbow].translation),
        Vec3::from(world[left.wrist].translation),
    );
    let target = c.target_at(&r.body, &world);
    let along = ((target - e).dot(w - e) / (w - e).length_squared()).clamp(0.0, 1.0);
    let off = (target - e.lerp(w, along)).length();
    assert!(
        off < 0.06,
        "the forearm's back is {:.1} cm off its axis",
        off * 100.0
    );
    assert!(
        target.y > e.lerp(w, along).y,
        "the forearm's back is under it"
    );
    assert!(
        c.distance(&r.body, &world) < 0.01,
        "the fingertips touch it"
    );
    r.steps_within(BodySide::Right, 0.15);
}

/// VERKLEDEN's fingertips touch the shoulders and circle there, the hands out of phase.
/// The left hand started its circle at the shoulder half a turn along, so that its circle
/// lay on the far side of its place, inside the shoulder: kept out of it, the wrist went
/// 21 cm in a frame.  The hand ahead now starts half a turn along one circle with the
/// right hand's mirrored, away from the shoulder, and passes it halfway round.
#[test]
fn verkleden_circles_both_hands_in_front_of_the_shoulders() {
    let Some(r) = realise("VERKLEDEN") else {
        return;
    };
    for side in [BodySide::Right, BodySide::Left] {
        r.steps_within(side, 0.15);
    }
    let circles: Vec<_> =
        r.tl.goal_report()
            .paths
            .iter()
            .filter(|p| p.kind == "circle")
            .cloned()
            .collect();
    assert_eq!(circles.len(), 4, "two circles a hand");
    // Each circle's wrist path at its front: both hands' as far forward (torso frame).
    let front = |p: &animator::resolve::PathCheck| {
        r.track(r.wrist(p.hand), (p.start, p.end), 60.0)
            .iter()
            .map(|q| q.z)
            .fold(f32::NEG_INFINITY, f32::max)
    };
    for p in circles.iter().filter(|p| p.hand == BodySide::Left) {
        let q = circles
            .iter()
            .find(|q| q.hand == BodySide::Right && (q.start - p.start).abs() < 1e-4)
            .expect("the right hand's circle");
        let (l, rt) = (front(p), front(q));
        assert!(
            (l - rt).abs() < 0.02,
            "the left circle's front is {:.1} cm from the right one's",
            (l - rt).abs() * 100.0
        );
    }
}

/// LEKKER's flat hand touches the cheek and swings at the wrist there.  With no path
/// made at the place, the touch's corrections (a turn about the finger's middle joint
/// that takes the hand out of the face) were not carried over the swinging: solved afresh
/// from the written orientation at each sample, the hand turned into and out of the face
/// and the wrist wandered 14 cm, 18 cm in a frame as the swinging ended.  The hand now
/// swings about where and as the touch held it.
#[test]
fn lekker_swings_at_the_cheek_where_it_touched() {
    let Some(r) = realise("LEKKER") else {
        return;
    };
    let c = &r.tl.goal_report().contacts[0];
    let wrist = r.wrist(BodySide::Right);
    let at = r.track(wrist, (c.time, c.time), 60.0)[0];
    let swing =
        r.tl.schedule()
            .iter()
            .find(|s| s.kind == "path")
            .map(|s| (s.start as f32, s.end as f32))
            .expect("the wrist motion");
    let far = r
        .track(wrist, swing, 60.0)
        .iter()
        .map(|q| (*q - at).length())
        .fold(0.0f32, f32::max);
    assert!(
        far < 0.07,
        "the wrist went {:.1} cm from where it touched",
        far * 100.0
    );
    r.steps_within(BodySide::Right, 0.15);
}

/// HOREN's index finger goes up from the earlobe as its orientation turns by 116° to
/// upright.  The short way round took the forearm to its twist bound: the hand fell 63°
/// behind, then turned 155° in a frame when a sample found the twist at the other bound.
/// Such a change may roll the long way round where the short way leaves the hand far behind.
#[test]
fn horen_turns_upright_without_a_flip() {
    let Some(r) = realise("HOREN") else {
        return;
    };
    r.turns_within(BodySide::Right, 60.0);
}

/// BAKKER's flat hands, close together in front of the chest, move out twice.  The
/// corrections of their close place (the hands held 3 cm farther apart and forward than
/// planned) were carried over the move, but the return that follows it started from the
/// place as planned: at the move's end the wrists jumped 4 cm back and inward, and the
/// moves measured 0.71 of their length.  The return now leaves from where the move held
/// the hands, as after a touch.
#[test]
fn bakker_moves_out_as_written() {
    let Some(r) = realise("BAKKER") else {
        return;
    };
    r.straight_moves_as_written(4);
    for side in [BodySide::Right, BodySide::Left] {
        r.snaps_within(side, 0.05);
    }
}

/// PRIJS's pinch goes in to touch the neck with its fingers written pointing into it, so
/// that the contact turns the hand about its thumb by 96°.  Each sample on the way found
/// its own smallest turn out of the neck: about one axis, then another, then the
/// contact's, the hand turning 104° in a frame and the wrist's velocity changing by 12 cm
/// a frame.  The way now turns the hand into the contact's turn as it goes.
#[test]
fn prijs_turns_into_its_contact_on_the_way() {
    let Some(r) = realise("PRIJS") else {
        return;
    };
    r.turns_within(BodySide::Right, 60.0);
    r.snaps_within(BodySide::Right, 0.07);
}

/// KNOPEN's pinch buttons down the chest, touching it at three buttons, each touch turning
/// the hand about its thumb out of the chest (103° at the first).  Leaving one button, the
/// turn faded out while the next button's came in, so that the hand, back near the
/// rotation written into the chest, was turned out again about the thumb another way at
/// each sample: its wrist went 14 cm out and back within three frames.  The way now turns
/// the hand from the one button's turn to the next's.
#[test]
fn knopen_buttons_down_without_a_throw() {
    let Some(r) = realise("KNOPEN") else {
        return;
    };
    r.snaps_within(BodySide::Right, 0.07);
    r.turns_within(BodySide::Right, 60.0);
}

/// SCHIJNEN-CL{ZON}'s flat hand is held up above the head, the arm straight, as it moves
/// in.  With the wrist in the shoulder's frontal plane the swivel's sense is undecided: two
/// samples took the two senses, the upper arm rolled over and the forearm back, and the
/// hand, the same at both, turned 179° and back between them.
#[test]
fn schijnen_holds_the_hand_up_without_a_flip() {
    let Some(r) = realise("SCHIJNEN-CL{ZON}") else {
        return;
    };
    r.turns_within(BodySide::Right, 60.0);
}

/// PROFESSOR's hooked hand leaves the neck it touched with its thumb, turned out of the
/// neck about the thumb.  Out of the body at one sample, it needed no turn any more and
/// was given none: turned 84° at one sample and 5° at the next, it flipped 111° in a frame.
/// It now turns back over a few samples.
#[test]
fn professor_leaves_the_neck_without_a_flip() {
    let Some(r) = realise("PROFESSOR") else {
        return;
    };
    r.turns_within(BodySide::Right, 60.0);
}
