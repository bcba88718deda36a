// rastertoy's default shader: Blinn-Phong shading, computed per pixel.
//
//   L = ka·Ia + Σ kd·(I/r²)·max(0, n·l) + ks·(I/r²)·max(0, n·h)^p
//
// Edit and save: the picture follows. docs/shader-api.md lists what you can use.

fn fragment(in: Fragment) -> vec4<f32> {
    let m = globals.material;
    let v = normalize(globals.eye.xyz - in.world_position);
    let n = select(-in.normal, in.normal, in.front_facing);
    // ambient: ka·Ia
    var color = m.ka.rgb * globals.ambient.rgb;
    // diffuse and specular of each light (blinn_phong_light in the prelude)
    for (var i = 0u; i < min(globals.light_count, 4u); i++) {
        color += blinn_phong_light(in.world_position, n, v, globals.lights[i], m);
    }
    return vec4<f32>(color, 1.0);
}
