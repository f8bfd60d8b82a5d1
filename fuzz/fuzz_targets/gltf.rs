//! Loads arbitrary bytes as a glTF / GLB / VRM avatar; checks the model it builds.  Seed it
//! with small real files, e.g. `gebaar export … -o fuzz/corpus/gltf/home.glb` and the
//! Khronos samples under ../shared/testdata/avatars/gltf.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(a) = avatar::gltf_loader::load(data, "fuzz.glb", "fuzz", None) {
        let n = a.skeleton.len();
        for m in &a.meshes {
            assert!(m.joint < n);
            assert_eq!(m.normals.len(), m.positions.len());
            assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < m.positions.len()));
        }
        for s in &a.skins {
            assert_eq!(s.influences.len(), s.positions.len());
            assert!(s.triangles.iter().flatten().all(|&i| (i as usize) < s.positions.len()));
            assert!(s.influences.iter().flatten().all(|&(j, _)| (j as usize) < n));
        }
        for s in &a.sites {
            assert!(s.joint < n);
        }
        for (i, &p) in a.skeleton.parents().iter().enumerate() {
            assert!(p == u16::MAX || (p as usize) < i);
        }
    }
});
