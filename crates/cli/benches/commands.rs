//! Whole commands as users run them: the release `gebaar` binary started as a process,
//! timed from start to exit, with its CPU time and peak memory (from `wait4`), the size of
//! what it wrote, and the figure each target of issue 11 is stated in (× real time, MB/s,
//! milliseconds).  Run:
//!
//! ```sh
//! cargo bench -p gebaar --bench commands                 # every case, 5 rounds
//! cargo bench -p gebaar --bench commands -- gif check    # cases whose name has a word
//! GEBAAR_BENCH_RUNS=9 GEBAAR_BENCH_BASELINE=/tmp/old-gebaar cargo bench -p gebaar --bench commands
//! ```
//!
//! Rounds are interleaved (every case once, then again), and with `GEBAAR_BENCH_BASELINE`
//! an older binary runs beside each case in the same round, so before/after figures come
//! from the same machine state.  Each round also times a fixed single-thread computation
//! (the CPU reference), and the load average is printed: on a shared machine, compare
//! figures only with their reference.  Medians are printed; CPU time is user + system.
//!
//! Inputs are generated into Cargo's benchmark scratch folder: the 57.5 MB LOA-4 VRML97
//! avatar of `crates/avatar/benches` (`avatar::synthetic::vrml(50 << 20, 4)`), a 48 MB
//! LOA-3 one (94 joints), that LOA-4 avatar as X3D XML, the 10 MB SignSTEP script of the
//! parser's benchmark and a 10.7 MB one of short turns, one a line.  When Debian's
//! `libcoin-dev` and a C++ compiler are present, `coin_read.cpp` (Coin3D's `SoDB::readAll`)
//! is built there and reads the same VRML files in the same rounds.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// What a case's figure is: its output against real time, its input's bytes a second, or
/// its time.
#[derive(Clone, Copy)]
enum Goal {
    /// At least this many times real time (the animation lasts `seconds`).
    RealTime { seconds: f64, at_least: f64 },
    /// At least this many MB/s of the input's `bytes`.
    Throughput { bytes: u64, at_least: f64 },
    /// At most this many milliseconds.
    Millis { at_most: f64 },
    /// Reported only.
    None,
}

struct Case {
    name: String,
    args: Vec<OsString>,
    /// What the command writes (its size is reported; removed before each run).
    output: Option<PathBuf>,
    goal: Goal,
    /// Another program to run on the same input in the same rounds (Coin3D).
    program: Option<PathBuf>,
}

/// One run: wall seconds, CPU seconds, peak resident memory (bytes), exit status.
#[derive(Clone, Copy)]
struct Run {
    wall: f64,
    cpu: f64,
    rss: u64,
    ok: bool,
}

/// Runs `program args`, its output thrown away, and measures it with `wait4`.
fn run(program: &Path, args: &[OsString]) -> Run {
    let start = Instant::now();
    let child = Command::new(program)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", program.display()));
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: rusage is plain data; wait4 fills it for our own child, which std has not
    // waited for (the `Child` is forgotten so it is not waited for twice).
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    let wall = start.elapsed().as_secs_f64();
    std::mem::forget(child);
    assert_eq!(r, pid, "wait4 failed");
    let secs = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    Run {
        wall,
        cpu: secs(usage.ru_utime) + secs(usage.ru_stime),
        rss: usage.ru_maxrss as u64 * 1024,
        ok: libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
    }
}

/// The CPU reference: a fixed single-thread computation, in milliseconds.
fn reference() -> f64 {
    let start = Instant::now();
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    let mut acc = 0u64;
    for _ in 0..60_000_000 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        acc = acc.wrapping_add(x >> 60);
    }
    std::hint::black_box(acc);
    start.elapsed().as_secs_f64() * 1e3
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

fn size_of(path: &Path) -> u64 {
    if path.is_dir() {
        std::fs::read_dir(path)
            .map(|d| {
                d.filter_map(Result::ok)
                    .map(|e| e.metadata().map_or(0, |m| m.len()))
                    .sum()
            })
            .unwrap_or(0)
    } else {
        std::fs::metadata(path).map_or(0, |m| m.len())
    }
}

fn remove(path: &Path) {
    if path.is_dir() {
        let _ = std::fs::remove_dir_all(path);
    } else {
        let _ = std::fs::remove_file(path);
    }
}

/// A generated input, made once (kept between bench runs) by a child process (this bench
/// run again with `GEBAAR_BENCH_MAKE`), so that this process stays small: a child's peak
/// memory as `wait4` reports it starts from its parent's, whose memory it shares until it
/// starts the command.
fn generated(dir: &Path, name: &str) -> PathBuf {
    let p = dir.join(name);
    if !p.is_file() {
        let ok = Command::new(std::env::current_exe().unwrap())
            .env("GEBAAR_BENCH_MAKE", name)
            .arg(dir)
            .status()
            .is_ok_and(|s| s.success());
        assert!(ok && p.is_file(), "cannot generate {name}");
    }
    p
}

/// The inputs `generated` makes, by name.
const LOA4: &str = "synthetic-loa4-57mb.wrl";
const LOA3: &str = "synthetic-loa3-48mb.wrl";
const X3D: &str = "synthetic-loa4.x3d";
const SCRIPT: &str = "synthetic-10mb.signstep.xml";
const SHORT: &str = "short-turns-10mb.signstep.xml";

/// In the child `generated` starts: writes input `name` into `dir`.
fn make(name: &str, dir: &Path) {
    let text = match name {
        LOA4 => avatar::synthetic::vrml(50 << 20, 4),
        LOA3 => avatar::synthetic::vrml(42_700_000, 3),
        X3D => {
            let (a, _) = avatar::load_path(&generated(dir, LOA4), avatar::Limits::default())
                .unwrap_or_else(|(d, _)| panic!("{d}"));
            avatar::write_x3d::to_x3d(&a)
        }
        SCRIPT => notation::signstep::synthetic_script(10 << 20),
        SHORT => short_turns(10_700_000),
        _ => panic!("no input {name}"),
    };
    let tmp = dir.join(format!(".{name}.tmp"));
    std::fs::write(&tmp, text).unwrap();
    std::fs::rename(&tmp, dir.join(name)).unwrap();
}

/// A SignSTEP script of about `bytes` bytes: one action of short turns, one a line, each
/// with a rotation and a speed (turns on each joint alternate in sign, so no joint limit
/// is reached and nothing is printed but the summary).
fn short_turns(bytes: usize) -> String {
    const PARTS: [&str; 8] = [
        "l_shoulder",
        "r_shoulder",
        "l_elbow",
        "r_elbow",
        "l_wrist",
        "r_wrist",
        "r_index1",
        "skullbase",
    ];
    const SPEEDS: [&str; 5] = ["very_fast", "fast", "intermedia", "slow", "very_slow"];
    const AXES: [&str; 3] = ["1 0 0", "0 1 0", "0 0 1"];
    let mut s = String::with_capacity(bytes + 256);
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<signstep>\n<library name=\"big\">\n<action name=\"long\">\n<seq>\n");
    let mut n = 0usize;
    while s.len() < bytes {
        let k = n / PARTS.len();
        let angle = if k.is_multiple_of(2) { 0.1 } else { -0.1 };
        s.push_str(&format!(
            "<turn part=\"{}\"><rotation axis=\"{}\" angle=\"{angle:.3}\"/><speed value=\"{}\"/></turn>\n",
            PARTS[n % PARTS.len()],
            AXES[(k / 2) % AXES.len()],
            SPEEDS[n % SPEEDS.len()],
        ));
        n += 1;
    }
    s.push_str("</seq>\n</action>\n</library>\n</signstep>\n");
    s
}

/// Builds the Coin3D reader when `libcoin-dev` is installed.
fn coin_reader(dir: &Path) -> Option<PathBuf> {
    if std::env::var_os("GEBAAR_BENCH_NO_COIN").is_some() {
        return None;
    }
    if !Path::new("/usr/include/Inventor/SoDB.h").is_file() {
        eprintln!("SKIPPED: Coin3D comparison: libcoin-dev is not installed (Debian: apt-get install libcoin-dev)");
        return None;
    }
    let exe = dir.join("coin_read");
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/coin_read.cpp");
    let ok = Command::new("c++")
        .args(["-O2", "-o"])
        .arg(&exe)
        .arg(&src)
        .arg("-lCoin")
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        eprintln!("SKIPPED: Coin3D comparison: coin_read.cpp did not build");
        return None;
    }
    Some(exe)
}

/// The animation's length in seconds, from `gebaar timeline --json`.
fn duration(gebaar: &Path, script: &Path) -> f64 {
    let out = Command::new(gebaar)
        .arg("timeline")
        .arg(script)
        .arg("--json")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    let key = "\"duration\":";
    let at = text.find(key).expect("timeline --json has a duration") + key.len();
    text[at..]
        .trim_start()
        .split([',', '}'])
        .next()
        .and_then(|v| v.trim().parse().ok())
        .expect("a number")
}

fn os(v: &[&str]) -> Vec<OsString> {
    v.iter().map(OsString::from).collect()
}

fn cases(gebaar: &Path, dir: &Path) -> Vec<Case> {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let home = repo.join("examples/signs/home.signstep.xml");
    let seconds = duration(gebaar, &home);
    let out = |name: &str| dir.join(name);
    let mut cases = Vec::new();
    let mut render = |name: &str, file: PathBuf, extra: &[&str], goal: Goal| {
        let mut args = vec![OsString::from("render"), home.clone().into(), "-o".into()];
        let mut o = file.clone().into_os_string();
        if name.contains("png-folder") {
            o.push("/");
        }
        args.push(o);
        args.extend(os(extra));
        cases.push(Case {
            name: name.into(),
            args,
            output: Some(file),
            goal,
            program: None,
        });
    };
    let rt = |x: f64| Goal::RealTime {
        seconds,
        at_least: x,
    };
    render("render-gif", out("home.gif"), &[], rt(10.0));
    render(
        "render-gif-no-dither",
        out("home-none.gif"),
        &["--dither", "none"],
        rt(10.0),
    );
    render("render-png-folder", out("home-frames"), &[], rt(10.0));
    render(
        "render-png-folder-balanced",
        out("home-frames-balanced"),
        &["--png-compression", "balanced"],
        Goal::None,
    );
    render(
        "render-png-folder-best",
        out("home-frames-best"),
        &["--png-compression", "best"],
        Goal::None,
    );
    if Command::new("ffmpeg").arg("-version").output().is_ok() {
        render("render-mp4", out("home.mp4"), &[], rt(5.0));
        render("render-webm", out("home.webm"), &[], rt(2.0));
    } else {
        eprintln!("SKIPPED: render-mp4, render-webm: ffmpeg is not installed");
    }
    render(
        "render-still-png",
        out("home-still.png"),
        &["--at", "1.5"],
        Goal::Millis { at_most: 50.0 },
    );

    // Avatars.
    let loa4 = generated(dir, LOA4);
    let loa3 = generated(dir, LOA3);
    let x3d = generated(dir, X3D);
    let coin = coin_reader(dir);
    for (name, file) in [("loa4-57mb", &loa4), ("loa3-48mb", &loa3)] {
        let bytes = size_of(file);
        cases.push(Case {
            name: format!("avatar-info-vrml-{name}"),
            args: vec!["avatar".into(), "info".into(), file.clone().into()],
            output: None,
            goal: Goal::Throughput {
                bytes,
                at_least: 150.0,
            },
            program: coin.clone(),
        });
    }
    cases.push(Case {
        name: "avatar-info-x3d-xml-loa4".into(),
        args: vec!["avatar".into(), "info".into(), x3d.clone().into()],
        output: None,
        goal: Goal::Throughput {
            bytes: size_of(&x3d),
            at_least: 100.0,
        },
        program: None,
    });
    cases.push(Case {
        name: "avatar-info-default".into(),
        args: os(&["avatar", "info", "default"]),
        output: None,
        goal: Goal::Millis { at_most: 10.0 },
        program: None,
    });

    // Scripts.
    let synthetic = generated(dir, SCRIPT);
    let short = generated(dir, SHORT);
    for (name, file) in [("synthetic-10mb", &synthetic), ("short-turns-10mb", &short)] {
        cases.push(Case {
            name: format!("check-{name}"),
            args: vec!["check".into(), file.clone().into()],
            output: None,
            goal: Goal::Throughput {
                bytes: size_of(file),
                at_least: 100.0,
            },
            program: None,
        });
    }
    cases
}

/// A row of the report.
fn row(case: &Case, who: &str, runs: &[Run], size: Option<u64>) -> (String, bool) {
    let mut wall: Vec<f64> = runs.iter().map(|r| r.wall).collect();
    let mut cpu: Vec<f64> = runs.iter().map(|r| r.cpu).collect();
    let fastest = wall.iter().copied().fold(f64::MAX, f64::min);
    let (wall, cpu) = (median(&mut wall), median(&mut cpu));
    let rss = runs.iter().map(|r| r.rss).max().unwrap_or(0);
    let failed = runs.iter().filter(|r| !r.ok).count();
    let (figure, met) = match case.goal {
        Goal::RealTime { seconds, at_least } => {
            let x = seconds / wall;
            (format!("{x:.1}× real time (≥ {at_least}×)"), x >= at_least)
        }
        Goal::Throughput { bytes, at_least } => {
            let x = bytes as f64 / 1e6 / wall;
            (format!("{x:.0} MB/s (≥ {at_least})"), x >= at_least)
        }
        Goal::Millis { at_most } => (
            format!("{:.1} ms (≤ {at_most})", wall * 1e3),
            wall * 1e3 <= at_most,
        ),
        Goal::None => (String::new(), true),
    };
    let size = size.map_or(String::new(), |s| format!("{:.2} MB", s as f64 / 1e6));
    let line = format!(
        "| {} | {who} | {:.3} s | {:.3} s | {:.3} s | {:.1} MB | {size} | {figure}{} |{}",
        case.name,
        wall,
        fastest,
        cpu,
        rss as f64 / 1e6,
        if matches!(case.goal, Goal::None) {
            ""
        } else if met {
            " met"
        } else {
            " **missed**"
        },
        if failed > 0 {
            format!(" ({failed} runs FAILED)")
        } else {
            String::new()
        }
    );
    (line, met && failed == 0)
}

fn main() {
    if let Some(name) = std::env::var_os("GEBAAR_BENCH_MAKE") {
        let dir = PathBuf::from(std::env::args_os().nth(1).expect("a folder"));
        make(&name.to_string_lossy(), &dir);
        return;
    }
    let filters: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let gebaar = PathBuf::from(env!("CARGO_BIN_EXE_gebaar"));
    let baseline = std::env::var_os("GEBAAR_BENCH_BASELINE").map(PathBuf::from);
    let rounds: usize = std::env::var("GEBAAR_BENCH_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5)
        .max(1);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gebaar-commands");
    std::fs::create_dir_all(&dir).unwrap();
    let cases: Vec<Case> = cases(&gebaar, &dir)
        .into_iter()
        .filter(|c| filters.is_empty() || filters.iter().any(|f| c.name.contains(f.as_str())))
        .collect();
    let mut who: Vec<(&str, PathBuf)> = vec![("gebaar", gebaar.clone())];
    if let Some(b) = &baseline {
        who.push(("baseline", b.clone()));
    }
    println!(
        "{} cases, {rounds} rounds; load average at start {}",
        cases.len(),
        load_average()
    );
    // runs[case][who]; the extra program's runs in `other[case]`.
    let mut runs = vec![vec![Vec::new(); who.len()]; cases.len()];
    let mut other = vec![Vec::new(); cases.len()];
    let mut sizes = vec![vec![None; who.len()]; cases.len()];
    let mut refs = Vec::new();
    for round in 0..rounds {
        refs.push(reference());
        for (ci, case) in cases.iter().enumerate() {
            for (wi, (_, program)) in who.iter().enumerate() {
                if let Some(o) = &case.output {
                    remove(o);
                }
                runs[ci][wi].push(run(program, &case.args));
                if let Some(o) = &case.output {
                    sizes[ci][wi] = Some(size_of(o));
                }
            }
            if let Some(p) = &case.program {
                // The last argument is the input file.
                other[ci].push(run(p, &case.args[case.args.len() - 1..]));
            }
        }
        eprintln!("round {}/{rounds} done", round + 1);
    }
    let mut r = refs.clone();
    println!(
        "CPU reference: median {:.1} ms (fastest {:.1}, slowest {:.1}); load average at end {}",
        median(&mut r),
        refs.iter().copied().fold(f64::MAX, f64::min),
        refs.iter().copied().fold(f64::MIN, f64::max),
        load_average()
    );
    println!();
    println!(
        "| command | binary | median wall | fastest | median CPU | peak RSS | output | figure |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut missed = Vec::new();
    for (ci, case) in cases.iter().enumerate() {
        for (wi, (name, _)) in who.iter().enumerate() {
            let (line, met) = row(case, name, &runs[ci][wi], sizes[ci][wi]);
            println!("{line}");
            if wi == 0 && !met {
                missed.push(case.name.clone());
            }
        }
        if !other[ci].is_empty() {
            let (line, _) = row(case, "Coin3D 4 SoDB::readAll", &other[ci], None);
            println!("{line}");
            let mut g: Vec<f64> = runs[ci][0].iter().map(|r| r.wall).collect();
            let mut c: Vec<f64> = other[ci].iter().map(|r| r.wall).collect();
            println!(
                "| {} | gebaar vs Coin3D | {:.1}× faster | | | | | |",
                case.name,
                median(&mut c) / median(&mut g)
            );
        }
    }
    if !missed.is_empty() {
        println!("\ntargets missed: {}", missed.join(", "));
    }
}
