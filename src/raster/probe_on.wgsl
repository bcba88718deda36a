// The inspector's pixel history (inspect.rs, Renderer::explain): every fragment that
// passed the coverage test at the probed pixel, in the order the GPU wrote them. probe:
// [0] x, [1] y, [2] the count of fragments, [3] unused, then 4 words a fragment (up to
// RT_PROBE_CAPACITY): the mesh's triangle id, the plane's depth (f32 bits), the depth
// word stored in the key (after --depth-bits; PROBE_CLIPPED outside 0..1, which the
// z-test never sees) and the painter's order word.
const PROBE_CLIPPED: u32 = 0xffffffffu;

fn probe_fragment(pixel: vec2<u32>, t: Tri, z: f32, stored: u32) {
    if pixel.x != atomicLoad(&probe[0]) || pixel.y != atomicLoad(&probe[1]) {
        return;
    }
    let n = atomicAdd(&probe[2], 1u);
    if n < RT_PROBE_CAPACITY {
        let o = 4u + 4u * n;
        atomicStore(&probe[o], t.id + params.tri_base);
        atomicStore(&probe[o + 1u], bitcast<u32>(z));
        atomicStore(&probe[o + 2u], stored);
        atomicStore(&probe[o + 3u], t.order);
    }
}
