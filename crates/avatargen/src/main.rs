//! Writes the default avatar's asset: `gebaar-avatargen [OUT.glb]` (default
//! `crates/avatar/assets/default-avatar.glb` in the workspace).

fn main() {
    let out = std::env::args().nth(1).unwrap_or_else(|| {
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
