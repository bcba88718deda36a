//! The live playground: its logic (playground.rs, window-free), the overlay (egui), the
//! window shell (winit), hot reload and the orbit camera.

pub mod frames;
pub mod input;
pub mod orbit;
pub mod overlay;
pub mod playground;
pub mod shell;
pub mod watch;

pub use playground::{Action, Playground, RunOptions};
pub use shell::{run, WindowError};
