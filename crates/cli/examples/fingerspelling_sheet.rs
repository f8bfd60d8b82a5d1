//! A contact sheet of the manual alphabet (`notation::fingerspell`): each letter A–Z
//! compiled on an avatar, drawn at its hold with the camera close on the hand, in a grid
//! labelled with the letters.  `docs/images/fingerspelling/render.sh` runs it:
//!
//! ```text
//! cargo run -p gebaar --example fingerspelling_sheet -- OUT.png [AVATAR] [--size N] [--columns N] [--letters ABC] [--from X,Y,Z] [--movement]
//! ```
//!
//! AVATAR is a file (VRML97, X3D, glTF/VRM) or `default` (the embedded avatar).
//! `--movement` draws J and Z (any sign with paths) at the start and middle of each stroke
//! and at the end; `--from X,Y,Z` views the hand from another direction; `--script FILE
//! --signs A,B` draws the named signs of another SiGML file (to try variants of a letter).

use animator::{compile, CompileOptions, LimitTable, Timeline};
use hanim::{Affine3A, Vec3};
use notation::{Library, NamedAction, NotationParser, Score};
use std::path::PathBuf;
use std::process::ExitCode;

/// The middle of a letter's last hold (the whole-body hold before the return to rest).
fn hold_time(tl: &Timeline) -> f64 {
    tl.schedule()
        .iter()
        .rfind(|s| s.joint.is_none() && s.kind == "hold")
        .map_or(tl.duration() * 0.5, |s| (s.start + s.end) * 0.5)
}

fn one_sign(a: &NamedAction) -> Score {
    Score {
        source_name: notation::fingerspell::ALPHABET_NAME.to_string(),
        notation: "sigml",
        world: None,
        libraries: vec![Library {
            name: None,
            actions: vec![a.clone()],
            span: a.span,
        }],
        start: (0, 0),
        warnings: Vec::new(),
    }
}

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let mut out = None;
    let mut avatar_path = None;
    let mut size = 200u32;
    let mut columns = 7u32;
    let mut from = Vec3::new(0.0, 0.15, 1.0);
    let mut letters: Vec<String> = ('A'..='Z').map(String::from).collect();
    let mut script = None;
    let mut movement = false;
    while let Some(a) = args.next() {
        match a.as_str() {
            "--size" => size = args.next().and_then(|s| s.parse().ok()).unwrap_or(size),
            "--columns" => columns = args.next().and_then(|s| s.parse().ok()).unwrap_or(columns),
            "--from" => {
                let v: Vec<f32> = args
                    .next()
                    .unwrap_or_default()
                    .split(',')
                    .filter_map(|x| x.trim().parse().ok())
                    .collect();
                if let [x, y, z] = v[..] {
                    from = Vec3::new(x, y, z);
                }
            }
            "--letters" => {
                letters = args
                    .next()
                    .unwrap_or_default()
                    .chars()
                    .map(String::from)
                    .collect()
            }
            // Signs of another SiGML file instead of the alphabet (to try variants).
            "--script" => script = args.next(),
            "--movement" => movement = true,
            "--signs" => {
                letters = args
                    .next()
                    .unwrap_or_default()
                    .split(',')
                    .map(String::from)
                    .collect()
            }
            _ if out.is_none() => out = Some(PathBuf::from(a)),
            _ => avatar_path = Some(PathBuf::from(a)),
        }
    }
    let Some(out) = out else {
        eprintln!("usage: fingerspelling_sheet OUT.png [AVATAR|default] [--size N] [--columns N] [--letters ABC] [--from X,Y,Z] [--movement]");
        return ExitCode::FAILURE;
    };
    let mut avatar = match avatar_path.filter(|p| p.as_os_str() != "default") {
        None => avatar::default_avatar::default_avatar(),
        Some(p) => match avatar::load_path(&p, avatar::Limits::default()) {
            Ok((a, _)) => a,
            Err((d, _)) => {
                eprintln!("{}: {:?}", p.display(), d.iter().next().map(|d| &d.message));
                return ExitCode::FAILURE;
            }
        },
    };
    avatar::figure::add_skeleton_figure(&mut avatar);
    let body = avatar::body::body(&avatar);
    let limits = LimitTable::anatomical();
    let sk = &avatar.skeleton;
    let hand = &body.hands[0];
    let hand_joints: Vec<usize> = std::iter::once(hand.chain.wrist)
        .chain(hand.digits.iter().flat_map(|d| d.joints.iter().copied()))
        .collect();
    let mut frames = Vec::new();
    let mut pose = sk.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; sk.len()];
    let other = match &script {
        None => None,
        Some(p) => {
            let text = std::fs::read_to_string(p).unwrap_or_default();
            match notation::sigml::Sigml.parse(p, &text) {
                Ok(s) => Some(s),
                Err(d) => {
                    eprintln!("{p}: {:?}", d.iter().next().map(|d| &d.message));
                    return ExitCode::FAILURE;
                }
            }
        }
    };
    for c in &letters {
        let found = match &other {
            None => c.chars().next().and_then(notation::fingerspell::letter),
            Some(s) => s
                .find_action(c, None)
                .map(|(l, a)| &s.libraries[l].actions[a]),
        };
        let Some(action) = found else {
            eprintln!("no sign {c:?}");
            return ExitCode::FAILURE;
        };
        let score = one_sign(action);
        let tl = match compile(
            &score,
            sk,
            &CompileOptions {
                limits: Some(&limits),
                action: None,
                body: Some(&body),
            },
        ) {
            Ok(tl) => tl,
            Err(d) => {
                eprintln!("{c}: {:?}", d.iter().next().map(|d| &d.message));
                return ExitCode::FAILURE;
            }
        };
        for w in tl.warnings() {
            eprintln!("{c}: warning: {}", w.message);
        }
        // One frame at the hold; with --movement, the start and middle of each of the
        // sign's paths and the end of the last, from one camera (so that the movement shows).
        let paths: Vec<(f64, f64)> = tl
            .schedule()
            .iter()
            .filter(|s| s.joint.is_none() && s.kind == "path")
            .map(|s| (s.start, s.end))
            .collect();
        let times: Vec<f64> = if movement && !paths.is_empty() {
            let mut t: Vec<f64> = paths
                .iter()
                .flat_map(|p| [p.0, (p.0 + p.1) * 0.5])
                .collect();
            t.push(paths.last().unwrap().1);
            t
        } else {
            vec![hold_time(&tl)]
        };
        let mut centre = Vec3::ZERO;
        for &t in &times {
            tl.sample(t, &mut pose);
            sk.world_transforms(&pose, &mut world);
            centre += hand_joints
                .iter()
                .map(|&j| world[j].translation.into())
                .fold(Vec3::ZERO, |a, p: Vec3| a + p)
                / hand_joints.len() as f32;
        }
        centre /= times.len() as f32;
        // From in front of the signer, a little above the hand, about three hand lengths
        // away (further for a movement).
        let lengths = if times.len() > 1 { 4.5 } else { 3.0 };
        let dist = (hand.length * lengths).clamp(0.25, 2.0);
        let camera = render::Camera {
            eye: centre + from.normalize_or(Vec3::Z) * dist,
            target: centre,
            up: Vec3::Y,
            fov_y: 32f32.to_radians(),
        };
        for (k, &t) in times.iter().enumerate() {
            tl.sample(t, &mut pose);
            sk.world_transforms(&pose, &mut world);
            let mut img = render::Image::new(size, size);
            let mut raster = render::Raster::default();
            let mut posed = render::Posed::default();
            render::render_frame(
                &avatar,
                &world,
                &camera,
                &render::Style::default(),
                &mut raster,
                &mut posed,
                &mut img,
            );
            eprintln!("{c}: frame at {t:.3} s, hand at {centre}");
            let label = if times.len() > 1 {
                format!("{c}{}", k + 1)
            } else {
                c.clone()
            };
            frames.push((label, img));
        }
    }
    let cols = (frames.len() as u32).min(columns).max(1);
    let rows = (frames.len() as u32).div_ceil(cols);
    let gap = 4;
    let (w, h) = (
        cols * size + (cols + 1) * gap,
        rows * size + (rows + 1) * gap,
    );
    let mut sheet = render::Image::new(w, h);
    for px in sheet.rgba.chunks_mut(4) {
        px.copy_from_slice(&[40, 44, 52, 255]);
    }
    let scale = (size / 70).max(1);
    for (k, (c, img)) in frames.iter().enumerate() {
        let (col, row) = (k as u32 % cols, k as u32 / cols);
        let (x0, y0) = (gap + col * (size + gap), gap + row * (size + gap));
        for y in 0..size {
            let src = (y * size * 4) as usize;
            let dst = (((y0 + y) * w + x0) * 4) as usize;
            let n = (size * 4) as usize;
            sheet.rgba[dst..dst + n].copy_from_slice(&img.rgba[src..src + n]);
        }
        let (lx, ly) = (x0 + 2 * scale, y0 + 2 * scale);
        for y in ly - scale..ly + 10 * scale {
            for x in lx - scale..(lx + 6 * scale * c.chars().count() as u32).min(w) {
                let i = ((y * w + x) * 4) as usize;
                sheet.rgba[i..i + 3].copy_from_slice(&[20, 20, 24]);
            }
        }
        render::text::draw(&mut sheet, lx as i32, ly as i32, scale, [250, 250, 250], c);
    }
    if let Err(e) = render::write::png_with(&out, &sheet, render::write::PngCompression::Best) {
        eprintln!("{}: cannot write: {e}", out.display());
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}
