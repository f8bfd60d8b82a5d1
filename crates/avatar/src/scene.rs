//! The scene interpreter shared by the VRML97, X3D classic and X3D XML loaders.
//!
//! A syntax driver reports nodes as they are read — `start`, its `field`s (raw text), its
//! child nodes, `end` — and `USE`s.  The interpreter builds bottom-up: every node produces a
//! [`Fragment`] in its own coordinates, and a parent transforms and merges its children's
//! fragments when it ends, so field order does not matter (VRML allows `rotation` after
//! `children`) and a `USE` simply clones the fragment its `DEF` produced.  No document tree
//! is kept.

use crate::geometry::{self, FaceSet, MeshData};
use crate::model::{Avatar, FileLimit, Format, Material, Mesh, Site, Skin, Texture, Viewpoint};
use crate::prefetch::{self, Prefetch};
use crate::values::{self, ValueError};
use diag::{Diagnostic, Diagnostics, Span};
use hanim::{Affine3A, JointId, Quat, SkeletonBuilder, Vec3};
use std::collections::{HashMap, HashSet};
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::Arc;

/// Resource limits for loading.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Most nodes (after PROTO expansion and USE) in one avatar.
    pub max_nodes: usize,
    /// Most triangles in one avatar.
    pub max_triangles: usize,
    /// Most values in one field.
    pub max_field_values: usize,
    /// Deepest node nesting.
    pub max_depth: usize,
    /// Most joints.
    pub max_joints: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_nodes: 200_000,
            max_triangles: 20_000_000,
            max_field_values: 100_000_000,
            max_depth: 512,
            max_joints: 4096,
        }
    }
}

#[derive(Clone, Debug)]
struct MeshFrag {
    /// Shared, so that DEF copies and USEs cost nothing until a transform changes them.
    data: Rc<MeshData>,
    material: Material,
    segment: Option<String>,
    /// Index into the fragment's joints; `None`: belongs to the enclosing joint.
    joint: Option<usize>,
}

#[derive(Clone, Debug)]
struct JointFrag {
    name: String,
    centre: Vec3,
    /// The file's pose of this joint: the joints' own transforms (rotation, translation,
    /// scale) from here up, in the fragment's coordinates.  Everything rigidly attached to
    /// the joint is at `pose` times where it is with every joint transform at identity (the
    /// skin's bind pose), so a skinned humanoid is un-posed with its inverse.
    pose: Affine3A,
    /// The node's DEF name, if any.
    def: Option<String>,
    /// True when the file gave no `name` and the DEF name is used.
    unnamed: bool,
    parent: Option<usize>,
    limit: Option<FileLimit>,
    skin_index: Vec<i32>,
    skin_weight: Vec<f32>,
    span: Span,
}

#[derive(Clone, Debug)]
struct SiteFrag {
    name: String,
    position: Vec3,
    joint: Option<usize>,
}

/// What a humanoid node produced.
#[derive(Clone, Debug)]
struct HumanoidFrag {
    name: String,
    version: String,
    body: Box<Fragment>,
    skin: Vec<(MeshData, Material)>,
    span: Span,
}

/// The result of a node, in its own coordinates.
#[derive(Clone, Debug, Default)]
pub(crate) struct Fragment {
    meshes: Vec<MeshFrag>,
    joints: Vec<JointFrag>,
    sites: Vec<SiteFrag>,
    viewpoints: Vec<Viewpoint>,
    humanoids: Vec<HumanoidFrag>,
    /// Shape parts (when the node is a geometry, appearance, material or coordinate node).
    geometry: Option<Rc<MeshData>>,
    /// Whether the geometry is `solid` (back faces may be culled); VRML/X3D default TRUE.
    solid: bool,
    material: Option<Material>,
    coords: Option<Rc<Vec<Vec3>>>,
    normals: Option<Rc<Vec<Vec3>>>,
    colors: Option<Rc<Vec<[f32; 3]>>>,
    /// A texture node's image (index into the scene's textures; `None` inside when the
    /// image could not be read), an Appearance's texture transform, texture coordinates.
    texture: Option<Option<u32>>,
    tex_transform: Option<TexTransform>,
    tex_coords: Option<Rc<Vec<[f32; 2]>>>,
    /// Joint names referenced by USE in a humanoid's `joints` list.
    referenced_joints: Vec<String>,
    /// Node count, for the expansion limit.
    nodes: usize,
}

impl Fragment {
    fn transform(&mut self, m: &Affine3A) {
        if *m == Affine3A::IDENTITY {
            return;
        }
        for mesh in &mut self.meshes {
            mesh.data = Rc::new(mesh.data.transformed(m));
        }
        let inv = m.inverse();
        for j in &mut self.joints {
            j.centre = m.transform_point3(j.centre);
            j.pose = *m * j.pose * inv;
        }
        for s in &mut self.sites {
            s.position = m.transform_point3(s.position);
        }
        for v in &mut self.viewpoints {
            v.position = m.transform_point3(v.position);
            let (_, r, _) = m.to_scale_rotation_translation();
            v.orientation = (r * v.orientation).normalize();
        }
        for h in &mut self.humanoids {
            h.body.transform(m);
            for (s, _) in &mut h.skin {
                *s = s.transformed(m);
            }
        }
    }

    /// Appends `other`, renumbering its joints.
    fn merge(&mut self, other: Fragment) {
        let off = self.joints.len();
        self.meshes.extend(other.meshes.into_iter().map(|mut m| {
            m.joint = m.joint.map(|j| j + off);
            m
        }));
        self.joints.extend(other.joints.into_iter().map(|mut j| {
            j.parent = j.parent.map(|p| p + off);
            j
        }));
        self.sites.extend(other.sites.into_iter().map(|mut s| {
            s.joint = s.joint.map(|j| j + off);
            s
        }));
        self.viewpoints.extend(other.viewpoints);
        self.humanoids.extend(other.humanoids);
        self.referenced_joints.extend(other.referenced_joints);
        self.nodes += other.nodes;
    }

    fn triangles(&self) -> usize {
        self.meshes
            .iter()
            .map(|m| m.data.triangles.len())
            .sum::<usize>()
            + self
                .humanoids
                .iter()
                .map(|h| {
                    h.body.triangles()
                        + h.skin.iter().map(|(s, _)| s.triangles.len()).sum::<usize>()
                })
                .sum::<usize>()
    }
}

/// A field's raw text: a slice of a shared source text (no copy), or an owned string
/// (decoded XML attribute values).
#[derive(Clone, Debug)]
pub(crate) enum FieldText {
    Shared(Arc<String>, usize, usize),
    Owned(String),
}

impl std::ops::Deref for FieldText {
    type Target = str;
    fn deref(&self) -> &str {
        match self {
            FieldText::Shared(t, a, b) => &t[*a..*b],
            FieldText::Owned(s) => s,
        }
    }
}

/// How the interpreter understands a node type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Group,
    Transform,
    Switch,
    Lod,
    Humanoid,
    Joint,
    Segment,
    Site,
    Shape,
    Appearance,
    Material,
    FaceSet,
    TriangleSet,
    IndexedTriangleSet,
    Box,
    Sphere,
    Cylinder,
    Cone,
    Coordinate,
    Normal,
    Color,
    Viewpoint,
    /// ImageTexture, PixelTexture.
    Texture,
    TextureTransform,
    TextureCoordinate,
    /// Parsed and deliberately ignored (sensors, interpolators, scripts, lights, ...).
    Ignored,
    Unknown,
}

fn kind_of(name: &str) -> Kind {
    match name {
        "Group" | "StaticGroup" | "Anchor" | "Billboard" | "Collision" | "CADAssembly"
        | "CADLayer" | "CADPart" => Kind::Group,
        "Transform" => Kind::Transform,
        "Switch" => Kind::Switch,
        "LOD" => Kind::Lod,
        "Humanoid" | "HAnimHumanoid" => Kind::Humanoid,
        "Joint" | "HAnimJoint" => Kind::Joint,
        "Segment" | "HAnimSegment" => Kind::Segment,
        "Site" | "HAnimSite" => Kind::Site,
        "Shape" => Kind::Shape,
        "Appearance" => Kind::Appearance,
        "Material" | "TwoSidedMaterial" | "PhysicalMaterial" | "UnlitMaterial" => Kind::Material,
        "IndexedFaceSet" => Kind::FaceSet,
        "TriangleSet" => Kind::TriangleSet,
        "IndexedTriangleSet" => Kind::IndexedTriangleSet,
        "Box" => Kind::Box,
        "Sphere" => Kind::Sphere,
        "Cylinder" => Kind::Cylinder,
        "Cone" => Kind::Cone,
        "Coordinate" | "CoordinateDouble" => Kind::Coordinate,
        "Normal" => Kind::Normal,
        "Color" | "ColorRGBA" => Kind::Color,
        "Viewpoint" | "OrthoViewpoint" => Kind::Viewpoint,
        "ImageTexture" | "PixelTexture" => Kind::Texture,
        "TextureTransform" => Kind::TextureTransform,
        "TextureCoordinate" => Kind::TextureCoordinate,
        "WorldInfo"
        | "NavigationInfo"
        | "Background"
        | "TextureBackground"
        | "Fog"
        | "DirectionalLight"
        | "PointLight"
        | "SpotLight"
        | "TimeSensor"
        | "TouchSensor"
        | "PlaneSensor"
        | "SphereSensor"
        | "CylinderSensor"
        | "ProximitySensor"
        | "VisibilitySensor"
        | "PositionInterpolator"
        | "OrientationInterpolator"
        | "ScalarInterpolator"
        | "ColorInterpolator"
        | "CoordinateInterpolator"
        | "NormalInterpolator"
        | "Script"
        | "Sound"
        | "AudioClip"
        | "MovieTexture"
        | "MultiTexture"
        | "Text"
        | "FontStyle"
        | "LineSet"
        | "IndexedLineSet"
        | "PointSet"
        | "MetadataString"
        | "MetadataFloat"
        | "MetadataInteger"
        | "MetadataDouble"
        | "MetadataSet"
        | "MetadataBoolean"
        | "HAnimDisplacer"
        | "Displacer"
        | "HAnimMotion"
        | "BooleanFilter"
        | "BooleanToggle"
        | "BooleanSequencer"
        | "IntegerSequencer"
        | "TimeTrigger"
        | "KeySensor"
        | "StringSensor"
        | "LoadSensor"
        | "Inline"
        | "FillProperties"
        | "LineProperties"
        | "ElevationGrid"
        | "Extrusion"
        | "Text3D"
        | "AsciiText" => Kind::Ignored,
        _ => Kind::Unknown,
    }
}

/// One open node.
struct Frame {
    kind: Kind,
    type_name: String,
    def: Option<String>,
    /// The field of the parent this node fills (VRML field name / X3D containerField).
    container: Option<String>,
    span: Span,
    fields: HashMap<String, (FieldText, Span)>,
    /// Child fragments by the field they fill.
    children: Vec<(String, Fragment, Kind)>,
}

/// The interpreter.
pub(crate) struct Scene {
    format: Format,
    limits: Limits,
    stack: Vec<Frame>,
    defs: HashMap<String, (Fragment, Kind)>,
    root: Fragment,
    warnings: Vec<Diagnostic>,
    errors: Vec<Diagnostic>,
    unknown_reported: HashSet<String>,
    nodes: usize,
    files: Vec<String>,
    /// The folder texture URLs resolve against: the main file's, then each Inline'd
    /// file's while it is read.
    base_dirs: Vec<Option<PathBuf>>,
    textures: Vec<Texture>,
    /// Loaded texture files (path, repeatS, repeatT) → texture, `None` when it failed.
    texture_files: HashMap<(PathBuf, bool, bool), Option<u32>>,
    /// Long number fields read ahead on another thread (big files only).
    prefetch: Option<Prefetch>,
}

/// An X3D TextureTransform: `Tc' = −C × S × R × C × T × Tc`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct TexTransform {
    center: [f32; 2],
    rotation: f32,
    scale: [f32; 2],
    translation: [f32; 2],
}

impl TexTransform {
    fn apply(&self, uv: [f32; 2]) -> [f32; 2] {
        let (s, c) = self.rotation.sin_cos();
        let p = [
            uv[0] + self.translation[0] + self.center[0],
            uv[1] + self.translation[1] + self.center[1],
        ];
        let r = [c * p[0] - s * p[1], s * p[0] + c * p[1]];
        [
            r[0] * self.scale[0] - self.center[0],
            r[1] * self.scale[1] - self.center[1],
        ]
    }
}

impl Scene {
    pub(crate) fn new(source: &str, format: Format, limits: Limits) -> Self {
        let _ = source;
        Scene {
            format,
            limits,
            stack: Vec::new(),
            defs: HashMap::new(),
            root: Fragment::default(),
            warnings: Vec::new(),
            errors: Vec::new(),
            unknown_reported: HashSet::new(),
            nodes: 0,
            files: Vec::new(),
            base_dirs: Vec::new(),
            textures: Vec::new(),
            texture_files: HashMap::new(),
            prefetch: None,
        }
    }

    /// Reads long number fields ahead with `p` from now on.
    pub(crate) fn set_prefetch(&mut self, p: Option<Prefetch>) {
        self.prefetch = p;
    }

    /// The folder the main file's texture URLs resolve against.
    pub(crate) fn set_base_dir(&mut self, dir: Option<&std::path::Path>) {
        self.base_dirs = vec![dir.map(PathBuf::from)];
    }

    /// The texture an ImageTexture's URLs name: the first local file that decodes
    /// (network URLs are never fetched).  One warning per file that cannot be used.
    fn image_texture(&mut self, frame: &Frame) -> Option<u32> {
        let urls = match frame.fields.get("url") {
            Some((t, _)) => {
                let v = values::strings(t);
                if v.is_empty() && !t.trim().is_empty() {
                    vec![t.trim().to_string()]
                } else {
                    v
                }
            }
            None => Vec::new(),
        };
        let repeat_s = self.boolean(frame, "repeatS", true);
        let repeat_t = self.boolean(frame, "repeatT", true);
        let base = self.base_dirs.last().cloned().flatten();
        let mut tried = Vec::new();
        for u in &urls {
            let Some(path) = crate::texture::local_path(base.as_deref(), u) else {
                continue;
            };
            let key = (path.clone(), repeat_s, repeat_t);
            if let Some(&r) = self.texture_files.get(&key) {
                if r.is_some() {
                    return r;
                }
                continue;
            }
            match crate::texture::read(&path) {
                Ok(mut t) => {
                    t.source = u.clone();
                    t.repeat_s = repeat_s;
                    t.repeat_t = repeat_t;
                    self.textures.push(t);
                    let i = (self.textures.len() - 1) as u32;
                    self.texture_files.insert(key, Some(i));
                    return Some(i);
                }
                Err(e) => {
                    self.texture_files.insert(key, None);
                    tried.push(format!("\"{u}\" ({}: {e})", path.display()));
                }
            }
        }
        if !tried.is_empty() {
            let remote = urls.len() - tried.len();
            let also = if remote > 0 {
                format!(
                    "; {remote} network URL{} not fetched",
                    if remote == 1 { "" } else { "s" }
                )
            } else {
                String::new()
            };
            self.warn(
                frame.span,
                format!(
                    "texture {} cannot be used{also}; the surfaces using it are drawn without it",
                    tried.join(", ")
                ),
            );
        } else if !urls.is_empty()
            && urls
                .iter()
                .all(|u| crate::texture::local_path(None, u).is_none())
        {
            self.warn(
                frame.span,
                format!(
                    "texture {} is not a local file (network URLs are never fetched); the surfaces using it are drawn without it",
                    urls.iter().map(|u| format!("\"{u}\"")).collect::<Vec<_>>().join(", ")
                ),
            );
        }
        None
    }

    fn pixel_texture(&mut self, frame: &Frame) -> Option<u32> {
        let (t, _) = frame.fields.get("image")?;
        let mut vals = Vec::new();
        for w in t.split(|c: char| c.is_whitespace() || c == ',' || c == '[' || c == ']') {
            if w.is_empty() {
                continue;
            }
            let v = if let Some(h) = w.strip_prefix("0x").or_else(|| w.strip_prefix("0X")) {
                u64::from_str_radix(h, 16).ok().map(|v| v as f64)
            } else {
                w.parse::<f64>().ok()
            };
            match v {
                Some(v) => vals.push(v),
                None => {
                    self.warn(
                        frame.span,
                        format!(
                            "PixelTexture image: `{w}` is not a number; the texture is not used"
                        ),
                    );
                    return None;
                }
            }
            if vals.len() > crate::texture::MAX_PIXELS as usize + 3 {
                break;
            }
        }
        match crate::texture::pixel_image(&vals) {
            Ok(mut tex) => {
                tex.repeat_s = self.boolean(frame, "repeatS", true);
                tex.repeat_t = self.boolean(frame, "repeatT", true);
                self.textures.push(tex);
                Some((self.textures.len() - 1) as u32)
            }
            Err(e) => {
                self.warn(
                    frame.span,
                    format!("PixelTexture image: {e}; the texture is not used"),
                );
                None
            }
        }
    }

    fn vec2(&mut self, frame: &Frame, name: &str, default: [f32; 2]) -> [f32; 2] {
        match self.floats(frame, name) {
            Some(v) if v.len() >= 2 && v[0].is_finite() && v[1].is_finite() => [v[0], v[1]],
            _ => default,
        }
    }

    /// While an Inline'd file is read, messages name that file and its line and column in
    /// the text (their spans would point into the wrong file).
    pub(crate) fn enter_file(&mut self, name: &str) {
        self.files.push(name.to_string());
        self.base_dirs.push(
            std::path::Path::new(name)
                .parent()
                .map(std::path::Path::to_path_buf),
        );
    }

    pub(crate) fn leave_file(&mut self) {
        self.files.pop();
        if self.base_dirs.len() > 1 {
            self.base_dirs.pop();
        }
    }

    fn locate(&self, span: Option<Span>, msg: String) -> (Option<Span>, String) {
        match self.files.last() {
            None => (span, msg),
            Some(f) => (
                None,
                match span {
                    Some(s) => format!("{f}:{}:{}: {msg}", s.line, s.col),
                    None => format!("{f}: {msg}"),
                },
            ),
        }
    }

    pub(crate) fn warn(&mut self, span: impl Into<Option<Span>>, msg: impl Into<String>) {
        let (span, msg) = self.locate(span.into(), msg.into());
        let d = Diagnostic::warning(span, msg);
        if self.warnings.len() < 200 && !self.warnings.contains(&d) {
            self.warnings.push(d);
        }
    }

    pub(crate) fn error(&mut self, span: impl Into<Option<Span>>, msg: impl Into<String>) {
        let (span, msg) = self.locate(span.into(), msg.into());
        self.errors.push(Diagnostic::error(span, msg));
    }

    pub(crate) fn failed(&self) -> bool {
        !self.errors.is_empty()
    }

    pub(crate) fn limits(&self) -> Limits {
        self.limits
    }

    /// Open nodes.
    pub(crate) fn depth(&self) -> usize {
        self.stack.len()
    }

    /// Drops what a file that was cut short left: its open nodes, and everything it added to
    /// the node that was current when it began (the Inline's own group).
    pub(crate) fn discard_to(&mut self, depth: usize) {
        self.stack.truncate(depth);
        if let Some(f) = self.stack.last_mut() {
            f.children.clear();
        }
    }

    fn count_node(&mut self, span: Span, n: usize) -> bool {
        self.nodes += n;
        if self.nodes > self.limits.max_nodes {
            if !self.failed() {
                self.error(
                    span,
                    format!(
                        "more than {} nodes (after USE and PROTO expansion); the file is too large or an expansion bomb",
                        self.limits.max_nodes
                    ),
                );
            }
            return false;
        }
        true
    }

    /// A node begins.
    pub(crate) fn start(
        &mut self,
        type_name: &str,
        def: Option<&str>,
        container: Option<&str>,
        span: Span,
    ) {
        if self.stack.len() >= self.limits.max_depth && !self.failed() {
            self.error(
                span,
                format!("nodes nested more than {} deep", self.limits.max_depth),
            );
        }
        self.count_node(span, 1);
        let mut kind = kind_of(type_name);
        if kind == Kind::Unknown && self.unknown_reported.insert(type_name.to_string()) {
            self.warn(
                span,
                format!("unknown node type {type_name} is skipped, with everything inside it"),
            );
        }
        if kind == Kind::Unknown {
            kind = Kind::Ignored;
        }
        self.stack.push(Frame {
            kind,
            type_name: type_name.to_string(),
            def: def.map(str::to_string),
            container: container.map(str::to_string),
            span,
            fields: HashMap::new(),
            children: Vec::new(),
        });
    }

    /// A field of the current node, as raw text (numbers separated by spaces or commas,
    /// MFString as quoted strings, SFString quoted in VRML and raw in X3D XML attributes).
    pub(crate) fn field(&mut self, name: &str, value: FieldText, span: Span) {
        if let Some(f) = self.stack.last_mut() {
            f.fields.insert(name.to_string(), (value, span));
        }
    }

    /// `USE name` where a node stands.
    pub(crate) fn use_node(&mut self, name: &str, container: Option<&str>, span: Span) {
        let Some((frag, kind)) = self.defs.get(name).cloned() else {
            self.error(span, format!("USE {name} before any DEF {name}"));
            return;
        };
        let container = container.unwrap_or(default_container(kind)).to_string();
        // A humanoid's joints/segments/sites/viewpoints lists only name nodes.
        let is_list = matches!(
            container.as_str(),
            "joints" | "segments" | "sites" | "viewpoints" | "skinBindingCoords"
        );
        if is_list {
            let mut f = Fragment::default();
            if kind == Kind::Joint {
                if let Some(j) = frag.joints.first() {
                    f.referenced_joints.push(j.name.clone());
                }
            }
            self.attach(container, f, Kind::Ignored);
            return;
        }
        if !self.count_node(span, frag.nodes.max(1)) {
            return;
        }
        self.attach(container, frag, kind);
    }

    fn attach(&mut self, container: String, frag: Fragment, kind: Kind) {
        match self.stack.last_mut() {
            Some(parent) => parent.children.push((container, frag, kind)),
            None => self.root.merge(frag),
        }
    }

    /// The current node ends.
    pub(crate) fn end(&mut self) {
        let Some(frame) = self.stack.pop() else {
            return;
        };
        let container = frame
            .container
            .clone()
            .unwrap_or_else(|| default_container(frame.kind).to_string());
        let def = frame.def.clone();
        let kind = frame.kind;
        let mut frag = self.build(frame);
        frag.nodes += 1;
        if self.fragment_triangles_exceeded(&frag) {
            return;
        }
        if let Some(d) = def {
            self.defs.insert(d, (frag.clone(), kind));
        }
        self.attach(container, frag, kind);
    }

    fn fragment_triangles_exceeded(&mut self, frag: &Fragment) -> bool {
        if frag.triangles() > self.limits.max_triangles {
            if !self.failed() {
                self.error(
                    None,
                    format!("more than {} triangles", self.limits.max_triangles),
                );
            }
            return true;
        }
        false
    }

    fn floats(&mut self, frame: &Frame, name: &str) -> Option<Vec<f32>> {
        let (text, span) = frame.fields.get(name)?;
        let read = match self.read_ahead(text, prefetch::Kind::Floats) {
            Some(prefetch::Read::Floats(r)) => r,
            _ => values::floats(text, self.limits.max_field_values),
        };
        match read {
            Ok(v) => Some(v),
            Err(e) => {
                self.value_error(*span, &frame.type_name, name, e);
                None
            }
        }
    }

    fn ints(&mut self, frame: &Frame, name: &str) -> Option<Vec<i32>> {
        let (text, span) = frame.fields.get(name)?;
        let read = match self.read_ahead(text, prefetch::Kind::Ints) {
            Some(prefetch::Read::Ints(r)) => r,
            _ => values::ints(text, self.limits.max_field_values),
        };
        match read {
            Ok(v) => Some(v),
            Err(e) => {
                self.value_error(*span, &frame.type_name, name, e);
                None
            }
        }
    }

    /// What the worker reading ahead read of this field, if it did.
    fn read_ahead(&self, text: &FieldText, kind: prefetch::Kind) -> Option<prefetch::Read> {
        match (&self.prefetch, text) {
            (Some(p), FieldText::Shared(t, a, b)) => p.take(t, *a, *b, kind),
            _ => None,
        }
    }

    fn value_error(&mut self, span: Span, node: &str, field: &str, e: ValueError) {
        self.warn(
            span,
            format!("field {field} of {node}: {e}; the field is ignored"),
        );
    }

    fn vec3(&mut self, frame: &Frame, name: &str, default: Vec3) -> Vec3 {
        match self.floats(frame, name) {
            Some(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => {
                Vec3::new(v[0], v[1], v[2])
            }
            Some(v) => {
                let span = frame.fields[name].1;
                self.warn(
                    span,
                    format!(
                        "field {name} of {} needs 3 finite numbers, has {:?}; default used",
                        frame.type_name,
                        short(&v)
                    ),
                );
                default
            }
            None => default,
        }
    }

    fn scalar(&mut self, frame: &Frame, name: &str, default: f32) -> f32 {
        match self.floats(frame, name) {
            Some(v) if v.len() == 1 && v[0].is_finite() => v[0],
            Some(v) => {
                let span = frame.fields[name].1;
                self.warn(
                    span,
                    format!(
                        "field {name} of {} needs one finite number, has {:?}; default used",
                        frame.type_name,
                        short(&v)
                    ),
                );
                default
            }
            None => default,
        }
    }

    fn rotation(&mut self, frame: &Frame, name: &str) -> Quat {
        match self.floats(frame, name) {
            Some(v) if v.len() == 4 && v.iter().all(|x| x.is_finite()) => {
                let axis = Vec3::new(v[0], v[1], v[2]);
                match axis.try_normalize() {
                    Some(a) => Quat::from_axis_angle(a, v[3]),
                    None if v[3] == 0.0 => Quat::IDENTITY,
                    None => {
                        let span = frame.fields[name].1;
                        self.warn(
                            span,
                            format!(
                                "field {name} of {} has a zero axis; no rotation used",
                                frame.type_name
                            ),
                        );
                        Quat::IDENTITY
                    }
                }
            }
            Some(v) => {
                let span = frame.fields[name].1;
                self.warn(span, format!("field {name} of {} needs 4 finite numbers (axis and angle), has {:?}; no rotation used", frame.type_name, short(&v)));
                Quat::IDENTITY
            }
            None => Quat::IDENTITY,
        }
    }

    fn boolean(&mut self, frame: &Frame, name: &str, default: bool) -> bool {
        match frame.fields.get(name) {
            Some((t, span)) => match values::boolean(t) {
                Some(b) => b,
                None => {
                    let span = *span;
                    self.warn(
                        span,
                        format!(
                            "field {name} of {} must be TRUE or FALSE, not `{}`",
                            frame.type_name,
                            t.trim()
                        ),
                    );
                    default
                }
            },
            None => default,
        }
    }

    fn string(&self, frame: &Frame, name: &str) -> Option<String> {
        let (t, _) = frame.fields.get(name)?;
        Some(values::string(t, self.format != Format::X3dXml))
    }

    fn transform_of(&mut self, frame: &Frame) -> Affine3A {
        let t = self.vec3(frame, "translation", Vec3::ZERO);
        let c = self.vec3(frame, "center", Vec3::ZERO);
        let r = self.rotation(frame, "rotation");
        let s = self.vec3(frame, "scale", Vec3::ONE);
        let so = self.rotation(frame, "scaleOrientation");
        Affine3A::from_translation(t + c)
            * Affine3A::from_quat(r)
            * Affine3A::from_quat(so)
            * Affine3A::from_scale(s)
            * Affine3A::from_quat(so.inverse())
            * Affine3A::from_translation(-c)
    }

    fn build(&mut self, mut frame: Frame) -> Fragment {
        let children = std::mem::take(&mut frame.children);
        match frame.kind {
            Kind::Ignored | Kind::Unknown => {
                // Humanoids or joints can still hide under an ignored grouping node? No:
                // an ignored node's content is dropped.
                Fragment::default()
            }
            Kind::Group | Kind::Transform | Kind::Segment | Kind::Switch | Kind::Lod => {
                let mut f = Fragment::default();
                let which = if frame.kind == Kind::Switch {
                    let w = self.scalar(&frame, "whichChoice", -1.0) as i64;
                    Some(w)
                } else {
                    None
                };
                let mut k = 0i64;
                let mut lod_taken = false;
                for (field, child, _) in children {
                    let visible = match frame.kind {
                        Kind::Switch => {
                            let pick =
                                matches!(field.as_str(), "choice" | "children") && Some(k) == which;
                            k += 1;
                            pick
                        }
                        Kind::Lod => {
                            // The most detailed level.
                            let pick = matches!(field.as_str(), "level" | "children") && !lod_taken;
                            lod_taken |= pick;
                            pick
                        }
                        _ => matches!(field.as_str(), "children" | "addChildren"),
                    };
                    if visible {
                        f.merge(child);
                    }
                }
                if frame.kind == Kind::Transform {
                    let m = self.transform_of(&frame);
                    f.transform(&m);
                }
                if frame.kind == Kind::Segment {
                    let name = self.string(&frame, "name").unwrap_or_default();
                    for m in &mut f.meshes {
                        if m.joint.is_none() && m.segment.is_none() {
                            m.segment = Some(name.clone());
                        }
                    }
                }
                f
            }
            Kind::Joint => self.build_joint(&frame, children),
            Kind::Site => {
                let mut f = Fragment::default();
                for (_, child, _) in children {
                    f.merge(child);
                }
                let m = self.transform_of(&frame);
                let name = self.string(&frame, "name").unwrap_or_default();
                // A site is the origin of its own coordinate system.
                f.sites.push(SiteFrag {
                    name,
                    position: Vec3::ZERO,
                    joint: None,
                });
                f.transform(&m);
                f
            }
            Kind::Humanoid => self.build_humanoid(&frame, children),
            Kind::Shape => {
                let mut geometry = None;
                let mut solid = true;
                let mut material = Material::default();
                let mut tex_transform = None;
                for (field, child, kind) in children {
                    match (field.as_str(), kind) {
                        ("geometry", _) => {
                            solid = child.solid;
                            geometry = child.geometry
                        }
                        ("appearance", _) => {
                            if let Some(m) = child.material {
                                material = m;
                            }
                            tex_transform = child.tex_transform;
                        }
                        _ => {}
                    }
                }
                let mut f = Fragment::default();
                material.double_sided = !solid;
                if let (Some(g), Some(_)) = (&mut geometry, material.texture) {
                    // Texture coordinates: the geometry's, or the default mapping over the
                    // box around it (VRML97 §6.24); then the Appearance's transform.
                    let mut data = (**g).clone();
                    let mut uvs = data
                        .uvs
                        .take()
                        .unwrap_or_else(|| geometry::box_texture_coordinates(&data.positions));
                    if let Some(tt) = tex_transform {
                        for uv in &mut uvs {
                            *uv = tt.apply(*uv);
                        }
                    }
                    data.uvs = Some(uvs);
                    *g = Rc::new(data);
                } else if let Some(g) = &mut geometry {
                    if g.uvs.is_some() {
                        let mut data = (**g).clone();
                        data.uvs = None;
                        *g = Rc::new(data);
                    }
                }
                if let Some(g) = geometry {
                    if !g.is_empty() {
                        f.meshes.push(MeshFrag {
                            data: g,
                            material,
                            segment: None,
                            joint: None,
                        });
                    }
                }
                f
            }
            Kind::Appearance => {
                let mut f = Fragment::default();
                let mut texture = None;
                for (field, child, _) in children {
                    match field.as_str() {
                        "material" => f.material = child.material,
                        "texture" => texture = child.texture.flatten(),
                        "textureTransform" => f.tex_transform = child.tex_transform,
                        _ => {}
                    }
                }
                if f.material.is_none() {
                    // An Appearance without a Material is unlit white in VRML/X3D.
                    f.material = Some(Material {
                        diffuse: [1.0, 1.0, 1.0],
                        ..Material::default()
                    });
                }
                if let (Some(m), Some(t)) = (&mut f.material, texture) {
                    // An RGB texture replaces the diffuse colour (VRML97 §4.14, X3D
                    // lighting model).
                    m.texture = Some(t);
                    m.diffuse = [1.0, 1.0, 1.0];
                }
                f
            }
            Kind::Texture => {
                let t = if frame.type_name == "PixelTexture" {
                    self.pixel_texture(&frame)
                } else {
                    self.image_texture(&frame)
                };
                Fragment {
                    texture: Some(t),
                    ..Default::default()
                }
            }
            Kind::TextureTransform => {
                let tt = TexTransform {
                    center: self.vec2(&frame, "center", [0.0, 0.0]),
                    rotation: self.scalar(&frame, "rotation", 0.0),
                    scale: self.vec2(&frame, "scale", [1.0, 1.0]),
                    translation: self.vec2(&frame, "translation", [0.0, 0.0]),
                };
                Fragment {
                    tex_transform: Some(tt),
                    ..Default::default()
                }
            }
            Kind::TextureCoordinate => {
                let v = self.floats(&frame, "point").unwrap_or_default();
                let pts: Vec<[f32; 2]> = v
                    .chunks_exact(2)
                    .map(|c| [c[0], c[1]].map(|x| if x.is_finite() { x } else { 0.0 }))
                    .collect();
                Fragment {
                    tex_coords: Some(Rc::new(pts)),
                    ..Default::default()
                }
            }
            Kind::Material => {
                let mut m = Material::default();
                let d = self.vec3(&frame, "diffuseColor", Vec3::from(m.diffuse));
                let d = if frame.fields.contains_key("baseColor") {
                    self.vec3(&frame, "baseColor", d)
                } else {
                    d
                };
                let d = if frame.fields.contains_key("emissiveColor")
                    && (d == Vec3::ZERO || !frame.fields.contains_key("diffuseColor"))
                {
                    self.vec3(&frame, "emissiveColor", d)
                } else {
                    d
                };
                m.diffuse = d.clamp(Vec3::ZERO, Vec3::ONE).to_array();
                m.specular = self
                    .vec3(&frame, "specularColor", Vec3::ZERO)
                    .clamp(Vec3::ZERO, Vec3::ONE)
                    .to_array();
                m.shininess = self.scalar(&frame, "shininess", 0.2).clamp(0.0, 1.0);
                m.transparency = self.scalar(&frame, "transparency", 0.0).clamp(0.0, 1.0);
                Fragment {
                    material: Some(m),
                    ..Default::default()
                }
            }
            Kind::Coordinate | Kind::Normal => {
                let v = self
                    .floats(
                        &frame,
                        if frame.kind == Kind::Coordinate {
                            "point"
                        } else {
                            "vector"
                        },
                    )
                    .unwrap_or_default();
                if !v.len().is_multiple_of(3) {
                    self.warn(
                        frame.span,
                        format!(
                            "{} has {} numbers, not a multiple of 3; the last {} are ignored",
                            frame.type_name,
                            v.len(),
                            v.len() % 3
                        ),
                    );
                }
                let pts: Vec<Vec3> = v
                    .chunks_exact(3)
                    .map(|c| Vec3::new(c[0], c[1], c[2]))
                    .collect();
                let bad = pts.iter().filter(|p| !p.is_finite()).count();
                if bad > 0 {
                    self.warn(
                        frame.span,
                        format!(
                            "{} has {bad} non-finite point{}; faces using them are dropped",
                            frame.type_name,
                            if bad == 1 { "" } else { "s" }
                        ),
                    );
                }
                let mut f = Fragment::default();
                if frame.kind == Kind::Coordinate {
                    f.coords = Some(Rc::new(pts));
                } else {
                    f.normals = Some(Rc::new(pts));
                }
                f
            }
            Kind::Color => {
                let n = if frame.type_name == "ColorRGBA" { 4 } else { 3 };
                let v = self.floats(&frame, "color").unwrap_or_default();
                let c: Vec<[f32; 3]> = v
                    .chunks_exact(n)
                    .map(|c| {
                        [c[0], c[1], c[2]].map(|x| {
                            if x.is_finite() {
                                x.clamp(0.0, 1.0)
                            } else {
                                0.0
                            }
                        })
                    })
                    .collect();
                Fragment {
                    colors: Some(Rc::new(c)),
                    ..Default::default()
                }
            }
            Kind::FaceSet | Kind::TriangleSet | Kind::IndexedTriangleSet => {
                self.build_face_set(&frame, children)
            }
            Kind::Box => {
                let size = self.vec3(&frame, "size", Vec3::splat(2.0)).abs();
                geometry_fragment(geometry::cuboid(size), true)
            }
            Kind::Sphere => {
                let r = self.scalar(&frame, "radius", 1.0).abs();
                geometry_fragment(geometry::sphere(r, 16, 24), true)
            }
            Kind::Cylinder => {
                let r = self.scalar(&frame, "radius", 1.0).abs();
                let h = self.scalar(&frame, "height", 2.0).abs();
                let (b, t, s) = (
                    self.boolean(&frame, "bottom", true),
                    self.boolean(&frame, "top", true),
                    self.boolean(&frame, "side", true),
                );
                geometry_fragment(geometry::frustum(r, r, h, 24, b, t, s), true)
            }
            Kind::Cone => {
                let r = self.scalar(&frame, "bottomRadius", 1.0).abs();
                let h = self.scalar(&frame, "height", 2.0).abs();
                let (b, s) = (
                    self.boolean(&frame, "bottom", true),
                    self.boolean(&frame, "side", true),
                );
                geometry_fragment(geometry::frustum(r, 0.0, h, 24, b, false, s), true)
            }
            Kind::Viewpoint => {
                let position = self.vec3(&frame, "position", Vec3::new(0.0, 0.0, 10.0));
                let orientation = self.rotation(&frame, "orientation");
                let field_of_view = self.scalar(&frame, "fieldOfView", std::f32::consts::FRAC_PI_4);
                let name = self.string(&frame, "description").unwrap_or_default();
                Fragment {
                    viewpoints: vec![Viewpoint {
                        name,
                        position,
                        orientation,
                        field_of_view,
                    }],
                    ..Default::default()
                }
            }
        }
    }

    fn build_face_set(
        &mut self,
        frame: &Frame,
        children: Vec<(String, Fragment, Kind)>,
    ) -> Fragment {
        let (mut coords, mut normals, mut colors, mut tex_coords) = (None, None, None, None);
        for (field, child, _) in children {
            match field.as_str() {
                "coord" => coords = child.coords,
                "normal" => normals = child.normals,
                "color" => colors = child.colors,
                "texCoord" => tex_coords = child.tex_coords,
                _ => {}
            }
        }
        let Some(coords) = coords else {
            return Fragment::default();
        };
        let index_field = match frame.kind {
            Kind::FaceSet => "coordIndex",
            _ => "index",
        };
        let mut coord_index = self.ints(frame, index_field).unwrap_or_default();
        if frame.kind == Kind::TriangleSet {
            coord_index = (0..coords.len() as i32).collect();
        }
        if frame.kind != Kind::FaceSet {
            // Triangles given three at a time: insert separators.
            coord_index = coord_index
                .chunks(3)
                .flat_map(|c| c.iter().copied().chain(std::iter::once(-1)))
                .collect();
        }
        let normal_index = if frame.kind == Kind::FaceSet {
            self.ints(frame, "normalIndex").unwrap_or_default()
        } else {
            Vec::new()
        };
        let color_index = if frame.kind == Kind::FaceSet {
            self.ints(frame, "colorIndex").unwrap_or_default()
        } else {
            Vec::new()
        };
        let tex_coord_index = if frame.kind == Kind::FaceSet {
            self.ints(frame, "texCoordIndex").unwrap_or_default()
        } else {
            Vec::new()
        };
        let fs = FaceSet {
            coords: &coords,
            coord_index: &coord_index,
            ccw: self.boolean(frame, "ccw", true),
            crease_angle: if frame.kind == Kind::FaceSet {
                self.scalar(frame, "creaseAngle", 0.0)
            } else {
                0.0
            },
            normals: normals.as_deref().map(Vec::as_slice),
            normal_index: &normal_index,
            normal_per_vertex: self.boolean(frame, "normalPerVertex", true),
            colors: colors.as_deref().map(Vec::as_slice),
            color_index: &color_index,
            color_per_vertex: self.boolean(frame, "colorPerVertex", true),
            tex_coords: tex_coords.as_deref().map(Vec::as_slice),
            tex_coord_index: &tex_coord_index,
        };
        let (data, issues) = geometry::face_set(&fs);
        if issues.out_of_range > 0 {
            self.warn(
                frame.span,
                format!(
                    "{}: {} face{} with an index outside its {} coordinates dropped",
                    frame.type_name,
                    issues.out_of_range,
                    if issues.out_of_range == 1 { "" } else { "s" },
                    coords.len()
                ),
            );
        }
        let solid = self.boolean(frame, "solid", true);
        geometry_fragment(data, solid)
    }

    fn build_joint(&mut self, frame: &Frame, children: Vec<(String, Fragment, Kind)>) -> Fragment {
        let mut f = Fragment::default();
        for (field, child, _) in children {
            if matches!(field.as_str(), "children" | "addChildren") {
                f.merge(child);
            } else if field == "displacers" {
                // Morph targets: not used by the animator yet.
            }
        }
        let raw_name = self.string(frame, "name").unwrap_or_default();
        let unnamed = raw_name.is_empty();
        let name = if unnamed {
            frame
                .def
                .clone()
                .map(|d| d.trim_start_matches("hanim_").to_string())
                .unwrap_or_default()
        } else {
            raw_name
        };
        let centre = self.vec3(frame, "center", Vec3::ZERO);
        let limit = {
            let upper = self.floats(frame, "ulimit").unwrap_or_default();
            let lower = self.floats(frame, "llimit").unwrap_or_default();
            if upper.is_empty() && lower.is_empty() {
                None
            } else {
                let v = |x: &[f32], d: f32| {
                    Vec3::new(
                        *x.first().unwrap_or(&d),
                        *x.get(1).unwrap_or(&d),
                        *x.get(2).unwrap_or(&d),
                    )
                };
                let orientation = self.rotation(frame, "limitOrientation");
                Some(FileLimit {
                    lower: v(&lower, 0.0),
                    upper: v(&upper, 0.0),
                    orientation,
                })
            }
        };
        let skin_index = self.ints(frame, "skinCoordIndex").unwrap_or_default();
        let skin_weight = self.floats(frame, "skinCoordWeight").unwrap_or_default();
        // This joint comes first; children's joints keep their relative parents.
        let mut out = Fragment::default();
        out.joints.push(JointFrag {
            name,
            centre,
            pose: Affine3A::IDENTITY,
            def: frame.def.clone(),
            unnamed,
            parent: None,
            limit,
            skin_index,
            skin_weight,
            span: frame.span,
        });
        for m in &mut f.meshes {
            if m.joint.is_none() {
                m.joint = Some(usize::MAX); // placeholder: this joint, fixed after merge
            }
        }
        for s in &mut f.sites {
            if s.joint.is_none() {
                s.joint = Some(usize::MAX);
            }
        }
        for j in &mut f.joints {
            if j.parent.is_none() {
                j.parent = Some(usize::MAX);
            }
        }
        let off = 1;
        let fix = |x: Option<usize>| x.map(|i| if i == usize::MAX { 0 } else { i + off });
        out.meshes = f
            .meshes
            .into_iter()
            .map(|mut m| {
                m.joint = fix(m.joint);
                m
            })
            .collect();
        out.sites = f
            .sites
            .into_iter()
            .map(|mut s| {
                s.joint = fix(s.joint);
                s
            })
            .collect();
        out.joints.extend(f.joints.into_iter().map(|mut j| {
            j.parent = fix(j.parent);
            j
        }));
        out.viewpoints = f.viewpoints;
        out.humanoids = f.humanoids;
        out.nodes = f.nodes;
        let m = self.transform_of(frame);
        out.transform(&m);
        // A joint's own transform is part of the pose of it and everything below it (the
        // conjugation above is right for plain Transforms, not for joints).
        for j in &mut out.joints {
            j.pose *= m;
        }
        out
    }

    fn build_humanoid(
        &mut self,
        frame: &Frame,
        children: Vec<(String, Fragment, Kind)>,
    ) -> Fragment {
        let mut body = Fragment::default();
        let mut skin = Vec::new();
        let mut referenced = Vec::new();
        let mut defined_in_list = Vec::new();
        for (field, child, kind) in children {
            match field.as_str() {
                "skeleton" | "humanoidBody" | "children" => body.merge(child),
                "joints" => {
                    referenced.extend(child.referenced_joints.iter().cloned());
                    if kind == Kind::Joint {
                        defined_in_list.push(child);
                    }
                }
                "skin" => {
                    for m in child.meshes {
                        skin.push((Rc::unwrap_or_clone(m.data), m.material));
                    }
                }
                // Sites defined in the humanoid's sites/viewpoints lists (not in the skeleton)
                // belong to the humanoid as a whole.
                "sites" | "viewpoints" => {
                    body.sites.extend(child.sites);
                    body.viewpoints.extend(child.viewpoints);
                }
                _ => {}
            }
        }
        // Joints defined (DEF) in the joints list rather than in the skeleton: used when the
        // skeleton does not also hold them (by USE).
        for child in defined_in_list {
            let root_name = child
                .joints
                .first()
                .map(|j| j.name.clone())
                .unwrap_or_default();
            if !body.joints.iter().any(|j| j.name == root_name) {
                body.merge(child);
            }
        }
        for r in &referenced {
            if !body.joints.iter().any(|j| &j.name == r) {
                let span = frame.span;
                self.warn(
                    span,
                    format!("the humanoid's joints list names {r}, which is not in its skeleton"),
                );
            }
        }
        let name = self.string(frame, "name").unwrap_or_default();
        let version = self.string(frame, "version").unwrap_or_default();
        let mut out = Fragment::default();
        out.humanoids.push(HumanoidFrag {
            name,
            version,
            body: Box::new(body),
            skin,
            span: frame.span,
        });
        let m = self.transform_of(frame);
        out.transform(&m);
        out
    }

    /// A skin is given in its bind pose, every joint transform at identity (the same skin
    /// coordinates serve a file whose joints carry rotations and its twin whose joints do
    /// not).  Joint transforms in such a file are an initial pose, not the neutral one: the
    /// joint centres, sites and rigid meshes are put back where they are in the bind pose,
    /// so that they agree with the skin.
    fn unpose_for_skin(&mut self, body: &mut Fragment, at: Option<Span>) {
        // Joints whose own transform is not at rest (the pose of a parent is in its children's).
        let posed = body
            .joints
            .iter()
            .filter(|j| {
                let parent = j.parent.and_then(|p| body.joints.get(p));
                let own = parent.map_or(j.pose, |p| p.pose.inverse() * j.pose);
                !own.abs_diff_eq(Affine3A::IDENTITY, 1e-6)
            })
            .count();
        if posed == 0 {
            return;
        }
        let inverse: Vec<Affine3A> = body.joints.iter().map(|j| j.pose.inverse()).collect();
        for (j, inv) in body.joints.iter_mut().zip(&inverse) {
            j.centre = inv.transform_point3(j.centre);
            j.pose = Affine3A::IDENTITY;
        }
        for m in &mut body.meshes {
            if let Some(inv) = m.joint.and_then(|j| inverse.get(j)) {
                m.data = Rc::new(m.data.transformed(inv));
            }
        }
        for site in &mut body.sites {
            if let Some(inv) = site.joint.and_then(|j| inverse.get(j)) {
                site.position = inv.transform_point3(site.position);
            }
        }
        self.warn(
            at,
            format!(
                "{posed} joint{} of this skinned humanoid carry a rotation or translation (an initial pose); the skin's bind pose, with every joint at rest, is used as the neutral pose",
                if posed == 1 { "" } else { "s" }
            ),
        );
    }

    /// Finishes the scene into an avatar.
    pub(crate) fn finish(mut self, default_name: &str) -> Result<Avatar, Diagnostics> {
        while !self.stack.is_empty() {
            self.end();
        }
        // Nothing more to read: the worker reading ahead stops.
        self.prefetch = None;
        if self.failed() {
            let mut all = self.errors;
            all.extend(self.warnings);
            return Err(Diagnostics(all));
        }
        // Parsing is over: drop the DEF table, whose copies of every DEF'd node's meshes
        // would otherwise make each mesh below a copy instead of a move (and double the
        // memory of an avatar whose joints are all DEF'd, as H-Anim files are).
        self.defs = HashMap::new();
        let mut root = std::mem::take(&mut self.root);
        let (name, version, mut body, skin_shapes, hspan) = match root.humanoids.len() {
            0 => {
                if root.joints.is_empty() {
                    return Err(Diagnostic::error(None, "no humanoid in the file: no Humanoid/HAnimHumanoid node and no Joint/HAnimJoint nodes").into());
                }
                self.warn(
                    None,
                    "no Humanoid/HAnimHumanoid node; the top-level joints are used".to_string(),
                );
                let mut body = Fragment::default();
                let joints = std::mem::take(&mut root.joints);
                body.joints = joints;
                body.meshes = std::mem::take(&mut root.meshes);
                body.sites = std::mem::take(&mut root.sites);
                (
                    default_name.to_string(),
                    String::new(),
                    body,
                    Vec::new(),
                    None,
                )
            }
            n => {
                if n > 1 {
                    self.warn(
                        root.humanoids[1].span,
                        format!("the file has {n} humanoids; the first is used"),
                    );
                }
                if !root.joints.is_empty() {
                    let n = root.joints.len();
                    self.warn(
                        root.joints[0].span,
                        format!(
                            "{n} Joint node{} outside the humanoid {} not part of its skeleton; left out",
                            if n == 1 { "" } else { "s" },
                            if n == 1 { "is" } else { "are" }
                        ),
                    );
                }
                let h = root.humanoids.swap_remove(0);
                let name = if h.name.is_empty() {
                    default_name.to_string()
                } else {
                    h.name
                };
                (name, h.version, *h.body, h.skin, Some(h.span))
            }
        };
        body.viewpoints.extend(std::mem::take(&mut root.viewpoints));
        if !skin_shapes.is_empty() {
            self.unpose_for_skin(&mut body, hspan);
        }
        if body.joints.is_empty() {
            return Err(Diagnostic::error(hspan, "the humanoid has no joints").into());
        }
        if body.joints.len() > self.limits.max_joints {
            return Err(Diagnostic::error(
                hspan,
                format!("more than {} joints", self.limits.max_joints),
            )
            .into());
        }

        // Parent-first order by depth-first walk from the roots.
        let n = body.joints.len();
        let mut kids: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut roots = Vec::new();
        for (i, j) in body.joints.iter().enumerate() {
            match j.parent {
                Some(p) if p < n => kids[p].push(i),
                _ => roots.push(i),
            }
        }
        let mut order = Vec::with_capacity(n);
        let mut stack: Vec<usize> = roots.iter().rev().copied().collect();
        while let Some(i) = stack.pop() {
            order.push(i);
            stack.extend(kids[i].iter().rev());
        }
        let mut b = SkeletonBuilder::new();
        let mut new_index = vec![usize::MAX; n];
        let mut seen_names: HashMap<String, usize> = HashMap::new();
        let mut limits = Vec::new();
        let mut unknown_names: Vec<String> = Vec::new();
        for &i in &order {
            let j = &body.joints[i];
            let parent = j
                .parent
                .and_then(|p| (p < n).then(|| new_index[p]))
                .filter(|&p| p != usize::MAX);
            let mut jname = j.name.clone();
            if JointId::from_name(&jname).is_none() {
                let squeezed: String = jname.chars().filter(|c| !c.is_whitespace()).collect();
                // The DEF-name prefix written into the name field (`hanim_HumanoidRoot`,
                // as H-Anim 1.1 figures such as dork have it): the rest is the name.
                let unprefixed = jname
                    .split_once('_')
                    .map(|(_, rest)| rest.to_string())
                    .filter(|rest| {
                        JointId::from_name(rest).is_some()
                            && !jname.starts_with("l_")
                            && !jname.starts_with("r_")
                    });
                if squeezed != jname && JointId::from_name(&squeezed).is_some() {
                    let span = j.span;
                    self.warn(
                        span,
                        format!("joint name `{jname}` has stray spaces; read as {squeezed}"),
                    );
                    jname = squeezed;
                } else if let Some(rest) = unprefixed {
                    let span = j.span;
                    self.warn(
                        span,
                        format!(
                            "joint name `{}` carries a DEF-name prefix; read as {rest}",
                            diag::clip(&jname, 64)
                        ),
                    );
                    jname = rest;
                } else {
                    unknown_names.push(jname.clone());
                }
            }
            let mut canonical =
                JointId::from_name(&jname).map_or(jname.clone(), |id| id.name().to_string());
            if seen_names.contains_key(&canonical) {
                // A second joint of that name (a right hand named `l_...` by mistake): kept as
                // a joint of its own where the file puts it, under its DEF name; which side
                // was meant is not guessed.
                let taken = |n: &str| {
                    seen_names.contains_key(n)
                        || JointId::from_name(n)
                            .is_some_and(|id| seen_names.contains_key(id.name()))
                };
                let own = j
                    .def
                    .clone()
                    .filter(|d| !d.is_empty() && !taken(d))
                    .unwrap_or_else(|| {
                        (2..)
                            .map(|k| format!("{}#{k}", j.name))
                            .find(|n| !taken(n))
                            .unwrap_or_default()
                    });
                let span = j.span;
                self.warn(
                    span,
                    format!(
                        "joint {} appears twice; the second is kept as a separate joint named `{}`, attached where the file puts it (scripts move it only by that name)",
                        diag::clip(&j.name, 64),
                        diag::clip(&own, 64)
                    ),
                );
                jname = own.clone();
                canonical = own;
            }
            match b.add(&jname, parent, j.centre) {
                Ok(k) => {
                    new_index[i] = k;
                    seen_names.insert(canonical, k);
                    limits.push(j.limit);
                }
                Err(e) => {
                    let span = j.span;
                    self.warn(span, format!("joint {}: {e}; it is dropped", j.name));
                    if let Some(p) = parent {
                        new_index[i] = p;
                    }
                }
            }
        }
        if roots.len() > 1 {
            self.warn(
                hspan,
                format!(
                    "the skeleton has {} root joints; H-Anim expects one",
                    roots.len()
                ),
            );
        }
        if !unknown_names.is_empty() {
            let shown: Vec<String> = unknown_names
                .iter()
                .take(8)
                .map(|n| {
                    let shown = diag::clip(n, 64);
                    match JointId::suggest(n, 1).first() {
                        Some(s) => format!("`{shown}` (did you mean {s}?)"),
                        None => format!("`{shown}`"),
                    }
                })
                .collect();
            let more = if unknown_names.len() > 8 {
                format!(" and {} more", unknown_names.len() - 8)
            } else {
                String::new()
            };
            let what = if unknown_names.len() == 1 {
                "joint has a name"
            } else {
                "joints have names"
            };
            self.warn(
                hspan,
                format!(
                    "{} {what} outside the H-Anim vocabulary, which scripts cannot name: {}{more}",
                    unknown_names.len(),
                    shown.join(", ")
                ),
            );
        }
        let unnamed: Vec<&str> = order
            .iter()
            .filter(|&&i| new_index[i] != usize::MAX && body.joints[i].unnamed)
            .map(|&i| body.joints[i].name.as_str())
            .filter(|n| !n.is_empty())
            .collect();
        if !unnamed.is_empty() {
            let n = unnamed.len();
            let shown = unnamed
                .iter()
                .take(8)
                .copied()
                .collect::<Vec<_>>()
                .join(", ");
            let more = if n > 8 {
                format!(" and {} more", n - 8)
            } else {
                String::new()
            };
            let first = order
                .iter()
                .find(|&&i| body.joints[i].unnamed)
                .map(|&i| body.joints[i].span);
            self.warn(
                first,
                format!(
                    "{n} joint{} no name field; {} DEF name{} used: {shown}{more}",
                    if n == 1 { " has" } else { "s have" },
                    if n == 1 { "its" } else { "their" },
                    if n == 1 { " is" } else { "s are" }
                ),
            );
        }
        let skeleton = b.build();
        let root_joint = 0usize;
        let map = |j: Option<usize>| {
            j.and_then(|j| new_index.get(j).copied())
                .filter(|&k| k != usize::MAX)
                .unwrap_or(root_joint)
        };
        let mut meshes = Vec::new();
        for m in body.meshes {
            if m.data.is_empty() {
                continue;
            }
            let data = Rc::unwrap_or_clone(m.data);
            meshes.push(Mesh {
                joint: map(m.joint),
                segment: m.segment,
                positions: data.positions,
                normals: data.normals,
                colors: data.colors,
                uvs: data.uvs,
                triangles: data.triangles,
                material: m.material,
            });
        }
        let sites = body
            .sites
            .into_iter()
            .map(|s| Site {
                name: s.name,
                joint: map(s.joint),
                position: s.position,
            })
            .collect();

        // Skin: weights are given per skin coordinate by each joint.
        let mut skins = Vec::new();
        if !skin_shapes.is_empty() {
            let mut per_coord: HashMap<u32, Vec<(u16, f32)>> = HashMap::new();
            for (i, j) in body.joints.iter().enumerate() {
                let k = new_index[i];
                if k == usize::MAX {
                    continue;
                }
                if j.skin_index.len() != j.skin_weight.len() && !j.skin_weight.is_empty() {
                    let span = j.span;
                    self.warn(
                        span,
                        format!(
                            "joint {}: {} skinCoordIndex values but {} skinCoordWeight values",
                            j.name,
                            j.skin_index.len(),
                            j.skin_weight.len()
                        ),
                    );
                }
                for (x, &ci) in j.skin_index.iter().enumerate() {
                    let w = j.skin_weight.get(x).copied().unwrap_or(1.0);
                    if ci >= 0 && w.is_finite() && w > 0.0 {
                        per_coord.entry(ci as u32).or_default().push((k as u16, w));
                    }
                }
            }
            for (data, material) in skin_shapes {
                let influences = data
                    .source_index
                    .iter()
                    .map(|ci| influences_of(per_coord.get(ci).map(Vec::as_slice).unwrap_or(&[])))
                    .collect();
                skins.push(Skin {
                    positions: data.positions,
                    normals: data.normals,
                    colors: data.colors,
                    uvs: data.uvs,
                    triangles: data.triangles,
                    material,
                    influences,
                });
            }
        }
        Ok(Avatar {
            name,
            hanim_version: version,
            format: self.format,
            skeleton,
            limits,
            meshes,
            skins,
            sites,
            viewpoints: body.viewpoints,
            textures: self.textures,
            rest_pose: crate::model::RestPose::Neutral,
            skinning: crate::model::Skinning::Linear,
            warnings: self.warnings,
        })
    }
}

/// The four strongest influences, normalised; the root joint when there are none.
fn influences_of(list: &[(u16, f32)]) -> [(u16, f32); 4] {
    let mut v: Vec<(u16, f32)> = list.to_vec();
    v.sort_by(|a, b| b.1.total_cmp(&a.1));
    v.truncate(4);
    let sum: f32 = v.iter().map(|x| x.1).sum();
    let mut out = [(0u16, 0.0f32); 4];
    if sum <= 0.0 {
        out[0] = (0, 1.0);
        return out;
    }
    for (i, (j, w)) in v.into_iter().enumerate() {
        out[i] = (j, w / sum);
    }
    out
}

fn geometry_fragment(data: MeshData, solid: bool) -> Fragment {
    Fragment {
        geometry: Some(Rc::new(data)),
        solid,
        ..Default::default()
    }
}

/// The field a node fills when the file does not say (X3D containerField defaults).
fn default_container(kind: Kind) -> &'static str {
    match kind {
        Kind::Appearance => "appearance",
        Kind::Material => "material",
        Kind::FaceSet
        | Kind::TriangleSet
        | Kind::IndexedTriangleSet
        | Kind::Box
        | Kind::Sphere
        | Kind::Cylinder
        | Kind::Cone => "geometry",
        Kind::Coordinate => "coord",
        Kind::Normal => "normal",
        Kind::Color => "color",
        Kind::Texture => "texture",
        Kind::TextureTransform => "textureTransform",
        Kind::TextureCoordinate => "texCoord",
        _ => "children",
    }
}

fn short(v: &[f32]) -> Vec<f32> {
    v.iter().take(6).copied().collect()
}
