//! The generator of Gebaar's default signing avatar.
//!
//! The body is a signed distance field of tapered capsules and ellipsoids around the
//! joint centres ([`body`]), blended smoothly where body parts join and kept apart where
//! they only touch (fingers, lips, hand and thigh).  Its surface is meshed with surface
//! nets on a 2 mm grid ([`mesher`]), simplified with quadric error metrics to the triangle
//! budget, more finely on the hands and face ([`simplify`]), and skinned: each vertex's
//! weights come from the shapes nearest to it, blended over a width that grows with their
//! size, with the jaw, brows and mouth set by rule ([`skinning`]).  Eyes (ball, iris,
//! pupil), upper lids and brows are separate rigid pieces on the H-Anim face joints
//! ([`face`]); every H-Anim feature point the default avatar has is placed on the skin
//! ([`sites`]).
//!
//! `cargo run --release -p gebaar-avatargen` writes `crates/avatar/assets/default-avatar.glb`;
//! `crates/avatargen/tests/asset_is_current.rs` checks that the committed asset is what
//! this code makes.

pub mod body;
pub mod face;
pub mod mesher;
pub mod sdf;
pub mod simplify;
pub mod sites;
pub mod skinning;
pub mod symmetry;

use avatar::{Avatar, Format, Material, Skin};
use body::{Body, Mat, MATERIALS};
use hanim::Vec3;

/// Grid spacing of the meshing.
pub const GRID: f32 = 0.002;
/// Triangles of the skin after simplification.
pub const SKIN_TRIANGLES: usize = 44_000;

pub fn colour(m: Mat) -> ([f32; 3], f32) {
    match m {
        Mat::Skin => ([0.78, 0.57, 0.45], 0.25),
        Mat::Shirt => ([0.10, 0.11, 0.14], 0.12),
        Mat::Trousers => ([0.16, 0.16, 0.18], 0.10),
        Mat::Shoes => ([0.07, 0.06, 0.06], 0.35),
        Mat::Hair => ([0.16, 0.10, 0.07], 0.15),
        Mat::Lips => ([0.66, 0.38, 0.36], 0.35),
        Mat::Mouth => ([0.30, 0.10, 0.10], 0.2),
        Mat::Nail => ([0.86, 0.68, 0.62], 0.6),
    }
}

pub fn material(m: Mat) -> Material {
    let (c, s) = colour(m);
    Material {
        diffuse: c,
        specular: [0.10, 0.10, 0.10],
        shininess: s,
        transparency: 0.0,
        double_sided: false,
        texture: None,
    }
}

/// The material of the surface at `p`.
pub fn material_at(body: &Body, p: Vec3) -> Mat {
    let i = body.nearest(p);
    let m = body.prims[i].mat;
    // The lips' meeting line.
    let (sy, half, sz) = body.stomion;
    if (m == Mat::Lips || m == Mat::Skin) && p.x.abs() < half - 0.0015 && p.z > sz - 0.022 {
        let bow = sy - 0.0012 * (p.x / half).powi(2);
        if (p.y - bow).abs() < 0.00085 {
            return Mat::Mouth;
        }
    }
    if m == Mat::Skin {
        if let Some(true) = face::on_nail(body, p) {
            return Mat::Nail;
        }
    }
    m
}

/// The avatar, as the generator makes it (before it is written to the asset).
pub fn generate() -> Avatar {
    let body = Body::new();
    let raw = mesher::mesh(&body, GRID);
    let mut positions = raw.positions;
    let mut triangles = raw.triangles;
    let mut mats: Vec<u8> = triangles
        .iter()
        .map(|t| {
            let c =
                (positions[t[0] as usize] + positions[t[1] as usize] + positions[t[2] as usize])
                    / 3.0;
            material_at(&body, c) as u8
        })
        .collect();
    smooth_borders(&body, &mut positions, &triangles, &mats);
    let importance = |p: Vec3| -> f64 {
        let hands = body
            .sides
            .iter()
            .map(|s| {
                let w = body::modelled_centre(if s.eye.x > 0.0 {
                    "l_radiocarpal"
                } else {
                    "r_radiocarpal"
                });
                (p - (w + Vec3::new(0.0, -0.07, 0.0))).length()
            })
            .fold(f32::INFINITY, f32::min);
        let face = (p - Vec3::new(0.0, 1.60, 0.07)).length();
        if hands < 0.13 {
            14.0
        } else if face < 0.085 {
            10.0
        } else if p.y > 1.45 {
            3.0
        } else {
            1.0
        }
    };
    simplify::simplify(
        &mut positions,
        &mut triangles,
        &mut mats,
        &importance,
        SKIN_TRIANGLES,
    );
    simplify::weld_coincident(&mut positions, &mut triangles, &mut mats);
    let sym = symmetry::mirror_right_half(&positions, &triangles, &mats);
    let (positions, triangles, mats, partner) =
        (sym.positions, sym.triangles, sym.mats, sym.partner);
    // Normals of the right half and the midline from the field; the left mirrors them.
    let mut normals: Vec<Vec3> = positions
        .iter()
        .map(|p| {
            if p.x <= 0.0 {
                body.gradient(*p, None)
            } else {
                Vec3::ZERO
            }
        })
        .collect();
    for v in 0..positions.len() {
        let m = partner[v] as usize;
        if positions[v].x > 0.0 {
            let n = normals[m];
            normals[v] = Vec3::new(-n.x, n.y, n.z);
        } else if m == v {
            let n = normals[v];
            normals[v] = Vec3::new(0.0, n.y, n.z).normalize_or(n);
        }
    }
    let skeleton = face::skeleton_with_face(&body);
    let mut influences = skinning::weights(&body, &skeleton, &positions, &triangles);
    symmetry::mirror_weights(&skeleton, &positions, &partner, &mut influences);
    // From the modelling pose into the neutral pose: each vertex turns back about its
    // shoulder by as much as its weights on that arm's joints.
    let mut positions = positions;
    let arm: Vec<Option<usize>> = (0..skeleton.len())
        .map(|j| body::arm_side(&skeleton, j))
        .collect();
    for v in 0..positions.len() {
        let mut w = [0.0f32; 2];
        for &(j, x) in &influences[v] {
            if let Some(s) = arm[j as usize] {
                w[s] += x;
            }
        }
        for (s, &ws) in w.iter().enumerate() {
            if ws > 0.0 {
                let amount = ws.min(1.0);
                positions[v] = body::unmodel_point(s, amount, positions[v]);
                normals[v] = body::model_turn(s, amount).inverse() * normals[v];
            }
        }
    }
    // One skin per material (vertices shared along material borders are repeated, with the
    // same position, normal and weights, so the surface stays closed when posed).
    let mut skins = Vec::new();
    for m in MATERIALS {
        let mut map = vec![u32::MAX; positions.len()];
        let mut skin = Skin {
            positions: Vec::new(),
            normals: Vec::new(),
            colors: None,
            uvs: None,
            triangles: Vec::new(),
            material: material(m),
            influences: Vec::new(),
        };
        for (t, tri) in triangles.iter().enumerate() {
            if mats[t] != m as u8 {
                continue;
            }
            let mut out = [0u32; 3];
            for k in 0..3 {
                let v = tri[k] as usize;
                if map[v] == u32::MAX {
                    map[v] = skin.positions.len() as u32;
                    skin.positions.push(positions[v]);
                    skin.normals.push(normals[v]);
                    skin.influences.push(influences[v]);
                }
                out[k] = map[v];
            }
            skin.triangles.push(out);
        }
        if !skin.triangles.is_empty() {
            skins.push(skin);
        }
    }
    let meshes = face::pieces(&body, &skeleton);
    let sites = sites::place(&body, &skeleton);
    let limits = vec![None; skeleton.len()];
    Avatar {
        name: "gebaar-default".into(),
        hanim_version: "2.0".into(),
        format: Format::Builtin,
        skeleton,
        limits,
        meshes,
        skins,
        sites,
        viewpoints: Vec::new(),
        textures: Vec::new(),
        rest_pose: avatar::RestPose::Neutral,
        skinning: avatar::Skinning::DualQuaternion,
        warnings: Vec::new(),
    }
}

/// The asset's bytes: the generated avatar as binary glTF.
pub fn asset() -> Vec<u8> {
    let a = generate();
    let anim = export::Keyframes {
        name: "neutral",
        times: Vec::new(),
        frames: Vec::new(),
        joints: Vec::new(),
    };
    export::gltf::to_glb(&a, &anim).expect("the generated avatar exports")
}

/// Smooths the lines between materials (which follow the grid in steps): each vertex on
/// such a line moves toward the middle of its two neighbours on it, then back onto the
/// surface.
fn smooth_borders(body: &Body, positions: &mut [Vec3], triangles: &[[u32; 3]], mats: &[u8]) {
    let mut edges: std::collections::HashMap<(u32, u32), Vec<u8>> = Default::default();
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            edges.entry((a.min(b), a.max(b))).or_default().push(mats[t]);
        }
    }
    let mut nb: std::collections::BTreeMap<u32, Vec<u32>> = Default::default();
    for (&(a, b), m) in &edges {
        if m.len() == 2 && m[0] != m[1] {
            nb.entry(a).or_default().push(b);
            nb.entry(b).or_default().push(a);
        }
    }
    for _ in 0..6 {
        let moved: Vec<(u32, Vec3)> = nb
            .iter()
            .filter(|(_, n)| n.len() == 2)
            .map(|(&v, n)| {
                let p = positions[v as usize];
                let m = (positions[n[0] as usize] + positions[n[1] as usize]) * 0.5;
                (v, p * 0.4 + m * 0.6)
            })
            .collect();
        for (v, p) in moved {
            positions[v as usize] = p;
        }
    }
    for &v in nb.keys() {
        positions[v as usize] = body.project(positions[v as usize], None);
    }
}
