//! The egui overlay over the playground: frame time, adapter, view and rasterizer
//! choices, parameter sliders, light and material, the shader errors and the inspector.
//! It edits the playground's controls; it never touches the window system.

use super::playground::{inspector_text, Action, HardwareState, Playground};
use crate::raster::options::cli_name;
use crate::raster::{Cull, Raster, View, Visibility};
use crate::scene::Filter;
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
    errors(ctx, p);
    status(ctx, p);
    if p.controls.overlay {
        controls(ctx, p);
    }
    let mut close = false;
    if let Some(info) = &p.inspector {
        egui::Window::new("pixel inspector")
            .anchor(egui::Align2::RIGHT_TOP, [-8.0, 8.0])
            .show(ctx, |ui| {
                ui.label(egui::RichText::new(inspector_text(info)).monospace());
                close = ui.button("close").clicked();
            });
    }
    if close {
        p.inspector = None;
    }
}

/// What the GPU is doing when it is slow: a shader being built, a frame that takes
/// seconds (with the way back), a frame rendered smaller than the window. Shown with
/// the overlay hidden too.
fn status(ctx: &egui::Context, p: &mut Playground) {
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
    let slow = p.slow_frames();
    if let (Some(progress), Some(t)) = (p.flight.progress(), p.flight.running()) {
        if t > Duration::from_millis(500) {
            lines.push(format!(
                "frame {:.0}% done ({:.1} s)",
                progress * 100.0,
                t.as_secs_f32()
            ));
        }
    }
    if let Some(((rw, rh), _)) = p.scaled {
        lines.push(format!(
            "rendering at {rw}×{rh} (the largest this adapter's buffers hold), scaled to the window"
        ));
    }
    if lines.is_empty() && slow.is_none() {
        return;
    }
    let can_revert = p.can_revert();
    let mut action = None;
    egui::Window::new("status")
        .title_bar(false)
        .anchor(egui::Align2::RIGHT_BOTTOM, [-8.0, -8.0])
        .resizable(false)
        .show(ctx, |ui| {
            for l in &lines {
                ui.label(l);
            }
            if let Some(t) = slow {
                ui.label(
                    egui::RichText::new(format!("this shader takes {:.1} s a frame", t.as_secs_f32()))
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
            ui.label(egui::RichText::new("the last good shader keeps running").italics());
            egui::ScrollArea::vertical().show(ui, |ui| {
                for d in &p.errors {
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

fn controls(ctx: &egui::Context, p: &mut Playground) {
    let gpu = p.gpu().clone();
    let atomics64 = p.session.renderer.atomics64();
    let triangles = p.session.mesh.triangle_count();
    let frame_ms = p.flight.last_frame.map_or(p.frame_ms, |d| d.as_secs_f32() * 1e3);
    let params = p.session.module.params.params.clone();
    let hardware = p.hardware.clone();
    let message = p.message.as_ref().map(|(m, _)| m.clone());
    let mut actions = Vec::new();
    let c = &mut p.controls;
    egui::Window::new("rastertoy").default_pos([8.0, 8.0]).show(ctx, |ui| {
        ui.label(format!("{frame_ms:.1} ms  ({:.0} FPS)", 1000.0 / frame_ms.max(1e-3)));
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
        ui.label(format!("{triangles} triangles"));
        if let Some(m) = &message {
            ui.label(egui::RichText::new(m).color(egui::Color32::YELLOW));
        }
        ui.separator();
        choice(ui, "view", &mut c.view, View::all());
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
        ui.horizontal(|ui| {
            if ui.button("reset camera (R)").clicked() {
                actions.push(Action::ResetCamera);
            }
            if ui.button("screenshot (S)").clicked() {
                actions.push(Action::Screenshot);
            }
            ui.checkbox(&mut c.paused, "pause (space)");
        });
        if !params.is_empty() {
            ui.separator();
            ui.label("parameters");
            for (param, v) in params.iter().zip(c.params.iter_mut()) {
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
    for a in actions {
        p.handle(a);
    }
}
