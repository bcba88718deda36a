//! The live playground: the window, hot reload and the camera.

pub mod app;
pub mod orbit;
pub mod watch;
