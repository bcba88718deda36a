//! When the window draws: what a picture is drawn from, whether a frame is due, and
//! what an abandoned frame gives back (its number, and while paused its step).

use super::{Controls, Playground};
use crate::scene::Camera;
use crate::Frame;

/// What the picture is drawn from: the controls (the overlay's visibility and the pause
/// aside), the camera, the shader's mouse and keyboard, the window's size.
#[derive(Clone, Debug, PartialEq)]
pub struct PictureKey {
    controls: Controls,
    camera: Camera,
    mouse: glam::Vec4,
    keys: [u32; 24],
    size: (u32, u32),
}

impl Playground {
    /// What the picture is drawn from ([`PictureKey`]). A frame is due when it changes
    /// ([`Playground::wants_frame`]), and one in flight is dropped for a new one.
    pub fn picture_key(&self, size: (u32, u32)) -> PictureKey {
        PictureKey {
            controls: Controls {
                overlay: false,
                paused: false,
                ..self.controls.clone()
            },
            camera: self.orbit.camera(),
            mouse: self.mouse.uniform(),
            keys: self.keys.bits(),
            size,
        }
    }

    /// Whether a new frame should begin for a window of `size`: the shader's picture
    /// moves by itself ([`crate::ShadingModule::moves`], or `--orbit` turns the camera)
    /// and time runs, a step was asked for, a reload or a reset happened, or the
    /// picture's inputs changed since the last frame. An idle window draws nothing.
    pub fn wants_frame(&self, size: (u32, u32)) -> bool {
        self.redraw
            || self.step.is_some()
            || ((self.session.module.moves || self.opts.spec.orbit != 0.0) && !self.controls.paused)
            || self.drawn.as_ref() != Some(&self.picture_key(size))
    }

    /// How many frames have advanced the state (`globals.frame` of the next one that does).
    pub fn frame_number(&self) -> u64 {
        self.frame
    }

    /// Asks for a new frame even if nothing it is drawn from changed (a script that wants
    /// the GPU at work, a test that compares two frames).
    pub fn request_frame(&mut self) {
        self.redraw = true;
    }

    /// Whether the window's picture is still: no frame in flight, and none due.
    pub fn is_still(&self, size: (u32, u32)) -> bool {
        self.flight.is_idle() && !self.wants_frame(size)
    }

    /// A frame was ended before it was complete (a newer shader, a moved camera): its
    /// number is the next's (`advancing`: it took one), and while paused, so is its step
    /// (a → whose frame a key's release ended still steps).
    pub(in crate::live) fn frame_abandoned(&mut self, frame: &Frame, advancing: bool) {
        if advancing {
            self.frame = self.frame.saturating_sub(1);
        }
        if self.controls.paused && frame.delta != 0.0 {
            self.time -= frame.delta;
            self.step = Some(self.step.unwrap_or(0.0) + frame.delta);
        }
    }
}
