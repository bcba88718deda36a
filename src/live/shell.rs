//! The window: winit events become the playground's [`Action`]s, and each frame the
//! playground's output is copied texel for texel to the surface, with the egui overlay
//! on top. Everything else lives in the window-free [`Playground`].
//!
//! Two devices: the playground renders on its own, and the window presents on
//! another. A frame is read back without waiting (see frames.rs) and uploaded to the
//! presenting device, so that a fragment() that takes seconds a frame, or a driver that
//! compiles for minutes, never holds the event loop: keys, the overlay and new saves
//! are handled whatever the rendering device is doing.
//!
//! Over 600 lines, and whole: one winit `ApplicationHandler` and the surface it
//! presents to; the logic is in the playground, the keys' codes in shell/keys.rs.

mod keys;
mod upload;
use upload::upload;

use super::frames::Shown;
use super::overlay;
use super::playground::{Action, Playground, RunOptions};
use crate::raster::bindings;
use crate::Gpu;
use glam::Vec2;
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey, PhysicalKey};
use winit::window::{Window, WindowId};

/// Why the window could not run.
#[derive(Debug, thiserror::Error)]
pub enum WindowError {
    #[error(
        "no display reachable: {}\n\
         The playground needs a window (X11 or Wayland: is DISPLAY or WAYLAND_DISPLAY set?).\n\
         Without one, `rastertoy render` writes the same picture to a PNG.",
        without_source_location(&.0.to_string())
    )]
    NoDisplay(winit::error::EventLoopError),
    #[error(transparent)]
    Gpu(#[from] crate::GpuError),
    #[error(transparent)]
    Session(#[from] crate::SessionError),
    #[error("the window: {0}")]
    Window(String),
}

struct Surface {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    present: wgpu::RenderPipeline,
    present_layout: wgpu::BindGroupLayout,
}

struct App {
    /// None only while a lost device is replaced
    playground: Option<Playground>,
    /// the presenting device (the surface's)
    gpu: Arc<Gpu>,
    egui: egui::Context,
    surface: Option<Surface>,
    /// the last frame, on the presenting device
    frame: Option<wgpu::Texture>,
    dragging: Option<MouseButton>,
    last_cursor: Option<Vec2>,
    ctrl: bool,
    shift: bool,
    last_present: Instant,
    /// an input event since the last present (the overlay may have changed)
    input: bool,
    /// when egui asked to be drawn again (an animation of the overlay)
    egui_repaint: Option<Instant>,
    /// when a new picture is presented again: some drivers (lavapipe's X11 swapchain)
    /// show a present only once the next one comes, and a still window has no next
    again: Option<Instant>,
    presented: u64,
    exit: bool,
    fatal: Option<String>,
}

/// How often the window polls the rendering device while a frame is in flight.
const POLL: Duration = Duration::from_millis(4);
/// How often a still window wakes (to see whether a signal asked it to stop).
const STILL_WAKE: Duration = Duration::from_millis(200);
/// The overlay is redrawn at least this often (a build's seconds, a frame's progress),
/// and a window of more than 4 million pixels four times less often (each redraw is a
/// whole-window present, which a CPU driver pays for).
const OVERLAY: Duration = Duration::from_millis(250);

/// Opens the window and runs until it is closed.
pub fn run(mut opts: RunOptions) -> Result<(), WindowError> {
    let event_loop = EventLoop::new().map_err(WindowError::NoDisplay)?;
    // a still window sleeps until an event: the reload worker's are one
    let proxy = event_loop.create_proxy();
    opts.waker = Some(super::watch::Waker(Arc::new(move || {
        let _ = proxy.send_event(());
    })));
    let display = event_loop.owned_display_handle();
    let gpu = Arc::new(Gpu::for_display(Some(move || {
        Some(Box::new(display.clone()) as Box<dyn wgpu::wgt::WgpuHasDisplayHandle>)
    }))?);
    // the rendering device, apart from the presenting one (the same one if a second
    // cannot be had)
    let render_gpu = match Gpu::new() {
        Ok(g) => Arc::new(g),
        Err(e) => {
            log::warn!("no second device ({e}): rendering on the window's device");
            gpu.clone()
        }
    };
    let playground = Playground::new(render_gpu, opts)?;
    let mut app = App {
        playground: Some(playground),
        gpu,
        egui: overlay::context(),
        surface: None,
        frame: None,
        dragging: None,
        last_cursor: None,
        ctrl: false,
        shift: false,
        last_present: Instant::now(),
        input: true,
        egui_repaint: None,
        again: None,
        presented: 0,
        exit: false,
        fatal: None,
    };
    event_loop.set_control_flow(ControlFlow::WaitUntil(Instant::now() + POLL));
    let result = event_loop.run_app(&mut app);
    // --screenshot without --exit-after: the last frame, when the window closes
    if let Some(p) = app.playground.as_mut() {
        if let (None, Some(path)) = (p.opts.exit_after, p.opts.screenshot.clone()) {
            if p.last_image.is_some() {
                p.screenshot(Some(&path));
            } else {
                // reading the frame back now would wait on the rendering device
                eprintln!(
                    "no frame was complete when the window closed: {} not written",
                    path.display()
                );
            }
        }
    }
    // Tear down in order: the surface before its window, then the presenting device's
    // objects, before the display goes. The presenting device only ever presents, so
    // waiting for it is quick.
    let _ = app.gpu.wait();
    app.frame = None;
    if let Some(s) = app.surface.take() {
        let Surface {
            window,
            surface,
            egui_renderer,
            ..
        } = s;
        drop(surface);
        drop(egui_renderer);
        drop(window);
    }
    let fatal = app.fatal.take();
    // The rendering device may be busy for minutes (a dispatch, or a compile in a
    // warm-up thread): leave without waiting for it, as a closed window should.
    if app.playground.as_ref().is_some_and(|p| !p.is_quiet()) {
        // at once, without the GPU driver's teardown (which waits for work in flight, and
        // whose exit handlers must not run while a compile does)
        crate::process::exit_now(if fatal.is_some() || result.is_err() { 1 } else { 0 });
    }
    drop(app);
    result.map_err(|e| WindowError::Window(e.to_string()))?;
    match fatal {
        Some(e) => Err(WindowError::Window(e)),
        None => Ok(()),
    }
}

impl App {
    /// When the event loop next runs without an event: soon while a frame is in flight or
    /// due, at the overlay's pace while its figures move, and only every STILL_WAKE to
    /// look for a signal when the picture and the overlay are still (an input or a reload
    /// wakes it at once). A still window takes almost no CPU.
    fn next_wake(&self) -> ControlFlow {
        let now = Instant::now();
        let (Some(p), Some(s)) = (self.playground.as_ref(), self.surface.as_ref()) else {
            return ControlFlow::WaitUntil(now + POLL);
        };
        let size = s.window.inner_size();
        let minimised = size.width == 0 || size.height == 0;
        if !minimised && !p.is_still((size.width, size.height)) || self.input {
            return ControlFlow::WaitUntil(now + POLL);
        }
        let mut next: Option<Instant> = match (self.egui_repaint, self.again) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        if p.overlay_moves() {
            let at = self.last_present + OVERLAY;
            next = Some(next.map_or(at, |n| n.min(at)));
        }
        // a still window wakes this often all the same, to see a stop asked for by a
        // signal (a handler can do no more than set a flag)
        let at = next.map_or(now + STILL_WAKE, |t| t.min(now + STILL_WAKE));
        ControlFlow::WaitUntil(at.max(now + POLL))
    }

    /// Moves the frame in flight on, without waiting; presents when there is something
    /// new to show.
    fn tick(&mut self) {
        self.recover_if_lost();
        let Some(s) = &self.surface else { return };
        let size = s.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return; // minimised
        }
        let Some(p) = self.playground.as_mut() else { return };
        let done = p.flight.done;
        let shown = p.tick((size.width, size.height));
        let complete = p.flight.done > done;
        for e in p.gpu().take_uncaptured() {
            p.say(format!("GPU error: {e}"));
        }
        let fresh = shown.is_some();
        match shown {
            Some(Shown::Progress(img)) => upload(&self.gpu, &mut self.frame, &img),
            Some(Shown::Frame) => {
                if let Some(img) = &p.last_image {
                    upload(&self.gpu, &mut self.frame, img);
                }
            }
            None => {}
        }
        let refresh = if size.width as u64 * size.height as u64 > 4 << 20 {
            OVERLAY * 4
        } else {
            OVERLAY
        };
        // the overlay's figures move (a build's seconds, a frame's progress, a message
        // that goes): redrawn every `refresh`; a still overlay only on an event
        let moving = p.overlay_moves() && self.last_present.elapsed() >= refresh;
        let egui = self.egui_repaint.is_some_and(|t| Instant::now() >= t);
        let again = self.again.is_some_and(|t| Instant::now() >= t);
        self.input |= p.take_news(); // a reload's error or a message, in a still window too
                                     // a present is made once more, unless it is that once more
        let repeat = again && !(fresh || self.input || moving || egui);
        if fresh || self.input || moving || egui || again {
            log::trace!("present (a new frame: {fresh})");
            if let Err(e) = self.present((size.width, size.height)) {
                self.fatal = Some(e);
                return;
            }
            self.input = false;
            self.last_present = Instant::now();
            self.again = (!repeat).then(|| self.last_present + Duration::from_millis(50));
        }
        if !fresh {
            return;
        }
        let Some(p) = self.playground.as_mut() else { return };
        if complete {
            // a whole frame, not a chunk of one
            self.presented += 1;
            // a still picture draws no more frames: the last one is the one to keep
            let still = p.is_still((size.width, size.height)) && p.is_quiet();
            let exit_now = p.opts.exit_after.is_some_and(|n| self.presented >= n || still);
            if exit_now {
                if let Some(path) = p.opts.screenshot.clone() {
                    p.screenshot(Some(&path));
                }
                self.exit = true;
            }
        }
    }

    /// A lost rendering device (a GPU reset): a new one, with the shader in use.
    fn recover_if_lost(&mut self) {
        if !self.playground.as_ref().is_some_and(Playground::is_lost) {
            return;
        }
        let Some(p) = self.playground.take() else { return };
        match p.recover() {
            Ok(p) => self.playground = Some(p),
            Err(e) => self.fatal = Some(format!("the GPU device was lost, and a new one failed: {e}")),
        }
    }

    /// The playground's output and the overlay onto the surface.
    fn present(&mut self, (w, h): (u32, u32)) -> Result<(), String> {
        let Some(s) = self.surface.as_mut() else { return Ok(()) };
        let raw = s.egui_state.take_egui_input(&s.window);
        let egui_ctx = self.egui.clone();
        let Some(playground) = self.playground.as_mut() else {
            return Ok(());
        };
        let output = egui_ctx.run_pass(raw, |ctx| overlay::ui(ctx, playground));
        s.egui_state.handle_platform_output(&s.window, output.platform_output);
        // an overlay animation (a section opening) asks to be drawn again soon
        self.egui_repaint = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .map(|v| v.repaint_delay)
            .filter(|d| *d < Duration::from_secs(1))
            .map(|d| Instant::now() + d);
        let jobs = egui_ctx.tessellate(output.shapes, output.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [w, h],
            pixels_per_point: output.pixels_per_point,
        };
        let texture = match s.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                s.surface.configure(&self.gpu.device, &s.config);
                return Ok(());
            }
            _ => return Ok(()),
        };
        let (device, queue) = (&self.gpu.device, &self.gpu.queue);
        for (id, deltas) in &output.textures_delta.set {
            for delta in deltas {
                s.egui_renderer.update_texture(device, queue, *id, delta);
            }
        }
        let Some(source) = &self.frame else {
            return Ok(());
        };
        let view = source.create_view(&Default::default());
        let group = bindings::PRESENT
            .bind(
                device,
                &s.present_layout,
                &[("frame", wgpu::BindingResource::TextureView(&view))],
            )
            .map_err(|e| e.to_string())?;
        let target = texture.texture.create_view(&Default::default());
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("present") });
        let extra = s.egui_renderer.update_buffers(device, queue, &mut enc, &jobs, &screen);
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("present"),
                color_attachments: &[crate::raster::black_attachment(&target)],
                ..Default::default()
            });
            pass.set_pipeline(&s.present);
            pass.set_bind_group(0, &group, &[]);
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
        Ok(())
    }

    /// The documented keys.
    fn key(&mut self, key: &Key, event_loop: &ActiveEventLoop) {
        // for measuring input latency against the time a key was sent
        let unix = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        log::debug!("key {key:?} handled at {unix:.4} (unix seconds)");
        let Some(action) = key_action(key, self.ctrl) else {
            if *key == Key::Named(NamedKey::Escape) {
                event_loop.exit();
            }
            return;
        };
        if let Some(p) = self.playground.as_mut() {
            p.handle(action);
        }
    }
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
        // any event may change what is shown (an expose asks for the picture again)
        self.input = true;
        log::trace!("window event: {event:?}");
        let Some(s) = self.surface.as_mut() else { return };
        // The documented keys come before egui, which would take Tab for widget focus
        // and Space for the focused widget; only a text field being typed in keeps them.
        if let WindowEvent::KeyboardInput {
            event: k, is_synthetic, ..
        } = &event
        {
            // every key reaches the shader's keyboard (key_down, …), unless a text field
            // is being typed in; the documented ones also do what they do
            if let (PhysicalKey::Code(code), false) = (k.physical_key, typing(&self.egui)) {
                if let (Some(js), Some(p)) = (keys::js_key_code(code), self.playground.as_mut()) {
                    p.handle(Action::Key(js, k.state == ElementState::Pressed));
                }
            }
            let ours = key_action(&k.logical_key, self.ctrl).is_some() || k.logical_key == Key::Named(NamedKey::Escape);
            if ours && !typing(&self.egui) {
                // a synthetic press is a key held down as the window gains the focus (winit
                // on X11): it was pressed for another window, and does nothing here
                if k.state == ElementState::Pressed && !is_synthetic {
                    let key = k.logical_key.clone();
                    self.key(&key, event_loop);
                }
                return;
            }
        }
        let egui_wants = s.egui_state.on_window_event(&s.window, &event).consumed;
        let height = s.config.height as f32;
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Focused(false) => {
                if let Some(p) = self.playground.as_mut() {
                    p.handle(Action::ReleaseKeys);
                }
            }
            WindowEvent::Resized(size) => {
                if size.width > 0 && size.height > 0 {
                    s.config.width = size.width;
                    s.config.height = size.height;
                    s.surface.configure(&self.gpu.device, &s.config);
                }
            }
            WindowEvent::RedrawRequested => {}
            WindowEvent::ModifiersChanged(m) => {
                self.ctrl = m.state().control_key();
                self.shift = m.state().shift_key();
            }
            WindowEvent::KeyboardInput {
                event,
                is_synthetic: false,
                ..
            } if !egui_wants && event.state == ElementState::Pressed => self.key(&event.logical_key, event_loop),
            WindowEvent::CursorMoved { position, .. } => {
                let Some(playground) = self.playground.as_mut() else {
                    return;
                };
                let p = Vec2::new(position.x as f32, position.y as f32);
                if let (Some(last), Some(button)) = (self.last_cursor, self.dragging) {
                    let d = p - last;
                    match button {
                        // Shift: the drag is the shader's mouse alone (painting in life.wgsl)
                        MouseButton::Left if !self.ctrl && !self.shift => playground.handle(Action::Orbit(d, height)),
                        MouseButton::Right | MouseButton::Middle => playground.handle(Action::Pan(d, height)),
                        _ => {}
                    }
                }
                self.last_cursor = Some(p);
                playground.handle(Action::Cursor(p));
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let Some(playground) = self.playground.as_mut() else {
                    return;
                };
                let pressed = state == ElementState::Pressed;
                if pressed && egui_wants {
                    return;
                }
                if pressed && button == MouseButton::Left && self.ctrl {
                    if let Some(p) = self.last_cursor {
                        playground.handle(Action::Inspect(p));
                    }
                    return;
                }
                self.dragging = if pressed { Some(button) } else { None };
                if button == MouseButton::Left {
                    playground.handle(Action::Button(pressed));
                }
            }
            WindowEvent::MouseWheel { delta, .. } if !egui_wants => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                if let Some(p) = self.playground.as_mut() {
                    p.handle(Action::Zoom(steps));
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if crate::process::stop_requested().is_some() {
            // Ctrl-C or SIGTERM: closed as by Esc (with --screenshot, the last frame kept)
            event_loop.exit();
            return;
        }
        self.tick();
        if self.exit || self.fatal.is_some() {
            event_loop.exit();
            return;
        }
        event_loop.set_control_flow(self.next_wake());
    }

    fn user_event(&mut self, _event_loop: &ActiveEventLoop, _event: ()) {
        // the reload worker has an event waiting: about_to_wait follows, and applies it
    }
}

impl App {
    fn open_window(&mut self, event_loop: &ActiveEventLoop) -> Result<Surface, String> {
        let spec = &self.playground.as_ref().ok_or("no playground")?.opts.spec;
        let title = match &spec.shader {
            Some(p) => format!("rastertoy — {}", p.display()),
            None => "rastertoy — playground/default.wgsl (embedded)".to_string(),
        };
        let attrs = Window::default_attributes()
            .with_title(title)
            .with_inner_size(winit::dpi::PhysicalSize::new(spec.size.0, spec.size.1));
        let window = Arc::new(event_loop.create_window(attrs).map_err(|e| e.to_string())?);
        let surface = self
            .gpu
            .instance
            .create_surface(window.clone())
            .map_err(|e| e.to_string())?;
        let caps = surface.get_capabilities(&self.gpu.adapter);
        // A non-sRGB format, so that the window shows the bytes fragment() wrote.
        let format = [wgpu::TextureFormat::Bgra8Unorm, wgpu::TextureFormat::Rgba8Unorm]
            .into_iter()
            .find(|f| caps.formats.contains(f))
            .or_else(|| caps.formats.first().copied())
            .ok_or("the surface supports no format")?;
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
        let (present, present_layout) = self
            .gpu
            .scoped("building the present pipeline", || {
                let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("present"),
                    source: wgpu::ShaderSource::Wgsl(include_str!("present.wgsl").into()),
                });
                let layout = bindings::PRESENT.layout(device);
                let pl = bindings::pipeline_layout(device, "present.layout", &[&layout]);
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
            })
            .map_err(|e| e.to_string())?;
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
        })
    }
}

/// What a documented key does (Esc, which closes the window, aside).
fn key_action(key: &Key, ctrl: bool) -> Option<Action> {
    Some(match key.as_ref() {
        // the inspector steps to the neighbouring pixel
        Key::Named(NamedKey::ArrowRight) if ctrl => Action::InspectStep(1, 0),
        Key::Named(NamedKey::ArrowLeft) if ctrl => Action::InspectStep(-1, 0),
        Key::Named(NamedKey::ArrowUp) if ctrl => Action::InspectStep(0, -1),
        Key::Named(NamedKey::ArrowDown) if ctrl => Action::InspectStep(0, 1),
        Key::Named(NamedKey::F1) | Key::Named(NamedKey::Tab) => Action::ToggleOverlay,
        Key::Named(NamedKey::Space) => Action::TogglePause,
        Key::Named(NamedKey::ArrowRight) => Action::Step(1.0 / 60.0),
        Key::Named(NamedKey::ArrowLeft) => Action::Step(-1.0 / 60.0),
        Key::Named(NamedKey::F12) => Action::Screenshot,
        Key::Character(c) if c.eq_ignore_ascii_case("s") => Action::Screenshot,
        Key::Character(c) if c.eq_ignore_ascii_case("r") => Action::Reset,
        _ => return None,
    })
}

/// Whether a text field (a slider's number being typed, say) has the keyboard focus.
fn typing(ctx: &egui::Context) -> bool {
    ctx.memory(|m| m.focused())
        .is_some_and(|id| egui::text_edit::TextEditState::load(ctx, id).is_some())
}

/// winit's "os error at /path/to/winit/src/…/mod.rs:765: the reason" without the build
/// path, which says nothing to a user.
fn without_source_location(message: &str) -> String {
    match message.split_once("os error at ") {
        Some((head, rest)) => {
            // the location ends at the first ": " after "file.rs:line"
            let reason = rest.split_once(": ").map_or(rest, |(_, r)| r);
            format!("{head}{reason}")
        }
        None => message.to_string(),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn winit_errors_lose_their_build_path() {
        let m = "os error at /root/.cargo/registry/src/x/winit-0.30.13/src/platform_impl/linux/mod.rs:765: \
                 neither WAYLAND_DISPLAY nor WAYLAND_SOCKET nor DISPLAY is set.";
        assert_eq!(
            super::without_source_location(m),
            "neither WAYLAND_DISPLAY nor WAYLAND_SOCKET nor DISPLAY is set."
        );
        assert_eq!(super::without_source_location("plain"), "plain");
    }
}
