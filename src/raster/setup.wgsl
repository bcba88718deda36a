// The setup pass: clip, cull and snap each triangle, walk the small ones in their own
// thread and bin the large ones to 16×16 tiles for the tile pass (tiles.wgsl).

// Large triangles go to a record and one work item per touched 16×16 tile. If the
// buffers are full, the thread walks the triangle itself: slower, never wrong.
fn bin_large(t: Tri) {
    let t0 = t.lo / TILE;
    let t1 = t.hi / TILE;
    let r = atomicAdd(&counts[RT_COUNT_RECORDS], 1u);
    if r < params.record_capacity {
        store_record(r, t);
        var overflow = false;
        for (var y = t0.y; y <= t1.y; y++) {
            for (var x = t0.x; x <= t1.x; x++) {
                let tile = vec2<u32>(x, y);
                var cover = TILE_PARTIAL;
                if rt_tuned(RT_TUNE_TILE_CULL) || rt_tuned(RT_TUNE_HI_Z) {
                    cover = tile_coverage(t, tile);
                }
                if rt_tuned(RT_TUNE_TILE_CULL) && cover == TILE_NONE {
                    continue;
                }
                if rt_tuned(RT_TUNE_HI_Z) && cover == TILE_FULL {
                    hiz_register(t, tile);
                }
                let i = atomicAdd(&counts[RT_COUNT_ITEMS], 1u);
                if i < params.item_capacity {
                    mark_tile(tile);
                    items[i] = vec2<u32>(r, tile.x | (tile.y << 16u));
                } else {
                    overflow = true;
                }
            }
        }
        if !overflow {
            return;
        }
    }
    // out of room: walk the whole triangle here (writes are idempotent, so the tiles
    // that did get items are harmless)
    walk_wide(t);
}

struct Screen {
    xy: vec2<i32>,
    z: f32,
}

// Screen x = (ndc.x·0.5 + 0.5)·W, screen y = (0.5 − ndc.y·0.5)·H, snapped to 1/RT_SUBPIXEL px,
// of the whole image (W×H); a tile of a poster then moves it by its origin, in whole
// pixels, so that a tile's pixels are exactly those of the whole image.
fn project(c: vec4<f32>) -> Screen {
    let ndc = c.xyz / c.w;
    let full = rt_full_size(params);
    let sx = (ndc.x * 0.5 + 0.5) * f32(full.x);
    let sy = (0.5 - ndc.y * 0.5) * f32(full.y);
    var s: Screen;
    let origin = vec2<i32>(i32(params.crop_x), i32(params.crop_y)) * RT_SUBPIXEL;
    let steps = f32(RT_SUBPIXEL);
    s.xy = vec2<i32>(i32(floor(sx * steps + 0.5)), i32(floor(sy * steps + 0.5))) - origin;
    s.z = ndc.z;
    return s;
}

struct Setup {
    t: Tri,
    // false: nothing to draw (degenerate, culled, or off screen)
    draw: bool,
    // walked by the setup thread, else binned to tiles
    small: bool,
}

fn triangle_of(s0: Screen, s1: Screen, s2: Screen, id: u32, order: u32) -> Setup {
    var s: Setup;
    s.draw = false;
    let a = s1.xy - s0.xy;
    let b = s2.xy - s0.xy;
    // twice the signed area; negative is counter-clockwise in NDC, a front face
    let area = wide_sub(wide_mul(a.x, b.y), wide_mul(b.x, a.y));
    if wide_is_zero(area) {
        return s;
    }
    let front = wide_is_neg(area);
    if (params.cull == RT_CULL_BACK && !front) || (params.cull == RT_CULL_FRONT && front) {
        return s;
    }
    var t: Tri;
    t.id = id;
    t.order = order;
    t.v0 = s0.xy;
    if front {
        t.v1 = s2.xy;
        t.v2 = s1.xy;
        t.z = vec3<f32>(s0.z, s2.z, s1.z);
    } else {
        t.v1 = s1.xy;
        t.v2 = s2.xy;
        t.z = vec3<f32>(s0.z, s1.z, s2.z);
    }
    let abs_area = select(area, wide_neg(area), front);
    t.inv_area = 1.0 / wide_to_f32(abs_area);
    let mn = min(min(t.v0, t.v1), t.v2);
    let mx = max(max(t.v0, t.v1), t.v2);
    // pixels whose centre X·S + S/2 lies in [mn, mx] (S = RT_SUBPIXEL)
    let half = vec2<i32>(RT_SUBPIXEL / 2);
    let plo = max((mn + half - vec2<i32>(1)) >> vec2<u32>(RT_SUBPIXEL_BITS), vec2<i32>(0));
    let phi = min((mx - half) >> vec2<u32>(RT_SUBPIXEL_BITS), vec2<i32>(i32(params.width) - 1, i32(params.height) - 1));
    if plo.x > phi.x || plo.y > phi.y {
        return s;
    }
    t.lo = vec2<u32>(plo);
    t.hi = vec2<u32>(phi);
    let extent = mx - mn;
    let pixels = (t.hi.x - t.lo.x + 1u) * (t.hi.y - t.lo.y + 1u);
    s.t = t;
    s.draw = true;
    s.small = extent.x <= SMALL_EXTENT && extent.y <= SMALL_EXTENT && pixels <= params.small_area;
    return s;
}

fn raster_triangle(s0: Screen, s1: Screen, s2: Screen, id: u32, order: u32) {
    let s = triangle_of(s0, s1, s2, id, order);
    if !s.draw {
        return;
    }
    if s.small {
        walk_small(s.t);
    } else {
        bin_large(s.t);
    }
}

fn plane_distance(plane: u32, c: vec4<f32>) -> f32 {
    switch plane {
        case 0u: { return c.z; }
        case 1u: { return RT_GUARD * c.w - c.x; }
        case 2u: { return RT_GUARD * c.w + c.x; }
        case 3u: { return RT_GUARD * c.w - c.y; }
        default: { return RT_GUARD * c.w + c.y; }
    }
}

// Lexicographic order, so that both triangles sharing an edge compute the very
// same intersection point (watertight clipping).
fn before(a: vec4<f32>, b: vec4<f32>) -> bool {
    if a.x != b.x { return a.x < b.x; }
    if a.y != b.y { return a.y < b.y; }
    if a.z != b.z { return a.z < b.z; }
    return a.w < b.w;
}

fn intersect(a: vec4<f32>, b: vec4<f32>, da: f32, db: f32) -> vec4<f32> {
    if before(b, a) {
        return b + (a - b) * (db / (db - da));
    }
    return a + (b - a) * (da / (da - db));
}

fn finite(c: vec4<f32>) -> bool {
    return all(abs(c) < vec4<f32>(1e30));
}

struct Clip {
    c0: vec4<f32>,
    c1: vec4<f32>,
    c2: vec4<f32>,
    // the painter sorts by the centroid's view depth; geometry behind the eye counts as 0
    order: u32,
    // false: nothing of it can be seen
    visible: bool,
    // within the near plane and the guard band: no clipping needed
    inside: bool,
}

fn clip_of(tri: u32) -> Clip {
    var k: Clip;
    k.c0 = vertices[indices[3u * tri + 0u]].clip;
    k.c1 = vertices[indices[3u * tri + 1u]].clip;
    k.c2 = vertices[indices[3u * tri + 2u]].clip;
    let c0 = k.c0;
    let c1 = k.c1;
    let c2 = k.c2;
    // not finite, or all three outside one frustum plane: nothing to draw
    k.visible = finite(c0) && finite(c1) && finite(c2)
        && !((c0.x > c0.w && c1.x > c1.w && c2.x > c2.w) || (c0.x < -c0.w && c1.x < -c1.w && c2.x < -c2.w)
        || (c0.y > c0.w && c1.y > c1.w && c2.y > c2.w) || (c0.y < -c0.w && c1.y < -c1.w && c2.y < -c2.w)
        || (c0.z < 0.0 && c1.z < 0.0 && c2.z < 0.0) || (c0.z > c0.w && c1.z > c1.w && c2.z > c2.w));
    k.order = bitcast<u32>(max((c0.w + c1.w + c2.w) / 3.0, 0.0));
    var inside = true;
    for (var p = 0u; p < 5u; p++) {
        inside = inside && plane_distance(p, c0) >= 0.0 && plane_distance(p, c1) >= 0.0 && plane_distance(p, c2) >= 0.0;
    }
    k.inside = inside;
    return k;
}

// The setup pass's own path (when split): a small triangle that needs no clipping
// is walked here; any other is listed for setup_deferred. lavapipe runs every branch
// for each batch of lanes, masked, so keeping the clipper and the binning out of this
// entry point saves their cost on the batches that need neither.
fn setup_small(tri: u32) {
    let k = clip_of(tri);
    if !k.visible {
        return;
    }
    if !k.inside {
        deferred[atomicAdd(&counts[RT_COUNT_DEFERRED], 1u)] = tri;
        return;
    }
    let s = triangle_of(project(k.c0), project(k.c1), project(k.c2), tri, k.order);
    if !s.draw {
        return;
    }
    if s.small {
        walk_small(s.t);
    } else {
        deferred[atomicAdd(&counts[RT_COUNT_DEFERRED], 1u)] = tri;
    }
}

fn setup_triangle(tri: u32) {
    let k = clip_of(tri);
    if !k.visible {
        return;
    }
    let c0 = k.c0;
    let c1 = k.c1;
    let c2 = k.c2;
    let order = k.order;
    if k.inside {
        raster_triangle(project(c0), project(c1), project(c2), tri, order);
        return;
    }
    // Sutherland–Hodgman against the near plane and the guard band, in homogeneous space.
    var poly: array<vec4<f32>, 8>;
    var n = 3u;
    poly[0] = c0;
    poly[1] = c1;
    poly[2] = c2;
    for (var p = 0u; p < 5u; p++) {
        var out: array<vec4<f32>, 8>;
        var m = 0u;
        for (var i = 0u; i < n; i++) {
            let a = poly[i];
            let b = poly[(i + 1u) % n];
            let da = plane_distance(p, a);
            let db = plane_distance(p, b);
            if da >= 0.0 {
                out[m] = a;
                m++;
            }
            if (da >= 0.0) != (db >= 0.0) {
                out[m] = intersect(a, b, da, db);
                m++;
            }
        }
        poly = out;
        n = m;
        if n < 3u {
            return;
        }
    }
    for (var i = 0u; i < n; i++) {
        if !(poly[i].w > 0.0) {
            return;
        }
    }
    let s0 = project(poly[0]);
    var s1 = project(poly[1]);
    for (var i = 2u; i < n; i++) {
        let s2 = project(poly[i]);
        raster_triangle(s0, s1, s2, tri, order);
        s1 = s2;
    }
}

// The setup pass, split: small unclipped triangles here, the others listed.
@compute @workgroup_size(64)
fn setup(@builtin(global_invocation_id) gid: vec3<u32>) {
    let tri = gid.y * RT_DISPATCH_ROW + gid.x;
    if tri >= params.triangle_count {
        return;
    }
    setup_small(tri);
}

// The listed triangles: clipping, then walking or binning.
@compute @workgroup_size(64)
fn setup_deferred(@builtin(workgroup_id) wg: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>,
                  @builtin(local_invocation_id) lid: vec3<u32>) {
    let index = (wg.y * groups.x + wg.x) * 64u + lid.x;
    if index >= atomicLoad(&counts[RT_COUNT_DEFERRED]) {
        return;
    }
    setup_triangle(deferred[index]);
}

// The setup pass in one (Tuning::split_setup off): every triangle's whole setup.
@compute @workgroup_size(64)
fn setup_all(@builtin(global_invocation_id) gid: vec3<u32>) {
    let tri = gid.y * RT_DISPATCH_ROW + gid.x;
    if tri >= params.triangle_count {
        return;
    }
    setup_triangle(tri);
}

