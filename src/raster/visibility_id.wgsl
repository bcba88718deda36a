// 32-bit path, second pass: among fragments at the nearest depth, the smallest
// triangle id wins, the same order as the 64-bit key.
@group(0) @binding(3) var<storage, read_write> visibility: array<atomic<u32>>;

fn vis_write(pixel: u32, depth_bits: u32, tri: u32) {
    if atomicLoad(&visibility[2u * pixel + 1u]) == depth_bits {
        atomicMin(&visibility[2u * pixel], tri);
    }
}
