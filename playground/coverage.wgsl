// The coverage test and the fill rule, up close. Two triangles share the diagonal of a
// square 8 pixels wide (builtin:plane:1, placed in screen space by vertex()), and the
// picture is that square magnified: each cell is one pixel of the real render, coloured
// by the triangle the rasterizer gave it (orange 0, blue 1, grey none), with its sample
// point, the pixel centre (x + 0.5, y + 0.5), as a dot, and the triangles' edges drawn.
//
// A pixel is covered when its centre is inside the triangle. Here the corners sit on
// pixel centres, so whole rows and columns of centres lie exactly on an edge, and the
// top-left rule decides: a centre on a top edge (horizontal, inside below) or a left
// edge belongs to the triangle; on a bottom or right edge it does not. So the square
// covers 8 × 8 = 64 pixels, not 9 × 9 (its top row and left column in, its bottom row and
// right column out), and each of the 7 centres on the shared diagonal goes to exactly one
// of the two triangles, the blue one, for which the diagonal is a left edge (for the
// orange one it is a right edge): no gap, no pixel drawn twice. Measured: 36 orange, 28
// blue (--view triangle-id).
//
// Try:  shift_x, shift_y move the square by a fraction of a pixel: off the centres, no
//       centre lies on an edge and the rule has nothing to decide (shift_x = 0.3 or
//       shift_y = 0.5: still 64 pixels, 36 and 28); cells (how many pixels the picture
//       is tall)
//       --view triangle-id for the real picture, 8 pixels wide in the middle
//
// rastertoy: --mesh builtin:plane:1

// @param cells: f32 = 14.0 range(10, 40)
// @param shift_x: f32 = 0.0 range(0, 1)
// @param shift_y: f32 = 0.0 range(0, 1)

// Where a corner of the plane (x, z = ±1) lands, in pixels: 4 pixels either side of the
// pixel centre nearest the screen's middle, moved by the shift.
fn corner(p: vec3<f32>) -> vec2<f32> {
    let middle = floor(globals.resolution * 0.5) + 0.5;
    return middle + vec2<f32>(p.x, p.z) * 4.0 + vec2<f32>(params.shift_x, params.shift_y);
}

fn vertex(in: VertexInput) -> VertexOutput {
    var out = default_vertex(in);
    let px = corner(in.position);
    // screen x = (ndc.x·0.5 + 0.5)·W, screen y = (0.5 − ndc.y·0.5)·H (docs/conventions.md)
    let ndc = vec2<f32>(px.x / globals.resolution.x * 2.0 - 1.0, 1.0 - px.y / globals.resolution.y * 2.0);
    out.clip_position = vec4<f32>(ndc, 0.5, 1.0);
    return out;
}

fn fragment(in: Fragment) -> vec4<f32> {
    return select(vec4<f32>(0.95, 0.55, 0.2, 1.0), vec4<f32>(0.25, 0.5, 0.95, 1.0), in.triangle_id == 1u);
}

// Distance from q to the segment a–b.
fn to_segment(q: vec2<f32>, a: vec2<f32>, b: vec2<f32>) -> f32 {
    let t = clamp(dot(q - a, b - a) / dot(b - a, b - a), 0.0, 1.0);
    return length(q - (a + t * (b - a)));
}

fn image(p: Pass) -> vec4<f32> {
    // the point of the real render under this pixel of the magnified one: `cells` pixels
    // of it fill the picture's height
    let zoom = globals.resolution.y / params.cells;
    let middle = floor(globals.resolution * 0.5) + 0.5;
    let q = middle + (p.pixel - globals.resolution * 0.5) / zoom;
    let cell = vec2<i32>(floor(q));
    let s = scene_at(cell);
    var c = select(vec3<f32>(0.22, 0.22, 0.25), s.color.rgb, s.covered);
    // the pixel grid
    let f = fract(q);
    let grid = min(min(f.x, 1.0 - f.x), min(f.y, 1.0 - f.y)) * zoom;
    if grid < max(0.5, 0.018 * zoom) {
        c = c * 0.55;
    }
    // the sample point: filled where covered, a ring where not
    let d = length(f - 0.5) * zoom;
    if d < 0.1 * zoom && (s.covered || d > 0.0625 * zoom) {
        c = select(vec3<f32>(0.05), vec3<f32>(1.0), s.covered);
    }
    // the triangles' edges (plane:1's corners: 0 (−1,−1), 1 (1,−1), 2 (−1,1), 3 (1,1))
    let v0 = corner(vec3<f32>(-1.0, 0.0, -1.0));
    let v1 = corner(vec3<f32>(1.0, 0.0, -1.0));
    let v2 = corner(vec3<f32>(-1.0, 0.0, 1.0));
    let v3 = corner(vec3<f32>(1.0, 0.0, 1.0));
    let outline = min(min(to_segment(q, v0, v1), to_segment(q, v0, v2)), min(to_segment(q, v1, v3), to_segment(q, v2, v3)));
    let line = max(0.75, 0.035 * zoom);
    if outline * zoom < line {
        c = vec3<f32>(0.0);
    }
    if to_segment(q, v1, v2) * zoom < line {
        c = vec3<f32>(1.0, 1.0, 0.3);
    }
    return vec4<f32>(c, 1.0);
}
