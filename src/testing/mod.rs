//! Render tests of your own shaders: render a case headless, compare it with its golden
//! image, explain a failure (numbers, a diff image, hints), and re-bless on purpose.
//! `rastertoy test` runs a folder of them; the same [`Runner`] and [`assert_golden`]
//! work inside your own `cargo test`:
//!
//! ```no_run
//! use rastertoy::testing::{assert_golden, Case};
//!
//! // renders shaders/phong.wgsl (with its `// rastertoy:` lines, then these
//! // arguments) and compares it with shaders/golden/phong.png, exactly;
//! // RASTERTOY_BLESS=1 cargo test writes the golden
//! assert_golden(&Case::new("phong", "shaders/phong.wgsl").args(["--size", "128x128"]));
//! ```
//!
//! A failure leaves `<name>.actual.png`, `<name>.diff.png` and `<name>.expected.png` in
//! the output folder (beside `golden/`: `.rastertoy-test/`, or `RASTERTOY_TEST_OUT`).
//!
//! Over 600 lines, and whole: the runner, its comparison and its explanation of a failure
//! are one public API (the suite's discovery is in suite.rs, its report in report.rs).

pub mod compare;
pub mod report;
pub mod suite;

pub use compare::{Comparison, Tolerance};

use crate::session::PipelineCache;
use crate::{Gpu, GpuError, Session, SessionError};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// Why a case could not be run, or a run begun.
#[derive(Debug, thiserror::Error)]
pub enum TestError {
    /// The case's shader file could not be read.
    #[error(transparent)]
    Shader(#[from] crate::input::ReadError),
    /// A `// rastertoy:` line of the shader is refused.
    #[error(transparent)]
    FileOption(#[from] crate::args::FileOptionError),
    /// The case's arguments are not render's scene flags.
    #[error("the arguments of case {case:?}: {source}")]
    Arguments { case: String, source: ArgsError },
    /// The session did not open, or the frame did not render.
    #[error(transparent)]
    Session(#[from] SessionError),
    /// No adapter to render on.
    #[error("no adapter for render tests: {0}")]
    NoAdapter(GpuError),
    /// `RASTERTOY_BLESS` is not one of its values.
    #[error("RASTERTOY_BLESS={0:?}: use 1 (write the missing and failing goldens) or all (rewrite every golden)")]
    Bless(String),
    /// A golden or a failure file could not be written.
    #[error(transparent)]
    Write(#[from] crate::input::WriteError),
    /// A folder for them could not be made.
    #[error("{}: {source}", path.display())]
    Folder { path: PathBuf, source: std::io::Error },
    /// A folder on the way is a symbolic link, which may lead out of the suite.
    #[error(
        "{} is a symbolic link on the way to {}: rastertoy test writes and deletes goldens and failure files \
         only through real folders of the suite",
        link.display(),
        path.display()
    )]
    Link { link: PathBuf, path: PathBuf },
}

impl From<GpuError> for TestError {
    fn from(e: GpuError) -> Self {
        TestError::Session(e.into())
    }
}

/// Words that are not render's scene flags: clap's first line, naming the flag.
#[derive(Debug, thiserror::Error)]
#[error("{first} (a case's arguments are render's scene flags: {})", crate::args::FILE_OPTIONS.join(" "))]
pub struct ArgsError {
    pub first: String,
    pub source: clap::Error,
}

/// Whether `path` lies under `root` through folders that are not symbolic links: a
/// link in a suite's golden or output folder would have `--bless` write, and a passing
/// case delete, outside the suite.
fn through_no_link(root: &Path, path: &Path) -> Result<(), TestError> {
    let rel = path.strip_prefix(root).unwrap_or(path);
    let mut at = root.to_path_buf();
    let folders = rel.parent().map(|p| p.components().count()).unwrap_or(0);
    for c in rel.components().take(folders) {
        at.push(c);
        if std::fs::symlink_metadata(&at).is_ok_and(|m| m.file_type().is_symlink()) {
            return Err(TestError::Link {
                link: at,
                path: path.to_path_buf(),
            });
        }
    }
    Ok(())
}

fn make_folder(path: &Path) -> Result<(), TestError> {
    std::fs::create_dir_all(path).map_err(|source| TestError::Folder {
        path: path.to_path_buf(),
        source,
    })
}

/// Tolerance settings that replace some of another's (a manifest's defaults, a case's,
/// an adapter's, the command line's).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TolerancePatch {
    pub channel: Option<u8>,
    pub max_pixels: Option<u64>,
    pub flip_mean: Option<f32>,
    pub flip_percentile: Option<(f32, f32)>,
}

impl TolerancePatch {
    /// `base` with this patch's settings in place of its own.
    pub fn over(&self, base: Tolerance) -> Tolerance {
        Tolerance {
            channel: self.channel.unwrap_or(base.channel),
            max_pixels: self.max_pixels.unwrap_or(base.max_pixels),
            flip_mean: self.flip_mean.or(base.flip_mean),
            flip_percentile: self.flip_percentile.or(base.flip_percentile),
        }
    }
}

/// A wider (or narrower) tolerance on the adapters whose name contains `contains`
/// (case-insensitive): lavapipe beside a real GPU.
#[derive(Clone, Debug, PartialEq)]
pub struct AdapterRule {
    pub contains: String,
    pub patch: TolerancePatch,
}

/// One render test: a shader, its arguments, its golden and its tolerance.
#[derive(Clone, Debug)]
pub struct Case {
    /// names the golden (`golden/<name>.png`) and the failure files
    pub name: String,
    pub shader: PathBuf,
    /// `render`'s scene flags, after the shader's own `// rastertoy:` lines
    pub args: Vec<String>,
    pub golden: PathBuf,
    pub tolerance: Tolerance,
    /// applied in order over `tolerance` on matching adapters
    pub adapters: Vec<AdapterRule>,
    /// where the case was declared ("rastertoy-test.toml:12:8"), for messages
    pub origin: Option<String>,
    /// folders the shader's `#include`s may read besides its own (a suite's folder:
    /// `rastertoy test DIR` names it)
    pub include_dirs: Vec<PathBuf>,
}

impl Case {
    /// A case of `shader`, exact, with its golden at `golden/<name>.png` beside the shader.
    pub fn new(name: impl Into<String>, shader: impl AsRef<Path>) -> Case {
        let name = name.into();
        let shader = shader.as_ref().to_path_buf();
        let golden = shader
            .parent()
            .unwrap_or(Path::new(""))
            .join(suite::GOLDEN_DIR)
            .join(format!("{name}.png"));
        Case {
            name,
            shader,
            args: Vec::new(),
            golden,
            tolerance: Tolerance::EXACT,
            adapters: Vec::new(),
            origin: None,
            include_dirs: Vec::new(),
        }
    }

    /// Adds `render` flags (`--mesh`, `--eye`, `--size`, `--set`, …).
    pub fn args<I: IntoIterator<Item = S>, S: Into<String>>(mut self, args: I) -> Case {
        self.args.extend(args.into_iter().map(Into::into));
        self
    }

    /// The golden image's path.
    pub fn golden(mut self, path: impl AsRef<Path>) -> Case {
        self.golden = path.as_ref().to_path_buf();
        self
    }

    pub fn tolerance(mut self, tolerance: Tolerance) -> Case {
        self.tolerance = tolerance;
        self
    }

    /// `patch` over the tolerance on adapters whose name contains `contains`.
    pub fn on_adapter(mut self, contains: &str, patch: TolerancePatch) -> Case {
        self.adapters.push(AdapterRule {
            contains: contains.into(),
            patch,
        });
        self
    }

    /// The tolerance on the adapter called `adapter`.
    pub fn tolerance_on(&self, adapter: &str) -> Tolerance {
        let adapter = adapter.to_lowercase();
        self.adapters
            .iter()
            .filter(|r| adapter.contains(&r.contains.to_lowercase()))
            .fold(self.tolerance, |t, r| r.patch.over(t))
    }

    /// The folder the case's goldens live in (the golden path less the name).
    pub fn golden_root(&self) -> PathBuf {
        let mut root = self.golden.clone();
        for _ in self.name.split('/') {
            root.pop();
        }
        root
    }
}

/// `--bless`: which goldens a run writes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Bless {
    /// compare only
    #[default]
    None,
    /// the missing and failing ones
    Failing,
    /// every case's
    All,
}

impl Bless {
    /// `RASTERTOY_BLESS`: unset, empty or 0 compares; 1 (or `failing`) blesses the missing
    /// and failing; `all` rewrites every golden.
    pub fn from_env() -> Result<Bless, TestError> {
        match std::env::var("RASTERTOY_BLESS").as_deref() {
            Err(_) | Ok("") | Ok("0") => Ok(Bless::None),
            Ok("1") | Ok("failing") => Ok(Bless::Failing),
            Ok("all") => Ok(Bless::All),
            Ok(other) => Err(TestError::Bless(other.to_string())),
        }
    }
}

/// Why a case failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Failure {
    /// no golden yet
    Missing,
    /// the golden is not a readable image
    Corrupt,
    /// the golden and the render differ in size
    Size,
    /// past the tolerance
    Differs,
    /// the case did not render (a shader error, a missing mesh, bad arguments)
    Render,
}

/// What became of a case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Passed,
    Failed(Failure),
    /// its golden was written; `Some` says why it would have failed
    Blessed(Option<Failure>),
}

/// One case's result.
#[derive(Clone, Debug)]
pub struct CaseResult {
    pub name: String,
    pub shader: PathBuf,
    pub golden: PathBuf,
    pub verdict: Verdict,
    /// what happened, in sentences (empty when it passed)
    pub message: String,
    /// the tolerance that judged it on this adapter
    pub tolerance: Tolerance,
    pub comparison: Option<Comparison>,
    /// the failure files written: (expected, actual, diff), each when there is one
    pub expected_file: Option<PathBuf>,
    pub actual_file: Option<PathBuf>,
    pub diff_file: Option<PathBuf>,
    /// the command that would accept this render as the golden
    pub bless_command: String,
    pub seconds: f64,
}

impl CaseResult {
    pub fn failed(&self) -> bool {
        matches!(self.verdict, Verdict::Failed(_))
    }
}

/// The adapter a run used, as the report names it.
#[derive(Clone, Debug, Default)]
pub struct AdapterSummary {
    pub name: String,
    pub driver: String,
    pub backend: String,
}

/// Runs cases on one device, building each composed shader's pipelines once.
pub struct Runner {
    gpu: Arc<Gpu>,
    cache: PipelineCache,
    /// where failure files go
    pub out: PathBuf,
    pub bless: Bless,
    /// settings that hold for every case (the command line's `--tolerance`, …)
    pub overrides: TolerancePatch,
    /// the bless command of a case, for messages
    pub bless_command: Box<dyn Fn(&Case) -> String + Send>,
}

impl Runner {
    /// Opens the adapter (`WGPU_BACKEND`, `WGPU_ADAPTER_NAME` pick it).
    pub fn new(out: impl AsRef<Path>) -> Result<Runner, GpuError> {
        Ok(Runner::with_gpu(Arc::new(Gpu::new()?), out))
    }

    pub fn with_gpu(gpu: Arc<Gpu>, out: impl AsRef<Path>) -> Runner {
        Runner {
            gpu,
            cache: PipelineCache::default(),
            out: out.as_ref().to_path_buf(),
            bless: Bless::None,
            overrides: TolerancePatch::default(),
            bless_command: Box::new(|c: &Case| {
                format!("RASTERTOY_BLESS=1 cargo test   # writes {}", c.golden.display())
            }),
        }
    }

    pub fn adapter(&self) -> AdapterSummary {
        let i = &self.gpu.info;
        AdapterSummary {
            name: i.name.clone(),
            driver: format!("{} {}", i.driver, i.driver_info).trim().to_string(),
            backend: format!("{:?}", i.backend),
        }
    }

    /// (pipelines built, pipelines reused) so far.
    pub fn cache_counts(&self) -> (usize, usize) {
        (self.cache.builds, self.cache.hits)
    }

    /// Keeps at most `n` shaders' pipelines ([`PipelineCache::CAPACITY`] unless set).
    pub fn set_cache_capacity(&mut self, n: usize) {
        self.cache.capacity = n;
    }

    /// How many shaders' pipelines are kept now.
    pub fn cache_kept(&self) -> usize {
        self.cache.kept()
    }

    /// Renders `case` as `rastertoy render` would (frame 0).
    pub fn render(&mut self, case: &Case) -> Result<image::RgbaImage, TestError> {
        let spec = case_spec(case)?;
        let loaded = spec.load()?;
        let mut session = Session::from_loaded_cached(self.gpu.clone(), &spec, loaded, Some(&mut self.cache))?;
        let image = session.render_image(&session.frame(0, 30.0));
        self.cache.give_back(session.into_renderer());
        Ok(image?)
    }

    /// Runs `case`: render, compare, bless if asked, and write the failure files.
    pub fn run(&mut self, case: &Case) -> CaseResult {
        let start = std::time::Instant::now();
        let mut tolerance = self.overrides.over(case.tolerance_on(&self.gpu.info.name));
        // the command line's per-channel rule, given alone, replaces a case's FLIP rule
        let o = &self.overrides;
        if (o.channel.is_some() || o.max_pixels.is_some()) && o.flip_mean.is_none() && o.flip_percentile.is_none() {
            (tolerance.flip_mean, tolerance.flip_percentile) = (None, None);
        }
        let mut r = CaseResult {
            name: case.name.clone(),
            shader: case.shader.clone(),
            golden: case.golden.clone(),
            verdict: Verdict::Passed,
            message: String::new(),
            tolerance,
            comparison: None,
            expected_file: None,
            actual_file: None,
            diff_file: None,
            bless_command: (self.bless_command)(case),
            seconds: 0.0,
        };
        let actual = match self.render(case) {
            Ok(a) => a,
            Err(e) => {
                r.verdict = Verdict::Failed(Failure::Render);
                let e = e.to_string();
                r.message = format!("did not render: {}", e.trim_end().trim_start_matches("error: "));
                if let Some(o) = &case.origin {
                    r.message.push_str(&format!("\n(the case is declared at {o})"));
                }
                r.seconds = start.elapsed().as_secs_f64();
                return r;
            }
        };
        let golden = read_golden(&case.golden);
        let failure = match &golden {
            Err((f, why)) => {
                r.message = why.clone();
                Some(*f)
            }
            Ok(expected) => match compare::compare(expected, &actual, &tolerance) {
                Err(size) => {
                    r.message = format!("{size} ({})", case.golden.display());
                    Some(Failure::Size)
                }
                Ok(c) => {
                    let verdict = compare::judge(&c, &tolerance);
                    r.comparison = Some(c);
                    verdict.err().map(|why| {
                        r.message = why.to_string();
                        Failure::Differs
                    })
                }
            },
        };
        let bless = match self.bless {
            Bless::All => true,
            Bless::Failing => failure.is_some(),
            Bless::None => false,
        };
        if bless {
            let written = through_no_link(&case.golden_root(), &case.golden)
                .and_then(|()| match case.golden.parent() {
                    Some(p) if !p.as_os_str().is_empty() => make_folder(p),
                    _ => Ok(()),
                })
                .and_then(|()| Ok(crate::input::write_image(&case.golden, &actual)?));
            match written {
                Ok(()) => {
                    r.verdict = Verdict::Blessed(failure);
                    self.remove_failure_files(case);
                }
                Err(e) => {
                    r.verdict = Verdict::Failed(failure.unwrap_or(Failure::Differs));
                    r.message = format!("could not write the golden: {e}");
                }
            }
        } else if let Some(f) = failure {
            r.verdict = Verdict::Failed(f);
            if let Some(c) = &r.comparison {
                for h in &c.hints {
                    r.message.push_str(&format!("\n  hint: {h}"));
                }
            }
            if let Err(e) = self.write_failure_files(case, golden.as_ref().ok(), &actual, &mut r) {
                r.message
                    .push_str(&format!("\n  (could not write the failure files: {e})"));
            }
            r.message
                .push_str(&format!("\n  to accept this render as the golden: {}", r.bless_command));
        } else {
            self.remove_failure_files(case);
        }
        r.seconds = start.elapsed().as_secs_f64();
        r
    }

    fn failure_path(&self, case: &Case, kind: &str) -> PathBuf {
        self.out.join(format!("{}.{kind}.png", case.name))
    }

    fn write_failure_files(
        &self,
        case: &Case,
        expected: Option<&image::RgbaImage>,
        actual: &image::RgbaImage,
        r: &mut CaseResult,
    ) -> Result<(), TestError> {
        let actual_path = self.failure_path(case, "actual");
        through_no_link(&self.out, &actual_path)?;
        if let Some(parent) = actual_path.parent() {
            make_folder(parent)?;
        }
        crate::input::write_image(&actual_path, actual)?;
        r.actual_file = Some(actual_path);
        if let Some(expected) = expected {
            let path = self.failure_path(case, "expected");
            crate::input::write_image(&path, expected)?;
            r.expected_file = Some(path);
            if expected.dimensions() == actual.dimensions() {
                let path = self.failure_path(case, "diff");
                crate::input::write_image(&path, &compare::diff_image(expected, actual, r.tolerance.channel))?;
                r.diff_file = Some(path);
            }
        }
        Ok(())
    }

    /// A case that passes leaves no failure files of an earlier run behind.
    fn remove_failure_files(&self, case: &Case) {
        for kind in ["actual", "diff", "expected"] {
            let path = self.failure_path(case, kind);
            if through_no_link(&self.out, &path).is_ok() {
                let _ = std::fs::remove_file(path);
            }
        }
    }
}

/// Parses `words` as `render`'s scene flags (the first word the shader file): Err is
/// clap's first line, naming the flag.
pub fn parse_session_args(words: &[String]) -> Result<crate::args::SessionArgs, ArgsError> {
    use clap::Parser;
    #[derive(Parser)]
    #[command(
        name = "case",
        no_binary_name = true,
        disable_help_flag = true,
        args_override_self = true
    )]
    struct CaseArgs {
        #[command(flatten)]
        session: crate::args::SessionArgs,
    }
    CaseArgs::try_parse_from(words).map(|a| a.session).map_err(|source| {
        let text = source.to_string();
        let first = text
            .lines()
            .next()
            .unwrap_or_default()
            .trim_start_matches("error: ")
            .to_string();
        ArgsError { first, source }
    })
}

/// The session a case asks for: the shader's `// rastertoy:` lines, then its arguments.
pub fn case_spec(case: &Case) -> Result<crate::SessionSpec, TestError> {
    let shader_name = case.shader.display().to_string();
    let text = crate::shader::source::read_text_file(&case.shader)?;
    let mut words = vec![shader_name.clone()];
    for (n, line) in crate::args::file_default_lines(&text) {
        crate::args::check_file_options(&shader_name, n, &line)?;
        words.extend(line);
    }
    words.extend(case.args.iter().cloned());
    let args = parse_session_args(&words).map_err(|source| TestError::Arguments {
        case: case.name.clone(),
        source,
    })?;
    let mut spec = args.spec();
    spec.include_dirs.extend(case.include_dirs.iter().cloned());
    Ok(spec)
}

/// The golden as RGBA: Err(Missing or Corrupt, a message naming the file).
fn read_golden(path: &Path) -> Result<image::RgbaImage, (Failure, String)> {
    if !path.exists() {
        return Err((
            Failure::Missing,
            format!("there is no golden image {} yet", path.display()),
        ));
    }
    let bytes = crate::input::read_capped(path, "golden image", crate::input::MAX_IMAGE_BYTES)
        .map_err(|e| (Failure::Corrupt, e.to_string()))?;
    image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .map(|i| i.to_rgba8())
        .map_err(|e| {
            (
                Failure::Corrupt,
                format!(
                    "the golden {} is not a readable PNG ({e}); bless the case again to replace it",
                    path.display()
                ),
            )
        })
}

/// One runner per test process, shared by every [`assert_golden`].
static SHARED: Mutex<Option<Runner>> = Mutex::new(None);

/// Runs `case` on the process's shared runner (opened on first use, blessing as
/// `RASTERTOY_BLESS` says), and returns its result; Err: no adapter, or a bad
/// `RASTERTOY_BLESS`.
pub fn check(case: &Case) -> Result<CaseResult, TestError> {
    let mut shared = SHARED.lock().unwrap_or_else(|e| e.into_inner());
    if shared.is_none() {
        let mut runner = Runner::new(PathBuf::new()).map_err(TestError::NoAdapter)?;
        runner.bless = Bless::from_env()?;
        *shared = Some(runner);
    }
    let runner = shared.as_mut().expect("opened above");
    runner.out = match std::env::var_os("RASTERTOY_TEST_OUT") {
        Some(o) => PathBuf::from(o),
        None => case
            .golden_root()
            .parent()
            .unwrap_or(Path::new(""))
            .join(suite::OUT_DIR),
    };
    Ok(runner.run(case))
}

/// Runs `case` (see [`check`]) and panics with its explanation when it fails.
pub fn assert_golden(case: &Case) {
    match check(case) {
        Err(e) => panic!("render test {:?}: {e}", case.name),
        Ok(r) if r.failed() => panic!("render test {:?} failed: {}", case.name, r.message),
        Ok(r) => {
            if let Verdict::Blessed(_) = r.verdict {
                eprintln!("blessed {} ({})", r.name, r.golden.display());
            }
        }
    }
}
