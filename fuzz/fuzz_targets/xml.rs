//! Tokenizes arbitrary text, whole and as a fragment from a place its first two bytes
//! choose (`Tokenizer::fragment`, as the two-thread SignSTEP reader does); offsets must stay
//! inside the input and on char boundaries, and a fragment's position only moves forward.
#![no_main]

use libfuzzer_sys::fuzz_target;

fn tokenize(text: &str, mut t: xml::Tokenizer<'_>) {
    let mut last = t.position();
    while let Some(r) = t.next() {
        assert!(t.position() >= last && t.position() <= text.len());
        last = t.position();
        match r {
            Ok(xml::Token::Start(tag)) => {
                assert!(text.is_char_boundary(tag.offset));
                for a in tag.attrs() {
                    assert!(text.is_char_boundary(a.value_offset));
                    let _ = a.value();
                }
            }
            Ok(xml::Token::End { offset, .. }) => assert!(text.is_char_boundary(offset)),
            Ok(_) => {}
            Err(e) => {
                assert!(e.offset <= text.len());
                break;
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    tokenize(text, xml::Tokenizer::new(text));
    if data.len() >= 2 {
        let from = usize::from(u16::from_le_bytes([data[0], data[1]])) % data.len();
        // A fragment starts outside markup: at a `<`, as the SignSTEP reader starts one.
        if let Some(i) = data[from..].iter().position(|&b| b == b'<') {
            tokenize(
                text,
                xml::Tokenizer::fragment(text, from + i, xml::Limits::default()),
            );
        }
    }
});
