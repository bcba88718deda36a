// Hierarchical z: while binning (setup.wgsl), a triangle that covers a whole tile
// registers the largest depth it has there; this pass then drops the tile items that
// lie entirely behind their tile's bound, before the tile pass.

// A triangle that covers all of a tile's pixels, at depths within [0, 1], bounds the
// depth each of them ends with by its own maximum there, whatever else is drawn.
fn hiz_register(t: Tri, tile: vec2<u32>) {
    let range = depth_bounds(t, tile_rect(tile));
    if range.x >= 0.0 && range.y <= 1.0 {
        atomicMax(&hiz[tile_index(tile)], ~bitcast<u32>(range.y));
    }
}

// Hierarchical z, between binning and the tile pass (which then reads live_items):
// one thread per tile item keeps it unless the whole item lies behind what its tile
// is known to end with. The bounds are final here: all binning is done.
@compute @workgroup_size(64)
fn hiz_cull(@builtin(workgroup_id) wg: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>,
            @builtin(local_invocation_id) lid: vec3<u32>) {
    let index = (wg.y * groups.x + wg.x) * 64u + lid.x;
    if index >= min(atomicLoad(&counts[RT_COUNT_ITEMS]), params.item_capacity) {
        return;
    }
    let item = items[index];
    let t = load_record(item.x);
    let tile = vec2<u32>(item.y & 0xffffu, item.y >> 16u);
    let bound = atomicLoad(&hiz[tile_index(tile)]);
    if bound != 0u && depth_bounds(t, item_rect(t, tile)).x > bitcast<f32>(~bound) {
        atomicAdd(&counts[RT_COUNT_HIZ_SKIPPED], 1u);
    } else {
        live_items[atomicAdd(&counts[RT_COUNT_HIZ_KEPT], 1u)] = item;
    }
}

