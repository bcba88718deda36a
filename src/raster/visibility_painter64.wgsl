// The painter's algorithm without sorting: triangles are painted back to front by the
// view depth of their centroid, ties in file order, with no depth test, so the last
// painted wins. Its rank is (−centroid depth, id): atomicMax of (~order << 32 | id)
// over a buffer cleared to 0 keeps the triangle painted last.
@group(0) @binding(3) var<storage, read_write> visibility: array<atomic<u64>>;

fn vis_write(pixel: u32, order: u32, tri: u32) {
    atomicMax(&visibility[pixel], (u64(~order) << 32u) | u64(tri));
}
