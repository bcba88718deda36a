//! `rastertoy render`: one image, a frame sequence, an animation or a video, headless.

use super::SessionArgs;
use anyhow::{bail, Result};
use rastertoy::process::stop_requested;
use rastertoy::process::{Alarm, Watchdog};
use rastertoy::sequence::{self, encode, Format, Hooks, Pipeline, Replay, Run};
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
    /// Write the panels of a `// @panels` shader (or of --visibility both) without their
    /// names at their feet and the lines between them, as the window shows them with the
    /// overlay hidden
    #[arg(long)]
    pub no_labels: bool,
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
            rastertoy::input::check_name_length(out)?;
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
    // the shader time of the last frame (the largest): --fps 1e-38 makes it infinite
    let last = frames.iter().copied().max().unwrap_or(0);
    let t = rastertoy::session::frame_time(args.session.time, last, args.fps);
    if args.session.time.is_finite() && !t.is_finite() {
        bail!(
            "frame {last} would be at shader time {t} (--time {} + {last}/--fps {}): give a larger --fps or an \
             earlier frame",
            args.session.time,
            args.fps
        );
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
            // a task that renders nothing while there is work is a misconfigured array:
            // it must not pass as done
            bail!(
                "shard {} selects no frames: the run has {all} frames for {} shards; give the job array at most \
                 {all} tasks",
                s.label(),
                s.count
            );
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
    // what a GLSL file's translation said (a channel nothing wires, say), and what this
    // adapter will do differently from the shader's text (Mesa's loop limit)
    let software = session.renderer.gpu().info.name.contains("llvmpipe");
    let said: Vec<_> = session
        .module
        .warnings
        .iter()
        .filter(|w| software || !w.message.contains("Mesa's software driver"))
        .cloned()
        .collect();
    rastertoy::shader::diagnostics::eprint_all(&said);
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
    if frames.len() > 1 && !session.module.moves && spec.orbit == 0.0 {
        eprintln!(
            "note: {} reads neither the time nor the frame number (globals.time, frame, delta, date) and keeps \
             no state in screen passes: its {} frames are the same picture",
            session.module.composition.root_user_file(),
            frames.len()
        );
    }
    // a shader whose buffers carry state draws frame f after frames 0..f: the frames
    // before the range, and those between its steps, are run and not written
    let mut extra = 0;
    if session.renderer.pass_set().keeps_state() {
        extra = Replay::new(spec.reset_every).count(&frames);
        if extra > 0 {
            eprintln!(
                "the shader's buffers carry state from frame to frame ({}): {extra} frames before and between \
                 the requested ones are run without being written, so that each frame equals a run from frame 0",
                session.renderer.pass_set().describe()
            );
        }
    }
    let progress = std::sync::Mutex::new(Progress::new(frames.len(), extra));
    let start = std::time::Instant::now();
    let hooks = RenderHooks {
        watchdog: &watchdog,
        progress: &progress,
        timeout: args.timeout,
    };
    let run = Run {
        fps: args.fps,
        hooks: &hooks,
    };
    let output = args.output.clone();
    let writer = match &format {
        Format::Images => "the file writers".to_string(),
        Format::Video(_) => "ffmpeg".to_string(),
        Format::Raw => "the program reading stdout".to_string(),
        _ => "the encoder".to_string(),
    };
    // the panels' names on the picture, as the window shows them
    let labels = if args.no_labels {
        Vec::new()
    } else {
        rastertoy::session::panel_labels(&session.module.panels, &spec.panels(&session.module.panels)?)
    };
    let report = run.render(&mut session, &frames, &mut |_, f, mut image| {
        rastertoy::sequence::labels::label_panels(&mut image, &labels);
        let path = matches!(format, Format::Images).then(|| sequence::frame_path(&output, f, several));
        // a writer that stops taking frames holds this send: the watchdog names it
        set_stage(format!("waiting for {writer} to take frame {f}"));
        pipeline.send(path, image)?;
        lock(&progress).delivered(f);
        Ok(())
    });
    set_stage(format!("waiting for {writer} to finish the last frames"));
    lock(&progress).finish();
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

/// What a render run tells and asks: its stages to the watchdog, its frames to the
/// progress, and `--timeout` as the budget of a replay.
struct RenderHooks<'a> {
    watchdog: &'a Watchdog<String>,
    progress: &'a std::sync::Mutex<Progress>,
    timeout: f64,
}

impl Hooks for RenderHooks<'_> {
    fn stage(&self, what: String) {
        self.watchdog.set(what);
    }

    fn progress(&self, what: String) {
        self.watchdog.update(what);
    }

    fn frame_run(&self, _frame: u32, _written: bool) {
        lock(self.progress).ran();
    }

    fn budget(&self) -> Option<std::time::Duration> {
        (self.timeout > 0.0).then(|| std::time::Duration::from_secs_f64(self.timeout))
    }
}

fn lock<T>(m: &std::sync::Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// A progress bar with frames/s and the time left on a terminal; a plain line every
/// 5 s otherwise. The time left counts every frame still to run, the frames a stateful
/// shader replays without writing them included.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    total: usize,
    /// frames to run in all (written and replayed), and run so far
    work: u64,
    ran: u64,
    written: usize,
    start: std::time::Instant,
    said: std::time::Instant,
}

impl Progress {
    fn new(total: usize, replayed: u64) -> Progress {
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
            work: total as u64 + replayed,
            ran: 0,
            written: 0,
            start: now,
            said: now,
        }
    }

    /// A frame was run (written or replayed).
    fn ran(&mut self) {
        self.ran += 1;
    }

    /// Frame `frame` was handed to the writer.
    fn delivered(&mut self, frame: u32) {
        self.written += 1;
        let done = self.written;
        if let Some(b) = &self.bar {
            b.set_position(done as u64);
            b.set_message(format!("frame {frame}"));
        } else if self.total > 1 && (self.said.elapsed().as_secs_f64() >= 5.0) {
            let t = self.start.elapsed().as_secs_f64();
            // frames run a second, replayed ones too: the time left is the frames left to run
            let rate = self.ran as f64 / t.max(1e-9);
            eprintln!(
                "frame {frame}: {done} of {} done, {:.1} frames/s, about {:.0} s left",
                self.total,
                done as f64 / t.max(1e-9),
                self.work.saturating_sub(self.ran) as f64 / rate.max(1e-9)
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
