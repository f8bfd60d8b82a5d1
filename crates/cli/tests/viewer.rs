//! The viewer under Xvfb: it opens a window on an example, shows a few frames, and the
//! presented picture has the avatar in it — drawn by the CPU renderer, and by the wgpu
//! path, whose picture must match the CPU renderer's.  `.ci/run` installs Xvfb and Mesa's
//! software Vulkan driver (lavapipe) and sets GEBAAR_REQUIRE_GPU=1; elsewhere the tests
//! say SKIPPED when there is no Xvfb, or no GPU adapter.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

struct Server(Child);
impl Drop for Server {
    fn drop(&mut self) {
        // SIGTERM first: a killed Xvfb leaves its lock file and socket behind, and a later
        // run that picks the same display would find the socket and no server.
        // SAFETY: signalling our own child, which has not been waited for.
        unsafe {
            libc::kill(self.0.id() as libc::pid_t, libc::SIGTERM);
        }
        if wait_with_timeout(&mut self.0, Duration::from_secs(5)).is_none() {
            let _ = self.0.wait();
        }
    }
}

fn wait_with_timeout(child: &mut Child, limit: Duration) -> Option<std::process::ExitStatus> {
    let start = Instant::now();
    while start.elapsed() < limit {
        if let Ok(Some(s)) = child.try_wait() {
            return Some(s);
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = child.kill();
    None
}

/// Starts Xvfb on a display of its own; `None` (and a SKIPPED line) without Xvfb.
fn xvfb(offset: u32) -> Option<(Server, u32)> {
    if Command::new("Xvfb")
        .arg("-help")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_err()
    {
        eprintln!("SKIPPED: Xvfb is not installed (.ci/run installs it)");
        return None;
    }
    // A display of this process's own, past any whose lock another server left (a server
    // that was killed cannot remove it; a stale socket would make the wait below pass at
    // once with no server behind it).
    let mut display = 100 + offset + (std::process::id() % 200) * 3;
    while Path::new(&format!("/tmp/.X{display}-lock")).exists()
        || Path::new(&format!("/tmp/.X11-unix/X{display}")).exists()
    {
        display += 600;
    }
    let server = Command::new("Xvfb")
        .args([
            format!(":{display}"),
            "-screen".into(),
            "0".into(),
            "640x480x24".into(),
            "-nolisten".into(),
            "tcp".into(),
            // Without it the server resets when its last client leaves, and a viewer
            // started just after another has ended finds no server to connect to.
            "-noreset".into(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let server = Server(server);
    let socket = format!("/tmp/.X11-unix/X{display}");
    let start = Instant::now();
    while !Path::new(&socket).exists() && start.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(50));
    }
    Some((server, display))
}

fn example() -> String {
    format!(
        "{}/../../examples/signs/home.signstep.xml",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// Runs `gebaar ARGS` on `display`: exit status and standard error.
fn gebaar_on(display: u32, args: &[&str]) -> (std::process::ExitStatus, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_gebaar"))
        .args(args)
        .env("DISPLAY", format!(":{display}"))
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let status =
        wait_with_timeout(&mut child, Duration::from_secs(120)).expect("the viewer did not finish");
    let mut err = String::new();
    if let Some(mut e) = child.stderr.take() {
        use std::io::Read;
        let _ = e.read_to_string(&mut err);
    }
    (status, err)
}

/// Pixels that differ from `bg` by more than 40 levels in a channel.
fn pixels_off(img: &render::Image, bg: [u8; 4]) -> usize {
    img.rgba
        .chunks(4)
        .filter(|p| (0..3).any(|k| (p[k] as i32 - bg[k] as i32).abs() > 40))
        .count()
}

/// A script that does not load, viewed with `renderer`: the window still opens and writes
/// the error into a red panel (white text); the exit status says it failed.
fn error_window_shows_the_error(display: u32, renderer: &str) {
    let dir = std::env::temp_dir();
    let id = std::process::id();
    let bad = dir.join(format!("gebaar-view-bad-{renderer}-{id}.signstep.xml"));
    let shot = dir.join(format!("gebaar-view-bad-{renderer}-{id}.png"));
    std::fs::write(&bad, "<signstep><bad").unwrap();
    let (status, _) = gebaar_on(
        display,
        &[
            "view",
            bad.to_str().unwrap(),
            "--renderer",
            renderer,
            "--size",
            "240x180",
            "--screenshot",
            shot.to_str().unwrap(),
            "--frames",
            "3",
        ],
    );
    assert_eq!(status.code(), Some(1), "{renderer}");
    let img = render::write::read_png(&shot).unwrap();
    let red = img.pixel(0, 0);
    assert!(
        red[..3]
            .iter()
            .zip([150, 20, 20])
            .all(|(&a, b)| (a as i32 - b).abs() <= 1),
        "{renderer}: {red:?}"
    );
    let white = img
        .rgba
        .chunks(4)
        .take(240 * 30)
        .filter(|p| p[..3] == [255, 255, 255])
        .count();
    assert!(
        white > 50,
        "{renderer}: {white} text pixels in the error panel"
    );
    let _ = std::fs::remove_file(bad);
    let _ = std::fs::remove_file(shot);
}

#[test]
fn viewer_opens_a_window_and_draws_the_avatar() {
    let Some((_server, display)) = xvfb(0) else {
        return;
    };
    let shot = std::env::temp_dir().join(format!("gebaar-view-{}.png", std::process::id()));
    let (status, err) = gebaar_on(
        display,
        &[
            "view",
            &example(),
            "--size",
            "240x180",
            "--screenshot",
            shot.to_str().unwrap(),
            "--frames",
            "8",
            "--renderer",
            "cpu",
        ],
    );
    assert!(status.success(), "viewer failed: {err}");
    let img = render::write::read_png(&shot).unwrap();
    assert_eq!((img.width, img.height), (240, 180));
    let avatar_pixels = pixels_off(&img, img.pixel(0, 0));
    assert!(
        avatar_pixels > 2000,
        "only {avatar_pixels} pixels differ from the background"
    );

    // A script that does not load: the window still opens and writes the error into a
    // red panel; the exit status says it failed.
    error_window_shows_the_error(display, "cpu");
}

#[test]
fn viewer_without_a_display_fails_cleanly() {
    let o = Command::new(env!("CARGO_BIN_EXE_gebaar"))
        .args(["view", &example()])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("error: "),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The wgpu path (lavapipe in CI) draws the same picture as the CPU renderer: the viewer
/// paused at 1 s against `gebaar render --at 1`, within a tolerance for the different
/// anti-aliasing (4x MSAA against 2x2 supersampling) and interpolation.
#[test]
fn gpu_viewer_matches_the_cpu_renderer() {
    let Some((_server, display)) = xvfb(1) else {
        return;
    };
    let dir = std::env::temp_dir();
    let id = std::process::id();
    let (gpu, cpu) = (
        dir.join(format!("gebaar-view-gpu-{id}.png")),
        dir.join(format!("gebaar-render-cpu-{id}.png")),
    );
    let (status, err) = gebaar_on(
        display,
        &[
            "view",
            &example(),
            "--renderer",
            "gpu",
            "--at",
            "1",
            "--size",
            "240x180",
            "--screenshot",
            gpu.to_str().unwrap(),
            "--frames",
            "3",
        ],
    );
    if !status.success()
        && err.contains("no GPU adapter")
        && std::env::var_os("GEBAAR_REQUIRE_GPU").is_none()
    {
        eprintln!("SKIPPED: no GPU adapter (install mesa-vulkan-drivers): {err}");
        return;
    }
    assert!(status.success(), "GPU viewer failed: {err}");
    let (status, err) = gebaar_on(
        display,
        &[
            "render",
            &example(),
            "--at",
            "1",
            "--size",
            "240x180",
            "-o",
            cpu.to_str().unwrap(),
        ],
    );
    assert!(status.success(), "render failed: {err}");
    let (a, b) = (
        render::write::read_png(&gpu).unwrap(),
        render::write::read_png(&cpu).unwrap(),
    );
    assert_eq!((a.width, a.height), (b.width, b.height));
    // Above the viewer's HUD band (the render has none).
    let (band, ..) = viewer::hud::layout(a.width, a.height);
    let rows = (band * a.width * 4) as usize;
    let diffs: Vec<i32> = a.rgba[..rows]
        .chunks(4)
        .zip(b.rgba[..rows].chunks(4))
        .map(|(p, q)| {
            (0..3)
                .map(|k| (p[k] as i32 - q[k] as i32).abs())
                .max()
                .unwrap()
        })
        .collect();
    let n = diffs.len() as f64;
    let mean = diffs.iter().sum::<i32>() as f64 / n;
    let far = diffs.iter().filter(|&&d| d > 32).count() as f64 / n;
    assert!(
        mean < 2.0 && far < 0.02,
        "GPU and CPU pictures differ: mean {mean:.2} levels, {:.2} % of pixels by more than 32 ({})",
        far * 100.0,
        gpu.display()
    );
    // And the avatar is there at all (not two empty backgrounds agreeing).
    let drawn = pixels_off(&a, b.pixel(0, 0));
    assert!(
        drawn > 2000,
        "only {drawn} avatar pixels in the GPU picture"
    );
    // The error panel through the GPU's overlay: the same red and white text.
    error_window_shows_the_error(display, "gpu");
    for f in [gpu, cpu] {
        let _ = std::fs::remove_file(f);
    }
}

/// Runs `xdotool ARGS` on `display`; its standard output.
fn xdotool(display: u32, args: &[&str]) -> Option<String> {
    let o = Command::new("xdotool")
        .args(args)
        .env("DISPLAY", format!(":{display}"))
        .output()
        .ok()?;
    o.status
        .success()
        .then(|| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

/// The viewer's HUD is on screen (a dark band along the bottom with light text and the
/// timeline bar), and a click on its timeline bar moves the time there: the window title,
/// which carries the time, says so.
#[test]
fn viewer_hud_shows_and_a_click_on_the_timeline_scrubs() {
    let Some((_server, display)) = xvfb(2) else {
        return;
    };
    let (w, h) = (640u32, 480u32);
    let size = format!("{w}x{h}");
    // The HUD in a screenshot.
    let shot = std::env::temp_dir().join(format!("gebaar-view-hud-{}.png", std::process::id()));
    let (status, err) = gebaar_on(
        display,
        &[
            "view",
            &example(),
            "--renderer",
            "cpu",
            "--at",
            "1",
            "--size",
            &size,
            "--screenshot",
            shot.to_str().unwrap(),
            "--frames",
            "3",
        ],
    );
    assert!(status.success(), "viewer failed: {err}");
    let img = render::write::read_png(&shot).unwrap();
    let (band, left, bar_y, bar_w, bar_h) = viewer::hud::layout(w, h);
    let row = |y: u32| &img.rgba[(y * w * 4) as usize..((y + 1) * w * 4) as usize];
    let dark = row(band + 1)
        .chunks(4)
        .filter(|p| p[0] < 60 && p[1] < 60 && p[2] < 70)
        .count();
    assert!(dark > w as usize / 2, "no HUD band: {dark} dark pixels");
    let text = (band..bar_y)
        .flat_map(|y| row(y).chunks(4).map(|p| p[0]).collect::<Vec<_>>())
        .filter(|&r| r > 200)
        .count();
    assert!(text > 200, "no HUD text: {text} light pixels");
    // The played part of the bar (amber) reaches a third of the way at 1 s of 3.5 s.
    let bar = row(bar_y + bar_h - 1);
    let amber = |x: u32| {
        let p = &bar[(x * 4) as usize..];
        p[0] > 200 && p[1] > 150 && p[2] < 110
    };
    assert!(amber(left + bar_w / 5) && !amber(left + bar_w / 2));
    let _ = std::fs::remove_file(&shot);

    if xdotool(display, &["version"]).is_none() {
        eprintln!("SKIPPED (the click): xdotool is not installed (.ci/run installs it)");
        return;
    }
    struct Kill(Child);
    impl Drop for Kill {
        fn drop(&mut self) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
    let viewer_err =
        std::env::temp_dir().join(format!("gebaar-view-hud-{}.err", std::process::id()));
    let mut viewer = Kill(
        Command::new(env!("CARGO_BIN_EXE_gebaar"))
            .args([
                "view",
                &example(),
                "--renderer",
                "cpu",
                "--at",
                "0",
                "--size",
                &size,
            ])
            .env("DISPLAY", format!(":{display}"))
            .env("XDG_RUNTIME_DIR", std::env::temp_dir())
            .stderr(Stdio::from(
                std::fs::File::create(&viewer_err).expect("a file for the viewer's errors"),
            ))
            .spawn()
            .unwrap(),
    );
    let start = Instant::now();
    let mut window = None;
    while window.is_none() && start.elapsed() < Duration::from_secs(60) {
        window = xdotool(display, &["search", "--name", "gebaar view"])
            .and_then(|s| s.lines().next().map(str::to_string));
        if window.is_none() {
            // A viewer that has ended will not open its window: say how it ended.
            if let Ok(Some(status)) = viewer.0.try_wait() {
                let err = std::fs::read_to_string(&viewer_err).unwrap_or_default();
                panic!("the viewer ended ({status}) before its window appeared: {err}");
            }
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    let Some(window) = window else {
        let err = std::fs::read_to_string(&viewer_err).unwrap_or_default();
        let windows = xdotool(display, &["search", "--name", ""]).unwrap_or_default();
        panic!(
            "the viewer window did not appear in 60 s; windows on the display: {windows:?}; \
             the viewer's errors: {err}"
        );
    };
    let title = || xdotool(display, &["getwindowname", &window]).unwrap_or_default();
    // "gebaar view home.signstep.xml — T/D s ×1 paused ..."
    let time_of = |t: &str| -> Option<(f32, f32)> {
        let part = t.split(" — ").nth(1)?;
        let (a, b) = part.split_once('/')?;
        Some((
            a.trim().parse().ok()?,
            b.split_whitespace().next()?.parse().ok()?,
        ))
    };
    let mut first = None;
    while first.is_none() && start.elapsed() < Duration::from_secs(60) {
        first = time_of(&title());
        std::thread::sleep(Duration::from_millis(100));
    }
    let (t0, duration) = first.expect("the title has no time");
    assert!(t0 < 0.01, "starts at {t0}");
    let (x, y) = (left + bar_w * 3 / 4, bar_y + bar_h / 2);
    let mut moved = None;
    while moved.is_none() && start.elapsed() < Duration::from_secs(90) {
        let (xs, ys) = (x.to_string(), y.to_string());
        xdotool(
            display,
            &["mousemove", "--window", &window, &xs, &ys, "click", "1"],
        );
        std::thread::sleep(Duration::from_millis(400));
        moved = time_of(&title()).filter(|(t, _)| *t > 0.01).map(|(t, _)| t);
    }
    let t = moved.expect("a click on the timeline did not move the time");
    assert!(
        (t - 0.75 * duration).abs() < 0.05 * duration,
        "clicked at 75 % of {duration} s, the time is {t}"
    );
    drop(viewer);
    let _ = std::fs::remove_file(&viewer_err);
}
