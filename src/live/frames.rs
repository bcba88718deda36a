//! The window's frames, never waited for. A frame is a series of steps, each one
//! submission, and the next is submitted only when the last is done: on a CPU driver a
//! submission made while the queue is still busy waits for it in the caller, and the
//! caller here is the window's thread. The steps of a panel: its visibility (the
//! raster passes, and the count of blocks the resolve listed to shade; the whole draw
//! on the hardware path), then on the compute path its listed blocks shaded in chunks,
//! each sized to take about 60 ms, then (side by side) its copy into the picture; the
//! last step reads the picture back. So a fragment() that takes seconds shows its
//! progress, measured against the blocks there are, and a newer shader, a moved camera
//! or any other change of the picture's inputs ends the frame at the next chunk
//! boundary. The window's thread only polls: whatever the GPU is doing, it keeps
//! handling events.

use super::playground::Playground;
use crate::gpu::{Fence, PendingRead};
use crate::raster::{DrawOptions, Listed, Raster};
use crate::scene::Frame;
use crate::GpuError;
use std::time::{Duration, Instant};

/// A frame slower than this is called slow in the overlay, with the choice to go back.
pub const SLOW_FRAME: Duration = Duration::from_secs(2);
/// What one chunk should take.
const CHUNK_TARGET: Duration = Duration::from_millis(60);
/// The resolve blocks (8×8 pixels) of a new shader's first chunk.
const FIRST_CHUNK: u32 = 4;
/// A frame running longer than this shows its progress (a quicker one is shown whole).
const PROGRESS_AFTER: Duration = Duration::from_millis(250);

/// What the GPU is doing for the window.
#[derive(Default)]
pub struct Flight {
    frame: Option<InFlight>,
    /// how long the last complete frame took
    pub last_frame: Option<Duration>,
    /// the shader generation of that frame
    last_generation: u64,
    /// blocks per chunk, adapted to the shader's speed
    chunk: u32,
    /// the shader generation the chunk size was adapted to
    chunk_generation: u64,
    /// when the last frame began (its time step is the time since)
    last_start: Option<Instant>,
    /// complete frames so far
    pub done: u64,
    /// frames ended before they were complete, for a change of what they were drawn from
    pub abandoned: u64,
    /// where the last of them was when it ended
    pub last_abandoned: Option<Progress>,
}

/// A frame being drawn.
struct InFlight {
    panels: Vec<DrawOptions>,
    frame: Frame,
    /// the panel being drawn
    k: usize,
    step: Step,
    /// the submission of the step, and when it was made
    wait: Wait,
    since: Instant,
    started: Instant,
    /// when the frame's progress was last read back
    shown: Option<Instant>,
    /// whether the step in flight reads back (its time is not the shading's alone)
    reads: bool,
    /// the shader generation the frame began with
    generation: u64,
    /// what the picture is drawn from ([`Playground::picture_key`]): a change ends the frame
    key: super::playground::PictureKey,
    /// whether the frame advances the state (the time, the frame number, the passes)
    advancing: bool,
}

impl InFlight {
    /// Where the frame is: the blocks of the chunks done, with the one in flight when
    /// `step_done` (its submission is complete).
    fn progress(&self, step_done: bool) -> Progress {
        let shaded = match self.step {
            Step::Chunks { from, next, total } => Some((if step_done { next } else { from }.min(total), total)),
            _ => None,
        };
        Progress {
            panel: self.k,
            panels: self.panels.len(),
            shaded,
            reading: matches!(self.step, Step::Copy | Step::Read),
            running: self.started.elapsed(),
        }
    }
}

#[derive(Clone, Copy)]
enum Step {
    /// the panel's visibility and its listed blocks (compute), or the whole panel (hardware)
    Visibility,
    /// the panel's listed blocks `from..next` of `total` being shaded (`..from` are)
    Chunks { from: u32, next: u32, total: u32 },
    /// the panel copied into the side-by-side picture
    Copy,
    /// the picture read back
    Read,
}

enum Wait {
    Fence(Fence),
    Listed(Listed),
    Read(PendingRead),
}

/// Where the frame in flight is, as measured: its panel, and the blocks of it shaded of
/// those the resolve listed (None before they are counted, and after the shading).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    pub panel: usize,
    pub panels: usize,
    pub shaded: Option<(u32, u32)>,
    /// the picture is being copied or read back
    pub reading: bool,
    pub running: Duration,
}

impl Progress {
    /// "frame: 37% of 12 000 blocks shaded (3.1 s)", in words.
    pub fn describe(&self) -> String {
        let panel = if self.panels > 1 {
            format!(", panel {} of {}", self.panel + 1, self.panels)
        } else {
            String::new()
        };
        let what = match (self.shaded, self.reading) {
            (_, true) => "reading the picture back".to_string(),
            (Some((done, of)), false) => {
                format!("{:.0}% of {of} blocks shaded", 100.0 * done as f64 / of.max(1) as f64)
            }
            (None, false) => "rasterizing".to_string(),
        };
        format!("frame{panel}: {what} ({:.1} s so far)", self.running.as_secs_f32())
    }
}

impl Flight {
    /// Where the frame in flight is (None when none is).
    pub fn progress(&self) -> Option<Progress> {
        self.frame.as_ref().map(|f| f.progress(false))
    }

    /// How long the frame in flight has taken so far.
    pub fn running(&self) -> Option<Duration> {
        self.frame.as_ref().map(|f| f.started.elapsed())
    }

    /// How long the frames of shader `generation` take: the last complete one's time,
    /// or, when the one in flight has run longer, its time so far (false: not complete).
    pub fn frame_time(&self, generation: u64) -> Option<(Duration, bool)> {
        let running = self
            .frame
            .as_ref()
            .filter(|f| f.generation == generation)
            .map(|f| f.started.elapsed());
        let last = self.last_frame.filter(|_| self.last_generation == generation);
        match (running, last) {
            (Some(r), Some(l)) if l >= r => Some((l, true)),
            (Some(r), _) => Some((r, false)),
            (None, Some(l)) => Some((l, true)),
            (None, None) => None,
        }
    }

    pub fn is_idle(&self) -> bool {
        self.frame.is_none()
    }

    /// The next frame's time step counts from now (the clock was stopped: a pause).
    pub fn restart_clock(&mut self) {
        self.last_start = Some(Instant::now());
    }
}

/// What [`Playground::tick`] has to show.
pub enum Shown {
    /// a complete frame: [`Playground::last_image`]
    Frame,
    /// a slow frame's progress
    Progress(image::RgbaImage),
}

/// What a step's submission gave.
enum Outcome {
    Done,
    Listed(u32),
    Image(image::RgbaImage),
}

impl Playground {
    /// Advances the window's frame without blocking: starts one when none is in flight and
    /// the picture's inputs call for one ([`Playground::wants_frame`]), moves the one in
    /// flight on when its last step is done, and says when there is an image to show (a
    /// whole frame, in [`Playground::last_image`], or a chunked frame's progress). `size`
    /// is the window's; a frame's time step is the time since the last began.
    pub fn tick(&mut self, size: (u32, u32)) -> Option<Shown> {
        let Some(mut f) = self.flight.frame.take() else {
            // a device lost between frames is reported by a poll (its callback runs there)
            let _ = self.gpu().device.poll(wgpu::PollType::Poll);
            self.apply_reloads();
            self.serve_inspect(false);
            if self.wants_frame(size) {
                if let Err(e) = self.start_frame(size) {
                    self.say(format!("render failed: {e}"));
                }
            }
            return None;
        };
        let gpu = self.gpu().clone();
        let outcome = match &f.wait {
            Wait::Fence(fence) => fence.is_done(&gpu).then_some(Ok(Outcome::Done)),
            Wait::Listed(listed) => listed.try_take(&gpu).map(|r| r.map(Outcome::Listed)),
            Wait::Read(read) => read.try_take(&gpu).map(|r| r.map(Outcome::Image)),
        };
        let outcome = match outcome {
            None => {
                self.flight.frame = Some(f);
                return None;
            }
            Some(Err(e)) => {
                self.say(format!("render failed: {e}"));
                return None;
            }
            Some(Ok(o)) => o,
        };
        let took = f.since.elapsed();
        // the queue is idle here: a boundary where a newer shader, mesh or texture, going
        // back, or a change of the picture's inputs (the camera, a key, a control, the
        // window's size) ends the frame; it is not shown: it is the old one, half done
        let changed = self.apply_reloads() || self.generation() != f.generation || self.picture_key(size) != f.key;
        if changed {
            self.flight.abandoned += 1;
            self.flight.last_abandoned = Some(f.progress(true));
            // the next frame takes its number (and, paused, its step): globals.frame counts
            // the frames that ran (the screen passes' state, accumulate.wgsl's jitter offsets)
            self.frame_abandoned(&f.frame, f.advancing);
            return None;
        }
        self.serve_inspect(true);
        match self.next_step(&mut f, took, &outcome) {
            Ok(true) => self.flight.frame = Some(f),
            Ok(false) => {
                self.flight.last_frame = Some(f.started.elapsed());
                self.flight.last_generation = f.generation;
                log::trace!("frame done in {:.1} ms", f.started.elapsed().as_secs_f64() * 1e3);
                return match outcome {
                    Outcome::Image(img) => {
                        self.flight.done += 1;
                        self.frame_done(img);
                        Some(Shown::Frame)
                    }
                    _ => None,
                };
            }
            Err(e) => {
                self.say(format!("render failed: {e}"));
                return None;
            }
        }
        // a chunk's progress, while the frame goes on
        match outcome {
            Outcome::Image(img) => Some(Shown::Progress(img)),
            _ => None,
        }
    }

    fn start_frame(&mut self, size: (u32, u32)) -> Result<(), GpuError> {
        let now = Instant::now();
        let dt = self
            .flight
            .last_start
            .map_or(0.0, |t| now.duration_since(t).as_secs_f32());
        self.flight.last_start = Some(now);
        let (panels, frame, advancing) = self.prepare_frame(size, dt)?;
        let key = self.picture_key(size);
        log::trace!(
            "frame {} begins, advancing: {advancing}, drawn from {key:?}",
            self.frame_number()
        );
        if self.flight.chunk_generation != self.generation() || self.flight.chunk == 0 {
            // a new shader's speed is unknown: begin small, and grow by the chunks' measured speed
            self.flight.chunk = FIRST_CHUNK;
            self.flight.chunk_generation = self.generation();
        }
        self.session.renderer.begin_panels(panels.len())?;
        let wait = self.draw_panel(&frame, &panels[0])?;
        self.flight.frame = Some(InFlight {
            panels,
            frame,
            k: 0,
            step: Step::Visibility,
            wait,
            since: Instant::now(),
            started: now,
            shown: None,
            reads: false,
            generation: self.generation(),
            key,
            advancing,
        });
        Ok(())
    }

    /// Submits panel `opts`'s visibility and the count of its listed blocks (or, on the
    /// hardware path, the whole panel).
    fn draw_panel(&mut self, frame: &Frame, opts: &DrawOptions) -> Result<Wait, GpuError> {
        let r = &mut self.session.renderer;
        Ok(match r.draw_deferred(frame, opts)? {
            Some(listed) => Wait::Listed(listed),
            None => Wait::Fence(r.gpu().fence()),
        })
    }

    /// Submits the step after `f.step`, which `took` that long and gave `outcome`.
    /// Returns false when the frame is complete.
    fn next_step(&mut self, f: &mut InFlight, took: Duration, outcome: &Outcome) -> Result<bool, GpuError> {
        let single = f.panels.len() == 1;
        let last_panel = f.k + 1 == f.panels.len();
        let compute = f.panels[f.k].raster == Raster::Compute;
        let (step, wait) = match f.step {
            Step::Visibility if compute => {
                let listed = match outcome {
                    Outcome::Listed(n) => *n,
                    _ => return Err(GpuError::Internal("the listed blocks were not counted".into())),
                };
                self.chunk(f, 0, listed)?
            }
            Step::Chunks { from, next, total } => {
                let c = &mut self.flight.chunk;
                if !f.reads && next > from {
                    // sized by the last chunk's time: a new shader starts at FIRST_CHUNK
                    // blocks and reaches the target in a few steps (growing at most 64× a
                    // step, since small chunks are mostly overhead), a slow one halves.
                    // The rate is of the blocks that chunk shaded: a frame's last chunk
                    // is often short, and sizing by the full chunk made the next frame's
                    // first chunk its whole resolve.
                    let rate = CHUNK_TARGET.as_secs_f64() / took.as_secs_f64().max(1e-6);
                    *c = (((next - from) as f64) * rate.clamp(0.5, 64.0)) as u32;
                    *c = (*c).clamp(1, total.max(1));
                }
                if next < total {
                    self.chunk(f, next, total)?
                } else if single {
                    return Ok(false);
                } else {
                    self.copy(f.k, last_panel)?
                }
            }
            Step::Visibility if single => {
                let r = &self.session.renderer;
                let output = r.output().ok_or(GpuError::NotReady("no frame"))?;
                (Step::Read, Wait::Read(r.gpu().start_texture_read(output)?))
            }
            Step::Visibility => self.copy(f.k, last_panel)?,
            Step::Copy if !last_panel => {
                f.k += 1;
                let (frame, opts) = (f.frame.clone(), f.panels[f.k]);
                (Step::Visibility, self.draw_panel(&frame, &opts)?)
            }
            Step::Copy | Step::Read => return Ok(false),
        };
        f.step = step;
        f.wait = wait;
        f.since = Instant::now();
        Ok(true)
    }

    /// Submits the next chunk of the `total` listed blocks from `next` (with none listed,
    /// an empty last chunk completes the panel); a single panel is read back with its
    /// last chunk, and a slow frame's progress every PROGRESS_AFTER.
    fn chunk(&mut self, f: &mut InFlight, next: u32, total: u32) -> Result<(Step, Wait), GpuError> {
        let count = self.flight.chunk.min(total - next);
        let last = next + count >= total;
        let progress = f.shown.unwrap_or(f.started).elapsed() > PROGRESS_AFTER;
        let read_back = f.panels.len() == 1 && (last || progress);
        if read_back {
            f.shown = Some(Instant::now());
        }
        f.reads = read_back;
        let r = &mut self.session.renderer;
        let wait = match r.resolve_chunk(next, count, last, read_back)? {
            Some(read) => Wait::Read(read),
            None => Wait::Fence(r.gpu().fence()),
        };
        Ok((
            Step::Chunks {
                from: next,
                // an empty list's last chunk: one past, so that the frame moves on
                next: if total == 0 { 1 } else { next + count },
                total,
            },
            wait,
        ))
    }

    /// Submits the copy of panel `k` into the picture; the last one is read back with it.
    fn copy(&mut self, k: usize, last: bool) -> Result<(Step, Wait), GpuError> {
        let r = &mut self.session.renderer;
        let wait = match r.finish_panel(k, last)? {
            Some(read) => Wait::Read(read),
            None => Wait::Fence(r.gpu().fence()),
        };
        Ok((if last { Step::Read } else { Step::Copy }, wait))
    }
}
