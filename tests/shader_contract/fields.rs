//! Each `Fragment` field against the ray cast.

use super::*;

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
