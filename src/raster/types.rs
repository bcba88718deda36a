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
    pub visibility: u32,
    pub depth_bits: u32,
    pub tuning: u32,
    pub resolve_base: u32,
    pub depth_near: f32,
    pub depth_far: f32,
    pub tri_base: u32,
    pub crop_x: u32,
    pub crop_y: u32,
    pub full_width: u32,
    pub full_height: u32,
    pub touched_base: u32,
    pub output_pitch: u32,
    pub _pad0: u32,
    pub _pad1: u32,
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
    /// xyz world position, w = u
    pub world_u: [f32; 4],
    /// xyz normal, w = v
    pub normal_v: [f32; 4],
    pub color: [f32; 4],
}

/// `Light` in the prelude.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Light {
    pub position: [f32; 4],
    pub intensity: [f32; 4],
}

/// `Material` in the prelude.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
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
    pub texture_size: [[f32; 4]; 4],
    pub texture_filter: u32,
    pub panel: u32,
    pub panel_count: u32,
    pub _pad0: u32,
    /// the keyboard: rows down, pressed, toggled of 256 bits (`Frame::keys`)
    pub _keys: [[u32; 4]; 6],
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    /// (name, size, [(member, offset)]) of a struct as naga lays it out.
    fn wgsl_layout(source: &str, name: &str) -> (u32, Vec<(String, u32)>) {
        let module = naga::front::wgsl::parse_str(source).expect("parse");
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).expect("layout");
        let (handle, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .expect("struct");
        match &ty.inner {
            naga::TypeInner::Struct { members, span } => {
                let _ = handle;
                (
                    *span,
                    members
                        .iter()
                        .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                        .collect(),
                )
            }
            _ => panic!("{name} is not a struct"),
        }
    }

    macro_rules! check {
        ($src:expr, $ty:ty, $name:literal, [$($field:ident),*]) => {{
            let (size, members) = wgsl_layout($src, $name);
            assert_eq!(size as usize, size_of::<$ty>(), "size of {}", $name);
            let rust = vec![$((stringify!($field).to_string(), offset_of!($ty, $field) as u32)),*];
            assert_eq!(members, rust, "members of {}", $name);
        }};
    }

    #[test]
    fn gpu_layouts_match_wgsl() {
        let types = include_str!("types.wgsl");
        check!(
            types,
            RtParams,
            "RtParams",
            [
                width,
                height,
                triangle_count,
                vertex_count,
                cull,
                view,
                record_capacity,
                item_capacity,
                small_area,
                visibility,
                depth_bits,
                tuning,
                resolve_base,
                depth_near,
                depth_far,
                tri_base,
                crop_x,
                crop_y,
                full_width,
                full_height,
                touched_base,
                output_pitch,
                _pad0,
                _pad1
            ]
        );
        check!(types, RtVertexIn, "RtVertexIn", [position, normal, uv, color]);
        check!(
            types,
            RtVertexRecord,
            "RtVertexRecord",
            [clip, world_u, normal_v, color]
        );
        let prelude = include_str!("../shader/prelude.wgsl");
        check!(prelude, Light, "Light", [position, intensity]);
        let (size, m) = wgsl_layout(prelude, "Material");
        assert_eq!(size as usize, size_of::<Material>());
        assert_eq!(m[3], ("shininess".to_string(), offset_of!(Material, shininess) as u32));
        check!(
            prelude,
            Globals,
            "Globals",
            [
                view,
                proj,
                view_proj,
                inv_view_proj,
                model,
                normal_matrix,
                eye,
                mouse,
                date,
                resolution,
                time,
                delta,
                frame,
                near,
                far,
                light_count,
                ambient,
                lights,
                material,
                texture_size,
                texture_filter,
                panel,
                panel_count,
                _keys
            ]
        );
    }
}
