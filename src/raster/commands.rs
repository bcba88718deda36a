//! Small helpers the stages share to build pipelines and record commands.

use super::options::{BLOCK, DISPATCH_ROW};

/// A compute pipeline of `entry` in `module`.
pub(crate) fn compute_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    label: &str,
    entry: &str,
) -> wgpu::ComputePipeline {
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    })
}

/// A colour attachment cleared to opaque black, then stored.
pub fn black_attachment(view: &wgpu::TextureView) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    Some(wgpu::RenderPassColorAttachment {
        view,
        resolve_target: None,
        depth_slice: None,
        ops: wgpu::Operations {
            load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
            store: wgpu::StoreOp::Store,
        },
    })
}

/// Workgroups for `n` threads in groups of 64, in rows of [`DISPATCH_ROW`] threads.
pub(super) fn linear_groups(n: u32) -> (u32, u32) {
    let groups = n.div_ceil(64);
    let x = groups.min(DISPATCH_ROW / 64);
    (x, if x == 0 { 0 } else { groups.div_ceil(x) })
}

/// Workgroups of BLOCK×BLOCK threads over `size` pixels, one thread a pixel.
pub(super) fn pixel_groups(size: (u32, u32)) -> (u32, u32) {
    (size.0.div_ceil(BLOCK), size.1.div_ceil(BLOCK))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dispatch_rows() {
        assert_eq!(linear_groups(0), (0, 0));
        assert_eq!(linear_groups(1), (1, 1));
        assert_eq!(linear_groups(65536), (1024, 1));
        assert_eq!(linear_groups(65537), (1024, 2));
    }
}
