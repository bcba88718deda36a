//! The window's frames, never waited for. A frame is a series of steps, each one
//! submission, and the next is submitted only when the last is done: on a CPU driver a
//! submission made while the queue is still busy waits for it in the caller, and the
//! caller here is the window's thread. The steps of a panel: its visibility (the
//! raster passes; the whole draw on the hardware path), then on the compute path its
//! covered blocks shaded in chunks, each sized to take about 60 ms, then (side by side)
//! its copy into the picture; the last step reads the picture back. So a fragment() that
//! takes seconds shows its progress, and a newer shader (or going back to the last good
//! one) takes effect at the next chunk boundary. The window's thread only polls:
//! whatever the GPU is doing, it keeps handling events.

use super::playground::Playground;
use crate::gpu::{Fence, PendingRead};
use crate::raster::{DrawOptions, Raster};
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
}

/// A frame being drawn.
struct InFlight {
    panels: Vec<DrawOptions>,
    frame: Frame,
    /// the panel being drawn
    k: usize,
    /// its blocks to shade (Renderer::draw_deferred)
    blocks: u32,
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
}

#[derive(Clone, Copy)]
enum Step {
    /// the panel's visibility (compute), or the whole panel (hardware)
    Visibility,
    /// the panel's blocks `..next` of `total` shaded
    Chunks { next: u32, total: u32 },
    /// the panel copied into the side-by-side picture
    Copy,
    /// the picture read back
    Read,
}

enum Wait {
    Fence(Fence),
    Read(PendingRead),
}

impl Flight {
    /// How far the frame in flight is (0..1), when it is shaded in chunks.
    pub fn progress(&self) -> Option<f32> {
        let f = self.frame.as_ref()?;
        let per_panel = 1.0 / f.panels.len() as f32;
        let within = match f.step {
            Step::Chunks { next, total } => next as f32 / total.max(1) as f32,
            Step::Visibility => 0.0,
            Step::Copy | Step::Read => 1.0,
        };
        Some((f.k as f32 + within) * per_panel)
    }

    /// How long the frame in flight has taken so far.
    pub fn running(&self) -> Option<Duration> {
        self.frame.as_ref().map(|f| f.started.elapsed())
    }

    /// How long the frames of shader `generation` take: the one in flight so far, or the
    /// last complete one, whichever is longer.
    pub fn frame_time(&self, generation: u64) -> Option<Duration> {
        let running = self
            .frame
            .as_ref()
            .filter(|f| f.generation == generation)
            .map(|f| f.started.elapsed());
        let last = self.last_frame.filter(|_| self.last_generation == generation);
        running.max(last)
    }

    pub fn is_idle(&self) -> bool {
        self.frame.is_none()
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
    Image(image::RgbaImage),
}

impl Playground {
    /// Advances the window's frame without blocking: starts one when none is in flight,
    /// moves the one in flight on when its last step is done, and says when there is an
    /// image to show (a whole frame, in [`Playground::last_image`], or a chunked frame's
    /// progress). `size` is the window's; a frame's time step is the time since the last
    /// began.
    pub fn tick(&mut self, size: (u32, u32)) -> Option<Shown> {
        let Some(mut f) = self.flight.frame.take() else {
            self.apply_reloads();
            self.serve_inspect(false);
            if let Err(e) = self.start_frame(size) {
                self.say(format!("render failed: {e}"));
            }
            return None;
        };
        let outcome = match &f.wait {
            Wait::Fence(fence) if fence.is_done(self.gpu()) => Outcome::Done,
            Wait::Read(read) => match read.try_take(self.gpu()) {
                Some(Ok(img)) => Outcome::Image(img),
                Some(Err(e)) => {
                    self.say(format!("render failed: {e}"));
                    return None;
                }
                None => {
                    self.flight.frame = Some(f);
                    return None;
                }
            },
            Wait::Fence(_) => {
                self.flight.frame = Some(f);
                return None;
            }
        };
        let took = f.since.elapsed();
        // the queue is idle here: a boundary where a newer shader, mesh or texture, or
        // going back, ends the frame (it is not shown: it is the old one, half done)
        if self.apply_reloads() || self.generation() != f.generation {
            // the next frame takes its number: globals.frame counts the frames that ran
            // (the screen passes' state, accumulate.wgsl's jitter offsets)
            self.drop_frame_number();
            return None;
        }
        self.serve_inspect(true);
        match self.next_step(&mut f, took) {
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
                    Outcome::Done => None,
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
            Outcome::Done => None,
        }
    }

    fn start_frame(&mut self, size: (u32, u32)) -> Result<(), GpuError> {
        let now = Instant::now();
        let dt = self
            .flight
            .last_start
            .map_or(0.0, |t| now.duration_since(t).as_secs_f32());
        self.flight.last_start = Some(now);
        let (panels, frame) = self.prepare_frame(size, dt)?;
        if self.flight.chunk_generation != self.generation() || self.flight.chunk == 0 {
            // a new shader's speed is unknown: begin small, and grow by the chunks' measured speed
            self.flight.chunk = FIRST_CHUNK;
            self.flight.chunk_generation = self.generation();
        }
        self.session.renderer.begin_panels(panels.len())?;
        let (wait, blocks) = self.draw_panel(&frame, &panels[0])?;
        self.flight.frame = Some(InFlight {
            panels,
            frame,
            k: 0,
            blocks,
            step: Step::Visibility,
            wait,
            since: Instant::now(),
            started: now,
            shown: None,
            reads: false,
            generation: self.generation(),
        });
        Ok(())
    }

    /// Submits panel `opts`'s visibility (or, on the hardware path, the whole panel),
    /// and says how many blocks it has to shade.
    fn draw_panel(&mut self, frame: &Frame, opts: &DrawOptions) -> Result<(Wait, u32), GpuError> {
        let r = &mut self.session.renderer;
        let blocks = r.draw_deferred(frame, opts)?;
        Ok((Wait::Fence(r.gpu().fence()), blocks))
    }

    /// Submits the step after `f.step`, which `took` that long. Returns false when the
    /// frame is complete.
    fn next_step(&mut self, f: &mut InFlight, took: Duration) -> Result<bool, GpuError> {
        let single = f.panels.len() == 1;
        let last_panel = f.k + 1 == f.panels.len();
        let compute = f.panels[f.k].raster == Raster::Compute;
        let (step, wait) = match f.step {
            Step::Visibility if compute => self.chunk(f, 0, f.blocks)?,
            Step::Chunks { next, total } => {
                let c = &mut self.flight.chunk;
                if !f.reads {
                    // sized by the last chunk's time: a new shader starts at FIRST_CHUNK
                    // blocks and reaches the target in a few steps (growing at most 64× a
                    // step, since small chunks are mostly overhead), a slow one halves
                    let rate = CHUNK_TARGET.as_secs_f64() / took.as_secs_f64().max(1e-6);
                    *c = ((*c as f64) * rate.clamp(0.5, 64.0)) as u32;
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
                let (wait, blocks) = self.draw_panel(&frame, &opts)?;
                f.blocks = blocks;
                (Step::Visibility, wait)
            }
            Step::Copy | Step::Read => return Ok(false),
        };
        f.step = step;
        f.wait = wait;
        f.since = Instant::now();
        Ok(true)
    }

    /// Submits the next chunk of blocks from `next`; a single panel is read back with its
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
        let wait = match r.resolve_chunk(next, count, read_back)? {
            Some(read) => Wait::Read(read),
            None => Wait::Fence(r.gpu().fence()),
        };
        Ok((
            Step::Chunks {
                next: next + count,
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
