//! Geometry shared by the loaders: polygon triangulation, crease-angle normals, primitive
//! shapes, transforms.  Everything produces [`MeshData`] in the node's local coordinates.

use hanim::{Affine3A, Vec3};
use std::collections::HashMap;

/// Triangles with per-vertex attributes, in some local frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub colors: Option<Vec<[f32; 3]>>,
    /// Texture coordinates per vertex, when the geometry has them.
    pub uvs: Option<Vec<[f32; 2]>>,
    pub triangles: Vec<[u32; 3]>,
    /// For each output vertex, the index of the input coordinate it came from (used to map
    /// H-Anim skin weights, which are given per coordinate).
    pub source_index: Vec<u32>,
}

impl MeshData {
    /// This mesh transformed by `m` (normals by its inverse transpose; triangles flipped
    /// when `m` mirrors).
    pub fn transformed(&self, m: &Affine3A) -> MeshData {
        let normal_m = m.matrix3.inverse().transpose();
        let mirror = m.matrix3.determinant() < 0.0;
        MeshData {
            positions: self
                .positions
                .iter()
                .map(|p| m.transform_point3(*p))
                .collect(),
            normals: self
                .normals
                .iter()
                .map(|n| Vec3::from(normal_m * hanim::Vec3A::from(*n)).normalize_or_zero())
                .collect(),
            colors: self.colors.clone(),
            uvs: self.uvs.clone(),
            triangles: if mirror {
                self.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect()
            } else {
                self.triangles.clone()
            },
            source_index: self.source_index.clone(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }
}

/// Inputs of an indexed face set (VRML97 IndexedFaceSet, X3D IndexedFaceSet and the
/// indexed triangle sets, which are given as faces of three).
#[derive(Clone, Debug, Default)]
pub struct FaceSet<'a> {
    pub coords: &'a [Vec3],
    /// Faces separated by -1 (a final -1 may be missing).
    pub coord_index: &'a [i32],
    pub ccw: bool,
    pub crease_angle: f32,
    pub normals: Option<&'a [Vec3]>,
    pub normal_index: &'a [i32],
    pub normal_per_vertex: bool,
    pub colors: Option<&'a [[f32; 3]]>,
    pub color_index: &'a [i32],
    pub color_per_vertex: bool,
    /// Texture coordinates (always per vertex), by `tex_coord_index` per corner or, when
    /// that is empty, by coordinate.
    pub tex_coords: Option<&'a [[f32; 2]]>,
    pub tex_coord_index: &'a [i32],
}

/// Problems found while building a face set (reported as warnings by the caller).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FaceSetIssues {
    pub out_of_range: usize,
    pub degenerate: usize,
    pub non_finite: usize,
}

/// Largest polygon triangulated by ear clipping; larger ones are fanned.
const MAX_EAR_CLIP: usize = 4096;

/// A fast hasher for small integer keys (FxHash's multiply-rotate).
#[derive(Default, Clone, Copy)]
struct Fx(u64);

impl std::hash::Hasher for Fx {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut b = [0u8; 8];
            b[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(b));
        }
    }
    fn write_u32(&mut self, v: u32) {
        self.write_u64(v as u64);
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

type FxBuild = std::hash::BuildHasherDefault<Fx>;

/// A face corner's vertex: coordinate, normal, colour and texture coordinates, as bits.
type CornerKey = (u32, [u32; 3], [u32; 3], [u32; 2]);

/// Builds triangles, normals and colours from an indexed face set.
///
/// Vertices are shared where the file shares them: per coordinate when normals are smooth
/// (crease angle ≥ π) or given per coordinate, per face corner when faces are flat
/// (crease angle 0, the default), and by (coordinate, normal, colour) otherwise.
pub fn face_set(fs: &FaceSet<'_>) -> (MeshData, FaceSetIssues) {
    let mut issues = FaceSetIssues::default();
    let n_coords = fs.coords.len();
    // Faces as ranges of a flat index list; face numbers count every face in the file
    // (for per-face normals and colours); `first` is the position of its first corner in
    // coord_index (for per-corner normal and colour indices).
    let mut corners: Vec<u32> = Vec::with_capacity(fs.coord_index.len());
    let mut faces: Vec<(u32, u32, u32, u32)> = Vec::new(); // (start, len, face number, first)
    let (mut out_of_range, mut non_finite) = (false, false);
    let mut start = 0usize;
    let mut first = 0usize;
    let mut face_no = 0u32;
    // (Checked once for the whole list, not at every corner, when every one is finite.)
    let all_finite = fs.coords.iter().all(|c| c.is_finite());
    let end_face = |corners: &mut Vec<u32>,
                    faces: &mut Vec<(u32, u32, u32, u32)>,
                    issues: &mut FaceSetIssues,
                    start: usize,
                    first: usize,
                    face_no: u32,
                    oor: bool,
                    nf: bool| {
        let len = corners.len() - start;
        if oor {
            issues.out_of_range += 1;
        } else if nf {
            issues.non_finite += 1;
        } else if len >= 3 {
            faces.push((start as u32, len as u32, face_no, first as u32));
            return;
        } else if len > 0 {
            issues.degenerate += 1;
        }
        corners.truncate(start);
    };
    for (k, &i) in fs.coord_index.iter().enumerate() {
        if i < 0 {
            end_face(
                &mut corners,
                &mut faces,
                &mut issues,
                start,
                first,
                face_no,
                out_of_range,
                non_finite,
            );
            out_of_range = false;
            non_finite = false;
            start = corners.len();
            first = k + 1;
            face_no += 1;
            continue;
        }
        let iu = i as usize;
        if iu >= n_coords {
            out_of_range = true;
        } else if !all_finite && !fs.coords[iu].is_finite() {
            non_finite = true;
        } else {
            corners.push(iu as u32);
        }
    }
    if corners.len() > start || out_of_range || non_finite {
        end_face(
            &mut corners,
            &mut faces,
            &mut issues,
            start,
            first,
            face_no,
            out_of_range,
            non_finite,
        );
    }

    // Face normals (Newell; counter-clockwise unless ccw is false) and triangles as corner
    // positions within the flat list.
    let mut face_normals: Vec<Vec3> = Vec::with_capacity(faces.len());
    let mut tris: Vec<([u32; 3], u32)> = Vec::with_capacity(corners.len()); // (corner positions, face)
    let mut pts: Vec<Vec3> = Vec::new();
    for (fi, &(s0, len, _, _)) in faces.iter().enumerate() {
        let idx = &corners[s0 as usize..(s0 + len) as usize];
        let push = |t: [usize; 3], tris: &mut Vec<([u32; 3], u32)>| {
            let t = if fs.ccw { t } else { [t[0], t[2], t[1]] };
            tris.push((
                [s0 + t[0] as u32, s0 + t[1] as u32, s0 + t[2] as u32],
                fi as u32,
            ));
        };
        if let &[a, b, c, d] = idx {
            // A quad (nearly every face of a big mesh), without the corner list: the same
            // sums as `newell`'s, in its order.
            let q = [a, b, c, d].map(|i| fs.coords[i as usize]);
            let n = newell_quad(&q);
            let nn = if fs.ccw { n } else { -n };
            face_normals.push(nn.try_normalize().unwrap_or(Vec3::Y));
            if n.length_squared() == 0.0 {
                issues.degenerate += 1;
                push([0, 1, 2], &mut tris);
                push([0, 2, 3], &mut tris);
                continue;
            }
            // Split along the diagonal that keeps both halves facing the normal.
            let ok = |a: usize, b: usize, c: usize| (q[b] - q[a]).cross(q[c] - q[a]).dot(n) > 0.0;
            if ok(0, 1, 2) && ok(0, 2, 3) {
                push([0, 1, 2], &mut tris);
                push([0, 2, 3], &mut tris);
            } else {
                push([1, 2, 3], &mut tris);
                push([1, 3, 0], &mut tris);
            }
            continue;
        }
        if let &[a, b, c] = idx {
            // A triangle, the same way.
            let n = newell_tri(&[a, b, c].map(|i| fs.coords[i as usize]));
            let nn = if fs.ccw { n } else { -n };
            face_normals.push(nn.try_normalize().unwrap_or(Vec3::Y));
            if n.length_squared() == 0.0 {
                issues.degenerate += 1;
            }
            push([0, 1, 2], &mut tris);
            continue;
        }
        pts.clear();
        pts.extend(idx.iter().map(|&i| fs.coords[i as usize]));
        let n = newell(&pts);
        let nn = if fs.ccw { n } else { -n };
        face_normals.push(nn.try_normalize().unwrap_or(Vec3::Y));
        if n.length_squared() == 0.0 {
            // Zero-area faces kept as fans so counts match the file.
            issues.degenerate += 1;
            for i in 1..len as usize - 1 {
                push([0, i, i + 1], &mut tris);
            }
        } else {
            for t in triangulate(&pts, n) {
                push(t, &mut tris);
            }
        }
    }

    let given_normals = fs.normals.is_some();
    let smooth = !given_normals && fs.crease_angle >= std::f32::consts::PI - 1e-3;
    let flat = !given_normals && fs.crease_angle <= 0.0;
    // Which entry of a per-vertex or per-face attribute list (colours, normals) a corner
    // uses: VRML97 §6.23's four cases of `…PerVertex` and `…Index`.
    let attr_index = |per_vertex: bool, index: &[i32], fi: usize, c: u32| -> Option<usize> {
        let (s0, _, fno, first) = faces[fi];
        let i = if per_vertex {
            if index.is_empty() {
                return Some(corners[c as usize] as usize);
            }
            *index.get(first as usize + (c - s0) as usize)?
        } else {
            if index.is_empty() {
                return Some(fno as usize);
            }
            *index.get(fno as usize)?
        };
        usize::try_from(i).ok()
    };
    let colour_of = |fi: usize, c: u32| -> Option<[f32; 3]> {
        let cl = fs.colors?;
        attr_index(fs.color_per_vertex, fs.color_index, fi, c)
            .and_then(|i| cl.get(i))
            .copied()
    };
    let normal_given = |fi: usize, c: u32| -> Vec3 {
        let list = fs.normals.unwrap_or(&[]);
        let i = attr_index(fs.normal_per_vertex, fs.normal_index, fi, c);
        let n = i
            .and_then(|i| list.get(i))
            .copied()
            .filter(|n| n.is_finite())
            .unwrap_or(face_normals[fi]);
        (if fs.ccw { n } else { -n }).normalize_or_zero()
    };
    // Colours that depend only on the coordinate keep per-coordinate sharing possible.
    let colour_per_coord =
        fs.colors.is_none() || (fs.color_per_vertex && fs.color_index.is_empty());
    let normal_per_coord =
        smooth || (given_normals && fs.normal_per_vertex && fs.normal_index.is_empty());
    // Texture coordinates by coordinate keep per-coordinate sharing possible too.
    let tex_per_coord = fs.tex_coords.is_none() || fs.tex_coord_index.is_empty();
    let mut uvs: Vec<[f32; 2]> = Vec::new();
    let tex_of = |fi: usize, c: u32| -> [f32; 2] {
        let Some(tc) = fs.tex_coords else {
            return [0.0; 2];
        };
        let i = if fs.tex_coord_index.is_empty() {
            Some(corners[c as usize] as usize)
        } else {
            let (s0, _, _, first) = faces[fi];
            fs.tex_coord_index
                .get(first as usize + (c - s0) as usize)
                .and_then(|&i| usize::try_from(i).ok())
        };
        i.and_then(|i| tc.get(i)).copied().unwrap_or([0.0; 2])
    };

    let mut out = MeshData::default();
    // At least a vertex per coordinate, one triangle per triangle: reserved, not grown by
    // copying.
    out.positions.reserve(n_coords);
    out.normals.reserve(n_coords);
    out.source_index.reserve(n_coords);
    out.triangles.reserve(tris.len());
    let mut colors: Vec<[f32; 3]> = Vec::new();
    if normal_per_coord && colour_per_coord && tex_per_coord {
        // One output vertex per used coordinate.
        let mut map = vec![u32::MAX; n_coords];
        let mut sums = if smooth {
            vec![Vec3::ZERO; n_coords]
        } else {
            Vec::new()
        };
        if smooth {
            for (fi, &(s0, len, _, _)) in faces.iter().enumerate() {
                for &c in &corners[s0 as usize..(s0 + len) as usize] {
                    sums[c as usize] += face_normals[fi];
                }
            }
        }
        for &(t, fi) in &tris {
            let mut tri = [0u32; 3];
            for (k, &c) in t.iter().enumerate() {
                let coord = corners[c as usize];
                if map[coord as usize] == u32::MAX {
                    map[coord as usize] = out.positions.len() as u32;
                    out.positions.push(fs.coords[coord as usize]);
                    out.normals.push(if smooth {
                        sums[coord as usize]
                            .try_normalize()
                            .unwrap_or(face_normals[fi as usize])
                    } else {
                        normal_given(fi as usize, c)
                    });
                    out.source_index.push(coord);
                    if fs.colors.is_some() {
                        colors.push(colour_of(fi as usize, c).unwrap_or([0.8; 3]));
                    }
                    if fs.tex_coords.is_some() {
                        uvs.push(tex_of(fi as usize, c));
                    }
                }
                tri[k] = map[coord as usize];
            }
            out.triangles.push(tri);
        }
    } else if flat && fs.colors.is_none() && tex_per_coord {
        // Flat faces: the vertices of one face are shared within it only.
        let mut last_face = u32::MAX;
        let mut local: Vec<(u32, u32)> = Vec::new();
        for &(t, fi) in &tris {
            if fi != last_face {
                local.clear();
                last_face = fi;
            }
            let mut tri = [0u32; 3];
            for (k, &c) in t.iter().enumerate() {
                let coord = corners[c as usize];
                let v = match local.iter().find(|(cc, _)| *cc == coord) {
                    Some(&(_, v)) => v,
                    None => {
                        let v = out.positions.len() as u32;
                        out.positions.push(fs.coords[coord as usize]);
                        out.normals.push(face_normals[fi as usize]);
                        out.source_index.push(coord);
                        if fs.tex_coords.is_some() {
                            uvs.push(tex_of(fi as usize, c));
                        }
                        local.push((coord, v));
                        v
                    }
                };
                tri[k] = v;
            }
            out.triangles.push(tri);
        }
    } else if !given_normals
        && !flat
        && fs.colors.is_none()
        && tex_per_coord
        && one_vertex_each(
            fs,
            &corners,
            &faces,
            &face_normals,
            &tris,
            crease_half_cos(fs.crease_angle),
            &mut out,
            &mut uvs,
        )
    {
        // A creased surface without a seam: every coordinate made one vertex.
    } else if !given_normals && !flat && fs.colors.is_none() && tex_per_coord {
        // Crease angle between 0 and π, no colours: per coordinate, faces whose averaged
        // normals come out equal share a vertex.  Compressed rows of the faces around each
        // coordinate, with the vertex each (coordinate, face) pair uses.
        let cos_crease = fs.crease_angle.cos();
        let cos_half = crease_half_cos(fs.crease_angle);
        let mut row = vec![0u32; n_coords + 1];
        for &c in &corners {
            row[c as usize + 1] += 1;
        }
        for i in 0..n_coords {
            row[i + 1] += row[i];
        }
        // The faces around each coordinate, and each corner's place among them.
        let mut adj = vec![0u32; corners.len()];
        let mut slot_of = vec![0u32; corners.len()];
        let mut fill = row[..n_coords].to_vec();
        for (fi, &(s0, len, _, _)) in faces.iter().enumerate() {
            let (s0, s1) = (s0 as usize, (s0 + len) as usize);
            for (&c, slot) in corners[s0..s1].iter().zip(&mut slot_of[s0..s1]) {
                let f = &mut fill[c as usize];
                adj[*f as usize] = fi as u32;
                *slot = *f;
                *f += 1;
            }
        }
        let mut vert = vec![u32::MAX; corners.len()];
        for coord in 0..n_coords {
            let (r0, r1) = (row[coord] as usize, row[coord + 1] as usize);
            if let Some(n) = one_normal(&adj[r0..r1], &face_normals, cos_crease - 1e-6, cos_half) {
                // Every face here is within the crease angle of every other: one vertex
                // (what the general loop below finds, with fewer products).
                out.positions.push(fs.coords[coord]);
                out.normals.push(n);
                out.source_index.push(coord as u32);
                if let Some(tc) = fs.tex_coords {
                    uvs.push(tc.get(coord).copied().unwrap_or([0.0; 2]));
                }
                vert[r0..r1].fill((out.positions.len() - 1) as u32);
                continue;
            }
            let first_vertex = out.positions.len();
            for slot in r0..r1 {
                let fnorm = face_normals[adj[slot] as usize];
                let mut sum = Vec3::ZERO;
                for &other in &adj[r0..r1] {
                    let on = face_normals[other as usize];
                    if on.dot(fnorm) >= cos_crease - 1e-6 {
                        sum += on;
                    }
                }
                let n = sum.try_normalize().unwrap_or(fnorm);
                let existing = (first_vertex..out.positions.len()).find(|&v| out.normals[v] == n);
                vert[slot] = match existing {
                    Some(v) => v as u32,
                    None => {
                        out.positions.push(fs.coords[coord]);
                        out.normals.push(n);
                        out.source_index.push(coord as u32);
                        if let Some(tc) = fs.tex_coords {
                            uvs.push(tc.get(coord).copied().unwrap_or([0.0; 2]));
                        }
                        (out.positions.len() - 1) as u32
                    }
                };
            }
        }
        // A corner's vertex is its (coordinate, face) pair's.
        let v = |c: u32| vert[slot_of[c as usize] as usize];
        out.triangles
            .extend(tris.iter().map(|&(t, _)| [v(t[0]), v(t[1]), v(t[2])]));
    } else {
        // General case: crease angles, indexed normals or colours.
        let cos_crease = fs.crease_angle.clamp(0.0, std::f32::consts::PI).cos();
        // Faces around each coordinate, as compressed rows.
        let (mut row, mut adj) = (Vec::new(), Vec::new());
        if !given_normals && !flat {
            row = vec![0u32; n_coords + 1];
            for &c in &corners {
                row[c as usize + 1] += 1;
            }
            for i in 0..n_coords {
                row[i + 1] += row[i];
            }
            adj = vec![0u32; corners.len()];
            let mut fill = row.clone();
            for (fi, &(s0, len, _, _)) in faces.iter().enumerate() {
                for &c in &corners[s0 as usize..(s0 + len) as usize] {
                    adj[fill[c as usize] as usize] = fi as u32;
                    fill[c as usize] += 1;
                }
            }
        }
        let mut dedupe: HashMap<CornerKey, u32, FxBuild> = HashMap::default();
        for &(t, fi) in &tris {
            let fi = fi as usize;
            let mut tri = [0u32; 3];
            for (k, &c) in t.iter().enumerate() {
                let coord = corners[c as usize];
                let n = if given_normals {
                    normal_given(fi, c)
                } else if flat {
                    face_normals[fi]
                } else {
                    let fnorm = face_normals[fi];
                    let mut sum = Vec3::ZERO;
                    for &other in
                        &adj[row[coord as usize] as usize..row[coord as usize + 1] as usize]
                    {
                        let on = face_normals[other as usize];
                        if on.dot(fnorm) >= cos_crease - 1e-6 {
                            sum += on;
                        }
                    }
                    sum.try_normalize().unwrap_or(fnorm)
                };
                let color = colour_of(fi, c);
                let uv = tex_of(fi, c);
                let key = (
                    coord,
                    n.to_array().map(f32::to_bits),
                    color.unwrap_or([0.0; 3]).map(f32::to_bits),
                    uv.map(f32::to_bits),
                );
                let v = *dedupe.entry(key).or_insert_with(|| {
                    out.positions.push(fs.coords[coord as usize]);
                    out.normals.push(n);
                    out.source_index.push(coord);
                    if fs.colors.is_some() {
                        colors.push(color.unwrap_or([0.8, 0.8, 0.8]));
                    }
                    if fs.tex_coords.is_some() {
                        uvs.push(uv);
                    }
                    (out.positions.len() - 1) as u32
                });
                tri[k] = v;
            }
            out.triangles.push(tri);
        }
    }
    if fs.colors.is_some() {
        out.colors = Some(colors);
    }
    if fs.tex_coords.is_some() {
        out.uvs = Some(uvs);
    }
    (out, issues)
}

/// The cosine of half the crease angle, a little less than half (for rounding): faces
/// within it of their normals' mean are pairwise within the crease angle.
fn crease_half_cos(crease_angle: f32) -> f32 {
    ((1.0 + crease_angle.cos()) * 0.5).max(0.0).sqrt() + 1e-5
}

/// The creased face set's vertices when every used coordinate keeps one vertex (its faces
/// all within half the crease angle of their normals' mean, the test [`one_normal`] makes
/// first): one vertex per used coordinate, in coordinate order, with the normals `one_normal`
/// gives, the sums made in the same order (faces in order, corners in order).  Found with
/// two passes over the corners, without the faces around each coordinate (a smooth
/// surface's common case); `false`, with `out` and `uvs` untouched, when some coordinate
/// needs the full test (its faces spread wider, or their normals cancel).
#[allow(clippy::too_many_arguments)]
fn one_vertex_each(
    fs: &FaceSet<'_>,
    corners: &[u32],
    faces: &[(u32, u32, u32, u32)],
    face_normals: &[Vec3],
    tris: &[([u32; 3], u32)],
    min_dot_half: f32,
    out: &mut MeshData,
    uvs: &mut Vec<[f32; 2]>,
) -> bool {
    if min_dot_half >= 1.0 {
        return false;
    }
    let n_coords = fs.coords.len();
    let face_corners =
        |&(s0, len, _, _): &(u32, u32, u32, u32)| &corners[s0 as usize..(s0 + len) as usize];
    // Each coordinate's faces' normals summed, then normalised in place.
    let mut mean = vec![Vec3::ZERO; n_coords];
    let mut used = vec![false; n_coords];
    for (face, &fnorm) in faces.iter().zip(face_normals) {
        for &c in face_corners(face) {
            mean[c as usize] += fnorm;
            used[c as usize] = true;
        }
    }
    for (m, &u) in mean.iter_mut().zip(&used) {
        if u {
            match m.try_normalize() {
                Some(n) => *m = n,
                None => return false,
            }
        }
    }
    for (face, &fnorm) in faces.iter().zip(face_normals) {
        for &c in face_corners(face) {
            if fnorm.dot(mean[c as usize]) < min_dot_half {
                return false;
            }
        }
    }
    let mut vertex = vec![u32::MAX; n_coords];
    out.positions.reserve(n_coords);
    for coord in (0..n_coords).filter(|&c| used[c]) {
        vertex[coord] = out.positions.len() as u32;
        out.positions.push(fs.coords[coord]);
        out.normals.push(mean[coord]);
        out.source_index.push(coord as u32);
        if let Some(tc) = fs.tex_coords {
            uvs.push(tc.get(coord).copied().unwrap_or([0.0; 2]));
        }
    }
    let v = |c: u32| vertex[corners[c as usize] as usize];
    out.triangles
        .extend(tris.iter().map(|&(t, _)| [v(t[0]), v(t[1]), v(t[2])]));
    true
}

/// When the faces `around` a coordinate are all pairwise within the crease (`min_dot`), the
/// normal every one of them gets there: their normals' sum, normalised, summed in the
/// same order as the general crease loop sums it (so the result is the same to the bit).
/// `None` when some pair is not, when there are no faces, or when the sum is zero.
///
/// Faces all within half the crease angle of their normals' mean (`min_dot_half`, the
/// cosine of a little less than half) are pairwise within it (angles between directions
/// obey the triangle inequality): a smooth surface's vertices are decided with one product
/// a face instead of one a pair; the others are checked pair by pair.
fn one_normal(
    around: &[u32],
    face_normals: &[Vec3],
    min_dot: f32,
    min_dot_half: f32,
) -> Option<Vec3> {
    let mut sum = Vec3::ZERO;
    for &f in around {
        sum += face_normals[f as usize];
    }
    let n = sum.try_normalize()?;
    if min_dot_half < 1.0
        && around
            .iter()
            .all(|&f| face_normals[f as usize].dot(n) >= min_dot_half)
    {
        return Some(n);
    }
    for (k, &a) in around.iter().enumerate() {
        let na = face_normals[a as usize];
        for &b in &around[k..] {
            if face_normals[b as usize].dot(na) < min_dot {
                return None;
            }
        }
    }
    Some(n)
}

/// Default texture coordinates of a face set without any (VRML97 §6.24, X3D §13.3.6):
/// s along the longest side of the box around it, t along the second longest, scaled by
/// the longest so that the texture keeps its aspect.
pub fn box_texture_coordinates(positions: &[Vec3]) -> Vec<[f32; 2]> {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for p in positions {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let size = (hi - lo).max(Vec3::ZERO);
    let mut axes = [0usize, 1, 2];
    axes.sort_by(|&a, &b| size[b].total_cmp(&size[a]).then(a.cmp(&b)));
    let (s_axis, t_axis) = (axes[0], axes[1]);
    let len = size[s_axis].max(1e-12);
    positions
        .iter()
        .map(|p| {
            [
                (p[s_axis] - lo[s_axis]) / len,
                (p[t_axis] - lo[t_axis]) / len,
            ]
        })
        .collect()
}

/// Newell's polygon normal (length = twice the area); robust for concave polygons.
fn newell(pts: &[Vec3]) -> Vec3 {
    let mut n = Vec3::ZERO;
    if pts.is_empty() {
        return n;
    }
    // Each edge (a, b) in order, the last one closing the polygon.
    let next = pts.iter().skip(1).chain(std::iter::once(&pts[0]));
    for (&a, &b) in pts.iter().zip(next) {
        newell_edge(&mut n, a, b);
    }
    n
}

/// One edge's terms of [`newell`]'s sums.
#[inline(always)]
fn newell_edge(n: &mut Vec3, a: Vec3, b: Vec3) {
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
}

/// [`newell`] of a quad, the same sums in the same order.
#[inline]
fn newell_quad(q: &[Vec3; 4]) -> Vec3 {
    let mut n = Vec3::ZERO;
    for (a, b) in [(q[0], q[1]), (q[1], q[2]), (q[2], q[3]), (q[3], q[0])] {
        newell_edge(&mut n, a, b);
    }
    n
}

/// [`newell`] of a triangle, the same sums in the same order.
#[inline]
fn newell_tri(q: &[Vec3; 3]) -> Vec3 {
    let mut n = Vec3::ZERO;
    for (a, b) in [(q[0], q[1]), (q[1], q[2]), (q[2], q[0])] {
        newell_edge(&mut n, a, b);
    }
    n
}

/// Triangulates a planar polygon (convex or concave) whose counter-clockwise normal is
/// `normal`; returns corner triples.  Ear clipping, with a fan for huge polygons.
pub fn triangulate(pts: &[Vec3], normal: Vec3) -> Vec<[usize; 3]> {
    let n = pts.len();
    if n < 3 {
        return Vec::new();
    }
    if n == 3 {
        return vec![[0, 1, 2]];
    }
    if n > MAX_EAR_CLIP {
        return (1..n - 1).map(|i| [0, i, i + 1]).collect();
    }
    // Project onto the plane most perpendicular to the normal.
    let a = normal.abs();
    let (u, v) = if a.x >= a.y && a.x >= a.z {
        (1, 2)
    } else if a.y >= a.z {
        (2, 0)
    } else {
        (0, 1)
    };
    let sign = if normal[3 - u - v] >= 0.0 { 1.0 } else { -1.0 };
    let p2: Vec<(f32, f32)> = pts.iter().map(|p| (p[u], p[v] * sign)).collect();
    let cross = |o: (f32, f32), a: (f32, f32), b: (f32, f32)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut idx: Vec<usize> = (0..n).collect();
    let mut out = Vec::with_capacity(n - 2);
    let mut guard = 0;
    while idx.len() > 3 && guard < n * n {
        guard += 1;
        let m = idx.len();
        let mut clipped = false;
        for i in 0..m {
            let (ia, ib, ic) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
            let (a, b, c) = (p2[ia], p2[ib], p2[ic]);
            if cross(a, b, c) <= 0.0 {
                continue; // reflex or degenerate corner
            }
            let inside = idx.iter().any(|&j| {
                if j == ia || j == ib || j == ic {
                    return false;
                }
                let p = p2[j];
                cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0
            });
            if !inside {
                out.push([ia, ib, ic]);
                idx.remove(i);
                clipped = true;
                break;
            }
        }
        if !clipped {
            // Self-intersecting or degenerate: fan the rest.
            for i in 1..idx.len() - 1 {
                out.push([idx[0], idx[i], idx[i + 1]]);
            }
            return out;
        }
    }
    if idx.len() == 3 {
        out.push([idx[0], idx[1], idx[2]]);
    }
    out
}

/// An axis-aligned box centred at the origin.
pub fn cuboid(size: Vec3) -> MeshData {
    let h = size * 0.5;
    let mut m = MeshData::default();
    let faces: [(Vec3, Vec3); 6] = [
        (Vec3::X, Vec3::Y),
        (Vec3::NEG_X, Vec3::Y),
        (Vec3::Y, Vec3::Z),
        (Vec3::NEG_Y, Vec3::Z),
        (Vec3::Z, Vec3::Y),
        (Vec3::NEG_Z, Vec3::Y),
    ];
    for (n, up) in faces {
        // right × up = n, so the corners below run counter-clockwise seen from outside.
        let right = up.cross(n);
        let base = m.positions.len() as u32;
        let c = n * h;
        let (r, u) = (right * h, up * h);
        for (sr, su) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            m.positions.push(c + r * sr + u * su);
            m.normals.push(n);
        }
        // right × up = n for every face above, so this order is counter-clockwise.
        m.triangles.push([base, base + 1, base + 2]);
        m.triangles.push([base, base + 2, base + 3]);
    }
    m.source_index = (0..m.positions.len() as u32).collect();
    m
}

/// A UV sphere of `radius` (smooth normals).
pub fn sphere(radius: f32, rings: usize, segments: usize) -> MeshData {
    ellipsoid(Vec3::splat(radius), rings, segments)
}

/// An ellipsoid with semi-axes `r`, smooth normals.
pub fn ellipsoid(r: Vec3, rings: usize, segments: usize) -> MeshData {
    let mut m = MeshData::default();
    let (rings, segments) = (rings.max(2), segments.max(3));
    for i in 0..=rings {
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..=segments {
            let phi = std::f32::consts::TAU * j as f32 / segments as f32;
            let d = Vec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            );
            m.positions.push(d * r);
            m.normals.push((d / r).normalize_or_zero());
        }
    }
    let w = segments as u32 + 1;
    for i in 0..rings as u32 {
        for j in 0..segments as u32 {
            let (a, b, c, d) = (
                i * w + j,
                i * w + j + 1,
                (i + 1) * w + j,
                (i + 1) * w + j + 1,
            );
            if i != 0 {
                m.triangles.push([a, c, b]);
            }
            if i + 1 != rings as u32 {
                m.triangles.push([b, c, d]);
            }
        }
    }
    m.source_index = (0..m.positions.len() as u32).collect();
    m
}

/// A cylinder (or cone when `top_radius` is 0) along y, centred at the origin.
pub fn frustum(
    bottom_radius: f32,
    top_radius: f32,
    height: f32,
    segments: usize,
    bottom: bool,
    top: bool,
    side: bool,
) -> MeshData {
    let mut m = MeshData::default();
    let segments = segments.max(3);
    let h = height * 0.5;
    let slope = (bottom_radius - top_radius) / height.max(1e-9);
    if side {
        let base = m.positions.len() as u32;
        for j in 0..=segments {
            let phi = std::f32::consts::TAU * j as f32 / segments as f32;
            let (s, c) = phi.sin_cos();
            let n = Vec3::new(s, slope, c).normalize();
            m.positions
                .push(Vec3::new(s * bottom_radius, -h, c * bottom_radius));
            m.normals.push(n);
            m.positions
                .push(Vec3::new(s * top_radius, h, c * top_radius));
            m.normals.push(n);
        }
        for j in 0..segments as u32 {
            let (a, b, c, d) = (
                base + 2 * j,
                base + 2 * j + 1,
                base + 2 * j + 2,
                base + 2 * j + 3,
            );
            m.triangles.push([a, c, b]);
            m.triangles.push([b, c, d]);
        }
    }
    for (on, y, r, n) in [
        (bottom, -h, bottom_radius, Vec3::NEG_Y),
        (top, h, top_radius, Vec3::Y),
    ] {
        if !on || r <= 0.0 {
            continue;
        }
        let centre = m.positions.len() as u32;
        m.positions.push(Vec3::new(0.0, y, 0.0));
        m.normals.push(n);
        for j in 0..=segments {
            let phi = std::f32::consts::TAU * j as f32 / segments as f32;
            let (s, c) = phi.sin_cos();
            m.positions.push(Vec3::new(s * r, y, c * r));
            m.normals.push(n);
        }
        for j in 0..segments as u32 {
            let (a, b) = (centre + 1 + j, centre + 2 + j);
            if n.y > 0.0 {
                m.triangles.push([centre, a, b]);
            } else {
                m.triangles.push([centre, b, a]);
            }
        }
    }
    m.source_index = (0..m.positions.len() as u32).collect();
    m
}

/// A capsule from `a` to `b` of `radius` (hemispherical ends, smooth normals).
pub fn capsule(a: Vec3, b: Vec3, radius: f32, segments: usize, rings: usize) -> MeshData {
    tapered_capsule(a, b, radius, radius, segments, rings)
}

/// A capsule whose radius goes from `ra` at `a` to `rb` at `b`.
pub fn tapered_capsule(
    a: Vec3,
    b: Vec3,
    ra: f32,
    rb: f32,
    segments: usize,
    rings: usize,
) -> MeshData {
    let axis = b - a;
    let len = axis.length();
    let dir = if len > 1e-9 { axis / len } else { Vec3::Y };
    let rot = hanim::Quat::from_rotation_arc(Vec3::Y, dir);
    let (segments, rings) = (segments.max(4), rings.max(2));
    let mut m = MeshData::default();
    // Rows: bottom hemisphere (around a), then top hemisphere (around b).
    let mut rows: Vec<(f32, f32, f32)> = Vec::new(); // (y offset from its centre, ring radius, normal y), centre a or b
    for i in 0..=rings {
        let t =
            -std::f32::consts::FRAC_PI_2 + std::f32::consts::FRAC_PI_2 * i as f32 / rings as f32;
        rows.push((t.sin(), t.cos(), 0.0));
    }
    let bottom_rows = rows.len();
    for i in 0..=rings {
        let t = std::f32::consts::FRAC_PI_2 * i as f32 / rings as f32;
        rows.push((t.sin(), t.cos(), 1.0));
    }
    for &(sy, cr, top) in &rows {
        let (centre, r) = if top > 0.5 { (len, rb) } else { (0.0, ra) };
        for j in 0..=segments {
            let phi = std::f32::consts::TAU * j as f32 / segments as f32;
            let (s, c) = phi.sin_cos();
            let n = Vec3::new(s * cr, sy, c * cr);
            let p = Vec3::new(0.0, centre, 0.0) + n * r;
            m.positions.push(a + rot * p);
            m.normals.push((rot * n).normalize());
        }
    }
    let w = segments as u32 + 1;
    let total_rows = rows.len() as u32;
    // Consecutive rows make quads; the step from the bottom hemisphere's equator to the top
    // one's is the cylindrical part.
    let _ = bottom_rows;
    // The first and last rows are the poles (all their vertices coincide): one triangle per
    // quad there.
    for i in 0..total_rows - 1 {
        for j in 0..segments as u32 {
            let (p, q, r, s) = (
                i * w + j,
                i * w + j + 1,
                (i + 1) * w + j,
                (i + 1) * w + j + 1,
            );
            if i != 0 {
                m.triangles.push([p, q, r]);
            }
            if i + 2 != total_rows {
                m.triangles.push([q, s, r]);
            }
        }
    }
    m.source_index = (0..m.positions.len() as u32).collect();
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_normal_decides_as_the_pairwise_test() {
        // Normals scattered by small and large amounts about a direction, crease angles
        // from tight to wide: the shortcut must decide as comparing every pair does.
        let mut seed = 7u32;
        let mut rnd = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1u32 << 24) as f32 - 0.5
        };
        let mut decided = [0usize; 2];
        for case in 0..4000 {
            let spread = [0.05f32, 0.3, 0.8, 1.5][case % 4];
            let crease = [0.2f32, 0.6, 1.0, 2.0, 3.0][case % 5];
            let k = 1 + case % 9;
            let normals: Vec<Vec3> = (0..k)
                .map(|_| (Vec3::Z + Vec3::new(rnd(), rnd(), rnd()) * spread).normalize())
                .collect();
            let around: Vec<u32> = (0..k as u32).collect();
            let cos_crease = crease.cos();
            let min_dot = cos_crease - 1e-6;
            let cos_half = ((1.0 + cos_crease) * 0.5).max(0.0).sqrt() + 1e-5;
            let pairwise = around.iter().enumerate().all(|(i, &a)| {
                around[i..]
                    .iter()
                    .all(|&b| normals[b as usize].dot(normals[a as usize]) >= min_dot)
            });
            let sum: Vec3 = normals.iter().copied().sum();
            let want = if pairwise { sum.try_normalize() } else { None };
            let got = one_normal(&around, &normals, min_dot, cos_half);
            assert_eq!(got, want, "case {case}: {normals:?}, crease {crease}");
            decided[usize::from(got.is_some())] += 1;
        }
        // Both outcomes were tried.
        assert!(decided[0] > 100 && decided[1] > 100, "{decided:?}");
    }

    fn area_normal(m: &MeshData, t: [u32; 3]) -> Vec3 {
        let p = |i: u32| m.positions[i as usize];
        (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]))
    }

    #[test]
    fn concave_polygon_is_triangulated_inside() {
        // An L shape (6 corners) in the xy plane, counter-clockwise seen from +z.
        let pts = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(1.0, 2.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
        ];
        let t = triangulate(&pts, Vec3::Z);
        assert_eq!(t.len(), 4);
        let area: f32 = t
            .iter()
            .map(|t| (pts[t[1]] - pts[t[0]]).cross(pts[t[2]] - pts[t[0]]).z * 0.5)
            .sum();
        assert!((area - 3.0).abs() < 1e-5, "area {area}");
        assert!(t
            .iter()
            .all(|t| (pts[t[1]] - pts[t[0]]).cross(pts[t[2]] - pts[t[0]]).z > 0.0));
    }

    /// Two quads meeting at a right angle along the edge from 1 to 2 (faces `0 1 2 3` and
    /// `1 4 5 2`).
    const TWO_QUADS: [Vec3; 6] = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(1.0, 0.0, -1.0),
        Vec3::new(1.0, 1.0, -1.0),
    ];

    /// Texture coordinates given per coordinate stay with their vertices on a creased
    /// surface, where some coordinates keep one vertex and others are split.
    #[test]
    fn texture_coordinates_follow_their_coordinates_across_a_crease() {
        // Two quads meeting at a right angle (the shared edge split at 0.5 rad), the
        // corners away from it kept whole.
        let coords = TWO_QUADS;
        let uv: Vec<[f32; 2]> = (0..coords.len())
            .map(|i| [i as f32, 10.0 + i as f32])
            .collect();
        let idx = [0, 1, 2, 3, -1, 1, 4, 5, 2, -1];
        let fs = FaceSet {
            coords: &coords,
            coord_index: &idx,
            ccw: true,
            crease_angle: 0.5,
            tex_coords: Some(&uv),
            ..Default::default()
        };
        let (m, _) = face_set(&fs);
        let uvs = m.uvs.as_ref().expect("texture coordinates");
        assert_eq!(uvs.len(), m.positions.len());
        for (v, &c) in m.source_index.iter().enumerate() {
            assert_eq!(uvs[v], uv[c as usize], "vertex {v} of coordinate {c}");
        }
    }

    /// A smooth creased surface (a grid bent round a cylinder, no seam): one vertex per
    /// coordinate, in order, whose normal is its faces' normals summed in face order and
    /// normalised (what the per-coordinate test of the full crease walk gives), and its
    /// texture coordinates; bent past the crease angle, its coordinates split again.
    #[test]
    fn a_smooth_creased_surface_keeps_one_vertex_per_coordinate() {
        let n: usize = 5;
        let grid = |bend: f32| -> Vec<Vec3> {
            (0..n * n)
                .map(|k| {
                    let (a, b) = ((k / n) as f32, (k % n) as f32);
                    let t = b * bend;
                    Vec3::new(t.sin(), a * 0.3, t.cos())
                })
                .collect()
        };
        let mut idx = Vec::new();
        for a in 0..n - 1 {
            for b in 0..n - 1 {
                let k = (a * n + b) as i32;
                idx.extend([k, k + n as i32, k + n as i32 + 1, k + 1, -1]);
            }
        }
        let coords = grid(0.2);
        let uv: Vec<[f32; 2]> = (0..coords.len()).map(|i| [i as f32, 0.5]).collect();
        let fs = FaceSet {
            coords: &coords,
            coord_index: &idx,
            ccw: true,
            crease_angle: 1.0,
            tex_coords: Some(&uv),
            ..Default::default()
        };
        let (m, _) = face_set(&fs);
        assert_eq!(m.positions, coords);
        assert_eq!(m.source_index, (0..coords.len() as u32).collect::<Vec<_>>());
        assert_eq!(m.uvs.as_deref(), Some(uv.as_slice()));
        // Each coordinate's faces' normals (Newell, normalised) summed in face order.
        let mut sums = vec![Vec3::ZERO; coords.len()];
        for f in idx.split(|&i| i < 0).filter(|f| !f.is_empty()) {
            let pts: Vec<Vec3> = f.iter().map(|&i| coords[i as usize]).collect();
            let fnorm = newell(&pts).normalize();
            for &i in f {
                sums[i as usize] += fnorm;
            }
        }
        for (v, s) in m.normals.iter().zip(&sums) {
            assert_eq!(v.to_array(), s.normalize().to_array());
        }
        // Bent 1.2 rad a face: neighbouring faces past the crease angle, the coordinates
        // between them split.
        let sharp = grid(1.2);
        let (m, _) = face_set(&FaceSet {
            coords: &sharp,
            ..fs
        });
        assert!(m.positions.len() > sharp.len(), "{}", m.positions.len());
        assert_eq!(m.uvs.as_ref().map(Vec::len), Some(m.positions.len()));
    }

    #[test]
    fn face_set_with_crease_angle_and_bad_indices() {
        // Two quads meeting at a right angle, plus a face with a bad index.
        let coords = TWO_QUADS;
        let idx = [0, 1, 2, 3, -1, 1, 4, 5, 2, -1, 0, 9, 1, -1];
        let fs = FaceSet {
            coords: &coords,
            coord_index: &idx,
            ccw: true,
            crease_angle: 0.5,
            ..Default::default()
        };
        let (m, issues) = face_set(&fs);
        assert_eq!(issues.out_of_range, 1);
        assert_eq!(m.triangles.len(), 4);
        // Sharp edge (90° > 0.5 rad): the shared corners are split, 8 vertices.
        assert_eq!(m.positions.len(), 8);
        for t in &m.triangles {
            let n = area_normal(&m, *t).normalize();
            assert!((n - m.normals[t[0] as usize]).length() < 1e-5);
        }
        // With a crease angle of 2 rad the shared edge is smooth: 6 vertices.
        let fs = FaceSet {
            crease_angle: 2.0,
            ..fs
        };
        let (m, _) = face_set(&fs);
        assert_eq!(m.positions.len(), 6);
        // clockwise faces flip.
        let fs = FaceSet {
            ccw: false,
            crease_angle: 0.0,
            ..fs
        };
        let (m, _) = face_set(&fs);
        let n = area_normal(&m, m.triangles[0]);
        assert!(n.z < 0.0 && m.normals[m.triangles[0][0] as usize].z < 0.0);
    }

    #[test]
    fn colours_per_face_and_per_corner() {
        let coords = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)];
        let idx = [0, 1, 2, -1, 1, 3, 2, -1];
        let red_green = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        // Per face, by face order.
        let fs = FaceSet {
            coords: &coords,
            coord_index: &idx,
            ccw: true,
            colors: Some(&red_green),
            color_per_vertex: false,
            ..Default::default()
        };
        let (m, _) = face_set(&fs);
        let c = m.colors.as_ref().unwrap();
        assert_eq!(c[m.triangles[0][0] as usize], [1.0, 0.0, 0.0]);
        assert_eq!(c[m.triangles[1][0] as usize], [0.0, 1.0, 0.0]);
        // Per face through colorIndex.
        let ci = [1, 0];
        let fs = FaceSet {
            color_index: &ci,
            ..fs
        };
        let (m, _) = face_set(&fs);
        assert_eq!(
            m.colors.as_ref().unwrap()[m.triangles[0][0] as usize],
            [0.0, 1.0, 0.0]
        );
        // Per corner through colorIndex (with -1 separators): corner 2 of face 1 is red.
        let ci = [0, 0, 0, -1, 1, 0, 1, -1];
        let fs = FaceSet {
            color_index: &ci,
            color_per_vertex: true,
            ..fs
        };
        let (m, _) = face_set(&fs);
        let c = m.colors.as_ref().unwrap();
        let t = m.triangles[1];
        assert_eq!(
            [c[t[0] as usize], c[t[1] as usize], c[t[2] as usize]],
            [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        );
    }

    #[test]
    fn primitives_face_outward() {
        let cap = capsule(
            Vec3::new(0.1, -0.5, 0.0),
            Vec3::new(-0.1, 0.5, 0.2),
            0.3,
            12,
            6,
        );
        let cap = MeshData {
            positions: cap
                .positions
                .iter()
                .map(|p| *p - Vec3::new(0.0, 0.0, 0.1))
                .collect(),
            ..cap
        };
        for m in [
            cuboid(Vec3::new(1.0, 2.0, 3.0)),
            sphere(1.0, 8, 12),
            frustum(1.0, 0.5, 2.0, 12, true, true, true),
            frustum(1.0, 0.0, 2.0, 12, true, false, true),
            cap,
        ]
        .into_iter()
        .enumerate()
        {
            let (idx, m) = m;
            assert!(!m.triangles.is_empty());
            for t in &m.triangles {
                let n = area_normal(&m, *t);
                let c = (m.positions[t[0] as usize]
                    + m.positions[t[1] as usize]
                    + m.positions[t[2] as usize])
                    / 3.0;
                if n.length() > 1e-9 {
                    assert!(n.dot(c) > 0.0, "inward triangle in primitive {idx}");
                }
            }
        }
    }

    #[test]
    fn mirroring_transform_keeps_faces_outward() {
        let m = cuboid(Vec3::ONE).transformed(&Affine3A::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
        for t in &m.triangles {
            let n = area_normal(&m, *t);
            let c = m.positions[t[0] as usize]
                + m.positions[t[1] as usize]
                + m.positions[t[2] as usize];
            assert!(n.dot(c) > 0.0);
        }
    }
}
