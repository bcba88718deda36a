//! One scene's figures: both paths with their frames interleaved, the stage times, the
//! memory floor and, when asked, each optimisation switched off; and the JSON of a run.

use super::{time_floor, time_interleaved, time_stages, BenchError, Clock, Scene, Timing};
use crate::raster::{RasterCounts, Switch, Tuning};
use crate::session::{Loaded, Session, SessionSpec};
use crate::{Atomics, CameraSpec, DrawOptions, Gpu, Raster, Renderer};
use serde_json::{json, Value};
use std::sync::Arc;

/// How a bench run measures.
#[derive(Clone, Copy, Debug)]
pub struct BenchConfig {
    pub atomics: Atomics,
    /// timed frames per scene and path (after the warm-up)
    pub frames: usize,
    pub clock: Clock,
    /// GPU timestamps for the stage times (beside the wall clock on a CPU adapter)
    pub profile: bool,
    /// also time each optimisation switched off
    pub ablation: bool,
}

/// A renderer set up for a scene through the session path, with the hardware path's
/// shader too where the adapter has it, and timestamp queries when profiling.
pub fn prepare(gpu: &Arc<Gpu>, cfg: &BenchConfig, scene: &Scene) -> Result<Renderer, BenchError> {
    let atomics = cfg.atomics;
    let cam = scene.camera();
    let spec = SessionSpec {
        size: scene.size,
        atomics,
        camera: CameraSpec {
            eye: Some(cam.eye),
            target: Some(cam.target),
            up: Some(cam.up),
            fov_y_deg: Some(cam.fov_y_deg),
            near: Some(cam.near),
            far: Some(cam.far),
        },
        raster: if gpu.has_hardware_path {
            Raster::Hardware
        } else {
            Raster::Compute
        },
        ..Default::default()
    };
    let loaded = Loaded {
        user: scene.shader.clone(),
        mesh: scene.mesh.clone(),
        textures: vec![scene.tex0.clone(), None, None, None],
    };
    let mut r = Session::from_loaded(gpu.clone(), &spec, loaded)?.renderer;
    if cfg.profile {
        r.enable_profiling();
    }
    Ok(r)
}

/// The compute and the hardware path of one scene, their frames interleaved.
pub fn time_both(
    r: &mut Renderer,
    gpu: &Gpu,
    scene: &Scene,
    frames: usize,
    warmup: usize,
    clock: Clock,
) -> Result<(Timing, Option<Timing>), BenchError> {
    let mut paths = vec![DrawOptions::default()];
    if gpu.has_hardware_path {
        paths.push(DrawOptions {
            raster: Raster::Hardware,
            ..Default::default()
        });
    }
    let mut t = time_interleaved(r, gpu, scene, &paths, frames, warmup, clock)?.into_iter();
    let compute = t.next().unwrap_or_default();
    Ok((compute, t.next()))
}

/// `bench --ablation`: every optimisation on, all off, then each one off alone.
pub fn ablation_variants() -> Vec<(String, Tuning)> {
    let on = Tuning::ALL_ON;
    let mut v = vec![("all on".to_string(), on), ("none".to_string(), Tuning::ALL_OFF)];
    v.extend(
        Switch::ALL
            .iter()
            .map(|s| (format!("no {}", s.name()), on.with(*s, false))),
    );
    v
}

/// What one scene measured.
pub struct SceneResult {
    pub name: String,
    pub triangles: usize,
    pub size: (u32, u32),
    pub compute: Timing,
    pub hardware: Option<Timing>,
    pub counts: RasterCounts,
    /// median ms of clearing and reading the visibility buffer and writing the output
    pub floor_ms: f64,
    /// compute median ms per ablation variant (empty unless asked)
    pub ablation: Vec<(String, f64)>,
}

impl SceneResult {
    pub fn ratio(&self) -> Option<f64> {
        self.hardware.as_ref().map(|h| self.compute.median() / h.median())
    }

    pub fn mtris_per_s(&self) -> f64 {
        self.triangles as f64 / self.compute.median() / 1e3
    }

    pub fn mpixels_per_s(&self) -> f64 {
        (self.size.0 * self.size.1) as f64 / self.compute.median() / 1e3
    }

    pub fn json(&self) -> Value {
        let stages = |t: &Timing| {
            t.stages
                .iter()
                .map(|(n, ms)| (n.clone(), json!(ms)))
                .collect::<serde_json::Map<_, _>>()
        };
        let h = self.hardware.as_ref();
        json!({
            "ablation_compute_ms": self.ablation.iter().map(|(n, ms)| (n.clone(), json!(ms))).collect::<serde_json::Map<_, _>>(),
            "name": self.name,
            "triangles": self.triangles,
            "width": self.size.0,
            "height": self.size.1,
            "compute_ms_median": self.compute.median(),
            "compute_ms_p95": self.compute.p95(),
            "compute_wall_ms_median": self.compute.wall_median(),
            "hardware_wall_ms_median": h.map(|h| h.wall_median()),
            "compute_mtris_per_s": self.mtris_per_s(),
            "compute_mpixels_per_s": self.mpixels_per_s(),
            "compute_stages_ms": stages(&self.compute),
            "compute_stages_clock": if self.compute.staged { "wall, each stage run alone" } else { "gpu timestamps" },
            "hardware_ms_median": h.map(|h| h.median()),
            "hardware_ms_p95": h.map(|h| h.p95()),
            "hardware_stages_ms": h.map(stages),
            "ratio": self.ratio(),
            "large_triangles": self.counts.large_triangles,
            "tile_items": self.counts.tile_items,
            "hiz_skipped_items": self.counts.hiz_skipped,
            "deferred_triangles": self.counts.deferred,
            "floor_ms": self.floor_ms,
        })
    }
}

/// Times one scene: both paths, the floor, and the ablation when asked.
pub fn measure_scene(gpu: &Arc<Gpu>, cfg: &BenchConfig, scene: &Scene) -> Result<SceneResult, BenchError> {
    let (frames, clock) = (cfg.frames, cfg.clock);
    let mut r = prepare(gpu, cfg, scene)?;
    let (mut compute, hardware) = time_both(&mut r, gpu, scene, frames, 3, clock)?;
    let counts = r.raster_counts()?;
    if clock == Clock::Wall {
        compute.stages = time_stages(&mut r, gpu, scene, frames.min(5))?;
        compute.staged = true;
    }
    let floor_ms = time_floor(&mut r, gpu, frames.min(10), clock)?;
    let mut variants = Vec::new();
    if cfg.ablation {
        // all on, then each optimisation off, frames interleaved so the ratios hold
        let list = ablation_variants();
        let opts: Vec<DrawOptions> = list
            .iter()
            .map(|(_, tuning)| DrawOptions {
                tuning: *tuning,
                ..Default::default()
            })
            .collect();
        let times = time_interleaved(&mut r, gpu, scene, &opts, frames, 3, clock)?;
        variants = list
            .into_iter()
            .map(|(n, _)| n)
            .zip(times.iter().map(Timing::median))
            .collect();
    }
    Ok(SceneResult {
        name: scene.name.clone(),
        triangles: scene.mesh.triangle_count(),
        size: scene.size,
        compute,
        hardware,
        counts,
        floor_ms,
        ablation: variants,
    })
}

/// One row of the sweep.
pub struct SweepResult {
    pub label: String,
    pub triangles: usize,
    pub size: (u32, u32),
    pub compute_ms: f64,
    pub hardware_ms: Option<f64>,
}

impl SweepResult {
    pub fn ratio(&self) -> Option<f64> {
        self.hardware_ms.map(|h| self.compute_ms / h)
    }

    pub fn json(&self) -> Value {
        json!({
            "case": self.label, "triangles": self.triangles, "width": self.size.0, "height": self.size.1,
            "compute_ms_median": self.compute_ms, "hardware_ms_median": self.hardware_ms,
        })
    }
}

/// Times one sweep case (at most 5 frames, one warm-up).
pub fn measure_sweep(gpu: &Arc<Gpu>, cfg: &BenchConfig, scene: &Scene) -> Result<SweepResult, BenchError> {
    let mut r = prepare(gpu, cfg, scene)?;
    let (c, h) = time_both(&mut r, gpu, scene, cfg.frames.min(5), 1, cfg.clock)?;
    Ok(SweepResult {
        label: scene.name.clone(),
        triangles: scene.mesh.triangle_count(),
        size: scene.size,
        compute_ms: c.median(),
        hardware_ms: h.map(|h| h.median()),
    })
}

/// The whole run as JSON (`bench --json`).
#[allow(clippy::too_many_arguments)]
pub fn json_report(
    gpu: &Gpu,
    atomics64: bool,
    clock: Clock,
    frames: usize,
    scenes: &[SceneResult],
    sweep: &[SweepResult],
    reload_ms: &[f64],
    reload_ablation: &[(&str, Vec<f64>)],
) -> Value {
    let reload = if reload_ms.is_empty() {
        Value::Null
    } else {
        json!({
            "saves": reload_ms.len(),
            "median_ms": super::percentile(reload_ms, 50.0),
            "p95_ms": super::percentile(reload_ms, 95.0),
        })
    };
    json!({
        "generator": "rastertoy bench",
        "adapter": gpu.info.name,
        "backend": format!("{:?}", gpu.info.backend),
        "driver": format!("{} {}", gpu.info.driver, gpu.info.driver_info),
        "atomics": if atomics64 { 64 } else { 32 },
        "clock": clock.name(),
        "frames": frames,
        "scenes": scenes.iter().map(SceneResult::json).collect::<Vec<_>>(),
        "scaling": sweep.iter().map(SweepResult::json).collect::<Vec<_>>(),
        "hot_reload": reload,
        "hot_reload_ablation": reload_ablation
            .iter()
            .map(|(label, ms)| json!({
                "variant": label,
                "saves": ms.len(),
                "median_ms": super::percentile(ms, 50.0),
                "p95_ms": super::percentile(ms, 95.0),
            }))
            .collect::<Vec<_>>(),
    })
}
