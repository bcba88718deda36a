//! A folder of tests: its cases found by convention (every `*.wgsl` that defines
//! `fn fragment`, with its `// rastertoy:` arguments) and by the optional manifest,
//! `rastertoy-test.toml`, parsed with the `toml` crate and reported at its file:line:col.

use super::{AdapterRule, Case, Tolerance, TolerancePatch};
use serde::Deserialize;
use std::collections::BTreeSet;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// The manifest's file name, in the suite's folder.
pub const MANIFEST: &str = "rastertoy-test.toml";

/// The goldens' folder, in the suite's folder.
pub const GOLDEN_DIR: &str = "golden";

/// The default folder for failure files, in the suite's folder.
pub const OUT_DIR: &str = ".rastertoy-test";

/// The largest manifest read: some 300 000 cases.
pub const MAX_MANIFEST_BYTES: u64 = 16 << 20;

/// A suite that cannot be read: a bad manifest, a folder that is not there.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct SuiteError(pub String);

#[derive(Deserialize, Debug, Clone)]
#[serde(untagged)]
enum ArgsToml {
    /// "--mesh builtin:cube --eye 0,0,3"
    Line(String),
    /// ["--mesh", "builtin:cube"]
    Words(Vec<String>),
}

impl ArgsToml {
    fn words(&self) -> Vec<String> {
        match self {
            ArgsToml::Line(s) => s.split_whitespace().map(str::to_string).collect(),
            ArgsToml::Words(w) => w.clone(),
        }
    }
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct DefaultsToml {
    args: Option<Spanned<ArgsToml>>,
    tolerance: Option<Spanned<i64>>,
    max_pixels: Option<u64>,
    flip_mean: Option<Spanned<f32>>,
    flip_percentile: Option<Spanned<[f32; 2]>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct AdapterToml {
    contains: Spanned<String>,
    tolerance: Option<Spanned<i64>>,
    max_pixels: Option<u64>,
    flip_mean: Option<Spanned<f32>>,
    flip_percentile: Option<Spanned<[f32; 2]>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct CaseToml {
    name: Spanned<String>,
    shader: Spanned<String>,
    args: Option<Spanned<ArgsToml>>,
    tolerance: Option<Spanned<i64>>,
    max_pixels: Option<u64>,
    flip_mean: Option<Spanned<f32>>,
    flip_percentile: Option<Spanned<[f32; 2]>>,
    #[serde(default)]
    adapter: Vec<AdapterToml>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct ManifestToml {
    /// whether shader files that no case names are cases of their own
    #[serde(default = "yes")]
    discover: bool,
    #[serde(default)]
    defaults: DefaultsToml,
    #[serde(default)]
    adapter: Vec<AdapterToml>,
    #[serde(default)]
    case: Vec<CaseToml>,
}

fn yes() -> bool {
    true
}

/// Where each line of a text starts, to name "file:line:col" of a byte without rescanning
/// the text (a manifest of 20 000 cases names each case's place).
struct Lines<'a> {
    file: &'a Path,
    text: &'a str,
    starts: Vec<usize>,
}

impl<'a> Lines<'a> {
    fn new(file: &'a Path, text: &'a str) -> Lines<'a> {
        let starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        Lines { file, text, starts }
    }

    /// "file:line:col" of byte `at`.
    fn location(&self, at: usize) -> String {
        let at = at.min(self.text.len());
        let line = self.starts.partition_point(|&s| s <= at);
        let start = self.starts[line - 1];
        let col = self.text.get(start..at).map_or(0, |l| l.chars().count()) + 1;
        format!("{}:{line}:{col}", self.file.display())
    }
}

struct Reader<'a> {
    lines: Lines<'a>,
}

impl Reader<'_> {
    fn err(&self, span: Range<usize>, message: impl std::fmt::Display) -> SuiteError {
        SuiteError(format!("{}: {message}", self.lines.location(span.start)))
    }

    fn flip_mean(&self, v: &Option<Spanned<f32>>) -> Result<Option<f32>, SuiteError> {
        match v {
            Some(m) if !(0.0..=1.0).contains(m.get_ref()) => Err(self.err(
                m.span(),
                format!("flip-mean is a FLIP error between 0 and 1, not {}", m.get_ref()),
            )),
            v => Ok(v.as_ref().map(|m| *m.get_ref())),
        }
    }

    fn flip_percentile(&self, v: &Option<Spanned<[f32; 2]>>) -> Result<Option<(f32, f32)>, SuiteError> {
        match v {
            None => Ok(None),
            Some(s) => {
                let [p, e] = *s.get_ref();
                if !(0.0..=100.0).contains(&p) || !(0.0..=1.0).contains(&e) {
                    return Err(self.err(
                        s.span(),
                        format!(
                            "flip-percentile is [percentile 0..100, largest FLIP error 0..1], e.g. [99, 0.1]; got [{p}, {e}]"
                        ),
                    ));
                }
                Ok(Some((p, e)))
            }
        }
    }

    fn patch(
        &self,
        tolerance: &Option<Spanned<i64>>,
        max_pixels: Option<u64>,
        flip_mean: &Option<Spanned<f32>>,
        flip_percentile: &Option<Spanned<[f32; 2]>>,
    ) -> Result<TolerancePatch, SuiteError> {
        let channel = match tolerance {
            None => None,
            Some(t) => Some(u8::try_from(*t.get_ref()).map_err(|_| {
                self.err(
                    t.span(),
                    format!(
                        "tolerance is a per-channel difference from 0 to 255, not {}",
                        t.get_ref()
                    ),
                )
            })?),
        };
        Ok(TolerancePatch {
            channel,
            max_pixels,
            flip_mean: self.flip_mean(flip_mean)?,
            flip_percentile: self.flip_percentile(flip_percentile)?,
        })
    }

    /// The words of `args`, checked as render's scene flags.
    fn args(&self, args: &Option<Spanned<ArgsToml>>) -> Result<Vec<String>, SuiteError> {
        let Some(a) = args else { return Ok(Vec::new()) };
        let words = a.get_ref().words();
        let mut argv = vec!["shader.wgsl".to_string()];
        argv.extend(words.iter().cloned());
        super::parse_session_args(&argv).map_err(|e| self.err(a.span(), e))?;
        Ok(words)
    }

    fn adapters(&self, list: &[AdapterToml]) -> Result<Vec<AdapterRule>, SuiteError> {
        list.iter()
            .map(|a| {
                if a.contains.get_ref().trim().is_empty() {
                    return Err(self.err(a.contains.span(), "`contains` is a piece of the adapter's name, e.g. \"llvmpipe\" (`rastertoy info` prints the name); it cannot be empty"));
                }
                Ok(AdapterRule {
                    contains: a.contains.get_ref().clone(),
                    patch: self.patch(&a.tolerance, a.max_pixels, &a.flip_mean, &a.flip_percentile)?,
                })
            })
            .collect()
    }
}

/// A name that is not a case name.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "{0:?} is not a case name: use words separated by '/', like \"lights/phong\" (the golden is golden/<name>.png)"
)]
pub struct NameError(pub String);

/// A case name: path components of printable characters, none empty, `.` or `..`.
pub fn check_name(name: &str) -> Result<(), NameError> {
    let bad = name.is_empty()
        || name.chars().any(|c| c.is_control() || c == '\\' || c == ':')
        || name
            .split('/')
            .any(|p| p.is_empty() || p == "." || p == ".." || p.trim() != p);
    if bad {
        return Err(NameError(name.to_string()));
    }
    Ok(())
}

/// Reads the suite in `dir`: the manifest's cases, then (unless it says `discover =
/// false`) every shader file that no case names. Sorted by name.
pub fn load(dir: &Path, out: &Path) -> Result<Vec<Case>, SuiteError> {
    if !dir.is_dir() {
        return Err(SuiteError(format!("{} is not a folder", dir.display())));
    }
    let golden = under(dir, Path::new(GOLDEN_DIR));
    let manifest_path = under(dir, Path::new(MANIFEST));
    let mut cases = Vec::new();
    let mut named_shaders = BTreeSet::new();
    let mut discover = true;
    let mut defaults = (Vec::new(), TolerancePatch::default(), Vec::new());
    if manifest_path.exists() {
        let bytes = crate::input::read_capped(&manifest_path, "test manifest", MAX_MANIFEST_BYTES)
            .map_err(|e| SuiteError(e.to_string()))?;
        let text = String::from_utf8(bytes)
            .map_err(|_| SuiteError(format!("{} is not UTF-8 text", manifest_path.display())))?;
        let r = Reader {
            lines: Lines::new(&manifest_path, &text),
        };
        let m: ManifestToml = toml::from_str(&text).map_err(|e| {
            let at = e.span().map(|s| s.start).unwrap_or(0);
            SuiteError(format!("{}: {}", r.lines.location(at), e.message().trim()))
        })?;
        discover = m.discover;
        let d = &m.defaults;
        defaults = (
            r.args(&d.args)?,
            r.patch(&d.tolerance, d.max_pixels, &d.flip_mean, &d.flip_percentile)?,
            r.adapters(&m.adapter)?,
        );
        let mut seen: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
        for c in &m.case {
            let name = c.name.get_ref().clone();
            check_name(&name).map_err(|e| r.err(c.name.span(), e))?;
            if let Some(first) = seen.get(&name) {
                return Err(r.err(
                    c.name.span(),
                    format!(
                        "a second case named {name:?} (the first is at {}); names must be unique, they name the goldens",
                        r.lines.location(*first)
                    ),
                ));
            }
            seen.insert(name.clone(), c.name.span().start);
            let shader = under(dir, Path::new(c.shader.get_ref()));
            if !shader.is_file() {
                return Err(r.err(
                    c.shader.span(),
                    format!(
                        "no shader file {} (paths are relative to the manifest's folder)",
                        shader.display()
                    ),
                ));
            }
            named_shaders.insert(canonical(&shader));
            let mut args = defaults.0.clone();
            args.extend(r.args(&c.args)?);
            let mut adapters = defaults.2.clone();
            adapters.extend(r.adapters(&c.adapter)?);
            let own = r.patch(&c.tolerance, c.max_pixels, &c.flip_mean, &c.flip_percentile)?;
            cases.push(Case {
                tolerance: own.over(defaults.1.over(Tolerance::EXACT)),
                adapters,
                args,
                origin: Some(r.lines.location(c.name.span().start)),
                golden: golden.join(format!("{name}.png")),
                include_dirs: vec![dir.to_path_buf()],
                name,
                shader,
            });
        }
    }
    if discover {
        let manifest_cases = cases.len();
        for (name, shader) in discover_files(dir, out)? {
            if named_shaders.contains(&canonical(&shader)) {
                continue;
            }
            if let Err(e) = check_name(&name) {
                return Err(SuiteError(format!(
                    "{} defines fn fragment, so it is a case, and {e}: rename the file, or give it a case of its \
                     own in {MANIFEST}",
                    shader.display()
                )));
            }
            if let Some(c) = cases.iter().position(|c: &Case| c.name == name) {
                return Err(SuiteError(if c < manifest_cases {
                    format!(
                        "the manifest's case {name:?} has the name of the shader file {}; rename one (or set discover = false)",
                        shader.display()
                    )
                } else {
                    format!(
                        "the shader files {} and {} both give the case name {name:?}; rename one",
                        cases[c].shader.display(),
                        shader.display()
                    )
                }));
            }
            cases.push(Case {
                tolerance: defaults.1.over(Tolerance::EXACT),
                adapters: defaults.2.clone(),
                args: defaults.0.clone(),
                origin: None,
                golden: golden.join(format!("{name}.png")),
                include_dirs: vec![dir.to_path_buf()],
                name,
                shader,
            });
        }
    }
    cases.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(cases)
}

/// `dir/rel`, or `rel` itself when `dir` is `.` (messages say `golden/a.png`, not `./golden/a.png`).
pub fn under(dir: &Path, rel: &Path) -> PathBuf {
    if dir == Path::new(".") {
        rel.to_path_buf()
    } else {
        dir.join(rel)
    }
}

fn canonical(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

/// Whether WGSL `text` defines `fn fragment(` outside comments.
pub fn defines_fragment(text: &str) -> bool {
    let code = strip_comments(text);
    let mut rest = code.as_str();
    while let Some(i) = rest.find("fn") {
        let before_ok = rest[..i]
            .chars()
            .last()
            .is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
        let after = &rest[i + 2..];
        if before_ok && after.starts_with(char::is_whitespace) {
            let after = after.trim_start();
            if let Some(tail) = after.strip_prefix("fragment") {
                if tail.trim_start().starts_with('(') {
                    return true;
                }
            }
        }
        rest = &rest[i + 2..];
    }
    false
}

/// `text` with its `//` and (nested) `/* */` comments blanked.
fn strip_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut depth = 0usize;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, chars.peek().copied()) {
            ('/', Some('*')) => {
                chars.next();
                depth += 1;
                out.push(' ');
            }
            ('*', Some('/')) if depth > 0 => {
                chars.next();
                depth -= 1;
                out.push(' ');
            }
            ('/', Some('/')) if depth == 0 => {
                for c in chars.by_ref() {
                    if c == '\n' {
                        out.push('\n');
                        break;
                    }
                }
            }
            (c, _) if depth > 0 => out.push(if c == '\n' { '\n' } else { ' ' }),
            (c, _) => out.push(c),
        }
    }
    out
}

/// The shader files of `dir` that are cases: (name, path; the name may not be one
/// [`check_name`] accepts). Hidden folders, `target/`, `golden/` and the output folder are
/// skipped; symlinked folders are not followed; files another file `#include`s are
/// helpers, not cases; a file name that is not UTF-8 is an error.
pub fn discover_files(dir: &Path, out: &Path) -> Result<Vec<(String, PathBuf)>, SuiteError> {
    let out = canonical(out);
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let entries =
            std::fs::read_dir(&d).map_err(|e| SuiteError(format!("cannot read the folder {}: {e}", d.display())))?;
        for entry in entries.flatten() {
            let path = entry.path();
            let name = entry.file_name().to_string_lossy().to_string();
            let Ok(kind) = entry.file_type() else { continue };
            if kind.is_dir() {
                let skipped = name.starts_with('.') || name == "target" || (d == dir && name == GOLDEN_DIR);
                if !skipped && canonical(&path) != out {
                    stack.push(path);
                }
            } else if (name.ends_with(".wgsl") || name.ends_with(".frag")) && !name.starts_with('.') {
                if entry.file_name().to_str().is_none() {
                    return Err(SuiteError(format!(
                        "{} is not a UTF-8 file name, and a case is named by its path: rename it",
                        path.display()
                    )));
                }
                files.push(path);
            }
        }
    }
    let mut texts = Vec::new();
    for f in &files {
        // an unreadable file is a case: its error is reported when it runs
        texts.push(crate::shader::source::read_text_file(f).ok());
    }
    let mut included = BTreeSet::new();
    for (f, text) in files.iter().zip(&texts) {
        let base = f.parent().unwrap_or(Path::new(""));
        for rel in crate::shader::included_paths(text.as_deref().unwrap_or_default()) {
            included.insert(canonical(&base.join(rel)));
        }
    }
    let mut cases = Vec::new();
    for (f, text) in files.iter().zip(&texts) {
        // a GLSL fragment file (.frag) is a case as a whole; a WGSL file when it defines
        // fn fragment (one without is an include)
        let glsl = f.extension().is_some_and(|e| e == "frag");
        if included.contains(&canonical(f)) || !(glsl || text.as_deref().is_none_or(defines_fragment)) {
            continue;
        }
        // a Shadertoy folder's buffers and Common are its image file's case
        if crate::shader::glsl::project::is_part_file(f) {
            continue;
        }
        let rel = f.strip_prefix(dir).unwrap_or(f).to_path_buf();
        let name = rel
            .with_extension("")
            .components()
            .map(|c| c.as_os_str().to_string_lossy().to_string())
            .collect::<Vec<_>>()
            .join("/");
        cases.push((name, under(dir, &rel)));
    }
    Ok(cases)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fragment_is_found_in_code_only() {
        assert!(defines_fragment("fn fragment(in: Fragment) -> vec4<f32> { }"));
        assert!(defines_fragment("fn  fragment (in: Fragment)"));
        assert!(!defines_fragment("// fn fragment(in: Fragment)\nfn shade() {}"));
        assert!(!defines_fragment("/* fn fragment( /* nested */ */ fn other() {}"));
        assert!(!defines_fragment("fn fragment_helper(x: f32) {}"));
        assert!(!defines_fragment("myfn fragment("));
    }

    #[test]
    fn names_are_paths_without_escapes() {
        for good in ["a", "lights/phong", "x-1.5_b+c", "ünï/code"] {
            assert!(check_name(good).is_ok(), "{good}");
        }
        for bad in ["", "/a", "a//b", "../a", "a/.", "a\\b", "c:d", " a", "a\n"] {
            assert!(check_name(bad).is_err(), "{bad:?}");
        }
    }
}
