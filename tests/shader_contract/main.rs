//! One test per field of the shader contract (docs/shader-api.md): render a pixel and
//! check the value that arrives against an independent CPU computation (a ray cast).
//! fields.rs: the `Fragment` fields; uniforms.rs: globals, params, materials and
//! vertex(); textures.rs: the texture slots and filters; inspector.rs: the pixel inspector.

#[path = "../common/mod.rs"]
mod common;
mod fields;
mod inspector;
mod textures;
mod uniforms;

use common::*;
use glam::{Vec2, Vec3, Vec4};
use rastertoy::scene::texture::TextureData;
use rastertoy::{Camera, DrawOptions, Frame, Mesh, Renderer, UserShader};

const SIZE: u32 = 32;

/// A slanted triangle with distinct attributes at each vertex.
fn scene() -> (Mesh, Camera) {
    let positions = vec![
        Vec3::new(-2.0, -2.0, -1.5),
        Vec3::new(2.5, -2.0, 0.8),
        Vec3::new(0.0, 2.5, -0.3),
    ];
    let mesh = Mesh {
        normals: vec![
            Vec3::new(1.0, 0.0, 0.2).normalize(),
            Vec3::new(0.0, 1.0, 0.3).normalize(),
            Vec3::Z,
        ],
        uvs: vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(0.3, 1.0)],
        colors: vec![
            Vec4::new(1.0, 0.0, 0.0, 1.0),
            Vec4::new(0.0, 1.0, 0.0, 0.5),
            Vec4::new(0.0, 0.0, 1.0, 0.25),
        ],
        indices: vec![[0, 1, 2]],
        positions,
        normals_from_file: true,
        has_uv: true,
        ..Default::default()
    };
    let cam = Camera {
        eye: Vec3::new(0.3, 0.2, 3.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 60.0,
        near: 0.5,
        far: 10.0,
    };
    (mesh, cam)
}

struct Truth {
    bary: Vec3,
    hit: Vec3,
    ndc_z: f32,
    view_depth: f32,
}

/// Ray cast through pixel centre (x, y): barycentrics of the hit on the triangle plane.
fn truth(mesh: &Mesh, cam: &Camera, x: u32, y: u32) -> Truth {
    let vp = cam.proj(1.0) * cam.view();
    let inv = vp.inverse();
    let ndc = Vec2::new(
        (x as f32 + 0.5) / SIZE as f32 * 2.0 - 1.0,
        1.0 - (y as f32 + 0.5) / SIZE as f32 * 2.0,
    );
    let p0 = inv.project_point3(ndc.extend(0.0));
    let dir = (inv.project_point3(ndc.extend(1.0)) - p0).normalize();
    let [a, b, c] = [0, 1, 2].map(|i| mesh.positions[i]);
    let n = (b - a).cross(c - a);
    let t = (a - p0).dot(n) / dir.dot(n);
    let hit = p0 + dir * t;
    let area = n.length();
    let bary = Vec3::new(
        (c - b).cross(hit - b).dot(n) / area / area,
        (a - c).cross(hit - c).dot(n) / area / area,
        0.0,
    );
    let bary = Vec3::new(bary.x, bary.y, 1.0 - bary.x - bary.y);
    let clip = vp * hit.extend(1.0);
    Truth {
        bary,
        hit,
        ndc_z: clip.z / clip.w,
        view_depth: clip.w,
    }
}

fn lerp3(b: Vec3, v: [Vec3; 3]) -> Vec3 {
    v[0] * b.x + v[1] * b.y + v[2] * b.z
}

struct Probe {
    renderer: Renderer,
    frame: Frame,
}

fn probe(src: &str) -> Option<Probe> {
    let gpu = gpu()?;
    let (mesh, cam) = scene();
    let user = UserShader::new("probe.wgsl", src);
    let renderer = session(&gpu, gpu.has_atomics64, &mesh, &user, (SIZE, SIZE), false).renderer;
    let frame = rastertoy::frame_for(&mesh, cam, 0.0);
    Some(Probe { renderer, frame })
}

impl Probe {
    fn run(&mut self) -> image::RgbaImage {
        self.renderer.render(&self.frame, &DrawOptions::default()).unwrap();
        self.renderer.read_rgba().unwrap()
    }
}

/// Renders `expr` (a vec4 WGSL expression in `in`) and checks the pixels against `expect`.
fn check_field(name: &str, expr: &str, expect: impl Fn(&Truth, u32, u32) -> Vec4, tolerance: f32) {
    let src = format!("fn fragment(in: Fragment) -> vec4<f32> {{ return {expr}; }}");
    let Some(mut p) = probe(&src) else { return };
    let img = p.run();
    let (mesh, cam) = scene();
    let mut checked = 0;
    for (x, y) in [(16, 16), (12, 20), (20, 10), (9, 14), (22, 21)] {
        let t = truth(&mesh, &cam, x, y);
        if t.bary.min_element() < 0.02 {
            continue;
        }
        let want = expect(&t, x, y).clamp(Vec4::ZERO, Vec4::ONE);
        let px = img.get_pixel(x, y);
        let got = Vec4::new(px[0] as f32, px[1] as f32, px[2] as f32, px[3] as f32) / 255.0;
        let err = (got - want).abs().max_element();
        assert!(
            err <= tolerance,
            "{name} at ({x},{y}): got {got:?}, want {want:?} (error {err})"
        );
        checked += 1;
    }
    assert!(checked >= 3, "{name}: too few pixels inside the triangle");
}

const T: f32 = 1.0 / 255.0 + 1e-3;
