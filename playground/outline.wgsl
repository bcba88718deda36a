// Toon outlines: an edge-detect post pass over the scene's depth and triangle ids.
//
// fragment() shades in three flat bands (cel shading). The image pass then looks at
// each pixel's four neighbours in the scene the rasterizer left: where the visible
// surface jumps in linear depth (a silhouette, or one part in front of another) or
// turns sharply (the normals differ: a crease), it draws an ink line. The triangle ids
// are the third test: `edges = 1` inks every place where the visible triangle changes,
// the mesh's wireframe as the z-buffer sees it, hidden edges left out.
//
// Try:  `edges = 1` for the triangle edges; `depth_step` (in world units, relative to the
//       distance) and `crease` (the cosine below which normals differ)
//       `width` for thicker lines (neighbours that far away); `bands` for more or fewer
//       tones; --mesh builtin:cube (creases where its faces meet), or a mesh of your own
//
// rastertoy: --mesh builtin:torus --eye 0,2.1,3.0

// @param bands: f32 = 3.0 range(1, 8)
// @param depth_step: f32 = 0.05 range(0.001, 0.5)
// @param crease: f32 = 0.8 range(-1, 1)
// @param edges: u32 = 0 range(0, 1)
// @param width: u32 = 2 range(1, 4)

// paper, so that the ink shows at the silhouette
fn background(pixel: vec2<f32>) -> vec4<f32> {
    return vec4<f32>(0.93, 0.91, 0.85, 1.0);
}

fn fragment(in: Fragment) -> vec4<f32> {
    let l = normalize(vec3<f32>(0.5, 0.9, 0.4));
    let d = max(dot(facing_normal(in), l), 0.0);
    let tone = (floor(d * params.bands) + 0.5) / params.bands;
    return vec4<f32>(vec3<f32>(0.95, 0.55, 0.3) * (0.3 + 0.7 * tone), 1.0);
}

// Whether the scene changes between pixels a and b as far as an outline is concerned.
fn differs(a: ScenePixel, b: ScenePixel) -> bool {
    let near = min(a.linear_depth, b.linear_depth);
    let jump = abs(a.linear_depth - b.linear_depth) > params.depth_step * near;
    let turn = dot(a.normal, b.normal) < params.crease;
    let other = params.edges == 1u && a.triangle_id != b.triangle_id;
    return a.covered != b.covered || (a.covered && (jump || turn || other));
}

// Whether the pixel `here` gets ink against its neighbour `there`: they differ, and
// `here` is the nearer (never the background), so that the line is one pixel wide.
fn inked(here: ScenePixel, there: ScenePixel) -> bool {
    let nearer = here.covered && (!there.covered || here.linear_depth <= there.linear_depth);
    return nearer && differs(here, there);
}

fn image(p: Pass) -> vec4<f32> {
    let c = vec2<i32>(p.pixel);
    let here = scene_at(c);
    let w = i32(params.width);
    let right = inked(here, scene_at(c + vec2<i32>(w, 0)));
    let left = inked(here, scene_at(c - vec2<i32>(w, 0)));
    let down = inked(here, scene_at(c + vec2<i32>(0, w)));
    let up = inked(here, scene_at(c - vec2<i32>(0, w)));
    return select(here.color, vec4<f32>(0.05, 0.04, 0.08, 1.0), any(vec4<bool>(right, left, down, up)));
}
