// Blinn-Phong reflection, term by term, each panel the whole sphere:
//
//   L = ka·Ia + kd·(I/r²)·max(0, n·l) + ks·(I/r²)·max(0, n·h)^p,   h = (l + v)/‖l + v‖
//
//   ambient   ka·Ia: the same everywhere, no shape at all
//   diffuse   kd·(I/r²)·max(0, n·l): bright where the surface faces the light
//   specular  ks·(I/r²)·max(0, n·h)^p: the highlight, where n is near the half vector
//   sum       the three added: the picture of the lecture notes
//
// Inspect:  Ctrl+click the brightest spot of the specular panel: the inspector lists
//       every value of fragment() there, line by line. spec_angle (this file's n·h) is
//       close to 1 at the highlight, and pow(spec_angle, p) stays large only there;
//       Ctrl+arrows step away from it and watch spec_angle fall. Headless:
//         rastertoy inspect playground/blinn_phong.wgsl --pixel 524,269
//
// Try:  ka, kd, ks, p, intensity; falloff = 0 to drop the 1/r²
//       model = 1 for Phong's reflection vector, max(0, v·r)^p, r = 2(n·l)n − l
//       --panel sum (one alone); --view light for the light without the colour
//       specular.wgsl (the exponent p) and blinn_vs_phong.wgsl (the two highlights)
//
// rastertoy: --mesh builtin:sphere:64

// @panels ambient | diffuse | specular | sum

// @param ka: f32 = 0.1 range(0, 1)
// @param kd: f32 = 0.7 range(0, 1)
// @param ks: f32 = 0.5 range(0, 1)
// @param p: f32 = 64.0 range(1, 1000)
// @param intensity: f32 = 1.0 range(0, 4)
// @param falloff: u32 = 1 range(0, 1)
// @param model: u32 = 0 range(0, 1)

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
    let ambient = params.ka * albedo * globals.ambient.rgb;
    let diffuse = params.kd * albedo * e * lambert(n, l);
    var spec_angle = max(dot(n, half_vector(l, v)), 0.0);
    if params.model == 1u {
        spec_angle = max(dot(v, reflect_about(l, n)), 0.0);
    }
    let specular = params.ks * e * pow(spec_angle, params.p) * select(0.0, 1.0, dot(n, l) > 0.0);
    var color = ambient + diffuse + specular;
    switch globals.panel {
        case 0u: { color = ambient; }
        case 1u: { color = diffuse; }
        case 2u: { color = specular; }
        default: {}
    }
    return vec4<f32>(color, 1.0);
}
