// 32-bit path, first pass: the nearest depth per pixel. Words are laid out like the
// 64-bit key in little-endian memory: [2p] = triangle id, [2p + 1] = depth bits.
@group(0) @binding(3) var<storage, read_write> visibility: array<atomic<u32>>;

fn vis_write(pixel: u32, depth_bits: u32, tri: u32) {
    if rt_tuned(RT_TUNE_EARLY_OUT) && atomicLoad(&visibility[2u * pixel + 1u]) <= depth_bits {
        return;
    }
    atomicMin(&visibility[2u * pixel + 1u], depth_bits);
}
