//! The bench's stage times: GPU timestamps around each pass of a frame, or on a CPU
//! adapter each stage submitted and waited for alone (lavapipe's timestamps miss work);
//! and the bench's memory floor.

use super::commands::pixel_groups;
use super::renderer::Renderer;
use super::util;
use crate::gpu::{Gpu, GpuError};
use std::time::Instant;

/// Timestamp queries around each pass of a frame.
pub(super) struct Profiler {
    set: wgpu::QuerySet,
    resolved: wgpu::Buffer,
    readback: wgpu::Buffer,
    capacity: u32,
}

impl Profiler {
    const PASSES: u32 = 16;

    /// None where the device has no TIMESTAMP_QUERY.
    pub fn new(device: &wgpu::Device) -> Option<Profiler> {
        if !device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            return None;
        }
        let capacity = 2 * Self::PASSES;
        let buffer = |label: &str, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: capacity as u64 * 8,
                usage,
                mapped_at_creation: false,
            })
        };
        Some(Profiler {
            set: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("profile"),
                ty: wgpu::QueryType::Timestamp,
                count: capacity,
            }),
            resolved: buffer(
                "profile.resolved",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            readback: buffer(
                "profile.readback",
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            ),
            capacity,
        })
    }

    /// GPU time per stage, in milliseconds, summed over passes of the same name (the
    /// 32-bit path runs setup and raster twice). Waits for the frame.
    pub fn stage_times(&self, gpu: &Gpu, labels: &[&'static str]) -> Result<Vec<(&'static str, f64)>, GpuError> {
        let bytes = gpu.read_buffer(&self.readback)?;
        let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(&bytes);
        let period = gpu.queue.get_timestamp_period() as f64;
        let mut out: Vec<(&'static str, f64)> = Vec::new();
        for (k, name) in labels.iter().enumerate() {
            let ms = ticks[2 * k + 1].saturating_sub(ticks[2 * k]) as f64 * period / 1e6;
            match out.iter_mut().find(|(n, _)| n == name) {
                Some(slot) => slot.1 += ms,
                None => out.push((name, ms)),
            }
        }
        Ok(out)
    }
}

/// Stage times by the wall clock: the commands recorded up to each pass are submitted
/// and waited for before the pass begins, so that each stage runs alone. A stage's time
/// then includes the buffer clears and copies recorded after it, before the next.
struct Staged<'g> {
    gpu: &'g Gpu,
    /// the stage whose commands the encoder holds (None: before the first pass)
    current: Option<&'static str>,
    times: Vec<(&'static str, f64)>,
}

impl Staged<'_> {
    /// Runs what `enc` holds as the current stage, and leaves `enc` empty. What comes
    /// before the first pass joins the first stage.
    fn cut(&mut self, enc: &mut wgpu::CommandEncoder) -> Result<(), GpuError> {
        let Some(name) = self.current else {
            return Ok(());
        };
        let fresh = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("stage") });
        let done = std::mem::replace(enc, fresh);
        let start = Instant::now();
        self.gpu.queue.submit([done.finish()]);
        self.gpu.wait()?;
        let ms = start.elapsed().as_secs_f64() * 1e3;
        match self.times.iter_mut().find(|(n, _)| *n == name) {
            Some(slot) => slot.1 += ms,
            None => self.times.push((name, ms)),
        }
        Ok(())
    }
}

/// Times the stages of one command encoder: each pass by GPU timestamps when a profiler
/// is given, or each stage run alone and timed by the wall clock when staged.
pub(super) struct StageTimer<'p> {
    profiler: Option<&'p Profiler>,
    staged: Option<Staged<'p>>,
    /// the first failure of a staged submit (reported by finish)
    failed: Option<GpuError>,
    pub labels: Vec<&'static str>,
}

/// What a frame's timer measured: the pass names (timestamps, in order) and, when
/// staged, each stage's wall time.
pub(super) struct StageTimes {
    pub labels: Vec<&'static str>,
    pub walls: Vec<(&'static str, f64)>,
}

impl<'p> StageTimer<'p> {
    pub fn new(profiler: Option<&'p Profiler>) -> Self {
        StageTimer {
            profiler,
            staged: None,
            failed: None,
            labels: Vec::new(),
        }
    }

    /// Passes timed by the wall clock, each stage alone (see Staged).
    pub fn staged(gpu: &'p Gpu) -> Self {
        StageTimer {
            profiler: None,
            staged: Some(Staged {
                gpu,
                current: None,
                times: Vec::new(),
            }),
            failed: None,
            labels: Vec::new(),
        }
    }

    /// Staged: runs the commands so far as the current stage; `next` is the one after.
    fn cut(&mut self, enc: &mut wgpu::CommandEncoder, next: &'static str) {
        if let Some(s) = &mut self.staged {
            if let Err(e) = s.cut(enc) {
                self.failed.get_or_insert(e);
            }
            s.current = Some(next);
        }
    }

    /// The query indices for the next pass named `name` (None when not timing, or full).
    fn slot(&mut self, name: &'static str) -> Option<(&'p wgpu::QuerySet, u32, u32)> {
        let p = self.profiler?;
        let k = self.labels.len() as u32;
        if 2 * k + 1 >= p.capacity {
            return None;
        }
        self.labels.push(name);
        Some((&p.set, 2 * k, 2 * k + 1))
    }

    /// One compute pass per stage, so that the timestamps time each.
    pub fn compute<'e>(&mut self, enc: &'e mut wgpu::CommandEncoder, name: &'static str) -> wgpu::ComputePass<'e> {
        self.cut(enc, name);
        let writes = self.slot(name).map(|(set, a, b)| wgpu::ComputePassTimestampWrites {
            query_set: set,
            beginning_of_pass_write_index: Some(a),
            end_of_pass_write_index: Some(b),
        });
        enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(name),
            timestamp_writes: writes,
        })
    }

    /// The timestamp writes of a render pass named `name`, begun next in `enc`.
    pub fn render_writes(
        &mut self,
        enc: &mut wgpu::CommandEncoder,
        name: &'static str,
    ) -> Option<wgpu::RenderPassTimestampWrites<'p>> {
        self.cut(enc, name);
        self.slot(name).map(|(set, a, b)| wgpu::RenderPassTimestampWrites {
            query_set: set,
            beginning_of_pass_write_index: Some(a),
            end_of_pass_write_index: Some(b),
        })
    }

    /// Copies the timestamps for readback (after the frame's last pass); staged, runs
    /// the last stage.
    pub fn finish(mut self, enc: &mut wgpu::CommandEncoder) -> Result<StageTimes, GpuError> {
        if let Some(p) = self.profiler {
            let n = 2 * self.labels.len() as u32;
            if n > 0 {
                enc.resolve_query_set(&p.set, 0..n, &p.resolved, 0);
                enc.copy_buffer_to_buffer(&p.resolved, 0, &p.readback, 0, n as u64 * 8);
            }
        }
        self.cut(enc, "");
        if let Some(e) = self.failed {
            return Err(e);
        }
        Ok(StageTimes {
            labels: self.labels,
            walls: self.staged.map(|s| s.times).unwrap_or_default(),
        })
    }
}

impl Renderer {
    /// The memory floor of a frame (bench): clear the visibility buffer, then read it
    /// and write every output texel, with nothing else. Submitted, not waited for.
    pub fn render_floor(&mut self) -> Result<(), GpuError> {
        self.ensure_target(self.panel_size(1))?;
        self.bind()?;
        let (Some(bound), Some(target)) = (&self.bound, &self.target) else {
            return Err(GpuError::NotReady("nothing bound"));
        };
        let size = (target.width, target.height);
        let done = self.gpu.scoped("the memory floor", || {
            let mut enc = self
                .gpu
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("floor") });
            let mut timer = StageTimer::new(self.profiler.as_ref());
            util::record_clear(
                &mut timer.compute(&mut enc, "clear"),
                &self.util,
                &bound.parts[0].util,
                size,
            );
            let (x, y) = pixel_groups(size);
            let mut p = timer.compute(&mut enc, "floor");
            p.set_pipeline(&self.util.floor);
            p.set_bind_group(0, &bound.parts[0].util, &[]);
            p.dispatch_workgroups(x, y, 1);
            drop(p);
            let done = timer.finish(&mut enc);
            self.gpu.queue.submit([enc.finish()]);
            done
        })??;
        self.profile_labels = done.labels;
        Ok(())
    }

    /// Runs each stage of the following frames alone, submitted and waited for, and times
    /// it by the wall clock (`staged_times`): slower frames, but stage times that hold on
    /// a CPU adapter, whose timestamps miss work. Off again with false.
    pub fn set_staged(&mut self, on: bool) {
        self.staged = on;
        self.stage_walls.clear();
    }

    /// The last staged frame's wall time per stage, in ms (empty unless staged).
    pub fn staged_times(&self) -> &[(&'static str, f64)] {
        &self.stage_walls
    }

    /// Times every stage of the following frames with GPU timestamps. False where the
    /// device has no TIMESTAMP_QUERY.
    pub fn enable_profiling(&mut self) -> bool {
        self.profiler = Profiler::new(&self.gpu.device);
        self.profiler.is_some()
    }

    /// Whether frames are being timed with GPU timestamps.
    pub fn is_profiling(&self) -> bool {
        self.profiler.is_some()
    }

    /// GPU time per stage of the last frame, in milliseconds, summed over passes of
    /// the same stage (the 32-bit path runs setup and raster twice). Waits for the frame.
    pub fn stage_times(&self) -> Result<Vec<(&'static str, f64)>, GpuError> {
        match &self.profiler {
            Some(p) => p.stage_times(&self.gpu, &self.profile_labels),
            None => Ok(Vec::new()),
        }
    }
}
