//! `gebaar render`: every output kind, the contact sheet, and bad arguments.

use std::path::PathBuf;
use std::process::{Command, Output};

fn gebaar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gebaar"))
        .args(args)
        .output()
        .unwrap()
}

fn example(name: &str) -> String {
    format!("{}/../../examples/signs/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gebaar-render-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn png_gif_folder_and_contact_sheet() {
    let home = example("home.signstep.xml");
    let png = tmp("home.png");
    ok(&gebaar(&[
        "render",
        &home,
        "-o",
        png.to_str().unwrap(),
        "--size",
        "96x72",
        "--at",
        "0.8",
    ]));
    let img = render::write::read_png(&png).unwrap();
    assert_eq!((img.width, img.height), (96, 72));

    let gif = tmp("home.gif");
    let sheet = tmp("sheet.png");
    ok(&gebaar(&[
        "render",
        &home,
        "-o",
        gif.to_str().unwrap(),
        "--size",
        "64x48",
        "--fps",
        "4",
        "--contact-sheet",
        sheet.to_str().unwrap(),
    ]));
    let bytes = std::fs::read(&gif).unwrap();
    assert!(bytes.starts_with(b"GIF89a"));
    // 3.5 s at 4 fps: 15 frames, each with a graphic control extension.
    assert_eq!(
        bytes
            .windows(3)
            .filter(|w| *w == [0x21, 0xF9, 0x04])
            .count(),
        15
    );
    let s = render::write::read_png(&sheet).unwrap();
    assert!(s.width > 64 * 3 && s.height > 48 * 3);

    let dir = tmp("frames/");
    ok(&gebaar(&[
        "render",
        &home,
        "-o",
        dir.to_str().unwrap(),
        "--size",
        "32x24",
        "--fps",
        "2",
        "--camera",
        "left",
    ]));
    let n = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(n, 8);
    assert!(dir.join("frame_00000.png").is_file() && dir.join("frame_00007.png").is_file());
}

#[test]
fn explicit_camera_and_avatar() {
    let out = tmp("cam.png");
    ok(&gebaar(&[
        "render",
        &example("hello.signstep.xml"),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "64x64",
        "--camera-pos",
        "0,1.6,1",
        "--look-at",
        "0,1.6,0",
        "--fov",
        "50",
        "--avatar",
        "default",
    ]));
    assert!(out.is_file());
}

#[test]
fn bad_render_arguments() {
    let home = example("home.signstep.xml");
    let o = gebaar(&["render", &home, "-o", tmp("x.bmp").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown output type"));
    let o = gebaar(&[
        "render",
        &home,
        "-o",
        tmp("y.png").to_str().unwrap(),
        "--camera",
        "sideways",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains(
        "unknown camera preset `sideways`; presets are signing, signing-3q, front, left, right, three-quarter, top"
    ));
    for bad in [
        ["--size", "0x10"],
        ["--size", "640"],
        ["--fps", "0"],
        ["--fov", "200"],
        ["--camera-pos", "1,2"],
    ] {
        let o = gebaar(&[
            "render",
            &home,
            "-o",
            tmp("z.png").to_str().unwrap(),
            bad[0],
            bad[1],
        ]);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
    }
    let o = gebaar(&["render", &home]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nothing to write"));
    // Video needs ffmpeg; without it the message says so and nothing is written.
    let mp4 = tmp("v.mp4");
    let o = gebaar(&[
        "render",
        &home,
        "-o",
        mp4.to_str().unwrap(),
        "--size",
        "32x24",
        "--fps",
        "2",
    ]);
    if render::write::ffmpeg_available() {
        ok(&o);
        assert!(std::fs::metadata(&mp4).unwrap().len() > 100);
        // As many frames as the PNG folder of the same sign at the same rate.
        let dir = tmp("v-frames");
        ok(&gebaar(&[
            "render",
            &home,
            "-o",
            dir.to_str().unwrap(),
            "--size",
            "32x24",
            "--fps",
            "2",
        ]));
        let pngs = std::fs::read_dir(&dir).unwrap().count();
        let probe = std::process::Command::new("ffprobe")
            .args([
                "-v",
                "error",
                "-count_frames",
                "-select_streams",
                "v:0",
                "-show_entries",
                "stream=nb_read_frames,width,height",
                "-of",
                "csv=p=0",
            ])
            .arg(&mp4)
            .output();
        if let Ok(p) = probe {
            let out = String::from_utf8_lossy(&p.stdout).trim().to_string();
            // The video crops to even sizes: 32x24 stays.
            assert_eq!(out, format!("32,24,{pngs}"), "ffprobe: {out}");
        }
    } else {
        assert_eq!(o.status.code(), Some(1));
        assert!(String::from_utf8_lossy(&o.stderr).contains("needs ffmpeg, which is not installed"));
        assert!(!mp4.exists());
    }
}

/// A hand raised above the head stays in the frame of the default `--framing sign` (its
/// top rows are background only) where the `signing` preset's own frame, `--framing
/// preset`, cuts it off (the hand crosses the top row).
#[test]
fn a_raised_hand_stays_in_the_frame() {
    let sign = tmp("raised.sigml");
    std::fs::write(
        &sign,
        r#"<sigml><hamgestural_sign gloss="RAISED"><sign_manual>
  <handconfig handshape="finger2345" thumbpos="out"/>
  <handconfig extfidir="u"/>
  <handconfig palmor="l"/>
  <location_bodyarm location="headtop" side="right_at"/>
</sign_manual></hamgestural_sign></sigml>"#,
    )
    .unwrap();
    let top_row_is_background = |framing: &str| {
        let png = tmp(&format!("raised-{framing}.png"));
        ok(&gebaar(&[
            "render",
            sign.to_str().unwrap(),
            "--at",
            "0.6",
            "--size",
            "160x120",
            "--framing",
            framing,
            "-o",
            png.to_str().unwrap(),
        ]));
        let img = render::write::read_png(&png).unwrap();
        // The background is a vertical gradient: a row of it is one colour.
        (0..2).all(|y| (0..img.width).all(|x| img.pixel(x, y) == img.pixel(0, y)))
    };
    assert!(top_row_is_background("sign"));
    assert!(!top_row_is_background("preset"));
    // Not a framing.
    let o = gebaar(&[
        "render",
        sign.to_str().unwrap(),
        "--framing",
        "wide",
        "-o",
        "x.png",
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("sign"));
}
