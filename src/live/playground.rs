//! The playground's logic, with no window: controls → draw options, hot reloads applied,
//! the hardware path's pipeline state, the frame, screenshots and the inspector. The
//! winit/egui shell (shell.rs) feeds it [`Action`]s and presents its output; the tests
//! drive it directly.
//!
//! The playground's state and the actions on it stay one type, so that the window and
//! the tests drive the same thing; reloads are applied in playground/reloads.rs,
//! screenshots and the inspector are in playground/pixels.rs, frames in steps in frames.rs.
//! When a frame is due is in playground/schedule.rs. Over 600 lines, and whole: the
//! playground's state and the actions on it, which are one type (above).

use super::frames::{Flight, SLOW_FRAME};
use super::input::{Keyboard, MouseState};
use super::orbit::Orbit;
use super::watch::{HotReload, Inputs};
use crate::raster::{Cull, DrawOptions, PixelInfo, Raster, ShadingPipelines, View, Visibility};
use crate::scene::{Filter, LightSpace, Lighting};
use crate::session::{panels, Loaded, Session, SessionError, SessionSpec, VisibilityChoice};
use crate::shader::{Diagnostic, ShadingModule, UserShader};
use crate::{Frame, Gpu, GpuError};
use glam::Vec2;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Instant, SystemTime};

mod pixels;
mod reloads;
mod schedule;
pub use pixels::{civil_date, inspector_text, Explained};
pub use schedule::PictureKey;

/// What `rastertoy run` was asked to show.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    pub spec: SessionSpec,
    /// write a screenshot of the rendered pixels here after `exit_after` frames
    pub screenshot: Option<PathBuf>,
    /// close after this many presented frames (for tests and scripts)
    pub exit_after: Option<u64>,
    /// start with the overlay shown
    pub overlay: bool,
    /// wakes the window's event loop when a reload is waiting (a still window sleeps)
    pub waker: Option<super::watch::Waker>,
}

/// What the overlay edits.
#[derive(Clone, Debug, PartialEq)]
pub struct Controls {
    pub overlay: bool,
    pub view: View,
    pub visibility: Visibility,
    pub side_by_side: bool,
    pub raster: Raster,
    pub depth_bits: u32,
    pub cull: Cull,
    pub filter: Filter,
    pub paused: bool,
    /// the material and ambient light the overlay edits (the lights' places come from
    /// `light_space` each frame)
    pub lighting: Lighting,
    pub light_strength: f32,
    /// where the default lights are: beside the camera, or fixed around the mesh
    pub light_space: LightSpace,
    /// the `// @param` values
    pub params: Vec<[f32; 4]>,
    /// one of the shader's `// @panels` alone (None: all of them)
    pub panel: Option<u32>,
}

/// The hardware path's pipelines for the shader in use: built on the reload worker when
/// first asked for, never on the frame thread.
#[derive(Clone, Debug, PartialEq)]
pub enum HardwareState {
    Unbuilt,
    Building,
    Ready,
    Failed(String),
}

/// What the user did, in the window's terms but without its types.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    ToggleOverlay,
    TogglePause,
    /// step the time by this many seconds (while paused)
    Step(f32),
    Screenshot,
    /// the camera home, the screen passes' buffers cleared, the frame count at 0 (R)
    Reset,
    /// drag by this many pixels in a window this many pixels high
    Orbit(Vec2, f32),
    Pan(Vec2, f32),
    Zoom(f32),
    /// the cursor is here (window pixels)
    Cursor(Vec2),
    /// the left button went down or up (Shadertoy's mouse)
    Button(bool),
    /// inspect the pixel under the cursor position
    Inspect(Vec2),
    /// inspect the pixel this far from the inspected one (Ctrl+arrow keys)
    InspectStep(i32, i32),
    /// keep a slow new shader (the overlay's "keep")
    KeepShader,
    /// go back to the shader before the current one
    RevertShader,
    /// a key (JavaScript key code) went down (true) or up, for the shader's keyboard
    Key(u8, bool),
    /// the window lost the keyboard: every key is up
    ReleaseKeys,
}

/// The playground, window-free.
pub struct Playground {
    pub session: Session,
    pub opts: RunOptions,
    hot: Option<HotReload>,
    /// the last bad save's errors (the last good shader keeps running)
    pub errors: Vec<Diagnostic>,
    /// a short message for the overlay, and when it came
    pub message: Option<(String, Instant)>,
    orbit: Orbit,
    home: Orbit,
    pub controls: Controls,
    mouse: MouseState,
    keys: Keyboard,
    time: f32,
    frame: u64,
    /// a running mean of the frame time
    pub frame_ms: f32,
    pub inspector: Option<PixelInfo>,
    /// the inspected pixel's panel name ("" with one panel) and its window position
    pub inspected: Option<(String, Vec2)>,
    /// the inspected pixel: (panel, x, y) in the panel's pixels
    pub inspected_pixel: Option<(usize, u32, u32)>,
    /// its history and the shader's values there
    pub explained: Option<Explained>,
    /// the shader generation's instrumented pipelines, or why there are none
    debug_shader: Option<(u64, Result<crate::raster::DebugShader, String>)>,
    /// the last frame's panels and inputs (the inspector redraws a panel to read it)
    last_drawn: Option<(Vec<DrawOptions>, Frame)>,
    pub hardware: HardwareState,
    /// shaders installed so far (the hardware path is built for one of them)
    generation: u64,
    /// a reload waiting for its first presented frame: (file write, worker saw it)
    latency: Option<(Option<SystemTime>, Instant)>,
    /// the panels of the last frame drawn
    last_panels: usize,
    /// the window's frame in flight
    pub flight: Flight,
    /// the last complete frame, as shown (screenshots are written from it)
    pub last_image: Option<image::RgbaImage>,
    /// the shader before the current one, to go back to
    previous: Option<(Box<ShadingModule>, ShadingPipelines)>,
    /// a new shader is being built and warmed up, since then
    pub building: Option<Instant>,
    /// the shader generation the user chose to keep although slow
    kept: Option<u64>,
    /// how long the frames of the shader before the current one took
    baseline: Option<std::time::Duration>,
    /// a Ctrl+click to serve when no frame is in flight
    pending_inspect: Option<Vec2>,
    /// the screen passes are off: the mesh is drawn in parts, which cannot feed them
    passes_off: bool,
    /// the device was lost (set by its callback)
    lost: Arc<AtomicBool>,
    /// the size frames are rendered at, when the window's is larger than a target can be
    pub scaled: Option<((u32, u32), (u32, u32))>,
    /// the picture's inputs when the last frame began ([`Playground::picture_key`])
    drawn: Option<PictureKey>,
    /// a frame is due whatever the inputs say (a reload, a reset)
    redraw: bool,
    /// a step asked for while paused: the time it moves by
    step: Option<f32>,
    /// what the overlay shows changed ([`Playground::take_news`])
    news: bool,
    /// the shader's notes (a GLSL file's uniform that became a parameter, …) as last said
    notes: String,
}

impl Playground {
    /// A playground of `opts`. A shader file that does not compile (or validate) opens on
    /// the embedded default shader with its errors shown, and the playground waits for a
    /// fix as after any bad save; a shader file that cannot be read at all is an error.
    pub fn new(gpu: Arc<Gpu>, opts: RunOptions) -> Result<Playground, SessionError> {
        let spec = &opts.spec;
        let (loaded, errors) = match spec.load() {
            Ok(mut loaded) => {
                let caps = crate::shader::capabilities(gpu.device.features());
                match crate::raster::compose(&loaded.user, caps, Raster::Compute) {
                    Ok(_) => (loaded, Vec::new()),
                    Err(d) if spec.shader.is_some() => {
                        loaded.user = UserShader::default_shader();
                        (loaded, d)
                    }
                    Err(d) => return Err(SessionError::Shader(d.into())),
                }
            }
            // a file that exists but is not a shader yet (not UTF-8, too large, a
            // refused line): waited for too
            Err(SessionError::Shader(d)) if spec.shader.as_ref().is_some_and(|p| p.is_file()) => {
                let without = SessionSpec {
                    shader: None,
                    ..spec.clone()
                };
                (without.load()?, d.0)
            }
            Err(e) => return Err(e),
        };
        if !errors.is_empty() {
            eprint!("{}", crate::shader::diagnostics::render_all(&errors));
            eprintln!("(showing the default shader until the file compiles; the window waits for a save)");
        }
        Playground::open_with(gpu, opts, loaded, errors)
    }

    /// A playground on `gpu` from inputs already read (a recovery passes the shader in use).
    pub fn open(gpu: Arc<Gpu>, opts: RunOptions, loaded: Loaded) -> Result<Playground, SessionError> {
        Playground::open_with(gpu, opts, loaded, Vec::new())
    }

    /// As [`Playground::open`], with the errors of the user's shader file when `loaded`
    /// holds the default shader in its place (the files they name are watched too).
    fn open_with(
        gpu: Arc<Gpu>,
        opts: RunOptions,
        loaded: Loaded,
        errors: Vec<Diagnostic>,
    ) -> Result<Playground, SessionError> {
        let spec = &opts.spec;
        // a window larger than a render target renders smaller and scales (prepare_frame)
        let mut fitting = spec.clone();
        fitting.size = crate::raster::largest_fitting(&gpu.device.limits(), spec.size);
        let session = Session::from_loaded(gpu.clone(), &fitting, loaded)?;
        let lost = Arc::new(AtomicBool::new(false));
        let flag = lost.clone();
        gpu.device.set_device_lost_callback(move |_, message| {
            log::warn!("the GPU device was lost: {message}");
            flag.store(true, Ordering::SeqCst);
        });
        let (centre, radius) = session.mesh.bounding_sphere();
        let explicit = spec.camera.near.is_some() || spec.camera.far.is_some();
        let orbit = Orbit::from_camera(&session.camera, centre, radius, explicit);
        let inputs = Inputs {
            shader: spec.shader.clone(),
            mesh: (!spec.mesh.starts_with("builtin:")).then(|| PathBuf::from(&spec.mesh)),
            mesh_sources: session.mesh.sources.clone(),
            normals: spec.normals,
            textures: std::array::from_fn(|i| {
                spec.textures[i]
                    .as_ref()
                    .filter(|t| !t.starts_with("builtin:"))
                    .map(PathBuf::from)
            }),
            include_dirs: spec.include_dirs.clone(),
            waker: opts.waker.clone(),
            after_read: None,
            tuning: Default::default(),
        };
        // the shader's files; in place of the default, the files the errors name
        let mut files = if session.user.is_default() {
            Vec::new()
        } else {
            session.module.composition.user_files()
        };
        files.extend(errors.iter().map(|d| PathBuf::from(&d.file)).filter(|f| f.is_file()));
        let caps = crate::shader::capabilities(gpu.device.features());
        // the worker runs even with nothing to watch: it builds the hardware path
        let hot = match HotReload::start(inputs, files, session.renderer.pipeline_builder(), caps) {
            Ok(h) => Some(h),
            Err(e) => {
                log::warn!("{e}: hot reload is off");
                None
            }
        };
        let hardware = if session.renderer.has_hardware() {
            HardwareState::Ready
        } else {
            HardwareState::Unbuilt
        };
        let controls = Controls {
            overlay: opts.overlay,
            view: spec.view,
            visibility: spec.draw_options().visibility,
            side_by_side: spec.visibility == VisibilityChoice::Both,
            raster: spec.raster,
            depth_bits: spec.depth_bits,
            cull: spec.cull,
            filter: spec.filter,
            paused: false,
            lighting: Lighting::default_for(&session.camera, centre, radius),
            light_strength: 1.0,
            light_space: spec.light_space,
            params: session.params.clone(),
            panel: spec
                .panel
                .as_deref()
                .and_then(|c| crate::shader::panels::find_panel(&session.module.panels, c).ok()),
        };
        Ok(Playground {
            time: spec.time,
            session,
            opts,
            hot,
            errors,
            message: None,
            home: orbit,
            orbit,
            controls,
            mouse: MouseState::default(),
            keys: Keyboard::default(),
            frame: 0,
            frame_ms: 0.0,
            inspector: None,
            inspected: None,
            last_drawn: None,
            inspected_pixel: None,
            explained: None,
            debug_shader: None,
            hardware,
            generation: 0,
            latency: None,
            last_panels: 1,
            flight: Flight::default(),
            last_image: None,
            previous: None,
            building: None,
            kept: None,
            baseline: None,
            pending_inspect: None,
            passes_off: false,
            lost,
            scaled: None,
            drawn: None,
            redraw: true,
            step: None,
            news: true,
            notes: String::new(),
        })
        .map(|mut p| {
            p.tell_notes();
            p
        })
    }

    /// Shaders installed so far.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Whether the device was lost (a GPU reset, or a dispatch that ran too long).
    pub fn is_lost(&self) -> bool {
        self.lost.load(Ordering::SeqCst)
    }

    /// After a device loss: the same playground on a new device, with the shader, mesh,
    /// controls and camera it had.
    pub fn recover(self) -> Result<Playground, SessionError> {
        let gpu = Arc::new(Gpu::new()?);
        let user = self.root_shader().unwrap_or_else(|| self.session.user.clone());
        let loaded = Loaded {
            user,
            mesh: self.session.mesh.clone(),
            textures: self.session.spec.load().map(|l| l.textures).unwrap_or_default(),
        };
        let mut p = Playground::open(gpu, self.opts.clone(), loaded)?;
        (p.controls, p.orbit, p.home, p.time, p.frame) = (self.controls, self.orbit, self.home, self.time, self.frame);
        p.say("the GPU device was lost: rastertoy opened a new one and rebuilt the shader in use");
        Ok(p)
    }

    /// Whether the current shader's frames are slow, and how slow, measured: the last
    /// complete frame's time, or the time so far of one in flight that has run longer
    /// (false: that frame is not complete). None once kept.
    pub fn slow_frames(&self) -> Option<(std::time::Duration, bool)> {
        if self.kept == Some(self.generation) {
            return None;
        }
        let (t, complete) = self.flight.frame_time(self.generation)?;
        // slow because of this shader, not because every frame is (a huge window)
        let before = self.baseline.unwrap_or_default();
        (t > SLOW_FRAME && t > before * 2).then_some((t, complete))
    }

    /// Whether nothing is running on the GPU for the window: no frame in flight, no
    /// shader being built.
    pub fn is_quiet(&self) -> bool {
        self.flight.is_idle() && self.building.is_none()
    }

    /// Whether the overlay's figures move by themselves: a shader being built, a frame
    /// in flight (its progress), a message still shown.
    pub fn overlay_moves(&self) -> bool {
        self.building.is_some() || !self.flight.is_idle() || self.message.is_some()
    }

    /// Whether there is a shader to go back to.
    pub fn can_revert(&self) -> bool {
        self.previous.is_some()
    }

    pub fn gpu(&self) -> &Arc<Gpu> {
        self.session.renderer.gpu()
    }

    /// A message for the terminal and the overlay.
    pub fn say(&mut self, m: impl Into<String>) {
        let m = m.into();
        eprintln!("{m}");
        self.message = Some((m, Instant::now()));
        self.news = true;
    }

    /// Applies one action.
    pub fn handle(&mut self, a: Action) {
        match a {
            Action::ToggleOverlay => self.controls.overlay = !self.controls.overlay,
            Action::TogglePause => {
                self.controls.paused = !self.controls.paused;
                log::debug!("paused: {}", self.controls.paused);
                if !self.controls.paused {
                    // the time runs on from where it stopped, not by the pause's length
                    self.flight.restart_clock();
                }
            }
            // a step moves the time and, forward, one frame of every state
            Action::Step(dt) if self.controls.paused => self.step = Some(self.step.unwrap_or(0.0) + dt),
            Action::Step(_) => {}
            Action::Screenshot => self.screenshot(None),
            Action::Reset => {
                self.orbit = self.home;
                self.frame = 0;
                self.session.renderer.reset_passes();
                self.redraw = true;
            }
            Action::Orbit(d, h) => self.orbit.rotate(d, h),
            Action::Pan(d, h) => self.orbit.pan(d, h),
            Action::Zoom(steps) => self.orbit.zoom(steps),
            Action::Cursor(p) => self.mouse.moved(p),
            Action::Button(down) => self.mouse.button(down),
            Action::Inspect(p) if self.flight.is_idle() => self.inspect(p),
            Action::Inspect(p) => self.pending_inspect = Some(p),
            Action::InspectStep(dx, dy) if self.flight.is_idle() => self.inspect_step(dx, dy),
            Action::InspectStep(..) => {}
            Action::KeepShader => self.kept = Some(self.generation),
            Action::RevertShader => self.revert(),
            Action::Key(code, down) => self.keys.key(code, down),
            Action::ReleaseKeys => self.keys.release_all(),
        }
    }

    /// A Ctrl+click that waited for the frame in flight.
    /// Mid-frame (`mid_frame`), only with one panel: another panel would be drawn again
    /// over the frame in flight.
    pub(super) fn serve_inspect(&mut self, mid_frame: bool) {
        // mid-frame, the output still holds the last frame's colours where blocks are
        // not shaded yet: the inspector waits for the frame's end
        if mid_frame {
            return;
        }
        if let Some(p) = self.pending_inspect.take() {
            self.inspect(p);
        }
        if self.inspector.is_some() {
            self.refresh_inspector();
        }
    }

    /// The panels this frame draws.
    pub fn panels(&mut self) -> Vec<DrawOptions> {
        let shader_panels = self.session.module.panels.len();
        if self.hardware_ready() {
            // the GPU's rasterizer has only the z-buffer at full precision, and no overdraw count
            let view = if self.controls.view == View::Overdraw {
                View::Shaded
            } else {
                self.controls.view
            };
            let draw = DrawOptions {
                cull: self.controls.cull,
                view,
                raster: Raster::Hardware,
                ..Default::default()
            };
            return panels(draw, false, shader_panels, self.controls.panel);
        }
        let passes = self.session.renderer.pass_set();
        let off = !passes.is_empty() && self.session.renderer.mesh_parts() > 1;
        if off != self.passes_off {
            self.passes_off = off;
            self.session.renderer.set_passes_off(off);
            if off {
                self.say(format!(
                    "this mesh is drawn in {} parts (past one storage binding), which cannot feed the \
                     shader's screen passes ({}): showing the scene without them",
                    self.session.renderer.mesh_parts(),
                    passes.describe()
                ));
            }
        }
        if self.controls.side_by_side && !self.session.renderer.pass_set().is_empty() {
            self.controls.side_by_side = false;
            self.say("this shader's screen passes run on one panel: painter | zbuffer side by side is off");
        }
        let c = &self.controls;
        let draw = DrawOptions {
            cull: c.cull,
            view: c.view,
            visibility: c.visibility,
            depth_bits: c.depth_bits,
            ..Default::default()
        };
        panels(draw, c.side_by_side, shader_panels, c.panel)
    }

    /// The names of the panels this frame draws, left to right (empty for one unnamed),
    /// as `render` writes them ([`crate::raster::panel_labels`]).
    pub fn panel_names(&self) -> Vec<String> {
        let c = &self.controls;
        let draw = DrawOptions {
            visibility: c.visibility,
            raster: c.raster,
            ..Default::default()
        };
        let names = &self.session.module.panels;
        crate::raster::panel_labels(names, &panels(draw, c.side_by_side, names.len(), c.panel))
    }

    /// The frame's inputs after `dt` seconds; `advancing`: the frame moves the time and
    /// the frame number (not while paused, unless a step asks).
    fn frame_inputs(&mut self, dt: f32, advancing: bool) -> Frame {
        self.frame_ms = if self.frame_ms == 0.0 {
            dt * 1e3
        } else {
            self.frame_ms * 0.9 + dt * 1e3 * 0.1
        };
        let step = self.step.take();
        let dt = match step {
            Some(s) => s,
            None if self.controls.paused => 0.0,
            None => dt,
        };
        self.time += dt;
        // the camera (turned by --orbit as the time goes), and the lights beside it or
        // fixed around the mesh
        let camera = self.orbit.camera().orbited(self.opts.spec.orbit * self.time);
        let placed = Lighting::in_space(self.controls.light_space, &camera, self.orbit.centre, self.orbit.radius);
        let mut lighting = Lighting {
            lights: placed.lights,
            ..self.controls.lighting.clone()
        };
        for l in &mut lighting.lights {
            for c in &mut l.intensity[..3] {
                *c *= self.controls.light_strength;
            }
        }
        let secs = SystemTime::now()
            .duration_since(SystemTime::UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0);
        // a frame that does not advance shows the frame number of the last that did
        let number = if advancing {
            self.frame
        } else {
            self.frame.saturating_sub(1)
        };
        Frame {
            camera,
            lighting,
            time: self.time,
            delta: dt,
            frame: number as u32,
            mouse: self.mouse.uniform(),
            date: civil_date(secs),
            filter: self.controls.filter,
            keys: self.keys.bits(),
        }
    }

    /// The size frames are rendered at for a window of `size`: the window's, unless a
    /// render target cannot be that large (its visibility buffer, 8 bytes a pixel, must fit
    /// one storage binding): then the largest of the same aspect that fits, which the
    /// window scales up.
    pub fn render_size(&self, size: (u32, u32)) -> (u32, u32) {
        crate::raster::largest_fitting(&self.gpu().device.limits(), size)
    }

    /// The panels and the frame for the next frame at `size`, `dt` seconds after the last:
    /// the renderer resized and its parameters set. The frame advances the state (the
    /// frame number, the screen passes) unless paused without a step forward: the third.
    pub(super) fn prepare_frame(
        &mut self,
        size: (u32, u32),
        dt: f32,
    ) -> Result<(Vec<DrawOptions>, Frame, bool), GpuError> {
        let render = self.render_size(size);
        let scaled = (render != size).then_some((render, size));
        if scaled != self.scaled {
            if let Some(((rw, rh), (ww, wh))) = scaled {
                self.say(format!(
                    "the window is {ww}×{wh}, more than one render target holds on this adapter: \
                     rendering at {rw}×{rh} and scaling it to the window"
                ));
            }
            self.scaled = scaled;
        }
        let mut panels = self.panels();
        if render.0 < panels.len() as u32 {
            panels.truncate(1);
        }
        let r = &mut self.session.renderer;
        r.resize(render.0, render.1)?;
        let bytes = self.session.module.params.bytes(&self.controls.params);
        r.set_param_bytes(&bytes)?;
        self.redraw = false;
        // a paused window still draws its first frame (after a start or R) whole
        let advancing = !self.controls.paused || self.step.is_some_and(|s| s > 0.0) || self.frame == 0;
        self.session.renderer.set_passes_held(!advancing);
        let frame = self.frame_inputs(dt, advancing);
        if advancing
            && self
                .opts
                .spec
                .reset_every
                .is_some_and(|n| self.frame > 0 && self.frame.is_multiple_of(n as u64))
        {
            self.session.renderer.reset_passes();
        }
        self.last_panels = panels.len();
        self.last_drawn = Some((panels.clone(), frame.clone()));
        self.mouse.clicked_this_frame = false;
        self.keys.frame_done();
        if advancing {
            self.frame += 1;
        }
        // what the picture is drawn from, once the frame took its inputs (a key's press is
        // this frame's alone): a change from now on calls for the next
        self.drawn = Some(self.picture_key(size));
        Ok((panels, frame, advancing))
    }

    /// Renders the next frame, `dt` seconds after the last, at `size` (the window's),
    /// into the renderer's output ([`Playground::output`]), without waiting for it.
    pub fn draw(&mut self, size: (u32, u32), dt: f32) -> Result<(), GpuError> {
        let (panels, frame, _) = self.prepare_frame(size, dt)?;
        self.session.renderer.render_panels(&frame, &panels)
    }

    /// A frame is complete and shown.
    pub(super) fn frame_done(&mut self, image: image::RgbaImage) {
        self.last_image = Some(image);
        self.presented();
    }

    /// What the last frame drew (all panels).
    pub fn output(&self) -> Option<&wgpu::Texture> {
        self.session.renderer.output()
    }

    /// After the frame was shown: logs a reload's latency, from the file write.
    pub fn presented(&mut self) {
        if let Some((written, seen)) = self.latency.take() {
            let from_write = written.and_then(|t| SystemTime::now().duration_since(t).ok());
            log::debug!(
                "shader reload presented: {:.1} ms after the file write, {:.1} ms after the file event",
                from_write.map_or(f64::NAN, |d| d.as_secs_f64() * 1e3),
                seen.elapsed().as_secs_f64() * 1e3
            );
        }
    }
}
