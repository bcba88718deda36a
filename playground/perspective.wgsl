// Why interpolation must be perspective-correct. A plane seen at a slant: on the left,
// uv from the perspective-correct barycentrics (uv = Σ bᵢ·uvᵢ, with bᵢ ∝ sᵢ/wᵢ); on the
// right, uv interpolated linearly in screen space (the affine uv_screen = Σ sᵢ·uvᵢ).
// The two triangles of the quad bend the affine checkerboard along their diagonal.
//
// Try:  split = 0.0 (all perspective-correct) or 1.0 (all affine)
//       --view barycentric
//
// rastertoy: --mesh builtin:plane:1 --eye 0,0.45,1.3 --target 0,0,-0.4

// @param split: f32 = 0.5 range(0, 1)
// @param squares: f32 = 8.0 range(1, 32)

fn fragment(in: Fragment) -> vec4<f32> {
    var uv = in.uv;
    if in.pixel.x / globals.resolution.x > params.split {
        uv = in.uv_screen;
    }
    let c = mix(0.15, 0.9, checker(uv, params.squares));
    // a thin line at the split
    if abs(in.pixel.x - params.split * globals.resolution.x) < 1.0 {
        return vec4<f32>(1.0, 0.3, 0.2, 1.0);
    }
    return vec4<f32>(vec3<f32>(c), 1.0);
}
