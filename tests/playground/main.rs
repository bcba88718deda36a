//! Golden images of every playground shader, rendered with its own default arguments
//! (its `// rastertoy:` line) through the command line, as a user opens it.
//! `RASTERTOY_UPDATE_GOLDEN=1 cargo test --release --test playground` rewrites them.

#[path = "../common/mod.rs"]
mod common;
mod lessons;
mod try_lines;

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
/// The panels' names are left out (`--no-labels`): the goldens hold what the shader drew.
fn render(test: &str, shader: &str, extra: &[&str]) -> image::RgbaImage {
    let mut args = vec!["--no-labels"];
    args.extend_from_slice(extra);
    render_labelled(test, shader, &args)
}

/// [`render`], with the panels' names as `render` writes them by default.
fn render_labelled(test: &str, shader: &str, extra: &[&str]) -> image::RgbaImage {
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
playground_golden!(z_fighting, "zfighting");
playground_golden!(depth, "depth");
playground_golden!(blinn_phong, "blinn_phong");
playground_golden!(specular_exponent, "specular");
playground_golden!(blinn_vs_phong, "blinn_vs_phong");
playground_golden!(no_shadows, "no_shadows");
playground_golden!(view_independence, "view_independence");
playground_golden!(coverage, "coverage");
playground_golden!(pipeline, "pipeline");
playground_golden!(shading_frequency, "shading_frequency");
playground_golden!(vertex_normals, "normals");
playground_golden!(barycentric, "barycentric");
playground_golden!(perspective_correction, "perspective");
playground_golden!(magnification, "magnification");
playground_golden!(minification, "minification");
playground_golden!(texture_mapping, "texture");
// the screen passes: the state after nine frames (frames 0-7 run first)
playground_golden!(life, "life", "--frames", "8-8");
playground_golden!(outline, "outline");
playground_golden!(accumulate, "accumulate", "--frames", "8-8");
playground_golden!(trail, "trail", "--frames", "8-8");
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

/// The notes' diffuse shader, a GLSL fragment file (tests/glsl.rs holds it against its
/// WGSL twin).
#[test]
fn diffuse_glsl() {
    if common::gpu().is_none() {
        return;
    }
    golden("diffuse_glsl", &render("diffuse_glsl", "playground/diffuse.frag", &[]));
}

/// A Shadertoy post-effect over the mesh: mainImage as the image pass.
#[test]
fn postfx_shadertoy() {
    if common::gpu().is_none() {
        return;
    }
    golden(
        "postfx_shadertoy",
        &render("postfx_shadertoy", "playground/postfx.frag", &[]),
    );
}

/// A Shadertoy shader of two passes (a folder): Buffer A's glow after 30 frames of
/// feedback, over the mesh.
#[test]
fn bloom_shadertoy_folder() {
    if common::gpu().is_none() {
        return;
    }
    golden(
        "bloom_shadertoy_folder",
        &render("bloom_shadertoy_folder", "playground/bloom", &["--frames", "29-29"]),
    );
}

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

/// `// @panels`: each panel draws the whole mesh, centred in its own view, and
/// `globals.panel` says which panel it is.
#[test]
fn every_panel_shows_the_whole_mesh() {
    if common::gpu().is_none() {
        return;
    }
    let shader = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("three-panels.wgsl");
    std::fs::write(
        &shader,
        "// @panels a | b | c\n\
         fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0, f32(globals.panel) * 0.5, 0.0, 1.0); }\n\
         fn background(pixel: vec2<f32>) -> vec4<f32> { return vec4<f32>(0.0, 0.0, 0.0, 1.0); }\n",
    )
    .unwrap();
    let img = render(
        "three-panels",
        shader.to_str().unwrap(),
        &["--size", "600x200", "--mesh", "builtin:sphere:24"],
    );
    let pane = 200;
    let mut boxes = Vec::new();
    for k in 0..3u32 {
        let (mut lo, mut hi) = ((u32::MAX, u32::MAX), (0, 0));
        for y in 0..200 {
            for x in k * pane..(k + 1) * pane {
                let p = img.get_pixel(x, y).0;
                if p[0] == 255 {
                    assert!(
                        (p[1] as i32 - (k as i32 * 255 / 2)).abs() <= 1,
                        "panel {k} reads globals.panel {}",
                        p[1]
                    );
                    lo = (lo.0.min(x - k * pane), lo.1.min(y));
                    hi = (hi.0.max(x - k * pane), hi.1.max(y));
                }
            }
        }
        assert!(
            lo.0 > 0 && lo.1 > 0 && hi.0 < pane - 1 && hi.1 < 199,
            "panel {k} cuts the sphere: {lo:?}..{hi:?}"
        );
        let centre = ((lo.0 + hi.0) as f32 / 2.0, (lo.1 + hi.1) as f32 / 2.0);
        assert!(
            (centre.0 - 100.0).abs() < 3.0 && (centre.1 - 100.0).abs() < 3.0,
            "panel {k} is not centred: {centre:?}"
        );
        boxes.push((lo, hi));
    }
    assert!(boxes.windows(2).all(|b| b[0] == b[1]), "the panels differ: {boxes:?}");
}

/// Every slider of every lesson does something: each `// @param` with a range, moved from
/// one end of it to the other, changes the picture, and each value of a switch (a whole
/// number range of at most five values) gives a picture of its own. A lesson with screen
/// passes is looked at after nine frames, as its golden is.
#[test]
fn every_slider_changes_the_picture() {
    if common::gpu().is_none() {
        return;
    }
    use rastertoy::shader::params::{parse_annotations, ParamType};
    let mut files: Vec<PathBuf> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("playground"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl" || e == "frag"))
        .collect();
    files.sort();
    let mut still = Vec::new();
    let mut checked = 0;
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let (mut params, mut errors) = (Vec::new(), Vec::new());
        parse_annotations(&f.to_string_lossy(), &text, &mut params, &mut errors);
        assert!(errors.is_empty(), "{}: {errors:?}", f.display());
        let stateful = text.contains("fn buffer_") || text.contains("--channel");
        let shader = format!("playground/{}", f.file_name().unwrap().to_string_lossy());
        for p in params {
            let Some((lo, hi)) = p.range else { continue };
            let whole = matches!(p.ty, ParamType::U32 | ParamType::I32);
            let values: Vec<String> = if whole && hi - lo <= 4.0 {
                (lo as i64..=hi as i64).map(|v| v.to_string()).collect()
            } else if whole {
                vec![(lo as i64).to_string(), (hi as i64).to_string()]
            } else {
                vec![lo.to_string(), hi.to_string()]
            };
            let pictures: Vec<(String, Vec<u8>)> = values
                .iter()
                .map(|v| {
                    let set = format!("{}={v}", p.name);
                    let test = format!("slider-{}-{}-{v}", f.file_stem().unwrap().to_string_lossy(), p.name);
                    let mut extra = vec!["--set", set.as_str()];
                    if stateful {
                        extra.extend(["--frames", "8-8"]);
                    }
                    (v.clone(), render(&test, &shader, &extra).into_raw())
                })
                .collect();
            for (i, (a, pa)) in pictures.iter().enumerate() {
                for (b, pb) in &pictures[i + 1..] {
                    if pa == pb {
                        still.push(format!("{shader}: {} = {a} and = {b} give the same picture", p.name));
                    }
                }
            }
            checked += 1;
        }
    }
    assert!(checked >= 30, "only {checked} sliders found");
    assert!(still.is_empty(), "sliders that change nothing:\n{}", still.join("\n"));
}

/// `render` names the panels at their feet and draws a line between them (as the
/// window's overlay does); `--no-labels` writes the panels alone.
#[test]
fn rendered_panels_carry_their_names() {
    if common::gpu().is_none() {
        return;
    }
    let size = ["--size", "480x150"];
    let labelled = render_labelled("labels-on", "playground/blinn_phong.wgsl", &size);
    let bare = render("labels-off", "playground/blinn_phong.wgsl", &size);
    let differs = |x: u32, y: u32| labelled.get_pixel(x, y) != bare.get_pixel(x, y);
    // four panels of 120: the lines at their first columns, from top to bottom
    for x in [120, 240, 360] {
        assert!((0..150).all(|y| differs(x, y) && labelled.get_pixel(x, y).0 == [160, 160, 160, 255]));
    }
    // each panel's name: white letters at its foot, nothing else changed above it
    for k in 0..4u32 {
        let inside = |x: u32| x % 120 != 0 && x / 120 == k;
        let white = (130..150).any(|y| (0..480).any(|x| inside(x) && labelled.get_pixel(x, y).0 == [255; 4]));
        assert!(white, "panel {k} has no name at its foot");
        assert!(
            (0..125).all(|y| (0..480).all(|x| !inside(x) || !differs(x, y))),
            "panel {k}"
        );
    }
}
