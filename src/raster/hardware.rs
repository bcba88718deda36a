//! The hardware reference path (hardware.wgsl): the GPU's own rasterizer and depth test
//! run the same composed fragment() as the resolve pass, for comparison.

use super::options::{Cull, DrawOptions, View, Visibility};
use super::profiler::Passes;
use super::resources::Target;
use crate::gpu::{Gpu, GpuError};
use crate::shader::ShadingModule;

/// The render pipelines of a shader on the hardware path.
pub struct HardwarePipelines {
    /// per culling mode: none, back, front
    mesh: [wgpu::RenderPipeline; 3],
    background: wgpu::RenderPipeline,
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
            let pipeline = |label: &str, vs: &str, fs: &str, cull: Option<wgpu::Face>, background: bool| {
                device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(label),
                    layout: Some(layout),
                    vertex: wgpu::VertexState {
                        module: &module,
                        entry_point: Some(vs),
                        compilation_options: Default::default(),
                        buffers: &[],
                    },
                    fragment: Some(wgpu::FragmentState {
                        module: &module,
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
                    // the background sits at the far plane, always drawn, never written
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
            };
            HardwarePipelines {
                mesh: [
                    pipeline("hardware.mesh", "rt_hw_vs", "rt_hw_fs", None, false),
                    pipeline(
                        "hardware.mesh.cull_back",
                        "rt_hw_vs",
                        "rt_hw_fs",
                        Some(wgpu::Face::Back),
                        false,
                    ),
                    pipeline(
                        "hardware.mesh.cull_front",
                        "rt_hw_vs",
                        "rt_hw_fs",
                        Some(wgpu::Face::Front),
                        false,
                    ),
                ],
                background: pipeline(
                    "hardware.background",
                    "rt_hw_background_vs",
                    "rt_hw_background_fs",
                    None,
                    true,
                ),
            }
        })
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

/// A render pass: the background at the far plane, then the mesh with a depth test.
pub(super) fn record(
    enc: &mut wgpu::CommandEncoder,
    passes: &mut Passes,
    pipelines: &HardwarePipelines,
    target: &Target,
    groups: [&wgpu::BindGroup; 2],
    cull: Cull,
    triangles: u32,
) {
    let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("hardware"),
        timestamp_writes: passes.render_writes("raster+shade"),
        color_attachments: &[super::black_attachment(&target.output_view)],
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
    pass.set_pipeline(&pipelines.mesh[cull as usize]);
    pass.draw(0..triangles * 3, 0..1);
}
