//! Tokenizes arbitrary text; offsets must stay inside the input and on char boundaries.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut t = xml::Tokenizer::new(text);
    while let Some(r) = t.next() {
        match r {
            Ok(xml::Token::Start(tag)) => {
                for a in tag.attrs() {
                    assert!(text.is_char_boundary(a.value_offset));
                    let _ = a.value();
                }
            }
            Ok(_) => {}
            Err(e) => {
                assert!(e.offset <= text.len());
                break;
            }
        }
    }
});
