//! glTF 2.0 (`.gltf`, `.glb`) and VRM 0.x / 1.0 (`.vrm`) avatars, read with the `gltf`
//! crate.  The VRM humanoid bone map gives H-Anim joint names (table in `docs/avatars.md`);
//! without one, node names that are H-Anim names or aliases are used, and the others are
//! listed in a note.

use crate::model::{Avatar, Format, Material, Mesh, Skin};
use diag::{Diagnostic, Diagnostics};
use hanim::{JointId, Mat4, SkeletonBuilder, Vec3};
use std::borrow::Cow;
use std::collections::HashMap;
use std::path::Path;

/// VRM humanoid bone → H-Anim 2.0 joint, for VRM 1.0 and 0.x bone names.  Left and right
/// are the avatar's own, as in H-Anim.
pub const VRM_BONES: &[(&str, &str)] = &[
    ("hips", "humanoid_root"),
    ("spine", "vl1"),
    ("chest", "vt6"),
    ("upperChest", "vt1"),
    ("neck", "vc4"),
    ("head", "skullbase"),
    ("jaw", "temporomandibular"),
    ("leftEye", "l_eyeball_joint"),
    ("rightEye", "r_eyeball_joint"),
    ("leftShoulder", "l_sternoclavicular"),
    ("leftUpperArm", "l_shoulder"),
    ("leftLowerArm", "l_elbow"),
    ("leftHand", "l_radiocarpal"),
    ("rightShoulder", "r_sternoclavicular"),
    ("rightUpperArm", "r_shoulder"),
    ("rightLowerArm", "r_elbow"),
    ("rightHand", "r_radiocarpal"),
    ("leftUpperLeg", "l_hip"),
    ("leftLowerLeg", "l_knee"),
    ("leftFoot", "l_talocrural"),
    ("leftToes", "l_metatarsophalangeal_2"),
    ("rightUpperLeg", "r_hip"),
    ("rightLowerLeg", "r_knee"),
    ("rightFoot", "r_talocrural"),
    ("rightToes", "r_metatarsophalangeal_2"),
    // Thumbs: VRM 1.0 names metacarpal/proximal/distal; VRM 0.x proximal/intermediate/distal.
    ("leftThumbMetacarpal", "l_carpometacarpal_1"),
    ("leftThumbProximal", "l_metacarpophalangeal_1"),
    ("leftThumbDistal", "l_carpal_interphalangeal_1"),
    ("rightThumbMetacarpal", "r_carpometacarpal_1"),
    ("rightThumbProximal", "r_metacarpophalangeal_1"),
    ("rightThumbDistal", "r_carpal_interphalangeal_1"),
    ("leftIndexProximal", "l_metacarpophalangeal_2"),
    (
        "leftIndexIntermediate",
        "l_carpal_proximal_interphalangeal_2",
    ),
    ("leftIndexDistal", "l_carpal_distal_interphalangeal_2"),
    ("leftMiddleProximal", "l_metacarpophalangeal_3"),
    (
        "leftMiddleIntermediate",
        "l_carpal_proximal_interphalangeal_3",
    ),
    ("leftMiddleDistal", "l_carpal_distal_interphalangeal_3"),
    ("leftRingProximal", "l_metacarpophalangeal_4"),
    (
        "leftRingIntermediate",
        "l_carpal_proximal_interphalangeal_4",
    ),
    ("leftRingDistal", "l_carpal_distal_interphalangeal_4"),
    ("leftLittleProximal", "l_metacarpophalangeal_5"),
    (
        "leftLittleIntermediate",
        "l_carpal_proximal_interphalangeal_5",
    ),
    ("leftLittleDistal", "l_carpal_distal_interphalangeal_5"),
    ("rightIndexProximal", "r_metacarpophalangeal_2"),
    (
        "rightIndexIntermediate",
        "r_carpal_proximal_interphalangeal_2",
    ),
    ("rightIndexDistal", "r_carpal_distal_interphalangeal_2"),
    ("rightMiddleProximal", "r_metacarpophalangeal_3"),
    (
        "rightMiddleIntermediate",
        "r_carpal_proximal_interphalangeal_3",
    ),
    ("rightMiddleDistal", "r_carpal_distal_interphalangeal_3"),
    ("rightRingProximal", "r_metacarpophalangeal_4"),
    (
        "rightRingIntermediate",
        "r_carpal_proximal_interphalangeal_4",
    ),
    ("rightRingDistal", "r_carpal_distal_interphalangeal_4"),
    ("rightLittleProximal", "r_metacarpophalangeal_5"),
    (
        "rightLittleIntermediate",
        "r_carpal_proximal_interphalangeal_5",
    ),
    ("rightLittleDistal", "r_carpal_distal_interphalangeal_5"),
];

/// VRM 0.x names its thumb bones one step further down the hand than VRM 1.0.
const VRM0_THUMBS: &[(&str, &str)] = &[
    ("leftThumbProximal", "l_carpometacarpal_1"),
    ("leftThumbIntermediate", "l_metacarpophalangeal_1"),
    ("leftThumbDistal", "l_carpal_interphalangeal_1"),
    ("rightThumbProximal", "r_carpometacarpal_1"),
    ("rightThumbIntermediate", "r_metacarpophalangeal_1"),
    ("rightThumbDistal", "r_carpal_interphalangeal_1"),
];

/// Whether bytes look like glTF: the GLB magic, or JSON with an `asset` member.
pub fn recognises(bytes: &[u8]) -> bool {
    if bytes.starts_with(b"glTF") {
        return true;
    }
    // JSON with an `asset` member anywhere (writers that sort keys put it after the
    // accessors).
    let first = bytes.iter().find(|b| !b.is_ascii_whitespace());
    first == Some(&b'{') && bytes.windows(7).any(|w| w == b"\"asset\"")
}

/// The JSON part of a .gltf or .glb.
fn json_chunk(bytes: &[u8]) -> Option<&[u8]> {
    if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes.get(12..16)?.try_into().ok()?) as usize;
        bytes.get(20..20 + len)
    } else {
        Some(bytes)
    }
}

/// Node index → H-Anim joint from a VRM extension, and whether the model faces -z (VRM 0.x).
fn vrm_bones(
    v: Option<&serde_json::Value>,
) -> (HashMap<usize, &'static str>, bool, Option<&'static str>) {
    let mut map = HashMap::new();
    let Some(v) = v else {
        return (map, false, None);
    };
    let ext = &v["extensions"];
    let lookup = |bone: &str, vrm0: bool| -> Option<&'static str> {
        if vrm0 {
            if let Some((_, h)) = VRM0_THUMBS.iter().find(|(b, _)| *b == bone) {
                return Some(h);
            }
        }
        VRM_BONES.iter().find(|(b, _)| *b == bone).map(|(_, h)| *h)
    };
    if let Some(bones) = ext["VRMC_vrm"]["humanoid"]["humanBones"].as_object() {
        for (bone, b) in bones {
            if let (Some(node), Some(h)) = (b["node"].as_u64(), lookup(bone, false)) {
                map.insert(node as usize, h);
            }
        }
        return (map, false, Some("1.0"));
    }
    if let Some(bones) = ext["VRM"]["humanoid"]["humanBones"].as_array() {
        for b in bones {
            if let (Some(bone), Some(node)) = (b["bone"].as_str(), b["node"].as_u64()) {
                if let Some(h) = lookup(bone, true) {
                    map.insert(node as usize, h);
                }
            }
        }
        return (map, true, Some("0.x"));
    }
    (map, false, None)
}

fn base64_decode(s: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let mut acc = 0u32;
    let mut bits = 0;
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' | b'\n' | b'\r' | b' ' => continue,
            _ => return None,
        } as u32;
        acc = (acc << 6) | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

/// Checks what the `gltf` crate's validation indexes without checking first (1.4: a
/// primitive's POSITION accessor), so that hostile files get an error, not a panic.
/// Returns the file's JSON (parsed once here for the VRM extensions too), or `None` for a
/// broken GLB header, which the gltf crate then reports.
fn precheck(bytes: &[u8]) -> Result<Option<serde_json::Value>, String> {
    use serde_json::Value;
    // GLB header: the declared length must cover the header and fit the file (the crate
    // subtracts without checking).
    if bytes.starts_with(b"glTF") {
        let declared = bytes
            .get(8..12)
            .map(|b| u32::from_le_bytes(b.try_into().unwrap()));
        match declared {
            Some(n) if (20..=bytes.len() as u64).contains(&(n as u64)) => {}
            Some(n) => {
                return Err(format!(
                    "not a valid GLB file: its header says {n} bytes, the file has {}",
                    bytes.len()
                ))
            }
            None => {
                return Err(format!(
                    "not a valid GLB file: {} bytes, shorter than its header",
                    bytes.len()
                ))
            }
        }
    }
    let Some(json) = json_chunk(bytes) else {
        return Ok(None); // a broken GLB header: the gltf crate reports it
    };
    // Strict JSON (UTF-8 throughout, as glTF requires): the gltf crate tolerates some
    // malformed files that it then indexes into.
    let v: serde_json::Value = serde_json::from_slice(json)
        .map_err(|e| format!("not a valid glTF file: the JSON is malformed: {e}"))?;
    crate::gltf_check::accessors(&v)?;
    crate::gltf_check::images(&v)?;
    let accessors = v["accessors"].as_array().map_or(0, |a| a.len());
    // A view's stride must hold one element of every accessor on it (the crate asserts it).
    let views = v["bufferViews"].as_array();
    for (k, a) in v["accessors"].as_array().into_iter().flatten().enumerate() {
        let comp = match a["componentType"].as_u64() {
            Some(5120 | 5121) => 1,
            Some(5122 | 5123) => 2,
            _ => 4,
        };
        let n = match a["type"].as_str() {
            Some("SCALAR") => 1,
            Some("VEC2") => 2,
            Some("VEC3") => 3,
            Some("VEC4") | Some("MAT2") => 4,
            Some("MAT3") => 9,
            Some("MAT4") => 16,
            _ => 1,
        };
        let view = a["bufferView"]
            .as_u64()
            .and_then(|i| views?.get(i as usize));
        if let Some(stride) = view.and_then(|vw| vw["byteStride"].as_u64()) {
            if stride < comp * n {
                return Err(format!("accessor {k}: its buffer view's byteStride {stride} is smaller than one element ({} bytes)", comp * n));
            }
        }
    }
    for (m, mesh) in v["meshes"].as_array().into_iter().flatten().enumerate() {
        for (p, prim) in mesh["primitives"]
            .as_array()
            .into_iter()
            .flatten()
            .enumerate()
        {
            let attrs = prim["attributes"].as_object().into_iter().flatten();
            let targets = prim["targets"]
                .as_array()
                .into_iter()
                .flatten()
                .filter_map(|t| t.as_object())
                .flatten();
            for (name, a) in attrs.chain(targets) {
                if let Some(i) = a.as_u64() {
                    if i as usize >= accessors {
                        return Err(format!("mesh {m} primitive {p}: attribute {name} names accessor {i}, but the file has {accessors}"));
                    }
                }
            }
            // The accessor types the spec allows for what Gebaar reads (the crate's readers
            // assume them: `unreachable!` otherwise).
            let allowed: [(&str, &Value, &[u64], &[&str]); 5] = [
                (
                    "indices",
                    &prim["indices"],
                    &[5121, 5123, 5125],
                    &["SCALAR"],
                ),
                (
                    "POSITION",
                    &prim["attributes"]["POSITION"],
                    &[5126],
                    &["VEC3"],
                ),
                ("NORMAL", &prim["attributes"]["NORMAL"], &[5126], &["VEC3"]),
                (
                    "JOINTS_0",
                    &prim["attributes"]["JOINTS_0"],
                    &[5121, 5123],
                    &["VEC4"],
                ),
                (
                    "WEIGHTS_0",
                    &prim["attributes"]["WEIGHTS_0"],
                    &[5126, 5121, 5123],
                    &["VEC4"],
                ),
            ];
            for (what, index, types, shapes) in allowed {
                let Some(i) = index.as_u64() else { continue };
                let a = &v["accessors"][i as usize];
                let ct = a["componentType"].as_u64().unwrap_or(0);
                let ty = a["type"].as_str().unwrap_or("");
                if !types.contains(&ct) || !shapes.contains(&ty) {
                    return Err(format!("mesh {m} primitive {p}: {what} accessor {i} is {ty} of component type {ct}; glTF allows {} of {types:?}", shapes.join("/")));
                }
            }
        }
    }
    for (k, skin) in v["skins"].as_array().into_iter().flatten().enumerate() {
        if let Some(i) = skin["inverseBindMatrices"].as_u64() {
            let a = &v["accessors"][i as usize];
            if a["componentType"].as_u64() != Some(5126) || a["type"].as_str() != Some("MAT4") {
                return Err(format!(
                    "skin {k}: inverseBindMatrices accessor {i} must be MAT4 of floats (5126)"
                ));
            }
        }
    }
    Ok(Some(v))
}

/// Loads a glTF/GLB/VRM file's bytes.
pub fn load(
    bytes: &[u8],
    source_name: &str,
    default_name: &str,
    base_dir: Option<&Path>,
) -> Result<Avatar, Diagnostics> {
    let err = |m: String| Diagnostics::from(Diagnostic::error(None, m));
    let json = precheck(bytes).map_err(err)?;
    load_parsed(bytes, json, source_name, default_name, base_dir)
}

/// Loads the embedded default avatar's GLB, which this crate ships: written by our
/// generator, checked by its test to be exactly what the generator makes, and loaded by
/// the tests, so the checks for hostile files (and the VRM extensions, which it has
/// none of) are skipped: parsing its JSON a second time for them was a third of the
/// load.
pub(crate) fn load_embedded(bytes: &[u8], default_name: &str) -> Result<Avatar, Diagnostics> {
    load_parsed(bytes, None, "", default_name, None)
}

fn load_parsed(
    bytes: &[u8],
    json: Option<serde_json::Value>,
    source_name: &str,
    default_name: &str,
    base_dir: Option<&Path>,
) -> Result<Avatar, Diagnostics> {
    let err = |m: String| Diagnostics::from(Diagnostic::error(None, m));
    let invalid = |e: gltf::Error| err(format!("not a valid glTF file: {e}"));
    // A GLB's chunks are read in place (the gltf crate's `Gltf::from_slice` would copy the
    // binary chunk).
    let glb = if bytes.starts_with(b"glTF") {
        Some(gltf::Glb::from_slice(bytes).map_err(invalid)?)
    } else {
        None
    };
    let gltf = gltf::Gltf::from_slice(glb.as_ref().map_or(bytes, |g| &g.json)).map_err(invalid)?;
    let mut warnings = Vec::new();
    // Buffers.
    let mut buffers: Vec<Cow<[u8]>> = Vec::new();
    let mut external_bytes = 0u64;
    for b in gltf.document.buffers() {
        let data = match b.source() {
            // The one binary chunk a GLB may have, where it lies.
            gltf::buffer::Source::Bin => {
                Cow::Borrowed(glb.as_ref().and_then(|g| g.bin.as_deref()).unwrap_or(&[]))
            }
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let payload = rest.split_once(";base64,").map(|x| x.1).ok_or_else(|| {
                        err(format!("buffer {}: unsupported data URI", b.index()))
                    })?;
                    Cow::Owned(
                        base64_decode(payload)
                            .ok_or_else(|| err(format!("buffer {}: bad base64 data", b.index())))?,
                    )
                } else {
                    let path = base_dir
                        .map(|d| d.join(uri))
                        .unwrap_or_else(|| Path::new(uri).to_path_buf());
                    // Through the avatar file limit, all external buffers together.
                    let budget = crate::MAX_FILE_BYTES.saturating_sub(external_bytes);
                    let data = bounded::read(&path, budget).map_err(|e| {
                        err(format!(
                            "buffer {} (\"{uri}\"): {}: {e}",
                            b.index(),
                            path.display()
                        ))
                    })?;
                    external_bytes += data.len() as u64;
                    Cow::Owned(data)
                }
            }
        };
        if data.len() < b.length() {
            return Err(err(format!(
                "buffer {} has {} bytes, the file says {}",
                b.index(),
                data.len(),
                b.length()
            )));
        }
        buffers.push(data);
    }
    let doc = &gltf.document;
    let (vrm, faces_back, vrm_version) = vrm_bones(json.as_ref());
    // VRM 0.x models face -z; turn them to face +z like H-Anim.
    let root_fix = if faces_back {
        Mat4::from_rotation_y(std::f32::consts::PI)
    } else {
        Mat4::IDENTITY
    };

    // World transform and parent of every node in the scene.
    let n = doc.nodes().count();
    let mut world = vec![Mat4::IDENTITY; n];
    let mut parent = vec![usize::MAX; n];
    let mut in_scene = vec![false; n];
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| err("the glTF file has no scene".into()))?;
    let mut stack: Vec<(gltf::Node, Mat4, usize)> =
        scene.nodes().map(|nd| (nd, root_fix, usize::MAX)).collect();
    let mut visited = 0usize;
    while let Some((node, parent_m, p)) = stack.pop() {
        let i = node.index();
        if in_scene[i] {
            return Err(err(format!(
                "node {i} appears twice in the scene graph (a cycle or shared node)"
            )));
        }
        visited += 1;
        if visited > n {
            return Err(err("the node hierarchy has a cycle".into()));
        }
        in_scene[i] = true;
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        world[i] = parent_m * local;
        parent[i] = p;
        for c in node.children() {
            stack.push((c, world[i], i));
        }
    }

    // Joints: skin joints and humanoid bones.
    let mut is_joint = vec![false; n];
    for s in doc.skins() {
        for j in s.joints() {
            is_joint[j.index()] = true;
        }
    }
    for &k in vrm.keys() {
        if k < n {
            is_joint[k] = true;
        }
    }
    // Neither: a rigid H-Anim hierarchy, as Gebaar exports it — nodes named with H-Anim
    // joint names are the joints.
    if !is_joint.iter().any(|&j| j) {
        for nd in doc.nodes() {
            if in_scene[nd.index()] && nd.name().and_then(JointId::from_name).is_some() {
                is_joint[nd.index()] = true;
            }
        }
    }
    if !is_joint.iter().any(|&j| j) {
        return Err(err(
            "the glTF file has no skeleton: no skin joints, no VRM humanoid bones and no nodes with H-Anim joint names".into(),
        ));
    }
    // Parent-first order: depth-first from the scene roots.
    let mut order = Vec::new();
    {
        let mut st: Vec<usize> = scene.nodes().map(|nd| nd.index()).collect();
        st.reverse();
        let children: Vec<Vec<usize>> = doc
            .nodes()
            .map(|nd| nd.children().map(|c| c.index()).collect())
            .collect();
        while let Some(i) = st.pop() {
            order.push(i);
            for &c in children[i].iter().rev() {
                st.push(c);
            }
        }
    }
    let mut b = SkeletonBuilder::new();
    let mut joint_of_node = vec![usize::MAX; n];
    let mut unidentified = Vec::new();
    for &i in &order {
        if !is_joint[i] {
            continue;
        }
        let node = doc.nodes().nth(i).unwrap();
        let raw = node.name().unwrap_or("").to_string();
        let name = match vrm.get(&i) {
            Some(h) => h.to_string(),
            None => match JointId::from_name(&raw) {
                Some(id) => id.name().to_string(),
                None => {
                    let nm = if raw.is_empty() {
                        format!("node_{i}")
                    } else {
                        raw.clone()
                    };
                    unidentified.push(nm.clone());
                    nm
                }
            },
        };
        let mut p = parent[i];
        while p != usize::MAX && joint_of_node[p] == usize::MAX {
            p = parent[p];
        }
        let parent_joint = (p != usize::MAX).then(|| joint_of_node[p]);
        let centre = world[i].transform_point3(Vec3::ZERO);
        let name = if b_has(&b, &name) {
            format!("{name}_{i}")
        } else {
            name
        };
        match b.add(&name, parent_joint, centre) {
            Ok(k) => joint_of_node[i] = k,
            Err(e) => warnings.push(Diagnostic::warning(
                None,
                format!("node {i} ({raw}): {e}; not used as a joint"),
            )),
        }
    }
    let skeleton = b.build();
    if skeleton.is_empty() {
        return Err(err(
            "the glTF file has no skeleton in its scene: its joint nodes are not reachable from the scene's root nodes".into(),
        ));
    }
    if !unidentified.is_empty() {
        let shown = unidentified
            .iter()
            .take(10)
            .cloned()
            .collect::<Vec<_>>()
            .join(", ");
        let more = if unidentified.len() > 10 {
            format!(" and {} more", unidentified.len() - 10)
        } else {
            String::new()
        };
        let why = if vrm_version.is_some() {
            "are not VRM humanoid bones"
        } else {
            "have no VRM humanoid mapping and are not H-Anim names"
        };
        warnings.push(Diagnostic::warning(None, format!("{} of {} joints could not be identified as H-Anim joints (they {why}): {shown}{more}", unidentified.len(), skeleton.len())));
    }

    // Textures: each image decoded once per pair of wrap modes, on first use.
    let mut textures: Vec<crate::model::Texture> = Vec::new();
    let mut texture_of: HashMap<(usize, bool, bool), Option<u32>> = HashMap::new();
    let mut texture = |info: &gltf::texture::Info, warnings: &mut Vec<Diagnostic>| -> Option<u32> {
        let tex = info.texture();
        let sampler = tex.sampler();
        let rep = |m: gltf::texture::WrappingMode| m != gltf::texture::WrappingMode::ClampToEdge;
        let (rs, rt) = (rep(sampler.wrap_s()), rep(sampler.wrap_t()));
        let image = tex.source();
        let key = (image.index(), rs, rt);
        if let Some(&t) = texture_of.get(&key) {
            return t;
        }
        let decoded = match image.source() {
            gltf::image::Source::View { view, .. } => {
                let start = view.offset();
                let end = start.saturating_add(view.length());
                match buffers
                    .get(view.buffer().index())
                    .and_then(|b| b.get(start..end))
                {
                    Some(bytes) => {
                        crate::texture::decode(bytes, &format!("image {}", image.index()))
                    }
                    None => Err("its buffer view is outside the buffer".into()),
                }
            }
            gltf::image::Source::Uri { uri, .. } => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    match rest
                        .split_once(";base64,")
                        .and_then(|(_, p)| base64_decode(p))
                    {
                        Some(bytes) => {
                            crate::texture::decode(&bytes, &format!("image {}", image.index()))
                        }
                        None => Err("unsupported data URI".into()),
                    }
                } else {
                    match crate::texture::local_path(base_dir, uri) {
                        Some(path) => crate::texture::read(&path)
                            .map_err(|e| format!("{}: {e}", path.display())),
                        None => Err("a network URL (never fetched)".into()),
                    }
                }
            }
        };
        let r = match decoded {
            Ok(mut t) => {
                if let gltf::image::Source::Uri { uri, .. } = image.source() {
                    if !uri.starts_with("data:") {
                        t.source = uri.to_string();
                    }
                }
                t.repeat_s = rs;
                t.repeat_t = rt;
                textures.push(t);
                Some((textures.len() - 1) as u32)
            }
            Err(e) => {
                let name = match image.source() {
                    gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => {
                        format!("\"{uri}\"")
                    }
                    _ => format!("{}", image.index()),
                };
                warnings.push(Diagnostic::warning(
                    None,
                    format!("texture image {name} cannot be used ({e}); the surfaces using it are drawn without it"),
                ));
                None
            }
        };
        texture_of.insert(key, r);
        r
    };

    // Meshes.
    let mut meshes = Vec::new();
    let mut skins = Vec::new();
    for &i in &order {
        let node = doc.nodes().nth(i).unwrap();
        let Some(mesh) = node.mesh() else { continue };
        let skin = node.skin();
        let (ibms, skin_joints): (Vec<Mat4>, Vec<usize>) = match &skin {
            Some(s) => {
                let reader = s.reader(|bf| buffers.get(bf.index()).map(|v| &**v));
                let joints: Vec<usize> = s.joints().map(|j| j.index()).collect();
                let ibms: Vec<Mat4> = match reader.read_inverse_bind_matrices() {
                    Some(it) => it.map(|m| Mat4::from_cols_array_2d(&m)).collect(),
                    None => vec![Mat4::IDENTITY; joints.len()],
                };
                (ibms, joints)
            }
            None => (Vec::new(), Vec::new()),
        };
        // The joint a rigid mesh moves with: the node itself or its nearest joint ancestor.
        let mut owner = i;
        while owner != usize::MAX && joint_of_node[owner] == usize::MAX {
            owner = parent[owner];
        }
        let owner_joint = if owner == usize::MAX {
            0
        } else {
            joint_of_node[owner]
        };
        for prim in mesh.primitives() {
            use gltf::accessor::{DataType, Dimensions};
            use gltf::Semantic;
            let reader = prim.reader(|bf| buffers.get(bf.index()).map(|v| &**v));
            let vec3s = |sem: Semantic| -> Option<Vec<Vec3>> {
                let raw = packed(prim.get(&sem), &buffers, DataType::F32, Dimensions::Vec3)?;
                Some(
                    words::<3, f32, 4>(raw, f32::from_le_bytes)
                        .into_iter()
                        .map(Vec3::from)
                        .collect(),
                )
            };
            let positions: Vec<Vec3> = match vec3s(Semantic::Positions) {
                Some(p) => p,
                None => match reader.read_positions() {
                    Some(pos) => pos.map(Vec3::from).collect(),
                    None => continue,
                },
            };
            let normals: Option<Vec<Vec3>> = vec3s(Semantic::Normals)
                .or_else(|| reader.read_normals().map(|n| n.map(Vec3::from).collect()));
            let indices: Vec<u32> =
                match packed(prim.indices(), &buffers, DataType::U32, Dimensions::Scalar) {
                    Some(raw) => words::<1, u32, 4>(raw, u32::from_le_bytes)
                        .into_iter()
                        .map(|[i]| i)
                        .collect(),
                    None => match reader.read_indices() {
                        Some(ix) => ix.into_u32().collect(),
                        None => (0..positions.len() as u32).collect(),
                    },
                };
            let triangles: Vec<[u32; 3]> = match prim.mode() {
                gltf::mesh::Mode::Triangles => indices
                    .chunks_exact(3)
                    .map(|c| [c[0], c[1], c[2]])
                    .collect(),
                gltf::mesh::Mode::TriangleStrip => (2..indices.len())
                    .map(|k| {
                        if k % 2 == 0 {
                            [indices[k - 2], indices[k - 1], indices[k]]
                        } else {
                            [indices[k - 1], indices[k - 2], indices[k]]
                        }
                    })
                    .collect(),
                gltf::mesh::Mode::TriangleFan => (2..indices.len())
                    .map(|k| [indices[0], indices[k - 1], indices[k]])
                    .collect(),
                _ => {
                    warnings.push(Diagnostic::warning(
                        None,
                        format!("mesh {}: points and lines are not drawn", mesh.index()),
                    ));
                    continue;
                }
            };
            if triangles
                .iter()
                .flatten()
                .any(|&t| t as usize >= positions.len())
            {
                warnings.push(Diagnostic::warning(
                    None,
                    format!(
                        "mesh {}: an index is outside its {} vertices; the primitive is dropped",
                        mesh.index(),
                        positions.len()
                    ),
                ));
                continue;
            }
            let mat = prim.material();
            let pbr = mat.pbr_metallic_roughness();
            let c = pbr.base_color_factor();
            // Phong from metallic-roughness: shininess from roughness (the inverse of
            // Gebaar's export), the specular colour from KHR_materials_specular when the
            // file has it, else none.
            let specular = mat
                .specular()
                .map(|sp| {
                    sp.specular_color_factor()
                        .map(|v| (v * sp.specular_factor()).clamp(0.0, 1.0))
                })
                .unwrap_or([0.0; 3]);
            // Base colour texture, through its texture coordinates (glTF's v runs down
            // the image, ours up) and KHR_texture_transform.
            let mut tex = None;
            let mut uvs = None;
            if let Some(info) = pbr.base_color_texture() {
                if let Some(t) = texture(&info, &mut warnings) {
                    let tt = info.texture_transform();
                    let set = tt
                        .as_ref()
                        .and_then(|t| t.tex_coord())
                        .unwrap_or(info.tex_coord());
                    if let Some(tc) = reader.read_tex_coords(set) {
                        let v: Vec<[f32; 2]> = tc.into_f32().collect();
                        if v.len() == positions.len() {
                            let (off, rot, sc) = tt
                                .map(|t| (t.offset(), t.rotation(), t.scale()))
                                .unwrap_or(([0.0; 2], 0.0, [1.0; 2]));
                            let (sn, cs) = rot.sin_cos();
                            uvs = Some(
                                v.into_iter()
                                    .map(|[u, w]| {
                                        let (u, w) = (u * sc[0], w * sc[1]);
                                        let (u, w) = (cs * u + sn * w, -sn * u + cs * w);
                                        [u + off[0], 1.0 - (w + off[1])]
                                    })
                                    .collect(),
                            );
                            tex = Some(t);
                        } else {
                            warnings.push(Diagnostic::warning(
                                None,
                                format!(
                                    "mesh {}: {} texture coordinates for {} positions; drawn without its texture",
                                    mesh.index(),
                                    v.len(),
                                    positions.len()
                                ),
                            ));
                        }
                    }
                }
            }
            let material = Material {
                diffuse: [c[0], c[1], c[2]],
                transparency: 1.0 - c[3],
                double_sided: mat.double_sided(),
                specular,
                shininess: ((1.0 - pbr.roughness_factor()) / 0.8).clamp(0.0, 1.0),
                texture: tex,
            };
            // One normal per position, or computed ones (with a warning when the file's
            // NORMAL accessor has a different count).
            let normals = match normals {
                Some(n) if n.len() == positions.len() => n,
                Some(n) => {
                    warnings.push(Diagnostic::warning(
                        None,
                        format!(
                            "mesh {}: {} normals for {} positions; normals computed instead",
                            mesh.index(),
                            n.len(),
                            positions.len()
                        ),
                    ));
                    flat_normals(&positions, &triangles)
                }
                None => flat_normals(&positions, &triangles),
            };
            match (&skin, reader.read_joints(0), reader.read_weights(0)) {
                (Some(_), Some(js), Some(ws)) => {
                    let js: Vec<[u16; 4]> = match packed(
                        prim.get(&Semantic::Joints(0)),
                        &buffers,
                        DataType::U16,
                        Dimensions::Vec4,
                    ) {
                        Some(raw) => raw
                            .chunks_exact(8)
                            .map(|c| [0, 2, 4, 6].map(|k| u16::from_le_bytes([c[k], c[k + 1]])))
                            .collect(),
                        None => js.into_u16().collect(),
                    };
                    let ws: Vec<[f32; 4]> = match packed(
                        prim.get(&Semantic::Weights(0)),
                        &buffers,
                        DataType::F32,
                        Dimensions::Vec4,
                    ) {
                        Some(raw) => words::<4, f32, 4>(raw, f32::from_le_bytes),
                        None => ws.into_f32().collect(),
                    };
                    // Per skin joint, once: its bind transform (world × inverse bind
                    // matrix) and the skeleton joint it moves with — a skin joint that
                    // did not become a skeleton joint (outside the scene, or refused)
                    // moves with its nearest joint ancestor.
                    let bound: Vec<(Mat4, u16)> = skin_joints
                        .iter()
                        .enumerate()
                        .map(|(k, &node_i)| {
                            let bind =
                                world[node_i] * ibms.get(k).copied().unwrap_or(Mat4::IDENTITY);
                            let mut owner = node_i;
                            while owner != usize::MAX && joint_of_node[owner] == usize::MAX {
                                owner = parent[owner];
                            }
                            let joint = if owner == usize::MAX {
                                0
                            } else {
                                joint_of_node[owner]
                            };
                            (bind, joint as u16)
                        })
                        .collect();
                    let mut out_p = Vec::with_capacity(positions.len());
                    let mut out_n = Vec::with_capacity(positions.len());
                    let mut influences = Vec::with_capacity(positions.len());
                    for (v, (p, nrm)) in positions.iter().zip(&normals).enumerate() {
                        let (j, w) = (
                            js.get(v).copied().unwrap_or_default(),
                            ws.get(v).copied().unwrap_or([1.0, 0.0, 0.0, 0.0]),
                        );
                        let mut m = Mat4::ZERO;
                        let mut inf = [(0u16, 0.0f32); 4];
                        let sum: f32 = w.iter().sum();
                        for k in 0..4 {
                            let Some(&(bind, joint)) = bound.get(j[k] as usize) else {
                                continue;
                            };
                            let wk = if sum > 0.0 {
                                w[k] / sum
                            } else if k == 0 {
                                1.0
                            } else {
                                0.0
                            };
                            if wk != 0.0 {
                                m += bind * wk;
                            }
                            inf[k] = (joint, wk);
                        }
                        out_p.push(m.transform_point3(*p));
                        out_n.push(m.transform_vector3(*nrm).normalize_or_zero());
                        influences.push(inf);
                    }
                    skins.push(Skin {
                        positions: out_p,
                        normals: out_n,
                        colors: None,
                        uvs,
                        triangles,
                        material,
                        influences,
                    });
                }
                _ => {
                    let m = world[i];
                    let nm = Mat4::from_mat3(glam_mat3(m).inverse().transpose());
                    meshes.push(Mesh {
                        joint: owner_joint,
                        // Gebaar names a segment's node after the H-Anim segment.
                        segment: node
                            .name()
                            .filter(|n| hanim::tables::SEGMENTS.iter().any(|g| g.name == *n))
                            .map(str::to_string),
                        positions: positions.iter().map(|p| m.transform_point3(*p)).collect(),
                        normals: normals
                            .iter()
                            .map(|x| nm.transform_vector3(*x).normalize_or_zero())
                            .collect(),
                        colors: None,
                        uvs,
                        triangles: if m.determinant() < 0.0 {
                            triangles.iter().map(|t| [t[0], t[2], t[1]]).collect()
                        } else {
                            triangles
                        },
                        material,
                    });
                }
            }
        }
    }
    // Sites: mesh-less, non-joint nodes named with H-Anim site names (as Gebaar exports
    // them), attached to their nearest joint ancestor.
    let mut sites = Vec::new();
    for &i in &order {
        let node = doc.nodes().nth(i).unwrap();
        if joint_of_node[i] != usize::MAX || node.mesh().is_some() {
            continue;
        }
        let Some(raw) = node.name() else { continue };
        let Some(info) = hanim::tables::SITES
            .iter()
            .find(|s| s.name == raw || s.aliases.contains(&raw))
        else {
            continue;
        };
        let mut p = parent[i];
        while p != usize::MAX && joint_of_node[p] == usize::MAX {
            p = parent[p];
        }
        if p == usize::MAX {
            continue;
        }
        sites.push(crate::model::Site {
            name: info.name.to_string(),
            joint: joint_of_node[p],
            position: world[i].transform_point3(Vec3::ZERO),
        });
    }
    let _ = source_name;
    let name = json
        .as_ref()
        .and_then(vrm_name)
        .unwrap_or_else(|| default_name.to_string());
    let limits = vec![None; skeleton.len()];
    // Skins blend linearly, as glTF defines, unless the file says it was made for dual
    // quaternions (as Gebaar's export of such an avatar does).
    let dual = json.as_ref().is_some_and(|v| {
        v["skins"]
            .as_array()
            .into_iter()
            .flatten()
            .any(|k| k["extras"]["gebaar_skinning"].as_str() == Some("dual-quaternion"))
    });
    let skinning = if dual && !skins.is_empty() {
        crate::model::Skinning::DualQuaternion
    } else {
        crate::model::Skinning::Linear
    };
    Ok(Avatar {
        name,
        hanim_version: String::new(),
        format: Format::Gltf,
        skeleton,
        limits,
        meshes,
        skins,
        sites,
        viewpoints: Vec::new(),
        textures,
        rest_pose: crate::model::RestPose::Neutral,
        skinning,
        warnings,
    })
}

fn b_has(b: &SkeletonBuilder, name: &str) -> bool {
    b.contains(name)
}

/// The model's name from VRM metadata, when it has one.
fn vrm_name(v: &serde_json::Value) -> Option<String> {
    let ext = &v["extensions"];
    ext["VRMC_vrm"]["meta"]["name"]
        .as_str()
        .or_else(|| ext["VRM"]["meta"]["title"].as_str())
        .map(str::to_string)
        .filter(|s| !s.is_empty())
}

/// The bytes of an accessor whose elements (`dims` components of type `ty`) lie tightly
/// packed in one buffer view, the layout writers use; `None` for anything else (sparse,
/// strided, another type, out of the view), which the gltf crate's element-by-element
/// readers then handle.  Reading these bytes in bulk is several times faster.
fn packed<'b>(
    acc: Option<gltf::Accessor>,
    buffers: &'b [Cow<[u8]>],
    ty: gltf::accessor::DataType,
    dims: gltf::accessor::Dimensions,
) -> Option<&'b [u8]> {
    let acc = acc?;
    if acc.sparse().is_some() || acc.data_type() != ty || acc.dimensions() != dims {
        return None;
    }
    let view = acc.view()?;
    let elem = acc.size();
    if view.stride().is_some_and(|s| s != elem) {
        return None;
    }
    let len = acc.count().checked_mul(elem)?;
    if acc.offset().checked_add(len)? > view.length() {
        return None;
    }
    let start = view.offset().checked_add(acc.offset())?;
    buffers
        .get(view.buffer().index())?
        .get(start..start.checked_add(len)?)
}

/// Tightly packed little-endian numbers as `N`-tuples (copied in bulk on little-endian
/// machines).
fn words<const N: usize, T: bytemuck::Pod + Default, const B: usize>(
    bytes: &[u8],
    from_le: fn([u8; B]) -> T,
) -> Vec<[T; N]>
where
    [T; N]: bytemuck::Pod,
{
    if cfg!(target_endian = "little") {
        return bytes
            .chunks_exact(B * N)
            .map(bytemuck::pod_read_unaligned)
            .collect();
    }
    bytes
        .chunks_exact(B * N)
        .map(|c| {
            let mut out = [T::default(); N];
            for (k, o) in out.iter_mut().enumerate() {
                *o = from_le(c[B * k..B * k + B].try_into().expect("B bytes"));
            }
            out
        })
        .collect()
}

fn glam_mat3(m: Mat4) -> hanim::Mat3 {
    hanim::Mat3::from_mat4(m)
}

fn flat_normals(p: &[Vec3], t: &[[u32; 3]]) -> Vec<Vec3> {
    let mut n = vec![Vec3::ZERO; p.len()];
    for tri in t {
        let f = (p[tri[1] as usize] - p[tri[0] as usize])
            .cross(p[tri[2] as usize] - p[tri[0] as usize]);
        for &k in tri {
            n[k as usize] += f;
        }
    }
    n.into_iter().map(|x| x.normalize_or_zero()).collect()
}
