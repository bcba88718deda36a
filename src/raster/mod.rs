//! The compute rasterizer. Per frame (frame.rs records it, in this order):
//!
//! clear → vertex (user code) → setup (clip, cull, small triangles; bin the large) →
//! hi-z → tiles (binned large triangles) → resolve (user code) → the screen passes
//! (user code, when the shader has them: passes.rs).
//!
//! Each stage is a `.rs` beside its `.wgsl`: vertex, setup, hiz, tiles, resolve and
//! hardware (the GPU's own rasterizer, for comparison); `util` holds the small passes
//! between them, `commands` the helpers the stages share. Without 64-bit atomics the
//! setup, hi-z and tile passes run twice: depth, then id. `cpu` is a CPU port of the
//! same rules. `renderer` holds the state a frame draws with.

pub mod bindings;
mod commands;
pub mod cpu;
mod explain;
mod frame;
mod hardware;
mod hiz;
mod inspect;
pub mod options;
mod panel_normals;
mod panels;
mod passes;
pub mod poster;
mod profiler;
mod renderer;
mod resolve;
mod resources;
mod setup;
pub mod shading;
mod tiles;
pub mod types;
mod util;
mod vertex;
pub mod visibility;
mod warm;
pub mod wgsl;

pub use commands::black_attachment;
pub use explain::{history_text, values_text, Contender, DebugShader, History, Values};
pub use frame::Listed;
pub use hardware::{check_options as check_hardware_options, HardwarePipelines};
pub use inspect::{PixelInfo, TriangleInfo};
pub use options::{
    Counter, Cull, DrawOptions, Raster, Switch, Tuning, View, Visibility, ITEM_CAPACITY, MAX_SIZE, RECORD_CAPACITY,
};
pub use panels::{panel_labels, panels};
pub use renderer::{Crop, RasterCounts, Renderer};
pub use resources::{largest_fitting, mesh_fits, target_fits};
pub use shading::{compose, HardwareBuildError, PipelineBuilder, ShadingPipelines};
pub use warm::{warm_renderer, warm_up, warm_up_on};
