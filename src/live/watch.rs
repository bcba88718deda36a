//! Hot reload: notify watches the parent folders of every input (editors save by
//! writing a temporary file and renaming it), a worker thread debounces, skips saves
//! whose content did not change, validates, warms the new pipelines up on a device of
//! their own (see [`crate::raster::warm_up`]) and builds them on the window's. The main
//! loop only swaps in what succeeded. The same worker builds the hardware path's
//! pipelines when the window asks for them, so that no build ever runs on the frame
//! thread.
//!
//! What a user's folder does to a watch: an editor's rename-over, a truncate and a
//! write 30 ms apart, a folder deleted and made again by `git checkout`, a file
//! replaced by a symlink. The worker looks at every watched folder's identity (device
//! and inode) four times a second and watches it again when it changed; a symlinked
//! input is followed to its target's folder.
//!
//! Over 600 lines: the worker's state and its event loop stay together; the mesh and
//! texture reloads are in watch/inputs.rs, the warm-up in watch/warmup.rs.

use crate::raster::{HardwareBuildError, HardwarePipelines, PipelineBuilder, Raster, ShadingPipelines};
use crate::scene::texture::TextureData;
use crate::scene::Normals;
use crate::shader::{Diagnostic, Severity, ShadingModule, UserShader};
use crate::{Gpu, GpuError, Mesh};
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime};

/// How long the worker waits after the last file event before it reloads.
pub const DEBOUNCE: Duration = Duration::from_millis(30);
/// An empty or missing file is waited for this long after the last event on it (a
/// truncate-then-write or delete-then-recreate in progress) before it counts as an
/// error.
pub const SETTLE: Duration = Duration::from_millis(300);
/// How often the watched folders' identities are checked.
const RECHECK: Duration = Duration::from_millis(250);
/// Warm-ups running at once: one that never ends (a shader that takes minutes to
/// compile) keeps its thread, and a newer save gets another.
const MAX_WARMERS: usize = 3;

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
    /// A valid save is being built since then (None: no build is in progress any more);
    /// the last good shader stays on screen meanwhile.
    Building {
        since: Option<Instant>,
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
    /// A mesh or texture failed to load, or does not fit: keep the previous one.
    InputFailed {
        message: String,
    },
    /// Something about the watch itself (a folder watched again, a symlink followed).
    Notice {
        message: String,
    },
}

/// Called with the path just read, before it is validated: lets a test change the file
/// between the read and anything after it.
#[derive(Clone)]
pub struct ReadHook(pub Arc<dyn Fn(&Path) + Send + Sync>);

/// Wakes the frame loop (a window's event loop) when a reload event is waiting.
#[derive(Clone)]
pub struct Waker(pub Arc<dyn Fn() + Send + Sync>);

impl std::fmt::Debug for Waker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Waker")
    }
}

/// The worker's way to the frame loop: each reload event, then the wake-up.
struct Outbox {
    tx: Sender<Reload>,
    wake: Option<Waker>,
}

impl Outbox {
    fn send(&self, r: Reload) -> Result<(), mpsc::SendError<Reload>> {
        let sent = self.tx.send(r);
        if let Some(w) = &self.wake {
            (w.0)();
        }
        sent
    }
}

impl std::fmt::Debug for ReadHook {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ReadHook")
    }
}

/// What to watch.
#[derive(Clone, Debug, Default)]
pub struct Inputs {
    /// None: the embedded default shader (nothing to watch).
    pub shader: Option<PathBuf>,
    /// An OBJ or glTF file (built-ins are not watched).
    pub mesh: Option<PathBuf>,
    /// the other files the mesh was read from (a glTF's buffers and images)
    pub mesh_sources: Vec<PathBuf>,
    /// the vertex normals a reloaded mesh gets (as `--normals`)
    pub normals: Normals,
    pub textures: [Option<PathBuf>; 4],
    /// folders the shader's `#include`s may read besides its own (`--include-dir`)
    pub include_dirs: Vec<PathBuf>,
    /// called after each reload event is sent: wakes a window that sleeps until
    /// something happens
    pub waker: Option<Waker>,
    /// for tests: runs after the shader file is read
    pub after_read: Option<ReadHook>,
    /// the reload's optimisations (all on; `bench --ablation` turns each off)
    pub tuning: ReloadTuning,
}

/// The hot reload's optimisations, each measured with and without by `bench --ablation`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReloadTuning {
    /// keep the warm-up's renderer (and the rasterizer's own pipelines) between saves
    pub keep_warm_renderer: bool,
    /// build the window's pipelines while the warm-up runs (Vulkan)
    pub parallel_build: bool,
}

impl Default for ReloadTuning {
    fn default() -> ReloadTuning {
        ReloadTuning {
            keep_warm_renderer: true,
            parallel_build: true,
        }
    }
}

/// Why hot reload could not start.
#[derive(Debug, thiserror::Error)]
pub enum WatchError {
    #[error("cannot start the file watcher: {0}")]
    Watcher(#[from] notify::Error),
    #[error("cannot start the reload thread: {0}")]
    Thread(#[from] std::io::Error),
}

/// A validated shader on its way to the screen.
struct Candidate {
    version: u64,
    module: Box<ShadingModule>,
    written: Option<SystemTime>,
    seen: Instant,
}

/// How a warm-up ended.
enum Warmed {
    Done,
    /// no device of its own could be had: build on the window's device directly
    NoDevice(GpuError),
    Failed(GpuError),
}

/// What the worker receives: file events, build requests, and finished warm-ups.
enum Msg {
    File(notify::Result<notify::Event>),
    Hardware {
        user: UserShader,
        generation: u64,
    },
    Warmed {
        candidate: Candidate,
        outcome: Warmed,
        renderer: Option<Spare>,
        /// the window's pipelines, built while the warm-up ran (Vulkan)
        built: Option<Result<crate::raster::ShadingPipelines, GpuError>>,
        /// how long the warm-up took
        took: Duration,
    },
}

fn hash(bytes: &[u8]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    bytes.hash(&mut h);
    h.finish()
}

/// The state of a shader and its includes: (file key, bytes) in key order.
fn state_hash(mut files: Vec<(PathBuf, &[u8])>) -> u64 {
    use std::hash::{Hash, Hasher};
    files.sort_by(|a, b| a.0.cmp(&b.0));
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for (k, b) in files {
        k.hash(&mut h);
        b.hash(&mut h);
    }
    h.finish()
}

fn key(p: &Path) -> PathBuf {
    // the file may not exist right now (deleted mid-save): canonicalize its folder
    let name = p.file_name().map(PathBuf::from).unwrap_or_default();
    let dir = p
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::canonicalize(dir).unwrap_or_else(|_| absolute(dir)).join(name)
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// A folder's identity: it changes when the folder is deleted and made again.
fn identity(dir: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(dir).ok().map(|m| (m.dev(), m.ino()))
}

/// The running watcher; dropping it stops the worker.
pub struct HotReload {
    pub events: Receiver<Reload>,
    requests: Sender<Msg>,
    _stop: Sender<()>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Shader,
    Mesh,
    Texture(usize),
}

/// A reload waiting for its files to go quiet.
struct Pending {
    kind: Kind,
    /// the first event
    seen: Instant,
    /// the latest event: an empty file is waited for SETTLE from here
    last: Instant,
    due: Instant,
    /// the files' sizes and times when last looked at: a file still being written
    /// (a large one, in one long write) is waited for until they hold still
    stamp: Vec<Stamp>,
    /// the latest completed write or rename into place (a save that is done)
    completed: Option<Instant>,
}

/// A file's size and modification time.
type Stamp = Option<(u64, std::time::SystemTime)>;

struct Worker {
    inputs: Inputs,
    builder: PipelineBuilder,
    caps: naga::valid::Capabilities,
    out: Outbox,
    msgs: Sender<Msg>,
    watcher: notify::RecommendedWatcher,
    /// watched folders and their identity when watched (None: missing then)
    dirs: HashMap<PathBuf, Option<(u64, u64)>>,
    /// every input, by key, and what it is
    files: HashMap<PathBuf, Kind>,
    /// a symlinked input's target key → the input's key
    aliases: HashMap<PathBuf, PathBuf>,
    /// the shader's files (the root and the includes it used last)
    shader_files: HashSet<PathBuf>,
    /// the content last loaded, per mesh or texture file
    hashes: HashMap<PathBuf, u64>,
    /// the shader and includes as last validated successfully (None: revalidate)
    shader_state: Option<u64>,
    /// the latest valid shader save
    version: u64,
    warming: usize,
    /// the newest candidate waiting for a warm-up slot
    queued: Option<Candidate>,
    /// the renderer of a finished warm-up (its device and the rasterizer's pipelines), for the next
    spare: Option<Spare>,
    /// how long the last warm-up that finished took
    last_warm: Option<Duration>,
    pending: Vec<Pending>,
    /// the threads of warm-ups and builds running, by shader version (their ids)
    threads: Vec<(u64, Arc<Mutex<Vec<i64>>>)>,
    /// the newest valid save's version, as the threads see it
    newest: Arc<AtomicU64>,
}

mod folders;
mod inputs;
use inputs::read_input;
mod warmup;
use warmup::Spare;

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
        let out = Outbox {
            tx: out,
            wake: inputs.waker.clone(),
        };
        let mut w = Worker {
            inputs,
            builder,
            caps,
            out,
            msgs: msg_tx.clone(),
            watcher,
            dirs: HashMap::new(),
            files: HashMap::new(),
            aliases: HashMap::new(),
            shader_files: HashSet::new(),
            hashes: HashMap::new(),
            shader_state: None,
            version: 0,
            warming: 0,
            queued: None,
            spare: None,
            last_warm: None,
            pending: Vec::new(),
            threads: Vec::new(),
            newest: Arc::new(AtomicU64::new(0)),
        };
        if let Some(root) = w.inputs.shader.clone() {
            w.track(&root, Kind::Shader);
            w.shader_files.insert(key(&root));
        }
        for f in &shader_files {
            w.track(f, Kind::Shader);
            w.shader_files.insert(key(f));
        }
        let others: Vec<(PathBuf, Kind)> = w
            .inputs
            .mesh
            .iter()
            .map(|m| (m.clone(), Kind::Mesh))
            .chain((0..4).filter_map(|i| w.inputs.textures[i].clone().map(|t| (t, Kind::Texture(i)))))
            .collect();
        for p in w.inputs.mesh_sources.clone() {
            w.track(&p, Kind::Mesh);
        }
        for (p, kind) in others {
            w.track(&p, kind);
            if let Ok(b) = read_input(&p, kind) {
                w.hashes.insert(key(&p), hash(&w.state(&p, kind, &b)));
            }
        }
        if let Some(root) = w.inputs.shader.clone() {
            w.shader_state = read_input(&root, Kind::Shader).ok().map(|b| w.current_state(&root, &b));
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
}

impl Worker {
    fn say(&self, message: String) {
        let _ = self.out.send(Reload::Notice { message });
    }

    fn run(mut self, msgs: Receiver<Msg>, stop: Receiver<()>) {
        let mut next_check = Instant::now() + RECHECK;
        loop {
            if matches!(stop.try_recv(), Err(mpsc::TryRecvError::Disconnected)) {
                return;
            }
            let wake = self
                .pending
                .iter()
                .map(|p| p.due)
                .min()
                .unwrap_or(next_check)
                .min(next_check);
            match msgs.recv_timeout(wake.saturating_duration_since(Instant::now())) {
                Ok(Msg::Hardware { user, generation }) => {
                    let t0 = Instant::now();
                    let result = self.builder.compose_hardware(&user);
                    log::debug!("hardware path built in {:.1} ms", t0.elapsed().as_secs_f64() * 1e3);
                    let _ = self.out.send(Reload::Hardware { generation, result });
                }
                Ok(Msg::File(Ok(event))) => {
                    use notify::event::{AccessKind, AccessMode, ModifyKind, RenameMode};
                    use notify::EventKind;
                    // reading a file is an event too (an open, a close without a write);
                    // a close after a write, and a rename into place, end a save
                    let (paths, completed) = match event.kind {
                        EventKind::Access(AccessKind::Close(AccessMode::Write)) => (&event.paths[..], true),
                        EventKind::Access(_) => (&[][..], false),
                        EventKind::Modify(ModifyKind::Name(RenameMode::To)) => (&event.paths[..], true),
                        // a rename's two paths: the target is the one watched
                        EventKind::Modify(ModifyKind::Name(RenameMode::Both)) => (&event.paths[..], true),
                        _ => (&event.paths[..], false),
                    };
                    for p in paths {
                        let k = key(p);
                        let k = self.aliases.get(&k).cloned().unwrap_or(k);
                        if let Some(kind) = self.files.get(&k).copied() {
                            self.touch(kind, completed);
                        }
                    }
                }
                Ok(Msg::File(Err(e))) => log::warn!("file watcher: {e}"),
                Ok(Msg::Warmed {
                    candidate,
                    outcome,
                    renderer,
                    built,
                    took,
                }) => {
                    self.last_warm = Some(took);
                    self.warmed(candidate, outcome, renderer, built)
                }
                Err(RecvTimeoutError::Disconnected) => return,
                Err(RecvTimeoutError::Timeout) => {}
            }
            if Instant::now() >= next_check {
                self.recheck();
                next_check = Instant::now() + RECHECK;
            }
            let now = Instant::now();
            let (due, later): (Vec<_>, Vec<_>) = self.pending.drain(..).partition(|p| p.due <= now);
            self.pending = later;
            for mut p in due {
                // still being written: wait until the files hold still for a DEBOUNCE
                let stamp = self.stamp(p.kind);
                if stamp != p.stamp {
                    p.stamp = stamp;
                    p.due = now + DEBOUNCE;
                    self.pending.push(p);
                    continue;
                }
                let again = match p.kind {
                    Kind::Shader => self.reload_shader(&p),
                    Kind::Mesh => self.reload_mesh(&p),
                    Kind::Texture(i) => self.reload_texture(i, &p),
                };
                if again && !self.pending.iter().any(|q| q.kind == p.kind) {
                    self.pending.push(Pending {
                        due: now + Duration::from_millis(50),
                        ..p
                    });
                }
            }
        }
    }

    fn failed(&self, diagnostics: Vec<Diagnostic>) {
        let _ = self.out.send(Reload::ShaderFailed { diagnostics });
    }

    /// Returns true to be called again shortly (the file is mid-save).
    fn reload_shader(&mut self, p: &Pending) -> bool {
        let Some(root) = self.inputs.shader.clone() else {
            return false;
        };
        let bytes = match Self::read_settled(&root, p) {
            Ok(None) => return true,
            Ok(Some(b)) => b,
            Err(m) => {
                self.shader_state = None;
                self.failed(vec![Diagnostic::file_level(
                    Severity::Error,
                    m,
                    &root.display().to_string(),
                )]);
                return false;
            }
        };
        if let Some(hook) = &self.inputs.after_read {
            (hook.0)(&root);
        }
        if self.shader_state == Some(self.current_state(&root, &bytes)) {
            log::debug!("{}: saved without changes, not reloaded", root.display());
            return false;
        }
        let written = std::fs::metadata(&root).and_then(|m| m.modified()).ok();
        let user = match UserShader::from_bytes(&root.display().to_string(), &bytes) {
            Ok(u) => UserShader {
                include_dirs: self.inputs.include_dirs.clone(),
                ..u
            },
            Err(d) => {
                self.shader_state = None;
                self.failed(vec![d]);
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
        let module = match composed {
            Ok(m) => m,
            Err(diagnostics) => {
                // revalidated at the next event, whatever it holds
                self.shader_state = None;
                self.failed(diagnostics);
                return false;
            }
        };
        // the state is exactly the texts just validated; the includes this shader uses
        // now are the ones watched
        let files: Vec<(PathBuf, String)> = module
            .composition
            .files
            .iter()
            .filter(|f| module.composition.user_files().contains(&PathBuf::from(&f.name)))
            .map(|f| (key(Path::new(&f.name)), f.text.clone()))
            .collect();
        self.shader_files = files.iter().map(|(k, _)| k.clone()).collect();
        for f in module.composition.user_files() {
            self.track(&f, Kind::Shader);
        }
        self.shader_state = Some(state_hash(
            files.iter().map(|(k, t)| (k.clone(), t.as_bytes())).collect(),
        ));
        self.version += 1;
        self.lower_superseded();
        let candidate = Candidate {
            version: self.version,
            module: Box::new(module),
            written,
            seen: p.seen,
        };
        let _ = self.out.send(Reload::Building { since: Some(p.seen) });
        self.warm(candidate);
        false
    }
}
