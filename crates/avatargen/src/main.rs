//! Writes the default avatar's asset: `gebaar-avatargen [OUT.glb]` (default
//! `crates/avatar/assets/default-avatar.glb` in the workspace).  `gebaar-avatargen --time`
//! instead loads the embedded asset 20 times and prints the median load time.

fn main() {
    let arg = std::env::args().nth(1);
    if arg.as_deref() == Some("--time") {
        let mut times: Vec<f64> = (0..20)
            .map(|_| {
                let t = std::time::Instant::now();
                std::hint::black_box(avatar::default_avatar::default_avatar());
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        times.sort_by(f64::total_cmp);
        eprintln!(
            "default avatar load: median {:.2} ms, fastest {:.2} ms (20 loads)",
            times[10], times[0]
        );
        return;
    }
    let out = arg.unwrap_or_else(|| {
        format!(
            "{}/../avatar/assets/default-avatar.glb",
            env!("CARGO_MANIFEST_DIR")
        )
    });
    let t = std::time::Instant::now();
    let bytes = gebaar_avatargen::asset();
    if let Err(e) = std::fs::write(&out, &bytes) {
        eprintln!("error: cannot write {out}: {e}");
        std::process::exit(1);
    }
    eprintln!(
        "wrote {out}: {} bytes in {:.1} s",
        bytes.len(),
        t.elapsed().as_secs_f32()
    );
}
