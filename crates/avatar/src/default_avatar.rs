//! Gebaar's own default avatar, generated in code from the H-Anim default joint centres, so
//! every command works without an avatar file.
//!
//! It has the LOA-3 skeleton (every vertebra, three joints per finger and thumb, eyes,
//! eyelids, eyebrows, jaw), smooth rounded segments, and colours chosen for sign reading:
//! skin-toned hands and face against dark, plain clothing.

use crate::geometry::{self, MeshData};
use crate::model::{Avatar, Format, Material, Mesh, Site, Viewpoint};
use hanim::tables::SITES;
use hanim::{Quat, Skeleton, Vec3};

const SKIN: [f32; 3] = [0.80, 0.62, 0.50];
const SHIRT: [f32; 3] = [0.16, 0.20, 0.28];
const TROUSERS: [f32; 3] = [0.22, 0.22, 0.24];
const SHOES: [f32; 3] = [0.08, 0.07, 0.07];
const HAIR: [f32; 3] = [0.18, 0.12, 0.08];
const BROW: [f32; 3] = [0.20, 0.13, 0.09];
const EYE_WHITE: [f32; 3] = [0.95, 0.95, 0.93];
const IRIS: [f32; 3] = [0.20, 0.14, 0.10];
const LIPS: [f32; 3] = [0.66, 0.36, 0.34];

fn material(c: [f32; 3], shininess: f32) -> Material {
    Material {
        diffuse: c,
        specular: [0.12, 0.12, 0.12],
        shininess,
        transparency: 0.0,
        double_sided: false,
    }
}

fn site(name: &str) -> Vec3 {
    let s = SITES
        .iter()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("site {name}"));
    Vec3::from(
        s.position
            .unwrap_or_else(|| panic!("site {name} has no default position")),
    )
}

/// The default avatar.
pub fn default_avatar() -> Avatar {
    let skeleton = Skeleton::canonical(3);
    let c = |n: &str| skeleton.centres()[skeleton.find(n).unwrap_or_else(|| panic!("joint {n}"))];
    let mut meshes: Vec<Mesh> = Vec::new();
    let mut add = |joint: &str, data: MeshData, colour: [f32; 3], shininess: f32| {
        let j = skeleton
            .find(joint)
            .unwrap_or_else(|| panic!("joint {joint}"));
        let segment = hanim::tables::SEGMENTS
            .iter()
            .find(|s| hanim::tables::JOINTS[s.joint as usize].name == skeleton.name(j))
            .map(|s| s.name.to_string());
        meshes.push(Mesh {
            joint: j,
            segment,
            positions: data.positions,
            normals: data.normals,
            colors: None,
            triangles: data.triangles,
            material: material(colour, shininess),
        });
    };
    let taper = |a: Vec3, b: Vec3, ra: f32, rb: f32| geometry::tapered_capsule(a, b, ra, rb, 20, 6);
    let ell = |centre: Vec3, r: Vec3| {
        let m = geometry::ellipsoid(r, 12, 20);
        MeshData {
            positions: m.positions.iter().map(|p| *p + centre).collect(),
            ..m
        }
    };

    // Torso: pelvis, abdomen, chest, each on the joint that carries it.
    let pelvis = c("sacroiliac");
    add(
        "sacroiliac",
        ell(
            pelvis + Vec3::new(0.0, -0.02, -0.01),
            Vec3::new(0.165, 0.11, 0.11),
        ),
        TROUSERS,
        0.1,
    );
    add(
        "vl3",
        ell(
            c("vl3") + Vec3::new(0.0, 0.0, 0.075),
            Vec3::new(0.150, 0.15, 0.10),
        ),
        SHIRT,
        0.1,
    );
    add(
        "vt10",
        ell(
            c("vt10") + Vec3::new(0.0, 0.02, 0.085),
            Vec3::new(0.158, 0.16, 0.108),
        ),
        SHIRT,
        0.1,
    );
    add(
        "vt4",
        ell(
            c("vt4") + Vec3::new(0.0, 0.0, 0.075),
            Vec3::new(0.172, 0.125, 0.10),
        ),
        SHIRT,
        0.1,
    );
    // Shoulder girdle, from the neck base out to the shoulder.
    for side in ["l", "r"] {
        let sh = c(&format!("{side}_shoulder"));
        add(
            &format!("{side}_sternoclavicular"),
            taper(
                c(&format!("{side}_sternoclavicular")) + Vec3::new(0.0, -0.01, 0.02),
                sh + Vec3::new(0.0, 0.0, 0.0),
                0.05,
                0.055,
            ),
            SHIRT,
            0.1,
        );
    }
    // Neck and head.
    add(
        "vc4",
        taper(
            c("vc7"),
            c("skullbase") + Vec3::new(0.0, -0.02, 0.0),
            0.052,
            0.045,
        ),
        SKIN,
        0.2,
    );
    let head_c = Vec3::new(0.005, 1.665, 0.0);
    add(
        "skullbase",
        ell(head_c, Vec3::new(0.078, 0.105, 0.09)),
        SKIN,
        0.25,
    );
    // Cheeks and upper jaw, so the mouth sits on the face.
    add(
        "skullbase",
        ell(
            Vec3::new(0.005, 1.578, 0.045),
            Vec3::new(0.052, 0.036, 0.046),
        ),
        SKIN,
        0.25,
    );
    add(
        "skullbase",
        ell(
            head_c + Vec3::new(0.0, 0.035, -0.012),
            Vec3::new(0.083, 0.082, 0.095),
        ),
        HAIR,
        0.05,
    );
    add(
        "skullbase",
        ell(
            site("sellion") + Vec3::new(0.0, -0.03, 0.012),
            Vec3::new(0.011, 0.022, 0.016),
        ),
        SKIN,
        0.25,
    ); // nose
    for side in ["l", "r"] {
        let tragion = site(&format!("{side}_tragion"));
        add(
            "skullbase",
            ell(
                tragion + Vec3::new(0.0, -0.005, 0.0),
                Vec3::new(0.012, 0.028, 0.018),
            ),
            SKIN,
            0.2,
        ); // ear
    }
    // Jaw: chin and lower lip move with the temporomandibular joint.
    let chin = site("supramenton");
    add(
        "temporomandibular",
        ell(
            chin + Vec3::new(0.0, -0.002, -0.035),
            Vec3::new(0.055, 0.03, 0.05),
        ),
        SKIN,
        0.25,
    );
    add(
        "temporomandibular",
        ell(
            chin + Vec3::new(0.0, 0.014, 0.004),
            Vec3::new(0.02, 0.0055, 0.008),
        ),
        LIPS,
        0.4,
    );
    add(
        "skullbase",
        ell(
            chin + Vec3::new(0.0, 0.027, 0.006),
            Vec3::new(0.021, 0.006, 0.008),
        ),
        LIPS,
        0.4,
    );
    // Eyes: a white ball with a dark iris in front, turning with the eyeball joint (drawn a
    // little forward of the joint centre, as the cornea is in front of the eye's centre of
    // rotation, so it shows through the simplified head); brows.
    for side in ["l", "r"] {
        let eye = c(&format!("{side}_eyeball_joint")) + Vec3::new(0.0, 0.0, 0.022);
        add(
            &format!("{side}_eyeball_joint"),
            ell(eye, Vec3::splat(0.0125)),
            EYE_WHITE,
            0.6,
        );
        add(
            &format!("{side}_eyeball_joint"),
            ell(
                eye + Vec3::new(0.0, 0.0, 0.0105),
                Vec3::new(0.0062, 0.0062, 0.0035),
            ),
            IRIS,
            0.8,
        );
        let brow = c(&format!("{side}_eyebrow_joint"));
        add(
            &format!("{side}_eyebrow_joint"),
            ell(
                brow + Vec3::new(0.0, -0.01, -0.004),
                Vec3::new(0.018, 0.0035, 0.005),
            ),
            BROW,
            0.05,
        );
    }
    // Arms.
    for side in ["l", "r"] {
        let j = |n: &str| c(&format!("{side}_{n}"));
        add(
            &format!("{side}_shoulder"),
            taper(j("shoulder"), j("elbow"), 0.047, 0.038),
            SHIRT,
            0.1,
        );
        add(
            &format!("{side}_elbow"),
            taper(j("elbow"), j("wrist"), 0.036, 0.026),
            SHIRT,
            0.1,
        );
        // Palm: from the wrist to the knuckles, flattened across the palm (x) axis.
        let knuckles = (j("index1") + j("middle1") + j("ring1") + j("pinky1")) / 4.0;
        let palm_c = (j("wrist") * 0.45 + knuckles * 0.55) + Vec3::new(0.0, 0.0, 0.004);
        add(
            &format!("{side}_wrist"),
            ell(palm_c, Vec3::new(0.017, 0.052, 0.047)),
            SKIN,
            0.25,
        );
        // Fingers: three capsules each, from the knuckle to the fingertip feature point.
        for (k, f) in ["index", "middle", "ring", "pinky"].into_iter().enumerate() {
            let tip = site(&format!("{side}_carpal_distal_phalanx_{}", k + 2));
            let (p1, p2, p3) = (
                j(&format!("{f}1")),
                j(&format!("{f}2")),
                j(&format!("{f}3")),
            );
            let r = if f == "pinky" { 0.0085 } else { 0.0098 };
            add(
                &format!("{side}_{f}1"),
                taper(p1, p2, r * 1.05, r),
                SKIN,
                0.25,
            );
            add(
                &format!("{side}_{f}2"),
                taper(p2, p3, r, r * 0.93),
                SKIN,
                0.25,
            );
            add(
                &format!("{side}_{f}3"),
                taper(p3, tip, r * 0.93, r * 0.82),
                SKIN,
                0.25,
            );
        }
        let tip = site(&format!("{side}_carpal_distal_phalanx_1"));
        add(
            &format!("{side}_thumb1"),
            taper(j("thumb1"), j("thumb2"), 0.0135, 0.0115),
            SKIN,
            0.25,
        );
        add(
            &format!("{side}_thumb2"),
            taper(j("thumb2"), j("thumb3"), 0.0115, 0.0105),
            SKIN,
            0.25,
        );
        add(
            &format!("{side}_thumb3"),
            taper(j("thumb3"), tip, 0.0105, 0.009),
            SKIN,
            0.25,
        );
    }
    // Legs and feet.
    for side in ["l", "r"] {
        let j = |n: &str| c(&format!("{side}_{n}"));
        add(
            &format!("{side}_hip"),
            taper(j("hip"), j("knee"), 0.075, 0.052),
            TROUSERS,
            0.1,
        );
        add(
            &format!("{side}_knee"),
            taper(j("knee"), j("ankle"), 0.05, 0.036),
            TROUSERS,
            0.1,
        );
        let toe = site(&format!("{side}_tarsal_distal_phalanx_2"));
        let heel = j("ankle") + Vec3::new(0.0, -0.045, -0.02);
        add(
            &format!("{side}_ankle"),
            taper(
                heel,
                j("metatarsophalangeal_2") + Vec3::new(0.0, 0.015, 0.0),
                0.035,
                0.04,
            ),
            SHOES,
            0.3,
        );
        add(
            &format!("{side}_metatarsophalangeal_2"),
            taper(
                j("metatarsophalangeal_2") + Vec3::new(0.0, 0.015, 0.0),
                toe + Vec3::new(0.0, 0.02, -0.02),
                0.04,
                0.03,
            ),
            SHOES,
            0.3,
        );
    }

    // Meshes in skeleton order (stable), as a file lists them joint by joint.
    meshes.sort_by_key(|m| m.joint);

    // Sites: every H-Anim feature point with a default position, on its segment's joint.
    let mut sites = Vec::new();
    for s in SITES.iter() {
        let (Some(p), Some(seg)) = (
            s.position,
            hanim::tables::SEGMENTS.iter().find(|g| g.name == s.segment),
        ) else {
            continue;
        };
        let joint_name = hanim::tables::JOINTS[seg.joint as usize].name;
        // The nearest ancestor present in the LOA-3 skeleton.
        let mut id = hanim::JointId::from_name(joint_name);
        while let Some(j) = id {
            if skeleton.index_of(j).is_some() {
                break;
            }
            id = j.parent();
        }
        if let Some(j) = id.and_then(|j| skeleton.index_of(j)) {
            sites.push(Site {
                name: s.name.to_string(),
                joint: j,
                position: Vec3::from(p),
            });
        }
    }
    let viewpoints = vec![
        Viewpoint {
            name: "front".into(),
            position: Vec3::new(0.0, 1.3, 2.3),
            orientation: Quat::IDENTITY,
            field_of_view: 0.6,
        },
        Viewpoint {
            name: "three-quarter".into(),
            position: Vec3::new(1.6, 1.35, 1.6),
            orientation: Quat::from_rotation_y(std::f32::consts::FRAC_PI_4),
            field_of_view: 0.6,
        },
    ];
    let limits = vec![None; skeleton.len()];
    Avatar {
        name: "gebaar-default".into(),
        hanim_version: "2.0".into(),
        format: Format::Builtin,
        skeleton,
        limits,
        meshes,
        skins: Vec::new(),
        sites,
        viewpoints,
        warnings: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_avatar_is_articulated_and_closed() {
        let a = default_avatar();
        assert_eq!(a.loa(), 3);
        for j in [
            "l_thumb1",
            "l_thumb3",
            "r_pinky3",
            "l_eyeball_joint",
            "r_eyebrow_joint",
            "temporomandibular",
            "l_eyelid_joint",
        ] {
            assert!(a.skeleton.find(j).is_some(), "{j}");
        }
        // Every finger joint carries geometry, so fingers read.
        for side in ["l", "r"] {
            for f in ["thumb", "index", "middle", "ring", "pinky"] {
                for k in 1..=3 {
                    let j = a.skeleton.find(&format!("{side}_{f}{k}")).unwrap();
                    assert!(
                        a.meshes.iter().any(|m| m.joint == j),
                        "{side}_{f}{k} has no geometry"
                    );
                }
            }
        }
        let (lo, hi) = a.bounds();
        assert!(lo.y < 0.02 && (1.70..1.85).contains(&hi.y), "{lo} {hi}");
        assert!(a.triangle_count() > 5_000);
        for m in &a.meshes {
            assert_eq!(m.positions.len(), m.normals.len());
            assert!(m.positions.iter().all(|p| p.is_finite()));
            assert!(m
                .triangles
                .iter()
                .all(|t| t.iter().all(|&i| (i as usize) < m.positions.len())));
        }
    }
}
