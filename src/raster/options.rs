//! The draw vocabulary: what a frame is asked to show, and the codes that carry it into
//! WGSL. Every code the shaders compare against is generated here (`wgsl_constants`),
//! so that Rust and WGSL cannot disagree on one.

use clap::ValueEnum;

/// Face culling, with counter-clockwise (seen from the camera) as the front.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, ValueEnum)]
pub enum Cull {
    /// draw every face
    #[default]
    None,
    /// drop faces that are clockwise as seen
    Back,
    /// drop faces that are counter-clockwise as seen
    Front,
}

/// What the resolve pass writes. Each variant but `Overdraw` is drawn by the WGSL
/// function `rt_view_<name>(f: Fragment, shaded: vec4<f32>) -> vec4<f32>` in
/// `views.wgsl` (name as on the command line, `-` as `_`); the switch over them is
/// generated from this enum.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, ValueEnum)]
pub enum View {
    /// your fragment()
    #[default]
    Shaded,
    /// linear depth over the distances the mesh spans (near black, far white)
    Depth,
    /// normalised interpolated normal n as n·0.5+0.5
    Normal,
    /// (u, v, 0)
    Uv,
    /// perspective-correct (α, β, γ) as RGB
    Barycentric,
    /// RGB = (id+1) as a 24-bit big-endian number, black background
    TriangleId,
    /// fragments per pixel (no depth test) as a heatmap: 1 blue, 3 green, 8 or more red
    Overdraw,
    /// your fragment() with the triangle edges drawn over it
    Wireframe,
    /// the light alone: Blinn-Phong with a white diffuse albedo,
    /// ka·Ia + Σ (I/r²)(max(0, n·l) + ks·max(0, n·h)^p)
    Light,
    /// where your fragment() returns NaN (magenta) or an infinity (cyan), over a dim grey
    /// of the rest
    Nan,
}

impl View {
    /// Every view, in command-line order.
    pub fn all() -> &'static [View] {
        View::value_variants()
    }

    /// The name as the command line spells it (`triangle-id`).
    pub fn name(self) -> String {
        cli_name(self)
    }

    /// The code in `RtParams.view`.
    pub fn code(self) -> u32 {
        self as u32
    }

    /// The view of a code.
    pub fn from_code(code: u32) -> Option<View> {
        View::all().iter().copied().find(|v| v.code() == code)
    }

    /// Whether the view calls the user's fragment() (and background() for empty pixels;
    /// the other views have a black background).
    pub fn shades(self) -> bool {
        matches!(self, View::Shaded | View::Wireframe | View::Nan)
    }

    /// The overdraw view counts fragments instead of keeping the nearest.
    pub fn counts_fragments(self) -> bool {
        self == View::Overdraw
    }

    fn wgsl_function(self) -> String {
        format!("rt_view_{}", self.name().replace('-', "_"))
    }
}

/// Which visible-surface algorithm decides each pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, ValueEnum)]
pub enum Visibility {
    /// the z-buffer: the nearest fragment wins
    #[default]
    #[value(name = "zbuffer")]
    ZBuffer,
    /// the painter's algorithm: back to front by centroid depth, no depth test
    Painter,
}

impl Visibility {
    pub fn code(self) -> u32 {
        self as u32
    }
}

/// Which rasterizer draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, ValueEnum)]
pub enum Raster {
    /// rastertoy's compute-shader rasterizer
    #[default]
    Compute,
    /// the GPU's fixed-function rasterizer and depth buffer (a render pipeline running
    /// the same fragment()), for comparison
    Hardware,
}

/// An optimisation of the compute path. Each can be switched off (`Tuning`) so that
/// the bench can measure it; none may change a visibility key.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Switch {
    /// bin a large triangle only to the tiles its edges reach (else its whole bounding box)
    TileCull,
    /// read the visibility key before the atomic, and skip it when nearer is there
    EarlyOut,
    /// step edge functions along tile rows with adds, not per-pixel multiplies
    RowWalk,
    /// hierarchical z: a triangle that covers a whole tile bounds the tile's depth while
    /// binning; the tile pass then skips the items that lie behind that bound
    Hiz,
    /// 64-bit edge arithmetic on native i64 where the adapter has SHADER_INT64 (else,
    /// and always without it, on the exact u32-pair emulation of wide.wgsl)
    NativeWide,
    /// the resolve shades only the 8×8 tiles that hold a covered pixel, and writes the
    /// background of the others in a cheap pass (lavapipe runs every branch masked,
    /// so a full-screen resolve pays for fragment() at every background pixel)
    ResolveSkip,
    /// the setup pass walks the small triangles that need no clipping and lists the
    /// others for a second dispatch, which alone holds the clipper and the binning
    SplitSetup,
    /// the raster marks the 16×16 tiles it draws into, and the resolve writes the
    /// background of an unmarked tile without reading its keys
    TouchedTiles,
}

impl Switch {
    pub const ALL: [Switch; 8] = [
        Switch::TileCull,
        Switch::EarlyOut,
        Switch::RowWalk,
        Switch::Hiz,
        Switch::NativeWide,
        Switch::ResolveSkip,
        Switch::SplitSetup,
        Switch::TouchedTiles,
    ];

    /// A short name, as the bench's ablation prints it.
    pub fn name(self) -> &'static str {
        match self {
            Switch::TileCull => "tile cull",
            Switch::EarlyOut => "early-out",
            Switch::RowWalk => "row walk",
            Switch::Hiz => "hi-z",
            Switch::NativeWide => "native i64",
            Switch::ResolveSkip => "resolve skip",
            Switch::SplitSetup => "split setup",
            Switch::TouchedTiles => "touched tiles",
        }
    }

    pub fn bit(self) -> u32 {
        1 << self as u32
    }

    fn wgsl_name(self) -> String {
        format!("RT_TUNE_{}", self.name().to_uppercase().replace([' ', '-'], "_"))
    }
}

/// Which optimisations are on (all, by default). `RtParams.tuning` carries the bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tuning(u32);

impl Default for Tuning {
    fn default() -> Self {
        Tuning::ALL_ON
    }
}

impl Tuning {
    pub const ALL_ON: Tuning = Tuning((1 << Switch::ALL.len()) - 1);
    pub const ALL_OFF: Tuning = Tuning(0);

    pub fn is_on(self, s: Switch) -> bool {
        self.0 & s.bit() != 0
    }

    /// This tuning with `s` on or off.
    pub fn with(self, s: Switch, on: bool) -> Tuning {
        Tuning(if on { self.0 | s.bit() } else { self.0 & !s.bit() })
    }

    pub fn bits(self) -> u32 {
        self.0
    }
}

/// Per-draw settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DrawOptions {
    pub cull: Cull,
    pub view: View,
    pub visibility: Visibility,
    /// 0: full f32 depth; N: depth quantised to N bits (1..=24) before the z-test
    pub depth_bits: u32,
    /// the compute rasterizer, or the GPU's own for comparison
    pub raster: Raster,
    /// switchable optimisations (the bench measures each)
    pub tuning: Tuning,
    /// Triangles whose clamped bounding box has at most this many pixels are
    /// walked by one thread; larger ones are binned to 16×16 tiles.
    pub small_area: u32,
    /// which of the shader's `// @panels` this is (`globals.panel`), of `panel_count`
    pub panel: u32,
    pub panel_count: u32,
}

impl Default for DrawOptions {
    fn default() -> Self {
        DrawOptions {
            cull: Cull::None,
            view: View::Shaded,
            visibility: Visibility::ZBuffer,
            depth_bits: 0,
            raster: Raster::Compute,
            tuning: Tuning::default(),
            small_area: 256,
            panel: 0,
            panel_count: 1,
        }
    }
}

impl DrawOptions {
    /// The tuning bits the shaders see: hierarchical z is off where every fragment
    /// counts (overdraw), where depth is not the key (painter) and where depth is
    /// rounded after the bound is taken (depth bits).
    pub fn effective_tuning(&self) -> Tuning {
        let hiz = self.tuning.is_on(Switch::Hiz)
            && !self.view.counts_fragments()
            && self.visibility == Visibility::ZBuffer
            && self.depth_bits == 0;
        self.tuning.with(Switch::Hiz, hiz)
    }
}

/// Slots of the raster counters buffer (`counts`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Counter {
    /// large-triangle records reserved
    Records,
    /// tile items reserved
    Items,
    /// tile items that hierarchical z skipped
    HizSkipped,
    /// tile items that hierarchical z kept (listed in `live_items`)
    HizKept,
    /// triangles the split setup pass listed for its deferred dispatch
    Deferred,
}

impl Counter {
    pub const ALL: [Counter; 5] = [
        Counter::Records,
        Counter::Items,
        Counter::HizSkipped,
        Counter::HizKept,
        Counter::Deferred,
    ];
    /// Words in the counters buffer.
    pub const WORDS: u32 = 8;

    pub fn slot(self) -> usize {
        self as usize
    }
}

/// The indirect dispatches whose arguments the GPU writes (three words each, in
/// `dispatch_args`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Indirect {
    /// the tile pass: one workgroup per tile item
    Tiles,
    /// the hierarchical-z pass: one thread per tile item
    Hiz,
    /// the deferred setup: one thread per listed triangle
    Deferred,
}

impl Indirect {
    pub const ALL: [Indirect; 3] = [Indirect::Tiles, Indirect::Hiz, Indirect::Deferred];

    /// First word of this dispatch's arguments.
    pub fn word(self) -> u32 {
        3 * self as u32
    }

    /// Byte offset, for `dispatch_workgroups_indirect`.
    pub fn offset(self) -> u64 {
        self.word() as u64 * 4
    }
}

/// Records for binned triangles (`RECORD_WORDS` words each).
pub const RECORD_CAPACITY: u32 = 1 << 18;
/// (record, tile) work items.
pub const ITEM_CAPACITY: u32 = 1 << 21;
/// Words per large-triangle record.
pub const RECORD_WORDS: u32 = 16;
/// The fragments of one pixel the inspector's history keeps (probe_on.wgsl).
pub const PROBE_CAPACITY: u32 = 1024;
/// Side of a binning tile in pixels: the 16×16 tiles large triangles are binned to, that
/// hierarchical z bounds and the touched marks cover.
pub const TILE: u32 = 16;
/// Side of a resolve block in pixels: the 8×8 blocks the resolve classifies and shades
/// (one workgroup of BLOCK×BLOCK threads each), and the workgroups of the pixel passes.
/// A power of two: WGSL steps through a block with a mask and a shift.
pub const BLOCK_BITS: u32 = 3;
pub const BLOCK: u32 = 1 << BLOCK_BITS;
/// Sub-pixel bits of snapped screen positions (1/256 pixel, as Direct3D and most Vulkan
/// drivers).
pub const SUBPIXEL_BITS: u32 = 8;
/// Sub-pixel steps a pixel.
pub const SUBPIXEL: i32 = 1 << SUBPIXEL_BITS;
/// Guard band in NDC units: geometry beyond |x|,|y| > GUARD·w is clipped, which keeps
/// snapped coordinates below 2^27 for targets up to 16384 pixels wide.
pub const GUARD: f32 = 32.0;
/// Visibility keys one thread of the clear writes, one after the other.
pub const CLEAR_RUN: u32 = 16;
/// Threads in one row of a 2-D dispatch: 1024 groups of 64 (the limit per dimension is
/// 65535, so counts above it, a million triangles, spill into more rows).
pub const DISPATCH_ROW: u32 = 65536;
/// The largest render target side.
pub const MAX_SIZE: u32 = 16384;

/// The resolve blocks of a `width`×`height` target, whole or cut at the edges.
pub fn blocks(width: u32, height: u32) -> u32 {
    width.div_ceil(BLOCK) * height.div_ceil(BLOCK)
}

/// A value's name as the command line spells it (`zbuffer`, `triangle-id`).
pub fn cli_name<T: ValueEnum>(v: T) -> String {
    v.to_possible_value()
        .map(|p| p.get_name().to_string())
        .unwrap_or_default()
}

/// `triangle-id` or `HizSkipped` as `TRIANGLE_ID` or `HIZ_SKIPPED`.
fn upper_snake(name: &str) -> String {
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() && i > 0 {
            out.push('_');
        }
        out.push(if c == '-' { '_' } else { c.to_ascii_uppercase() });
    }
    out
}

/// The WGSL constants every built-in module starts with: the codes above, by name.
pub fn wgsl_constants() -> String {
    let mut s = String::from("// generated from src/raster/options.rs\n");
    let mut constant = |name: String, value: u32| s.push_str(&format!("const {name}: u32 = {value}u;\n"));
    for v in View::all() {
        constant(format!("RT_VIEW_{}", upper_snake(&v.name())), v.code());
    }
    for c in Cull::value_variants() {
        constant(format!("RT_CULL_{}", upper_snake(&cli_name(*c))), *c as u32);
    }
    constant("RT_VISIBILITY_ZBUFFER".into(), Visibility::ZBuffer.code());
    constant("RT_VISIBILITY_PAINTER".into(), Visibility::Painter.code());
    for t in Switch::ALL {
        constant(t.wgsl_name(), t.bit());
    }
    for c in Counter::ALL {
        constant(format!("RT_COUNT_{}", upper_snake(&format!("{c:?}"))), c.slot() as u32);
    }
    constant("RT_COUNTERS".into(), Counter::WORDS);
    for d in Indirect::ALL {
        constant(format!("RT_INDIRECT_{}", upper_snake(&format!("{d:?}"))), d.word());
    }
    constant("RT_INDIRECT_WORDS".into(), 3 * Indirect::ALL.len() as u32);
    constant("RT_DISPATCH_ROW".into(), DISPATCH_ROW);
    constant("RT_TILE".into(), TILE);
    constant("RT_BLOCK".into(), BLOCK);
    constant("RT_BLOCK_BITS".into(), BLOCK_BITS);
    constant("RT_BLOCK_PIXELS".into(), BLOCK * BLOCK);
    constant("RT_SUBPIXEL_BITS".into(), SUBPIXEL_BITS);
    constant("RT_CLEAR_RUN".into(), CLEAR_RUN);
    constant("RT_RECORD_WORDS".into(), RECORD_WORDS);
    constant("RT_PROBE_CAPACITY".into(), PROBE_CAPACITY);
    s.push_str(&format!("const RT_SUBPIXEL: i32 = {SUBPIXEL};\n"));
    // the twin of Target::tile_columns; computed where it is used, not read from
    // RtParams: in the setup's walk of small triangles, a uniform read here made
    // 99k triangles at 512×512 1.6× slower on lavapipe (alternating runs)
    s.push_str("fn rt_tile_columns(width: u32) -> u32 {\n    return (width + RT_TILE - 1u) / RT_TILE;\n}\n");
    s.push_str(&format!("const RT_GUARD: f32 = {GUARD:?};\n"));
    s
}

/// The view switches of the resolve pass and the hardware path, generated from [`View`].
///
/// lavapipe runs every case of a switch for each batch of pixels, masked, whether a lane
/// takes it or not, so every view's code would cost every shaded pixel. The views that
/// call fragment() (`rt_view_color_shaded`) and the others (`rt_view_color_debug`) are
/// therefore separate entry points and pipelines, and fragment() is called in one place.
pub fn wgsl_view_switch() -> String {
    let case = |v: &View| {
        format!(
            "        case {}u: {{ return {}(f, shaded); }}\n",
            v.code(),
            v.wgsl_function()
        )
    };
    let shading: Vec<&View> = View::all().iter().filter(|v| v.shades()).collect();
    let debug: Vec<&View> = View::all()
        .iter()
        .filter(|v| !v.shades() && !v.counts_fragments())
        .collect();
    let mut s = String::from("// generated from View in src/raster/options.rs\n");
    s.push_str("fn rt_view_color_shaded(f: Fragment) -> vec4<f32> {\n    let shaded = fragment(f);\n");
    s.push_str("    switch rt_params.view {\n");
    s.extend(shading.iter().map(|v| case(v)));
    s.push_str("        default: { return shaded; }\n    }\n}\n\n");
    s.push_str("fn rt_view_color_debug(f: Fragment) -> vec4<f32> {\n    let shaded = vec4<f32>(0.0);\n");
    s.push_str("    switch rt_params.view {\n");
    s.extend(debug.iter().map(|v| case(v)));
    s.push_str("        default: { return shaded; }\n    }\n}\n\n");
    let codes: Vec<String> = shading
        .iter()
        .map(|v| format!("rt_params.view == {}u", v.code()))
        .collect();
    s.push_str("// Whether the view in use calls fragment() and shows background() on empty pixels.\n");
    s.push_str(&format!(
        "fn rt_view_shades() -> bool {{\n    return {};\n}}\n",
        codes.join(" || ")
    ));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every view parses back from its name, and its WGSL function name is an identifier.
    #[test]
    fn view_names_round_trip() {
        for v in View::all() {
            assert_eq!(View::from_str(&v.name(), false), Ok(*v));
            assert!(v.wgsl_function().chars().all(|c| c.is_ascii_alphanumeric() || c == '_'));
        }
    }

    #[test]
    fn tuning_bits() {
        let t = Tuning::default();
        for s in Switch::ALL {
            assert!(t.is_on(s));
            assert!(!t.with(s, false).is_on(s));
            assert_eq!(t.with(s, false).with(s, true), t);
            assert!(!Tuning::ALL_OFF.is_on(s));
        }
        let names: std::collections::HashSet<String> = Switch::ALL.iter().map(|s| s.wgsl_name()).collect();
        assert_eq!(names.len(), Switch::ALL.len());
    }

    #[test]
    fn hiz_is_off_where_it_cannot_hold() {
        let base = DrawOptions::default();
        assert!(base.effective_tuning().is_on(Switch::Hiz));
        for o in [
            DrawOptions {
                view: View::Overdraw,
                ..base
            },
            DrawOptions {
                visibility: Visibility::Painter,
                ..base
            },
            DrawOptions { depth_bits: 8, ..base },
        ] {
            assert!(!o.effective_tuning().is_on(Switch::Hiz), "{o:?}");
        }
    }
}
