//! The one-handed manual alphabet A–Z (as NGT uses it), shipped with Gebaar and written by
//! the project in SiGML's gestural form (`data/alphabet.sigml`; the letters' table is in
//! `docs/fingerspelling.md`).  A gloss that a dictionary lacks can be fingerspelled letter
//! by letter: [`spell`] gives the letters' named actions in order.
//!
//! The alphabet is parsed once, on first use, by the ordinary SiGML parser.  Each letter is
//! a whole sign: from rest into the letter's posture (and movement, for J and Z), a short
//! hold, back to rest; the sign's `speed` makes it quicker than a lexical sign.

use crate::score::{NamedAction, Score};
use crate::NotationParser;
use std::fmt;
use std::sync::LazyLock;

/// The alphabet's SiGML text, as embedded (for tools that show it).
pub const ALPHABET_SOURCE: &str = include_str!("../data/alphabet.sigml");

/// The name the alphabet's score is parsed under (it appears in messages).
pub const ALPHABET_NAME: &str = "alphabet.sigml";

static ALPHABET: LazyLock<Score> = LazyLock::new(|| {
    let score = crate::sigml::Sigml
        .parse(ALPHABET_NAME, ALPHABET_SOURCE)
        .unwrap_or_else(|d| panic!("the embedded manual alphabet does not parse: {d:?}"));
    // The letters must be in order A–Z, so that `letter` can index them.
    for (i, c) in ('A'..='Z').enumerate() {
        let name = score.libraries[0]
            .actions
            .get(i)
            .and_then(|a| a.name.as_deref());
        assert_eq!(
            name,
            Some(c.encode_utf8(&mut [0; 4]) as &str),
            "the embedded manual alphabet has its letters out of order"
        );
    }
    score
});

/// The parsed alphabet: one library whose first 26 actions are the letters A–Z in order
/// (named `A` … `Z`), followed by the parser's `(all signs)` action.
pub fn alphabet() -> &'static Score {
    &ALPHABET
}

/// The letter's sign for `c` (A–Z, either case); `None` for every other character.
pub fn letter(c: char) -> Option<&'static NamedAction> {
    if !c.is_ascii_alphabetic() {
        return None;
    }
    let i = (c.to_ascii_uppercase() as u8 - b'A') as usize;
    ALPHABET.libraries[0].actions.get(i)
}

/// A character the manual alphabet has no letter for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FingerspellError {
    /// The word asked for.
    pub word: String,
    /// The character without a letter.
    pub character: char,
    /// Its place in the word, counted in characters from 0.
    pub index: usize,
}

impl fmt::Display for FingerspellError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "no letter for `{}` (character {} of `{}`); the manual alphabet has A–Z",
            self.character.escape_debug(),
            self.index + 1,
            self.word.escape_debug()
        )
    }
}

impl std::error::Error for FingerspellError {}

/// The letters of `word`, in order (A–Z, either case).  An empty word has no letters.  The
/// first character without a letter (a digit, a space, an accented letter, …) is the
/// error.
pub fn spell(word: &str) -> Result<Vec<&'static NamedAction>, FingerspellError> {
    word.chars()
        .enumerate()
        .map(|(index, character)| {
            letter(character).ok_or_else(|| FingerspellError {
                word: word.to_string(),
                character,
                index,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::target::BaseShape;
    use crate::ActionKind;

    #[test]
    fn the_alphabet_parses_without_warnings_and_has_26_letters() {
        let score = alphabet();
        assert!(
            score.warnings.is_empty(),
            "warnings: {:?}",
            score
                .warnings
                .iter()
                .map(|w| &w.message)
                .collect::<Vec<_>>()
        );
        let actions = &score.libraries[0].actions;
        // The 26 letters and the parser's "(all signs)".
        assert_eq!(actions.len(), 27);
        let hamgestural = ALPHABET_SOURCE.matches("<hamgestural_sign ").count();
        assert_eq!(hamgestural, 26, "the file holds 26 signs");
        for c in 'A'..='Z' {
            let a = letter(c).unwrap();
            assert_eq!(a.name.as_deref(), Some(c.to_string().as_str()));
            assert!(a.body.has_goals(), "{c} moves the hand");
        }
    }

    #[test]
    fn every_letter_parses_on_its_own_without_error_or_warning() {
        // Each sign alone, as a one-sign file: no error, no warning.
        let mut rest = ALPHABET_SOURCE;
        let mut n = 0;
        while let Some(start) = rest.find("<hamgestural_sign ") {
            let end = rest[start..].find("</hamgestural_sign>").unwrap() + start;
            let sign = &rest[start..end + "</hamgestural_sign>".len()];
            let text = format!("<sigml>{sign}</sigml>");
            let score = crate::sigml::Sigml
                .parse("letter.sigml", &text)
                .unwrap_or_else(|d| panic!("{sign}: {d:?}"));
            assert!(score.warnings.is_empty(), "{sign}: {:?}", score.warnings);
            n += 1;
            rest = &rest[end..];
        }
        assert_eq!(n, 26);
    }

    #[test]
    fn letters_are_case_insensitive_and_only_a_to_z() {
        assert_eq!(letter('a'), letter('A'));
        assert_eq!(letter('z').unwrap().name.as_deref(), Some("Z"));
        for c in ['é', '1', ' ', '-', 'ß', 'Å', '\u{0}', 'ａ'] {
            assert!(letter(c).is_none(), "{c:?}");
        }
    }

    #[test]
    fn spelling_a_word() {
        let hello = spell("hello").unwrap();
        assert_eq!(hello.len(), 5);
        let names: Vec<&str> = hello.iter().map(|a| a.name.as_deref().unwrap()).collect();
        assert_eq!(names, ["H", "E", "L", "L", "O"]);
        assert!(spell("").unwrap().is_empty());
    }

    #[test]
    fn an_unsupported_character_is_named_with_its_place() {
        let e = spell("café").unwrap_err();
        assert_eq!(e.character, 'é');
        assert_eq!(e.index, 3);
        assert_eq!(
            e.to_string(),
            "no letter for `é` (character 4 of `café`); the manual alphabet has A–Z"
        );
        let e = spell("r2d2").unwrap_err();
        assert_eq!((e.character, e.index), ('2', 1));
        let e = spell("new york").unwrap_err();
        assert_eq!((e.character, e.index), (' ', 3));
        assert!(e.to_string().contains("`new york`"));
    }

    /// The first handshape a letter takes.
    fn shape_of(a: &NamedAction) -> crate::target::ShapeSpec {
        let mut out = None;
        a.body.for_each_action(&mut |x| {
            if let (None, ActionKind::HandShape(h)) = (&out, &x.kind) {
                out = Some(h.shape.clone());
            }
        });
        out.expect("every letter takes a handshape")
    }

    #[test]
    fn letters_that_share_a_handshape_differ_in_orientation_or_movement() {
        let orient = |a: &NamedAction| {
            let mut out = Vec::new();
            a.body.for_each_action(&mut |x| {
                if let ActionKind::Orient(o) = &x.kind {
                    out.push((o.finger, o.palm));
                }
            });
            out
        };
        let paths = |a: &NamedAction| {
            let mut n = 0;
            a.body
                .for_each_action(&mut |x| n += matches!(x.kind, ActionKind::Path(_)) as usize);
            n
        };
        for (x, y) in [('K', 'P'), ('G', 'Q'), ('H', 'U'), ('I', 'J'), ('N', 'U')] {
            let (a, b) = (letter(x).unwrap(), letter(y).unwrap());
            assert_eq!(shape_of(a), shape_of(b), "{x} and {y} share a handshape");
            let (oa, ob) = (orient(a), orient(b));
            let first_differs =
                (oa[0].0 - ob[0].0).length() > 0.5 || (oa[0].1 - ob[0].1).length() > 0.5;
            assert!(
                first_differs || paths(a) != paths(b),
                "{x} and {y} differ in orientation or movement"
            );
        }
        // J and Z trace their letters.
        assert!(paths(letter('J').unwrap()) >= 1);
        assert!(paths(letter('Z').unwrap()) >= 3);
        assert_eq!(paths(letter('A').unwrap()), 0);
        // The closed-hand letters are told apart by the thumb: beside the index finger (A,
        // written as a flat hand with the fingers closed, the thumb in its place beside
        // them), across the fingers (S), under the bent index (T).
        let (a, s, t) = (
            shape_of(letter('A').unwrap()),
            shape_of(letter('S').unwrap()),
            shape_of(letter('T').unwrap()),
        );
        assert_eq!(a.base, BaseShape::Flat);
        assert_eq!(s.base, BaseShape::Fist);
        assert_eq!(t.base, BaseShape::Pinch12);
    }
}
