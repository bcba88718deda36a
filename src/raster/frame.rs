//! The frame in one place. [`Renderer::record_frame`] records a frame's stages top to
//! bottom, as docs/architecture.md's table lists them:
//!
//! clear → vertex → per raster phase and mesh part (setup, hi-z, tiles) → resolve
//! (classify, then shade the listed blocks) → copy into the output → screen passes;
//! or, on the hardware path, vertex → the GPU's own raster and depth test.
//!
//! `render` draws a whole frame in one submission. The window draws the same frame in
//! steps ([`Span`]): the visibility first, then the listed blocks in chunks, each one
//! submission, so that a slow fragment() never holds its thread. Both record through
//! `record_frame`.

use super::commands::linear_groups;
use super::options::{DrawOptions, Raster, Switch, Visibility, ITEM_CAPACITY, RECORD_CAPACITY};
use super::profiler::StageTimer;
use super::renderer::{Crop, Renderer};
use super::resources::{MeshBuffers, Target};
use super::types::RtParams;
use super::visibility::KeyMode;
use super::{hardware, hiz, resolve, setup, tiles, util, vertex};
use crate::gpu::{Gpu, GpuError, PendingRead};
use crate::scene::{Camera, Frame};

/// Which stretch of a frame one submission records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Span {
    /// the whole frame
    Whole,
    /// up to the resolve's classify: the covered blocks are listed, none is shaded
    Visibility,
    /// `count` of the listed blocks shaded, from the `base`-th; `last`: the frame's last
    /// chunk (the output and the screen passes follow it)
    Chunk { base: u32, count: u32, last: bool },
}

/// A frame readied by [`Renderer::prepare_frame`]: what its recording needs beyond
/// the renderer's buffers and pipelines.
#[derive(Clone, Debug)]
pub(super) struct FramePlan {
    pub opts: DrawOptions,
    /// the parameters every part's `RtParams` starts from
    pub params: RtParams,
    /// the raster phases (two on the 32-bit path), and each one's pipelines in
    /// `Renderer::raster`
    pub phases: &'static [KeyMode],
    pub rasters: Vec<usize>,
    /// whether the frame's last submission runs the screen passes, and whether they
    /// advance their state (not while it is held)
    pub run_passes: bool,
    pub advance_passes: bool,
}

impl FramePlan {
    /// Whether `span` ends the frame: the output then holds the picture.
    fn finishes(&self, span: Span) -> bool {
        match span {
            Span::Whole => true,
            Span::Visibility => false,
            Span::Chunk { last, .. } => last,
        }
    }
}

impl Renderer {
    /// Readies a frame of `opts`: the pipelines it needs, the pass buffers, the bind
    /// groups, and its uniforms written.
    pub(super) fn prepare_frame(&mut self, frame: &Frame, opts: &DrawOptions) -> Result<FramePlan, GpuError> {
        let shades = opts.view.shades();
        let shading = self.shading.as_mut().ok_or(GpuError::NotReady("no shader set"))?;
        shading.prepare(&self.gpu, shades)?;
        if opts.raster == Raster::Hardware {
            hardware::check_options(opts)?;
            let hw = self
                .hardware
                .as_mut()
                .ok_or(GpuError::NotReady("no hardware shader set"))?;
            hw.prepare(&self.gpu, shades)?;
        }
        let native = self.native64 && opts.tuning.is_on(Switch::NativeWide);
        let phases = KeyMode::phases(opts, self.atomics64);
        let mut rasters = Vec::with_capacity(phases.len());
        if opts.raster == Raster::Compute {
            for &m in phases {
                rasters.push(self.raster_pipelines(m, native, self.probing)?);
            }
        }
        let run_passes = self.prepare_passes(opts)?;
        self.bind()?;
        self.show_panel_normals(opts.panel)?;
        let (Some(mesh), Some(target)) = (&self.mesh, &self.target) else {
            return Err(GpuError::NotReady("nothing bound"));
        };
        if opts.raster == Raster::Hardware && mesh.parts.len() > 1 {
            return Err(GpuError::Unsupported(format!(
                "the hardware path draws a mesh that fits one storage binding, and this one takes {} \
                 ({} triangles): draw it with --raster compute",
                mesh.parts.len(),
                mesh.triangle_count
            )));
        }
        let (w, h) = (target.width, target.height);
        let (depth_near, depth_far) = depth_view_span(&frame.camera, mesh.sphere);
        let crop = self.crop.unwrap_or(Crop {
            origin: (0, 0),
            full: (w, h),
        });
        let params = RtParams {
            width: w,
            height: h,
            crop_x: crop.origin.0,
            crop_y: crop.origin.1,
            full_width: crop.full.0,
            full_height: crop.full.1,
            touched_base: Target::touched_base(w, h),
            output_pitch: Target::output_pitch(w),
            triangle_count: mesh.triangle_count,
            vertex_count: mesh.vertex_count,
            cull: opts.cull as u32,
            view: opts.view.code(),
            record_capacity: RECORD_CAPACITY,
            item_capacity: ITEM_CAPACITY,
            small_area: opts.small_area,
            // the overdraw view counts every fragment, whatever the visibility
            visibility: if opts.view.counts_fragments() {
                Visibility::ZBuffer.code()
            } else {
                opts.visibility.code()
            },
            depth_bits: opts.depth_bits.min(24),
            tuning: opts.effective_tuning().bits(),
            depth_near,
            depth_far,
            ..Default::default()
        };
        let mut globals = frame.globals(crop.full.0, crop.full.1);
        (globals.panel, globals.panel_count) = (opts.panel, opts.panel_count.max(1));
        for (slot, t) in globals.texture_size.iter_mut().zip(&self.textures) {
            let (tw, th) = (t.size.0 as f32, t.size.1 as f32);
            *slot = [tw, th, 1.0 / tw, 1.0 / th];
        }
        let b = &self.buffers;
        self.gpu.queue.write_buffer(&b.globals, 0, bytemuck::bytes_of(&globals));
        self.gpu.queue.write_buffer(&b.user_params, 0, &self.param_bytes);
        Ok(FramePlan {
            opts: *opts,
            params,
            phases,
            rasters,
            run_passes,
            advance_passes: !self.passes_held,
        })
    }

    /// Draws `opts` as `span` of a new frame: the whole frame, or (a window's frame in
    /// steps) its visibility, the shading left to [`Renderer::resolve_chunk`].
    pub(super) fn draw_panel(&mut self, frame: &Frame, opts: &DrawOptions, span: Span) -> Result<(), GpuError> {
        let plan = self.prepare_frame(frame, opts)?;
        self.plan = Some(plan);
        self.submit(span, Read::Nothing).map(|_| ())
    }

    /// A window's frame in steps: draws `opts`'s visibility and lists the blocks to shade,
    /// in one submission with the read of their count ([`Listed`]). On the hardware path
    /// the whole panel is drawn instead: None.
    pub(super) fn draw_visibility(&mut self, frame: &Frame, opts: &DrawOptions) -> Result<Option<Listed>, GpuError> {
        let compute = opts.raster == Raster::Compute;
        let plan = self.prepare_frame(frame, opts)?;
        self.plan = Some(plan);
        if !compute {
            self.submit(Span::Whole, Read::Nothing)?;
            return Ok(None);
        }
        match self.submit(Span::Visibility, Read::Listed)? {
            Some(Readback::Listed(l)) => Ok(Some(l)),
            _ => Err(GpuError::Internal("the listed blocks were not read".into())),
        }
    }

    /// Shades `count` of the listed blocks, from the `base`-th, of the panel begun with
    /// [`Renderer::draw_deferred`], in one submission (not waited for); `last`: the
    /// panel's last chunk, after which its output is complete. With `read_back`, the
    /// panel is read back in the same submission.
    pub fn resolve_chunk(
        &mut self,
        base: u32,
        count: u32,
        last: bool,
        read_back: bool,
    ) -> Result<Option<PendingRead>, GpuError> {
        let read = if read_back { Read::Output } else { Read::Nothing };
        match self.submit(Span::Chunk { base, count, last }, read)? {
            Some(Readback::Output(r)) => Ok(Some(r)),
            _ => Ok(None),
        }
    }

    /// Records `span` of the frame planned last and submits it, with `read` in the same
    /// submission.
    fn submit(&mut self, span: Span, read: Read) -> Result<Option<Readback>, GpuError> {
        let read_back = read == Read::Output;
        let (Some(plan), Some(mesh), Some(target)) = (&self.plan, &self.mesh, &self.target) else {
            return Err(GpuError::NotReady("no frame planned"));
        };
        let base = match span {
            Span::Chunk { base, .. } => base,
            _ => 0,
        };
        write_part_params(
            &self.gpu,
            mesh,
            &RtParams {
                resolve_base: base,
                ..plan.params
            },
        );
        let gpu = &self.gpu;
        let (read, times) = gpu.scoped("rendering a frame", || {
            let mut enc = gpu
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
            // a chunk is timed with nothing: the stage times are a whole frame's
            let mut timer = match (span, self.staged) {
                (Span::Chunk { .. }, _) => StageTimer::new(None),
                (_, true) => StageTimer::staged(gpu),
                (_, false) => StageTimer::new(self.profiler.as_ref()),
            };
            let recorded = self.record_frame(&mut enc, &mut timer, plan, span, read_back);
            let times = timer.finish(&mut enc);
            let pending = match read {
                Read::Output => Some(Pending::Output(gpu.record_texture_read(&mut enc, &target.output))),
                Read::Listed => Some(Pending::Listed(gpu.record_buffer_read(
                    &mut enc,
                    &target.resolve_count,
                    4,
                ))),
                Read::Nothing => None,
            };
            gpu.queue.submit([enc.finish()]);
            recorded?;
            let readback = pending.map(|p| match p {
                Pending::Output(r) => Readback::Output(r.map()),
                Pending::Listed(r) => Readback::Listed(Listed(r.map())),
            });
            Ok::<_, GpuError>((readback, times?))
        })??;
        if plan.run_passes && plan.advance_passes && plan.finishes(span) {
            if let Some(state) = &mut self.passes {
                state.advance();
            }
        }
        if !matches!(span, Span::Chunk { .. }) {
            self.profile_labels = times.labels;
            self.stage_walls = times.walls;
        }
        Ok(read)
    }

    /// Records `span` of the frame `plan`, in the order of the stages.
    fn record_frame(
        &self,
        enc: &mut wgpu::CommandEncoder,
        timer: &mut StageTimer,
        plan: &FramePlan,
        span: Span,
        read_back: bool,
    ) -> Result<(), GpuError> {
        let (Some(mesh), Some(target), Some(bound), Some(shading)) =
            (&self.mesh, &self.target, &self.bound, &self.shading)
        else {
            return Err(GpuError::NotReady("nothing bound"));
        };
        let opts = &plan.opts;
        let (b, first) = (&self.buffers, &bound.parts[0]);
        let parts = || mesh.parts.iter().zip(&bound.parts);
        let vertex = |enc: &mut wgpu::CommandEncoder, timer: &mut StageTimer| {
            for (part, pb) in parts() {
                let groups = linear_groups(part.vertex_count);
                if groups.0 > 0 {
                    let mut p = timer.compute(enc, "vertex");
                    vertex::record(&mut p, shading, [&bound.globals, &pb.shading], groups);
                }
            }
        };

        // the hardware branch: the user's vertex(), then the GPU's raster, depth test and fragment()
        if opts.raster == Raster::Hardware {
            vertex(enc, timer);
            if let (Some(hw), Some(group)) = (&self.hardware, &bound.hardware) {
                let groups = [&bound.globals, group];
                let draw = hardware::Draw {
                    cull: opts.cull,
                    shades: opts.view.shades(),
                    triangles: mesh.triangle_count,
                };
                hardware::record(enc, timer, hw, target, groups, &draw);
            }
            return Ok(());
        }

        if !matches!(span, Span::Chunk { .. }) {
            // clear: every key to its empty value
            if plan.phases[0].clears_to_zero() {
                enc.clear_buffer(&target.visibility, 0, None);
            } else {
                let mut p = timer.compute(enc, "clear");
                util::record_clear(&mut p, &self.util, &first.util, (target.width, target.height));
            }
            // vertex: the user's vertex() once per vertex of each part
            vertex(enc, timer);
            // per raster phase and part: setup, hi-z, tiles
            target.clear_touched(enc);
            let tuning = opts.effective_tuning();
            for &i in &plan.rasters {
                let raster = &self.raster[i].3;
                // the bounds start afresh for each raster phase, the counters for each part
                enc.clear_buffer(&target.hiz, 0, None);
                for (part, pb) in parts() {
                    let work = setup::SetupWork {
                        groups: linear_groups(part.triangle_count),
                        split: tuning.is_on(Switch::SplitSetup),
                        hiz: tuning.is_on(Switch::Hiz),
                    };
                    if work.groups.0 == 0 {
                        continue;
                    }
                    enc.clear_buffer(&b.counts, 0, None);
                    let groups = [&pb.raster, &pb.util];
                    let mut p = timer.compute(enc, "setup/bin");
                    setup::record(&mut p, raster, &self.util, groups, &b.dispatch_args, &work);
                    drop(p);
                    if work.hiz {
                        let mut p = timer.compute(enc, "hi-z");
                        hiz::record(&mut p, &raster.hiz, &self.util, groups, &b.dispatch_args);
                    }
                    let mut p = timer.compute(enc, "raster");
                    tiles::record(&mut p, &raster.tiles, &pb.raster, &b.dispatch_args);
                }
            }
            enc.clear_buffer(&target.resolve_count, 0, None);
        }

        // resolve: classify the blocks, then shade the listed ones, each part its own pixels
        let shadings: Vec<&wgpu::BindGroup> = bound.parts.iter().map(|p| &p.shading).collect();
        let pipeline = shading
            .resolve_for(opts.view.shades())
            .ok_or(GpuError::Internal("the resolve pipeline was not prepared".into()))?;
        let mut p = timer.compute(enc, "resolve");
        let (w, h) = (target.width, target.height);
        match span {
            Span::Whole | Span::Visibility => resolve::record_classify(&mut p, shading, &bound.globals, first, (w, h)),
            Span::Chunk { .. } => {}
        }
        match span {
            Span::Whole => {
                resolve::record_listed(&mut p, pipeline, &self.util, &bound.globals, &shadings, first, target)
            }
            Span::Chunk { count, .. } => resolve::record_chunk(&mut p, pipeline, &bound.globals, &shadings, count),
            Span::Visibility => {}
        }
        drop(p);

        // copy: the output words into the output texture (a chunk's copy only when it
        // is the last or is read back: at 4096² the copy costs more than the chunk)
        let finishes = plan.finishes(span);
        if finishes || read_back {
            target.copy_output(enc);
        }
        // screen passes: buffer_a … buffer_d, then image
        if let (true, true, Some(state)) = (finishes, plan.run_passes, &self.passes) {
            state.record(enc, timer, shading, bound, target, plan.advance_passes);
        }
        Ok(())
    }
}

/// What a submission reads back beside the frame's work.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Read {
    Nothing,
    /// the output texture
    Output,
    /// the count of blocks the classify listed
    Listed,
}

enum Pending {
    Output(crate::gpu::TextureRead),
    Listed(crate::gpu::BufferRead),
}

enum Readback {
    Output(PendingRead),
    Listed(Listed),
}

/// The count of blocks a deferred panel's classify listed: the blocks there are to
/// shade (a window's progress is measured against it), read without waiting.
pub struct Listed(crate::gpu::PendingBytes);

impl Listed {
    /// The count, once the GPU has listed them (polls without blocking).
    pub fn try_take(&self, gpu: &Gpu) -> Option<Result<u32, GpuError>> {
        self.0
            .try_take(gpu)
            .map(|r| r.map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])))
    }
}

/// Writes each part's `RtParams`: `params` with the part's counts and id base.
fn write_part_params(gpu: &Gpu, mesh: &MeshBuffers, params: &RtParams) {
    for part in &mesh.parts {
        let p = RtParams {
            triangle_count: part.triangle_count,
            vertex_count: part.vertex_count,
            tri_base: part.tri_base,
            ..*params
        };
        gpu.queue.write_buffer(&part.params, 0, bytemuck::bytes_of(&p));
    }
}

/// The distances along the view that the mesh spans: its bounding sphere, within the
/// near and far planes (the depth view's black and white).
fn depth_view_span(camera: &Camera, (centre, radius): (glam::Vec3, f32)) -> (f32, f32) {
    let forward = (camera.target - camera.eye).normalize_or_zero();
    let d = (centre - camera.eye).dot(forward);
    let near = (d - radius).clamp(camera.near, camera.far);
    let far = (d + radius).clamp(camera.near, camera.far);
    if far > near {
        (near, far)
    } else {
        (camera.near, camera.far)
    }
}
