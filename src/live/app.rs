//! The playground window: winit + the compute renderer + an egui overlay, with hot
//! reload. The window never renders anything the headless path does not: it asks
//! the same `Renderer` for a frame and copies its output texture to the surface.

use super::orbit::Orbit;
use super::watch::{HotReload, Inputs, Reload};
use crate::raster::{Cull, DrawOptions, PixelInfo, View};
use crate::scene::{Filter, Lighting};
use crate::shader::{self, Diagnostic, ShadingModule, UserShader};
use crate::{Atomics, CameraSpec, Frame, Gpu, Mesh, Renderer};
use glam::{Vec2, Vec4};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

/// What `rastertoy run` was asked to show.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    pub shader: Option<PathBuf>,
    pub mesh: String,
    pub textures: [Option<String>; 4],
    pub sets: Vec<String>,
    pub size: (u32, u32),
    pub camera: CameraSpec,
    pub cull: Cull,
    pub view: View,
    pub filter: Filter,
    pub atomics: Atomics,
    pub time: f32,
    /// write a screenshot of the rendered pixels here after `exit_after` frames
    pub screenshot: Option<PathBuf>,
    /// close after this many presented frames (for tests and scripts)
    pub exit_after: Option<u64>,
    /// start with the overlay shown
    pub overlay: bool,
    pub visibility: crate::raster::Visibility,
    /// painter's algorithm (left) beside the z-buffer (right)
    pub side_by_side: bool,
    /// rastertoy's compute rasterizer or the GPU's own
    pub raster: crate::raster::Raster,
    pub depth_bits: u32,
    /// recompute vertex normals with this weighting (None: keep the file's)
    pub normals: Option<crate::scene::mesh::NormalWeighting>,
}

/// Shadertoy's iMouse.
#[derive(Clone, Copy, Debug, Default)]
struct MouseState {
    pos: Vec2,
    held_pos: Vec2,
    click: Vec2,
    down: bool,
    clicked_this_frame: bool,
    ever: bool,
}

impl MouseState {
    fn uniform(&self) -> Vec4 {
        if !self.ever {
            return Vec4::ZERO;
        }
        let z = if self.down { self.click.x } else { -self.click.x };
        let w = if self.clicked_this_frame {
            self.click.y
        } else {
            -self.click.y
        };
        Vec4::new(self.held_pos.x, self.held_pos.y, z, w)
    }
}

/// What the overlay edits.
struct Controls {
    overlay: bool,
    view: View,
    visibility: crate::raster::Visibility,
    side_by_side: bool,
    raster: crate::raster::Raster,
    depth_bits: u32,
    cull: Cull,
    filter: Filter,
    paused: bool,
    lighting: Lighting,
    light_strength: f32,
    params: Vec<[f32; 4]>,
    reset_camera: bool,
    screenshot: bool,
}

struct Surface {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    present: wgpu::RenderPipeline,
    present_layout: wgpu::BindGroupLayout,
    /// painter | z-buffer: the two halves copied side by side
    composite: Option<wgpu::Texture>,
}

struct App {
    opts: RunOptions,
    gpu: Arc<Gpu>,
    renderer: Renderer,
    module: ShadingModule,
    mesh: Mesh,
    hot: Option<HotReload>,
    errors: Vec<Diagnostic>,
    message: Option<(String, Instant)>,
    orbit: Orbit,
    home: Orbit,
    controls: Controls,
    mouse: MouseState,
    dragging: Option<MouseButton>,
    last_cursor: Option<Vec2>,
    ctrl: bool,
    time: f32,
    frame: u64,
    last_frame: Instant,
    frame_ms: f32,
    inspector: Option<PixelInfo>,
    /// the hardware path's pipelines were built from the shader in use
    hardware_ready: bool,
    /// a reload waiting for its first presented frame: (file write, worker saw it)
    latency: Option<(Option<SystemTime>, Instant)>,
    egui: egui::Context,
    surface: Option<Surface>,
    fatal: Option<String>,
    presented: u64,
    exit: bool,
}

fn camera_spec_is_explicit(c: &CameraSpec) -> bool {
    c.near.is_some() || c.far.is_some()
}

/// Opens the window and runs until it is closed.
pub fn run(opts: RunOptions) -> anyhow::Result<()> {
    let event_loop = EventLoop::new().map_err(|e| {
        anyhow::anyhow!(
            "no display reachable ({e}).\n\
             The playground needs a window (X11 or Wayland: is DISPLAY or WAYLAND_DISPLAY set?).\n\
             Without one, `rastertoy render` writes the same picture to a PNG."
        )
    })?;
    let display = event_loop.owned_display_handle();
    let gpu = Arc::new(Gpu::for_display(Some(move || {
        Some(Box::new(display.clone()) as Box<dyn wgpu::wgt::WgpuHasDisplayHandle>)
    }))?);
    let mut app = App::new(opts, gpu)?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let result = event_loop.run_app(&mut app);
    // Tear down in order, with the queue idle: the surface before its window, the hot
    // reload worker, then the GPU objects, before the display goes.
    let _ = app.gpu.wait();
    if let Some(s) = app.surface.take() {
        let Surface {
            window,
            surface,
            egui_renderer,
            composite,
            ..
        } = s;
        drop(surface);
        drop(egui_renderer);
        drop(composite);
        drop(window);
    }
    app.hot = None;
    let _ = app.gpu.wait();
    let fatal = app.fatal.take();
    drop(app);
    result?;
    match fatal {
        Some(e) => Err(anyhow::anyhow!(e)),
        None => Ok(()),
    }
}

impl App {
    fn new(opts: RunOptions, gpu: Arc<Gpu>) -> anyhow::Result<App> {
        let atomics64 = gpu.atomics(opts.atomics)?;
        let caps = shader::compose::capabilities(gpu.device.features());
        let mut renderer = Renderer::new(gpu.clone(), atomics64)?;
        let user = match &opts.shader {
            Some(p) => UserShader::load(p).map_err(|d| anyhow::anyhow!(d.render()))?,
            None => UserShader::default_shader(),
        };
        // The first shader must be good: there is no last good one yet.
        let module = shader::compose(&user, caps).map_err(|d| anyhow::anyhow!(shader::diagnostics::render_all(&d)))?;
        renderer.set_shader(&module)?;
        let params = crate::apply_inputs(&mut renderer, &module, &opts.textures, &opts.sets)?;
        let mesh = Mesh::load_with_normals(&opts.mesh, opts.normals)?;
        renderer.set_mesh(&mesh)?;
        let (w, h) = opts.size;
        let camera = opts.camera.resolve(&mesh, w as f32 / h as f32);
        let (centre, radius) = mesh.bounding_sphere();
        let orbit = Orbit::from_camera(&camera, centre, radius, camera_spec_is_explicit(&opts.camera));
        let lighting = Lighting::default_for(&camera, centre, radius);
        let inputs = Inputs {
            shader: opts.shader.clone(),
            mesh: (!opts.mesh.starts_with("builtin:")).then(|| PathBuf::from(&opts.mesh)),
            textures: std::array::from_fn(|i| {
                opts.textures[i]
                    .as_ref()
                    .filter(|t| !t.starts_with("builtin:"))
                    .map(PathBuf::from)
            }),
        };
        let files = module
            .composition
            .files
            .iter()
            .filter(|f| !f.name.starts_with('<'))
            .map(|f| PathBuf::from(&f.name));
        let hot = if opts.shader.is_some() || inputs.mesh.is_some() || inputs.textures.iter().any(Option::is_some) {
            match HotReload::start(inputs, files.collect(), renderer.shading_builder(), caps) {
                Ok(h) => Some(h),
                Err(e) => {
                    log::warn!("{e}: hot reload is off");
                    None
                }
            }
        } else {
            None
        };
        let controls = Controls {
            overlay: opts.overlay,
            view: opts.view,
            visibility: opts.visibility,
            side_by_side: opts.side_by_side,
            raster: opts.raster,
            depth_bits: opts.depth_bits,
            cull: opts.cull,
            filter: opts.filter,
            paused: false,
            lighting,
            light_strength: 1.0,
            params,
            reset_camera: false,
            screenshot: false,
        };
        Ok(App {
            time: opts.time,
            opts,
            gpu,
            renderer,
            module,
            mesh,
            hot,
            errors: Vec::new(),
            message: None,
            home: orbit,
            orbit,
            controls,
            mouse: MouseState::default(),
            dragging: None,
            last_cursor: None,
            ctrl: false,
            frame: 0,
            last_frame: Instant::now(),
            frame_ms: 0.0,
            inspector: None,
            hardware_ready: false,
            latency: None,
            egui: overlay_context(),
            surface: None,
            fatal: None,
            presented: 0,
            exit: false,
        })
    }

    fn say(&mut self, m: impl Into<String>) {
        let m = m.into();
        eprintln!("{m}");
        self.message = Some((m, Instant::now()));
    }

    fn apply_reloads(&mut self) {
        let Some(hot) = &self.hot else { return };
        let events: Vec<Reload> = hot.events.try_iter().collect();
        for e in events {
            match e {
                Reload::Shader {
                    module,
                    pipelines,
                    written,
                    seen,
                } => {
                    self.renderer.install_shader(pipelines);
                    self.hardware_ready = false;
                    // keep slider values of parameters that kept their name and type
                    let old = std::mem::replace(&mut self.module, *module);
                    let mut values = self.module.params.defaults();
                    for (i, p) in self.module.params.params.iter().enumerate() {
                        if let Some(j) = old.params.params.iter().position(|q| q.name == p.name && q.ty == p.ty) {
                            values[i] = self.controls.params[j];
                        }
                    }
                    self.controls.params = values;
                    if !self.errors.is_empty() {
                        eprintln!("shader fixed: {}", self.module.composition.root_user_file());
                    }
                    self.errors.clear();
                    self.latency = Some((written, seen));
                }
                Reload::ShaderFailed { diagnostics } => {
                    eprint!("{}", shader::diagnostics::render_all(&diagnostics));
                    eprintln!("(keeping the last good shader)");
                    self.errors = diagnostics;
                }
                Reload::Mesh { mesh } => match self.renderer.set_mesh(&mesh) {
                    Ok(()) => {
                        self.say(format!("mesh reloaded: {} triangles", mesh.triangle_count()));
                        self.mesh = *mesh;
                    }
                    Err(e) => self.say(format!("{e}; keeping the previous mesh")),
                },
                Reload::Texture { slot, data } => match self.renderer.set_texture(slot, &data) {
                    Ok(()) => self.say(format!("tex{slot} reloaded: {}x{}", data.width, data.height)),
                    Err(e) => self.say(format!("{e}; keeping the previous tex{slot}")),
                },
                Reload::InputFailed { message } => self.say(message),
            }
        }
    }

    fn frame_inputs(&mut self, w: u32, h: u32) -> Frame {
        let now = Instant::now();
        let dt = now.duration_since(self.last_frame).as_secs_f32();
        self.last_frame = now;
        self.frame_ms = if self.frame_ms == 0.0 {
            dt * 1e3
        } else {
            self.frame_ms * 0.9 + dt * 1e3 * 0.1
        };
        if !self.controls.paused {
            self.time += dt;
        }
        let mut lighting = self.controls.lighting.clone();
        for l in &mut lighting.lights {
            for c in &mut l.intensity[..3] {
                *c *= self.controls.light_strength;
            }
        }
        let secs = SystemTime::now()
            .duration_since(SystemTime::UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0);
        let _ = (w, h);
        Frame {
            camera: self.orbit.camera(),
            lighting,
            time: self.time,
            delta: if self.controls.paused { 0.0 } else { dt },
            frame: self.frame as u32,
            mouse: self.mouse.uniform(),
            date: civil_date(secs),
            filter: self.controls.filter,
        }
    }

    fn ui(&mut self, ctx: &egui::Context) {
        if let Some((_, at)) = &self.message {
            if at.elapsed() > Duration::from_secs(6) {
                self.message = None;
            }
        }
        if !self.errors.is_empty() {
            // kept to the lower part of the window, so that the last good picture shows
            let screen = ctx.content_rect();
            egui::Window::new("shader error")
                .anchor(egui::Align2::LEFT_BOTTOM, [8.0, -8.0])
                .max_width(screen.width() - 16.0)
                .max_height(screen.height() * 0.35)
                .resizable(false)
                .show(ctx, |ui| {
                    ui.label(egui::RichText::new("the last good shader keeps running").italics());
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        for d in &self.errors {
                            let head = format!("{}: {}", d.location(), d.message);
                            ui.label(
                                egui::RichText::new(head)
                                    .strong()
                                    .color(egui::Color32::from_rgb(255, 120, 100)),
                            );
                            ui.label(egui::RichText::new(d.render()).monospace().small());
                        }
                    });
                });
        }
        if !self.controls.overlay {
            return;
        }
        let c = &mut self.controls;
        egui::Window::new("rastertoy").default_pos([8.0, 8.0]).show(ctx, |ui| {
            ui.label(format!(
                "{:.1} ms  ({:.0} FPS)",
                self.frame_ms,
                1000.0 / self.frame_ms.max(1e-3)
            ));
            ui.label(format!("{}", self.gpu.info.name));
            ui.label(format!(
                "{:?}, {}",
                self.gpu.info.backend,
                if self.renderer.atomics64() {
                    "64-bit atomics"
                } else {
                    "32-bit atomics (depth pass + id pass)"
                }
            ));
            ui.label(format!("{} triangles", self.mesh.triangle_count()));
            if let Some((m, _)) = &self.message {
                ui.label(egui::RichText::new(m).color(egui::Color32::YELLOW));
            }
            ui.separator();
            egui::ComboBox::from_label("view")
                .selected_text(c.view.name())
                .show_ui(ui, |ui| {
                    for v in View::ALL {
                        ui.selectable_value(&mut c.view, v, v.name());
                    }
                });
            ui.add_enabled_ui(self.gpu.has_hardware_path, |ui| {
                egui::ComboBox::from_label("rasterizer")
                    .selected_text(format!("{:?}", c.raster))
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut c.raster, crate::raster::Raster::Compute, "Compute (rastertoy)");
                        ui.selectable_value(
                            &mut c.raster,
                            crate::raster::Raster::Hardware,
                            "Hardware (the GPU's own)",
                        );
                    });
            });
            egui::ComboBox::from_label("visibility")
                .selected_text(format!("{:?}", c.visibility))
                .show_ui(ui, |ui| {
                    for v in [crate::raster::Visibility::ZBuffer, crate::raster::Visibility::Painter] {
                        ui.selectable_value(&mut c.visibility, v, format!("{v:?}"));
                    }
                });
            ui.checkbox(&mut c.side_by_side, "painter | z-buffer side by side");
            ui.add(egui::Slider::new(&mut c.depth_bits, 0..=24).text("depth bits (0 = f32)"));
            egui::ComboBox::from_label("cull")
                .selected_text(format!("{:?}", c.cull))
                .show_ui(ui, |ui| {
                    for v in [Cull::None, Cull::Back, Cull::Front] {
                        ui.selectable_value(&mut c.cull, v, format!("{v:?}"));
                    }
                });
            egui::ComboBox::from_label("texture filter")
                .selected_text(format!("{:?}", c.filter))
                .show_ui(ui, |ui| {
                    for v in [Filter::Nearest, Filter::Bilinear, Filter::Bicubic, Filter::Trilinear] {
                        ui.selectable_value(&mut c.filter, v, format!("{v:?}"));
                    }
                });
            ui.horizontal(|ui| {
                if ui.button("reset camera (R)").clicked() {
                    c.reset_camera = true;
                }
                if ui.button("screenshot (S)").clicked() {
                    c.screenshot = true;
                }
                ui.checkbox(&mut c.paused, "pause (space)");
            });
            if !self.module.params.params.is_empty() {
                ui.separator();
                ui.label("parameters");
                for (p, v) in self.module.params.params.iter().zip(c.params.iter_mut()) {
                    let (lo, hi) = p.range.unwrap_or((0.0, (p.default[0].abs() * 4.0).max(1.0)));
                    for (k, slot) in v.iter_mut().enumerate().take(p.ty.components()) {
                        let label = if p.ty.components() == 1 {
                            p.name.clone()
                        } else {
                            format!("{}.{}", p.name, ["x", "y", "z", "w"][k])
                        };
                        let integer = matches!(p.ty, shader::params::ParamType::I32 | shader::params::ParamType::U32);
                        ui.add(
                            egui::Slider::new(slot, lo..=hi)
                                .text(label)
                                .step_by(if integer { 1.0 } else { 0.0 }),
                        );
                    }
                }
            }
            ui.separator();
            ui.collapsing("light and material", |ui| {
                ui.add(egui::Slider::new(&mut c.light_strength, 0.0..=4.0).text("light strength I"));
                let m = &mut c.lighting.material;
                ui.add(egui::Slider::new(&mut m.ka[0], 0.0..=1.0).text("ka"));
                m.ka[1] = m.ka[0];
                m.ka[2] = m.ka[0];
                ui.horizontal(|ui| {
                    ui.label("kd");
                    let mut rgb = [m.kd[0], m.kd[1], m.kd[2]];
                    ui.color_edit_button_rgb(&mut rgb);
                    m.kd[..3].copy_from_slice(&rgb);
                });
                ui.add(egui::Slider::new(&mut m.ks[0], 0.0..=1.0).text("ks"));
                m.ks[1] = m.ks[0];
                m.ks[2] = m.ks[0];
                ui.add(
                    egui::Slider::new(&mut m.shininess, 1.0..=1000.0)
                        .logarithmic(true)
                        .text("shininess p"),
                );
                let a = &mut c.lighting.ambient;
                ui.add(egui::Slider::new(&mut a.x, 0.0..=2.0).text("ambient Ia"));
                a.y = a.x;
                a.z = a.x;
            });
            ui.separator();
            ui.label(
                egui::RichText::new(
                    "drag: orbit · right/middle drag: pan · wheel: zoom · R: reset\n\
                 space: pause · ←/→: step · S/F12: screenshot · Ctrl+click: inspect · F1/Tab: overlay",
                )
                .small(),
            );
        });
        let mut close = false;
        if let Some(info) = &self.inspector {
            egui::Window::new("pixel inspector")
                .anchor(egui::Align2::RIGHT_TOP, [-8.0, 8.0])
                .show(ctx, |ui| {
                    ui.label(egui::RichText::new(inspector_text(info)).monospace());
                    close = ui.button("close").clicked();
                });
        }
        if close {
            self.inspector = None;
        }
    }

    fn redraw(&mut self) {
        self.apply_reloads();
        let Some(s) = &self.surface else { return };
        let size = s.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return; // minimised
        }
        let (w, h) = (
            size.width.min(crate::raster::MAX_SIZE),
            size.height.min(crate::raster::MAX_SIZE),
        );
        let hardware = self.controls.raster == crate::raster::Raster::Hardware && self.ensure_hardware();
        let split = self.controls.side_by_side && w >= 2 && !hardware;
        let pane = if split { w / 2 } else { w };
        if let Err(e) = self.renderer.resize(pane, h) {
            self.fatal = Some(e.to_string());
            return;
        }
        if self.controls.reset_camera {
            self.orbit = self.home;
            self.controls.reset_camera = false;
        }
        let param_bytes = self.module.params.bytes(&self.controls.params);
        if let Err(e) = self.renderer.set_param_bytes(&param_bytes) {
            log::error!("{e}");
        }
        let frame = self.frame_inputs(w, h);
        let opts = if hardware {
            // the GPU's rasterizer has only the z-buffer at full precision, and no overdraw count
            DrawOptions {
                cull: self.controls.cull,
                view: if self.controls.view == View::Overdraw {
                    View::Shaded
                } else {
                    self.controls.view
                },
                raster: crate::raster::Raster::Hardware,
                ..Default::default()
            }
        } else {
            DrawOptions {
                cull: self.controls.cull,
                view: self.controls.view,
                visibility: self.controls.visibility,
                depth_bits: self.controls.depth_bits,
                ..Default::default()
            }
        };
        if split {
            if let Err(e) = self.render_side_by_side(&frame, &opts, (w, h), pane) {
                self.say(format!("render failed: {e}"));
                return;
            }
        } else if let Err(e) = self.renderer.render(&frame, &opts) {
            self.say(format!("render failed: {e}"));
            return;
        }
        self.mouse.clicked_this_frame = false;
        for e in self.gpu.take_uncaptured() {
            self.say(format!("GPU error: {e}"));
        }
        // egui
        let Some(s) = self.surface.as_mut() else { return };
        let raw = s.egui_state.take_egui_input(&s.window);
        let egui_ctx = self.egui.clone();
        let output = egui_ctx.run_pass(raw, |ctx| self.ui(ctx));
        let Some(s) = self.surface.as_mut() else { return };
        s.egui_state.handle_platform_output(&s.window, output.platform_output);
        let jobs = egui_ctx.tessellate(output.shapes, output.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [w, h],
            pixels_per_point: output.pixels_per_point,
        };
        let texture = match s.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                s.surface.configure(&self.gpu.device, &s.config);
                return;
            }
            _ => return,
        };
        let device = &self.gpu.device;
        let queue = &self.gpu.queue;
        for (id, deltas) in &output.textures_delta.set {
            for delta in deltas {
                s.egui_renderer.update_texture(device, queue, *id, delta);
            }
        }
        let source = if split {
            s.composite.as_ref()
        } else {
            self.renderer.output()
        };
        let Some(source) = source else { return };
        let view = source.create_view(&Default::default());
        let present_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("present.frame"),
            layout: &s.present_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&view),
            }],
        });
        let target = texture.texture.create_view(&Default::default());
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("present") });
        let extra = s.egui_renderer.update_buffers(device, queue, &mut enc, &jobs, &screen);
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("present"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target,
                    resolve_target: None,
                    depth_slice: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
            pass.set_pipeline(&s.present);
            pass.set_bind_group(0, &present_group, &[]);
            pass.draw(0..3, 0..1);
            let mut pass = pass.forget_lifetime();
            s.egui_renderer.render(&mut pass, &jobs, &screen);
        }
        queue.submit(extra.into_iter().chain([enc.finish()]));
        s.window.pre_present_notify();
        queue.present(texture);
        for id in &output.textures_delta.free {
            s.egui_renderer.free_texture(id);
        }
        self.presented += 1;
        self.frame += 1;
        if let Some((written, seen)) = self.latency.take() {
            let from_write = written.and_then(|t| SystemTime::now().duration_since(t).ok());
            log::debug!(
                "shader reload presented: {:.1} ms after the file write, {:.1} ms after the file event",
                from_write.map_or(f64::NAN, |d| d.as_secs_f64() * 1e3),
                seen.elapsed().as_secs_f64() * 1e3
            );
        }
        let exit_now = self.opts.exit_after.is_some_and(|n| self.presented >= n);
        if self.controls.screenshot || (exit_now && self.opts.screenshot.is_some()) {
            self.controls.screenshot = false;
            self.screenshot();
        }
        if exit_now {
            self.exit = true;
        }
    }

    fn screenshot(&mut self) {
        let path = self.opts.screenshot.clone().unwrap_or_else(|| {
            let secs = SystemTime::now()
                .duration_since(SystemTime::UNIX_EPOCH)
                .map(|d| d.as_secs())
                .unwrap_or(0);
            PathBuf::from(format!("rastertoy-{secs}.png"))
        });
        let composite = self
            .surface
            .as_ref()
            .and_then(|s| s.composite.as_ref())
            .filter(|_| self.controls.side_by_side);
        let image = match composite {
            Some(t) => self.gpu.read_texture_rgba8(t),
            None => self.renderer.read_rgba(),
        };
        match image {
            Ok(img) => match img.save(&path) {
                Ok(()) => self.say(format!("screenshot: {}", path.display())),
                Err(e) => self.say(format!("cannot write {}: {e}", path.display())),
            },
            Err(e) => self.say(format!("screenshot failed: {e}")),
        }
    }

    /// Builds the hardware path's pipelines for the shader in use, once per shader (on the
    /// first frame that needs them). False where the hardware path cannot run.
    fn ensure_hardware(&mut self) -> bool {
        if self.hardware_ready {
            return true;
        }
        if !self.gpu.has_hardware_path {
            return false;
        }
        let root = self.module.composition.root_user_file().to_string();
        let Some(file) = self.module.composition.files.iter().find(|f| f.name == root) else {
            return false;
        };
        let user = UserShader {
            name: file.name.clone(),
            text: file.text.clone(),
        };
        let caps = shader::compose::capabilities(self.gpu.device.features());
        let built = shader::compose::compose_for(&user, caps, shader::compose::Stages::Hardware)
            .map_err(|d| shader::diagnostics::render_all(&d))
            .and_then(|m| self.renderer.set_hardware_shader(&m).map_err(|e| e.to_string()));
        match built {
            Ok(()) => self.hardware_ready = true,
            Err(e) => {
                self.say(format!("the hardware path is unavailable for this shader: {e}"));
                self.controls.raster = crate::raster::Raster::Compute;
            }
        }
        self.hardware_ready
    }

    /// Painter's algorithm into the left half, the z-buffer into the right.
    fn render_side_by_side(
        &mut self,
        frame: &Frame,
        opts: &DrawOptions,
        size: (u32, u32),
        pane: u32,
    ) -> anyhow::Result<()> {
        let device = &self.gpu.device;
        let Some(s) = self.surface.as_mut() else { return Ok(()) };
        if s.composite.as_ref().is_none_or(|t| (t.width(), t.height()) != size) {
            s.composite = Some(device.create_texture(&wgpu::TextureDescriptor {
                label: Some("present.side_by_side"),
                size: wgpu::Extent3d {
                    width: size.0,
                    height: size.1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::COPY_DST
                    | wgpu::TextureUsages::COPY_SRC
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            }));
        }
        let Some(composite) = s.composite.clone() else {
            return Ok(());
        };
        for (k, visibility) in [crate::raster::Visibility::Painter, crate::raster::Visibility::ZBuffer]
            .into_iter()
            .enumerate()
        {
            self.renderer.render(frame, &DrawOptions { visibility, ..*opts })?;
            let out = self.renderer.output().ok_or_else(|| anyhow::anyhow!("no output"))?;
            let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("side_by_side"),
            });
            enc.copy_texture_to_texture(
                out.as_image_copy(),
                wgpu::TexelCopyTextureInfo {
                    texture: &composite,
                    mip_level: 0,
                    origin: wgpu::Origin3d {
                        x: k as u32 * pane,
                        y: 0,
                        z: 0,
                    },
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::Extent3d {
                    width: pane,
                    height: size.1,
                    depth_or_array_layers: 1,
                },
            );
            self.gpu.queue.submit([enc.finish()]);
        }
        Ok(())
    }

    fn inspect(&mut self, cursor: Vec2) {
        let (mut x, y) = (cursor.x.max(0.0) as u32, cursor.y.max(0.0) as u32);
        if self.controls.side_by_side {
            // the renderer holds the z-buffer half (drawn last)
            let pane = self.surface.as_ref().map_or(1, |s| (s.config.width / 2).max(1));
            if x < pane {
                self.say("the inspector reads the z-buffer half (right)");
                return;
            }
            x -= pane;
        }
        match self.renderer.inspect(x, y) {
            Ok(info) => {
                eprintln!("{}", inspector_text(&info));
                self.inspector = Some(info);
            }
            Err(e) => self.say(format!("inspector: {e}")),
        }
    }
}

/// egui with fonts: the registry's epaint lacks its bundled-font crate at 0.38, so the
/// same fonts come from the 0.37 crate.
fn overlay_context() -> egui::Context {
    let ctx = egui::Context::default();
    let mut fonts = egui::FontDefinitions::empty();
    for (name, data) in [
        ("ubuntu", epaint_default_fonts::UBUNTU_LIGHT),
        ("hack", epaint_default_fonts::HACK_REGULAR),
    ] {
        fonts
            .font_data
            .insert(name.into(), Arc::new(egui::FontData::from_static(data)));
    }
    fonts
        .families
        .insert(egui::FontFamily::Proportional, vec!["ubuntu".into(), "hack".into()]);
    fonts
        .families
        .insert(egui::FontFamily::Monospace, vec!["hack".into(), "ubuntu".into()]);
    ctx.set_fonts(fonts);
    ctx
}

/// The inspector panel's text.
pub fn inspector_text(info: &PixelInfo) -> String {
    let mut s = format!(
        "pixel ({}, {})\nfragment() returned rgba {:?}\n",
        info.x, info.y, info.output
    );
    match &info.triangle {
        None => s.push_str("no triangle (background)"),
        Some(t) => {
            s.push_str(&format!(
                "triangle {}  vertices {} {} {}\n\
                 barycentric  (perspective) {:.4} {:.4} {:.4}\n\
                 barycentric  (screen)      {:.4} {:.4} {:.4}\n\
                 depth  NDC {:.6}   linear {:.4}\n\
                 normal {:.3} {:.3} {:.3}\n\
                 uv     {:.4} {:.4}\n\
                 colour {:.3} {:.3} {:.3} {:.3}",
                t.id,
                t.vertices[0],
                t.vertices[1],
                t.vertices[2],
                t.barycentric.x,
                t.barycentric.y,
                t.barycentric.z,
                t.barycentric_screen.x,
                t.barycentric_screen.y,
                t.barycentric_screen.z,
                t.depth,
                t.linear_depth,
                t.normal.x,
                t.normal.y,
                t.normal.z,
                t.uv.x,
                t.uv.y,
                t.color.x,
                t.color.y,
                t.color.z,
                t.color.w
            ));
        }
    }
    s
}

/// Year, month, day and seconds since midnight (UTC) of a Unix time.
fn civil_date(secs: u64) -> Vec4 {
    let days = (secs / 86400) as i64;
    let rem = (secs % 86400) as f32;
    // Howard Hinnant's days-to-civil
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    Vec4::new(y as f32, m as f32, d as f32, rem)
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.surface.is_some() {
            return;
        }
        match self.open_window(event_loop) {
            Ok(s) => self.surface = Some(s),
            Err(e) => {
                self.fatal = Some(format!("cannot open the window: {e}"));
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(s) = self.surface.as_mut() else { return };
        let egui_wants = s.egui_state.on_window_event(&s.window, &event).consumed;
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if size.width > 0 && size.height > 0 {
                    s.config.width = size.width;
                    s.config.height = size.height;
                    s.surface.configure(&self.gpu.device, &s.config);
                }
            }
            WindowEvent::RedrawRequested => {
                self.redraw();
                if self.exit || self.fatal.is_some() {
                    event_loop.exit();
                }
            }
            WindowEvent::ModifiersChanged(m) => self.ctrl = m.state().control_key(),
            WindowEvent::KeyboardInput { event, .. } if !egui_wants && event.state == ElementState::Pressed => {
                match event.logical_key.as_ref() {
                    Key::Named(NamedKey::F1) | Key::Named(NamedKey::Tab) => {
                        self.controls.overlay = !self.controls.overlay
                    }
                    Key::Named(NamedKey::Space) => self.controls.paused = !self.controls.paused,
                    Key::Named(NamedKey::ArrowRight) if self.controls.paused => self.time += 1.0 / 60.0,
                    Key::Named(NamedKey::ArrowLeft) if self.controls.paused => self.time -= 1.0 / 60.0,
                    Key::Named(NamedKey::F12) => self.controls.screenshot = true,
                    Key::Named(NamedKey::Escape) => event_loop.exit(),
                    Key::Character(c) if c.eq_ignore_ascii_case("s") => self.controls.screenshot = true,
                    Key::Character(c) if c.eq_ignore_ascii_case("r") => self.controls.reset_camera = true,
                    _ => {}
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                let p = Vec2::new(position.x as f32, position.y as f32);
                if let (Some(last), Some(button)) = (self.last_cursor, self.dragging) {
                    let d = p - last;
                    let h = s.config.height as f32;
                    match button {
                        MouseButton::Left if !self.ctrl => self.orbit.rotate(d, h),
                        MouseButton::Right | MouseButton::Middle => self.orbit.pan(d, h),
                        _ => {}
                    }
                }
                self.last_cursor = Some(p);
                self.mouse.pos = p;
                if self.mouse.down {
                    self.mouse.held_pos = p;
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let pressed = state == ElementState::Pressed;
                if pressed && egui_wants {
                    return;
                }
                if pressed && button == MouseButton::Left && self.ctrl {
                    if let Some(p) = self.last_cursor {
                        self.inspect(p);
                    }
                    return;
                }
                self.dragging = if pressed { Some(button) } else { None };
                if button == MouseButton::Left {
                    self.mouse.down = pressed;
                    if pressed {
                        self.mouse.ever = true;
                        self.mouse.click = self.mouse.pos;
                        self.mouse.held_pos = self.mouse.pos;
                        self.mouse.clicked_this_frame = true;
                    }
                }
            }
            WindowEvent::MouseWheel { delta, .. } if !egui_wants => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.orbit.zoom(steps);
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(s) = &self.surface {
            s.window.request_redraw();
        }
    }
}

impl App {
    fn open_window(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<Surface> {
        let title = match &self.opts.shader {
            Some(p) => format!("rastertoy — {}", p.display()),
            None => "rastertoy — playground/default.wgsl (embedded)".to_string(),
        };
        let attrs = Window::default_attributes()
            .with_title(title)
            .with_inner_size(winit::dpi::PhysicalSize::new(self.opts.size.0, self.opts.size.1));
        let window = Arc::new(event_loop.create_window(attrs)?);
        let surface = self.gpu.instance.create_surface(window.clone())?;
        let caps = surface.get_capabilities(&self.gpu.adapter);
        // A non-sRGB format, so that the window shows the bytes fragment() wrote.
        let format = [wgpu::TextureFormat::Bgra8Unorm, wgpu::TextureFormat::Rgba8Unorm]
            .into_iter()
            .find(|f| caps.formats.contains(f))
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| anyhow::anyhow!("the surface supports no format"))?;
        if format.is_srgb() {
            log::warn!("only sRGB surface formats: the window will look brighter than the PNG");
        }
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&self.gpu.device, &config);
        let device = &self.gpu.device;
        let (present, present_layout) = self.gpu.scoped("building the present pipeline", || {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("present"),
                source: wgpu::ShaderSource::Wgsl(include_str!("present.wgsl").into()),
            });
            let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("present.bindings"),
                entries: &[wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                }],
            });
            let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("present.layout"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("present"),
                layout: Some(&pl),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                primitive: Default::default(),
                depth_stencil: None,
                multisample: Default::default(),
                multiview_mask: None,
                cache: None,
            });
            (pipeline, layout)
        })?;
        let egui_state = egui_winit::State::new(
            self.egui.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(device.limits().max_texture_dimension_2d as usize),
        );
        let egui_renderer = egui_wgpu::Renderer::new(device, format, egui_wgpu::RendererOptions::default());
        Ok(Surface {
            window,
            surface,
            config,
            egui_state,
            egui_renderer,
            present,
            present_layout,
            composite: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_dates() {
        assert_eq!(civil_date(0), Vec4::new(1970.0, 1.0, 1.0, 0.0));
        // 2026-12-13 12:00:00 UTC
        assert_eq!(civil_date(1_797_163_200), Vec4::new(2026.0, 12.0, 13.0, 43200.0));
    }

    #[test]
    fn mouse_follows_shadertoy() {
        let mut m = MouseState::default();
        assert_eq!(m.uniform(), Vec4::ZERO);
        m.pos = Vec2::new(10.0, 20.0);
        m.ever = true;
        m.down = true;
        m.click = m.pos;
        m.held_pos = m.pos;
        m.clicked_this_frame = true;
        assert_eq!(m.uniform(), Vec4::new(10.0, 20.0, 10.0, 20.0));
        m.clicked_this_frame = false;
        m.held_pos = Vec2::new(15.0, 25.0);
        assert_eq!(m.uniform(), Vec4::new(15.0, 25.0, 10.0, -20.0));
        m.down = false;
        assert_eq!(m.uniform(), Vec4::new(15.0, 25.0, -10.0, -20.0));
    }
}
