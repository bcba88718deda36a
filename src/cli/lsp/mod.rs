//! `rastertoy lsp`: a Language Server Protocol server over stdio, on `lsp-server` (the
//! synchronous scaffold rust-analyzer uses: no async runtime, the messages as JSON).
//! Diagnostics come from the composer and validator `check` uses, on open and on every
//! change, computed on a worker thread: a change while one is computed makes it stale,
//! and a stale result is never published (only the newest text's is). Hover, completion
//! and go-to-definition answer from the text and the prelude's docs at once.

mod analysis;
mod docs;

use analysis::{complete, declaration, hover, include_at, offset_at, position_of, position_of_line_column};
use docs::Docs;
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, Response};
use rastertoy::shader::diagnostics::Severity;
use rastertoy::{Diagnostic, UserShader};
use serde_json::{json, Value};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc, Arc};

#[derive(clap::Args)]
pub struct LspArgs {}

/// An open document.
struct Doc {
    path: PathBuf,
    text: String,
}

/// What the worker computes diagnostics of: every open document's text, as of one
/// change (`generation`).
struct Job {
    generation: u64,
    docs: Vec<(PathBuf, String)>,
}

pub fn lsp(_args: LspArgs) -> ExitCode {
    let (connection, io) = Connection::stdio();
    let result = serve(&connection);
    drop(connection);
    let joined = io.join();
    match result.and(joined.map_err(|e| e.to_string())) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: rastertoy lsp: {e}");
            ExitCode::from(1)
        }
    }
}

/// The server's capabilities: full text sync, hover, completion after `.`, definition.
fn capabilities() -> Value {
    json!({
        "textDocumentSync": { "openClose": true, "change": 1, "save": { "includeText": false } },
        "hoverProvider": true,
        "completionProvider": { "triggerCharacters": ["."] },
        "definitionProvider": true,
    })
}

/// Runs the server on `connection` until the client shuts it down.
pub fn serve(connection: &Connection) -> Result<(), String> {
    connection.initialize(capabilities()).map_err(|e| e.to_string())?;
    let docs = Docs::load();
    let prelude = write_prelude_document().map_err(|e| format!("cannot write the prelude document: {e}"))?;
    let generation = Arc::new(AtomicU64::new(0));
    let (jobs, queue) = mpsc::channel::<Job>();
    let sender = connection.sender.clone();
    let latest = generation.clone();
    std::thread::spawn(move || diagnostics_worker(queue, latest, sender));
    let mut open: BTreeMap<String, Doc> = BTreeMap::new();
    for msg in &connection.receiver {
        match msg {
            Message::Request(req) => {
                if connection.handle_shutdown(&req).map_err(|e| e.to_string())? {
                    return Ok(());
                }
                let response = match answer(&req, &open, &docs, &prelude) {
                    Ok(v) => Response::new_ok(req.id.clone(), v),
                    Err((code, m)) => Response::new_err(req.id.clone(), code as i32, m),
                };
                let _ = connection.sender.send(Message::Response(response));
            }
            Message::Notification(n) => {
                if update(&n, &mut open) {
                    let g = generation.fetch_add(1, Ordering::SeqCst) + 1;
                    let texts = open.values().map(|d| (d.path.clone(), d.text.clone())).collect();
                    let _ = jobs.send(Job {
                        generation: g,
                        docs: texts,
                    });
                }
            }
            Message::Response(_) => {}
        }
    }
    Ok(())
}

/// A `file://` URI's path (percent-decoded).
fn uri_path(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file://")?;
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok();
            if let Some(b) = hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    Some(PathBuf::from(String::from_utf8(out).ok()?))
}

/// The `file://` URI of `path` (absolute), with what URIs may not hold percent-encoded.
fn path_uri(path: &Path) -> String {
    let mut out = String::from("file://");
    for b in path.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-_.~".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// Applies an open, change or close; true when the texts changed.
fn update(n: &Notification, open: &mut BTreeMap<String, Doc>) -> bool {
    let doc = &n.params["textDocument"];
    let Some(uri) = doc["uri"].as_str() else { return false };
    match n.method.as_str() {
        "textDocument/didOpen" => {
            let Some(path) = uri_path(uri) else { return false };
            let text = doc["text"].as_str().unwrap_or("").to_string();
            open.insert(uri.to_string(), Doc { path, text });
            true
        }
        "textDocument/didChange" => {
            let Some(d) = open.get_mut(uri) else { return false };
            // full sync: the last change holds the whole text
            if let Some(text) = n.params["contentChanges"]
                .as_array()
                .and_then(|c| c.last())
                .and_then(|c| c["text"].as_str())
            {
                d.text = text.to_string();
            }
            true
        }
        "textDocument/didClose" => open.remove(uri).is_some(),
        // a save changes nothing the server does not have (the buffer was sent), but the
        // files an include reads from disk may have changed with it
        "textDocument/didSave" => true,
        _ => false,
    }
}

/// Answers a hover, completion or definition request.
fn answer(
    req: &Request,
    open: &BTreeMap<String, Doc>,
    docs: &Docs,
    prelude: &Path,
) -> Result<Value, (ErrorCode, String)> {
    if ![
        "textDocument/hover",
        "textDocument/completion",
        "textDocument/definition",
    ]
    .contains(&req.method.as_str())
    {
        return Err((
            ErrorCode::MethodNotFound,
            format!("rastertoy lsp does not answer {}", req.method),
        ));
    }
    let p = &req.params;
    let uri = p["textDocument"]["uri"]
        .as_str()
        .ok_or((ErrorCode::InvalidParams, "no textDocument.uri".to_string()))?;
    let Some(doc) = open.get(uri) else {
        return Ok(Value::Null);
    };
    let line = p["position"]["line"].as_u64().unwrap_or(0) as u32;
    let character = p["position"]["character"].as_u64().unwrap_or(0) as u32;
    let at = offset_at(&doc.text, line, character);
    match req.method.as_str() {
        "textDocument/hover" => Ok(match hover(&doc.text, at, docs) {
            Some(md) => json!({ "contents": { "kind": "markdown", "value": md } }),
            None => Value::Null,
        }),
        "textDocument/completion" => {
            let items: Vec<Value> = complete(&doc.text, at, docs)
                .into_iter()
                .map(|(label, kind, detail)| json!({ "label": label, "kind": kind, "detail": detail }))
                .collect();
            Ok(json!({ "isIncomplete": false, "items": items }))
        }
        _ => Ok(definition(doc, at, open, prelude).unwrap_or(Value::Null)),
    }
}

/// A location of a file's byte range.
fn location(path: &Path, text: &str, range: std::ops::Range<usize>) -> Value {
    let (sl, sc) = position_of(text, range.start);
    let (el, ec) = position_of(text, range.end);
    json!({ "uri": path_uri(path), "range": { "start": { "line": sl, "character": sc }, "end": { "line": el, "character": ec } } })
}

/// The text of `path`: the editor's buffer when open, else the file.
fn text_of(path: &Path, open: &BTreeMap<String, Doc>) -> Option<String> {
    if let Some(d) = open.values().find(|d| d.path == path) {
        return Some(d.text.clone());
    }
    rastertoy::shader::source::read_text_file(path).ok()
}

/// Go to definition at byte `at`: an `#include`'s file; a name declared in the document,
/// in one of its includes (and theirs), or in the prelude (its read-only document).
fn definition(doc: &Doc, at: usize, open: &BTreeMap<String, Doc>, prelude: &Path) -> Option<Value> {
    let dir = doc.path.parent().unwrap_or(Path::new("."));
    if let Some(rel) = include_at(&doc.text, at) {
        let target = dir.join(rel);
        return Some(location(&target, "", 0..0));
    }
    let (_, word) = analysis::word_at(&doc.text, at)?;
    // the document, then its includes, breadth first
    let mut seen = BTreeSet::new();
    let mut files = vec![(doc.path.clone(), doc.text.clone())];
    while let Some((path, text)) = files.first().cloned() {
        files.remove(0);
        if !seen.insert(path.clone()) {
            continue;
        }
        if let Some(range) = declaration(&text, word) {
            return Some(location(&path, &text, range));
        }
        let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        for rel in rastertoy::shader::included_paths(&text) {
            let p = base.join(rel);
            if let Some(t) = text_of(&p, open) {
                files.push((p, t));
            }
        }
    }
    let text = std::fs::read_to_string(prelude).ok()?;
    declaration(&text, word).map(|range| location(prelude, &text, range))
}

/// The prelude as a read-only file the editor can open (go to definition lands there):
/// in the user's cache folder, named by rastertoy's version.
fn write_prelude_document() -> std::io::Result<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
        .unwrap_or_else(std::env::temp_dir)
        .join("rastertoy");
    std::fs::create_dir_all(&base)?;
    let path = base.join(format!("prelude-{}.wgsl", env!("CARGO_PKG_VERSION")));
    let text = super::prelude::prelude_text(None);
    if std::fs::read_to_string(&path).ok().as_deref() != Some(text.as_str()) {
        if path.exists() {
            let mut perms = std::fs::metadata(&path)?.permissions();
            #[allow(clippy::permissions_set_readonly_false)]
            perms.set_readonly(false);
            std::fs::set_permissions(&path, perms)?;
        }
        std::fs::write(&path, &text)?;
    }
    let mut perms = std::fs::metadata(&path)?.permissions();
    perms.set_readonly(true);
    std::fs::set_permissions(&path, perms)?;
    Ok(path)
}

/// The worker: the newest job's diagnostics, published file by file (an include's go to
/// the include), and empty lists for the files that had some and have none now.
fn diagnostics_worker(queue: mpsc::Receiver<Job>, latest: Arc<AtomicU64>, sender: crossbeam_channel::Sender<Message>) {
    let mut caps = None;
    let mut published: BTreeSet<PathBuf> = BTreeSet::new();
    while let Ok(mut job) = queue.recv() {
        // only the newest text matters: older jobs queued behind it are dropped unread
        while let Ok(newer) = queue.try_recv() {
            job = newer;
        }
        let caps = *caps.get_or_insert_with(|| match rastertoy::Gpu::new() {
            Ok(g) => rastertoy::shader::capabilities(g.device.features()),
            Err(_) => naga::valid::Capabilities::default(),
        });
        let by_file = diagnose(&job, caps);
        // a change arrived while this ran: its result is stale, the next job redoes it
        if latest.load(Ordering::SeqCst) != job.generation {
            continue;
        }
        let unsaved: BTreeMap<&PathBuf, &String> = job.docs.iter().map(|(p, t)| (p, t)).collect();
        // each file once: its diagnostics, or an empty list for an open document with none
        // and for a file that had some before
        let mut lists: BTreeMap<&Path, Vec<Value>> = BTreeMap::new();
        for p in job.docs.iter().map(|(p, _)| p).chain(published.iter()) {
            lists.insert(p, Vec::new());
        }
        for (path, list) in &by_file {
            let text = unsaved
                .get(&path)
                .map(|t| t.to_string())
                .or_else(|| std::fs::read_to_string(path).ok())
                .unwrap_or_default();
            lists.insert(path, list.iter().map(|d| lsp_diagnostic(d, &text)).collect());
        }
        for (path, items) in lists {
            publish(&sender, path, items);
        }
        published = by_file.into_keys().collect();
    }
}

fn publish(sender: &crossbeam_channel::Sender<Message>, path: &Path, items: Vec<Value>) {
    let n = Notification::new(
        "textDocument/publishDiagnostics".into(),
        json!({ "uri": path_uri(path), "diagnostics": items }),
    );
    let _ = sender.send(Message::Notification(n));
}

/// One of our diagnostics as LSP's (positions in UTF-16 units of `text`, the file's).
fn lsp_diagnostic(d: &Diagnostic, text: &str) -> Value {
    let (sl, sc) = position_of_line_column(text, d.start.line, d.start.column);
    let (mut el, mut ec) = position_of_line_column(text, d.end.line, d.end.column);
    if (el, ec) <= (sl, sc) {
        (el, ec) = (sl, sc + 1);
    }
    let severity = match d.severity {
        Severity::Error => 1,
        Severity::Warning => 2,
    };
    let mut message = d.message.clone();
    if !d.label.is_empty() {
        message.push_str(&format!(" ({})", d.label));
    }
    for n in &d.notes {
        message.push_str(&format!("\nnote: {n}"));
    }
    json!({
        "range": { "start": { "line": sl, "character": sc }, "end": { "line": el, "character": ec } },
        "severity": severity,
        "source": "rastertoy",
        "message": message,
    })
}

/// Whether `path` is a shader the server composes on its own (a root): a WGSL or GLSL
/// file no other open document includes.
fn roots(job: &Job) -> Vec<&(PathBuf, String)> {
    let included: BTreeSet<PathBuf> = job
        .docs
        .iter()
        .flat_map(|(p, t)| {
            let base = p.parent().unwrap_or(Path::new(".")).to_path_buf();
            rastertoy::shader::included_paths(t)
                .into_iter()
                .map(move |r| std::fs::canonicalize(base.join(r)).unwrap_or_else(|_| base.join(r)))
                .collect::<Vec<_>>()
        })
        .collect();
    job.docs
        .iter()
        .filter(|(p, _)| {
            let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
            ["wgsl", "frag", "glsl"].contains(&ext)
                && !included.contains(&std::fs::canonicalize(p).unwrap_or_else(|_| p.clone()))
        })
        .collect()
}

/// Every root's diagnostics, by the file they are in.
fn diagnose(job: &Job, caps: naga::valid::Capabilities) -> BTreeMap<PathBuf, Vec<Diagnostic>> {
    let unsaved: Arc<Vec<(PathBuf, String)>> = Arc::new(
        job.docs
            .iter()
            .map(|(p, t)| (std::fs::canonicalize(p).unwrap_or_else(|_| p.clone()), t.clone()))
            .collect(),
    );
    let mut out: BTreeMap<PathBuf, Vec<Diagnostic>> = BTreeMap::new();
    let mut composed = BTreeSet::new();
    for (path, text) in roots(job) {
        // a pass of a Shadertoy folder is composed with the folder, from its image file
        let (path, text) = match path.parent().map(rastertoy::shader::glsl::project::shader_path) {
            Some(image) if image.is_file() && image != *path && path.extension().is_some_and(|e| e == "frag") => {
                let t = job.docs.iter().find(|(p, _)| *p == image).map(|(_, t)| t.clone());
                match t.or_else(|| rastertoy::shader::source::read_text_file(&image).ok()) {
                    Some(t) => (image, t),
                    None => (path.clone(), text.clone()),
                }
            }
            _ => (path.clone(), text.clone()),
        };
        if !composed.insert(path.clone()) {
            continue;
        }
        let (path, text) = (&path, &text);
        let name = path.display().to_string();
        let mut found = Vec::new();
        if let Err(e) = super::check_default_lines_of(&name, text) {
            let m = match e {
                super::LineError::Usage(m) | super::LineError::Scene(m) => m,
            };
            found.push(line_diagnostic(&name, text, &m));
        }
        let user = UserShader {
            unsaved: unsaved.clone(),
            ..UserShader::new(name.clone(), text.clone())
        };
        match rastertoy::compose(&user, caps) {
            Ok(m) => found.extend(m.warnings),
            Err(d) => found.extend(d),
        }
        for d in found {
            // our own code's and whole-file messages go to the root
            let file = if d.file.starts_with('<') || d.file.is_empty() {
                path.clone()
            } else {
                PathBuf::from(&d.file)
            };
            out.entry(file).or_default().push(d);
        }
    }
    out
}

/// A `// rastertoy:` line's error ("name:N: the `// rastertoy:` line: …") at its line.
fn line_diagnostic(name: &str, text: &str, message: &str) -> Diagnostic {
    let n: usize = message
        .strip_prefix(name)
        .and_then(|r| r.strip_prefix(':'))
        .and_then(|r| r.split(':').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(1);
    let start = text.split_inclusive('\n').take(n - 1).map(str::len).sum::<usize>();
    let end = start
        + text[start.min(text.len())..]
            .find('\n')
            .unwrap_or(text.len() - start.min(text.len()));
    Diagnostic::at(Severity::Error, message, name, text, start..end)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_and_paths_round_trip() {
        for p in ["/tmp/a b/шейдер.wgsl", "/x/100%.wgsl", "/plain/file.frag"] {
            let path = PathBuf::from(p);
            assert_eq!(uri_path(&path_uri(&path)), Some(path.clone()), "{p}");
        }
        // a stray % (or one before bytes that are no hex digits) is kept as it is
        assert_eq!(uri_path("file:///a%zz%é"), Some(PathBuf::from("/a%zz%é")));
        assert_eq!(uri_path("untitled:Untitled-1"), None);
    }

    #[test]
    fn unknown_requests_are_method_not_found() {
        let docs = Docs::load();
        let req = Request::new(1.into(), "textDocument/rename".into(), json!({}));
        let got = answer(&req, &BTreeMap::new(), &docs, Path::new("/nonexistent"));
        assert!(matches!(got, Err((ErrorCode::MethodNotFound, _))));
        // a hover in a document that is not open answers nothing, not an error
        let req = Request::new(
            2.into(),
            "textDocument/hover".into(),
            json!({ "textDocument": { "uri": "file:///nope.wgsl" }, "position": { "line": 0, "character": 0 } }),
        );
        assert_eq!(
            answer(&req, &BTreeMap::new(), &docs, Path::new("/nonexistent")).unwrap(),
            Value::Null
        );
    }
}
