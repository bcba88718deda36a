// Conway's Game of Life in a buffer pass, shown on the mesh as a texture.
//
// Buffer A keeps a 64×64 grid of cells in its top-left pixels (r: alive, g: 1 once
// seeded, b: a glow that fades after a cell dies) from frame to frame. Each frame
// buffer_a reads the previous frame's grid and applies the rules: a live cell with 2
// or 3 live neighbours lives on, a dead cell with exactly 3 is born, every other cell
// is dead. The grid wraps at its edges, like the torus it is drawn on: image() reads
// the scene's uv at each pixel and looks the cell up there (the grid twice round the
// ring, so that its cells are about square), and the pattern runs on without a seam. A cleared buffer (the first frame, R, a resize) is seeded
// again: the same soup of random cells every time, and a glider at the top-left. (The
// grid lives in the buffer's top-left 64×64 pixels: the screen must be at least that.)
//
// Try:  Shift + drag over the mesh (a plain drag turns the camera, and paints too): you
//       paint live cells where the pointer touches the surface (scene_at() gives the uv
//       under the mouse)
//       R for a new start; --mesh builtin:cube (each face shows the whole grid)
//       `soup` for a denser or sparser start
//
// rastertoy: --mesh builtin:torus:64 --eye 0,2.6,2.2

// @param soup: f32 = 0.35 range(0, 1)

const GRID: i32 = 64;

// A cell of the previous frame's grid, wrapped around its edges.
fn cell(c: vec2<i32>) -> vec4<f32> {
    let w = ((c % GRID) + GRID) % GRID;
    return load_channel(BUFFER_A, w, ADDRESS_CLAMP);
}

// The seed: a glider in cells 1..3 of the top-left corner, and cells alive with
// probability `soup` in the block from 14 to 58 (a hash of the cell, the same each run),
// far enough from the glider that it flies free for a while.
fn seed(c: vec2<i32>) -> f32 {
    let glider = (c.x == 2 && c.y == 1) || (c.x == 3 && c.y == 2) || (c.y == 3 && c.x >= 1 && c.x <= 3);
    var h = u32(c.x) * 73856093u ^ u32(c.y) * 19349663u;
    h = (h ^ (h >> 16u)) * 0x45d9f3bu;
    h = (h ^ (h >> 16u)) * 0x45d9f3bu;
    h = h ^ (h >> 16u);
    let in_block = all(c >= vec2<i32>(14)) && all(c < vec2<i32>(58));
    let random = f32(h & 0xffffu) / 65536.0 < params.soup;
    return select(0.0, 1.0, glider || (in_block && random));
}

// Where a mesh uv falls in the grid, in cells.
fn grid_position(uv: vec2<f32>) -> vec2<f32> {
    return fract(uv * vec2<f32>(2.0, 1.0)) * f32(GRID);
}

fn buffer_a(p: Pass) -> vec4<f32> {
    let c = vec2<i32>(p.pixel);
    if c.x >= GRID || c.y >= GRID {
        return vec4<f32>(0.0);
    }
    let prev = cell(c);
    if prev.g == 0.0 {
        return vec4<f32>(seed(c), 1.0, 0.0, 0.0);
    }
    var neighbours = 0.0;
    for (var i = 0; i < 9; i++) {
        let d = vec2<i32>(i % 3 - 1, i / 3 - 1);
        neighbours += select(cell(c + d).r, 0.0, i == 4);
    }
    var alive = select(0.0, 1.0, neighbours == 3.0 || (prev.r == 1.0 && neighbours == 2.0));
    // painting: the cells within one of the cell under the pointer, while it is held
    let under = scene_at(vec2<i32>(globals.mouse.xy));
    if globals.mouse.z > 0.0 && under.covered {
        let m = vec2<i32>(floor(grid_position(under.uv)));
        let d = ((c - m) % GRID + GRID + GRID / 2) % GRID - GRID / 2;
        alive = select(alive, 1.0, all(abs(d) <= vec2<i32>(1)));
    }
    return vec4<f32>(alive, 1.0, select(prev.b * 0.8, 1.0, alive == 1.0), 0.0);
}

// The mesh, lit in grey: image() multiplies the cells by this.
fn fragment(in: Fragment) -> vec4<f32> {
    let l = normalize(vec3<f32>(0.4, 0.9, 0.5));
    return vec4<f32>(vec3<f32>(0.35 + 0.75 * max(dot(facing_normal(in), l), 0.0)), 1.0);
}

fn image(p: Pass) -> vec4<f32> {
    let s = scene_at(vec2<i32>(p.pixel));
    if !s.covered {
        return s.color;
    }
    let g = grid_position(s.uv);
    let v = load_channel(BUFFER_A, vec2<i32>(floor(g)), ADDRESS_CLAMP);
    let dead = vec3<f32>(0.16, 0.2, 0.3) + vec3<f32>(0.1, 0.4, 0.6) * v.b;
    let colour = mix(dead, vec3<f32>(1.0, 0.85, 0.3), v.r);
    // thin lines between the cells
    let f = fract(g);
    let line = select(1.0, 0.7, min(min(f.x, 1.0 - f.x), min(f.y, 1.0 - f.y)) < 0.06);
    return vec4<f32>(colour * s.color.rgb * line, 1.0);
}
