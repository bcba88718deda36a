// Z-fighting: two nearly coplanar surfaces, far from the camera. A blue square lies
// 0.05 under a red one (builtin:layers, its gap set by vertex()); where they overlap,
// the red one is in front.
// Depth is stored with a finite number of bits: when two depths fall into the same
// step, the z-test cannot tell them apart, and the tie goes to whichever triangle wins
// ties (here the blue one). Which one wins then changes from one depth step to the
// next: the stripes of z-fighting. With f32 depth (24 bits of precision near 1) the red
// one wins everywhere.
//
// NDC depth is z = far·(d − near) / (d·(far − near)) ≈ 1 − near/d: most of its
// precision sits close to the near plane, so a near plane close to the eye makes the
// steps far away coarser still.
//
// Try:  --depth-bits 8, 11: a stripe is one depth step, and blue wins where both layers
//       fall into the same step, so more bits give finer steps and thinner blue stripes
//       (blue is 62% of the squares' pixels at 8 bits, 46% at 11, and from 12 bits on
//       35%, its own uncovered part); from 12 bits on
//       the steps are finer than the layers' depth gap and red wins everywhere, as with
//       --depth-bits 24 (f32's precision)
//       gap: the distance between the layers (moved in vertex())
//       gap = 0.003 with --depth-bits 12, 14: the layers closer, and those fight too
//       (16: clean)
//       --near 0.5: a near plane further out buys precision far away
//       the overlay's depth-bits slider
//
// rastertoy: --mesh builtin:layers --eye 0,2.5,6 --target 0,0,0 --fov 24 --near 0.1 --far 1000 --depth-bits 10

// @param gap: f32 = 0.05 range(0.001, 0.2)

fn vertex(in: VertexInput) -> VertexOutput {
    var v = in;
    if v.position.y > 0.0 {
        v.position.y = params.gap;
    }
    return default_vertex(v);
}

fn fragment(in: Fragment) -> vec4<f32> {
    return vec4<f32>(in.color.rgb, 1.0);
}
