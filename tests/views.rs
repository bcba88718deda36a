//! The debug views (`--view`), each against an independent computation.

mod common;

use common::*;
use glam::{Vec2, Vec3, Vec4};
use rastertoy::{Camera, DrawOptions, Mesh, View};

const SIZE: u32 = 32;

/// A plane through the origin facing +z, larger than the view.
fn wall() -> Mesh {
    Mesh {
        positions: vec![
            Vec3::new(-50.0, -50.0, 0.0),
            Vec3::new(50.0, -50.0, 0.0),
            Vec3::new(0.0, 50.0, 0.0),
        ],
        normals: vec![Vec3::Z; 3],
        uvs: vec![Vec2::ZERO; 3],
        colors: vec![Vec4::ONE; 3],
        indices: vec![[0, 1, 2]],
        normals_from_file: true,
        has_uv: false,
        ..Default::default()
    }
}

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
    let mesh = wall();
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
    let mesh = wall();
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

/// `--view nan` marks NaN magenta and infinities cyan, and dims the finite rest.
#[test]
fn the_nan_view_marks_where_the_shader_is_not_finite() {
    let Some(gpu) = gpu() else { return };
    let mesh = wall();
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
