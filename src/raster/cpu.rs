//! The CPU reference rasterizer: the same rules as the GPU stages, written plainly with
//! i64 edge functions, one pixel at a time. Tests compare the GPU against it. Its parts
//! are named like the WGSL functions they mirror:
//!
//! | here | WGSL |
//! |---|---|
//! | `CpuRaster::setup_triangle` (reject, clip, fan) | setup.wgsl `setup_triangle` |
//! | `CpuRaster::project` (snap to 1/`SUBPIXEL` px) | setup.wgsl `project` |
//! | `CpuRaster::raster_triangle` (area, cull, top-left walk) | setup.wgsl `triangle_of` + coverage.wgsl `walk_small` / tiles.wgsl `raster_tiles` |
//! | `CpuRaster::emit` (depth, quantisation, key) | coverage.wgsl `emit` + visibility_*.wgsl `vis_write` |
//! | `perspective_barycentrics` | fragment_input.wgsl `rt_fragment` |

use super::options::{Cull, GUARD, SUBPIXEL, SUBPIXEL_BITS};
use glam::{Mat4, Vec4};

/// What a covered fragment does to its pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Accumulate {
    /// Keep the smallest (depth bits << 32 | id): the z-buffer.
    MinKey,
    /// Count fragments (overdraw, watertightness).
    Count,
    /// The painter's algorithm: keep the largest (!centroid order << 32 | id).
    Painter,
}

#[derive(Clone, Copy, Debug)]
struct Screen {
    x: i32,
    y: i32,
    z: f32,
}

/// A CPU raster target: `keys[y * width + x]`, u64::MAX where empty (or counts).
pub struct CpuRaster {
    pub width: u32,
    pub height: u32,
    pub cull: Cull,
    pub mode: Accumulate,
    /// 0: full f32 depth; N: quantised to N bits
    pub depth_bits: u32,
    pub keys: Vec<u64>,
    /// the pixel whose fragments are kept in `probed` (the inspector's history)
    pub probe: Option<(u32, u32)>,
    /// every fragment at `probe`: (id, depth as stored, or the plane's where clipped; clipped)
    pub probed: Vec<(u32, f32, bool)>,
}

/// hi·2^32 + lo in f32, as `wide_to_f32` in wide.wgsl.
fn wide_to_f32(v: i64) -> f32 {
    ((v >> 32) as i32 as f32) * 4294967296.0 + (v as u32 as f32)
}

fn is_top_left(ax: i32, ay: i32, bx: i32, by: i32) -> bool {
    let (dx, dy) = (bx - ax, by - ay);
    dy < 0 || (dy == 0 && dx > 0)
}

fn edge(a: Screen, b: Screen, px: i32, py: i32) -> i64 {
    (b.x - a.x) as i64 * (py - a.y) as i64 - (b.y - a.y) as i64 * (px - a.x) as i64
}

fn plane_distance(plane: usize, c: Vec4) -> f32 {
    match plane {
        0 => c.z,
        1 => GUARD * c.w - c.x,
        2 => GUARD * c.w + c.x,
        3 => GUARD * c.w - c.y,
        _ => GUARD * c.w + c.y,
    }
}

fn before(a: Vec4, b: Vec4) -> bool {
    let (a, b) = (a.to_array(), b.to_array());
    for k in 0..3 {
        if a[k] != b[k] {
            return a[k] < b[k];
        }
    }
    a[3] < b[3]
}

fn intersect(a: Vec4, b: Vec4, da: f32, db: f32) -> Vec4 {
    if before(b, a) {
        b + (a - b) * (db / (db - da))
    } else {
        a + (b - a) * (da / (da - db))
    }
}

impl CpuRaster {
    pub fn new(width: u32, height: u32, cull: Cull, mode: Accumulate) -> CpuRaster {
        let fill = if mode == Accumulate::MinKey { u64::MAX } else { 0 };
        CpuRaster {
            width,
            height,
            cull,
            mode,
            depth_bits: 0,
            keys: vec![fill; (width * height) as usize],
            probe: None,
            probed: Vec::new(),
        }
    }

    /// Triangle id per pixel (None where empty).
    pub fn ids(&self) -> Vec<Option<u32>> {
        let empty = if self.mode == Accumulate::Painter { 0 } else { u64::MAX };
        self.keys
            .iter()
            .map(|&k| if k == empty { None } else { Some(k as u32) })
            .collect()
    }

    fn project(&self, c: Vec4) -> Screen {
        let ndc = c.truncate() / c.w;
        let sx = (ndc.x * 0.5 + 0.5) * self.width as f32;
        let sy = (0.5 - ndc.y * 0.5) * self.height as f32;
        Screen {
            x: (sx * SUBPIXEL as f32 + 0.5).floor() as i32,
            y: (sy * SUBPIXEL as f32 + 0.5).floor() as i32,
            z: ndc.z,
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn emit(&mut self, x: u32, y: u32, z: [f32; 3], inv_area: f32, e1: i64, e2: i64, id: u32, order: u32) {
        let b1 = wide_to_f32(e1) * inv_area;
        let b2 = wide_to_f32(e2) * inv_area;
        let mut depth = z[0] + b1 * (z[1] - z[0]) + b2 * (z[2] - z[0]);
        let probed = self.probe == Some((x, y));
        if !(0.0..=1.0).contains(&depth) {
            if probed {
                self.probed.push((id, depth, true));
            }
            return;
        }
        if self.depth_bits > 0 {
            let levels = ((1u32 << self.depth_bits.min(24)) - 1) as f32;
            depth = (depth * levels).round_ties_even() / levels;
        }
        if probed {
            self.probed
                .push((id, f32::from_bits(depth.to_bits() & 0x7fff_ffff), false));
        }
        let slot = &mut self.keys[(y * self.width + x) as usize];
        match self.mode {
            Accumulate::MinKey => {
                let key = (((depth.to_bits() & 0x7fff_ffff) as u64) << 32) | id as u64;
                *slot = (*slot).min(key);
            }
            Accumulate::Count => *slot += 1,
            Accumulate::Painter => *slot = (*slot).max(((!order as u64) << 32) | id as u64),
        }
    }

    fn raster_triangle(&mut self, s0: Screen, s1: Screen, s2: Screen, id: u32, order: u32) {
        let area = (s1.x - s0.x) as i64 * (s2.y - s0.y) as i64 - (s2.x - s0.x) as i64 * (s1.y - s0.y) as i64;
        if area == 0 {
            return;
        }
        let front = area < 0;
        if (self.cull == Cull::Back && !front) || (self.cull == Cull::Front && front) {
            return;
        }
        let (v0, v1, v2) = if front { (s0, s2, s1) } else { (s0, s1, s2) };
        let inv_area = 1.0 / wide_to_f32(area.abs());
        let mnx = v0.x.min(v1.x).min(v2.x);
        let mny = v0.y.min(v1.y).min(v2.y);
        let mxx = v0.x.max(v1.x).max(v2.x);
        let mxy = v0.y.max(v1.y).max(v2.y);
        // pixels whose centre X·S + S/2 lies in [mn, mx] (S = SUBPIXEL)
        let half = SUBPIXEL / 2;
        let x0 = ((mnx + half - 1) >> SUBPIXEL_BITS).max(0);
        let y0 = ((mny + half - 1) >> SUBPIXEL_BITS).max(0);
        let x1 = ((mxx - half) >> SUBPIXEL_BITS).min(self.width as i32 - 1);
        let y1 = ((mxy - half) >> SUBPIXEL_BITS).min(self.height as i32 - 1);
        let tl = [
            is_top_left(v1.x, v1.y, v2.x, v2.y),
            is_top_left(v2.x, v2.y, v0.x, v0.y),
            is_top_left(v0.x, v0.y, v1.x, v1.y),
        ];
        let z = [v0.z, v1.z, v2.z];
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (px, py) = (x * SUBPIXEL + half, y * SUBPIXEL + half);
                let e = [edge(v1, v2, px, py), edge(v2, v0, px, py), edge(v0, v1, px, py)];
                if (0..3).all(|k| e[k] > 0 || (e[k] == 0 && tl[k])) {
                    self.emit(x as u32, y as u32, z, inv_area, e[1], e[2], id, order);
                }
            }
        }
    }

    /// Rasterizes triangle `id` given its clip-space vertices.
    pub fn setup_triangle(&mut self, c: [Vec4; 3], id: u32) {
        if !c.iter().all(|v| v.abs().cmplt(Vec4::splat(1e30)).all()) {
            return;
        }
        let all = |f: &dyn Fn(Vec4) -> bool| c.iter().all(|v| f(*v));
        if all(&|v| v.x > v.w)
            || all(&|v| v.x < -v.w)
            || all(&|v| v.y > v.w)
            || all(&|v| v.y < -v.w)
            || all(&|v| v.z < 0.0)
            || all(&|v| v.z > v.w)
        {
            return;
        }
        let order = ((c[0].w + c[1].w + c[2].w) / 3.0).max(0.0).to_bits();
        let inside = (0..5).all(|p| c.iter().all(|v| plane_distance(p, *v) >= 0.0));
        if inside {
            let s = c.map(|v| self.project(v));
            self.raster_triangle(s[0], s[1], s[2], id, order);
            return;
        }
        let mut poly: Vec<Vec4> = c.to_vec();
        for p in 0..5 {
            let mut out = Vec::with_capacity(8);
            let n = poly.len();
            for i in 0..n {
                let (a, b) = (poly[i], poly[(i + 1) % n]);
                let (da, db) = (plane_distance(p, a), plane_distance(p, b));
                if da >= 0.0 {
                    out.push(a);
                }
                if (da >= 0.0) != (db >= 0.0) {
                    out.push(intersect(a, b, da, db));
                }
            }
            poly = out;
            if poly.len() < 3 {
                return;
            }
        }
        if !poly.iter().all(|v| v.w > 0.0) {
            return;
        }
        let s: Vec<Screen> = poly.iter().map(|v| self.project(*v)).collect();
        for i in 2..s.len() {
            self.raster_triangle(s[0], s[i - 1], s[i], id, order);
        }
    }

    /// Rasterizes a whole mesh given per-vertex clip positions.
    pub fn draw(&mut self, clip: &[Vec4], indices: &[[u32; 3]]) {
        for (id, t) in indices.iter().enumerate() {
            self.setup_triangle(t.map(|i| clip[i as usize]), id as u32);
        }
    }
}

/// Clip positions as the default vertex() computes them: view_proj · model · p.
pub fn clip_positions(positions: &[glam::Vec3], view_proj: Mat4) -> Vec<Vec4> {
    positions.iter().map(|p| view_proj * p.extend(1.0)).collect()
}

/// Perspective-correct barycentrics of the pixel at `ndc`, as the resolve pass
/// computes them: b ∝ (x − ndc.x·w) × (y − ndc.y·w), normalised to Σ bᵢ = 1.
pub fn perspective_barycentrics(clip: [Vec4; 3], ndc: glam::Vec2) -> glam::Vec3 {
    let xs = glam::Vec3::new(clip[0].x, clip[1].x, clip[2].x);
    let ys = glam::Vec3::new(clip[0].y, clip[1].y, clip[2].y);
    let ws = glam::Vec3::new(clip[0].w, clip[1].w, clip[2].w);
    let k = (xs - ndc.x * ws).cross(ys - ndc.y * ws);
    k / (k.x + k.y + k.z)
}
