// Texture mapping: each vertex carries (u, v); the resolve pass interpolates them
// perspective-correctly and looks the texture up there. uv runs 0..1 over the whole
// texture, whatever its size or aspect ratio.
//
// Try:  show = 1: uv as colour (u red, v green)
//       --tex0 assets/checkerboard.png, or any PNG/JPEG of yours
//       --filter nearest | bicubic | trilinear (bilinear is the default)
//       spot, with its own texture (one of the public test meshes, docs/meshes.md):
//         --mesh "$RASTERTOY_MESH_CORPUS/spot/spot_triangulated.obj"
//         --tex0 "$RASTERTOY_MESH_CORPUS/spot/spot_texture.png" --eye 2.4,0.9,-1.8 --target 0,0.15,0.1
//
// rastertoy: --mesh builtin:torus:64 --tex0 builtin:uv-grid --eye 0,2.8,2.8 --target 0,0,0

// @param show: u32 = 0 range(0, 1)

fn fragment(in: Fragment) -> vec4<f32> {
    if params.show == 1u {
        return vec4<f32>(fract(in.uv), 0.0, 1.0);
    }
    let albedo = sample_filtered(tex0, in).rgb;
    let n = facing_normal(in);
    let l = normalize(globals.lights[0].position.xyz - in.world_position);
    return vec4<f32>(albedo * (0.25 + 0.75 * lambert(n, l)), 1.0);
}
