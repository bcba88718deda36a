//! The command line: the arguments `run` and `render` share, and one file per
//! subcommand. Everything they do goes through the library's session path.

pub mod bench;
pub mod check;
pub mod import;
pub mod info;
pub mod inspect;
pub mod lsp;
pub mod prelude;
pub mod render;
pub mod run;
pub mod test;

use clap::{Parser, Subcommand};
pub use rastertoy::args::{check_file_options, file_default_lines, SessionArgs};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "rastertoy",
    version,
    about = "A live WGSL shader playground whose pixels come from a compute-shader rasterizer",
    long_about = "rastertoy rasterizes triangle meshes in compute shaders: a visibility buffer \
                  written with 64-bit atomicMin of (depth | triangle id), then your WGSL \
                  fragment() once per covered pixel, then, if you write them, screen passes \
                  over the whole picture (buffer_a … buffer_d, which keep state from frame to frame, \
                  and image; docs/shader-api.md).\n\n\
                  Environment: WGPU_BACKEND (vulkan, gl) and WGPU_ADAPTER_NAME pick the adapter; \
                  RASTERTOY_GPU_MEMORY_MB is the GPU memory meshes may take (on a CPU adapter, \
                  half the machine's free memory); RASTERTOY_BLESS=1|all blesses goldens (test); \
                  SLURM_ARRAY_TASK_ID and JOB_COMPLETION_INDEX shard render sequences and test \
                  suites; RUST_LOG=debug shows more."
)]
#[command(
    after_help = WINDOW_KEYS,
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

/// The window's keys and mouse, for `--help` (the README's table says more).
pub const WINDOW_KEYS: &str = "\
In the window:
  left drag, right or middle drag, wheel   orbit, pan, zoom (globals.mouse follows the left button)
  Shift + left drag   the shader's mouse alone, the camera still (paints cells in life.wgsl)
  Space               pause everything that moves: the time, globals.frame, the screen passes
  → / ←               while paused: step one frame (← steps the time back)
  R                   reset: the camera home, the screen passes cleared, globals.frame to 0
  S or F12            screenshot PNG of the rendered pixels in the current folder (never over a file)
  Ctrl+click          pixel inspector: triangle id, barycentrics, depth, varyings; the triangles the z-test
                      compared there; every value of your fragment() there, by line (`rastertoy inspect`)
  Ctrl+arrow keys     the inspector's neighbouring pixel
  F1 or Tab           show or hide the overlay (click its title to open it)
  Esc                 quit
A shader with errors opens on the default shader with the errors shown, until a save fixes it.";

#[derive(Subcommand)]
pub enum Command {
    /// Open the playground window on a shader; saving the file updates the picture (the default command)
    #[command(after_help = WINDOW_KEYS)]
    Run(run::RunArgs),
    /// Render headless: an image, a poster past the adapter's size (in tiles), PNG frames, a GIF, an APNG, a video (ffmpeg) or raw frames
    Render(render::RenderArgs),
    /// Why a pixel is what it is: the triangles that competed for it in the z-test, and the values of your shader there
    Inspect(inspect::InspectArgs),
    /// Validate shader files without rendering; exit 0 when all are valid, 1 otherwise.
    Check(check::CheckArgs),
    /// Print the adapter, backend and driver, and whether 64-bit atomics are in use.
    Info,
    /// Time fixed scenes (median and p95 frame time); figures, never pass/fail.
    Bench(bench::BenchArgs),
    /// Render tests of your shaders: each case against its golden image; --bless writes goldens.
    Test(test::TestArgs),
    /// Read a Shadertoy JSON export (offline) into a folder of passes that `rastertoy DIR` opens.
    Import(import::ImportArgs),
    /// A language server over stdio for your editor: check's diagnostics as you type, hover
    /// docs, completion and go to definition for the prelude (docs/editors.md)
    Lsp(lsp::LspArgs),
    /// Write the prelude as a WGSL file, for an editor's own WGSL language server (docs/editors.md)
    Prelude(prelude::PreludeArgs),
}

/// The shader file's `// rastertoy:` lines (line number, words), and the options the
/// command line gives itself (which override the lines'), for errors about them.
struct FileDefaults {
    file: String,
    lines: Vec<(usize, Vec<String>)>,
    own: Vec<String>,
}

static FILE_DEFAULTS: std::sync::OnceLock<FileDefaults> = std::sync::OnceLock::new();

/// "`--mesh x.obj` comes from the `// rastertoy:` line of s.wgsl (line 9)" when an error
/// names an option, or a value, that a shader file's `// rastertoy:` line gave (and the
/// command line did not give again).
fn default_origin(message: &str) -> Option<String> {
    let d = FILE_DEFAULTS.get()?;
    line_origin(&d.file, &d.lines, &d.own, message)
}

/// The options of `lines` that `message` is about: named by their flag (`--eye`) or
/// their value (`spott.obj`, `"spott"` for `builtin:spott`), as a note.
fn line_origin(file: &str, lines: &[(usize, Vec<String>)], own: &[String], message: &str) -> Option<String> {
    lines.iter().find_map(|(n, words)| {
        let mut named = Vec::new();
        let mut paths = false;
        for (i, w) in words.iter().enumerate() {
            if !w.starts_with("--") || own.contains(w) {
                continue;
            }
            let value = words.get(i + 1).filter(|v| !v.starts_with("--"));
            let by_value = value.is_some_and(|v| {
                v.len() > 2
                    && (message.contains(&format!("{v}:"))
                        || message.contains(&format!("{v} "))
                        || v.strip_prefix("builtin:")
                            .is_some_and(|b| message.contains(&format!("\"{}\"", b.split(':').next().unwrap_or(b)))))
            });
            if message.contains(w.as_str()) || by_value {
                paths |= by_value && value.is_some_and(|v| !v.starts_with("builtin:"));
                named.push(value.map_or(w.clone(), |v| format!("{w} {v}")));
            }
        }
        (!named.is_empty()).then(|| {
            format!(
                "`{}` {} from the `// rastertoy:` line of {file} (line {n}){}",
                named.join(" "),
                if named.len() == 1 { "comes" } else { "come" },
                if paths {
                    "; paths there are relative to the current folder"
                } else {
                    ""
                }
            )
        })
    })
}

/// Why `check` refuses a shader file's `// rastertoy:` lines.
pub enum LineError {
    /// an option a line may not set, or one clap refuses: a usage error (exit status 2,
    /// as `render` and `run` give)
    Usage(String),
    /// a scene `render` would refuse (a mesh that does not load, a camera without a
    /// direction): exit status 1, as `render` gives
    Scene(String),
}

/// What `check` says of a shader file's `// rastertoy:` lines: each may set only
/// [`FILE_OPTIONS`], `render` must accept their values, and the scene they set must be
/// one `render` draws.
pub fn check_default_lines(file: &std::path::Path) -> Result<(), LineError> {
    let Ok(text) = rastertoy::shader::source::read_text_file(file) else {
        return Ok(()); // the shader's own check says why
    };
    check_default_lines_of(&file.display().to_string(), &text)
}

/// [`check_default_lines`] of a file `name` whose text is `text` (an editor's buffer).
pub fn check_default_lines_of(name: &str, text: &str) -> Result<(), LineError> {
    let name = name.to_string();
    let lines = file_default_lines(text);
    let mut argv = vec!["rastertoy".to_string(), "render".to_string(), name.clone()];
    for (n, words) in &lines {
        check_file_options(&name, *n, words).map_err(|e| LineError::Usage(e.to_string()))?;
        let mut one = argv[..3].to_vec();
        one.extend(words.iter().cloned());
        if let Err(e) = Cli::try_parse_from(&one) {
            let why = e.to_string();
            let first = why.lines().next().unwrap_or_default().trim_start_matches("error: ");
            return Err(LineError::Usage(format!(
                "{name}:{n}: the `// rastertoy:` line: {first}"
            )));
        }
        argv.extend(words.iter().cloned());
    }
    if lines.is_empty() {
        return Ok(());
    }
    let Ok(Cli {
        command: Some(Command::Render(args)),
        ..
    }) = Cli::try_parse_from(&argv)
    else {
        return Ok(());
    };
    args.session.spec().check_scene().map_err(|e| {
        let message = e.to_string();
        let n = lines
            .iter()
            .find(|(n, w)| line_origin(&name, &[(*n, w.clone())], &[], &message).is_some())
            .map_or(lines[0].0, |(n, _)| *n);
        LineError::Scene(format!("{name}:{n}: the `// rastertoy:` line: {message}"))
    })
}

/// `// rastertoy: --mesh builtin:plane --tex0 builtin:checker` lines in a shader file
/// are default arguments for `run` and `render`: they go before the command line's own,
/// which override them. This is how each playground shader opens with one command.
/// They may set [`FILE_OPTIONS`] only.
pub fn with_file_defaults(mut args: Vec<std::ffi::OsString>) -> Result<Vec<std::ffi::OsString>, String> {
    let commands = [
        "render", "run", "inspect", "check", "info", "bench", "test", "import", "lsp", "prelude", "help",
    ];
    let first = args.get(1).and_then(|a| a.to_str()).map(str::to_string);
    let insert_at = match first.as_deref() {
        Some("render") | Some("run") | Some("inspect") => 2,
        Some(c) if commands.contains(&c) => return Ok(args),
        _ => 1,
    };
    open_folders(&mut args, insert_at);
    let shader = args[insert_at.min(args.len())..]
        .iter()
        .filter_map(|a| a.to_str())
        .find(|a| is_shader_file(a) && !a.starts_with('-'))
        .map(PathBuf::from);
    let Some(text) = shader.and_then(|p| rastertoy::shader::source::read_text_file(&p).ok()) else {
        return Ok(args);
    };
    let lines = file_default_lines(&text);
    let defaults: Vec<std::ffi::OsString> = lines.iter().flat_map(|(_, w)| w.iter().map(Into::into)).collect();
    let name = args[insert_at.min(args.len())..]
        .iter()
        .filter_map(|a| a.to_str())
        .find(|a| is_shader_file(a) && !a.starts_with('-'))
        .unwrap_or_default()
        .to_string();
    for (n, words) in &lines {
        check_file_options(&name, *n, words).map_err(|e| e.to_string())?;
    }
    let tail = args.split_off(insert_at.min(args.len()));
    let own = tail
        .iter()
        .filter_map(|a| a.to_str())
        .filter(|a| a.starts_with("--"))
        .map(|a| a.split('=').next().unwrap_or(a).to_string())
        .collect();
    let _ = FILE_DEFAULTS.set(FileDefaults { file: name, lines, own });
    args.extend(defaults);
    args.extend(tail);
    Ok(args)
}

/// A folder of Shadertoy passes given as the shader (`rastertoy render DIR …`) is its
/// image file, from the word at `from` on: a folder that is not the value of an option
/// that takes a path.
fn open_folders(args: &mut [std::ffi::OsString], from: usize) {
    let takes_path = ["--include-dir", "-o", "--output", "--screenshot"];
    for i in from..args.len() {
        if i > from && args[i - 1].to_str().is_some_and(|p| takes_path.contains(&p)) {
            continue;
        }
        let path = std::path::Path::new(&args[i]);
        if path.is_dir() {
            if let Some(image) = rastertoy::shader::glsl::project::image_file(path) {
                args[i] = image.into();
                return;
            }
        }
    }
}

/// Whether a command-line word names a shader file (WGSL, or a GLSL fragment file).
fn is_shader_file(a: &str) -> bool {
    [".wgsl", ".frag", ".glsl", ".fs"].iter().any(|e| a.ends_with(e))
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
