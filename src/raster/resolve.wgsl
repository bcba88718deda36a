// Resolve pass: for each pixel, the visible triangle's attributes, then fragment().
@compute @workgroup_size(8, 8)
fn rt_resolve_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    if gid.x >= rt_params.width || gid.y >= rt_params.height {
        return;
    }
    let key = rt_visibility[gid.y * rt_params.width + gid.x];
    let pixel = vec2<f32>(gid.xy) + vec2<f32>(0.5);
    var color: vec4<f32>;
    if rt_params.view == 6u {
        color = rt_heat(key.x);
    } else if select(key.x == RT_EMPTY, key.y == 0u, rt_params.visibility == 1u) {
        color = rt_background_color(pixel);
    } else {
        color = rt_view_color(rt_fragment(key.x, pixel));
    }
    textureStore(rt_output, vec2<i32>(gid.xy), color);
}
