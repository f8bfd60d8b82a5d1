//! Number fields read ahead on a second thread while the scene is parsed.
//!
//! The scene builds a node when it ends, and only then reads its number fields
//! (`Coordinate.point`, `IndexedFaceSet.coordIndex`, a joint's skin weights …): on a big
//! avatar about a third of the load.  A worker walks the file ahead of the parser, finds
//! the long number lists (`name [ numbers ]` in the classic encoding, exactly where the
//! parser's fast path finds a list's end; `name="numbers"` in XML) and reads them; when the scene asks for a field, it takes what the worker
//! read, waits for a read under way, or reads the field itself when the worker has not
//! reached it (the worker then skips it).  What the scene gets, values and errors, is what
//! reading the field on the spot gives: both read with [`crate::values`].  The worker
//! keeps at most [`AHEAD_BYTES`] of values the scene has not taken.

use crate::values::{self, ValueError};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};

/// Lists shorter than this are read where they are asked for.
const FROM_BYTES: usize = 32 << 10;
/// Files shorter than this get no worker.
const FILE_FROM_BYTES: usize = 1 << 20;
/// Most bytes of read values waiting for the scene.
const AHEAD_BYTES: usize = 8 << 20;

/// Whether a field of this name holds integers (`…Index`) or floats, for the fields the
/// scene reads as numbers; `None` for the others.
fn kind_of(field: &[u8]) -> Option<Kind> {
    if field.ends_with(b"Index") || field == b"index" {
        Some(Kind::Ints)
    } else if matches!(field, b"point" | b"vector" | b"color" | b"skinCoordWeight") {
        Some(Kind::Floats)
    } else {
        None
    }
}

/// How the file writes its fields.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Syntax {
    /// VRML97 and X3D classic: `name [ values ]`.
    Classic,
    /// X3D XML: `name="values"`.
    Xml,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Kind {
    Ints,
    Floats,
}

/// What was read.
pub(crate) enum Read {
    Ints(Result<Vec<i32>, ValueError>),
    Floats(Result<Vec<f32>, ValueError>),
}

impl Read {
    /// The memory it holds (what was reserved, not only what was filled).
    fn bytes(&self) -> usize {
        match self {
            Read::Ints(Ok(v)) => v.capacity() * 4,
            Read::Floats(Ok(v)) => v.capacity() * 4,
            _ => 0,
        }
    }
}

enum Slot {
    /// The worker is reading it.
    Reading,
    Done(Read),
    /// The scene read it itself; the worker skips it.
    Taken,
}

#[derive(Default)]
struct State {
    /// By the list's byte range in the file.
    slots: HashMap<(usize, usize), Slot>,
    /// Bytes of read values not yet taken.
    waiting: usize,
}

#[derive(Default)]
struct Shared {
    state: Mutex<State>,
    /// A read finished (the scene may be waiting for it).
    read: Condvar,
    /// Values were taken (the worker may be waiting for room).
    taken: Condvar,
    stop: AtomicBool,
}

/// The scene's end of the worker.
pub(crate) struct Prefetch {
    text: Arc<String>,
    shared: Arc<Shared>,
}

impl Prefetch {
    /// Starts a worker on `text` in `scope` when the file is long and the machine has two
    /// cores; the worker stops when the returned value is dropped.
    pub(crate) fn start<'s>(
        scope: &'s std::thread::Scope<'s, '_>,
        text: &Arc<String>,
        syntax: Syntax,
        max: usize,
    ) -> Option<Prefetch> {
        static TWO: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        let two =
            *TWO.get_or_init(|| std::thread::available_parallelism().is_ok_and(|n| n.get() >= 2));
        if text.len() < FILE_FROM_BYTES || !two {
            return None;
        }
        let shared = Arc::new(Shared::default());
        let (for_worker, worker_text) = (shared.clone(), text.clone());
        std::thread::Builder::new()
            .name("avatar numbers".into())
            .spawn_scoped(scope, move || {
                read_ahead(&worker_text, syntax, max, &for_worker)
            })
            .ok()?;
        Some(Prefetch {
            text: text.clone(),
            shared,
        })
    }

    /// What the worker read of `text[a..b]` as `kind`, waiting for it if it is being read;
    /// `None` when the caller is to read it.
    pub(crate) fn take(&self, text: &Arc<String>, a: usize, b: usize, kind: Kind) -> Option<Read> {
        if !Arc::ptr_eq(text, &self.text) || b - a < FROM_BYTES {
            return None;
        }
        let mut st = lock(&self.shared.state);
        loop {
            match st.slots.get(&(a, b)) {
                None => {
                    // Not reached yet: the worker will skip it.
                    st.slots.insert((a, b), Slot::Taken);
                    return None;
                }
                Some(Slot::Taken) => return None,
                Some(Slot::Reading) => {
                    st = self.shared.read.wait(st).unwrap_or_else(|p| p.into_inner());
                }
                Some(Slot::Done(read)) => {
                    let matches = matches!(
                        (read, kind),
                        (Read::Ints(_), Kind::Ints) | (Read::Floats(_), Kind::Floats)
                    );
                    let Some(Slot::Done(read)) = st.slots.insert((a, b), Slot::Taken) else {
                        unreachable!("the slot was read as done under the lock")
                    };
                    st.waiting -= read.bytes();
                    drop(st);
                    self.shared.taken.notify_all();
                    return matches.then_some(read);
                }
            }
        }
    }
}

#[cfg(test)]
impl Prefetch {
    /// How many lists the worker has read and the scene not taken.
    fn done(&self) -> usize {
        let st = lock(&self.shared.state);
        st.slots
            .values()
            .filter(|s| matches!(s, Slot::Done(_)))
            .count()
    }
}

impl Drop for Prefetch {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        // Wake a worker waiting for room.
        let _st = lock(&self.shared.state);
        self.shared.taken.notify_all();
    }
}

/// The worker: every long number list of `text` in file order.
fn read_ahead(text: &str, syntax: Syntax, max: usize, shared: &Shared) {
    let b = text.as_bytes();
    let mut from = 0;
    while let Some((name, s, e)) = next_list(b, syntax, &mut from) {
        if shared.stop.load(Ordering::Relaxed) {
            return;
        }
        let Some(kind) = kind_of(name) else {
            continue;
        };
        {
            let mut st = lock(&shared.state);
            while st.waiting > AHEAD_BYTES && !shared.stop.load(Ordering::Relaxed) {
                st = shared.taken.wait(st).unwrap_or_else(|p| p.into_inner());
            }
            if shared.stop.load(Ordering::Relaxed) {
                return;
            }
            if st.slots.contains_key(&(s, e)) {
                continue;
            }
            st.slots.insert((s, e), Slot::Reading);
        }
        // Should a read panic, the scene reads the list itself (and meets the same panic
        // there) instead of waiting for it for ever.
        let field = &text[s..e];
        let read = std::panic::catch_unwind(|| match kind {
            Kind::Ints => Read::Ints(values::ints(field, max)),
            Kind::Floats => Read::Floats(values::floats(field, max)),
        });
        let mut st = lock(&shared.state);
        let slot = match read {
            Ok(read) => {
                st.waiting += read.bytes();
                Slot::Done(read)
            }
            Err(_) => Slot::Taken,
        };
        st.slots.insert((s, e), slot);
        drop(st);
        shared.read.notify_all();
    }
}

/// The next long list from byte `*from` on: its field's name and its byte range as the
/// parser hands it to the scene (the brackets included; an XML value without its quotes).
/// The search goes on past what each look read, so the walk is linear in the file.
fn next_list<'a>(
    b: &'a [u8],
    syntax: Syntax,
    from: &mut usize,
) -> Option<(&'a [u8], usize, usize)> {
    loop {
        match syntax {
            Syntax::Classic => {
                let s = *from + memchr::memchr(b'[', &b[*from..])?;
                // The list ends where the parser's fast path ends it: at the first `]`,
                // with no string, comment or nested bracket before it.
                let rest = &b[s + 1..];
                let k = memchr::memchr3(b']', b'"', b'#', rest)?;
                *from = s + 1 + k + 1;
                if let Some(inner) = memchr::memrchr(b'[', &rest[..k]) {
                    // A list inside this one (`children [ Shape { … point [` …): go on
                    // from the innermost `[`, which ends at the same place.
                    *from = s + 1 + inner;
                    continue;
                }
                if rest[k] == b']'
                    && k + 2 >= FROM_BYTES
                    && memchr::memchr(b'{', &rest[..k]).is_none()
                {
                    return Some((name_before(b, s), s, s + k + 2));
                }
            }
            Syntax::Xml => {
                let eq = *from + memchr::memchr(b'=', &b[*from..])?;
                *from = eq + 1;
                let mut q = eq + 1;
                while q < b.len() && matches!(b[q], b' ' | b'\t' | b'\n' | b'\r') {
                    q += 1;
                }
                let Some(&quote @ (b'"' | b'\'')) = b.get(q) else {
                    continue;
                };
                let s = q + 1;
                let len = memchr::memchr(quote, &b[s..])?;
                *from = s + len + 1;
                // A value with a reference or a tab or line break is decoded into a copy
                // (attribute-value normalisation), not read from the file.
                let v = &b[s..s + len];
                if len >= FROM_BYTES
                    && memchr::memchr3(b'&', b'<', b'\t', v).is_none()
                    && memchr::memchr2(b'\n', b'\r', v).is_none()
                {
                    return Some((name_before(b, eq), s, s + len));
                }
            }
        }
    }
}

/// The word before byte `at` (a field name), whitespace skipped.
fn name_before(b: &[u8], at: usize) -> &[u8] {
    let mut end = at;
    while end > 0 && matches!(b[end - 1], b' ' | b'\t' | b'\n' | b'\r' | b',') {
        end -= 1;
    }
    let mut start = end;
    while start > 0 && (b[start - 1].is_ascii_alphanumeric() || b[start - 1] == b'_') {
        start -= 1;
    }
    &b[start..end]
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file of many long lists, some with a bad number, some the worker cannot take
    /// (a comment inside), asked for in order, out of order and twice.
    #[test]
    fn what_is_taken_is_what_reading_on_the_spot_gives() {
        let mut text = String::from("#VRML V2.0 utf8\n");
        let mut fields = Vec::new();
        let mut f = 0;
        while text.len() < 2 * FILE_FROM_BYTES {
            let (name, kind) = if f % 2 == 0 {
                ("point", Kind::Floats)
            } else {
                ("coordIndex", Kind::Ints)
            };
            text.push_str(&format!("Thing {{ {name} "));
            let a = text.len();
            text.push('[');
            for i in 0..9000 {
                if kind == Kind::Floats {
                    text.push_str(&format!("{}.{} ", i + f, i % 10));
                } else {
                    text.push_str(&format!("{} ", i + f));
                }
            }
            if f == 7 {
                text.push_str("oops ");
            }
            if f == 9 {
                text.push_str("# a comment\n");
            }
            text.push(']');
            fields.push((a, text.len(), kind));
            text.push_str(" }\n");
            f += 1;
        }
        let text = Arc::new(text);
        let on_spot = |a: usize, b: usize, kind: Kind| match kind {
            Kind::Ints => Read::Ints(values::ints(&text[a..b], 1_000_000)),
            Kind::Floats => Read::Floats(values::floats(&text[a..b], 1_000_000)),
        };
        let same = |x: &Read, y: &Read| match (x, y) {
            (Read::Ints(x), Read::Ints(y)) => x == y,
            (Read::Floats(x), Read::Floats(y)) => x == y,
            _ => false,
        };
        let mut taken = 0;
        std::thread::scope(|s| {
            let p = Prefetch::start(s, &text, Syntax::Classic, 1_000_000).expect("a worker");
            // The last field first (the worker has not reached it yet: the caller reads
            // it), then, once the worker has read the others (all but the one with a
            // comment), in order.
            let last = fields.len() - 1;
            assert!(p
                .take(&text, fields[last].0, fields[last].1, fields[last].2)
                .is_none());
            let t0 = std::time::Instant::now();
            while p.done() < fields.len() - 2 && t0.elapsed().as_secs() < 20 {
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
            let order = 0..fields.len();
            for k in order {
                let (a, b, kind) = fields[k];
                if let Some(r) = p.take(&text, a, b, kind) {
                    assert!(same(&r, &on_spot(a, b, kind)), "field {k}");
                    taken += 1;
                }
                // Asked for as the other kind, or again: the caller reads it.
                let other = if kind == Kind::Ints {
                    Kind::Floats
                } else {
                    Kind::Ints
                };
                assert!(p.take(&text, a, b, other).is_none());
                assert!(p.take(&text, a, b, kind).is_none());
            }
        });
        // Every list but the one with a comment and the one taken first.
        assert_eq!(taken, fields.len() - 2);
    }

    /// Every list [`next_list`] finds: (field name, the list's text).
    fn all_lists(text: &str, syntax: Syntax) -> Vec<(String, &str)> {
        let mut from = 0;
        let mut found = Vec::new();
        while let Some((name, s, e)) = next_list(text.as_bytes(), syntax, &mut from) {
            found.push((String::from_utf8_lossy(name).into_owned(), &text[s..e]));
        }
        found
    }

    #[test]
    fn lists_are_found_where_the_parsers_end_them() {
        let long = "1 2 3 ".repeat(FROM_BYTES / 4);
        // Classic: brackets included; a list with a comment or a nested bracket is left
        // to the parser; short lists are skipped.
        let classic = format!(
            "a [ 1 ] point [{long}] b [ # c\n {long}] children [ S {{ c C {{ vector [{long}] }} }} ] coordIndex\n[{long}]"
        );
        let found = all_lists(&classic, Syntax::Classic);
        let want = format!("[{long}]");
        assert_eq!(
            found.len(),
            3,
            "{:?}",
            found.iter().map(|f| &f.0).collect::<Vec<_>>()
        );
        assert_eq!((found[0].0.as_str(), found[0].1), ("point", want.as_str()));
        assert_eq!((found[1].0.as_str(), found[1].1), ("vector", want.as_str()));
        assert_eq!(
            (found[2].0.as_str(), found[2].1),
            ("coordIndex", want.as_str())
        );
        // XML: the value without its quotes; one with a reference is left to the parser.
        let xml = format!(
            "<Coordinate point = '{long}'/><IndexedFaceSet coordIndex=\"{long}&#32;\" normalIndex=\"{long}\n{long}\" index=\"{long}\"/>"
        );
        let found = all_lists(&xml, Syntax::Xml);
        assert_eq!(found.len(), 2);
        assert_eq!((found[0].0.as_str(), found[0].1), ("point", long.as_str()));
        assert_eq!((found[1].0.as_str(), found[1].1), ("index", long.as_str()));
    }

    #[test]
    fn names_before_lists() {
        let b = b"coord Coordinate { point\n [ 1 2 3 ] } coordIndex[0]";
        let at = b.iter().position(|&c| c == b'[').unwrap();
        assert_eq!(name_before(b, at), b"point");
        let at = b.iter().rposition(|&c| c == b'[').unwrap();
        assert_eq!(name_before(b, at), b"coordIndex");
        assert_eq!(name_before(b"[", 0), b"");
    }
}
