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

fn flood_script(turns: usize) -> String {
    let mut s = String::from("<signstep><library name=\"t\"><action name=\"flood\"><seq>\n");
    for _ in 0..turns {
        s.push_str("<turn part=\"l_elbow\"><rotation axis=\"x\" angle=\"3\"/><time value=\"0.01\" unit=\"second\"/></turn>\n");
    }
    s.push_str("</seq></action></library></signstep>\n");
    s
}

/// 10^4 turns past a joint limit: 100 warnings printed, the rest summarised by kind, every
/// one counted; `timeline` (warnings on stderr) caps the same way.
#[test]
fn warning_floods_are_capped_and_summarised() {
    let d = scratch("flood");
    let p = d.join("flood.signstep.xml");
    std::fs::write(&p, flood_script(10_000)).unwrap();
    let out = gebaar(&["check", path_str(&p)]);
    let s = ok(&out);
    // The first 100 are kept; the same message at several lines is printed once.
    let printed = s.lines().filter(|l| l.contains(": warning: ")).count();
    assert!((1..=100).contains(&printed), "{printed}");
    assert!(
        s.contains("  = note: the same warning at 49 more places: "),
        "{s}"
    );
    assert!(
        s.contains(": note: 9900 more diagnostics not shown (9900 joint limit)\n"),
        "{s}"
    );
    assert!(
        s.contains(": ok: 1 action, plays `t/flood` (100.000 s), 10000 warnings"),
        "{s}"
    );
    assert!(s.len() < 20_000, "{} bytes printed", s.len());
    let out = gebaar(&["timeline", path_str(&p), "--json"]);
    let e = stderr(&out);
    assert!(
        e.contains(": note: 9900 more diagnostics not shown (9900 joint limit)"),
        "{e}"
    );
    assert!(e.len() < 20_000, "{} bytes printed", e.len());
}

/// The same warning at several places of an avatar file is printed once.
#[test]
fn repeated_avatar_warnings_are_grouped() {
    let f = repo().join("tests/bad-avatars/repeated-warnings.wrl");
    let out = gebaar(&["avatar", "info", path_str(&f)]);
    let s = ok(&out);
    assert_eq!(s.matches("has a zero axis").count(), 1, "{s}");
    // Rendering with it: the same on standard error.
    let png = scratch("grouped").join("g.png");
    let out = gebaar(&[
        "render",
        &example("hello.signstep.xml"),
        "--avatar",
        path_str(&f),
        "--size",
        "64x64",
        "-o",
        path_str(&png),
    ]);
    assert_eq!(
        stderr(&out).matches("has a zero axis").count(),
        1,
        "{}",
        stderr(&out)
    );
}

/// Pixels of `img` that differ from its top-left (background) pixel.
fn drawn_pixels(png: &std::path::Path) -> usize {
    let img = render::write::read_png(png).unwrap();
    let bg = img.pixel(0, 0);
    (0..img.height)
        .flat_map(|y| (0..img.width).map(move |x| (x, y)))
        .filter(|&(x, y)| img.pixel(x, y) != bg)
        .count()
}

/// A file of joints and a site, no geometry: a note, and a rendering of its skeleton
/// (balls and bones) instead of a blank image.
#[test]
fn a_skeleton_without_geometry_renders_as_joints_and_bones() {
    let f = repo().join("tests/bad-avatars/skeleton-only.x3d");
    let png = scratch("skeleton-only").join("s.png");
    let out = gebaar(&[
        "render",
        &example("hello.signstep.xml"),
        "--avatar",
        path_str(&f),
        "--size",
        "160x160",
        "-o",
        path_str(&png),
    ]);
    ok(&out);
    assert!(
        stderr(&out).contains("warning: the file has no geometry, only a skeleton (6 joints, 1 site); renderings draw the skeleton as joints and bones"),
        "{}",
        stderr(&out)
    );
    let n = drawn_pixels(&png);
    assert!(n > 300, "only {n} pixels drawn");
}
