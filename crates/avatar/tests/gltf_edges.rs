//! glTF loader edge cases that need no test data: skins whose joints are not all skeleton joints.

#[test]
fn a_skin_joint_outside_the_scene_moves_with_a_skeleton_joint() {
    // l_hip is a skin joint but not in the scene: its weights must go to a joint that is.
    let json = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"name": "humanoid_root", "mesh": 0, "skin": 0}, {"name": "l_hip", "translation": [0.1, 0, 0]}], "skins": [{"joints": [0, 1]}], "buffers": [{"byteLength": 96, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAQAAAAEAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAAAAAAAAIA/AAAAAAAAAAAAAAAA"}], "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 12}, {"buffer": 0, "byteOffset": 48, "byteLength": 48}], "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}, {"bufferView": 1, "componentType": 5121, "count": 3, "type": "VEC4"}, {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4"}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2}}]}]}"#;
    let a = avatar::gltf_loader::load(json.as_bytes(), "t.gltf", "t", None).unwrap();
    let n = a.skeleton.len();
    assert_eq!(n, 1);
    for s in &a.skins {
        assert!(s
            .influences
            .iter()
            .flatten()
            .all(|&(j, _)| (j as usize) < n));
    }
}
