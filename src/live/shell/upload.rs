//! The last frame's pixels onto the presenting device.

use crate::Gpu;

/// A frame onto the presenting device, into `frame` (made anew when the size changed).
pub(super) fn upload(gpu: &Gpu, frame: &mut Option<wgpu::Texture>, img: &image::RgbaImage) {
    let (w, h) = img.dimensions();
    let device = &gpu.device;
    if frame.as_ref().is_none_or(|t| (t.width(), t.height()) != (w, h)) {
        *frame = Some(device.create_texture(&wgpu::TextureDescriptor {
            label: Some("window.frame"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        }));
    }
    let Some(t) = frame else { return };
    gpu.queue.write_texture(
        t.as_image_copy(),
        img.as_raw(),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(w * 4),
            rows_per_image: Some(h),
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
    );
}
