//! The user's shader: prelude, composition, validation and diagnostics.

pub mod compose;
pub mod diagnostics;
pub mod params;

pub use compose::{compose, ShadingModule, UserShader};
pub use diagnostics::{Diagnostic, Severity};
