// GPU structs shared by every stage. Their Rust twins live in src/raster/types.rs,
// and a test checks both layouts through naga's reflection.

struct RtParams {
    width: u32,
    height: u32,
    triangle_count: u32,
    vertex_count: u32,
    // 0 none, 1 back, 2 front
    cull: u32,
    // 0 shaded, 1 depth, 2 normal, 3 uv, 4 barycentric, 5 triangle-id, 6 overdraw, 7 wireframe
    view: u32,
    record_capacity: u32,
    item_capacity: u32,
    // a triangle whose clamped bounding box has at most this many pixels is
    // walked by its setup thread; larger ones are binned to 16×16 tiles
    small_area: u32,
    // 0 z-buffer (nearest depth wins), 1 painter's algorithm (nearest centroid wins, no depth test)
    visibility: u32,
    // 0: full f32 depth; N: depth quantised to N bits before the test (z-fighting)
    depth_bits: u32,
    // optimisations, switchable so that the bench can measure each (1 = on)
    tile_cull: u32,
    early_out: u32,
    row_walk: u32,
    // hierarchical z: skip a tile item that lies behind a triangle covering its whole tile
    hiz: u32,
    // resolve: shade only the 8×8 tiles that hold a covered pixel (else every tile)
    resolve_skip: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    _pad3: u32,
}

// Threads in one row of a 2-D dispatch: 1024 groups of 64. Counts above it
// (a million triangles) spill into more rows, as the limit per dimension is 65535.
const RT_DISPATCH_ROW: u32 = 65536u;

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
