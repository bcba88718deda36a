// Vertex normals from face normals: N_v = ΣN_i / ‖ΣN_i‖ over the faces around a vertex.
// A cube has one normal per face; averaged at its corners it shades like a blob.
//
// On the cube, unweighted and area give the same picture: all its triangles have the
// same area, so weighting by area changes nothing. Both depend on how the faces are cut
// into triangles: a corner that two triangles of a face meet counts that face twice.
// Angle weighting does not (a face's angles at a corner add up to 90° however it is
// cut), so its corners shade symmetrically. On --mesh builtin:sphere:12 all three differ
// (its triangles shrink towards the poles).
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
