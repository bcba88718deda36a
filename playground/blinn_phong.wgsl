// Blinn-Phong reflection, term by term:
//
//   L = ka·Ia + kd·(I/r²)·max(0, n·l) + ks·(I/r²)·max(0, n·h)^p,   h = (l + v)/‖l + v‖
//
// Phong's original model uses the reflection vector instead: ks·(I/r²)·max(0, v·r)^p,
// r = 2(n·l)n − l.
//
// Try:  term = 1, 2, 3 (ambient, diffuse, specular alone)
//       strip = 1: the specular exponent p = 1, 10, 100, 1000 side by side
//       model = 1 (Phong) or 2 (Blinn-Phong left, Phong right)
//       falloff = 0 to drop the 1/r²
//
// rastertoy: --mesh builtin:sphere:64

// @param ka: f32 = 0.1 range(0, 1)
// @param kd: f32 = 0.7 range(0, 1)
// @param ks: f32 = 0.5 range(0, 1)
// @param p: f32 = 64.0 range(1, 1000)
// @param intensity: f32 = 1.0 range(0, 4)
// @param falloff: u32 = 1 range(0, 1)
// @param term: u32 = 0 range(0, 3)
// @param model: u32 = 0 range(0, 2)
// @param strip: u32 = 0 range(0, 1)

fn fragment(in: Fragment) -> vec4<f32> {
    let albedo = vec3<f32>(0.9, 0.6, 0.35);
    let n = facing_normal(in);
    let v = normalize(globals.eye.xyz - in.world_position);
    let light = globals.lights[0];
    let to_light = light.position.xyz - in.world_position;
    let r2 = dot(to_light, to_light);
    let l = to_light / sqrt(r2);
    // I/r²: the default light's I is scaled so that I/r² ≈ 1 at the mesh
    var e = light.intensity.rgb * params.intensity / r2;
    if params.falloff == 0u {
        e = vec3<f32>(params.intensity);
    }
    var p = params.p;
    var model = params.model;
    let x = in.pixel.x / globals.resolution.x;
    if params.strip == 1u {
        // p = 1, 10, 100, 1000 in four vertical bands
        p = pow(10.0, floor(x * 4.0));
    }
    if model == 2u {
        model = select(0u, 1u, x > 0.5);
    }
    let ambient = params.ka * albedo * globals.ambient.rgb;
    let diffuse = params.kd * albedo * e * lambert(n, l);
    var spec_angle = max(dot(n, half_vector(l, v)), 0.0);
    if model == 1u {
        spec_angle = max(dot(v, reflect_about(l, n)), 0.0);
    }
    let specular = params.ks * e * pow(spec_angle, p) * select(0.0, 1.0, dot(n, l) > 0.0);
    var color = ambient + diffuse + specular;
    switch params.term {
        case 1u: { color = ambient; }
        case 2u: { color = diffuse; }
        case 3u: { color = specular; }
        default: {}
    }
    return vec4<f32>(color, 1.0);
}
