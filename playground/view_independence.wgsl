// Diffuse light does not depend on where you look from; specular light does.
//
//   diffuse   kd·(I/r²)·max(0, n·l)        n, l: the surface and the light, no v
//   specular  ks·(I/r²)·max(0, n·h)^p      h = (l + v)/‖l + v‖ turns with the eye v
//
// The lights here are fixed in the world (--light-space world) and the camera turns
// about the faceted sphere (--orbit 30, degrees a second). In the window, watch a facet:
// in the diffuse panel it keeps its brightness as it turns past you; in the specular
// panel facets flash one after another as each comes between the light and your eye.
//
// Measured with the inspector on facet 95 (its point 0.52, 0.64, 0.54): from the
// starting eye, `diffuse` = (0.99, 0.65, 0.39) and `specular` = (0.72, 0.69, 0.65);
// from three other eyes aimed at that point, `diffuse` = (0.99, 0.65, 0.39) each time
// and `specular` = 0. With --light-space camera the lights ride with the eye and the
// same point's `diffuse` goes 0.26, 0.26, 1.00 (red) from those three eyes.
//
// Try:  --light-space camera (the lights ride with the camera)
//       rastertoy render playground/view_independence.wgsl --frames 0-89 -o orbit.gif
//       rastertoy inspect playground/view_independence.wgsl --pixel 430,250 (facet 95)
//       rastertoy inspect playground/view_independence.wgsl --panel diffuse --pixel 400,300
//         --eye 2.5,1.5,-0.5 --target 0.5193,0.6401,0.5419 (the same point from elsewhere)
//       the overlay's "lights follow"
//
// rastertoy: --mesh builtin:icosphere:2 --normals flat --light-space world --orbit 30

// @panels diffuse | specular | both

fn fragment(in: Fragment) -> vec4<f32> {
    let m = globals.material;
    let n = facing_normal(in);
    let v = normalize(globals.eye.xyz - in.world_position);
    var diffuse = vec3<f32>(0.0);
    var specular = vec3<f32>(0.0);
    for (var i = 0u; i < min(globals.light_count, 4u); i++) {
        let light = globals.lights[i];
        let to_light = light.position.xyz - in.world_position;
        let l = normalize(to_light);
        let e = light.intensity.rgb / dot(to_light, to_light);
        diffuse += m.kd.rgb * e * lambert(n, l);
        specular += m.ks.rgb * e * pow(max(dot(n, half_vector(l, v)), 0.0), m.shininess) * select(0.0, 1.0, dot(n, l) > 0.0);
    }
    let ambient = m.ka.rgb * globals.ambient.rgb;
    switch globals.panel {
        case 0u: { return vec4<f32>(ambient + diffuse, 1.0); }
        case 1u: { return vec4<f32>(specular, 1.0); }
        default: { return vec4<f32>(ambient + diffuse + specular, 1.0); }
    }
}
