//! The GPU memory of the rasterizer: per-frame buffers, the mesh, the render target and
//! the user's textures. Each is allocated inside an error scope, and sizes past the
//! device's limits are refused before anything is allocated.

use super::options::{blocks, Counter, Indirect, ITEM_CAPACITY, MAX_SIZE, RECORD_CAPACITY, RECORD_WORDS, TILE};
use super::types::{Globals, RtParams, RtVertexIn, RtVertexRecord};
use crate::gpu::{Gpu, GpuError};
use crate::scene::texture::TextureData;
use crate::scene::Mesh;

pub(super) const STORAGE: wgpu::BufferUsages = wgpu::BufferUsages::STORAGE
    .union(wgpu::BufferUsages::COPY_DST)
    .union(wgpu::BufferUsages::COPY_SRC);

pub(super) fn buffer(device: &wgpu::Device, label: &str, size: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage,
        mapped_at_creation: false,
    })
}

/// Buffers every frame uses, whatever the mesh and size.
pub(super) struct FrameBuffers {
    /// the user's `globals`
    pub globals: wgpu::Buffer,
    /// the user's `params` (from `// @param`), resized to the shader's layout
    pub user_params: wgpu::Buffer,
    /// large-triangle records, and their (record, tile) work items
    pub records: wgpu::Buffer,
    pub items: wgpu::Buffer,
    /// the tile items that hierarchical z keeps
    pub live_items: wgpu::Buffer,
    /// one word per [`Counter`]
    pub counts: wgpu::Buffer,
    /// the arguments of the indirect dispatches ([`Indirect`])
    pub dispatch_args: wgpu::Buffer,
    /// the inspector's pixel history (probe_on.wgsl): the pixel, a count, the fragments
    pub probe: wgpu::Buffer,
}

impl FrameBuffers {
    pub fn new(device: &wgpu::Device) -> FrameBuffers {
        let uniform = wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST;
        FrameBuffers {
            globals: buffer(
                device,
                "shading.globals",
                std::mem::size_of::<Globals>() as u64,
                uniform,
            ),
            user_params: buffer(device, "shading.params", 16, uniform),
            records: buffer(
                device,
                "raster.records",
                RECORD_CAPACITY as u64 * RECORD_WORDS as u64 * 4,
                STORAGE,
            ),
            items: buffer(device, "raster.items", ITEM_CAPACITY as u64 * 8, STORAGE),
            live_items: buffer(device, "raster.live_items", ITEM_CAPACITY as u64 * 8, STORAGE),
            counts: buffer(device, "raster.counts", Counter::WORDS as u64 * 4, STORAGE),
            dispatch_args: buffer(
                device,
                "raster.dispatch_args",
                Indirect::ALL.len() as u64 * 12,
                wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::INDIRECT,
            ),
            probe: buffer(device, "raster.probe", probe_bytes(), STORAGE),
        }
    }
}

/// The size of the pixel history's buffer: 4 header words and 4 words a fragment.
pub(super) fn probe_bytes() -> u64 {
    (4 + 4 * super::options::PROBE_CAPACITY as u64) * 4
}

/// The GPU memory a mesh of `vertices` and `triangles` takes: its vertices as uploaded
/// and as the vertex pass writes them (64 bytes each), its indices and the setup's
/// deferred list (16 bytes a triangle). Parts copy the vertices they share: a little more.
pub fn mesh_memory(vertices: usize, triangles: usize) -> u64 {
    let record = (std::mem::size_of::<RtVertexIn>() + std::mem::size_of::<RtVertexRecord>()) as u64;
    vertices as u64 * record + triangles as u64 * 16
}

/// The GPU memory a mesh may take, when it can be known: `RASTERTOY_GPU_MEMORY_MB`, or on
/// a CPU adapter (lavapipe, whose memory is the process's) half of what this process may
/// still allocate (the machine's memory, `ulimit -v` and the cgroup's limit:
/// [`crate::memory::available`]).
pub fn gpu_memory_budget(gpu: &Gpu) -> Option<(u64, String)> {
    if let Some(mb) = std::env::var("RASTERTOY_GPU_MEMORY_MB")
        .ok()
        .and_then(|v| v.trim().parse::<u64>().ok())
    {
        return Some((mb << 20, "RASTERTOY_GPU_MEMORY_MB".into()));
    }
    if gpu.info.device_type != wgpu::DeviceType::Cpu {
        return None;
    }
    let (allowed, words) = crate::memory::allowance(0.5)?;
    Some((allowed, format!("{words}, as a CPU adapter's memory is the process's")))
}

/// Whether a mesh of `vertices` and `triangles` fits this device: 32-bit triangle ids,
/// and the memory budget where there is one ([`gpu_memory_budget`]). A mesh past one
/// storage binding is drawn in parts. Checked before a reload replaces anything.
pub fn mesh_fits(gpu: &Gpu, vertices: usize, triangles: usize) -> Result<(), GpuError> {
    let mesh = if vertices == 0 {
        format!("a mesh of {triangles} triangles")
    } else {
        format!("a mesh of {vertices} vertices and {triangles} triangles")
    };
    if triangles as u64 >= (u32::MAX / 3) as u64 {
        return Err(GpuError::Limit {
            what: mesh,
            needed: "triangle ids past 32 bits".into(),
            limit: format!("{} triangles", u32::MAX / 3),
        });
    }
    let needed = mesh_memory(vertices, triangles);
    // the upload passes through this process's memory on every adapter
    let upload = vertices as u64 * std::mem::size_of::<RtVertexIn>() as u64 + triangles as u64 * 12;
    if let Some((_, words)) = crate::memory::allowance(0.5).filter(|(a, _)| upload > *a) {
        return Err(GpuError::Limit {
            what: mesh,
            needed: format!("{} MiB of this process's memory to upload", upload.div_ceil(1 << 20)),
            limit: words,
        });
    }
    if let Some((budget, why)) = gpu_memory_budget(gpu) {
        if needed > budget {
            return Err(GpuError::Limit {
                what: mesh,
                needed: format!("{} MiB of GPU memory", needed.div_ceil(1 << 20)),
                limit: format!("{} MiB ({why})", budget >> 20),
            });
        }
    }
    Ok(())
}

/// The largest size of `size`'s shape that one render target holds on an adapter with
/// `limits` (`size` itself when it fits).
pub fn largest_fitting(limits: &wgpu::Limits, size: (u32, u32)) -> (u32, u32) {
    let max_side = MAX_SIZE.min(limits.max_texture_dimension_2d) as f64;
    let max_pixels = (limits.max_storage_buffer_binding_size as f64 / 8.0).floor();
    let (w, h) = (size.0.max(1) as f64, size.1.max(1) as f64);
    let scale = (max_pixels / (w * h))
        .sqrt()
        .min(max_side / w)
        .min(max_side / h)
        .min(1.0);
    (((w * scale).floor() as u32).max(1), ((h * scale).floor() as u32).max(1))
}

/// Whether a `width`×`height` render target fits this device: its visibility buffer
/// (8 bytes a pixel) must fit one storage binding, its textures the largest side.
pub fn target_fits(limits: &wgpu::Limits, width: u32, height: u32) -> Result<(), GpuError> {
    check_size(width, height)?;
    let bytes = width as u64 * height as u64 * 8;
    let binding = limits.max_storage_buffer_binding_size as u64;
    let side = limits.max_texture_dimension_2d;
    if bytes > binding || width > side || height > side {
        let pixels = binding / 8;
        let square = (pixels as f64).sqrt().floor() as u64;
        return Err(GpuError::Limit {
            what: format!("a {width}×{height} image"),
            needed: format!("a visibility buffer of 8 bytes a pixel, {bytes} bytes in one storage binding"),
            limit: format!(
                "{binding} bytes ({pixels} pixels, e.g. {square}×{square}) and {side} pixels a side on this adapter"
            ),
        });
    }
    Ok(())
}

/// One part of a mesh on the GPU: vertices and triangles that fit one storage binding
/// each. A mesh larger than a binding is split into parts (shared vertices copied into
/// each part that uses them); triangle ids stay the mesh's own (`tri_base` + local).
pub(super) struct MeshPart {
    pub vertex_in: wgpu::Buffer,
    /// what the vertex pass writes: clip position and attributes per vertex
    pub vertex_out: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    /// the triangles the split setup pass leaves to its deferred dispatch
    pub deferred: wgpu::Buffer,
    pub vertex_count: u32,
    pub triangle_count: u32,
    /// the mesh's id of the part's first triangle
    pub tri_base: u32,
    /// this part's `RtParams` (its counts and id base)
    pub params: wgpu::Buffer,
}

/// A mesh on the GPU, in one part or more.
pub(super) struct MeshBuffers {
    pub parts: Vec<MeshPart>,
    pub vertex_count: u32,
    pub triangle_count: u32,
    /// the bounding sphere (centre, radius), for the depth view's range
    pub sphere: (glam::Vec3, f32),
}

/// What the vertex pass reads for the mesh's `vertices` (indices into the mesh).
pub(super) fn vertex_records(mesh: &Mesh, vertices: &[u32]) -> Vec<RtVertexIn> {
    vertices
        .iter()
        .map(|&v| {
            let i = v as usize;
            RtVertexIn {
                position: mesh.positions[i].extend(1.0).into(),
                normal: mesh.normals.get(i).copied().unwrap_or(glam::Vec3::Y).extend(0.0).into(),
                // z: the mesh's index of the vertex (a part numbers its own)
                uv: mesh.uvs.get(i).map_or([0.0, 0.0, f32::from_bits(v), 0.0], |u| {
                    [u.x, u.y, f32::from_bits(v), 0.0]
                }),
                color: mesh.colors.get(i).copied().unwrap_or(glam::Vec4::ONE).into(),
            }
        })
        .collect()
}

/// The most vertices and triangles one part holds on an adapter with `limits`.
pub(super) fn part_capacity(limits: &wgpu::Limits) -> (usize, usize) {
    let binding = limits.max_storage_buffer_binding_size as usize;
    let record = std::mem::size_of::<RtVertexRecord>().max(std::mem::size_of::<RtVertexIn>());
    (binding / record, binding / 12)
}

/// The triangles of `mesh` split into parts of at most `max_vertices` vertices and
/// `max_triangles` triangles, in order: (the part's vertices as indices into the mesh,
/// its triangles in local indices).
pub fn split_mesh(mesh: &Mesh, max_vertices: usize, max_triangles: usize) -> Vec<(Vec<u32>, Vec<[u32; 3]>)> {
    if mesh.positions.len() <= max_vertices && mesh.indices.len() <= max_triangles {
        let all = (0..mesh.positions.len() as u32).collect();
        return vec![(all, mesh.indices.clone())];
    }
    let mut parts = Vec::new();
    let mut local_of = vec![u32::MAX; mesh.positions.len()];
    let (mut verts, mut tris): (Vec<u32>, Vec<[u32; 3]>) = (Vec::new(), Vec::new());
    for t in &mesh.indices {
        let new = t
            .iter()
            .enumerate()
            .filter(|(k, &v)| local_of[v as usize] == u32::MAX && !t[..*k].contains(&v))
            .count();
        if verts.len() + new > max_vertices || tris.len() + 1 > max_triangles {
            for &v in &verts {
                local_of[v as usize] = u32::MAX;
            }
            parts.push((std::mem::take(&mut verts), std::mem::take(&mut tris)));
        }
        let local = t.map(|v| {
            if local_of[v as usize] == u32::MAX {
                local_of[v as usize] = verts.len() as u32;
                verts.push(v);
            }
            local_of[v as usize]
        });
        tris.push(local);
    }
    if !tris.is_empty() || parts.is_empty() {
        parts.push((verts, tris));
    }
    parts
}

impl MeshBuffers {
    /// Uploads `mesh`, in as many parts as the adapter's storage bindings need.
    pub fn upload(gpu: &Gpu, mesh: &Mesh) -> Result<MeshBuffers, GpuError> {
        let limits = gpu.device.limits();
        let (max_vertices, max_triangles) = part_capacity(&limits);
        MeshBuffers::upload_in_parts(gpu, mesh, max_vertices, max_triangles)
    }

    /// [`MeshBuffers::upload`] with parts of at most these sizes (tests use small ones).
    pub fn upload_in_parts(
        gpu: &Gpu,
        mesh: &Mesh,
        max_vertices: usize,
        max_triangles: usize,
    ) -> Result<MeshBuffers, GpuError> {
        mesh_fits(gpu, mesh.positions.len(), mesh.indices.len())?;
        let device = &gpu.device;
        let mut parts = Vec::new();
        let mut tri_base = 0u32;
        for (vertices, triangles) in split_mesh(mesh, max_vertices.max(3), max_triangles.max(1)) {
            let mut verts = vertex_records(mesh, &vertices);
            let mut indices: Vec<u32> = triangles.iter().flatten().copied().collect();
            // a binding cannot be empty
            if verts.is_empty() {
                verts.push(RtVertexIn::default());
            }
            if indices.is_empty() {
                indices = vec![0; 3];
            }
            let out_size = verts.len() as u64 * std::mem::size_of::<RtVertexRecord>() as u64;
            let uniform = wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST;
            // created, then written through the queue: wgpu's create_buffer_init panics
            // when the allocation fails (a process under `ulimit -v`), and this is an error
            let filled = |label: &str, bytes: &[u8]| {
                let b = buffer(device, label, bytes.len() as u64, STORAGE);
                gpu.queue.write_buffer(&b, 0, bytes);
                b
            };
            let part = gpu.scoped("uploading the mesh", || MeshPart {
                vertex_in: filled("mesh.vertices", bytemuck::cast_slice(&verts)),
                vertex_out: buffer(device, "mesh.vertex_records", out_size, STORAGE),
                indices: filled("mesh.indices", bytemuck::cast_slice(&indices)),
                deferred: buffer(device, "mesh.deferred", (indices.len() / 3 * 4) as u64, STORAGE),
                vertex_count: vertices.len() as u32,
                triangle_count: triangles.len() as u32,
                tri_base,
                params: buffer(
                    device,
                    "raster.part_params",
                    std::mem::size_of::<RtParams>() as u64,
                    uniform,
                ),
            })?;
            tri_base += triangles.len() as u32;
            parts.push(part);
        }
        if parts.len() > 1 {
            log::debug!("the mesh is drawn in {} parts", parts.len());
        }
        Ok(MeshBuffers {
            parts,
            vertex_count: mesh.positions.len() as u32,
            triangle_count: mesh.indices.len() as u32,
            sphere: mesh.bounding_sphere(),
        })
    }

    /// The part that holds triangle `id`, and the id within it.
    pub fn part_of(&self, id: u32) -> Option<(usize, &MeshPart, u32)> {
        self.parts
            .iter()
            .enumerate()
            .find(|(_, p)| id >= p.tri_base && id - p.tri_base < p.triangle_count)
            .map(|(k, p)| (k, p, id - p.tri_base))
    }
}

/// The render target of one panel: visibility buffer, output and their helpers.
pub(super) struct Target {
    pub width: u32,
    pub height: u32,
    pub visibility: wgpu::Buffer,
    /// hierarchical z: one word per 16×16 tile (see `Switch::Hiz`)
    pub hiz: wgpu::Buffer,
    /// the resolve's list of blocks with covered pixels, then (from word
    /// `touched_base`) the raster's marks, one word per 16×16 tile; its count, its dispatch
    pub resolve_blocks: wgpu::Buffer,
    pub resolve_count: wgpu::Buffer,
    pub resolve_dispatch: wgpu::Buffer,
    pub output: wgpu::Texture,
    pub output_view: wgpu::TextureView,
    /// what the compute path's resolve and image pass write: one RGBA8 word a pixel, in
    /// rows of `output_pitch` words, copied into `output` by [`Target::copy_output`]
    pub output_words: wgpu::Buffer,
    /// for the hardware reference path
    pub depth_view: wgpu::TextureView,
}

pub(super) fn texture(
    device: &wgpu::Device,
    label: &str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// Sizes a target can have.
pub(super) fn check_size(width: u32, height: u32) -> Result<(), GpuError> {
    if width == 0 || height == 0 || width > MAX_SIZE || height > MAX_SIZE {
        return Err(GpuError::Limit {
            what: format!("a {width}×{height} image"),
            needed: "sides of 1 or more".into(),
            limit: format!("{MAX_SIZE} a side"),
        });
    }
    Ok(())
}

impl Target {
    /// The word of `resolve_blocks` where the touched marks start: past one slot per
    /// resolve block, rounded up to 256 bytes (the largest storage offset alignment an
    /// adapter may ask for). `RtParams.touched_base` carries it to WGSL.
    pub fn touched_base(width: u32, height: u32) -> u32 {
        blocks(width, height).div_ceil(64) * 64
    }

    /// The 16×16 tiles a row (`rt_tile_columns` in WGSL, generated in options.rs).
    pub fn tile_columns(width: u32) -> u32 {
        width.div_ceil(TILE)
    }

    fn touched_bytes(&self) -> (u64, u64) {
        let offset = Target::touched_base(self.width, self.height) as u64 * 4;
        (offset, self.resolve_blocks.size() - offset)
    }

    /// The raster's view of the touched marks.
    pub fn touched_binding(&self) -> wgpu::BindingResource<'_> {
        let (offset, size) = self.touched_bytes();
        wgpu::BindingResource::Buffer(wgpu::BufferBinding {
            buffer: &self.resolve_blocks,
            offset,
            size: wgpu::BufferSize::new(size),
        })
    }

    /// Records the clearing of the touched marks (once a frame, before the raster).
    pub fn clear_touched(&self, enc: &mut wgpu::CommandEncoder) {
        let (offset, size) = self.touched_bytes();
        enc.clear_buffer(&self.resolve_blocks, offset, Some(size));
    }

    /// Words a row of `output_words` takes: the width rounded up to 64, so that a row is
    /// a multiple of the 256 bytes a buffer-to-texture copy needs (`RtParams.output_pitch`).
    pub fn output_pitch(width: u32) -> u32 {
        width.div_ceil(64) * 64
    }

    /// Records the copy of `output_words` into `output` (after the compute path's resolve,
    /// and again after an image pass).
    pub fn copy_output(&self, enc: &mut wgpu::CommandEncoder) {
        enc.copy_buffer_to_texture(
            wgpu::TexelCopyBufferInfo {
                buffer: &self.output_words,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(Target::output_pitch(self.width) * 4),
                    rows_per_image: None,
                },
            },
            self.output.as_image_copy(),
            self.output.size(),
        );
    }

    pub fn new(gpu: &Gpu, width: u32, height: u32) -> Result<Target, GpuError> {
        target_fits(&gpu.device.limits(), width, height)?;
        let device = &gpu.device;
        gpu.scoped("allocating the render target", || {
            let output = texture(
                device,
                "raster.output",
                (width, height),
                wgpu::TextureFormat::Rgba8Unorm,
                wgpu::TextureUsages::STORAGE_BINDING
                    | wgpu::TextureUsages::COPY_SRC
                    | wgpu::TextureUsages::COPY_DST
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::RENDER_ATTACHMENT,
            );
            let depth = texture(
                device,
                "hardware.depth",
                (width, height),
                wgpu::TextureFormat::Depth32Float,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            );
            let tiles16 = Target::tile_columns(width) as u64 * height.div_ceil(TILE) as u64;
            let rw = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
            Target {
                width,
                height,
                visibility: buffer(device, "raster.visibility", width as u64 * height as u64 * 8, STORAGE),
                hiz: buffer(device, "raster.hiz", tiles16 * 4, rw),
                resolve_blocks: buffer(
                    device,
                    "resolve.blocks",
                    (Target::touched_base(width, height) as u64 + tiles16) * 4,
                    rw,
                ),
                resolve_count: buffer(device, "resolve.count", 16, rw | wgpu::BufferUsages::COPY_SRC),
                resolve_dispatch: buffer(device, "resolve.dispatch", 12, rw | wgpu::BufferUsages::INDIRECT),
                output_view: output.create_view(&Default::default()),
                output,
                output_words: buffer(
                    device,
                    "raster.output_words",
                    Target::output_pitch(width) as u64 * height as u64 * 4,
                    wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                ),
                depth_view: depth.create_view(&Default::default()),
            }
        })
    }
}

/// Several panels side by side: the full-size picture they are copied into.
pub(super) fn composite(gpu: &Gpu, size: (u32, u32)) -> Result<wgpu::Texture, GpuError> {
    gpu.scoped("allocating the side-by-side picture", || {
        texture(
            &gpu.device,
            "raster.panels",
            size,
            wgpu::TextureFormat::Rgba8Unorm,
            wgpu::TextureUsages::COPY_DST
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::RENDER_ATTACHMENT,
        )
    })
}

/// A texture of the user's, with its mip chain.
#[derive(Clone)]
pub(super) struct GpuTexture {
    pub size: (u32, u32),
    pub view: wgpu::TextureView,
}

impl GpuTexture {
    pub fn upload(gpu: &Gpu, data: &TextureData) -> Result<GpuTexture, GpuError> {
        let max = gpu.device.limits().max_texture_dimension_2d;
        if data.width == 0 || data.height == 0 || data.width > max || data.height > max {
            return Err(GpuError::Limit {
                what: format!("texture {} ({}×{})", data.name, data.width, data.height),
                needed: "sides of 1 or more".into(),
                limit: format!("{max} a side on this adapter"),
            });
        }
        // the texture and its mip chain (a third more), within the GPU's memory where known
        let bytes = data.width as u64 * data.height as u64 * 4 * 4 / 3;
        if let Some((_, why)) = gpu_memory_budget(gpu).filter(|(b, _)| bytes > *b) {
            return Err(GpuError::Limit {
                what: format!("texture {} ({}×{})", data.name, data.width, data.height),
                needed: format!("{} MiB of GPU memory with its mip chain", bytes.div_ceil(1 << 20)),
                limit: why,
            });
        }
        let chain = data.mip_chain();
        gpu.scoped("uploading a texture", || {
            let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(&data.name),
                size: wgpu::Extent3d {
                    width: data.width,
                    height: data.height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: chain.len() as u32,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            });
            for (level, (w, h, bytes)) in chain.iter().enumerate() {
                gpu.queue.write_texture(
                    wgpu::TexelCopyTextureInfo {
                        texture: &texture,
                        mip_level: level as u32,
                        origin: wgpu::Origin3d::ZERO,
                        aspect: wgpu::TextureAspect::All,
                    },
                    bytes,
                    wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(w * 4),
                        rows_per_image: Some(*h),
                    },
                    wgpu::Extent3d {
                        width: *w,
                        height: *h,
                        depth_or_array_layers: 1,
                    },
                );
            }
            GpuTexture {
                size: (data.width, data.height),
                view: texture.create_view(&Default::default()),
            }
        })
    }
}
