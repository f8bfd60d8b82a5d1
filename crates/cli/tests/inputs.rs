//! Where inputs come from (issue 13, item 1): devices are refused, pipes, `/proc` files and
//! standard input (`-`, for every command that takes a file) are read through the limits,
//! a named FIFO waits for its writer, gzip-compressed scripts are read.

mod common;
use common::*;
use std::io::Write;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

const DEVICE: &str = "is a character device, not a file; devices are not read";

/// Waits for `child` at most `secs` seconds (a hang guard), killing it after.
fn wait_for(mut child: Child, secs: u64) -> std::process::Output {
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(secs) {
            let _ = child.kill();
            panic!("gebaar still running after {secs} s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn with_stdin(args: &[&str], input: Vec<u8>) -> std::process::Output {
    let mut child = gebaar_cmd()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        // The reader may stop early (over the limit): a broken pipe is expected then.
        let _ = stdin.write_all(&input);
    });
    let out = wait_for(child, 60);
    writer.join().unwrap();
    out
}

#[cfg(unix)]
#[test]
fn dev_zero_is_refused_by_check_avatar_info_and_render() {
    let hello = example("hello.signstep.xml");
    let d = scratch("devzero");
    let png = d.join("x.png");
    let runs: [Vec<&str>; 4] = [
        vec!["check", "/dev/zero"],
        vec!["avatar", "info", "/dev/zero"],
        vec![
            "render",
            &hello,
            "--avatar",
            "/dev/zero",
            "-o",
            path_str(&png),
        ],
        vec!["check", &hello, "--avatar", "/dev/zero"],
    ];
    for args in runs {
        let child = gebaar_cmd()
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let out = wait_for(child, 30);
        let all = format!("{}{}", String::from_utf8_lossy(&out.stdout), stderr(&out));
        assert_eq!(out.status.code(), Some(1), "{args:?}: {all}");
        assert!(
            all.contains(&format!("/dev/zero: error: {DEVICE}")),
            "{args:?}: {all}"
        );
    }
}

/// A pipe is counted as it is read: more than the script limit stops there.
#[test]
fn a_pipe_past_the_script_limit_stops_at_the_limit() {
    let out = with_stdin(&["check", "-"], vec![b' '; (256 << 20) + 10]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stdout).contains(
            "<stdin>: error: input is more than the limit of 268435456 bytes (256 MiB); reading stopped there"
        ),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}

/// `/proc` files report size 0 and are read through the limit (and then are no script).
#[cfg(target_os = "linux")]
#[test]
fn proc_files_are_read() {
    let out = gebaar(&["check", "/proc/self/status"]);
    assert_eq!(out.status.code(), Some(1));
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(
        s.contains("/proc/self/status: error: cannot tell which notation this is"),
        "{s}"
    );
    let out = gebaar(&["avatar", "info", "/proc/self/status"]);
    assert!(
        stderr(&out).contains("/proc/self/status: error: not a recognised avatar format"),
        "{}",
        stderr(&out)
    );
}

/// A named FIFO waits for its writer, as `cat` does, then is read like a pipe.
#[cfg(unix)]
#[test]
fn a_named_fifo_waits_for_its_writer() {
    let d = scratch("fifo");
    let fifo = d.join("script.signstep.xml");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("SKIPPED a_named_fifo_waits_for_its_writer: mkfifo failed");
        return;
    }
    let mut child = gebaar_cmd()
        .args(["check", path_str(&fifo)])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    assert!(
        child.try_wait().unwrap().is_none(),
        "returned before a writer came"
    );
    let text = std::fs::read(example("hello.signstep.xml")).unwrap();
    std::fs::OpenOptions::new()
        .write(true)
        .open(&fifo)
        .unwrap()
        .write_all(&text)
        .unwrap();
    let out = wait_for(child, 30);
    let s = ok(&out);
    assert!(s.contains(": ok: 1 action, plays `asl/hello`"), "{s}");
}

/// Every command that takes a script or an avatar file takes `-` for standard input.
#[test]
fn standard_input_works_for_every_command() {
    let script = std::fs::read(example("hello.signstep.xml")).unwrap();
    let hello = example("hello.signstep.xml");
    let avatar = {
        let d = scratch("stdin-avatar");
        let p = d.join("a.x3d");
        ok(&gebaar(&["avatar", "export-default", path_str(&p)]));
        std::fs::read(&p).unwrap()
    };
    let d = scratch("stdin");
    let png = d.join("f.png");
    let bvh = d.join("f.bvh");
    let script_runs: [(Vec<&str>, &str); 5] = [
        (vec!["check", "-"], "<stdin>: ok: 1 action"),
        (vec!["timeline", "-", "--json"], "\"duration\":"),
        (vec!["poses", "-", "--fps", "10", "--json"], "\"frames\":"),
        (vec!["render", "-", "-o", path_str(&png)], ""),
        (vec!["export", "-", "-o", path_str(&bvh)], ""),
    ];
    for (args, want) in script_runs {
        let out = with_stdin(&args, script.clone());
        let s = ok(&out);
        assert!(s.contains(want), "{args:?}: {s}");
    }
    assert!(png.is_file() && bvh.is_file());
    let avatar_runs: [(Vec<&str>, &str); 3] = [
        (vec!["avatar", "info", "-"], "<stdin>: x3d-xml avatar"),
        (vec!["check", &hello, "--avatar", "-"], ": ok: 1 action"),
        (
            vec!["timeline", &hello, "--avatar", "-", "--json"],
            "\"duration\":",
        ),
    ];
    for (args, want) in avatar_runs {
        let out = with_stdin(&args, avatar.clone());
        let s = ok(&out);
        assert!(s.contains(want), "{args:?}: {s}");
    }
}

#[test]
fn standard_input_is_one_input_only() {
    let out = with_stdin(&["check", "-", "--avatar", "-"], Vec::new());
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("`-` (standard input) can be given for only one input"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn gzip_compressed_scripts_are_read() {
    use std::process::Command;
    let d = scratch("gzscript");
    let gz = d.join("hello.signstep.xml.gz");
    let status = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "gzip -c '{}' > '{}'",
            example("hello.signstep.xml"),
            gz.display()
        ))
        .status();
    if !status.is_ok_and(|s| s.success()) {
        eprintln!("SKIPPED gzip_compressed_scripts_are_read: no gzip");
        return;
    }
    let s = ok(&gebaar(&["check", path_str(&gz)]));
    assert!(s.contains(": ok: 1 action, plays `asl/hello`"), "{s}");
}

/// Empty inputs say so instead of "no humanoid" or "cannot tell which notation".
#[test]
fn empty_files_say_they_are_empty() {
    let d = scratch("empty");
    let wrl = d.join("empty.wrl");
    std::fs::write(&wrl, "").unwrap();
    let out = gebaar(&["avatar", "info", path_str(&wrl)]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("empty.wrl: error: the file is empty (0 bytes)"),
        "{}",
        stderr(&out)
    );
    let script = d.join("empty.signstep.xml");
    std::fs::write(&script, "\n  \n").unwrap();
    let out = gebaar(&["check", path_str(&script)]);
    assert!(
        String::from_utf8_lossy(&out.stdout)
            .contains("empty.signstep.xml: error: the file is empty (only white space)"),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}
