//! The window's camera: orbit around a target, pan, zoom.

use crate::scene::camera::clip_planes_for;
use crate::scene::Camera;
use glam::{Vec2, Vec3};

/// Spherical coordinates around `target`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub target: Vec3,
    pub distance: f32,
    /// radians around +y
    pub yaw: f32,
    /// radians above the horizon
    pub pitch: f32,
    pub fov_y_deg: f32,
    pub up: Vec3,
    /// fixed near/far from the command line, else from the bounding sphere
    pub near_far: Option<(f32, f32)>,
    pub centre: Vec3,
    pub radius: f32,
    /// the camera it was made from, shown exactly until the user moves it (so that
    /// the window's first frame is bit-identical to `render`)
    pub exact: Option<Camera>,
}

impl Orbit {
    pub fn from_camera(c: &Camera, centre: Vec3, radius: f32, fixed_depth: bool) -> Orbit {
        let d = c.eye - c.target;
        let distance = d.length().max(1e-4);
        Orbit {
            target: c.target,
            distance,
            yaw: d.x.atan2(d.z),
            pitch: (d.y / distance).clamp(-1.0, 1.0).asin(),
            fov_y_deg: c.fov_y_deg,
            up: c.up,
            near_far: fixed_depth.then_some((c.near, c.far)),
            centre,
            radius,
            exact: Some(*c),
        }
    }

    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + Vec3::new(sy * cp, sp, cy * cp) * self.distance
    }

    pub fn camera(&self) -> Camera {
        if let Some(c) = self.exact {
            return c;
        }
        let eye = self.eye();
        let (near, far) = self
            .near_far
            .unwrap_or_else(|| clip_planes_for(eye, self.centre, self.radius));
        Camera {
            eye,
            target: self.target,
            up: self.up,
            fov_y_deg: self.fov_y_deg,
            near,
            far,
        }
    }

    /// Left drag: `delta` in pixels over a view `height` pixels tall.
    pub fn rotate(&mut self, delta: Vec2, height: f32) {
        self.exact = None;
        let k = std::f32::consts::PI / height.max(1.0);
        self.yaw -= delta.x * k;
        self.pitch = (self.pitch + delta.y * k).clamp(-1.55, 1.55);
    }

    /// Right or middle drag: the target follows the cursor in the view plane.
    pub fn pan(&mut self, delta: Vec2, height: f32) {
        let cam = self.camera();
        self.exact = None;
        let fwd = (cam.target - cam.eye).normalize_or(Vec3::NEG_Z);
        let right = fwd.cross(self.up).normalize_or(Vec3::X);
        let up = right.cross(fwd);
        let per_pixel = 2.0 * self.distance * (self.fov_y_deg.to_radians() * 0.5).tan() / height.max(1.0);
        self.target += (-right * delta.x + up * delta.y) * per_pixel;
    }

    /// Wheel: `steps` > 0 zooms in.
    pub fn zoom(&mut self, steps: f32) {
        self.exact = None;
        self.distance = (self.distance * 0.9f32.powf(steps)).clamp(self.radius * 1e-3, self.radius * 1e3);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_a_camera() {
        let c = Camera {
            eye: Vec3::new(1.0, 2.0, 3.0),
            target: Vec3::new(0.5, 0.0, 0.0),
            up: Vec3::Y,
            fov_y_deg: 45.0,
            near: 0.1,
            far: 10.0,
        };
        let o = Orbit::from_camera(&c, Vec3::ZERO, 1.0, true);
        assert!(o.eye().distance(c.eye) < 1e-5);
        assert_eq!(o.camera().near, 0.1);
    }

    #[test]
    fn zoom_and_pan_move_the_eye() {
        let c = Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_deg: 45.0,
            near: 0.1,
            far: 10.0,
        };
        let mut o = Orbit::from_camera(&c, Vec3::ZERO, 1.0, false);
        o.zoom(1.0);
        assert!((o.distance - 4.5).abs() < 1e-5);
        o.pan(Vec2::new(-100.0, 0.0), 100.0);
        assert!(o.target.x > 0.0, "dragging left moves the view right: {:?}", o.target);
    }
}
