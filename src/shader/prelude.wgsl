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
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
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
}

@group(0) @binding(0) var<uniform> globals: Globals;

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
    // analytic uv derivatives per pixel step in x and in y
    duv_dx: vec2<f32>,
    duv_dy: vec2<f32>,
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
    var n = frag.normal;
    if !frag.front_facing {
        n = -n;
    }
    var color = m.ka.rgb * globals.ambient.rgb;
    for (var i = 0u; i < min(globals.light_count, 4u); i++) {
        color += blinn_phong_light(frag.world_position, n, v, globals.lights[i], m);
    }
    return color;
}
