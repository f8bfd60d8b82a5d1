//! X3D XML: the default avatar's round trip, and a real H-Anim file.

mod common;
use avatar::{default_avatar::default_avatar, load_path, write_x3d::to_x3d, Format, Limits};
use common::testdata;

#[test]
fn default_avatar_round_trips_through_x3d() {
    let a = default_avatar();
    let text = to_x3d(&a);
    let dir = std::env::temp_dir().join(format!("gebaar-avatar-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("default.x3d");
    std::fs::write(&path, &text).unwrap();
    let (b, _) = load_path(&path, Limits::default()).unwrap_or_else(|(d, f)| {
        panic!(
            "{}",
            d.render("default.x3d", f.map(|f| f.text).as_deref().unwrap_or(""))
        )
    });
    assert_eq!(b.format, Format::X3dXml);
    assert!(b.warnings.is_empty(), "{:?}", b.warnings);
    assert_eq!(b.name, a.name);
    assert_eq!(b.skeleton.names(), a.skeleton.names());
    assert_eq!(b.skeleton.parents(), a.skeleton.parents());
    for (p, q) in a.skeleton.centres().iter().zip(b.skeleton.centres()) {
        assert_eq!(p, q);
    }
    assert_eq!(b.meshes.len(), a.meshes.len());
    for (m, n) in a.meshes.iter().zip(&b.meshes) {
        assert_eq!(m.joint, n.joint);
        assert_eq!(m.segment, n.segment);
        assert_eq!(m.material, n.material);
        assert_eq!(m.triangles.len(), n.triangles.len());
        for (t, u) in m.triangles.iter().zip(&n.triangles) {
            for k in 0..3 {
                assert_eq!(m.positions[t[k] as usize], n.positions[u[k] as usize]);
                assert!((m.normals[t[k] as usize] - n.normals[u[k] as usize]).length() < 1e-6);
            }
        }
    }
    // Skins: the same surfaces, weights and materials.
    assert!(a.is_skinned());
    assert_eq!(b.skins.len(), a.skins.len());
    for (k, l) in a.skins.iter().zip(&b.skins) {
        assert_eq!(k.material, l.material);
        assert_eq!(k.triangles, l.triangles);
        assert_eq!(k.positions, l.positions);
        for (p, q) in k.normals.iter().zip(&l.normals) {
            assert!((*p - *q).length() < 1e-6);
        }
        for (p, q) in k.influences.iter().zip(&l.influences) {
            for (x, y) in p.iter().zip(q) {
                assert!(
                    x.1 == 0.0 && y.1 == 0.0 || (x.0 == y.0 && (x.1 - y.1).abs() < 1e-5),
                    "{p:?} {q:?}"
                );
            }
        }
    }
    let sorted = |v: &[avatar::Site]| {
        let mut v = v.to_vec();
        v.sort_by(|x, y| x.name.cmp(&y.name));
        v
    };
    assert_eq!(sorted(&b.sites), sorted(&a.sites));
    assert_eq!(b.viewpoints.len(), a.viewpoints.len());
    assert_eq!(b.loa(), 3);
}

#[test]
fn hanim_specification_loa3_example() {
    let Some(dir) = testdata() else { return };
    let path = dir.join("avatars/x3d/HAnimSpecificationLOA3Illustrated.x3d");
    let (a, _) = load_path(&path, Limits::default()).unwrap_or_else(|(d, _)| panic!("{d}"));
    // Counted in the file: 563 <HAnimJoint elements, of which the USEs in the joints list
    // (containerField='joints') repeat the DEF'd ones.
    let text = std::fs::read_to_string(&path).unwrap();
    let defs = text.matches("<HAnimJoint DEF=").count();
    assert_eq!(a.skeleton.len(), defs);
    assert_eq!(a.hanim_version, "2.0");
    assert_eq!(a.name, "humanoid");
    assert!(a.loa() >= 3, "LOA {}", a.loa());
    eprintln!(
        "joints {} loa {} meshes {} triangles {} sites {} warnings {:?}",
        a.skeleton.len(),
        a.loa(),
        a.meshes.len(),
        a.triangle_count(),
        a.sites.len(),
        a.warnings
    );
}
