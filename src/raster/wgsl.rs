//! The WGSL of the rasterizer and how its modules are assembled. WGSL has no imports,
//! so a module is its named files in order, after the constants generated from Rust
//! (`options::wgsl_constants`).
//!
//! - the raster module (one per visibility mode and wide arithmetic): setup, hi-z, tiles;
//! - the util module: the clear, the indirect arguments, the bench's memory floor;
//! - the stages that follow a user's shader: vertex and resolve (compute path), or the
//!   render pipeline of the hardware path.

use super::options::{wgsl_constants, wgsl_view_switch, Raster};
use super::visibility::KeyMode;
use crate::shader::compose::Stages;

/// GPU structs shared by every module (twins in types.rs).
pub const TYPES: &str = include_str!("types.wgsl");
/// Exact 64-bit integers on u32 pairs, and the same functions on native i64.
pub const WIDE: &str = include_str!("wide.wgsl");
pub const WIDE_NATIVE: &str = include_str!("wide_native.wgsl");
/// Shared by setup and tiles: the triangle record, edge functions, emit, tile coverage.
pub const COVERAGE: &str = include_str!("coverage.wgsl");
pub const RASTER_BINDINGS: &str = include_str!("raster_bindings.wgsl");
/// The inspector's pixel history in the raster module, or nothing.
pub const PROBE_ON: &str = include_str!("probe_on.wgsl");
pub const PROBE_OFF: &str = include_str!("probe_off.wgsl");
pub const SETUP: &str = include_str!("setup.wgsl");
pub const HIZ: &str = include_str!("hiz.wgsl");
pub const TILES: &str = include_str!("tiles.wgsl");
pub const UTIL_BINDINGS: &str = include_str!("util_bindings.wgsl");
pub const CLEAR: &str = include_str!("clear.wgsl");
pub const DISPATCH: &str = include_str!("dispatch.wgsl");
pub const FLOOR: &str = include_str!("floor.wgsl");
pub const SHADING_BINDINGS: &str = include_str!("shading_bindings.wgsl");
pub const VERTEX: &str = include_str!("vertex.wgsl");
/// Shared by resolve and hardware: a pixel's Fragment from its triangle.
pub const FRAGMENT_INPUT: &str = include_str!("fragment_input.wgsl");
pub const VIEWS: &str = include_str!("views.wgsl");
pub const RESOLVE: &str = include_str!("resolve.wgsl");
pub const HARDWARE_BINDINGS: &str = include_str!("hardware_bindings.wgsl");
pub const HARDWARE: &str = include_str!("hardware.wgsl");
/// The screen passes' API and bindings (group 2), in both paths' modules: a file that
/// defines passes composes for either, and runs them on the compute path.
pub const PASSES: &str = include_str!("passes.wgsl");
/// The inspector's debug render: the recording helpers and its two entry points.
pub const DEBUG: &str = include_str!("debug.wgsl");

/// The raster module for one visibility mode. `native64` takes the wide (64-bit) edge
/// arithmetic on native i64 (SHADER_INT64), else on the exact vec2<u32> emulation.
/// `probe`: the inspector's pixel history is recorded (in the first pass of the 32-bit
/// path only: the second sees the same fragments again).
pub fn raster_module(mode: KeyMode, native64: bool, probe: bool) -> String {
    let wide = if native64 { WIDE_NATIVE } else { WIDE };
    let probe = if probe && mode.probes() { PROBE_ON } else { PROBE_OFF };
    [
        &wgsl_constants(),
        TYPES,
        RASTER_BINDINGS,
        wide,
        mode.snippet(),
        probe,
        COVERAGE,
        SETUP,
        HIZ,
        TILES,
    ]
    .join("\n")
}

/// The clear, the indirect-argument kernels and the memory floor.
pub fn util_module() -> String {
    [&wgsl_constants(), TYPES, UTIL_BINDINGS, CLEAR, DISPATCH, FLOOR].join("\n")
}

/// rastertoy's code after a user's shader, for the compute path (vertex and resolve
/// passes) or the hardware path (a render pipeline; needs primitive_index).
pub fn stages(raster: Raster) -> Stages {
    let common = [wgsl_constants().as_str(), TYPES].join("\n");
    match raster {
        Raster::Compute => Stages {
            directives: String::new(),
            code: [
                common.as_str(),
                SHADING_BINDINGS,
                VERTEX,
                FRAGMENT_INPUT,
                &wgsl_view_switch(),
                VIEWS,
                RESOLVE,
                PASSES,
            ]
            .join("\n"),
            pass_entries: true,
            debug: false,
        },
        Raster::Hardware => Stages {
            directives: "enable primitive_index;".into(),
            code: [
                common.as_str(),
                HARDWARE_BINDINGS,
                FRAGMENT_INPUT,
                &wgsl_view_switch(),
                VIEWS,
                HARDWARE,
                PASSES,
            ]
            .join("\n"),
            pass_entries: false,
            debug: false,
        },
    }
}

/// The compute path's stages with the inspector's debug render first (its recording
/// helpers must precede the user's functions in naga's arena, and naga places each
/// declaration after what it needs, in the order of the source otherwise).
pub fn debug_stages() -> Stages {
    let mut s = stages(Raster::Compute);
    let debug = DEBUG.replace("RT_DEBUG_HELPERS", &crate::shader::values::helpers_wgsl());
    s.code = [debug.as_str(), s.code.as_str()].join("\n");
    s.debug = true;
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shader::compose::validate_internal;
    use naga::valid::Capabilities as C;

    /// Every built-in module validates with the capabilities the device would have.
    #[test]
    fn internal_shaders_validate_with_naga() {
        for mode in KeyMode::ALL {
            let caps = if mode.needs_int64() {
                C::SHADER_INT64 | C::SHADER_INT64_ATOMIC_MIN_MAX
            } else {
                C::empty()
            };
            for probe in [false, true] {
                let name = format!("{}{}", mode.name(), if probe { " (probed)" } else { "" });
                validate_internal(&name, &raster_module(mode, false, probe), caps).unwrap_or_else(|e| panic!("{e}"));
                let native = caps | C::SHADER_INT64;
                validate_internal(&name, &raster_module(mode, true, probe), native).unwrap_or_else(|e| panic!("{e}"));
            }
        }
        validate_internal("util", &util_module(), C::empty()).unwrap_or_else(|e| panic!("{e}"));
    }

    /// The 64-bit path really needs the int64 capabilities (so the 32-bit path is the
    /// only one that can run without them).
    #[test]
    fn key64_needs_int64() {
        assert!(validate_internal("key64", &raster_module(KeyMode::Key64, false, false), C::empty()).is_err());
    }
}
