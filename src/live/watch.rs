//! Hot reload: notify watches the parent folders of every input (editors save by
//! writing a temporary file and renaming it), a worker thread debounces, skips
//! saves whose content did not change, validates, and builds the new pipelines in
//! its own error scope. The main loop only swaps in what succeeded. The same worker
//! builds the hardware path's pipelines when the window asks for them, so that no
//! build ever runs on the frame thread.

use crate::raster::{HardwareBuildError, HardwarePipelines, PipelineBuilder, Raster, ShadingPipelines};
use crate::scene::texture::TextureData;
use crate::scene::Normals;
use crate::shader::{Diagnostic, ShadingModule, UserShader};
use crate::Mesh;
use notify::Watcher as _;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::time::{Duration, Instant, SystemTime};

/// How long the worker waits after the last file event before it reloads.
pub const DEBOUNCE: Duration = Duration::from_millis(30);
/// An empty or missing file is waited for this long (a truncate-then-write or
/// delete-then-recreate in progress) before it counts as an error.
pub const SETTLE: Duration = Duration::from_millis(300);

/// What the worker reports to the main loop.
pub enum Reload {
    /// A new shader, validated and with its pipelines built.
    Shader {
        module: Box<ShadingModule>,
        pipelines: ShadingPipelines,
        /// the shader file's modification time, for the save-to-screen latency
        written: Option<SystemTime>,
        /// when the worker first saw the change
        seen: Instant,
    },
    /// The shader has errors: keep the last good one.
    ShaderFailed {
        diagnostics: Vec<Diagnostic>,
    },
    /// The hardware path's pipelines asked for with [`HotReload::build_hardware`], for
    /// the shader of that `generation`.
    Hardware {
        generation: u64,
        result: Result<HardwarePipelines, HardwareBuildError>,
    },
    Mesh {
        mesh: Box<Mesh>,
    },
    Texture {
        slot: usize,
        data: Box<TextureData>,
    },
    /// A mesh or texture failed to load: keep the previous one.
    InputFailed {
        message: String,
    },
}

/// What to watch.
#[derive(Clone, Debug, Default)]
pub struct Inputs {
    /// None: the embedded default shader (nothing to watch).
    pub shader: Option<PathBuf>,
    /// An OBJ file (built-ins are not watched).
    pub mesh: Option<PathBuf>,
    /// the vertex normals a reloaded mesh gets (as `--normals`)
    pub normals: Normals,
    pub textures: [Option<PathBuf>; 4],
}

/// Why hot reload could not start.
#[derive(Debug, thiserror::Error)]
pub enum WatchError {
    #[error("cannot start the file watcher: {0}")]
    Watcher(#[from] notify::Error),
    #[error("cannot start the reload thread: {0}")]
    Thread(#[from] std::io::Error),
}

/// What the worker receives: file events, and build requests.
enum Msg {
    File(notify::Result<notify::Event>),
    Hardware { user: UserShader, generation: u64 },
}

fn hash(bytes: &[u8]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    bytes.hash(&mut h);
    h.finish()
}

fn key(p: &Path) -> PathBuf {
    // the file may not exist right now (deleted mid-save): canonicalize its folder
    let name = p.file_name().map(PathBuf::from).unwrap_or_default();
    let dir = p
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::canonicalize(dir)
        .unwrap_or_else(|_| dir.to_path_buf())
        .join(name)
}

/// The running watcher; dropping it stops the worker.
pub struct HotReload {
    pub events: Receiver<Reload>,
    requests: Sender<Msg>,
    _stop: Sender<()>,
}

enum Kind {
    Shader,
    Mesh,
    Texture(usize),
}

struct Worker {
    inputs: Inputs,
    builder: PipelineBuilder,
    caps: naga::valid::Capabilities,
    out: Sender<Reload>,
    watcher: notify::RecommendedWatcher,
    watched_dirs: HashSet<PathBuf>,
    /// every file that matters, by canonical path
    files: HashMap<PathBuf, ()>,
    shader_files: HashSet<PathBuf>,
    hashes: HashMap<PathBuf, u64>,
}

impl HotReload {
    /// Starts watching. `shader_files` are the files of the shader in use (the root
    /// and its includes).
    pub fn start(
        inputs: Inputs,
        shader_files: Vec<PathBuf>,
        builder: PipelineBuilder,
        caps: naga::valid::Capabilities,
    ) -> Result<HotReload, WatchError> {
        let (out, events) = mpsc::channel();
        let (stop_tx, stop_rx) = mpsc::channel::<()>();
        let (msg_tx, msg_rx) = mpsc::channel::<Msg>();
        let fs_tx = msg_tx.clone();
        let watcher = notify::recommended_watcher(move |e| {
            let _ = fs_tx.send(Msg::File(e));
        })?;
        let mut w = Worker {
            inputs,
            builder,
            caps,
            out,
            watcher,
            watched_dirs: HashSet::new(),
            files: HashMap::new(),
            shader_files: HashSet::new(),
            hashes: HashMap::new(),
        };
        w.track_shader(&shader_files);
        let others: Vec<PathBuf> = w
            .inputs
            .mesh
            .iter()
            .chain(w.inputs.textures.iter().flatten())
            .cloned()
            .collect();
        for p in others {
            w.track(&p);
            if let Ok(b) = std::fs::read(&p) {
                w.hashes.insert(key(&p), hash(&b));
            }
        }
        if let Some(s) = w.inputs.shader.clone() {
            w.hashes
                .insert(Self::shader_state_key(), w.shader_hash(&s).unwrap_or(0));
        }
        std::thread::Builder::new()
            .name("hot-reload".into())
            .spawn(move || w.run(msg_rx, stop_rx))?;
        Ok(HotReload {
            events,
            requests: msg_tx,
            _stop: stop_tx,
        })
    }

    /// Asks the worker to build the hardware path for `user`; the answer comes back as
    /// [`Reload::Hardware`] with this `generation`.
    pub fn build_hardware(&self, user: UserShader, generation: u64) {
        let _ = self.requests.send(Msg::Hardware { user, generation });
    }

    fn shader_state_key() -> PathBuf {
        PathBuf::from("<shader and includes>")
    }
}

impl Worker {
    fn track(&mut self, file: &Path) {
        let k = key(file);
        if let Some(dir) = k.parent() {
            if self.watched_dirs.insert(dir.to_path_buf()) {
                if let Err(e) = self.watcher.watch(dir, notify::RecursiveMode::NonRecursive) {
                    log::warn!("cannot watch {}: {e}", dir.display());
                }
            }
        }
        self.files.insert(k, ());
    }

    fn track_shader(&mut self, files: &[PathBuf]) {
        for f in files {
            self.track(f);
            self.shader_files.insert(key(f));
        }
    }

    /// Hash of the shader and all its includes, so that an unchanged save is skipped.
    fn shader_hash(&self, root: &Path) -> Option<u64> {
        let mut all: Vec<&PathBuf> = self.shader_files.iter().collect();
        all.sort();
        let mut bytes = std::fs::read(root).ok()?;
        for f in all {
            bytes.extend(std::fs::read(f).unwrap_or_default());
        }
        Some(hash(&bytes))
    }

    fn kind_of(&self, k: &Path) -> Option<Kind> {
        if self.shader_files.contains(k) || self.inputs.shader.as_deref().map(key).as_deref() == Some(k) {
            return Some(Kind::Shader);
        }
        if self.inputs.mesh.as_deref().map(key).as_deref() == Some(k) {
            return Some(Kind::Mesh);
        }
        (0..4)
            .find(|&i| self.inputs.textures[i].as_deref().map(key).as_deref() == Some(k))
            .map(Kind::Texture)
    }

    fn run(mut self, msgs: Receiver<Msg>, stop: Receiver<()>) {
        // pending reloads: kind → (first event, deadline)
        let mut pending: Vec<(u8, Instant, Instant)> = Vec::new();
        let code = |k: &Kind| match k {
            Kind::Shader => 0u8,
            Kind::Mesh => 1,
            Kind::Texture(i) => 2 + *i as u8,
        };
        loop {
            if matches!(stop.try_recv(), Err(mpsc::TryRecvError::Disconnected)) {
                return;
            }
            let timeout = pending
                .iter()
                .map(|p| p.2)
                .min()
                .map_or(Duration::from_millis(200), |d| {
                    d.saturating_duration_since(Instant::now())
                });
            match msgs.recv_timeout(timeout) {
                Ok(Msg::Hardware { user, generation }) => {
                    let t0 = Instant::now();
                    let result = self.builder.compose_hardware(&user);
                    log::debug!("hardware path built in {:.1} ms", t0.elapsed().as_secs_f64() * 1e3);
                    let _ = self.out.send(Reload::Hardware { generation, result });
                }
                Ok(Msg::File(Ok(event))) => {
                    for p in &event.paths {
                        let k = key(p);
                        if !self.files.contains_key(&k) {
                            continue;
                        }
                        if let Some(kind) = self.kind_of(&k) {
                            let c = code(&kind);
                            let now = Instant::now();
                            match pending.iter_mut().find(|p| p.0 == c) {
                                Some(p) => p.2 = now + DEBOUNCE,
                                None => pending.push((c, now, now + DEBOUNCE)),
                            }
                        }
                    }
                }
                Ok(Msg::File(Err(e))) => log::warn!("file watcher: {e}"),
                Err(RecvTimeoutError::Disconnected) => return,
                Err(RecvTimeoutError::Timeout) => {}
            }
            let now = Instant::now();
            let (due, later): (Vec<_>, Vec<_>) = pending.drain(..).partition(|p| p.2 <= now);
            pending = later;
            for (c, seen, _) in due {
                let again = match c {
                    0 => self.reload_shader(seen),
                    1 => self.reload_mesh(seen),
                    n => self.reload_texture((n - 2) as usize, seen),
                };
                if again {
                    pending.push((c, seen, now + Duration::from_millis(50)));
                }
            }
        }
    }

    /// Reads a file, telling "not there yet" (empty or missing, within SETTLE of the
    /// first event) from a real failure.
    fn read_settled(path: &Path, seen: Instant) -> Result<Option<Vec<u8>>, String> {
        match std::fs::read(path) {
            Ok(b) if b.is_empty() && seen.elapsed() < SETTLE => Ok(None),
            Ok(b) if b.is_empty() => Err(format!("{} is empty", path.display())),
            Ok(b) => Ok(Some(b)),
            Err(_) if seen.elapsed() < SETTLE => Ok(None),
            Err(e) => Err(format!("cannot read {}: {e}", path.display())),
        }
    }

    /// Returns true to be called again shortly (the file is mid-save).
    fn reload_shader(&mut self, seen: Instant) -> bool {
        let Some(root) = self.inputs.shader.clone() else {
            return false;
        };
        let bytes = match Self::read_settled(&root, seen) {
            Ok(None) => return true,
            Ok(Some(b)) => b,
            Err(m) => {
                let d = Diagnostic::file_level(crate::shader::Severity::Error, m, &root.display().to_string());
                let _ = self.out.send(Reload::ShaderFailed { diagnostics: vec![d] });
                return false;
            }
        };
        let state = self.shader_hash(&root).unwrap_or_else(|| hash(&bytes));
        if self.hashes.get(&HotReload::shader_state_key()) == Some(&state) {
            log::debug!("{}: saved without changes, not reloaded", root.display());
            return false;
        }
        self.hashes.insert(HotReload::shader_state_key(), state);
        let written = std::fs::metadata(&root).and_then(|m| m.modified()).ok();
        let user = match UserShader::from_bytes(&root.display().to_string(), &bytes) {
            Ok(u) => u,
            Err(d) => {
                let _ = self.out.send(Reload::ShaderFailed { diagnostics: vec![d] });
                return false;
            }
        };
        let t0 = Instant::now();
        let composed = crate::raster::compose(&user, self.caps, Raster::Compute);
        log::debug!(
            "{}: composed and validated in {:.1} ms",
            user.name,
            t0.elapsed().as_secs_f64() * 1e3
        );
        match composed {
            Ok(module) => {
                // includes may have changed: watch what the shader uses now
                self.track_shader(&module.composition.user_files());
                // the state now covers the includes this shader really uses
                if let Some(h) = self.shader_hash(&root) {
                    self.hashes.insert(HotReload::shader_state_key(), h);
                }
                let t1 = Instant::now();
                let built = self.builder.build(&module);
                log::debug!(
                    "{}: pipelines built in {:.1} ms",
                    user.name,
                    t1.elapsed().as_secs_f64() * 1e3
                );
                match built {
                    Ok(pipelines) => {
                        let _ = self.out.send(Reload::Shader {
                            module: Box::new(module),
                            pipelines,
                            written,
                            seen,
                        });
                    }
                    Err(e) => {
                        let d = Diagnostic::file_level(crate::shader::Severity::Error, e.to_string(), &user.name);
                        let _ = self.out.send(Reload::ShaderFailed { diagnostics: vec![d] });
                    }
                }
            }
            Err(diagnostics) => {
                let _ = self.out.send(Reload::ShaderFailed { diagnostics });
            }
        }
        false
    }

    fn changed(&mut self, path: &Path, bytes: &[u8]) -> bool {
        let h = hash(bytes);
        self.hashes.insert(key(path), h) != Some(h)
    }

    fn reload_mesh(&mut self, seen: Instant) -> bool {
        let Some(path) = self.inputs.mesh.clone() else {
            return false;
        };
        match Self::read_settled(&path, seen) {
            Ok(None) => true,
            Ok(Some(b)) => {
                if self.changed(&path, &b) {
                    let msg = match Mesh::load_with_normals(&path.to_string_lossy(), self.inputs.normals) {
                        Ok(mesh) => Reload::Mesh { mesh: Box::new(mesh) },
                        Err(e) => Reload::InputFailed {
                            message: format!("{e}; keeping the previous mesh"),
                        },
                    };
                    let _ = self.out.send(msg);
                }
                false
            }
            Err(m) => {
                let _ = self.out.send(Reload::InputFailed {
                    message: format!("{m}; keeping the previous mesh"),
                });
                false
            }
        }
    }

    fn reload_texture(&mut self, slot: usize, seen: Instant) -> bool {
        let Some(path) = self.inputs.textures[slot].clone() else {
            return false;
        };
        match Self::read_settled(&path, seen) {
            Ok(None) => true,
            Ok(Some(b)) => {
                if self.changed(&path, &b) {
                    let msg = match TextureData::load(&path.to_string_lossy()) {
                        Ok(data) => Reload::Texture {
                            slot,
                            data: Box::new(data),
                        },
                        Err(e) => Reload::InputFailed {
                            message: format!("{e}; keeping the previous tex{slot}"),
                        },
                    };
                    let _ = self.out.send(msg);
                }
                false
            }
            Err(m) => {
                let _ = self.out.send(Reload::InputFailed {
                    message: format!("{m}; keeping the previous tex{slot}"),
                });
                false
            }
        }
    }
}
