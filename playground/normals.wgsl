// Vertex normals from face normals: N_v = ΣN_i / ‖ΣN_i‖ over the faces around a vertex.
// A cube has one normal per face; averaged at its corners it shades like a blob.
//
// Try:  --normals file        (the cube's own, per-face normals)
//       --normals unweighted  (the notes' formula), area, angle (weighted variants)
//       --view normal         (the normals as colours, n·0.5 + 0.5)
//       show = 1 to see the normals as colours here
//
// rastertoy: --mesh builtin:cube --normals unweighted

// @param show: u32 = 0 range(0, 1)

fn fragment(in: Fragment) -> vec4<f32> {
    if params.show == 1u {
        return vec4<f32>(in.normal * 0.5 + 0.5, 1.0);
    }
    return vec4<f32>(blinn_phong(in), 1.0);
}
