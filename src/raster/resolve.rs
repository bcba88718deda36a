//! The resolve pass (resolve.wgsl), in two steps: classify the blocks (background for
//! the empty ones, a list of the covered ones), then barycentrics and the user's
//! fragment() over the listed blocks only, once for each part of the mesh (each shades
//! its own triangles' pixels).

use super::bindings::PartBound;
use super::options::BLOCK;
use super::resources::Target;
use super::shading::ShadingPipelines;
use super::util::{args, UtilPipelines};

/// Step one: one thread a block, in workgroups of BLOCK×BLOCK threads.
pub(super) fn record_classify(
    pass: &mut wgpu::ComputePass,
    p: &ShadingPipelines,
    globals: &wgpu::BindGroup,
    first: &PartBound,
    size: (u32, u32),
) {
    pass.set_bind_group(0, globals, &[]);
    pass.set_bind_group(1, &first.shading, &[]);
    pass.set_pipeline(&p.classify);
    let groups = |side: u32| side.div_ceil(BLOCK).div_ceil(BLOCK);
    pass.dispatch_workgroups(groups(size.0), groups(size.1), 1);
}

/// Step two for every listed block: one workgroup each, its count from the classify
/// (an indirect dispatch), for each part's shading group of `shadings`.
pub(super) fn record_listed(
    pass: &mut wgpu::ComputePass,
    resolve: &wgpu::ComputePipeline,
    util: &UtilPipelines,
    globals: &wgpu::BindGroup,
    shadings: &[&wgpu::BindGroup],
    first: &PartBound,
    target: &Target,
) {
    args(pass, &util.resolve_args, &first.util);
    for shading in shadings {
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, *shading, &[]);
        pass.set_pipeline(resolve);
        pass.dispatch_workgroups_indirect(&target.resolve_dispatch, 0);
    }
}

/// Step two for `count` listed blocks from the one `RtParams.resolve_base` names: one
/// workgroup each, in rows of 32768 (past the list's end, a workgroup does nothing).
pub(super) fn record_chunk(
    pass: &mut wgpu::ComputePass,
    resolve: &wgpu::ComputePipeline,
    globals: &wgpu::BindGroup,
    shadings: &[&wgpu::BindGroup],
    count: u32,
) {
    let x = count.clamp(1, 32768);
    for shading in shadings {
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, *shading, &[]);
        pass.set_pipeline(resolve);
        pass.dispatch_workgroups(x, count.div_ceil(x), 1);
    }
}
