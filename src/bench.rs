//! `rastertoy bench`: the compute rasterizer against the GPU's own (a render pipeline
//! running the same fragment()) on the same adapter, side by side in one run. Figures
//! only: nothing here passes or fails.

use crate::scene::texture::TextureData;
use crate::shader::compose::{capabilities, compose_for, Stages};
use crate::{frame_for, Camera, CameraSpec, DrawOptions, Gpu, Mesh, Renderer, UserShader};
use glam::{Vec2, Vec3, Vec4};
use std::sync::Arc;
use std::time::Instant;

/// One bench scene.
pub struct Scene {
    pub name: String,
    pub mesh: Mesh,
    pub size: (u32, u32),
    pub shader: UserShader,
    pub tex0: Option<TextureData>,
    pub camera: Option<Camera>,
}

/// Frame times of one path, in milliseconds.
#[derive(Clone, Debug, Default)]
pub struct Timing {
    pub frames_ms: Vec<f64>,
    /// the same frames on the wall clock (submit to wait done)
    pub wall_ms: Vec<f64>,
    /// GPU time per stage, median over the frames (timestamps), when the adapter has them
    pub stages: Vec<(String, f64)>,
    /// "gpu timestamps" or "wall time"
    pub clock: &'static str,
}

fn median(v: &[f64]) -> f64 {
    percentile(v, 50.0)
}

/// Nearest-rank percentile.
pub fn percentile(v: &[f64], p: f64) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    let rank = ((p / 100.0) * v.len() as f64).ceil() as usize;
    v[rank.clamp(1, v.len()) - 1]
}

impl Timing {
    pub fn median(&self) -> f64 {
        median(&self.frames_ms)
    }
    pub fn p95(&self) -> f64 {
        percentile(&self.frames_ms, 95.0)
    }
    pub fn wall_median(&self) -> f64 {
        median(&self.wall_ms)
    }
}

/// 8 full-screen quads at different depths (overdraw 8, large triangles).
pub fn overdraw_quads() -> Mesh {
    let mut m = Mesh::default();
    for k in 0..8 {
        let z = -1.0 - k as f32 * 0.25;
        let base = m.positions.len() as u32;
        for (x, y) in [(-4.0, -4.0), (4.0, -4.0), (4.0, 4.0), (-4.0, 4.0)] {
            m.positions.push(Vec3::new(x, y, z));
            m.uvs.push(Vec2::new((x + 4.0) / 8.0, (y + 4.0) / 8.0));
            m.colors.push(Vec4::new(0.3 + 0.08 * k as f32, 0.5, 0.7, 1.0));
        }
        // far quads first, so the compute and hardware depth tests both work for their keep
        m.indices.push([base, base + 1, base + 2]);
        m.indices.push([base, base + 2, base + 3]);
    }
    let key: Vec<u32> = (0..m.positions.len() as u32).collect();
    m.average_face_normals(&key);
    m.has_uv = true;
    m
}

/// Times several variants of a scene (paths, or optimisations switched off) with their
/// frames interleaved: frame i of every variant, then frame i + 1 of every variant. A
/// slow moment of the machine then falls on all variants alike, so their ratios hold
/// even when the absolute times drift.
pub fn time_interleaved(
    r: &mut Renderer,
    gpu: &Gpu,
    scene: &Scene,
    variants: &[DrawOptions],
    frames: usize,
    warmup: usize,
    clock: Clock,
) -> anyhow::Result<Vec<Timing>> {
    let cam = scene
        .camera
        .unwrap_or_else(|| CameraSpec::default().resolve(&scene.mesh, scene.size.0 as f32 / scene.size.1 as f32));
    let mut frame = frame_for(&scene.mesh, cam, 0.0);
    let profiled = r.is_profiling() && clock == Clock::Timestamps;
    let mut timings: Vec<Timing> = variants
        .iter()
        .map(|_| Timing {
            clock: clock.name(),
            ..Default::default()
        })
        .collect();
    let mut stage_samples: Vec<Vec<(String, Vec<f64>)>> = vec![Vec::new(); variants.len()];
    for i in 0..warmup + frames {
        frame.frame = i as u32;
        for (k, opts) in variants.iter().enumerate() {
            let start = Instant::now();
            r.render(&frame, opts)?;
            gpu.wait()?;
            let wall = start.elapsed().as_secs_f64() * 1e3;
            if i < warmup {
                continue;
            }
            let stages = r.stage_times()?;
            let total: f64 = stages.iter().map(|s| s.1).sum();
            let t = &mut timings[k];
            t.frames_ms.push(if profiled { total } else { wall });
            t.wall_ms.push(wall);
            for (name, ms) in stages {
                match stage_samples[k].iter_mut().find(|(n, _)| n == name) {
                    Some((_, v)) => v.push(ms),
                    None => stage_samples[k].push((name.to_string(), vec![ms])),
                }
            }
        }
    }
    for (t, samples) in timings.iter_mut().zip(stage_samples) {
        t.stages = samples.into_iter().map(|(n, v)| (n, median(&v))).collect();
    }
    Ok(timings)
}

/// The memory floor of a scene: clear, then read the visibility buffer and write every
/// output texel (no raster, no shading).
pub fn time_floor(r: &mut Renderer, gpu: &Gpu, frames: usize, clock: Clock) -> anyhow::Result<f64> {
    let profiled = r.is_profiling() && clock == Clock::Timestamps;
    let mut v = Vec::new();
    for i in 0..frames + 1 {
        let start = Instant::now();
        r.render_floor()?;
        gpu.wait()?;
        let wall = start.elapsed().as_secs_f64() * 1e3;
        let gpu_ms: f64 = r.stage_times()?.iter().map(|s| s.1).sum();
        if i > 0 {
            v.push(if profiled { gpu_ms } else { wall });
        }
    }
    Ok(median(&v))
}

/// What a frame's time is read from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Clock {
    /// the GPU time of all the frame's passes, from timestamp queries
    Timestamps,
    /// the wall time of submit and wait
    Wall,
}

impl Clock {
    /// Timestamps where the adapter has them, except on a CPU adapter (lavapipe): there
    /// the device is this CPU, submit + wait is the device's time, and its timestamps
    /// miss work (on lavapipe 22.3 the setup dispatch, where the small triangles are
    /// drawn, falls outside every pass's timestamps; the bench prints what they miss).
    pub fn auto(gpu: &Gpu, timestamps: bool) -> Clock {
        if timestamps && gpu.info.device_type != wgpu::DeviceType::Cpu {
            Clock::Timestamps
        } else {
            Clock::Wall
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Clock::Timestamps => "gpu timestamps",
            Clock::Wall => "wall time (submit to done)",
        }
    }
}

/// A renderer set up for a scene, with both paths' shaders, and timestamp queries
/// (for the stage times) where the adapter has them, unless `wall` turns them off.
pub fn prepare(gpu: &Arc<Gpu>, atomics64: bool, scene: &Scene, wall: bool) -> anyhow::Result<Renderer> {
    let caps = capabilities(gpu.device.features());
    let render = |d: Vec<crate::Diagnostic>| anyhow::anyhow!(crate::shader::diagnostics::render_all(&d));
    let compute = compose_for(&scene.shader, caps, Stages::Compute).map_err(render)?;
    let mut r = Renderer::new(gpu.clone(), atomics64)?;
    r.set_shader(&compute)?;
    if gpu.has_hardware_path {
        let hw = compose_for(&scene.shader, caps, Stages::Hardware).map_err(render)?;
        r.set_hardware_shader(&hw)?;
    }
    if let Some(t) = &scene.tex0 {
        r.set_texture(0, t)?;
    }
    r.set_mesh(&scene.mesh)?;
    r.resize(scene.size.0, scene.size.1)?;
    if !wall {
        r.enable_profiling();
    }
    Ok(r)
}
