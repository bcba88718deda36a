//! One test per field of the shader contract (docs/shader-api.md): render a pixel and
//! check the value that arrives against an independent CPU computation (a ray cast).

mod common;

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
    let user = UserShader {
        name: "probe.wgsl".into(),
        text: src.into(),
    };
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

/// A triangle covering the whole view, so that every probe pixel is shaded.
fn big_triangle() -> Mesh {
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

#[test]
fn field_pixel() {
    check_field(
        "pixel",
        "vec4<f32>(in.pixel / 32.0, 0.0, 1.0)",
        |_, x, y| Vec4::new((x as f32 + 0.5) / 32.0, (y as f32 + 0.5) / 32.0, 0.0, 1.0),
        T,
    );
}

#[test]
fn field_depth_and_linear_depth() {
    // NDC depth is close to 1 for most of the range: spread it out around the scene's values
    check_field(
        "depth",
        "vec4<f32>((in.depth - 0.8) * 5.0, in.linear_depth / 5.0, 0.0, 1.0)",
        |t, _, _| Vec4::new((t.ndc_z - 0.8) * 5.0, t.view_depth / 5.0, 0.0, 1.0),
        T * 2.0,
    );
}

#[test]
fn field_world_position() {
    check_field(
        "world_position",
        "vec4<f32>(in.world_position * 0.2 + 0.5, 1.0)",
        |t, _, _| (t.hit * 0.2 + Vec3::splat(0.5)).extend(1.0),
        T,
    );
}

#[test]
fn field_normal_and_face_normal() {
    let (mesh, _) = scene();
    let ns = [mesh.normals[0], mesh.normals[1], mesh.normals[2]];
    check_field(
        "normal",
        "vec4<f32>(in.normal * 0.5 + 0.5, 1.0)",
        move |t, _, _| (lerp3(t.bary, ns).normalize() * 0.5 + Vec3::splat(0.5)).extend(1.0),
        T,
    );
    let p = &mesh.positions;
    let face = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
    check_field(
        "face_normal",
        "vec4<f32>(in.face_normal * 0.5 + 0.5, 1.0)",
        move |_, _, _| (face * 0.5 + Vec3::splat(0.5)).extend(1.0),
        T,
    );
}

#[test]
fn field_uv_and_color() {
    let (mesh, _) = scene();
    let uvs = mesh.uvs.clone();
    check_field(
        "uv",
        "vec4<f32>(in.uv, 0.0, 1.0)",
        move |t, _, _| {
            (uvs[0] * t.bary.x + uvs[1] * t.bary.y + uvs[2] * t.bary.z)
                .extend(0.0)
                .extend(1.0)
        },
        T,
    );
    let cs = mesh.colors.clone();
    check_field(
        "color",
        "in.color",
        move |t, _, _| cs[0] * t.bary.x + cs[1] * t.bary.y + cs[2] * t.bary.z,
        T,
    );
}

#[test]
fn field_barycentrics() {
    check_field(
        "barycentric",
        "vec4<f32>(in.barycentric, 1.0)",
        |t, _, _| t.bary.extend(1.0),
        T,
    );
    // screen-space barycentrics: b_i·w_i / Σ b_j·w_j
    let (mesh, cam) = scene();
    let vp = cam.proj(1.0) * cam.view();
    let w: Vec<f32> = mesh.positions.iter().map(|p| (vp * p.extend(1.0)).w).collect();
    check_field(
        "barycentric_screen",
        "vec4<f32>(in.barycentric_screen, 1.0)",
        move |t, _, _| {
            let s = Vec3::new(t.bary.x * w[0], t.bary.y * w[1], t.bary.z * w[2]);
            (s / (s.x + s.y + s.z)).extend(1.0)
        },
        T,
    );
}

#[test]
fn field_uv_derivatives() {
    // analytic d uv/dx against the difference of the ray-cast uv one pixel apart
    let (mesh, cam) = scene();
    let uvs = mesh.uvs.clone();
    let uv_at = move |x: f32, y: f32| {
        let (xi, yi) = (x.floor() as u32, y.floor() as u32);
        let t = truth(&mesh, &cam, xi, yi);
        uvs[0] * t.bary.x + uvs[1] * t.bary.y + uvs[2] * t.bary.z
    };
    check_field(
        "duv",
        "vec4<f32>(in.duv_dx * 8.0 + 0.5, in.duv_dy * 8.0 + 0.5)",
        move |_, x, y| {
            let (xf, yf) = (x as f32, y as f32);
            let dx = (uv_at(xf + 1.0, yf) - uv_at(xf - 1.0, yf)) * 0.5;
            let dy = (uv_at(xf, yf + 1.0) - uv_at(xf, yf - 1.0)) * 0.5;
            Vec4::new(dx.x * 8.0 + 0.5, dx.y * 8.0 + 0.5, dy.x * 8.0 + 0.5, dy.y * 8.0 + 0.5)
        },
        2.0 * T,
    );
}

#[test]
fn field_triangle_id_and_front_facing() {
    check_field(
        "triangle_id",
        "vec4<f32>(f32(in.triangle_id + 7u) / 255.0, select(0.0, 1.0, in.front_facing), 0.0, 1.0)",
        |_, _, _| Vec4::new(7.0 / 255.0, 1.0, 0.0, 1.0),
        1e-3,
    );
    // the same triangle wound the other way is a back face
    let Some(gpu) = gpu() else { return };
    let (mut mesh, cam) = scene();
    mesh.indices = vec![[0, 2, 1]];
    let module = shader("fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(select(0.0, 1.0, in.front_facing), 0.0, 0.0, 1.0); }");
    let out = render(
        &gpu,
        gpu.has_atomics64,
        &mesh,
        cam,
        (SIZE, SIZE),
        DrawOptions::default(),
        &module,
    );
    assert_eq!(
        out.image.get_pixel(16, 16)[0],
        0,
        "a clockwise triangle is not front-facing"
    );
}

/// Uniforms: each value set on the host arrives in the shader.
#[test]
fn uniforms_arrive() {
    let src = "fn fragment(in: Fragment) -> vec4<f32> {
        let p = in.pixel;
        if p.x < 1.0 { return vec4<f32>(globals.time / 10.0, globals.delta, f32(globals.frame) / 255.0, 1.0); }
        if p.x < 2.0 { return vec4<f32>(globals.resolution / 64.0, globals.near, globals.far / 20.0); }
        if p.x < 3.0 { return globals.mouse / 100.0; }
        if p.x < 4.0 { return vec4<f32>(globals.date.x / 4000.0, globals.date.y / 12.0, globals.date.z / 31.0, globals.date.w / 86400.0); }
        if p.x < 5.0 { return vec4<f32>(globals.eye.xyz / 4.0, 1.0); }
        if p.x < 6.0 { return vec4<f32>(globals.lights[1].position.xyz / 10.0 + 0.5, f32(globals.light_count) / 4.0); }
        if p.x < 7.0 { return vec4<f32>(globals.lights[0].intensity.rgb / 100.0, 1.0); }
        if p.x < 8.0 { return vec4<f32>(globals.material.ka.r, globals.material.kd.g, globals.material.ks.b, globals.material.shininess / 100.0); }
        if p.x < 9.0 { return vec4<f32>(globals.ambient.rgb, 1.0); }
        if p.x < 10.0 { return globals.texture_size[1] / 16.0; }
        if p.x < 11.0 { let c = globals.view_proj * vec4<f32>(1.0, 0.0, 0.0, 1.0); let d = globals.proj * globals.view * vec4<f32>(1.0, 0.0, 0.0, 1.0); return vec4<f32>(abs(c - d).x * 100.0, abs(c - d).w * 100.0, 0.0, 1.0); }
        return vec4<f32>(0.0);
    }";
    // a triangle covering the whole view, so every probe pixel is shaded
    let Some(gpu) = gpu() else { return };
    let mesh = big_triangle();
    let mut r = session(&gpu, gpu.has_atomics64, &mesh, &shader(src), (32, 16), false).renderer;
    r.set_texture(
        1,
        &TextureData {
            name: "t".into(),
            width: 8,
            height: 4,
            rgba: vec![255; 8 * 4 * 4],
        },
    )
    .unwrap();
    let cam = Camera {
        eye: Vec3::new(0.4, 0.8, 2.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 50.0,
        near: 0.25,
        far: 12.0,
    };
    let mut frame = rastertoy::frame_for(&mesh, cam, 3.0);
    frame.delta = 0.5;
    frame.frame = 42;
    frame.mouse = Vec4::new(10.0, 20.0, 30.0, -40.0);
    frame.date = Vec4::new(2026.0, 12.0, 13.0, 43200.0);
    frame.lighting.ambient = Vec3::new(0.2, 0.4, 0.6);
    frame.lighting.material.ka = [0.25, 0.0, 0.0, 0.0];
    frame.lighting.material.kd = [0.0, 0.5, 0.0, 0.0];
    frame.lighting.material.ks = [0.0, 0.0, 0.75, 0.0];
    frame.lighting.material.shininess = 64.0;
    let l1 = frame.lighting.lights[1].position;
    let l0 = frame.lighting.lights[0].intensity;
    r.render(&frame, &DrawOptions::default()).unwrap();
    let img = r.read_rgba().unwrap();
    let px = |x: u32| {
        let p = img.get_pixel(x, 8);
        Vec4::new(p[0] as f32, p[1] as f32, p[2] as f32, p[3] as f32) / 255.0
    };
    let close = |name: &str, got: Vec4, want: Vec4| {
        let want = want.clamp(Vec4::ZERO, Vec4::ONE);
        assert!(
            (got - want).abs().max_element() <= T,
            "{name}: got {got:?}, want {want:?}"
        );
    };
    close("time, delta, frame", px(0), Vec4::new(0.3, 0.5, 42.0 / 255.0, 1.0));
    close("resolution, near, far", px(1), Vec4::new(0.5, 0.25, 0.25, 0.6));
    close("mouse", px(2), Vec4::new(0.1, 0.2, 0.3, 0.0));
    close("date", px(3), Vec4::new(2026.0 / 4000.0, 1.0, 13.0 / 31.0, 0.5));
    close("eye", px(4), (cam.eye / 4.0).extend(1.0));
    close(
        "lights[1].position, light_count",
        px(5),
        (Vec3::new(l1[0], l1[1], l1[2]) / 10.0 + Vec3::splat(0.5)).extend(frame.lighting.lights.len() as f32 / 4.0),
    );
    close(
        "lights[0].intensity",
        px(6),
        Vec4::new(l0[0] / 100.0, l0[1] / 100.0, l0[2] / 100.0, 1.0),
    );
    close("material", px(7), Vec4::new(0.25, 0.5, 0.75, 0.64));
    close("ambient", px(8), Vec4::new(0.2, 0.4, 0.6, 1.0));
    close("texture_size", px(9), Vec4::new(0.5, 0.25, 0.125 / 16.0, 0.25 / 16.0));
    close("view_proj = proj·view", px(10), Vec4::new(0.0, 0.0, 0.0, 1.0));
}

/// tex0..tex3 and the hand-written filters, against CPU evaluations of the same formulas.
#[test]
fn textures_and_filters() {
    let Some(gpu) = gpu() else { return };
    // a 4×4 texture with distinct texels: red = 16x + 40, green = 16y + 40
    let mut rgba = Vec::new();
    for y in 0..4u8 {
        for x in 0..4u8 {
            rgba.extend_from_slice(&[16 * x + 40, 16 * y + 40, 200, 255]);
        }
    }
    let tex = TextureData {
        name: "t".into(),
        width: 4,
        height: 4,
        rgba,
    };
    let texel = |x: i32, y: i32| -> Vec2 {
        let (x, y) = (x.rem_euclid(4), y.rem_euclid(4));
        Vec2::new((16 * x + 40) as f32, (16 * y + 40) as f32) / 255.0
    };
    let uv = Vec2::new(0.37, 0.61);
    let p = uv * 4.0 - Vec2::splat(0.5);
    let (i, f) = (p.floor(), p - p.floor());
    let (ix, iy) = (i.x as i32, i.y as i32);
    let nearest = texel((uv.x * 4.0).floor() as i32, (uv.y * 4.0).floor() as i32);
    let bilinear = (texel(ix, iy) * (1.0 - f.x) + texel(ix + 1, iy) * f.x) * (1.0 - f.y)
        + (texel(ix, iy + 1) * (1.0 - f.x) + texel(ix + 1, iy + 1) * f.x) * f.y;
    let cr = |x: f32| {
        let (x2, x3) = (x * x, x * x * x);
        [
            0.5 * (-x3 + 2.0 * x2 - x),
            0.5 * (3.0 * x3 - 5.0 * x2 + 2.0),
            0.5 * (-3.0 * x3 + 4.0 * x2 + x),
            0.5 * (x3 - x2),
        ]
    };
    let (wx, wy) = (cr(f.x), cr(f.y));
    let mut bicubic = Vec2::ZERO;
    for (j, wyj) in wy.iter().enumerate() {
        for (k, wxk) in wx.iter().enumerate() {
            bicubic += texel(ix + k as i32 - 1, iy + j as i32 - 1) * *wxk * *wyj;
        }
    }
    let src = "fn fragment(in: Fragment) -> vec4<f32> {
        let uv = vec2<f32>(0.37, 0.61);
        if in.pixel.x < 1.0 { return sample_nearest(tex2, uv); }
        if in.pixel.x < 2.0 { return sample_bilinear(tex2, uv); }
        if in.pixel.x < 3.0 { return sample_bicubic(tex2, uv); }
        if in.pixel.x < 4.0 { return sample_trilinear(tex2, uv, vec2<f32>(0.0), vec2<f32>(0.0)); }
        return textureLoad(tex0, vec2<i32>(0, 0), 0);
    }";
    let mesh = big_triangle();
    let mut r = session(&gpu, gpu.has_atomics64, &mesh, &shader(src), (8, 4), false).renderer;
    r.set_texture(2, &tex).unwrap();
    let cam = Camera {
        eye: Vec3::new(0.0, 0.0, 2.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 50.0,
        near: 0.25,
        far: 12.0,
    };
    r.render(&rastertoy::frame_for(&mesh, cam, 0.0), &DrawOptions::default())
        .unwrap();
    let img = r.read_rgba().unwrap();
    let rg = |x: u32| {
        let p = img.get_pixel(x, 2);
        Vec2::new(p[0] as f32, p[1] as f32) / 255.0
    };
    for (name, x, want) in [
        ("nearest", 0, nearest),
        ("bilinear", 1, bilinear),
        ("bicubic", 2, bicubic),
        ("trilinear (level 0)", 3, bilinear),
    ] {
        let got = rg(x);
        assert!(
            (got - want).abs().max_element() <= T,
            "{name}: got {got:?}, want {want:?}"
        );
    }
    // tex0 defaults to the uv grid, whose (0,0) corner is white
    assert_eq!(img.get_pixel(4, 2).0, [255, 255, 255, 255]);
}

/// `// @param` values reach `params`, by default and through set_param_bytes.
#[test]
fn params_arrive() {
    let src = "// @param gain: f32 = 0.25 range(0, 1)
// @param tint: vec3f = vec3(0.2, 0.4, 0.6)
// @param count: u32 = 3
fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(params.tint, params.gain * f32(params.count) / 3.0); }";
    let Some(mut p) = probe(src) else { return };
    let px = p.run().get_pixel(16, 16).0;
    assert_eq!(px, [51, 102, 153, 64]);
    let module = rastertoy::compose(&shader(src), naga::valid::Capabilities::default()).unwrap();
    let mut values = module.params.defaults();
    module.params.set(&mut values, "gain=1").unwrap();
    module.params.set(&mut values, "tint=1,0,0.5").unwrap();
    p.renderer.set_param_bytes(&module.params.bytes(&values)).unwrap();
    assert_eq!(p.run().get_pixel(16, 16).0, [255, 0, 128, 255]);
}

/// A Gouraud shader: lighting in vertex(), colours interpolated.
#[test]
fn gouraud_vertex_function_renders() {
    let src = "fn vertex(in: VertexInput) -> VertexOutput {
        var out = default_vertex(in);
        let l = normalize(vec3<f32>(0.3, 0.5, 1.0));
        out.color = vec4<f32>(vec3<f32>(lambert(out.normal, l)), 1.0);
        return out;
    }
    fn fragment(in: Fragment) -> vec4<f32> { return in.color; }";
    let Some(gpu) = gpu() else { return };
    let mesh = Mesh::load("builtin:sphere:12").unwrap();
    let cam = rastertoy::CameraSpec::default().resolve(&mesh, 1.0);
    let out = render(
        &gpu,
        gpu.has_atomics64,
        &mesh,
        cam,
        (64, 64),
        DrawOptions::default(),
        &shader(src),
    );
    let c = out.image.get_pixel(32, 32);
    assert!(c[0] > 100 && c[0] == c[1] && c[1] == c[2], "Gouraud centre {c:?}");
    // the lit colour varies over the sphere, linearly within each triangle
    let distinct: std::collections::HashSet<u8> = out.image.pixels().map(|p| p[0]).collect();
    assert!(distinct.len() > 20, "only {} grey levels", distinct.len());
}

/// The pixel inspector reads one pixel's data back and agrees with the ray cast.
#[test]
fn inspector_reads_one_pixel() {
    let Some(mut p) = probe("fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(in.uv, 0.5, 1.0); }") else {
        return;
    };
    let img = p.run();
    let info = p.renderer.inspect(16, 16).unwrap();
    assert_eq!(info.output, img.get_pixel(16, 16).0);
    let t = info.triangle.expect("a triangle at the centre");
    assert_eq!((t.id, t.vertices), (0, [0, 1, 2]));
    let (mesh, cam) = scene();
    let want = truth(&mesh, &cam, 16, 16);
    assert!(
        (t.barycentric - want.bary).abs().max_element() < 1e-4,
        "{:?} vs {:?}",
        t.barycentric,
        want.bary
    );
    assert!((t.depth - want.ndc_z).abs() < 1e-5);
    assert!((t.linear_depth - want.view_depth).abs() < 1e-4);
    let bg = p.renderer.inspect(0, 0).unwrap();
    assert!(bg.triangle.is_none(), "the corner is background");
    assert!(p.renderer.inspect(999, 0).is_err());
}

#[test]
fn field_uv_screen() {
    // the affine uv: screen-space barycentrics s_i = b_i·w_i / Σ b_j·w_j applied to the vertex uvs
    let (mesh, cam) = scene();
    let vp = cam.proj(1.0) * cam.view();
    let w: Vec<f32> = mesh.positions.iter().map(|p| (vp * p.extend(1.0)).w).collect();
    let uvs = mesh.uvs.clone();
    check_field(
        "uv_screen",
        "vec4<f32>(in.uv_screen, 0.0, 1.0)",
        move |t, _, _| {
            let s = Vec3::new(t.bary.x * w[0], t.bary.y * w[1], t.bary.z * w[2]);
            let s = s / (s.x + s.y + s.z);
            (uvs[0] * s.x + uvs[1] * s.y + uvs[2] * s.z).extend(0.0).extend(1.0)
        },
        T,
    );
}

#[test]
fn field_barycentric_derivatives() {
    // analytic ∂b/∂x and ∂b/∂y against the central difference of the ray-cast barycentrics
    let (mesh, cam) = scene();
    let b_at = move |x: u32, y: u32| truth(&mesh, &cam, x, y).bary;
    check_field(
        "dbary",
        "vec4<f32>(in.dbary_dx.xy * 8.0 + 0.5, in.dbary_dy.xy * 8.0 + 0.5)",
        move |_, x, y| {
            let dx = (b_at(x + 1, y) - b_at(x - 1, y)) * 0.5;
            let dy = (b_at(x, y + 1) - b_at(x, y - 1)) * 0.5;
            Vec4::new(dx.x * 8.0 + 0.5, dx.y * 8.0 + 0.5, dy.x * 8.0 + 0.5, dy.y * 8.0 + 0.5)
        },
        2.0 * T,
    );
}

/// OBJ's `vt` has v = 0 at the bottom of the image, rastertoy's uv (0, 0) is the top
/// (docs/conventions.md): a quad whose vt (0, 0) is its bottom-left corner, with a
/// texture whose top half is red, shows red at its top, as any OBJ viewer would.
#[test]
fn obj_texture_coordinates_put_the_image_the_right_way_up() {
    let Some(gpu) = gpu() else { return };
    let dir = std::env::temp_dir().join(format!("rastertoy-vt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let obj = dir.join("quad.obj");
    std::fs::write(
        &obj,
        "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n",
    )
    .unwrap();
    let png = dir.join("top-red.png");
    image::RgbaImage::from_fn(8, 8, |_, y| {
        if y < 4 {
            image::Rgba([255, 0, 0, 255])
        } else {
            image::Rgba([0, 0, 255, 255])
        }
    })
    .save(&png)
    .unwrap();
    let shader_file = dir.join("tex.wgsl");
    std::fs::write(
        &shader_file,
        "fn fragment(in: Fragment) -> vec4<f32> { return sample_nearest(tex0, in.uv); }\n",
    )
    .unwrap();
    let spec = rastertoy::SessionSpec {
        shader: Some(shader_file),
        mesh: obj.to_string_lossy().into_owned(),
        textures: [Some(png.to_string_lossy().into_owned()), None, None, None],
        size: (32, 32),
        camera: rastertoy::CameraSpec {
            eye: Some(Vec3::new(0.0, 0.0, 3.0)),
            target: Some(Vec3::ZERO),
            up: Some(Vec3::Y),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut s = rastertoy::Session::open(gpu, &spec).unwrap();
    let img = s.render_image(&s.frame(0, 30.0)).unwrap();
    assert_eq!(
        img.get_pixel(16, 10).0,
        [255, 0, 0, 255],
        "the top of the quad is not red"
    );
    assert_eq!(
        img.get_pixel(16, 22).0,
        [0, 0, 255, 255],
        "the bottom of the quad is not blue"
    );
}

/// `Material` has no padding to fill: `Material(ka, kd, ks, shininess)` builds one, and a
/// copy of `globals.material` can change one field (docs/shader-api.md).
#[test]
fn a_material_is_built_from_its_four_fields() {
    let Some(gpu) = gpu() else { return };
    let user = shader(
        "fn fragment(in: Fragment) -> vec4<f32> {
            var m = globals.material;
            m.shininess = 8.0;
            let own = Material(vec4<f32>(0.1), vec4<f32>(0.8, 0.2, 0.2, 1.0), vec4<f32>(0.5), 32.0);
            return vec4<f32>(own.kd.rgb * (m.shininess / 8.0), 1.0);
        }",
    );
    let mesh = big_triangle();
    let cam = camera(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 0.1, 10.0);
    let out = render(
        &gpu,
        gpu.has_atomics64,
        &mesh,
        cam,
        (16, 16),
        DrawOptions::default(),
        &user,
    );
    assert_eq!(out.image.get_pixel(8, 8).0, [204, 51, 51, 255]);
}

/// The inspector tells a background pixel from a triangle with the painter too (whose
/// empty key is zero, and whose id word is 0 there) and in the overdraw view (whose id
/// word is a count).
#[test]
fn inspector_knows_the_background_in_every_visibility() {
    let Some(gpu) = gpu() else { return };
    let mesh = Mesh::load("builtin:triangle").unwrap();
    let cam = camera(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 0.1, 10.0);
    let mut s = session(&gpu, gpu.has_atomics64, &mesh, &default_shader(), (32, 32), false);
    let frame = rastertoy::frame_for(&mesh, cam, 0.0);
    for opts in [
        DrawOptions::default(),
        DrawOptions {
            visibility: rastertoy::Visibility::Painter,
            ..Default::default()
        },
        DrawOptions {
            view: rastertoy::View::Overdraw,
            ..Default::default()
        },
    ] {
        s.renderer.render(&frame, &opts).unwrap();
        let corner = s.renderer.inspect(0, 0).unwrap();
        assert!(
            corner.triangle.is_none(),
            "{opts:?}: the corner is background, got {:?}",
            corner.triangle
        );
        let centre = s.renderer.inspect(16, 16).unwrap();
        if opts.view != rastertoy::View::Overdraw {
            assert_eq!(centre.triangle.map(|t| t.id), Some(0), "{opts:?}");
        }
    }
}
