// Bindings of the small passes around the raster (clear.wgsl, dispatch.wgsl,
// floor.wgsl). Declared once in Rust (bindings.rs, UTIL), which a test checks
// against these lines.

@group(0) @binding(0) var<uniform> params: RtParams;
@group(0) @binding(1) var<storage, read> counts: array<u32, RT_COUNTERS>;
// the indirect dispatches, three words each at RT_INDIRECT_*
@group(0) @binding(2) var<storage, read_write> dispatch_args: array<u32, RT_INDIRECT_WORDS>;
@group(0) @binding(3) var<storage, read_write> visibility: array<vec2<u32>>;
@group(0) @binding(4) var output: texture_storage_2d<rgba8unorm, write>;
// the resolve's count of listed blocks, and its indirect dispatch
@group(0) @binding(5) var<storage, read> resolve_count: array<u32, 4>;
@group(0) @binding(6) var<storage, read_write> resolve_dispatch: array<u32, 3>;

fn rt_tuned(s: u32) -> bool {
    return (params.tuning & s) != 0u;
}
