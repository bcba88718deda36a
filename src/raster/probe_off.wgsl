// The normal raster module: no pixel history (the call compiles to nothing).
const PROBE_CLIPPED: u32 = 0xffffffffu;

fn probe_fragment(pixel: vec2<u32>, t: Tri, z: f32, stored: u32) {}
