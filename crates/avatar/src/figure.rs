//! A stick figure for avatars without geometry: several H-Anim files give only joints and
//! sites.  Drawn as a ball at every joint and a tapered bone from each joint to its parent,
//! sized to the skeleton, so such a file renders as a clean skeleton instead of nothing.

use crate::geometry::{self, MeshData};
use crate::model::{Avatar, Material, Mesh};
use hanim::{Affine3A, Vec3};

/// Whether `avatar` has nothing to draw (no rigid mesh and no skin with a triangle).
pub fn has_no_geometry(avatar: &Avatar) -> bool {
    avatar.meshes.iter().all(|m| m.triangles.is_empty())
        && avatar.skins.iter().all(|s| s.triangles.is_empty())
}

/// Adds the skeleton figure to an avatar that has no geometry (a no-op otherwise): a ball
/// per joint, a bone per parent link, each moving with its joint.  Returns whether it did.
pub fn add_skeleton_figure(avatar: &mut Avatar) -> bool {
    if !has_no_geometry(avatar) || avatar.skeleton.is_empty() {
        return false;
    }
    let s = &avatar.skeleton;
    let centres = s.centres();
    let (lo, hi) = centres.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), c| (lo.min(*c), hi.max(*c)),
    );
    // Sized to the skeleton: 1.7 m tall gives 1.2 cm balls and 0.9 cm bones.
    let size = (hi - lo).max_element();
    let scale = if size.is_finite() && size > 1e-6 {
        size / 1.7
    } else {
        1.0
    };
    let ball_r = 0.012 * scale;
    let bone_r = 0.009 * scale;
    let joint_colour = Material {
        diffuse: [0.85, 0.55, 0.2],
        specular: [0.3, 0.3, 0.3],
        shininess: 0.3,
        ..Material::default()
    };
    let bone_colour = Material {
        diffuse: [0.3, 0.36, 0.48],
        ..joint_colour
    };
    let mut meshes = Vec::with_capacity(2 * s.len());
    for (j, &c) in centres.iter().enumerate() {
        let ball = geometry::sphere(ball_r, 6, 10).transformed(&Affine3A::from_translation(c));
        meshes.push(mesh(j, ball, &joint_colour));
        if let Some(p) = s.parent(j) {
            let from = centres[p];
            if (c - from).length() > ball_r {
                let bone = geometry::tapered_capsule(from, c, bone_r, bone_r * 0.6, 8, 2);
                meshes.push(mesh(p, bone, &bone_colour));
            }
        }
    }
    avatar.meshes = meshes;
    true
}

fn mesh(joint: usize, d: MeshData, material: &Material) -> Mesh {
    Mesh {
        joint,
        segment: None,
        positions: d.positions,
        normals: d.normals,
        colors: None,
        uvs: None,
        triangles: d.triangles,
        material: *material,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_skeleton_without_geometry_gets_a_ball_per_joint_and_a_bone_per_link() {
        let mut a = crate::default_avatar::default_avatar();
        assert!(
            !add_skeleton_figure(&mut a),
            "the default avatar has geometry"
        );
        a.meshes.clear();
        a.skins.clear();
        assert!(add_skeleton_figure(&mut a));
        let n = a.skeleton.len();
        assert!(
            a.meshes.len() > n && a.meshes.len() < 2 * n,
            "{}",
            a.meshes.len()
        );
        assert!(a
            .meshes
            .iter()
            .all(|m| m.joint < n && !m.triangles.is_empty()));
        // The figure spans the skeleton.
        let (lo, hi) = a.bounds();
        assert!(hi.y - lo.y > 1.5, "{lo} {hi}");
    }
}
