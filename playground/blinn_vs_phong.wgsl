// Two specular models, Blinn-Phong's exponent 4× Phong's:
//
//   Blinn-Phong  max(0, n·h)^(4p), h = (l + v)/‖l + v‖   (what the default shader uses)
//   Phong        max(0, v·r)^p,    r = 2(n·l)n − l        (the original)
//
// Head-on (the light behind the eye, on a sphere) the angle between n and h is half the
// angle between v and r, so 4× the exponent gives the same highlight. At a grazing angle
// it does not: this floor, lit by a low light beyond its far edge (the sun over water),
// gets a long thin streak from Blinn-Phong and a round blob from Phong. Measured at
// 800×600 (pixels brighter than half): both 131 rows tall, Blinn-Phong's 26 pixels
// wide, Phong's 150. The streak is what a wet road or a lake shows; it is why renderers
// kept the half vector.
//
// Try:  times = 1 (the same exponent: Blinn-Phong's streak grows to 62 × 220 pixels, wide
//       by tall, against Phong's 150 × 131)
//       --mesh builtin:sphere:64 --eye 0.5,2,-5 --target 0,0,0 (head-on: two equal discs,
//       18 × 18 pixels each; with times = 1 Blinn-Phong's is 35 × 35)
//       p; --panel Phong (one alone)
//
// rastertoy: --mesh builtin:plane:16 --eye 0,0.12,1 --target 0,0,-0.6 --fov 60

// @panels Blinn-Phong | Phong

// @param p: f32 = 64.0 range(1, 250)
// @param times: f32 = 4.0 range(1, 4)

fn fragment(in: Fragment) -> vec4<f32> {
    let albedo = vec3<f32>(0.25, 0.35, 0.45);
    let n = facing_normal(in);
    let v = normalize(globals.eye.xyz - in.world_position);
    // the light: low, beyond the floor's far edge (−1 in z), far enough to be even
    let l = normalize(vec3<f32>(0.0, 1.0, -6.0) - in.world_position);
    var specular = pow(max(dot(n, half_vector(l, v)), 0.0), params.times * params.p);
    if globals.panel == 1u {
        specular = pow(max(dot(v, reflect_about(l, n)), 0.0), params.p);
    }
    let lit = select(0.0, 1.0, dot(n, l) > 0.0);
    let color = 0.15 * albedo + 0.5 * albedo * lambert(n, l) + vec3<f32>(specular * lit);
    return vec4<f32>(color, 1.0);
}
