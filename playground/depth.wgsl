// The depth buffer, linearised. NDC depth z is not linear in distance: with
// perspective_rh, z = far·(d − near) / (d·(far − near)), so most of 0..1 is spent
// close to the near plane. Linearised, d = near·far / (far − z·(far − near)).
//
// A floor receding from the camera, twice, in the convention of --view depth (near
// black, far white): on the left the distance d, linearised from the stored z, between
// view_near and view_far, an even ramp; on the right the stored NDC z itself. From the
// bottom of the picture to the far edge the distance triples (0.58 to 1.69), and z
// only goes from 0.68 to 0.92: the far floor shares a quarter of z's range, the
// precision that z-buffers lose far away (Ctrl+click to read d and in.depth).
//
// Try:  --near 0.01: z is 0.985 at the bottom already, 0.996 far away (precision moves
//       closer to the eye); --near 0.5: z from 0.15 to 0.78, more of it far away
//       view_near, view_far: the distances the left ramp spans
//       zfighting.wgsl: what too few bits of this depth do to a z-buffer
//
// rastertoy: --mesh builtin:plane:8 --eye 0,0.3,1.15 --target 0,0,-0.8 --near 0.2

// @panels linear | NDC

// @param view_near: f32 = 0.3 range(0, 5)
// @param view_far: f32 = 2.4 range(0, 5)

fn fragment(in: Fragment) -> vec4<f32> {
    if globals.panel == 1u {
        return vec4<f32>(vec3<f32>(in.depth), 1.0);
    }
    // linearize_depth(in.depth) equals in.linear_depth: shown from the buffer's value
    let d = linearize_depth(in.depth);
    let t = saturate((d - params.view_near) / max(params.view_far - params.view_near, 1e-6));
    return vec4<f32>(vec3<f32>(t), 1.0);
}
