//! Odd input that is not an attack but must still be answered well (issue 13): negative
//! numbers after flags, warning floods, avatars without geometry.

mod common;
use common::*;

/// `--camera-pos -0.9,1.4,2` is a value, not a flag: negative numbers work after every
/// flag that takes numbers, with or without `=`.
#[test]
fn negative_numbers_after_flags_are_values() {
    let d = scratch("negative");
    let png = d.join("cam.png");
    let hello = example("hello.signstep.xml");
    ok(&gebaar(&[
        "render",
        &hello,
        "--camera-pos",
        "-0.9,1.4,2",
        "--look-at",
        "-0.1,1.2,-0.5",
        "--size",
        "64x64",
        "-o",
        path_str(&png),
    ]));
    assert!(png.is_file());
    // A negative value where none is allowed gets the flag's own range message.
    for (flag, want) in [
        ("--fps", "fps must be more than 0 and at most 240, not -3"),
        ("--at", "expected a time in seconds (0 or more), not `-3`"),
        (
            "--fov",
            "the field of view must be from 1 to 170 degrees, not -3",
        ),
    ] {
        let out = gebaar(&["render", &hello, flag, "-3", "-o", path_str(&png)]);
        assert_eq!(out.status.code(), Some(2), "{flag}");
        assert!(stderr(&out).contains(want), "{flag}: {}", stderr(&out));
    }
    let out = gebaar(&["poses", &hello, "--fps", "-3", "--json"]);
    assert!(
        stderr(&out).contains("fps must be more than 0"),
        "{}",
        stderr(&out)
    );
}
