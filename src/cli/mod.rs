//! The command line: the arguments `run` and `render` share, and one file per
//! subcommand. Everything they do goes through the library's session path.

pub mod bench;
pub mod check;
pub mod info;
pub mod render;
pub mod run;

use clap::{Parser, Subcommand};
use glam::Vec3;
use rastertoy::raster::{Cull, Raster, View, MAX_SIZE};
use rastertoy::scene::{Filter, Normals};
use rastertoy::{Atomics, CameraSpec, SessionSpec, VisibilityChoice};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "rastertoy",
    version,
    about = "A live WGSL shader playground whose pixels come from a compute-shader rasterizer",
    long_about = "rastertoy rasterizes triangle meshes in compute shaders: a visibility buffer \
                  written with 64-bit atomicMin of (depth | triangle id), then your WGSL \
                  fragment() once per covered pixel.\n\n\
                  Environment: WGPU_BACKEND (vulkan, gl) and WGPU_ADAPTER_NAME pick the adapter; \
                  RASTERTOY_GPU_MEMORY_MB is the GPU memory meshes may take (on a CPU adapter, \
                  half the machine's free memory); RUST_LOG=debug shows more."
)]
#[command(
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    args_override_self = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// With no command: open the playground window (as `rastertoy run`)
    #[command(flatten)]
    pub run: run::RunArgs,
}

#[derive(Subcommand)]
pub enum Command {
    /// Open the playground window on a shader; saving the file updates the picture (the default command)
    Run(run::RunArgs),
    /// Render a shader on a mesh to PNG (one image, or a frame sequence), headless.
    Render(render::RenderArgs),
    /// Validate shader files without rendering; exit 0 when all are valid, 1 otherwise.
    Check(check::CheckArgs),
    /// Print the adapter, backend and driver, and whether 64-bit atomics are in use.
    Info,
    /// Time fixed scenes (median and p95 frame time); figures, never pass/fail.
    Bench(bench::BenchArgs),
}

/// What `run` and `render` both take: the shader, the scene, its inputs.
#[derive(clap::Args)]
pub struct SessionArgs {
    /// The .wgsl file with fn fragment(in: Fragment) -> vec4<f32> [default: the embedded playground/default.wgsl]
    pub shader: Option<PathBuf>,
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub inputs: InputArgs,
    /// Shader time in seconds (of the first frame)
    #[arg(long, default_value_t = 0.0)]
    pub time: f32,
}

#[derive(clap::Args)]
pub struct SceneArgs {
    /// Mesh: an OBJ file, or builtin:NAME (--help lists them)
    #[arg(long, default_value = "builtin:sphere", long_help = mesh_help())]
    pub mesh: String,
    /// Image size in pixels, WxH: at most 16384 each way, and 8 bytes a pixel (of one
    /// panel) within the adapter's storage binding: 4096×4096 on lavapipe's 128 MiB
    #[arg(long, default_value = "800x600", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Camera position x,y,z. Given --eye or --target, nothing is re-framed; given neither, the camera frames the mesh's bounding sphere
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    /// Point the camera looks at, x,y,z [default: the bounding sphere's centre]
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub target: Option<Vec3>,
    /// Up direction x,y,z
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, default_value = "0,1,0")]
    pub up: Vec3,
    /// Vertical field of view in degrees
    #[arg(long, default_value_t = 45.0)]
    pub fov: f32,
    /// Near plane distance [default: max((d−r)/2, r/1000), d = eye to sphere centre, r = radius]
    #[arg(long)]
    pub near: Option<f32>,
    /// Far plane distance [default: 2(d + r)]
    #[arg(long)]
    pub far: Option<f32>,
    /// Face culling; counter-clockwise as seen from the camera is the front
    #[arg(long, value_enum, default_value = "none")]
    pub cull: Cull,
    /// What to write: your shader, or a built-in debug view
    #[arg(long, value_enum, default_value = "shaded")]
    pub view: View,
    /// Visibility path: one 64-bit atomicMin, or a 32-bit depth pass then id pass
    #[arg(long, value_enum, default_value = "auto")]
    pub atomics: Atomics,
    /// Visible-surface algorithm: the z-buffer, the painter's algorithm (back to front by
    /// centroid depth, no depth test), or both side by side (painter left)
    #[arg(long, value_enum, default_value = "zbuffer")]
    pub visibility: VisibilityChoice,
    /// Quantise depth to N bits (1..=24) before the z-test, to show z-fighting [default: full f32]
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=24))]
    pub depth_bits: Option<u32>,
    /// Rasterizer: rastertoy's compute rasterizer, or the GPU's own (a render pipeline
    /// running the same fragment()), for comparison
    #[arg(long, value_enum, default_value = "compute")]
    pub raster: Raster,
    /// Vertex normals: from the file (else averaged), or averaged from face normals,
    /// unweighted (N_v = ΣN_i/‖ΣN_i‖), area- or angle-weighted
    #[arg(long, value_enum, default_value = "file")]
    pub normals: Normals,
}

#[derive(clap::Args)]
pub struct InputArgs {
    /// Set a shader parameter declared with `// @param` (repeatable), e.g. --set gloss=64
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Texture tex0: a PNG/JPEG file, builtin:uv-grid, builtin:checker[:N], builtin:tiny16 or builtin:white [default: builtin:uv-grid]
    #[arg(long)]
    pub tex0: Option<String>,
    /// Texture tex1 [default: builtin:checker]
    #[arg(long)]
    pub tex1: Option<String>,
    /// Texture tex2 [default: builtin:white]
    #[arg(long)]
    pub tex2: Option<String>,
    /// Texture tex3 [default: builtin:white]
    #[arg(long)]
    pub tex3: Option<String>,
    /// The filter that sample_filtered() uses (globals.texture_filter)
    #[arg(long, value_enum, default_value = "bilinear")]
    pub filter: Filter,
    /// Draw only this one of the shader's `// @panels`, by name or number from 1, e.g.
    /// --panel Gouraud [default: all of them, side by side]
    #[arg(long, value_name = "NAME")]
    pub panel: Option<String>,
}

/// `--mesh`'s long help: the formats, and every built-in with what it is.
fn mesh_help() -> String {
    let mut s = String::from(
        "Mesh: a Wavefront OBJ file (v, vt, vn, f; polygons are split into fans; \
         `v x y z r g b` vertex colours), or one of the built-ins:\n",
    );
    for (name, what) in rastertoy::scene::BUILTINS {
        s.push_str(&format!("  builtin:{name:<22} {what}\n"));
    }
    s
}

impl SessionArgs {
    /// The session these arguments ask for.
    pub fn spec(&self) -> SessionSpec {
        let (s, i) = (&self.scene, &self.inputs);
        SessionSpec {
            shader: self.shader.clone(),
            mesh: s.mesh.clone(),
            normals: s.normals,
            textures: [i.tex0.clone(), i.tex1.clone(), i.tex2.clone(), i.tex3.clone()],
            sets: i.set.clone(),
            size: s.size,
            camera: CameraSpec {
                eye: s.eye,
                target: s.target,
                up: Some(s.up),
                fov_y_deg: Some(s.fov),
                near: s.near,
                far: s.far,
            },
            atomics: s.atomics,
            raster: s.raster,
            view: s.view,
            cull: s.cull,
            visibility: s.visibility,
            depth_bits: s.depth_bits.unwrap_or(0),
            filter: i.filter,
            time: self.time,
            panel: i.panel.clone(),
        }
    }
}

pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WxH, like 800x600, not {s:?}"))?;
    let w: u32 = w.trim().parse().map_err(|_| format!("bad width in {s:?}"))?;
    let h: u32 = h.trim().parse().map_err(|_| format!("bad height in {s:?}"))?;
    if w == 0 || h == 0 || w > MAX_SIZE || h > MAX_SIZE {
        return Err(format!("each side must be 1..={MAX_SIZE}, got {w}x{h}"));
    }
    Ok((w, h))
}

pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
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

/// The shader file's `// rastertoy:` lines (line number, words), for errors about them.
static FILE_DEFAULTS: std::sync::OnceLock<(String, Vec<(usize, Vec<String>)>)> = std::sync::OnceLock::new();

/// "`x.obj` comes from line 9 of s.wgsl" when an error names a path that the shader
/// file's `// rastertoy:` line gave.
fn default_origin(message: &str) -> Option<String> {
    let (file, lines) = FILE_DEFAULTS.get()?;
    lines.iter().find_map(|(n, words)| {
        words
            .iter()
            .filter(|w| !w.starts_with("--") && w.len() > 2)
            .find(|w| message.contains(&format!("{w}:")) || message.contains(&format!("{w} ")))
            .map(|w| format!("`{w}` comes from the `// rastertoy:` line of {file} (line {n}); paths there are relative to the current folder"))
    })
}

/// What a `// rastertoy:` line may set: the scene (mesh, textures, camera, parameters,
/// views, size), never where anything is written or what else runs. A shader file is
/// shared; opening one must not overwrite the opener's files.
pub const FILE_OPTIONS: &[&str] = &[
    "--mesh",
    "--normals",
    "--tex0",
    "--tex1",
    "--tex2",
    "--tex3",
    "--filter",
    "--set",
    "--panel",
    "--eye",
    "--target",
    "--up",
    "--fov",
    "--near",
    "--far",
    "--cull",
    "--view",
    "--visibility",
    "--depth-bits",
    "--atomics",
    "--raster",
    "--size",
    "--time",
];

/// Checks the words of a `// rastertoy:` line (line `n` of `file`): only
/// [`FILE_OPTIONS`], each with its value.
fn check_file_options(file: &str, n: usize, words: &[String]) -> Result<(), String> {
    let mut i = 0;
    while i < words.len() {
        let w = &words[i];
        let (opt, inline) = match w.split_once('=') {
            Some((o, _)) => (o, true),
            None => (w.as_str(), false),
        };
        if !FILE_OPTIONS.contains(&opt) {
            return Err(format!(
                "{file}:{n}: a `// rastertoy:` line may set the scene only ({}), and `{w}` is not one of \
                 those: output paths and anything else that writes come from your command line, never \
                 from a shader file",
                FILE_OPTIONS.join(" ")
            ));
        }
        if !inline && words.get(i + 1).is_none() {
            return Err(format!("{file}:{n}: `{w}` in the `// rastertoy:` line needs a value"));
        }
        i += if inline { 1 } else { 2 };
    }
    Ok(())
}

/// What `check` says of a shader file's `// rastertoy:` lines: each may set only
/// [`FILE_OPTIONS`], and `render` must accept their values.
pub fn check_default_lines(file: &std::path::Path) -> Result<(), String> {
    let Ok(text) = rastertoy::shader::source::read_text_file(file) else {
        return Ok(()); // the shader's own check says why
    };
    let name = file.display().to_string();
    for (n, line) in text.lines().enumerate() {
        let Some(rest) = line.trim_start().strip_prefix("// rastertoy:") else {
            continue;
        };
        let words: Vec<String> = rest.split_whitespace().map(str::to_string).collect();
        check_file_options(&name, n + 1, &words)?;
        let mut argv = vec!["rastertoy".to_string(), "render".to_string(), name.clone()];
        argv.extend(words);
        if let Err(e) = Cli::try_parse_from(&argv) {
            let why = e.to_string();
            let first = why.lines().next().unwrap_or_default().trim_start_matches("error: ");
            return Err(format!("{name}:{}: the `// rastertoy:` line: {first}", n + 1));
        }
    }
    Ok(())
}

/// `// rastertoy: --mesh builtin:plane --tex0 builtin:checker` lines in a shader file
/// are default arguments for `run` and `render`: they go before the command line's own,
/// which override them. This is how each playground shader opens with one command.
/// They may set [`FILE_OPTIONS`] only.
pub fn with_file_defaults(mut args: Vec<std::ffi::OsString>) -> Result<Vec<std::ffi::OsString>, String> {
    let commands = ["render", "run", "check", "info", "bench", "help"];
    let first = args.get(1).and_then(|a| a.to_str()).map(str::to_string);
    let insert_at = match first.as_deref() {
        Some("render") | Some("run") => 2,
        Some(c) if commands.contains(&c) => return Ok(args),
        _ => 1,
    };
    let shader = args[insert_at.min(args.len())..]
        .iter()
        .filter_map(|a| a.to_str())
        .find(|a| a.ends_with(".wgsl") && !a.starts_with('-'))
        .map(PathBuf::from);
    let Some(text) = shader.and_then(|p| rastertoy::shader::source::read_text_file(&p).ok()) else {
        return Ok(args);
    };
    let mut defaults: Vec<std::ffi::OsString> = Vec::new();
    let mut lines = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if let Some(rest) = line.trim_start().strip_prefix("// rastertoy:") {
            defaults.extend(rest.split_whitespace().map(Into::into));
            lines.push((n + 1, rest.split_whitespace().map(str::to_string).collect::<Vec<_>>()));
        }
    }
    let name = args[insert_at.min(args.len())..]
        .iter()
        .filter_map(|a| a.to_str())
        .find(|a| a.ends_with(".wgsl") && !a.starts_with('-'))
        .unwrap_or_default()
        .to_string();
    for (n, words) in &lines {
        check_file_options(&name, *n, words)?;
    }
    let _ = FILE_DEFAULTS.set((name, lines));
    let tail = args.split_off(insert_at.min(args.len()));
    args.extend(defaults);
    args.extend(tail);
    Ok(args)
}

/// Mesa's Vulkan and EGL drivers print "XDG_RUNTIME_DIR is invalid" on every start
/// when it is unset (containers, CI). Point it at a private folder before any driver loads.
pub fn quiet_mesa() {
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

/// A session that failed to open, as the user should read it: diagnostics as they are
/// (each starts with `error:`), anything else as an error line.
pub fn report(e: &rastertoy::SessionError) {
    match e {
        rastertoy::SessionError::Shader(d) => rastertoy::shader::diagnostics::eprint_all(&d.0),
        other => {
            let message = other.to_string();
            eprintln!("error: {message}");
            if let Some(note) = default_origin(&message) {
                eprintln!("  = note: {note}");
            }
        }
    }
}

/// naga logs what its validator rejects at error level ("Returning Some(Handle([12]))
/// where Some([1]) is expected"), which rastertoy reports itself, plainly and at the
/// user's line: naga's records are demoted to debug (`RUST_LOG=naga=debug` shows them).
struct Logger(env_logger::Logger);

impl Logger {
    fn demoted<'a>(m: &log::Metadata<'a>) -> log::Metadata<'a> {
        let level = if m.target().starts_with("naga") {
            log::Level::Debug.max(m.level())
        } else {
            m.level()
        };
        log::Metadata::builder().level(level).target(m.target()).build()
    }
}

impl log::Log for Logger {
    fn enabled(&self, m: &log::Metadata) -> bool {
        self.0.enabled(&Logger::demoted(m))
    }

    fn log(&self, r: &log::Record) {
        let m = Logger::demoted(r.metadata());
        if self.0.enabled(&m) {
            self.0.log(
                &log::Record::builder()
                    .metadata(m)
                    .args(*r.args())
                    .module_path(r.module_path())
                    .file(r.file())
                    .line(r.line())
                    .build(),
            );
        }
    }

    fn flush(&self) {
        self.0.flush()
    }
}

/// `RUST_LOG` (default: warnings), with naga's messages at debug level.
pub fn init_logging() {
    let inner = env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).build();
    let max = inner.filter();
    if log::set_boxed_logger(Box::new(Logger(inner))).is_ok() {
        log::set_max_level(max);
    }
}

#[cfg(test)]
mod fuzz {
    //! The command line's value parsers and the `// rastertoy:` line check on generated
    //! words: they never panic, and what they accept is what they say.
    use super::*;

    fn words(seed: u64) -> Vec<String> {
        let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut next = move || {
            x ^= x >> 12;
            x ^= x << 25;
            x ^= x >> 27;
            x.wrapping_mul(0x2545_F491_4F6C_DD1D)
        };
        let pieces = [
            "--mesh",
            "--size",
            "-o",
            "--output=x.png",
            "--set",
            "k=1",
            "1,2,3",
            "nan",
            "inf",
            "-1e39",
            "16384x1",
            "0x0",
            "x",
            "",
            "=",
            "--fov",
            "--eye",
            "1,,2",
            "1,2,3,4",
            "99999999999x2",
            "--frames",
            "builtin:cube",
            "é",
            "--set=k=2",
            "--near",
            "--time",
        ];
        (0..next() % 8)
            .map(|_| pieces[(next() % pieces.len() as u64) as usize].to_string())
            .collect()
    }

    #[test]
    fn value_parsers_and_the_file_line_check_never_panic() {
        for seed in 0..20_000u64 {
            let w = words(seed);
            let joined = w.concat();
            if let Ok((a, b)) = parse_size(&joined) {
                assert!((1..=MAX_SIZE).contains(&a) && (1..=MAX_SIZE).contains(&b), "{joined:?}");
            }
            if let Ok(v) = parse_vec3(&joined) {
                assert!(v.is_finite(), "{joined:?}");
            }
            if check_file_options("f.wgsl", 1, &w).is_ok() {
                // accepted words are scene options, each with a value
                let mut i = 0;
                while i < w.len() {
                    let opt = w[i].split('=').next().unwrap_or_default();
                    assert!(FILE_OPTIONS.contains(&opt), "{w:?}");
                    i += if w[i].contains('=') { 1 } else { 2 };
                }
            }
        }
    }
}
