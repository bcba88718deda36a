//! The renderer the window, `render`, `bench` and the tests share: its pipelines,
//! buffers, mesh, textures and target, and what sets them. A frame is recorded in
//! frame.rs; panels side by side in panels.rs; the screen passes' state in passes.rs.

use super::bindings::{Bound, Layouts};
use super::frame::{FramePlan, Span};
use super::hardware::HardwarePipelines;
use super::options::{Counter, DrawOptions};
use super::passes::PassState;
use super::profiler::Profiler;
use super::resources::{self, FrameBuffers, GpuTexture, MeshBuffers, Target};
use super::setup::RasterPipelines;
use super::shading::{PipelineBuilder, ShadingPipelines};
use super::util::UtilPipelines;
use super::visibility::KeyMode;
use crate::gpu::{Atomics, Gpu, GpuError};
use crate::scene::texture::TextureData;
use crate::scene::{Frame, Mesh};
use crate::shader::ShadingModule;
use std::sync::Arc;

/// The renderer shared by the window, `render`, `bench` and the tests.
pub struct Renderer {
    pub(super) gpu: Arc<Gpu>,
    pub(super) atomics64: bool,
    /// the adapter has SHADER_INT64 (see `Switch::NativeWide`)
    pub(super) native64: bool,
    pub(super) layouts: Layouts,
    /// per visibility mode, wide arithmetic (native i64 or not) and probe (the
    /// inspector's pixel history), built when first used
    pub(super) raster: Vec<(KeyMode, bool, bool, RasterPipelines)>,
    pub(super) util: UtilPipelines,
    pub(super) shading: Option<ShadingPipelines>,
    pub(super) hardware: Option<HardwarePipelines>,
    pub(super) buffers: FrameBuffers,
    pub(super) param_bytes: Vec<u8>,
    pub(super) textures: [GpuTexture; 4],
    /// the built-in textures of the four slots, kept for [`Renderer::reset_textures`]
    pub(super) default_textures: [GpuTexture; 4],
    pub(super) sampler: wgpu::Sampler,
    pub(super) mesh: Option<MeshBuffers>,
    /// the output size (all panels together)
    pub(super) size: (u32, u32),
    /// one panel's target
    pub(super) target: Option<Target>,
    /// several panels side by side, copied here
    pub(super) composite: Option<wgpu::Texture>,
    /// panels in the last frame
    pub(super) panels: usize,
    pub(super) bound: Option<Bound>,
    pub(super) profiler: Option<Profiler>,
    pub(super) profile_labels: Vec<&'static str>,
    /// stage times by the wall clock, each stage run alone (`set_staged`)
    pub(super) staged: bool,
    pub(super) stage_walls: Vec<(&'static str, f64)>,
    /// the last frame planned: the one a window draws in steps, and the one the
    /// inspector reads (its visibility and view)
    pub(super) plan: Option<FramePlan>,
    /// a poster in pieces: the part of the whole image the target is
    pub(super) crop: Option<Crop>,
    /// the screen passes' buffers (made at the first frame that runs them)
    pub(super) passes: Option<PassState>,
    /// clear them when the next frame begins (not mid-frame: a frame in chunks keeps its own)
    pub(super) clear_passes: bool,
    /// the screen passes are switched off (a window whose mesh cannot feed them)
    pub(super) passes_off: bool,
    /// the screen passes' state is held: frames run the image pass alone
    pub(super) passes_held: bool,
    /// the frames record the inspector's pixel history (probe_on.wgsl)
    pub(super) probing: bool,
    /// each panel's vertex inputs, with its own normals (`// @panel-normals`; empty:
    /// the mesh's own in every panel), and the panel whose are in the mesh's buffer now
    pub(super) panel_inputs: Vec<wgpu::Buffer>,
    pub(super) inputs_shown: Option<usize>,
}

/// One piece of a poster, an image too large for one render: the target covers the
/// pixels from `origin` of a `full`-sized image, drawn with the whole image's
/// projection, so that its pixels equal those of the whole image rendered at once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Crop {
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
            let util = UtilPipelines::new(device, &layouts.util_pipeline);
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
            plan: None,
            crop: None,
            passes: None,
            clear_passes: false,
            passes_off: false,
            passes_held: false,
            panel_inputs: Vec::new(),
            inputs_shown: None,
            probing: false,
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
        (self.panel_inputs, self.inputs_shown) = (Vec::new(), None);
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
        (self.panel_inputs, self.inputs_shown) = (Vec::new(), None);
        Ok(())
    }

    /// How many parts the current mesh is drawn in.
    pub fn mesh_parts(&self) -> usize {
        self.mesh.as_ref().map_or(0, |m| m.parts.len())
    }

    /// Renders the next frames as `crop` of a larger image (None: whole images).
    pub fn set_crop(&mut self, crop: Option<Crop>) {
        self.crop = crop;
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

    pub(super) fn ensure_target(&mut self, (width, height): (u32, u32)) -> Result<(), GpuError> {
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

    pub(super) fn raster_pipelines(&mut self, mode: KeyMode, native: bool, probe: bool) -> Result<usize, GpuError> {
        if let Some(i) = self
            .raster
            .iter()
            .position(|(m, n, p, _)| *m == mode && *n == native && *p == probe)
        {
            return Ok(i);
        }
        if mode.needs_int64() && !self.atomics64 {
            return Err(GpuError::Internal(format!("{mode:?} asked for on the 32-bit path")));
        }
        let device = &self.gpu.device;
        let layout = &self.layouts.raster_pipeline;
        let p = self.gpu.scoped("building a raster pipeline", || {
            RasterPipelines::new(device, layout, mode, native, probe)
        })?;
        self.raster.push((mode, native, probe, p));
        Ok(self.raster.len() - 1)
    }

    /// Renders one frame into the output (submitted, not waited for).
    pub fn render(&mut self, frame: &Frame, opts: &DrawOptions) -> Result<(), GpuError> {
        self.render_panels(frame, std::slice::from_ref(opts))
    }

    /// One panel: the whole frame into the target.
    pub fn draw(&mut self, frame: &Frame, opts: &DrawOptions) -> Result<(), GpuError> {
        self.draw_panel(frame, opts, Span::Whole)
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
