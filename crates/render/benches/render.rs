//! Rendering speed: the default avatar at 640x480, one frame and 90 frames (a 3-second sign
//! at 30 fps) on one core and on all cores; GIF encoding of those 90 frames separately.
//! Run: `cargo bench -p gebaar-render`.  Target: >= 10x real time on one core, i.e. the 90
//! frames in <= 0.3 s, excluding encoding.  Consecutive frames reuse the tiles that did
//! not change (`Raster::reuse_unchanged_tiles`); `one_frame_640x480_no_reuse` draws every
//! tile.

use avatar::default_avatar::default_avatar;
use hanim::{Affine3A, Quat};
use render::{render_frame, Camera, Image, Posed, Raster, Style};

fn main() {
    divan::main();
}

/// World transforms of 90 poses: both arms and a hand moving through a signing motion.
fn poses(a: &avatar::Avatar) -> Vec<Vec<Affine3A>> {
    let s = &a.skeleton;
    (0..90)
        .map(|i| {
            let t = i as f32 / 89.0;
            let mut pose = s.neutral_pose();
            let mut set = |j: &str, q: Quat| pose.rotations[s.find(j).unwrap()] = q;
            set(
                "r_shoulder",
                Quat::from_rotation_x(-0.9 * t) * Quat::from_rotation_z(-0.3 * t),
            );
            set("r_elbow", Quat::from_rotation_x(-1.6 * t));
            set("l_shoulder", Quat::from_rotation_x(-0.5 * t));
            set("l_elbow", Quat::from_rotation_x(-1.2 * t));
            for f in ["r_index1", "r_middle1", "r_ring1", "r_pinky1"] {
                set(f, Quat::from_rotation_z(1.2 * t));
            }
            set("skullbase", Quat::from_rotation_y(0.3 * (t * 6.0).sin()));
            let mut w = vec![Affine3A::IDENTITY; s.len()];
            s.world_transforms(&pose, &mut w);
            w
        })
        .collect()
}

fn frames(threads: usize) -> Vec<Image> {
    let a = default_avatar();
    let p = poses(&a);
    let cam = Camera::preset("front", &a, 640.0 / 480.0).unwrap();
    let style = Style::default();
    let mut out: Vec<Option<Image>> = vec![None; p.len()];
    std::thread::scope(|sc| {
        let hs: Vec<_> = (0..threads)
            .map(|k| {
                let (a, p, cam, style) = (&a, &p, &cam, &style);
                sc.spawn(move || {
                    let (mut r, mut posed) = (Raster::default(), Posed::default());
                    let mut v = Vec::new();
                    for i in (k..p.len()).step_by(threads) {
                        let mut img = Image::new(640, 480);
                        render_frame(a, &p[i], cam, style, &mut r, &mut posed, &mut img);
                        v.push((i, img));
                    }
                    v
                })
            })
            .collect();
        for h in hs {
            for (i, img) in h.join().unwrap() {
                out[i] = Some(img);
            }
        }
    });
    out.into_iter().map(Option::unwrap).collect()
}

/// Frames of the 90 poses in turn, with one `Raster` (tiles reused when `reuse`).
fn bench_frames(b: divan::Bencher, style: Style, reuse: bool) {
    let a = default_avatar();
    let p = poses(&a);
    let cam = Camera::preset("front", &a, 640.0 / 480.0).unwrap();
    let (mut r, mut posed, mut img) = (Raster::default(), Posed::default(), Image::new(640, 480));
    r.reuse_unchanged_tiles = reuse;
    let mut i = 0;
    b.bench_local(|| {
        i = (i + 1) % p.len();
        render_frame(&a, &p[i], &cam, &style, &mut r, &mut posed, &mut img);
    });
}

#[divan::bench(sample_count = 20)]
fn one_frame_640x480(b: divan::Bencher) {
    bench_frames(b, Style::default(), true);
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn ninety_frames_one_core() -> usize {
    frames(1).len()
}

/// The 90 frames as `gebaar render` draws them for a file: streamed (buffers recycled,
/// nothing kept), here to no file at all.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn ninety_frames_one_core_streamed() -> usize {
    let a = default_avatar();
    let p = poses(&a);
    let cam = Camera::preset("front", &a, 640.0 / 480.0).unwrap();
    let style = Style::default();
    render::stream::animation(
        render::stream::Target::Discard,
        render::stream::Job {
            frames: p.len(),
            size: (640, 480),
            threads: 1,
        },
        || (Raster::default(), Posed::for_one_avatar()),
        |(r, posed), i, img| render_frame(&a, &p[i], &cam, &style, r, posed, img),
        |_| false,
        |_| {},
    )
    .unwrap()
    .len()
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn ninety_frames_all_cores() -> usize {
    frames(std::thread::available_parallelism().map_or(1, |n| n.get())).len()
}

#[divan::bench(sample_count = 3, sample_size = 1)]
fn gif_encode_ninety_frames_one_core(b: divan::Bencher) {
    let f = frames(2);
    let path = std::env::temp_dir().join("gebaar-bench.gif");
    b.bench_local(|| render::write::gif(&path, &f, 30.0, Default::default(), 1).unwrap());
}

#[divan::bench(sample_count = 3, sample_size = 1)]
fn gif_encode_ninety_frames_all_cores(b: divan::Bencher) {
    let f = frames(2);
    let path = std::env::temp_dir().join("gebaar-bench.gif");
    let n = std::thread::available_parallelism().map_or(1, |n| n.get());
    b.bench_local(|| render::write::gif(&path, &f, 30.0, Default::default(), n).unwrap());
}

/// Every tile drawn afresh (as for a single picture, or a sign where everything moves).
#[divan::bench(sample_count = 20)]
fn one_frame_640x480_no_reuse(b: divan::Bencher) {
    bench_frames(b, Style::default(), false);
}

#[divan::bench(sample_count = 20)]
fn one_frame_640x480_no_supersampling(b: divan::Bencher) {
    let style = Style {
        supersample: 1,
        ..Style::default()
    };
    bench_frames(b, style, true);
}

#[divan::bench(sample_count = 20)]
fn pose_only(b: divan::Bencher) {
    let a = default_avatar();
    let p = poses(&a);
    let mut posed = Posed::default();
    let mut i = 0;
    b.bench_local(|| {
        i = (i + 1) % p.len();
        posed.update(&a, &p[i]);
    });
}

/// A palette from 12 of the 90 frames, as `gebaar render` chooses a GIF's.
fn palette_of(f: &[Image]) -> render::quantize::Palette {
    let mut h = render::quantize::Histogram::default();
    for img in f.iter().step_by(f.len().div_ceil(12)) {
        h.add(img);
    }
    render::quantize::Palette::from_histogram(&h, render::quantize::MAX_COLOURS)
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn gif_palette_from_12_frames(b: divan::Bencher) {
    let f = frames(2);
    b.bench_local(|| palette_of(&f).colours.len());
}

/// Mapping a frame to the palette (one `Mapper` for all 90 frames, as one thread does).
fn bench_map(b: divan::Bencher, dither: render::quantize::Dither) {
    let f = frames(2);
    let p = palette_of(&f);
    let mut m = render::quantize::Mapper::new(&p);
    let mut out = Vec::new();
    let mut i = 0;
    b.counter(divan::counter::ItemsCount::new(640usize * 480))
        .bench_local(|| {
            i = (i + 1) % f.len();
            m.map(&f[i], dither, &mut out);
        });
}

#[divan::bench(sample_count = 30)]
fn gif_map_frame_no_dither(b: divan::Bencher) {
    bench_map(b, render::quantize::Dither::None);
}

#[divan::bench(sample_count = 30)]
fn gif_map_frame_ordered_dither(b: divan::Bencher) {
    bench_map(b, render::quantize::Dither::Ordered);
}
