//! The egui overlay over the playground: frame time, adapter, view and rasterizer
//! choices, parameter sliders, light and material, the shader errors and the inspector.
//! It edits the playground's controls; it never touches the window system.

use super::playground::{inspector_text, Action, HardwareState, Playground};
use crate::raster::options::cli_name;
use crate::raster::{Cull, Raster, View, Visibility};
use crate::scene::{Filter, LightSpace};
use crate::shader::params::ParamType;
use std::sync::Arc;
use std::time::Duration;

/// egui with fonts: the registry's epaint lacks its bundled-font crate at 0.38, so the
/// same fonts come from the 0.37 crate.
pub fn context() -> egui::Context {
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

/// A combo box over `values`, named as the command line spells them.
fn choice<T: clap::ValueEnum + PartialEq + Copy>(ui: &mut egui::Ui, label: &str, value: &mut T, values: &[T]) {
    egui::ComboBox::from_label(label)
        .selected_text(cli_name(*value))
        .show_ui(ui, |ui| {
            for v in values {
                ui.selectable_value(value, *v, cli_name(*v));
            }
        });
}

/// Draws the overlay for this frame.
pub fn ui(ctx: &egui::Context, p: &mut Playground) {
    if p.message
        .as_ref()
        .is_some_and(|(_, at)| at.elapsed() > Duration::from_secs(6))
    {
        p.message = None;
    }
    labels(ctx, p);
    errors(ctx, p);
    status(ctx, p);
    if p.controls.overlay {
        controls(ctx, p);
    }
    let mut close = false;
    if let Some(info) = &p.inspector {
        // the right-hand top corner, away from the errors (lower left) and the controls
        // (upper left), and movable by its title; one value a line, never wrapped
        let (panel, at) = p.inspected.clone().unwrap_or_default();
        let screen = ctx.content_rect();
        // beside the pixel, not over it: the left side for a pixel on the right half
        let ppp = ctx.pixels_per_point();
        let left = at.x / ppp > screen.center().x;
        let (pivot, pos) = if left {
            (egui::Align2::LEFT_TOP, [screen.left() + 8.0, screen.top() + 48.0])
        } else {
            (egui::Align2::RIGHT_TOP, [screen.right() - 8.0, screen.top() + 8.0])
        };
        let wide = (screen.width() * 0.45).max(260.0);
        egui::Window::new("pixel inspector")
            .id(egui::Id::unique(("pixel inspector", left)))
            .pivot(pivot)
            .default_pos(pos)
            .resizable(false)
            .show(ctx, |ui| {
                ui.set_min_width(wide);
                if !panel.is_empty() {
                    ui.label(egui::RichText::new(format!("panel: {panel}")).strong());
                }
                let mono = |ui: &mut egui::Ui, text: &str, id: &str, height: f32| {
                    egui::ScrollArea::both()
                        .id_salt(id)
                        .max_height(height)
                        .max_width(wide)
                        .auto_shrink([false, true])
                        .show(ui, |ui| {
                            ui.add(
                                egui::Label::new(egui::RichText::new(text).monospace())
                                    .wrap_mode(egui::TextWrapMode::Extend),
                            );
                        });
                };
                egui::CollapsingHeader::new("the pixel")
                    .default_open(true)
                    .show(ui, |ui| mono(ui, &inspector_text(info), "pixel", screen.height() * 0.2));
                // the z-test's contenders and the shader's values, by line
                if let Some(e) = &p.explained {
                    egui::CollapsingHeader::new(format!("z-test: {} fragments", e.history.fragments.len()))
                        .default_open(true)
                        .show(ui, |ui| mono(ui, &e.history_text(), "history", screen.height() * 0.2));
                    egui::CollapsingHeader::new("your shader's values")
                        .default_open(true)
                        .show(ui, |ui| {
                            mono(ui, &e.values_text(), "values", (screen.height() * 0.3).max(90.0))
                        });
                }
                ui.horizontal(|ui| {
                    close = ui.button("close").clicked();
                    ui.label("Ctrl+arrows: the next pixel");
                });
            });
        // a cross on the pixel
        let painter = ctx.layer_painter(egui::LayerId::new(
            egui::Order::Foreground,
            egui::Id::unique("inspected"),
        ));
        let c = egui::pos2(at.x / ppp, at.y / ppp);
        for (stroke, r) in [
            (egui::Stroke::new(3.0, egui::Color32::BLACK), 7.0),
            (egui::Stroke::new(1.0, egui::Color32::WHITE), 6.0),
        ] {
            painter.line_segment([c - egui::vec2(r, 0.0), c - egui::vec2(2.0, 0.0)], stroke);
            painter.line_segment([c + egui::vec2(2.0, 0.0), c + egui::vec2(r, 0.0)], stroke);
            painter.line_segment([c - egui::vec2(0.0, r), c - egui::vec2(0.0, 2.0)], stroke);
            painter.line_segment([c + egui::vec2(0.0, 2.0), c + egui::vec2(0.0, r)], stroke);
        }
    }
    if close {
        p.inspector = None;
        p.inspected = None;
        p.inspected_pixel = None;
        p.explained = None;
    }
}

/// The panels' names on the picture, at the foot of each, the lines between them, and the
/// overdraw view's key.
fn labels(ctx: &egui::Context, p: &Playground) {
    let names = p.panel_names();
    let screen = ctx.content_rect();
    let painter = ctx.layer_painter(egui::LayerId::background());
    let font = egui::FontId::proportional(14.0);
    if !names.is_empty() {
        let w = screen.width() / names.len() as f32;
        for k in 1..names.len() {
            // the panels' borders, as `render` draws them
            let x = screen.left() + w * k as f32;
            let line = [egui::pos2(x, screen.top()), egui::pos2(x, screen.bottom())];
            painter.line_segment(line, egui::Stroke::new(1.0, egui::Color32::from_gray(160)));
        }
        for (k, n) in names.iter().enumerate() {
            // at the bottom, where the controls (top left) do not cover them
            let pos = egui::pos2(screen.left() + w * (k as f32 + 0.5), screen.bottom() - 8.0);
            let galley = painter.layout_no_wrap(n.clone(), font.clone(), egui::Color32::WHITE);
            let rect = egui::Align2::CENTER_BOTTOM.anchor_size(pos, galley.size()).expand(3.0);
            painter.rect_filled(rect, 3.0, egui::Color32::from_black_alpha(160));
            painter.galley(rect.min + egui::vec2(3.0, 3.0), galley, egui::Color32::WHITE);
        }
    }
    if p.controls.view == View::Overdraw {
        // the heat map of views.wgsl: log2(count)/3 from blue through green to red
        let mut x = screen.left() + 8.0;
        let y = screen.bottom() - if names.is_empty() { 26.0 } else { 50.0 };
        for n in [1u32, 2, 3, 4, 8] {
            let [r, g, b] = heat(n);
            let label = if n == 8 {
                "8+ layers".to_string()
            } else {
                format!("{n}")
            };
            let galley = painter.layout_no_wrap(label, font.clone(), egui::Color32::WHITE);
            let swatch = egui::Rect::from_min_size(egui::pos2(x, y), egui::vec2(16.0, 16.0));
            painter.rect_filled(swatch, 2.0, egui::Color32::from_rgb(r, g, b));
            let width = galley.size().x;
            painter.galley(egui::pos2(x + 20.0, y), galley, egui::Color32::WHITE);
            x += 30.0 + width;
        }
    }
}

/// What the GPU is doing when it is slow: a shader being built, a frame that takes
/// seconds (with the way back), a frame rendered smaller than the window. Shown with
/// the overlay hidden too.
fn status(ctx: &egui::Context, p: &mut Playground) {
    let lines = status_lines(p);
    let slow = p.slow_frames();
    if lines.is_empty() && slow.is_none() {
        return;
    }
    status_box(ctx, p, lines, slow);
}

/// The status lines: a build under way, the pause, a slow frame's measured progress, a
/// scaled picture, the last message.
pub fn status_lines(p: &Playground) -> Vec<String> {
    let mut lines = Vec::new();
    if let Some(since) = p.building {
        let t = since.elapsed();
        if t > Duration::from_millis(500) {
            lines.push(format!(
                "building the new shader ({:.0} s)… the last good one stays on screen",
                t.as_secs_f32()
            ));
        }
    }
    if p.controls.paused {
        lines.push("paused: Space resumes, → steps one frame (← steps the time back)".to_string());
    }
    if let Some(progress) = p.flight.progress() {
        if progress.running > Duration::from_millis(500) {
            lines.push(progress.describe());
        }
    }
    if let Some(((rw, rh), _)) = p.scaled {
        lines.push(format!(
            "rendering at {rw}×{rh} (the largest this adapter's buffers hold), scaled to the window"
        ));
    }
    if let Some((m, _)) = &p.message {
        lines.push(m.clone());
    }
    lines
}

fn status_box(ctx: &egui::Context, p: &mut Playground, lines: Vec<String>, slow: Option<(Duration, bool)>) {
    let can_revert = p.can_revert();
    let mut action = None;
    let screen = ctx.content_rect();
    egui::Window::new("status")
        .title_bar(false)
        .anchor(egui::Align2::RIGHT_BOTTOM, [-8.0, -8.0])
        .max_width(screen.width() * 0.36)
        .resizable(false)
        .show(ctx, |ui| {
            for l in &lines {
                ui.label(l);
            }
            if let Some((t, complete)) = slow {
                let said = if complete {
                    format!("this shader takes {:.1} s a frame", t.as_secs_f32())
                } else {
                    format!("this shader's frame has taken {:.1} s so far", t.as_secs_f32())
                };
                ui.label(
                    egui::RichText::new(said)
                        .strong()
                        .color(egui::Color32::from_rgb(255, 180, 80)),
                );
                ui.horizontal(|ui| {
                    if ui.button("keep it").clicked() {
                        action = Some(Action::KeepShader);
                    }
                    if ui
                        .add_enabled(can_revert, egui::Button::new("go back to the last one"))
                        .clicked()
                    {
                        action = Some(Action::RevertShader);
                    }
                });
            }
        });
    if let Some(a) = action {
        p.handle(a);
    }
}

fn errors(ctx: &egui::Context, p: &Playground) {
    if p.errors.is_empty() {
        return;
    }
    // kept to the lower part of the window, so that the last good picture shows
    let screen = ctx.content_rect();
    egui::Window::new("shader error")
        .anchor(egui::Align2::LEFT_BOTTOM, [8.0, -8.0])
        .max_width(screen.width() - 16.0)
        .max_height(screen.height() * 0.35)
        .resizable(false)
        .show(ctx, |ui| {
            let head = if p.showing_default() {
                "the default shader shows until the file compiles"
            } else {
                "the last good shader keeps running"
            };
            ui.label(egui::RichText::new(head).italics());
            egui::ScrollArea::vertical().show(ui, |ui| {
                for d in &p.errors {
                    let head = format!("{}: {}", d.location(), d.message);
                    ui.label(
                        egui::RichText::new(head)
                            .strong()
                            .color(egui::Color32::from_rgb(255, 120, 100)),
                    );
                    // the code as it is in the file: its lines never wrap (the box is
                    // as wide as the window allows)
                    ui.add(egui::Label::new(snippet(d)).wrap_mode(egui::TextWrapMode::Extend));
                }
            });
        });
}

/// The controls' window's id.
fn controls_id() -> egui::Id {
    egui::Id::unique("rastertoy controls")
}

/// Opens the controls' window, as a click on its title does.
pub fn open_controls(ctx: &egui::Context) {
    let id = controls_id().with("collapsing");
    let mut state = egui::collapsing_header::CollapsingState::load_with_default_open(ctx, id, false);
    state.set_open(true);
    state.store(ctx);
}

/// Where the controls' window is, as egui last laid it out.
pub fn controls_rect(ctx: &egui::Context) -> Option<egui::Rect> {
    ctx.memory(|m| m.area_rect(controls_id()))
}

/// A diagnostic's snippet, in the monospace font at a small size, so that its `^` sits
/// under the column it names (`.small()` would make it proportional).
/// The message, which the line above it shows, is left out: the snippet starts at
/// its `--> file:line:col`.
pub fn snippet(d: &crate::shader::Diagnostic) -> egui::RichText {
    let text = d.render();
    let from = text
        .find(" --> ")
        .map_or(0, |i| text[..i].rfind('\n').map_or(0, |j| j + 1));
    egui::RichText::new(text[from..].trim_end()).monospace().size(11.0)
}

fn controls(ctx: &egui::Context, p: &mut Playground) {
    let gpu = p.gpu().clone();
    let atomics64 = p.session.renderer.atomics64();
    let triangles = p.session.mesh.triangle_count();
    let frame_ms = p.flight.last_frame.map_or(p.frame_ms, |d| d.as_secs_f32() * 1e3);
    let params = p.session.module.params.params.clone();
    let hardware = p.hardware.clone();
    let panel_names = p.session.module.panels.clone();
    let mut actions = Vec::new();
    let c = &mut p.controls;
    // compact: one line of figures, the rest in sections that start closed (parameters
    // open), kept above the lower part of the window where errors show; the window
    // itself starts closed
    let screen = ctx.content_rect();
    // closed at the start, a title bar with the frame time: the picture first
    // egui keeps a window's size, and grows it only to what its content took in that
    // size: after a tiny window, the content laid out small would keep it small. Its
    // least size is its full width and the height its content needs at that width
    // (measured a frame before, when the window had room), as far as the window allows.
    let natural_id = controls_id().with("natural size");
    let natural: egui::Vec2 = ctx.data(|d| d.get_temp(natural_id)).unwrap_or_default();
    let max = egui::vec2(280.0, screen.height() * 0.55);
    let room = screen.size() - egui::vec2(16.0, 16.0);
    let least = egui::vec2(max.x, natural.y).min(max).min(room).max(egui::Vec2::ZERO);
    egui::Window::new(format!("rastertoy · {frame_ms:.0} ms"))
        .id(controls_id())
        .default_open(false)
        .anchor(egui::Align2::LEFT_TOP, [8.0, 8.0])
        .max_height(max.y)
        .max_width(max.x)
        .min_size(least)
        .resizable(false)
        .show(ctx, |ui| {
            let shown = egui::ScrollArea::vertical().show(ui, |ui| {
                ui.label(format!(
                    "{frame_ms:.1} ms ({:.0} FPS) · {}",
                    1000.0 / frame_ms.max(1e-3),
                    crate::plural(triangles as u64, "triangle")
                ));
                if !panel_names.is_empty() {
                    egui::ComboBox::from_label("panel")
                        .selected_text(
                            c.panel
                                .and_then(|k| panel_names.get(k as usize))
                                .map_or("all", |n| n.as_str()),
                        )
                        .show_ui(ui, |ui| {
                            ui.selectable_value(&mut c.panel, None, "all");
                            for (k, n) in panel_names.iter().enumerate() {
                                ui.selectable_value(&mut c.panel, Some(k as u32), n);
                            }
                        });
                }
                choice(ui, "view", &mut c.view, View::all());
                if !params.is_empty() {
                    egui::CollapsingHeader::new("parameters")
                        .default_open(true)
                        .show(ui, |ui| param_sliders(ui, &params, &mut c.params));
                }
                egui::CollapsingHeader::new("rasterizer").show(ui, |ui| {
                    ui.add_enabled_ui(gpu.has_hardware_path, |ui| {
                        choice(ui, "rasterizer", &mut c.raster, &[Raster::Compute, Raster::Hardware]);
                    });
                    if c.raster == Raster::Hardware && hardware == HardwareState::Building {
                        ui.label("building the hardware path…");
                    }
                    choice(
                        ui,
                        "visibility",
                        &mut c.visibility,
                        &[Visibility::ZBuffer, Visibility::Painter],
                    );
                    ui.checkbox(&mut c.side_by_side, "painter | zbuffer side by side");
                    ui.add(egui::Slider::new(&mut c.depth_bits, 0..=24).text("depth bits (0 = f32)"));
                    choice(ui, "cull", &mut c.cull, &[Cull::None, Cull::Back, Cull::Front]);
                    choice(
                        ui,
                        "texture filter",
                        &mut c.filter,
                        &[Filter::Nearest, Filter::Bilinear, Filter::Bicubic, Filter::Trilinear],
                    );
                });
                ui.collapsing("light and material", |ui| {
                    choice(
                        ui,
                        "lights follow",
                        &mut c.light_space,
                        &[LightSpace::Camera, LightSpace::World],
                    );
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
                ui.collapsing("adapter", |ui| {
                    ui.label(gpu.info.name.to_string());
                    ui.label(format!(
                        "{:?}, {}",
                        gpu.info.backend,
                        if atomics64 {
                            "64-bit atomics"
                        } else {
                            "32-bit atomics (depth pass + id pass)"
                        }
                    ));
                });
                ui.collapsing("keys", |ui| {
                    ui.label(
                        egui::RichText::new(
                            "drag: orbit · Shift+drag: the shader's mouse only · right/middle drag: pan · wheel: zoom\n\
                     R: reset (camera, pass buffers, frame count) · Space: pause · ←/→: step\n\
                     S or F12: screenshot · Ctrl+click: inspect a pixel\n\
                     F1 or Tab: this overlay · Esc: quit",
                        )
                        .small(),
                    );
                    ui.horizontal(|ui| {
                        if ui.button("reset").clicked() {
                            actions.push(Action::Reset);
                        }
                        if ui.button("screenshot").clicked() {
                            actions.push(Action::Screenshot);
                        }
                        ui.checkbox(&mut c.paused, "pause");
                    });
                });
            });
            // (width, height) laid out at the widest
            let laid = egui::vec2(shown.inner_rect.width(), shown.content_size.y);
            if laid.x + 0.5 >= natural.x {
                ctx.data_mut(|d| d.insert_temp(natural_id, laid));
            }
        });
    for a in actions {
        p.handle(a);
    }
}

/// A slider per `// @param` component.
fn param_sliders(ui: &mut egui::Ui, params: &[crate::shader::params::Param], values: &mut [[f32; 4]]) {
    for (param, v) in params.iter().zip(values.iter_mut()) {
        let (lo, hi) = param.range.unwrap_or((0.0, (param.default[0].abs() * 4.0).max(1.0)));
        for (k, slot) in v.iter_mut().enumerate().take(param.ty.components()) {
            let label = if param.ty.components() == 1 {
                param.name.clone()
            } else {
                format!("{}.{}", param.name, ["x", "y", "z", "w"][k])
            };
            let integer = matches!(param.ty, ParamType::I32 | ParamType::U32);
            ui.add(
                egui::Slider::new(slot, lo..=hi)
                    .text(label)
                    .step_by(if integer { 1.0 } else { 0.0 }),
            );
        }
    }
}

/// `rt_heat` of views.wgsl: the overdraw view's colour for `count` fragments.
fn heat(count: u32) -> [u8; 3] {
    let t = ((count as f32).log2() / 3.0).clamp(0.0, 1.0);
    let mix = |a: [f32; 3], b: [f32; 3], s: f32| [0, 1, 2].map(|i| a[i] + (b[i] - a[i]) * s);
    let cold = mix([0.1, 0.2, 1.0], [0.1, 0.9, 0.2], (t * 2.0).clamp(0.0, 1.0));
    mix(cold, [1.0, 0.15, 0.1], (t * 2.0 - 1.0).clamp(0.0, 1.0)).map(|c| (c * 255.0).round() as u8)
}
