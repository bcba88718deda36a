// Triangle setup and coverage, shared by the setup pass (small triangles) and the
// tile pass (binned large triangles). cpu.rs is the reference port of this file.

@group(0) @binding(0) var<uniform> params: RtParams;
@group(0) @binding(1) var<storage, read> vertices: array<RtVertexRecord>;
@group(0) @binding(2) var<storage, read> indices: array<u32>;
// binding 3 is the visibility buffer, declared by the visibility snippet
@group(0) @binding(4) var<storage, read_write> records: array<u32>;
@group(0) @binding(5) var<storage, read_write> items: array<vec2<u32>>;
// [0] records reserved, [1] tile items reserved, [2] tile items skipped by hierarchical
// z, [3] tile items it kept, [4] triangles listed for setup_deferred
@group(0) @binding(6) var<storage, read_write> counts: array<atomic<u32>, 8>;
// Hierarchical z, one word per 16×16 tile: an upper bound of the depth that every
// pixel of the tile ends with, as !bits(z) so that a cleared (zero) word means none.
@group(0) @binding(7) var<storage, read_write> hiz: array<atomic<u32>>;
// The tile items that hierarchical z keeps ([3] of counts), for the tile pass.
@group(0) @binding(8) var<storage, read_write> live_items: array<vec2<u32>>;
// The triangles that the split setup pass leaves to setup_deferred ([4] of counts).
@group(0) @binding(9) var<storage, read_write> deferred: array<u32>;

const SUBPIXEL: f32 = 256.0;
// Guard band in NDC units: geometry beyond |x|,|y| > GUARD·w is clipped, which
// keeps snapped coordinates below 2^27 for targets up to 16384 pixels wide.
const GUARD: f32 = 32.0;
const TILE: u32 = 16u;
const RECORD_WORDS: u32 = 16u;
// Largest edge extent (in 1/256 px) for which the 32-bit edge functions are exact.
const SMALL_EXTENT: i32 = 16384;

struct Tri {
    v0: vec2<i32>,
    v1: vec2<i32>,
    v2: vec2<i32>,
    z: vec3<f32>,
    inv_area: f32,
    lo: vec2<u32>,
    hi: vec2<u32>,
    id: u32,
    // painter's order: f32 bits of the centroid's view depth (clip w)
    order: u32,
}

// Top-left rule (Direct3D) in y-down screen space for an edge a→b of a
// triangle with positive area: a top edge is horizontal with the interior
// below it (dy == 0, dx > 0), a left edge goes up (dy < 0).
fn is_top_left(a: vec2<i32>, b: vec2<i32>) -> bool {
    let d = b - a;
    return d.y < 0 || (d.y == 0 && d.x > 0);
}

// E_ab(p) = (b.x − a.x)(p.y − a.y) − (b.y − a.y)(p.x − a.x), exact in 32 bits for small triangles
fn edge_small(a: vec2<i32>, b: vec2<i32>, p: vec2<i32>) -> i32 {
    return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
}

fn edge_wide(a: vec2<i32>, b: vec2<i32>, p: vec2<i32>) -> Wide {
    return wide_sub(wide_mul(b.x - a.x, p.y - a.y), wide_mul(b.y - a.y, p.x - a.x));
}

fn pixel_centre(x: u32, y: u32) -> vec2<i32> {
    return vec2<i32>(i32(x) * 256 + 128, i32(y) * 256 + 128);
}

// Depth is NDC z interpolated linearly in screen space:
// z = z0 + b1·(z1 − z0) + b2·(z2 − z0), with b_k = E_k / area.
fn emit(t: Tri, pixel: vec2<u32>, e1: f32, e2: f32) {
    let b1 = e1 * t.inv_area;
    let b2 = e2 * t.inv_area;
    var z = t.z.x + b1 * (t.z.y - t.z.x) + b2 * (t.z.z - t.z.x);
    if !(z >= 0.0 && z <= 1.0) {
        return;
    }
    if params.depth_bits > 0u {
        // a depth buffer of N bits: z' = round(z·(2^N − 1)) / (2^N − 1)
        let levels = f32((1u << min(params.depth_bits, 24u)) - 1u);
        z = round(z * levels) / levels;
    }
    // z ≥ 0 here, so clearing the sign bit only folds −0 into +0
    let depth_bits = bitcast<u32>(z) & 0x7fffffffu;
    vis_write(pixel.y * params.width + pixel.x, select(depth_bits, t.order, params.visibility == 1u), t.id);
}

fn raster_pixel_wide(t: Tri, x: u32, y: u32) {
    let p = pixel_centre(x, y);
    let e0 = edge_wide(t.v1, t.v2, p);
    let e1 = edge_wide(t.v2, t.v0, p);
    let e2 = edge_wide(t.v0, t.v1, p);
    let in0 = !wide_is_neg(e0) && (!wide_is_zero(e0) || is_top_left(t.v1, t.v2));
    let in1 = !wide_is_neg(e1) && (!wide_is_zero(e1) || is_top_left(t.v2, t.v0));
    let in2 = !wide_is_neg(e2) && (!wide_is_zero(e2) || is_top_left(t.v0, t.v1));
    if in0 && in1 && in2 {
        emit(t, vec2<u32>(x, y), wide_to_f32(e1), wide_to_f32(e2));
    }
}

// One thread walks the bounding box of a small triangle. Coordinates are taken
// relative to v0 so that every product fits in 32 bits.
fn walk_small(t: Tri) {
    let r1 = t.v1 - t.v0;
    let r2 = t.v2 - t.v0;
    let r0 = vec2<i32>(0, 0);
    let tl0 = is_top_left(r1, r2);
    let tl1 = is_top_left(r2, r0);
    let tl2 = is_top_left(r0, r1);
    for (var y = t.lo.y; y <= t.hi.y; y++) {
        for (var x = t.lo.x; x <= t.hi.x; x++) {
            let p = pixel_centre(x, y) - t.v0;
            let e0 = edge_small(r1, r2, p);
            let e1 = edge_small(r2, r0, p);
            let e2 = edge_small(r0, r1, p);
            if (e0 > 0 || (e0 == 0 && tl0)) && (e1 > 0 || (e1 == 0 && tl1)) && (e2 > 0 || (e2 == 0 && tl2)) {
                emit(t, vec2<u32>(x, y), f32(e1), f32(e2));
            }
        }
    }
}

fn walk_wide(t: Tri) {
    for (var y = t.lo.y; y <= t.hi.y; y++) {
        for (var x = t.lo.x; x <= t.hi.x; x++) {
            raster_pixel_wide(t, x, y);
        }
    }
}

fn store_record(r: u32, t: Tri) {
    let o = r * RECORD_WORDS;
    records[o + 0u] = bitcast<u32>(t.v0.x);
    records[o + 1u] = bitcast<u32>(t.v0.y);
    records[o + 2u] = bitcast<u32>(t.v1.x);
    records[o + 3u] = bitcast<u32>(t.v1.y);
    records[o + 4u] = bitcast<u32>(t.v2.x);
    records[o + 5u] = bitcast<u32>(t.v2.y);
    records[o + 6u] = bitcast<u32>(t.z.x);
    records[o + 7u] = bitcast<u32>(t.z.y);
    records[o + 8u] = bitcast<u32>(t.z.z);
    records[o + 9u] = bitcast<u32>(t.inv_area);
    records[o + 10u] = t.lo.x | (t.lo.y << 16u);
    records[o + 11u] = t.hi.x | (t.hi.y << 16u);
    records[o + 12u] = t.id;
    records[o + 13u] = t.order;
}

fn load_record(r: u32) -> Tri {
    let o = r * RECORD_WORDS;
    var t: Tri;
    t.v0 = vec2<i32>(bitcast<i32>(records[o + 0u]), bitcast<i32>(records[o + 1u]));
    t.v1 = vec2<i32>(bitcast<i32>(records[o + 2u]), bitcast<i32>(records[o + 3u]));
    t.v2 = vec2<i32>(bitcast<i32>(records[o + 4u]), bitcast<i32>(records[o + 5u]));
    t.z = vec3<f32>(bitcast<f32>(records[o + 6u]), bitcast<f32>(records[o + 7u]), bitcast<f32>(records[o + 8u]));
    t.inv_area = bitcast<f32>(records[o + 9u]);
    let lo = records[o + 10u];
    let hi = records[o + 11u];
    t.lo = vec2<u32>(lo & 0xffffu, lo >> 16u);
    t.hi = vec2<u32>(hi & 0xffffu, hi >> 16u);
    t.id = records[o + 12u];
    t.order = records[o + 13u];
    return t;
}

// The depth range of the triangle's plane over the pixel centres of the rectangle
// lo..hi: (min, max), each widened by a bound of the rounding in emit(). z is linear
// in the pixel, so its extremes lie at corners; emit() evaluates the same formula
// on the same exact edge values, so its z at any pixel inside lies in the range.
fn depth_range(t: Tri, rect: Rect) -> vec2<f32> {
    let corners = corners_of(rect);
    var r = vec2<f32>(3.0e38, -3.0e38);
    var err = 0.0;
    for (var c = 0; c < 4; c++) {
        let d1 = wide_to_f32(edge_wide(t.v2, t.v0, corners[c])) * t.inv_area * (t.z.y - t.z.x);
        let d2 = wide_to_f32(edge_wide(t.v0, t.v1, corners[c])) * t.inv_area * (t.z.z - t.z.x);
        let z = t.z.x + d1 + d2;
        r = vec2<f32>(min(r.x, z), max(r.y, z));
        // a few ulps of the terms, with a wide margin
        err = max(err, 4e-6 * (1.0 + abs(t.z.x) + abs(d1) + abs(d2)));
    }
    return r + vec2<f32>(-2.0 * err, 2.0 * err);
}

// A rectangle of pixels, lo..hi inclusive.
struct Rect {
    lo: vec2<u32>,
    hi: vec2<u32>,
}

// The pixels of a tile that lie on the screen.
fn tile_rect(tile: vec2<u32>) -> Rect {
    let lo = tile * TILE;
    return Rect(lo, min(lo + vec2<u32>(TILE - 1u), vec2<u32>(params.width - 1u, params.height - 1u)));
}

// The pixels of a tile within a triangle's bounding box (the box lies on the screen).
fn item_rect(t: Tri, tile: vec2<u32>) -> Rect {
    let lo = tile * TILE;
    return Rect(max(lo, t.lo), min(lo + vec2<u32>(TILE - 1u), t.hi));
}

// The pixel centres at a rectangle's corners, in 1/256 px.
fn corners_of(r: Rect) -> array<vec2<i32>, 4> {
    let c0 = pixel_centre(r.lo.x, r.lo.y);
    let c1 = pixel_centre(r.hi.x, r.hi.y);
    return array<vec2<i32>, 4>(c0, vec2<i32>(c1.x, c0.y), vec2<i32>(c0.x, c1.y), c1);
}

fn tile_index(tile: vec2<u32>) -> u32 {
    return tile.y * ((params.width + TILE - 1u) / TILE) + tile.x;
}

// A triangle that covers all of a tile's pixels, at depths within [0, 1], bounds the
// depth each of them ends with by its own maximum there, whatever else is drawn.
fn hiz_register(t: Tri, tile: vec2<u32>) {
    let range = depth_range(t, tile_rect(tile));
    if range.x >= 0.0 && range.y <= 1.0 {
        atomicMax(&hiz[tile_index(tile)], ~bitcast<u32>(range.y));
    }
}

const TILE_NONE: u32 = 0u;
const TILE_PARTIAL: u32 = 1u;
const TILE_FULL: u32 = 2u;

// How a large triangle meets a tile, from its edge functions at the corners of the
// tile's pixels within the bounding box (each E is linear, so its extremes over them
// lie at corners): none when they all lie strictly outside one edge; full when they
// all pass the in-test of every edge and the box holds the whole tile (up to the
// screen's edge), so that every pixel of the tile is covered (the triangle is convex).
fn tile_coverage(t: Tri, tile: vec2<u32>) -> u32 {
    let rect = item_rect(t, tile);
    let corners = corners_of(rect);
    let a = array<vec2<i32>, 3>(t.v1, t.v2, t.v0);
    let b = array<vec2<i32>, 3>(t.v2, t.v0, t.v1);
    // No early return from inside the loops: lavapipe (Mesa 22.3) then loses lanes of
    // the caller's loop (tests/raster.rs, full_screen_triangle_covers_every_pixel).
    var touches = true;
    var inside = true;
    for (var k = 0; k < 3; k++) {
        let tl = is_top_left(a[k], b[k]);
        var outside = true;
        for (var c = 0; c < 4; c++) {
            let e = edge_wide(a[k], b[k], corners[c]);
            outside = outside && wide_is_neg(e);
            inside = inside && !wide_is_neg(e) && (!wide_is_zero(e) || tl);
        }
        touches = touches && !outside;
    }
    let whole_tile = tile_rect(tile);
    let whole = all(rect.lo == whole_tile.lo) && all(rect.hi == whole_tile.hi);
    return select(select(TILE_NONE, TILE_PARTIAL, touches), TILE_FULL, inside && whole);
}

// Large triangles go to a record and one work item per touched 16×16 tile. If the
// buffers are full, the thread walks the triangle itself: slower, never wrong.
fn bin_large(t: Tri) {
    let t0 = t.lo / TILE;
    let t1 = t.hi / TILE;
    let r = atomicAdd(&counts[0], 1u);
    if r < params.record_capacity {
        store_record(r, t);
        var overflow = false;
        for (var y = t0.y; y <= t1.y; y++) {
            for (var x = t0.x; x <= t1.x; x++) {
                let tile = vec2<u32>(x, y);
                var cover = TILE_PARTIAL;
                if params.tile_cull == 1u || params.hiz == 1u {
                    cover = tile_coverage(t, tile);
                }
                if params.tile_cull == 1u && cover == TILE_NONE {
                    continue;
                }
                if params.hiz == 1u && cover == TILE_FULL {
                    hiz_register(t, tile);
                }
                let i = atomicAdd(&counts[1], 1u);
                if i < params.item_capacity {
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

// Screen x = (ndc.x·0.5 + 0.5)·W, screen y = (0.5 − ndc.y·0.5)·H, snapped to 1/256 px.
fn project(c: vec4<f32>) -> Screen {
    let ndc = c.xyz / c.w;
    let sx = (ndc.x * 0.5 + 0.5) * f32(params.width);
    let sy = (0.5 - ndc.y * 0.5) * f32(params.height);
    var s: Screen;
    s.xy = vec2<i32>(i32(floor(sx * SUBPIXEL + 0.5)), i32(floor(sy * SUBPIXEL + 0.5)));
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
    if (params.cull == 1u && !front) || (params.cull == 2u && front) {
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
    // pixels whose centre X·256+128 lies in [mn, mx]
    let plo = max((mn + vec2<i32>(127)) >> vec2<u32>(8u), vec2<i32>(0));
    let phi = min((mx - vec2<i32>(128)) >> vec2<u32>(8u), vec2<i32>(i32(params.width) - 1, i32(params.height) - 1));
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
        case 1u: { return GUARD * c.w - c.x; }
        case 2u: { return GUARD * c.w + c.x; }
        case 3u: { return GUARD * c.w - c.y; }
        default: { return GUARD * c.w + c.y; }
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
        deferred[atomicAdd(&counts[4], 1u)] = tri;
        return;
    }
    let s = triangle_of(project(k.c0), project(k.c1), project(k.c2), tri, k.order);
    if !s.draw {
        return;
    }
    if s.small {
        walk_small(s.t);
    } else {
        deferred[atomicAdd(&counts[4], 1u)] = tri;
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
    if index >= atomicLoad(&counts[4]) {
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

// Hierarchical z, between binning and the tile pass (which then reads live_items):
// one thread per tile item keeps it unless the whole item lies behind what its tile
// is known to end with. The bounds are final here: all binning is done.
@compute @workgroup_size(64)
fn hiz_cull(@builtin(workgroup_id) wg: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>,
            @builtin(local_invocation_id) lid: vec3<u32>) {
    let index = (wg.y * groups.x + wg.x) * 64u + lid.x;
    if index >= min(atomicLoad(&counts[1]), params.item_capacity) {
        return;
    }
    let item = items[index];
    let t = load_record(item.x);
    let tile = vec2<u32>(item.y & 0xffffu, item.y >> 16u);
    let bound = atomicLoad(&hiz[tile_index(tile)]);
    if bound != 0u && depth_range(t, item_rect(t, tile)).x > bitcast<f32>(~bound) {
        atomicAdd(&counts[2], 1u);
    } else {
        live_items[atomicAdd(&counts[3], 1u)] = item;
    }
}

// One thread per row of a 16×16 tile. With row stepping the edge functions are
// evaluated once at the row's first pixel and then stepped by dE/dx = −(b.y − a.y)·256,
// an exact 64-bit add per pixel, instead of two emulated multiplies per edge and pixel;
// the values, and so the picture, are the same.
@compute @workgroup_size(16)
fn raster_tiles(@builtin(workgroup_id) wg: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>,
                @builtin(local_invocation_id) lid: vec3<u32>) {
    let index = wg.y * groups.x + wg.x;
    let count = select(atomicLoad(&counts[1]), atomicLoad(&counts[3]), params.hiz == 1u);
    if index >= min(count, params.item_capacity) {
        return;
    }
    var item: vec2<u32>;
    if params.hiz == 1u {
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
    if params.row_walk == 0u {
        for (var x = x0; x <= x1; x++) {
            raster_pixel_wide(t, x, y);
        }
        return;
    }
    let p = pixel_centre(x0, y);
    var e0 = edge_wide(t.v1, t.v2, p);
    var e1 = edge_wide(t.v2, t.v0, p);
    var e2 = edge_wide(t.v0, t.v1, p);
    let s0 = wide_mul(t.v1.y - t.v2.y, 256);
    let s1 = wide_mul(t.v2.y - t.v0.y, 256);
    let s2 = wide_mul(t.v0.y - t.v1.y, 256);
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
