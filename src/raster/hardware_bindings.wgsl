// Bindings of the hardware reference path (a render pipeline): the same records the
// compute path reads, read-only, visible to the vertex and fragment stages. Declared
// once in Rust (bindings.rs, HARDWARE), which a test checks against these lines.
@group(1) @binding(0) var<uniform> rt_params: RtParams;
@group(1) @binding(1) var<storage, read> rt_vertex_out: array<RtVertexRecord>;
@group(1) @binding(2) var<storage, read> rt_indices: array<u32>;
