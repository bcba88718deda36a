//! Frame sequences: ranges (`range`), where frames go (`encode`), the run that renders
//! them (`run`: a stateful shader's replay, the read-back overlapped with the next
//! frame, the stop flag) and the pipeline that writes them on worker threads while the
//! next frame renders; `labels` names the panels on the pictures.

pub mod encode;
pub mod labels;
pub mod range;
pub mod run;

pub use encode::{EncodeError, Format, Prepared, Sink};
pub use range::{frame_path, has_pattern, parse_frames, RangeError};
pub use run::{Hooks, Quiet, Replay, Run, RunError, RunReport};

use image::RgbaImage;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

enum Job {
    File(PathBuf, RgbaImage),
    /// the k-th frame of a stream
    Frame(usize, RgbaImage),
}

/// Writes frames off the render thread: image files on several workers (each through a
/// temporary name and a rename), or the frames of one animation or video, in order, on
/// one. At most a few frames wait in between, so memory stays bounded.
pub struct Pipeline {
    tx: Option<SyncSender<Job>>,
    workers: Vec<JoinHandle<Option<Box<dyn Sink>>>>,
    outcome: Arc<Outcome>,
    /// frames handed over
    sent: AtomicUsize,
}

/// What the workers did: the first error, and the frames written.
#[derive(Default)]
struct Outcome {
    error: Mutex<Option<Arc<EncodeError>>>,
    written: AtomicUsize,
}

impl Outcome {
    fn record(&self, result: Result<(), EncodeError>) {
        match result {
            Ok(()) => {
                self.written.fetch_add(1, Ordering::SeqCst);
            }
            Err(e) => {
                self.lock().get_or_insert(Arc::new(e));
            }
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Option<Arc<EncodeError>>> {
        self.error.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn error(&self) -> Option<EncodeError> {
        self.lock().clone().map(EncodeError::Worker)
    }

    /// The first error, itself when no one else holds it.
    fn take_error(&self) -> Option<EncodeError> {
        self.lock()
            .take()
            .map(|e| Arc::try_unwrap(e).unwrap_or_else(EncodeError::Worker))
    }
}

impl Pipeline {
    /// Image files, on `threads` workers, with at most `queue` frames waiting for one.
    pub fn files(threads: usize, queue: usize) -> Pipeline {
        let (tx, rx) = sync_channel::<Job>(queue);
        let rx = Arc::new(Mutex::new(rx));
        let outcome = Arc::new(Outcome::default());
        let workers = (0..threads.max(1))
            .map(|_| {
                let (rx, outcome) = (rx.clone(), outcome.clone());
                std::thread::spawn(move || {
                    while let Some(job) = next(&rx) {
                        if let Job::File(path, image) = job {
                            // a folder in the name ({frame} in it) is made for its frame
                            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty() && !d.exists()) {
                                let _ = std::fs::create_dir_all(dir);
                            }
                            outcome.record(crate::input::write_image_with(&path, &image, true).map_err(Into::into));
                        }
                    }
                    None
                })
            })
            .collect();
        Pipeline {
            tx: Some(tx),
            workers,
            outcome,
            sent: AtomicUsize::new(0),
        }
    }

    /// The frames of one animation or video, in order, into `sink`: what a frame needs
    /// alone (a GIF's palette) on `threads` workers, the writing on one more, in order.
    pub fn stream(mut sink: Box<dyn Sink>, threads: usize) -> Pipeline {
        let (tx, rx) = sync_channel::<Job>(threads * 2);
        let rx = Arc::new(Mutex::new(rx));
        let (done_tx, done_rx) = sync_channel::<(usize, Prepared)>(threads * 2);
        let outcome = Arc::new(Outcome::default());
        let prepare = sink.prepare();
        let mut workers: Vec<JoinHandle<Option<Box<dyn Sink>>>> = (0..threads.max(1))
            .map(|_| {
                let (rx, done_tx) = (rx.clone(), done_tx.clone());
                std::thread::spawn(move || {
                    while let Some(job) = next(&rx) {
                        if let Job::Frame(k, image) = job {
                            if done_tx.send((k, prepare(image))).is_err() {
                                break;
                            }
                        }
                    }
                    None
                })
            })
            .collect();
        drop(done_tx);
        let o = outcome.clone();
        workers.push(std::thread::spawn(move || {
            // frames come back out of order: each waits here for those before it
            let mut waiting = std::collections::BTreeMap::new();
            let mut next_frame = 0usize;
            for (k, frame) in done_rx {
                waiting.insert(k, frame);
                while let Some(frame) = waiting.remove(&next_frame) {
                    next_frame += 1;
                    // after an error the rest is drained, not written
                    if o.error().is_none() {
                        o.record(sink.frame(frame));
                    }
                }
            }
            Some(sink)
        }));
        Pipeline {
            tx: Some(tx),
            workers,
            outcome,
            sent: AtomicUsize::new(0),
        }
    }

    /// The first error of a worker, if any.
    pub fn error(&self) -> Option<EncodeError> {
        self.outcome.error()
    }

    /// Hands over frame `image` (to `path`, for image files); Err: a worker failed.
    pub fn send(&self, path: Option<PathBuf>, image: RgbaImage) -> Result<(), EncodeError> {
        if let Some(e) = self.error() {
            return Err(e);
        }
        let job = match path {
            Some(p) => Job::File(p, image),
            None => Job::Frame(self.sent.fetch_add(1, Ordering::SeqCst), image),
        };
        let tx = self.tx.as_ref().ok_or(EncodeError::Closed("pipeline"))?;
        tx.send(job)
            .map_err(|_| self.error().unwrap_or(EncodeError::WriterStopped))
    }

    /// Frames written so far.
    pub fn written(&self) -> usize {
        self.outcome.written.load(Ordering::SeqCst)
    }

    /// Waits for every frame handed over. With a sink: completes it when `complete`
    /// (its `frames` given), else abandons it. Ok: what the sink says it wrote.
    pub fn finish(mut self, complete: bool) -> Result<Option<String>, EncodeError> {
        drop(self.tx.take());
        let mut sink = None;
        for w in self.workers.drain(..) {
            if let Ok(Some(s)) = w.join() {
                sink = Some(s);
            }
        }
        let error = self.outcome.take_error();
        let written = self.written();
        match (sink, error) {
            (Some(s), Some(e)) => {
                s.abandon();
                Err(e)
            }
            (None, Some(e)) => Err(e),
            (Some(s), None) if complete => s.finish(written).map(Some),
            (Some(s), None) => {
                s.abandon();
                Ok(None)
            }
            (None, None) => Ok(None),
        }
    }
}

fn next(rx: &Arc<Mutex<Receiver<Job>>>) -> Option<Job> {
    rx.lock().unwrap_or_else(|p| p.into_inner()).recv().ok()
}
