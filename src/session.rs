//! One session path: what a user asks for (a [`SessionSpec`]: shader, mesh, textures,
//! parameters, normals, size, camera, atomics, rasterizer and draw settings) opens a
//! [`Session`] — renderer, composed module, mesh, parameter values and camera. `render`,
//! the window, `bench` and the tests all start here.
//!
//! Over 600 lines, and whole: the spec, its loading and checks, and the session it
//! opens are one path that every command shares; splitting it would split that path.

use crate::gpu::{Atomics, Gpu, GpuError};
use crate::raster::poster::PosterPlan;
use crate::raster::{
    self, Cull, DrawOptions, HardwareBuildError, HardwarePipelines, Raster, Renderer, ShadingPipelines, View,
    Visibility,
};
pub use crate::raster::{panel_labels, panels};
use crate::scene::mesh::MeshError;
use crate::scene::texture::{TextureData, TextureError};
use crate::scene::{frame_lit, Camera, CameraSpec, Filter, Frame, LightSpace, Mesh, Normals};
use crate::shader::params::ParamError;
use crate::shader::{Diagnostics, ShadingModule, UserShader};
use std::path::PathBuf;
use std::sync::Arc;

/// `--visibility`: one algorithm, or both side by side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum VisibilityChoice {
    /// the z-buffer: the nearest fragment wins
    #[default]
    Zbuffer,
    /// the painter's algorithm: back to front by centroid depth, no depth test
    Painter,
    /// the painter's algorithm (left) beside the z-buffer (right)
    Both,
}

/// Everything a session is asked for.
#[derive(Clone, Debug)]
pub struct SessionSpec {
    /// None: the embedded `playground/default.wgsl`
    pub shader: Option<PathBuf>,
    /// an OBJ file or `builtin:…`
    pub mesh: String,
    pub normals: Normals,
    /// `--tex0..3` specs (None: the defaults)
    pub textures: [Option<String>; 4],
    /// `--set name=value`
    pub sets: Vec<String>,
    /// the output size (all panels together)
    pub size: (u32, u32),
    pub camera: CameraSpec,
    /// where the default lights are (`--light-space`)
    pub light_space: LightSpace,
    /// degrees a second the camera turns about its target (`--orbit`)
    pub orbit: f32,
    pub atomics: Atomics,
    pub raster: Raster,
    pub view: View,
    pub cull: Cull,
    pub visibility: VisibilityChoice,
    /// 0: full precision
    pub depth_bits: u32,
    pub filter: Filter,
    /// shader time of the first frame
    pub time: f32,
    /// `--panel`: one of the shader's `// @panels`, by name or number, alone
    pub panel: Option<String>,
    /// whether an image too large for one render is drawn in tiles (`render`)
    pub posters: Posters,
    /// clear the screen passes' buffers before every frame that is a multiple of this
    pub reset_every: Option<u32>,
    /// folders the shader's `#include`s may read besides its own (`--include-dir`)
    pub include_dirs: Vec<PathBuf>,
}

/// Images larger than one render: refused (the window scales instead), or drawn in
/// tiles, of at most the given size or the largest the adapter renders.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Posters {
    #[default]
    Off,
    /// tiles when the image does not fit, or is larger than the given tile
    Auto(Option<(u32, u32)>),
}

impl Default for SessionSpec {
    fn default() -> Self {
        SessionSpec {
            shader: None,
            mesh: "builtin:sphere".into(),
            normals: Normals::File,
            textures: Default::default(),
            sets: Vec::new(),
            size: (800, 600),
            camera: CameraSpec::default(),
            light_space: LightSpace::Camera,
            orbit: 0.0,
            atomics: Atomics::Auto,
            raster: Raster::Compute,
            view: View::Shaded,
            cull: Cull::None,
            visibility: VisibilityChoice::Zbuffer,
            depth_bits: 0,
            filter: Filter::Bilinear,
            time: 0.0,
            panel: None,
            posters: Posters::Off,
            reset_every: None,
            include_dirs: Vec::new(),
        }
    }
}

/// What can stop a session from opening.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    /// The shader does not compose or validate.
    #[error("{0}")]
    Shader(Diagnostics),
    #[error(transparent)]
    Mesh(#[from] MeshError),
    #[error(transparent)]
    Texture(#[from] TextureError),
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// Camera values that make no picture.
    #[error("{0}")]
    Camera(String),
    /// Options that do not go together, or do not fit the shader.
    #[error("{0}")]
    Options(String),
    /// `--panel` names none of the shader's panels.
    #[error(transparent)]
    Panel(#[from] crate::shader::panels::PanelError),
}

impl From<HardwareBuildError> for SessionError {
    fn from(e: HardwareBuildError) -> Self {
        match e {
            HardwareBuildError::Shader(d) => SessionError::Shader(Diagnostics(d)),
            HardwareBuildError::Gpu(g) => SessionError::Gpu(g),
        }
    }
}

impl SessionSpec {
    /// The draw settings of one panel.
    pub fn draw_options(&self) -> DrawOptions {
        DrawOptions {
            cull: self.cull,
            view: self.view,
            visibility: match self.visibility {
                VisibilityChoice::Painter => Visibility::Painter,
                _ => Visibility::ZBuffer,
            },
            depth_bits: self.depth_bits,
            raster: self.raster,
            ..Default::default()
        }
    }

    /// The panels side by side: one per `// @panels` name of the shader (or the one
    /// `--panel` picks), each twice with `--visibility both`.
    pub fn panels(&self, shader_panels: &[String]) -> Result<Vec<DrawOptions>, SessionError> {
        let only = self
            .panel
            .as_deref()
            .map(|c| crate::shader::panels::find_panel(shader_panels, c))
            .transpose()?;
        Ok(panels(
            self.draw_options(),
            self.visibility == VisibilityChoice::Both,
            shader_panels.len(),
            only,
        ))
    }

    /// The user's shader file, or the embedded default.
    pub fn user_shader(&self) -> Result<UserShader, SessionError> {
        match &self.shader {
            Some(p) => UserShader::load(p)
                .map(|u| UserShader {
                    include_dirs: self.include_dirs.clone(),
                    ..u
                })
                .map_err(|d| SessionError::Shader(d.into())),
            None => Ok(UserShader::default_shader()),
        }
    }

    /// Reads every input that needs no GPU (so that a bad path fails before a device
    /// opens).
    pub fn load(&self) -> Result<Loaded, SessionError> {
        let user = self.user_shader()?;
        let mut mesh = Mesh::load_with_normals(&self.mesh, self.normals)?;
        say_once(&mesh.notes);
        let mut textures = self
            .textures
            .iter()
            .map(|t| t.as_deref().map(TextureData::load).transpose())
            .collect::<Result<Vec<_>, _>>()?;
        // a glTF's base-colour texture is tex0, unless --tex0 gives one
        if let Some(t) = mesh.texture.take() {
            if textures[0].is_none() {
                textures[0] = Some(t);
            }
        }
        Ok(Loaded { user, mesh, textures })
    }
}

impl SessionSpec {
    /// What `render` refuses of the scene before it renders, without a device: the mesh
    /// and textures load, the camera makes a picture, the time is finite (`check` asks
    /// this of a shader file's `// rastertoy:` lines).
    pub fn check_scene(&self) -> Result<(), SessionError> {
        let scene = SessionSpec {
            shader: None,
            ..self.clone()
        };
        let loaded = scene.load()?;
        let camera = self
            .camera
            .resolve(&loaded.mesh, self.size.0 as f32 / self.size.1.max(1) as f32);
        check_camera(&camera)?;
        if !self.time.is_finite() {
            return Err(SessionError::Options(format!(
                "--time must be a finite number of seconds, not {}",
                self.time
            )));
        }
        Ok(())
    }
}

/// The shader time of frame `index` of a sequence at `fps` starting at `time`.
pub fn frame_time(time: f32, index: u32, fps: f32) -> f32 {
    time + index as f32 / fps
}

/// Says each of `notes` (a mesh's: what of the file is not drawn) on stderr, once a
/// process: a test suite opens the same mesh for many cases.
fn say_once(notes: &[String]) {
    static SAID: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());
    let mut said = SAID.lock().unwrap_or_else(|e| e.into_inner());
    for n in notes {
        if !said.contains(n) {
            eprintln!("note: {n}");
            said.push(n.clone());
        }
    }
}

/// A session's inputs, read from disk.
pub struct Loaded {
    pub user: UserShader,
    pub mesh: Mesh,
    /// the textures given (None: the slot keeps its default)
    pub textures: Vec<Option<TextureData>>,
}

/// An open session.
pub struct Session {
    pub spec: SessionSpec,
    pub renderer: Renderer,
    pub user: UserShader,
    pub module: ShadingModule,
    pub mesh: Mesh,
    /// the `// @param` values in use (defaults, then `--set`)
    pub params: Vec<[f32; 4]>,
    /// the camera of the first frame, for one panel's aspect
    pub camera: Camera,
    /// a poster drawn in pieces (`render_image` puts them together)
    pub poster: Option<PosterPlan>,
}

impl Session {
    /// Opens a session on `gpu`.
    pub fn open(gpu: Arc<Gpu>, spec: &SessionSpec) -> Result<Session, SessionError> {
        let loaded = spec.load()?;
        Session::from_loaded(gpu, spec, loaded)
    }

    /// Opens a session from inputs read with [`SessionSpec::load`].
    pub fn from_loaded(gpu: Arc<Gpu>, spec: &SessionSpec, loaded: Loaded) -> Result<Session, SessionError> {
        Session::from_loaded_cached(gpu, spec, loaded, None)
    }

    /// As [`Session::from_loaded`], taking a renderer and the shader's pipelines from
    /// `cache` when it has them (give the renderer back with [`PipelineCache::give_back`]).
    pub fn from_loaded_cached(
        gpu: Arc<Gpu>,
        spec: &SessionSpec,
        loaded: Loaded,
        mut cache: Option<&mut PipelineCache>,
    ) -> Result<Session, SessionError> {
        let Loaded { user, mesh, textures } = loaded;
        let caps = crate::shader::capabilities(gpu.device.features());
        let module = raster::compose(&user, caps, Raster::Compute).map_err(|d| SessionError::Shader(d.into()))?;
        // the scene, before any GPU work: one panel's size, the camera, the time
        let panels = spec.panels(&module.panels)?;
        let pane = (spec.size.0 / panels.len().max(1) as u32, spec.size.1);
        if pane.0 == 0 {
            return Err(GpuError::Unsupported(format!(
                "{} panels side by side need an image at least {} pixels wide",
                panels.len(),
                panels.len()
            ))
            .into());
        }
        let poster = poster_plan(&gpu, spec, pane, panels.len())?;
        let camera = spec.camera.resolve(&mesh, pane.0 as f32 / pane.1 as f32);
        check_camera(&camera)?;
        if !spec.orbit.is_finite() {
            return Err(SessionError::Options(format!(
                "--orbit is the camera's turn in degrees a second, a finite number: not {}",
                spec.orbit
            )));
        }
        if !spec.time.is_finite() {
            return Err(SessionError::Options(format!(
                "--time must be a finite number of seconds, not {}",
                spec.time
            )));
        }
        if spec.raster == Raster::Hardware {
            raster::check_hardware_options(&spec.draw_options())?;
        }
        let mut renderer = match cache.as_deref_mut() {
            Some(c) => c.renderer(&gpu, spec.atomics)?,
            None => Renderer::new(gpu, spec.atomics)?,
        };
        match cache.as_deref_mut() {
            Some(c) => c.install(&mut renderer, &module, &user, spec.raster)?,
            None => {
                renderer.set_shader(&module)?;
                if spec.raster == Raster::Hardware {
                    let hw = renderer.pipeline_builder().compose_hardware(&user)?;
                    renderer.install_hardware(Some(hw));
                }
            }
        }
        for (slot, t) in textures.iter().enumerate() {
            if let Some(t) = t {
                renderer.set_texture(slot, t)?;
            }
        }
        let mut params = module.params.defaults();
        for s in &spec.sets {
            module.params.set(&mut params, s)?;
        }
        renderer.set_param_bytes(&module.params.bytes(&params))?;
        renderer.set_mesh(&mesh)?;
        renderer.set_panel_normals(&mesh, &module.panel_normals)?;
        match &poster {
            Some(plan) => renderer.resize(plan.piece.0, plan.piece.1)?,
            None => renderer.resize(spec.size.0, spec.size.1)?,
        }
        Ok(Session {
            spec: spec.clone(),
            renderer,
            user,
            module,
            mesh,
            params,
            camera,
            poster,
        })
    }

    /// Frame `index` of a sequence at `fps` (time = spec.time + index / fps).
    pub fn frame(&self, index: u32, fps: f32) -> Frame {
        let time = frame_time(self.spec.time, index, fps);
        let camera = self.camera.orbited(self.spec.orbit * time);
        let mut frame = frame_lit(&self.mesh, camera, time, self.spec.light_space);
        frame.frame = index;
        frame.delta = if index == 0 { 0.0 } else { 1.0 / fps };
        frame.filter = self.spec.filter;
        frame
    }

    /// Gives the panels the normals of the shader's `// @panel-normals` (after a new
    /// shader or mesh): see [`Renderer::set_panel_normals`].
    pub fn apply_panel_normals(&mut self) -> Result<(), GpuError> {
        self.renderer.set_panel_normals(&self.mesh, &self.module.panel_normals)
    }

    /// How a poster is tiled, in words; None: one render.
    pub fn poster_plan(&self) -> Option<String> {
        self.poster.as_ref().filter(|p| p.count() > 1).map(|p| p.describe())
    }

    /// Renders `frame` (every panel) into the renderer's output.
    pub fn render(&mut self, frame: &Frame) -> Result<(), GpuError> {
        if self.poster.is_some() {
            return Err(GpuError::Unsupported(
                "a poster in tiles is put together in memory: use render_image".into(),
            ));
        }
        let panels = self
            .spec
            .panels(&self.module.panels)
            .map_err(|e| GpuError::Unsupported(e.to_string()))?;
        self.renderer.render_panels(frame, &panels)
    }

    /// The session's renderer, for [`PipelineCache::give_back`].
    pub fn into_renderer(self) -> Renderer {
        self.renderer
    }

    /// Renders `frame` and starts reading it back, without waiting: a sequence renders
    /// frame f+1 while frame f is read back and encoded. Not for posters in tiles.
    pub fn start_image(&mut self, frame: &Frame) -> Result<crate::gpu::PendingRead, GpuError> {
        self.render(frame)?;
        let output = self.renderer.output().ok_or(GpuError::NotReady("no frame rendered"))?;
        self.renderer.gpu().start_texture_read(output)
    }

    /// Renders `frame` and reads it back (a poster tile by tile).
    pub fn render_image(&mut self, frame: &Frame) -> Result<image::RgbaImage, GpuError> {
        if let Some(plan) = self.poster {
            let panels = self
                .spec
                .panels(&self.module.panels)
                .map_err(|e| GpuError::Unsupported(e.to_string()))?;
            return raster::poster::render_in_pieces(&mut self.renderer, frame, &panels[0], &plan);
        }
        self.render(frame)?;
        self.renderer.read_rgba()
    }
}

/// Whether an image of one panel of `pane` pixels renders at once, or in tiles (a
/// poster): Err when neither can be, with why.
fn poster_plan(
    gpu: &Gpu,
    spec: &SessionSpec,
    pane: (u32, u32),
    panels: usize,
) -> Result<Option<PosterPlan>, SessionError> {
    let limits = gpu.device.limits();
    let whole = raster::target_fits(&limits, pane.0, pane.1);
    let Posters::Auto(max) = spec.posters else {
        return whole.map(|()| None).map_err(Into::into);
    };
    let piece = max.unwrap_or_else(|| PosterPlan::largest_piece(&limits));
    if (whole.is_ok() && max.is_none()) || (pane.0 <= piece.0 && pane.1 <= piece.1 && whole.is_ok()) {
        return Ok(None);
    }
    let (w, h) = spec.size;
    let why = match max {
        Some((tw, th)) => format!("{w}×{h} is larger than --tile-size {tw}x{th}"),
        None => format!("{w}×{h} is past one render on this adapter"),
    };
    if panels > 1 {
        return Err(SessionError::Options(format!(
            "{why}, and a poster in tiles draws one panel: pick one with --panel (the shader has {panels} side by \
             side), or a smaller --size"
        )));
    }
    if spec.raster == Raster::Hardware {
        return Err(SessionError::Options(format!(
            "{why}, and the hardware path draws whole images only: use --raster compute for posters"
        )));
    }
    let plan = PosterPlan::new(pane, piece);
    raster::target_fits(&limits, plan.piece.0, plan.piece.1)
        .map_err(|e| SessionError::Options(format!("a tile of {}×{} does not fit: {e}", plan.piece.0, plan.piece.1)))?;
    // the image, the one before it being written, and an encoding
    let needed = plan.image_bytes() * 3;
    crate::memory::check(
        &format!("a {w}×{h} poster (the image, the one before it being written, and an encoding)"),
        needed,
        1.0,
    )
    .map_err(SessionError::Options)?;
    Ok(Some(plan))
}

/// What one process keeps between sessions (`rastertoy test`, [`crate::testing`]):
/// idle renderers, one per visibility path, and the pipelines of the composed shaders
/// used last, keyed by their composed source, so that ten cases of one shader build its
/// pipelines once. At most [`PipelineCache::CAPACITY`] shaders' pipelines are kept (about
/// 3.4 MB each on lavapipe): a suite of a thousand shaders keeps the last ones.
#[derive(Default)]
pub struct PipelineCache {
    /// (64-bit atomics in use, an idle renderer)
    renderers: Vec<(bool, Renderer)>,
    /// keyed by (the renderer's 64-bit atomics, composed source): pipelines belong to
    /// the layouts of the renderer that built them
    shading: Recent<ShadingPipelines>,
    hardware: Recent<HardwarePipelines>,
    /// the most shaders kept (0: [`PipelineCache::CAPACITY`])
    pub capacity: usize,
    /// the device all of it belongs to
    device: Option<Arc<Gpu>>,
    /// pipelines built, and pipelines found already built
    pub builds: usize,
    pub hits: usize,
}

impl PipelineCache {
    /// An idle renderer for `atomics` on `gpu` (its textures back to the built-ins), or a new one.
    fn renderer(&mut self, gpu: &Arc<Gpu>, atomics: Atomics) -> Result<Renderer, GpuError> {
        // pipelines belong to one device: another device starts afresh
        if self.device.as_ref().is_some_and(|d| !Arc::ptr_eq(d, gpu)) {
            self.renderers.clear();
            self.shading.clear();
            self.hardware.clear();
        }
        self.device = Some(gpu.clone());
        let wide = gpu.atomics(atomics)?;
        match self
            .renderers
            .iter()
            .position(|(w, r)| *w == wide && Arc::ptr_eq(r.gpu(), gpu))
        {
            Some(i) => {
                let (_, mut r) = self.renderers.swap_remove(i);
                r.reset_textures();
                r.reset_passes();
                Ok(r)
            }
            None => Renderer::new(gpu.clone(), atomics),
        }
    }

    /// Installs the pipelines of `module` (and of the hardware path when `raster` is it),
    /// built once per composed source.
    fn install(
        &mut self,
        renderer: &mut Renderer,
        module: &ShadingModule,
        user: &UserShader,
        raster: Raster,
    ) -> Result<(), SessionError> {
        let key = (renderer.atomics64(), module.composition.source.clone());
        let capacity = self.capacity();
        let counts = (&mut self.builds, &mut self.hits);
        let builder = renderer.pipeline_builder();
        let shading = self
            .shading
            .get_or_build(&key, capacity, counts, || builder.build(module))?;
        renderer.install_shader(shading);
        renderer.set_param_bytes(&module.params.bytes(&module.params.defaults()))?;
        let hardware = if raster == Raster::Hardware {
            let counts = (&mut self.builds, &mut self.hits);
            Some(
                self.hardware
                    .get_or_build(&key, capacity, counts, || builder.compose_hardware(user))?,
            )
        } else {
            None
        };
        renderer.install_hardware(hardware);
        Ok(())
    }

    /// The most shaders whose pipelines are kept, unless `capacity` says otherwise.
    pub const CAPACITY: usize = 32;

    fn capacity(&self) -> usize {
        if self.capacity == 0 {
            Self::CAPACITY
        } else {
            self.capacity
        }
    }

    /// How many shaders' pipelines are kept now (compute and hardware path).
    pub fn kept(&self) -> usize {
        self.shading.len() + self.hardware.len()
    }

    /// Keeps `renderer` for the next session.
    pub fn give_back(&mut self, renderer: Renderer) {
        let wide = renderer.atomics64();
        if !self.renderers.iter().any(|(w, _)| *w == wide) {
            self.renderers.push((wide, renderer));
        }
    }
}

/// The values of the keys used last, the most recent at the end.
struct Recent<T>(Vec<((bool, String), T)>);

impl<T> Default for Recent<T> {
    fn default() -> Self {
        Recent(Vec::new())
    }
}

impl<T: Clone> Recent<T> {
    /// `key`'s value, or what `build` makes (kept, the oldest past `capacity` dropped),
    /// counting builds and hits.
    fn get_or_build<E>(
        &mut self,
        key: &(bool, String),
        capacity: usize,
        (builds, hits): (&mut usize, &mut usize),
        build: impl FnOnce() -> Result<T, E>,
    ) -> Result<T, E> {
        if let Some(i) = self.0.iter().position(|(k, _)| k == key) {
            *hits += 1;
            let entry = self.0.remove(i);
            let value = entry.1.clone();
            self.0.push(entry);
            return Ok(value);
        }
        *builds += 1;
        let value = build()?;
        self.0.push((key.clone(), value.clone()));
        let excess = self.0.len().saturating_sub(capacity.max(1));
        self.0.drain(..excess);
        Ok(value)
    }

    fn clear(&mut self) {
        self.0.clear();
    }

    fn len(&self) -> usize {
        self.0.len()
    }
}

/// Near and far planes that make a picture.
pub fn check_camera(camera: &Camera) -> Result<(), SessionError> {
    let bad = |m: String| Err(SessionError::Camera(m));
    if !(camera.near > 0.0 && camera.far > camera.near && camera.far.is_finite()) {
        return bad(format!(
            "--near and --far need 0 < near < far, both finite: got near {} and far {}",
            camera.near, camera.far
        ));
    }
    if !(camera.fov_y_deg > 0.0 && camera.fov_y_deg < 180.0) {
        return bad(format!(
            "--fov is the vertical field of view in degrees, between 0 and 180 (both excluded): got {}",
            camera.fov_y_deg
        ));
    }
    let view = camera.target - camera.eye;
    if !(view.length() > 1e-6 * camera.eye.length().max(1.0)) {
        return bad(format!(
            "--eye and --target are the same point ({}): the camera has no direction to look in",
            camera.eye
        ));
    }
    let up = camera.up.normalize_or_zero();
    if up == glam::Vec3::ZERO || up.cross(view.normalize()).length() < 1e-4 {
        return bad(format!(
            "--up {} is parallel to the view direction {} (from --eye to --target): pick an up that is not",
            camera.up,
            view.normalize()
        ));
    }
    Ok(())
}
