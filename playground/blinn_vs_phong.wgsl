// Two specular models with the same exponent p, each panel the whole sphere:
//
//   Blinn-Phong  max(0, n·h)^p, h = (l + v)/‖l + v‖   (what the default shader uses)
//   Phong        max(0, v·r)^p, r = 2(n·l)n − l        (the original)
//
// The angle between n and h is half the angle between v and r, so for the same p
// Blinn-Phong's highlight is wider; p about 4× as large makes them alike.
//
// Try:  p; --panel Phong (one alone)
//
// rastertoy: --mesh builtin:sphere:64

// @panels Blinn-Phong | Phong

// @param p: f32 = 32.0 range(1, 1000)

fn fragment(in: Fragment) -> vec4<f32> {
    let albedo = vec3<f32>(0.9, 0.6, 0.35);
    let n = facing_normal(in);
    let v = normalize(globals.eye.xyz - in.world_position);
    let light = globals.lights[0];
    let to_light = light.position.xyz - in.world_position;
    let l = normalize(to_light);
    let e = light.intensity.rgb / dot(to_light, to_light);
    var angle = max(dot(n, half_vector(l, v)), 0.0);
    if globals.panel == 1u {
        angle = max(dot(v, reflect_about(l, n)), 0.0);
    }
    let lit = select(0.0, 1.0, dot(n, l) > 0.0);
    let color = 0.1 * albedo + 0.6 * albedo * e * lambert(n, l) + 0.6 * e * pow(angle, params.p) * lit;
    return vec4<f32>(color, 1.0);
}
