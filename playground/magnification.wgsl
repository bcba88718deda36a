// Texture magnification: a 16×16 texture seen up close, where one texel covers many
// pixels. Left to right: nearest (the texel whose area holds uv·size), bilinear (the
// 4 nearest texels, weighted by the fraction f: mix(mix(t00, t10, fx), mix(t01, t11, fx), fy)),
// bicubic (Catmull-Rom over 4×4 texels). Each panel shows the same 3.5 × 8 texels (75
// pixels each at 800×600), two lone white texels on a diagonal above two red columns; a
// grid marks every texel edge, and a grey line the panels' borders.
//
// What to look for: bilinear is continuous, but its slope jumps at every texel centre,
// and a lone texel (the white ones) spreads as a four-pointed star, since it blends along
// x and y separately; it never leaves the range of the texels it mixes (its reddest is
// the red texel itself, 230, 40, 40). Catmull-Rom's weights go negative beyond the
// nearest texels, so it overshoots: beside the red texels it reaches (255, 29, 16), redder
// than any texel, and next to the white ones it dips to (33, 52, 179), darker than the
// blue texels there (46, 65, 194 at the darkest).
//
// Try:  zoom (smaller shows more texels), grid = 0, --panel bilinear for one alone
//       --tex0 assets/uv-grid.png
//
// rastertoy: --mesh builtin:plane:1 --tex0 builtin:tiny16 --eye 0,1.2,0.0001 --target 0,0,0 --up 0,0,-1 --fov 40

// @panels nearest | bilinear | bicubic

// @param zoom: f32 = 0.5 range(0.05, 1)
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
    let uv = vec2<f32>(0.725, 0.5) / 16.0 + pixel / globals.resolution.y * params.zoom;
    var c: vec4<f32>;
    switch globals.panel {
        case 0u: { c = sample_nearest(tex0, uv); }
        case 1u: { c = sample_bilinear(tex0, uv); }
        default: { c = sample_bicubic(tex0, uv); }
    }
    let size = vec2<f32>(textureDimensions(tex0, 0));
    // a pixel spans uv·size ± half a pixel's step (uv changes by zoom/height a pixel):
    // it is on the grid where a texel edge falls inside it, so each edge is one pixel
    // wide wherever it falls
    let half = 0.5 * params.zoom / globals.resolution.y * size;
    let texel = uv * size;
    let crossed = floor(texel - half) != floor(texel + half);
    if params.grid == 1u && (crossed.x || crossed.y) {
        c = mix(c, vec4<f32>(0.0, 0.0, 0.0, 1.0), 0.6);
    }
    return vec4<f32>(c.rgb, 1.0);
}
