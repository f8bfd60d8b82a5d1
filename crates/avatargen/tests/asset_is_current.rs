//! The committed asset is exactly what the generator makes (regenerate it with
//! `cargo run --release -p gebaar-avatargen` after changing the generator).

#[test]
fn the_committed_default_avatar_is_the_generated_one() {
    let made = gebaar_avatargen::asset();
    let committed = avatar::default_avatar::ASSET;
    assert!(
        made == committed,
        "crates/avatar/assets/default-avatar.glb is out of date ({} bytes made, {} committed): run `cargo run --release -p gebaar-avatargen`",
        made.len(),
        committed.len()
    );
}
