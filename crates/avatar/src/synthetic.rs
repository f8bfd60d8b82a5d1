//! Generated H-Anim avatars for benchmarks and load tests (`cargo bench -p gebaar-avatar`,
//! `cargo bench -p gebaar --bench commands`): large files whose size and shape are known,
//! so that load speed can be measured without third-party data.

use std::fmt::Write;

/// A VRML97 H-Anim 1.1 avatar of about `bytes` bytes (a little more): the canonical
/// skeleton of level of articulation `loa` (4: 146 joints) with default centres, every
/// segment a dense indexed face set (a grid wrapped round the bone, crease angle 1 rad,
/// so every face set takes the per-corner normal path).
pub fn vrml(bytes: usize, loa: u8) -> String {
    let s = hanim::Skeleton::canonical(loa);
    let per_segment = bytes / s.len();
    // Each grid vertex costs about 26 bytes of coordinates and 12 of indices.
    let n = ((per_segment as f64 / 40.0).sqrt() as usize).max(4);
    let mut out = String::with_capacity(bytes + bytes / 10);
    out.push_str("#VRML V2.0 utf8\n");
    out.push_str("PROTO Humanoid [ exposedField SFString name \"\" exposedField SFString version \"1.1\" exposedField MFNode humanoidBody [ ] exposedField MFNode joints [ ] ] { Group { children IS humanoidBody } }\n");
    out.push_str("PROTO Joint [ exposedField SFString name \"\" exposedField SFVec3f center 0 0 0 exposedField SFRotation rotation 0 0 1 0 exposedField SFVec3f translation 0 0 0 exposedField MFNode children [ ] ] { Transform { center IS center rotation IS rotation translation IS translation children IS children } }\n");
    out.push_str("PROTO Segment [ exposedField SFString name \"\" exposedField MFNode children [ ] ] { Group { children IS children } }\n");
    out.push_str("Humanoid { name \"synthetic\" version \"1.1\" humanoidBody [\n");
    fn joint(out: &mut String, s: &hanim::Skeleton, kids: &[Vec<usize>], i: usize, n: usize) {
        let c = s.centres()[i];
        let _ = writeln!(
            out,
            "DEF hanim_{0} Joint {{ name \"{0}\" center {1:.4} {2:.4} {3:.4} children [",
            s.name(i),
            c.x,
            c.y,
            c.z
        );
        let _ = writeln!(out, "Segment {{ name \"{}_seg\" children [ Shape {{ appearance Appearance {{ material Material {{ diffuseColor 0.8 0.6 0.5 }} }} geometry IndexedFaceSet {{ creaseAngle 1.0 coord Coordinate {{ point [", s.name(i));
        for a in 0..n {
            for b in 0..n {
                let (u, v) = (
                    a as f32 / n as f32,
                    b as f32 / n as f32 * std::f32::consts::TAU,
                );
                let _ = write!(
                    out,
                    "{:.4} {:.4} {:.4},",
                    c.x + 0.02 * v.cos(),
                    c.y - 0.05 * u,
                    c.z + 0.02 * v.sin()
                );
            }
            out.push('\n');
        }
        out.push_str("] } coordIndex [\n");
        for a in 0..n - 1 {
            for b in 0..n - 1 {
                let k = a * n + b;
                let _ = write!(out, "{} {} {} {} -1 ", k, k + n, k + n + 1, k + 1);
            }
            out.push('\n');
        }
        out.push_str("] } } ] }\n");
        for &k in &kids[i] {
            joint(out, s, kids, k, n);
        }
        out.push_str("] }\n");
    }
    let mut kids = vec![Vec::new(); s.len()];
    for i in 1..s.len() {
        kids[s.parent(i).unwrap()].push(i);
    }
    joint(&mut out, &s, &kids, 0, n);
    out.push_str("] }\n");
    out
}
