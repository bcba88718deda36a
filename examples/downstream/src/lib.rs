//! A crate that ships WGSL shaders (in `shaders/`) and render-tests them in its own
//! `cargo test` with [`rastertoy::testing`]: see `tests/shaders.rs`.

/// The folder of this crate's shaders.
pub fn shader_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders")
}
