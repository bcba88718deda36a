//! rastertoy: a live WGSL playground whose pixels come from a compute-shader
//! rasterizer. This library is the headless path that the window, the CLI and
//! the tests share.
//!
//! - [`session`]: what a user asks for, opened on a device: the one path every command takes;
//! - [`raster`]: the compute rasterizer, one stage per file, and its CPU reference;
//! - [`shader`]: the user's WGSL: prelude, includes, parameters, diagnostics;
//! - [`scene`]: meshes, camera, lights, textures;
//! - [`live`]: the playground window (its logic window-free) and hot reload;
//! - [`bench`]: the compute rasterizer against the GPU's own;
//! - [`input`]: every user file read through one guarded reader;
//! - [`args`]: the session arguments `run`, `render` and test cases share;
//! - [`testing`]: render tests of your own shaders against golden images;
//! - [`sequence`]: frame ranges, output names and the encoders of `render`;
//! - [`shard`]: one machine's part of a job array;
//! - [`process`]: ending the process at once, and a watchdog over a command's stages;
//! - [`memory`]: how much more memory this process may take, under every limit.

#[macro_use]
mod print_macros;

pub mod args;
pub mod bench;
pub mod gpu;
pub mod input;
pub mod live;
pub mod memory;
pub mod process;
pub mod raster;
pub mod scene;
pub mod sequence;
pub mod session;
pub mod shader;
pub mod shard;
pub mod testing;

pub use gpu::{Atomics, Gpu, GpuError};
pub use raster::{Cull, DrawOptions, Raster, Renderer, View, Visibility};
pub use scene::{frame_for, frame_lit, Camera, CameraSpec, Frame, LightSpace, Mesh};
pub use session::{PipelineCache, Session, SessionError, SessionSpec, VisibilityChoice};
pub use shader::{Diagnostic, Diagnostics, ShadingModule, UserShader};

/// Composes and validates `user` for the compute path, with naga capabilities `caps`.
pub fn compose(user: &UserShader, caps: naga::valid::Capabilities) -> Result<ShadingModule, Vec<Diagnostic>> {
    raster::compose(user, caps, Raster::Compute)
}

/// "1 triangle", "2 triangles": a count and its noun, for messages.
pub fn plural(n: u64, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}
