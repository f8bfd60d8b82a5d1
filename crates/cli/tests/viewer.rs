//! The viewer under Xvfb: it opens a window on an example, shows a few frames, and the
//! presented picture has the avatar in it.  `.ci/run` installs Xvfb; elsewhere the test says
//! SKIPPED when there is none.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

struct Server(Child);
impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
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

#[test]
fn viewer_opens_a_window_and_draws_the_avatar() {
    if Command::new("Xvfb")
        .arg("-help")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_err()
    {
        eprintln!("SKIPPED: Xvfb is not installed (.ci/run installs it)");
        return;
    }
    let display = 100 + std::process::id() % 400;
    let server = Command::new("Xvfb")
        .args([
            format!(":{display}"),
            "-screen".into(),
            "0".into(),
            "640x480x24".into(),
            "-nolisten".into(),
            "tcp".into(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let _server = Server(server);
    let socket = format!("/tmp/.X11-unix/X{display}");
    let start = Instant::now();
    while !Path::new(&socket).exists() && start.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(50));
    }
    let shot = std::env::temp_dir().join(format!("gebaar-view-{}.png", std::process::id()));
    let example = format!(
        "{}/../../examples/signs/home.signstep.xml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut view = Command::new(env!("CARGO_BIN_EXE_gebaar"))
        .args([
            "view",
            &example,
            "--size",
            "240x180",
            "--screenshot",
            shot.to_str().unwrap(),
            "--frames",
            "8",
        ])
        .env("DISPLAY", format!(":{display}"))
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let status =
        wait_with_timeout(&mut view, Duration::from_secs(120)).expect("the viewer did not finish");
    let mut err = String::new();
    if let Some(mut e) = view.stderr.take() {
        use std::io::Read;
        let _ = e.read_to_string(&mut err);
    }
    assert!(status.success(), "viewer failed: {err}");
    let img = render::write::read_png(&shot).unwrap();
    assert_eq!((img.width, img.height), (240, 180));
    let bg = img.pixel(0, 0);
    let avatar_pixels = img
        .rgba
        .chunks(4)
        .filter(|p| (0..3).any(|k| (p[k] as i32 - bg[k] as i32).abs() > 40))
        .count();
    assert!(
        avatar_pixels > 2000,
        "only {avatar_pixels} pixels differ from the background"
    );

    // A script that does not load: the window still opens and writes the error into a
    // red panel; the exit status says it failed.
    let bad = std::env::temp_dir().join(format!(
        "gebaar-view-bad-{}.signstep.xml",
        std::process::id()
    ));
    std::fs::write(&bad, "<signstep><bad").unwrap();
    let shot2 = std::env::temp_dir().join(format!("gebaar-view-bad-{}.png", std::process::id()));
    let mut view = Command::new(env!("CARGO_BIN_EXE_gebaar"))
        .args([
            "view",
            bad.to_str().unwrap(),
            "--size",
            "240x180",
            "--screenshot",
            shot2.to_str().unwrap(),
            "--frames",
            "3",
        ])
        .env("DISPLAY", format!(":{display}"))
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let status =
        wait_with_timeout(&mut view, Duration::from_secs(120)).expect("the viewer did not finish");
    assert_eq!(status.code(), Some(1));
    let img = render::write::read_png(&shot2).unwrap();
    assert_eq!(&img.pixel(0, 0)[..3], &[150, 20, 20]);
    let white_text = img
        .rgba
        .chunks(4)
        .take(240 * 30)
        .filter(|p| p[..3] == [255, 255, 255])
        .count();
    assert!(
        white_text > 50,
        "{white_text} text pixels in the error panel"
    );
}

#[test]
fn viewer_without_a_display_fails_cleanly() {
    let example = format!(
        "{}/../../examples/signs/home.signstep.xml",
        env!("CARGO_MANIFEST_DIR")
    );
    let o = Command::new(env!("CARGO_BIN_EXE_gebaar"))
        .args(["view", &example])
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
