// The tile pass: the binned large triangles, one workgroup per (triangle, tile) item.

// One thread per row of a 16×16 tile. With row stepping the edge functions are
// evaluated once at the row's first pixel and then stepped by dE/dx = −(b.y − a.y)·RT_SUBPIXEL,
// an exact 64-bit add per pixel, instead of two emulated multiplies per edge and pixel;
// the values, and so the picture, are the same.
@compute @workgroup_size(RT_TILE)
fn raster_tiles(@builtin(workgroup_id) wg: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>,
                @builtin(local_invocation_id) lid: vec3<u32>) {
    let index = wg.y * groups.x + wg.x;
    let count = select(atomicLoad(&counts[RT_COUNT_ITEMS]), atomicLoad(&counts[RT_COUNT_HIZ_KEPT]), rt_tuned(RT_TUNE_HI_Z));
    if index >= min(count, params.item_capacity) {
        return;
    }
    var item: vec2<u32>;
    if rt_tuned(RT_TUNE_HI_Z) {
        item = live_items[index];
    } else {
        item = items[index];
    }
    let t = load_record(item.x);
    let y = (item.y >> 16u) * TILE + lid.x;
    let x0 = max((item.y & 0xffffu) * TILE, t.lo.x);
    let x1 = min((item.y & 0xffffu) * TILE + TILE - 1u, t.hi.x);
    if y < t.lo.y || y > t.hi.y || x0 > x1 {
        return;
    }
    if !rt_tuned(RT_TUNE_ROW_WALK) {
        for (var x = x0; x <= x1; x++) {
            raster_pixel_wide(t, x, y);
        }
        return;
    }
    let p = pixel_centre(x0, y);
    var e0 = edge_wide(t.v1, t.v2, p);
    var e1 = edge_wide(t.v2, t.v0, p);
    var e2 = edge_wide(t.v0, t.v1, p);
    let s0 = wide_mul(t.v1.y - t.v2.y, RT_SUBPIXEL);
    let s1 = wide_mul(t.v2.y - t.v0.y, RT_SUBPIXEL);
    let s2 = wide_mul(t.v0.y - t.v1.y, RT_SUBPIXEL);
    let tl0 = is_top_left(t.v1, t.v2);
    let tl1 = is_top_left(t.v2, t.v0);
    let tl2 = is_top_left(t.v0, t.v1);
    for (var x = x0; x <= x1; x++) {
        let in0 = !wide_is_neg(e0) && (!wide_is_zero(e0) || tl0);
        let in1 = !wide_is_neg(e1) && (!wide_is_zero(e1) || tl1);
        let in2 = !wide_is_neg(e2) && (!wide_is_zero(e2) || tl2);
        if in0 && in1 && in2 {
            emit(t, vec2<u32>(x, y), wide_to_f32(e1), wide_to_f32(e2));
        }
        e0 = wide_add(e0, s0);
        e1 = wide_add(e1, s1);
        e2 = wide_add(e2, s2);
    }
}
