//! The hardware reference path (hardware.wgsl): the GPU's own rasterizer and depth test
//! run the same composed fragment() as the resolve pass, for comparison.

use super::commands::black_attachment;
use super::options::{Cull, DrawOptions, View, Visibility};
use super::profiler::StageTimer;
use super::resources::Target;
use crate::gpu::{Gpu, GpuError};
use crate::shader::ShadingModule;

/// The render pipelines of a shader on the hardware path: the background, and the mesh
/// per culling mode (none, back, front) for the views that call fragment(); the debug
/// views' mesh pipelines are built when first used.
#[derive(Clone)]
pub struct HardwarePipelines {
    module: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    mesh: [wgpu::RenderPipeline; 3],
    debug: Option<[wgpu::RenderPipeline; 3]>,
    background: wgpu::RenderPipeline,
}

/// One render pipeline of the hardware path: `fs` in `module`, culling `cull`; the
/// background sits at the far plane, always drawn and never written.
fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    (vs, fs): (&str, &str),
    cull: Option<wgpu::Face>,
    background: bool,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(fs),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(vs),
            compilation_options: Default::default(),
            buffers: &[],
        },
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(fs),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: wgpu::TextureFormat::Rgba8Unorm,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        // counter-clockwise as seen is the front, as in the compute path
        primitive: wgpu::PrimitiveState {
            front_face: wgpu::FrontFace::Ccw,
            cull_mode: cull,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: wgpu::TextureFormat::Depth32Float,
            depth_write_enabled: Some(!background),
            depth_compare: Some(if background {
                wgpu::CompareFunction::Always
            } else {
                wgpu::CompareFunction::Less
            }),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        multiview_mask: None,
        cache: None,
    })
}

/// The mesh pipelines of fragment entry point `fs`, per culling mode.
fn mesh_pipelines(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    fs: &str,
) -> [wgpu::RenderPipeline; 3] {
    [None, Some(wgpu::Face::Back), Some(wgpu::Face::Front)]
        .map(|cull| pipeline(device, layout, module, ("rt_hw_vs", fs), cull, false))
}

impl HardwarePipelines {
    pub(super) fn build(
        gpu: &Gpu,
        layout: &wgpu::PipelineLayout,
        shader: &ShadingModule,
    ) -> Result<HardwarePipelines, GpuError> {
        let device = &gpu.device;
        gpu.scoped("building the hardware pipelines", || {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("hardware"),
                source: wgpu::ShaderSource::Wgsl(shader.composition.source.as_str().into()),
            });
            let background = ("rt_hw_background_vs", "rt_hw_background_fs");
            HardwarePipelines {
                mesh: mesh_pipelines(device, layout, &module, "rt_hw_fs"),
                debug: None,
                background: pipeline(device, layout, &module, background, None, true),
                layout: layout.clone(),
                module,
            }
        })
    }

    /// Builds the debug views' pipelines if `shades` is false and they are missing.
    pub(super) fn prepare(&mut self, gpu: &Gpu, shades: bool) -> Result<(), GpuError> {
        if !shades && self.debug.is_none() {
            self.debug = Some(gpu.scoped("building the hardware path's debug views", || {
                mesh_pipelines(&gpu.device, &self.layout, &self.module, "rt_hw_fs_debug")
            })?);
        }
        Ok(())
    }
}

/// What the hardware path cannot draw: it has only the z-buffer, at full precision.
pub fn check_options(opts: &DrawOptions) -> Result<(), GpuError> {
    if opts.view == View::Overdraw || opts.visibility == Visibility::Painter || opts.depth_bits > 0 {
        return Err(GpuError::Unsupported(
            "the hardware path (--raster hardware) has only the z-buffer, at full depth precision, \
             and no overdraw view: drop --visibility painter, --depth-bits and --view overdraw, \
             or use --raster compute"
                .into(),
        ));
    }
    Ok(())
}

/// What the hardware path's render pass draws.
pub(super) struct Draw {
    pub cull: Cull,
    /// the view calls fragment() (else the debug views' pipelines)
    pub shades: bool,
    pub triangles: u32,
}

/// A render pass: the background at the far plane, then the mesh with a depth test.
pub(super) fn record(
    enc: &mut wgpu::CommandEncoder,
    timer: &mut StageTimer,
    pipelines: &HardwarePipelines,
    target: &Target,
    groups: [&wgpu::BindGroup; 2],
    draw: &Draw,
) {
    let mesh = match (&pipelines.debug, draw.shades) {
        (Some(debug), false) => debug,
        _ => &pipelines.mesh,
    };
    let timestamp_writes = timer.render_writes(enc, "raster+shade");
    let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("hardware"),
        timestamp_writes,
        color_attachments: &[black_attachment(&target.output_view)],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &target.depth_view,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        ..Default::default()
    });
    pass.set_bind_group(0, groups[0], &[]);
    pass.set_bind_group(1, groups[1], &[]);
    pass.set_pipeline(&pipelines.background);
    pass.draw(0..3, 0..1);
    pass.set_pipeline(&mesh[draw.cull as usize]);
    pass.draw(0..draw.triangles * 3, 0..1);
}
