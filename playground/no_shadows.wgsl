// Shading is local: no shadows. A fragment shader sees one point of one surface (its
// position, normal, uv) and the lights; Blinn-Phong asks only "does this surface face the
// light?" (n·l), never "is anything in between?". So the floor under the sphere is lit as
// brightly as the floor around it (left): the rasterizer draws each triangle alone and
// the shader of a floor pixel knows nothing of the sphere above it.
//
// Right: the same shading, and a shadow ray from each point towards the light, tested
// against the one sphere this shader was told about (centre 0,0,0, radius 1). That is
// not something rasterization gives: a general scene needs a shadow map (a depth buffer
// rendered from the light, then a lookup) or ray tracing.
//
// Try:  light_x (the light moves; the left floor changes only by its distance and angle,
//       the right one's shadow follows); light_y; --view light (the light term alone)
//       Ctrl+click the shadow on the right: `lit` is (0.42, 0.43, 0.45) at line 48, as at
//       the same place on the left, then 0 at line 50, where the shadow ray hit
//       (`rastertoy inspect playground/no_shadows.wgsl --pixel 585,350`, and 185,350)
//
// rastertoy: --mesh builtin:stage --eye 3.8,2.4,5.2 --target 0,-0.9,0

// @panels local | shadow ray

// @param light_x: f32 = 0.8 range(-3, 3)
// @param light_y: f32 = 4.0 range(1.5, 8)

// Whether the segment from p to the light passes through the unit sphere at the origin.
fn hits_sphere(p: vec3<f32>, to_light: vec3<f32>) -> bool {
    // |p + t·d|² = 1 for some t in (0, 1)
    let b = dot(p, to_light);
    let a = dot(to_light, to_light);
    let c = dot(p, p) - 1.0;
    let disc = b * b - a * c;
    if disc < 0.0 {
        return false;
    }
    let t = (-b - sqrt(disc)) / a;
    return t > 1e-3 && t < 1.0;
}

fn fragment(in: Fragment) -> vec4<f32> {
    let albedo = select(vec3<f32>(0.85, 0.45, 0.3), vec3<f32>(0.7, 0.72, 0.75), in.world_position.y < -1.5);
    let light = vec3<f32>(params.light_x, params.light_y, 0.5);
    let n = facing_normal(in);
    let v = normalize(globals.eye.xyz - in.world_position);
    let to_light = light - in.world_position;
    let l = normalize(to_light);
    // the light's intensity falls off as 1/r², scaled so the floor below is about 1
    let e = 25.0 / dot(to_light, to_light);
    var lit = e * (0.8 * albedo * lambert(n, l) + 0.3 * pow(max(dot(n, half_vector(l, v)), 0.0), 40.0));
    if globals.panel == 1u && in.world_position.y < -1.5 && hits_sphere(in.world_position, to_light) {
        lit = vec3<f32>(0.0);
    }
    return vec4<f32>(0.08 * albedo + lit, 1.0);
}
