//! Hostile and odd inputs for the `gebaar` binary, and a runner that checks how it meets
//! them: exit code, message, wall time and peak memory, under an address-space limit.
//!
//! [`write_cases`] writes the files of every case into a folder (sparse where they are big,
//! gzip bombs built from repeated members, so that writing them is cheap) and returns the
//! cases; [`run`] runs one under `setrlimit(RLIMIT_AS)` with `MALLOC_ARENA_MAX=2` and a hang
//! guard, measuring peak resident memory with `wait4`; [`check`] compares.  CI runs the
//! [`Scale::Small`] set through `crates/cli/tests/hostile.rs`; the `gebaar-hostile` binary
//! runs either set and prints a table (see `tests/hostile/README.md`).

use std::ffi::OsString;
use std::fs::File;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// How big the generated inputs are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// What CI runs: every kind of case, floods and long scripts at 10^4 to 10^5.
    Small,
    /// The sizes the issue measured: 10^5 and 10^6 turns, 10^6 holds, bigger bombs.
    Big,
}

/// One hostile input and what `gebaar` must do with it.
#[derive(Clone, Debug)]
pub struct Case {
    pub name: String,
    /// The issue-13 item it exercises (0: older defences kept).
    pub item: u8,
    pub args: Vec<OsString>,
    /// A file given as standard input (a regular file: `gebaar` sees a seekable fd).
    pub stdin: Option<PathBuf>,
    /// Expected exit status.
    pub code: i32,
    /// Text that must appear in standard output or standard error.
    pub message: String,
    /// Text that must appear in neither.
    pub absent: Vec<String>,
    /// Peak resident memory allowed, in MiB.
    pub max_rss_mib: u64,
    /// Address-space limit (RLIMIT_AS) for the run, in bytes.
    pub address_limit: u64,
    /// The run is killed (and fails) after this long.
    pub hang_guard: Duration,
}

/// What one run did.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Exit status; `None` when killed by a signal (or the hang guard).
    pub code: Option<i32>,
    pub output: String,
    pub peak_rss_kib: u64,
    pub wall: Duration,
    pub timed_out: bool,
}

/// 2 GiB: the address-space limit of the memory-bound cases (the issue's "Must show").
pub const TWO_GIB: u64 = 2 << 30;

fn case(name: &str, item: u8, args: &[&str], code: i32, message: &str) -> Case {
    Case {
        name: name.to_string(),
        item,
        args: args.iter().map(OsString::from).collect(),
        stdin: None,
        code,
        message: message.to_string(),
        absent: vec![
            "panicked".into(),
            "out of memory".into(),
            "memory allocation".into(),
        ],
        max_rss_mib: 300,
        address_limit: TWO_GIB,
        hang_guard: Duration::from_secs(30),
    }
}

fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 scratch path")
}

/// A gzip stream of `members` concatenated members, each `member` bytes of `byte`
/// (a gzip bomb: decompresses to members × member bytes, costs one member's compression).
pub fn gzip_bomb(byte: u8, member: usize, members: usize) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    let chunk = vec![byte; 1 << 20];
    let mut left = member;
    while left > 0 {
        let n = left.min(chunk.len());
        e.write_all(&chunk[..n]).unwrap();
        left -= n;
    }
    let one = e.finish().unwrap();
    one.repeat(members)
}

fn turns_script(turns: usize, angle: f32) -> String {
    let mut t = String::with_capacity(turns * 100 + 100);
    t.push_str("<signstep><library name=\"t\"><action name=\"flood\"><seq>\n");
    for _ in 0..turns {
        t.push_str(&format!("<turn part=\"l_elbow\"><rotation axis=\"x\" angle=\"{angle}\"/><time value=\"0.01\" unit=\"second\"/></turn>\n"));
    }
    t.push_str("</seq></action></library></signstep>\n");
    t
}

fn holds_script(holds: usize) -> String {
    let mut t = String::with_capacity(holds * 60 + 100);
    t.push_str("<signstep><library name=\"t\"><action name=\"long\"><seq>\n");
    for _ in 0..holds {
        t.push_str("<hold><time value=\"0.001\" unit=\"second\"/></hold>\n");
    }
    t.push_str("</seq></action></library></signstep>\n");
    t
}

const HELLO: &str = r#"<signstep><head><start action="hello"/></head><library name="asl"><action name="hello"><par>
<turn part="r_shoulder"><rotation axis="z" angle="-1.2"/><speed value="intermedia"/></turn>
<turn part="r_elbow"><rotation axis="x" angle="-1.9"/><speed value="intermedia"/></turn>
</par></action></library></signstep>
"#;

fn gltf_with_count(count: u64) -> String {
    let zeros = "A".repeat(86); // base64 of 64 zero bytes, with "==" below
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
 "nodes": [{{"name": "humanoid_root", "mesh": 0}}],
 "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
 "buffers": [{{"byteLength": 64, "uri": "data:application/octet-stream;base64,{zeros}=="}}],
 "bufferViews": [{{"buffer": 0, "byteLength": 64}}],
 "accessors": [{{"bufferView": 0, "componentType": 5126, "type": "VEC3", "count": {count}}}]}}
"#
    )
}

fn proto_bomb(levels: usize) -> String {
    // Each PROTO instantiates the previous one ten times: 10^levels nodes if expanded.
    let mut t = String::from("#VRML V2.0 utf8\nPROTO P0 [] { Group {} }\n");
    for i in 1..=levels {
        t.push_str(&format!(
            "PROTO P{i} [] {{ Group {{ children [ {} ] }} }}\n",
            format!("P{} {{}} ", i - 1).repeat(10)
        ));
    }
    t.push_str(&format!(
        "DEF h Humanoid {{ humanoidBody [ Joint {{ name \"humanoid_root\" children [ P{levels} {{}} ] }} ] }}\n"
    ));
    t
}

/// Writes every case's files into `dir` (which must exist) and returns the cases.
pub fn write_cases(dir: &Path, scale: Scale) -> io::Result<Vec<Case>> {
    let big = scale == Scale::Big;
    let mut cases = Vec::new();
    let hello = dir.join("hello.signstep.xml");
    std::fs::write(&hello, HELLO)?;
    let png = dir.join("out.png");
    let png_s = s(&png).to_string();

    // Item 1: devices, sparse files, pipes.
    let device = "is a character device, not a file; devices are not read";
    cases.push(case(
        "dev-zero-check",
        1,
        &["check", "/dev/zero"],
        1,
        device,
    ));
    cases.push(case(
        "dev-zero-avatar-info",
        1,
        &["avatar", "info", "/dev/zero"],
        1,
        device,
    ));
    cases.push(case(
        "dev-zero-render-avatar",
        1,
        &["render", s(&hello), "--avatar", "/dev/zero", "-o", &png_s],
        1,
        device,
    ));
    let sparse = dir.join("sparse.signstep.xml");
    File::create(&sparse)?.set_len(2_000_000_000)?;
    cases.push(case(
        "sparse-2GB-script",
        1,
        &["check", s(&sparse)],
        1,
        "file is 2000000000 bytes, more than the limit of 268435456 bytes (256 MiB)",
    ));
    let sparse_wrl = dir.join("sparse.wrl");
    File::create(&sparse_wrl)?.set_len(2_000_000_000)?;
    cases.push(case(
        "sparse-2GB-avatar",
        1,
        &["avatar", "info", s(&sparse_wrl)],
        1,
        "file is 2000000000 bytes, more than the limit of 1073741824 bytes (1 GiB)",
    ));
    let mut c = case(
        "sparse-2GB-on-stdin",
        1,
        &["check", "-"],
        1,
        "<stdin>: error: file is 2000000000 bytes, more than the limit of 268435456 bytes (256 MiB)",
    );
    c.stdin = Some(sparse.clone());
    cases.push(c);

    // Item 7: gzip bombs, for avatars (1 GiB cap) and scripts (256 MiB cap).
    let bomb = dir.join("bomb.wrl.gz");
    let members = if big { 40 } else { 17 }; // 64 MiB each: 1.06 GiB, or 2.5 GiB
    std::fs::write(&bomb, gzip_bomb(b' ', 64 << 20, members))?;
    cases.push(case(
        "gzip-bomb-avatar",
        7,
        &["avatar", "info", s(&bomb)],
        1,
        "gzip data decompresses to more than the limit of 1073741824 bytes (1 GiB); decompression stopped there",
    ));
    let mut c = case(
        "gzip-bomb-render-avatar",
        7,
        &["render", s(&hello), "--avatar", s(&bomb), "-o", &png_s],
        1,
        "decompresses to more than the limit of 1073741824 bytes (1 GiB)",
    );
    c.hang_guard = Duration::from_secs(30);
    cases.push(c);
    let script_bomb = dir.join("bomb.signstep.xml.gz");
    std::fs::write(&script_bomb, gzip_bomb(b' ', 64 << 20, 5))?;
    cases.push(case(
        "gzip-bomb-script",
        7,
        &["check", s(&script_bomb)],
        1,
        "gzip data decompresses to more than the limit of 268435456 bytes (256 MiB)",
    ));

    // Item 5: warning floods.
    for turns in if big {
        vec![100_000, 1_000_000]
    } else {
        vec![10_000]
    } {
        let p = dir.join(format!("flood-{turns}.signstep.xml"));
        std::fs::write(&p, turns_script(turns, 3.0))?;
        let mut c = case(
            &format!("flood-{turns}-turns"),
            5,
            &["check", s(&p)],
            0,
            &format!("more diagnostics not shown ({} joint limit)", turns - 100),
        );
        c.max_rss_mib = if turns >= 1_000_000 { 1500 } else { 400 };
        c.hang_guard = Duration::from_secs(if big { 60 } else { 30 });
        cases.push(c);
    }

    // Item 6: the global clock over long scripts.
    for holds in if big { vec![1_000_000] } else { vec![100_000] } {
        let p = dir.join(format!("holds-{holds}.signstep.xml"));
        std::fs::write(&p, holds_script(holds))?;
        let secs = holds as f64 * 0.001;
        let mut c = case(
            &format!("clock-{holds}-holds"),
            6,
            &["check", s(&p)],
            0,
            &format!("plays `t/long` ({secs:.3} s)"),
        );
        c.max_rss_mib = if holds >= 1_000_000 { 1500 } else { 400 };
        c.hang_guard = Duration::from_secs(if big { 90 } else { 30 });
        cases.push(c);
    }

    // Item 8: impossible glTF accessors.
    for (label, count) in [("2e31", 1u64 << 31), ("2e61", 1u64 << 61)] {
        let p = dir.join(format!("accessor-{label}.gltf"));
        std::fs::write(&p, gltf_with_count(count))?;
        cases.push(case(
            &format!("gltf-accessor-{label}"),
            8,
            &["avatar", "info", s(&p)],
            1,
            &format!("accessor 0: {count} elements of 12 bytes"),
        ));
    }

    // Item 10: messages.
    let empty = dir.join("empty.wrl");
    std::fs::write(&empty, "")?;
    cases.push(case(
        "empty-wrl",
        10,
        &["avatar", "info", s(&empty)],
        1,
        "error: the file is empty (0 bytes)",
    ));
    let huge = dir.join("huge-tempo.signstep.xml");
    std::fs::write(
        &huge,
        HELLO.replace("<head>", "<head><set_tempo value=\"1e300\"/>"),
    )?;
    let mut c = case(
        "huge-tempo",
        10,
        &["check", s(&huge)],
        1,
        "tempo 1e300 seconds per beat is out of range",
    );
    c.absent.push("not a finite number".into());
    cases.push(c);

    // Older defences, kept: entity-free XML, PROTO bombs, deep nesting, one-line files.
    let bombp = dir.join("proto-bomb.wrl");
    std::fs::write(&bombp, proto_bomb(if big { 12 } else { 8 }))?;
    cases.push(case(
        "proto-bomb",
        0,
        &["avatar", "info", s(&bombp)],
        1,
        "nodes (after USE and PROTO expansion); the file is too large or an expansion bomb",
    ));
    let depth = if big { 1_000_000 } else { 100_000 };
    let deep = dir.join("deep.x3d");
    std::fs::write(
        &deep,
        format!(
            "<X3D><Scene>{}{}</Scene></X3D>",
            "<Group>".repeat(depth),
            "</Group>".repeat(depth)
        ),
    )?;
    cases.push(case(
        "deep-nesting-x3d",
        0,
        &["avatar", "info", s(&deep)],
        1,
        "nested more than 512 deep",
    ));
    // One line of many errors: each snippet looks only near its caret.
    let line = dir.join("one-line.signstep.xml");
    let n = if big { 200_000 } else { 20_000 };
    std::fs::write(
        &line,
        format!(
            "<signstep><library><action><seq>{}</seq></action></library></signstep>",
            "<turn part=\"nose\"><rotation axis=\"x\" angle=\"1\"/><speed value=\"fast\"/></turn>"
                .repeat(n)
        ),
    )?;
    cases.push(case(
        "one-line-many-errors",
        5,
        &["check", s(&line)],
        1,
        "error: too many errors; stopped",
    ));
    Ok(cases)
}

/// Runs `gebaar` (at `exe`) on `case` under its address-space limit and hang guard.
pub fn run(exe: &Path, case: &Case) -> io::Result<Outcome> {
    let mut cmd = Command::new(exe);
    cmd.args(&case.args)
        .env("MALLOC_ARENA_MAX", "2")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .stdin(match &case.stdin {
            Some(p) => Stdio::from(File::open(p)?),
            None => Stdio::null(),
        });
    let limit = case.address_limit;
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        // SAFETY: only async-signal-safe calls (setrlimit) between fork and exec.
        unsafe {
            cmd.pre_exec(move || {
                let r = libc::rlimit {
                    rlim_cur: limit as libc::rlim_t,
                    rlim_max: limit as libc::rlim_t,
                };
                if libc::setrlimit(libc::RLIMIT_AS, &r) != 0 {
                    return Err(io::Error::last_os_error());
                }
                Ok(())
            });
        }
    }
    let t0 = Instant::now();
    let mut child = cmd.spawn()?;
    let pid = child.id() as libc::pid_t;
    let read_all = |r: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            if let Some(mut r) = r {
                // At most 4 MiB of output is kept; the rest is drained.
                let _ = (&mut r).take(4 << 20).read_to_end(&mut buf);
                let _ = io::copy(&mut r, &mut io::sink());
            }
            buf
        })
    };
    let out = read_all(
        child
            .stdout
            .take()
            .map(|r| Box::new(r) as Box<dyn Read + Send>),
    );
    let err = read_all(
        child
            .stderr
            .take()
            .map(|r| Box::new(r) as Box<dyn Read + Send>),
    );
    let mut status: libc::c_int = 0;
    // SAFETY: a zeroed rusage is a valid value for wait4 to fill.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let mut timed_out = false;
    loop {
        // SAFETY: pid is our child; status and usage are valid for writes.
        let r = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
        if r == pid {
            break;
        }
        if r < 0 {
            return Err(io::Error::last_os_error());
        }
        if t0.elapsed() > case.hang_guard && !timed_out {
            timed_out = true;
            // SAFETY: signalling our own child.
            unsafe { libc::kill(pid, libc::SIGKILL) };
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let wall = t0.elapsed();
    let mut output = String::from_utf8_lossy(&out.join().unwrap_or_default()).into_owned();
    output.push_str(&String::from_utf8_lossy(&err.join().unwrap_or_default()));
    let code = if libc::WIFEXITED(status) {
        Some(libc::WEXITSTATUS(status))
    } else {
        None
    };
    Ok(Outcome {
        code,
        output,
        peak_rss_kib: usage.ru_maxrss as u64,
        wall,
        timed_out,
    })
}

/// Whether `outcome` is what `case` expects; `Err` says what differs.
pub fn check(case: &Case, outcome: &Outcome) -> Result<(), String> {
    let mut problems = Vec::new();
    if outcome.timed_out {
        problems.push(format!(
            "still running after {:?} (killed)",
            case.hang_guard
        ));
    }
    if outcome.code != Some(case.code) {
        problems.push(format!("exit {:?}, expected {}", outcome.code, case.code));
    }
    if !outcome.output.contains(&case.message) {
        problems.push(format!("`{}` not in the output", case.message));
    }
    for a in &case.absent {
        if outcome.output.contains(a.as_str()) {
            problems.push(format!("`{a}` in the output"));
        }
    }
    let mib = outcome.peak_rss_kib / 1024;
    if mib > case.max_rss_mib {
        problems.push(format!(
            "peak memory {mib} MiB, more than {} MiB",
            case.max_rss_mib
        ));
    }
    if problems.is_empty() {
        Ok(())
    } else {
        let tail: String = {
            let o = &outcome.output;
            let start = o.len().saturating_sub(1500);
            let start = (start..o.len())
                .find(|&i| o.is_char_boundary(i))
                .unwrap_or(o.len());
            o[start..].to_string()
        };
        Err(format!(
            "{}: {}\n--- output (end) ---\n{tail}",
            case.name,
            problems.join("; ")
        ))
    }
}
