//! Reference-image tests (as resvg does): fixed poses of the default avatar and of a real
//! avatar rendered at fixed cameras, compared with PNGs in `tests/reference/` under a small
//! per-pixel tolerance.  After an intended change, regenerate them with
//!
//!     GEBAAR_UPDATE_REFERENCE=1 cargo test -p gebaar-render --test reference
//!
//! and look at the new images before committing them.

use avatar::{default_avatar::default_avatar, Avatar};
use hanim::{Affine3A, Quat};
use render::{render_frame, write, Camera, Image, Posed, Raster, Style};
use std::path::PathBuf;

fn reference_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/reference")
}

fn render(avatar: &Avatar, rotations: &[(&str, Quat)], camera: &str, size: (u32, u32)) -> Image {
    let s = &avatar.skeleton;
    let mut pose = s.neutral_pose();
    for (j, q) in rotations {
        pose.rotations[s.find(j).unwrap()] = *q;
    }
    let mut world = vec![Affine3A::IDENTITY; s.len()];
    s.world_transforms(&pose, &mut world);
    let cam = Camera::preset(camera, avatar, size.0 as f32 / size.1 as f32).unwrap();
    let mut img = Image::new(size.0, size.1);
    render_frame(
        avatar,
        &world,
        &cam,
        &Style::default(),
        &mut Raster::default(),
        &mut Posed::default(),
        &mut img,
    );
    img
}

/// Compares with the reference: at most 0.5 % of pixels may differ by more than 8 levels
/// in a channel, and none by more than 64 levels over 0.1 % of the image.
fn check(name: &str, img: &Image) {
    let path = reference_dir().join(format!("{name}.png"));
    if std::env::var_os("GEBAAR_UPDATE_REFERENCE").is_some() {
        write::png(&path, img).unwrap();
        eprintln!("updated {}", path.display());
        return;
    }
    let want = write::read_png(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (regenerate with GEBAAR_UPDATE_REFERENCE=1)",
            path.display()
        )
    });
    assert_eq!(
        (want.width, want.height),
        (img.width, img.height),
        "{name}: size"
    );
    let (mut off, mut far) = (0usize, 0usize);
    for (a, b) in img.rgba.chunks(4).zip(want.rgba.chunks(4)) {
        let d = (0..3)
            .map(|k| (a[k] as i32 - b[k] as i32).abs())
            .max()
            .unwrap();
        off += usize::from(d > 8);
        far += usize::from(d > 64);
    }
    let n = (img.width * img.height) as usize;
    if off * 200 > n || far * 1000 > n {
        let failed = std::env::temp_dir().join(format!("{name}.actual.png"));
        write::png(&failed, img).unwrap();
        panic!("{name}: {off} pixels differ by more than 8 levels, {far} by more than 64 (of {n}); actual image: {}", failed.display());
    }
}

#[test]
fn default_avatar_signing_cameras() {
    let a = default_avatar();
    check("default-signing", &render(&a, &[], "signing", (160, 120)));
    let rot = [
        ("r_shoulder", Quat::from_rotation_x(-0.5)),
        ("r_elbow", Quat::from_rotation_x(-1.6)),
        ("r_wrist", Quat::from_rotation_y(-0.6)),
    ];
    check(
        "default-signing-3q",
        &render(&a, &rot, "signing-3q", (160, 120)),
    );
}

#[test]
fn default_avatar_neutral_front() {
    check(
        "default-neutral-front",
        &render(&default_avatar(), &[], "front", (160, 120)),
    );
}

#[test]
fn default_avatar_raised_arms_three_quarter() {
    let rot = [
        ("l_shoulder", Quat::from_rotation_z(1.3)),
        ("r_shoulder", Quat::from_rotation_x(-1.2)),
        ("r_elbow", Quat::from_rotation_x(-1.4)),
        ("r_index1", Quat::from_rotation_z(1.2)),
        ("skullbase", Quat::from_rotation_y(0.4)),
    ];
    check(
        "default-arms-three-quarter",
        &render(&default_avatar(), &rot, "three-quarter", (160, 120)),
    );
}

#[test]
fn default_avatar_every_preset_draws_the_avatar() {
    let a = default_avatar();
    for cam in render::PRESETS {
        let img = render(&a, &[], cam, (96, 72));
        let bg = img.pixel(0, 0);
        let drawn = img
            .rgba
            .chunks(4)
            .filter(|p| (p[0] as i32 - bg[0] as i32).abs() > 30)
            .count();
        assert!(drawn > 200, "{cam}: only {drawn} avatar pixels");
    }
}

/// An avatar from the test data, or `None` (and a SKIPPED line) when it is missing.
fn testdata_avatar(rel: &str) -> Option<Avatar> {
    let dir = std::env::var_os("GEBAAR_TESTDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/testdata")
        });
    let path = dir.join(rel);
    if !path.is_file() {
        eprintln!(
            "SKIPPED: {} is missing (set GEBAAR_TESTDATA)",
            path.display()
        );
        return None;
    }
    let (a, _) =
        avatar::load_path(&path, avatar::Limits::default()).unwrap_or_else(|(d, _)| panic!("{d}"));
    Some(a)
}

/// JinLOA4 from the test data (with its texture atlas), or `None`.
fn jin() -> Option<Avatar> {
    let a = testdata_avatar("avatars/x3d/jin/JinLOA4.x3d")?;
    assert_eq!(a.textures.len(), 1, "{:?}", a.warnings);
    Some(a)
}

#[test]
fn textured_cesium_man() {
    let Some(a) = testdata_avatar("avatars/gltf/CesiumMan_khronos/CesiumMan.glb") else {
        return;
    };
    assert_eq!(a.textures.len(), 1);
    check("cesiumman-front", &render(&a, &[], "front", (160, 120)));
}

#[test]
fn textured_vrm_in_the_neutral_pose() {
    let Some(a) = testdata_avatar(
        "avatars/gltf/vrm_spec_samples/VRMC_vrm_expressions_isBinary_Overrides.vrm",
    ) else {
        return;
    };
    assert_eq!(a.rest_pose, avatar::RestPose::Normalised);
    assert!(!a.textures.is_empty());
    check(
        "vrm-expressions-front",
        &render(&a, &[], "front", (160, 120)),
    );
}

#[test]
fn real_avatar_jin_front() {
    let Some(a) = jin() else { return };
    let rot = [
        ("r_shoulder", Quat::from_rotation_z(-1.0)),
        ("r_elbow", Quat::from_rotation_x(-1.2)),
    ];
    check("jin-front", &render(&a, &rot, "front", (160, 120)));
}

/// Frames differ where joints move and agree where they do not: turning the avatar's right
/// elbow changes only the left half of a front view (the avatar faces the camera).
#[test]
fn frames_differ_only_where_joints_move() {
    let a = default_avatar();
    let base = render(
        &a,
        &[("r_shoulder", Quat::from_rotation_z(-0.6))],
        "front",
        (200, 150),
    );
    let moved = render(
        &a,
        &[
            ("r_shoulder", Quat::from_rotation_z(-0.6)),
            ("r_elbow", Quat::from_rotation_x(-1.5)),
        ],
        "front",
        (200, 150),
    );
    let (mut left, mut right) = (0, 0);
    for y in 0..150 {
        for x in 0..200 {
            if base.pixel(x, y) != moved.pixel(x, y) {
                if x < 100 {
                    left += 1;
                } else {
                    right += 1;
                }
            }
        }
    }
    assert!(left > 100, "the moving forearm changed only {left} pixels");
    assert_eq!(right, 0, "pixels changed on the side that did not move");
    // The same pose renders the same pixels (determinism).
    assert_eq!(
        base,
        render(
            &a,
            &[("r_shoulder", Quat::from_rotation_z(-0.6))],
            "front",
            (200, 150)
        )
    );
}

/// A frame drawn with a new `Raster` that reuses nothing.
fn fresh(a: &Avatar, world: &[Affine3A], cam: &Camera, style: &Style, size: (u32, u32)) -> Image {
    let mut r = Raster::default();
    r.reuse_unchanged_tiles = false;
    let mut img = Image::new(size.0, size.1);
    render_frame(
        a,
        world,
        cam,
        style,
        &mut r,
        &mut Posed::default(),
        &mut img,
    );
    assert_eq!(r.reused_tiles(), 0);
    img
}

/// Reusing unchanged tiles and the set-up of triangles that did not move gives exactly the
/// pixels of drawing every frame afresh: a signing motion (arms, fingers, head) rendered
/// with one `Raster` and with a new one per frame without reuse, byte for byte; and reuse
/// does happen.
#[test]
fn reused_tiles_match_a_fresh_render() {
    let a = default_avatar();
    let s = &a.skeleton;
    let cam = Camera::preset("front", &a, 4.0 / 3.0).unwrap();
    let style = Style::default();
    let (mut warm, mut posed) = (Raster::default(), Posed::default());
    let (mut reused, mut setups) = (0, 0);
    for i in 0..12 {
        let t = i as f32 / 11.0;
        let mut pose = s.neutral_pose();
        for (j, q) in [
            ("r_shoulder", Quat::from_rotation_x(-0.9 * t)),
            ("r_elbow", Quat::from_rotation_x(-1.6 * t)),
            ("r_index1", Quat::from_rotation_z(1.2 * t)),
            ("skullbase", Quat::from_rotation_y(0.3 * (t * 6.0).sin())),
        ] {
            pose.rotations[s.find(j).unwrap()] = q;
        }
        let mut world = vec![Affine3A::IDENTITY; s.len()];
        s.world_transforms(&pose, &mut world);
        let mut a_img = Image::new(320, 240);
        render_frame(&a, &world, &cam, &style, &mut warm, &mut posed, &mut a_img);
        reused += warm.reused_tiles();
        setups += warm.reused_setups();
        let b_img = fresh(&a, &world, &cam, &style, (320, 240));
        assert!(
            a_img.rgba == b_img.rgba,
            "frame {i} differs from a fresh render"
        );
    }
    assert!(reused > 20, "only {reused} tiles were reused in 12 frames");
    // The skin moved in part: the triangles of what stood still kept their set-up.
    assert!(
        setups > 10_000,
        "only {setups} triangle set-ups were reused in 12 frames"
    );
    // Another camera, then another size, then another avatar's meshes, with the same
    // warm Raster: nothing stale may show.
    let mut world = vec![Affine3A::IDENTITY; s.len()];
    s.world_transforms(&s.neutral_pose(), &mut world);
    let other = Camera::preset("three-quarter", &a, 4.0 / 3.0).unwrap();
    for (cam, size) in [
        (&other, (320, 240)),
        (&other, (200, 150)),
        (&cam, (200, 150)),
    ] {
        let mut a_img = Image::new(size.0, size.1);
        render_frame(&a, &world, cam, &style, &mut warm, &mut posed, &mut a_img);
        let b_img = fresh(&a, &world, cam, &style, size);
        assert!(
            a_img.rgba == b_img.rgba,
            "{size:?} differs from a fresh render"
        );
    }
    if let Some(jin) = jin() {
        let cam = Camera::preset("front", &jin, 4.0 / 3.0).unwrap();
        let mut world = vec![Affine3A::IDENTITY; jin.skeleton.len()];
        jin.skeleton
            .world_transforms(&jin.skeleton.neutral_pose(), &mut world);
        let mut a_img = Image::new(200, 150);
        render_frame(
            &jin, &world, &cam, &style, &mut warm, &mut posed, &mut a_img,
        );
        let b_img = fresh(&jin, &world, &cam, &style, (200, 150));
        assert!(
            a_img.rgba == b_img.rgba,
            "JinLOA4 after the default avatar differs"
        );
    }
}

/// Odd and tiny frame sizes (not multiples of the tile, one pixel) and both supersampling
/// settings draw without trouble, and a warm `Raster` agrees with fresh ones on them.
#[test]
fn odd_sizes_and_supersampling_settings() {
    let a = default_avatar();
    let s = &a.skeleton;
    let mut world = vec![Affine3A::IDENTITY; s.len()];
    s.world_transforms(&s.neutral_pose(), &mut world);
    let (mut warm, mut posed) = (Raster::default(), Posed::default());
    for (w, h) in [(1, 1), (3, 5), (33, 17), (97, 131), (64, 64)] {
        for ss in [1, 2, 3] {
            let style = Style {
                supersample: ss,
                ..Style::default()
            };
            let cam = Camera::preset("three-quarter", &a, w as f32 / h as f32).unwrap();
            let mut a_img = Image::new(w, h);
            render_frame(&a, &world, &cam, &style, &mut warm, &mut posed, &mut a_img);
            let b_img = fresh(&a, &world, &cam, &style, (w, h));
            assert!(a_img.rgba == b_img.rgba, "{w}x{h} ss {ss}");
            assert!(a_img.rgba.chunks(4).all(|p| p[3] == 255), "{w}x{h}: alpha");
        }
    }
}

/// Cameras inside the avatar, grazing it and very far away: no panic, every pixel set.
#[test]
fn extreme_cameras_draw_without_trouble() {
    let a = default_avatar();
    let s = &a.skeleton;
    let mut world = vec![Affine3A::IDENTITY; s.len()];
    s.world_transforms(&s.neutral_pose(), &mut world);
    let head = s.centres()[s.find("skullbase").unwrap()];
    let cams = [
        (head, head + hanim::Vec3::Z, 60.0f32),
        (head + hanim::Vec3::new(0.0, 0.05, 0.08), head, 170.0),
        (
            hanim::Vec3::new(0.0, 1.0, 1.0e6),
            hanim::Vec3::new(0.0, 1.0, 0.0),
            1.0,
        ),
        (
            hanim::Vec3::new(0.0, 1.0, 0.3),
            hanim::Vec3::new(0.0, 1.0, 0.0),
            120.0,
        ),
    ];
    let mut warm = Raster::default();
    for (eye, target, fov) in cams {
        let cam = Camera {
            eye,
            target,
            up: hanim::Vec3::Y,
            fov_y: fov.to_radians(),
        };
        let mut img = Image::new(64, 48);
        img.rgba.fill(7);
        render_frame(
            &a,
            &world,
            &cam,
            &Style::default(),
            &mut warm,
            &mut Posed::default(),
            &mut img,
        );
        assert!(
            img.rgba.chunks(4).all(|p| p[3] == 255),
            "{eye:?}: pixels left unset"
        );
    }
}
