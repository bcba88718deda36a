// The memory floor (bench only): what any frame must move at least, with no raster
// and no shading: read each pixel's visibility word and write its output texel.
@compute @workgroup_size(RT_BLOCK, RT_BLOCK)
fn memory_floor(@builtin(global_invocation_id) gid: vec3<u32>) {
    if gid.x < params.width && gid.y < params.height {
        let key = visibility[gid.y * params.width + gid.x];
        textureStore(output, vec2<i32>(gid.xy), vec4<f32>(f32(key.x & 1u), 0.0, 0.0, 1.0));
    }
}
