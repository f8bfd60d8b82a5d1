//! The SignSTEP notation (Fourie 2006, §4.2 and Appendix A), parsed with a streaming XML
//! reader: no document tree is kept, only the [`Score`] being built.
//!
//! Semantics where the thesis is silent are documented in `docs/signstep.md`.

use crate::score::{Action, ActionKind, Block, Library, NamedAction, Node, Score, Turn, TurnMode};
use crate::NotationParser;
use diag::{Diagnostic, Diagnostics, LineTracker, Span};
use hanim::{JointId, Vec3};
use std::borrow::Cow;
use xml::Token;

/// The SignSTEP parser.
#[derive(Clone, Copy, Debug, Default)]
pub struct SignStep;

/// Resource limits of the parser; the defaults are generous for real scripts and keep
/// hostile ones from exhausting memory or the stack.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Largest accepted input, in bytes.
    pub max_bytes: usize,
    /// Deepest element nesting (`signstep` itself is depth 1).
    pub max_depth: usize,
    /// Most actions (`turn`, `trans`, `hold`) in one file.
    pub max_actions: usize,
    /// Most diagnostics reported before giving up.
    pub max_diagnostics: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_bytes: 256 << 20,
            max_depth: 128,
            max_actions: 5_000_000,
            max_diagnostics: 100,
        }
    }
}

/// Largest accepted `|angle|`: one full revolution.  No joint turns further in one action.
pub const MAX_ANGLE: f32 = std::f32::consts::TAU;
/// Largest accepted translation distance in metres.
pub const MAX_DISTANCE: f32 = 10.0;
/// Longest accepted action, in seconds.
pub const MAX_DURATION: f64 = 3600.0;
/// Seconds per beat accepted by `set_tempo`.
pub const TEMPO_RANGE: (f64, f64) = (0.001, 60.0);

/// A number for a message: plain where short, in exponent form where huge or tiny
/// (`1e300`, not 301 digits).
fn fmt_num(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Body-part names of the thesis DTD that are not H-Anim names: `humanoid` (the whole
/// body, moved at its root) and the two-joint neck of H-Anim LOA 2 (`vc4` below, `vc2`
/// above).
pub fn dtd_joint(name: &str) -> Option<JointId> {
    let h_anim = match name {
        "humanoid" => "humanoid_root",
        "lower_neck" => "vc4",
        "upper_neck" => "vc2",
        _ => return None,
    };
    JointId::from_name(h_anim)
}

/// Beats per `<speed value>` word.
pub fn speed_beats(word: &str) -> Option<f64> {
    Some(match word {
        "very_fast" => 0.25,
        "fast" => 0.5,
        "intermedia" => 1.0,
        "slow" => 2.0,
        "very_slow" => 4.0,
        _ => return None,
    })
}

impl NotationParser for SignStep {
    fn name(&self) -> &'static str {
        "signstep"
    }

    fn extensions(&self) -> &'static [&'static str] {
        &[".signstep.xml", ".signstep", ".step.xml"]
    }

    fn recognises(&self, text: &str) -> bool {
        // The root element is <signstep>; look past the prolog and comments.
        // The first 4 KiB, cut at a character boundary.
        let mut n = text.len().min(4096);
        while !text.is_char_boundary(n) {
            n -= 1;
        }
        let head = &text[..n];
        let mut rest = head.trim_start_matches('\u{feff}');
        loop {
            rest = rest.trim_start();
            if let Some(r) = rest.strip_prefix("<?") {
                match r.find("?>") {
                    Some(e) => rest = &r[e + 2..],
                    None => return false,
                }
            } else if let Some(r) = rest.strip_prefix("<!--") {
                match r.find("-->") {
                    Some(e) => rest = &r[e + 3..],
                    None => return false,
                }
            } else if let Some(r) = rest.strip_prefix("<!DOCTYPE") {
                match r.find('>') {
                    Some(e) => rest = &r[e + 1..],
                    None => return false,
                }
            } else {
                return rest.starts_with("<signstep")
                    && rest[9..].starts_with(|c: char| c.is_whitespace() || c == '>' || c == '/');
            }
        }
    }

    fn parse(&self, source_name: &str, text: &str) -> Result<Score, Diagnostics> {
        parse_with_limits(source_name, text, Limits::default())
    }
}

/// Parses SignSTEP with explicit resource limits.
pub fn parse_with_limits(
    source_name: &str,
    text: &str,
    limits: Limits,
) -> Result<Score, Diagnostics> {
    parse_split(source_name, text, limits, None)
}

/// Parses as [`parse_with_limits`] on the calling thread alone, whatever the file's size:
/// for benchmarks, which compare the two.
#[doc(hidden)]
pub fn parse_one_thread(
    source_name: &str,
    text: &str,
    limits: Limits,
) -> Result<Score, Diagnostics> {
    // (No split point lies past the end.)
    parse_split(source_name, text, limits, Some(usize::MAX))
}

/// Parses as [`parse_with_limits`], read on two threads split at the first action, block
/// or leaf from byte `from` on, whatever the file's size or the machine's cores: for
/// tests and fuzzing, which compare it with reading on one thread.  `None` when the file
/// would not be split there.
#[doc(hidden)]
pub fn parse_split_from(
    source_name: &str,
    text: &str,
    limits: Limits,
    from: usize,
) -> Option<Result<Score, Diagnostics>> {
    split_point_from(text, from)?;
    Some(parse_split(source_name, text, limits, Some(from)))
}

/// The parse, split where [`split_point`] says (`None`) or from byte `from` on.
fn parse_split(
    source_name: &str,
    text: &str,
    limits: Limits,
    split_from: Option<usize>,
) -> Result<Score, Diagnostics> {
    if text.len() > limits.max_bytes {
        return Err(Diagnostic::error(
            Span::new(0, 1, 1),
            format!(
                "file is {} bytes, more than the limit of {} bytes for a SignSTEP script",
                text.len(),
                limits.max_bytes
            ),
        )
        .into());
    }
    let mut p = Parser::new(source_name, text, limits);
    p.split_from = split_from;
    p.run();
    p.finish()
}

/// What an open element is building.
enum Frame {
    Signstep {
        seen_library: bool,
        seen_head: bool,
    },
    Head {
        world: bool,
        start: bool,
    },
    Library(Library, f64, bool),
    Action {
        name: Option<String>,
        span: Span,
        body: Option<Node>,
        tempo: f64,
        any_child: bool,
    },
    Block {
        par: bool,
        children: Vec<Node>,
        span: Span,
        tempo: f64,
        any_child: bool,
    },
    Leaf(LeafBuilder),
    /// An element whose content is already reported as wrong; its children are skipped.
    Skip,
    /// `speed`, `time`, `rotation`, `dir`, `world`, `start`, `set_tempo`: must be empty.
    Empty(&'static str),
    /// Reading a part of the file on another thread (see [`Part`]): an element opened
    /// before the part, or one whose tags the main reader reads itself.
    Outer(Outer),
}

/// What an [`Frame::Outer`] element is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Outer {
    Signstep,
    Library,
    Action,
    /// An `action`, `seq` or `par` opened before the part.
    ActionOrBlock,
}

/// Scripts shorter than this are read on one thread.
const SPLIT_FROM: usize = 1 << 20;

/// What the reader of the second half of a file (on another thread) hands the main
/// reader, in document order: whole elements to attach, and the tags of the elements
/// around them, which the main reader reads itself.
enum Event {
    /// A whole `seq`, `par`, `turn`, `trans` or `hold` (from byte `start` to `end`) for the
    /// element it stands in, with the actions it holds and how deep its elements nest.
    Node {
        node: Node,
        start: usize,
        end: usize,
        leaves: usize,
        depth: usize,
    },
    /// A start or end tag (bytes `start..end`) of a library, an action or an element
    /// opened before the part.
    Tag { start: usize, end: usize },
}

/// The state of a reader of a part of the file (see [`read_part`]).
#[derive(Default)]
struct Part {
    events: Vec<Event>,
    /// The element being read whole: where it starts, the actions counted then, and the
    /// stack's length before it.
    child: (usize, usize, usize),
    /// The deepest the stack has been since.
    deepest: usize,
    /// Something the part does not read was met: the main reader goes on from the last
    /// event.
    stop: bool,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum LeafKind {
    Turn,
    Trans,
    Hold,
}

impl LeafKind {
    fn tag(self) -> &'static str {
        match self {
            LeafKind::Turn => "turn",
            LeafKind::Trans => "trans",
            LeafKind::Hold => "hold",
        }
    }
}

struct LeafBuilder {
    kind: LeafKind,
    span: Span,
    joint: Option<JointId>,
    joint_ok: bool,
    mode: TurnMode,
    duration: Option<f64>,
    timing_seen: bool,
    /// (axis, amount) from `rotation` or `dir`.
    motion: Option<(Vec3, f32)>,
    motion_seen: bool,
    tempo: f64,
}

struct Parser<'a> {
    source_name: &'a str,
    text: &'a str,
    limits: Limits,
    lines: LineTracker<'a>,
    stack: Vec<Frame>,
    libraries: Vec<Library>,
    world: Option<String>,
    start: Option<(String, Option<String>, Span)>,
    head_tempo: f64,
    errors: Vec<Diagnostic>,
    warnings: Vec<Diagnostic>,
    actions: usize,
    fatal: bool,
    root_seen: bool,
    /// Reused attribute buffer (one allocation for the whole parse).
    attr_buf: Vec<Attr<'a>>,
    /// Where the tokenizer stands after the token being handled.
    cur_end: usize,
    /// Reading a part of the file on another thread.
    part: Option<Part>,
    /// Split the file from this byte on, whatever its size (for tests and benchmarks).
    split_from: Option<usize>,
}

impl<'a> Parser<'a> {
    fn new(source_name: &'a str, text: &'a str, limits: Limits) -> Self {
        Parser {
            source_name,
            text,
            limits,
            lines: LineTracker::new(text),
            stack: Vec::new(),
            libraries: Vec::new(),
            world: None,
            start: None,
            head_tempo: 1.0,
            errors: Vec::new(),
            warnings: Vec::new(),
            actions: 0,
            fatal: false,
            root_seen: false,
            attr_buf: Vec::new(),
            cur_end: 0,
            part: None,
            split_from: None,
        }
    }

    fn span(&mut self, offset: usize) -> Span {
        self.lines.span(offset)
    }

    fn error(&mut self, span: Span, msg: impl Into<String>) -> &mut Diagnostic {
        self.errors.push(Diagnostic::error(span, msg));
        if self.errors.len() >= self.limits.max_diagnostics {
            self.fatal = true;
        }
        self.errors.last_mut().unwrap()
    }

    fn error_at(&mut self, offset: usize, msg: impl Into<String>) -> &mut Diagnostic {
        let span = self.span(offset);
        self.error(span, msg)
    }

    fn warn(&mut self, span: Span, msg: impl Into<String>) {
        if self.warnings.len() < self.limits.max_diagnostics {
            self.warnings.push(Diagnostic::warning(span, msg));
        }
    }

    fn run(&mut self) {
        let limits = xml::Limits {
            max_depth: self.limits.max_depth + 1,
            ..Default::default()
        };
        let mut tokens = xml::Tokenizer::with_limits(self.text, limits);
        let split = match self.split_from {
            Some(from) => split_point_from(self.text, from),
            None => split_point(self.text),
        };
        match split {
            Some((at, base)) => self.run_split(&mut tokens, limits, at, base),
            None => while self.read_one(&mut tokens) {},
        }
    }

    /// Reads the file with its second half, from `at` (a start tag in an element of kind
    /// `base`), read on another thread at the same time.  The other thread starts once
    /// the head is read (the tempo is known); when this reader reaches `at` between two
    /// tokens, in an element of that kind, it stops the other and takes over what that
    /// has read so far ([`Self::replay`]); otherwise it reads on alone, as it does from
    /// wherever the other stopped.  The result is the same as reading on one thread,
    /// diagnostics included: the other stops at the first thing it would have to report,
    /// and the main reader reads that itself.
    fn run_split(
        &mut self,
        tokens: &mut xml::Tokenizer<'a>,
        xml_limits: xml::Limits,
        at: usize,
        base: Outer,
    ) {
        let (name, text, limits) = (self.source_name, self.text, self.limits);
        let cancel = std::sync::atomic::AtomicBool::new(false);
        std::thread::scope(|scope| {
            let mut part = None;
            let mut spawned = false;
            loop {
                let pos = tokens.position();
                if !spawned && pos < at && matches!(self.stack.last(), Some(Frame::Library(..))) {
                    spawned = true;
                    let (tempo, cancel) = (self.head_tempo, &cancel);
                    // (A thread that cannot be started leaves the file to this one.)
                    part = std::thread::Builder::new()
                        .spawn_scoped(scope, move || {
                            read_part(name, text, limits, xml_limits, at, base, tempo, cancel)
                        })
                        .ok();
                }
                if pos >= at {
                    if let Some(h) = part.take() {
                        // The other stops where it is (within 256 tokens): this reader
                        // takes what it has read and reads the rest itself, so a second
                        // core busy elsewhere never makes the whole slower than one.
                        cancel.store(true, std::sync::atomic::Ordering::Relaxed);
                        if let (true, Ok(events)) = (pos == at, h.join()) {
                            self.replay(events, tokens, base);
                        }
                    }
                }
                if !self.read_one(tokens) {
                    break;
                }
            }
            cancel.store(true, std::sync::atomic::Ordering::Relaxed);
        });
    }

    /// Takes over what the reader of the second half read: its events in order, while
    /// this reader's state admits them (else it reads on from there itself).
    fn replay(&mut self, events: Vec<Event>, tokens: &mut xml::Tokenizer<'a>, base: Outer) {
        let fits = matches!(
            (base, self.stack.last()),
            (Outer::Library, Some(Frame::Library(..)))
                | (
                    Outer::ActionOrBlock,
                    Some(Frame::Action { .. } | Frame::Block { .. })
                )
        );
        if !fits {
            return;
        }
        for e in events {
            if self.fatal {
                return;
            }
            match e {
                Event::Node {
                    node,
                    start,
                    end,
                    leaves,
                    depth,
                } => {
                    let fits = matches!(
                        self.stack.last(),
                        Some(Frame::Action { .. } | Frame::Block { .. })
                    ) && self.stack.len() + depth <= self.limits.max_depth
                        && self.actions + leaves <= self.limits.max_actions;
                    if !fits {
                        tokens.seek(start);
                        return;
                    }
                    if let Some(Frame::Action { any_child, .. } | Frame::Block { any_child, .. }) =
                        self.stack.last_mut()
                    {
                        *any_child = true;
                    }
                    self.actions += leaves;
                    self.attach(node);
                    tokens.seek(end);
                }
                Event::Tag { start, end } => {
                    tokens.seek(start);
                    if !self.read_one(tokens) {
                        return;
                    }
                    debug_assert!(tokens.position() == end || self.fatal);
                }
            }
        }
    }

    /// Reads and handles one token; false at the end of the file or after a fatal error.
    fn read_one(&mut self, tokens: &mut xml::Tokenizer<'a>) -> bool {
        if self.fatal {
            return false;
        }
        let token = match tokens.next() {
            Some(Ok(t)) => t,
            Some(Err(e)) => {
                self.error_at(e.offset, format!("malformed XML: {}", e.message));
                self.fatal = true;
                return false;
            }
            None => {
                if !self.root_seen {
                    self.error_at(
                        self.text.len(),
                        "no <signstep> element: this is not a SignSTEP script",
                    );
                }
                return false;
            }
        };
        self.cur_end = tokens.position();
        match token {
            Token::Start(tag) => self.open(&tag),
            Token::End { offset, .. } => self.close(offset),
            Token::Text { text, offset } => {
                if let Some(skip) = text.bytes().position(|b| !b.is_ascii_whitespace()) {
                    let span = self.span(offset + skip);
                    self.unexpected_text(span);
                }
            }
            Token::CData { offset, .. } => {
                let span = self.span(offset);
                self.unexpected_text(span);
            }
            Token::DocType {
                internal_subset,
                offset,
            } => {
                if internal_subset.is_some_and(|s| s.contains("<!ENTITY")) {
                    let span = self.span(offset);
                    self.warn(
                        span,
                        "entity declarations in the DOCTYPE are ignored; only the five \
                         predefined XML entities and character references are understood",
                    );
                }
            }
            Token::Comment { .. } | Token::Pi { .. } => {}
        }
        true
    }

    /// A start tag in a part read on another thread: libraries and actions are left to
    /// the main reader (their tags become events), elements it cannot read stop it.
    /// Whether the tag was handled here.
    fn open_in_part(&mut self, tag: &xml::StartTag<'a>) -> bool {
        let outer = match self.stack.last() {
            Some(Frame::Outer(o)) => Some(*o),
            _ => None,
        };
        let name = tag.name;
        let Some(part) = self.part.as_mut() else {
            return false;
        };
        match (name, outer) {
            ("set_tempo" | "signstep" | "head" | "world" | "start", _) => part.stop = true,
            ("library", Some(Outer::Signstep)) | ("action", Some(Outer::Library)) => {
                part.events.push(Event::Tag {
                    start: tag.offset,
                    end: self.cur_end,
                });
                if !tag.empty {
                    let kind = if name == "library" {
                        Outer::Library
                    } else {
                        Outer::Action
                    };
                    self.stack.push(Frame::Outer(kind));
                }
            }
            (
                "seq" | "par" | "turn" | "trans" | "hold",
                Some(Outer::Action | Outer::ActionOrBlock),
            ) => {
                // Read whole here, handed over as one event when it closes.
                part.child = (tag.offset, self.actions, self.stack.len());
                part.deepest = self.stack.len();
                return false;
            }
            (_, Some(_)) => part.stop = true,
            (_, None) => return false,
        }
        true
    }

    /// An end tag in a part read on another thread that closes an element the part did
    /// not read whole; whether it was one.
    fn close_in_part(&mut self, offset: usize, name: &str) -> bool {
        let Some(Frame::Outer(_)) = self.stack.last() else {
            return false;
        };
        let Some(part) = self.part.as_mut() else {
            return false;
        };
        self.stack.pop();
        part.events.push(Event::Tag {
            start: offset,
            end: self.cur_end,
        });
        if self.stack.is_empty() {
            // Closed an element opened before the part: the one around it.
            match name {
                "seq" | "par" => self.stack.push(Frame::Outer(Outer::ActionOrBlock)),
                "action" => self.stack.push(Frame::Outer(Outer::Library)),
                "library" => self.stack.push(Frame::Outer(Outer::Signstep)),
                _ => part.stop = true,
            }
        }
        true
    }

    fn unexpected_text(&mut self, span: Span) {
        if matches!(self.stack.last(), Some(Frame::Skip)) {
            return;
        }
        self.error(
            span,
            "unexpected text: SignSTEP elements hold only other elements",
        );
    }

    fn current_tempo(&self) -> f64 {
        for f in self.stack.iter().rev() {
            match f {
                Frame::Block { tempo, .. }
                | Frame::Action { tempo, .. }
                | Frame::Library(_, tempo, _) => return *tempo,
                _ => {}
            }
        }
        self.head_tempo
    }

    fn open(&mut self, tag: &xml::StartTag<'a>) {
        if self.part.is_some() && self.open_in_part(tag) {
            return;
        }
        let (offset, empty, name) = (tag.offset, tag.empty, tag.name);
        let span = self.span(offset);
        if self.stack.len() >= self.limits.max_depth {
            self.error(
                span,
                format!("elements nested more than {} deep", self.limits.max_depth),
            );
            self.fatal = true;
            return;
        }
        let attrs = self.attributes(tag);
        if name == "action" {
            if let Some(Frame::Library(_, _, any)) = self.stack.last_mut() {
                *any = true;
            }
        }
        if matches!(name, "seq" | "par" | "turn" | "trans" | "hold") {
            if let Some(Frame::Action { any_child, .. } | Frame::Block { any_child, .. }) =
                self.stack.last_mut()
            {
                *any_child = true;
            }
        }
        let frame = self.open_frame(name, span, &attrs);
        self.attr_buf = attrs;
        self.stack.push(frame);
        if let Some(part) = &mut self.part {
            part.deepest = part.deepest.max(self.stack.len());
        }
        if empty {
            self.close(offset);
        }
    }

    /// Reads the attributes of an element (the tokenizer has checked their syntax), decoding
    /// references and reporting bad ones.
    fn attributes(&mut self, tag: &xml::StartTag<'a>) -> Vec<Attr<'a>> {
        let mut out = std::mem::take(&mut self.attr_buf);
        out.clear();
        for a in tag.attrs() {
            let (key_span, span) = (a.name_offset, a.value_offset);
            match a.value() {
                Ok(value) => out.push(Attr {
                    key: a.name,
                    value,
                    key_span,
                    span,
                    bad: false,
                }),
                Err(err) => {
                    let name = a.name;
                    self.error_at(
                        err.offset,
                        format!(
                            "bad value of attribute `{name}` on <{}>: {}",
                            tag.name, err.message
                        ),
                    );
                    out.push(Attr {
                        key: a.name,
                        value: Cow::Borrowed(""),
                        key_span,
                        span,
                        bad: true,
                    });
                }
            }
        }
        out
    }

    /// Checks attributes against the allowed set; returns false if any was unknown.
    fn check_attrs(&mut self, tag: &str, attrs: &[Attr<'a>], allowed: &[&str]) {
        for a in attrs {
            if a.key.starts_with("xmlns") || a.key.starts_with("xml:") {
                continue;
            }
            if !allowed.contains(&a.key) {
                let expected = if allowed.is_empty() {
                    format!("<{tag}> takes no attributes")
                } else {
                    format!("<{tag}> takes {}", list(allowed))
                };
                let span = a.key_span;
                self.error_at(span, format!("unknown attribute `{}` on <{tag}>", a.key))
                    .help
                    .push(expected);
            }
        }
    }

    fn required<'b>(
        &mut self,
        tag: &str,
        span: Span,
        attrs: &'b [Attr<'a>],
        key: &str,
    ) -> Option<&'b Attr<'a>> {
        let found = attrs.iter().find(|a| a.key == key);
        if found.is_none() {
            self.error(span, format!("<{tag}> needs a `{key}` attribute"));
        }
        found.filter(|a| !a.bad)
    }

    fn open_frame(&mut self, name: &str, span: Span, attrs: &[Attr<'a>]) -> Frame {
        let parent_ok = |p: Option<&Frame>, allowed: fn(&Frame) -> bool| p.is_some_and(allowed);
        if let Some(Frame::Empty(tag)) = self.stack.last() {
            let tag = *tag;
            self.error(span, format!("<{tag}> must be empty, but holds <{name}>"));
            return Frame::Skip;
        }
        if self.stack.is_empty() && !self.root_seen && name != "signstep" {
            self.error(
                span,
                format!("this is not a SignSTEP script: the root element is <{name}>, expected <signstep>"),
            );
            self.fatal = true;
            return Frame::Skip;
        }
        let parent = self.stack.last();
        // Where may each element stand?
        let (ok, expected): (bool, &str) = match name {
            "signstep" => (
                parent.is_none() && !self.root_seen,
                "only as the root element",
            ),
            "head" => (
                parent_ok(parent, |f| {
                    matches!(
                        f,
                        Frame::Signstep {
                            seen_head: false,
                            seen_library: false
                        }
                    )
                }),
                "once, first inside <signstep>",
            ),
            "library" => (
                parent_ok(parent, |f| matches!(f, Frame::Signstep { .. })),
                "inside <signstep>",
            ),
            "world" | "start" => (
                parent_ok(parent, |f| matches!(f, Frame::Head { .. })),
                "inside <head>",
            ),
            "set_tempo" => (
                parent_ok(parent, |f| {
                    matches!(
                        f,
                        Frame::Head { .. }
                            | Frame::Library(..)
                            | Frame::Action { .. }
                            | Frame::Block { .. }
                    )
                }),
                "inside <head>, <library>, <action>, <seq> or <par>",
            ),
            "action" => (
                parent_ok(parent, |f| matches!(f, Frame::Library(..))),
                "inside <library>",
            ),
            "seq" | "par" | "turn" | "trans" | "hold" => (
                parent_ok(parent, |f| {
                    matches!(
                        f,
                        Frame::Action { .. }
                            | Frame::Block { .. }
                            | Frame::Outer(Outer::Action | Outer::ActionOrBlock)
                    )
                }),
                "inside <action>, <seq> or <par>",
            ),
            "speed" | "time" => (
                parent_ok(parent, |f| matches!(f, Frame::Leaf(_))),
                "inside <turn>, <trans> or <hold>",
            ),
            "rotation" => (
                parent_ok(parent, |f| {
                    matches!(
                        f,
                        Frame::Leaf(LeafBuilder {
                            kind: LeafKind::Turn,
                            ..
                        })
                    )
                }),
                "inside <turn>",
            ),
            "dir" => (
                parent_ok(parent, |f| {
                    matches!(
                        f,
                        Frame::Leaf(LeafBuilder {
                            kind: LeafKind::Trans,
                            ..
                        })
                    )
                }),
                "inside <trans>",
            ),
            _ => {
                let d = self.error(span, format!("unknown element <{name}>"));
                let near = nearest(name, ELEMENTS);
                if let Some(n) = near {
                    d.help.push(format!("did you mean <{n}>?"));
                }
                d.help
                    .push(format!("SignSTEP elements are {}", list(ELEMENTS)));
                return Frame::Skip;
            }
        };
        if matches!(parent, Some(Frame::Skip)) {
            return Frame::Skip;
        }
        if !ok {
            let where_ = match parent {
                None => "at the top level".to_string(),
                Some(_) => "here".to_string(),
            };
            self.error(span, format!("<{name}> is not allowed {where_}"))
                .help
                .push(format!("<{name}> may stand {expected}"));
            return Frame::Skip;
        }
        match name {
            "signstep" => {
                self.root_seen = true;
                self.check_attrs(name, attrs, &["version"]);
                Frame::Signstep {
                    seen_library: false,
                    seen_head: false,
                }
            }
            "head" => {
                if let Some(Frame::Signstep { seen_head, .. }) = self.stack.last_mut() {
                    *seen_head = true;
                }
                self.check_attrs(name, attrs, &[]);
                Frame::Head {
                    world: false,
                    start: false,
                }
            }
            "world" => {
                self.check_attrs(name, attrs, &["url"]);
                if let Some(Frame::Head { world, .. }) = self.stack.last_mut() {
                    if std::mem::replace(world, true) {
                        self.error(span, "<head> has more than one <world>");
                    }
                }
                if let Some(a) = self.required(name, span, attrs, "url") {
                    self.world = Some(a.value.to_string());
                }
                Frame::Empty("world")
            }
            "start" => {
                self.check_attrs(name, attrs, &["action", "library"]);
                if let Some(Frame::Head { start, .. }) = self.stack.last_mut() {
                    if std::mem::replace(start, true) {
                        self.error(span, "<head> has more than one <start>");
                    }
                }
                if let Some(a) = self.required(name, span, attrs, "action") {
                    let action = a.value.to_string();
                    let library = attrs
                        .iter()
                        .find(|a| a.key == "library")
                        .map(|a| a.value.to_string());
                    self.start = Some((action, library, span));
                }
                Frame::Empty("start")
            }
            "set_tempo" => {
                self.check_attrs(name, attrs, &["value"]);
                if let Some(a) = self.required(name, span, attrs, "value") {
                    let (value, vspan) = (a.value.clone(), a.span);
                    if let Some(t) = self.number(&value, vspan, "tempo (seconds per beat)") {
                        if !(TEMPO_RANGE.0..=TEMPO_RANGE.1).contains(&t) {
                            self.error_at(
                                vspan,
                                format!(
                                    "tempo {} seconds per beat is out of range; expected {} to {}",
                                    fmt_num(t),
                                    TEMPO_RANGE.0,
                                    TEMPO_RANGE.1
                                ),
                            );
                        } else {
                            self.set_tempo(t);
                        }
                    }
                }
                Frame::Empty("set_tempo")
            }
            "library" => {
                if let Some(Frame::Signstep { seen_library, .. }) = self.stack.last_mut() {
                    *seen_library = true;
                }
                self.check_attrs(name, attrs, &["name"]);
                let lname = attrs
                    .iter()
                    .find(|a| a.key == "name")
                    .map(|a| a.value.to_string());
                let tempo = self.head_tempo;
                Frame::Library(
                    Library {
                        name: lname,
                        actions: Vec::new(),
                        span,
                    },
                    tempo,
                    false,
                )
            }
            "action" => {
                self.check_attrs(name, attrs, &["name"]);
                let aname = attrs
                    .iter()
                    .find(|a| a.key == "name")
                    .map(|a| a.value.to_string());
                let tempo = self.current_tempo();
                Frame::Action {
                    name: aname,
                    span,
                    body: None,
                    tempo,
                    any_child: false,
                }
            }
            "seq" | "par" => {
                self.check_attrs(name, attrs, &[]);
                let tempo = self.current_tempo();
                Frame::Block {
                    par: name == "par",
                    children: Vec::new(),
                    span,
                    tempo,
                    any_child: false,
                }
            }
            "turn" | "trans" | "hold" => {
                let kind = match name {
                    "turn" => LeafKind::Turn,
                    "trans" => LeafKind::Trans,
                    _ => LeafKind::Hold,
                };
                let allowed: &[&str] = if kind == LeafKind::Turn {
                    &["part", "mode"]
                } else {
                    &["part"]
                };
                self.check_attrs(name, attrs, allowed);
                self.actions += 1;
                if self.actions > self.limits.max_actions {
                    self.error(
                        span,
                        format!(
                            "more than {} actions in one script",
                            self.limits.max_actions
                        ),
                    );
                    self.fatal = true;
                }
                let mut joint = None;
                let mut joint_ok = true;
                match attrs.iter().find(|a| a.key == "part") {
                    Some(a) if a.bad => joint_ok = false,
                    Some(a) => match dtd_joint(&a.value).or_else(|| JointId::from_name(&a.value)) {
                        Some(j) => joint = Some(j),
                        None => {
                            joint_ok = false;
                            let (v, s) = (a.value.clone(), a.span);
                            let d =
                                self.error_at(s, format!("unknown joint `{}`", diag::clip(&v, 64)));
                            let near = JointId::suggest(&v, 3);
                            if !near.is_empty() {
                                d.help.push(format!("did you mean {}?", list(&near)));
                            }
                            d.help.push(
                                "joint names are H-Anim 2.0 names (l_radiocarpal) or H-Anim 1.x aliases (l_wrist)"
                                    .to_string(),
                            );
                        }
                    },
                    None if kind == LeafKind::Hold => {}
                    None => {
                        // The DTD's default; say so rather than guess silently.
                        joint = JointId::from_name("l_shoulder");
                        self.warn(
                            span,
                            format!("<{name}> has no `part`; the SignSTEP DTD default l_shoulder is used"),
                        );
                    }
                }
                let mut mode = TurnMode::Relative;
                if let Some(a) = attrs.iter().find(|a| a.key == "mode") {
                    match a.value.as_ref() {
                        "relative" => {}
                        "absolute" => mode = TurnMode::Absolute,
                        other => {
                            let (o, s) = (other.to_string(), a.span);
                            self.error_at(
                                s,
                                format!(
                                    "unknown turn mode `{o}`; expected `relative` or `absolute`"
                                ),
                            );
                        }
                    }
                }
                let tempo = self.current_tempo();
                Frame::Leaf(LeafBuilder {
                    kind,
                    span,
                    joint,
                    joint_ok,
                    mode,
                    duration: None,
                    timing_seen: false,
                    motion: None,
                    motion_seen: false,
                    tempo,
                })
            }
            "speed" | "time" => {
                let dur = if name == "speed" {
                    self.check_attrs(name, attrs, &["value"]);
                    self.required(name, span, attrs, "value")
                        .cloned()
                        .and_then(|a| match speed_beats(&a.value) {
                            Some(b) => Some(b * self.current_leaf_tempo()),
                            None => {
                                let d =
                                    self.error_at(a.span, format!("unknown speed `{}`", a.value));
                                d.help.push(format!("expected one of {}", list(SPEEDS)));
                                if let Some(n) = nearest(&a.value, SPEEDS) {
                                    d.help.push(format!("did you mean `{n}`?"));
                                }
                                None
                            }
                        })
                } else {
                    self.check_attrs(name, attrs, &["value", "unit"]);
                    let value = self.required(name, span, attrs, "value").cloned();
                    let unit = self.required(name, span, attrs, "unit").cloned();
                    match (value, unit) {
                        (Some(v), Some(u)) => {
                            let scale = match u.value.as_ref() {
                                "second" => Some(1.0),
                                "minute" => Some(60.0),
                                "beat" => Some(self.current_leaf_tempo()),
                                other => {
                                    let o = other.to_string();
                                    self.error_at(u.span, format!("unknown time unit `{o}`; expected `second`, `minute` or `beat`"));
                                    None
                                }
                            };
                            let n = self.number(&v.value, v.span, "time value");
                            match (scale, n) {
                                (Some(s), Some(n)) => Some((n * s, v.span)),
                                _ => None,
                            }
                            .and_then(|(d, s)| self.check_duration(d, s))
                        }
                        _ => None,
                    }
                };
                let mut dup = false;
                if let Some(Frame::Leaf(l)) = self.stack.last_mut() {
                    dup = std::mem::replace(&mut l.timing_seen, true);
                    if !dup {
                        l.duration = dur;
                    }
                }
                if dup {
                    self.error(span, "an action takes one <speed> or <time>, not two");
                }
                Frame::Empty(if name == "speed" { "speed" } else { "time" })
            }
            "rotation" | "dir" => {
                let amount_key = if name == "rotation" {
                    "angle"
                } else {
                    "distance"
                };
                self.check_attrs(name, attrs, &["axis", amount_key]);
                let axis = self.required(name, span, attrs, "axis").cloned();
                let amount = self.required(name, span, attrs, amount_key).cloned();
                let mut motion = None;
                if let (Some(ax), Some(am)) = (axis, amount) {
                    let axis = self.axis(&ax.value, ax.span);
                    let what = if name == "rotation" {
                        "angle (radians)"
                    } else {
                        "distance (metres)"
                    };
                    let n = self.number(&am.value, am.span, what);
                    if let Some(n) = n {
                        let (max, unit) = if name == "rotation" {
                            (MAX_ANGLE, "radians")
                        } else {
                            (MAX_DISTANCE, "metres")
                        };
                        if n.abs() > f64::from(max) {
                            self.error_at(
                                am.span,
                                format!("{amount_key} {} {unit} is absurd; at most {max} {unit} is accepted", fmt_num(n)),
                            );
                        } else if let Some(a) = axis {
                            motion = Some((a, n as f32));
                        }
                    }
                }
                let mut dup = false;
                if let Some(Frame::Leaf(l)) = self.stack.last_mut() {
                    dup = std::mem::replace(&mut l.motion_seen, true);
                    if !dup {
                        l.motion = motion;
                    }
                }
                if dup {
                    self.error(span, format!("an action takes one <{name}>, not two"));
                }
                Frame::Empty(if name == "rotation" {
                    "rotation"
                } else {
                    "dir"
                })
            }
            _ => unreachable!("element names are matched above"),
        }
    }

    fn current_leaf_tempo(&self) -> f64 {
        match self.stack.last() {
            Some(Frame::Leaf(l)) => l.tempo,
            _ => self.current_tempo(),
        }
    }

    fn set_tempo(&mut self, t: f64) {
        match self.stack.last_mut() {
            Some(Frame::Head { .. }) => self.head_tempo = t,
            Some(
                Frame::Block { tempo, .. }
                | Frame::Action { tempo, .. }
                | Frame::Library(_, tempo, _),
            ) => *tempo = t,
            _ => {}
        }
    }

    fn check_duration(&mut self, d: f64, span: usize) -> Option<f64> {
        if d.is_nan() || d <= 0.0 {
            self.error_at(
                span,
                format!("duration must be positive, not {} seconds", fmt_num(d)),
            );
            None
        } else if d > MAX_DURATION {
            self.error_at(
                span,
                format!(
                    "duration {} seconds is absurd; at most {MAX_DURATION} seconds is accepted",
                    fmt_num(d)
                ),
            );
            None
        } else {
            Some(d)
        }
    }

    /// A written number, in f64 (callers check its range, then narrow it).  Only `inf`,
    /// `NaN` and the like are "not finite"; a finite number too large for any use is out
    /// of range, said by the caller's range check.
    fn number(&mut self, s: &str, span: usize, what: &str) -> Option<f64> {
        let t = s.trim();
        match plain_decimal(t).map_or_else(|| t.parse::<f64>(), Ok) {
            Ok(v) if v.is_finite() => Some(v),
            Ok(_) => {
                self.error_at(span, format!("{what} must be a finite number, not `{s}`"));
                None
            }
            Err(_) => {
                self.error_at(
                    span,
                    format!("expected a number for the {what}, found `{s}`"),
                );
                None
            }
        }
    }

    fn axis(&mut self, s: &str, span: usize) -> Option<Vec3> {
        let t = s.trim();
        let named = match t {
            "x" | "X" | "+x" => Some(Vec3::X),
            "y" | "Y" | "+y" => Some(Vec3::Y),
            "z" | "Z" | "+z" => Some(Vec3::Z),
            "-x" | "-X" => Some(Vec3::NEG_X),
            "-y" | "-Y" => Some(Vec3::NEG_Y),
            "-z" | "-Z" => Some(Vec3::NEG_Z),
            _ => None,
        };
        if named.is_some() {
            return named;
        }
        let Some([a, b, c]) = three_fields(t) else {
            self.error_at(
                span,
                format!("expected an axis `x y z` (three numbers) or `x`, `y`, `z`; found `{s}`"),
            );
            return None;
        };
        let mut v = [0f32; 3];
        for (slot, p) in v.iter_mut().zip([a, b, c]) {
            let n = plain_decimal_f32(p).map_or_else(|| p.parse::<f32>(), Ok);
            match n {
                Ok(n) if n.is_finite() => *slot = n,
                _ => {
                    self.error_at(span, format!("axis component `{p}` is not a finite number"));
                    return None;
                }
            }
        }
        let v = Vec3::from(v);
        let len = v.length();
        if len.is_nan() || len <= 1e-6 || !len.is_finite() {
            self.error_at(
                span,
                format!("axis `{s}` has zero length; an axis needs a direction"),
            );
            return None;
        }
        Some(v / len)
    }

    fn close(&mut self, offset: usize) {
        let Some(frame) = self.stack.pop() else {
            return;
        };
        match frame {
            Frame::Skip | Frame::Empty(_) | Frame::Head { .. } | Frame::Outer(_) => {}
            Frame::Signstep { seen_library, .. } => {
                if !seen_library {
                    self.error_at(
                        offset,
                        "<signstep> has no <library>; a script needs at least one",
                    );
                }
            }
            Frame::Library(lib, _, any_action) => {
                if lib.actions.is_empty() && !any_action {
                    let s = lib.span;
                    self.error(s, "empty <library>: it holds no <action>");
                }
                self.libraries.push(lib);
            }
            Frame::Action {
                name,
                span: aspan,
                body,
                any_child,
                ..
            } => match body {
                Some(body) => {
                    if let Some(Frame::Library(lib, _, _)) = self.stack.last_mut() {
                        if let Some(n) = &name {
                            if let Some(prev) =
                                lib.actions.iter().find(|a| a.name.as_ref() == Some(n))
                            {
                                let line = prev.span.line;
                                let n = n.clone();
                                self.error(aspan, format!("action `{n}` is defined twice in this library (first at line {line})"));
                                return;
                            }
                        }
                        lib.actions.push(NamedAction {
                            name,
                            body,
                            span: aspan,
                        });
                    }
                }
                None if !any_child => {
                    self.error(
                        aspan,
                        "empty <action>: expected one <seq>, <par>, <turn>, <trans> or <hold>",
                    );
                }
                None => {} // its child was wrong and is reported already
            },
            Frame::Block {
                par,
                children,
                span: bspan,
                any_child,
                ..
            } => {
                if children.is_empty() {
                    if !any_child {
                        let tag = if par { "par" } else { "seq" };
                        self.error(
                            bspan,
                            format!("empty <{tag}>: it needs at least one action"),
                        );
                    }
                    return;
                }
                let block = Block {
                    children,
                    span: bspan,
                };
                self.attach(if par {
                    Node::Par(block)
                } else {
                    Node::Seq(block)
                });
            }
            Frame::Leaf(l) => {
                let tag = l.kind.tag();
                if !l.timing_seen {
                    self.error(l.span, format!("<{tag}> needs a <speed> or <time> child"));
                }
                if l.kind != LeafKind::Hold && !l.motion_seen {
                    let m = if l.kind == LeafKind::Turn {
                        "<rotation>"
                    } else {
                        "<dir>"
                    };
                    self.error(l.span, format!("<{tag}> needs a {m} child"));
                }
                let (Some(duration), true) = (l.duration, l.joint_ok) else {
                    return;
                };
                let kind = match (l.kind, l.motion) {
                    (LeafKind::Turn, Some((axis, angle))) => ActionKind::Turn(Turn {
                        axis,
                        angle,
                        mode: l.mode,
                    }),
                    (LeafKind::Trans, Some((axis, d))) => ActionKind::Trans {
                        displacement: axis * d,
                    },
                    (LeafKind::Hold, _) => ActionKind::Hold,
                    _ => return,
                };
                self.attach(Node::Action(Action {
                    joint: l.joint,
                    kind,
                    duration,
                    span: l.span,
                }));
            }
        }
    }

    /// Gives a finished node to the enclosing action or block.
    fn attach(&mut self, node: Node) {
        if let (Some(part), Some(Frame::Outer(_))) = (&mut self.part, self.stack.last()) {
            let (start, actions, len) = part.child;
            part.events.push(Event::Node {
                node,
                start,
                end: self.cur_end,
                leaves: self.actions - actions,
                depth: part.deepest - len,
            });
            return;
        }
        match self.stack.last_mut() {
            Some(Frame::Block { children, .. }) => children.push(node),
            Some(Frame::Action { body, span, .. }) => {
                if body.is_some() {
                    let s = node.span();
                    let line = span.line;
                    self.error(
                        s,
                        format!(
                            "an <action> holds exactly one child (the action starting at line {line} has one already); wrap several in <seq> or <par>"
                        ),
                    );
                } else {
                    *body = Some(node);
                }
            }
            _ => {}
        }
    }

    fn finish(mut self) -> Result<Score, Diagnostics> {
        let mut start = None;
        if self.errors.is_empty() {
            match self.start.take() {
                Some((action, library, span)) => {
                    let found = self.libraries.iter().enumerate().find_map(|(li, lib)| {
                        if library.is_some() && lib.name != library {
                            return None;
                        }
                        lib.actions
                            .iter()
                            .position(|a| a.name.as_deref() == Some(&action))
                            .map(|ai| (li, ai))
                    });
                    match found {
                        Some(f) => start = Some(f),
                        None => {
                            let names: Vec<String> = self
                                .libraries
                                .iter()
                                .flat_map(|l| l.actions.iter().filter_map(|a| a.name.clone()))
                                .collect();
                            let within = library
                                .map(|l| format!(" in library `{l}`"))
                                .unwrap_or_default();
                            let d = self.error(
                                span,
                                format!(
                                    "<start> names action `{action}`{within}, which does not exist"
                                ),
                            );
                            if !names.is_empty() {
                                let refs: Vec<&str> = names.iter().map(String::as_str).collect();
                                d.help
                                    .push(format!("actions in this script: {}", list(&refs)));
                            }
                        }
                    }
                }
                None => {
                    if self
                        .libraries
                        .first()
                        .is_some_and(|l| !l.actions.is_empty())
                    {
                        start = Some((0, 0));
                    } else {
                        self.error(Span::new(0, 1, 1), "the script has no action to play");
                    }
                }
            }
        }
        match (start, self.errors.is_empty()) {
            (Some(start), true) => Ok(Score {
                source_name: self.source_name.to_string(),
                notation: "signstep",
                world: self.world,
                libraries: self.libraries,
                start,
                warnings: self.warnings,
            }),
            _ => {
                let mut all = self.errors;
                if all.len() >= self.limits.max_diagnostics {
                    all.push(Diagnostic::error(None, "too many errors; stopped"));
                }
                all.extend(self.warnings);
                Err(Diagnostics(all))
            }
        }
    }
}

/// Where a file is split to be read on two threads: the first start tag of an action, a
/// block or a leaf from its middle on, and the kind of element it stands in; `None` for a
/// short file, a single core, or a file whose tempo changes after its head (a part read
/// apart must know the tempo its actions are timed by).
fn split_point(text: &str) -> Option<(usize, Outer)> {
    if text.len() < SPLIT_FROM || std::thread::available_parallelism().map_or(1, |n| n.get()) < 2 {
        return None;
    }
    split_point_from(text, text.len() / 2)
}

/// [`split_point`] from byte `from` on, whatever the file's size.
fn split_point_from(text: &str, from: usize) -> Option<(usize, Outer)> {
    let b = text.as_bytes();
    let lib = memchr::memmem::find(b, b"<library")?;
    if memchr::memmem::find(&b[lib..], b"<set_tempo").is_some() {
        return None;
    }
    let mut i = from.max(lib + 1);
    // Bounded: a file without such a tag near its middle is read on one thread.
    let give_up = i.saturating_add(1 << 16);
    while let Some(k) = memchr::memchr(b'<', b.get(i..)?) {
        let at = i + k;
        if at > give_up {
            return None;
        }
        let rest = &b[at + 1..];
        let n = rest
            .iter()
            .position(|&c| !(c.is_ascii_alphanumeric() || matches!(c, b'_' | b'-' | b'.' | b':')))
            .unwrap_or(rest.len());
        let ends = rest
            .get(n)
            .is_some_and(|&c| matches!(c, b' ' | b'\t' | b'\n' | b'\r' | b'>' | b'/'));
        match (&rest[..n], ends) {
            (b"action", true) => return Some((at, Outer::Library)),
            (b"seq" | b"par" | b"turn" | b"trans" | b"hold", true) => {
                return Some((at, Outer::ActionOrBlock))
            }
            _ => i = at + 1,
        }
    }
    None
}

/// Reads the file from `at` (a start tag in an element of kind `base`) to its end, or to
/// the first thing it would report or does not read (see [`Parser::open_in_part`]), for
/// [`Parser::replay`].  `cancel` stops it early.
#[allow(clippy::too_many_arguments)]
fn read_part(
    source_name: &str,
    text: &str,
    limits: Limits,
    xml_limits: xml::Limits,
    at: usize,
    base: Outer,
    tempo: f64,
    cancel: &std::sync::atomic::AtomicBool,
) -> Vec<Event> {
    let mut p = Parser::new(source_name, text, limits);
    p.head_tempo = tempo;
    p.root_seen = true;
    p.part = Some(Part::default());
    p.stack.push(Frame::Outer(base));
    let mut tokens = xml::Tokenizer::fragment(text, at, xml_limits);
    let mut n = 0u32;
    loop {
        n = n.wrapping_add(1);
        let stop = p.part.as_ref().is_some_and(|f| f.stop);
        if stop
            || p.fatal
            || !p.errors.is_empty()
            || !p.warnings.is_empty()
            || (n.is_multiple_of(256) && cancel.load(std::sync::atomic::Ordering::Relaxed))
        {
            break;
        }
        let Some(Ok(token)) = tokens.next() else {
            break;
        };
        p.cur_end = tokens.position();
        match token {
            Token::Start(tag) => p.open(&tag),
            Token::End { offset, name } => {
                if !p.close_in_part(offset, name) {
                    p.close(offset);
                }
            }
            Token::Text { text, .. } if text.bytes().all(|b| b.is_ascii_whitespace()) => {}
            Token::Comment { .. } | Token::Pi { .. } => {}
            _ => break,
        }
    }
    p.part.map(|f| f.events).unwrap_or_default()
}

#[derive(Clone, Debug)]
struct Attr<'a> {
    key: &'a str,
    value: Cow<'a, str>,
    /// Byte offset of the attribute's name (spans are computed only for messages).
    key_span: usize,
    /// Byte offset where its value begins (after the quote).
    span: usize,
    /// The value could not be read (already reported); treat as present but unusable.
    bad: bool,
}

const ELEMENTS: &[&str] = &[
    "signstep",
    "head",
    "world",
    "start",
    "set_tempo",
    "library",
    "action",
    "seq",
    "par",
    "turn",
    "trans",
    "hold",
    "speed",
    "time",
    "rotation",
    "dir",
];
const SPEEDS: &[&str] = &["very_fast", "fast", "intermedia", "slow", "very_slow"];

/// Exactly three fields separated by whitespace and/or commas.  ASCII text (all of it in
/// practice) is split byte by byte, with the separators `char::is_whitespace` has in
/// ASCII; other text by characters.
fn three_fields<'t>(t: &'t str) -> Option<[&'t str; 3]> {
    let mut out: [&'t str; 3] = [""; 3];
    let mut n = 0;
    let mut put = |p: &'t str| {
        if n < 3 {
            out[n] = p;
        }
        n += 1;
    };
    if t.is_ascii() {
        let b = t.as_bytes();
        let sep = |c: u8| matches!(c, b' ' | b'\t' | b'\n' | 0x0b | 0x0c | b'\r' | b',');
        let mut i = 0;
        while i < b.len() {
            while i < b.len() && sep(b[i]) {
                i += 1;
            }
            let start = i;
            while i < b.len() && !sep(b[i]) {
                i += 1;
            }
            if i > start {
                put(&t[start..i]);
            }
        }
    } else {
        t.split(|c: char| c.is_whitespace() || c == ',')
            .filter(|p| !p.is_empty())
            .for_each(&mut put);
    }
    (n == 3).then_some(out)
}

/// `[-+]digits[.digits]` as its sign, digits (without the point) and number of decimals,
/// when it has at most 18 digits; `None` for anything else (exponents, `inf`, ...).
fn plain_digits(s: &str) -> Option<(bool, u64, usize)> {
    let b = s.as_bytes();
    let (neg, b) = match b.first() {
        Some(b'-') => (true, &b[1..]),
        Some(b'+') => (false, &b[1..]),
        _ => (false, b),
    };
    let (mut m, mut digits, mut decimals, mut point) = (0u64, 0usize, 0usize, false);
    for &c in b {
        match c {
            b'0'..=b'9' if digits < 18 => {
                m = m * 10 + (c - b'0') as u64;
                digits += 1;
                decimals += point as usize;
            }
            b'.' if !point => point = true,
            _ => return None,
        }
    }
    (digits > 0).then_some((neg, m, decimals))
}

/// A plain decimal as `f64`, exactly as `str::parse` gives it: the digits and the power of
/// ten are both exact in `f64`, so one correctly rounded division is the right answer
/// (the fast path of every correct parser, without the general machinery around it).
fn plain_decimal(s: &str) -> Option<f64> {
    const P10: [f64; 23] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
        1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
    ];
    let (neg, m, k) = plain_digits(s)?;
    if m >= 1 << 53 || k >= P10.len() {
        return None;
    }
    let v = m as f64 / P10[k];
    Some(if neg { -v } else { v })
}

/// The same for `f32` (digits below 2^24, at most 10 decimals).
fn plain_decimal_f32(s: &str) -> Option<f32> {
    const P10: [f32; 11] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10];
    let (neg, m, k) = plain_digits(s)?;
    if m >= 1 << 24 || k >= P10.len() {
        return None;
    }
    let v = m as f32 / P10[k];
    Some(if neg { -v } else { v })
}

fn list(items: &[&str]) -> String {
    match items {
        [] => String::new(),
        [one] => format!("`{one}`"),
        _ => {
            let (last, rest) = items.split_last().unwrap();
            let rest: Vec<String> = rest.iter().map(|s| format!("`{s}`")).collect();
            format!("{} or `{last}`", rest.join(", "))
        }
    }
}

/// The candidate nearest to `word` when it is close enough to be a likely typo.
fn nearest<'c>(word: &str, candidates: &[&'c str]) -> Option<&'c str> {
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        let d = diag::edit_distance(word, c);
        if best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.filter(|(d, _)| *d <= 2.max(word.len() / 3))
        .map(|(_, c)| c)
}

/// A synthetic but realistic SignSTEP script of about `bytes` bytes, for benchmarks and
/// load tests: libraries of signs, each a `seq` of `par` blocks of turns and translations on
/// arm, hand and head joints, with comments and indentation.
pub fn synthetic_script(bytes: usize) -> String {
    const PARTS: [&str; 12] = [
        "l_shoulder",
        "r_shoulder",
        "l_elbow",
        "r_elbow",
        "l_wrist",
        "r_wrist",
        "r_index1",
        "r_index2",
        "l_thumb2",
        "skullbase",
        "r_middle1",
        "l_pinky3",
    ];
    const SPEEDS: [&str; 5] = ["very_fast", "fast", "intermedia", "slow", "very_slow"];
    let mut s = String::with_capacity(bytes + 4096);
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- synthetic SignSTEP load test -->\n<signstep>\n  <head>\n    <set_tempo value=\"0.9\"/>\n  </head>\n");
    let mut n = 0usize;
    let mut lib = 0;
    while s.len() < bytes {
        s.push_str(&format!("  <library name=\"lib{lib}\">\n"));
        for _ in 0..50 {
            s.push_str(&format!(
                "    <action name=\"sign{n}\">\n      <!-- sign number {n} -->\n      <seq>\n"
            ));
            for b in 0..4 {
                s.push_str("        <par>\n");
                for k in 0..4 {
                    let i = n * 31 + b * 7 + k * 3;
                    let part = PARTS[i % PARTS.len()];
                    let speed = SPEEDS[i % SPEEDS.len()];
                    let angle = ((i % 17) as f32 - 8.0) * 0.05;
                    if k == 3 && b == 2 {
                        s.push_str(&format!(
                            "          <trans part=\"{part}\"><dir axis=\"0 1 0\" distance=\"{:.3}\"/><speed value=\"{speed}\"/></trans>\n",
                            angle * 0.01
                        ));
                    } else {
                        let axis = ["1 0 0", "0 1 0", "0 0 1", "0.6 0.8 0"][i % 4];
                        s.push_str(&format!(
                            "          <turn part=\"{part}\"><rotation axis=\"{axis}\" angle=\"{angle:.3}\"/><speed value=\"{speed}\"/></turn>\n"
                        ));
                    }
                }
                s.push_str("        </par>\n");
            }
            s.push_str("      </seq>\n    </action>\n");
            n += 1;
        }
        s.push_str("  </library>\n");
        lib += 1;
    }
    s.push_str("</signstep>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_decimals_parse_exactly_as_the_standard_library() {
        let mut cases: Vec<String> = [
            "0",
            "-0",
            "+1",
            "1.",
            ".5",
            "0.1",
            "-0.100",
            "123456789012345678",
            "1234567890123456789012345",
            "3.14159265358979",
            "16777217",
            "0.30000000000000004",
            "1e5",
            "",
            "-",
            ".",
            "1.2.3",
            "nan",
            "12a",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let mut x = 7u64;
        for _ in 0..20_000 {
            x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            let digits = (x >> 20) % 10_000_000_000;
            let point = ((x >> 8) % 12) as usize;
            let mut s = digits.to_string();
            if point < s.len() {
                s.insert(s.len() - point, '.');
            }
            if x & 1 == 1 {
                s.insert(0, '-');
            }
            cases.push(s);
        }
        for s in &cases {
            if let Some(v) = plain_decimal(s) {
                assert_eq!(v.to_bits(), s.parse::<f64>().unwrap().to_bits(), "{s}");
            }
            if let Some(v) = plain_decimal_f32(s) {
                assert_eq!(v.to_bits(), s.parse::<f32>().unwrap().to_bits(), "{s}");
            }
            if s.parse::<f64>().is_err() {
                assert!(plain_decimal(s).is_none(), "{s}");
            }
        }
    }
}
