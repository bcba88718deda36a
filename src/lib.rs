//! rastertoy: a live WGSL playground whose pixels come from a compute-shader
//! rasterizer. This library is the headless path that the window, the CLI and
//! the tests share.

pub mod bench;
pub mod gpu;
pub mod live;
pub mod raster;
pub mod scene;
pub mod shader;

pub use gpu::{Atomics, Gpu, GpuError};
pub use raster::{Cull, DrawOptions, Renderer, View, Visibility};
pub use scene::{Camera, Frame, Mesh};
pub use shader::{compose, Diagnostic, ShadingModule, UserShader};

use glam::{Vec3, Vec4};

/// How the camera is given: nothing (frame the mesh) or explicit parts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CameraSpec {
    pub eye: Option<Vec3>,
    pub target: Option<Vec3>,
    pub up: Option<Vec3>,
    pub fov_y_deg: Option<f32>,
    pub near: Option<f32>,
    pub far: Option<f32>,
}

impl CameraSpec {
    /// The camera for `mesh` at `aspect`. With no eye and no target the camera frames
    /// the bounding sphere; with either given, nothing is re-framed: a missing
    /// target is the sphere's centre, a missing eye sits at the framing distance
    /// from the target. Near and far default to planes that hold the sphere.
    pub fn resolve(&self, mesh: &Mesh, aspect: f32) -> Camera {
        let (centre, radius) = mesh.bounding_sphere();
        let fov = self.fov_y_deg.unwrap_or(scene::camera::DEFAULT_FOV);
        let framed = Camera::framing(centre, radius, fov, aspect);
        let mut cam = match (self.eye, self.target) {
            (None, None) => framed,
            (eye, target) => {
                let target = target.unwrap_or(centre);
                let eye = eye.unwrap_or(target + (framed.eye - framed.target));
                let (near, far) = scene::camera::depth_range(eye, centre, radius);
                Camera {
                    eye,
                    target,
                    up: Vec3::Y,
                    fov_y_deg: fov,
                    near,
                    far,
                }
            }
        };
        if let Some(up) = self.up {
            cam.up = up;
        }
        if let Some(n) = self.near {
            cam.near = n;
        }
        if let Some(f) = self.far {
            cam.far = f;
        }
        cam
    }
}

/// Puts the user's inputs on a renderer: textures (`--tex0..3` specs) and parameter
/// assignments (`--set name=value`) over the shader's defaults. Returns the values.
pub fn apply_inputs(
    renderer: &mut Renderer,
    module: &ShadingModule,
    textures: &[Option<String>; 4],
    sets: &[String],
) -> anyhow::Result<Vec<[f32; 4]>> {
    for (slot, spec) in textures.iter().enumerate() {
        if let Some(spec) = spec {
            renderer.set_texture(slot, &scene::texture::TextureData::load(spec)?)?;
        }
    }
    let mut values = module.params.defaults();
    for s in sets {
        module.params.set(&mut values, s).map_err(|e| anyhow::anyhow!(e))?;
    }
    renderer.set_param_bytes(&module.params.bytes(&values))?;
    Ok(values)
}

/// A frame at time `time` for `camera`, with default lights for `mesh`.
pub fn frame_for(mesh: &Mesh, camera: Camera, time: f32) -> Frame {
    let (centre, radius) = mesh.bounding_sphere();
    Frame {
        lighting: scene::Lighting::default_for(&camera, centre, radius),
        camera,
        time,
        delta: 0.0,
        frame: 0,
        mouse: Vec4::ZERO,
        date: Vec4::ZERO,
        filter: scene::Filter::default(),
    }
}
