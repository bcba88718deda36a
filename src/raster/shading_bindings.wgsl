// Bindings of the two passes that run user code (vertex and resolve). They follow
// the prelude and the user's file in one composed module. Declared once in Rust
// (bindings.rs, SHADING), which a test checks against these lines.
@group(1) @binding(0) var<uniform> rt_params: RtParams;
@group(1) @binding(1) var<storage, read> rt_vertex_in: array<RtVertexIn>;
@group(1) @binding(2) var<storage, read_write> rt_vertex_out: array<RtVertexRecord>;
@group(1) @binding(3) var<storage, read> rt_indices: array<u32>;
// the visibility key as [id word, depth word] (little-endian u64)
@group(1) @binding(4) var<storage, read> rt_visibility: array<vec2<u32>>;
// The picture as packed RGBA8 words, in rows of rt_params.output_pitch words (256 bytes
// aligned, for the copy into the output texture that follows: Target::copy_output).
// lavapipe writes a storage buffer word for less than a storage texture texel.
@group(1) @binding(5) var<storage, read_write> rt_output: array<u32>;
// The resolve blocks (RT_BLOCK×RT_BLOCK pixels) that hold a covered pixel (x | y << 16),
// then, from word rt_params.touched_base, the raster's touched marks; the blocks' count
// in rt_block_count[0] (see resolve.wgsl; dispatch.wgsl makes the resolve's dispatch from it).
@group(1) @binding(6) var<storage, read_write> rt_blocks: array<u32>;
@group(1) @binding(7) var<storage, read_write> rt_block_count: array<atomic<u32>, 4>;

fn rt_tuned(s: u32) -> bool {
    return (rt_params.tuning & s) != 0u;
}

// Writes pixel `p` of the picture: `c` is a colour rt_written has made (0..1), rounded
// to the nearest of 256 levels as a storage texture would (in vector operations:
// lavapipe runs pack4x8unorm one lane at a time).
fn rt_store(p: vec2<u32>, c: vec4<f32>) {
    let b = vec4<u32>(round(clamp(c, vec4<f32>(0.0), vec4<f32>(1.0)) * 255.0));
    rt_output[p.y * rt_params.output_pitch + p.x] = b.x | (b.y << 8u) | (b.z << 16u) | (b.w << 24u);
}

// The visibility key of pixel `i` (row-major), for the screen passes' scene_at.
fn rt_key(i: u32) -> vec2<u32> {
    return rt_visibility[i];
}
