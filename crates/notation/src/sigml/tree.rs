//! A small element tree of a SiGML document, with source spans: SiGML signs are small and
//! their elements refer to each other (a `tgt_motion` and its targets), so the parser reads
//! the whole document into this tree first (bounded by the size and nesting limits) and
//! then interprets it element by element.

use super::Limits;
use diag::{Diagnostic, LineCursor, Span};
use std::borrow::Cow;
use xml::Token;

/// An attribute with the span of its value.
#[derive(Clone, Debug)]
pub struct Attribute<'a> {
    pub name: &'a str,
    pub value: Cow<'a, str>,
    pub name_span: Span,
    pub value_span: Span,
}

/// An element.
#[derive(Clone, Debug)]
pub struct Element<'a> {
    pub name: &'a str,
    pub span: Span,
    pub attrs: Vec<Attribute<'a>>,
    pub children: Vec<Element<'a>>,
}

impl<'a> Element<'a> {
    pub fn attr(&self, name: &str) -> Option<&Attribute<'a>> {
        self.attrs.iter().find(|a| a.name == name)
    }

    pub fn value(&self, name: &str) -> Option<&str> {
        self.attr(name).map(|a| a.value.as_ref())
    }

    /// A boolean flag (`"true"`/`"false"`; the schema has checked the spelling).
    pub fn flag(&self, name: &str) -> bool {
        self.value(name) == Some("true")
    }

    /// The elements below this one, depth first, with this one (for counting).
    pub fn walk(&self, f: &mut impl FnMut(&Element<'a>)) {
        let mut stack = vec![self];
        while let Some(e) = stack.pop() {
            f(e);
            stack.extend(e.children.iter().rev());
        }
    }
}

/// Reads `text` into a tree.  Whitespace and comments are skipped; other text is an error
/// (gestural SiGML has none).
pub fn parse<'a>(text: &'a str, limits: &Limits) -> Result<Element<'a>, Diagnostic> {
    let mut tok = xml::Tokenizer::with_limits(
        text,
        xml::Limits {
            max_depth: limits.max_depth,
            max_attrs: 64,
        },
    );
    let mut cursor = LineCursor::new();
    let mut span = |offset: usize| cursor.span(text, offset);
    let mut stack: Vec<Element<'a>> = Vec::new();
    let mut root: Option<Element<'a>> = None;
    let mut elements = 0usize;
    while let Some(t) = tok.next() {
        let t = match t {
            Ok(t) => t,
            Err(e) => {
                let msg = if e.message.contains("deep") || e.message.contains("nest") {
                    format!(
                        "{}; SiGML signs nest at most {} elements deep",
                        e.message, limits.max_depth
                    )
                } else {
                    e.message.clone()
                };
                return Err(Diagnostic::error(span(e.offset), msg));
            }
        };
        match t {
            Token::Start(st) => {
                elements += 1;
                if elements > limits.max_elements {
                    return Err(Diagnostic::error(
                        span(st.offset),
                        format!(
                            "more than {} elements; the file is too large to be a sign collection",
                            limits.max_elements
                        ),
                    ));
                }
                let mut attrs = Vec::new();
                for a in st.attrs() {
                    let name_span = span(a.name_offset);
                    let value_span = span(a.value_offset);
                    let value = a
                        .value()
                        .map_err(|e| Diagnostic::error(span(e.offset), e.message))?;
                    attrs.push(Attribute {
                        name: a.name,
                        value,
                        name_span,
                        value_span,
                    });
                }
                let el = Element {
                    name: st.name,
                    span: span(st.offset),
                    attrs,
                    children: Vec::new(),
                };
                if st.empty {
                    match stack.last_mut() {
                        Some(p) => p.children.push(el),
                        None => root = Some(el),
                    }
                } else {
                    stack.push(el);
                }
            }
            Token::End { .. } => {
                let el = stack.pop().expect("the tokenizer matches end tags");
                match stack.last_mut() {
                    Some(p) => p.children.push(el),
                    None => root = Some(el),
                }
            }
            Token::Text { text: t, offset } | Token::CData { text: t, offset } => {
                if let Some(i) = t.find(|c: char| !c.is_whitespace()) {
                    let at = span(offset + i);
                    let inside = stack.last().map_or("the document", |e| e.name);
                    return Err(Diagnostic::error(
                        at,
                        format!("unexpected text inside <{inside}>; gestural SiGML elements carry their values in attributes"),
                    ));
                }
            }
            Token::Comment { .. } | Token::Pi { .. } | Token::DocType { .. } => {}
        }
    }
    root.ok_or_else(|| {
        Diagnostic::error(
            span(0),
            "the file has no root element; a SiGML file is <sigml> … </sigml>",
        )
    })
}
