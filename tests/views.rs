//! The debug views (`--view`), each against an independent computation.

mod common;

use common::*;
use glam::{Vec2, Vec3};
use rastertoy::{Camera, DrawOptions, View};

const SIZE: u32 = 32;

/// Where the ray through pixel centre (x, y) meets the plane z = 0.
fn hit(cam: &Camera, x: u32, y: u32) -> Vec3 {
    let inv = (cam.proj(1.0) * cam.view()).inverse();
    let ndc = Vec2::new(
        (x as f32 + 0.5) / SIZE as f32 * 2.0 - 1.0,
        1.0 - (y as f32 + 0.5) / SIZE as f32 * 2.0,
    );
    let p0 = inv.project_point3(ndc.extend(0.0));
    let dir = inv.project_point3(ndc.extend(1.0)) - p0;
    p0 - dir * (p0.z / dir.z)
}

/// `--view light`: the scene's lights on a white diffuse surface, without the material's
/// colour: ka·Ia + Σ (I/r²)(max(0, n·l) + ks·max(0, n·h)^p).
#[test]
fn light_view_shows_the_light_without_the_albedo() {
    let Some(gpu) = gpu() else { return };
    let mesh = screen_triangle();
    let cam = Camera {
        eye: Vec3::new(0.3, 0.4, 3.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 50.0,
        near: 0.5,
        far: 10.0,
    };
    let opts = DrawOptions {
        view: View::Light,
        ..Default::default()
    };
    let out = render(
        &gpu,
        gpu.has_atomics64,
        &mesh,
        cam,
        (SIZE, SIZE),
        opts,
        &default_shader(),
    );
    let lighting = rastertoy::frame_for(&mesh, cam, 0.0).lighting;
    let m = lighting.material;
    for (x, y) in [(8, 8), (16, 16), (24, 20), (5, 27)] {
        let p = hit(&cam, x, y);
        let (n, v) = (Vec3::Z, (cam.eye - p).normalize());
        let mut light = Vec3::from_slice(&m.ka[..3]) * lighting.ambient;
        for l in &lighting.lights {
            let to = Vec3::from_slice(&l.position[..3]) - p;
            let e = Vec3::from_slice(&l.intensity[..3]) / to.length_squared();
            let (dir, h) = (to.normalize(), (to.normalize() + v).normalize());
            light += e * n.dot(dir).max(0.0) + Vec3::from_slice(&m.ks[..3]) * e * n.dot(h).max(0.0).powf(m.shininess);
        }
        let want = light.clamp(Vec3::ZERO, Vec3::ONE) * 255.0;
        let px = out.image.get_pixel(x, y);
        let got = Vec3::new(px[0] as f32, px[1] as f32, px[2] as f32);
        assert!(
            (got - want).abs().max_element() <= 2.0,
            "light view at ({x}, {y}): got {got}, want {want}"
        );
        // the material's warm diffuse colour is not in it
        assert!(
            (got.x - got.y).abs() < 40.0,
            "light view at ({x}, {y}) is tinted: {got}"
        );
    }
    let shaded = render(
        &gpu,
        gpu.has_atomics64,
        &mesh,
        cam,
        (SIZE, SIZE),
        DrawOptions::default(),
        &default_shader(),
    );
    assert_ne!(shaded.image, out.image, "the light view is the shaded view");
}

/// Columns of NaN, +inf and −inf in red, then a finite 0.5.
const NON_FINITE: &str = "fn fragment(in: Fragment) -> vec4<f32> {
    let zero = in.uv.x - in.uv.x;
    var r = 0.5;
    if in.pixel.x < 8.0 { r = sqrt(zero - 1.0); }
    else if in.pixel.x < 16.0 { r = 1.0 / zero; }
    else if in.pixel.x < 24.0 { r = -1.0 / zero; }
    return vec4<f32>(r, 0.25, 0.25, 1.0);
}";

fn flat_camera() -> Camera {
    Camera {
        eye: Vec3::new(0.0, 0.0, 3.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 50.0,
        near: 0.5,
        far: 10.0,
    }
}

/// What a shader's NaN and infinities become is a convention (docs/conventions.md,
/// Colour): NaN writes 0, +inf 1, −inf 0, the same on the compute and the hardware path,
/// whatever the driver's conversion would have done.
#[test]
fn nan_and_infinity_are_written_the_same_on_both_paths() {
    let Some(gpu) = gpu() else { return };
    let mesh = screen_triangle();
    let user = shader(NON_FINITE);
    let mut s = session(&gpu, gpu.has_atomics64, &mesh, &user, (SIZE, SIZE), true);
    let frame = rastertoy::frame_for(&mesh, flat_camera(), 0.0);
    let mut images = Vec::new();
    for raster in [rastertoy::Raster::Compute, rastertoy::Raster::Hardware] {
        let opts = DrawOptions {
            raster,
            ..Default::default()
        };
        s.renderer.render(&frame, &opts).unwrap();
        images.push(s.renderer.read_rgba().unwrap());
    }
    assert!(gpu.take_uncaptured().is_empty());
    for (img, path) in images.iter().zip(["compute", "hardware"]) {
        let y = SIZE / 2;
        let red = |x: u32| img.get_pixel(x, y)[0];
        assert_eq!(red(4), 0, "{path}: NaN is written as 0");
        assert_eq!(red(12), 255, "{path}: +inf is written as 1");
        assert_eq!(red(20), 0, "{path}: -inf is written as 0");
        assert!((red(28) as i32 - 128).abs() <= 1, "{path}: 0.5 is {}", red(28));
    }
    assert_eq!(images[0], images[1], "the two paths wrote different bytes");
}

/// 1/255 as f32, which the rounding test's shader and its expectation both multiply by.
const INV_255: f32 = 1.0 / 255.0;

/// Value j of the rounding test, as its shader computes it (one exact add, one correctly
/// rounded multiply): about k/255 for even j and (k + 0.5)/255 for odd j, k = j/2 (for
/// many k, c·255 rounds to exactly k + 0.5 in f32: a tie).
fn level_value(j: u32) -> f32 {
    let k = (j / 2) as f32;
    (if j % 2 == 1 { k + 0.5 } else { k }) * INV_255
}

/// Three values a pixel (of 512) of a 64×32 target, in fragment() and background().
fn ramp_shader() -> String {
    format!(
        "fn level_value(j: u32) -> f32 {{
    let k = f32(j / 2u);
    return select(k, k + 0.5, j % 2u == 1u) * {INV_255:?};
}}
fn ramp(pixel: vec2<f32>) -> vec4<f32> {{
    let i = u32(pixel.y) * 64u + u32(pixel.x);
    return vec4<f32>(level_value(i % 512u), level_value((i + 128u) % 512u), level_value((i * 7u) % 512u), 1.0);
}}
fn fragment(in: Fragment) -> vec4<f32> {{ return ramp(in.pixel); }}
fn background(pixel: vec2<f32>) -> vec4<f32> {{ return ramp(pixel); }}"
    )
}

/// Every colour is rounded to the nearest of the 256 levels, a tie to the even one
/// (docs/conventions.md, Colour): the same bytes from the resolve (covered pixels), from
/// its background pass (a mesh out of view), and on the hardware path.
#[test]
fn colours_round_to_the_nearest_level() {
    let Some(gpu) = gpu() else { return };
    let user = shader(&ramp_shader());
    let size = (64u32, 32u32);
    let level = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round_ties_even() as u8;
    let expect = |x: u32, y: u32| {
        let i = y * 64 + x;
        [
            level(level_value(i % 512)),
            level(level_value((i + 128) % 512)),
            level(level_value((i * 7) % 512)),
            255,
        ]
    };
    let ties = (0..512).filter(|&j| (level_value(j) * 255.0).fract() == 0.5).count();
    assert!(ties >= 32, "the values hold ties ({ties})");
    let behind = Camera {
        eye: Vec3::new(0.0, 0.0, 3.0),
        target: Vec3::new(0.0, 0.0, 6.0),
        ..flat_camera()
    };
    for (what, camera) in [("covered", flat_camera()), ("background", behind)] {
        let mesh = screen_triangle();
        let mut s = session(&gpu, gpu.has_atomics64, &mesh, &user, size, true);
        let frame = rastertoy::frame_for(&mesh, camera, 0.0);
        for raster in [rastertoy::Raster::Compute, rastertoy::Raster::Hardware] {
            let opts = DrawOptions {
                raster,
                ..Default::default()
            };
            s.renderer.render(&frame, &opts).unwrap();
            let img = s.renderer.read_rgba().unwrap();
            let wrong: Vec<_> = img
                .enumerate_pixels()
                .filter(|(x, y, p)| p.0 != expect(*x, *y))
                .collect();
            assert!(
                wrong.is_empty(),
                "{what}, {raster:?}: {} pixels differ, the first {:?} (expected {:?})",
                wrong.len(),
                wrong[0],
                expect(wrong[0].0, wrong[0].1)
            );
        }
    }
    assert!(gpu.take_uncaptured().is_empty());
}

/// `--view nan` marks NaN magenta and infinities cyan, and dims the finite rest.
#[test]
fn the_nan_view_marks_where_the_shader_is_not_finite() {
    let Some(gpu) = gpu() else { return };
    let mesh = screen_triangle();
    let opts = DrawOptions {
        view: View::Nan,
        ..Default::default()
    };
    let out = render(
        &gpu,
        gpu.has_atomics64,
        &mesh,
        flat_camera(),
        (SIZE, SIZE),
        opts,
        &shader(NON_FINITE),
    );
    let y = SIZE / 2;
    let px = |x: u32| out.image.get_pixel(x, y).0;
    assert_eq!(px(4), [255, 0, 255, 255], "NaN is magenta");
    assert_eq!(px(12), [0, 255, 255, 255], "+inf is cyan");
    assert_eq!(px(20), [0, 255, 255, 255], "-inf is cyan");
    let rest = px(28);
    assert!(
        rest[0] == rest[1] && rest[1] == rest[2] && rest[0] < 200,
        "finite is dim grey: {rest:?}"
    );
}
