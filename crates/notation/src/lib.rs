//! Gebaar's interface notation and its input-notation parsers.
//!
//! The interface notation ([`Score`]) is the thesis's *animation queue* (Fourie 2006,
//! §3.2, §4.2) as a Rust data structure: a tree of sequential and parallel blocks whose
//! leaves are timed joint actions.  Every input notation has its own parser implementing
//! [`NotationParser`] that turns text into a `Score`; the animator reads only `Score`s, so a
//! new notation is a new module here and nothing else.
//!
//! [`fingerspell`] is the one-handed manual alphabet A–Z that the project ships, written
//! in SiGML and read by the SiGML parser, for spelling glosses a dictionary lacks.

pub mod fingerspell;
pub mod hamnosys;
mod score;
pub mod sentence;
pub mod sigml;
pub mod signstep;
pub mod target;

pub use diag::{Diagnostic, Diagnostics, Severity, Span};
pub use hanim::{JointId, Vec3};
pub use score::{
    Action, ActionKind, Block, KindRef, Library, NamedAction, Node, Score, Turn, TurnMode,
};

use std::path::Path;

/// An input-notation parser.
pub trait NotationParser: Sync {
    /// Short name of the notation, e.g. `"signstep"`.
    fn name(&self) -> &'static str;

    /// File-name endings this notation usually has, e.g. `[".signstep.xml", ".signstep"]`.
    fn extensions(&self) -> &'static [&'static str];

    /// Whether `text` looks like this notation (sniffed from content, not from the name).
    fn recognises(&self, text: &str) -> bool;

    /// Parses `text` (read from `source_name`, used in messages) into a [`Score`].
    /// Warnings travel in [`Score::warnings`]; any error fails the parse.
    fn parse(&self, source_name: &str, text: &str) -> Result<Score, Diagnostics>;

    /// Like [`NotationParser::parse`], reading files the text refers to (SiGML
    /// `signing_ref`) through `includes`.  Notations without includes ignore it.
    fn parse_with(
        &self,
        source_name: &str,
        text: &str,
        includes: &mut dyn Includes,
    ) -> Result<Score, Diagnostics> {
        let _ = includes;
        self.parse(source_name, text)
    }
}

/// Reads the files a script refers to.  The notation crate never touches the file system
/// itself; the caller decides what may be read (local files only, bounded).
pub trait Includes {
    /// Reads `reference` as written in the file `from`; returns the included file's name
    /// (for messages) and text, or why it cannot be read.
    fn read(&mut self, from: &str, reference: &str) -> Result<(String, String), String>;
}

/// Refuses every include.
pub struct NoIncludes;

impl Includes for NoIncludes {
    fn read(&mut self, _from: &str, reference: &str) -> Result<(String, String), String> {
        Err(format!(
            "including other files is not available here (`{reference}`)"
        ))
    }
}

/// Every notation this build knows.
pub fn parsers() -> &'static [&'static dyn NotationParser] {
    static ALL: [&dyn NotationParser; 3] =
        [&signstep::SignStep, &sigml::Sigml, &hamnosys::HamNoSys];
    &ALL
}

/// Picks the parser for a file: by content first, then by file-name ending.
pub fn detect(path: Option<&Path>, text: &str) -> Option<&'static dyn NotationParser> {
    let by_content = parsers().iter().copied().find(|p| p.recognises(text));
    by_content.or_else(|| {
        let name = path?.file_name()?.to_str()?.to_ascii_lowercase();
        parsers()
            .iter()
            .copied()
            .find(|p| p.extensions().iter().any(|e| name.ends_with(e)))
    })
}

/// Looks a parser up by [`NotationParser::name`].
pub fn parser_named(name: &str) -> Option<&'static dyn NotationParser> {
    parsers().iter().copied().find(|p| p.name() == name)
}
