//! Golden images of every playground shader, rendered with its own default arguments
//! (its `// rastertoy:` line) through the command line, as a user opens it.
//! `RASTERTOY_UPDATE_GOLDEN=1 cargo test --release --test playground` rewrites them.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

const SIZE: &str = "96x72";

fn golden(name: &str, img: &image::RgbaImage) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden/playground")
        .join(format!("{name}.png"));
    if std::env::var("RASTERTOY_UPDATE_GOLDEN").is_ok_and(|v| v == "1") {
        img.save(&path).unwrap();
        return;
    }
    let want = image::open(&path)
        .unwrap_or_else(|_| panic!("no golden {}; run with RASTERTOY_UPDATE_GOLDEN=1", path.display()))
        .to_rgba8();
    assert_eq!(img.dimensions(), want.dimensions(), "{name}: size");
    // Exact on the same driver; a little slack for other Mesa builds' float rounding.
    let mut off = 0usize;
    let mut worst = 0u8;
    for (a, b) in img.pixels().zip(want.pixels()) {
        let d =
            a.0.iter()
                .zip(b.0.iter())
                .map(|(x, y)| x.abs_diff(*y))
                .max()
                .unwrap_or(0);
        if d > 0 {
            off += 1;
            worst = worst.max(d);
        }
    }
    let limit = img.pixels().len() / 100;
    if off > limit || worst > 24 {
        let p = common::save_failure(&format!("playground-{name}"), img);
        panic!("{name}: {off} pixels differ (worst by {worst}); actual image at {p}");
    }
}

/// Renders `shader` into a file named after the test: tests run in parallel, and
/// several render the same shader with other arguments.
fn render(test: &str, shader: &str, extra: &[&str]) -> image::RgbaImage {
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("playground-{test}.png"));
    let mut args = vec!["render", shader, "--size", SIZE, "-o", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = Command::new(env!("CARGO_BIN_EXE_rastertoy"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(&args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{shader}: {}", String::from_utf8_lossy(&o.stderr));
    image::open(&out).unwrap().to_rgba8()
}

macro_rules! playground_golden {
    ($name:ident, $file:literal $(, $extra:expr)*) => {
        #[test]
        fn $name() {
            if common::gpu().is_none() {
                return;
            }
            let extra: Vec<&str> = vec![$($extra),*];
            golden(stringify!($name), &render(stringify!($name), concat!("playground/", $file, ".wgsl"), &extra));
        }
    };
}

playground_golden!(default_shader, "default");
playground_golden!(zbuffer_vs_painter, "zbuffer");
playground_golden!(
    z_fighting,
    "zbuffer",
    "--depth-bits",
    "6",
    "--visibility",
    "zbuffer",
    "--mesh",
    "builtin:interpenetrating"
);
playground_golden!(depth, "depth");
playground_golden!(blinn_phong, "blinn_phong");
playground_golden!(
    blinn_phong_specular_strip,
    "blinn_phong",
    "--set",
    "strip=1",
    "--set",
    "term=3"
);
playground_golden!(blinn_vs_phong, "blinn_phong", "--set", "model=2");
playground_golden!(shading_frequency, "shading_frequency");
playground_golden!(vertex_normals, "normals");
playground_golden!(barycentric, "barycentric");
playground_golden!(perspective_correction, "perspective");
playground_golden!(magnification, "magnification");
playground_golden!(minification, "minification");
playground_golden!(texture_mapping, "texture");
playground_golden!(
    uv_view,
    "texture",
    "--mesh",
    "builtin:sphere:24",
    "--tex0",
    "assets/uv-grid.png",
    "--set",
    "show=1"
);

/// spot with its own texture, from the mesh corpus.
#[test]
fn texture_mapping_spot() {
    if common::gpu().is_none() {
        return;
    }
    let Some(files) = common::corpus() else { return };
    let spot = files
        .iter()
        .find(|f| f.ends_with("spot/spot_triangulated.obj"))
        .expect("spot in the corpus");
    let tex = spot.with_file_name("spot_texture.png");
    golden(
        "texture_mapping_spot",
        &render(
            "texture_mapping_spot",
            "playground/texture.wgsl",
            &[
                "--mesh",
                spot.to_str().unwrap(),
                "--tex0",
                tex.to_str().unwrap(),
                "--eye",
                "2.4,0.9,-1.8",
                "--target",
                "0,0.15,0.1",
            ],
        ),
    );
}
