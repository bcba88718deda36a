//! The rastertoy command line.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use glam::Vec3;
use rastertoy::{shader, Atomics, CameraSpec, Cull, DrawOptions, Gpu, Mesh, Renderer, UserShader, View, Visibility};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

#[derive(Parser)]
#[command(
    name = "rastertoy",
    version,
    about = "A live WGSL shader playground whose pixels come from a compute-shader rasterizer",
    long_about = "rastertoy rasterizes triangle meshes in compute shaders: a visibility buffer \
                  written with 64-bit atomicMin of (depth | triangle id), then your WGSL \
                  fragment() once per covered pixel.\n\n\
                  Environment: WGPU_BACKEND (vulkan, gl) and WGPU_ADAPTER_NAME pick the adapter; \
                  RUST_LOG=debug shows more."
)]
#[command(
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    args_override_self = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// With no command: open the playground window (as `rastertoy run`)
    #[command(flatten)]
    run: RunArgs,
}

#[derive(clap::Args)]
struct RunArgs {
    /// The .wgsl file to watch and show [default: the embedded playground/default.wgsl]
    shader: Option<PathBuf>,
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    inputs: InputArgs,
    /// Shader time in seconds at start
    #[arg(long, default_value_t = 0.0)]
    time: f32,
    /// Write a screenshot of the rendered pixels here when the window closes (with --exit-after)
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Close the window after this many presented frames (for scripts and tests)
    #[arg(long)]
    exit_after: Option<u64>,
    /// Start with the overlay hidden (F1 or Tab shows it)
    #[arg(long)]
    hide_overlay: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Open the playground window on a shader; saving the file updates the picture (the default command)
    Run(RunArgs),
    /// Render a shader on a mesh to PNG (one image, or a frame sequence), headless.
    Render(RenderArgs),
    /// Validate shader files without rendering; exit 0 when all are valid, 1 otherwise.
    Check(CheckArgs),
    /// Print the adapter, backend and driver, and whether 64-bit atomics are in use.
    Info,
    /// Time fixed scenes (median and p95 frame time); figures, never pass/fail.
    Bench(BenchArgs),
}

#[derive(clap::Args)]
struct BenchArgs {
    /// Timed frames per scene and path (after 3 warm-up frames)
    #[arg(long, default_value_t = 30)]
    frames: usize,
    /// Also write every figure as JSON to this file ('-' for stdout)
    #[arg(long)]
    json: Option<PathBuf>,
    /// Skip the triangle-count and resolution sweep
    #[arg(long)]
    no_sweep: bool,
    /// Skip the hot-reload latency row
    #[arg(long)]
    no_reload: bool,
    /// Also time the compute path with each optimisation switched off (same run, ratios)
    #[arg(long)]
    ablation: bool,
    /// What the frame times are read from
    #[arg(long, value_enum, default_value = "auto")]
    clock: ClockArg,
    /// Only the scenes whose name contains this
    #[arg(long)]
    scene: Option<String>,
    /// Folder of the real meshes (the bunny, spot) [default: $RASTERTOY_MESH_CORPUS, else ../shared/meshes]
    #[arg(long)]
    corpus: Option<PathBuf>,
    /// Visibility path
    #[arg(long, value_enum, default_value = "auto")]
    atomics: AtomicsArg,
}

#[derive(Clone, Copy, ValueEnum)]
enum CullArg {
    None,
    Back,
    Front,
}

#[derive(Clone, Copy, ValueEnum)]
enum ViewArg {
    /// your fragment()
    Shaded,
    /// NDC depth as grey
    Depth,
    /// normalised interpolated normal n as n·0.5+0.5
    Normal,
    /// (u, v, 0)
    Uv,
    /// perspective-correct (α, β, γ) as RGB
    Barycentric,
    /// RGB = (id+1) as a 24-bit big-endian number, black background
    TriangleId,
    /// fragments per pixel (no depth test) as a heatmap
    Overdraw,
    /// your fragment() with the triangle edges drawn over it
    Wireframe,
}

#[derive(Clone, Copy, ValueEnum)]
enum FilterArg {
    Nearest,
    Bilinear,
    Bicubic,
    Trilinear,
}

impl From<FilterArg> for rastertoy::scene::Filter {
    fn from(f: FilterArg) -> Self {
        match f {
            FilterArg::Nearest => Self::Nearest,
            FilterArg::Bilinear => Self::Bilinear,
            FilterArg::Bicubic => Self::Bicubic,
            FilterArg::Trilinear => Self::Trilinear,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ClockArg {
    /// GPU timestamps where the adapter has them, but the wall clock on a CPU adapter
    /// such as lavapipe (its device time is this CPU's, and its timestamps miss work)
    Auto,
    /// the wall time of submit and wait
    Wall,
    /// GPU timestamp queries (the wall clock where the adapter has none)
    Timestamps,
}

#[derive(Clone, Copy, ValueEnum)]
enum AtomicsArg {
    /// 64-bit when the adapter has it
    Auto,
    #[value(name = "64")]
    B64,
    #[value(name = "32")]
    B32,
}

#[derive(clap::Args)]
struct SceneArgs {
    /// Mesh: an OBJ file, or builtin:cube, builtin:sphere[:N] (about N² triangles), builtin:plane[:N] (2N² triangles)
    #[arg(long, default_value = "builtin:sphere")]
    mesh: String,
    /// Image size in pixels, WxH (at most 16384 each way)
    #[arg(long, default_value = "800x600", value_parser = parse_size)]
    size: (u32, u32),
    /// Camera position x,y,z. Given --eye or --target, nothing is re-framed; given neither, the camera frames the mesh's bounding sphere
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    eye: Option<Vec3>,
    /// Point the camera looks at, x,y,z [default: the bounding sphere's centre]
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    target: Option<Vec3>,
    /// Up direction x,y,z
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, default_value = "0,1,0")]
    up: Vec3,
    /// Vertical field of view in degrees
    #[arg(long, default_value_t = 45.0)]
    fov: f32,
    /// Near plane distance [default: max((d−r)/2, r/1000), d = eye to sphere centre, r = radius]
    #[arg(long)]
    near: Option<f32>,
    /// Far plane distance [default: 2(d + r)]
    #[arg(long)]
    far: Option<f32>,
    /// Face culling; counter-clockwise as seen from the camera is the front
    #[arg(long, value_enum, default_value = "none")]
    cull: CullArg,
    /// What to write: your shader, or a built-in debug view
    #[arg(long, value_enum, default_value = "shaded")]
    view: ViewArg,
    /// Visibility path: one 64-bit atomicMin, or a 32-bit depth pass then id pass
    #[arg(long, value_enum, default_value = "auto")]
    atomics: AtomicsArg,
    /// Visible-surface algorithm: the z-buffer, the painter's algorithm (back to front by
    /// centroid depth, no depth test), or both side by side (painter left)
    #[arg(long, value_enum, default_value = "zbuffer")]
    visibility: VisibilityArg,
    /// Quantise depth to N bits (1..=24) before the z-test, to show z-fighting [default: full f32]
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=24))]
    depth_bits: Option<u32>,
    /// Rasterizer: rastertoy's compute rasterizer, or the GPU's own (a render pipeline
    /// running the same fragment()), for comparison
    #[arg(long, value_enum, default_value = "compute")]
    raster: RasterArg,
    /// Vertex normals: from the file (else averaged), or averaged from face normals,
    /// unweighted (N_v = ΣN_i/‖ΣN_i‖), area- or angle-weighted
    #[arg(long, value_enum, default_value = "file")]
    normals: NormalsArg,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum VisibilityArg {
    Zbuffer,
    Painter,
    Both,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum RasterArg {
    Compute,
    Hardware,
}

impl From<RasterArg> for rastertoy::raster::Raster {
    fn from(r: RasterArg) -> Self {
        match r {
            RasterArg::Compute => Self::Compute,
            RasterArg::Hardware => Self::Hardware,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum NormalsArg {
    File,
    Unweighted,
    Area,
    Angle,
}

impl SceneArgs {
    fn load_mesh(&self) -> Result<Mesh> {
        Ok(Mesh::load_with_normals(&self.mesh, self.weighting())?)
    }

    /// None keeps the file's normals.
    fn weighting(&self) -> Option<rastertoy::scene::mesh::NormalWeighting> {
        use rastertoy::scene::mesh::NormalWeighting as W;
        match self.normals {
            NormalsArg::File => None,
            NormalsArg::Unweighted => Some(W::Unweighted),
            NormalsArg::Area => Some(W::Area),
            NormalsArg::Angle => Some(W::Angle),
        }
    }
}

#[derive(clap::Args)]
struct RenderArgs {
    /// The .wgsl file with fn fragment(in: Fragment) -> vec4<f32> [default: the embedded playground/default.wgsl]
    shader: Option<PathBuf>,
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    inputs: InputArgs,
    /// Shader time in seconds (of the first frame)
    #[arg(long, default_value_t = 0.0)]
    time: f32,
    /// Number of frames; with more than one, {frame} in --output is the frame number (else -NNNN is added)
    #[arg(long, default_value_t = 1)]
    frames: u32,
    /// Frames per second of a sequence (time step 1/fps)
    #[arg(long, default_value_t = 30.0)]
    fps: f32,
    /// Output PNG
    #[arg(short, long, default_value = "rastertoy.png")]
    output: PathBuf,
}

#[derive(clap::Args)]
struct InputArgs {
    /// Set a shader parameter declared with `// @param` (repeatable), e.g. --set gloss=64
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Texture tex0: a PNG/JPEG file, builtin:uv-grid, builtin:checker[:N] or builtin:white [default: builtin:uv-grid]
    #[arg(long)]
    tex0: Option<String>,
    /// Texture tex1 [default: builtin:checker]
    #[arg(long)]
    tex1: Option<String>,
    /// Texture tex2 [default: builtin:white]
    #[arg(long)]
    tex2: Option<String>,
    /// Texture tex3 [default: builtin:white]
    #[arg(long)]
    tex3: Option<String>,
    /// The filter that sample_filtered() uses (globals.texture_filter)
    #[arg(long, value_enum, default_value = "bilinear")]
    filter: FilterArg,
}

impl InputArgs {
    /// Textures and parameter values onto the renderer.
    fn textures(&self) -> [Option<String>; 4] {
        [
            self.tex0.clone(),
            self.tex1.clone(),
            self.tex2.clone(),
            self.tex3.clone(),
        ]
    }

    fn apply(&self, renderer: &mut Renderer, module: &shader::ShadingModule) -> Result<()> {
        rastertoy::apply_inputs(renderer, module, &self.textures(), &self.set)?;
        Ok(())
    }
}

#[derive(clap::Args)]
struct CheckArgs {
    /// Shader files to validate
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Output format: text (codespan-style, on stderr) or json (an array of diagnostics on stdout)
    #[arg(long, value_enum, default_value = "text")]
    format: CheckFormat,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum CheckFormat {
    Text,
    Json,
}

fn diagnostic_json(d: &shader::Diagnostic) -> serde_json::Value {
    serde_json::json!({
        "file": d.file,
        "line": d.start.line,
        "column": d.start.column,
        "end": { "line": d.end.line, "column": d.end.column },
        "severity": d.severity.as_str(),
        "message": d.message,
        "label": d.label,
        "notes": d.notes,
    })
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WxH, like 800x600, not {s:?}"))?;
    let w: u32 = w.trim().parse().map_err(|_| format!("bad width in {s:?}"))?;
    let h: u32 = h.trim().parse().map_err(|_| format!("bad height in {s:?}"))?;
    let max = rastertoy::raster::MAX_SIZE;
    if w == 0 || h == 0 || w > max || h > max {
        return Err(format!("each side must be 1..={max}, got {w}x{h}"));
    }
    Ok((w, h))
}

fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("expected x,y,z, not {s:?}"));
    }
    let mut v = [0.0f32; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = p.trim().parse().map_err(|_| format!("{p:?} is not a number"))?;
        if !slot.is_finite() {
            return Err(format!("{p:?} is not finite"));
        }
    }
    Ok(Vec3::from_array(v))
}

fn open_gpu() -> Result<Arc<Gpu>> {
    Ok(Arc::new(Gpu::new()?))
}

fn frame_path(output: &std::path::Path, frame: u32, frames: u32) -> PathBuf {
    if frames <= 1 {
        return output.to_path_buf();
    }
    let s = output.to_string_lossy();
    if s.contains("{frame}") {
        return PathBuf::from(s.replace("{frame}", &format!("{frame:04}")));
    }
    let stem = output
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    let ext = output
        .extension()
        .map(|e| e.to_string_lossy().to_string())
        .unwrap_or_else(|| "png".into());
    output.with_file_name(format!("{stem}-{frame:04}.{ext}"))
}

fn load_shader(path: Option<&PathBuf>) -> Result<UserShader, Vec<shader::Diagnostic>> {
    match path {
        Some(p) => UserShader::load(p).map_err(|d| vec![d]),
        None => Ok(UserShader::default_shader()),
    }
}

fn atomics_of(a: AtomicsArg) -> Atomics {
    match a {
        AtomicsArg::Auto => Atomics::Auto,
        AtomicsArg::B64 => Atomics::Bits64,
        AtomicsArg::B32 => Atomics::Bits32,
    }
}

fn cull_of(c: CullArg) -> Cull {
    match c {
        CullArg::None => Cull::None,
        CullArg::Back => Cull::Back,
        CullArg::Front => Cull::Front,
    }
}

fn view_of(v: ViewArg) -> View {
    match v {
        ViewArg::Shaded => View::Shaded,
        ViewArg::Depth => View::Depth,
        ViewArg::Normal => View::Normal,
        ViewArg::Uv => View::Uv,
        ViewArg::Barycentric => View::Barycentric,
        ViewArg::TriangleId => View::TriangleId,
        ViewArg::Overdraw => View::Overdraw,
        ViewArg::Wireframe => View::Wireframe,
    }
}

impl SceneArgs {
    fn camera_spec(&self) -> CameraSpec {
        CameraSpec {
            eye: self.eye,
            target: self.target,
            up: Some(self.up),
            fov_y_deg: Some(self.fov),
            near: self.near,
            far: self.far,
        }
    }
}

/// Ends the process without running C exit handlers. Mesa's window-system code can leave
/// an exit handler of an unloaded library behind, and after a window closed exit()
/// sometimes calls it and crashes (seen on lavapipe with X11: signal 11 in
/// __run_exit_handlers, after all of rastertoy's work was done). Everything of ours is
/// flushed and dropped before this.
#[cfg(unix)]
fn exit_without_handlers(code: i32) -> ! {
    use std::io::Write;
    let _ = std::io::stdout().flush();
    let _ = std::io::stderr().flush();
    extern "C" {
        fn _exit(status: i32) -> !;
    }
    // SAFETY: _exit takes any status and never returns; nothing is left to clean up.
    unsafe { _exit(code) }
}

fn run(args: RunArgs) -> Result<ExitCode> {
    let s = &args.scene;
    let opts = rastertoy::live::app::RunOptions {
        shader: args.shader.clone(),
        mesh: s.mesh.clone(),
        textures: args.inputs.textures(),
        sets: args.inputs.set.clone(),
        size: s.size,
        camera: s.camera_spec(),
        cull: cull_of(s.cull),
        view: view_of(s.view),
        filter: args.inputs.filter.into(),
        atomics: atomics_of(s.atomics),
        time: args.time,
        screenshot: args.screenshot.clone(),
        exit_after: args.exit_after,
        overlay: !args.hide_overlay,
        visibility: if s.visibility == VisibilityArg::Painter {
            Visibility::Painter
        } else {
            Visibility::ZBuffer
        },
        side_by_side: s.visibility == VisibilityArg::Both,
        raster: s.raster.into(),
        depth_bits: s.depth_bits.unwrap_or(0),
        normals: s.weighting(),
    };
    let result = rastertoy::live::app::run(opts);
    #[cfg(unix)]
    {
        let code = match &result {
            Ok(()) => 0,
            Err(e) => {
                eprintln!("error: {e:#}");
                1
            }
        };
        exit_without_handlers(code);
    }
    #[allow(unreachable_code)]
    {
        result?;
        Ok(ExitCode::SUCCESS)
    }
}

fn render(args: RenderArgs) -> Result<ExitCode> {
    let s = &args.scene;
    if args.frames == 0 {
        bail!("--frames must be at least 1");
    }
    if !(args.fps > 0.0 && args.fps.is_finite()) {
        bail!("--fps must be a positive number");
    }
    let user = match load_shader(args.shader.as_ref()) {
        Ok(u) => u,
        Err(d) => {
            eprint!("{}", shader::diagnostics::render_all(&d));
            return Ok(ExitCode::from(1));
        }
    };
    let mesh = s.load_mesh()?;
    let gpu = open_gpu()?;
    let atomics64 = gpu.atomics(atomics_of(s.atomics))?;
    let module = match shader::compose(&user, shader::compose::capabilities(gpu.device.features())) {
        Ok(m) => m,
        Err(d) => {
            eprint!("{}", shader::diagnostics::render_all(&d));
            return Ok(ExitCode::from(1));
        }
    };
    let mut renderer = Renderer::new(gpu.clone(), atomics64)?;
    renderer.set_shader(&module)?;
    if s.raster == RasterArg::Hardware {
        let caps = shader::compose::capabilities(gpu.device.features());
        match shader::compose::compose_for(&user, caps, shader::compose::Stages::Hardware) {
            Ok(hw) => renderer.set_hardware_shader(&hw)?,
            Err(d) => {
                eprint!("{}", shader::diagnostics::render_all(&d));
                return Ok(ExitCode::from(1));
            }
        }
    }
    args.inputs.apply(&mut renderer, &module)?;
    renderer.set_mesh(&mesh)?;
    let (w, h) = s.size;
    // side by side: each half is its own render, painter left, z-buffer right
    let both = s.visibility == VisibilityArg::Both;
    if both && w < 2 {
        bail!("--visibility both needs an image at least 2 pixels wide");
    }
    let pane = if both { (w / 2, h) } else { (w, h) };
    renderer.resize(pane.0, pane.1)?;
    let camera = s.camera_spec().resolve(&mesh, pane.0 as f32 / pane.1 as f32);
    if !(camera.near > 0.0 && camera.far > camera.near) {
        bail!("need 0 < near < far, got near {} and far {}", camera.near, camera.far);
    }
    let opts = DrawOptions {
        cull: cull_of(s.cull),
        view: view_of(s.view),
        visibility: if s.visibility == VisibilityArg::Painter {
            Visibility::Painter
        } else {
            Visibility::ZBuffer
        },
        depth_bits: s.depth_bits.unwrap_or(0),
        raster: s.raster.into(),
        ..Default::default()
    };
    let mut frame = rastertoy::frame_for(&mesh, camera, args.time);
    frame.filter = args.inputs.filter.into();
    for i in 0..args.frames {
        frame.frame = i;
        frame.time = args.time + i as f32 / args.fps;
        frame.delta = if i == 0 { 0.0 } else { 1.0 / args.fps };
        let image = if both {
            let mut out = image::RgbaImage::from_pixel(w, h, image::Rgba([0, 0, 0, 255]));
            for (k, visibility) in [Visibility::Painter, Visibility::ZBuffer].into_iter().enumerate() {
                renderer.render(&frame, &DrawOptions { visibility, ..opts })?;
                image::imageops::replace(&mut out, &renderer.read_rgba()?, (k as u32 * pane.0) as i64, 0);
            }
            out
        } else {
            renderer.render(&frame, &opts)?;
            renderer.read_rgba()?
        };
        let path = frame_path(&args.output, i, args.frames);
        image
            .save(&path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        if args.frames == 1 {
            eprintln!(
                "wrote {} ({w}x{h}, {} triangles, {})",
                path.display(),
                mesh.triangle_count(),
                if atomics64 { "64-bit atomics" } else { "32-bit atomics" }
            );
        }
    }
    if args.frames > 1 {
        eprintln!(
            "wrote {} frames to {}",
            args.frames,
            frame_path(&args.output, 0, args.frames).display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn check(args: CheckArgs) -> Result<ExitCode> {
    // Validate against what this machine's device would accept, when there is one.
    let caps = match Gpu::new() {
        Ok(g) => shader::compose::capabilities(g.device.features()),
        Err(_) => naga::valid::Capabilities::default(),
    };
    let mut ok = true;
    let mut all = Vec::new();
    for f in &args.files {
        let result = UserShader::load(f)
            .map_err(|d| vec![d])
            .and_then(|u| shader::compose(&u, caps));
        let diagnostics = match result {
            Ok(m) => {
                if args.format == CheckFormat::Text {
                    println!("{}: ok", f.display());
                }
                m.warnings
            }
            Err(d) => {
                ok = false;
                d
            }
        };
        match args.format {
            CheckFormat::Text => eprint!("{}", shader::diagnostics::render_all(&diagnostics)),
            CheckFormat::Json => all.extend(diagnostics.iter().map(diagnostic_json)),
        }
    }
    if args.format == CheckFormat::Json {
        println!("{}", serde_json::Value::Array(all));
    }
    Ok(if ok { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

fn info() -> Result<ExitCode> {
    let gpu = open_gpu()?;
    println!("adapter:  {}", gpu.info.name);
    println!("backend:  {:?}", gpu.info.backend);
    println!("type:     {:?}", gpu.info.device_type);
    println!("driver:   {} {}", gpu.info.driver, gpu.info.driver_info);
    println!(
        "atomics:  {}",
        if gpu.has_atomics64 {
            "64-bit (SHADER_INT64 + SHADER_INT64_ATOMIC_MIN_MAX): one atomicMin of (depth | id)"
        } else {
            "32-bit: a depth pass, then an id pass (no 64-bit atomics on this adapter)"
        }
    );
    println!(
        "hardware: {}",
        if gpu.has_hardware_path {
            "the GPU's rasterizer is available for comparison (--raster hardware)"
        } else {
            "no PRIMITIVE_INDEX: --raster hardware is unavailable here"
        }
    );
    println!(
        "timestamps: {}",
        gpu.device.features().contains(wgpu::Features::TIMESTAMP_QUERY)
    );
    let limits = gpu.device.limits();
    println!(
        "max storage binding: {} MiB",
        limits.max_storage_buffer_binding_size / (1 << 20)
    );
    Ok(ExitCode::SUCCESS)
}

/// The compute and the hardware path of one scene, their frames interleaved.
fn time_both(
    r: &mut Renderer,
    gpu: &Gpu,
    scene: &rastertoy::bench::Scene,
    frames: usize,
    warmup: usize,
    clock: rastertoy::bench::Clock,
) -> Result<(rastertoy::bench::Timing, Option<rastertoy::bench::Timing>)> {
    use rastertoy::raster::Raster;
    let mut paths = vec![DrawOptions::default()];
    if gpu.has_hardware_path {
        paths.push(DrawOptions {
            raster: Raster::Hardware,
            ..Default::default()
        });
    }
    let mut t = rastertoy::bench::time_interleaved(r, gpu, scene, &paths, frames, warmup, clock)?.into_iter();
    let compute = t.next().context("no compute timing")?;
    Ok((compute, t.next()))
}

/// `bench --ablation`: every optimisation on, all off, then each one off alone.
fn ablation_variants() -> Vec<(&'static str, rastertoy::raster::Tuning)> {
    use rastertoy::raster::Tuning;
    let on = Tuning::default();
    vec![
        ("all on", on),
        (
            "none",
            Tuning {
                tile_cull: false,
                early_out: false,
                row_walk: false,
                hiz: false,
                native_wide: false,
                resolve_skip: false,
                split_setup: false,
            },
        ),
        ("no tile cull", Tuning { tile_cull: false, ..on }),
        ("no early-out", Tuning { early_out: false, ..on }),
        ("no row walk", Tuning { row_walk: false, ..on }),
        ("no hi-z", Tuning { hiz: false, ..on }),
        (
            "no resolve skip",
            Tuning {
                resolve_skip: false,
                ..on
            },
        ),
        (
            "no split setup",
            Tuning {
                split_setup: false,
                ..on
            },
        ),
        (
            "no native i64",
            Tuning {
                native_wide: false,
                ..on
            },
        ),
    ]
}

fn bench(args: BenchArgs) -> Result<ExitCode> {
    use rastertoy::bench::{overdraw_quads, percentile, prepare, time_floor, Scene};
    let started = std::time::Instant::now();
    let corpus = args
        .corpus
        .clone()
        .or_else(|| std::env::var_os("RASTERTOY_MESH_CORPUS").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("../shared/meshes"));
    let wanted = |n: &str| args.scene.as_ref().is_none_or(|s| n.contains(s.as_str()));
    let default_shader = UserShader::default_shader();
    let mut scenes = Vec::new();
    let mut skipped = Vec::new();
    if wanted("bunny") {
        match Mesh::load(&corpus.join("stanford-bunny.obj").to_string_lossy()) {
            Ok(mesh) => scenes.push(Scene {
                name: "bunny".into(),
                mesh,
                size: (1280, 720),
                shader: default_shader.clone(),
                tex0: None,
                camera: None,
            }),
            Err(e) => skipped.push(format!("bunny: {e} (pass --corpus)")),
        }
    }
    if wanted("sphere-1m") {
        scenes.push(Scene {
            name: "sphere-1m".into(),
            mesh: Mesh::load("builtin:sphere:1000")?,
            size: (1280, 720),
            shader: default_shader.clone(),
            tex0: None,
            camera: None,
        });
    }
    if wanted("overdraw") {
        let camera = rastertoy::Camera {
            eye: Vec3::ZERO,
            target: Vec3::new(0.0, 0.0, -1.0),
            up: Vec3::Y,
            fov_y_deg: 45.0,
            near: 0.5,
            far: 10.0,
        };
        scenes.push(Scene {
            name: "overdraw".into(),
            mesh: overdraw_quads(),
            size: (1280, 720),
            shader: default_shader.clone(),
            tex0: None,
            camera: Some(camera),
        });
    }
    if wanted("spot-1080p") {
        let spot = corpus.join("spot/spot_triangulated.obj");
        let tex = corpus.join("spot/spot_texture.png");
        let shader = UserShader::from_bytes("playground/texture.wgsl", include_bytes!("../playground/texture.wgsl"))
            .map_err(|d| anyhow::anyhow!(d.render()))?;
        match (
            Mesh::load(&spot.to_string_lossy()),
            rastertoy::scene::texture::TextureData::load(&tex.to_string_lossy()),
        ) {
            (Ok(mesh), Ok(t)) => scenes.push(Scene {
                name: "spot-1080p".into(),
                mesh,
                size: (1920, 1080),
                shader,
                tex0: Some(t),
                camera: None,
            }),
            (Err(e), _) => skipped.push(format!("spot-1080p: {e}")),
            (_, Err(e)) => skipped.push(format!("spot-1080p: {e}")),
        }
    }
    let gpu = open_gpu()?;
    let atomics64 = gpu.atomics(atomics_of(args.atomics))?;
    let frames = args.frames.max(1);
    println!("adapter:  {}", gpu.summary());
    println!(
        "atomics:  {}",
        if atomics64 {
            "64-bit"
        } else {
            "32-bit (depth pass + id pass)"
        }
    );
    println!(
        "hardware: {}",
        if gpu.has_hardware_path {
            "a wgpu render pipeline with a depth buffer, same fragment()"
        } else {
            "unavailable (no PRIMITIVE_INDEX)"
        }
    );
    for s in &skipped {
        println!("skipped:  {s}");
    }
    println!("frames:   {frames} timed per scene and path, after 3 warm-up");
    println!();
    println!(
        "{:<11} {:>9} {:>10} {:>9} | {:>9} {:>8} {:>7} {:>7} | {:>9} {:>8} | {:>7} {:>8}",
        "scene", "triangles", "size", "", "compute", "p95", "Mtri/s", "Mpix/s", "hardware", "p95", "ratio", "floor"
    );
    let mut json_scenes = Vec::new();
    let has_timestamps = gpu.device.features().contains(wgpu::Features::TIMESTAMP_QUERY);
    let frame_clock = match args.clock {
        ClockArg::Auto => rastertoy::bench::Clock::auto(&gpu, has_timestamps),
        ClockArg::Timestamps if has_timestamps => rastertoy::bench::Clock::Timestamps,
        _ => rastertoy::bench::Clock::Wall,
    };
    let mut clock = frame_clock.name();
    for s in &scenes {
        let mut r = prepare(&gpu, atomics64, s, args.clock == ClockArg::Wall)?;
        let (c, h) = time_both(&mut r, &gpu, s, frames, 3, frame_clock)?;
        let counts = r.raster_counts()?;
        clock = c.clock;
        let floor = time_floor(&mut r, &gpu, frames.min(10), frame_clock)?;
        let tris = s.mesh.triangle_count() as f64;
        let pixels = (s.size.0 * s.size.1) as f64;
        let ratio = h.as_ref().map(|h| c.median() / h.median());
        println!(
            "{:<11} {:>9} {:>10} {:>9} | {:>9.2} {:>8.2} {:>7.1} {:>7.1} | {:>9} {:>8} | {:>7} {:>8.2}",
            s.name,
            s.mesh.triangle_count(),
            format!("{}x{}", s.size.0, s.size.1),
            "ms",
            c.median(),
            c.p95(),
            tris / c.median() / 1e3,
            pixels / c.median() / 1e3,
            h.as_ref().map_or("-".into(), |h| format!("{:.2}", h.median())),
            h.as_ref().map_or("-".into(), |h| format!("{:.2}", h.p95())),
            ratio.map_or("-".into(), |r| format!("{r:.2}x")),
            floor
        );
        let stages: Vec<String> = c.stages.iter().map(|(n, ms)| format!("{n} {ms:.2}")).collect();
        println!("{:<11}   compute stages (ms): {}", "", stages.join(", "));
        if counts.tile_items > 0 {
            println!(
                "{:<11}   tile pass: {} large triangles, {} tile items, {} skipped by hierarchical z; {} triangles deferred by setup",
                "", counts.large_triangles, counts.tile_items, counts.hiz_skipped, counts.deferred
            );
        }
        if !c.stages.is_empty() {
            // what the timestamps account for, beside the wall clock
            let sum = |t: &rastertoy::bench::Timing| t.stages.iter().map(|s| s.1).sum::<f64>();
            println!(
                "{:<11}   timestamps: compute {:.2} ms (wall {:.2}, {:.0}% of it){}",
                "",
                sum(&c),
                c.wall_median(),
                100.0 * sum(&c) / c.wall_median(),
                h.as_ref().map_or(String::new(), |h| format!(
                    ", hardware {:.2} ms (wall {:.2}, {:.0}%); ratio by timestamps {:.2}x",
                    sum(h),
                    h.wall_median(),
                    100.0 * sum(h) / h.wall_median(),
                    sum(&c) / sum(h)
                ))
            );
        }
        if let Some(h) = &h {
            let stages: Vec<String> = h.stages.iter().map(|(n, ms)| format!("{n} {ms:.2}")).collect();
            println!("{:<11}   hardware stages (ms): {}", "", stages.join(", "));
        }
        let mut ablation = serde_json::Map::new();
        if args.ablation {
            // all on, then each optimisation off, frames interleaved so the ratios hold
            let variants = ablation_variants();
            let opts: Vec<DrawOptions> = variants
                .iter()
                .map(|(_, tuning)| DrawOptions {
                    tuning: *tuning,
                    ..Default::default()
                })
                .collect();
            let times = rastertoy::bench::time_interleaved(&mut r, &gpu, s, &opts, frames, 3, frame_clock)?;
            let base = times[0].median();
            for ((label, _), t) in variants.iter().zip(&times) {
                println!(
                    "{:<11}   ablation: {label:<15} {:>8.2} ms  (all on takes {:.2}x this time)",
                    "",
                    t.median(),
                    base / t.median()
                );
                ablation.insert((*label).into(), serde_json::json!(t.median()));
            }
        }
        json_scenes.push(serde_json::json!({
            "ablation_compute_ms": ablation,
            "name": s.name,
            "triangles": s.mesh.triangle_count(),
            "width": s.size.0,
            "height": s.size.1,
            "compute_ms_median": c.median(),
            "compute_ms_p95": c.p95(),
            "compute_wall_ms_median": c.wall_median(),
            "hardware_wall_ms_median": h.as_ref().map(|h| h.wall_median()),
            "compute_mtris_per_s": tris / c.median() / 1e3,
            "compute_mpixels_per_s": pixels / c.median() / 1e3,
            "compute_stages_ms": c.stages.iter().map(|(n, ms)| (n.clone(), serde_json::json!(ms))).collect::<serde_json::Map<_, _>>(),
            "hardware_ms_median": h.as_ref().map(|h| h.median()),
            "hardware_ms_p95": h.as_ref().map(|h| h.p95()),
            "hardware_stages_ms": h.as_ref().map(|h| h.stages.iter().map(|(n, ms)| (n.clone(), serde_json::json!(ms))).collect::<serde_json::Map<_, _>>()),
            "ratio": ratio,
            "large_triangles": counts.large_triangles,
            "tile_items": counts.tile_items,
            "hiz_skipped_items": counts.hiz_skipped,
            "deferred_triangles": counts.deferred,
            "floor_ms": floor,
        }));
    }
    // Scaling: the cost against triangle count and against resolution.
    let mut sweep = Vec::new();
    if !args.no_sweep {
        println!();
        println!("scaling (median of {} frames each, ms)", frames.min(5));
        println!("{:<28} {:>10} {:>10} {:>8}", "", "compute", "hardware", "ratio");
        let sweep_frames = frames.min(5);
        let mut cases: Vec<(String, Mesh, (u32, u32))> = Vec::new();
        // sphere:N has about N² triangles (2000 → 4M, whose 2M 64-byte vertex records
        // just fit a 128 MiB storage binding)
        for n in [32u32, 100, 316, 1000, 2000] {
            let mesh = Mesh::load(&format!("builtin:sphere:{n}"))?;
            cases.push((
                format!("{} triangles @ 1280x720", mesh.triangle_count()),
                mesh,
                (1280, 720),
            ));
        }
        for side in [256u32, 512, 1024, 2048] {
            cases.push((
                format!("99k triangles @ {side}x{side}"),
                Mesh::load("builtin:sphere:316")?,
                (side, side),
            ));
        }
        for (label, mesh, size) in cases {
            let scene = Scene {
                name: label.clone(),
                mesh,
                size,
                shader: default_shader.clone(),
                tex0: None,
                camera: None,
            };
            let mut r = prepare(&gpu, atomics64, &scene, args.clock == ClockArg::Wall)?;
            let (c, h) = time_both(&mut r, &gpu, &scene, sweep_frames, 1, frame_clock)?;
            println!(
                "{:<28} {:>10.2} {:>10} {:>8}",
                label,
                c.median(),
                h.as_ref().map_or("-".into(), |h| format!("{:.2}", h.median())),
                h.as_ref()
                    .map_or("-".into(), |h| format!("{:.2}x", c.median() / h.median()))
            );
            sweep.push(serde_json::json!({
                "case": label, "triangles": scene.mesh.triangle_count(), "width": size.0, "height": size.1,
                "compute_ms_median": c.median(), "hardware_ms_median": h.as_ref().map(|h| h.median()),
            }));
        }
    }
    // Hot reload, headless: file write → new pipelines → first frame done.
    let mut reload = serde_json::Value::Null;
    if !args.no_reload {
        let lat = reload_latency(&gpu, atomics64, 20)?;
        if !lat.is_empty() {
            println!();
            println!(
                "hot reload (headless, {} saves): median {:.1} ms, p95 {:.1} ms from the file write to the first frame done",
                lat.len(),
                percentile(&lat, 50.0),
                percentile(&lat, 95.0)
            );
            reload = serde_json::json!({ "saves": lat.len(), "median_ms": percentile(&lat, 50.0), "p95_ms": percentile(&lat, 95.0) });
        }
    }
    println!();
    println!(
        "frame times: {clock}; the whole bench took {:.0} s",
        started.elapsed().as_secs_f64()
    );
    if let Some(path) = &args.json {
        let doc = serde_json::json!({
            "adapter": gpu.info.name,
            "backend": format!("{:?}", gpu.info.backend),
            "driver": format!("{} {}", gpu.info.driver, gpu.info.driver_info),
            "atomics": if atomics64 { 64 } else { 32 },
            "clock": clock,
            "frames": frames,
            "scenes": json_scenes,
            "scaling": sweep,
            "hot_reload": reload,
        });
        let text = serde_json::to_string_pretty(&doc)?;
        if path.as_os_str() == "-" {
            println!("{text}");
        } else {
            std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))?;
            println!("wrote {}", path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Saves a shader `saves` times; each time, from the write to the first frame rendered
/// with the new pipelines (headless: the worker validates and builds, this thread swaps
/// and renders).
fn reload_latency(gpu: &Arc<Gpu>, atomics64: bool, saves: usize) -> Result<Vec<f64>> {
    use rastertoy::live::watch::{HotReload, Inputs, Reload};
    let dir = std::env::temp_dir().join(format!("rastertoy-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let file = dir.join("live.wgsl");
    let text = |i: usize| {
        rastertoy::shader::compose::DEFAULT_SHADER.replace(
            "var color = m.ka.rgb * globals.ambient.rgb;",
            &format!(
                "var color = m.ka.rgb * globals.ambient.rgb + vec3<f32>({}.0 / 1000.0);",
                i + 1
            ),
        )
    };
    std::fs::write(&file, text(0))?;
    let user = UserShader::load(&file).map_err(|d| anyhow::anyhow!(d.render()))?;
    let caps = shader::compose::capabilities(gpu.device.features());
    let module = shader::compose(&user, caps).map_err(|d| anyhow::anyhow!(shader::diagnostics::render_all(&d)))?;
    let mut r = Renderer::new(gpu.clone(), atomics64)?;
    r.set_shader(&module)?;
    let mesh = Mesh::load("builtin:sphere")?;
    r.set_mesh(&mesh)?;
    r.resize(640, 480)?;
    let frame = rastertoy::frame_for(&mesh, CameraSpec::default().resolve(&mesh, 640.0 / 480.0), 0.0);
    let hot = HotReload::start(
        Inputs {
            shader: Some(file.clone()),
            ..Default::default()
        },
        vec![file.clone()],
        r.shading_builder(),
        caps,
    )
    .map_err(|e| anyhow::anyhow!(e))?;
    std::thread::sleep(std::time::Duration::from_millis(200));
    let mut out = Vec::new();
    for i in 1..=saves {
        let t0 = std::time::Instant::now();
        std::fs::write(&file, text(i))?;
        let deadline = t0 + std::time::Duration::from_secs(10);
        loop {
            match hot
                .events
                .recv_timeout(deadline.saturating_duration_since(std::time::Instant::now()))
            {
                Ok(Reload::Shader { pipelines, .. }) => {
                    r.install_shader(pipelines);
                    r.render(&frame, &DrawOptions::default())?;
                    gpu.wait()?;
                    out.push(t0.elapsed().as_secs_f64() * 1e3);
                    break;
                }
                Ok(_) => {}
                Err(_) => break,
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(out)
}

/// `// rastertoy: --mesh builtin:plane --tex0 builtin:checker` lines in a shader file
/// are default arguments for `run` and `render`: they go before the command line's own,
/// which override them. This is how each playground shader opens with one command.
fn with_file_defaults(mut args: Vec<std::ffi::OsString>) -> Vec<std::ffi::OsString> {
    let commands = ["render", "run", "check", "info", "bench", "help"];
    let first = args.get(1).and_then(|a| a.to_str()).map(str::to_string);
    let insert_at = match first.as_deref() {
        Some("render") | Some("run") => 2,
        Some(c) if commands.contains(&c) => return args,
        _ => 1,
    };
    let shader = args[insert_at.min(args.len())..]
        .iter()
        .filter_map(|a| a.to_str())
        .find(|a| a.ends_with(".wgsl") && !a.starts_with('-'))
        .map(PathBuf::from);
    let Some(text) = shader.and_then(|p| std::fs::read_to_string(p).ok()) else {
        return args;
    };
    let mut defaults: Vec<std::ffi::OsString> = Vec::new();
    for line in text.lines() {
        if let Some(rest) = line.trim_start().strip_prefix("// rastertoy:") {
            defaults.extend(rest.split_whitespace().map(Into::into));
        }
    }
    let tail = args.split_off(insert_at.min(args.len()));
    args.extend(defaults);
    args.extend(tail);
    args
}

/// Mesa's Vulkan and EGL drivers print "XDG_RUNTIME_DIR is invalid" on every start
/// when it is unset (containers, CI). Point it at a private folder before any driver loads.
fn quiet_mesa() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        #[cfg(unix)]
        let owner = {
            use std::os::unix::fs::MetadataExt;
            std::fs::metadata("/proc/self")
                .map(|m| m.uid().to_string())
                .unwrap_or_else(|_| "user".into())
        };
        #[cfg(not(unix))]
        let owner = "user";
        let dir = std::env::temp_dir().join(format!("rastertoy-runtime-{owner}"));
        if std::fs::create_dir_all(&dir).is_ok() {
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
            }
            std::env::set_var("XDG_RUNTIME_DIR", &dir);
        }
    }
}

fn main() -> ExitCode {
    quiet_mesa();
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = match Cli::try_parse_from(with_file_defaults(std::env::args_os().collect())) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    let result = match cli.command {
        Some(Command::Render(a)) => render(a),
        Some(Command::Check(a)) => check(a),
        Some(Command::Info) => info(),
        Some(Command::Run(a)) => run(a),
        None => run(cli.run),
        Some(Command::Bench(a)) => bench(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
