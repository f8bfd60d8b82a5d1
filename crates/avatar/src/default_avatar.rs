//! Gebaar's own default avatar, embedded in the binary so every command works without an
//! avatar file.
//!
//! It is an asset made by our generator (`crates/avatargen`: the body as a signed distance
//! field of shapes around the joints, proportioned after published anthropometry — see
//! `docs/avatars.md` — meshed, simplified and skinned), stored as binary glTF in
//! `crates/avatar/assets/default-avatar.glb` and read here by the ordinary glTF loader.
//! It has the LOA-3 skeleton (every vertebra, three joints per finger and thumb, eyes,
//! eyelids, eyebrows, jaw), one continuous skinned surface with a neck, hands with three
//! phalanges per finger and a thumb web, a face with lids, brows, jaw, lips and cheeks,
//! skin, hair and eyes, and dark plain clothing that contrasts with the hands.  Its skins
//! blend dual quaternions, so wrists and elbows keep their volume when they twist.

use crate::model::{Avatar, Format, Skinning, Viewpoint};
use hanim::{Quat, Vec3};

/// The rotation of `l_/r_eyelid_joint` about x (radians) that closes the default avatar's
/// eyes: 79.6°, inside the anatomical limit of the eyelid joints (80°,
/// `animator::limits`), so a script that closes the eyes by it is not clamped.
pub const LID_CLOSED: f32 = 1.39;

/// The asset's bytes (binary glTF, written by `cargo run --release -p gebaar-avatargen`).
pub const ASSET: &[u8] = include_bytes!("../assets/default-avatar.glb");

/// The default avatar.
pub fn default_avatar() -> Avatar {
    let mut a = crate::gltf_loader::load_embedded(ASSET, "gebaar-default")
        .unwrap_or_else(|e| panic!("the embedded default avatar does not load: {e:?}"));
    a.name = "gebaar-default".into();
    a.hanim_version = "2.0".into();
    a.format = Format::Builtin;
    a.skinning = Skinning::DualQuaternion;
    a.viewpoints = vec![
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
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The embedded asset skips the checks for hostile files; it passes them, and loads
    /// through them to the same avatar.
    #[test]
    fn the_embedded_asset_passes_the_file_checks() {
        let checked = crate::gltf_loader::load(ASSET, "default-avatar.glb", "gebaar-default", None)
            .expect("the asset passes the checks for hostile files");
        let trusted = crate::gltf_loader::load_embedded(ASSET, "gebaar-default").unwrap();
        assert_eq!(checked.skeleton.names(), trusted.skeleton.names());
        assert_eq!(checked.skeleton.centres(), trusted.skeleton.centres());
        assert_eq!(checked.triangle_count(), trusted.triangle_count());
        // The file says it was made for dual quaternions; `default_avatar` sets it.
        assert_eq!(checked.skinning, Skinning::DualQuaternion);
        assert_eq!(default_avatar().skinning, Skinning::DualQuaternion);
        for (a, b) in checked.skins.iter().zip(&trusted.skins) {
            assert_eq!(a.positions, b.positions);
            assert_eq!(a.influences, b.influences);
        }
        assert_eq!(checked.sites.len(), trusted.sites.len());
    }

    #[test]
    fn default_avatar_is_articulated_and_skinned() {
        let a = default_avatar();
        assert_eq!(a.loa(), 3);
        assert_eq!(a.skeleton.len(), 94);
        assert!(a.warnings.is_empty(), "{:?}", a.warnings);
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
        // Every finger joint moves some of the skin.
        for side in ["l", "r"] {
            for f in ["thumb", "index", "middle", "ring", "pinky"] {
                for k in 1..=3 {
                    let j = a.skeleton.find(&format!("{side}_{f}{k}")).unwrap() as u16;
                    assert!(
                        a.skins.iter().any(|s| s
                            .influences
                            .iter()
                            .any(|inf| inf.iter().any(|&(i, w)| i == j && w > 0.5))),
                        "{side}_{f}{k} moves no skin"
                    );
                }
            }
        }
        let (lo, hi) = a.bounds();
        assert!(lo.y < 0.02 && (1.70..1.85).contains(&hi.y), "{lo} {hi}");
        assert!((20_000..=60_000).contains(&a.triangle_count()));
        assert_eq!(a.sites.len(), 82);
    }
}
