//! The realiser's body sites lie where they belong on real avatars whose heads are not
//! shaped like the H-Anim default body's.

mod common;
use avatar::body::{body, MeshProbe};
use common::testdata;
use hanim::body::{ProbePart, SurfaceProbe};
use hanim::{BodySide, Location, Vec3};

/// JinLOA4's skullbase is 9 cm below its eyes and its head is large for its body: the face
/// sites must still be on its face, in order from the brows to the chin, at the eyes'
/// height where the eyeball joints are.
#[test]
fn face_sites_lie_on_jins_face() {
    let Some(data) = testdata() else { return };
    let path = data.join("avatars/x3d/jin/JinLOA4.x3d");
    let (a, _) = avatar::load_path(&path, avatar::Limits::default())
        .unwrap_or_else(|_| panic!("{} loads", path.display()));
    let b = body(&a);
    let probe = MeshProbe::new(&a);
    let site = |l: Location, side: Option<BodySide>| {
        b.site(l, side)
            .unwrap_or_else(|| panic!("{l:?} {side:?}"))
            .position
    };
    let eyeballs = ["l_eyeball_joint", "r_eyeball_joint"]
        .map(|n| a.skeleton.centres()[a.skeleton.find(n).expect(n)]);
    let eye_y = (eyeballs[0].y + eyeballs[1].y) * 0.5;

    // On the face: a ray from 10 cm in front of the site meets the head within 1 cm of it.
    let face = [
        Location::Forehead,
        Location::Eyebrows,
        Location::Eyes,
        Location::Nose,
        Location::Lips,
        Location::Chin,
    ];
    for l in face {
        let p = site(l, None);
        let (d, _) = probe
            .cast(ProbePart::Head, p + Vec3::Z * 0.1, Vec3::NEG_Z, 0.3)
            .unwrap_or_else(|| panic!("{l:?} at {p} is in front of the head"));
        assert!(
            (d - 0.1).abs() < 0.01,
            "{l:?} at {p}: the face is {d} m from 10 cm in front"
        );
    }
    for side in [BodySide::Left, BodySide::Right] {
        let p = site(Location::Cheek, Some(side));
        let out = (p - Vec3::new(0.0, p.y, 0.0)).normalize();
        let (d, _) = probe
            .cast(ProbePart::Head, p + out * 0.1, -out, 0.3)
            .expect("cheek on the head");
        assert!((d - 0.1).abs() < 0.015, "cheek {side:?} at {p}: {d}");
        assert!(
            p.x * side.sign() > 0.03,
            "the {side:?} cheek is on its own side of the face: {p}"
        );
    }
    // In order, and the eyes at the eyeballs' height.
    let ys: Vec<f32> = face.iter().map(|l| site(*l, None).y).collect();
    assert!(
        ys.windows(2).all(|w| w[0] > w[1]),
        "forehead, brows, eyes, nose, lips, chin from the top down: {ys:?}"
    );
    let eyes = site(Location::Eyes, None);
    assert!(
        (eyes.y - eye_y).abs() < 0.02,
        "eyes site at {} m, the eyeballs at {eye_y} m",
        eyes.y
    );
    assert!(site(Location::Chin, None).y > site(Location::Neck, None).y + 0.03);
}
