//! The tile pass (tiles.wgsl): each binned (triangle, tile) item by a workgroup of 16
//! threads, one tile row each.

use super::options::Indirect;

pub(super) struct TilePipeline(pub wgpu::ComputePipeline);

pub(super) fn record(
    pass: &mut wgpu::ComputePass,
    p: &TilePipeline,
    raster: &wgpu::BindGroup,
    dispatch: &wgpu::Buffer,
) {
    pass.set_pipeline(&p.0);
    pass.set_bind_group(0, raster, &[]);
    pass.dispatch_workgroups_indirect(dispatch, Indirect::Tiles.offset());
}
