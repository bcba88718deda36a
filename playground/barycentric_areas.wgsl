// Barycentric coordinates as areas. A point P inside triangle ABC splits it into three
// sub-triangles: PBC, APC and ABP. Each one's area, as a share of the whole, is P's
// coordinate for the vertex it leaves out:
//
//   α = area(PBC) / area(ABC),   β = area(APC) / area(ABC),   γ = area(ABP) / area(ABC)
//
// Here P is the white dot, at (α, β, γ) = (alpha, beta, 1 − alpha − beta); each
// sub-triangle has the colour of the vertex it leaves out (PBC red like A, APC green
// like B, ABP blue like C: the corners are tinted in their colours), so each colour's
// share of the triangle is that coordinate, and each lies opposite its own corner.
// A pixel q lies in PBC exactly when qα/α is the smallest of qα/α, qβ/β, qγ/γ (q = s·P +
// t·B + u·C with s, t, u ≥ 0 gives qα = s·α, and qβ/β, qγ/γ ≥ s).
//
// Try:  alpha, beta: move P and watch the three areas follow (alpha = 0.6, beta = 0.2:
//       the red sub-triangle is 60% of the picture's triangle)
//       Ctrl+click a pixel: `weights` are the chosen P's, `q` the pixel's own
//       rastertoy inspect playground/barycentric_areas.wgsl --pixel 400,300
//
// rastertoy: --mesh builtin:triangle --eye 0,0,3 --target 0,0,0

// @param alpha: f32 = 0.5 range(0.02, 0.96)
// @param beta: f32 = 0.3 range(0.02, 0.96)

fn fragment(in: Fragment) -> vec4<f32> {
    // P's coordinates: α and β from the sliders, γ the rest (kept inside the triangle)
    let a = params.alpha;
    let b = min(params.beta, 0.98 - a);
    let weights = vec3<f32>(a, b, 1.0 - a - b);
    // the triangle faces the camera: the screen's barycentrics are its own
    let q = in.barycentric_screen;
    let ratio = q / weights;
    var c = vec3<f32>(0.85, 0.2, 0.2);
    if ratio.y < ratio.x && ratio.y <= ratio.z {
        c = vec3<f32>(0.2, 0.75, 0.3);
    } else if ratio.z < ratio.x && ratio.z < ratio.y {
        c = vec3<f32>(0.25, 0.35, 0.9);
    }
    // the segments from P to the corners, where two sub-triangles meet (ratios i and j
    // equal and below the third), about a pixel wide (from the ratios' pixel gradients)
    let rx = in.dbary_dx / weights;
    let ry = in.dbary_dy / weights;
    for (var i = 0; i < 3; i++) {
        let j = (i + 1) % 3;
        let k = (i + 2) % 3;
        let gap = abs(ratio[i] - ratio[j]);
        let step = length(vec2<f32>(rx[i] - rx[j], ry[i] - ry[j]));
        if gap < 0.6 * step && min(ratio[i], ratio[j]) <= ratio[k] {
            c = mix(c, vec3<f32>(1.0), 0.6);
        }
    }
    // the corners, in their vertex's colour: each area lies opposite its corner
    let corner = max(q.x, max(q.y, q.z));
    if corner > 0.95 {
        let k = select(select(vec3<f32>(0.25, 0.35, 0.9), vec3<f32>(0.2, 0.75, 0.3), q.y == corner), vec3<f32>(0.85, 0.2, 0.2), q.x == corner);
        c = mix(k, vec3<f32>(1.0), 0.45);
    }
    if length(q - weights) < 0.02 {
        c = vec3<f32>(1.0);
    }
    return vec4<f32>(c, 1.0);
}
