// The visibility clear: u64::MAX in every key (the painter and the overdraw count
// start at zero, which a buffer clear gives without this pass). Depth bits
// 0xffffffff lie above any depth in [0, 1].
@compute @workgroup_size(8, 8)
fn clear_visibility(@builtin(global_invocation_id) gid: vec3<u32>) {
    if gid.x < params.width && gid.y < params.height {
        visibility[gid.y * params.width + gid.x] = vec2<u32>(0xffffffffu);
    }
}
