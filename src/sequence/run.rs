//! Running a sequence: the requested frames rendered in order, each read back while the
//! next renders, and handed to a writer; a shader whose buffers carry state has the
//! frames before and between them run too (its [`Replay`]); a stop (Ctrl-C, SIGTERM,
//! or the caller's own) is honoured between frames. `render` drives it; tests and
//! tools drive it the same way without a subprocess.

use super::EncodeError;
use crate::gpu::GpuError;
use crate::session::Session;
use image::RgbaImage;
use std::time::{Duration, Instant};

/// What a run tells its caller and asks it, between frames. Every method has a
/// default: a run that tells nothing, stops on Ctrl-C or SIGTERM, and has no time limit.
pub trait Hooks {
    /// A new stage begins ("rendering frame 7"): a watchdog times each.
    fn stage(&self, _what: String) {}
    /// The stage in progress goes on, in these words (a long replay's progress).
    fn progress(&self, _what: String) {}
    /// A frame was run: `written` false for a frame replayed without being written.
    fn frame_run(&self, _frame: u32, _written: bool) {}
    /// Asked before each frame, replayed or not: true stops the run there.
    fn stop(&self) -> bool {
        crate::process::stop_requested().is_some()
    }
    /// The longest one stage may take (`--timeout`): a replay estimated far past it is
    /// refused after its first frames instead of running for hours.
    fn budget(&self) -> Option<Duration> {
        None
    }
}

/// Hooks with every default.
pub struct Quiet;

impl Hooks for Quiet {}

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
    /// when `f` was passed or a reset lies between: one stage for the hooks' watchdog,
    /// with its progress and time left, refused after its first frames when it would take
    /// more than twice the budget. False: the hooks asked to stop first.
    fn run_to(&mut self, session: &mut Session, f: u32, run: &Run) -> Result<bool, RunError> {
        let (from, clear) = self.from(self.next, f);
        if clear {
            session.renderer.reset_passes();
        }
        self.next = from;
        let count = f - from;
        if count > 0 {
            run.hooks.stage(format!(
                "running frames {from} to {} (not written) before frame {f}",
                f - 1
            ));
        }
        let start = Instant::now();
        let mut said = start;
        for g in from..f {
            if run.hooks.stop() {
                return Ok(false);
            }
            let frame = session.frame(g, run.fps);
            if session.poster.is_some() {
                // (refused by the passes, with their reason)
                session.render_image(&frame)?;
            } else {
                session.render(&frame)?;
            }
            run.hooks.frame_run(g, false);
            let done = g - from + 1;
            // after the first frames (the first also compiles the pipelines), the time left
            if done >= 4 && done < count {
                let took = start.elapsed().as_secs_f64();
                let left = took / done as f64 * (count - done) as f64;
                if let Some(budget) = run.hooks.budget().filter(|b| took + left > 2.0 * b.as_secs_f64()) {
                    return Err(RunError::TooLong {
                        frames: count,
                        before: f,
                        estimate: took + left,
                        budget: budget.as_secs_f64(),
                    });
                }
                if said.elapsed() > Duration::from_secs(2) {
                    run.hooks.progress(format!(
                        "running frames {from} to {} (not written) before frame {f}: {done} of {count}, about {left:.0} s left",
                        f - 1
                    ));
                    said = Instant::now();
                }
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
    /// A replay would run far past the time a stage may take.
    #[error(
        "the {frames} frames before frame {before} (a shader whose buffers carry state draws frame f after \
         frames 0..f) would take about {estimate:.0} s to run, and --timeout gives a stage {budget:.0} s: render \
         an earlier frame, reset the buffers with --reset-every N, or give a longer --timeout (0: none)"
    )]
    TooLong {
        frames: u32,
        before: u32,
        estimate: f64,
        budget: f64,
    },
}

/// What a run did.
#[derive(Debug, Default)]
pub struct RunReport {
    /// frames handed to the writer, in order
    pub done: usize,
    /// seconds each requested frame took to render and hand over (its replayed frames
    /// not counted)
    pub render_seconds: Vec<f64>,
    /// when the first frame was handed over: the rate after it leaves out the driver's
    /// compile of the pipelines at their first dispatch
    pub first_delivered: Option<Instant>,
    /// the run stopped because `stop` said so, before its last frame
    pub stopped: bool,
    pub failure: Option<RunError>,
}

/// How a sequence runs: its frame rate, and what it tells and asks its caller.
pub struct Run<'a> {
    /// frame f is at the session's time + f / fps
    pub fps: f32,
    pub hooks: &'a dyn Hooks,
}

impl Run<'static> {
    /// A run at `fps` that tells nothing and stops only on Ctrl-C or SIGTERM.
    pub fn new(fps: f32) -> Run<'static> {
        Run { fps, hooks: &Quiet }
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
            if self.hooks.stop() {
                report.stopped = true;
                break;
            }
            if stateful {
                match replay.run_to(session, f, self) {
                    Ok(true) => {}
                    Ok(false) => {
                        report.stopped = true;
                        break;
                    }
                    Err(e) => {
                        report.failure = Some(e);
                        break;
                    }
                }
            }
            self.hooks.stage(if k == 0 {
                // llvmpipe (lavapipe) compiles a pipeline's shader at its first dispatch
                format!("rendering frame {f} (the first frame also builds the shader's pipelines in the driver)")
            } else {
                format!("rendering frame {f}")
            });
            let t = Instant::now();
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
            self.hooks.frame_run(f, true);
            if let Some((pk, pf, image)) = finished {
                if !hand_over(&mut report, pk, pf, image) {
                    break;
                }
            }
            report.render_seconds.push(t.elapsed().as_secs_f64());
        }
        // the frame in flight, when the loop ended (its last frame, or a stop)
        if let (Some((pk, pf, read)), None) = (pending.take(), &report.failure) {
            hand_over(&mut report, pk, pf, read.wait_for(&gpu));
        }
        // a poster stopped between its pieces by a signal is a stop, not a failure
        if matches!(report.failure, Some(RunError::Render(GpuError::Interrupted))) {
            report.failure = None;
            report.stopped = true;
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
