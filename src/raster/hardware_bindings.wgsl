// Bindings of the hardware reference path (a render pipeline): the same records the
// compute path reads, read-only, visible to the vertex and fragment stages. Declared
// once in Rust (bindings.rs, HARDWARE), which a test checks against these lines.
@group(1) @binding(0) var<uniform> rt_params: RtParams;
@group(1) @binding(1) var<storage, read> rt_vertex_out: array<RtVertexRecord>;
@group(1) @binding(2) var<storage, read> rt_indices: array<u32>;

// The hardware path has no visibility buffer, and runs no screen passes (draw_panel
// refuses them there): scene_at, which passes.wgsl defines for both paths, reads this.
fn rt_key(i: u32) -> vec2<u32> {
    return vec2<u32>(RT_EMPTY, 0u);
}
