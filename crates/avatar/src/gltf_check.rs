//! Accessor bounds of a glTF file, checked on its JSON before anything is read: every
//! accessor must fit its buffer view and every buffer view its buffer (glTF 2.0 §3.6.2), so
//! that no accessor can claim 2^31 or 2^61 elements over a 64-byte buffer and no reader
//! is asked to produce more elements than the file holds.

use serde_json::Value;

/// Largest accessor without a buffer view (its elements are zeros, made on reading), in
/// bytes: the avatar file limit.
const MAX_IMPLICIT_BYTES: u128 = crate::MAX_FILE_BYTES as u128;

/// Bytes of one element: components × size, matrix columns padded to 4 bytes (§3.6.2.4).
fn element_size(a: &Value) -> Option<u128> {
    let comp: u128 = match a["componentType"].as_u64()? {
        5120 | 5121 => 1,
        5122 | 5123 => 2,
        5125 | 5126 => 4,
        _ => return None,
    };
    Some(match (a["type"].as_str()?, comp) {
        ("SCALAR", c) => c,
        ("VEC2", c) => 2 * c,
        ("VEC3", c) => 3 * c,
        ("VEC4", c) => 4 * c,
        ("MAT2", 1) => 8,
        ("MAT2", c) => 4 * c,
        ("MAT3", 1) => 12,
        ("MAT3", 2) => 24,
        ("MAT3", c) => 9 * c,
        ("MAT4", c) => 16 * c,
        _ => return None,
    })
}

fn int(v: &Value, what: &str, at: &str) -> Result<u128, String> {
    match &v[what] {
        Value::Null => Ok(0),
        x => x
            .as_u64()
            .map(u128::from)
            .ok_or_else(|| format!("{at}: {what} must be a whole number of 0 or more, not {x}")),
    }
}

/// The byte range `[offset, offset + len)` of view `index` inside its buffer, checked.
fn view_len(v: &Value, index: &Value, at: &str) -> Result<u128, String> {
    let views = v["bufferViews"]
        .as_array()
        .map_or(&[][..], |a| a.as_slice());
    let i = index
        .as_u64()
        .ok_or_else(|| format!("{at}: bufferView must be an index, not {index}"))?;
    let view = views.get(i as usize).ok_or_else(|| {
        format!(
            "{at}: names buffer view {i}, but the file has {}",
            views.len()
        )
    })?;
    let vat = format!("buffer view {i}");
    let len = int(view, "byteLength", &vat)?;
    let off = int(view, "byteOffset", &vat)?;
    let buffers = v["buffers"].as_array().map_or(&[][..], |a| a.as_slice());
    let b = view["buffer"].as_u64().unwrap_or(u64::MAX);
    let buffer = buffers.get(b as usize).ok_or_else(|| {
        format!(
            "{vat}: names buffer {}, but the file has {}",
            view["buffer"],
            buffers.len()
        )
    })?;
    let blen = int(buffer, "byteLength", &format!("buffer {b}"))?;
    if off + len > blen {
        return Err(format!(
            "{vat}: bytes {off}..{} lie outside buffer {b}, which has {blen} bytes",
            off + len
        ));
    }
    Ok(len)
}

/// Checks every accessor (and its sparse storage) against its buffer view.
pub(crate) fn accessors(v: &Value) -> Result<(), String> {
    for (k, a) in v["accessors"].as_array().into_iter().flatten().enumerate() {
        let at = format!("accessor {k}");
        let Some(size) = element_size(a) else {
            continue; // the gltf crate reports a bad type
        };
        let count = int(a, "count", &at)?;
        if count == 0 {
            return Err(format!(
                "{at}: count is 0; glTF accessors hold at least one element"
            ));
        }
        if a["bufferView"].is_null() {
            if count * size > MAX_IMPLICIT_BYTES {
                return Err(format!(
                    "{at}: {count} elements of {size} bytes with no buffer view: more than the {} limit",
                    bounded::human_bytes(MAX_IMPLICIT_BYTES as u64)
                ));
            }
        } else {
            let len = view_len(v, &a["bufferView"], &at)?;
            let view = &v["bufferViews"][a["bufferView"].as_u64().unwrap_or(0) as usize];
            let stride = match int(view, "byteStride", &at)? {
                0 => size,
                s => s,
            };
            let offset = int(a, "byteOffset", &at)?;
            let need = offset + stride * (count - 1) + size;
            if need > len {
                return Err(format!(
                    "{at}: {count} elements of {size} bytes (stride {stride}, from byte {offset}) need {need} bytes, but buffer view {} has {len}",
                    a["bufferView"]
                ));
            }
        }
        let sparse = &a["sparse"];
        if sparse.is_object() {
            let n = int(sparse, "count", &at)?;
            if n == 0 || n > count {
                return Err(format!(
                    "{at}: sparse count {n} must be from 1 to the accessor's count {count}"
                ));
            }
            let idx = &sparse["indices"];
            let isize = match idx["componentType"].as_u64() {
                Some(5121) => 1,
                Some(5123) => 2,
                Some(5125) => 4,
                other => {
                    return Err(format!(
                        "{at}: sparse indices have component type {other:?}; expected 5121, 5123 or 5125"
                    ))
                }
            };
            for (what, part, each) in [("indices", idx, isize), ("values", &sparse["values"], size)]
            {
                let pat = format!("{at} sparse {what}");
                let len = view_len(v, &part["bufferView"], &pat)?;
                let need = int(part, "byteOffset", &pat)? + n * each;
                if need > len {
                    return Err(format!(
                        "{pat}: {n} elements of {each} bytes need {need} bytes, but buffer view {} has {len}",
                        part["bufferView"]
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Every image names its data: a `bufferView` with a `mimeType`, or a `uri` (the gltf
/// crate unwraps them when the image is used).
pub(crate) fn images(v: &Value) -> Result<(), String> {
    for (k, im) in v["images"].as_array().into_iter().flatten().enumerate() {
        if !im["bufferView"].is_null() {
            if !im["mimeType"].is_string() {
                return Err(format!(
                    "images[{k}] is stored in a buffer view but has no mimeType (image/png or image/jpeg)"
                ));
            }
        } else if !im["uri"].is_string() {
            return Err(format!(
                "images[{k}] has neither a uri nor a bufferView: where is the image?"
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn images_must_say_where_their_data_is() {
        let ok: Value = serde_json::from_str(
            r#"{"images": [{"uri": "a.png"}, {"bufferView": 0, "mimeType": "image/png"}]}"#,
        )
        .unwrap();
        assert!(images(&ok).is_ok());
        for bad in [r#"{"images": [{}]}"#, r#"{"images": [{"bufferView": 0}]}"#] {
            let v: Value = serde_json::from_str(bad).unwrap();
            assert!(images(&v).is_err(), "{bad}");
        }
    }

    fn doc(accessor: &str) -> Value {
        serde_json::from_str(&format!(
            r#"{{"buffers": [{{"byteLength": 64}}],
                "bufferViews": [{{"buffer": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 16, "byteStride": 16}}],
                "accessors": [{accessor}]}}"#
        ))
        .unwrap()
    }

    #[test]
    fn accessors_that_fit_pass() {
        for a in [
            r#"{"bufferView": 0, "componentType": 5126, "type": "VEC3", "count": 4}"#,
            r#"{"bufferView": 0, "byteOffset": 36, "componentType": 5126, "type": "VEC3", "count": 1}"#,
            r#"{"bufferView": 1, "componentType": 5126, "type": "VEC3", "count": 1}"#,
            r#"{"componentType": 5126, "type": "VEC3", "count": 1000}"#,
        ] {
            accessors(&doc(a)).unwrap_or_else(|e| panic!("{a}: {e}"));
        }
    }

    #[test]
    fn impossible_counts_are_refused() {
        let cases = [
            (
                r#"{"bufferView": 0, "componentType": 5126, "type": "VEC3", "count": 2147483648}"#,
                "accessor 0: 2147483648 elements of 12 bytes (stride 12, from byte 0) need 25769803776 bytes, but buffer view 0 has 48",
            ),
            (
                r#"{"bufferView": 0, "componentType": 5126, "type": "VEC3", "count": 2305843009213693952}"#,
                "accessor 0: 2305843009213693952 elements of 12 bytes",
            ),
            (
                r#"{"bufferView": 0, "componentType": 5126, "type": "MAT4", "count": 2147483648}"#,
                "need 137438953472 bytes, but buffer view 0 has 48",
            ),
            (
                r#"{"bufferView": 0, "componentType": 5125, "type": "SCALAR", "count": 13}"#,
                "accessor 0: 13 elements of 4 bytes (stride 4, from byte 0) need 52 bytes",
            ),
            (
                r#"{"bufferView": 1, "componentType": 5126, "type": "VEC3", "count": 2}"#,
                "(stride 16, from byte 0) need 28 bytes, but buffer view 1 has 16",
            ),
            (
                r#"{"componentType": 5126, "type": "VEC3", "count": 2305843009213693952}"#,
                "with no buffer view: more than the 1 GiB limit",
            ),
            (
                r#"{"bufferView": 5, "componentType": 5126, "type": "VEC3", "count": 1}"#,
                "accessor 0: names buffer view 5, but the file has 2",
            ),
            (
                r#"{"bufferView": 0, "componentType": 5126, "type": "VEC3", "count": 0}"#,
                "count is 0",
            ),
            (
                r#"{"bufferView": 0, "componentType": 5126, "type": "VEC3", "count": 4,
                    "sparse": {"count": 3, "indices": {"bufferView": 1, "componentType": 5125},
                               "values": {"bufferView": 1}}}"#,
                "accessor 0 sparse values: 3 elements of 12 bytes need 36 bytes, but buffer view 1 has 16",
            ),
        ];
        for (a, want) in cases {
            let e = accessors(&doc(a)).unwrap_err();
            assert!(e.contains(want), "{a}:\n{e}");
        }
    }

    #[test]
    fn views_must_fit_their_buffers() {
        let v: Value = serde_json::from_str(
            r#"{"buffers": [{"byteLength": 64}],
                "bufferViews": [{"buffer": 0, "byteOffset": 32, "byteLength": 48}],
                "accessors": [{"bufferView": 0, "componentType": 5126, "type": "SCALAR", "count": 1}]}"#,
        )
        .unwrap();
        let e = accessors(&v).unwrap_err();
        assert_eq!(
            e,
            "buffer view 0: bytes 32..80 lie outside buffer 0, which has 64 bytes"
        );
    }
}
