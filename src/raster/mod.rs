//! The compute rasterizer: pipelines, buffers and dispatch.
//!
//! Per frame: clear → vertex (user code) → setup (clip, cull, small triangles)
//! → tile arguments → tiles (binned large triangles) → resolve (user code).
//! Without 64-bit atomics the setup and tile passes run twice: depth, then id.

pub mod cpu;
pub mod types;

use crate::gpu::{Gpu, GpuError};
use crate::scene::{Frame, Mesh};
use crate::shader::ShadingModule;
use std::sync::Arc;
use types::{RtParams, RtVertexIn, RtVertexRecord, DISPATCH_ROW, RECORD_WORDS};
use wgpu::util::DeviceExt;

const TYPES: &str = include_str!("types.wgsl");
const WIDE: &str = include_str!("wide.wgsl");
const WIDE_NATIVE: &str = include_str!("wide_native.wgsl");
const COMMON: &str = include_str!("common.wgsl");
const UTIL: &str = include_str!("util.wgsl");

/// How the visibility buffer is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VisibilityMode {
    /// One 64-bit atomicMin of (depth << 32 | id).
    Key64,
    /// 32-bit path, pass 1: nearest depth.
    Depth,
    /// 32-bit path, pass 2: smallest id at that depth.
    Id,
    /// Overdraw: fragments per pixel, no depth test.
    Count,
    /// Painter's algorithm: one 64-bit atomicMax of the painting rank.
    Painter64,
    /// Painter, 32-bit path, pass 1: the highest rank.
    PainterOrder,
    /// Painter, 32-bit path, pass 2: the largest id at that rank.
    PainterId,
}

impl VisibilityMode {
    pub const ALL: [VisibilityMode; 7] = [
        VisibilityMode::Key64,
        VisibilityMode::Depth,
        VisibilityMode::Id,
        VisibilityMode::Count,
        VisibilityMode::Painter64,
        VisibilityMode::PainterOrder,
        VisibilityMode::PainterId,
    ];

    fn snippet(self) -> &'static str {
        match self {
            VisibilityMode::Key64 => include_str!("visibility_64.wgsl"),
            VisibilityMode::Depth => include_str!("visibility_depth.wgsl"),
            VisibilityMode::Id => include_str!("visibility_id.wgsl"),
            VisibilityMode::Count => include_str!("visibility_count.wgsl"),
            VisibilityMode::Painter64 => include_str!("visibility_painter64.wgsl"),
            VisibilityMode::PainterOrder => include_str!("visibility_painter_order.wgsl"),
            VisibilityMode::PainterId => include_str!("visibility_painter_id.wgsl"),
        }
    }

    fn name(self) -> &'static str {
        match self {
            VisibilityMode::Key64 => "key64",
            VisibilityMode::Depth => "depth",
            VisibilityMode::Id => "id",
            VisibilityMode::Count => "count",
            VisibilityMode::Painter64 => "painter64",
            VisibilityMode::PainterOrder => "painter_order",
            VisibilityMode::PainterId => "painter_id",
        }
    }

    /// Whether this mode needs 64-bit atomics.
    pub fn needs_int64(self) -> bool {
        matches!(self, VisibilityMode::Key64 | VisibilityMode::Painter64)
    }

    /// The visibility buffer starts at zero (else at u64::MAX).
    fn clears_to_zero(self) -> bool {
        matches!(
            self,
            VisibilityMode::Count | VisibilityMode::Painter64 | VisibilityMode::PainterOrder
        )
    }
}

/// The WGSL source of the raster module (setup and tiles) for one visibility mode.
/// `native64` takes the wide (64-bit) edge arithmetic on native i64 (SHADER_INT64),
/// else on the exact vec2<u32> emulation.
pub fn raster_source(mode: VisibilityMode, native64: bool) -> String {
    let wide = if native64 { WIDE_NATIVE } else { WIDE };
    format!("{TYPES}\n{wide}\n{}\n{COMMON}", mode.snippet())
}

/// The WGSL source of the clear and indirect-argument passes.
pub fn util_source() -> String {
    format!("{TYPES}\n{UTIL}")
}

/// Face culling, with counter-clockwise (seen from the camera) as the front.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Cull {
    #[default]
    None,
    Back,
    Front,
}

/// What the resolve pass writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum View {
    #[default]
    Shaded,
    Depth,
    Normal,
    Uv,
    Barycentric,
    TriangleId,
    Overdraw,
    /// your shading with the triangle edges drawn over it
    Wireframe,
}

impl View {
    pub const ALL: [View; 8] = [
        View::Shaded,
        View::Depth,
        View::Normal,
        View::Uv,
        View::Barycentric,
        View::TriangleId,
        View::Overdraw,
        View::Wireframe,
    ];

    pub fn name(self) -> &'static str {
        match self {
            View::Shaded => "shaded",
            View::Depth => "depth",
            View::Normal => "normal",
            View::Uv => "uv",
            View::Barycentric => "barycentric",
            View::TriangleId => "triangle id",
            View::Overdraw => "overdraw",
            View::Wireframe => "wireframe",
        }
    }

    fn code(self) -> u32 {
        match self {
            View::Shaded => 0,
            View::Depth => 1,
            View::Normal => 2,
            View::Uv => 3,
            View::Barycentric => 4,
            View::TriangleId => 5,
            View::Overdraw => 6,
            View::Wireframe => 7,
        }
    }
}

/// Optimisations of the compute path that can be switched off to measure them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tuning {
    /// bin a large triangle only to the tiles its edges reach (else its whole bounding box)
    pub tile_cull: bool,
    /// read the visibility key before the atomic, and skip it when nearer is there
    pub early_out: bool,
    /// step edge functions along tile rows with adds, not per-pixel multiplies
    pub row_walk: bool,
    /// hierarchical z: a triangle that covers a whole tile bounds the tile's depth
    /// while binning; the tile pass then skips the items that lie behind that bound
    pub hiz: bool,
    /// 64-bit edge arithmetic on native i64 where the adapter has SHADER_INT64 (else,
    /// and always without it, on the exact u32-pair emulation of wide.wgsl)
    pub native_wide: bool,
    /// the resolve shades only the 8×8 tiles that hold a covered pixel, and writes the
    /// background of the others in a cheap pass (lavapipe runs every branch masked,
    /// so a full-screen resolve pays for fragment() at every background pixel)
    pub resolve_skip: bool,
    /// the setup pass walks the small triangles that need no clipping and lists the
    /// others for a second dispatch, which alone holds the clipper and the binning
    pub split_setup: bool,
}

impl Default for Tuning {
    fn default() -> Self {
        Tuning {
            tile_cull: true,
            early_out: true,
            row_walk: true,
            hiz: true,
            native_wide: true,
            resolve_skip: true,
            split_setup: true,
        }
    }
}

/// Which rasterizer draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Raster {
    /// rastertoy's compute-shader rasterizer
    #[default]
    Compute,
    /// the GPU's fixed-function rasterizer and depth buffer (a render pipeline), for comparison
    Hardware,
}

/// Which visible-surface algorithm decides each pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Visibility {
    /// The z-buffer: the nearest fragment wins.
    #[default]
    ZBuffer,
    /// The painter's algorithm: back to front by centroid depth, no depth test.
    Painter,
}

/// Per-draw settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DrawOptions {
    pub cull: Cull,
    pub view: View,
    pub visibility: Visibility,
    /// 0: full f32 depth; N: depth quantised to N bits (1..=24) before the z-test
    pub depth_bits: u32,
    /// the compute rasterizer, or the GPU's own for comparison
    pub raster: Raster,
    /// switchable optimisations (the bench measures each)
    pub tuning: Tuning,
    /// Triangles whose clamped bounding box has at most this many pixels are
    /// walked by one thread; larger ones are binned to 16×16 tiles.
    pub small_area: u32,
}

impl Default for DrawOptions {
    fn default() -> Self {
        DrawOptions {
            cull: Cull::None,
            view: View::Shaded,
            visibility: Visibility::ZBuffer,
            depth_bits: 0,
            raster: Raster::Compute,
            tuning: Tuning::default(),
            small_area: 256,
        }
    }
}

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
    pub barycentric: glam::Vec3,
    pub barycentric_screen: glam::Vec3,
    /// NDC depth as stored in the visibility key
    pub depth: f32,
    pub linear_depth: f32,
    pub normal: glam::Vec3,
    pub uv: glam::Vec2,
    pub color: glam::Vec4,
}

/// Records for binned triangles (16 words each).
pub const RECORD_CAPACITY: u32 = 1 << 18;
/// (record, tile) work items.
pub const ITEM_CAPACITY: u32 = 1 << 21;
/// The largest render target side.
pub const MAX_SIZE: u32 = 16384;

struct MeshBuffers {
    vertex_in: wgpu::Buffer,
    vertex_out: wgpu::Buffer,
    indices: wgpu::Buffer,
    /// the triangles the split setup pass leaves to its deferred dispatch
    deferred: wgpu::Buffer,
    vertex_count: u32,
    triangle_count: u32,
}

struct Target {
    width: u32,
    height: u32,
    visibility: wgpu::Buffer,
    /// hierarchical z: one word per 16×16 tile (see `Tuning::hiz`)
    hiz: wgpu::Buffer,
    /// the resolve's list of 8×8 tiles with covered pixels, its count, its dispatch
    resolve_tiles: wgpu::Buffer,
    resolve_count: wgpu::Buffer,
    resolve_dispatch: wgpu::Buffer,
    output: wgpu::Texture,
    output_view: wgpu::TextureView,
    /// for the hardware reference path
    depth_view: wgpu::TextureView,
}

struct GpuTexture {
    size: (u32, u32),
    view: wgpu::TextureView,
}

/// Timestamp queries around each pass of a frame.
struct Profiler {
    set: wgpu::QuerySet,
    resolved: wgpu::Buffer,
    readback: wgpu::Buffer,
    capacity: u32,
}

impl Profiler {
    const PASSES: u32 = 16;

    fn slot<'a>(
        &'a self,
        labels: &mut Vec<&'static str>,
        name: &'static str,
    ) -> Option<wgpu::ComputePassTimestampWrites<'a>> {
        let k = labels.len() as u32;
        if 2 * k + 1 >= self.capacity {
            return None;
        }
        labels.push(name);
        Some(wgpu::ComputePassTimestampWrites {
            query_set: &self.set,
            beginning_of_pass_write_index: Some(2 * k),
            end_of_pass_write_index: Some(2 * k + 1),
        })
    }

    fn render_slot<'a>(
        &'a self,
        labels: &mut Vec<&'static str>,
        name: &'static str,
    ) -> Option<wgpu::RenderPassTimestampWrites<'a>> {
        self.slot(labels, name).map(|c| wgpu::RenderPassTimestampWrites {
            query_set: c.query_set,
            beginning_of_pass_write_index: c.beginning_of_pass_write_index,
            end_of_pass_write_index: c.end_of_pass_write_index,
        })
    }

    fn resolve(&self, enc: &mut wgpu::CommandEncoder, passes: usize) {
        let n = (2 * passes) as u32;
        if n > 0 {
            enc.resolve_query_set(&self.set, 0..n, &self.resolved, 0);
            enc.copy_buffer_to_buffer(&self.resolved, 0, &self.readback, 0, n as u64 * 8);
        }
    }
}

/// The hardware reference path: the GPU's rasterizer running the same fragment().
pub struct HardwarePipelines {
    /// per culling mode: none, back, front
    mesh: [wgpu::RenderPipeline; 3],
    background: wgpu::RenderPipeline,
}

struct Bound {
    hardware: wgpu::BindGroup,
    raster: wgpu::BindGroup,
    util: wgpu::BindGroup,
    globals: wgpu::BindGroup,
    shading: wgpu::BindGroup,
}

/// The two pipelines built from a user's shader.
pub struct ShadingPipelines {
    vertex: wgpu::ComputePipeline,
    classify: wgpu::ComputePipeline,
    resolve: wgpu::ComputePipeline,
}

/// Builds shading pipelines on any thread (the hot-reload worker), each build in
/// its own error scope, so that the frame loop only swaps finished pipelines in.
#[derive(Clone)]
pub struct ShadingBuilder {
    gpu: Arc<Gpu>,
    layout: wgpu::PipelineLayout,
}

impl ShadingBuilder {
    pub fn build(&self, shader: &ShadingModule) -> Result<ShadingPipelines, GpuError> {
        let device = &self.gpu.device;
        let layout = &self.layout;
        self.gpu.scoped("building the shader pipelines", || {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("shading"),
                source: wgpu::ShaderSource::Wgsl(shader.composition.source.as_str().into()),
            });
            let pipeline = |label: &str, entry: &str| {
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(label),
                    layout: Some(layout),
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                })
            };
            ShadingPipelines {
                vertex: pipeline("shading.vertex", "rt_vertex_main"),
                classify: pipeline("shading.classify", "rt_resolve_classify"),
                resolve: pipeline("shading.resolve", "rt_resolve_main"),
            }
        })
    }
}

struct RasterPipelines {
    setup: wgpu::ComputePipeline,
    setup_deferred: wgpu::ComputePipeline,
    setup_all: wgpu::ComputePipeline,
    hiz_cull: wgpu::ComputePipeline,
    tiles: wgpu::ComputePipeline,
}

impl RasterPipelines {
    fn new(device: &wgpu::Device, layout: &wgpu::PipelineLayout, mode: VisibilityMode, native64: bool) -> Self {
        let label = format!("raster.{}{}", mode.name(), if native64 { "" } else { ".emulated64" });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(&label),
            source: wgpu::ShaderSource::Wgsl(raster_source(mode, native64).into()),
        });
        let pipeline = |entry: &str| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(&format!("{label}.{entry}")),
                layout: Some(layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        RasterPipelines {
            setup: pipeline("setup"),
            setup_deferred: pipeline("setup_deferred"),
            setup_all: pipeline("setup_all"),
            hiz_cull: pipeline("hiz_cull"),
            tiles: pipeline("raster_tiles"),
        }
    }
}

/// The renderer shared by the window, `render` and the tests.
pub struct Renderer {
    gpu: Arc<Gpu>,
    atomics64: bool,
    raster_layout: wgpu::BindGroupLayout,
    raster_pipeline_layout: wgpu::PipelineLayout,
    /// the adapter has SHADER_INT64 (see `Tuning::native_wide`)
    native64: bool,
    util_layout: wgpu::BindGroupLayout,
    hardware_layout: wgpu::BindGroupLayout,
    hardware_pipeline_layout: wgpu::PipelineLayout,
    hardware: Option<HardwarePipelines>,
    globals_layout: wgpu::BindGroupLayout,
    shading_layout: wgpu::BindGroupLayout,
    shading_pipeline_layout: wgpu::PipelineLayout,
    /// per visibility mode and wide arithmetic (native i64 or not); the emulated
    /// variants on an i64 adapter are built when first asked for
    raster: Vec<(VisibilityMode, bool, RasterPipelines)>,
    clear: wgpu::ComputePipeline,
    tile_args: wgpu::ComputePipeline,
    hiz_args: wgpu::ComputePipeline,
    deferred_args: wgpu::ComputePipeline,
    resolve_args: wgpu::ComputePipeline,
    floor: wgpu::ComputePipeline,
    shading: Option<ShadingPipelines>,
    mesh: Option<MeshBuffers>,
    target: Option<Target>,
    bound: Option<Bound>,
    params: wgpu::Buffer,
    globals: wgpu::Buffer,
    /// the user's `params` uniform and its current bytes
    user_params: wgpu::Buffer,
    param_bytes: Vec<u8>,
    textures: Vec<GpuTexture>,
    sampler: wgpu::Sampler,
    /// GPU timestamps per stage, when enabled
    profiler: Option<Profiler>,
    profile_labels: Vec<&'static str>,
    records: wgpu::Buffer,
    items: wgpu::Buffer,
    /// the tile items that hierarchical z keeps
    live_items: wgpu::Buffer,
    counts: wgpu::Buffer,
    tile_dispatch: wgpu::Buffer,
}

fn storage(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn uniform(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn storage_texture(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::StorageTexture {
            access: wgpu::StorageTextureAccess::WriteOnly,
            format: wgpu::TextureFormat::Rgba8Unorm,
            view_dimension: wgpu::TextureViewDimension::D2,
        },
        count: None,
    }
}

fn bind_all(buf: &wgpu::Buffer) -> wgpu::BindingResource<'_> {
    buf.as_entire_binding()
}

fn entries<'a>(resources: &[(u32, wgpu::BindingResource<'a>)]) -> Vec<wgpu::BindGroupEntry<'a>> {
    resources
        .iter()
        .map(|(binding, r)| wgpu::BindGroupEntry {
            binding: *binding,
            resource: r.clone(),
        })
        .collect()
}

/// Workgroups for `n` threads in groups of 64, in rows of [`DISPATCH_ROW`] threads.
fn linear_groups(n: u32) -> (u32, u32) {
    let groups = n.div_ceil(64);
    let x = groups.min(DISPATCH_ROW / 64);
    (x, if x == 0 { 0 } else { groups.div_ceil(x) })
}

impl Renderer {
    /// Builds the rasterizer's own pipelines. `atomics64` picks the visibility path
    /// (see [`Gpu::atomics`]).
    pub fn new(gpu: Arc<Gpu>, atomics64: bool) -> Result<Renderer, GpuError> {
        let device = &gpu.device;
        let native64 = device.features().contains(wgpu::Features::SHADER_INT64);
        let g = gpu.clone();
        g.scoped("creating the rasterizer pipelines", || {
            let raster_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("raster.bindings"),
                entries: &[
                    uniform(0),
                    storage(1, true),
                    storage(2, true),
                    storage(3, false),
                    storage(4, false),
                    storage(5, false),
                    storage(6, false),
                    storage(7, false),
                    storage(8, false),
                    storage(9, false),
                ],
            });
            let util_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("raster.util.bindings"),
                entries: &[
                    uniform(0),
                    storage(1, true),
                    storage(2, false),
                    storage(3, false),
                    storage_texture(4),
                    storage(5, true),
                    storage(6, false),
                ],
            });
            // the user's bindings serve the compute passes and the hardware reference path
            let all = wgpu::ShaderStages::COMPUTE | wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT;
            let texture = |binding| wgpu::BindGroupLayoutEntry {
                binding,
                visibility: all,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            };
            let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("shading.globals"),
                entries: &[
                    wgpu::BindGroupLayoutEntry {
                        visibility: all,
                        ..uniform(0)
                    },
                    wgpu::BindGroupLayoutEntry {
                        visibility: all,
                        ..uniform(1)
                    },
                    texture(2),
                    texture(3),
                    texture(4),
                    texture(5),
                    wgpu::BindGroupLayoutEntry {
                        binding: 6,
                        visibility: all,
                        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                        count: None,
                    },
                ],
            });
            let shading_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("shading.bindings"),
                entries: &[
                    uniform(0),
                    storage(1, true),
                    storage(2, false),
                    storage(3, true),
                    storage(4, true),
                    storage_texture(5),
                    storage(6, false),
                    storage(7, false),
                ],
            });
            let raster_stages = wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT;
            let hardware_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("hardware.bindings"),
                entries: &[
                    wgpu::BindGroupLayoutEntry {
                        visibility: raster_stages,
                        ..uniform(0)
                    },
                    wgpu::BindGroupLayoutEntry {
                        visibility: raster_stages,
                        ..storage(2, true)
                    },
                    wgpu::BindGroupLayoutEntry {
                        visibility: raster_stages,
                        ..storage(3, true)
                    },
                ],
            });
            let hardware_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("hardware.layout"),
                bind_group_layouts: &[Some(&globals_layout), Some(&hardware_layout)],
                immediate_size: 0,
            });
            let raster_pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("raster.layout"),
                bind_group_layouts: &[Some(&raster_layout)],
                immediate_size: 0,
            });
            let util_pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("raster.util.layout"),
                bind_group_layouts: &[Some(&util_layout)],
                immediate_size: 0,
            });
            let shading_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("shading.layout"),
                bind_group_layouts: &[Some(&globals_layout), Some(&shading_layout)],
                immediate_size: 0,
            });
            let pipeline = |label: &str, module: &wgpu::ShaderModule, entry: &str, layout: &wgpu::PipelineLayout| {
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(label),
                    layout: Some(layout),
                    module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                })
            };
            let raster = VisibilityMode::ALL
                .into_iter()
                .filter(|m| atomics64 || !m.needs_int64())
                .map(|m| (m, native64, RasterPipelines::new(device, &raster_pl, m, native64)))
                .collect();
            let util = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("raster.util"),
                source: wgpu::ShaderSource::Wgsl(util_source().into()),
            });
            let clear = pipeline("raster.clear", &util, "clear_visibility", &util_pl);
            let tile_args = pipeline("raster.tile_args", &util, "tile_args", &util_pl);
            let hiz_args = pipeline("raster.hiz_args", &util, "hiz_args", &util_pl);
            let resolve_args = pipeline("raster.resolve_args", &util, "resolve_args", &util_pl);
            let deferred_args = pipeline("raster.deferred_args", &util, "deferred_args", &util_pl);
            let floor = pipeline("raster.memory_floor", &util, "memory_floor", &util_pl);
            let buffer = |label: &str, size: u64, usage: wgpu::BufferUsages| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size,
                    usage,
                    mapped_at_creation: false,
                })
            };
            let st = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC;
            Renderer {
                atomics64,
                params: buffer(
                    "raster.params",
                    std::mem::size_of::<RtParams>() as u64,
                    wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                ),
                globals: buffer(
                    "shading.globals",
                    std::mem::size_of::<types::Globals>() as u64,
                    wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                ),
                user_params: buffer(
                    "shading.params",
                    16,
                    wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                ),
                param_bytes: vec![0; 16],
                textures: Vec::new(),
                profiler: None,
                profile_labels: Vec::new(),
                sampler: device.create_sampler(&wgpu::SamplerDescriptor {
                    label: Some("shading.trilinear"),
                    address_mode_u: wgpu::AddressMode::Repeat,
                    address_mode_v: wgpu::AddressMode::Repeat,
                    mag_filter: wgpu::FilterMode::Linear,
                    min_filter: wgpu::FilterMode::Linear,
                    mipmap_filter: wgpu::MipmapFilterMode::Linear,
                    ..Default::default()
                }),
                records: buffer("raster.records", RECORD_CAPACITY as u64 * RECORD_WORDS * 4, st),
                items: buffer("raster.items", ITEM_CAPACITY as u64 * 8, st),
                live_items: buffer("raster.live_items", ITEM_CAPACITY as u64 * 8, st),
                counts: buffer("raster.counts", 32, st),
                tile_dispatch: buffer(
                    "raster.tile_dispatch",
                    36,
                    wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::INDIRECT,
                ),
                raster_layout,
                raster_pipeline_layout: raster_pl,
                native64,
                util_layout,
                hardware_layout,
                hardware_pipeline_layout,
                hardware: None,
                globals_layout,
                shading_layout,
                shading_pipeline_layout,
                raster,
                clear,
                tile_args,
                hiz_args,
                deferred_args,
                resolve_args,
                floor,
                shading: None,
                mesh: None,
                target: None,
                bound: None,
                gpu: g.clone(),
            }
        })
    }

    pub fn gpu(&self) -> &Arc<Gpu> {
        &self.gpu
    }

    /// Whether the 64-bit visibility key is in use.
    pub fn atomics64(&self) -> bool {
        self.atomics64
    }

    /// A builder for shading pipelines that can run on another thread.
    pub fn shading_builder(&self) -> ShadingBuilder {
        ShadingBuilder {
            gpu: self.gpu.clone(),
            layout: self.shading_pipeline_layout.clone(),
        }
    }

    /// Builds the vertex and resolve pipelines from a validated shader, with its
    /// default parameter values. On error the previous pipelines stay in place.
    pub fn set_shader(&mut self, shader: &ShadingModule) -> Result<(), GpuError> {
        let pipelines = self.shading_builder().build(shader)?;
        self.install_shader(pipelines);
        let bytes = shader.params.bytes(&shader.params.defaults());
        self.set_param_bytes(&bytes)
    }

    /// Builds the hardware reference path's pipelines from a module composed for
    /// `Stages::Hardware` (`compose_for`). Needs the PRIMITIVE_INDEX feature.
    pub fn set_hardware_shader(&mut self, shader: &ShadingModule) -> Result<(), GpuError> {
        if !self.gpu.has_hardware_path {
            return Err(GpuError::MissingFeatures {
                adapter: self.gpu.info.name.clone(),
                missing: "PRIMITIVE_INDEX (for --raster hardware)".into(),
            });
        }
        let device = &self.gpu.device;
        let layout = &self.hardware_pipeline_layout;
        let pipelines = self.gpu.scoped("building the hardware pipelines", || {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("hardware"),
                source: wgpu::ShaderSource::Wgsl(shader.composition.source.as_str().into()),
            });
            let pipeline = |label: &str,
                            vs: &str,
                            fs: &str,
                            cull: Option<wgpu::Face>,
                            compare: wgpu::CompareFunction,
                            write: bool| {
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
                    depth_stencil: Some(wgpu::DepthStencilState {
                        format: wgpu::TextureFormat::Depth32Float,
                        depth_write_enabled: Some(write),
                        depth_compare: Some(compare),
                        stencil: Default::default(),
                        bias: Default::default(),
                    }),
                    multisample: Default::default(),
                    multiview_mask: None,
                    cache: None,
                })
            };
            let less = wgpu::CompareFunction::Less;
            HardwarePipelines {
                mesh: [
                    pipeline("hardware.mesh", "rt_hw_vs", "rt_hw_fs", None, less, true),
                    pipeline(
                        "hardware.mesh.cull_back",
                        "rt_hw_vs",
                        "rt_hw_fs",
                        Some(wgpu::Face::Back),
                        less,
                        true,
                    ),
                    pipeline(
                        "hardware.mesh.cull_front",
                        "rt_hw_vs",
                        "rt_hw_fs",
                        Some(wgpu::Face::Front),
                        less,
                        true,
                    ),
                ],
                background: pipeline(
                    "hardware.background",
                    "rt_hw_background_vs",
                    "rt_hw_background_fs",
                    None,
                    wgpu::CompareFunction::Always,
                    false,
                ),
            }
        })?;
        self.hardware = Some(pipelines);
        Ok(())
    }

    /// Swaps in pipelines built by a [`ShadingBuilder`].
    pub fn install_shader(&mut self, pipelines: ShadingPipelines) {
        self.shading = Some(pipelines);
    }

    /// Sets the bytes of the user's `params` uniform (see `ParamLayout::bytes`).
    pub fn set_param_bytes(&mut self, bytes: &[u8]) -> Result<(), GpuError> {
        let size = bytes.len().max(16).div_ceil(16) * 16;
        if self.user_params.size() as usize != size {
            self.user_params = self.gpu.scoped("allocating the parameter buffer", || {
                self.gpu.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("shading.params"),
                    size: size as u64,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            })?;
            self.bound = None;
        }
        let mut padded = bytes.to_vec();
        padded.resize(size, 0);
        self.param_bytes = padded;
        Ok(())
    }

    /// Uploads texture `slot` (0..4) with its mip chain.
    pub fn set_texture(&mut self, slot: usize, data: &crate::scene::texture::TextureData) -> Result<(), GpuError> {
        let max = self.gpu.device.limits().max_texture_dimension_2d;
        if slot >= 4 || data.width == 0 || data.height == 0 || data.width > max || data.height > max {
            return Err(GpuError::Scope {
                what: format!("uploading texture {}", data.name),
                message: format!("slot {slot} (0..4), size {}x{} (1..={max})", data.width, data.height),
            });
        }
        let uploaded = self.upload_texture(data)?;
        if self.textures.len() <= slot {
            let defaults = crate::scene::texture::defaults();
            while self.textures.len() < slot {
                let t = self.upload_texture(&defaults[self.textures.len()])?;
                self.textures.push(t);
            }
            self.textures.push(uploaded);
        } else {
            self.textures[slot] = uploaded;
        }
        self.bound = None;
        Ok(())
    }

    fn upload_texture(&self, data: &crate::scene::texture::TextureData) -> Result<GpuTexture, GpuError> {
        let device = &self.gpu.device;
        let chain = data.mip_chain();
        self.gpu.scoped("uploading a texture", || {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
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
                self.gpu.queue.write_texture(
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

    /// Uploads a mesh.
    pub fn set_mesh(&mut self, mesh: &Mesh) -> Result<(), GpuError> {
        let device = &self.gpu.device;
        let verts: Vec<RtVertexIn> = (0..mesh.positions.len())
            .map(|i| RtVertexIn {
                position: mesh.positions[i].extend(1.0).into(),
                normal: mesh.normals.get(i).copied().unwrap_or(glam::Vec3::Y).extend(0.0).into(),
                uv: mesh.uvs.get(i).map_or([0.0; 4], |u| [u.x, u.y, 0.0, 0.0]),
                color: mesh.colors.get(i).copied().unwrap_or(glam::Vec4::ONE).into(),
            })
            .collect();
        let indices: Vec<u32> = mesh.indices.iter().flatten().copied().collect();
        let limit = self.gpu.device.limits().max_storage_buffer_binding_size as u64;
        let out_size = (verts.len().max(1) * std::mem::size_of::<RtVertexRecord>()) as u64;
        if out_size > limit {
            return Err(GpuError::Scope {
                what: "uploading the mesh".into(),
                message: format!(
                    "{} vertices need {out_size} bytes of vertex records, over this adapter's storage binding limit of {limit}",
                    verts.len()
                ),
            });
        }
        let buffers = self.gpu.scoped("uploading the mesh", || {
            let st = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
            let pad_verts = if verts.is_empty() {
                vec![RtVertexIn::default()]
            } else {
                verts.clone()
            };
            let pad_indices = if indices.is_empty() {
                vec![0u32; 3]
            } else {
                indices.clone()
            };
            MeshBuffers {
                vertex_in: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("mesh.vertices"),
                    contents: bytemuck::cast_slice(&pad_verts),
                    usage: st,
                }),
                vertex_out: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("mesh.vertex_records"),
                    size: out_size,
                    usage: st | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                }),
                indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("mesh.indices"),
                    contents: bytemuck::cast_slice(&pad_indices),
                    usage: st | wgpu::BufferUsages::COPY_SRC,
                }),
                deferred: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("mesh.deferred"),
                    size: (pad_indices.len() / 3 * 4) as u64,
                    usage: st,
                    mapped_at_creation: false,
                }),
                vertex_count: verts.len() as u32,
                triangle_count: mesh.indices.len() as u32,
            }
        })?;
        self.mesh = Some(buffers);
        self.bound = None;
        Ok(())
    }

    /// Sets the render target size.
    pub fn resize(&mut self, width: u32, height: u32) -> Result<(), GpuError> {
        if width == 0 || height == 0 || width > MAX_SIZE || height > MAX_SIZE {
            return Err(GpuError::Scope {
                what: "resizing".into(),
                message: format!("size {width}×{height} is outside 1..={MAX_SIZE}"),
            });
        }
        if self
            .target
            .as_ref()
            .is_some_and(|t| t.width == width && t.height == height)
        {
            return Ok(());
        }
        let device = &self.gpu.device;
        let target = self.gpu.scoped("allocating the render target", || {
            let visibility = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("raster.visibility"),
                size: width as u64 * height as u64 * 8,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let hiz = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("raster.hiz"),
                size: width.div_ceil(types::TILE) as u64 * height.div_ceil(types::TILE) as u64 * 4,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let storage = |label: &str, size: u64, extra: wgpu::BufferUsages| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size,
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | extra,
                    mapped_at_creation: false,
                })
            };
            let tiles8 = width.div_ceil(8) as u64 * height.div_ceil(8) as u64;
            let resolve_tiles = storage("resolve.tiles", tiles8 * 4, wgpu::BufferUsages::empty());
            let resolve_count = storage("resolve.count", 16, wgpu::BufferUsages::empty());
            let resolve_dispatch = storage("resolve.dispatch", 12, wgpu::BufferUsages::INDIRECT);
            let output = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("raster.output"),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::STORAGE_BINDING
                    | wgpu::TextureUsages::COPY_SRC
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            });
            let output_view = output.create_view(&Default::default());
            let depth = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("hardware.depth"),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Depth32Float,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            });
            let depth_view = depth.create_view(&Default::default());
            Target {
                width,
                height,
                visibility,
                hiz,
                resolve_tiles,
                resolve_count,
                resolve_dispatch,
                output,
                output_view,
                depth_view,
            }
        })?;
        self.target = Some(target);
        self.bound = None;
        Ok(())
    }

    /// The output texture (RGBA8, unorm, written as is).
    pub fn output(&self) -> Option<&wgpu::Texture> {
        self.target.as_ref().map(|t| &t.output)
    }

    fn bind(&mut self) -> Option<&Bound> {
        if self.textures.len() < 4 {
            // the slots the user left empty get the default textures
            let _ = self.set_texture(3, &crate::scene::texture::defaults()[3]);
        }
        if self.bound.is_none() && self.textures.len() == 4 {
            let (mesh, target) = (self.mesh.as_ref()?, self.target.as_ref()?);
            let device = &self.gpu.device;
            let group = |label: &str, layout: &wgpu::BindGroupLayout, list: &[(u32, wgpu::BindingResource)]| {
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some(label),
                    layout,
                    entries: &entries(list),
                })
            };
            self.bound = Some(Bound {
                raster: group(
                    "raster.bindings",
                    &self.raster_layout,
                    &[
                        (0, bind_all(&self.params)),
                        (1, bind_all(&mesh.vertex_out)),
                        (2, bind_all(&mesh.indices)),
                        (3, bind_all(&target.visibility)),
                        (4, bind_all(&self.records)),
                        (5, bind_all(&self.items)),
                        (6, bind_all(&self.counts)),
                        (7, bind_all(&target.hiz)),
                        (8, bind_all(&self.live_items)),
                        (9, bind_all(&mesh.deferred)),
                    ],
                ),
                hardware: group(
                    "hardware.bindings",
                    &self.hardware_layout,
                    &[
                        (0, bind_all(&self.params)),
                        (2, bind_all(&mesh.vertex_out)),
                        (3, bind_all(&mesh.indices)),
                    ],
                ),
                util: group(
                    "raster.util.bindings",
                    &self.util_layout,
                    &[
                        (0, bind_all(&self.params)),
                        (1, bind_all(&self.counts)),
                        (2, bind_all(&self.tile_dispatch)),
                        (3, bind_all(&target.visibility)),
                        (4, wgpu::BindingResource::TextureView(&target.output_view)),
                        (5, bind_all(&target.resolve_count)),
                        (6, bind_all(&target.resolve_dispatch)),
                    ],
                ),
                globals: group(
                    "shading.globals",
                    &self.globals_layout,
                    &[
                        (0, bind_all(&self.globals)),
                        (1, bind_all(&self.user_params)),
                        (2, wgpu::BindingResource::TextureView(&self.textures[0].view)),
                        (3, wgpu::BindingResource::TextureView(&self.textures[1].view)),
                        (4, wgpu::BindingResource::TextureView(&self.textures[2].view)),
                        (5, wgpu::BindingResource::TextureView(&self.textures[3].view)),
                        (6, wgpu::BindingResource::Sampler(&self.sampler)),
                    ],
                ),
                shading: group(
                    "shading.bindings",
                    &self.shading_layout,
                    &[
                        (0, bind_all(&self.params)),
                        (1, bind_all(&mesh.vertex_in)),
                        (2, bind_all(&mesh.vertex_out)),
                        (3, bind_all(&mesh.indices)),
                        (4, bind_all(&target.visibility)),
                        (5, wgpu::BindingResource::TextureView(&target.output_view)),
                        (6, bind_all(&target.resolve_tiles)),
                        (7, bind_all(&target.resolve_count)),
                    ],
                ),
            });
        }
        self.bound.as_ref()
    }

    /// Renders one frame into the output texture (submitted, not waited for).
    pub fn render(&mut self, frame: &Frame, opts: &DrawOptions) -> Result<(), GpuError> {
        let (Some(mesh), Some(target)) = (self.mesh.as_ref(), self.target.as_ref()) else {
            return Err(GpuError::Scope {
                what: "rendering".into(),
                message: "no mesh or no target size set".into(),
            });
        };
        if self.shading.is_none() {
            return Err(GpuError::Scope {
                what: "rendering".into(),
                message: "no shader set".into(),
            });
        }
        let (w, h) = (target.width, target.height);
        let (tri_count, vertex_count) = (mesh.triangle_count, mesh.vertex_count);
        let params = RtParams {
            width: w,
            height: h,
            triangle_count: tri_count,
            vertex_count,
            cull: match opts.cull {
                crate::raster::Cull::None => 0,
                crate::raster::Cull::Back => 1,
                crate::raster::Cull::Front => 2,
            },
            view: opts.view.code(),
            record_capacity: RECORD_CAPACITY,
            item_capacity: ITEM_CAPACITY,
            small_area: opts.small_area,
            visibility: (opts.visibility == Visibility::Painter && opts.view != View::Overdraw) as u32,
            depth_bits: opts.depth_bits.min(24),
            tile_cull: opts.tuning.tile_cull as u32,
            early_out: opts.tuning.early_out as u32,
            row_walk: opts.tuning.row_walk as u32,
            resolve_skip: opts.tuning.resolve_skip as u32,
            // not where every fragment counts (overdraw), nor where depth is not the
            // key (painter) or is rounded after the bound is taken (depth bits)
            hiz: (opts.tuning.hiz
                && opts.view != View::Overdraw
                && opts.visibility == Visibility::ZBuffer
                && opts.depth_bits == 0) as u32,
            ..Default::default()
        };
        let gpu = self.gpu.clone();
        let visibility = target.visibility.clone();
        let target_hiz = target.hiz.clone();
        let resolve_count = target.resolve_count.clone();
        let resolve_dispatch = target.resolve_dispatch.clone();
        let hiz = params.hiz == 1;
        let split_setup = opts.tuning.split_setup;
        self.bind();
        let mut globals = frame.globals(w, h);
        for (slot, t) in globals.texture_size.iter_mut().zip(&self.textures) {
            let (tw, th) = (t.size.0 as f32, t.size.1 as f32);
            *slot = [tw, th, 1.0 / tw, 1.0 / th];
        }
        let queue = &self.gpu.queue;
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        queue.write_buffer(&self.user_params, 0, &self.param_bytes);
        let phases: Vec<VisibilityMode> = match (opts.view == View::Overdraw, opts.visibility, self.atomics64) {
            (true, _, _) => vec![VisibilityMode::Count],
            (false, Visibility::ZBuffer, true) => vec![VisibilityMode::Key64],
            (false, Visibility::ZBuffer, false) => vec![VisibilityMode::Depth, VisibilityMode::Id],
            (false, Visibility::Painter, true) => vec![VisibilityMode::Painter64],
            (false, Visibility::Painter, false) => vec![VisibilityMode::PainterOrder, VisibilityMode::PainterId],
        };
        if opts.raster == Raster::Hardware {
            self.profile_labels = self.render_hardware(opts, tri_count, vertex_count)?;
            return Ok(());
        }
        let native = self.native64 && opts.tuning.native_wide;
        for &m in &phases {
            let built = self.raster.iter().any(|(k, n, _)| *k == m && *n == native);
            if !built && (self.atomics64 || !m.needs_int64()) {
                let device = &self.gpu.device;
                let p = self.gpu.scoped("building a raster pipeline", || {
                    RasterPipelines::new(device, &self.raster_pipeline_layout, m, native)
                })?;
                self.raster.push((m, native, p));
            }
        }
        let rasters = phases
            .iter()
            .map(|m| {
                self.raster
                    .iter()
                    .find(|(k, n, _)| k == m && *n == native)
                    .map(|(_, _, r)| r)
                    .ok_or_else(|| GpuError::Scope {
                        what: "rendering".into(),
                        message: format!("no raster pipeline for {m:?} on this device"),
                    })
            })
            .collect::<Result<Vec<&RasterPipelines>, GpuError>>()?;
        let (Some(bound), Some(shading)) = (self.bound.as_ref(), self.shading.as_ref()) else {
            return Err(GpuError::Scope {
                what: "rendering".into(),
                message: "bindings unavailable".into(),
            });
        };
        let profiler = self.profiler.as_ref();
        let labels = gpu.scoped("rendering a frame", || {
            let mut enc = gpu
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
            let pixel_groups = (w.div_ceil(8), h.div_ceil(8));
            let (tx, ty) = linear_groups(tri_count);
            let (vx, vy) = linear_groups(vertex_count);
            let mut labels: Vec<&'static str> = Vec::new();
            // one compute pass per stage, so that timestamps (when profiling) time each
            let mut pass =
                |enc: &mut wgpu::CommandEncoder, name: &'static str, record: &dyn Fn(&mut wgpu::ComputePass)| {
                    let writes = profiler.and_then(|p| p.slot(&mut labels, name));
                    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                        label: Some(name),
                        timestamp_writes: writes,
                    });
                    record(&mut pass);
                };
            if phases[0].clears_to_zero() {
                enc.clear_buffer(&visibility, 0, None);
            } else {
                pass(&mut enc, "clear", &|p| {
                    p.set_pipeline(&self.clear);
                    p.set_bind_group(0, &bound.util, &[]);
                    p.dispatch_workgroups(pixel_groups.0, pixel_groups.1, 1);
                });
            }
            if vx > 0 {
                pass(&mut enc, "vertex", &|p| {
                    p.set_pipeline(&shading.vertex);
                    p.set_bind_group(0, &bound.globals, &[]);
                    p.set_bind_group(1, &bound.shading, &[]);
                    p.dispatch_workgroups(vx, vy, 1);
                });
            }
            for raster in &rasters {
                if tx == 0 {
                    break;
                }
                // the counters are reset before each raster phase (outside any pass)
                enc.clear_buffer(&self.counts, 0, None);
                enc.clear_buffer(&target_hiz, 0, None);
                let args = |p: &mut wgpu::ComputePass, pipeline: &wgpu::ComputePipeline| {
                    p.set_pipeline(pipeline);
                    p.set_bind_group(0, &bound.util, &[]);
                    p.dispatch_workgroups(1, 1, 1);
                };
                pass(&mut enc, "setup/bin", &|p| {
                    p.set_bind_group(0, &bound.raster, &[]);
                    if split_setup {
                        p.set_pipeline(&raster.setup);
                        p.dispatch_workgroups(tx, ty, 1);
                        args(p, &self.deferred_args);
                        p.set_pipeline(&raster.setup_deferred);
                        p.set_bind_group(0, &bound.raster, &[]);
                        p.dispatch_workgroups_indirect(&self.tile_dispatch, 24);
                    } else {
                        p.set_pipeline(&raster.setup_all);
                        p.dispatch_workgroups(tx, ty, 1);
                    }
                    args(p, if hiz { &self.hiz_args } else { &self.tile_args });
                });
                if hiz {
                    pass(&mut enc, "hi-z", &|p| {
                        p.set_pipeline(&raster.hiz_cull);
                        p.set_bind_group(0, &bound.raster, &[]);
                        p.dispatch_workgroups_indirect(&self.tile_dispatch, 12);
                        args(p, &self.tile_args);
                    });
                }
                pass(&mut enc, "raster", &|p| {
                    p.set_pipeline(&raster.tiles);
                    p.set_bind_group(0, &bound.raster, &[]);
                    p.dispatch_workgroups_indirect(&self.tile_dispatch, 0);
                });
            }
            enc.clear_buffer(&resolve_count, 0, None);
            pass(&mut enc, "resolve", &|p| {
                p.set_bind_group(0, &bound.globals, &[]);
                p.set_bind_group(1, &bound.shading, &[]);
                p.set_pipeline(&shading.classify);
                p.dispatch_workgroups(w.div_ceil(8).div_ceil(8), h.div_ceil(8).div_ceil(8), 1);
                p.set_pipeline(&self.resolve_args);
                p.set_bind_group(0, &bound.util, &[]);
                p.dispatch_workgroups(1, 1, 1);
                p.set_bind_group(0, &bound.globals, &[]);
                p.set_pipeline(&shading.resolve);
                p.dispatch_workgroups_indirect(&resolve_dispatch, 0);
            });
            if let Some(p) = profiler {
                p.resolve(&mut enc, labels.len());
            }
            gpu.queue.submit([enc.finish()]);
            labels
        })?;
        self.profile_labels = labels;
        Ok(())
    }

    /// The memory floor of a frame (bench): clear the visibility buffer, then read it
    /// and write every output texel, with nothing else. Submitted, not waited for.
    pub fn render_floor(&mut self) -> Result<(), GpuError> {
        self.bind();
        let (Some(bound), Some(target)) = (self.bound.as_ref(), self.target.as_ref()) else {
            return Err(GpuError::Scope {
                what: "the memory floor".into(),
                message: "nothing bound".into(),
            });
        };
        let groups = (target.width.div_ceil(8), target.height.div_ceil(8));
        let profiler = self.profiler.as_ref();
        let labels = self.gpu.scoped("the memory floor", || {
            let mut enc = self
                .gpu
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("floor") });
            let mut labels = Vec::new();
            for (name, pipeline) in [("clear", &self.clear), ("floor", &self.floor)] {
                let writes = profiler.and_then(|p| p.slot(&mut labels, name));
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some(name),
                    timestamp_writes: writes,
                });
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &bound.util, &[]);
                pass.dispatch_workgroups(groups.0, groups.1, 1);
            }
            if let Some(p) = profiler {
                p.resolve(&mut enc, labels.len());
            }
            self.gpu.queue.submit([enc.finish()]);
            labels
        })?;
        self.profile_labels = labels;
        Ok(())
    }

    /// Times every stage of the following frames with GPU timestamps. False where the
    /// device has no TIMESTAMP_QUERY.
    pub fn enable_profiling(&mut self) -> bool {
        if !self.gpu.device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            return false;
        }
        let device = &self.gpu.device;
        let capacity = 2 * Profiler::PASSES;
        let buffer = |label: &str, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: capacity as u64 * 8,
                usage,
                mapped_at_creation: false,
            })
        };
        self.profiler = Some(Profiler {
            set: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("profile"),
                ty: wgpu::QueryType::Timestamp,
                count: capacity,
            }),
            resolved: buffer(
                "profile.resolved",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            readback: buffer(
                "profile.readback",
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            ),
            capacity,
        });
        true
    }

    /// Whether frames are being timed with GPU timestamps.
    pub fn is_profiling(&self) -> bool {
        self.profiler.is_some()
    }

    /// GPU time per stage of the last frame, in milliseconds, summed over passes of
    /// the same stage (the 32-bit path runs setup and raster twice). Waits for the frame.
    pub fn stage_times(&self) -> Result<Vec<(&'static str, f64)>, GpuError> {
        let Some(p) = &self.profiler else { return Ok(Vec::new()) };
        let bytes = self.gpu.read_buffer(&p.readback)?;
        let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(&bytes);
        let period = self.gpu.queue.get_timestamp_period() as f64;
        let mut out: Vec<(&'static str, f64)> = Vec::new();
        for (k, name) in self.profile_labels.iter().enumerate() {
            let ms = ticks[2 * k + 1].saturating_sub(ticks[2 * k]) as f64 * period / 1e6;
            match out.iter_mut().find(|(n, _)| n == name) {
                Some(slot) => slot.1 += ms,
                None => out.push((name, ms)),
            }
        }
        Ok(out)
    }

    /// Reads the output texture back as an RGBA8 image.
    pub fn read_rgba(&self) -> Result<image::RgbaImage, GpuError> {
        let target = self
            .target
            .as_ref()
            .ok_or_else(|| GpuError::Readback("no target".into()))?;
        self.gpu.read_texture_rgba8(&target.output)
    }

    /// The hardware reference path: the compute vertex pass (the user's vertex()), then a
    /// render pass: the background at the far plane, then the mesh with a depth test.
    fn render_hardware(
        &self,
        opts: &DrawOptions,
        tri_count: u32,
        vertex_count: u32,
    ) -> Result<Vec<&'static str>, GpuError> {
        let refuse = |m: &str| {
            Err(GpuError::Scope {
                what: "rendering with --raster hardware".into(),
                message: m.into(),
            })
        };
        if opts.view == View::Overdraw || opts.visibility == Visibility::Painter || opts.depth_bits > 0 {
            return refuse("the hardware path has only the z-buffer, at full depth precision, and no overdraw view");
        }
        let Some(hw) = self.hardware.as_ref() else {
            return refuse("no hardware shader set");
        };
        let (Some(bound), Some(shading), Some(target)) =
            (self.bound.as_ref(), self.shading.as_ref(), self.target.as_ref())
        else {
            return refuse("nothing to draw yet");
        };
        self.gpu.scoped("rendering a frame on the hardware path", || {
            let mut enc = self.gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("hardware"),
            });
            let (vx, vy) = linear_groups(vertex_count);
            let profiler = self.profiler.as_ref();
            let mut labels = Vec::new();
            if vx > 0 {
                let writes = profiler.and_then(|p| p.slot(&mut labels, "vertex"));
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("vertex"),
                    timestamp_writes: writes,
                });
                pass.set_pipeline(&shading.vertex);
                pass.set_bind_group(0, &bound.globals, &[]);
                pass.set_bind_group(1, &bound.shading, &[]);
                pass.dispatch_workgroups(vx, vy, 1);
            }
            {
                let writes = profiler.and_then(|p| p.render_slot(&mut labels, "raster+shade"));
                let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("hardware"),
                    timestamp_writes: writes,
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &target.output_view,
                        resolve_target: None,
                        depth_slice: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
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
                pass.set_bind_group(0, &bound.globals, &[]);
                pass.set_bind_group(1, &bound.hardware, &[]);
                pass.set_pipeline(&hw.background);
                pass.draw(0..3, 0..1);
                let cull = match opts.cull {
                    Cull::None => 0,
                    Cull::Back => 1,
                    Cull::Front => 2,
                };
                pass.set_pipeline(&hw.mesh[cull]);
                pass.draw(0..tri_count * 3, 0..1);
            }
            if let Some(p) = profiler {
                p.resolve(&mut enc, labels.len());
            }
            self.gpu.queue.submit([enc.finish()]);
            labels
        })
    }

    /// What one pixel holds, read back from the GPU alone (a few bytes, not the frame):
    /// its visibility key, its output colour, and its triangle's three vertex records.
    pub fn inspect(&self, x: u32, y: u32) -> Result<PixelInfo, GpuError> {
        let target = self
            .target
            .as_ref()
            .ok_or_else(|| GpuError::Readback("no target".into()))?;
        let mesh = self.mesh.as_ref().ok_or_else(|| GpuError::Readback("no mesh".into()))?;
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
        if id == u32::MAX || id >= mesh.triangle_count {
            return Ok(PixelInfo {
                x,
                y,
                output,
                triangle: None,
            });
        }
        let idx = self.gpu.read_copy("inspect.indices", 12, |enc, staging| {
            enc.copy_buffer_to_buffer(&mesh.indices, id as u64 * 12, staging, 0, 12);
        })?;
        let vertices: [u32; 3] = bytemuck::pod_read_unaligned(&idx);
        let rec_size = std::mem::size_of::<RtVertexRecord>() as u64;
        let mut records = [RtVertexRecord::default(); 3];
        for (k, v) in vertices.iter().enumerate() {
            let bytes = self.gpu.read_copy("inspect.vertex", rec_size, |enc, staging| {
                enc.copy_buffer_to_buffer(&mesh.vertex_out, *v as u64 * rec_size, staging, 0, rec_size);
            })?;
            records[k] = bytemuck::pod_read_unaligned(&bytes);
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
                vertices,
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

    /// Reads the visibility buffer: one `[id word, depth word]` per pixel (the u64
    /// key in little-endian order; in the overdraw view the id word is the count).
    pub fn read_visibility(&self) -> Result<Vec<[u32; 2]>, GpuError> {
        let target = self
            .target
            .as_ref()
            .ok_or_else(|| GpuError::Readback("no target".into()))?;
        let size = target.visibility.size();
        let data = self.gpu.read_copy("readback.visibility", size, |enc, staging| {
            enc.copy_buffer_to_buffer(&target.visibility, 0, staging, 0, size);
        })?;
        Ok(bytemuck::pod_collect_to_vec::<u8, [u32; 2]>(&data))
    }

    /// The work counts of the last compute frame's last raster phase.
    pub fn raster_counts(&self) -> Result<RasterCounts, GpuError> {
        let data = self.gpu.read_copy("readback.counts", 32, |enc, staging| {
            enc.copy_buffer_to_buffer(&self.counts, 0, staging, 0, 32);
        })?;
        let c: Vec<u32> = bytemuck::pod_collect_to_vec(&data);
        Ok(RasterCounts {
            large_triangles: c[0],
            tile_items: c[1],
            hiz_skipped: c[2],
            deferred: c[4],
        })
    }
}

/// What the raster phase did (see [`Renderer::raster_counts`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RasterCounts {
    /// triangles binned to tiles (the rest were walked by their setup thread)
    pub large_triangles: u32,
    /// tile items made by binning
    pub tile_items: u32,
    /// tile items skipped whole by hierarchical z
    pub hiz_skipped: u32,
    /// triangles the split setup pass left to its deferred dispatch (clipped or large)
    pub deferred: u32,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shader::compose::validate_internal;
    use naga::valid::Capabilities as C;

    /// Every built-in shader validates with the capabilities the device would have.
    #[test]
    fn internal_shaders_validate_with_naga() {
        for mode in VisibilityMode::ALL {
            let caps = if mode.needs_int64() {
                C::SHADER_INT64 | C::SHADER_INT64_ATOMIC_MIN_MAX
            } else {
                C::empty()
            };
            validate_internal(mode.name(), &raster_source(mode, false), caps).unwrap_or_else(|e| panic!("{e}"));
            let native = caps | C::SHADER_INT64;
            validate_internal(mode.name(), &raster_source(mode, true), native).unwrap_or_else(|e| panic!("{e}"));
        }
        validate_internal("util", &util_source(), C::empty()).unwrap_or_else(|e| panic!("{e}"));
    }

    /// The 64-bit path really needs the int64 capabilities (so the 32-bit path is
    /// the only one that can run without them).
    #[test]
    fn key64_needs_int64() {
        assert!(validate_internal("key64", &raster_source(VisibilityMode::Key64, false), C::empty()).is_err());
    }

    #[test]
    fn default_shader_composes() {
        let m = crate::shader::compose(&crate::UserShader::default_shader(), C::empty());
        assert!(
            m.is_ok(),
            "{}",
            crate::shader::diagnostics::render_all(&m.err().unwrap_or_default())
        );
    }

    #[test]
    fn dispatch_rows() {
        assert_eq!(linear_groups(0), (0, 0));
        assert_eq!(linear_groups(1), (1, 1));
        assert_eq!(linear_groups(65536), (1024, 1));
        assert_eq!(linear_groups(65537), (1024, 2));
    }
}
