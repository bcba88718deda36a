// Texture magnification: a 16×16 texture seen up close, where one texel covers many
// pixels. Left to right: nearest (the texel whose area holds uv·size), bilinear (the
// 4 nearest texels, weighted by the fraction f: mix(mix(t00, t10, fx), mix(t01, t11, fx), fy)),
// bicubic (Catmull-Rom over 4×4 texels). A grid marks the texel edges.
//
// What to look for: bilinear is continuous, but its slope jumps at every texel centre,
// and a lone texel (the white ones) spreads as a four-pointed star, since it blends along
// x and y separately. Catmull-Rom's weights go negative beyond the nearest texels, so it
// overshoots: between the red texels (230, 40, 40) it reaches (255, 29, 19), redder than
// any texel, and it leaves dark fringes beside the white ones.
//
// Try:  zoom (smaller shows more texels), grid = 0, --panel bilinear for one alone
//       --tex0 assets/uv-grid.png
//
// rastertoy: --mesh builtin:plane:1 --tex0 builtin:tiny16 --eye 0,1.2,0.0001 --target 0,0,0 --up 0,0,-1 --fov 40

// @panels nearest | bilinear | bicubic

// @param zoom: f32 = 0.3 range(0.05, 1)
// @param grid: u32 = 1 range(0, 1)

// The texture is laid over the panel in screen space (the plane is only there to be
// inspected), so that every pixel shows it whatever the window's shape.
fn fragment(in: Fragment) -> vec4<f32> {
    return magnified(in.pixel);
}

fn background(pixel: vec2<f32>) -> vec4<f32> {
    return magnified(pixel);
}

fn magnified(pixel: vec2<f32>) -> vec4<f32> {
    // each panel shows the same part of the texture, with square texels: uv runs
    // `zoom` over the panel's height, and as fast across
    let uv = vec2<f32>(0.05, 0.12) + pixel / globals.resolution.y * params.zoom;
    var c: vec4<f32>;
    switch globals.panel {
        case 0u: { c = sample_nearest(tex0, uv); }
        case 1u: { c = sample_bilinear(tex0, uv); }
        default: { c = sample_bicubic(tex0, uv); }
    }
    let size = vec2<f32>(textureDimensions(tex0, 0));
    let texel = uv * size;
    // distance to the nearest texel edge, in pixels (uv changes by zoom/height per pixel)
    let per_pixel = params.zoom / globals.resolution.y * size;
    let edge = min(fract(texel), 1.0 - fract(texel)) / per_pixel;
    if params.grid == 1u && min(edge.x, edge.y) < 0.5 {
        c = mix(c, vec4<f32>(0.0, 0.0, 0.0, 1.0), 0.6);
    }
    return vec4<f32>(c.rgb, 1.0);
}
