//! What the reload worker finished, applied between frames (a shader, a mesh, a
//! texture, the hardware path's pipelines), going back to the shader before, and the
//! hardware path's pipelines asked for when first drawn.

use super::{HardwareState, Playground};
use crate::live::watch::Reload;
use crate::raster::Raster;
use crate::shader::UserShader;

impl Playground {
    /// Applies what the reload worker finished.
    /// Returns whether the scene changed (a shader, mesh or texture swapped in).
    pub fn apply_reloads(&mut self) -> bool {
        let Some(hot) = &self.hot else { return false };
        let events: Vec<Reload> = hot.events.try_iter().collect();
        let mut changed = false;
        for e in events {
            changed |= matches!(e, Reload::Shader { .. } | Reload::Mesh { .. } | Reload::Texture { .. });
            self.apply(e);
        }
        // a new shader, mesh or texture: a frame is due, whether the picture moves or not
        self.redraw |= changed;
        changed
    }

    /// Says the shader's notes (what a GLSL file's translation chose: a uniform made a
    /// parameter, a channel nothing wires) in the terminal and, the first, in the
    /// overlay, when they are not the ones said last.
    pub(super) fn tell_notes(&mut self) {
        let notes = &self.session.module.warnings;
        let said = crate::shader::diagnostics::render_all(notes);
        if said == self.notes {
            return;
        }
        self.notes = said.clone();
        if let Some(first) = notes.first().map(|n| n.message.clone()) {
            eprint!("{said}");
            let more = match notes.len() {
                1 => String::new(),
                n => format!(" (and {} more in the terminal)", n - 1),
            };
            self.message = Some((format!("note: {first}{more}"), std::time::Instant::now()));
            self.news = true;
        }
    }

    /// Whether what the overlay shows changed since the last call (a reload's result, an
    /// error, a message): a still window presents it.
    pub fn take_news(&mut self) -> bool {
        std::mem::take(&mut self.news)
    }

    fn apply(&mut self, e: Reload) {
        self.news = true;
        let s = &mut self.session;
        match e {
            Reload::Shader {
                module,
                pipelines,
                written,
                seen,
            } => {
                log::debug!(
                    "shader reload received by the frame loop {:.1} ms after the file event",
                    seen.elapsed().as_secs_f64() * 1e3
                );
                if let Some(old) = s.renderer.swap_shader(pipelines) {
                    self.previous = Some((Box::new(s.module.clone()), old));
                }
                self.building = None;
                // the hardware path's pipelines were the old shader's
                s.renderer.install_hardware(None);
                self.hardware = HardwareState::Unbuilt;
                self.baseline = self.flight.frame_time(self.generation).map(|(t, _)| t);
                self.generation += 1;
                // keep slider values of parameters that kept their name and type
                let old = std::mem::replace(&mut s.module, *module);
                let mut values = s.module.params.defaults();
                for (i, p) in s.module.params.params.iter().enumerate() {
                    if let Some(j) = old.params.params.iter().position(|q| q.name == p.name && q.ty == p.ty) {
                        values[i] = self.controls.params[j];
                    }
                }
                self.controls.params = values;
                if !self.errors.is_empty() {
                    eprintln!("shader fixed: {}", s.module.composition.root_user_file());
                }
                self.panel_normals();
                self.tell_notes();
                self.errors.clear();
                self.latency = Some((written, seen));
            }
            Reload::Building { since } => self.building = since,
            Reload::Notice { message } => self.say(message),
            Reload::ShaderFailed { diagnostics } => {
                // one save can come as several file events (sed -i: a write, then a
                // rename): the same errors again are not said again
                let said = crate::shader::diagnostics::render_all(&diagnostics);
                if said != crate::shader::diagnostics::render_all(&self.errors) {
                    eprint!("{said}");
                    eprintln!("(keeping the last good shader)");
                }
                self.errors = diagnostics;
            }
            Reload::Hardware { generation, result } if generation == self.generation => match result {
                Ok(p) => {
                    s.renderer.install_hardware(Some(p));
                    self.hardware = HardwareState::Ready;
                }
                Err(e) => {
                    let m = format!("the hardware path is unavailable for this shader: {e}");
                    self.hardware = HardwareState::Failed(m.clone());
                    self.controls.raster = Raster::Compute;
                    self.say(m);
                }
            },
            // built for a shader that has been replaced since
            Reload::Hardware { .. } => {}
            Reload::Mesh { mesh } => match s.renderer.set_mesh(&mesh) {
                Ok(()) => {
                    if let (Some(t), None) = (&mesh.texture, &s.spec.textures[0]) {
                        let _ = s.renderer.set_texture(0, t); // a glTF's base colour is tex0
                    }
                    let n = mesh.triangle_count();
                    s.mesh = *mesh;
                    self.panel_normals();
                    self.say(format!("mesh reloaded: {}", crate::plural(n as u64, "triangle")));
                }
                Err(e) => self.say(format!("{e}; keeping the previous mesh")),
            },
            Reload::Texture { slot, data } => match s.renderer.set_texture(slot, &data) {
                Ok(()) => self.say(format!("tex{slot} reloaded: {}x{}", data.width, data.height)),
                Err(e) => self.say(format!("{e}; keeping the previous tex{slot}")),
            },
            Reload::InputFailed { message } => self.say(message),
        }
    }

    /// Gives the panels the normals the shader's `// @panel-normals` asks for (after a
    /// new shader or mesh); one that cannot be is said, and the panels keep the mesh's own.
    fn panel_normals(&mut self) {
        if let Err(e) = self.session.apply_panel_normals() {
            self.say(format!("{e}; every panel draws the mesh's own normals"));
        }
    }

    /// Back to the shader before the current one (it keeps its place: going back again
    /// returns to the new one).
    pub(super) fn revert(&mut self) {
        let Some((module, pipelines)) = self.previous.take() else {
            self.say("there is no earlier shader to go back to");
            return;
        };
        let s = &mut self.session;
        if let Some(old) = s.renderer.swap_shader(pipelines) {
            self.previous = Some((Box::new(std::mem::replace(&mut s.module, *module)), old));
        }
        s.renderer.install_hardware(None);
        self.hardware = HardwareState::Unbuilt;
        self.controls.params = s.module.params.defaults();
        self.generation += 1;
        self.kept = None;
        self.baseline = None;
        self.redraw = true;
        let name = s.module.composition.root_user_file().to_string();
        self.panel_normals();
        self.say(format!(
            "back to the earlier shader ({name}); saving the file again rebuilds it"
        ));
    }

    /// Whether the hardware path draws this frame: asked for, and its pipelines built.
    /// The first ask sends the build to the worker; frames render on the compute path
    /// until it is done.
    pub(super) fn hardware_ready(&mut self) -> bool {
        if self.controls.raster != Raster::Hardware {
            return false;
        }
        if self.session.renderer.mesh_parts() > 1 {
            self.controls.raster = Raster::Compute;
            self.say("the hardware path draws meshes that fit one storage binding; this one is drawn in parts: back to the compute path");
            return false;
        }
        let passes = self.session.renderer.pass_set();
        if !passes.is_empty() {
            self.controls.raster = Raster::Compute;
            self.say(format!(
                "this shader's screen passes ({}) run on the compute path only: back to the compute path",
                passes.describe()
            ));
            return false;
        }
        if self.hardware == HardwareState::Unbuilt {
            if !self.gpu().has_hardware_path {
                self.hardware = HardwareState::Failed("this adapter has no PRIMITIVE_INDEX".into());
                self.controls.raster = Raster::Compute;
                return false;
            }
            if let (Some(hot), Some(user)) = (&self.hot, self.root_shader()) {
                hot.build_hardware(user, self.generation);
                self.hardware = HardwareState::Building;
            }
        }
        self.hardware == HardwareState::Ready
    }

    /// Whether the embedded default shader is shown in place of the user's file, which has
    /// not compiled since the playground opened.
    pub fn showing_default(&self) -> bool {
        self.opts.spec.shader.is_some()
            && self.session.module.composition.root_user_file() == crate::shader::source::DEFAULT_NAME
    }

    /// The user's root file of the shader in use, as it was composed.
    pub(super) fn root_shader(&self) -> Option<UserShader> {
        let c = &self.session.module.composition;
        let root = c.root_user_file();
        c.files.iter().find(|f| f.name == root).map(|f| UserShader {
            name: f.name.clone(),
            text: f.text.clone(),
            include_dirs: self.session.spec.include_dirs.clone(),
            unsaved: Default::default(),
        })
    }
}
