//! Warming a shader up on a device of its own. A CPU driver (lavapipe, llvmpipe's GL)
//! compiles a pipeline when it first runs, on the queue's thread, and a fragment() can
//! take minutes to compile (a large private array, say): on the window's device that
//! would hold every later frame, a newer save's included. Run once on a throwaway
//! device, the compile fills the driver's shader cache instead, so that the same
//! pipelines then start at once on the window's device; and a warm-up that never ends
//! holds only its own device, which a newer save simply stops waiting for.

use super::options::DrawOptions;
use super::renderer::Renderer;
use crate::gpu::{Atomics, Gpu, GpuError};
use crate::scene::{frame_for, Camera, Mesh};
use crate::shader::ShadingModule;
use std::sync::Arc;

/// Builds `shader`'s compute-path pipelines on `gpu` and runs them once over a small
/// frame (every pipeline a frame of the shaded views uses), waiting for the GPU.
pub fn warm_up(gpu: Arc<Gpu>, shader: &ShadingModule, atomics: Atomics) -> Result<(), GpuError> {
    warm_up_on(&mut warm_renderer(gpu, atomics)?, shader)
}

/// A renderer to warm shaders up on: a small plane at 8×8. Kept from one warm-up to the
/// next, it keeps the rasterizer's own pipelines, which a fresh renderer builds at its
/// first frame (about 165 ms of a 200 ms warm-up on lavapipe).
pub fn warm_renderer(gpu: Arc<Gpu>, atomics: Atomics) -> Result<Renderer, GpuError> {
    let mut r = Renderer::new(gpu, atomics)?;
    let mesh = Mesh::load("builtin:plane").map_err(|e| GpuError::Internal(e.to_string()))?;
    r.set_mesh(&mesh)?;
    r.resize(8, 8)?;
    Ok(r)
}

/// [`warm_up`] on a renderer from [`warm_renderer`].
pub fn warm_up_on(r: &mut Renderer, shader: &ShadingModule) -> Result<(), GpuError> {
    let t0 = std::time::Instant::now();
    r.set_shader(shader)?;
    let t1 = std::time::Instant::now();
    let mesh = Mesh::load("builtin:plane").map_err(|e| GpuError::Internal(e.to_string()))?;
    let (centre, radius) = mesh.bounding_sphere();
    let frame = frame_for(&mesh, Camera::framing(centre, radius, 45.0, 1.0), 0.0);
    r.render(&frame, &DrawOptions::default())?;
    let t2 = std::time::Instant::now();
    r.gpu().wait()?;
    let ms = |a: std::time::Instant, b: std::time::Instant| (b - a).as_secs_f64() * 1e3;
    log::debug!(
        "warm-up: shader pipelines {:.1} ms, frame recorded {:.1} ms, run (the driver's compile) {:.1} ms",
        ms(t0, t1),
        ms(t1, t2),
        ms(t2, std::time::Instant::now())
    );
    Ok(())
}
