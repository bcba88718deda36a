//! Warm-up: each valid save is built first on a device of its own (an 8×8 frame), so
//! that a shader the driver takes minutes to compile never holds the frame loop's
//! device; a newer save supersedes one that waits.

use super::*;

impl Worker {
    /// Warms `c` up on a device of its own, or queues it behind the warm-ups running.
    pub(super) fn warm(&mut self, c: Candidate) {
        if self.warming >= MAX_WARMERS {
            log::debug!("{} warm-ups running: shader {} waits", self.warming, c.version);
            self.queued = Some(c);
            return;
        }
        self.warming += 1;
        let spare = self.spare.pop();
        let msgs = self.msgs.clone();
        let started = std::thread::Builder::new().name("warm-up".into()).spawn(move || {
            let gpu = match spare.map(Ok).unwrap_or_else(|| Gpu::new().map(Arc::new)) {
                Ok(g) => g,
                Err(e) => {
                    let _ = msgs.send(Msg::Warmed {
                        candidate: c,
                        outcome: Warmed::NoDevice(e),
                        gpu: None,
                    });
                    return;
                }
            };
            let t0 = Instant::now();
            let outcome = match crate::raster::warm_up(gpu.clone(), &c.module, crate::Atomics::Auto) {
                Ok(()) => Warmed::Done,
                Err(e) => Warmed::Failed(e),
            };
            log::debug!(
                "shader {} warmed up in {:.1} ms",
                c.version,
                t0.elapsed().as_secs_f64() * 1e3
            );
            let _ = msgs.send(Msg::Warmed {
                candidate: c,
                outcome,
                gpu: Some(gpu),
            });
        });
        if let Err(e) = started {
            self.warming -= 1;
            log::warn!("cannot start a warm-up thread: {e}");
        }
    }

    pub(super) fn warmed(&mut self, c: Candidate, outcome: Warmed, gpu: Option<Arc<Gpu>>) {
        self.warming -= 1;
        if let (Warmed::Done, Some(g)) = (&outcome, gpu) {
            if self.spare.is_empty() {
                self.spare.push(g);
            }
        }
        if let Some(q) = self.queued.take() {
            self.warm(q);
        }
        if c.version != self.version {
            log::debug!("shader {} superseded by {}: dropped", c.version, self.version);
            return;
        }
        match outcome {
            Warmed::Done => {}
            Warmed::NoDevice(e) => log::debug!("no device to warm up on ({e}): building directly"),
            Warmed::Failed(e) => {
                let _ = self.out.send(Reload::Building { since: None });
                self.failed(vec![Diagnostic::file_level(
                    Severity::Error,
                    e.to_string(),
                    c.module.composition.root_user_file(),
                )]);
                return;
            }
        }
        let t1 = Instant::now();
        let built = self.builder.build(&c.module);
        log::debug!("pipelines built in {:.1} ms", t1.elapsed().as_secs_f64() * 1e3);
        match built {
            Ok(pipelines) => {
                let _ = self.out.send(Reload::Shader {
                    module: c.module,
                    pipelines,
                    written: c.written,
                    seen: c.seen,
                });
            }
            Err(e) => {
                let _ = self.out.send(Reload::Building { since: None });
                self.failed(vec![Diagnostic::file_level(
                    Severity::Error,
                    e.to_string(),
                    c.module.composition.root_user_file(),
                )]);
            }
        }
    }
}
