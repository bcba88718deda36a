// Painter's algorithm on the 32-bit path, second pass: the largest id at that rank.
@group(0) @binding(3) var<storage, read_write> visibility: array<atomic<u32>>;

fn vis_write(pixel: u32, order: u32, tri: u32) {
    if atomicLoad(&visibility[2u * pixel + 1u]) == ~order {
        atomicMax(&visibility[2u * pixel], tri);
    }
}
