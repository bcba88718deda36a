//! Rust twins of the GPU structs in `types.wgsl` and `prelude.wgsl`. The test
//! `gpu_layouts_match_wgsl` checks sizes and offsets against naga's reflection.

use bytemuck::{Pod, Zeroable};

/// `RtParams`: the rasterizer's own uniform.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct RtParams {
    pub width: u32,
    pub height: u32,
    pub triangle_count: u32,
    pub vertex_count: u32,
    pub cull: u32,
    pub view: u32,
    pub record_capacity: u32,
    pub item_capacity: u32,
    pub small_area: u32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
}

/// `RtVertexIn`: one mesh vertex as uploaded.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct RtVertexIn {
    pub position: [f32; 4],
    pub normal: [f32; 4],
    pub uv: [f32; 4],
    pub color: [f32; 4],
}

/// `RtVertexRecord`: the vertex pass's output, read by setup and resolve.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct RtVertexRecord {
    pub clip: [f32; 4],
    pub world_position: [f32; 4],
    pub normal: [f32; 4],
    pub uv: [f32; 4],
    pub color: [f32; 4],
}

/// `Light` in the prelude.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct Light {
    pub position: [f32; 4],
    pub intensity: [f32; 4],
}

/// `Material` in the prelude.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct Material {
    pub ka: [f32; 4],
    pub kd: [f32; 4],
    pub ks: [f32; 4],
    pub shininess: f32,
    pub _pad: [f32; 3],
}

/// `Globals` in the prelude: what the user's shader sees as `globals`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct Globals {
    pub view: [[f32; 4]; 4],
    pub proj: [[f32; 4]; 4],
    pub view_proj: [[f32; 4]; 4],
    pub inv_view_proj: [[f32; 4]; 4],
    pub model: [[f32; 4]; 4],
    pub normal_matrix: [[f32; 4]; 4],
    pub eye: [f32; 4],
    pub mouse: [f32; 4],
    pub date: [f32; 4],
    pub resolution: [f32; 2],
    pub time: f32,
    pub delta: f32,
    pub frame: u32,
    pub near: f32,
    pub far: f32,
    pub light_count: u32,
    pub ambient: [f32; 4],
    pub lights: [Light; 4],
    pub material: Material,
}

/// Words per large-triangle record (`RECORD_WORDS` in common.wgsl).
pub const RECORD_WORDS: u64 = 16;
/// Side of a binning tile in pixels (`TILE` in common.wgsl).
pub const TILE: u32 = 16;
/// Threads per dispatch row (`RT_DISPATCH_ROW` in types.wgsl).
pub const DISPATCH_ROW: u32 = 65536;
