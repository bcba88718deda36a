//! The user's shader: prelude, composition, validation and diagnostics.

pub mod compose;
pub mod diagnostics;
mod gather;
pub mod glsl;
mod guard;
mod ir;
pub mod lex;
pub mod limits;
pub mod motion;
pub mod panels;
pub mod params;
pub mod passes;
pub mod predeclared;
mod reserved;
pub mod source;
mod spelling;
mod syntax;
mod validate;
pub mod values;

pub use compose::{capabilities, compose, ShadingModule, Stages};
pub use diagnostics::{Diagnostic, Diagnostics, Severity};
pub use gather::{include_target, included_paths, PRELUDE_IMPORT};
pub use source::{UserShader, DEFAULT_SHADER, MAX_SOURCE_BYTES};
pub use validate::ty_to_string;
