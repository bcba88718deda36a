//! Warm-up: each valid save is built first on a device of its own (an 8×8 frame), so
//! that a shader the driver takes minutes to compile never holds the frame loop's
//! device; a newer save supersedes one that waits. On Vulkan, when the last warm-up was
//! quick, the window's pipelines are built beside the warm-up instead of after it. A
//! warm-up or build that a newer save replaced cannot be stopped (it is inside the
//! driver's compile): its threads go to the lowest priority, nice 19, and end on their
//! own.

use super::*;

/// A warm-up quicker than this lets the next save build the window's pipelines beside its
/// warm-up (Vulkan).
const QUICK_WARM_UP: Duration = Duration::from_millis(500);

impl Worker {
    /// Warms `c` up on a device of its own, or queues it behind the warm-ups running.
    pub(super) fn warm(&mut self, c: Candidate) {
        if self.warming >= MAX_WARMERS {
            log::debug!("{} warm-ups running: shader {} waits", self.warming, c.version);
            self.queued = Some(c);
            return;
        }
        self.warming += 1;
        let spare = self.spare.take();
        let msgs = self.msgs.clone();
        // Vulkan compiles a pipeline when it is created, on the creating thread and with
        // no lock that a frame needs, so the window's pipelines are built while the warm-up
        // runs (on two cores, about 15 ms sooner), as long as the last warm-up was quick: a
        // save that makes the compile slow then costs one slow compile beside the window,
        // and the next saves go back to building after the warm-up. GL compiles holding
        // the context that every frame needs: there they are always built after.
        let tuning = self.inputs.tuning;
        let vulkan = self.builder.gpu().info.backend == wgpu::Backend::Vulkan;
        let quick = self.last_warm.is_some_and(|t| t < QUICK_WARM_UP);
        let parallel = (vulkan && quick && tuning.parallel_build).then(|| self.builder.clone());
        // the window's pipelines on a thread of normal priority, started here: one started
        // by the warm-up would inherit its lowest priority
        let build = parallel.and_then(|b| {
            let module = c.module.clone();
            let me = self.worker_thread(c.version);
            std::thread::Builder::new()
                .name("build".into())
                .spawn(move || {
                    me.started();
                    b.build(&module)
                })
                .ok()
        });
        let me = self.worker_thread(c.version);
        let started = std::thread::Builder::new().name("warm-up".into()).spawn(move || {
            me.started();
            // a spare renderer keeps the rasterizer's own pipelines from its last warm-up
            let fresh = || -> Result<Spare, crate::GpuError> {
                // the threads the driver starts for the new device are the warm-up's too
                let before = crate::process::thread_ids();
                let gpu = Arc::new(Gpu::new()?);
                let renderer = Box::new(crate::raster::warm_renderer(gpu, crate::Atomics::Auto)?);
                let threads = crate::process::thread_ids()
                    .into_iter()
                    .filter(|t| !before.contains(t))
                    .collect();
                Ok(Spare { renderer, threads })
            };
            let spare = match spare.map(Ok).unwrap_or_else(fresh) {
                Ok(r) => r,
                Err(e) => {
                    let _ = msgs.send(Msg::Warmed {
                        candidate: c,
                        outcome: Warmed::NoDevice(e),
                        renderer: None,
                        built: None,
                        took: Duration::ZERO,
                    });
                    return;
                }
            };
            me.add(&spare.threads);
            let mut renderer = spare.renderer;
            let t0 = Instant::now();
            let outcome = match crate::raster::warm_up_on(&mut renderer, &c.module) {
                Ok(()) => Warmed::Done,
                Err(e) => Warmed::Failed(e),
            };
            let built = build.and_then(|h| h.join().ok());
            log::debug!(
                "shader {} warmed up in {:.1} ms",
                c.version,
                t0.elapsed().as_secs_f64() * 1e3
            );
            let _ = msgs.send(Msg::Warmed {
                candidate: c,
                outcome,
                renderer: Some(Spare {
                    renderer,
                    threads: spare.threads,
                }),
                built,
                took: t0.elapsed(),
            });
        });
        if let Err(e) = started {
            self.warming -= 1;
            log::warn!("cannot start a warm-up thread: {e}");
        }
    }

    /// A thread about to work for shader `version`, known to the worker until its
    /// warm-up is received ([`Worker::warmed`]).
    fn worker_thread(&mut self, version: u64) -> BuildThread {
        let t = BuildThread {
            version,
            tids: Arc::new(Mutex::new(Vec::new())),
            newest: self.newest.clone(),
        };
        self.threads.push((version, t.tids.clone()));
        t
    }

    /// The threads of warm-ups and builds older than the newest save, at the lowest
    /// priority (a thread not started yet lowers its own).
    pub(super) fn lower_superseded(&mut self) {
        self.newest.store(self.version, Ordering::SeqCst);
        for (v, tids) in &self.threads {
            if *v >= self.version {
                continue;
            }
            for tid in tids.lock().map(|l| l.clone()).unwrap_or_default() {
                log::debug!("shader {v} superseded: its thread {tid} goes to the lowest priority");
                crate::process::lowest_priority(tid);
            }
        }
    }

    pub(super) fn warmed(
        &mut self,
        c: Candidate,
        outcome: Warmed,
        renderer: Option<Spare>,
        built: Option<Result<crate::raster::ShadingPipelines, crate::GpuError>>,
    ) {
        self.warming -= 1;
        // its threads are done (a build beside the warm-up was joined)
        self.threads.retain(|(v, _)| *v != c.version);
        // a warm-up a newer save replaced ran at the lowest priority: its device is not kept
        let current = c.version == self.version;
        if let (Warmed::Done, Some(r), true, true) =
            (&outcome, renderer, self.inputs.tuning.keep_warm_renderer, current)
        {
            self.spare.get_or_insert(r);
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
        let built = match built {
            Some(b) => b,
            None => {
                let b = self.builder.build(&c.module);
                log::debug!("pipelines built in {:.1} ms", t1.elapsed().as_secs_f64() * 1e3);
                b
            }
        };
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

/// A warm-up's renderer kept for the next (its device, and the rasterizer's pipelines
/// built), with the threads the driver started for that device.
pub(super) struct Spare {
    renderer: Box<crate::Renderer>,
    threads: Vec<i64>,
}

/// The threads working for one shader version (a warm-up's or a build's, and its
/// device's), as the worker knows them, for [`Worker::lower_superseded`].
struct BuildThread {
    version: u64,
    tids: Arc<Mutex<Vec<i64>>>,
    /// the newest save's version
    newest: Arc<AtomicU64>,
}

impl BuildThread {
    /// Called first on the thread: records it.
    fn started(&self) {
        self.add(&[crate::process::thread_id()]);
    }

    /// Records threads working for this version, at the lowest priority at once when a
    /// newer save came before.
    fn add(&self, tids: &[i64]) {
        if let Ok(mut list) = self.tids.lock() {
            list.extend_from_slice(tids);
        }
        if self.newest.load(Ordering::SeqCst) > self.version {
            for t in tids {
                crate::process::lowest_priority(*t);
            }
        }
    }
}
