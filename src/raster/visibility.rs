//! How the visibility buffer is written: the z-buffer as one 64-bit atomicMin of
//! (depth | id), its 32-bit twin in two passes, the overdraw count and the painter's
//! algorithm. Each is a WGSL snippet (`visibility_*.wgsl`) defining `vis_write`,
//! spliced into the raster module.

use super::options::{DrawOptions, Visibility};

/// One way of writing the visibility buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KeyMode {
    /// One 64-bit atomicMin of (depth << 32 | id).
    Key64,
    /// 32-bit path, pass 1: nearest depth.
    Depth,
    /// 32-bit path, pass 2: smallest id at that depth.
    Id,
    /// Overdraw: fragments per pixel, no depth test.
    Count,
    /// Painter's algorithm: one 64-bit atomicMax of the painting rank.
    Painter64,
    /// Painter, 32-bit path, pass 1: the highest rank.
    PainterOrder,
    /// Painter, 32-bit path, pass 2: the largest id at that rank.
    PainterId,
}

impl KeyMode {
    pub const ALL: [KeyMode; 7] = [
        KeyMode::Key64,
        KeyMode::Depth,
        KeyMode::Id,
        KeyMode::Count,
        KeyMode::Painter64,
        KeyMode::PainterOrder,
        KeyMode::PainterId,
    ];

    /// The WGSL that defines `vis_write(pixel, depth_or_order, tri)` and binding 3.
    pub fn snippet(self) -> &'static str {
        match self {
            KeyMode::Key64 => include_str!("visibility_64.wgsl"),
            KeyMode::Depth => include_str!("visibility_depth.wgsl"),
            KeyMode::Id => include_str!("visibility_id.wgsl"),
            KeyMode::Count => include_str!("visibility_count.wgsl"),
            KeyMode::Painter64 => include_str!("visibility_painter64.wgsl"),
            KeyMode::PainterOrder => include_str!("visibility_painter_order.wgsl"),
            KeyMode::PainterId => include_str!("visibility_painter_id.wgsl"),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            KeyMode::Key64 => "key64",
            KeyMode::Depth => "depth",
            KeyMode::Id => "id",
            KeyMode::Count => "count",
            KeyMode::Painter64 => "painter64",
            KeyMode::PainterOrder => "painter_order",
            KeyMode::PainterId => "painter_id",
        }
    }

    /// Whether the inspector's history probes this mode's fragments: the second pass of
    /// the 32-bit path draws the same fragments again, and is not probed.
    pub fn probes(self) -> bool {
        !matches!(self, KeyMode::Id | KeyMode::PainterId)
    }

    /// Whether this mode needs 64-bit atomics.
    pub fn needs_int64(self) -> bool {
        matches!(self, KeyMode::Key64 | KeyMode::Painter64)
    }

    /// The visibility buffer starts at zero (else at u64::MAX).
    pub fn clears_to_zero(self) -> bool {
        matches!(self, KeyMode::Count | KeyMode::Painter64 | KeyMode::PainterOrder)
    }

    /// The raster phases a frame runs for `opts`: one, or two on the 32-bit path.
    pub fn phases(opts: &DrawOptions, atomics64: bool) -> &'static [KeyMode] {
        match (opts.view.counts_fragments(), opts.visibility, atomics64) {
            (true, _, _) => &[KeyMode::Count],
            (false, Visibility::ZBuffer, true) => &[KeyMode::Key64],
            (false, Visibility::ZBuffer, false) => &[KeyMode::Depth, KeyMode::Id],
            (false, Visibility::Painter, true) => &[KeyMode::Painter64],
            (false, Visibility::Painter, false) => &[KeyMode::PainterOrder, KeyMode::PainterId],
        }
    }
}
