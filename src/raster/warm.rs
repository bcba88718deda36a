//! Warming a shader up on a device of its own. A CPU driver (lavapipe, llvmpipe's GL)
//! compiles a pipeline when it first runs, on the queue's thread, and a fragment() can
//! take minutes to compile (a large private array, say): on the window's device that
//! would hold every later frame, a newer save's included. Run once on a throwaway
//! device, the compile fills the driver's shader cache instead, so that the same
//! pipelines then start at once on the window's device; and a warm-up that never ends
//! holds only its own device, which a newer save simply stops waiting for.

use super::{DrawOptions, Renderer};
use crate::gpu::{Atomics, Gpu, GpuError};
use crate::scene::{frame_for, Camera, Mesh};
use crate::shader::ShadingModule;
use std::sync::Arc;

/// Builds `shader`'s compute-path pipelines on `gpu` and runs them once over a small
/// frame (every pipeline a frame of the shaded views uses), waiting for the GPU.
pub fn warm_up(gpu: Arc<Gpu>, shader: &ShadingModule, atomics: Atomics) -> Result<(), GpuError> {
    let mut r = Renderer::new(gpu, atomics)?;
    let mesh = Mesh::load("builtin:plane").map_err(|e| GpuError::Internal(e.to_string()))?;
    r.set_mesh(&mesh)?;
    r.set_shader(shader)?;
    r.set_param_bytes(&shader.params.bytes(&shader.params.defaults()))?;
    r.resize(8, 8)?;
    let (centre, radius) = mesh.bounding_sphere();
    let frame = frame_for(&mesh, Camera::framing(centre, radius, 45.0, 1.0), 0.0);
    r.render(&frame, &DrawOptions::default())?;
    r.gpu().wait()
}
