//! `rastertoy bench`: frame times of fixed scenes, measured, never asserted.

use crate::{frame_for, CameraSpec, DrawOptions, Gpu, Mesh, Renderer, ShadingModule};
use std::sync::Arc;
use std::time::Instant;

/// One bench scene.
pub struct Scene {
    pub name: &'static str,
    pub mesh: Mesh,
    pub size: (u32, u32),
}

/// Timings of one scene, in milliseconds.
#[derive(Clone, Debug)]
pub struct Timing {
    pub name: String,
    pub triangles: usize,
    pub size: (u32, u32),
    pub frames_ms: Vec<f64>,
}

impl Timing {
    fn sorted(&self) -> Vec<f64> {
        let mut v = self.frames_ms.clone();
        v.sort_by(f64::total_cmp);
        v
    }

    pub fn median(&self) -> f64 {
        let v = self.sorted();
        if v.is_empty() {
            return f64::NAN;
        }
        let n = v.len();
        if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        }
    }

    /// Nearest-rank percentile.
    pub fn percentile(&self, p: f64) -> f64 {
        let v = self.sorted();
        if v.is_empty() {
            return f64::NAN;
        }
        let rank = ((p / 100.0) * v.len() as f64).ceil() as usize;
        v[rank.clamp(1, v.len()) - 1]
    }
}

/// Renders `frames` timed frames after one untimed warm-up frame. Each frame is
/// submitted and waited for, so the time is the wall time of the whole frame.
pub fn time_scene(
    gpu: &Arc<Gpu>,
    atomics64: bool,
    scene: &Scene,
    shader: &ShadingModule,
    frames: usize,
) -> anyhow::Result<Timing> {
    let mut r = Renderer::new(gpu.clone(), atomics64)?;
    r.set_shader(shader)?;
    r.set_mesh(&scene.mesh)?;
    r.resize(scene.size.0, scene.size.1)?;
    let cam = CameraSpec::default().resolve(&scene.mesh, scene.size.0 as f32 / scene.size.1 as f32);
    let mut frame = frame_for(&scene.mesh, cam, 0.0);
    let opts = DrawOptions::default();
    r.render(&frame, &opts)?;
    gpu.wait()?;
    let mut frames_ms = Vec::with_capacity(frames);
    for i in 0..frames {
        frame.frame = i as u32 + 1;
        frame.time = i as f32 / 60.0;
        let t = Instant::now();
        r.render(&frame, &opts)?;
        gpu.wait()?;
        frames_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    Ok(Timing {
        name: scene.name.to_string(),
        triangles: scene.mesh.triangle_count(),
        size: scene.size,
        frames_ms,
    })
}
