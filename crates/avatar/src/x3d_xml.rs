//! X3D XML encoding (ISO/IEC 19776-1) with native H-Anim nodes, read with the streaming
//! tokenizer of `crates/xml` into the scene interpreter.

use crate::model::{Avatar, Format};
use crate::scene::{FieldText, Scene};
use crate::{AvatarLoader, LoadContext};
use diag::{Diagnostic, Diagnostics, LineTracker};
use xml::Token;

/// The X3D XML loader.
pub struct X3dXml;

/// Elements that structure the file rather than describe nodes.
const STRUCTURE: &[&str] = &["X3D", "head", "meta", "component", "unit", "Scene"];
/// Elements whose whole content is skipped (prototypes and routing).
const SKIPPED: &[&str] = &[
    "ROUTE",
    "ProtoDeclare",
    "ExternProtoDeclare",
    "IMPORT",
    "EXPORT",
    "ProtoInstance",
    "field",
    "fieldValue",
    "IS",
    "connect",
];

impl AvatarLoader for X3dXml {
    fn format(&self) -> Format {
        Format::X3dXml
    }

    fn recognises(&self, head: &[u8]) -> bool {
        let s = String::from_utf8_lossy(&head[..head.len().min(2048)]);
        s.contains("<X3D") || (s.trim_start().starts_with("<?xml") && s.contains("HAnim"))
    }

    fn load_shared(
        &self,
        text: std::sync::Arc<String>,
        ctx: &LoadContext<'_>,
    ) -> Result<Avatar, Diagnostics> {
        // As the classic encoding's loader: long number fields read ahead on a second
        // thread, which ends with the scene.
        std::thread::scope(|s| {
            let mut scene = Scene::new(ctx.source_name, Format::X3dXml, ctx.limits);
            scene.set_prefetch(crate::prefetch::Prefetch::start(
                s,
                &text,
                crate::prefetch::Syntax::Xml,
                ctx.limits.max_field_values,
            ));
            scene.set_base_dir(ctx.base_dir.as_deref());
            let main = std::path::Path::new(ctx.source_name);
            let mut stack = vec![main.canonicalize().unwrap_or_else(|_| main.to_path_buf())];
            feed(&mut scene, text, ctx.base_dir.as_deref(), &mut stack)
                .map_err(Diagnostics::from)?;
            scene.finish(ctx.default_name)
        })
    }
}

/// Reads X3D XML `text` into `scene`, its nodes attaching to the scene's current node.
pub(crate) fn feed(
    scene: &mut Scene,
    text: std::sync::Arc<String>,
    base_dir: Option<&std::path::Path>,
    inline_stack: &mut Vec<std::path::PathBuf>,
) -> Result<(), Diagnostic> {
    let limits = scene.limits();
    // Field values are slices of the shared text, not copies.
    let shared = text;
    let text: &str = &shared;
    let mut lines = LineTracker::new(text);
    let limits = xml::Limits {
        max_depth: limits.max_depth + 8,
        ..Default::default()
    };
    let mut tokens = xml::Tokenizer::with_limits(text, limits);
    // Depth inside skipped content, and whether each open element was a node.
    let mut skip_depth = 0usize;
    let mut is_node: Vec<bool> = Vec::new();
    let mut protos_reported = false;
    while let Some(t) = tokens.next() {
        let t = match t {
            Ok(t) => t,
            Err(e) => {
                let span = lines.span(e.offset);
                return Err(Diagnostic::error(
                    span,
                    format!("malformed XML: {}", e.message),
                ));
            }
        };
        match t {
            Token::Start(tag) => {
                if skip_depth > 0 {
                    if !tag.empty {
                        skip_depth += 1;
                    }
                    continue;
                }
                let span = lines.span(tag.offset);
                if SKIPPED.contains(&tag.name) {
                    if (tag.name.starts_with("Proto") || tag.name.starts_with("ExternProto"))
                        && !protos_reported
                    {
                        scene.warn(span, format!("<{}>: X3D prototypes are not expanded; their instances are skipped", tag.name));
                        protos_reported = true;
                    }
                    if !tag.empty {
                        skip_depth = 1;
                    }
                    continue;
                }
                if STRUCTURE.contains(&tag.name) {
                    if !tag.empty {
                        is_node.push(false);
                    }
                    continue;
                }
                let mut def = None;
                let mut use_ = None;
                let mut container = None;
                let mut fields = Vec::new();
                for a in tag.attrs() {
                    let value = match a.value() {
                        Ok(v) => v,
                        Err(e) => {
                            let span = lines.span(e.offset);
                            return Err(Diagnostic::error(
                                span,
                                format!(
                                    "bad value of attribute {} on <{}>: {}",
                                    a.name, tag.name, e.message
                                ),
                            ));
                        }
                    };
                    match a.name {
                        "DEF" => def = Some(value),
                        "USE" => use_ = Some(value),
                        "containerField" => container = Some(value),
                        "class" | "id" | "style" => {}
                        _ if a.name.starts_with("xmlns") || a.name.contains(':') => {}
                        _ => fields.push((a.name, value, a.value_offset)),
                    }
                }
                if tag.name == "Inline" && use_.is_none() {
                    let url = fields
                        .iter()
                        .find(|f| f.0 == "url")
                        .map(|f| f.1.to_string())
                        .unwrap_or_default();
                    let urls = crate::values::strings(&url);
                    let urls = if urls.is_empty() && !url.trim().is_empty() {
                        vec![url.trim().to_string()]
                    } else {
                        urls
                    };
                    scene.start("Group", def.as_deref(), container.as_deref(), span);
                    let mut done = false;
                    for u in &urls {
                        let Some(path) = crate::local_file(base_dir, u) else {
                            continue;
                        };
                        done = true;
                        if let Err(why) = crate::inline_file(scene, &path, inline_stack) {
                            scene.warn(span, format!("Inline \"{u}\": {why}"));
                        }
                        break;
                    }
                    if !done {
                        let list = urls
                            .iter()
                            .map(|u| format!("\"{u}\""))
                            .collect::<Vec<_>>()
                            .join(" ");
                        scene.warn(span, format!("Inline {list} could not be loaded; the rest of the file loads without it"));
                    }
                    scene.end();
                    if !tag.empty {
                        skip_depth = 1;
                    }
                    continue;
                }
                if let Some(u) = use_ {
                    scene.use_node(&u, container.as_deref(), span);
                    if !tag.empty {
                        // USE nodes have no content; skip whatever is there.
                        skip_depth = 1;
                    }
                } else {
                    scene.start(tag.name, def.as_deref(), container.as_deref(), span);
                    for (name, value, off) in fields {
                        let vspan = lines.span(off);
                        let value = match value {
                            std::borrow::Cow::Borrowed(v) => {
                                FieldText::Shared(shared.clone(), off, off + v.len())
                            }
                            std::borrow::Cow::Owned(v) => FieldText::Owned(v),
                        };
                        scene.field(name, value, vspan);
                    }
                    if tag.empty {
                        scene.end();
                    } else {
                        is_node.push(true);
                    }
                }
                if scene.failed() {
                    break;
                }
            }
            Token::End { .. } => {
                if skip_depth > 0 {
                    skip_depth -= 1;
                    continue;
                }
                if is_node.pop() == Some(true) {
                    scene.end();
                }
            }
            _ => {}
        }
    }
    Ok(())
}
