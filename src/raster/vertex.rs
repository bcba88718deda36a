//! The vertex pass (vertex.wgsl): the user's vertex() (or the default) once per vertex,
//! into the records that setup and resolve read.

use super::shading::ShadingPipelines;

/// `groups`: workgroups of 64, one thread per vertex.
pub(super) fn record(
    pass: &mut wgpu::ComputePass,
    p: &ShadingPipelines,
    groups: [&wgpu::BindGroup; 2],
    dispatch: (u32, u32),
) {
    pass.set_pipeline(&p.vertex);
    pass.set_bind_group(0, groups[0], &[]);
    pass.set_bind_group(1, groups[1], &[]);
    pass.dispatch_workgroups(dispatch.0, dispatch.1, 1);
}
