// Shading frequencies on a low-poly sphere:
//   flat     one normal per face (the face normal), lit per pixel
//   Gouraud  lit once per vertex in vertex(), colours interpolated across the face
//   Phong    normals interpolated, lit per pixel
//
// Each panel is the whole sphere, lit the same way: look at the highlight. Flat shows
// the facets; Gouraud can only blend the colours of the vertices, so a highlight that
// falls inside a face is lost or smeared into a star; Phong keeps it round.
//
// Try:  --panel Gouraud (one alone, or the overlay's panel choice)
//       --mesh builtin:sphere:32 (the difference fades with more triangles)
//
// rastertoy: --mesh builtin:sphere:10

// @panels flat | Gouraud | Phong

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
    var c: vec3<f32>;
    switch globals.panel {
        case 0u: { c = light(in.world_position, select(-in.face_normal, in.face_normal, in.front_facing)); }
        case 1u: { c = in.color.rgb; }
        default: { c = light(in.world_position, facing_normal(in)); }
    }
    return vec4<f32>(c, 1.0);
}
