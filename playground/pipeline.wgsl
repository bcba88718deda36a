// The pipeline, model → view → clip → NDC → viewport, and why clipping comes before the
// divide. One triangle lies on the floor, two corners ahead of the camera and its blue
// corner behind it (vertex() puts builtin:triangle's corners there: the model matrix).
//
//   view      globals.view: the camera at the origin, looking down −z
//   clip      globals.proj: (x, y, z, w) with w = −z_view, the distance ahead of the eye
//   NDC       (x, y, z)/w: only meaningful for w > 0, in front of the eye
//   viewport  x = (ndc.x·0.5 + 0.5)·W, y = (0.5 − ndc.y·0.5)·H (docs/conventions.md)
//
// Left, from above: the camera (the dot), its view frustum from the near plane (the
// white line, --near 2) outwards, and the triangle, bright where it is in front of the
// near plane and grey where it is cut away. Middle: what dividing by w without clipping
// gives: the blue corner, behind the eye (w = −1.5), lands on the wrong side of the
// picture (at the top, above the horizon), and the triangle through the three projected
// points covers sky it does not touch. Right: what the rasterizer draws, clipped (the
// blue corner and the floor nearer than 2 are gone: the straight cut at the bottom is
// the near plane).
//
// Try:  --near 0.5 (the cut moves below the picture: clipping still happens, unseen);
//       behind = 0 puts the blue corner ahead of the camera: the middle panel is then right
//       too; --view depth
//
// rastertoy: --mesh builtin:triangle --eye 0,0.6,0 --target 0,0.6,-3 --near 2 --far 20

// @panels from above | divided, not clipped | clipped

// @param behind: u32 = 1 range(0, 1)

// The triangle's corners on the floor (y = 0): red and green ahead, blue behind the eye.
fn corner(i: u32) -> vec3<f32> {
    switch i {
        case 0u: { return vec3<f32>(-1.5, 0.0, -5.0); }
        case 1u: { return vec3<f32>(1.5, 0.0, -5.0); }
        default: { return vec3<f32>(0.0, 0.0, select(-2.5, 1.5, params.behind == 1u)); }
    }
}

fn corner_color(i: u32) -> vec3<f32> {
    return vec3<f32>(f32(i == 0u), f32(i == 1u), f32(i == 2u));
}

fn vertex(in: VertexInput) -> VertexOutput {
    var out = default_vertex(in);
    let p = corner(in.index);
    out.world_position = p;
    out.clip_position = globals.view_proj * vec4<f32>(p, 1.0);
    out.normal = vec3<f32>(0.0, 1.0, 0.0);
    return out;
}

// 2D barycentrics of q in the triangle a, b, c (any winding); outside: a negative one.
fn barycentric_2d(q: vec2<f32>, a: vec2<f32>, b: vec2<f32>, c: vec2<f32>) -> vec3<f32> {
    let area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    let wa = ((b.x - q.x) * (c.y - q.y) - (b.y - q.y) * (c.x - q.x)) / area;
    let wb = ((c.x - q.x) * (a.y - q.y) - (c.y - q.y) * (a.x - q.x)) / area;
    return vec3<f32>(wa, wb, 1.0 - wa - wb);
}

fn colour_at(w: vec3<f32>) -> vec3<f32> {
    return w.x * corner_color(0u) + w.y * corner_color(1u) + w.z * corner_color(2u);
}

fn near_line(d: f32) -> bool {
    return abs(d) < 1.5;
}

// Left: the floor from above, x across and z down the panel (far at the top).
fn from_above(pixel: vec2<f32>) -> vec3<f32> {
    let scale = globals.resolution.y / 9.0;
    let q = vec2<f32>((pixel.x - globals.resolution.x * 0.5) / scale, -6.5 + pixel.y / scale);
    var c = vec3<f32>(0.1, 0.11, 0.13);
    let eye = globals.eye.xz;
    // ahead of the eye is −z; the frustum's sides have |x| = t·(−z), t = tan(half fov across)
    let t = 1.0 / globals.proj[0][0];
    let ahead = eye.y - q.y;
    let w = barycentric_2d(q, corner(0u).xz, corner(1u).xz, corner(2u).xz);
    if min(w.x, min(w.y, w.z)) >= 0.0 {
        c = select(vec3<f32>(0.35), colour_at(w), ahead > globals.near);
    }
    let side = abs(abs(q.x - eye.x) - t * ahead) * scale;
    if ahead > 0.0 && side < 1.2 {
        c = vec3<f32>(0.7);
    }
    if near_line((ahead - globals.near) * scale) {
        c = select(vec3<f32>(0.45), vec3<f32>(1.0), abs(q.x - eye.x) <= t * ahead);
    }
    if length(q - eye) * scale < 5.0 {
        c = vec3<f32>(1.0, 1.0, 0.3);
    }
    return c;
}

// Middle: each corner divided by its w (behind the eye too) and the viewport applied, then
// the 2D triangle through the three points filled with the corners' colours.
fn divided(pixel: vec2<f32>) -> vec3<f32> {
    var s: array<vec2<f32>, 3>;
    for (var i = 0u; i < 3u; i++) {
        let clip = globals.view_proj * vec4<f32>(corner(i), 1.0);
        let ndc = clip.xy / clip.w;
        s[i] = vec2<f32>((ndc.x * 0.5 + 0.5) * globals.resolution.x, (0.5 - ndc.y * 0.5) * globals.resolution.y);
    }
    var c = default_background(pixel).rgb;
    let w = barycentric_2d(pixel, s[0], s[1], s[2]);
    if min(w.x, min(w.y, w.z)) >= 0.0 {
        c = colour_at(w);
    }
    for (var i = 0u; i < 3u; i++) {
        let d = length(pixel - s[i]);
        if d > 5.0 && d < 8.0 {
            c = vec3<f32>(1.0);
        }
    }
    return c;
}

fn fragment(in: Fragment) -> vec4<f32> {
    switch globals.panel {
        case 0u: { return vec4<f32>(from_above(in.pixel), 1.0); }
        case 1u: { return vec4<f32>(divided(in.pixel), 1.0); }
        default: { return vec4<f32>(in.color.rgb, 1.0); }
    }
}

fn background(pixel: vec2<f32>) -> vec4<f32> {
    switch globals.panel {
        case 0u: { return vec4<f32>(from_above(pixel), 1.0); }
        case 1u: { return vec4<f32>(divided(pixel), 1.0); }
        default: { return default_background(pixel); }
    }
}
