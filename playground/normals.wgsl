// Vertex normals from face normals: N_v = ΣN_i / ‖ΣN_i‖ over the triangles around a
// vertex, averaged three ways, on a cube whose faces are cut into triangles differently
// (builtin:cut-cube: the front in a fan of four from its lower left corner, the right
// face in two along a diagonal, the top in a fan of eight from its centre). Left to right:
//
//   face        each triangle its own normal: flat, the cube as it is
//   unweighted  the notes' formula: every triangle counts once, so a face cut into more
//               triangles at a corner pulls that corner's normal towards itself
//   area        each triangle weighted by its area: big triangles pull harder
//   angle       each triangle weighted by its angle at the vertex: a face's angles at a
//               corner add up to 90° however it is cut, so every corner's normal is the
//               cube's diagonal, (±1, ±1, ±1)/√3, whatever the cuts
//
// At the near corner (1, 1, 1) the right face has one triangle, the top two (of its
// fan of eight) and the front two (of its fan of four), so unweighted gives
// (1, 2, 2)/3 = (0.33, 0.67, 0.67); their areas there are 2, 1 and 2, so area gives
// (0.67, 0.33, 0.67); angle gives (0.58, 0.58, 0.58) (a unit test checks all three).
// The pictures still differ inside the faces even with angle weighting: the extra
// vertices (the edges' midpoints, the fans' centres) bring normals of their own, and
// the normals are interpolated over the triangles the cuts made.
//
// Try:  show = 1 to see the normals as colours (n·0.5 + 0.5)
//       --mesh builtin:cube (cut evenly: unweighted and area alike, angle still apart)
//       --mesh builtin:sphere:12 (all three differ: its triangles shrink to the poles)
//       --panel unweighted for one alone; --view wireframe for the cuts
//
// rastertoy: --mesh builtin:cut-cube --eye 2.6,2.2,3.4

// @panels face | unweighted | area | angle
// @panel-normals file | unweighted | area | angle

// @param show: u32 = 0 range(0, 1)

fn fragment(in: Fragment) -> vec4<f32> {
    var f = in;
    if globals.panel == 0u {
        f.normal = in.face_normal;
    }
    if params.show == 1u {
        return vec4<f32>(f.normal * 0.5 + 0.5, 1.0);
    }
    return vec4<f32>(blinn_phong(f), 1.0);
}
