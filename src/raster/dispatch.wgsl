// The indirect arguments of the stages whose size the GPU decides: one thread each,
// between the pass that counted and the pass that runs.

// n workgroups in rows of 32768 (the limit per dimension is 65535).
fn rows_of(n: u32) -> vec3<u32> {
    let x = min(n, 32768u);
    return vec3<u32>(x, select(0u, (n + x - 1u) / max(x, 1u), n > 0u), 1u);
}

fn groups_of(n: u32, at: u32) {
    let g = rows_of(n);
    dispatch_args[at] = g.x;
    dispatch_args[at + 1u] = g.y;
    dispatch_args[at + 2u] = g.z;
}

// The deferred setup: one thread per listed triangle, 64 to a workgroup.
@compute @workgroup_size(1)
fn deferred_args() {
    groups_of((counts[RT_COUNT_DEFERRED] + 63u) / 64u, RT_INDIRECT_DEFERRED);
}

// The hierarchical-z pass: one thread per tile item, 64 to a workgroup.
@compute @workgroup_size(1)
fn hiz_args() {
    groups_of((min(counts[RT_COUNT_ITEMS], params.item_capacity) + 63u) / 64u, RT_INDIRECT_HIZ);
}

// The tile pass: one workgroup per tile item (those hierarchical z kept, when on).
@compute @workgroup_size(1)
fn tile_args() {
    let items = select(counts[RT_COUNT_ITEMS], counts[RT_COUNT_HIZ_KEPT], rt_tuned(RT_TUNE_HI_Z));
    groups_of(min(items, params.item_capacity), RT_INDIRECT_TILES);
}

// The resolve: one workgroup per listed block.
@compute @workgroup_size(1)
fn resolve_args() {
    let g = rows_of(resolve_count[0]);
    resolve_dispatch[0] = g.x;
    resolve_dispatch[1] = g.y;
    resolve_dispatch[2] = g.z;
}
