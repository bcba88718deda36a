// Shading frequencies on a low-poly sphere:
//   flat     one normal per face (the face normal), lit per pixel
//   Gouraud  lit once per vertex in vertex(), colours interpolated across the face
//   Phong    normals interpolated, lit per pixel
//
// Try:  mode = 0, 1, 2; mode = 3 shows flat | Gouraud | Phong side by side
//       --mesh builtin:sphere:32 (the difference fades with more triangles)
//
// rastertoy: --mesh builtin:sphere:10

// @param mode: u32 = 3 range(0, 3)

fn light(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let v = normalize(globals.eye.xyz - p);
    let m = globals.material;
    var c = m.ka.rgb * globals.ambient.rgb;
    for (var i = 0u; i < min(globals.light_count, 4u); i++) {
        c += blinn_phong_light(p, n, v, globals.lights[i], m);
    }
    return c;
}

// Gouraud: the lighting runs here, once per vertex, and the resolve pass interpolates it.
fn vertex(in: VertexInput) -> VertexOutput {
    var out = default_vertex(in);
    out.color = vec4<f32>(light(out.world_position, out.normal), 1.0);
    return out;
}

fn fragment(in: Fragment) -> vec4<f32> {
    var mode = params.mode;
    if mode == 3u {
        mode = u32(clamp(in.pixel.x / globals.resolution.x * 3.0, 0.0, 2.0));
    }
    var c: vec3<f32>;
    switch mode {
        case 0u: { c = light(in.world_position, select(-in.face_normal, in.face_normal, in.front_facing)); }
        case 1u: { c = in.color.rgb; }
        default: { c = light(in.world_position, facing_normal(in)); }
    }
    return vec4<f32>(c, 1.0);
}
