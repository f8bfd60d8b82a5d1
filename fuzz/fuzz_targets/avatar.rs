//! Loads arbitrary text as a VRML97 / X3D classic / X3D XML avatar (the first bytes pick
//! the syntax, so the corpus reaches all three); checks the model it builds.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let limits = avatar::Limits { max_nodes: 20_000, max_triangles: 200_000, ..Default::default() };
    if let Ok(a) = avatar::load_str(text, "fuzz", limits) {
        for m in &a.meshes {
            assert!(m.joint < a.skeleton.len());
            assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < m.positions.len()));
        }
        for (i, &p) in a.skeleton.parents().iter().enumerate() {
            assert!(p == u16::MAX || (p as usize) < i);
        }
    }
});
