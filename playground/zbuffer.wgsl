// The z-buffer, and why the painter's algorithm fails.
//
// Three triangles overlap cyclically: green over red, red over blue, blue over green.
// The painter sorts whole triangles back to front by their centroid's depth and paints
// them without a depth test, so the last one painted wins everywhere it lies, and no
// order of whole triangles can be right. The z-buffer keeps, per pixel, the fragment
// with the smallest depth: z = z0 + β(z1 − z0) + γ(z2 − z0), interpolated in screen space.
//
// Inspect:  Ctrl+click where red and blue overlap in the right (z-buffer) panel: the
//       inspector lists both triangles that passed the coverage test there, with the
//       depth each stored; the nearer one wins the atomicMin. Its "painted" column is the
//       painter's order: the three centroids are equally far, so the painter paints in
//       id order and blue (triangle 2), painted last, covers red even where red is nearer.
//       Ctrl+click the same place in the left panel to see it. Headless, the same:
//         rastertoy inspect playground/zbuffer.wgsl --pixel 695,240
//         rastertoy inspect playground/zbuffer.wgsl --pixel 295,240   (the painter's panel)
//
// Try:  --visibility painter   (the painter alone)
//       --visibility zbuffer   (the z-buffer alone)
//       --mesh builtin:interpenetrating   (two triangles through each other)
//       zfighting.wgsl         (too few depth bits: z-fighting)
//
// rastertoy: --mesh builtin:cyclic --eye 0,0,4.3 --target 0,0,0 --visibility both

// @param shade_depth: f32 = 1.0 range(0, 1)

fn fragment(in: Fragment) -> vec4<f32> {
    // darker further away, so the depth order is visible (depth relative to the
    // camera's distance from the origin, where the triangles are)
    let fade = mix(1.0, 1.45 - 0.5 * in.linear_depth / length(globals.eye.xyz), params.shade_depth);
    return vec4<f32>(in.color.rgb * fade, 1.0);
}
