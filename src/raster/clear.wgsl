// The visibility clear: u64::MAX in every key (the painter and the overdraw count
// start at zero, which a buffer clear gives without this pass). Depth bits
// 0xffffffff lie above any depth in [0, 1].
//
// A thread clears RT_CLEAR_RUN consecutive keys (the buffer is row-major with no gaps):
// lavapipe pays for each workgroup and each batch of lanes, so fewer, longer threads
// clear faster than one a key.
@compute @workgroup_size(64)
fn clear_visibility(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let n = params.width * params.height;
    let first = (gid.y * groups.x * 64u + gid.x) * RT_CLEAR_RUN;
    for (var i = 0u; i < RT_CLEAR_RUN; i++) {
        let k = first + i;
        if k < n {
            visibility[k] = vec2<u32>(0xffffffffu);
        }
    }
}
