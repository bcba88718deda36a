//! The camera of DESIGN.md: look_at_rh and perspective_rh (NDC depth 0..1).

use glam::{Mat4, Vec3};

/// A perspective camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view in degrees.
    pub fov_y_deg: f32,
    pub near: f32,
    pub far: f32,
}

/// The direction the framing camera looks from: front, a little right and above.
pub const FRAMING_DIRECTION: Vec3 = Vec3::new(0.45, 0.35, 1.0);
/// Default vertical field of view in degrees.
pub const DEFAULT_FOV: f32 = 45.0;

impl Camera {
    /// The camera turned `degrees` about its target, around its up direction (a turntable:
    /// positive turns the eye to its right, so the scene seems to turn left).
    pub fn orbited(&self, degrees: f32) -> Camera {
        if degrees == 0.0 {
            return *self;
        }
        let axis = self.up.normalize_or(Vec3::Y);
        let turn = glam::Quat::from_axis_angle(axis, degrees.to_radians());
        Camera {
            eye: self.target + turn * (self.eye - self.target),
            ..*self
        }
    }

    /// A camera that frames the bounding sphere (`centre`, `radius`) for the given aspect.
    pub fn framing(centre: Vec3, radius: f32, fov_y_deg: f32, aspect: f32) -> Camera {
        let half_v = (fov_y_deg.to_radians() * 0.5).max(1e-3);
        let half_h = (half_v.tan() * aspect.max(1e-3)).atan();
        let half = half_v.min(half_h);
        let distance = radius / half.sin() * 1.2;
        let eye = centre + FRAMING_DIRECTION.normalize() * distance;
        let (near, far) = clip_planes_for(eye, centre, radius);
        Camera {
            eye,
            target: centre,
            up: Vec3::Y,
            fov_y_deg,
            near,
            far,
        }
    }

    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye, self.target, self.up)
    }

    pub fn proj(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh(self.fov_y_deg.to_radians(), aspect, self.near, self.far)
    }
}

/// Near and far planes that hold a sphere seen from `eye`:
/// near = max((d − r)/2, r/1000), far = 2(d + r), with d the distance to the centre.
pub fn clip_planes_for(eye: Vec3, centre: Vec3, radius: f32) -> (f32, f32) {
    let d = eye.distance(centre);
    let near = ((d - radius) * 0.5).max(radius * 1e-3);
    (near, (d + radius) * 2.0)
}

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
    pub fn resolve(&self, mesh: &super::Mesh, aspect: f32) -> Camera {
        let (centre, radius) = mesh.bounding_sphere();
        let fov = self.fov_y_deg.unwrap_or(DEFAULT_FOV);
        let framed = Camera::framing(centre, radius, fov, aspect);
        let mut cam = match (self.eye, self.target) {
            (None, None) => framed,
            (eye, target) => {
                let target = target.unwrap_or(centre);
                let eye = eye.unwrap_or(target + (framed.eye - framed.target));
                let (near, far) = clip_planes_for(eye, centre, radius);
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
