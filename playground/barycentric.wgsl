// Barycentric coordinates: every point of a triangle is p = α·a + β·b + γ·c with
// α + β + γ = 1, and any vertex attribute is interpolated the same way:
// colour = α·red + β·green + γ·blue.
//
// The corners are pure red, green and blue, so the colour is (α, β, γ) itself.
//
// Try:  show = 1: α alone, as grey: 1 at the red corner, falling to 0 along the edge
//       opposite it; show = 2: the isolines of α (α = 0.1, 0.2, …), parallel to that edge
//       the white dot is the centroid, α = β = γ = 1/3
//       --view wireframe
//
// rastertoy: --mesh builtin:triangle --eye 0,0,3 --target 0,0,0

// @param show: u32 = 0 range(0, 2)

fn fragment(in: Fragment) -> vec4<f32> {
    let b = in.barycentric;
    var c = in.color.rgb;
    if params.show == 1u {
        c = vec3<f32>(b.x);
    } else if params.show == 2u {
        c = vec3<f32>(step(0.9, fract(b.x * 10.0)));
    }
    // the centroid: all three coordinates near 1/3
    if length(b - vec3<f32>(1.0 / 3.0)) < 0.025 {
        c = vec3<f32>(1.0);
    }
    return vec4<f32>(c, 1.0);
}
