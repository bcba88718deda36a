//! `rastertoy render`: one image or a frame sequence, headless.

use super::SessionArgs;
use anyhow::{bail, Context, Result};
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
    /// Output PNG
    #[arg(short, long, default_value = "rastertoy.png")]
    pub output: PathBuf,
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
    let spec = args.session.spec();
    // the inputs first: a bad path fails before a device opens
    let opened = spec
        .load()
        .and_then(|loaded| Session::from_loaded(Arc::new(Gpu::new()?), &spec, loaded));
    let mut session = match opened {
        Ok(s) => s,
        Err(e) => {
            super::report(&e);
            return Ok(ExitCode::from(1));
        }
    };
    let (w, h) = spec.size;
    for i in 0..args.frames {
        let image = session.render_image(&session.frame(i, args.fps))?;
        let path = frame_path(&args.output, i, args.frames);
        image
            .save(&path)
            .with_context(|| format!("cannot write {}", path.display()))?;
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
