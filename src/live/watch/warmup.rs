//! Warm-up: each valid save is built first on a device of its own (an 8×8 frame), so
//! that a shader the driver takes minutes to compile never holds the frame loop's
//! device; a newer save supersedes one that waits. On Vulkan, when the last warm-up was
//! quick, the window's pipelines are built beside the warm-up instead of after it.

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
        let started = std::thread::Builder::new().name("warm-up".into()).spawn(move || {
            // a spare renderer keeps the rasterizer's own pipelines from its last warm-up
            let fresh = || -> Result<Box<crate::Renderer>, crate::GpuError> {
                let gpu = Arc::new(Gpu::new()?);
                Ok(Box::new(crate::raster::warm_renderer(gpu, crate::Atomics::Auto)?))
            };
            let mut renderer = match spare.map(Ok).unwrap_or_else(fresh) {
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
            let t0 = Instant::now();
            let (outcome, built) = std::thread::scope(|scope| {
                let module = &c.module;
                let build = parallel.map(|b| scope.spawn(move || b.build(module)));
                let outcome = match crate::raster::warm_up_on(&mut renderer, module) {
                    Ok(()) => Warmed::Done,
                    Err(e) => Warmed::Failed(e),
                };
                let built = build.and_then(|h| h.join().ok());
                (outcome, built)
            });
            log::debug!(
                "shader {} warmed up in {:.1} ms",
                c.version,
                t0.elapsed().as_secs_f64() * 1e3
            );
            let _ = msgs.send(Msg::Warmed {
                candidate: c,
                outcome,
                renderer: Some(renderer),
                built,
                took: t0.elapsed(),
            });
        });
        if let Err(e) = started {
            self.warming -= 1;
            log::warn!("cannot start a warm-up thread: {e}");
        }
    }

    pub(super) fn warmed(
        &mut self,
        c: Candidate,
        outcome: Warmed,
        renderer: Option<Box<crate::Renderer>>,
        built: Option<Result<crate::raster::ShadingPipelines, crate::GpuError>>,
    ) {
        self.warming -= 1;
        if let (Warmed::Done, Some(r), true) = (&outcome, renderer, self.inputs.tuning.keep_warm_renderer) {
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
