//! The pipelines built from a user's shader: composition with the stage code of a
//! path, and the builds, which run on any thread (the hot-reload worker) in their own
//! error scope, so that the frame loop only swaps finished pipelines in.

use super::commands::compute_pipeline;
use super::hardware::HardwarePipelines;
use super::options::Raster;
use super::wgsl;
use crate::gpu::{Gpu, GpuError};
use crate::shader::passes::{entry_point, PassSet, PASS_FUNCTIONS};
use crate::shader::{Diagnostic, ShadingModule, UserShader};
use std::sync::Arc;

/// Composes and validates `user` for `raster`'s path (the stages after the user's code).
pub fn compose(
    user: &UserShader,
    caps: naga::valid::Capabilities,
    raster: Raster,
) -> Result<ShadingModule, Vec<Diagnostic>> {
    crate::shader::compose(user, caps, &wgsl::stages(raster))
}

/// The compute pipelines built from a user's shader: its vertex pass, and the resolve's
/// two steps (classify the tiles, shade the covered ones). The debug views' resolve is
/// built when first used: it runs no user code, so it builds quickly on any thread.
#[derive(Clone)]
pub struct ShadingPipelines {
    module: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    pub(super) vertex: wgpu::ComputePipeline,
    pub(super) classify: wgpu::ComputePipeline,
    pub(super) resolve: wgpu::ComputePipeline,
    debug: Option<wgpu::ComputePipeline>,
    /// the screen passes the shader defines, and each one's pipeline (pass id, pipeline)
    pub(super) pass_set: PassSet,
    pub(super) passes: Vec<(usize, wgpu::ComputePipeline)>,
}

impl ShadingPipelines {
    /// Builds the debug views' pipeline if `shades` is false and it is missing.
    pub(super) fn prepare(&mut self, gpu: &Gpu, shades: bool) -> Result<(), GpuError> {
        if !shades && self.debug.is_none() {
            let (module, layout) = (&self.module, &self.layout);
            self.debug = Some(gpu.scoped("building the debug views' pipeline", || {
                compute_pipeline(&gpu.device, layout, module, "shading.resolve_debug", "rt_resolve_debug")
            })?);
        }
        Ok(())
    }

    /// The resolve pipeline of the views that call fragment(), or of the others (after
    /// [`ShadingPipelines::prepare`]).
    pub(super) fn resolve_for(&self, shades: bool) -> Option<&wgpu::ComputePipeline> {
        if shades {
            Some(&self.resolve)
        } else {
            self.debug.as_ref()
        }
    }
}

/// Builds the pipelines of a shader, on any thread.
#[derive(Clone)]
pub struct PipelineBuilder {
    pub(super) gpu: Arc<Gpu>,
    pub(super) shading_layout: wgpu::PipelineLayout,
    pub(super) hardware_layout: wgpu::PipelineLayout,
    /// None: the adapter has too few storage buffers a stage for screen passes
    pub(super) passes_layout: Option<wgpu::PipelineLayout>,
}

impl PipelineBuilder {
    pub fn gpu(&self) -> &Arc<Gpu> {
        &self.gpu
    }

    /// The compute path's pipelines, from a module composed for `Raster::Compute`.
    pub fn build(&self, shader: &ShadingModule) -> Result<ShadingPipelines, GpuError> {
        let device = &self.gpu.device;
        let layout = &self.shading_layout;
        let passes_layout = match (&self.passes_layout, shader.passes.is_empty()) {
            (_, true) => None,
            (Some(l), false) => Some(l),
            (None, false) => return Err(super::passes::too_few_storage_buffers(&self.gpu)),
        };
        self.gpu.scoped("building the shader pipelines", || {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("shading"),
                source: wgpu::ShaderSource::Wgsl(shader.composition.source.as_str().into()),
            });
            let pipeline = |label: &str, entry: &str| compute_pipeline(device, layout, &module, label, entry);
            let passes = (0..PASS_FUNCTIONS.len())
                .filter(|&p| shader.passes.has(p))
                .filter_map(|p| {
                    let entry = entry_point(p);
                    passes_layout.map(|l| (p, compute_pipeline(device, l, &module, &entry, &entry)))
                })
                .collect();
            ShadingPipelines {
                pass_set: shader.passes,
                passes,
                vertex: pipeline("shading.vertex", "rt_vertex_main"),
                classify: pipeline("shading.classify", "rt_resolve_classify"),
                resolve: pipeline("shading.resolve", "rt_resolve_main"),
                debug: None,
                layout: layout.clone(),
                module,
            }
        })
    }

    /// The hardware path's pipelines, from a module composed for `Raster::Hardware`.
    /// Needs the PRIMITIVE_INDEX feature.
    pub fn build_hardware(&self, shader: &ShadingModule) -> Result<HardwarePipelines, GpuError> {
        self.gpu
            .require(wgpu::Features::PRIMITIVE_INDEX, "the hardware path (--raster hardware)")?;
        HardwarePipelines::build(&self.gpu, &self.hardware_layout, shader)
    }

    /// Composes `user` for the hardware path and builds its pipelines.
    pub fn compose_hardware(&self, user: &UserShader) -> Result<HardwarePipelines, HardwareBuildError> {
        self.gpu
            .require(wgpu::Features::PRIMITIVE_INDEX, "the hardware path (--raster hardware)")?;
        let caps = crate::shader::capabilities(self.gpu.device.features());
        let module = compose(user, caps, Raster::Hardware).map_err(HardwareBuildError::Shader)?;
        Ok(self.build_hardware(&module)?)
    }
}

/// Why the hardware path could not be built for a shader.
#[derive(Debug, thiserror::Error)]
pub enum HardwareBuildError {
    #[error("{}", crate::shader::Diagnostics(.0.clone()))]
    Shader(Vec<Diagnostic>),
    #[error(transparent)]
    Gpu(#[from] GpuError),
}
