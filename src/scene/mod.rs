//! What is drawn: mesh, camera, lights and material.

mod builtin;
pub mod camera;
mod gltf_check;
mod gltf_file;
pub use gltf_file::is_gltf;
pub mod mesh;
pub mod obj;
pub mod texture;

pub use builtin::{builtin, BUILTINS};
pub use camera::{Camera, CameraSpec};
pub use mesh::{Mesh, MeshError, Normals};

use crate::raster::types::{Globals, Light, Material};
use glam::{Mat4, Vec3, Vec4};

/// Light and material defaults, placed relative to the mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Lighting {
    pub lights: Vec<Light>,
    pub ambient: Vec3,
    pub material: Material,
}

/// Where the default lights are placed (`--light-space`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum LightSpace {
    /// beside the camera, wherever it is: they move with it (a headlamp)
    #[default]
    Camera,
    /// fixed around the mesh, as seen from the default framing direction, wherever the
    /// camera is: moving it (--eye, --orbit, dragging) changes the view, not the lighting
    World,
}

impl Lighting {
    /// The default lights for `camera` in `space`: placed around the camera, or around
    /// the mesh (`centre`, `radius`) from the framing direction whatever the camera.
    pub fn in_space(space: LightSpace, camera: &Camera, centre: Vec3, radius: f32) -> Lighting {
        match space {
            LightSpace::Camera => Lighting::default_for(camera, centre, radius),
            LightSpace::World => {
                let anchor = Camera::framing(centre, radius, camera::DEFAULT_FOV, 1.0);
                Lighting::default_for(&anchor, centre, radius)
            }
        }
    }

    /// A warm key light above right of the camera and a cool fill light on the left,
    /// each with I = colour·strength·r², so that I/r² ≈ strength at the mesh centre.
    pub fn default_for(camera: &Camera, centre: Vec3, radius: f32) -> Lighting {
        let fwd = (camera.target - camera.eye).normalize_or(Vec3::NEG_Z);
        let right = fwd.cross(camera.up).normalize_or(Vec3::X);
        let up = right.cross(fwd);
        let dist = camera.eye.distance(centre).max(radius);
        let light = |offset: Vec3, color: Vec3, strength: f32| {
            let position = centre + offset * dist;
            let r2 = position.distance_squared(centre);
            Light {
                position: position.extend(1.0).into(),
                intensity: (color * strength * r2).extend(0.0).into(),
            }
        };
        Lighting {
            lights: vec![
                light(-fwd + right * 0.8 + up * 1.0, Vec3::new(1.0, 0.96, 0.9), 1.0),
                light(-fwd * 0.5 - right * 1.0 + up * 0.2, Vec3::new(0.55, 0.65, 1.0), 0.35),
            ],
            ambient: Vec3::splat(1.0),
            material: Material {
                ka: [0.08, 0.08, 0.1, 0.0],
                kd: [0.8, 0.55, 0.35, 0.0],
                ks: [0.5, 0.5, 0.5, 0.0],
                shininess: 64.0,
                _pad: [0.0; 3],
            },
        }
    }
}

/// Everything a frame needs besides the mesh and the shader.
#[derive(Clone, Debug)]
pub struct Frame {
    pub camera: Camera,
    pub lighting: Lighting,
    pub time: f32,
    pub delta: f32,
    pub frame: u32,
    pub mouse: Vec4,
    pub date: Vec4,
    pub filter: Filter,
    /// Shadertoy's keyboard: 256-bit rows down, pressed this frame, toggled (all up headless)
    pub keys: [u32; 24],
}

/// The texture filter `sample_filtered` uses (`globals.texture_filter`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Filter {
    /// the nearest texel
    Nearest = 0,
    /// the four nearest texels, blended
    #[default]
    Bilinear = 1,
    /// Catmull-Rom over the 4×4 nearest texels
    Bicubic = 2,
    /// mipmapped, by the GPU's sampler
    Trilinear = 3,
}

impl Frame {
    pub fn globals(&self, width: u32, height: u32) -> Globals {
        let aspect = width as f32 / height.max(1) as f32;
        let view = self.camera.view();
        let proj = self.camera.proj(aspect);
        let view_proj = proj * view;
        let model = Mat4::IDENTITY;
        let mut lights = [Light::default(); 4];
        for (slot, l) in lights.iter_mut().zip(&self.lighting.lights) {
            *slot = *l;
        }
        Globals {
            view: view.to_cols_array_2d(),
            proj: proj.to_cols_array_2d(),
            view_proj: view_proj.to_cols_array_2d(),
            inv_view_proj: view_proj.inverse().to_cols_array_2d(),
            model: model.to_cols_array_2d(),
            normal_matrix: model.inverse().transpose().to_cols_array_2d(),
            eye: self.camera.eye.extend(1.0).into(),
            mouse: self.mouse.into(),
            date: self.date.into(),
            resolution: [width as f32, height as f32],
            time: self.time,
            delta: self.delta,
            frame: self.frame,
            near: self.camera.near,
            far: self.camera.far,
            light_count: self.lighting.lights.len().min(4) as u32,
            ambient: self.lighting.ambient.extend(0.0).into(),
            lights,
            material: self.lighting.material,
            texture_size: [[0.0; 4]; 4],
            texture_filter: self.filter as u32,
            panel: 0,
            panel_count: 1,
            _pad0: 0,
            _keys: bytemuck::cast(self.keys),
        }
    }
}

/// A frame at time `time` for `camera`, with default lights for `mesh` beside the camera.
pub fn frame_for(mesh: &Mesh, camera: Camera, time: f32) -> Frame {
    frame_lit(mesh, camera, time, LightSpace::Camera)
}

/// [`frame_for`], with the default lights placed in `space`.
pub fn frame_lit(mesh: &Mesh, camera: Camera, time: f32, space: LightSpace) -> Frame {
    let (centre, radius) = mesh.bounding_sphere();
    Frame {
        lighting: Lighting::in_space(space, &camera, centre, radius),
        camera,
        time,
        delta: 0.0,
        frame: 0,
        mouse: Vec4::ZERO,
        date: Vec4::ZERO,
        filter: Filter::default(),
        keys: [0; 24],
    }
}
