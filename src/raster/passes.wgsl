// Screen passes (docs/shader-api.md, "Passes"): a shader may define up to four buffer
// passes, `fn buffer_a(p: Pass) -> vec4<f32>` … `buffer_d`, and an image pass,
// `fn image(p: Pass) -> vec4<f32>`, each run once per pixel of the screen after the
// resolve. A buffer holds one vec4<f32> a pixel (rgba32float in a storage buffer) and
// keeps it to the next frame. The passes run in order, A, B, C, D, image, and each reads
// the latest value of every buffer, as Shadertoy's do: this frame's of the buffers
// before it, the previous frame's of its own and those after it; the image pass reads
// the buffers this frame wrote. Every pass reads this frame's scene.

// The channels a pass reads with load_channel and sample_channel.
const BUFFER_A: u32 = 0u;
const BUFFER_B: u32 = 1u;
const BUFFER_C: u32 = 2u;
const BUFFER_D: u32 = 3u;
// the colour the resolve wrote (fragment() or background(), clamped to 0..1)
const SCENE_COLOR: u32 = 4u;
// (depth, linear depth, covered, 0); uncovered: (1, globals.far, 0, 0)
const SCENE_DEPTH: u32 = 5u;
// (normal, covered); uncovered: 0
const SCENE_NORMAL: u32 = 6u;
// (uv, covered, 0); uncovered: 0
const SCENE_UV: u32 = 7u;

// sample_channel's filters and both functions' addressing
const FILTER_NEAREST: u32 = 0u;
const FILTER_BILINEAR: u32 = 1u;
const ADDRESS_CLAMP: u32 = 0u;
const ADDRESS_WRAP: u32 = 1u;

// The pixel a pass computes.
struct Pass {
    // the pixel's centre, (x + 0.5, y + 0.5), origin top-left (as Fragment.pixel)
    pixel: vec2<f32>,
    // pixel / globals.resolution: (0, 0) top-left, (1, 1) bottom-right
    uv: vec2<f32>,
}

// What the rasterizer left at a pixel this frame.
struct ScenePixel {
    // whether a triangle covers the pixel (else the rest holds the background's colour
    // and the uncovered values below)
    covered: bool,
    // the colour the resolve wrote there
    color: vec4<f32>,
    // NDC depth (1 uncovered) and view-space depth (globals.far uncovered)
    depth: f32,
    linear_depth: f32,
    // the visible triangle (0xffffffffu uncovered)
    triangle_id: u32,
    world_position: vec3<f32>,
    normal: vec3<f32>,
    uv: vec2<f32>,
}

@group(2) @binding(0) var<storage, read> rt_pass_a: array<vec4<f32>>;
@group(2) @binding(1) var<storage, read> rt_pass_b: array<vec4<f32>>;
@group(2) @binding(2) var<storage, read> rt_pass_c: array<vec4<f32>>;
@group(2) @binding(3) var<storage, read> rt_pass_d: array<vec4<f32>>;
// the buffer the running buffer pass writes (unused by the image pass)
@group(2) @binding(4) var<storage, read_write> rt_pass_out: array<vec4<f32>>;
// the resolve's output, copied before the passes
@group(2) @binding(5) var rt_pass_scene: texture_2d<f32>;

fn rt_pass_size() -> vec2<i32> {
    return vec2<i32>(i32(rt_params.width), i32(rt_params.height));
}

// `pixel` moved onto the screen: clamped to the edge, or wrapped around.
fn rt_pass_address(pixel: vec2<i32>, address: u32) -> vec2<i32> {
    let size = rt_pass_size();
    let wrapped = ((pixel % size) + size) % size;
    return select(clamp(pixel, vec2<i32>(0), size - vec2<i32>(1)), wrapped, address == ADDRESS_WRAP);
}

// Buffer `b`'s value at pixel index `i` (a buffer no pass writes reads 0).
fn rt_pass_buffer(b: u32, i: u32) -> vec4<f32> {
    switch b {
        case 0u: { return rt_pass_a[min(i, arrayLength(&rt_pass_a) - 1u)]; }
        case 1u: { return rt_pass_b[min(i, arrayLength(&rt_pass_b) - 1u)]; }
        case 2u: { return rt_pass_c[min(i, arrayLength(&rt_pass_c) - 1u)]; }
        case 3u: { return rt_pass_d[min(i, arrayLength(&rt_pass_d) - 1u)]; }
        default: { return vec4<f32>(0.0); }
    }
}

// The scene at `pixel` (clamped to the screen).
fn scene_at(pixel: vec2<i32>) -> ScenePixel {
    let p = rt_pass_address(pixel, ADDRESS_CLAMP);
    let key = rt_key(u32(p.y) * rt_params.width + u32(p.x));
    let painter = rt_params.visibility == RT_VISIBILITY_PAINTER;
    var s: ScenePixel;
    s.covered = !select(key.x == RT_EMPTY, key.y == 0u, painter);
    s.color = textureLoad(rt_pass_scene, p, 0);
    s.depth = 1.0;
    s.linear_depth = globals.far;
    s.triangle_id = RT_EMPTY;
    if s.covered {
        let f = rt_fragment(key.x - rt_params.tri_base, vec2<f32>(p) + vec2<f32>(0.5));
        s.depth = f.depth;
        s.linear_depth = f.linear_depth;
        s.triangle_id = f.triangle_id;
        s.world_position = f.world_position;
        s.normal = f.normal;
        s.uv = f.uv;
    }
    return s;
}

// Channel `channel` (BUFFER_A … SCENE_UV) at `pixel`, addressed by ADDRESS_CLAMP or
// ADDRESS_WRAP.
fn load_channel(channel: u32, pixel: vec2<i32>, address: u32) -> vec4<f32> {
    let p = rt_pass_address(pixel, address);
    if channel < 4u {
        return rt_pass_buffer(channel, u32(p.y) * rt_params.width + u32(p.x));
    }
    if channel == SCENE_COLOR {
        return textureLoad(rt_pass_scene, p, 0);
    }
    let s = scene_at(p);
    let covered = select(0.0, 1.0, s.covered);
    switch channel {
        case 5u: { return vec4<f32>(s.depth, s.linear_depth, covered, 0.0); }
        case 6u: { return vec4<f32>(s.normal, covered); }
        case 7u: { return vec4<f32>(s.uv, covered, 0.0); }
        default: { return vec4<f32>(0.0); }
    }
}

// Channel `channel` at screen uv (Pass.uv's coordinates), FILTER_NEAREST (the pixel
// whose area holds uv·resolution) or FILTER_BILINEAR (the four pixel centres around
// it, blended as sample_bilinear blends texels).
fn sample_channel(channel: u32, uv: vec2<f32>, mode: u32, address: u32) -> vec4<f32> {
    let size = vec2<f32>(rt_pass_size());
    if mode == FILTER_NEAREST {
        return load_channel(channel, vec2<i32>(floor(uv * size)), address);
    }
    let p = uv * size - 0.5;
    let i = vec2<i32>(floor(p));
    let f = p - floor(p);
    let t00 = load_channel(channel, i, address);
    let t10 = load_channel(channel, i + vec2<i32>(1, 0), address);
    let t01 = load_channel(channel, i + vec2<i32>(0, 1), address);
    let t11 = load_channel(channel, i + vec2<i32>(1, 1), address);
    return mix(mix(t00, t10, f.x), mix(t01, t11, f.x), f.y);
}

// The Pass of the invocation at `gid`.
fn rt_pass_at(gid: vec3<u32>) -> Pass {
    var p: Pass;
    p.pixel = vec2<f32>(gid.xy) + vec2<f32>(0.5);
    p.uv = p.pixel / vec2<f32>(rt_pass_size());
    return p;
}

fn rt_pass_inside(gid: vec3<u32>) -> bool {
    return gid.x < rt_params.width && gid.y < rt_params.height;
}
