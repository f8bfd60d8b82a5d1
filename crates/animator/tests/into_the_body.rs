//! A hand moved into the body from the front comes out of it at the front. NGT's STUDENT
//! (a flat hand close to the chest, moving in a big way while the fingers turn to the
//! chest) has wrist targets up to 10 cm deep in the chest; the nearest way out of them led
//! the hand to the side, out of reach, and then behind the back, the elbow winged
//! backward.

use animator::LimitTable;
use hanim::Affine3A;
use notation::NotationParser;

mod common;

#[test]
fn a_hand_moved_into_the_chest_stays_in_front_of_it() {
    let Some(data) = common::testdata("STUDENT") else {
        return;
    };
    let path = data.join("notation/sigml/performs_NGT/STUDENT.sigml");
    let text = std::fs::read_to_string(&path).unwrap();
    let path = path.display().to_string();
    let avatar = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&avatar);
    let limits = LimitTable::anatomical();
    let score = notation::sigml::Sigml.parse(&path, &text).unwrap();
    let tl = common::realise(&score, &avatar.skeleton, &body, &limits).unwrap();
    let sk = &avatar.skeleton;
    let (shoulder, wrist, torso) = (
        sk.find("r_shoulder").unwrap(),
        sk.find("r_radiocarpal").unwrap(),
        body.torso_joint,
    );
    let mut pose = sk.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; sk.len()];
    let mut worst = (f32::INFINITY, 0.0);
    for t in tl.frame_times(30.0) {
        tl.sample(t, &mut pose);
        sk.world_transforms(&pose, &mut world);
        let fwd = world[torso].transform_vector3(hanim::Vec3::Z).normalize();
        let ahead = (world[wrist].translation - world[shoulder].translation).dot(fwd.into());
        if ahead < worst.0 {
            worst = (ahead, t);
        }
    }
    // The wrist hangs 2–3 cm behind the shoulder at rest; behind the back is 10 cm and
    // more (the hand went 13 cm behind the shoulder before).
    assert!(
        worst.0 > -0.05,
        "at {:.2} s the wrist is {:.1} cm behind the shoulder",
        worst.1,
        -worst.0 * 100.0
    );
}
