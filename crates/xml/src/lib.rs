//! A small, fast, zero-copy XML 1.0 pull tokenizer for Gebaar's XML notations and formats.
//!
//! It checks well-formedness (names, attribute syntax, duplicate attributes, quoting,
//! matching end tags, a single root element, comments, character and entity references) and
//! reports every problem with the byte offset where it is.  It never expands entities other
//! than the five predefined ones and character references, so no input can make it expand
//! text ("billion laughs"); a DOCTYPE's internal subset is skipped, not interpreted.  It
//! keeps no tree: memory is the element-name stack only.
//!
//! The input is a `&str`, so UTF-8 validity is established once by the caller.

use std::borrow::Cow;
use std::fmt;

/// A well-formedness error at a byte offset.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error {
    pub offset: usize,
    pub message: String,
}

impl Error {
    fn new(offset: usize, message: impl Into<String>) -> Self {
        Error {
            offset,
            message: message.into(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (at byte {})", self.message, self.offset)
    }
}

impl std::error::Error for Error {}

/// One piece of the document.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Token<'a> {
    /// `<name attrs>` or `<name attrs/>` (`empty`); an empty element gets no `End`.
    Start(StartTag<'a>),
    /// `</name>`.
    End {
        name: &'a str,
        offset: usize,
    },
    /// Character data between markup, raw (references not decoded).
    Text {
        text: &'a str,
        offset: usize,
    },
    /// `<![CDATA[...]]>` contents.
    CData {
        text: &'a str,
        offset: usize,
    },
    /// `<!-- ... -->`, `<?pi ...?>`, `<?xml ...?>`.
    Comment {
        offset: usize,
    },
    Pi {
        target: &'a str,
        offset: usize,
    },
    /// `<!DOCTYPE ...>`; `internal_subset` is the text between `[` and `]`, if any.
    DocType {
        internal_subset: Option<&'a str>,
        offset: usize,
    },
}

/// A start tag with its attributes (already checked; iterate with [`StartTag::attrs`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StartTag<'a> {
    pub name: &'a str,
    /// Byte offset of the `<`.
    pub offset: usize,
    pub empty: bool,
    /// The attribute region (after the name, before `>` or `/>`) and its offset.
    attrs: &'a str,
    attrs_offset: usize,
}

/// One attribute of a start tag.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Attr<'a> {
    pub name: &'a str,
    /// Byte offset of the name.
    pub name_offset: usize,
    /// The value as written, between the quotes.
    pub raw_value: &'a str,
    /// Byte offset of the first character of the value.
    pub value_offset: usize,
}

impl<'a> Attr<'a> {
    /// The value with references decoded and whitespace normalised (XML 1.0 §3.3.3).
    /// Fails on an unknown entity or a malformed reference, at its offset.
    pub fn value(&self) -> Result<Cow<'a, str>, Error> {
        let raw = self.raw_value;
        // (Searched a few bytes at a time: a big avatar's number lists are megabytes of
        // attribute values, read byte by byte a tenth of its load.)
        let b = raw.as_bytes();
        let needs =
            memchr::memchr3(b'&', b'\t', b'\n', b).is_some() || memchr::memchr(b'\r', b).is_some();
        if !needs {
            return Ok(Cow::Borrowed(raw));
        }
        let mut out = String::with_capacity(raw.len());
        let mut rest = raw;
        let mut at = self.value_offset;
        while let Some(i) = rest.find(['&', '\t', '\n', '\r']) {
            out.push_str(&rest[..i]);
            let c = rest.as_bytes()[i];
            if c == b'&' {
                let (ch, len) = reference(&rest[i..], at + i)?;
                out.push(ch);
                rest = &rest[i + len..];
                at += i + len;
            } else {
                // \r\n counts as one line break.
                let len = if c == b'\r' && rest.as_bytes().get(i + 1) == Some(&b'\n') {
                    2
                } else {
                    1
                };
                out.push(' ');
                rest = &rest[i + len..];
                at += i + len;
            }
        }
        out.push_str(rest);
        Ok(Cow::Owned(out))
    }
}

/// Decodes the reference at the start of `s` (which begins with `&`); returns it and its
/// length in bytes.
fn reference(s: &str, offset: usize) -> Result<(char, usize), Error> {
    // Searched in bytes: 40 bytes may end inside a multi-byte character, and `;` is ASCII,
    // so where it is found is a character boundary.
    let end = s.as_bytes()[..s.len().min(40)]
        .iter()
        .position(|&b| b == b';')
        .ok_or_else(|| {
            Error::new(
                offset,
                "`&` must start a reference such as `&amp;` (write `&amp;` for a literal `&`)",
            )
        })?;
    let body = &s[1..end];
    let ch = match body {
        "lt" => '<',
        "gt" => '>',
        "amp" => '&',
        "apos" => '\'',
        "quot" => '"',
        _ if body.starts_with("#x") => char_ref(&body[2..], 16, offset)?,
        _ if body.starts_with('#') => char_ref(&body[1..], 10, offset)?,
        _ => {
            return Err(Error::new(
                offset,
                format!("unknown entity `&{body};`: only &lt; &gt; &amp; &apos; &quot; and character references are understood"),
            ))
        }
    };
    Ok((ch, end + 1))
}

fn char_ref(digits: &str, radix: u32, offset: usize) -> Result<char, Error> {
    let bad = || {
        Error::new(
            offset,
            format!(
                "malformed character reference `&#{}{digits};`",
                if radix == 16 { "x" } else { "" }
            ),
        )
    };
    if digits.is_empty() || !digits.chars().all(|c| c.is_digit(radix)) {
        return Err(bad());
    }
    let n = u32::from_str_radix(digits, radix).map_err(|_| bad())?;
    match char::from_u32(n) {
        Some(c) if is_xml_char(c) => Ok(c),
        _ => Err(Error::new(
            offset,
            format!("character reference to U+{n:04X}, which XML does not allow"),
        )),
    }
}

fn is_xml_char(c: char) -> bool {
    matches!(c, '\t' | '\n' | '\r' | '\u{20}'..='\u{D7FF}' | '\u{E000}'..='\u{FFFD}' | '\u{10000}'..='\u{10FFFF}')
}

impl<'a> StartTag<'a> {
    /// The attributes in document order (validated when the tag was read).
    pub fn attrs(&self) -> Attrs<'a> {
        Attrs {
            rest: self.attrs,
            offset: self.attrs_offset,
        }
    }
}

/// Iterator over a start tag's attributes.
#[derive(Clone, Debug)]
pub struct Attrs<'a> {
    rest: &'a str,
    offset: usize,
}

impl<'a> Iterator for Attrs<'a> {
    type Item = Attr<'a>;

    fn next(&mut self) -> Option<Attr<'a>> {
        // The region was validated by `scan_attrs`; this re-walks it without checks.
        let b = self.rest.as_bytes();
        let mut i = 0;
        while i < b.len() && is_space(b[i]) {
            i += 1;
        }
        if i >= b.len() {
            return None;
        }
        let name_start = i;
        while i < b.len() && b[i] != b'=' && !is_space(b[i]) {
            i += 1;
        }
        let name = &self.rest[name_start..i];
        while b[i] != b'"' && b[i] != b'\'' {
            i += 1;
        }
        let q = b[i];
        let vstart = i + 1;
        let vend = vstart + find(q, &b[vstart..]).expect("validated");
        let attr = Attr {
            name,
            name_offset: self.offset + name_start,
            raw_value: &self.rest[vstart..vend],
            value_offset: self.offset + vstart,
        };
        self.offset += vend + 1;
        self.rest = &self.rest[vend + 1..];
        Some(attr)
    }
}

#[inline]
fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | b'\r')
}

#[inline]
fn is_name_start(b: u8) -> bool {
    b.is_ascii_alphabetic() || b == b'_' || b == b':' || b >= 0x80
}

#[inline]
fn is_name_char(b: u8) -> bool {
    is_name_start(b) || b.is_ascii_digit() || b == b'-' || b == b'.'
}

/// Limits of the tokenizer.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Deepest element nesting.
    pub max_depth: usize,
    /// Most attributes on one element.
    pub max_attrs: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_depth: 256,
            max_attrs: 256,
        }
    }
}

/// The pull tokenizer.
#[derive(Debug)]
pub struct Tokenizer<'a> {
    text: &'a str,
    pos: usize,
    stack: Vec<&'a str>,
    seen_root: bool,
    done: bool,
    limits: Limits,
    names: Vec<&'a str>,
    /// Reading a fragment (see [`Tokenizer::fragment`]).
    fragment: bool,
}

impl<'a> Tokenizer<'a> {
    pub fn new(text: &'a str) -> Self {
        Self::with_limits(text, Limits::default())
    }

    pub fn with_limits(text: &'a str, limits: Limits) -> Self {
        // A byte-order mark is not content.
        let pos = if text.starts_with('\u{feff}') { 3 } else { 0 };
        Tokenizer {
            text,
            pos,
            stack: Vec::new(),
            seen_root: false,
            done: false,
            limits,
            names: Vec::new(),
            fragment: false,
        }
    }

    /// Reads `text` from byte `from`, taken to be outside any markup, as a run of content
    /// inside elements opened before it: any number of elements side by side, and end tags
    /// of elements it did not open (given as [`Token::End`], their names unchecked).  Text
    /// outside its own elements must be white space; a DOCTYPE or an XML declaration there
    /// is an error.  For reading parts of one document on several threads: the reader of
    /// the whole document checks what such a part could not (the end tags' names, at
    /// `from` being outside markup), see [`Tokenizer::seek`].
    pub fn fragment(text: &'a str, from: usize, limits: Limits) -> Self {
        let mut t = Self::with_limits(text, limits);
        t.pos = next_boundary(text, from);
        t.seen_root = true;
        t.fragment = true;
        t
    }

    /// Goes on from byte `to` (not before the current position), skipping what lies
    /// between unread: for content read by a [`Tokenizer::fragment`] that ended there and
    /// held only whole elements, opened and closed between the two positions, so that
    /// the open elements are the same on both sides.
    pub fn seek(&mut self, to: usize) {
        debug_assert!(to >= self.pos);
        self.pos = next_boundary(self.text, to.max(self.pos));
    }

    /// Current element depth (open elements).
    pub fn depth(&self) -> usize {
        self.stack.len()
    }

    /// The byte offset the tokenizer has reached.
    pub fn position(&self) -> usize {
        self.pos
    }

    fn fail(&mut self, offset: usize, msg: impl Into<String>) -> Option<Result<Token<'a>, Error>> {
        self.done = true;
        Some(Err(Error::new(offset, msg)))
    }

    /// The next token, `None` at a well-formed end, or an error (after which `None`).
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> Option<Result<Token<'a>, Error>> {
        if self.done {
            return None;
        }
        let text = self.text;
        let bytes = text.as_bytes();
        let start = self.pos;
        if start >= bytes.len() {
            self.done = true;
            if let Some(open) = self.stack.last() {
                let open = *open;
                return self.fail(
                    bytes.len(),
                    format!("unexpected end of file: <{open}> is not closed"),
                );
            }
            if !self.seen_root {
                return self.fail(bytes.len(), "no root element: the document is empty");
            }
            return None;
        }
        if bytes[start] != b'<' {
            let end = find(b'<', &bytes[start..]).map_or(bytes.len(), |i| start + i);
            self.pos = end;
            let t = &text[start..end];
            if self.stack.is_empty() {
                if let Some(i) = t.bytes().position(|b| !is_space(b)) {
                    let what = if self.seen_root {
                        "after the root element"
                    } else {
                        "before the root element"
                    };
                    return self.fail(start + i, format!("text {what}"));
                }
            } else if let Some(i) = find_cdata_end(t.as_bytes()) {
                return self.fail(start + i, "`]]>` is not allowed in text");
            } else {
                // References in text are checked as in attribute values.
                for i in memchr::memchr_iter(b'&', t.as_bytes()) {
                    if let Err(e) = reference(&t[i..], start + i) {
                        self.done = true;
                        return Some(Err(e));
                    }
                }
            }
            return Some(Ok(Token::Text {
                text: t,
                offset: start,
            }));
        }
        let rest = &bytes[start..];
        if rest.starts_with(b"<!--") {
            let Some(i) = memchr::memmem::find(&rest[4..], b"--") else {
                return self.fail(
                    start,
                    "comment not closed: `-->` not found before end of input",
                );
            };
            if rest.get(4 + i + 2) != Some(&b'>') {
                return self.fail(start + 4 + i, "`--` is not allowed inside a comment");
            }
            self.pos = start + 4 + i + 3;
            return Some(Ok(Token::Comment { offset: start }));
        }
        if rest.starts_with(b"<![CDATA[") {
            if self.stack.is_empty() {
                return self.fail(start, "CDATA section outside the root element");
            }
            let Some(i) = memchr::memmem::find(&rest[9..], b"]]>") else {
                return self.fail(
                    start,
                    "CDATA section not closed: `]]>` not found before end of input",
                );
            };
            self.pos = start + 9 + i + 3;
            return Some(Ok(Token::CData {
                text: &text[start + 9..start + 9 + i],
                offset: start,
            }));
        }
        if rest.starts_with(b"<!DOCTYPE") {
            if self.seen_root || !self.stack.is_empty() {
                return self.fail(start, "DOCTYPE after the root element has started");
            }
            return self.doctype(start);
        }
        if rest.starts_with(b"<?") {
            let Some(i) = memchr::memmem::find(&rest[2..], b"?>") else {
                return self.fail(
                    start,
                    "processing instruction not closed: `?>` not found before end of input",
                );
            };
            let body = &text[start + 2..start + 2 + i];
            let target = body
                .split(|c: char| c.is_ascii_whitespace())
                .next()
                .unwrap_or("");
            if target.is_empty() || !is_name_start(target.as_bytes()[0]) {
                return self.fail(start + 2, "processing instruction needs a target name");
            }
            if target.eq_ignore_ascii_case("xml")
                && start != 0
                && !(start == 3 && text.starts_with('\u{feff}'))
            {
                return self.fail(
                    start,
                    "the XML declaration must be at the very start of the file",
                );
            }
            self.pos = start + 2 + i + 2;
            return Some(Ok(Token::Pi {
                target,
                offset: start,
            }));
        }
        if rest.starts_with(b"</") {
            let name_start = start + 2;
            let name_end = name_end(bytes, name_start);
            if name_end == name_start {
                return self.fail(name_start, "expected an element name after `</`");
            }
            let name = &text[name_start..name_end];
            let mut i = name_end;
            while i < bytes.len() && is_space(bytes[i]) {
                i += 1;
            }
            if i >= bytes.len() {
                return self.fail(
                    start,
                    format!("end tag </{name}> not closed: `>` not found before end of input"),
                );
            }
            if bytes[i] != b'>' {
                return self.fail(i, format!("expected `>` to close </{name}>"));
            }
            match self.stack.pop() {
                Some(open) if open == name => {}
                Some(open) => {
                    return self.fail(start, format!("expected </{open}>, found </{name}>"));
                }
                None if self.fragment => {}
                None => return self.fail(start, format!("</{name}> closes no open element")),
            }
            self.pos = i + 1;
            return Some(Ok(Token::End {
                name,
                offset: start,
            }));
        }
        if rest.starts_with(b"<!") {
            return self.fail(
                start,
                "unknown markup `<!`: expected a comment, CDATA section or DOCTYPE",
            );
        }
        // A start tag.
        let name_start = start + 1;
        if name_start >= bytes.len() || !is_name_start(bytes[name_start]) {
            return self.fail(
                name_start.min(bytes.len()),
                "expected an element name after `<`",
            );
        }
        let name_end = name_end(bytes, name_start);
        let name = &text[name_start..name_end];
        if self.stack.is_empty() && self.seen_root && !self.fragment {
            return self.fail(
                start,
                format!("a second root element <{name}>; a document has one"),
            );
        }
        let (attrs_end, close) = match self.scan_attrs(name_end, name) {
            Ok(v) => v,
            Err(e) => {
                self.done = true;
                return Some(Err(e));
            }
        };
        let empty = bytes[close] == b'/';
        self.pos = close + if empty { 2 } else { 1 };
        self.seen_root = true;
        if !empty {
            if self.stack.len() >= self.limits.max_depth {
                return self.fail(
                    start,
                    format!("elements nested more than {} deep", self.limits.max_depth),
                );
            }
            self.stack.push(name);
        }
        Some(Ok(Token::Start(StartTag {
            name,
            offset: start,
            empty,
            attrs: &text[name_end..attrs_end],
            attrs_offset: name_end,
        })))
    }

    /// Validates the attributes after a tag name; returns the end of the attribute region
    /// and the index of `>` or of the `/` of `/>`.
    fn scan_attrs(&mut self, from: usize, tag: &str) -> Result<(usize, usize), Error> {
        let text = self.text;
        let b = text.as_bytes();
        let mut i = from;
        self.names.clear();
        loop {
            let ws_start = i;
            while i < b.len() && is_space(b[i]) {
                i += 1;
            }
            if i >= b.len() {
                return Err(Error::new(
                    from - tag.len() - 1,
                    format!("tag <{tag}> not closed: `>` not found before end of input"),
                ));
            }
            match b[i] {
                b'>' => return Ok((i, i)),
                b'/' => {
                    if b.get(i + 1) == Some(&b'>') {
                        return Ok((i, i));
                    }
                    return Err(Error::new(
                        i,
                        format!("expected `/>` or `>` to close <{tag}>"),
                    ));
                }
                c if is_name_start(c) => {
                    if i == ws_start {
                        return Err(Error::new(i, "attributes must be separated by whitespace"));
                    }
                    let ns = i;
                    i = name_end(b, i);
                    let name = &text[ns..i];
                    if self.names.contains(&name) {
                        return Err(Error::new(
                            ns,
                            format!("attribute `{name}` appears twice on <{tag}>"),
                        ));
                    }
                    if self.names.len() >= self.limits.max_attrs {
                        return Err(Error::new(
                            ns,
                            format!("more than {} attributes on <{tag}>", self.limits.max_attrs),
                        ));
                    }
                    self.names.push(name);
                    while i < b.len() && is_space(b[i]) {
                        i += 1;
                    }
                    if b.get(i) != Some(&b'=') {
                        return Err(Error::new(
                            i.min(b.len()),
                            format!("expected `=` after attribute name `{name}`"),
                        ));
                    }
                    i += 1;
                    while i < b.len() && is_space(b[i]) {
                        i += 1;
                    }
                    let q = match b.get(i) {
                        Some(&q @ (b'"' | b'\'')) => q,
                        _ => {
                            return Err(Error::new(
                                i.min(b.len()),
                                format!("the value of attribute `{name}` must be in quotes"),
                            ));
                        }
                    };
                    let vs = i + 1;
                    let Some(len) = find(q, &b[vs..]) else {
                        return Err(Error::new(
                            i,
                            format!("the value of attribute `{name}` is not closed"),
                        ));
                    };
                    if let Some(lt) = find(b'<', &b[vs..vs + len]) {
                        return Err(Error::new(
                            vs + lt,
                            format!("`<` is not allowed in attribute values (in `{name}`)"),
                        ));
                    }
                    i = vs + len + 1;
                }
                _ => {
                    return Err(Error::new(
                        i,
                        format!(
                        "unexpected character in <{tag}>: expected an attribute name, `>` or `/>`"
                    ),
                    ))
                }
            }
        }
    }

    fn doctype(&mut self, start: usize) -> Option<Result<Token<'a>, Error>> {
        let b = self.text.as_bytes();
        let mut i = start + 9;
        let mut subset = None;
        let mut quote = 0u8;
        while i < b.len() {
            let c = b[i];
            if quote != 0 {
                if c == quote {
                    quote = 0;
                }
            } else if c == b'"' || c == b'\'' {
                quote = c;
            } else if c == b'[' {
                // Internal subset: skip to the matching `]`, minding quotes and comments.
                let s = i + 1;
                let mut j = s;
                let mut q = 0u8;
                loop {
                    if j >= b.len() {
                        return self
                            .fail(start, "DOCTYPE internal subset not closed: `]` not found");
                    }
                    let d = b[j];
                    if q != 0 {
                        if d == q {
                            q = 0;
                        }
                    } else if b[j..].starts_with(b"<!--") {
                        match memchr::memmem::find(&b[j + 4..], b"-->") {
                            Some(k) => j += 4 + k + 2,
                            None => {
                                return self.fail(
                                    j,
                                    "comment not closed: `-->` not found before end of input",
                                )
                            }
                        }
                    } else if d == b'"' || d == b'\'' {
                        q = d;
                    } else if d == b']' {
                        break;
                    }
                    j += 1;
                }
                subset = Some(&self.text[s..j]);
                i = j;
            } else if c == b'>' {
                self.pos = i + 1;
                return Some(Ok(Token::DocType {
                    internal_subset: subset,
                    offset: start,
                }));
            }
            i += 1;
        }
        self.fail(
            start,
            "DOCTYPE not closed: `>` not found before end of input",
        )
    }
}

/// `at`, or the next character boundary after it (the end at most).
fn next_boundary(text: &str, at: usize) -> usize {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at += 1;
    }
    at
}

/// Position of `]]>` in `b` (cheap when there is no `]`, the usual case).
fn find_cdata_end(b: &[u8]) -> Option<usize> {
    let mut from = 0;
    while let Some(i) = find(b']', &b[from..]) {
        if b[from + i..].starts_with(b"]]>") {
            return Some(from + i);
        }
        from += i + 1;
    }
    None
}

/// The first `c` in `b`.  Attribute values and the text between tags are mostly a few
/// bytes long, where a plain loop is cheaper than a call of `memchr`; longer ones are
/// searched with it after the first 16 bytes.
#[inline]
fn find(c: u8, b: &[u8]) -> Option<usize> {
    let head = &b[..b.len().min(16)];
    if let Some(i) = head.iter().position(|&x| x == c) {
        return Some(i);
    }
    if b.len() > 16 {
        memchr::memchr(c, &b[16..]).map(|i| i + 16)
    } else {
        None
    }
}

fn name_end(b: &[u8], from: usize) -> usize {
    let mut i = from;
    while i < b.len() && is_name_char(b[i]) {
        i += 1;
    }
    i
}

/// Checks text content for references: returns the decoded text (borrowed when there are
/// none) or the first bad reference.
pub fn decode_text(text: &str, offset: usize) -> Result<Cow<'_, str>, Error> {
    if !text.contains('&') {
        return Ok(Cow::Borrowed(text));
    }
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    let mut at = offset;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let (d, len) = reference(&rest[i..], at + i)?;
        out.push(d);
        rest = &rest[i + len..];
        at += i + len;
    }
    out.push_str(rest);
    Ok(Cow::Owned(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tokens(s: &str) -> Result<Vec<Token<'_>>, Error> {
        let mut t = Tokenizer::new(s);
        let mut out = Vec::new();
        while let Some(r) = t.next() {
            out.push(r?);
        }
        Ok(out)
    }

    fn err(s: &str) -> Error {
        tokens(s).unwrap_err()
    }

    /// Found by the `signstep` fuzz target: an `&` with no `;` in the next 40 bytes, the
    /// 40th inside a multi-byte character (here U+FEFF), sliced a `str` off a character
    /// boundary and panicked.
    #[test]
    fn an_unterminated_reference_before_a_multibyte_character_is_an_error() {
        for pad in 30..45 {
            let value = format!("&{}\u{feff}\u{feff} rest", "x".repeat(pad));
            let doc = format!("<a v=\"{value}\">&{}\u{feff}</a>", "y".repeat(pad));
            let mut t = Tokenizer::new(&doc);
            while let Some(r) = t.next() {
                match r {
                    Ok(Token::Start(s)) => {
                        for a in s.attrs() {
                            assert!(a.value().is_err());
                        }
                    }
                    Ok(_) => {}
                    Err(_) => break,
                }
            }
        }
    }

    #[test]
    fn a_small_document() {
        let doc = "\u{feff}<?xml version=\"1.0\"?>\n<!DOCTYPE a [ <!ENTITY x \"]>\"> ]>\n<!-- c -->\n<a x='1' y = \"a&amp;b&#x41;&#66;\n\">t<b/><![CDATA[<z>]]></a>\n";
        let t = tokens(doc).unwrap();
        let starts: Vec<&str> = t
            .iter()
            .filter_map(|t| match t {
                Token::Start(s) => Some(s.name),
                _ => None,
            })
            .collect();
        assert_eq!(starts, vec!["a", "b"]);
        let Token::Start(a) = t
            .iter()
            .find(|t| matches!(t, Token::Start(s) if s.name == "a"))
            .unwrap()
        else {
            panic!()
        };
        let attrs: Vec<(String, String)> = a
            .attrs()
            .map(|x| (x.name.to_string(), x.value().unwrap().into_owned()))
            .collect();
        assert_eq!(
            attrs,
            vec![("x".into(), "1".into()), ("y".into(), "a&bAB ".into())]
        );
        let y = a.attrs().nth(1).unwrap();
        assert_eq!(&doc[y.value_offset..y.value_offset + 5], "a&amp");
        assert_eq!(&doc[y.name_offset..y.name_offset + 1], "y");
        assert!(t
            .iter()
            .any(|t| matches!(t, Token::CData { text: "<z>", .. })));
        assert!(t.iter().any(
            |t| matches!(t, Token::DocType { internal_subset: Some(s), .. } if s.contains("ENTITY"))
        ));
    }

    #[test]
    fn well_formedness_errors_have_offsets() {
        assert_eq!(err("<a></b>").offset, 3);
        assert!(err("<a></b>").message.contains("expected </a>, found </b>"));
        assert!(err("<a>").message.contains("<a> is not closed"));
        assert!(err("<a x='1' x='2'/>").message.contains("appears twice"));
        assert_eq!(err("<a x='1' x='2'/>").offset, 9);
        assert!(err("<a x=1/>").message.contains("must be in quotes"));
        assert!(err("<a x='1'y='2'/>")
            .message
            .contains("separated by whitespace"));
        assert!(err("<a x='<'/>").message.contains("`<` is not allowed"));
        assert!(err("<a/><b/>").message.contains("second root"));
        assert!(err("x<a/>").message.contains("before the root"));
        assert!(err("<a/>x").message.contains("after the root"));
        assert!(err("").message.contains("empty"));
        assert!(err("<a><!-- x -- y --></a>").message.contains("`--`"));
        assert!(err("<a>]]></a>").message.contains("]]>"));
        assert!(err("<a").message.contains("not closed"));
        assert!(err("<a x='1").message.contains("not closed"));
        assert!(err("</a>").message.contains("closes no open element"));
        assert!(err("<1a/>").message.contains("element name"));
        assert!(err(" <?xml version='1.0'?><a/>")
            .message
            .contains("very start"));
        assert!(err("<!DOCTYPE a [ <!ENTITY x 'y'> <a/>")
            .message
            .contains("internal subset"));
    }

    #[test]
    fn references() {
        let a = |v: &'static str| Attr {
            name: "a",
            name_offset: 0,
            raw_value: v,
            value_offset: 10,
        };
        assert_eq!(a("&lt;&gt;&amp;&apos;&quot;").value().unwrap(), "<>&'\"");
        assert_eq!(a("&#65;&#x1F600;").value().unwrap(), "A\u{1F600}");
        let e = a("ab&lol;").value().unwrap_err();
        assert_eq!(e.offset, 12);
        assert!(e.message.contains("unknown entity `&lol;`"));
        assert!(a("&#0;").value().is_err());
        assert!(a("&#xZZ;").value().is_err());
        assert!(a("& x").value().is_err());
        assert!(a("&#99999999999;").value().is_err());
        assert_eq!(decode_text("a&amp;b", 0).unwrap(), "a&b");
    }

    /// An unknown entity in text content is the same error as in an attribute value.
    #[test]
    fn text_references_are_checked_like_attribute_references() {
        let e = err("<a>ok &amp; &#65; then &bogus; here</a>");
        assert_eq!(e.offset, 23);
        assert!(
            e.message.contains("unknown entity `&bogus;`"),
            "{}",
            e.message
        );
        let e = err("<a>a & b</a>");
        assert!(
            e.message.contains("must start a reference"),
            "{}",
            e.message
        );
        assert!(tokens("<a>&lt;&#x41;&quot;</a>").is_ok());
    }

    #[test]
    fn a_fragment_holds_elements_side_by_side_and_closes_outer_ones() {
        let s = "<r><a>\n<b x='1'/><c>t</c>\n</a><d/></r>";
        let from = s.find("<b").unwrap();
        let mut t = Tokenizer::fragment(s, from, Limits::default());
        let mut got = Vec::new();
        while let Some(r) = t.next() {
            got.push(match r.unwrap() {
                Token::Start(st) => format!("<{}", st.name),
                Token::End { name, .. } => format!("</{name}"),
                Token::Text { text, .. } => format!("{text:?}"),
                _ => "?".into(),
            });
        }
        assert_eq!(
            got,
            ["<b", "<c", "\"t\"", "</c", "\"\\n\"", "</a", "<d", "</r"]
        );
        // From inside a character: from the next one.
        let m = "<r>é<a/></r>";
        let mut t = Tokenizer::fragment(m, 4, Limits::default());
        assert_eq!(t.position(), 5);
        assert!(matches!(t.next(), Some(Ok(Token::Start(_)))));
        // Not outside markup where the fragment starts: text outside its elements.
        let mut t = Tokenizer::fragment(s, from, Limits::default());
        t.seek(from + 1);
        assert!(t.next().unwrap().is_err());
        // The whole document's reader goes on after the fragment's whole elements.
        let mut t = Tokenizer::new(s);
        for _ in 0..3 {
            t.next().unwrap().unwrap();
        }
        assert_eq!(t.position(), from);
        t.seek(s.find("\n</a>").unwrap());
        let rest: Vec<_> = std::iter::from_fn(|| t.next())
            .map(|r| r.unwrap())
            .collect();
        assert_eq!(rest.len(), 4, "{rest:?}");
    }

    #[test]
    fn depth_limit() {
        let s = "<a>".repeat(300);
        let mut t = Tokenizer::new(&s);
        let mut last = None;
        while let Some(r) = t.next() {
            last = Some(r);
        }
        assert!(last
            .unwrap()
            .unwrap_err()
            .message
            .contains("nested more than 256"));
    }
}
