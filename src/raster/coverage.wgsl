// Coverage, shared by the setup pass (small triangles, binning) and the tile pass:
// the triangle record, exact edge functions with the top-left rule, the depth a
// fragment writes, and how a triangle meets a tile. cpu.rs is the reference port.

// Largest edge extent (in 1/RT_SUBPIXEL px) for which the 32-bit edge functions are exact.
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
    return vec2<i32>(i32(x), i32(y)) * RT_SUBPIXEL + vec2<i32>(RT_SUBPIXEL / 2);
}

// Depth is NDC z interpolated linearly in screen space:
// z = z0 + b1·(z1 − z0) + b2·(z2 − z0), with b_k = E_k / area.
fn emit(t: Tri, pixel: vec2<u32>, e1: f32, e2: f32) {
    let b1 = e1 * t.inv_area;
    let b2 = e2 * t.inv_area;
    let z_plane = t.z.x + b1 * (t.z.y - t.z.x) + b2 * (t.z.z - t.z.x);
    var z = z_plane;
    if !(z >= 0.0 && z <= 1.0) {
        probe_fragment(pixel, t, z_plane, PROBE_CLIPPED);
        return;
    }
    if params.depth_bits > 0u {
        // a depth buffer of N bits: z' = round(z·(2^N − 1)) / (2^N − 1)
        let levels = f32((1u << min(params.depth_bits, 24u)) - 1u);
        z = round(z * levels) / levels;
    }
    // z ≥ 0 here, so clearing the sign bit only folds −0 into +0
    let depth_bits = bitcast<u32>(z) & 0x7fffffffu;
    probe_fragment(pixel, t, z_plane, depth_bits);
    vis_write(pixel.y * params.width + pixel.x, select(depth_bits, t.order, params.visibility == RT_VISIBILITY_PAINTER), t.id + params.tri_base);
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

// Marks 16×16 tile `tile` as drawn into (see resolve.wgsl, rt_resolve_classify).
fn mark_tile(tile: vec2<u32>) {
    touched[tile_index(tile)] = 1u;
}

// Marks the 16×16 tiles of the pixels lo..hi as drawn into.
fn mark_touched(lo: vec2<u32>, hi: vec2<u32>) {
    for (var y = lo.y / TILE; y <= hi.y / TILE; y++) {
        for (var x = lo.x / TILE; x <= hi.x / TILE; x++) {
            mark_tile(vec2<u32>(x, y));
        }
    }
}

// One thread walks the bounding box of a small triangle. Coordinates are taken
// relative to v0 so that every product fits in 32 bits.
fn walk_small(t: Tri) {
    mark_touched(t.lo, t.hi);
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
    mark_touched(t.lo, t.hi);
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

// The depth bounds of the triangle's plane over the pixel centres of the rectangle
// lo..hi: (min, max), each widened by a bound of the rounding in emit(). z is linear
// in the pixel, so its extremes lie at corners; emit() evaluates the same formula
// on the same exact edge values, so its z at any pixel inside lies in the range.
fn depth_bounds(t: Tri, rect: Rect) -> vec2<f32> {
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

// The pixel centres at a rectangle's corners, in sub-pixel units.
fn corners_of(r: Rect) -> array<vec2<i32>, 4> {
    let c0 = pixel_centre(r.lo.x, r.lo.y);
    let c1 = pixel_centre(r.hi.x, r.hi.y);
    return array<vec2<i32>, 4>(c0, vec2<i32>(c1.x, c0.y), vec2<i32>(c0.x, c1.y), c1);
}

fn tile_index(tile: vec2<u32>) -> u32 {
    return tile.y * rt_tile_columns(params.width) + tile.x;
}

const TILE: u32 = RT_TILE;
const RECORD_WORDS: u32 = RT_RECORD_WORDS;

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
    // the caller's loop (tests/raster/reference.rs, full_screen_triangle_covers_every_pixel).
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

