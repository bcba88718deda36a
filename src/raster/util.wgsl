// Small passes around the raster: the visibility clear and the indirect
// arguments of the tile pass.

@group(0) @binding(0) var<uniform> params: RtParams;
@group(0) @binding(1) var<storage, read> counts: array<u32, 8>;
// [0..3] the tile pass, [3..6] the hierarchical-z pass, [6..9] the deferred setup
@group(0) @binding(2) var<storage, read_write> tile_dispatch: array<u32, 9>;
@group(0) @binding(3) var<storage, read_write> visibility: array<vec2<u32>>;
@group(0) @binding(4) var output: texture_storage_2d<rgba8unorm, write>;
// the resolve's count of listed tiles, and its indirect dispatch
@group(0) @binding(5) var<storage, read> resolve_count: array<u32, 4>;
@group(0) @binding(6) var<storage, read_write> resolve_dispatch: array<u32, 3>;

// u64::MAX in every key: depth bits 0xffffffff lie above any depth in [0, 1].
@compute @workgroup_size(8, 8)
fn clear_visibility(@builtin(global_invocation_id) gid: vec3<u32>) {
    if gid.x < params.width && gid.y < params.height {
        visibility[gid.y * params.width + gid.x] = vec2<u32>(0xffffffffu);
    }
}

// n workgroups in rows of 32768 (the limit per dimension is 65535).
fn rows_of(n: u32) -> vec3<u32> {
    let x = min(n, 32768u);
    return vec3<u32>(x, select(0u, (n + x - 1u) / max(x, 1u), n > 0u), 1u);
}

fn groups_of(n: u32, at: u32) {
    let g = rows_of(n);
    tile_dispatch[at] = g.x;
    tile_dispatch[at + 1u] = g.y;
    tile_dispatch[at + 2u] = g.z;
}

// The deferred setup: one thread per listed triangle, 64 to a workgroup.
@compute @workgroup_size(1)
fn deferred_args() {
    groups_of((counts[4] + 63u) / 64u, 6u);
}

// The resolve: one workgroup per listed 8×8 tile.
@compute @workgroup_size(1)
fn resolve_args() {
    let g = rows_of(resolve_count[0]);
    resolve_dispatch[0] = g.x;
    resolve_dispatch[1] = g.y;
    resolve_dispatch[2] = g.z;
}

// The tile pass: one workgroup per tile item (those hierarchical z kept, when on).
@compute @workgroup_size(1)
fn tile_args() {
    groups_of(min(select(counts[1], counts[3], params.hiz == 1u), params.item_capacity), 0u);
}

// The hierarchical-z pass: one thread per tile item, 64 to a workgroup.
@compute @workgroup_size(1)
fn hiz_args() {
    groups_of((min(counts[1], params.item_capacity) + 63u) / 64u, 3u);
}

// The memory floor (bench only): what any frame must move at least, with no raster
// and no shading: read each pixel's visibility word and write its output texel.
@compute @workgroup_size(8, 8)
fn memory_floor(@builtin(global_invocation_id) gid: vec3<u32>) {
    if gid.x < params.width && gid.y < params.height {
        let key = visibility[gid.y * params.width + gid.x];
        textureStore(output, vec2<i32>(gid.xy), vec4<f32>(f32(key.x & 1u), 0.0, 0.0, 1.0));
    }
}
