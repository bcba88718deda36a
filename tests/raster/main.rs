//! The compute rasterizer on the real adapter (lavapipe in CI): against the CPU reference
//! (reference.rs), its visibility paths and the GPU's own rasterizer against each other
//! (paths.rs), and every optimisation shown to change no key (optimisations.rs).

#[path = "../common/mod.rs"]
mod common;
mod history;
mod optimisations;
mod paths;
mod reference;

use common::*;
use glam::{Vec2, Vec3};
use rastertoy::raster::cpu::Accumulate;
use rastertoy::raster::{Switch, Tuning};
use rastertoy::{Cull, DrawOptions, Mesh, View};

/// A grid over more than the whole view with jittered interior vertices: every pixel
/// must be covered exactly once, on the CPU and on the GPU (overdraw view counts
/// every fragment, with no depth test).
fn jittered_grid(cells: u32, seed: u32) -> Mesh {
    let mut rng = seed;
    let mut next = move || {
        rng ^= rng << 13;
        rng ^= rng >> 17;
        rng ^= rng << 5;
        (rng as f32 / u32::MAX as f32) - 0.5
    };
    let n = cells + 1;
    let mut pos = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let mut p = Vec2::new(i as f32, j as f32) / cells as f32 * 2.0 - 1.0;
            if i > 0 && j > 0 && i < cells && j < cells {
                p += Vec2::new(next(), next()) * (1.4 / cells as f32);
            }
            pos.push(Vec3::new(p.x * 1.6, p.y * 1.6, 0.0));
        }
    }
    let mut idx = Vec::new();
    for j in 0..cells {
        for i in 0..cells {
            let a = j * n + i;
            // alternate the diagonal so both orientations of shared edges occur
            if (i + j) % 2 == 0 {
                idx.push([a, a + 1, a + n + 1]);
                idx.push([a, a + n + 1, a + n]);
            } else {
                idx.push([a, a + 1, a + n]);
                idx.push([a + 1, a + n + 1, a + n]);
            }
        }
    }
    mesh_from(pos, idx)
}
