//! GPU timestamps around each pass of a frame (the bench's stage times), and the
//! bench's memory floor.

use super::{util, Renderer};
use crate::gpu::{Gpu, GpuError};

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

/// The passes of one command encoder, each timed when a profiler is given.
pub(super) struct Passes<'p> {
    profiler: Option<&'p Profiler>,
    pub labels: Vec<&'static str>,
}

impl<'p> Passes<'p> {
    pub fn new(profiler: Option<&'p Profiler>) -> Self {
        Passes {
            profiler,
            labels: Vec::new(),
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

    /// The timestamp writes of a render pass named `name`.
    pub fn render_writes(&mut self, name: &'static str) -> Option<wgpu::RenderPassTimestampWrites<'p>> {
        self.slot(name).map(|(set, a, b)| wgpu::RenderPassTimestampWrites {
            query_set: set,
            beginning_of_pass_write_index: Some(a),
            end_of_pass_write_index: Some(b),
        })
    }

    /// Copies the timestamps for readback (after the frame's last pass).
    pub fn finish(self, enc: &mut wgpu::CommandEncoder) -> Vec<&'static str> {
        if let Some(p) = self.profiler {
            let n = 2 * self.labels.len() as u32;
            if n > 0 {
                enc.resolve_query_set(&p.set, 0..n, &p.resolved, 0);
                enc.copy_buffer_to_buffer(&p.resolved, 0, &p.readback, 0, n as u64 * 8);
            }
        }
        self.labels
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
        let labels = self.gpu.scoped("the memory floor", || {
            let mut enc = self
                .gpu
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("floor") });
            let mut passes = Passes::new(self.profiler.as_ref());
            util::record_clear(
                &mut passes.compute(&mut enc, "clear"),
                &self.util,
                &bound.parts[0].util,
                size,
            );
            let (x, y) = util::pixel_groups(size);
            let mut p = passes.compute(&mut enc, "floor");
            p.set_pipeline(&self.util.floor);
            p.set_bind_group(0, &bound.parts[0].util, &[]);
            p.dispatch_workgroups(x, y, 1);
            drop(p);
            let labels = passes.finish(&mut enc);
            self.gpu.queue.submit([enc.finish()]);
            labels
        })?;
        self.profile_labels = labels;
        Ok(())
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
