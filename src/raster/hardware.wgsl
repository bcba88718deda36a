// The hardware reference path: the GPU's own rasterizer and depth test decide
// visibility; the fragment stage runs the same composed fragment() as the resolve
// pass, from hardware-interpolated varyings, with the triangle id from primitive_index.

struct RtHwVarying {
    @builtin(position) position: vec4<f32>,
    @location(0) world_position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
}

// A non-indexed draw of 3·triangles vertices: vertex i is corner i % 3 of triangle i / 3.
@vertex
fn rt_hw_vs(@builtin(vertex_index) i: u32) -> RtHwVarying {
    let r = rt_vertex_out[rt_indices[i]];
    var o: RtHwVarying;
    o.position = r.clip;
    o.world_position = r.world_u.xyz;
    o.normal = r.normal_v.xyz;
    o.uv = rt_uv(r);
    o.color = r.color;
    return o;
}

// Barycentrics, depth and derivatives as the resolve pass computes them, then the
// hardware's own interpolation of the varyings.
fn rt_hw_fragment(v: RtHwVarying, tri: u32) -> Fragment {
    var f = rt_fragment(tri, v.position.xy);
    f.world_position = v.world_position;
    f.normal = select(f.face_normal, normalize(v.normal), dot(v.normal, v.normal) > 0.0);
    f.uv = v.uv;
    f.color = v.color;
    return f;
}

// The views that call fragment().
@fragment
fn rt_hw_fs(v: RtHwVarying, @builtin(primitive_index) tri: u32) -> @location(0) vec4<f32> {
    return rt_written(rt_view_color_shaded(rt_hw_fragment(v, tri)));
}

// The debug views (a pipeline of their own, as in the resolve pass).
@fragment
fn rt_hw_fs_debug(v: RtHwVarying, @builtin(primitive_index) tri: u32) -> @location(0) vec4<f32> {
    return rt_written(rt_view_color_debug(rt_hw_fragment(v, tri)));
}

// One triangle over the whole target, at the far plane, for the background.
@vertex
fn rt_hw_background_vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let p = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(p * 2.0 - 1.0, 1.0, 1.0);
}

@fragment
fn rt_hw_background_fs(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    return rt_written(rt_background_color(p.xy));
}
