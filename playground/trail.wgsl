// A feedback trail: each frame keeps a fading copy of the last one.
//
// vertex() moves the mesh round a circle (a Lissajous figure in time). Buffer A is
// feedback: where the mesh covers a pixel this frame it takes the mesh's colour, and
// everywhere else the previous frame's value times `decay`, so the mesh leaves a trail
// that fades by that factor a frame. image() draws the mesh over its trail. The colour
// turns with time, so the trail is a record of where the mesh was, and when.
//
// Try:  `decay` near 1 for a long trail, 0 for none; `speed`; `blur = 1` spreads the
//       trail a little each frame (the mean of a pixel's neighbours, ADDRESS_CLAMP)
//       render it: --frames 0-59 --fps 30 -o trail.gif
//
// rastertoy: --mesh builtin:icosphere:2 --eye 0,0,3.4

// @param decay: f32 = 0.92 range(0, 1)
// @param speed: f32 = 1.5 range(0, 5)
// @param blur: u32 = 0 range(0, 1)

fn hue(t: f32) -> vec3<f32> {
    return 0.5 + 0.5 * cos(6.2831853 * (vec3<f32>(t) + vec3<f32>(0.0, 0.33, 0.67)));
}

fn vertex(in: VertexInput) -> VertexOutput {
    var v = in;
    let t = globals.time * params.speed;
    v.position = in.position * 0.35 + vec3<f32>(1.3 * sin(t), 0.8 * sin(2.0 * t), 0.0);
    return default_vertex(v);
}

fn fragment(in: Fragment) -> vec4<f32> {
    let l = normalize(vec3<f32>(0.3, 0.6, 0.8));
    let lit = 0.3 + 0.7 * max(dot(facing_normal(in), l), 0.0);
    return vec4<f32>(hue(globals.time * 0.6) * lit, 1.0);
}

fn buffer_a(p: Pass) -> vec4<f32> {
    let c = vec2<i32>(p.pixel);
    let s = scene_at(c);
    var last = load_channel(BUFFER_A, c, ADDRESS_CLAMP);
    if params.blur == 1u {
        let n = load_channel(BUFFER_A, c + vec2<i32>(1, 0), ADDRESS_CLAMP)
            + load_channel(BUFFER_A, c - vec2<i32>(1, 0), ADDRESS_CLAMP)
            + load_channel(BUFFER_A, c + vec2<i32>(0, 1), ADDRESS_CLAMP)
            + load_channel(BUFFER_A, c - vec2<i32>(0, 1), ADDRESS_CLAMP);
        last = mix(last, n * 0.25, 0.5);
    }
    return select(last * params.decay, s.color, s.covered);
}

fn image(p: Pass) -> vec4<f32> {
    let c = vec2<i32>(p.pixel);
    let s = scene_at(c);
    let trail = load_channel(BUFFER_A, c, ADDRESS_CLAMP);
    // the trail over the background, the mesh over both
    return select(vec4<f32>(s.color.rgb * (1.0 - trail.a) + trail.rgb, 1.0), s.color, s.covered);
}
