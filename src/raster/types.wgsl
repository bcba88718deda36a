// GPU structs shared by every stage. Their Rust twins live in src/raster/types.rs,
// and a test checks both layouts through naga's reflection.

struct RtParams {
    width: u32,
    height: u32,
    triangle_count: u32,
    vertex_count: u32,
    // an RT_CULL_* code
    cull: u32,
    // an RT_VIEW_* code
    view: u32,
    record_capacity: u32,
    item_capacity: u32,
    // a triangle whose clamped bounding box has at most this many pixels is
    // walked by its setup thread; larger ones are binned to 16×16 tiles
    small_area: u32,
    // RT_VISIBILITY_ZBUFFER (nearest depth wins) or RT_VISIBILITY_PAINTER (nearest centroid
    // wins, no depth test)
    visibility: u32,
    // 0: full f32 depth; N: depth quantised to N bits before the test (z-fighting)
    depth_bits: u32,
    // the optimisations that are on: RT_TUNE_* bits (options.rs, Switch)
    tuning: u32,
    // the first listed resolve block a resolve dispatch shades (a frame resolved in chunks)
    resolve_base: u32,
    // the mesh's range of distance along the view (its bounding sphere, within near and
    // far), for the depth view
    depth_near: f32,
    depth_far: f32,
    // the mesh's id of this part's first triangle (a mesh past one storage binding is
    // drawn in parts); triangle_count and vertex_count are the part's
    tri_base: u32,
    // a poster in pieces: this target's first pixel in the whole image (its crop), and
    // the whole image's size (0: the target is the whole image)
    crop_x: u32,
    crop_y: u32,
    full_width: u32,
    full_height: u32,
    // the word of the resolve's block list where the touched marks start (Target::touched_base)
    touched_base: u32,
    // words a row of the output words take (Target::output_pitch)
    output_pitch: u32,
    _pad0: u32,
    _pad1: u32,
}

// The whole image's size: the target's, or a tiled poster's.
fn rt_full_size(p: RtParams) -> vec2<u32> {
    return select(vec2<u32>(p.width, p.height), vec2<u32>(p.full_width, p.full_height), p.full_width != 0u);
}

struct RtVertexIn {
    position: vec4<f32>,
    normal: vec4<f32>,
    uv: vec4<f32>,
    color: vec4<f32>,
}

// 64 bytes, so that 2M vertices (a 4M-triangle mesh) fit a 128 MiB binding: uv rides
// in the w of the world position (u) and of the normal (v).
struct RtVertexRecord {
    clip: vec4<f32>,
    world_u: vec4<f32>,
    normal_v: vec4<f32>,
    color: vec4<f32>,
}

fn rt_uv(r: RtVertexRecord) -> vec2<f32> {
    return vec2<f32>(r.world_u.w, r.normal_v.w);
}
