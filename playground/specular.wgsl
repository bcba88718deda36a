// The specular exponent p of Blinn-Phong, ks·(I/r²)·max(0, n·h)^p, alone: each panel
// the whole sphere with p = 1, 10, 100, 1000. The larger p, the smaller and sharper
// the highlight: p is how shiny the surface is.
//
// Try:  ks; model = 1 for Phong's max(0, v·r)^p instead (its highlight is wider for
//       the same p); --panel 3 for p = 100 alone
//
// rastertoy: --mesh builtin:sphere:64

// @panels p = 1 | p = 10 | p = 100 | p = 1000

// @param ks: f32 = 1.0 range(0, 1)
// @param model: u32 = 0 range(0, 1)

fn fragment(in: Fragment) -> vec4<f32> {
    let p = pow(10.0, f32(globals.panel));
    let n = facing_normal(in);
    let v = normalize(globals.eye.xyz - in.world_position);
    let light = globals.lights[0];
    let to_light = light.position.xyz - in.world_position;
    let l = normalize(to_light);
    let e = light.intensity.rgb / dot(to_light, to_light);
    var angle = max(dot(n, half_vector(l, v)), 0.0);
    if params.model == 1u {
        angle = max(dot(v, reflect_about(l, n)), 0.0);
    }
    let lit = select(0.0, 1.0, dot(n, l) > 0.0);
    return vec4<f32>(params.ks * e * pow(angle, p) * lit, 1.0);
}
