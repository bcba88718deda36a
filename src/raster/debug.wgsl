// The inspector's debug render (inspect.rs, Renderer::explain): the user's fragment() at
// one pixel and vertex() at the three vertices of that pixel's triangle, in a module
// whose user functions are instrumented (shader/values.rs) to call the recording
// helpers that follow. Only this module has them: the normal frame's has none.
//
// rt_debug: a header of RT_DEBUG_HEADER words (values.rs, H_*: the pixel, the part's
// triangle, its three vertices, the count of recording sites, fragment()'s colour), then
// per area (1: the pixel, 2..4: the vertices) and site: count, components, first[4], last[4].
@group(3) @binding(0) var<storage, read_write> rt_debug: array<u32>;

const RT_DEBUG_HEADER: u32 = 16u;

// The area being recorded (0: none).
var<private> rt_debug_area: u32;

fn rt_debug_put(slot: u32, v: vec4<u32>, n: u32) {
    let slots = rt_debug[6];
    if rt_debug_area == 0u || slot >= slots {
        return;
    }
    let o = RT_DEBUG_HEADER + ((rt_debug_area - 1u) * slots + slot) * 10u;
    let count = rt_debug[o];
    if count == 0u {
        rt_debug[o + 2u] = v.x;
        rt_debug[o + 3u] = v.y;
        rt_debug[o + 4u] = v.z;
        rt_debug[o + 5u] = v.w;
    }
    rt_debug[o + 6u] = v.x;
    rt_debug[o + 7u] = v.y;
    rt_debug[o + 8u] = v.z;
    rt_debug[o + 9u] = v.w;
    rt_debug[o] = count + 1u;
    rt_debug[o + 1u] = n;
}

RT_DEBUG_HELPERS

// fragment() at the pixel (rt_debug[0], rt_debug[1]) of triangle rt_debug[2] of the part.
@compute @workgroup_size(1)
fn rt_debug_fragment() {
    let pixel = vec2<f32>(f32(rt_debug[0]), f32(rt_debug[1])) + vec2<f32>(0.5);
    let f = rt_fragment(rt_debug[2], pixel);
    rt_debug_area = 1u;
    let color = fragment(f);
    rt_debug_area = 0u;
    let bits = bitcast<vec4<u32>>(color);
    rt_debug[8] = bits.x;
    rt_debug[9] = bits.y;
    rt_debug[10] = bits.z;
    rt_debug[11] = bits.w;
}

// vertex() at the triangle's three vertices, one invocation each.
@compute @workgroup_size(3)
fn rt_debug_vertex(@builtin(local_invocation_index) k: u32) {
    let input = rt_vertex_input(rt_debug[3u + k]);
    rt_debug_area = 2u + k;
    _ = vertex(input);
    rt_debug_area = 0u;
}
