// The z-buffer as one 64-bit atomicMin of (depth bits << 32 | triangle id): depth
// is ≥ 0, so its f32 bits order like the depths, and equal depths keep the
// smaller triangle id.
@group(0) @binding(3) var<storage, read_write> visibility: array<atomic<u64>>;

fn vis_write(pixel: u32, depth_bits: u32, tri: u32) {
    let key = (u64(depth_bits) << 32u) | u64(tri);
    // a plain read first: skip the atomic when the pixel already holds something nearer
    if rt_tuned(RT_TUNE_EARLY_OUT) && atomicLoad(&visibility[pixel]) <= key {
        return;
    }
    atomicMin(&visibility[pixel], key);
}
