// The views (--view): one function per variant of View in options.rs, named
// rt_view_<name>, from the fragment and what fragment() returned (`shaded`, computed
// only in the views that show it). The switch that picks one is generated
// (options.rs, wgsl_view_switch). The overdraw view colours counts, in rt_heat.

fn rt_view_shaded(f: Fragment, shaded: vec4<f32>) -> vec4<f32> {
    return shaded;
}

// linear depth over the distances the mesh spans (near black, far white): NDC depth
// itself crowds close to 1 and looks flat grey
fn rt_view_depth(f: Fragment, shaded: vec4<f32>) -> vec4<f32> {
    let span = max(rt_params.depth_far - rt_params.depth_near, 1e-6);
    return vec4<f32>(vec3<f32>(clamp((f.linear_depth - rt_params.depth_near) / span, 0.0, 1.0)), 1.0);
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
    if rt_params.view == RT_VIEW_NAN {
        return rt_mark_non_finite(background(pixel));
    }
    if rt_view_shades() {
        return background(pixel);
    }
    return vec4<f32>(0.0, 0.0, 0.0, 1.0);
}

// A float's class from its bits: 0 finite, 1 NaN, 2 +inf, 3 -inf. Bits, because WGSL
// lets an implementation assume floats are finite (x != x may be folded to false).
fn rt_float_class(x: f32) -> u32 {
    let b = bitcast<u32>(x);
    if (b & 0x7f800000u) != 0x7f800000u {
        return 0u;
    }
    if (b & 0x007fffffu) != 0u {
        return 1u;
    }
    return select(2u, 3u, (b >> 31u) != 0u);
}

// What both paths write for a colour: each component clamped to 0..1, NaN written as
// 0, +inf as 1 and -inf as 0 (docs/conventions.md, "Colour").
fn rt_written_component(x: f32) -> f32 {
    switch rt_float_class(x) {
        case 0u: { return clamp(x, 0.0, 1.0); }
        case 2u: { return 1.0; }
        default: { return 0.0; }
    }
}

fn rt_written(c: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(rt_written_component(c.x), rt_written_component(c.y),
                     rt_written_component(c.z), rt_written_component(c.w));
}

// --view nan: a colour with a NaN in magenta, one with an infinity (and no NaN) in
// cyan, and a finite one as a dim grey, so that the marks stand out.
fn rt_mark_non_finite(c: vec4<f32>) -> vec4<f32> {
    let k = vec4<u32>(rt_float_class(c.x), rt_float_class(c.y), rt_float_class(c.z), rt_float_class(c.w));
    if any(k == vec4<u32>(1u)) {
        return vec4<f32>(1.0, 0.0, 1.0, 1.0);
    }
    if any(k != vec4<u32>(0u)) {
        return vec4<f32>(0.0, 1.0, 1.0, 1.0);
    }
    let grey = dot(clamp(c.rgb, vec3<f32>(0.0), vec3<f32>(1.0)), vec3<f32>(0.299, 0.587, 0.114));
    return vec4<f32>(vec3<f32>(0.15 + 0.3 * grey), 1.0);
}

fn rt_view_nan(f: Fragment, shaded: vec4<f32>) -> vec4<f32> {
    return rt_mark_non_finite(shaded);
}
