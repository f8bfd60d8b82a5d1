//! glTF 2.0: the avatar and its animation in one file, binary (`.glb`) or JSON with the
//! buffer embedded as a data URI (`.gltf`).
//!
//! * Every skeleton joint is a node named with its H-Anim name, placed at its offset from
//!   the parent joint (the root at its centre), with no rotation: the neutral pose.
//! * Rigid meshes hang from their joint as child nodes (one node per H-Anim segment, one
//!   primitive per material), with vertices relative to the joint centre.
//! * Skinned meshes become glTF skins over all joint nodes, with inverse bind matrices
//!   from the neutral pose; their nodes sit at the scene root, as the spec asks.  An
//!   avatar that blends dual quaternions (the default signer) says so in the skin's
//!   `extras` (`"gebaar_skinning": "dual-quaternion"`); other readers blend linearly, as
//!   glTF defines, with the same weights.
//! * The animation has one rotation channel per moved joint and a translation channel per
//!   joint that is displaced, each with its own keyframes: the sampled poses minus every
//!   key that linear interpolation of its neighbours reproduces (within 0.0005 of a unit
//!   quaternion's components, or 0.1 mm), so holds cost two keys and eased segments keep
//!   the in-betweens they need.

use crate::Keyframes;
use avatar::{Avatar, Material};
use hanim::{Quat, Vec3};
use serde_json::{json, Value};

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;

/// Rotation tolerance (quaternion components) and translation tolerance (metres) when
/// dropping keys that interpolation reproduces.
const ROT_TOLERANCE: f32 = 5e-4;
/// The skin's `extras` member that names the blending an avatar is made for, and its
/// value for dual quaternions (what `avatar`'s glTF loader reads back).
pub const SKINNING_EXTRA: &str = "gebaar_skinning";
pub const DUAL_QUATERNION: &str = "dual-quaternion";
const POS_TOLERANCE: f32 = 1e-4;
/// Most samples one pair of kept keys may span (a hold keeps a key every 256 samples).
const MAX_SPAN: usize = 256;

/// A rigid mesh group: the joint it hangs from and its H-Anim segment.
type SegmentKey = (usize, Option<String>);

#[derive(Default)]
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Builder {
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    fn accessor(&mut self, view: usize, component: u32, count: usize, kind: &str) -> usize {
        self.accessors.push(json!({
            "bufferView": view, "componentType": component, "count": count, "type": kind
        }));
        self.accessors.len() - 1
    }

    fn floats(&mut self, data: &[f32], width: usize, target: Option<u32>, bounds: bool) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes, target);
        let kind = match width {
            1 => "SCALAR",
            2 => "VEC2",
            3 => "VEC3",
            4 => "VEC4",
            _ => "MAT4",
        };
        let a = self.accessor(view, FLOAT, data.len() / width, kind);
        if bounds {
            let mut lo = vec![f32::INFINITY; width];
            let mut hi = vec![f32::NEG_INFINITY; width];
            for row in data.chunks(width) {
                for (k, v) in row.iter().enumerate() {
                    lo[k] = lo[k].min(*v);
                    hi[k] = hi[k].max(*v);
                }
            }
            self.accessors[a]["min"] = json!(lo);
            self.accessors[a]["max"] = json!(hi);
        }
        a
    }

    /// `COLOR_0` from per-vertex colours, when there is one per vertex.
    fn colors(&mut self, attrs: &mut Value, colors: Option<&[[f32; 3]]>, count: usize) {
        if let Some(c) = colors.filter(|c| c.len() == count) {
            let flat: Vec<f32> = c
                .iter()
                .flat_map(|c| c.map(|v| v.clamp(0.0, 1.0)))
                .collect();
            attrs["COLOR_0"] = json!(self.floats(&flat, 3, Some(ARRAY_BUFFER), false));
        }
    }

    /// An index accessor for triangles.
    /// TEXCOORD_0 for a textured mesh (glTF's v runs down the image: v = 1 − t).
    fn uvs(&mut self, attrs: &mut Value, uvs: Option<&[[f32; 2]]>, m: &Material, count: usize) {
        let (Some(uv), Some(_)) = (uvs, m.texture) else {
            return;
        };
        let flat: Vec<f32> = (0..count)
            .flat_map(|i| {
                let [s, t] = uv.get(i).copied().unwrap_or([0.0; 2]);
                [s, 1.0 - t]
            })
            .collect();
        attrs["TEXCOORD_0"] = json!(self.floats(&flat, 2, Some(ARRAY_BUFFER), false));
    }

    fn indices(&mut self, triangles: &[[u32; 3]]) -> usize {
        let idx: Vec<u8> = triangles
            .iter()
            .flatten()
            .flat_map(|i| i.to_le_bytes())
            .collect();
        let view = self.view(&idx, Some(ELEMENT_ARRAY_BUFFER));
        self.accessor(view, UNSIGNED_INT, triangles.len() * 3, "SCALAR")
    }

    fn vec3s(&mut self, data: &[Vec3], target: Option<u32>, bounds: bool) -> usize {
        let flat: Vec<f32> = data.iter().flat_map(|v| v.to_array()).collect();
        self.floats(&flat, 3, target, bounds)
    }
}

/// A texture as a PNG file's bytes.
fn png_bytes(t: &avatar::Texture) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut e = png::Encoder::new(&mut out, t.width, t.height);
        e.set_color(png::ColorType::Rgba);
        e.set_depth(png::BitDepth::Eight);
        let mut w = e.write_header().map_err(|e| e.to_string())?;
        w.write_image_data(&t.rgba).map_err(|e| e.to_string())?;
    }
    Ok(out)
}

fn material_json(m: &Material, texture: Option<usize>) -> Value {
    let alpha = (1.0 - m.transparency).clamp(0.0, 1.0);
    let mut v = json!({
        "pbrMetallicRoughness": {
            "baseColorFactor": [m.diffuse[0].clamp(0.0, 1.0), m.diffuse[1].clamp(0.0, 1.0), m.diffuse[2].clamp(0.0, 1.0), alpha],
            "metallicFactor": 0.0,
            // VRML shininess 0..1 (1 glossy) as roughness 1..0.2.
            "roughnessFactor": (1.0 - 0.8 * m.shininess.clamp(0.0, 1.0)),
        }
    });
    if let Some(t) = texture {
        v["pbrMetallicRoughness"]["baseColorTexture"] = json!({"index": t});
    }
    if m.double_sided {
        v["doubleSided"] = json!(true);
    }
    if m.specular.iter().any(|&c| c > 0.0) {
        v["extensions"] = json!({"KHR_materials_specular": {
            "specularColorFactor": m.specular.map(|c| c.clamp(0.0, 1.0))
        }});
    }
    if alpha < 1.0 {
        v["alphaMode"] = json!("BLEND");
    }
    v
}

fn unit_normals(n: &[Vec3], count: usize) -> Vec<Vec3> {
    (0..count)
        .map(|i| n.get(i).copied().unwrap_or(Vec3::Y).normalize_or(Vec3::Y))
        .collect()
}

/// Indices of the keys to keep so that linear interpolation between kept keys stays within
/// `tol` of every dropped key (greedy, first and last always kept).
fn keep_keys(times: &[f32], values: &[Vec<f32>], tol: f32) -> Vec<usize> {
    let n = times.len();
    if n <= 2 {
        return (0..n).collect();
    }
    let mut kept = vec![0];
    let mut anchor = 0;
    let mut i = 1;
    while i < n - 1 {
        // Can the segment anchor..=i+1 drop every key strictly between?
        let end = i + 1;
        // Bounded spans keep this linear in the number of keys on long holds.
        let ok = end - anchor <= MAX_SPAN
            && (anchor + 1..end).all(|k| {
                let f = (times[k] - times[anchor]) / (times[end] - times[anchor]);
                values[k].iter().enumerate().all(|(c, v)| {
                    let lerp = values[anchor][c] + (values[end][c] - values[anchor][c]) * f;
                    (lerp - v).abs() <= tol
                })
            });
        if !ok {
            kept.push(i);
            anchor = i;
        }
        i += 1;
    }
    kept.push(n - 1);
    kept
}

/// The glTF JSON document and its binary buffer for `avatar` playing `anim`.
fn build(avatar: &Avatar, anim: &Keyframes, embed_uri: bool) -> Result<(Value, Vec<u8>), String> {
    let s = &avatar.skeleton;
    let n = s.len();
    if n == 0 {
        return Err("the avatar has no joints".into());
    }
    if anim.frames.len() != anim.times.len() {
        return Err("keyframe times and poses differ in number".into());
    }
    let mut b = Builder::default();
    let mut nodes: Vec<Value> = (0..n)
        .map(|j| {
            let t = s.offsets()[j];
            let mut v = json!({"name": s.name(j)});
            if t != Vec3::ZERO {
                v["translation"] = json!(t.to_array());
            }
            v
        })
        .collect();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut roots = Vec::new();
    for j in 0..n {
        match s.parent(j) {
            Some(p) => children[p].push(j),
            None => roots.push(j),
        }
    }
    // Materials, shared where equal.
    let mut materials: Vec<Material> = Vec::new();
    let mut material_index = |m: &Material| -> usize {
        if let Some(k) = materials.iter().position(|x| x == m) {
            return k;
        }
        materials.push(*m);
        materials.len() - 1
    };
    let mut meshes: Vec<Value> = Vec::new();
    // Rigid meshes: grouped by (joint, segment) into one node with one primitive each.
    let mut groups: Vec<(SegmentKey, Vec<usize>)> = Vec::new();
    for (k, m) in avatar.meshes.iter().enumerate() {
        if m.triangles.is_empty() || m.positions.is_empty() || m.joint >= n {
            continue;
        }
        let key = (m.joint, m.segment.clone());
        match groups.iter_mut().find(|(g, _)| *g == key) {
            Some((_, list)) => list.push(k),
            None => groups.push((key, vec![k])),
        }
    }
    for ((joint, segment), list) in &groups {
        let centre = s.centres()[*joint];
        let mut prims = Vec::new();
        for &k in list {
            let m = &avatar.meshes[k];
            let pos: Vec<Vec3> = m.positions.iter().map(|p| *p - centre).collect();
            let mut attrs = json!({
                "POSITION": b.vec3s(&pos, Some(ARRAY_BUFFER), true),
                "NORMAL": b.vec3s(&unit_normals(&m.normals, pos.len()), Some(ARRAY_BUFFER), false),
            });
            b.colors(&mut attrs, m.colors.as_deref(), pos.len());
            b.uvs(&mut attrs, m.uvs.as_deref(), &m.material, pos.len());
            let ia = b.indices(&m.triangles);
            prims.push(json!({"attributes": attrs, "indices": ia, "material": material_index(&m.material)}));
        }
        let name = segment
            .clone()
            .unwrap_or_else(|| format!("{}_geometry", s.name(*joint)));
        meshes.push(json!({"name": name, "primitives": prims}));
        nodes.push(json!({"name": name, "mesh": meshes.len() - 1}));
        children[*joint].push(nodes.len() - 1);
    }
    // Sites: empty nodes under their joint, named with their H-Anim site name.
    for site in &avatar.sites {
        if site.joint >= n || !site.position.is_finite() {
            continue;
        }
        let t = site.position - s.centres()[site.joint];
        nodes.push(json!({"name": site.name, "translation": t.to_array()}));
        children[site.joint].push(nodes.len() - 1);
    }
    // Skins: one glTF skin over every joint, shared by all skinned meshes.
    // A skin's joints need one common root: several skeleton roots get an empty parent.
    let skeleton_root = if roots.len() > 1 {
        nodes.push(json!({"name": "humanoid", "children": roots}));
        nodes.len() - 1
    } else {
        roots[0]
    };
    let mut scene_nodes = vec![skeleton_root];
    let mut skins = Vec::new();
    if avatar.skins.iter().any(|k| !k.triangles.is_empty()) {
        let ibm: Vec<f32> = s
            .centres()
            .iter()
            .flat_map(|c| hanim::Mat4::from_translation(-*c).to_cols_array())
            .collect();
        let ibm = b.floats(&ibm, 16, None, false);
        let mut skin = json!({"name": "skin", "joints": (0..n).collect::<Vec<_>>(), "skeleton": skeleton_root, "inverseBindMatrices": ibm});
        if avatar.skinning == avatar::Skinning::DualQuaternion {
            // glTF blends linearly; this tells Gebaar (and any reader that looks) that the
            // avatar is meant to blend dual quaternions, so a round trip draws the same.
            skin["extras"] = json!({ SKINNING_EXTRA: DUAL_QUATERNION });
        }
        skins.push(skin);
        for (k, skin) in avatar.skins.iter().enumerate() {
            if skin.triangles.is_empty() || skin.positions.is_empty() {
                continue;
            }
            let count = skin.positions.len();
            let mut joints: Vec<u8> = Vec::with_capacity(count * 8);
            let mut weights: Vec<f32> = Vec::with_capacity(count * 4);
            for v in 0..count {
                // Merge repeated joints, drop zero weights, renormalise; unused slots are
                // joint 0 with weight 0.
                let mut w: Vec<(u16, f32)> = Vec::new();
                for &(j, x) in skin.influences.get(v).into_iter().flatten() {
                    if !(x.is_finite() && x > 0.0) || j as usize >= n {
                        continue;
                    }
                    match w.iter_mut().find(|(k, _)| *k == j) {
                        Some(e) => e.1 += x,
                        None => w.push((j, x)),
                    }
                }
                if w.is_empty() {
                    w.push((roots[0] as u16, 1.0));
                }
                let sum: f32 = w.iter().map(|e| e.1).sum();
                for slot in 0..4 {
                    let (j, x) = w
                        .get(slot)
                        .copied()
                        .map(|(j, x)| (j, x / sum))
                        .unwrap_or((0, 0.0));
                    joints.extend_from_slice(&j.to_le_bytes());
                    weights.push(x);
                }
            }
            let pos = b.vec3s(&skin.positions, Some(ARRAY_BUFFER), true);
            let nor = b.vec3s(
                &unit_normals(&skin.normals, count),
                Some(ARRAY_BUFFER),
                false,
            );
            let jv = b.view(&joints, Some(ARRAY_BUFFER));
            let ja = b.accessor(jv, UNSIGNED_SHORT, count, "VEC4");
            let wa = b.floats(&weights, 4, Some(ARRAY_BUFFER), false);
            let mut attrs =
                json!({"POSITION": pos, "NORMAL": nor, "JOINTS_0": ja, "WEIGHTS_0": wa});
            b.colors(&mut attrs, skin.colors.as_deref(), count);
            b.uvs(&mut attrs, skin.uvs.as_deref(), &skin.material, count);
            let ia = b.indices(&skin.triangles);
            meshes.push(json!({"name": format!("skin_{k}"), "primitives": [{"attributes": attrs, "indices": ia, "material": material_index(&skin.material)}]}));
            nodes.push(json!({"name": format!("skin_{k}"), "mesh": meshes.len() - 1, "skin": 0}));
            scene_nodes.push(nodes.len() - 1);
        }
    }
    for (j, c) in children.iter().enumerate() {
        if !c.is_empty() {
            nodes[j]["children"] = json!(c);
        }
    }
    // Animation.
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    if anim.times.len() >= 2 {
        for &j in &anim.joints {
            if j >= n {
                continue;
            }
            // Rotations on one hemisphere, so interpolation takes the short way.
            let mut prev = Quat::IDENTITY;
            let rots: Vec<Vec<f32>> = anim
                .frames
                .iter()
                .map(|p| {
                    let mut q = p.rotations[j].normalize();
                    if q.dot(prev) < 0.0 {
                        q = -q;
                    }
                    prev = q;
                    q.to_array().to_vec()
                })
                .collect();
            let moved_t = anim.frames.iter().any(|p| p.translations[j] != Vec3::ZERO);
            let moved_r = rots.iter().any(|q| (q[3] - 1.0).abs() > 1e-7);
            let mut add = |path: &str, values: Vec<Vec<f32>>, tol: f32, b: &mut Builder| {
                let keep = keep_keys(&anim.times, &values, tol);
                let times: Vec<f32> = keep.iter().map(|&k| anim.times[k]).collect();
                let flat: Vec<f32> = keep
                    .iter()
                    .flat_map(|&k| values[k].iter().copied())
                    .collect();
                let input = b.floats(&times, 1, None, true);
                let output = b.floats(&flat, values[0].len(), None, false);
                samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));
                channels.push(
                    json!({"sampler": samplers.len() - 1, "target": {"node": j, "path": path}}),
                );
            };
            if moved_r {
                add("rotation", rots, ROT_TOLERANCE, &mut b);
            }
            if moved_t {
                let base = s.offsets()[j];
                let values = anim
                    .frames
                    .iter()
                    .map(|p| (base + p.translations[j]).to_array().to_vec())
                    .collect();
                add("translation", values, POS_TOLERANCE, &mut b);
            }
        }
    }
    // Textures: each avatar texture used by a material, as an embedded PNG.
    let mut gl_textures: Vec<Value> = Vec::new();
    let mut images: Vec<Value> = Vec::new();
    let mut tex_samplers: Vec<Value> = Vec::new();
    let mut tex_of: Vec<(u32, usize)> = Vec::new();
    for m in &materials {
        let Some(ti) = m.texture else { continue };
        if tex_of.iter().any(|(i, _)| *i == ti) {
            continue;
        }
        let Some(t) = avatar.textures.get(ti as usize) else {
            continue;
        };
        let view = b.view(&png_bytes(t)?, None);
        images.push(json!({"bufferView": view, "mimeType": "image/png"}));
        let wrap = |r: bool| if r { 10497 } else { 33071 };
        let sampler = json!({"magFilter": 9729, "minFilter": 9729, "wrapS": wrap(t.repeat_s), "wrapT": wrap(t.repeat_t)});
        let si = match tex_samplers.iter().position(|x| *x == sampler) {
            Some(k) => k,
            None => {
                tex_samplers.push(sampler);
                tex_samplers.len() - 1
            }
        };
        gl_textures.push(json!({"source": images.len() - 1, "sampler": si}));
        tex_of.push((ti, gl_textures.len() - 1));
    }
    while b.bin.len() % 4 != 0 {
        b.bin.push(0);
    }
    let mut buffer = json!({"byteLength": b.bin.len()});
    if embed_uri {
        buffer["uri"] = json!(format!(
            "data:application/octet-stream;base64,{}",
            base64(&b.bin)
        ));
    }
    let mut doc = json!({
        "asset": {"version": "2.0", "generator": concat!("Gebaar ", env!("CARGO_PKG_VERSION"))},
        "scene": 0,
        "scenes": [{"name": avatar.name, "nodes": scene_nodes}],
        "nodes": nodes,
    });
    let mut put = |key: &str, v: Vec<Value>| {
        if !v.is_empty() {
            doc[key] = Value::Array(v);
        }
    };
    put("meshes", meshes);
    put(
        "materials",
        materials
            .iter()
            .map(|m| {
                let t = m
                    .texture
                    .and_then(|ti| tex_of.iter().find(|(i, _)| *i == ti).map(|x| x.1));
                material_json(m, t)
            })
            .collect(),
    );
    put("textures", gl_textures);
    put("images", images);
    put("samplers", tex_samplers);
    put("skins", skins);
    if materials
        .iter()
        .any(|m| m.specular.iter().any(|&c| c > 0.0))
    {
        doc["extensionsUsed"] = json!(["KHR_materials_specular"]);
    }
    if !channels.is_empty() {
        doc["animations"] =
            json!([{"name": anim.name, "samplers": samplers, "channels": channels}]);
    }
    if !b.bin.is_empty() {
        doc["buffers"] = json!([buffer]);
        doc["bufferViews"] = Value::Array(b.views);
        doc["accessors"] = Value::Array(b.accessors);
    }
    Ok((doc, b.bin))
}

fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let v = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(v >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The document's JSON with `asset` as its first member, where readers that sniff the
/// start of a file look for it.
fn asset_first(mut doc: Value, pretty: bool) -> Result<Vec<u8>, String> {
    let asset = doc
        .as_object_mut()
        .and_then(|o| o.remove("asset"))
        .unwrap_or(Value::Null);
    let to = |v: &Value| {
        if pretty {
            serde_json::to_vec_pretty(v)
        } else {
            serde_json::to_vec(v)
        }
    };
    let rest = to(&doc).map_err(|e| e.to_string())?;
    let mut out = b"{\"asset\":".to_vec();
    out.extend(to(&asset).map_err(|e| e.to_string())?);
    // `rest` is `{...}` with at least the scene: join it after a comma.
    out.push(b',');
    out.extend_from_slice(&rest[1..]);
    Ok(out)
}

/// A binary glTF (`.glb`) of `avatar` playing `anim`.
pub fn to_glb(avatar: &Avatar, anim: &Keyframes) -> Result<Vec<u8>, String> {
    let (doc, bin) = build(avatar, anim, false)?;
    let mut json = asset_first(doc, false)?;
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let total = u32::try_from(total)
        .map_err(|_| "the file would exceed the 4 GiB GLB limit".to_string())?;
    let mut out = Vec::with_capacity(total as usize);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total.to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
    }
    Ok(out)
}

/// A JSON glTF (`.gltf`) of `avatar` playing `anim`, its buffer embedded as a data URI.
pub fn to_gltf(avatar: &Avatar, anim: &Keyframes) -> Result<Vec<u8>, String> {
    let (doc, _) = build(avatar, anim, true)?;
    asset_first(doc, true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
    }

    #[test]
    fn keys_drop_only_what_interpolation_reproduces() {
        let times: Vec<f32> = (0..7).map(|i| i as f32).collect();
        // Constant, then a ramp, then a kink.
        let values: Vec<Vec<f32>> = [0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 0.0]
            .iter()
            .map(|v| vec![*v])
            .collect();
        assert_eq!(keep_keys(&times, &values, 1e-6), vec![0, 2, 5, 6]);
    }

    #[test]
    fn long_holds_stay_cheap() {
        let n = 20_000;
        let times: Vec<f32> = (0..n).map(|i| i as f32 / 30.0).collect();
        let values = vec![vec![0.0, 0.0, 0.0, 1.0]; n];
        let kept = keep_keys(&times, &values, 1e-6);
        assert_eq!(kept.len(), (n - 1).div_ceil(MAX_SPAN) + 1);
    }
}
