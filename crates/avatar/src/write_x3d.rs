//! Writes an avatar as X3D 4.0 XML with native HAnim nodes: rigid segments under their
//! joints, and skins as the humanoid's `skin` shapes over one shared `skinCoord` with each
//! joint's `skinCoordIndex`/`skinCoordWeight`.  The loader in this crate reads the result
//! back to the same skeleton, meshes, skins and sites.

use crate::model::Avatar;
use std::fmt::Write;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('\'', "&apos;")
        .replace('"', "&quot;")
}

fn floats(out: &mut String, v: impl IntoIterator<Item = f32>) {
    let mut first = true;
    for x in v {
        if !first {
            out.push(' ');
        }
        first = false;
        // `{}` prints the shortest text that reads back to the same f32.
        let _ = write!(out, "{}", if x == 0.0 { 0.0 } else { x });
    }
}

fn def_name(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The avatar as an X3D XML document.
pub fn to_x3d(a: &Avatar) -> String {
    let s = &a.skeleton;
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    out.push_str("<!DOCTYPE X3D PUBLIC \"ISO//Web3D//DTD X3D 4.0//EN\" \"https://www.web3d.org/specifications/x3d-4.0.dtd\">\n");
    out.push_str("<X3D profile='Immersive' version='4.0'>\n  <head>\n    <component name='HAnim' level='1'/>\n");
    let _ = writeln!(out, "    <meta name='title' content='{}'/>", esc(&a.name));
    out.push_str("    <meta name='generator' content='Gebaar'/>\n  </head>\n  <Scene>\n");
    for v in &a.viewpoints {
        let (axis, angle) = v.orientation.to_axis_angle();
        let _ = write!(
            out,
            "    <Viewpoint description='{}' position='",
            esc(&v.name)
        );
        floats(&mut out, v.position.to_array());
        out.push_str("' orientation='");
        floats(&mut out, [axis.x, axis.y, axis.z, angle]);
        let _ = writeln!(out, "' fieldOfView='{}'/>", v.field_of_view);
    }
    let _ = writeln!(
        out,
        "    <HAnimHumanoid DEF='hanim_humanoid' name='{}' version='2.0' loa='{}'>",
        esc(&a.name),
        a.loa()
    );
    // Children of each joint, in skeleton order.
    let mut kids: Vec<Vec<usize>> = vec![Vec::new(); s.len()];
    let mut roots = Vec::new();
    for i in 0..s.len() {
        match s.parent(i) {
            Some(p) => kids[p].push(i),
            None => roots.push(i),
        }
    }
    fn joint(
        out: &mut String,
        a: &Avatar,
        kids: &[Vec<usize>],
        i: usize,
        depth: usize,
        container: &str,
    ) {
        let s = &a.skeleton;
        let pad = "  ".repeat(depth + 3);
        let name = s.name(i);
        let _ = write!(
            out,
            "{pad}<HAnimJoint DEF='hanim_{}' name='{}' center='",
            def_name(name),
            esc(name)
        );
        floats(out, s.centres()[i].to_array());
        out.push('\'');
        // Skin weights: (coordinate, weight) over every skin, in the shared coordinates.
        let mut idx = String::new();
        let mut wts = String::new();
        let mut base = 0usize;
        for sk in &a.skins {
            for (v, inf) in sk.influences.iter().enumerate() {
                for &(j, w) in inf {
                    if j as usize == i && w > 0.0 {
                        if !idx.is_empty() {
                            idx.push(' ');
                            wts.push(' ');
                        }
                        let _ = write!(idx, "{}", base + v);
                        let _ = write!(wts, "{w}");
                    }
                }
            }
            base += sk.positions.len();
        }
        if !idx.is_empty() {
            let _ = write!(out, " skinCoordIndex='{idx}' skinCoordWeight='{wts}'");
        }
        let _ = writeln!(out, " containerField='{container}'>");
        let meshes: Vec<_> = a.meshes.iter().filter(|m| m.joint == i).collect();
        if !meshes.is_empty() {
            let seg = meshes[0]
                .segment
                .clone()
                .unwrap_or_else(|| format!("{name}_segment"));
            let _ = writeln!(
                out,
                "{pad}  <HAnimSegment DEF='hanim_{}' name='{}'>",
                def_name(&seg),
                esc(&seg)
            );
            for m in meshes {
                let mat = &m.material;
                let _ = write!(
                    out,
                    "{pad}    <Shape>\n{pad}      <Appearance><Material diffuseColor='"
                );
                floats(out, mat.diffuse);
                out.push_str("' specularColor='");
                floats(out, mat.specular);
                let _ = writeln!(
                    out,
                    "' shininess='{}' transparency='{}'/></Appearance>",
                    mat.shininess, mat.transparency
                );
                let _ = write!(
                    out,
                    "{pad}      <IndexedTriangleSet normalPerVertex='true' index='"
                );
                let mut first = true;
                for t in &m.triangles {
                    for &v in t {
                        if !first {
                            out.push(' ');
                        }
                        first = false;
                        let _ = write!(out, "{v}");
                    }
                }
                let _ = write!(out, "'>\n{pad}        <Coordinate point='");
                floats(out, m.positions.iter().flat_map(|p| p.to_array()));
                let _ = write!(out, "'/>\n{pad}        <Normal vector='");
                floats(out, m.normals.iter().flat_map(|p| p.to_array()));
                out.push_str("'/>\n");
                if let Some(c) = &m.colors {
                    let _ = write!(out, "{pad}        <Color color='");
                    floats(out, c.iter().flat_map(|c| *c));
                    out.push_str("'/>\n");
                }
                let _ = writeln!(out, "{pad}      </IndexedTriangleSet>\n{pad}    </Shape>");
            }
            let _ = writeln!(out, "{pad}  </HAnimSegment>");
        }
        for site in a.sites.iter().filter(|x| x.joint == i) {
            let _ = write!(
                out,
                "{pad}  <HAnimSite name='{}' translation='",
                esc(&site.name)
            );
            floats(out, site.position.to_array());
            out.push_str("'/>\n");
        }
        for &k in &kids[i] {
            joint(out, a, kids, k, depth + 1, "children");
        }
        let _ = writeln!(out, "{pad}</HAnimJoint>");
    }
    for &r in &roots {
        joint(&mut out, a, &kids, r, 0, "skeleton");
    }
    for i in 0..s.len() {
        let _ = writeln!(
            out,
            "      <HAnimJoint USE='hanim_{}' containerField='joints'/>",
            def_name(s.name(i))
        );
    }
    // Skins: one shape per skin over the shared coordinates and normals.
    if a.skins.iter().any(|k| !k.triangles.is_empty()) {
        out.push_str("      <Coordinate DEF='hanim_skin_coord' containerField='skinCoord' point='");
        floats(
            &mut out,
            a.skins
                .iter()
                .flat_map(|k| k.positions.iter().flat_map(|p| p.to_array())),
        );
        out.push_str(
            "'/>\n      <Normal DEF='hanim_skin_normal' containerField='skinNormal' vector='",
        );
        floats(
            &mut out,
            a.skins
                .iter()
                .flat_map(|k| k.normals.iter().flat_map(|p| p.to_array())),
        );
        out.push_str("'/>\n");
        let mut base = 0u32;
        for sk in &a.skins {
            let mat = &sk.material;
            out.push_str(
                "      <Shape containerField='skin'>\n        <Appearance><Material diffuseColor='",
            );
            floats(&mut out, mat.diffuse);
            out.push_str("' specularColor='");
            floats(&mut out, mat.specular);
            let _ = writeln!(
                out,
                "' shininess='{}' transparency='{}'/></Appearance>",
                mat.shininess, mat.transparency
            );
            let _ = write!(
                out,
                "        <IndexedTriangleSet normalPerVertex='true' solid='{}' index='",
                !mat.double_sided
            );
            let mut first = true;
            for t in &sk.triangles {
                for &v in t {
                    if !first {
                        out.push(' ');
                    }
                    first = false;
                    let _ = write!(out, "{}", v + base);
                }
            }
            out.push_str("'>\n          <Coordinate USE='hanim_skin_coord'/>\n          <Normal USE='hanim_skin_normal'/>\n        </IndexedTriangleSet>\n      </Shape>\n");
            base += sk.positions.len() as u32;
        }
    }
    out.push_str("    </HAnimHumanoid>\n  </Scene>\n</X3D>\n");
    out
}
