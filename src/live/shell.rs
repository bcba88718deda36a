//! The window: winit events become the playground's [`Action`]s, and each frame the
//! playground's output is copied texel for texel to the surface, with the egui overlay
//! on top. Everything else lives in the window-free [`Playground`].

use super::overlay;
use super::playground::{Action, Playground, RunOptions};
use crate::raster::bindings;
use crate::Gpu;
use glam::Vec2;
use std::sync::Arc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

/// Why the window could not run.
#[derive(Debug, thiserror::Error)]
pub enum WindowError {
    #[error(
        "no display reachable ({0}).\n\
         The playground needs a window (X11 or Wayland: is DISPLAY or WAYLAND_DISPLAY set?).\n\
         Without one, `rastertoy render` writes the same picture to a PNG."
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
    playground: Playground,
    gpu: Arc<Gpu>,
    egui: egui::Context,
    surface: Option<Surface>,
    dragging: Option<MouseButton>,
    last_cursor: Option<Vec2>,
    ctrl: bool,
    last_frame: Instant,
    presented: u64,
    exit: bool,
    fatal: Option<String>,
}

/// Opens the window and runs until it is closed.
pub fn run(opts: RunOptions) -> Result<(), WindowError> {
    let event_loop = EventLoop::new().map_err(WindowError::NoDisplay)?;
    let display = event_loop.owned_display_handle();
    let gpu = Arc::new(Gpu::for_display(Some(move || {
        Some(Box::new(display.clone()) as Box<dyn wgpu::wgt::WgpuHasDisplayHandle>)
    }))?);
    let playground = Playground::new(gpu.clone(), opts)?;
    let mut app = App {
        playground,
        gpu,
        egui: overlay::context(),
        surface: None,
        dragging: None,
        last_cursor: None,
        ctrl: false,
        last_frame: Instant::now(),
        presented: 0,
        exit: false,
        fatal: None,
    };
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
            ..
        } = s;
        drop(surface);
        drop(egui_renderer);
        drop(window);
    }
    let fatal = app.fatal.take();
    drop(app);
    result.map_err(|e| WindowError::Window(e.to_string()))?;
    match fatal {
        Some(e) => Err(WindowError::Window(e)),
        None => Ok(()),
    }
}

impl App {
    fn redraw(&mut self) {
        let p = &mut self.playground;
        p.apply_reloads();
        let Some(s) = &self.surface else { return };
        let size = s.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return; // minimised
        }
        let now = Instant::now();
        let dt = now.duration_since(self.last_frame).as_secs_f32();
        self.last_frame = now;
        if let Err(e) = p.draw((size.width, size.height), dt) {
            p.say(format!("render failed: {e}"));
            return;
        }
        for e in self.gpu.take_uncaptured() {
            p.say(format!("GPU error: {e}"));
        }
        if let Err(e) = self.present((size.width, size.height)) {
            self.fatal = Some(e);
            return;
        }
        self.presented += 1;
        let p = &mut self.playground;
        p.presented();
        let exit_now = p.opts.exit_after.is_some_and(|n| self.presented >= n);
        if exit_now {
            if let Some(path) = p.opts.screenshot.clone() {
                p.screenshot(Some(&path));
            }
            self.exit = true;
        }
    }

    /// The playground's output and the overlay onto the surface.
    fn present(&mut self, (w, h): (u32, u32)) -> Result<(), String> {
        let Some(s) = self.surface.as_mut() else { return Ok(()) };
        let raw = s.egui_state.take_egui_input(&s.window);
        let egui_ctx = self.egui.clone();
        let playground = &mut self.playground;
        let output = egui_ctx.run_pass(raw, |ctx| overlay::ui(ctx, playground));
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
        let Some(source) = self.playground.output() else {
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
    fn key(&mut self, key: Key, event_loop: &ActiveEventLoop) {
        let action = match key.as_ref() {
            Key::Named(NamedKey::F1) | Key::Named(NamedKey::Tab) => Action::ToggleOverlay,
            Key::Named(NamedKey::Space) => Action::TogglePause,
            Key::Named(NamedKey::ArrowRight) => Action::Step(1.0 / 60.0),
            Key::Named(NamedKey::ArrowLeft) => Action::Step(-1.0 / 60.0),
            Key::Named(NamedKey::F12) => Action::Screenshot,
            Key::Named(NamedKey::Escape) => return event_loop.exit(),
            Key::Character(c) if c.eq_ignore_ascii_case("s") => Action::Screenshot,
            Key::Character(c) if c.eq_ignore_ascii_case("r") => Action::ResetCamera,
            _ => return,
        };
        self.playground.handle(action);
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
        let Some(s) = self.surface.as_mut() else { return };
        let egui_wants = s.egui_state.on_window_event(&s.window, &event).consumed;
        let height = s.config.height as f32;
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
                self.key(event.logical_key, event_loop)
            }
            WindowEvent::CursorMoved { position, .. } => {
                let p = Vec2::new(position.x as f32, position.y as f32);
                if let (Some(last), Some(button)) = (self.last_cursor, self.dragging) {
                    let d = p - last;
                    match button {
                        MouseButton::Left if !self.ctrl => self.playground.handle(Action::Orbit(d, height)),
                        MouseButton::Right | MouseButton::Middle => self.playground.handle(Action::Pan(d, height)),
                        _ => {}
                    }
                }
                self.last_cursor = Some(p);
                self.playground.handle(Action::Cursor(p));
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let pressed = state == ElementState::Pressed;
                if pressed && egui_wants {
                    return;
                }
                if pressed && button == MouseButton::Left && self.ctrl {
                    if let Some(p) = self.last_cursor {
                        self.playground.handle(Action::Inspect(p));
                    }
                    return;
                }
                self.dragging = if pressed { Some(button) } else { None };
                if button == MouseButton::Left {
                    self.playground.handle(Action::Button(pressed));
                }
            }
            WindowEvent::MouseWheel { delta, .. } if !egui_wants => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.playground.handle(Action::Zoom(steps));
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
    fn open_window(&mut self, event_loop: &ActiveEventLoop) -> Result<Surface, String> {
        let spec = &self.playground.opts.spec;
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
