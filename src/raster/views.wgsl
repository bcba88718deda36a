// The views (--view): one function per variant of View in options.rs, named
// rt_view_<name>, from the fragment and what fragment() returned (`shaded`, computed
// only in the views that show it). The switch that picks one is generated
// (options.rs, wgsl_view_switch). The overdraw view colours counts, in rt_heat.

fn rt_view_shaded(f: Fragment, shaded: vec4<f32>) -> vec4<f32> {
    return shaded;
}

fn rt_view_depth(f: Fragment, shaded: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(vec3<f32>(f.depth), 1.0);
}

fn rt_view_normal(f: Fragment, shaded: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(f.normal * 0.5 + 0.5, 1.0);
}

fn rt_view_uv(f: Fragment, shaded: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(f.uv, 0.0, 1.0);
}

fn rt_view_barycentric(f: Fragment, shaded: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(f.barycentric, 1.0);
}

fn rt_byte(v: u32) -> f32 {
    return f32(v & 0xffu) / 255.0;
}

// RGB = id + 1 as a 24-bit big-endian number.
fn rt_view_triangle_id(f: Fragment, shaded: vec4<f32>) -> vec4<f32> {
    let id = f.triangle_id + 1u;
    return vec4<f32>(rt_byte(id >> 16u), rt_byte(id >> 8u), rt_byte(id), 1.0);
}

// The user's shading with the triangle edges drawn over it, one pixel wide.
fn rt_view_wireframe(f: Fragment, shaded: vec4<f32>) -> vec4<f32> {
    let edge = 1.0 - smoothstep(0.5, 1.5, edge_distance(f));
    return vec4<f32>(mix(shaded.rgb, vec3<f32>(1.0, 1.0, 1.0), edge), 1.0);
}

// The light that reaches the surface, without the surface's colour: Blinn-Phong with a
// white diffuse albedo, ka·Ia + Σ (I/r²)(max(0, n·l) + ks·max(0, n·h)^p).
fn rt_view_light(f: Fragment, shaded: vec4<f32>) -> vec4<f32> {
    var m = globals.material;
    m.kd = vec4<f32>(1.0);
    let v = normalize(globals.eye.xyz - f.world_position);
    let n = facing_normal(f);
    var light = m.ka.rgb * globals.ambient.rgb;
    for (var i = 0u; i < min(globals.light_count, 4u); i++) {
        light += blinn_phong_light(f.world_position, n, v, globals.lights[i], m);
    }
    return vec4<f32>(light, 1.0);
}

// Overdraw heatmap: 0 black, 1 blue, 2 green, 4 yellow, 8 and more red.
fn rt_heat(count: u32) -> vec4<f32> {
    if count == 0u {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let t = clamp(log2(f32(count)) / 3.0, 0.0, 1.0);
    let cold = mix(vec3<f32>(0.1, 0.2, 1.0), vec3<f32>(0.1, 0.9, 0.2), clamp(t * 2.0, 0.0, 1.0));
    return vec4<f32>(mix(cold, vec3<f32>(1.0, 0.15, 0.1), clamp(t * 2.0 - 1.0, 0.0, 1.0)), 1.0);
}

// Background pixels: background() in the views that shade, black in the others.
fn rt_background_color(pixel: vec2<f32>) -> vec4<f32> {
    if rt_view_shades() {
        return background(pixel);
    }
    return vec4<f32>(0.0, 0.0, 0.0, 1.0);
}
