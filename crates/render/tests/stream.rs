//! Streaming animations to files: frames drawn on several threads arrive in order, the
//! files are the same on any thread count, kept frames are the right ones, and a failing
//! write ends the run with an error instead of a hang.

use render::quantize::Dither;
use render::stream::{animation, Job, Target};
use render::write::PngCompression;
use render::Image;

/// Frame `i`: a colour of its own and a marker column at x = i.
fn draw(_: &mut (), i: usize, img: &mut Image) {
    let w = img.width as usize;
    for (k, px) in img.rgba.chunks_exact_mut(4).enumerate() {
        let x = k % w;
        let v = if x == i % w { 255 } else { (i * 7 % 200) as u8 };
        px.copy_from_slice(&[v, (i * 13 % 256) as u8, 90, 255]);
    }
}

fn expected(i: usize, size: (u32, u32)) -> Image {
    let mut img = Image::new(size.0, size.1);
    draw(&mut (), i, &mut img);
    img
}

fn temp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("gebaar-stream-{}-{name}", std::process::id()))
}

#[test]
fn folder_frames_arrive_in_order_from_many_threads() {
    let dir = temp("folder");
    let size = (24, 16);
    let kept = animation(
        Target::Folder {
            path: &dir,
            compression: PngCompression::Fast,
        },
        Job {
            frames: 23,
            threads: 3,
            size,
        },
        || (),
        draw,
        |i| i % 5 == 0,
        |_| {},
    )
    .unwrap();
    for i in 0..23 {
        let img = render::write::read_png(&dir.join(format!("frame_{i:05}.png"))).unwrap();
        assert!(img == expected(i, size), "frame {i}");
    }
    assert!(!dir.join("frame_00023.png").exists());
    let idx: Vec<usize> = kept.iter().map(|(i, _)| *i).collect();
    assert_eq!(idx, [0, 5, 10, 15, 20]);
    for (i, img) in &kept {
        assert!(*img == expected(*i, size), "kept frame {i}");
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn gif_is_the_same_on_any_number_of_threads() {
    let (one, four) = (temp("1.gif"), temp("4.gif"));
    for (path, threads) in [(&one, 1), (&four, 4)] {
        let target = Target::Gif {
            path,
            fps: 25.0,
            dither: Dither::Ordered,
        };
        animation(
            target,
            Job {
                frames: 17,
                threads,
                size: (30, 20),
            },
            || (),
            draw,
            |_| false,
            |_| {},
        )
        .unwrap();
    }
    let (a, b) = (std::fs::read(&one).unwrap(), std::fs::read(&four).unwrap());
    assert!(a == b, "1 and 4 threads wrote different GIFs");
    // And it is the same file as the in-memory writer makes.
    let frames: Vec<Image> = (0..17).map(|i| expected(i, (30, 20))).collect();
    let mem = temp("mem.gif");
    render::write::gif(&mem, &frames, 25.0, Dither::Ordered, 2).unwrap();
    assert!(std::fs::read(&mem).unwrap() == a);
    for p in [one, four, mem] {
        let _ = std::fs::remove_file(p);
    }
}

#[test]
fn progress_counts_every_frame_once() {
    let seen = std::sync::Mutex::new(Vec::new());
    animation(
        Target::Discard,
        Job {
            frames: 40,
            threads: 4,
            size: (8, 8),
        },
        || (),
        draw,
        |_| false,
        |n| seen.lock().unwrap().push(n),
    )
    .unwrap();
    assert_eq!(seen.into_inner().unwrap(), (1..=40).collect::<Vec<_>>());
}

#[test]
fn a_failing_write_is_an_error_not_a_hang() {
    // A folder that cannot be made: a file is in the way.
    let file = temp("in-the-way");
    std::fs::write(&file, b"x").unwrap();
    let dir = file.join("frames");
    let r = animation(
        Target::Folder {
            path: &dir,
            compression: PngCompression::Fast,
        },
        Job {
            frames: 200,
            threads: 3,
            size: (16, 16),
        },
        || (),
        draw,
        |_| false,
        |_| {},
    );
    assert!(r.is_err());
    // A GIF into a missing folder: no file, no temporary left.
    let gif = temp("missing-dir").join("out.gif");
    let target = Target::Gif {
        path: &gif,
        fps: 10.0,
        dither: Dither::Ordered,
    };
    assert!(animation(
        target,
        Job {
            frames: 50,
            threads: 2,
            size: (16, 16)
        },
        || (),
        draw,
        |_| false,
        |_| {}
    )
    .is_err());
    assert!(!gif.exists());
    let _ = std::fs::remove_file(file);
    let none = Job {
        frames: 0,
        threads: 2,
        size: (16, 16),
    };
    assert!(animation(Target::Discard, none, || (), draw, |_| false, |_| {}).is_err());
}

/// Runs `f` on its own thread; fails the test if it takes longer than 20 s (a hang).
fn within_20s<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> std::thread::Result<T> {
    let h = std::thread::spawn(f);
    let start = std::time::Instant::now();
    while !h.is_finished() {
        assert!(start.elapsed().as_secs() < 20, "the animation hung");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    h.join()
}

#[test]
fn a_panicking_draw_or_progress_propagates_instead_of_hanging() {
    let job = Job {
        frames: 100,
        threads: 2,
        size: (8, 8),
    };
    let r = within_20s(move || {
        animation(
            Target::Discard,
            job,
            || (),
            |_: &mut (), i, img: &mut Image| {
                assert!(i != 5, "draw fails on frame 5");
                draw(&mut (), i, img)
            },
            |_| false,
            |_| {},
        )
    });
    assert!(r.is_err(), "the draw panic was not passed on");
    let r = within_20s(move || {
        animation(
            Target::Discard,
            job,
            || (),
            draw,
            |_| false,
            |n| assert!(n != 3, "progress fails at 3"),
        )
    });
    assert!(r.is_err(), "the progress panic was not passed on");
}
