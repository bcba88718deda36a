//! What a run leaves for people and CI systems: `report.html` (every failing case with
//! expected | actual | diff side by side, its numbers and its bless command) and JUnit
//! XML (one testcase per case).

use super::{AdapterSummary, CaseResult, Failure, Verdict};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// A finished run.
pub struct Run<'a> {
    pub adapter: &'a AdapterSummary,
    pub results: &'a [CaseResult],
    /// the suite's folder, as given
    pub dir: &'a Path,
    /// e.g. "shard 2/4 (SLURM_ARRAY_TASK_ID=1 …)"; empty: all cases
    pub selection: String,
    pub seconds: f64,
}

impl Run<'_> {
    pub fn failed(&self) -> usize {
        self.results.iter().filter(|r| r.failed()).count()
    }
}

/// Escapes text for HTML and XML (content and attribute values).
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // XML 1.0 allows no other control characters
            c if c.is_control() && !matches!(c, '\n' | '\t' | '\r') => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

/// `path` as a relative URL from `base` (both in one tree; percent-encoded).
fn href(path: &Path, base: &Path) -> String {
    let rel = path.strip_prefix(base).unwrap_or(path);
    let mut out = String::new();
    for (i, part) in rel.components().enumerate() {
        if i > 0 {
            out.push('/');
        }
        for b in part.as_os_str().to_string_lossy().bytes() {
            if b.is_ascii_alphanumeric() || b"-._~".contains(&b) {
                out.push(b as char);
            } else {
                let _ = write!(out, "%{b:02X}");
            }
        }
    }
    out
}

fn failure_word(f: Failure) -> &'static str {
    match f {
        Failure::Missing => "no golden",
        Failure::Corrupt => "unreadable golden",
        Failure::Size => "size differs",
        Failure::Differs => "differs",
        Failure::Render => "did not render",
    }
}

/// One word for a verdict: "passed", "FAILED (differs)", "blessed".
pub fn verdict_word(v: Verdict) -> String {
    match v {
        Verdict::Passed => "passed".into(),
        Verdict::Failed(f) => format!("FAILED ({})", failure_word(f)),
        Verdict::Blessed(None) => "blessed (rewritten)".into(),
        Verdict::Blessed(Some(f)) => format!("blessed (was: {})", failure_word(f)),
    }
}

/// The numbers of a case, as (label, value) rows.
fn numbers(r: &CaseResult) -> Vec<(String, String)> {
    let mut rows = vec![("rule".to_string(), r.tolerance.describe())];
    if let Some(c) = &r.comparison {
        let total = c.width as u64 * c.height as u64;
        rows.push(("size".into(), format!("{}x{}", c.width, c.height)));
        rows.push((
            format!("pixels over tolerance {}", r.tolerance.channel),
            format!(
                "{} of {total} ({:.3}%), allowed {}",
                c.over,
                100.0 * c.over as f64 / total.max(1) as f64,
                r.tolerance.max_pixels
            ),
        ));
        rows.push(("pixels that differ at all".into(), c.differing.to_string()));
        rows.push((
            "largest difference R G B A".into(),
            format!(
                "{} {} {} {}",
                c.max_diff[0], c.max_diff[1], c.max_diff[2], c.max_diff[3]
            ),
        ));
        if let Some((x, y, e, a)) = c.worst {
            rows.push((
                "at the worst pixel".into(),
                format!("({x}, {y}): expected {e:?}, actual {a:?}"),
            ));
        }
        rows.push((
            "FLIP mean (RGB; alpha is not in FLIP)".into(),
            format!("{:.5}", c.flip_mean),
        ));
        rows.push((
            format!("FLIP p{}", c.flip_percentile.0),
            format!("{:.5}", c.flip_percentile.1),
        ));
    }
    rows
}

/// Writes `out/report.html`.
pub fn write_html(run: &Run, out: &Path) -> Result<std::path::PathBuf, ReportError> {
    let failing: Vec<&CaseResult> = run.results.iter().filter(|r| r.failed()).collect();
    let mut h = String::new();
    let title = if failing.is_empty() {
        format!("rastertoy test: all {} passed", run.results.len())
    } else {
        format!("rastertoy test: {} of {} failed", failing.len(), run.results.len())
    };
    let _ = write!(
        h,
        r#"<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>{t}</title>
<style>
body {{ font: 15px/1.45 system-ui, sans-serif; margin: 1.5em auto; max-width: 1200px; padding: 0 1em; color: #1d1d1f; background: #fafafa; }}
h1 {{ font-size: 1.5em; margin-bottom: .2em; }}
.meta {{ color: #555; margin-bottom: 1.5em; }}
.meta code {{ background: #eee; padding: 0 .3em; border-radius: 3px; }}
section {{ background: #fff; border: 1px solid #ddd; border-left: 5px solid #c62828; border-radius: 6px; padding: .8em 1.2em 1.2em; margin: 1.2em 0; }}
section h2 {{ font-size: 1.2em; margin: .2em 0 .5em; font-family: ui-monospace, monospace; }}
.tag {{ font: 600 .75em system-ui; background: #c62828; color: #fff; border-radius: 3px; padding: .1em .5em; margin-left: .6em; vertical-align: middle; }}
pre {{ background: #f3f3f3; padding: .6em .8em; border-radius: 4px; white-space: pre-wrap; overflow-wrap: anywhere; margin: .5em 0; }}
.images {{ display: grid; grid-template-columns: repeat(3, 1fr); gap: .8em; margin: .8em 0; }}
figure {{ margin: 0; }}
figure img {{ width: 100%; image-rendering: pixelated; border: 1px solid #ccc; background: repeating-conic-gradient(#ddd 0 25%, #fff 0 50%) 0 0 / 16px 16px; }}
figcaption {{ font-weight: 600; color: #444; margin-bottom: .2em; }}
.legend {{ color: #555; font-size: .9em; margin: -.3em 0 .8em; }}
.missing {{ border: 1px dashed #aaa; color: #777; display: flex; align-items: center; justify-content: center; aspect-ratio: 1; }}
table {{ border-collapse: collapse; }}
td {{ padding: .15em .9em .15em 0; vertical-align: top; }}
td:first-child {{ color: #555; }}
ul.hints li {{ margin: .2em 0; }}
.bless {{ background: #1d1d1f; color: #e8e8e8; }}
.passed {{ color: #2e7d32; }}
</style></head><body>
<h1>{t}</h1>
<div class="meta">adapter <b>{an}</b> · driver {ad} · backend {ab} · suite <code>{dir}</code>{sel} · {s:.1} s</div>
"#,
        t = escape(&title),
        an = escape(&run.adapter.name),
        ad = escape(&run.adapter.driver),
        ab = escape(&run.adapter.backend),
        dir = escape(&run.dir.display().to_string()),
        sel = if run.selection.is_empty() {
            String::new()
        } else {
            format!(" · {}", escape(&run.selection))
        },
        s = run.seconds,
    );
    for r in &failing {
        let _ = write!(
            h,
            "<section id=\"{id}\"><h2>{n}<span class=\"tag\">{v}</span></h2>\n<div>shader <code>{sh}</code> · golden <code>{g}</code> · {secs:.2} s</div>\n",
            id = escape(&r.name),
            n = escape(&r.name),
            v = escape(&verdict_word(r.verdict)),
            sh = escape(&r.shader.display().to_string()),
            g = escape(&r.golden.display().to_string()),
            secs = r.seconds,
        );
        let first = r.message.lines().next().unwrap_or_default();
        let _ = writeln!(h, "<pre>{}</pre>", escape(first));
        if r.verdict != Verdict::Failed(Failure::Render) {
            h.push_str("<div class=\"images\">\n");
            for (label, file) in [
                ("expected (golden)", &r.expected_file),
                ("actual", &r.actual_file),
                ("diff", &r.diff_file),
            ] {
                match file {
                    Some(f) => {
                        let _ = writeln!(
                            h,
                            "<figure><figcaption>{}</figcaption><a href=\"{u}\"><img src=\"{u}\" alt=\"{l}\"></a></figure>",
                            escape(label),
                            u = escape(&href(f, out)),
                            l = escape(label)
                        );
                    }
                    None => {
                        let _ = writeln!(
                            h,
                            "<figure><figcaption>{}</figcaption><div class=\"missing\">none</div></figure>",
                            escape(label)
                        );
                    }
                }
            }
            h.push_str("</div>\n<div class=\"legend\">diff: <span style=\"color:#c00\">■</span> over the tolerance (brighter: larger) · <span style=\"color:#c8b400\">■</span> different within it · grey: equal (the golden, dimmed)</div>\n");
        }
        h.push_str("<table>\n");
        for (k, v) in numbers(r) {
            let _ = writeln!(h, "<tr><td>{}</td><td>{}</td></tr>", escape(&k), escape(&v));
        }
        h.push_str("</table>\n");
        let lines = r
            .message
            .lines()
            .skip(1)
            .filter(|l| !l.contains("to accept this render"));
        let (hints, rest): (Vec<&str>, Vec<&str>) = lines.partition(|l| l.starts_with("  hint: "));
        if !hints.is_empty() {
            h.push_str("<ul class=\"hints\">\n");
            for hint in hints {
                let _ = writeln!(h, "<li>{}</li>", escape(hint.trim_start_matches("  hint: ")));
            }
            h.push_str("</ul>\n");
        }
        if !rest.is_empty() {
            let _ = writeln!(h, "<pre>{}</pre>", escape(&rest.join("\n")));
        }
        if r.verdict != Verdict::Failed(Failure::Render) {
            let _ = writeln!(
                h,
                "<div>to accept the actual image as the golden:</div><pre class=\"bless\">{}</pre>",
                escape(&r.bless_command)
            );
        }
        h.push_str("</section>\n");
    }
    let others: Vec<&CaseResult> = run.results.iter().filter(|r| !r.failed()).collect();
    if !others.is_empty() {
        let _ = writeln!(h, "<h2>{} more</h2><ul>", others.len());
        for r in others {
            let _ = writeln!(
                h,
                "<li><code>{}</code> <span class=\"passed\">{}</span> · {:.2} s</li>",
                escape(&r.name),
                escape(&verdict_word(r.verdict)),
                r.seconds
            );
        }
        h.push_str("</ul>\n");
    }
    h.push_str("</body></html>\n");
    std::fs::create_dir_all(out).map_err(|source| ReportError::Folder {
        path: out.to_path_buf(),
        source,
    })?;
    let path = out.join("report.html");
    write_text(&path, &h)?;
    Ok(path)
}

/// A report that could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The file there is something else than a report of this kind: it is not replaced.
    #[error(
        "{} exists and is not {kind} (rastertoy replaces only its own reports): remove it, or name another file",
        path.display()
    )]
    NotAReport { path: PathBuf, kind: &'static str },
    /// Its folder could not be made.
    #[error("{}: {source}", path.display())]
    Folder { path: PathBuf, source: std::io::Error },
    /// The file could not be written or renamed into place.
    #[error("could not write {}: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
}

/// The reports `rastertoy test` writes, and how their text is known again.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReportKind {
    /// report.html
    Html,
    /// --junit
    Junit,
}

impl ReportKind {
    fn words(self) -> &'static str {
        match self {
            ReportKind::Html => "a report.html of rastertoy test",
            ReportKind::Junit => "a JUnit report of rastertoy test",
        }
    }

    /// Whether `text` (a file's first 64 KiB) is a report of this kind.
    fn is(self, text: &str) -> bool {
        match self {
            ReportKind::Html => text.starts_with("<!doctype html>") && text.contains("<title>rastertoy test"),
            ReportKind::Junit => text.starts_with("<?xml") && text.contains("<testsuites name=\"rastertoy test\""),
        }
    }
}

/// Whether a report of `kind` may be written at `path`: nothing is there, or a report of
/// the same kind (an earlier run's) is. A shader, a golden or anything else is never
/// replaced.
pub fn replaceable(path: &Path, kind: ReportKind) -> Result<(), ReportError> {
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return Ok(());
    };
    let mut head = Vec::new();
    if meta.is_file() {
        use std::io::Read;
        if let Ok(f) = std::fs::File::open(path) {
            let _ = f.take(64 << 10).read_to_end(&mut head);
        }
    }
    if meta.is_file() && kind.is(&String::from_utf8_lossy(&head)) {
        return Ok(());
    }
    Err(ReportError::NotAReport {
        path: path.to_path_buf(),
        kind: kind.words(),
    })
}

/// Writes `text` to `path` through a temporary file and a rename.
pub fn write_text(path: &Path, text: &str) -> Result<(), ReportError> {
    let written = crate::input::create_temporary(path, None).and_then(|(tmp, mut file)| {
        use std::io::Write;
        file.write_all(text.as_bytes())
            .and_then(|()| file.sync_all())
            .and_then(|()| tmp.commit(path))
    });
    written.map_err(|source| ReportError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// JUnit XML of the run: a failure per case that differs, an error per case that did
/// not render.
pub fn junit(run: &Run) -> String {
    let errors = run
        .results
        .iter()
        .filter(|r| r.verdict == Verdict::Failed(Failure::Render))
        .count();
    let failures = run.failed() - errors;
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        x,
        "<testsuites name=\"rastertoy test\" tests=\"{n}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{t:.3}\">\n  <testsuite name=\"{d}\" tests=\"{n}\" failures=\"{failures}\" errors=\"{errors}\" skipped=\"0\" time=\"{t:.3}\">\n    <properties>\n      <property name=\"adapter\" value=\"{an}\"/>\n      <property name=\"driver\" value=\"{ad}\"/>\n      <property name=\"backend\" value=\"{ab}\"/>\n      <property name=\"selection\" value=\"{sel}\"/>\n    </properties>",
        n = run.results.len(),
        t = run.seconds,
        d = escape(&run.dir.display().to_string()),
        an = escape(&run.adapter.name),
        ad = escape(&run.adapter.driver),
        ab = escape(&run.adapter.backend),
        sel = escape(if run.selection.is_empty() { "all" } else { &run.selection }),
    );
    for r in run.results {
        let _ = write!(
            x,
            "    <testcase name=\"{}\" classname=\"rastertoy\" file=\"{}\" time=\"{:.3}\"",
            escape(&r.name),
            escape(&r.shader.display().to_string()),
            r.seconds
        );
        match r.verdict {
            Verdict::Failed(f) => {
                let tag = if f == Failure::Render { "error" } else { "failure" };
                let first = r.message.lines().next().unwrap_or_default();
                let _ = writeln!(
                    x,
                    ">\n      <{tag} type=\"{}\" message=\"{}\">{}</{tag}>\n    </testcase>",
                    failure_word(f),
                    escape(first),
                    escape(&r.message)
                );
            }
            _ => x.push_str("/>\n"),
        }
    }
    x.push_str("  </testsuite>\n</testsuites>\n");
    x
}
