// Temporal anti-aliasing: the lecture's aliasing, and its cure by supersampling, live.
//
// One sample a pixel, at its centre, makes staircases of the edges. Here vertex()
// moves the whole picture by a sub-pixel offset each frame (jitter_offset(globals.frame):
// the 64 cell centres of an 8×8 grid over the pixel), and buffer A adds up the frames:
// rgb is the sum of the colours so far, a their count. image() shows the mean, which
// after 64 frames is the 8×8-supersampled picture: each pixel the average of 64 samples
// spread over its area, a box filter. Buffer B remembers the camera: when it moves (drag
// in the window) the sum starts again.
//
// The left half shows this frame alone (one sample a pixel, jittered: the staircases
// shimmer), the right half the mean so far.
//
// Try:  `show = 0` for the mean on the whole screen, `show = 1` for this frame alone;
//       `jitter = 0` to see that without the offsets the sum converges to the aliased
//       picture; `render … --frames 0-63 -o taa_##.png` and watch it settle
//
// rastertoy: --mesh builtin:icosphere:1 --eye 0.6,0.5,3.0

// @param jitter: f32 = 1.0 range(0, 1)
// @param show: u32 = 2 range(0, 2)

fn vertex(in: VertexInput) -> VertexOutput {
    var out = default_vertex(in);
    out.clip_position = jitter_clip(out.clip_position, jitter_offset(globals.frame) * params.jitter);
    return out;
}

fn fragment(in: Fragment) -> vec4<f32> {
    return vec4<f32>(blinn_phong(in), 1.0);
}

fn buffer_a(p: Pass) -> vec4<f32> {
    let c = vec2<i32>(p.pixel);
    let colour = vec4<f32>(load_channel(SCENE_COLOR, c, ADDRESS_CLAMP).rgb, 1.0);
    let eye = load_channel(BUFFER_B, vec2<i32>(0), ADDRESS_CLAMP);
    let moved = eye.w == 0.0 || any(eye.xyz != globals.eye.xyz);
    return select(load_channel(BUFFER_A, c, ADDRESS_CLAMP) + colour, colour, moved);
}

// The camera's position (w = 1: written once), for the next frame's buffer_a.
fn buffer_b(p: Pass) -> vec4<f32> {
    return vec4<f32>(globals.eye.xyz, 1.0);
}

fn image(p: Pass) -> vec4<f32> {
    let c = vec2<i32>(p.pixel);
    let sum = load_channel(BUFFER_A, c, ADDRESS_CLAMP);
    let mean = vec4<f32>(sum.rgb / max(sum.a, 1.0), 1.0);
    let single = params.show == 1u || (params.show == 2u && p.uv.x < 0.5);
    let line = params.show == 2u && c.x == i32(globals.resolution.x * 0.5);
    let shown = select(mean, load_channel(SCENE_COLOR, c, ADDRESS_CLAMP), single);
    return select(shown, vec4<f32>(1.0), line);
}
