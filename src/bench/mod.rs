//! `rastertoy bench`: the compute rasterizer against the GPU's own (a render pipeline
//! running the same fragment()) on the same adapter, side by side in one run. Figures
//! only: nothing here passes or fails. The binary prints what this module measures.
//!
//! - this file: timing (interleaved frames, the clock, the memory floor);
//! - scenes.rs: the scene catalogue and the sweep;
//! - measure.rs: one scene's figures, the ablation, and the JSON;
//! - reload.rs: the headless hot-reload latency.

mod measure;
mod reload;
mod scenes;

pub use measure::{
    ablation_variants, json_report, measure_scene, measure_sweep, prepare, BenchConfig, SceneResult, SweepResult,
};
pub use reload::{reload_ablation, reload_latency, reload_latency_with};
pub use scenes::{catalogue, overdraw_quads, sweep_cases, Scene};

use crate::{frame_for, DrawOptions, Gpu, GpuError, Renderer};
use std::time::Instant;

/// What can stop the bench.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Session(#[from] crate::SessionError),
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error(transparent)]
    Mesh(#[from] crate::scene::MeshError),
    #[error("{what}: {source}")]
    Io { what: String, source: std::io::Error },
    #[error("hot reload: {0}")]
    Reload(#[from] crate::live::watch::WatchError),
}

/// Frame times of one path, in milliseconds.
#[derive(Clone, Debug, Default)]
pub struct Timing {
    pub frames_ms: Vec<f64>,
    /// the same frames on the wall clock (submit to wait done)
    pub wall_ms: Vec<f64>,
    /// time per stage, median over the frames: GPU timestamps when the adapter has them,
    /// or (`staged`) the wall time of each stage run alone (time_stages)
    pub stages: Vec<(String, f64)>,
    /// the stages were timed alone by the wall clock
    pub staged: bool,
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
) -> Result<Vec<Timing>, GpuError> {
    let mut frame = frame_for(&scene.mesh, scene.camera(), 0.0);
    let profiled = r.is_profiling() && clock == Clock::Timestamps;
    let mut timings: Vec<Timing> = variants
        .iter()
        .map(|_| Timing {
            clock: clock.name(),
            ..Default::default()
        })
        .collect();
    let mut stage_samples: Vec<StageSamples> = vec![StageSamples::default(); variants.len()];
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
            stage_samples[k].add(&stages);
        }
    }
    for (t, samples) in timings.iter_mut().zip(stage_samples) {
        t.stages = samples.medians();
    }
    Ok(timings)
}

/// The compute path's time per stage by the wall clock, each stage submitted and waited
/// for alone (Renderer::set_staged), median over `frames` frames after one warm-up. For
/// CPU adapters, whose timestamps miss work: lavapipe's leave out most of the setup pass.
pub fn time_stages(r: &mut Renderer, gpu: &Gpu, scene: &Scene, frames: usize) -> Result<Vec<(String, f64)>, GpuError> {
    let mut frame = frame_for(&scene.mesh, scene.camera(), 0.0);
    let mut samples = StageSamples::default();
    r.set_staged(true);
    let mut run = || -> Result<(), GpuError> {
        for i in 0..frames + 1 {
            frame.frame = i as u32;
            r.render(&frame, &DrawOptions::default())?;
            gpu.wait()?;
            if i == 0 {
                continue;
            }
            samples.add(r.staged_times());
        }
        Ok(())
    };
    let out = run();
    r.set_staged(false);
    out?;
    Ok(samples.medians())
}

/// Each stage's times over several frames, in the order the stages first came.
#[derive(Clone, Default)]
struct StageSamples(Vec<(String, Vec<f64>)>);

impl StageSamples {
    fn add(&mut self, frame: &[(&'static str, f64)]) {
        for &(name, ms) in frame {
            match self.0.iter_mut().find(|(n, _)| n == name) {
                Some((_, v)) => v.push(ms),
                None => self.0.push((name.to_string(), vec![ms])),
            }
        }
    }

    fn medians(self) -> Vec<(String, f64)> {
        self.0.into_iter().map(|(n, v)| (n, median(&v))).collect()
    }
}

/// The memory floor of a scene: clear, then read the visibility buffer and write every
/// output texel (no raster, no shading).
pub fn time_floor(r: &mut Renderer, gpu: &Gpu, frames: usize, clock: Clock) -> Result<f64, GpuError> {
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

/// `--clock`: what the frame times are read from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum ClockChoice {
    /// GPU timestamps where the adapter has them, but the wall clock on a CPU adapter
    /// such as lavapipe (its device time is this CPU's, and its timestamps miss work)
    #[default]
    Auto,
    /// the wall time of submit and wait
    Wall,
    /// GPU timestamp queries (the wall clock where the adapter has none)
    Timestamps,
}

impl ClockChoice {
    /// The clock this choice gives on `gpu`.
    pub fn resolve(self, gpu: &Gpu) -> Clock {
        let timestamps = gpu.device.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        match self {
            ClockChoice::Auto => Clock::auto(gpu, timestamps),
            ClockChoice::Timestamps if timestamps => Clock::Timestamps,
            _ => Clock::Wall,
        }
    }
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
    /// drawn, falls outside every pass's timestamps; the stage times then come from
    /// time_stages).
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
