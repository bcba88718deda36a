// The depth buffer, linearised. NDC depth z is not linear in distance: with
// perspective_rh, z = far·(d − near) / (d·(far − near)), so most of 0..1 is spent
// close to the near plane. Linearised, d = near·far / (far − z·(far − near)).
//
// Try:  --near 0.01 (precision moves even closer to the eye)
//       zfighting.wgsl: what too few bits of this depth do to a z-buffer
//       mode = 1 to see raw NDC depth instead
//
// rastertoy: --mesh builtin:sphere:32

// @param view_near: f32 = 2.0 range(0, 20)
// @param view_far: f32 = 2.9 range(0, 20)
// @param mode: u32 = 0 range(0, 1)

fn fragment(in: Fragment) -> vec4<f32> {
    if params.mode == 1u {
        return vec4<f32>(vec3<f32>(in.depth), 1.0);
    }
    // linearize_depth(in.depth) equals in.linear_depth: shown from the buffer's value
    let d = linearize_depth(in.depth);
    let t = saturate((d - params.view_near) / max(params.view_far - params.view_near, 1e-6));
    return vec4<f32>(vec3<f32>(1.0 - t), 1.0);
}
