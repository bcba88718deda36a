//! Running a sequence: the requested frames rendered in order, each read back while the
//! next renders, and handed to a writer; a shader whose buffers carry state has the
//! frames before and between them run too (its [`Replay`]); a stop (Ctrl-C, SIGTERM,
//! or the caller's own) is honoured between frames. `render` drives it; tests and
//! tools drive it the same way without a subprocess.

use super::EncodeError;
use crate::gpu::GpuError;
use crate::session::Session;
use image::RgbaImage;
use std::sync::atomic::{AtomicI32, Ordering};
use std::time::Instant;

/// The signal that asked this process's runs to stop (0: none).
static STOP: AtomicI32 = AtomicI32::new(0);

/// The signal that asked this process's runs to stop, if one did.
pub fn stop_requested() -> Option<i32> {
    Some(STOP.load(Ordering::SeqCst)).filter(|&s| s != 0)
}

extern "C" fn on_signal(sig: libc::c_int) {
    if STOP.swap(sig, Ordering::SeqCst) != 0 {
        // the second time: at once (files under their final names are complete)
        // SAFETY: _exit is async-signal-safe
        unsafe { libc::_exit(128 + sig) }
    }
}

/// Ctrl-C and SIGTERM stop this process's runs after the frame in flight (see
/// [`stop_requested`]); a second one ends the process at once.
pub fn catch_stop_signals() {
    #[cfg(unix)]
    // SAFETY: the handler only stores to an atomic, or ends the process
    unsafe {
        libc::signal(libc::SIGINT, on_signal as *const () as libc::sighandler_t);
        libc::signal(libc::SIGTERM, on_signal as *const () as libc::sighandler_t);
    }
}

/// The frames a stateful shader has run: the next one to run, and `--reset-every`
/// (its buffers are cleared before every multiple of it).
#[derive(Clone, Copy, Debug)]
pub struct Replay {
    next: u32,
    every: Option<u32>,
}

impl Replay {
    pub fn new(reset_every: Option<u32>) -> Replay {
        Replay {
            next: 0,
            every: reset_every,
        }
    }

    /// The first frame of the stretch `f` is in: the buffers are cleared before it.
    fn start_of(&self, f: u32) -> u32 {
        self.every.map_or(0, |n| f - f % n)
    }

    /// Where the frames run before `f` begin, after frame `next - 1`: on from `next`,
    /// or from the start of `f`'s stretch, cleared (`f` is back, or past that start).
    fn from(&self, next: u32, f: u32) -> (u32, bool) {
        let start = self.start_of(f);
        if f < next || next <= start {
            (start, true)
        } else {
            (next, false)
        }
    }

    /// How many frames a run of `frames` (in this order) runs without writing them.
    pub fn count(&self, frames: &[u32]) -> u64 {
        let mut next = 0u32;
        let mut extra = 0u64;
        for &f in frames {
            next = self.from(next, f).0;
            extra += (f - next) as u64;
            next = f + 1;
        }
        extra
    }

    /// Runs the frames from the next to be run up to `f` (not included), starting afresh
    /// when `f` was passed or a reset lies between. False: `run` asked to stop first.
    fn run_to(&mut self, session: &mut Session, f: u32, run: &Run) -> Result<bool, GpuError> {
        let (from, clear) = self.from(self.next, f);
        if clear {
            session.renderer.reset_passes();
        }
        self.next = from;
        for g in self.next..f {
            if (run.stop)() {
                return Ok(false);
            }
            // each frame run is a stage of its own for a watchdog
            (run.on_stage)(format!("running frame {g} (not written) before frame {f}"));
            let frame = session.frame(g, run.fps);
            if session.poster.is_some() {
                // (refused by the passes, with their reason)
                session.render_image(&frame)?;
            } else {
                session.render(&frame)?;
            }
        }
        self.next = f + 1;
        Ok(true)
    }
}

/// Why a run ended before its last frame.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A frame did not render or read back.
    #[error(transparent)]
    Render(#[from] GpuError),
    /// A frame could not be written.
    #[error(transparent)]
    Write(#[from] EncodeError),
}

/// What a run did.
#[derive(Debug, Default)]
pub struct RunReport {
    /// frames handed to the writer, in order
    pub done: usize,
    /// seconds each requested frame took to render (its replayed frames included)
    pub render_seconds: Vec<f64>,
    /// when the first frame was handed over: the rate after it leaves out the driver's
    /// compile of the pipelines at their first dispatch
    pub first_delivered: Option<Instant>,
    /// the run stopped because `stop` said so, before its last frame
    pub stopped: bool,
    pub failure: Option<RunError>,
}

fn no_stage(_: String) {}

fn never() -> bool {
    false
}

/// How a sequence runs: its frame rate, and what it tells and asks its caller.
pub struct Run<'a> {
    /// frame f is at the session's time + f / fps
    pub fps: f32,
    /// told what the run does next ("rendering frame 7"): a watchdog names what hangs
    pub on_stage: &'a dyn Fn(String),
    /// asked before each frame, replayed or not: true stops the run there
    pub stop: &'a dyn Fn() -> bool,
}

impl Run<'static> {
    /// A run at `fps` that tells nothing and never stops early.
    pub fn new(fps: f32) -> Run<'static> {
        Run {
            fps,
            on_stage: &no_stage,
            stop: &never,
        }
    }
}

impl Run<'_> {
    /// Renders `frames` of `session` in order and hands each to `deliver` (its index in
    /// `frames`, its number, its picture). A shader with state runs the frames before
    /// and between them first (its buffers cleared as `--reset-every` says), so frame f
    /// is always the picture after frames 0..f. Frame f is read back while frame f+1
    /// renders, except for posters, which are put together in memory.
    pub fn render(
        &self,
        session: &mut Session,
        frames: &[u32],
        deliver: &mut dyn FnMut(usize, u32, RgbaImage) -> Result<(), EncodeError>,
    ) -> RunReport {
        let mut report = RunReport {
            render_seconds: Vec::with_capacity(frames.len()),
            ..Default::default()
        };
        let stateful = session.renderer.pass_set().keeps_state();
        let mut replay = Replay::new(session.spec.reset_every);
        let gpu = session.renderer.gpu().clone();
        let overlap = session.poster.is_none();
        let mut pending = None;
        let mut hand_over = |report: &mut RunReport, k: usize, f: u32, image: Result<RgbaImage, GpuError>| {
            let result = image
                .map_err(RunError::from)
                .and_then(|i| deliver(k, f, i).map_err(RunError::from));
            match result {
                Ok(()) => {
                    report.done = k + 1;
                    report.first_delivered.get_or_insert_with(Instant::now);
                    true
                }
                Err(e) => {
                    report.failure = Some(e);
                    false
                }
            }
        };
        for (k, &f) in frames.iter().enumerate() {
            if (self.stop)() {
                report.stopped = true;
                break;
            }
            (self.on_stage)(if k == 0 {
                // llvmpipe (lavapipe) compiles a pipeline's shader at its first dispatch
                format!("rendering frame {f} (the first frame also builds the shader's pipelines in the driver)")
            } else {
                format!("rendering frame {f}")
            });
            let t = Instant::now();
            if stateful {
                match replay.run_to(session, f, self) {
                    Ok(true) => {}
                    Ok(false) => {
                        report.stopped = true;
                        break;
                    }
                    Err(e) => {
                        report.failure = Some(e.into());
                        break;
                    }
                }
            }
            let frame = session.frame(f, self.fps);
            let finished = if overlap {
                // frame f is read back while frame f+1 renders
                match session.start_image(&frame) {
                    Ok(read) => pending
                        .replace((k, f, read))
                        .map(|(pk, pf, prev)| (pk, pf, prev.wait_for(&gpu))),
                    Err(e) => Some((k, f, Err(e))),
                }
            } else {
                Some((k, f, session.render_image(&frame)))
            };
            if let Some((pk, pf, image)) = finished {
                if !hand_over(&mut report, pk, pf, image) {
                    return report;
                }
            }
            report.render_seconds.push(t.elapsed().as_secs_f64());
        }
        // the frame in flight, when the loop ended (its last frame, or a stop)
        if let (Some((pk, pf, read)), None) = (pending.take(), &report.failure) {
            hand_over(&mut report, pk, pf, read.wait_for(&gpu));
        }
        // a stop that came during the last frame stopped nothing
        report.stopped &= report.done < frames.len();
        report
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replays_count_the_frames_before_and_between() {
        assert_eq!(Replay::new(None).count(&[0, 1, 2]), 0);
        assert_eq!(Replay::new(None).count(&[5]), 5);
        assert_eq!(Replay::new(None).count(&[2, 5]), 2 + 2);
        // a reset every 4 frames: frame 9 runs from 8
        assert_eq!(Replay::new(Some(4)).count(&[9]), 1);
        assert_eq!(Replay::new(Some(4)).count(&[0, 4, 8]), 0);
    }
}
