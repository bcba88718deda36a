//! The hierarchical-z pass (hiz.wgsl): between binning and the tile pass, it drops the
//! tile items that lie behind a triangle known to cover their whole tile.

use super::options::Indirect;
use super::util::{args, UtilPipelines};

pub(super) struct HizPipeline(pub wgpu::ComputePipeline);

pub(super) fn record(
    pass: &mut wgpu::ComputePass,
    p: &HizPipeline,
    util: &UtilPipelines,
    groups: [&wgpu::BindGroup; 2],
    dispatch: &wgpu::Buffer,
) {
    pass.set_pipeline(&p.0);
    pass.set_bind_group(0, groups[0], &[]);
    pass.dispatch_workgroups_indirect(dispatch, Indirect::Hiz.offset());
    args(pass, &util.tile_args, groups[1]);
}
