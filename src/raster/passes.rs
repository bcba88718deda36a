//! The screen passes' state (passes.wgsl): up to four buffers of one vec4<f32> a pixel,
//! twice (the previous frame's and this frame's), swapped after each frame. The passes
//! run in Shadertoy's order, A, B, C, D, image, and each reads the latest value of every
//! buffer: this frame's of the buffers before it, the previous frame's of its own and
//! those after it. The buffers are rgba32float in storage buffers: exact for counters and sums
//! (rgba16float holds integers only to 2048, and 64 summed frames lose the low bits),
//! readable and writable from a compute shader on every backend (a read-write float
//! storage texture needs a feature GL and many adapters lack), and sampled by the
//! prelude's own nearest and bilinear helpers, so they need no filterable format.
//! The `Renderer` methods at the end keep the state: made at the first frame that runs
//! the passes, cleared on a new size, another set of passes, or a reset.

use super::bindings::{Bound, PASSES};
use super::commands::pixel_groups;
use super::options::{DrawOptions, Raster};
use super::profiler::StageTimer;
use super::renderer::Renderer;
use super::resources::{buffer, texture, Target, STORAGE};
use super::shading::ShadingPipelines;
use crate::gpu::{Gpu, GpuError};
use crate::shader::passes::{PassSet, IMAGE};

/// The buffers of one shader's passes at one size.
pub(super) struct PassState {
    pub set: PassSet,
    pub size: (u32, u32),
    /// `sets[s][b]`: buffer b of set s (None: no pass writes b)
    sets: [[Option<wgpu::Buffer>; 4]; 2],
    /// the set that holds the latest frame's buffers
    latest: usize,
    scene: wgpu::Texture,
    /// `writes[s][b]`: buffer b's pass when set s is the latest: it writes set 1 − s,
    /// and reads set 1 − s for the buffers before b (written this frame), set s for b
    /// and those after
    writes: [[Option<wgpu::BindGroup>; 4]; 2],
    /// `reads[s]`: the image pass, reading set s
    reads: [wgpu::BindGroup; 2],
}

/// Storage buffers a stage of a pass pipeline binds: seven of the shading group (the
/// visibility keys and the output words among them), five of the passes' (four
/// buffers read, one written).
pub const STORAGE_BUFFERS: u32 = 12;

/// The error for an adapter with fewer storage buffers a stage than the passes bind.
pub fn too_few_storage_buffers(gpu: &Gpu) -> GpuError {
    GpuError::Limit {
        what: "screen passes (buffer_a … buffer_d, image)".into(),
        needed: format!("{STORAGE_BUFFERS} storage buffers a shader stage"),
        limit: format!(
            "{} on this adapter",
            gpu.device.limits().max_storage_buffers_per_shader_stage
        ),
    }
}

/// Bytes one buffer takes at `size`.
pub fn buffer_bytes(size: (u32, u32)) -> u64 {
    size.0 as u64 * size.1 as u64 * 16
}

impl PassState {
    /// Cleared buffers for `set` at the target's size.
    pub fn new(
        gpu: &Gpu,
        layout: &wgpu::BindGroupLayout,
        set: PassSet,
        target: &Target,
    ) -> Result<PassState, GpuError> {
        let size = (target.width, target.height);
        let bytes = buffer_bytes(size);
        let limit = gpu.device.limits().max_storage_buffer_binding_size;
        if bytes > limit {
            return Err(GpuError::Limit {
                what: format!("a pass buffer at {}×{}", size.0, size.1),
                needed: format!("{} MiB", bytes.div_ceil(1 << 20)),
                limit: format!("{} MiB a storage binding on this adapter", limit >> 20),
            });
        }
        let device = &gpu.device;
        gpu.scoped("allocating the pass buffers", || {
            let usage = STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
            let make = |label: &str, size: u64| buffer(device, label, size, usage);
            let sets: [[Option<wgpu::Buffer>; 4]; 2] = std::array::from_fn(|s| {
                std::array::from_fn(|b| set.has(b).then(|| make(&format!("passes.buffer{b}.{s}"), bytes)))
            });
            // read where no pass writes (zeros), and written by the image pass (unused)
            let (zero, sink) = (make("passes.zero", 16), make("passes.sink", 16));
            let scene = texture(
                device,
                "passes.scene",
                size,
                wgpu::TextureFormat::Rgba8Unorm,
                wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            );
            let scene_view = scene.create_view(&Default::default());
            // `read(b)`: the set buffer b is read from
            let group = |read: &dyn Fn(usize) -> usize, out: &wgpu::Buffer| {
                let buffer = |b: usize| sets[read(b)][b].as_ref().unwrap_or(&zero).as_entire_binding();
                PASSES.bind(
                    device,
                    layout,
                    &[
                        ("rt_pass_a", buffer(0)),
                        ("rt_pass_b", buffer(1)),
                        ("rt_pass_c", buffer(2)),
                        ("rt_pass_d", buffer(3)),
                        ("rt_pass_out", out.as_entire_binding()),
                        ("rt_pass_scene", wgpu::BindingResource::TextureView(&scene_view)),
                    ],
                )
            };
            let mut writes: [[Option<wgpu::BindGroup>; 4]; 2] = Default::default();
            for (s, row) in writes.iter_mut().enumerate() {
                for (b, slot) in row.iter_mut().enumerate() {
                    if let Some(out) = &sets[1 - s][b] {
                        *slot = Some(group(&|j| if j < b { 1 - s } else { s }, out)?);
                    }
                }
            }
            let reads = [group(&|_| 0, &sink)?, group(&|_| 1, &sink)?];
            Ok(PassState {
                set,
                size,
                sets,
                latest: 0,
                scene,
                writes,
                reads,
            })
        })?
    }

    /// Records one frame's passes after the resolve: the scene is copied, the buffer
    /// passes run in order, each writing the set that is not the latest (and reading
    /// it for the buffers before its own), then the image pass reads the new set and
    /// writes the output. Call [`PassState::advance`] once submitted. A frame
    /// that does not `advance` (a paused window drawing a moved camera) runs the image
    /// pass alone, over the latest set: the state stays as it was.
    pub fn record(
        &self,
        enc: &mut wgpu::CommandEncoder,
        timer: &mut StageTimer,
        shading: &ShadingPipelines,
        bound: &Bound,
        target: &Target,
        advance: bool,
    ) {
        enc.copy_texture_to_texture(
            target.output.as_image_copy(),
            self.scene.as_image_copy(),
            self.scene.size(),
        );
        let mut p = timer.compute(enc, "passes");
        let groups = pixel_groups(self.size);
        for (pass, pipeline) in &shading.passes {
            let group = if *pass == IMAGE {
                &self.reads[if advance { 1 - self.latest } else { self.latest }]
            } else if !advance {
                continue;
            } else {
                match &self.writes[self.latest][*pass] {
                    Some(g) => g,
                    None => continue,
                }
            };
            p.set_bind_group(0, &bound.globals, &[]);
            p.set_bind_group(1, &bound.parts[0].shading, &[]);
            p.set_bind_group(2, group, &[]);
            p.set_pipeline(pipeline);
            p.dispatch_workgroups(groups.0, groups.1, 1);
        }
        drop(p);
        if shading.passes.iter().any(|(pass, _)| *pass == IMAGE) {
            target.copy_output(enc);
        }
    }

    /// The inputs pass `pass` had in the last frame that advanced (for the inspector's
    /// debug render): the image pass reads the latest set; a buffer pass wrote it, and
    /// read the set before for its own buffer and those after it.
    pub fn debug_group(&self, pass: usize) -> Option<&wgpu::BindGroup> {
        if pass == IMAGE {
            Some(&self.reads[self.latest])
        } else {
            self.writes[1 - self.latest].get(pass)?.as_ref()
        }
    }

    /// The frame recorded last was submitted: its buffers are now the latest.
    pub fn advance(&mut self) {
        if self.set.keeps_state() {
            self.latest = 1 - self.latest;
        }
    }

    /// The latest value of buffer `b` (0..4), one vec4 a pixel, row by row from the top.
    pub fn read(&self, gpu: &Gpu, b: usize) -> Result<Vec<[f32; 4]>, GpuError> {
        let buffer = self.sets[self.latest]
            .get(b)
            .and_then(Option::as_ref)
            .ok_or_else(|| GpuError::Unsupported(format!("the shader has no pass that writes buffer {b}")))?;
        let size = buffer.size();
        let data = gpu.read_copy("readback.pass", size, |enc, staging| {
            enc.copy_buffer_to_buffer(buffer, 0, staging, 0, size);
        })?;
        Ok(bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(&data))
    }
}

impl Renderer {
    /// Clears the screen passes' buffers when the next frame begins (the window's R, a
    /// new case of a test suite); a frame being drawn in chunks finishes with them.
    pub fn reset_passes(&mut self) {
        self.clear_passes = true;
    }

    /// Switches the screen passes off (true) or back on: with them off, a frame shows the
    /// scene as the resolve drew it. The window does this, and says why, when a mesh too
    /// large for one storage binding cannot feed them; `render` refuses instead.
    pub fn set_passes_off(&mut self, off: bool) {
        self.passes_off = off;
    }

    /// Holds the screen passes' state still (true) or lets it advance again: a held
    /// frame runs the image pass alone, over the buffers as they are (a paused window).
    pub fn set_passes_held(&mut self, held: bool) {
        self.passes_held = held;
    }

    /// The screen passes the current shader defines.
    pub fn pass_set(&self) -> crate::shader::passes::PassSet {
        self.shading.as_ref().map(|s| s.pass_set).unwrap_or_default()
    }

    /// The latest value of pass buffer `b` (0..4 for buffer_a … buffer_d): one
    /// `[r, g, b, a]` a pixel, row by row from the top.
    pub fn read_pass_buffer(&self, b: usize) -> Result<Vec<[f32; 4]>, GpuError> {
        let state = self
            .passes
            .as_ref()
            .ok_or(GpuError::NotReady("no frame has run the screen passes"))?;
        state.read(&self.gpu, b)
    }

    /// Readies the pass buffers for a frame of `opts`; false: the frame runs no passes.
    pub(super) fn prepare_passes(&mut self, opts: &DrawOptions) -> Result<bool, GpuError> {
        if std::mem::take(&mut self.clear_passes) {
            self.passes = None;
        }
        let set = self.pass_set();
        if set.is_empty() || !opts.view.shades() || self.passes_off {
            return Ok(false);
        }
        let refuse = |why: String| {
            Err(GpuError::Unsupported(format!(
                "this shader has screen passes ({}), which {why}",
                set.describe()
            )))
        };
        if opts.raster == Raster::Hardware {
            return refuse("run on the compute path only: draw it with --raster compute".into());
        }
        if self.crop.is_some() {
            return refuse("need the whole screen in one render: a poster in tiles cannot run them".into());
        }
        if self.panels > 1 {
            return refuse("run on one panel, and this frame draws several (`--visibility both`)".into());
        }
        if self.mesh.as_ref().is_some_and(|m| m.parts.len() > 1) {
            return refuse(format!(
                "read the scene from a mesh that fits one storage binding, and this one takes {}",
                self.mesh_parts()
            ));
        }
        let target = self.target.as_ref().ok_or(GpuError::NotReady("no target"))?;
        let fresh = self
            .passes
            .as_ref()
            .is_some_and(|p| p.set == set && p.size == (target.width, target.height));
        if !fresh {
            self.passes = None;
            let layout = self
                .layouts
                .passes
                .as_ref()
                .ok_or_else(|| too_few_storage_buffers(&self.gpu))?;
            self.passes = Some(PassState::new(&self.gpu, layout, set, target)?);
        }
        Ok(true)
    }
}
