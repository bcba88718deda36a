// Painter's algorithm on the 32-bit path, first pass: the highest rank per pixel.
@group(0) @binding(3) var<storage, read_write> visibility: array<atomic<u32>>;

fn vis_write(pixel: u32, order: u32, tri: u32) {
    atomicMax(&visibility[2u * pixel + 1u], ~order);
}
