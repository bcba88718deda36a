// Overdraw: every covered fragment that passes the depth range adds one, no depth
// test. The count sits in the id word ([2p]); the buffer is cleared to zero.
@group(0) @binding(3) var<storage, read_write> visibility: array<atomic<u32>>;

fn vis_write(pixel: u32, depth_bits: u32, tri: u32) {
    atomicAdd(&visibility[2u * pixel], 1u);
}
