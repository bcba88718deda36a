//! The headless hot-reload latency: a shader saved again and again, each time from the
//! write to the first frame rendered with its new pipelines (the worker validates and
//! builds, this thread swaps and renders).

use super::BenchError;
use crate::live::watch::{HotReload, Inputs, Reload, ReloadTuning};
use crate::session::{Session, SessionSpec};
use crate::{Atomics, Gpu};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// `saves` saves, each latency in milliseconds.
pub fn reload_latency(gpu: &Arc<Gpu>, atomics: Atomics, saves: usize) -> Result<Vec<f64>, BenchError> {
    reload_latency_with(gpu, atomics, saves, ReloadTuning::default())
}

/// [`reload_latency`] with the reload's optimisations as `tuning` says.
pub fn reload_latency_with(
    gpu: &Arc<Gpu>,
    atomics: Atomics,
    saves: usize,
    tuning: ReloadTuning,
) -> Result<Vec<f64>, BenchError> {
    let io = |what: &str| {
        let what = what.to_string();
        move |source| BenchError::Io { what, source }
    };
    let dir = std::env::temp_dir().join(format!("rastertoy-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(io("creating the bench's folder"))?;
    let file = dir.join("live.wgsl");
    let text = |i: usize| {
        crate::shader::DEFAULT_SHADER.replace(
            "var color = m.ka.rgb * globals.ambient.rgb;",
            &format!(
                "var color = m.ka.rgb * globals.ambient.rgb + vec3<f32>({}.0 / 1000.0);",
                i + 1
            ),
        )
    };
    std::fs::write(&file, text(0)).map_err(io("writing the bench's shader"))?;
    let spec = SessionSpec {
        shader: Some(file.clone()),
        size: (640, 480),
        atomics,
        ..Default::default()
    };
    let mut session = Session::open(gpu.clone(), &spec)?;
    let frame = session.frame(0, 30.0);
    let caps = crate::shader::capabilities(gpu.device.features());
    let inputs = Inputs {
        shader: Some(file.clone()),
        tuning,
        ..Default::default()
    };
    let hot = HotReload::start(inputs, vec![file.clone()], session.renderer.pipeline_builder(), caps)?;
    // notify needs a moment to arm its watches
    std::thread::sleep(Duration::from_millis(200));
    let mut out = Vec::new();
    for i in 1..=saves {
        let t0 = Instant::now();
        std::fs::write(&file, text(i)).map_err(io("saving the bench's shader"))?;
        let deadline = t0 + Duration::from_secs(10);
        while let Ok(event) = hot
            .events
            .recv_timeout(deadline.saturating_duration_since(Instant::now()))
        {
            if let Reload::Shader { pipelines, .. } = event {
                session.renderer.install_shader(pipelines);
                session.render(&frame)?;
                gpu.wait()?;
                out.push(t0.elapsed().as_secs_f64() * 1e3);
                break;
            }
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(out)
}

/// The reload's ablation: each optimisation off in turn, the variants interleaved in
/// `rounds` rounds of `saves` saves each (one run, so that the ratios compare like with
/// like). The first save of each round is left out: it also opens the warm-up's device.
/// Each row: its label and its latencies in milliseconds.
pub fn reload_ablation(
    gpu: &Arc<Gpu>,
    atomics: Atomics,
    saves: usize,
    rounds: usize,
) -> Result<Vec<(&'static str, Vec<f64>)>, BenchError> {
    let on = ReloadTuning::default();
    let variants = [
        ("all on", on),
        (
            "fresh warm-up renderer",
            ReloadTuning {
                keep_warm_renderer: false,
                ..on
            },
        ),
        (
            "serial build",
            ReloadTuning {
                parallel_build: false,
                ..on
            },
        ),
    ];
    let mut rows: Vec<(&'static str, Vec<f64>)> = variants.iter().map(|(l, _)| (*l, Vec::new())).collect();
    for _ in 0..rounds {
        for (k, (_, tuning)) in variants.iter().enumerate() {
            let ms = reload_latency_with(gpu, atomics, saves + 1, *tuning)?;
            rows[k].1.extend(ms.into_iter().skip(1));
        }
    }
    Ok(rows)
}
