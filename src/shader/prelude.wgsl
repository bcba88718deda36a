// rastertoy prelude: everything a user's shader file can use. docs/shader-api.md
// is the contract; names starting with rt_ / Rt are reserved for rastertoy.

struct Light {
    // world-space position (w unused)
    position: vec4<f32>,
    // rgb = colour × strength, the I of I/r²
    intensity: vec4<f32>,
}

struct Material {
    ka: vec4<f32>,
    kd: vec4<f32>,
    ks: vec4<f32>,
    shininess: f32,
}

struct Globals {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    view_proj: mat4x4<f32>,
    inv_view_proj: mat4x4<f32>,
    model: mat4x4<f32>,
    // inverse transpose of model, for normals
    normal_matrix: mat4x4<f32>,
    // camera position in world space (w = 1)
    eye: vec4<f32>,
    // Shadertoy's iMouse: xy = position while a button is held, zw = click position,
    // z > 0 while held, w > 0 on the frame of the click
    mouse: vec4<f32>,
    // year, month (1–12), day, seconds since midnight
    date: vec4<f32>,
    // render target size in pixels
    resolution: vec2<f32>,
    // seconds since start
    time: f32,
    // seconds since the previous frame
    delta: f32,
    frame: u32,
    near: f32,
    far: f32,
    light_count: u32,
    // Ia: rgb = ambient intensity
    ambient: vec4<f32>,
    lights: array<Light, 4>,
    material: Material,
    // texN's size: xy = width, height in texels, zw = 1 / size
    texture_size: array<vec4<f32>, 4>,
    // the texture filter chosen in the window or with --filter, for sample_filtered:
    // 0 nearest, 1 bilinear, 2 bicubic, 3 trilinear (mipmapped)
    texture_filter: u32,
    // the panel being drawn (0 = the left one) of panel_count side by side: a
    // `// @panels A | B | C` line in the shader gives each its own whole view
    panel: u32,
    panel_count: u32,
    // the keyboard (read it with key_down, key_pressed, key_toggled): three rows of 256
    // bits, down, pressed since the previous frame, toggled by each press
    _keys: array<vec4<u32>, 6>,
}

@group(0) @binding(0) var<uniform> globals: Globals;
// binding 1 is `params`, the struct generated from your `// @param` lines
@group(0) @binding(2) var tex0: texture_2d<f32>;
@group(0) @binding(3) var tex1: texture_2d<f32>;
@group(0) @binding(4) var tex2: texture_2d<f32>;
@group(0) @binding(5) var tex3: texture_2d<f32>;
// trilinear (linear, mipmapped), repeating
@group(0) @binding(6) var trilinear_sampler: sampler;

struct VertexInput {
    position: vec3<f32>,
    normal: vec3<f32>,
    uv: vec2<f32>,
    color: vec4<f32>,
    index: u32,
}

struct VertexOutput {
    clip_position: vec4<f32>,
    world_position: vec3<f32>,
    normal: vec3<f32>,
    uv: vec2<f32>,
    color: vec4<f32>,
}

struct Fragment {
    // pixel centre in pixels, (x + 0.5, y + 0.5), origin top-left
    pixel: vec2<f32>,
    // NDC depth, 0 at the near plane, 1 at the far plane
    depth: f32,
    // view-space depth (clip w), in world units
    linear_depth: f32,
    world_position: vec3<f32>,
    // normalised, perspective-correct interpolated normal
    normal: vec3<f32>,
    // normal of the triangle's plane, from its world positions (counter-clockwise front)
    face_normal: vec3<f32>,
    uv: vec2<f32>,
    // uv interpolated with the screen-space (affine) barycentrics, for comparison
    uv_screen: vec2<f32>,
    // analytic uv derivatives per pixel step in x and in y
    duv_dx: vec2<f32>,
    duv_dy: vec2<f32>,
    // analytic derivatives of the perspective-correct barycentrics per pixel step
    dbary_dx: vec3<f32>,
    dbary_dy: vec3<f32>,
    color: vec4<f32>,
    // perspective-correct barycentrics (α, β, γ)
    barycentric: vec3<f32>,
    // screen-space (affine) barycentrics, for comparison
    barycentric_screen: vec3<f32>,
    triangle_id: u32,
    front_facing: bool,
}

fn default_vertex(in: VertexInput) -> VertexOutput {
    var out: VertexOutput;
    let world = globals.model * vec4<f32>(in.position, 1.0);
    out.clip_position = globals.view_proj * world;
    out.world_position = world.xyz;
    out.normal = normalize((globals.normal_matrix * vec4<f32>(in.normal, 0.0)).xyz);
    out.uv = in.uv;
    out.color = in.color;
    return out;
}

fn default_background(pixel: vec2<f32>) -> vec4<f32> {
    let t = pixel.y / globals.resolution.y;
    return vec4<f32>(mix(vec3<f32>(0.16, 0.17, 0.20), vec3<f32>(0.06, 0.06, 0.08), t), 1.0);
}

// Lambert's cosine law: max(0, n·l)
fn lambert(n: vec3<f32>, l: vec3<f32>) -> f32 {
    return max(dot(n, l), 0.0);
}

// Blinn's half vector h = (l + v) / ‖l + v‖
fn half_vector(l: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    return normalize(l + v);
}

// One light's diffuse and specular terms:
// kd·(I/r²)·max(0, n·l) + ks·(I/r²)·max(0, n·h)^p
fn blinn_phong_light(p: vec3<f32>, n: vec3<f32>, v: vec3<f32>, light: Light, m: Material) -> vec3<f32> {
    let to_light = light.position.xyz - p;
    let r2 = max(dot(to_light, to_light), 1e-8);
    let l = to_light * inverseSqrt(r2);
    let h = half_vector(l, v);
    let e = light.intensity.rgb / r2;
    let diffuse = m.kd.rgb * e * lambert(n, l);
    let specular = m.ks.rgb * e * pow(max(dot(n, h), 0.0), m.shininess);
    return diffuse + specular;
}

// L = ka·Ia + Σ_lights [kd·(I/r²)·max(0, n·l) + ks·(I/r²)·max(0, n·h)^p]
fn blinn_phong(frag: Fragment) -> vec3<f32> {
    let m = globals.material;
    let v = normalize(globals.eye.xyz - frag.world_position);
    let n = facing_normal(frag);
    var color = m.ka.rgb * globals.ambient.rgb;
    for (var i = 0u; i < min(globals.light_count, 4u); i++) {
        color += blinn_phong_light(frag.world_position, n, v, globals.lights[i], m);
    }
    return color;
}

// ---- texture sampling, written out with textureLoad so it can be read and works at any zoom.
// uv (0,0) is the first texel row in memory (the top of the image); coordinates repeat.

// Texel (x, y) with repeat addressing.
fn texel(t: texture_2d<f32>, xy: vec2<i32>) -> vec4<f32> {
    let size = vec2<i32>(textureDimensions(t, 0));
    let w = ((xy % size) + size) % size;
    return textureLoad(t, w, 0);
}

// Nearest neighbour: the texel whose area holds uv·size.
fn sample_nearest(t: texture_2d<f32>, uv: vec2<f32>) -> vec4<f32> {
    let size = vec2<f32>(textureDimensions(t, 0));
    return texel(t, vec2<i32>(floor(uv * size)));
}

// Bilinear: texel centres sit at (i + 0.5)/size; blend the four around p = uv·size − 0.5,
// f = fract(p): mix(mix(t00, t10, f.x), mix(t01, t11, f.x), f.y).
fn sample_bilinear(t: texture_2d<f32>, uv: vec2<f32>) -> vec4<f32> {
    let p = uv * vec2<f32>(textureDimensions(t, 0)) - 0.5;
    let i = vec2<i32>(floor(p));
    let f = p - floor(p);
    let t00 = texel(t, i);
    let t10 = texel(t, i + vec2<i32>(1, 0));
    let t01 = texel(t, i + vec2<i32>(0, 1));
    let t11 = texel(t, i + vec2<i32>(1, 1));
    return mix(mix(t00, t10, f.x), mix(t01, t11, f.x), f.y);
}

// Catmull-Rom weights for the four taps at offsets −1, 0, 1, 2 and fraction x:
// w = ½·(−x³ + 2x² − x,  3x³ − 5x² + 2,  −3x³ + 4x² + x,  x³ − x²)
fn catmull_rom_weights(x: f32) -> vec4<f32> {
    let x2 = x * x;
    let x3 = x2 * x;
    return 0.5 * vec4<f32>(-x3 + 2.0 * x2 - x, 3.0 * x3 - 5.0 * x2 + 2.0, -3.0 * x3 + 4.0 * x2 + x, x3 - x2);
}

// Bicubic (Catmull-Rom) over the 4×4 texels around p = uv·size − 0.5.
fn sample_bicubic(t: texture_2d<f32>, uv: vec2<f32>) -> vec4<f32> {
    let p = uv * vec2<f32>(textureDimensions(t, 0)) - 0.5;
    let i = vec2<i32>(floor(p));
    let f = p - floor(p);
    let wx = catmull_rom_weights(f.x);
    let wy = catmull_rom_weights(f.y);
    var sum = vec4<f32>(0.0);
    for (var y = 0; y < 4; y++) {
        var row = vec4<f32>(0.0);
        for (var x = 0; x < 4; x++) {
            row += wx[x] * texel(t, i + vec2<i32>(x - 1, y - 1));
        }
        sum += wy[y] * row;
    }
    return sum;
}

// The mip level the hardware would pick from the uv derivatives:
// λ = log2(max(‖∂uv/∂x·size‖, ‖∂uv/∂y·size‖)).
fn mip_level(t: texture_2d<f32>, duv_dx: vec2<f32>, duv_dy: vec2<f32>) -> f32 {
    let size = vec2<f32>(textureDimensions(t, 0));
    let rho = max(length(duv_dx * size), length(duv_dy * size));
    return max(log2(max(rho, 1e-8)), 0.0);
}

// Hardware-filtered, mipmapped (trilinear) sampling, for comparison. Compute shaders have
// no implicit derivatives, so the level comes from the fragment's analytic ones.
fn sample_trilinear(t: texture_2d<f32>, uv: vec2<f32>, duv_dx: vec2<f32>, duv_dy: vec2<f32>) -> vec4<f32> {
    return textureSampleGrad(t, trilinear_sampler, uv, duv_dx, duv_dy);
}

// The filter the user picked (globals.texture_filter): nearest, bilinear, bicubic or trilinear.
fn sample_filtered(t: texture_2d<f32>, frag: Fragment) -> vec4<f32> {
    switch globals.texture_filter {
        case 0u: { return sample_nearest(t, frag.uv); }
        case 2u: { return sample_bicubic(t, frag.uv); }
        case 3u: { return sample_trilinear(t, frag.uv, frag.duv_dx, frag.duv_dy); }
        default: { return sample_bilinear(t, frag.uv); }
    }
}

// ---- small helpers the examples use again and again

// (WGSL's own saturate(x) clamps to 0..1, for f32 and vectors alike)

// Phong's reflection vector r = 2(n·l)n − l, for comparison with Blinn's half vector.
fn reflect_about(l: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    return 2.0 * dot(n, l) * n - l;
}

// View-space distance of an NDC depth for perspective_rh (depth 0..1):
// d = near·far / (far − z·(far − near)).
fn linearize_depth(z: f32) -> f32 {
    let n = globals.near;
    let f = globals.far;
    return n * f / (f - z * (f - n));
}

// A checkerboard of `n`×`n` squares over uv 0..1: 0 or 1.
fn checker(uv: vec2<f32>, n: f32) -> f32 {
    let c = floor(uv * n);
    return f32((i32(c.x) + i32(c.y)) & 1);
}

// Shadertoy's keyboard, by JavaScript key code (65–90 A–Z, 48–57 digits, 37–40 the
// arrows ← ↑ → ↓, 32 space, 13 Enter, 16 Shift, 17 Ctrl): held down now, pressed since the
// previous frame, toggled by each press. Headless, every key is up.
fn key_down(code: u32) -> bool {
    return rt_key_bit(0u, code);
}

fn key_pressed(code: u32) -> bool {
    return rt_key_bit(1u, code);
}

fn key_toggled(code: u32) -> bool {
    return rt_key_bit(2u, code);
}

fn rt_key_bit(row: u32, code: u32) -> bool {
    let c = min(code, 255u);
    let word = row * 8u + c / 32u;
    let bits = globals._keys[word / 4u][word % 4u];
    return code < 256u && ((bits >> (c % 32u)) & 1u) == 1u;
}

// Temporal anti-aliasing: the sub-pixel offset of frame `frame`, one of the 64 cell
// centres (i + 0.5)/8 − 0.5 of an 8×8 grid over the pixel, each once in 64 frames, so
// that 64 frames averaged are the 8×8-supersampled picture. Frame k takes column
// r(k mod 8) and row r((k / 8 + 5k) mod 8), r reversing 3 bits: each block of 8 frames
// (0–7, 8–15, …) covers every column and every row.
fn jitter_offset(frame: u32) -> vec2<f32> {
    let k = frame % 64u;
    let column = reverseBits(k & 7u) >> 29u;
    let row = reverseBits(((k >> 3u) + 5u * k) & 7u) >> 29u;
    return (vec2<f32>(f32(column), f32(row)) + 0.5) / 8.0 - 0.5;
}

// A clip position moved by `offset` pixels on the screen (x right, y down), for a
// vertex() that jitters: `out.clip_position = jitter_clip(out.clip_position, jitter_offset(globals.frame));`
fn jitter_clip(clip: vec4<f32>, offset: vec2<f32>) -> vec4<f32> {
    let ndc = vec2<f32>(2.0 * offset.x / globals.resolution.x, -2.0 * offset.y / globals.resolution.y);
    return vec4<f32>(clip.xy + ndc * clip.w, clip.zw);
}

// The normal the user's shader should light: flipped on back faces.
fn facing_normal(frag: Fragment) -> vec3<f32> {
    return select(-frag.normal, frag.normal, frag.front_facing);
}

// Distance in pixels from the pixel centre to the triangle's nearest edge, from the
// barycentrics and their gradients: min_i b_i / ‖∇b_i‖ (for wireframes).
fn edge_distance(frag: Fragment) -> f32 {
    let g = sqrt(frag.dbary_dx * frag.dbary_dx + frag.dbary_dy * frag.dbary_dy);
    let d = frag.barycentric / max(g, vec3<f32>(1e-8));
    return min(d.x, min(d.y, d.z));
}
