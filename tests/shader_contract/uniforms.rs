//! What arrives besides the fragment: the globals, the `@param` values, a `Material`, and
//! a vertex() that shades per vertex.

use super::*;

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
    let mesh = screen_triangle();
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
    let mesh = screen_triangle();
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
