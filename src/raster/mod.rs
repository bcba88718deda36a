//! The compute rasterizer. Per frame:
//!
//! clear → vertex (user code) → setup (clip, cull, small triangles; bin the large) →
//! hi-z → tiles (binned large triangles) → resolve (user code) → the screen passes
//! (user code, when the shader has them: passes.rs).
//!
//! Each stage is a `.rs` beside its `.wgsl`: vertex, setup, hiz, tiles, resolve and
//! hardware (the GPU's own rasterizer, for comparison); `util` holds the small passes
//! between them. Without 64-bit atomics the setup, hi-z and tile passes run twice:
//! depth, then id. `cpu` is a CPU port of the same rules.

pub mod bindings;
pub mod cpu;
mod hardware;
mod hiz;
mod inspect;
pub mod options;
mod panels;
mod passes;
pub mod poster;
mod profiler;
mod resolve;
mod resources;
mod setup;
pub mod shading;
mod tiles;
pub mod types;
mod util;
mod vertex;
pub mod visibility;
mod warm;
pub mod wgsl;

pub use hardware::{check_options as check_hardware_options, HardwarePipelines};
pub use inspect::{PixelInfo, TriangleInfo};
pub use options::{
    Counter, Cull, DrawOptions, Raster, Switch, Tuning, View, Visibility, ITEM_CAPACITY, MAX_SIZE, RECORD_CAPACITY,
};
pub use resources::{largest_fitting, mesh_fits, target_fits};
pub use shading::{compose, HardwareBuildError, PipelineBuilder, ShadingPipelines};
pub use warm::{warm_renderer, warm_up, warm_up_on};

use crate::gpu::{Atomics, Gpu, GpuError, PendingRead};
use crate::scene::texture::TextureData;
use crate::scene::{Frame, Mesh};
use crate::shader::ShadingModule;
use bindings::Bound;
use options::DISPATCH_ROW;
use profiler::{Passes, Profiler};
use resources::{FrameBuffers, GpuTexture, MeshBuffers, Target};
use setup::RasterPipelines;
use std::sync::Arc;
use types::RtParams;
use visibility::KeyMode;

pub(crate) fn compute_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    label: &str,
    entry: &str,
) -> wgpu::ComputePipeline {
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    })
}

/// A colour attachment cleared to opaque black, then stored.
pub fn black_attachment(view: &wgpu::TextureView) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    Some(wgpu::RenderPassColorAttachment {
        view,
        resolve_target: None,
        depth_slice: None,
        ops: wgpu::Operations {
            load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
            store: wgpu::StoreOp::Store,
        },
    })
}

/// Workgroups for `n` threads in groups of 64, in rows of [`DISPATCH_ROW`] threads.
fn linear_groups(n: u32) -> (u32, u32) {
    let groups = n.div_ceil(64);
    let x = groups.min(DISPATCH_ROW / 64);
    (x, if x == 0 { 0 } else { groups.div_ceil(x) })
}

/// The bind group layouts of every module, and the pipeline layouts made of them.
struct Layouts {
    raster: wgpu::BindGroupLayout,
    util: wgpu::BindGroupLayout,
    globals: wgpu::BindGroupLayout,
    shading: wgpu::BindGroupLayout,
    hardware: wgpu::BindGroupLayout,
    /// None where the adapter allows fewer storage buffers a stage than the passes need
    passes: Option<wgpu::BindGroupLayout>,
    raster_pipeline: wgpu::PipelineLayout,
    util_pipeline: wgpu::PipelineLayout,
    shading_pipeline: wgpu::PipelineLayout,
    hardware_pipeline: wgpu::PipelineLayout,
    passes_pipeline: Option<wgpu::PipelineLayout>,
}

impl Layouts {
    fn new(device: &wgpu::Device) -> Layouts {
        use bindings::{pipeline_layout, GLOBALS, HARDWARE, PASSES, RASTER, SHADING, UTIL};
        let (raster, util, globals) = (RASTER.layout(device), UTIL.layout(device), GLOBALS.layout(device));
        let (shading, hardware) = (SHADING.layout(device), HARDWARE.layout(device));
        let passes = (device.limits().max_storage_buffers_per_shader_stage >= passes::STORAGE_BUFFERS)
            .then(|| PASSES.layout(device));
        Layouts {
            raster_pipeline: pipeline_layout(device, "raster.layout", &[&raster]),
            util_pipeline: pipeline_layout(device, "raster.util.layout", &[&util]),
            shading_pipeline: pipeline_layout(device, "shading.layout", &[&globals, &shading]),
            hardware_pipeline: pipeline_layout(device, "hardware.layout", &[&globals, &hardware]),
            passes_pipeline: passes
                .as_ref()
                .map(|p| pipeline_layout(device, "passes.layout", &[&globals, &shading, p])),
            raster,
            util,
            globals,
            shading,
            hardware,
            passes,
        }
    }
}

/// The renderer shared by the window, `render`, `bench` and the tests.
pub struct Renderer {
    gpu: Arc<Gpu>,
    atomics64: bool,
    /// the adapter has SHADER_INT64 (see `Switch::NativeWide`)
    native64: bool,
    layouts: Layouts,
    /// per visibility mode and wide arithmetic (native i64 or not), built when first used
    raster: Vec<(KeyMode, bool, RasterPipelines)>,
    util: util::UtilPipelines,
    shading: Option<ShadingPipelines>,
    hardware: Option<HardwarePipelines>,
    buffers: FrameBuffers,
    param_bytes: Vec<u8>,
    textures: [GpuTexture; 4],
    /// the built-in textures of the four slots, kept for [`Renderer::reset_textures`]
    default_textures: [GpuTexture; 4],
    sampler: wgpu::Sampler,
    mesh: Option<MeshBuffers>,
    /// the output size (all panels together)
    size: (u32, u32),
    /// one panel's target
    target: Option<Target>,
    /// several panels side by side, copied here
    composite: Option<wgpu::Texture>,
    /// panels in the last frame
    panels: usize,
    bound: Option<Bound>,
    profiler: Option<Profiler>,
    profile_labels: Vec<&'static str>,
    /// stage times by the wall clock, each stage run alone (`set_staged`)
    staged: bool,
    stage_walls: Vec<(&'static str, f64)>,
    /// the parameters of the frame begun with `render_deferred`, and whether its last
    /// chunk runs the screen passes
    deferred: Option<(RtParams, bool)>,
    /// the last panel's parameters (the inspector reads its visibility and view)
    last_params: Option<RtParams>,
    /// a poster in tiles: the part of the whole image the target is
    tile: Option<Tile>,
    /// the screen passes' buffers (made at the first frame that runs them)
    passes: Option<passes::PassState>,
    /// clear them when the next frame begins (not mid-frame: a frame in chunks keeps its own)
    clear_passes: bool,
    /// the screen passes are switched off (a window whose mesh cannot feed them)
    passes_off: bool,
}

/// One tile of an image too large for one render: the target covers the pixels from
/// `origin` of a `full`-sized image, drawn with the whole image's projection, so that
/// its pixels equal those of the whole image rendered at once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub origin: (u32, u32),
    pub full: (u32, u32),
}

impl Renderer {
    /// Builds the rasterizer's own pipelines, with the visibility path `atomics` resolves
    /// to on this device (see [`Gpu::atomics`]).
    pub fn new(gpu: Arc<Gpu>, atomics: Atomics) -> Result<Renderer, GpuError> {
        let atomics64 = gpu.atomics(atomics)?;
        let native64 = gpu.device.features().contains(wgpu::Features::SHADER_INT64);
        let defaults = crate::scene::texture::defaults();
        let g = gpu.clone();
        let device = &g.device;
        let (layouts, util, buffers, sampler) = g.scoped("creating the rasterizer pipelines", || {
            let layouts = Layouts::new(device);
            let util = util::UtilPipelines::new(device, &layouts.util_pipeline);
            let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("shading.trilinear"),
                address_mode_u: wgpu::AddressMode::Repeat,
                address_mode_v: wgpu::AddressMode::Repeat,
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                mipmap_filter: wgpu::MipmapFilterMode::Linear,
                ..Default::default()
            });
            (layouts, util, FrameBuffers::new(device), sampler)
        })?;
        let textures = [
            GpuTexture::upload(&gpu, &defaults[0])?,
            GpuTexture::upload(&gpu, &defaults[1])?,
            GpuTexture::upload(&gpu, &defaults[2])?,
            GpuTexture::upload(&gpu, &defaults[3])?,
        ];
        let r = Renderer {
            gpu,
            atomics64,
            native64,
            layouts,
            raster: Vec::new(),
            util,
            shading: None,
            hardware: None,
            buffers,
            param_bytes: vec![0; 16],
            default_textures: textures.clone(),
            textures,
            sampler,
            mesh: None,
            size: (0, 0),
            target: None,
            composite: None,
            panels: 1,
            bound: None,
            profiler: None,
            profile_labels: Vec::new(),
            staged: false,
            stage_walls: Vec::new(),
            deferred: None,
            last_params: None,
            tile: None,
            passes: None,
            clear_passes: false,
            passes_off: false,
        };
        // the raster pipelines are built when a frame first needs them: a renderer
        // starts quickly (the reload worker's warm-up makes its own)
        Ok(r)
    }

    pub fn gpu(&self) -> &Arc<Gpu> {
        &self.gpu
    }

    /// Whether the 64-bit visibility key is in use.
    pub fn atomics64(&self) -> bool {
        self.atomics64
    }

    /// A builder for shader pipelines that can run on another thread.
    pub fn pipeline_builder(&self) -> PipelineBuilder {
        PipelineBuilder {
            gpu: self.gpu.clone(),
            shading_layout: self.layouts.shading_pipeline.clone(),
            hardware_layout: self.layouts.hardware_pipeline.clone(),
            passes_layout: self.layouts.passes_pipeline.clone(),
        }
    }

    /// Builds the vertex and resolve pipelines from a validated shader, with its
    /// default parameter values. On error the previous pipelines stay in place.
    pub fn set_shader(&mut self, shader: &ShadingModule) -> Result<(), GpuError> {
        let pipelines = self.pipeline_builder().build(shader)?;
        self.install_shader(pipelines);
        let bytes = shader.params.bytes(&shader.params.defaults());
        self.set_param_bytes(&bytes)
    }

    /// Swaps in pipelines built by a [`PipelineBuilder`].
    pub fn install_shader(&mut self, pipelines: ShadingPipelines) {
        self.swap_shader(pipelines);
    }

    /// Swaps in `pipelines`, giving back the ones they replace. The pass buffers stay
    /// when the new shader has the same passes, and are cleared when not.
    pub fn swap_shader(&mut self, pipelines: ShadingPipelines) -> Option<ShadingPipelines> {
        if self.passes.as_ref().is_some_and(|p| p.set != pipelines.pass_set) {
            self.passes = None;
        }
        self.shading.replace(pipelines)
    }

    /// Builds the hardware path's pipelines from a module composed for `Raster::Hardware`.
    pub fn set_hardware_shader(&mut self, shader: &ShadingModule) -> Result<(), GpuError> {
        let pipelines = self.pipeline_builder().build_hardware(shader)?;
        self.install_hardware(Some(pipelines));
        Ok(())
    }

    /// Swaps in (or, with None, drops) the hardware path's pipelines.
    pub fn install_hardware(&mut self, pipelines: Option<HardwarePipelines>) {
        self.hardware = pipelines;
    }

    /// Whether the hardware path has pipelines for the shader in use.
    pub fn has_hardware(&self) -> bool {
        self.hardware.is_some()
    }

    /// Sets the bytes of the user's `params` uniform (see `ParamLayout::bytes`).
    pub fn set_param_bytes(&mut self, bytes: &[u8]) -> Result<(), GpuError> {
        let size = bytes.len().max(16).div_ceil(16) * 16;
        if self.buffers.user_params.size() as usize != size {
            let limit = self.gpu.device.limits().max_uniform_buffer_binding_size as usize;
            if size > limit {
                return Err(GpuError::Limit {
                    what: "the shader's parameters".into(),
                    needed: format!("{size} bytes"),
                    limit: format!("{limit} bytes of uniform buffer on this adapter"),
                });
            }
            self.buffers.user_params = self.gpu.scoped("allocating the parameter buffer", || {
                self.gpu.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("shading.params"),
                    size: size as u64,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            })?;
            self.bound = None;
        }
        let mut padded = bytes.to_vec();
        padded.resize(size, 0);
        self.param_bytes = padded;
        Ok(())
    }

    /// Uploads texture `slot` (0..4) with its mip chain.
    pub fn set_texture(&mut self, slot: usize, data: &TextureData) -> Result<(), GpuError> {
        if slot >= self.textures.len() {
            return Err(GpuError::Unsupported(format!(
                "there is no texture slot {slot} (tex0..tex3)"
            )));
        }
        self.textures[slot] = GpuTexture::upload(&self.gpu, data)?;
        self.bound = None;
        Ok(())
    }

    /// Puts the built-in textures back in every slot (a renderer reused for another
    /// scene, as `rastertoy test` does).
    pub fn reset_textures(&mut self) {
        self.textures = self.default_textures.clone();
        self.bound = None;
    }

    /// Uploads a mesh. On error the previous mesh stays.
    pub fn set_mesh(&mut self, mesh: &Mesh) -> Result<(), GpuError> {
        self.mesh = Some(MeshBuffers::upload(&self.gpu, mesh)?);
        self.bound = None;
        Ok(())
    }

    /// [`Renderer::set_mesh`] in parts of at most `max_vertices` vertices and
    /// `max_triangles` triangles, as a mesh past one storage binding is drawn (tests use
    /// small parts to check that the parts change no pixel).
    pub fn set_mesh_in_parts(
        &mut self,
        mesh: &Mesh,
        max_vertices: usize,
        max_triangles: usize,
    ) -> Result<(), GpuError> {
        self.mesh = Some(MeshBuffers::upload_in_parts(
            &self.gpu,
            mesh,
            max_vertices,
            max_triangles,
        )?);
        self.bound = None;
        Ok(())
    }

    /// How many parts the current mesh is drawn in.
    pub fn mesh_parts(&self) -> usize {
        self.mesh.as_ref().map_or(0, |m| m.parts.len())
    }

    /// Renders the next frames as `tile` of a larger image (None: whole images).
    pub fn set_tile(&mut self, tile: Option<Tile>) {
        self.tile = tile;
    }

    /// Sets the output size (of all panels together).
    pub fn resize(&mut self, width: u32, height: u32) -> Result<(), GpuError> {
        resources::check_size(width, height)?;
        self.size = (width, height);
        Ok(())
    }

    /// The size of one of `panels` side by side in the output.
    pub fn panel_size(&self, panels: usize) -> (u32, u32) {
        (self.size.0 / panels.max(1) as u32, self.size.1)
    }

    fn ensure_target(&mut self, (width, height): (u32, u32)) -> Result<(), GpuError> {
        if self
            .target
            .as_ref()
            .is_some_and(|t| (t.width, t.height) == (width, height))
        {
            return Ok(());
        }
        self.target = Some(Target::new(&self.gpu, width, height)?);
        self.bound = None;
        Ok(())
    }

    /// The output texture of the last frame (RGBA8, unorm, written as is).
    pub fn output(&self) -> Option<&wgpu::Texture> {
        if self.panels > 1 {
            self.composite.as_ref()
        } else {
            self.target.as_ref().map(|t| &t.output)
        }
    }

    fn raster_pipelines(&mut self, mode: KeyMode, native: bool) -> Result<usize, GpuError> {
        if let Some(i) = self.raster.iter().position(|(m, n, _)| *m == mode && *n == native) {
            return Ok(i);
        }
        if mode.needs_int64() && !self.atomics64 {
            return Err(GpuError::Internal(format!("{mode:?} asked for on the 32-bit path")));
        }
        let device = &self.gpu.device;
        let layout = &self.layouts.raster_pipeline;
        let p = self.gpu.scoped("building a raster pipeline", || {
            RasterPipelines::new(device, layout, mode, native)
        })?;
        self.raster.push((mode, native, p));
        Ok(self.raster.len() - 1)
    }

    /// Renders one frame into the output (submitted, not waited for).
    pub fn render(&mut self, frame: &Frame, opts: &DrawOptions) -> Result<(), GpuError> {
        self.render_panels(frame, std::slice::from_ref(opts))
    }

    /// One panel: the whole frame into the target.
    pub fn draw(&mut self, frame: &Frame, opts: &DrawOptions) -> Result<(), GpuError> {
        self.draw_panel(frame, opts, false)
    }

    fn draw_panel(&mut self, frame: &Frame, opts: &DrawOptions, defer: bool) -> Result<(), GpuError> {
        let shades = opts.view.shades();
        let shading = self.shading.as_mut().ok_or(GpuError::NotReady("no shader set"))?;
        shading.prepare(&self.gpu, shades)?;
        if opts.raster == Raster::Hardware {
            hardware::check_options(opts)?;
            let hw = self
                .hardware
                .as_mut()
                .ok_or(GpuError::NotReady("no hardware shader set"))?;
            hw.prepare(&self.gpu, shades)?;
        }
        let native = self.native64 && opts.tuning.is_on(Switch::NativeWide);
        let phases = KeyMode::phases(opts, self.atomics64);
        let mut rasters = Vec::with_capacity(phases.len());
        if opts.raster == Raster::Compute {
            for &m in phases {
                rasters.push(self.raster_pipelines(m, native)?);
            }
        }
        let run_passes = self.prepare_passes(opts)?;
        self.bind()?;
        let (Some(mesh), Some(target), Some(bound), Some(shading)) =
            (&self.mesh, &self.target, &self.bound, &self.shading)
        else {
            return Err(GpuError::NotReady("nothing bound"));
        };
        let resolve_pipeline = shading
            .resolve_for(shades)
            .ok_or(GpuError::Internal("the resolve pipeline was not prepared".into()))?;
        let (w, h) = (target.width, target.height);
        if opts.raster == Raster::Hardware && mesh.parts.len() > 1 {
            return Err(GpuError::Unsupported(format!(
                "the hardware path draws a mesh that fits one storage binding, and this one takes {} \
                 ({} triangles): draw it with --raster compute",
                mesh.parts.len(),
                mesh.triangle_count
            )));
        }
        let tuning = opts.effective_tuning();
        let (depth_near, depth_far) = depth_range(&frame.camera, mesh.sphere);
        let tile = self.tile.unwrap_or(Tile {
            origin: (0, 0),
            full: (w, h),
        });
        let params = RtParams {
            width: w,
            height: h,
            tile_x: tile.origin.0,
            tile_y: tile.origin.1,
            full_width: tile.full.0,
            full_height: tile.full.1,
            triangle_count: mesh.triangle_count,
            vertex_count: mesh.vertex_count,
            cull: opts.cull as u32,
            view: opts.view.code(),
            record_capacity: RECORD_CAPACITY,
            item_capacity: ITEM_CAPACITY,
            small_area: opts.small_area,
            // the overdraw view counts every fragment, whatever the visibility
            visibility: if opts.view.counts_fragments() {
                Visibility::ZBuffer.code()
            } else {
                opts.visibility.code()
            },
            depth_bits: opts.depth_bits.min(24),
            tuning: tuning.bits(),
            depth_near,
            depth_far,
            ..Default::default()
        };
        let mut globals = frame.globals(tile.full.0, tile.full.1);
        (globals.panel, globals.panel_count) = (opts.panel, opts.panel_count.max(1));
        for (slot, t) in globals.texture_size.iter_mut().zip(&self.textures) {
            let (tw, th) = (t.size.0 as f32, t.size.1 as f32);
            *slot = [tw, th, 1.0 / tw, 1.0 / th];
        }
        let (gpu, b) = (&self.gpu, &self.buffers);
        write_part_params(gpu, mesh, &params);
        gpu.queue.write_buffer(&b.globals, 0, bytemuck::bytes_of(&globals));
        gpu.queue.write_buffer(&b.user_params, 0, &self.param_bytes);
        let done = gpu.scoped("rendering a frame", || {
            let mut enc = gpu
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
            let mut passes = match self.staged {
                true => Passes::staged(gpu),
                false => Passes::new(self.profiler.as_ref()),
            };
            let parts = mesh.parts.iter().zip(&bound.parts);
            if opts.raster == Raster::Hardware {
                let (part, pb) = (&mesh.parts[0], &bound.parts[0]);
                let (vx, vy) = linear_groups(part.vertex_count);
                if vx > 0 {
                    let mut p = passes.compute(&mut enc, "vertex");
                    vertex::record(&mut p, shading, [&bound.globals, &pb.shading], (vx, vy));
                }
                if let (Some(hw), Some(group)) = (&self.hardware, &bound.hardware) {
                    let groups = [&bound.globals, group];
                    hardware::record(
                        &mut enc,
                        &mut passes,
                        hw,
                        target,
                        groups,
                        opts.cull,
                        shades,
                        mesh.triangle_count,
                    );
                }
                let done = passes.finish(&mut enc);
                gpu.queue.submit([enc.finish()]);
                return done;
            }
            let first = &bound.parts[0];
            if phases[0].clears_to_zero() {
                enc.clear_buffer(&target.visibility, 0, None);
            } else {
                let mut p = passes.compute(&mut enc, "clear");
                util::record_clear(&mut p, &self.util, &first.util, (w, h));
            }
            for (part, pb) in parts.clone() {
                let (vx, vy) = linear_groups(part.vertex_count);
                if vx > 0 {
                    let mut p = passes.compute(&mut enc, "vertex");
                    vertex::record(&mut p, shading, [&bound.globals, &pb.shading], (vx, vy));
                }
            }
            target.clear_touched(&mut enc);
            for &i in &rasters {
                let raster = &self.raster[i].2;
                // the bounds start afresh for each raster phase, the counters for each part
                enc.clear_buffer(&target.hiz, 0, None);
                for (part, pb) in parts.clone() {
                    let work = setup::SetupWork {
                        groups: linear_groups(part.triangle_count),
                        split: tuning.is_on(Switch::SplitSetup),
                        hiz: tuning.is_on(Switch::Hiz),
                    };
                    if work.groups.0 == 0 {
                        continue;
                    }
                    enc.clear_buffer(&b.counts, 0, None);
                    let groups = [&pb.raster, &pb.util];
                    setup::record(
                        &mut passes.compute(&mut enc, "setup/bin"),
                        raster,
                        &self.util,
                        groups,
                        &b.tile_dispatch,
                        &work,
                    );
                    if work.hiz {
                        hiz::record(
                            &mut passes.compute(&mut enc, "hi-z"),
                            &raster.hiz,
                            &self.util,
                            groups,
                            &b.tile_dispatch,
                        );
                    }
                    tiles::record(
                        &mut passes.compute(&mut enc, "raster"),
                        &raster.tiles,
                        &pb.raster,
                        &b.tile_dispatch,
                    );
                }
            }
            enc.clear_buffer(&target.resolve_count, 0, None);
            let shadings: Vec<&wgpu::BindGroup> = bound.parts.iter().map(|p| &p.shading).collect();
            resolve::record(
                &mut passes.compute(&mut enc, "resolve"),
                shading,
                (!defer).then_some(resolve_pipeline),
                &self.util,
                &bound.globals,
                &shadings,
                &first.util,
                &target.resolve_dispatch,
                (w, h),
            );
            if !defer {
                target.copy_output(&mut enc);
            }
            if let (false, true, Some(state)) = (defer, run_passes, &self.passes) {
                state.record(&mut enc, &mut passes, shading, bound, target);
            }
            let done = passes.finish(&mut enc);
            gpu.queue.submit([enc.finish()]);
            done
        })??;
        if let (false, true, Some(state)) = (defer, run_passes, &mut self.passes) {
            state.advance();
        }
        self.profile_labels = done.labels;
        self.stage_walls = done.walls;
        self.deferred = defer.then_some((params, run_passes));
        self.last_params = Some(params);
        Ok(())
    }

    /// Reads the output back as an RGBA8 image.
    pub fn read_rgba(&self) -> Result<image::RgbaImage, GpuError> {
        let output = self.output().ok_or(GpuError::NotReady("no frame rendered"))?;
        self.gpu.read_texture_rgba8(output)
    }

    /// Reads the visibility buffer of the last panel: one `[id word, depth word]` per
    /// pixel (the u64 key in little-endian order; in the overdraw view the id word is
    /// the count).
    pub fn read_visibility(&self) -> Result<Vec<[u32; 2]>, GpuError> {
        let target = self.target.as_ref().ok_or(GpuError::NotReady("no frame rendered"))?;
        let size = target.visibility.size();
        let data = self.gpu.read_copy("readback.visibility", size, |enc, staging| {
            enc.copy_buffer_to_buffer(&target.visibility, 0, staging, 0, size);
        })?;
        Ok(bytemuck::pod_collect_to_vec::<u8, [u32; 2]>(&data))
    }

    /// The work counts of the last compute frame's last raster phase.
    pub fn raster_counts(&self) -> Result<RasterCounts, GpuError> {
        let size = Counter::WORDS as u64 * 4;
        let data = self.gpu.read_copy("readback.counts", size, |enc, staging| {
            enc.copy_buffer_to_buffer(&self.buffers.counts, 0, staging, 0, size);
        })?;
        let c: Vec<u32> = bytemuck::pod_collect_to_vec(&data);
        Ok(RasterCounts {
            large_triangles: c[Counter::Records.slot()],
            tile_items: c[Counter::Items.slot()],
            hiz_skipped: c[Counter::HizSkipped.slot()],
            deferred: c[Counter::Deferred.slot()],
        })
    }
}

/// What the raster phase did (see [`Renderer::raster_counts`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RasterCounts {
    /// triangles binned to tiles (the rest were walked by their setup thread)
    pub large_triangles: u32,
    /// tile items made by binning
    pub tile_items: u32,
    /// tile items skipped whole by hierarchical z
    pub hiz_skipped: u32,
    /// triangles the split setup pass left to its deferred dispatch (clipped or large)
    pub deferred: u32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dispatch_rows() {
        assert_eq!(linear_groups(0), (0, 0));
        assert_eq!(linear_groups(1), (1, 1));
        assert_eq!(linear_groups(65536), (1024, 1));
        assert_eq!(linear_groups(65537), (1024, 2));
    }
}

/// The distances along the view that the mesh spans: its bounding sphere, within the
/// near and far planes (the depth view's black and white).
fn depth_range(camera: &crate::Camera, (centre, radius): (glam::Vec3, f32)) -> (f32, f32) {
    let forward = (camera.target - camera.eye).normalize_or_zero();
    let d = (centre - camera.eye).dot(forward);
    let near = (d - radius).clamp(camera.near, camera.far);
    let far = (d + radius).clamp(camera.near, camera.far);
    if far > near {
        (near, far)
    } else {
        (camera.near, camera.far)
    }
}

/// Writes each part's `RtParams`: `params` with the part's counts and id base.
fn write_part_params(gpu: &Gpu, mesh: &resources::MeshBuffers, params: &RtParams) {
    for part in &mesh.parts {
        let p = RtParams {
            triangle_count: part.triangle_count,
            vertex_count: part.vertex_count,
            tri_base: part.tri_base,
            ..*params
        };
        gpu.queue.write_buffer(&part.params, 0, bytemuck::bytes_of(&p));
    }
}
