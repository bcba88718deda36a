//! The resolve pass (resolve.wgsl), in two steps: classify the 8×8 tiles (background for
//! the empty ones, a list of the covered ones), then barycentrics and the user's
//! fragment() over the listed tiles only.

use super::shading::ShadingPipelines;
use super::util::{args, UtilPipelines};

/// `resolve`: the shading or the debug views' pipeline (`ShadingPipelines::resolve_for`).
pub(super) fn record(
    pass: &mut wgpu::ComputePass,
    p: &ShadingPipelines,
    resolve: &wgpu::ComputePipeline,
    util: &UtilPipelines,
    groups: [&wgpu::BindGroup; 3],
    dispatch: &wgpu::Buffer,
    size: (u32, u32),
) {
    let [globals, shading, util_group] = groups;
    pass.set_bind_group(0, globals, &[]);
    pass.set_bind_group(1, shading, &[]);
    pass.set_pipeline(&p.classify);
    // one thread per 8×8 tile, in workgroups of 8×8 threads
    pass.dispatch_workgroups(size.0.div_ceil(64), size.1.div_ceil(64), 1);
    args(pass, &util.resolve_args, util_group);
    pass.set_bind_group(0, globals, &[]);
    pass.set_pipeline(resolve);
    pass.dispatch_workgroups_indirect(dispatch, 0);
}
