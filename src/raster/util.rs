//! The small passes around the raster, from one module (util_module): the visibility
//! clear (clear.wgsl), the indirect arguments of the stages whose size the GPU decides
//! (dispatch.wgsl) and the bench's memory floor (floor.wgsl).

use super::commands::{compute_pipeline, linear_groups};

pub(super) struct UtilPipelines {
    pub clear: wgpu::ComputePipeline,
    pub tile_args: wgpu::ComputePipeline,
    pub hiz_args: wgpu::ComputePipeline,
    pub deferred_args: wgpu::ComputePipeline,
    pub resolve_args: wgpu::ComputePipeline,
    pub floor: wgpu::ComputePipeline,
}

impl UtilPipelines {
    pub fn new(device: &wgpu::Device, layout: &wgpu::PipelineLayout) -> UtilPipelines {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("raster.util"),
            source: wgpu::ShaderSource::Wgsl(super::wgsl::util_module().into()),
        });
        let p = |label: &str, entry: &str| compute_pipeline(device, layout, &module, label, entry);
        UtilPipelines {
            clear: p("raster.clear", "clear_visibility"),
            tile_args: p("raster.tile_args", "tile_args"),
            hiz_args: p("raster.hiz_args", "hiz_args"),
            deferred_args: p("raster.deferred_args", "deferred_args"),
            resolve_args: p("raster.resolve_args", "resolve_args"),
            floor: p("raster.memory_floor", "memory_floor"),
        }
    }
}

/// One thread that writes the arguments of an indirect dispatch. It runs in the pass
/// of the stage that counted, after it: a compute pass orders its dispatches.
pub(super) fn args(pass: &mut wgpu::ComputePass, pipeline: &wgpu::ComputePipeline, util: &wgpu::BindGroup) {
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, util, &[]);
    pass.dispatch_workgroups(1, 1, 1);
}

/// u64::MAX in every key (modes that start at zero clear the buffer instead).
pub(super) fn record_clear(pass: &mut wgpu::ComputePass, p: &UtilPipelines, util: &wgpu::BindGroup, size: (u32, u32)) {
    let threads = (size.0 as u64 * size.1 as u64).div_ceil(super::options::CLEAR_RUN as u64) as u32;
    let (x, y) = linear_groups(threads);
    pass.set_pipeline(&p.clear);
    pass.set_bind_group(0, util, &[]);
    pass.dispatch_workgroups(x, y, 1);
}
