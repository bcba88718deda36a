// Copies the frame to the window: texel for texel when the sizes match (a non-sRGB
// surface, no filtering), so that the window shows the same bytes as the PNG; scaled
// to the nearest texel when the frame was rendered smaller than the window.
@group(0) @binding(0) var frame: texture_2d<f32>;

struct Out {
    @builtin(position) pos: vec4<f32>,
    // 0..1 over the window, y down
    @location(0) uv: vec2<f32>,
}

@vertex
fn vs(@builtin(vertex_index) i: u32) -> Out {
    // one triangle over the whole target
    let p = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    var out: Out;
    out.pos = vec4<f32>(p * 2.0 - 1.0, 0.0, 1.0);
    out.uv = vec2<f32>(p.x, 1.0 - p.y);
    return out;
}

@fragment
fn fs(in: Out) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(frame, 0));
    // at pixel centres uv * size is a texel's centre when the sizes match
    let xy = vec2<i32>(floor(in.uv * vec2<f32>(size)));
    if xy.x < 0 || xy.y < 0 || xy.x >= size.x || xy.y >= size.y {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    return textureLoad(frame, xy, 0);
}
