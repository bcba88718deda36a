// Bindings of the raster module (setup, hi-z and tiles). Declared once in Rust
// (bindings.rs, RASTER), which a test checks against these lines.

@group(0) @binding(0) var<uniform> params: RtParams;
@group(0) @binding(1) var<storage, read> vertices: array<RtVertexRecord>;
@group(0) @binding(2) var<storage, read> indices: array<u32>;
// binding 3 is the visibility buffer, declared by the visibility snippet
@group(0) @binding(4) var<storage, read_write> records: array<u32>;
@group(0) @binding(5) var<storage, read_write> items: array<vec2<u32>>;
// the counters, one slot per RT_COUNT_* (options.rs, Counter)
@group(0) @binding(6) var<storage, read_write> counts: array<atomic<u32>, RT_COUNTERS>;
// Hierarchical z, one word per 16×16 tile: an upper bound of the depth that every
// pixel of the tile ends with, as !bits(z) so that a cleared (zero) word means none.
@group(0) @binding(7) var<storage, read_write> hiz: array<atomic<u32>>;
// The tile items that hierarchical z keeps (RT_COUNT_HIZ_KEPT of them), for the tile pass.
@group(0) @binding(8) var<storage, read_write> live_items: array<vec2<u32>>;
// The triangles that the split setup pass leaves to setup_deferred (RT_COUNT_DEFERRED).
@group(0) @binding(9) var<storage, read_write> deferred: array<u32>;
// One word per 16×16 tile, 1 where a triangle may have drawn (mark_touched): the part
// of the resolve's tile list buffer past the list (resources.rs, Target::touched_base).
@group(0) @binding(10) var<storage, read_write> touched: array<u32>;

// Whether optimisation `s` (an RT_TUNE_* bit) is on.
fn rt_tuned(s: u32) -> bool {
    return (params.tuning & s) != 0u;
}
// The inspector's pixel history (probe_on.wgsl): the probed pixel, a count and the
// fragments there; bound always, used only by the probing modules.
@group(0) @binding(11) var<storage, read_write> probe: array<atomic<u32>>;
