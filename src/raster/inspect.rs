//! The pixel inspector: what one pixel holds, read back from the GPU alone (a few
//! bytes, not the frame), with its fragment recomputed as the resolve pass does.

use super::cpu;
use super::options::{Raster, View, Visibility};
use super::renderer::Renderer;
use super::types::{RtVertexIn, RtVertexRecord};
use crate::gpu::GpuError;

/// One pixel, as the inspector shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct PixelInfo {
    pub x: u32,
    pub y: u32,
    /// the RGBA8 that fragment() (or the view) wrote
    pub output: [u8; 4],
    pub triangle: Option<TriangleInfo>,
}

/// The visible triangle at a pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct TriangleInfo {
    pub id: u32,
    pub vertices: [u32; 3],
    /// the part of the mesh that holds it, and its vertices' numbers in that part
    pub part: usize,
    pub part_vertices: [u32; 3],
    pub barycentric: glam::Vec3,
    pub barycentric_screen: glam::Vec3,
    /// NDC depth as stored in the visibility key
    pub depth: f32,
    pub linear_depth: f32,
    pub normal: glam::Vec3,
    pub uv: glam::Vec2,
    pub color: glam::Vec4,
}

impl Renderer {
    /// What one pixel holds, read back from the GPU alone (a few bytes, not the frame):
    /// its visibility key, its output colour, and its triangle's three vertex records.
    pub fn inspect(&self, x: u32, y: u32) -> Result<PixelInfo, GpuError> {
        let target = self.target.as_ref().ok_or(GpuError::NotReady("no frame rendered"))?;
        let mesh = self.mesh.as_ref().ok_or(GpuError::NotReady("no mesh"))?;
        if x >= target.width || y >= target.height {
            return Err(GpuError::Readback(format!("pixel ({x}, {y}) is outside the image")));
        }
        let pixel = (y as u64 * target.width as u64 + x as u64) * 8;
        let key = self.gpu.read_copy("inspect.key", 8, |enc, staging| {
            enc.copy_buffer_to_buffer(&target.visibility, pixel, staging, 0, 8);
        })?;
        let color = self.gpu.read_copy("inspect.color", 256, |enc, staging| {
            enc.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture: &target.output,
                    mip_level: 0,
                    origin: wgpu::Origin3d { x, y, z: 0 },
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: staging,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(256),
                        rows_per_image: Some(1),
                    },
                },
                wgpu::Extent3d {
                    width: 1,
                    height: 1,
                    depth_or_array_layers: 1,
                },
            );
        })?;
        let id = u32::from_le_bytes([key[0], key[1], key[2], key[3]]);
        let depth_bits = u32::from_le_bytes([key[4], key[5], key[6], key[7]]);
        let output = [color[0], color[1], color[2], color[3]];
        // what an empty pixel holds: u32::MAX ids on the z-buffer, a zero order word with
        // the painter; in the overdraw view the id word is a count, not a triangle
        let empty = match self.plan.as_ref().map(|p| p.opts) {
            Some(o) if o.view == View::Overdraw => true,
            // the hardware path writes no visibility buffer: its keys are stale
            Some(o) if o.raster == Raster::Hardware => true,
            Some(o) if o.visibility == Visibility::Painter => depth_bits == 0,
            _ => id == u32::MAX,
        };
        let Some((part_index, part, local)) = mesh.part_of(id).filter(|_| !empty) else {
            return Ok(PixelInfo {
                x,
                y,
                output,
                triangle: None,
            });
        };
        let idx = self.gpu.read_copy("inspect.indices", 12, |enc, staging| {
            enc.copy_buffer_to_buffer(&part.indices, local as u64 * 12, staging, 0, 12);
        })?;
        let vertices: [u32; 3] = bytemuck::pod_read_unaligned(&idx);
        let rec_size = std::mem::size_of::<RtVertexRecord>() as u64;
        let mut records = [RtVertexRecord::default(); 3];
        for (k, v) in vertices.iter().enumerate() {
            let bytes = self.gpu.read_copy("inspect.vertex", rec_size, |enc, staging| {
                enc.copy_buffer_to_buffer(&part.vertex_out, *v as u64 * rec_size, staging, 0, rec_size);
            })?;
            records[k] = bytemuck::pod_read_unaligned(&bytes);
        }
        // the mesh's vertex numbers (a part numbers its own; the mesh's is in uv.z)
        let in_size = std::mem::size_of::<RtVertexIn>() as u64;
        let mut global = vertices;
        for (k, v) in vertices.iter().enumerate() {
            let bytes = self.gpu.read_copy("inspect.vertex_in", in_size, |enc, staging| {
                enc.copy_buffer_to_buffer(&part.vertex_in, *v as u64 * in_size, staging, 0, in_size);
            })?;
            let vin: RtVertexIn = bytemuck::pod_read_unaligned(&bytes);
            global[k] = vin.uv[2].to_bits();
        }
        let (w, h) = (target.width as f32, target.height as f32);
        let ndc = glam::Vec2::new((x as f32 + 0.5) / w * 2.0 - 1.0, 1.0 - (y as f32 + 0.5) / h * 2.0);
        let clip = records.map(|r| glam::Vec4::from_array(r.clip));
        let b = cpu::perspective_barycentrics(clip, ndc);
        let ws = glam::Vec3::new(clip[0].w, clip[1].w, clip[2].w);
        let wsum = b.dot(ws);
        let lerp4 = |f: fn(&RtVertexRecord) -> [f32; 4]| {
            records
                .iter()
                .zip([b.x, b.y, b.z])
                .fold(glam::Vec4::ZERO, |acc, (r, bi)| acc + glam::Vec4::from_array(f(r)) * bi)
        };
        let world_u = lerp4(|r| r.world_u);
        let normal_v = lerp4(|r| r.normal_v);
        let n = normal_v.truncate();
        Ok(PixelInfo {
            x,
            y,
            output,
            triangle: Some(TriangleInfo {
                id,
                vertices: global,
                part: part_index,
                part_vertices: vertices,
                barycentric: b,
                barycentric_screen: b * ws / wsum,
                depth: f32::from_bits(depth_bits),
                linear_depth: wsum,
                normal: n.normalize_or_zero(),
                uv: glam::Vec2::new(world_u.w, normal_v.w),
                color: lerp4(|r| r.color),
            }),
        })
    }
}
