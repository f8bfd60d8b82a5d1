//! `gebaar-hostile [--big] [--gebaar PATH] [--out DIR] [NAME...]`: writes the hostile inputs
//! and runs `gebaar` on each, printing exit code, wall time and peak memory per case, and
//! exiting 1 if any case fails.  Default binary: `target/release/gebaar`.  See README.md.

use hostile::{check, run, write_cases, Scale};
use std::path::PathBuf;

fn main() {
    let mut scale = Scale::Small;
    let mut exe = PathBuf::from("target/release/gebaar");
    let mut out = std::env::temp_dir().join(format!("gebaar-hostile-{}", std::process::id()));
    let mut only = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--big" => scale = Scale::Big,
            "--gebaar" => exe = args.next().map(PathBuf::from).expect("--gebaar PATH"),
            "--out" => out = args.next().map(PathBuf::from).expect("--out DIR"),
            "-h" | "--help" => {
                println!("usage: gebaar-hostile [--big] [--gebaar PATH] [--out DIR] [NAME...]");
                return;
            }
            _ => only.push(a),
        }
    }
    std::fs::create_dir_all(&out).expect("cannot make the output folder");
    let cases = write_cases(&out, scale).expect("cannot write the cases");
    println!(
        "{:<28} {:>4} {:>4} {:>9} {:>9}  result",
        "case", "item", "exit", "wall s", "peak MiB"
    );
    let mut failed = 0;
    for c in cases
        .iter()
        .filter(|c| only.is_empty() || only.contains(&c.name))
    {
        let o = run(&exe, c).expect("cannot run gebaar");
        let verdict = check(c, &o);
        println!(
            "{:<28} {:>4} {:>4} {:>9.3} {:>9}  {}",
            c.name,
            c.item,
            o.code.map_or("sig".to_string(), |c| c.to_string()),
            o.wall.as_secs_f64(),
            o.peak_rss_kib / 1024,
            if verdict.is_ok() { "ok" } else { "FAIL" }
        );
        if let Err(e) = verdict {
            eprintln!("{e}");
            failed += 1;
        }
    }
    let _ = std::fs::remove_dir_all(&out);
    if failed > 0 {
        eprintln!("{failed} case(s) failed");
        std::process::exit(1);
    }
}
