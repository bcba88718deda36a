//! The setup pass (setup.wgsl): clip, cull and snap each triangle; walk the small ones in
//! their setup thread, and bin the large ones to tiles for the tile pass. Split in two
//! dispatches (see `Switch::SplitSetup`): small unclipped triangles, then the listed
//! rest. The raster module also holds the hi-z and tile entry points, whose stages
//! (hiz.rs, tiles.rs) record them.

use super::commands::compute_pipeline;
use super::options::Indirect;
use super::util::{args, UtilPipelines};
use super::visibility::KeyMode;
use super::{hiz, tiles, wgsl};

/// The pipelines of one raster module (a visibility mode and wide arithmetic).
pub(super) struct RasterPipelines {
    pub setup: wgpu::ComputePipeline,
    pub setup_deferred: wgpu::ComputePipeline,
    pub setup_all: wgpu::ComputePipeline,
    pub hiz: hiz::HizPipeline,
    pub tiles: tiles::TilePipeline,
}

impl RasterPipelines {
    pub fn new(
        device: &wgpu::Device,
        layout: &wgpu::PipelineLayout,
        mode: KeyMode,
        native64: bool,
        probe: bool,
    ) -> Self {
        let label = format!(
            "raster.{}{}{}",
            mode.name(),
            if native64 { "" } else { ".emulated64" },
            if probe { ".probed" } else { "" }
        );
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(&label),
            source: wgpu::ShaderSource::Wgsl(wgsl::raster_module(mode, native64, probe).into()),
        });
        let p = |entry: &str| compute_pipeline(device, layout, &module, &format!("{label}.{entry}"), entry);
        RasterPipelines {
            setup: p("setup"),
            setup_deferred: p("setup_deferred"),
            setup_all: p("setup_all"),
            hiz: hiz::HizPipeline(p("hiz_cull")),
            tiles: tiles::TilePipeline(p("raster_tiles")),
        }
    }
}

/// How the setup pass runs for a frame.
pub(super) struct SetupWork {
    /// workgroups of 64 threads, one thread per triangle
    pub groups: (u32, u32),
    pub split: bool,
    /// hierarchical z follows (else the tile pass does)
    pub hiz: bool,
}

pub(super) fn record(
    pass: &mut wgpu::ComputePass,
    p: &RasterPipelines,
    util: &UtilPipelines,
    groups: [&wgpu::BindGroup; 2],
    dispatch: &wgpu::Buffer,
    work: &SetupWork,
) {
    let [raster, util_group] = groups;
    pass.set_bind_group(0, raster, &[]);
    if work.split {
        pass.set_pipeline(&p.setup);
        pass.dispatch_workgroups(work.groups.0, work.groups.1, 1);
        args(pass, &util.deferred_args, util_group);
        pass.set_pipeline(&p.setup_deferred);
        pass.set_bind_group(0, raster, &[]);
        pass.dispatch_workgroups_indirect(dispatch, Indirect::Deferred.offset());
    } else {
        pass.set_pipeline(&p.setup_all);
        pass.dispatch_workgroups(work.groups.0, work.groups.1, 1);
    }
    args(
        pass,
        if work.hiz { &util.hiz_args } else { &util.tile_args },
        util_group,
    );
}
