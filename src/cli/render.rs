//! `rastertoy render`: one image, a frame sequence, an animation or a video, headless.

use super::SessionArgs;
use anyhow::{bail, Result};
use rastertoy::process::{Alarm, Watchdog};
use rastertoy::sequence::run::{catch_stop_signals, stop_requested};
use rastertoy::sequence::{self, encode, Format, Pipeline, Replay, Run};
use rastertoy::shard::{self, Shard};
use rastertoy::{Gpu, Session};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

#[derive(clap::Args)]
#[command(
    after_long_help = "Frame f is drawn at time --time + f/--fps, whichever run or machine renders \
    it. A shader with buffer passes (buffer_a … buffer_d) keeps state from frame to frame: frame f is the \
    picture after frames 0..f, so the frames before a range or a shard, and between its steps, are run \
    without being written (--frames 63-63 is the picture after 64 frames). Each file is written under a \
    temporary name and renamed when complete: an interrupted run leaves only complete frames. Ctrl-C (or SIGTERM) stops after the frame in flight and says how far it got; \
    --skip-existing resumes. Exit status: 0 done, 1 an error, 124 --timeout ran out, 130/143 stopped \
    by Ctrl-C/SIGTERM."
)]
pub struct RenderArgs {
    #[command(flatten)]
    pub session: SessionArgs,
    /// Frames: N (0 to N-1), A-B (both included), A-B:STEP, or a list such as 1,5,9-12
    #[arg(long, default_value = "1", value_name = "RANGE")]
    pub frames: String,
    /// Frames per second: frame f is at --time + f/fps
    #[arg(long, default_value_t = 30.0)]
    pub fps: f32,
    /// Output: .png or .jpg (one file per frame: {frame} or #### in the name is the frame
    /// number, else -NNNN is added), .gif, .apng (an animated PNG), .mp4, .webm, .mkv or
    /// .mov (a video, by ffmpeg on PATH), or - (raw RGBA8 frames on stdout)
    #[arg(short, long, default_value = "rastertoy.png")]
    pub output: PathBuf,
    /// Give up when one stage takes this many seconds (building the shader's pipelines,
    /// or one frame), naming it, with exit status 124; 0 for no limit
    #[arg(long, default_value_t = 300.0, value_name = "SECONDS")]
    pub timeout: f64,
    /// Render the M-th of N contiguous chunks of the frames (from 1). Without it, a Slurm
    /// job array (SLURM_ARRAY_TASK_ID, _COUNT, _MIN) or a Kubernetes Indexed Job
    /// (JOB_COMPLETION_INDEX with --shard-count) picks the chunk
    #[arg(long, value_name = "M/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// The number of chunks, with JOB_COMPLETION_INDEX (or to override SLURM_ARRAY_TASK_COUNT)
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub shard_count: Option<u32>,
    /// Skip the frames whose file exists (complete, since files are renamed into place): resumes a run
    #[arg(long)]
    pub skip_existing: bool,
    /// Render in tiles of at most WxH pixels, seamlessly [default: the largest the adapter's
    /// storage binding holds, only when the image does not fit whole]
    #[arg(long, value_name = "WxH", value_parser = rastertoy::args::parse_size)]
    pub tile_size: Option<(u32, u32)>,
}

/// Watches `render`'s stages: says "still …" every 5 s after the first 3 s of a stage,
/// and ends the process when one stage (the pipelines' build, a frame) has taken
/// `timeout` seconds (0: never). The GPU may be stuck in the driver: the process leaves
/// without waiting for it.
fn watchdog(timeout: f64) -> Watchdog<String> {
    Watchdog::start(timeout, move |alarm| match alarm {
        Alarm::Still(what, t) => eprintln!("still {what} ({:.0} s)…", t.as_secs_f64()),
        Alarm::Timeout(what, t) => {
            eprintln!(
                "error: --timeout {timeout} s ran out while {what} ({:.0} s in it); a shader's pipelines can take \
                 minutes to build on a software driver (large private arrays, long unrolled loops), and a \
                 frame as long as its fragment() takes per pixel: --timeout 0 waits for ever",
                t.as_secs_f64()
            );
            rastertoy::process::exit_now(124)
        }
    })
}

/// "1-12", "1,5,9-12": the frames, short.
fn describe(frames: &[u32]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < frames.len() {
        let mut j = i;
        while j + 1 < frames.len() && frames[j + 1] == frames[j] + 1 {
            j += 1;
        }
        parts.push(if i == j {
            frames[i].to_string()
        } else {
            format!("{}-{}", frames[i], frames[j])
        });
        i = j + 1;
    }
    if parts.len() > 6 {
        format!("{} … {}", parts[..3].join(","), parts[parts.len() - 2..].join(","))
    } else {
        parts.join(",")
    }
}

/// `-o` as the user reads it: `-` is stdout.
fn output_name(out: &std::path::Path) -> String {
    if out == std::path::Path::new("-") {
        "stdout (-o -)".into()
    } else {
        out.display().to_string()
    }
}

/// Where the frames go, checked before any work.
fn plan_output(args: &RenderArgs, format: &Format, several: bool) -> Result<()> {
    let out = &args.output;
    match format {
        Format::Images => {
            let first = sequence::frame_path(out, 0, several);
            if several {
                if let Some(dir) = first.parent().filter(|d| !d.as_os_str().is_empty() && !d.exists()) {
                    std::fs::create_dir_all(dir)
                        .map_err(|e| anyhow::anyhow!("cannot make the folder {}: {e}", dir.display()))?;
                    eprintln!("made the folder {}", dir.display());
                }
            }
            rastertoy::input::check_image_path(&first).map_err(anyhow::Error::msg)?;
        }
        Format::Raw => {}
        single => {
            if sequence::has_pattern(out) {
                bail!(
                    "{}: an animation or a video is one file; {{frame}} and # number image files (.png, .jpg)",
                    out.display()
                );
            }
            let dir = match out.parent() {
                Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                _ => PathBuf::from("."),
            };
            if !dir.is_dir() {
                let what = if dir.exists() {
                    "is a file, not a folder"
                } else {
                    "does not exist"
                };
                bail!("cannot write {}: {} {what}", out.display(), dir.display());
            }
            if let Format::Video(ext) = single {
                if encode::find_ffmpeg().is_none() {
                    bail!(
                        "{} needs ffmpeg, and there is none on PATH: install it (apt-get install ffmpeg), or write PNG \
                         frames (-o frames/frame_####.png) and assemble them with: ffmpeg -framerate {} -i \
                         frames/frame_%04d.png out.{ext}",
                        out.display(),
                        args.fps
                    );
                }
            }
        }
    }
    Ok(())
}

pub fn render(args: RenderArgs) -> Result<ExitCode> {
    let mut frames = sequence::parse_frames(&args.frames).map_err(anyhow::Error::msg)?;
    if !(args.fps > 0.0 && args.fps.is_finite()) {
        bail!("--fps must be a positive number");
    }
    if !(args.timeout >= 0.0) {
        bail!("--timeout is in seconds, 0 or more");
    }
    let format = Format::of(&args.output).map_err(anyhow::Error::msg)?;
    let several = frames.len() > 1;
    // a job array's environment shards a sequence of image files only: a single image,
    // an animation or a video in an array task renders whole
    let shard = match args.shard {
        Some(s) => Some((s, "--shard".to_string())),
        None if several && format == Format::Images => {
            shard::from_env(|k| std::env::var(k).ok(), args.shard_count).map_err(anyhow::Error::msg)?
        }
        None => None,
    };
    if let Some((s, from)) = &shard {
        if format.is_single_file() {
            bail!(
                "--shard renders part of a sequence, and {} is one {}: shard into image files \
                 (-o frames/frame_####.png), then assemble them",
                output_name(&args.output),
                if format == Format::Raw { "stream" } else { "file" }
            );
        }
        let all = frames.len();
        frames = frames[s.chunk(all)].to_vec();
        eprintln!(
            "shard {} (from {from}): frames {} ({} of {all})",
            s.label(),
            if frames.is_empty() {
                "none".into()
            } else {
                describe(&frames)
            },
            frames.len()
        );
        if frames.is_empty() {
            return Ok(ExitCode::SUCCESS);
        }
    }
    plan_output(&args, &format, several)?;
    if args.skip_existing {
        if format.is_single_file() {
            bail!(
                "--skip-existing resumes a sequence of image files; {} is one file or stream",
                output_name(&args.output)
            );
        }
        let before = frames.len();
        frames.retain(|&f| !sequence::frame_path(&args.output, f, several).exists());
        if frames.len() < before {
            eprintln!("skipping {} frames that exist", before - frames.len());
        }
        if frames.is_empty() {
            eprintln!("every frame exists: nothing to render");
            return Ok(ExitCode::SUCCESS);
        }
    }
    let mut spec = args.session.spec();
    spec.posters = rastertoy::session::Posters::Auto(args.tile_size);
    let watchdog = watchdog(args.timeout);
    let set_stage = |what: String| watchdog.set(what);
    set_stage("reading the inputs".into());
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
    if let Some(plan) = session.poster_plan() {
        eprintln!("{plan}");
    }
    let pipeline = match &format {
        // three: one may wait on a file system's sync while the others encode
        // a poster's frames are large: one is written while the next renders
        Format::Images if session.poster.is_some() => Pipeline::files(1, 0),
        Format::Images => Pipeline::files(3, 6),
        f => Pipeline::stream(
            encode::open(f, &args.output, spec.size, args.fps, frames.len()).map_err(anyhow::Error::msg)?,
            2,
        ),
    };
    if several {
        catch_stop_signals();
    }
    // a shader whose buffers carry state draws frame f after frames 0..f: the frames
    // before the range, and those between its steps, are run and not written
    if session.renderer.pass_set().keeps_state() {
        let extra = Replay::new(spec.reset_every).count(&frames);
        if extra > 0 {
            eprintln!(
                "the shader's buffers carry state from frame to frame ({}): {extra} frames before and between \
                 the requested ones are run without being written, so that each frame equals a run from frame 0",
                session.renderer.pass_set().describe()
            );
        }
    }
    let mut progress = Progress::new(frames.len());
    let start = std::time::Instant::now();
    let stop = || stop_requested().is_some();
    let run = Run {
        fps: args.fps,
        on_stage: &set_stage,
        stop: &stop,
    };
    let output = args.output.clone();
    let report = run.render(&mut session, &frames, &mut |k, f, image| {
        let path = matches!(format, Format::Images).then(|| sequence::frame_path(&output, f, several));
        pipeline.send(path, image)?;
        progress.step(k + 1, f);
        Ok(())
    });
    set_stage("writing the last frames".into());
    progress.finish();
    let done = report.done;
    let stopped = if report.stopped {
        stop_requested().unwrap_or(libc::SIGINT)
    } else {
        0
    };
    let mut failure = report.failure.map(|e| e.to_string());
    let complete = failure.is_none() && (stopped == 0 || format != Format::Apng);
    let finished = pipeline.finish(complete);
    let elapsed = start.elapsed().as_secs_f64();
    let written = match finished {
        Err(e) => {
            eprintln!("error: {}", failure.take().unwrap_or(e.to_string()));
            return Ok(ExitCode::from(1));
        }
        Ok(w) => w,
    };
    if let Some(e) = failure {
        eprintln!("error: {e}");
        return Ok(ExitCode::from(1));
    }
    let (w, h) = spec.size;
    if stopped != 0 && done == 0 {
        eprintln!(
            "stopped by {} before the first frame was written: nothing was written",
            if stopped == libc::SIGINT { "Ctrl-C" } else { "SIGTERM" }
        );
        return Ok(ExitCode::from(128 + stopped as u8));
    }
    if stopped != 0 {
        let last = frames[done.saturating_sub(1)];
        let said = match (&format, &written) {
            (Format::Images, _) => format!(
                "wrote {done} of {} frames (the last, frame {last}); the same command with --skip-existing resumes",
                frames.len()
            ),
            (_, Some(what)) => format!("{what}: the first {done} of {} frames", frames.len()),
            (_, None) => "an APNG declares its frame count before its frames: nothing was written".into(),
        };
        eprintln!(
            "stopped by {} after frame {last}: {said}",
            if stopped == libc::SIGINT { "Ctrl-C" } else { "SIGTERM" }
        );
        return Ok(ExitCode::from(128 + stopped as u8));
    }
    if !several {
        eprintln!(
            "wrote {} ({w}x{h}, {}, {})",
            written.unwrap_or_else(|| sequence::frame_path(&args.output, frames[0], false)
                .display()
                .to_string()),
            rastertoy::plural(session.mesh.triangle_count() as u64, "triangle"),
            if session.renderer.atomics64() {
                "64-bit atomics"
            } else {
                "32-bit atomics"
            }
        );
    } else {
        let mut sorted = report.render_seconds.clone();
        sorted.sort_by(f64::total_cmp);
        let median = sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
        let steady = report.first_delivered.map_or(0.0, |t| {
            done.saturating_sub(1) as f64 / t.elapsed().as_secs_f64().max(1e-9)
        });
        // the loop's time per frame is the slowest of rendering, reading back and (when
        // the writers fall behind) writing
        eprintln!(
            "wrote {} in {elapsed:.2} s: {:.1} frames/s, {steady:.1} after the first (median {:.1} ms a frame)",
            written.unwrap_or_else(|| format!("{done} frames to {}", args.output.display())),
            done as f64 / elapsed.max(1e-9),
            median * 1000.0,
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// A progress bar with frames/s and the time left on a terminal; a plain line every
/// 5 s otherwise.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    total: usize,
    start: std::time::Instant,
    said: std::time::Instant,
}

impl Progress {
    fn new(total: usize) -> Progress {
        let bar = (total > 1 && std::io::stderr().is_terminal()).then(|| {
            let b = indicatif::ProgressBar::new(total as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:30.cyan/blue} {pos}/{len} frames · {per_sec} · {eta} left · {msg}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b
        });
        let now = std::time::Instant::now();
        Progress {
            bar,
            total,
            start: now,
            said: now,
        }
    }

    fn step(&mut self, done: usize, frame: u32) {
        if let Some(b) = &self.bar {
            b.set_position(done as u64);
            b.set_message(format!("frame {frame}"));
        } else if self.total > 1 && (self.said.elapsed().as_secs_f64() >= 5.0) {
            let t = self.start.elapsed().as_secs_f64();
            let rate = done as f64 / t.max(1e-9);
            eprintln!(
                "frame {frame}: {done} of {} done, {rate:.1} frames/s, about {:.0} s left",
                self.total,
                (self.total - done) as f64 / rate.max(1e-9)
            );
            self.said = std::time::Instant::now();
        }
    }

    fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}
