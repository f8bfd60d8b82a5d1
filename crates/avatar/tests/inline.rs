//! Inline across encodings, cycles, and errors inside Inline'd files.

use avatar::{load_path, Limits};
use std::path::PathBuf;

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("gebaar-inline-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

const X3D_MAIN: &str = r#"<X3D><Scene><HAnimHumanoid name='h' version='2.0'>
<HAnimJoint name='humanoid_root' center='0 0.8 0' containerField='skeleton'>
  <HAnimSegment name='sacrum'><Inline url='"part.wrl"'/></HAnimSegment>
  <HAnimJoint name='skullbase' center='0 1.6 0'>
    <HAnimSegment name='skull'><Inline url='"missing.x3dv" "head.x3dv"'/></HAnimSegment>
  </HAnimJoint>
</HAnimJoint></HAnimHumanoid></Scene></X3D>
"#;

#[test]
fn x3d_xml_inlines_vrml_and_x3d_classic() {
    let d = dir();
    std::fs::write(d.join("main.x3d"), X3D_MAIN).unwrap();
    std::fs::write(d.join("part.wrl"), "#VRML V2.0 utf8\nTransform { translation 0 0.8 0 children [ Shape { geometry Box { size 0.2 0.2 0.2 } } ] }\n").unwrap();
    std::fs::write(d.join("head.x3dv"), "#X3D V3.3 utf8\nPROFILE Immersive\nTransform { translation 0 1.7 0 children Shape { geometry Sphere { radius 0.1 } } }\n").unwrap();
    let (a, _) =
        load_path(&d.join("main.x3d"), Limits::default()).unwrap_or_else(|(e, _)| panic!("{e}"));
    assert_eq!(a.meshes.len(), 2, "{:?}", a.warnings);
    let root = a.skeleton.find("humanoid_root").unwrap();
    let skull = a.skeleton.find("skullbase").unwrap();
    let boxm = a.meshes.iter().find(|m| m.joint == root).unwrap();
    assert_eq!(boxm.triangles.len(), 12);
    assert!(boxm
        .positions
        .iter()
        .all(|p| (p.y - 0.8).abs() <= 0.1 + 1e-6));
    let sph = a.meshes.iter().find(|m| m.joint == skull).unwrap();
    assert!(sph
        .positions
        .iter()
        .all(|p| (p.y - 1.7).abs() <= 0.1 + 1e-6));
    assert!(a.warnings.is_empty(), "{:?}", a.warnings);
}

#[test]
fn vrml_inlines_x3d_xml_and_detects_cycles_and_reports_inner_errors() {
    let d = dir();
    std::fs::write(
        d.join("main.wrl"),
        "#VRML V2.0 utf8\nHumanoid { name \"h\" humanoidBody [ Joint { name \"HumanoidRoot\" center 0 0.8 0 children [\n  Segment { name \"sacrum\" children [ Inline { url \"shape.x3d\" } Inline { url \"main.wrl\" } Inline { url \"broken.wrl\" } ] } ] } ] }\n",
    )
    .unwrap();
    std::fs::write(
        d.join("shape.x3d"),
        "<X3D><Scene><Shape><Box size='1 1 1'/></Shape></Scene></X3D>\n",
    )
    .unwrap();
    std::fs::write(
        d.join("broken.wrl"),
        "#VRML V2.0 utf8\nShape { geometry Box { size 1 1 } \n",
    )
    .unwrap();
    let (a, _) =
        load_path(&d.join("main.wrl"), Limits::default()).unwrap_or_else(|(e, _)| panic!("{e}"));
    assert_eq!(a.meshes.len(), 1);
    let msgs: Vec<&str> = a.warnings.iter().map(|w| w.message.as_str()).collect();
    assert!(
        msgs.iter()
            .any(|m| m.contains("Inline \"main.wrl\": the file includes itself")),
        "{msgs:?}"
    );
    // The error inside broken.wrl is reported with that file's own line and column.
    assert!(
        msgs.iter().any(|m| m.contains("Inline \"broken.wrl\"")
            && m.contains("broken.wrl:3:1: Shape not closed")),
        "{msgs:?}"
    );
}
