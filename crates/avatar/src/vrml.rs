//! The classic (curly-brace) encoding shared by VRML97 (ISO/IEC 14772-1) and X3D classic
//! (ISO/IEC 19776-2): our own parser, feeding the scene interpreter.
//!
//! Field values are passed on as raw text slices (the interpreter parses them by field), so
//! the parser needs no node-type tables.  PROTOs are expanded by re-parsing their bodies with
//! `IS` substituted — except the H-Anim 1.x PROTOs (`Humanoid`, `Joint`, `Segment`, `Site`,
//! `Displacer`), which are read natively with their declared defaults, so a file whose
//! H-Anim EXTERNPROTOs cannot be found still loads.  `Inline`s and `EXTERNPROTO`s are
//! resolved against local files; ROUTEs and Scripts are parsed and ignored.

use crate::model::{Avatar, Format};
use crate::scene::{FieldText, Scene};
use crate::{AvatarLoader, LoadContext};
use diag::{Diagnostic, Diagnostics, LineCursor, Span};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;

/// VRML97 `.wrl` and X3D classic `.x3dv`.
pub struct Classic {
    pub format: Format,
}

pub static VRML97: Classic = Classic {
    format: Format::Vrml97,
};
pub static X3D_CLASSIC: Classic = Classic {
    format: Format::X3dClassic,
};

impl AvatarLoader for Classic {
    fn format(&self) -> Format {
        self.format
    }

    fn recognises(&self, head: &[u8]) -> bool {
        match self.format {
            Format::Vrml97 => head.starts_with(b"#VRML V2.0"),
            _ => head.starts_with(b"#X3D V"),
        }
    }

    fn load_shared(&self, text: Arc<String>, ctx: &LoadContext<'_>) -> Result<Avatar, Diagnostics> {
        // A big file's number fields are read ahead on a second thread, which ends with
        // the scene (at the end of this scope).
        std::thread::scope(|s| {
            let mut scene = Scene::new(ctx.source_name, self.format, ctx.limits);
            scene.set_prefetch(crate::prefetch::Prefetch::start(
                s,
                &text,
                crate::prefetch::Syntax::Classic,
                ctx.limits.max_field_values,
            ));
            scene.set_base_dir(ctx.base_dir.as_deref());
            let mut inline_stack = vec![PathBuf::from(ctx.source_name)];
            if let Err(e) = feed(
                &mut scene,
                text,
                ctx.source_name,
                ctx.base_dir.clone(),
                &mut inline_stack,
            ) {
                return Err(e.into());
            }
            scene.finish(ctx.default_name)
        })
    }
}

/// Parses classic-encoding `text` (named `name`) into `scene`, its nodes attaching to the
/// scene's current node; `inline_stack` holds the files being read, for cycle detection.
pub(crate) fn feed(
    scene: &mut Scene,
    text: Arc<String>,
    name: &str,
    base_dir: Option<PathBuf>,
    inline_stack: &mut Vec<PathBuf>,
) -> Result<(), Diagnostic> {
    let file = Rc::new(SourceFile {
        text,
        name: name.to_string(),
        cursor: Default::default(),
    });
    let max_depth = scene.limits().max_depth;
    let mut p = Parser {
        scene,
        protos: HashMap::new(),
        base_dir,
        inline_stack: std::mem::take(inline_stack),
        proto_depth: 0,
        depth: 0,
        max_depth,
        fatal: None,
        main_text: file.clone(),
    };
    p.parse_file(&file, "children");
    *inline_stack = std::mem::take(&mut p.inline_stack);
    match p.fatal.take() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// A text being parsed (the main file, an Inline, an EXTERNPROTO's file).
#[derive(Debug)]
struct SourceFile {
    text: Arc<String>,
    name: String,
    /// Line/column state for spans into this text.
    cursor: std::cell::RefCell<LineCursor>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Tok {
    Open,      // {
    Close,     // }
    OpenList,  // [
    CloseList, // ]
    Str,
    Num,
    Ident,
    Eof,
}

/// A lexer over a range of a source text.
#[derive(Clone)]
struct Lexer {
    file: Rc<SourceFile>,
    pos: usize,
    end: usize,
}

impl Lexer {
    fn new(file: Rc<SourceFile>, start: usize, end: usize) -> Self {
        Lexer {
            file,
            pos: start,
            end,
        }
    }

    fn skip_space(&mut self) {
        let b = self.file.text.as_bytes();
        while self.pos < self.end {
            match b[self.pos] {
                b' ' | b'\t' | b'\n' | b'\r' | b',' | 0x0c => self.pos += 1,
                b'#' => {
                    while self.pos < self.end && b[self.pos] != b'\n' && b[self.pos] != b'\r' {
                        self.pos += 1;
                    }
                }
                _ => break,
            }
        }
    }

    /// The next token's kind and byte range, without consuming it.
    fn peek(&mut self) -> Result<(Tok, usize, usize), (usize, String)> {
        self.skip_space();
        let b = self.file.text.as_bytes();
        let s = self.pos;
        if s >= self.end {
            return Ok((Tok::Eof, s, s));
        }
        let c = b[s];
        Ok(match c {
            b'{' => (Tok::Open, s, s + 1),
            b'}' => (Tok::Close, s, s + 1),
            b'[' => (Tok::OpenList, s, s + 1),
            b']' => (Tok::CloseList, s, s + 1),
            b'"' => {
                let mut i = s + 1;
                loop {
                    if i >= self.end {
                        return Err((
                            s,
                            "string not closed: `\"` not found before end of input".into(),
                        ));
                    }
                    match b[i] {
                        b'\\' => i += 2,
                        b'"' => break,
                        _ => i += 1,
                    }
                }
                (Tok::Str, s, i + 1)
            }
            b'0'..=b'9' | b'+' | b'-' | b'.' => {
                let mut i = s + 1;
                while i < self.end && !is_delim(b[i]) {
                    i += 1;
                }
                (Tok::Num, s, i)
            }
            b'\'' | b'\\' => return Err((s, format!("unexpected character `{}`", c as char))),
            _ if c < 0x20 => return Err((s, format!("unexpected control character 0x{c:02x}"))),
            _ => {
                let mut i = s + 1;
                while i < self.end && !is_delim(b[i]) && b[i] != b'.' {
                    i += 1;
                }
                (Tok::Ident, s, i)
            }
        })
    }

    fn next(&mut self) -> Result<(Tok, usize, usize), (usize, String)> {
        let t = self.peek()?;
        self.pos = t.2;
        Ok(t)
    }

    fn text(&self, s: usize, e: usize) -> &str {
        &self.file.text[s..e]
    }
}

fn is_delim(b: u8) -> bool {
    matches!(
        b,
        b' ' | b'\t'
            | b'\n'
            | b'\r'
            | b','
            | b'{'
            | b'}'
            | b'['
            | b']'
            | b'"'
            | b'#'
            | b'\''
            | 0x0c
    )
}

/// H-Anim node names read natively even when a file declares them as PROTOs (H-Anim 1.x
/// files always do; some X3D-era files declare the HAnim names too).
const HANIM_PROTOS: &[&str] = &[
    "Humanoid",
    "Joint",
    "Segment",
    "Site",
    "Displacer",
    "HAnimHumanoid",
    "HAnimJoint",
    "HAnimSegment",
    "HAnimSite",
    "HAnimDisplacer",
];

/// A PROTO's interface: field name, type, default value range (None for events).
type Interface = Vec<(String, String, Option<(usize, usize)>)>;

/// A PROTO (or a resolved EXTERNPROTO).
#[derive(Clone)]
struct Proto {
    file: Rc<SourceFile>,
    /// Declared fields: name, type, default value range (None for events).
    fields: Interface,
    /// Where each field's default is written (computed once, when the PROTO is read).
    default_spans: Vec<Span>,
    /// The body's range (inside the braces); None for an unresolved EXTERNPROTO.
    body: Option<(usize, usize)>,
}

/// An instance's field values: name → (file, range).
type Bindings = HashMap<String, (Rc<SourceFile>, usize, usize)>;

struct Parser<'s> {
    scene: &'s mut Scene,
    protos: HashMap<String, Rc<Proto>>,
    base_dir: Option<PathBuf>,
    inline_stack: Vec<PathBuf>,
    proto_depth: usize,
    depth: usize,
    max_depth: usize,
    fatal: Option<Diagnostic>,
    /// The file this parser was started on; spans into other files (EXTERNPROTO bodies)
    /// are written into the message instead.
    main_text: Rc<SourceFile>,
}

type PResult<T> = Result<T, ()>;

impl Parser<'_> {
    /// A span in the file `file`.
    fn span(&mut self, file: &Rc<SourceFile>, offset: usize) -> Span {
        file.cursor.borrow_mut().span(&file.text, offset)
    }

    /// A message's span, or — for a file other than the one being parsed — its location
    /// written into the message.
    fn place(&mut self, lex: &Lexer, offset: usize, msg: String) -> (Option<Span>, String) {
        let span = self.span(&lex.file, offset);
        if Rc::ptr_eq(&lex.file, &self.main_text) {
            (Some(span), msg)
        } else {
            (
                None,
                format!("{}:{}:{}: {msg}", lex.file.name, span.line, span.col),
            )
        }
    }

    fn fail(&mut self, lex: &Lexer, offset: usize, msg: impl Into<String>) {
        if self.fatal.is_none() {
            let (span, msg) = self.place(lex, offset, msg.into());
            self.fatal = Some(Diagnostic::error(span, msg));
        }
    }

    fn warn(&mut self, lex: &Lexer, offset: usize, msg: impl Into<String>) {
        let (span, msg) = self.place(lex, offset, msg.into());
        self.scene.warn(span, msg);
    }

    fn tok(&mut self, lex: &mut Lexer) -> PResult<(Tok, usize, usize)> {
        match lex.next() {
            Ok(t) => Ok(t),
            Err((off, msg)) => {
                self.fail(lex, off, msg);
                Err(())
            }
        }
    }

    fn peek(&mut self, lex: &mut Lexer) -> PResult<(Tok, usize, usize)> {
        match lex.peek() {
            Ok(t) => Ok(t),
            Err((off, msg)) => {
                self.fail(lex, off, msg);
                Err(())
            }
        }
    }

    fn expect(&mut self, lex: &mut Lexer, want: Tok, what: &str) -> PResult<(usize, usize)> {
        let (t, s, e) = self.tok(lex)?;
        if t != want {
            let found = describe(lex, t, s, e);
            self.fail(lex, s, format!("expected {what}, found {found}"));
            return Err(());
        }
        Ok((s, e))
    }

    fn stopped(&self) -> bool {
        self.fatal.is_some() || self.scene.failed()
    }

    fn parse_file(&mut self, file: &Rc<SourceFile>, container: &str) {
        let mut lex = Lexer::new(file.clone(), 0, file.text.len());
        let _ = self.statements(&mut lex, container, None, Tok::Eof);
    }

    /// Statements until `end` (Eof or `}`), nodes going to `container`.
    fn statements(
        &mut self,
        lex: &mut Lexer,
        container: &str,
        bind: Option<&Bindings>,
        end: Tok,
    ) -> PResult<()> {
        loop {
            if self.stopped() {
                return Err(());
            }
            let (t, s, e) = self.peek(lex)?;
            if t == end {
                return Ok(());
            }
            match t {
                Tok::Eof => {
                    self.fail(lex, s, "unexpected end of file: `}` missing");
                    return Err(());
                }
                Tok::Ident => {
                    let word = lex.text(s, e).to_string();
                    match word.as_str() {
                        "PROTO" | "EXTERNPROTO" => {
                            lex.next().ok();
                            self.proto_decl(lex, word == "EXTERNPROTO")?;
                        }
                        "ROUTE" => {
                            lex.next().ok();
                            // ROUTE a.b TO c.d (identifiers with dots): four tokens.
                            self.skip_route(lex)?;
                        }
                        "PROFILE" | "COMPONENT" | "UNIT" | "META" | "IMPORT" | "EXPORT" => {
                            lex.next().ok();
                            self.skip_header_statement(lex, &word)?;
                        }
                        _ => self.node(lex, container, bind)?,
                    }
                }
                _ => {
                    let found = describe(lex, t, s, e);
                    self.fail(
                        lex,
                        s,
                        format!("expected a node, PROTO or ROUTE, found {found}"),
                    );
                    return Err(());
                }
            }
        }
    }

    fn skip_route(&mut self, lex: &mut Lexer) -> PResult<()> {
        // from-node . field TO to-node . field — dots split identifiers in our lexer.
        let mut seen_to = false;
        let mut count = 0;
        loop {
            let (t, s, e) = self.peek(lex)?;
            if t == Tok::Ident && lex.text(s, e) == "TO" {
                seen_to = true;
                lex.next().ok();
                continue;
            }
            // Identifiers and dots make up the route ends.
            if t == Tok::Num && lex.text(s, e).starts_with('.') || t == Tok::Ident {
                lex.next().ok();
                count += 1;
                if seen_to && count >= 4 {
                    return Ok(());
                }
                continue;
            }
            if !seen_to {
                self.fail(
                    lex,
                    s,
                    "malformed ROUTE: expected `ROUTE node.field TO node.field`",
                );
                return Err(());
            }
            return Ok(());
        }
    }

    /// PROFILE, COMPONENT, UNIT, META, IMPORT, EXPORT: X3D classic header and import
    /// statements, one line each (`COMPONENT HAnim:1`, `META "a" "b"`); skipped.
    fn skip_header_statement(&mut self, lex: &mut Lexer, _word: &str) -> PResult<()> {
        let b = lex.file.text.as_bytes();
        let mut in_str = false;
        while lex.pos < lex.end {
            match b[lex.pos] {
                b'"' => in_str = !in_str,
                b'\\' if in_str => lex.pos += 1,
                b'\n' | b'\r' if !in_str => break,
                _ => {}
            }
            lex.pos += 1;
        }
        Ok(())
    }

    /// `PROTO name [ interface ] { body }` or `EXTERNPROTO name [ interface ] urls`.
    fn proto_decl(&mut self, lex: &mut Lexer, external: bool) -> PResult<()> {
        let (s, e) = self.expect(lex, Tok::Ident, "a PROTO name")?;
        let name = lex.text(s, e).to_string();
        let decl_at = s;
        self.expect(lex, Tok::OpenList, "`[` to begin the PROTO interface")?;
        let mut fields = Vec::new();
        loop {
            let (t, s, e) = self.tok(lex)?;
            match t {
                Tok::CloseList => break,
                Tok::Ident => {
                    let access = lex.text(s, e).to_string();
                    let is_field = matches!(
                        access.as_str(),
                        "field" | "exposedField" | "initializeOnly" | "inputOutput"
                    );
                    let is_event = matches!(
                        access.as_str(),
                        "eventIn" | "eventOut" | "inputOnly" | "outputOnly"
                    );
                    if !is_field && !is_event {
                        self.fail(lex, s, format!("expected field, exposedField, eventIn or eventOut in the interface of PROTO {name}, found `{access}`"));
                        return Err(());
                    }
                    let (ts, te) = self.expect(lex, Tok::Ident, "a field type")?;
                    let ftype = lex.text(ts, te).to_string();
                    let (ns, ne) = self.expect(lex, Tok::Ident, "a field name")?;
                    let fname = lex.text(ns, ne).to_string();
                    let default = if is_field && !external {
                        Some(self.skip_value(lex, &ftype)?)
                    } else {
                        None
                    };
                    fields.push((fname, ftype, default));
                }
                Tok::Eof => {
                    self.fail(lex, s, format!("PROTO {name}: interface not closed"));
                    return Err(());
                }
                _ => {
                    let found = describe(lex, t, s, e);
                    self.fail(
                        lex,
                        s,
                        format!("PROTO {name}: unexpected {found} in the interface"),
                    );
                    return Err(());
                }
            }
        }
        let proto = if external {
            let urls = self.url_list(lex)?;
            self.resolve_externproto(lex, &name, &urls, decl_at, fields)
        } else {
            let (bs, _) = self.expect(lex, Tok::Open, "`{` to begin the PROTO body")?;
            let body_start = bs + 1;
            let body_end = self.skip_braces(lex, body_start)?;
            Proto {
                file: lex.file.clone(),
                default_spans: Vec::new(),
                fields,
                body: Some((body_start, body_end)),
            }
        };
        let mut proto = proto;
        let file = proto.file.clone();
        proto.default_spans = proto
            .fields
            .iter()
            .map(|f| f.2.map_or(Span::default(), |(ds, _)| self.span(&file, ds)))
            .collect();
        self.protos.insert(name, Rc::new(proto));
        Ok(())
    }

    /// After `{`: skips to the matching `}`; returns the offset of that `}`.
    fn skip_braces(&mut self, lex: &mut Lexer, from: usize) -> PResult<usize> {
        let mut depth = 1usize;
        loop {
            let (t, s, _) = self.tok(lex)?;
            match t {
                Tok::Open => depth += 1,
                Tok::Close => {
                    depth -= 1;
                    if depth == 0 {
                        return Ok(s);
                    }
                }
                Tok::Eof => {
                    self.fail(
                        lex,
                        from.saturating_sub(1),
                        "`{` not closed before end of file",
                    );
                    return Err(());
                }
                _ => {}
            }
        }
    }

    /// Skips one field value, returning its range (for PROTO defaults and IS bindings).
    fn skip_value(&mut self, lex: &mut Lexer, ftype: &str) -> PResult<(usize, usize)> {
        let (t, s, e) = self.peek(lex)?;
        match t {
            Tok::OpenList => {
                lex.next().ok();
                // Fast path for number lists: no string, comment or nested bracket before
                // the closing `]`.
                {
                    let b = &lex.file.text.as_bytes()[lex.pos..lex.end];
                    if let Some(k) = memchr::memchr3(b']', b'"', b'#', b) {
                        if b[k] == b']' && memchr::memchr2(b'[', b'{', &b[..k]).is_none() {
                            lex.pos += k + 1;
                            return Ok((s, lex.pos));
                        }
                    }
                }
                let mut depth = 1;
                loop {
                    let (t, ts, te) = self.tok(lex)?;
                    match t {
                        Tok::OpenList => depth += 1,
                        Tok::CloseList => {
                            depth -= 1;
                            if depth == 0 {
                                return Ok((s, te));
                            }
                        }
                        Tok::Eof => {
                            self.fail(lex, s, "`[` not closed before end of file");
                            return Err(());
                        }
                        _ => {
                            let _ = (ts, te);
                        }
                    }
                }
            }
            Tok::Ident => {
                let w = lex.text(s, e).to_string();
                let w = w.as_str();
                if matches!(w, "TRUE" | "FALSE" | "NULL") {
                    lex.next().ok();
                    return Ok((s, e));
                }
                if w == "USE" {
                    lex.next().ok();
                    let (_, ne) = self.expect(lex, Tok::Ident, "a name after USE")?;
                    return Ok((s, ne));
                }
                // A node: [DEF name] Type { ... }
                lex.next().ok();
                if w == "DEF" {
                    self.expect(lex, Tok::Ident, "a name after DEF")?;
                    self.expect(lex, Tok::Ident, "a node type")?;
                }
                let (bs, _) = self.expect(lex, Tok::Open, "`{`")?;
                let close = self.skip_braces(lex, bs + 1)?;
                Ok((s, close + 1))
            }
            Tok::Num | Tok::Str => {
                let mut end = e;
                let n = match ftype {
                    "SFVec2f" | "SFVec2d" => 2,
                    "SFVec3f" | "SFVec3d" | "SFColor" => 3,
                    "SFRotation" | "SFColorRGBA" | "SFVec4f" => 4,
                    "SFMatrix3f" => 9,
                    "SFMatrix4f" => 16,
                    "SFImage" | "" => usize::MAX,
                    _ => 1,
                };
                lex.next().ok();
                let mut k = 1;
                while k < n {
                    let (t, _, e2) = self.peek(lex)?;
                    if t != Tok::Num {
                        break;
                    }
                    lex.next().ok();
                    end = e2;
                    k += 1;
                }
                Ok((s, end))
            }
            _ => {
                let found = describe(lex, t, s, e);
                self.fail(
                    lex,
                    s,
                    format!("expected a field value of type {ftype}, found {found}"),
                );
                Err(())
            }
        }
    }

    fn url_list(&mut self, lex: &mut Lexer) -> PResult<Vec<String>> {
        let (t, s, e) = self.peek(lex)?;
        let range = match t {
            Tok::Str | Tok::OpenList => self.skip_value(lex, "MFString")?,
            _ => {
                let found = describe(lex, t, s, e);
                self.fail(lex, s, format!("expected a URL string, found {found}"));
                return Err(());
            }
        };
        Ok(crate::values::strings(lex.text(range.0, range.1)))
    }

    /// Finds an EXTERNPROTO's definition in a local file.
    fn resolve_externproto(
        &mut self,
        lex: &Lexer,
        name: &str,
        urls: &[String],
        at: usize,
        fields: Interface,
    ) -> Proto {
        for url in urls {
            let (path, frag) = match url.split_once('#') {
                Some((p, f)) => (p, f),
                None => (url.as_str(), name),
            };
            let Some(file) = self.local_file(path) else {
                continue;
            };
            let Some(src) = self.read_source(&file) else {
                continue;
            };
            // Parse the file's PROTO declarations only.
            let mut inner = Lexer::new(src.clone(), 0, src.text.len());
            let saved = std::mem::take(&mut self.protos);
            let mut found = None;
            while let Ok((t, s, e)) = inner.next() {
                if t == Tok::Eof {
                    break;
                }
                if t == Tok::Ident
                    && (inner.text(s, e) == "PROTO" || inner.text(s, e) == "EXTERNPROTO")
                {
                    let ext = inner.text(s, e) == "EXTERNPROTO";
                    if self.proto_decl(&mut inner, ext).is_err() {
                        self.fatal = None;
                        break;
                    }
                }
            }
            if let Some(p) = self.protos.get(frag) {
                found = Some((**p).clone());
            }
            self.protos = saved;
            if let Some(p) = found {
                return p;
            }
        }
        let hanim = HANIM_PROTOS.contains(&name);
        let list = urls
            .iter()
            .map(|u| format!("\"{u}\""))
            .collect::<Vec<_>>()
            .join(" ");
        let note = if hanim {
            "; read as the H-Anim node of that name"
        } else {
            "; its instances are skipped"
        };
        let lex2 = lex.clone();
        self.warn(
            &lex2,
            at,
            format!("EXTERNPROTO {name}: none of {list} could be found{note}"),
        );
        Proto {
            file: lex.file.clone(),
            default_spans: Vec::new(),
            fields,
            body: None,
        }
    }

    fn local_file(&self, url: &str) -> Option<PathBuf> {
        crate::local_file(self.base_dir.as_deref(), url)
    }

    fn read_source(&mut self, path: &Path) -> Option<Rc<SourceFile>> {
        let mut w = Vec::new();
        let f = crate::read_file(path, &mut w).ok()?;
        Some(Rc::new(SourceFile {
            text: Arc::new(f.text),
            name: path.display().to_string(),
            cursor: Default::default(),
        }))
    }

    /// `[DEF name] Type { body }` or `USE name`.
    fn node(&mut self, lex: &mut Lexer, container: &str, bind: Option<&Bindings>) -> PResult<()> {
        let (_, s, e) = self.tok(lex)?;
        let mut word = lex.text(s, e).to_string();
        let span = self.span(&lex.file, s);
        if word == "USE" {
            let (ns, ne) = self.expect(lex, Tok::Ident, "a name after USE")?;
            let name = lex.text(ns, ne).to_string();
            self.scene.use_node(&name, Some(container), span);
            return Ok(());
        }
        if word == "NULL" {
            return Ok(());
        }
        let mut def = None;
        if word == "DEF" {
            let (ns, ne) = self.expect(lex, Tok::Ident, "a name after DEF")?;
            def = Some(lex.text(ns, ne).to_string());
            let (ts, te) = self.expect(lex, Tok::Ident, "a node type after the DEF name")?;
            word = lex.text(ts, te).to_string();
        }
        self.depth += 1;
        if self.depth > self.max_depth {
            self.fail(
                lex,
                s,
                format!("nodes nested more than {} deep", self.max_depth),
            );
            return Err(());
        }
        let r = self.node_body(lex, &word, def.as_deref(), container, span, bind);
        self.depth -= 1;
        r
    }

    fn node_body(
        &mut self,
        lex: &mut Lexer,
        type_name: &str,
        def: Option<&str>,
        container: &str,
        span: Span,
        bind: Option<&Bindings>,
    ) -> PResult<()> {
        let (bs, _) = self.expect(lex, Tok::Open, &format!("`{{` after {type_name}"))?;
        let proto = self.protos.get(type_name).cloned();
        if let Some(proto) = proto.filter(|_| !HANIM_PROTOS.contains(&type_name)) {
            return self.proto_instance(lex, type_name, &proto, def, container, span, bind);
        }
        if type_name == "Inline" {
            return self.inline(lex, def, container, span, bind);
        }
        self.scene.start(type_name, def, Some(container), span);
        let given = self.fields(lex, type_name, bind)?;
        // H-Anim PROTOs: declared defaults for fields the instance leaves out.
        if let Some(proto) = self.protos.get(type_name).cloned() {
            for (fname, _, default) in &proto.fields {
                if given.contains(fname) {
                    continue;
                }
                if let Some((ds, de)) = default {
                    let text = &proto.file.text[*ds..*de];
                    if !text.trim_start().starts_with('[') || !text.contains('{') {
                        let k = proto.fields.iter().position(|f| &f.0 == fname).unwrap_or(0);
                        let span = proto.default_spans.get(k).copied().unwrap_or_default();
                        self.scene.field(
                            fname,
                            FieldText::Shared(proto.file.text.clone(), *ds, *de),
                            span,
                        );
                    }
                }
            }
        }
        let _ = bs;
        self.scene.end();
        Ok(())
    }

    /// Field statements of a node body until `}`; returns the names given.
    fn fields(
        &mut self,
        lex: &mut Lexer,
        type_name: &str,
        bind: Option<&Bindings>,
    ) -> PResult<Vec<String>> {
        let mut given = Vec::new();
        loop {
            if self.stopped() {
                return Err(());
            }
            let (t, s, e) = self.tok(lex)?;
            match t {
                Tok::Close => return Ok(given),
                Tok::Ident => {
                    let name = lex.text(s, e).to_string();
                    match name.as_str() {
                        "PROTO" | "EXTERNPROTO" => {
                            self.proto_decl(lex, name == "EXTERNPROTO")?;
                            continue;
                        }
                        "ROUTE" => {
                            self.skip_route(lex)?;
                            continue;
                        }
                        // Script (and X3D) interface declarations inside a node body.
                        "eventIn" | "eventOut" | "field" | "exposedField" | "inputOnly"
                        | "outputOnly" | "initializeOnly" | "inputOutput" => {
                            let (ts, te) = self.expect(lex, Tok::Ident, "a field type")?;
                            let ftype = lex.text(ts, te).to_string();
                            self.expect(lex, Tok::Ident, "a field name")?;
                            let (nt, ns, ne) = self.peek(lex)?;
                            if nt == Tok::Ident && lex.text(ns, ne) == "IS" {
                                lex.next().ok();
                                self.expect(lex, Tok::Ident, "a PROTO field name after IS")?;
                            } else if matches!(
                                name.as_str(),
                                "field" | "exposedField" | "initializeOnly" | "inputOutput"
                            ) {
                                self.skip_value(lex, &ftype)?;
                            }
                            continue;
                        }
                        _ => {}
                    }
                    self.field_value(lex, type_name, &name, s, bind)?;
                    given.push(name);
                }
                Tok::Eof => {
                    self.fail(
                        lex,
                        s,
                        format!("{type_name} not closed: `}}` missing before end of file"),
                    );
                    return Err(());
                }
                _ => {
                    let found = describe(lex, t, s, e);
                    self.fail(
                        lex,
                        s,
                        format!("expected a field name or `}}` in {type_name}, found {found}"),
                    );
                    return Err(());
                }
            }
        }
    }

    /// The value of field `name` (already read) of the current node.
    fn field_value(
        &mut self,
        lex: &mut Lexer,
        type_name: &str,
        name: &str,
        name_at: usize,
        bind: Option<&Bindings>,
    ) -> PResult<()> {
        let (t, s, e) = self.peek(lex)?;
        // `NaN` and `inf` are words to the lexer but numbers to the writer: read them as
        // part of the value, which then fails its finiteness check with a clear warning.
        let t = if t == Tok::Ident && non_finite_word(lex.text(s, e)) {
            Tok::Num
        } else {
            t
        };
        match t {
            Tok::Ident => {
                let w = lex.text(s, e);
                match w {
                    "IS" => {
                        lex.next().ok();
                        let (ps, pe) =
                            self.expect(lex, Tok::Ident, "a PROTO field name after IS")?;
                        let pname = lex.text(ps, pe).to_string();
                        let Some(bind) = bind else {
                            self.fail(lex, s, "IS outside a PROTO body");
                            return Err(());
                        };
                        if let Some((file, vs, ve)) = bind.get(&pname).cloned() {
                            let mut sub = Lexer::new(file, vs, ve);
                            // The bound value belongs to the instance's scope.
                            self.field_value(&mut sub, type_name, name, vs, None)?;
                        }
                        Ok(())
                    }
                    "TRUE" | "FALSE" => {
                        lex.next().ok();
                        let span = self.span(&lex.file, s);
                        let v = lex.text(s, e).to_string();
                        self.scene.field(name, FieldText::Owned(v), span);
                        Ok(())
                    }
                    "NULL" => {
                        lex.next().ok();
                        Ok(())
                    }
                    _ => {
                        // A node (SFNode): [DEF n] Type { } or USE n.
                        let mut look = lex.clone();
                        let _ = look.next();
                        let next = look.peek().ok();
                        let is_node =
                            matches!(w, "DEF" | "USE") || matches!(next, Some((Tok::Open, _, _)));
                        if is_node {
                            self.node(lex, name, bind)
                        } else {
                            self.fail(
                                lex,
                                s,
                                format!(
                                    "field {name} of {type_name}: expected a value, found `{w}`"
                                ),
                            );
                            Err(())
                        }
                    }
                }
            }
            Tok::OpenList => {
                // MF value: nodes, or numbers/strings/booleans.
                let mut look = lex.clone();
                let _ = look.next();
                let first = look.peek().ok();
                let nodes = match first {
                    Some((Tok::Ident, fs, fe)) => !matches!(look.text(fs, fe), "TRUE" | "FALSE"),
                    _ => false,
                };
                if nodes {
                    lex.next().ok();
                    loop {
                        let (t, s2, e2) = self.peek(lex)?;
                        match t {
                            Tok::CloseList => {
                                lex.next().ok();
                                return Ok(());
                            }
                            Tok::Ident => {
                                let w2 = lex.text(s2, e2).to_string();
                                let w2 = w2.as_str();
                                if matches!(w2, "PROTO" | "EXTERNPROTO" | "ROUTE") {
                                    // Not allowed here, but some exporters write it.
                                    lex.next().ok();
                                    if w2 == "ROUTE" {
                                        self.skip_route(lex)?;
                                    } else {
                                        self.proto_decl(lex, w2 == "EXTERNPROTO")?;
                                    }
                                } else {
                                    self.node(lex, name, bind)?;
                                }
                            }
                            Tok::Eof => {
                                self.fail(
                                    lex,
                                    s,
                                    format!("field {name}: `[` not closed before end of file"),
                                );
                                return Err(());
                            }
                            _ => {
                                let found = describe(lex, t, s2, e2);
                                self.fail(lex, s2, format!("field {name} of {type_name}: expected a node or `]`, found {found}"));
                                return Err(());
                            }
                        }
                        if self.stopped() {
                            return Err(());
                        }
                    }
                } else {
                    let (vs, ve) = self.skip_value(lex, "MF")?;
                    let span = self.span(&lex.file, vs);
                    self.scene
                        .field(name, FieldText::Shared(lex.file.text.clone(), vs, ve), span);
                    Ok(())
                }
            }
            Tok::Num | Tok::Str => {
                // Consecutive numbers (or one string): the SF value.
                let first = t;
                lex.next().ok();
                let mut end = e;
                if first == Tok::Num {
                    loop {
                        let (t2, s2, e2) = self.peek(lex)?;
                        if t2 != Tok::Num
                            && !(t2 == Tok::Ident && non_finite_word(lex.text(s2, e2)))
                        {
                            break;
                        }
                        lex.next().ok();
                        end = e2;
                    }
                }
                let span = self.span(&lex.file, s);
                self.scene
                    .field(name, FieldText::Shared(lex.file.text.clone(), s, end), span);
                Ok(())
            }
            _ => {
                let found = describe(lex, t, s, e);
                let _ = name_at;
                self.fail(
                    lex,
                    s,
                    format!("field {name} of {type_name}: expected a value, found {found}"),
                );
                Err(())
            }
        }
    }

    /// A PROTO instance: the first node of the body, parsed with IS bound to the instance's
    /// field values (or the declared defaults).
    #[allow(clippy::too_many_arguments)]
    fn proto_instance(
        &mut self,
        lex: &mut Lexer,
        type_name: &str,
        proto: &Rc<Proto>,
        def: Option<&str>,
        container: &str,
        span: Span,
        _outer: Option<&Bindings>,
    ) -> PResult<()> {
        // Collect the instance's field values as ranges.
        let mut bind: Bindings = HashMap::new();
        loop {
            let (t, s, e) = self.tok(lex)?;
            match t {
                Tok::Close => break,
                Tok::Ident => {
                    let fname = lex.text(s, e).to_string();
                    let (vt, vs, ve) = self.peek(lex)?;
                    if vt == Tok::Ident && lex.text(vs, ve) == "IS" {
                        // Nested PROTO: IS inside an instance in another PROTO body.
                        lex.next().ok();
                        let (ps, pe) =
                            self.expect(lex, Tok::Ident, "a PROTO field name after IS")?;
                        if let Some(outer) = _outer {
                            if let Some(v) = outer.get(lex.text(ps, pe)) {
                                bind.insert(fname, v.clone());
                            }
                        }
                        continue;
                    }
                    let ftype = proto
                        .fields
                        .iter()
                        .find(|f| f.0 == fname)
                        .map(|f| f.1.clone())
                        .unwrap_or_default();
                    let r = self.skip_value(lex, &ftype)?;
                    bind.insert(fname, (lex.file.clone(), r.0, r.1));
                }
                Tok::Eof => {
                    self.fail(lex, s, format!("{type_name} not closed: `}}` missing"));
                    return Err(());
                }
                _ => {
                    let found = describe(lex, t, s, e);
                    self.fail(
                        lex,
                        s,
                        format!("expected a field of PROTO {type_name} or `}}`, found {found}"),
                    );
                    return Err(());
                }
            }
        }
        let Some((bs, be)) = proto.body else {
            return Ok(()); // unresolved EXTERNPROTO, already warned
        };
        for (fname, _, default) in &proto.fields {
            if !bind.contains_key(fname) {
                if let Some((ds, de)) = default {
                    bind.insert(fname.clone(), (proto.file.clone(), *ds, *de));
                }
            }
        }
        self.proto_depth += 1;
        if self.proto_depth > 64 {
            self.fail(
                lex,
                span.offset,
                format!("PROTO {type_name} expands itself (recursion deeper than 64)"),
            );
            return Err(());
        }
        // Wrap the body's first node in a group carrying the DEF, so USE of the instance
        // repeats it.
        self.scene.start("Group", def, Some(container), span);
        let mut body = Lexer::new(proto.file.clone(), bs, be);
        let mut first = true;
        let result = loop {
            if self.stopped() {
                break Err(());
            }
            let (t, s, e) = match self.peek(&mut body) {
                Ok(t) => t,
                Err(()) => break Err(()),
            };
            if t == Tok::Eof {
                break Ok(());
            }
            if t == Tok::Ident && matches!(body.text(s, e), "PROTO" | "EXTERNPROTO" | "ROUTE") {
                body.next().ok();
                let w = body.text(s, e).to_string();
                let r = if w == "ROUTE" {
                    self.skip_route(&mut body)
                } else {
                    self.proto_decl(&mut body, w == "EXTERNPROTO")
                };
                if r.is_err() {
                    break Err(());
                }
                continue;
            }
            if first {
                first = false;
                if self.node(&mut body, "children", Some(&bind)).is_err() {
                    break Err(());
                }
            } else {
                // Only the first node of a PROTO body is rendered (ISO/IEC 14772-1 4.8.3).
                self.scene.start("WorldInfo", None, Some("children"), span);
                let r = self.node(&mut body, "children", Some(&bind));
                self.scene.end();
                if r.is_err() {
                    break Err(());
                }
            }
        };
        self.scene.end();
        self.proto_depth -= 1;
        result
    }

    /// `Inline { url [...] }`: the first local file that loads is read in place.
    fn inline(
        &mut self,
        lex: &mut Lexer,
        def: Option<&str>,
        container: &str,
        span: Span,
        bind: Option<&Bindings>,
    ) -> PResult<()> {
        let mut urls = Vec::new();
        loop {
            let (t, s, e) = self.tok(lex)?;
            match t {
                Tok::Close => break,
                Tok::Ident => {
                    let fname = lex.text(s, e).to_string();
                    let (vt, vs, ve) = self.peek(lex)?;
                    let range = if vt == Tok::Ident && lex.text(vs, ve) == "IS" {
                        lex.next().ok();
                        let (ps, pe) = self.expect(lex, Tok::Ident, "a PROTO field name")?;
                        let p = lex.text(ps, pe).to_string();
                        bind.and_then(|b| b.get(&p))
                            .map(|(f, a, b)| (f.clone(), *a, *b))
                    } else {
                        let r = self.skip_value(lex, "")?;
                        Some((lex.file.clone(), r.0, r.1))
                    };
                    if fname == "url" {
                        if let Some((f, a, b)) = range {
                            urls = crate::values::strings(&f.text[a..b]);
                        }
                    }
                }
                _ => {
                    let found = describe(lex, t, s, e);
                    self.fail(
                        lex,
                        s,
                        format!("expected a field of Inline or `}}`, found {found}"),
                    );
                    return Err(());
                }
            }
        }
        self.scene.start("Group", def, Some(container), span);
        let mut loaded = false;
        for u in &urls {
            let Some(path) = self.local_file(u) else {
                continue;
            };
            match crate::inline_file(self.scene, &path, &mut self.inline_stack) {
                Ok(()) => {
                    loaded = true;
                    break;
                }
                Err(why) => {
                    let lex2 = lex.clone();
                    self.warn(&lex2, span.offset, format!("Inline \"{u}\": {why}"));
                    loaded = true;
                    break;
                }
            }
        }
        if !loaded && self.fatal.is_none() {
            let list = urls
                .iter()
                .map(|u| format!("\"{u}\""))
                .collect::<Vec<_>>()
                .join(" ");
            let lex2 = lex.clone();
            self.warn(
                &lex2,
                span.offset,
                format!(
                    "Inline {}could not be loaded; the rest of the file loads without it",
                    if list.is_empty() {
                        String::new()
                    } else {
                        format!("{list} ")
                    }
                ),
            );
        }
        self.scene.end();
        Ok(())
    }
}

fn describe(lex: &Lexer, t: Tok, s: usize, e: usize) -> String {
    match t {
        Tok::Open => "`{`".into(),
        Tok::Close => "`}`".into(),
        Tok::OpenList => "`[`".into(),
        Tok::CloseList => "`]`".into(),
        Tok::Eof => "the end of the file".into(),
        _ => {
            let text: String = lex.text(s, e).chars().take(40).collect();
            format!("`{text}`")
        }
    }
}

/// Words a writer may have meant as a non-finite number (`0 NaN 0`).
fn non_finite_word(w: &str) -> bool {
    ["nan", "inf", "infinity"]
        .iter()
        .any(|n| w.eq_ignore_ascii_case(n))
}
