//! This crate's render tests: each shader rendered headless by rastertoy's compute
//! rasterizer and compared with its golden in `shaders/golden/`.
//!
//! - `cargo test` compares; a failure leaves `shaders/.rastertoy-test/<case>.actual.png`,
//!   `.diff.png` and `.expected.png`, and says why in the panic message;
//! - `RASTERTOY_BLESS=1 cargo test` writes the missing and failing goldens;
//!   `RASTERTOY_BLESS=all cargo test` rewrites every one.

use rastertoy::testing::{assert_golden, check, Case, Tolerance, TolerancePatch, Verdict};
use rastertoy_downstream_example::shader_dir;

fn toon(name: &str) -> Case {
    Case::new(name, shader_dir().join("toon.wgsl")).args(["--size", "96x72"])
}

#[test]
fn toon_sphere_from_the_front() {
    assert_golden(&toon("toon-sphere").args(["--mesh", "builtin:sphere"]));
}

#[test]
fn toon_cube_in_five_bands_from_above() {
    // a real GPU may round differently from lavapipe, where the goldens were blessed:
    // a few edge pixels may differ there by a step or two
    let case = toon("toon-cube-bands")
        .args(["--mesh", "builtin:cube", "--set", "bands=5", "--eye", "2,3,2.5"])
        .tolerance(Tolerance::EXACT)
        .on_adapter(
            "nvidia",
            TolerancePatch {
                channel: Some(2),
                max_pixels: Some(40),
                ..Default::default()
            },
        );
    assert_golden(&case);
}

#[test]
fn a_changed_parameter_is_caught() {
    // the same case with 4 bands instead of 3 must not match the 3-band golden
    if std::env::var_os("RASTERTOY_BLESS").is_some() {
        return; // blessing would accept it
    }
    let changed = toon("toon-sphere-4-bands")
        .args(["--mesh", "builtin:sphere", "--set", "bands=4"])
        .golden(shader_dir().join("golden/toon-sphere.png"));
    let result = check(&changed).expect("an adapter");
    assert!(
        matches!(result.verdict, Verdict::Failed(_)),
        "{:?}: {}",
        result.verdict,
        result.message
    );
    assert!(result.message.contains("differ by more than 0"), "{}", result.message);
}
