//! What `gebaar render` writes decodes to what the renderer drew: PNG frames exactly (at
//! every compression level), GIF frames as the nearest colours of one palette for the
//! whole animation (exactly, without dithering; within a stated error, with ordered
//! dithering), with the frame timing and looping of the animation.  The GIF is decoded by
//! the `gif` crate and its frames composed as a viewer does (each frame's rectangle drawn
//! over the previous picture, transparent pixels left as they were).

use avatar::default_avatar::default_avatar;
use hanim::{Affine3A, Quat};
use render::quantize::Dither;
use render::write::PngCompression;
use render::{render_frame, Camera, Image, Posed, Raster, Style};

const W: u32 = 160;
const H: u32 = 120;

/// `n` frames of the default avatar signing (arms, fingers and head moving), with a few
/// repeated frames (a hold) in the middle.
fn frames(n: usize) -> Vec<Image> {
    frames_with(n, Posed::default())
}

fn frames_with(n: usize, mut posed: Posed) -> Vec<Image> {
    let a = default_avatar();
    let s = &a.skeleton;
    let cam = Camera::preset("front", &a, W as f32 / H as f32).unwrap();
    let mut r = Raster::default();
    (0..n)
        .map(|i| {
            // Frames n/2 and n/2 + 1 show the same pose.
            let k = if i == n / 2 + 1 { i - 1 } else { i };
            let t = k as f32 / (n - 1) as f32;
            let mut pose = s.neutral_pose();
            let mut set = |j: &str, q: Quat| pose.rotations[s.find(j).unwrap()] = q;
            set("r_shoulder", Quat::from_rotation_x(-0.9 * t));
            set("r_elbow", Quat::from_rotation_x(-1.6 * t));
            set("l_shoulder", Quat::from_rotation_x(-0.5 * t));
            set("r_index1", Quat::from_rotation_z(1.2 * t));
            set("skullbase", Quat::from_rotation_y(0.3 * (t * 6.0).sin()));
            let mut w = vec![Affine3A::IDENTITY; s.len()];
            s.world_transforms(&pose, &mut w);
            let mut img = Image::new(W, H);
            render_frame(
                &a,
                &w,
                &cam,
                &Style::default(),
                &mut r,
                &mut posed,
                &mut img,
            );
            img
        })
        .collect()
}

fn temp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("gebaar-equiv-{}-{name}", std::process::id()))
}

/// A decoded GIF: the composed pictures, each frame's delay, the loop count, the global
/// palette.
struct Decoded {
    pictures: Vec<Vec<[u8; 3]>>,
    delays: Vec<u16>,
    repeat: gif::Repeat,
    palette: Vec<[u8; 3]>,
    rectangles: Vec<(u16, u16, u16, u16)>,
}

fn decode(bytes: &[u8]) -> Decoded {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut dec = opts.read_info(std::io::Cursor::new(bytes)).unwrap();
    let (w, h) = (dec.width() as usize, dec.height() as usize);
    let palette: Vec<[u8; 3]> = dec
        .global_palette()
        .expect("one global palette")
        .chunks(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let mut canvas = vec![[0u8; 3]; w * h];
    let (mut pictures, mut delays, mut rectangles) = (Vec::new(), Vec::new(), Vec::new());
    while let Some(f) = dec.read_next_frame().unwrap() {
        assert!(f.palette.is_none(), "a frame with its own palette");
        assert_eq!(f.dispose, gif::DisposalMethod::Keep);
        let (l, t, fw) = (f.left as usize, f.top as usize, f.width as usize);
        for (k, &i) in f.buffer.iter().enumerate() {
            if Some(i) == f.transparent {
                continue;
            }
            let (x, y) = (l + k % fw, t + k / fw);
            canvas[y * w + x] = palette[i as usize];
        }
        pictures.push(canvas.clone());
        delays.push(f.delay);
        rectangles.push((f.left, f.top, f.width, f.height));
    }
    Decoded {
        pictures,
        delays,
        repeat: dec.repeat(),
        palette,
        rectangles,
    }
}

fn d2(a: [u8; 3], b: [u8; 3]) -> u32 {
    (0..3)
        .map(|k| (a[k] as i32 - b[k] as i32).pow(2) as u32)
        .sum()
}

fn rgb(img: &Image, i: usize) -> [u8; 3] {
    [img.rgba[4 * i], img.rgba[4 * i + 1], img.rgba[4 * i + 2]]
}

/// Mean absolute error per channel and PSNR (dB) of the pictures against the frames.
fn error(pictures: &[Vec<[u8; 3]>], frames: &[Image]) -> (f64, f64) {
    let (mut abs, mut sq, mut n) = (0f64, 0f64, 0f64);
    for (p, f) in pictures.iter().zip(frames) {
        for (i, c) in p.iter().enumerate() {
            let s = rgb(f, i);
            for k in 0..3 {
                let d = c[k] as f64 - s[k] as f64;
                abs += d.abs();
                sq += d * d;
                n += 1.0;
            }
        }
    }
    (abs / n, 10.0 * (255.0f64 * 255.0 / (sq / n)).log10())
}

#[test]
fn gif_frames_are_the_nearest_palette_colours_with_the_animations_timing() {
    let frames = frames(16);
    let path = temp("none.gif");
    render::write::gif(&path, &frames, 30.0, Dither::None, 2).unwrap();
    let d = decode(&std::fs::read(&path).unwrap());
    assert_eq!(d.pictures.len(), frames.len());
    // 30 fps as GIF's hundredths of a second, every frame; looping for ever.
    assert!(d.delays.iter().all(|&t| t == 3), "{:?}", d.delays);
    assert_eq!(d.repeat, gif::Repeat::Infinite);
    // The first frame is whole; the held frame is one transparent pixel; the others are
    // the rectangles that changed.
    assert_eq!(d.rectangles[0], (0, 0, W as u16, H as u16));
    assert_eq!(d.rectangles[frames.len() / 2 + 1], (0, 0, 1, 1));
    assert!(d.rectangles[1].2 < W as u16 || d.rectangles[1].3 < H as u16);
    // Chosen from the drawn colours: the palette is full (so the unused entries play no
    // part) and each pixel shows its exact nearest palette colour.
    let colours = &d.palette[..255];
    let distinct: std::collections::BTreeSet<_> = colours.iter().collect();
    assert_eq!(distinct.len(), 255, "a palette of 255 different colours");
    let mut nearest = std::collections::HashMap::new();
    for (p, f) in d.pictures.iter().zip(&frames) {
        for (i, c) in p.iter().enumerate() {
            let s = rgb(f, i);
            let best = *nearest
                .entry(s)
                .or_insert_with(|| colours.iter().map(|&q| d2(s, q)).min().unwrap());
            assert_eq!(d2(s, *c), best, "pixel {i}: {c:?} for {s:?}");
        }
    }
    let (mae, psnr) = error(&d.pictures, &frames);
    eprintln!("GIF without dithering: mean error {mae:.2} levels, PSNR {psnr:.1} dB");
    assert!(mae < 1.5 && psnr > 38.0, "{mae} {psnr}");
    let _ = std::fs::remove_file(path);
}

#[test]
fn ordered_dithering_keeps_local_means_and_the_same_file_on_any_thread_count() {
    let frames = frames(10);
    let (one, two) = (temp("o1.gif"), temp("o2.gif"));
    render::write::gif(&one, &frames, 25.0, Dither::Ordered, 1).unwrap();
    render::write::gif(&two, &frames, 25.0, Dither::Ordered, 2).unwrap();
    let bytes = std::fs::read(&one).unwrap();
    assert!(
        bytes == std::fs::read(&two).unwrap(),
        "1 and 2 threads differ"
    );
    let d = decode(&bytes);
    assert_eq!(d.pictures.len(), frames.len());
    assert!(d.delays.iter().all(|&t| t == 4), "{:?}", d.delays);
    let (mae, psnr) = error(&d.pictures, &frames);
    eprintln!("GIF with ordered dithering: mean error {mae:.2} levels, PSNR {psnr:.1} dB");
    assert!(mae < 3.0 && psnr > 34.0, "{mae} {psnr}");
    // Over each 8×8 block (one Bayer tile) the mean colour stays close to the drawing's.
    let mut worst = 0f64;
    for (p, f) in d.pictures.iter().zip(&frames) {
        for by in 0..(H as usize / 8) {
            for bx in 0..(W as usize / 8) {
                let (mut a, mut b) = ([0f64; 3], [0f64; 3]);
                for y in by * 8..by * 8 + 8 {
                    for x in bx * 8..bx * 8 + 8 {
                        let i = y * W as usize + x;
                        let drawn = rgb(f, i);
                        for k in 0..3 {
                            a[k] += p[i][k] as f64;
                            b[k] += drawn[k] as f64;
                        }
                    }
                }
                for (a, b) in a.iter().zip(&b) {
                    worst = worst.max((a - b).abs() / 64.0);
                }
            }
        }
    }
    eprintln!("GIF with ordered dithering: worst 8x8 block mean error {worst:.2} levels");
    assert!(worst < 6.0, "{worst}");
    let _ = std::fs::remove_file(one);
    let _ = std::fs::remove_file(two);
}

#[test]
fn png_frames_decode_to_the_drawn_pixels_exactly_at_every_compression() {
    let mut frames = frames(3);
    // And one frame with transparency (written as RGBA).
    let mut see_through = frames[0].clone();
    for (i, px) in see_through.rgba.chunks_exact_mut(4).enumerate() {
        px[3] = (i % 256) as u8;
    }
    frames.push(see_through);
    for c in [
        PngCompression::Fast,
        PngCompression::Balanced,
        PngCompression::Best,
    ] {
        let dir = temp(&format!("png-{c:?}"));
        let files = render::write::png_sequence(&dir, &frames, c).unwrap();
        for (f, img) in files.iter().zip(&frames) {
            let back = render::write::read_png(f).unwrap();
            assert!(back == *img, "{c:?}: {} differs", f.display());
        }
        let one = dir.join("one.png");
        render::write::png_with(&one, &frames[1], c).unwrap();
        assert!(render::write::read_png(&one).unwrap() == frames[1]);
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// Skinning only the vertices whose joints moved (`Posed::for_one_avatar`, as `gebaar
/// render` poses frame after frame) draws the same pixels as skinning every vertex.
#[test]
fn skinning_what_moved_draws_the_same_frames() {
    let all = frames_with(12, Posed::default());
    let moved = frames_with(12, Posed::for_one_avatar());
    for (k, (a, b)) in all.iter().zip(&moved).enumerate() {
        assert!(a.rgba == b.rgba, "frame {k} differs");
    }
}
