// Texture magnification: a 16×16 texture seen up close, where one texel covers many
// pixels. Left to right: nearest (the texel whose area holds uv·size), bilinear (the
// 4 nearest texels, weighted by the fraction f: mix(mix(t00, t10, fx), mix(t01, t11, fx), fy)),
// bicubic (Catmull-Rom over 4×4 texels). A grid marks the texel edges.
//
// Try:  zoom (smaller shows more texels), grid = 0, mode = 0/1/2 for one filter everywhere
//       --tex0 assets/uv-grid.png
//
// rastertoy: --mesh builtin:plane:1 --tex0 builtin:tiny16 --eye 0,1.2,0.0001 --target 0,0,0 --up 0,0,-1 --fov 40

// @param zoom: f32 = 0.3 range(0.05, 1)
// @param grid: u32 = 1 range(0, 1)
// @param mode: u32 = 3 range(0, 3)

fn fragment(in: Fragment) -> vec4<f32> {
    let third = u32(clamp(in.pixel.x / globals.resolution.x * 3.0, 0.0, 2.0));
    let f = select(params.mode, third, params.mode == 3u);
    // each panel shows the same part of the texture
    let panel = (in.pixel - vec2<f32>(f32(third) * globals.resolution.x / 3.0, 0.0))
        / vec2<f32>(globals.resolution.x / 3.0, globals.resolution.y);
    let uv = vec2<f32>(0.05, 0.12) + panel * params.zoom;
    var c: vec4<f32>;
    switch f {
        case 0u: { c = sample_nearest(tex0, uv); }
        case 1u: { c = sample_bilinear(tex0, uv); }
        default: { c = sample_bicubic(tex0, uv); }
    }
    let size = vec2<f32>(textureDimensions(tex0, 0));
    let texel = uv * size;
    // distance to the nearest texel edge, in pixels (uv changes by zoom/width per pixel)
    let per_pixel = params.zoom / (globals.resolution.x / 3.0) * size.x;
    let edge = min(fract(texel), 1.0 - fract(texel)) / per_pixel;
    if params.grid == 1u && min(edge.x, edge.y) < 0.5 {
        c = mix(c, vec4<f32>(0.0, 0.0, 0.0, 1.0), 0.6);
    }
    if params.mode == 3u && abs(panel.x) * globals.resolution.x / 3.0 < 1.0 {
        c = vec4<f32>(1.0);
    }
    return vec4<f32>(c.rgb, 1.0);
}
