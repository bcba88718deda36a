//! The resolve pass (resolve.wgsl), in two steps: classify the 8×8 tiles (background for
//! the empty ones, a list of the covered ones), then barycentrics and the user's
//! fragment() over the listed tiles only.

use super::shading::ShadingPipelines;
use super::util::{args, UtilPipelines};

/// `resolve`: the shading or the debug views' pipeline (`ShadingPipelines::resolve_for`).
/// `resolve` None: classify only, the shading left to [`record_chunk`] calls.
/// The classify pass, then (when `resolve` is given) one resolve dispatch for each part
/// of the mesh (`shadings`, its shading groups): each shades its own triangles' pixels.
#[allow(clippy::too_many_arguments)]
pub(super) fn record(
    pass: &mut wgpu::ComputePass,
    p: &ShadingPipelines,
    resolve: Option<&wgpu::ComputePipeline>,
    util: &UtilPipelines,
    globals: &wgpu::BindGroup,
    shadings: &[&wgpu::BindGroup],
    util_group: &wgpu::BindGroup,
    dispatch: &wgpu::Buffer,
    size: (u32, u32),
) {
    pass.set_bind_group(0, globals, &[]);
    pass.set_bind_group(1, shadings[0], &[]);
    pass.set_pipeline(&p.classify);
    // one thread per 8×8 tile, in workgroups of 8×8 threads
    pass.dispatch_workgroups(size.0.div_ceil(64), size.1.div_ceil(64), 1);
    let Some(resolve) = resolve else { return };
    args(pass, &util.resolve_args, util_group);
    for shading in shadings {
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, *shading, &[]);
        pass.set_pipeline(resolve);
        pass.dispatch_workgroups_indirect(dispatch, 0);
    }
}

/// `count` listed tiles from the one `RtParams.resolve_base` names: one workgroup each,
/// in rows of 32768 (past the list's end, a workgroup does nothing).
pub(super) fn record_chunk(
    pass: &mut wgpu::ComputePass,
    resolve: &wgpu::ComputePipeline,
    groups: [&wgpu::BindGroup; 2],
    count: u32,
) {
    pass.set_bind_group(0, groups[0], &[]);
    pass.set_bind_group(1, groups[1], &[]);
    pass.set_pipeline(resolve);
    let x = count.clamp(1, 32768);
    pass.dispatch_workgroups(x, count.div_ceil(x), 1);
}
