// Why interpolation must be perspective-correct. A plane seen at a slant, the same view
// in each panel (its near corners lie off the screen, below and beside it): on the left, uv from the perspective-correct barycentrics (uv = Σ bᵢ·uvᵢ, with
// bᵢ ∝ sᵢ/wᵢ); on the right, uv interpolated linearly in screen space (the affine
// uv_screen = Σ sᵢ·uvᵢ).
// The two triangles of the quad bend the affine checkerboard along their diagonal.
//
// Try:  --panel affine (one alone); squares; --view barycentric
//
// rastertoy: --mesh builtin:plane:1 --eye 0,0.45,1.3 --target 0,0,-0.4

// @panels perspective-correct | affine

// @param squares: f32 = 8.0 range(1, 32)

fn fragment(in: Fragment) -> vec4<f32> {
    let uv = select(in.uv, in.uv_screen, globals.panel == 1u);
    let c = mix(0.15, 0.9, checker(uv, params.squares));
    return vec4<f32>(vec3<f32>(c), 1.0);
}
