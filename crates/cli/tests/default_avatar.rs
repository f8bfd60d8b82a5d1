//! The default signer's geometry: a closed surface, weights everywhere, wrists that keep
//! their volume under a twist, brows that move with the brow joints, lids that close over
//! the eyes, a jaw that opens.

use animator::{compile, CompileOptions};
use avatar::{default_avatar::default_avatar, Avatar, Skinning};
use hanim::{Affine3A, Pose, Quat, Vec3};
use notation::signstep::SignStep;
use notation::NotationParser;
use std::collections::HashMap;

/// Posed vertices: rigid meshes first, then skins (as `render::Posed::draw_list` lists them).
fn posed(a: &Avatar, pose: &Pose) -> Vec<Vec<Vec3>> {
    let mut world = vec![Affine3A::IDENTITY; a.skeleton.len()];
    a.skeleton.world_transforms(pose, &mut world);
    let mut p = render::Posed::default();
    p.update(a, &world);
    p.draw_list(a)
        .iter()
        .map(|m| m.positions.to_vec())
        .collect()
}

fn skin_positions(a: &Avatar, pose: &Pose) -> Vec<Vec<Vec3>> {
    posed(a, pose).split_off(a.meshes.len())
}

#[test]
fn the_surface_is_closed_and_every_vertex_is_weighted() {
    let a = default_avatar();
    assert!(a.triangle_count() <= 60_000, "{}", a.triangle_count());
    // Weld the skins (split by material) by position; every edge then has two triangles.
    let mut id: HashMap<[u32; 3], u32> = HashMap::new();
    let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
    for s in &a.skins {
        let ids: Vec<u32> = s
            .positions
            .iter()
            .map(|p| {
                let n = id.len() as u32;
                *id.entry(p.to_array().map(f32::to_bits)).or_insert(n)
            })
            .collect();
        for t in &s.triangles {
            for k in 0..3 {
                let (x, y) = (ids[t[k] as usize], ids[t[(k + 1) % 3] as usize]);
                // +1 one way, −1 the other: a closed, consistently wound surface sums to 0.
                *edges.entry((x.min(y), x.max(y))).or_default() += if x < y { 1 } else { -1 };
            }
        }
        for inf in &s.influences {
            let sum: f32 = inf.iter().map(|x| x.1).sum();
            assert!((sum - 1.0).abs() < 1e-3, "weights {inf:?}");
            assert!(inf
                .iter()
                .all(|x| x.1 >= 0.0 && (x.0 as usize) < a.skeleton.len()));
        }
    }
    let open: Vec<_> = edges.iter().filter(|(_, &n)| n != 0).collect();
    let mut at: Vec<[u32; 3]> = vec![[0; 3]; id.len()];
    for (k, v) in &id {
        at[*v as usize] = *k;
    }
    let where_: Vec<_> = open
        .iter()
        .take(4)
        .map(|((x, y), _)| [at[*x as usize], at[*y as usize]].map(|b| b.map(f32::from_bits)))
        .collect();
    assert!(
        open.is_empty(),
        "{} edges without a partner: {where_:?}",
        open.len()
    );
}

/// Area of the cross-section of the skin near `centre` by the plane through it normal to
/// `axis` (triangles within `radius` only), from the oriented segments where the
/// triangles cross the plane.
fn section_area(a: &Avatar, skins: &[Vec<Vec3>], centre: Vec3, axis: Vec3, radius: f32) -> f32 {
    let mut area = 0.0;
    for (s, pos) in a.skins.iter().zip(skins) {
        for t in &s.triangles {
            let p = t.map(|i| pos[i as usize]);
            if p.iter().any(|q| (*q - centre).length() > radius) {
                continue;
            }
            let d = p.map(|q| (q - centre).dot(axis));
            let mut pts = Vec::new();
            for k in 0..3 {
                let (i, j) = (k, (k + 1) % 3);
                if (d[i] < 0.0) != (d[j] < 0.0) {
                    let u = d[i] / (d[i] - d[j]);
                    pts.push((p[i] + (p[j] - p[i]) * u, d[i] < 0.0));
                }
            }
            if pts.len() == 2 {
                // From the edge going up through the plane to the one coming down.
                let (x, y) = if pts[0].1 {
                    (pts[1].0, pts[0].0)
                } else {
                    (pts[0].0, pts[1].0)
                };
                area += 0.5 * (x - centre).cross(y - centre).dot(axis);
            }
        }
    }
    area.abs()
}

#[test]
fn the_wrist_keeps_its_section_under_a_quarter_turn() {
    let mut a = default_avatar();
    let s = &a.skeleton;
    let (el, wr) = (s.find("r_elbow").unwrap(), s.find("r_wrist").unwrap());
    let (ce, cw) = (s.centres()[el], s.centres()[wr]);
    let axis = (cw - ce).normalize();
    // Just above the wrist joint, where the forearm's skin meets the hand's.
    let at = cw - axis * 0.012;
    let mut pose = a.skeleton.neutral_pose();
    let before = section_area(&a, &skin_positions(&a, &pose), at, axis, 0.05);
    pose.rotations[wr] = Quat::from_axis_angle(axis, std::f32::consts::FRAC_PI_2);
    let dq = section_area(&a, &skin_positions(&a, &pose), at, axis, 0.05);
    a.skinning = Skinning::Linear;
    let lbs = section_area(&a, &skin_positions(&a, &pose), at, axis, 0.05);
    eprintln!(
        "wrist section {:.1} cm²; twisted 90°: dual quaternions {:.0} %, linear {:.0} %",
        before * 1e4,
        dq / before * 100.0,
        lbs / before * 100.0
    );
    assert!(before > 8e-4, "{before}");
    assert!(dq >= 0.8 * before, "{dq} of {before}");
}

fn score(script: &str) -> (animator::Timeline, Avatar) {
    let a = default_avatar();
    let s = SignStep.parse("test.signstep.xml", script).unwrap();
    let tl = compile(
        &s,
        &a.skeleton,
        &CompileOptions {
            limits: None,
            action: None,
            body: None,
        },
    )
    .unwrap();
    (tl, a)
}

#[test]
fn brows_follow_the_brow_joints() {
    let (tl, a) = score(
        r#"<signstep><library><action name="raise"><par>
        <trans part="l_eyebrow_joint"><dir axis="y" distance="0.01"/><time value="1" unit="second"/></trans>
        <trans part="r_eyebrow_joint"><dir axis="y" distance="0.01"/><time value="1" unit="second"/></trans>
        </par></action></library></signstep>"#,
    );
    let mut pose = a.skeleton.neutral_pose();
    let rest = posed(&a, &pose);
    tl.sample(1.0, &mut pose);
    let up = posed(&a, &pose);
    for side in ["l", "r"] {
        let j = a.skeleton.find(&format!("{side}_eyebrow_joint")).unwrap();
        let brow = a.meshes.iter().position(|m| m.joint == j).expect("a brow");
        let moved: Vec<f32> = rest[brow]
            .iter()
            .zip(&up[brow])
            .map(|(p, q)| q.y - p.y)
            .collect();
        assert!(moved.iter().all(|&d| d >= 0.008), "{side} brow: {moved:?}");
        // The skin under the brow's middle goes with it.
        let c = a.skeleton.centres()[j];
        let k = a.meshes.len();
        let mut best = (f32::INFINITY, 0.0);
        for (si, s) in a.skins.iter().enumerate() {
            for (v, p) in s.positions.iter().enumerate() {
                let d = (*p - c).length();
                if d < best.0 {
                    best = (d, up[k + si][v].y - rest[k + si][v].y);
                }
            }
        }
        assert!(
            best.0 < 0.004 && best.1 >= 0.008,
            "{side} skin under the brow: {best:?}"
        );
    }
}

/// Pixels of a close-up of the eyes where an eyeball shows: the eyeballs (whites, irises,
/// pupils) are painted pure matte green, a colour nothing else on the avatar has. The
/// camera is `side` metres to the avatar's left of straight ahead (0: from the front).
fn eye_pixels(a: &Avatar, pose: &Pose, side: f32) -> usize {
    let mut a = a.clone();
    let balls = ["l_eyeball_joint", "r_eyeball_joint"].map(|j| a.skeleton.find(j).unwrap());
    let mut painted = 0;
    for m in a.meshes.iter_mut().filter(|m| balls.contains(&m.joint)) {
        m.material.diffuse = [0.0, 1.0, 0.0];
        m.material.specular = [0.0; 3];
        m.material.texture = None;
        m.colors = None;
        painted += 1;
    }
    assert!(painted >= 2, "the eyeballs are meshes of their own");
    let mut world = vec![Affine3A::IDENTITY; a.skeleton.len()];
    a.skeleton.world_transforms(pose, &mut world);
    let eye = a.skeleton.centres()[balls[0]];
    let cam = render::Camera {
        eye: Vec3::new(side, eye.y, 0.45),
        target: Vec3::new(0.0, eye.y, 0.0),
        up: Vec3::Y,
        fov_y: 12f32.to_radians(),
    };
    let mut img = render::Image::new(320, 160);
    render::render_frame(
        &a,
        &world,
        &cam,
        &render::Style::default(),
        &mut render::Raster::default(),
        &mut render::Posed::default(),
        &mut img,
    );
    img.rgba
        .chunks_exact(4)
        .filter(|p| {
            let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
            g > 40 && r * 2 < g && b * 2 < g
        })
        .count()
}

#[test]
fn lids_close_over_the_eyes() {
    let a = default_avatar();
    let mut pose = a.skeleton.neutral_pose();
    let open = eye_pixels(&a, &pose, 0.0);
    for side in ["l", "r"] {
        let j = a.skeleton.find(&format!("{side}_eyelid_joint")).unwrap();
        pose.rotations[j] = Quat::from_rotation_x(avatar::default_avatar::LID_CLOSED);
    }
    let closed = eye_pixels(&a, &pose, 0.0);
    eprintln!("eye pixels: open {open}, closed {closed}");
    assert!(open > 400, "{open}");
    assert!(closed * 50 < open, "{closed} of {open}");
}

/// Seen from the side (45° to the avatar's left), the near eyeball fills its opening: an
/// eyeball sunk behind the lids' rim left the socket's inside showing there, and the eye
/// looked empty.
#[test]
fn the_eyeballs_fill_their_openings_seen_from_the_side() {
    let a = default_avatar();
    let pose = a.skeleton.neutral_pose();
    let front = eye_pixels(&a, &pose, 0.0);
    let side = eye_pixels(&a, &pose, 0.45);
    eprintln!("eye pixels: front {front}, 45° to the side {side}");
    // 11 % with the eyeballs 7.5 mm farther back, 20 % now.
    assert!(
        side * 100 > front * 15,
        "{side} from the side against {front} from the front"
    );
}

#[test]
fn the_jaw_opens_the_mouth() {
    let a = default_avatar();
    let mut pose = a.skeleton.neutral_pose();
    let rest = skin_positions(&a, &pose);
    let j = a.skeleton.find("temporomandibular").unwrap();
    pose.rotations[j] = Quat::from_rotation_x(0.2);
    let open = skin_positions(&a, &pose);
    let st = a
        .sites
        .iter()
        .find(|s| s.name == "supramenton")
        .unwrap()
        .position;
    // The lower lip drops; the upper lip stays.
    let mut lower = 0.0f32;
    let mut upper = 0.0f32;
    for (si, s) in a.skins.iter().enumerate() {
        for (v, p) in s.positions.iter().enumerate() {
            if p.x.abs() < 0.004 && p.z > st.z - 0.01 {
                let dy = open[si][v].y - rest[si][v].y;
                if (p.y - (st.y + 0.015)).abs() < 0.003 {
                    lower = lower.min(dy);
                }
                if (p.y - (st.y + 0.03)).abs() < 0.003 {
                    upper = upper.min(dy);
                }
            }
        }
    }
    assert!(lower < -0.008, "lower lip {lower}");
    assert!(upper > -0.001, "upper lip {upper}");
}

/// The skin is its own mirror image across the midline, weights and all: every vertex has
/// a partner at its mirror position in the same material's skin, weighted the same on the
/// mirrored joints (so the two shoulders, arms and hands deform alike, and the realiser's
/// body volumes, built from this skin, are the same on both sides).
#[test]
fn the_skin_is_its_own_mirror_image() {
    let a = default_avatar();
    let s = &a.skeleton;
    let mirror: Vec<usize> = (0..s.len())
        .map(|i| {
            let n = s.name(i);
            let other = match (n.strip_prefix("l_"), n.strip_prefix("r_")) {
                (Some(r), _) => format!("r_{r}"),
                (_, Some(r)) => format!("l_{r}"),
                _ => return i,
            };
            s.find(&other).unwrap_or(i)
        })
        .collect();
    let key = |p: Vec3| p.to_array().map(f32::to_bits);
    let sorted = |inf: &avatar::Influences, flip: bool| {
        let mut v: Vec<(usize, u32)> = inf
            .iter()
            .filter(|e| e.1 > 0.0)
            .map(|e| {
                let j = e.0 as usize;
                (if flip { mirror[j] } else { j }, e.1.to_bits())
            })
            .collect();
        v.sort_unstable();
        v
    };
    let (mut vertices, mut unmatched) = (0, Vec::new());
    for skin in &a.skins {
        let at: HashMap<[u32; 3], usize> = skin
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| (key(*p), i))
            .collect();
        for (i, p) in skin.positions.iter().enumerate() {
            vertices += 1;
            let m = Vec3::new(if p.x == 0.0 { 0.0 } else { -p.x }, p.y, p.z);
            match at.get(&key(m)) {
                Some(&j)
                    if sorted(&skin.influences[i], true) == sorted(&skin.influences[j], false) => {}
                other => unmatched.push((*p, other.is_some())),
            }
        }
    }
    assert!(vertices > 10_000, "{vertices}");
    assert!(
        unmatched.is_empty(),
        "{} of {vertices} skin vertices have no mirror image (position, whether one is there \
         but weighted differently): {:?}",
        unmatched.len(),
        &unmatched[..unmatched.len().min(5)]
    );
}

/// The elbow's landmarks lie at the elbow: the epicondyles at the joint's height, one on
/// each side of it (found on the skin as it is modelled, with the arms turned out, they
/// must be carried back with the arm: a ray cast level at the turned elbow's height
/// had put them 2.2 cm up and down the arm).
#[test]
fn the_elbow_sites_lie_at_the_elbow() {
    let a = default_avatar();
    let s = &a.skeleton;
    for side in ["l", "r"] {
        let e = s.centres()[s.find(&format!("{side}_elbow")).unwrap()];
        let site = |n: &str| {
            a.sites
                .iter()
                .find(|x| x.name == format!("{side}_{n}"))
                .unwrap_or_else(|| panic!("{side}_{n}"))
                .position
        };
        let (lat, med) = (
            site("humeral_lateral_epicondyle"),
            site("humeral_medial_epicondyle"),
        );
        for (name, p) in [("lateral", lat), ("medial", med)] {
            assert!(
                (p.y - e.y).abs() < 0.01,
                "{side} {name} epicondyle {p} against the elbow {e}"
            );
        }
        assert!(
            lat.x.abs() > e.x.abs() + 0.02,
            "{side} lateral {lat} against {e}"
        );
        assert!(
            med.x.abs() < e.x.abs() - 0.02,
            "{side} medial {med} against {e}"
        );
    }
}
