//! The pipelines built from a user's shader: composition with the stage code of a
//! path, and the builds, which run on any thread (the hot-reload worker) in their own
//! error scope, so that the frame loop only swaps finished pipelines in.

use super::hardware::HardwarePipelines;
use super::options::Raster;
use super::wgsl;
use crate::gpu::{Gpu, GpuError};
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
/// two steps (classify the tiles, shade the covered ones).
pub struct ShadingPipelines {
    pub(super) vertex: wgpu::ComputePipeline,
    pub(super) classify: wgpu::ComputePipeline,
    pub(super) resolve: wgpu::ComputePipeline,
}

/// Builds the pipelines of a shader, on any thread.
#[derive(Clone)]
pub struct PipelineBuilder {
    pub(super) gpu: Arc<Gpu>,
    pub(super) shading_layout: wgpu::PipelineLayout,
    pub(super) hardware_layout: wgpu::PipelineLayout,
}

impl PipelineBuilder {
    pub fn gpu(&self) -> &Arc<Gpu> {
        &self.gpu
    }

    /// The compute path's pipelines, from a module composed for `Raster::Compute`.
    pub fn build(&self, shader: &ShadingModule) -> Result<ShadingPipelines, GpuError> {
        let device = &self.gpu.device;
        let layout = &self.shading_layout;
        self.gpu.scoped("building the shader pipelines", || {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("shading"),
                source: wgpu::ShaderSource::Wgsl(shader.composition.source.as_str().into()),
            });
            let pipeline = |label: &str, entry: &str| {
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(label),
                    layout: Some(layout),
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                })
            };
            ShadingPipelines {
                vertex: pipeline("shading.vertex", "rt_vertex_main"),
                classify: pipeline("shading.classify", "rt_resolve_classify"),
                resolve: pipeline("shading.resolve", "rt_resolve_main"),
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
