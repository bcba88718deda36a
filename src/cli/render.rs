//! `rastertoy render`: one image or a frame sequence, headless.

use super::SessionArgs;
use anyhow::{bail, Result};
use rastertoy::{Gpu, Session};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

#[derive(clap::Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub session: SessionArgs,
    /// Number of frames; with more than one, {frame} in --output is the frame number (else -NNNN is added)
    #[arg(long, default_value_t = 1)]
    pub frames: u32,
    /// Frames per second of a sequence (time step 1/fps)
    #[arg(long, default_value_t = 30.0)]
    pub fps: f32,
    /// Output image: .png, or .jpg
    #[arg(short, long, default_value = "rastertoy.png")]
    pub output: PathBuf,
    /// Give up when one stage takes this many seconds (building the shader's pipelines,
    /// or one frame), naming it, with exit status 124; 0 for no limit
    #[arg(long, default_value_t = 300.0, value_name = "SECONDS")]
    pub timeout: f64,
}

/// What `render` is doing, for its watchdog.
struct Stage {
    what: String,
    since: std::time::Instant,
}

/// Watches `stage`: says "still …" every 5 s after the first 3 s of a stage, and ends
/// the process when one stage (the pipelines' build, a frame) has taken `timeout`
/// seconds (0: never). The GPU may be stuck in the driver: the process leaves without waiting for it.
fn watchdog(stage: Arc<std::sync::Mutex<Stage>>, timeout: f64) {
    std::thread::spawn(move || {
        let mut said = std::time::Instant::now();
        loop {
            std::thread::sleep(std::time::Duration::from_millis(250));
            let (what, t) = {
                let s = stage.lock().unwrap_or_else(|e| e.into_inner());
                (s.what.clone(), s.since.elapsed())
            };
            if t.as_secs_f64() > 3.0 && said.elapsed().as_secs_f64() > 5.0 {
                eprintln!("still {what} ({:.0} s)…", t.as_secs_f64());
                said = std::time::Instant::now();
            }
            if timeout > 0.0 && t.as_secs_f64() > timeout {
                eprintln!(
                    "error: --timeout {timeout} s ran out while {what} ({:.0} s in it); a shader's pipelines can take \
                     minutes to build on a software driver (large private arrays, long unrolled loops), and a \
                     frame as long as its fragment() takes per pixel: --timeout 0 waits for ever",
                    t.as_secs_f64()
                );
                use std::io::Write;
                let _ = std::io::stderr().flush();
                // SAFETY: ends the process; nothing after it runs
                unsafe { libc::_exit(124) }
            }
        }
    });
}

fn frame_path(output: &Path, frame: u32, frames: u32) -> PathBuf {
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

pub fn render(args: RenderArgs) -> Result<ExitCode> {
    if args.frames == 0 {
        bail!("--frames must be at least 1");
    }
    if !(args.fps > 0.0 && args.fps.is_finite()) {
        bail!("--fps must be a positive number");
    }
    // where the images go, before anything is done
    rastertoy::input::check_image_path(&frame_path(&args.output, 0, args.frames)).map_err(anyhow::Error::msg)?;
    if !(args.timeout >= 0.0) {
        bail!("--timeout is in seconds, 0 or more");
    }
    let spec = args.session.spec();
    let stage = Arc::new(std::sync::Mutex::new(Stage {
        what: "reading the inputs".into(),
        since: std::time::Instant::now(),
    }));
    let set_stage = |what: String| {
        let mut s = stage.lock().unwrap_or_else(|e| e.into_inner());
        *s = Stage {
            what,
            since: std::time::Instant::now(),
        };
    };
    watchdog(stage.clone(), args.timeout);
    // the inputs first: a bad path fails before a device opens
    let opened = spec.load().and_then(|loaded| {
        set_stage("building the shader's pipelines".into());
        Session::from_loaded(Arc::new(Gpu::new()?), &spec, loaded)
    });
    let mut session = match opened {
        Ok(s) => s,
        Err(e) => {
            super::report(&e);
            return Ok(ExitCode::from(1));
        }
    };
    // what this adapter will do differently from the shader's text
    if session.renderer.gpu().info.name.contains("llvmpipe") {
        rastertoy::shader::diagnostics::eprint_all(&session.module.warnings);
    }
    let (w, h) = spec.size;
    for i in 0..args.frames {
        set_stage(if i == 0 {
            // llvmpipe (lavapipe) compiles a pipeline's shader at its first dispatch
            "rendering frame 0 (the first frame also builds the shader's pipelines in the driver)".into()
        } else {
            format!("rendering frame {i}")
        });
        let image = session.render_image(&session.frame(i, args.fps))?;
        let path = frame_path(&args.output, i, args.frames);
        rastertoy::input::write_image(&path, &image).map_err(anyhow::Error::msg)?;
        if args.frames == 1 {
            eprintln!(
                "wrote {} ({w}x{h}, {}, {})",
                path.display(),
                rastertoy::plural(session.mesh.triangle_count() as u64, "triangle"),
                if session.renderer.atomics64() {
                    "64-bit atomics"
                } else {
                    "32-bit atomics"
                }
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
