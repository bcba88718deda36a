// A toon shader: Lambert's cosine in three bands, and a rim.
// @param bands: f32 = 3.0 range(2, 8)
fn fragment(in: Fragment) -> vec4<f32> {
    let n = normalize(in.normal);
    let l = normalize(vec3<f32>(0.4, 0.8, 0.6));
    let v = normalize(globals.eye.xyz - in.world_position);
    let lambert = max(dot(n, l), 0.0);
    let band = floor(lambert * params.bands) / params.bands;
    let rim = select(0.0, 0.35, dot(n, v) < 0.3);
    let base = vec3<f32>(0.95, 0.55, 0.2);
    return vec4<f32>(base * (0.25 + 0.75 * band) + vec3<f32>(rim), 1.0);
}
