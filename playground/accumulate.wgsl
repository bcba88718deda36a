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
// shimmer), the right half the mean so far. A staircase is a pixel or two tall, so the
// two insets at the bottom magnify the patch in the white box (on the sphere's outline,
// upper left) `zoom` times, each pixel a square: left, this frame alone, its edge a
// staircase of whole pixels; right, the mean, its edge pixels the shares of each pixel
// the sphere covers (grey steps between the sphere and the sky).
//
// Try:  `show = 0` for the mean on the whole screen, `show = 1` for this frame alone;
//       `zoom = 1` hides the insets, 16 magnifies more;
//       `jitter = 0` to see that without the offsets the sum converges to the aliased
//       picture; `render … --frames 0-63 -o taa_##.png` and watch it settle
//
// rastertoy: --mesh builtin:icosphere:1 --eye 0.6,0.5,3.0

// @param jitter: f32 = 1.0 range(0, 1)
// @param show: u32 = 2 range(0, 2)
// @param zoom: f32 = 8.0 range(1, 16)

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

// Pixel (0, 0): the camera's position (w = 1: written once), for the next frame's
// buffer_a. Pixel (1, 0): the centre of the magnified patch, for image(): where the
// outline is, walking from the sphere's centre up and to the left.
fn buffer_b(p: Pass) -> vec4<f32> {
    if p.pixel.x > 1.0 && p.pixel.x < 2.0 && p.pixel.y < 1.0 {
        let clip = globals.view_proj * vec4<f32>(0.0, 0.0, 0.0, 1.0);
        let ndc = clip.xy / clip.w;
        var at = vec2<f32>((ndc.x * 0.5 + 0.5) * globals.resolution.x, (0.5 - ndc.y * 0.5) * globals.resolution.y);
        let step = vec2<f32>(-0.7071, -0.7071);
        for (var i = 0; i < 4096 && scene_at(vec2<i32>(at)).covered; i++) {
            at += step;
        }
        return vec4<f32>(floor(at), 0.0, 1.0);
    }
    return vec4<f32>(globals.eye.xyz, 1.0);
}

// This frame alone, or the mean so far, at pixel c.
fn shown_at(c: vec2<i32>, single: bool) -> vec4<f32> {
    let sum = load_channel(BUFFER_A, c, ADDRESS_CLAMP);
    let mean = vec4<f32>(sum.rgb / max(sum.a, 1.0), 1.0);
    return select(mean, load_channel(SCENE_COLOR, c, ADDRESS_CLAMP), single);
}

fn image(p: Pass) -> vec4<f32> {
    let c = vec2<i32>(p.pixel);
    let res = globals.resolution;
    // the insets: squares a third of the height, at the bottom corners
    let side = floor(res.y / 3.0);
    let half_patch = side / params.zoom * 0.5;
    let centre = load_channel(BUFFER_B, vec2<i32>(1, 0), ADDRESS_CLAMP).xy;
    if params.zoom > 1.0 {
        let left = p.pixel.x < side && p.pixel.y > res.y - side;
        let right = p.pixel.x > res.x - side && p.pixel.y > res.y - side;
        if left || right {
            let corner = vec2<f32>(select(res.x - side, 0.0, left), res.y - side);
            let inner = p.pixel - corner;
            if min(inner.x, inner.y) < 2.0 || max(inner.x, inner.y) > side - 2.0 {
                return vec4<f32>(1.0);
            }
            let source = vec2<i32>(floor(centre - half_patch + inner / params.zoom));
            return shown_at(source, left);
        }
        // the patch's box, on the picture
        let d = abs(p.pixel - (centre + 0.5));
        if max(d.x, d.y) < half_patch + 1.0 && max(d.x, d.y) > half_patch {
            return vec4<f32>(1.0);
        }
    }
    let single = params.show == 1u || (params.show == 2u && p.uv.x < 0.5);
    let line = params.show == 2u && c.x == i32(res.x * 0.5);
    return select(shown_at(c, single), vec4<f32>(1.0), line);
}
