//! Helpers shared by the GPU integration tests.
#![allow(dead_code)]

use glam::{Vec3, Vec4};
use rastertoy::raster::cpu::{clip_positions, Accumulate, CpuRaster};
use rastertoy::session::{Loaded, Session, SessionSpec};
use rastertoy::{Atomics, Camera, Cull, DrawOptions, Gpu, Mesh, Raster, UserShader, View};
use std::sync::{Arc, OnceLock};

/// Runs the built `rastertoy` in `dir` with `args` and `env` ([`rastertoy_command`]).
pub fn rastertoy_in(dir: &std::path::Path, args: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    let mut c = rastertoy_command(dir);
    c.args(args).envs(env.iter().copied());
    c.output().expect("run rastertoy")
}

/// The built `rastertoy` in `dir`, without the variables of the caller's environment
/// that would change what it does (blessing goldens, job arrays).
pub fn rastertoy_command(dir: &std::path::Path) -> std::process::Command {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_rastertoy"));
    c.current_dir(dir);
    for var in ["RASTERTOY_BLESS", "SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"] {
        c.env_remove(var);
    }
    c
}

/// [`rastertoy_in`] in the repository root.
pub fn rastertoy_root(args: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    rastertoy_in(std::path::Path::new(env!("CARGO_MANIFEST_DIR")), args, env)
}

/// An empty folder `area/name` under the tests' temporary folder.
pub fn fresh_dir(area: &str, name: &str) -> std::path::PathBuf {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(area)
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The test adapter. With no adapter the test is skipped, except under CI=true,
/// where it fails: a CI without a GPU path must not pass silently.
pub fn gpu() -> Option<Arc<Gpu>> {
    static GPU: OnceLock<Result<Arc<Gpu>, String>> = OnceLock::new();
    match GPU.get_or_init(|| Gpu::new().map(Arc::new).map_err(|e| e.to_string())) {
        Ok(g) => Some(g.clone()),
        Err(e) => {
            if std::env::var("CI").is_ok_and(|v| v == "true") {
                panic!("CI=true and no GPU adapter: {e}");
            }
            skip(&format!("no GPU adapter ({e})"));
            None
        }
    }
}

/// A GL adapter, for the 32-bit path; same skip rule.
pub fn gl_gpu() -> Option<Arc<Gpu>> {
    static GPU: OnceLock<Result<Arc<Gpu>, String>> = OnceLock::new();
    match GPU.get_or_init(|| {
        Gpu::with_backends(wgpu::Backends::GL)
            .map(Arc::new)
            .map_err(|e| e.to_string())
    }) {
        Ok(g) => Some(g.clone()),
        Err(e) => {
            if std::env::var("CI").is_ok_and(|v| v == "true") {
                panic!("CI=true and no GL adapter: {e}");
            }
            skip(&format!("no GL adapter ({e})"));
            None
        }
    }
}

/// The meshes of $RASTERTOY_MESH_CORPUS (every .obj below it), or None with a note.
pub fn corpus() -> Option<Vec<std::path::PathBuf>> {
    let Some(dir) = std::env::var_os("RASTERTOY_MESH_CORPUS") else {
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("CI=true but RASTERTOY_MESH_CORPUS is not set");
        }
        skip("RASTERTOY_MESH_CORPUS is not set (the public meshes: docs/meshes.md)");
        return None;
    };
    let mut out = Vec::new();
    let mut stack = vec![std::path::PathBuf::from(dir)];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", d.display()))
            .flatten()
        {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "obj") {
                out.push(p);
            }
        }
    }
    out.sort();
    assert!(!out.is_empty(), "RASTERTOY_MESH_CORPUS has no .obj files");
    Some(out)
}

pub struct Rendered {
    pub image: image::RgbaImage,
    pub visibility: Vec<[u32; 2]>,
}

/// A test's shader file (checked to compose, so that a typo fails here, plainly).
pub fn shader(src: &str) -> UserShader {
    let user = UserShader::new("test.wgsl", src);
    if let Err(d) = rastertoy::compose(&user, naga::valid::Capabilities::default()) {
        panic!("{}", rastertoy::shader::diagnostics::render_all(&d));
    }
    user
}

pub fn default_shader() -> UserShader {
    UserShader::default_shader()
}

pub fn atomics(atomics64: bool) -> Atomics {
    if atomics64 {
        Atomics::Bits64
    } else {
        Atomics::Bits32
    }
}

/// A session for `mesh` and `user` at `size`, through the path `render` takes (with the
/// hardware path's pipelines too when `hardware`).
pub fn session(
    gpu: &Arc<Gpu>,
    atomics64: bool,
    mesh: &Mesh,
    user: &UserShader,
    size: (u32, u32),
    hardware: bool,
) -> Session {
    let spec = SessionSpec {
        size,
        atomics: atomics(atomics64),
        raster: if hardware { Raster::Hardware } else { Raster::Compute },
        ..Default::default()
    };
    let loaded = Loaded {
        user: user.clone(),
        mesh: mesh.clone(),
        textures: vec![None; 4],
    };
    Session::from_loaded(gpu.clone(), &spec, loaded).unwrap_or_else(|e| panic!("session: {e}"))
}

/// Renders `mesh` with `camera` on `gpu`.
pub fn render(
    gpu: &Arc<Gpu>,
    atomics64: bool,
    mesh: &Mesh,
    camera: Camera,
    size: (u32, u32),
    opts: DrawOptions,
    user: &UserShader,
) -> Rendered {
    let mut s = session(gpu, atomics64, mesh, user, size, false);
    let frame = rastertoy::frame_for(mesh, camera, 0.0);
    s.renderer.render(&frame, &opts).expect("render");
    let image = s.renderer.read_rgba().expect("readback");
    let visibility = s.renderer.read_visibility().expect("visibility");
    assert!(gpu.take_uncaptured().is_empty(), "uncaptured GPU errors");
    Rendered { image, visibility }
}

/// The CPU reference of the same scene.
pub fn cpu_reference(mesh: &Mesh, camera: Camera, size: (u32, u32), cull: Cull, mode: Accumulate) -> CpuRaster {
    let aspect = size.0 as f32 / size.1 as f32;
    let vp = camera.proj(aspect) * camera.view();
    let clip = clip_positions(&mesh.positions, vp);
    let mut cpu = CpuRaster::new(size.0, size.1, cull, mode);
    cpu.draw(&clip, &mesh.indices);
    cpu
}

/// Ids from an image written with --view triangle-id.
pub fn ids_from_image(img: &image::RgbaImage) -> Vec<Option<u32>> {
    img.pixels()
        .map(|p| {
            let v = ((p[0] as u32) << 16) | ((p[1] as u32) << 8) | p[2] as u32;
            v.checked_sub(1)
        })
        .collect()
}

pub fn agreement(a: &[Option<u32>], b: &[Option<u32>]) -> f64 {
    assert_eq!(a.len(), b.len());
    let same = a.iter().zip(b).filter(|(x, y)| x == y).count();
    same as f64 / a.len() as f64
}

pub fn covered(ids: &[Option<u32>]) -> usize {
    ids.iter().filter(|i| i.is_some()).count()
}

pub fn camera(eye: Vec3, target: Vec3, near: f32, far: f32) -> Camera {
    Camera {
        eye,
        target,
        up: Vec3::Y,
        fov_y_deg: 45.0,
        near,
        far,
    }
}

/// A mesh from raw triangles (white, normals averaged).
pub fn mesh_from(positions: Vec<Vec3>, indices: Vec<[u32; 3]>) -> Mesh {
    let n = positions.len();
    let mut m = Mesh {
        positions,
        normals: vec![],
        uvs: vec![glam::Vec2::ZERO; n],
        colors: vec![Vec4::ONE; n],
        indices,
        normals_from_file: false,
        has_uv: false,
        ..Default::default()
    };
    let key: Vec<u32> = (0..n as u32).collect();
    m.average_face_normals(&key);
    m
}

/// Writes the actual image next to the test output when a comparison fails.
pub fn save_failure(name: &str, img: &image::RgbaImage) -> String {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("failures");
    let _ = std::fs::create_dir_all(&dir);
    let p = dir.join(format!("{name}.png"));
    let _ = img.save(&p);
    p.display().to_string()
}

pub fn ids_view() -> DrawOptions {
    DrawOptions {
        view: View::TriangleId,
        ..Default::default()
    }
}

/// How many entries differ, and the first few (index, a, b): for readable failures.
pub fn differences<T: PartialEq + Copy + std::fmt::Debug>(a: &[T], b: &[T]) -> (usize, Vec<(usize, T, T)>) {
    assert_eq!(a.len(), b.len(), "lengths differ");
    let diff: Vec<(usize, T, T)> = a
        .iter()
        .zip(b)
        .enumerate()
        .filter(|(_, (x, y))| x != y)
        .map(|(i, (x, y))| (i, *x, *y))
        .collect();
    let n = diff.len();
    (n, diff.into_iter().take(5).collect())
}

/// The tests of this binary that skipped, with why.
static SKIPPED: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());

/// Says, past the test harness's capture (which hides a passing test's output), that the
/// running test skips and why; the binary's skips are counted when it exits.
pub fn skip(why: &str) {
    use std::io::Write;
    let test = std::thread::current().name().unwrap_or("?").to_string();
    let line = format!("skipped: {test}: {why}");
    let _ = writeln!(std::io::stderr(), "{line}");
    let mut all = SKIPPED.lock().unwrap_or_else(|e| e.into_inner());
    if all.is_empty() {
        // SAFETY: registers a plain function that only writes to stderr
        unsafe { libc::atexit(summary) };
    }
    all.push(line);
}

extern "C" fn summary() {
    use std::io::Write;
    let all = SKIPPED.lock().unwrap_or_else(|e| e.into_inner());
    let _ = writeln!(
        std::io::stderr(),
        "{} skipped in this test binary (they passed without checking anything):",
        rastertoy::plural(all.len() as u64, "test")
    );
    for l in all.iter() {
        let _ = writeln!(std::io::stderr(), "  {l}");
    }
}

/// A `rastertoy render` command line, built flag by flag and run in the repository
/// root: `render_cmd(shader).size("40x30").frames("0-6").out(p).run()`.
#[derive(Clone, Debug, Default)]
pub struct RenderCmd {
    args: Vec<String>,
    env: Vec<(String, String)>,
}

/// `rastertoy render SHADER` (an empty `shader`: the embedded default).
pub fn render_cmd(shader: &str) -> RenderCmd {
    let mut args = vec!["render".to_string()];
    if !shader.is_empty() {
        args.push(shader.to_string());
    }
    RenderCmd { args, env: Vec::new() }
}

impl RenderCmd {
    /// More words on the command line.
    pub fn args(mut self, words: &[&str]) -> RenderCmd {
        self.args.extend(words.iter().map(|w| w.to_string()));
        self
    }

    pub fn size(self, size: &str) -> RenderCmd {
        self.args(&["--size", size])
    }

    pub fn frames(self, range: &str) -> RenderCmd {
        self.args(&["--frames", range])
    }

    pub fn fps(self, fps: &str) -> RenderCmd {
        self.args(&["--fps", fps])
    }

    pub fn out(self, path: impl AsRef<std::path::Path>) -> RenderCmd {
        let p = path.as_ref().to_string_lossy().to_string();
        self.args(&["-o", &p])
    }

    /// A variable of the run's environment.
    pub fn env(mut self, key: &str, value: &str) -> RenderCmd {
        self.env.push((key.to_string(), value.to_string()));
        self
    }

    /// Runs it to the end ([`rastertoy_root`]).
    pub fn run(&self) -> std::process::Output {
        let args: Vec<&str> = self.args.iter().map(String::as_str).collect();
        let env: Vec<(&str, &str)> = self.env.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
        rastertoy_root(&args, &env)
    }

    /// The command, to spawn (its output not captured).
    pub fn command(&self) -> std::process::Command {
        let mut c = rastertoy_command(std::path::Path::new(env!("CARGO_MANIFEST_DIR")));
        c.args(&self.args).envs(self.env.iter().map(|(k, v)| (k, v)));
        c
    }
}

/// A triangle at z = 0 far larger than the view, facing +z: every pixel of a camera
/// looking at the origin sees it.
pub fn screen_triangle() -> Mesh {
    Mesh {
        positions: vec![
            Vec3::new(-50.0, -50.0, 0.0),
            Vec3::new(50.0, -50.0, 0.0),
            Vec3::new(0.0, 50.0, 0.0),
        ],
        normals: vec![Vec3::Z; 3],
        uvs: vec![glam::Vec2::ZERO; 3],
        colors: vec![Vec4::ONE; 3],
        indices: vec![[0, 1, 2]],
        normals_from_file: true,
        has_uv: false,
        ..Default::default()
    }
}

/// A playground (the window's logic, no window) for `spec` on the shared device.
pub fn playground(spec: &SessionSpec) -> Option<rastertoy::live::Playground> {
    let gpu = gpu()?;
    let opts = rastertoy::live::RunOptions {
        spec: spec.clone(),
        ..Default::default()
    };
    Some(rastertoy::live::Playground::new(gpu, opts).unwrap_or_else(|e| panic!("{e}")))
}

/// A shader of the repository's playground/ folder.
pub fn playground_file(name: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("playground")
        .join(name)
}

/// `text` as live.wgsl in a new, empty folder `group/name` of the tests' temporary folder.
pub fn shader_in(group: &str, name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(group)
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("live.wgsl");
    std::fs::write(&file, text).unwrap();
    file
}

/// How much slower this machine is now than the one the tests' waits were written on
/// (at least 1): the best of three runs of a fixed integer loop, which took 57 ms there
/// (2 cores, release build), times `RASTERTOY_TEST_PATIENCE` when set. Waits for
/// something to happen scale by it, so that a test that passes here passes on a machine
/// several times slower, or more loaded.
pub fn slowness() -> f64 {
    static FACTOR: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
    *FACTOR.get_or_init(|| {
        let best = (0..3)
            .map(|_| {
                let t = std::time::Instant::now();
                let mut x = 1u64;
                for i in 0..50_000_000u64 {
                    x = x.wrapping_mul(6364136223846793005).wrapping_add(i ^ (x >> 29));
                }
                std::hint::black_box(x);
                t.elapsed().as_secs_f64()
            })
            .fold(f64::MAX, f64::min);
        let extra: f64 = std::env::var("RASTERTOY_TEST_PATIENCE")
            .ok()
            .and_then(|v| v.parse().ok())
            .filter(|f: &f64| f.is_finite() && *f > 0.0)
            .unwrap_or(1.0);
        let f = (best / 0.057).max(1.0) * extra;
        eprintln!("this machine is {f:.2}× as slow as the tests' own (waits scale by it)");
        f
    })
}

/// `d`, for this machine: [`slowness`] times as long.
pub fn patient(d: std::time::Duration) -> std::time::Duration {
    d.mul_f64(slowness())
}
