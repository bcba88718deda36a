// Bindings of the two passes that run user code (vertex and resolve). They follow
// the prelude and the user's file in one composed module. Declared once in Rust
// (bindings.rs, SHADING), which a test checks against these lines.
@group(1) @binding(0) var<uniform> rt_params: RtParams;
@group(1) @binding(1) var<storage, read> rt_vertex_in: array<RtVertexIn>;
@group(1) @binding(2) var<storage, read_write> rt_vertex_out: array<RtVertexRecord>;
@group(1) @binding(3) var<storage, read> rt_indices: array<u32>;
// the visibility key as [id word, depth word] (little-endian u64)
@group(1) @binding(4) var<storage, read> rt_visibility: array<vec2<u32>>;
@group(1) @binding(5) var rt_output: texture_storage_2d<rgba8unorm, write>;
// The resolve's 8×8 tiles that hold a covered pixel (x | y << 16), and their count
// in [0] (see resolve.wgsl; dispatch.wgsl makes the resolve's dispatch from it).
@group(1) @binding(6) var<storage, read_write> rt_tiles: array<u32>;
@group(1) @binding(7) var<storage, read_write> rt_tile_count: array<atomic<u32>, 4>;

fn rt_tuned(s: u32) -> bool {
    return (rt_params.tuning & s) != 0u;
}
