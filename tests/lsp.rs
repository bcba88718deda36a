//! `rastertoy lsp` driven over stdio by a JSON-RPC client, as an editor drives it:
//! initialize, diagnostics on open and on change (an error in an `#include`d file lands
//! in that file, at check's line and column, and goes when a change fixes it), hover,
//! completion, go to definition, shutdown. And `rastertoy prelude`.

mod common;

use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A language client: the server's stdin, and its messages as they come.
struct Client {
    child: Child,
    stdin: ChildStdin,
    incoming: mpsc::Receiver<Value>,
    /// notifications read while waiting for something else
    held: Vec<Value>,
    next_id: i64,
}

impl Client {
    fn start(dir: &Path) -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_rastertoy"))
            .arg("lsp")
            .current_dir(dir)
            // the prelude document goes to a cache folder of the test's own
            .env("XDG_CACHE_HOME", dir.join("cache"))
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("start rastertoy lsp");
        let stdin = child.stdin.take().unwrap();
        let stdout = child.stdout.take().unwrap();
        let (tx, incoming) = mpsc::channel();
        std::thread::spawn(move || {
            let mut r = BufReader::new(stdout);
            loop {
                let mut length = 0;
                loop {
                    let mut line = String::new();
                    if r.read_line(&mut line).unwrap_or(0) == 0 {
                        return;
                    }
                    let line = line.trim_end();
                    if line.is_empty() {
                        break;
                    }
                    if let Some(n) = line.strip_prefix("Content-Length:") {
                        length = n.trim().parse().unwrap();
                    }
                }
                let mut body = vec![0; length];
                if r.read_exact(&mut body).is_err() {
                    return;
                }
                if tx.send(serde_json::from_slice(&body).unwrap()).is_err() {
                    return;
                }
            }
        });
        Client {
            child,
            stdin,
            incoming,
            held: Vec::new(),
            next_id: 1,
        }
    }

    /// [`Client::start`], then the handshake: initialize (its result) and initialized.
    fn ready(dir: &Path) -> (Client, Value) {
        let mut c = Client::start(dir);
        let init = c.request(
            "initialize",
            json!({ "processId": null, "rootUri": uri(dir), "capabilities": {} }),
        );
        c.notify("initialized", json!({}));
        (c, init)
    }

    /// shutdown, then exit: the server ends with status 0.
    fn finish(mut self) {
        self.request("shutdown", Value::Null);
        self.notify("exit", Value::Null);
        assert!(self.child.wait().unwrap().success());
    }

    fn send(&mut self, v: Value) {
        let body = v.to_string();
        write!(self.stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        self.stdin.flush().unwrap();
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({ "jsonrpc": "2.0", "method": method, "params": params }));
    }

    /// Sends a request and waits for its response's result.
    fn request(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(json!({ "jsonrpc": "2.0", "id": id, "method": method, "params": params }));
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let m = self
                .incoming
                .recv_timeout(left)
                .unwrap_or_else(|_| panic!("no answer to {method}"));
            if m["id"] == id && m.get("method").is_none() {
                assert!(m.get("error").is_none(), "{method}: {m}");
                return m["result"].clone();
            }
            self.held.push(m);
        }
    }

    /// Waits for the diagnostics of `uri` that `want` accepts (the last published wins).
    fn diagnostics(&mut self, uri: &str, want: impl Fn(&[Value]) -> bool) -> Vec<Value> {
        let deadline = Instant::now() + Duration::from_secs(90);
        let mut last = None;
        loop {
            // the held messages in order: this file's are read (the first wanted one
            // returned), the others kept
            let mut i = 0;
            while i < self.held.len() {
                let ours =
                    self.held[i]["method"] == "textDocument/publishDiagnostics" && self.held[i]["params"]["uri"] == uri;
                if !ours {
                    i += 1;
                    continue;
                }
                let m = self.held.remove(i);
                let list = m["params"]["diagnostics"].as_array().cloned().unwrap_or_default();
                if want(&list) {
                    return list;
                }
                last = Some(list);
            }
            let left = deadline.saturating_duration_since(Instant::now());
            match self.incoming.recv_timeout(left) {
                Ok(m) => self.held.push(m),
                Err(_) => panic!("no diagnostics for {uri} as wanted; the last: {last:?}"),
            }
        }
    }
}

fn uri(p: &Path) -> String {
    format!("file://{}", p.display())
}

fn open(c: &mut Client, path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    c.notify(
        "textDocument/didOpen",
        json!({ "textDocument": { "uri": uri(path), "languageId": "wgsl", "version": 1, "text": text } }),
    );
}

fn change(c: &mut Client, path: &Path, version: i64, text: &str) {
    c.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": uri(path), "version": version }, "contentChanges": [{ "text": text }] }),
    );
}

fn at(c: &mut Client, method: &str, path: &Path, line: u32, character: u32) -> Value {
    c.request(
        method,
        json!({ "textDocument": { "uri": uri(path) }, "position": { "line": line, "character": character } }),
    )
}

/// The line (from 0) and character of the first `needle` in `text`.
fn find(text: &str, needle: &str) -> (u32, u32) {
    let i = text.find(needle).unwrap_or_else(|| panic!("{needle:?} not in {text}"));
    let line = text[..i].matches('\n').count() as u32;
    let col = (i - text[..i].rfind('\n').map_or(0, |k| k + 1)) as u32;
    (line, col)
}

const MAIN: &str = "#include \"lib.wgsl\"\n\
    // @param gloss: f32 = 32.0 range(1, 128)\n\
    fn fragment(in: Fragment) -> vec4<f32> {\n\
    \x20   let n = lambert(in.normal, vec3<f32>(0.0, 1.0, 0.0));\n\
    \x20   return vec4<f32>(helper(in.uv) * n * params.gloss / 32.0, 0.0, 1.0);\n\
    }\n";
const LIB_BROKEN: &str = "fn helper(uv: vec2<f32>) -> vec2<f32> {\n    return uv * undefined_scale;\n}\n";
const LIB_FIXED: &str = "fn helper(uv: vec2<f32>) -> vec2<f32> {\n    return uv * 2.0;\n}\n";

fn project(name: &str) -> (PathBuf, PathBuf, PathBuf) {
    let dir = common::fresh_dir("lsp", name);
    let dir = std::fs::canonicalize(dir).unwrap();
    let (main, lib) = (dir.join("main.wgsl"), dir.join("lib.wgsl"));
    std::fs::write(&main, MAIN).unwrap();
    std::fs::write(&lib, LIB_BROKEN).unwrap();
    (dir, main, lib)
}

/// An error in an included file: published for that file, at the line and column
/// `check --format json` gives; an unsaved change that fixes it clears it. A change that
/// breaks the open file itself shows there, and its fix clears it.
#[test]
fn diagnostics_follow_the_edits_into_includes() {
    let (dir, main, lib) = project("diagnostics");
    let check = common::rastertoy_in(&dir, &["check", "--format", "json", "main.wgsl"], &[]);
    let want: Value = serde_json::from_slice(&check.stdout).unwrap();
    let want = &want[0];
    assert!(want["file"].as_str().unwrap().ends_with("lib.wgsl"), "{want}");
    let (mut c, init) = Client::ready(&dir);
    assert_eq!(init["capabilities"]["hoverProvider"], true);
    open(&mut c, &main);
    let got = c.diagnostics(&uri(&lib), |d| !d.is_empty());
    let start = &got[0]["range"]["start"];
    assert_eq!(
        start["line"].as_u64().unwrap() + 1,
        want["line"].as_u64().unwrap(),
        "{got:?} against {want}"
    );
    assert_eq!(
        start["character"].as_u64().unwrap() + 1,
        want["column"].as_u64().unwrap(),
        "{got:?}"
    );
    assert!(
        got[0]["message"].as_str().unwrap().contains("undefined_scale"),
        "{got:?}"
    );
    // the include opened and fixed in the editor, not saved: the error goes
    open(&mut c, &lib);
    change(&mut c, &lib, 2, LIB_FIXED);
    c.diagnostics(&uri(&lib), |d| d.is_empty());
    // the open file broken, then mended
    let broken = MAIN.replace("params.gloss", "params.glos");
    change(&mut c, &main, 2, &broken);
    let got = c.diagnostics(&uri(&main), |d| !d.is_empty());
    let (line, _) = find(&broken, "params.glos");
    assert_eq!(got[0]["range"]["start"]["line"], line, "{got:?}");
    change(&mut c, &main, 3, MAIN);
    c.diagnostics(&uri(&main), |d| d.is_empty());
    // a // @param mistake, at its line
    let bad_param = MAIN.replace("range(1, 128)", "range(128, 1)");
    change(&mut c, &main, 4, &bad_param);
    let got = c.diagnostics(&uri(&main), |d| !d.is_empty());
    assert_eq!(got[0]["range"]["start"]["line"], 1, "{got:?}");
    // twenty changes in a burst, each with an error of its own, the last one clean: the
    // clean text's (empty) diagnostics come, and no stale one after them
    for v in 0..20 {
        change(
            &mut c,
            &main,
            10 + v,
            &MAIN.replace("params.gloss", &format!("params.g{v}")),
        );
    }
    change(&mut c, &main, 40, MAIN);
    c.diagnostics(&uri(&main), |d| d.is_empty());
    std::thread::sleep(Duration::from_millis(1500));
    while let Ok(m) = c.incoming.try_recv() {
        let stale = m["method"] == "textDocument/publishDiagnostics"
            && m["params"]["uri"] == uri(&main)
            && m["params"]["diagnostics"].as_array().is_some_and(|d| !d.is_empty());
        assert!(!stale, "a stale result came after the newest: {m}");
    }
    c.finish();
}

/// Hover over `Fragment` and `in.uv`, the file's `params.gloss` and a helper; completion
/// after `in.` and `params.`; go to definition into the include and into the prelude's
/// read-only document.
#[test]
fn hover_completion_and_definition() {
    let (dir, main, lib) = project("requests");
    std::fs::write(&lib, LIB_FIXED).unwrap();
    let (mut c, _) = Client::ready(&dir);
    open(&mut c, &main);
    let hover_text = |v: &Value| v["contents"]["value"].as_str().unwrap_or("").to_string();
    let (l, ch) = find(MAIN, "Fragment");
    let h = hover_text(&at(&mut c, "textDocument/hover", &main, l, ch + 2));
    assert!(h.contains("struct Fragment") && h.contains("uv: vec2<f32>"), "{h}");
    let (l, ch) = find(MAIN, "uv)");
    let h = hover_text(&at(&mut c, "textDocument/hover", &main, l, ch));
    assert!(
        h.contains("Fragment.uv") && h.contains("perspective-correct texture coordinates"),
        "{h}"
    );
    let (l, ch) = find(MAIN, "gloss /");
    let h = hover_text(&at(&mut c, "textDocument/hover", &main, l, ch));
    assert!(h.contains("range(1, 128)"), "{h}");
    let (l, ch) = find(MAIN, "lambert");
    let h = hover_text(&at(&mut c, "textDocument/hover", &main, l, ch));
    assert!(
        h.contains("fn lambert(n: vec3<f32>, l: vec3<f32>) -> f32") && h.contains("max(0, n·l)"),
        "{h}"
    );
    // completion after `in.` while typing
    let typing = MAIN.replace("    let n =", "    let t = in.\n    let n =");
    change(&mut c, &main, 2, &typing);
    let (l, ch) = find(&typing, "in.\n");
    let items = at(&mut c, "textDocument/completion", &main, l, ch + 3);
    let labels: Vec<&str> = items["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["label"].as_str().unwrap())
        .collect();
    assert!(labels.contains(&"uv") && labels.contains(&"normal"), "{labels:?}");
    let typing = MAIN.replace("    let n =", "    let t = params.\n    let n =");
    change(&mut c, &main, 3, &typing);
    let (l, ch) = find(&typing, "params.\n");
    let items = at(&mut c, "textDocument/completion", &main, l, ch + 7);
    assert_eq!(items["items"][0]["label"], "gloss", "{items}");
    change(&mut c, &main, 4, MAIN);
    // definitions: the include's helper, the prelude's lambert
    let (l, ch) = find(MAIN, "helper(");
    let d = at(&mut c, "textDocument/definition", &main, l, ch + 1);
    assert_eq!(d["uri"], uri(&lib), "{d}");
    assert_eq!(d["range"]["start"]["line"], 0, "{d}");
    let (l, ch) = find(MAIN, "lambert");
    let d = at(&mut c, "textDocument/definition", &main, l, ch + 1);
    let prelude = PathBuf::from(d["uri"].as_str().unwrap().strip_prefix("file://").unwrap());
    let text = std::fs::read_to_string(&prelude).unwrap();
    let line = d["range"]["start"]["line"].as_u64().unwrap() as usize;
    assert!(text.lines().nth(line).unwrap().starts_with("fn lambert("), "{d}");
    assert!(
        std::fs::metadata(&prelude).unwrap().permissions().readonly(),
        "the prelude document is writable"
    );
    let (l, ch) = find(MAIN, "lib.wgsl");
    let d = at(&mut c, "textDocument/definition", &main, l, ch);
    assert_eq!(d["uri"], uri(&lib), "{d}");
    c.finish();
}

/// `rastertoy prelude -o FILE` writes a WGSL file naga accepts (with a shader's
/// parameters too), and a shader may carry `#import rastertoy::prelude` for
/// wgsl-analyzer: rastertoy reads nothing for it, and any other `#import` is an error.
#[test]
fn the_prelude_for_other_language_servers() {
    let (dir, main, _) = project("prelude");
    let out = dir.join("prelude.wgsl");
    let o = common::rastertoy_in(&dir, &["prelude", "-o", out.to_str().unwrap()], &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::write(dir.join("lib.wgsl"), LIB_FIXED).unwrap();
    let o = common::rastertoy_in(&dir, &["prelude", "main.wgsl", "-o", "with-params.wgsl"], &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [out, dir.join("with-params.wgsl")] {
        let text = std::fs::read_to_string(&f).unwrap();
        naga::front::wgsl::parse_str(&text).unwrap_or_else(|e| panic!("{}", e.emit_to_string(&text)));
    }
    assert!(std::fs::read_to_string(dir.join("with-params.wgsl"))
        .unwrap()
        .contains("gloss: f32"));
    let with_import = format!("#import rastertoy::prelude\n{MAIN}");
    std::fs::write(&main, &with_import).unwrap();
    let o = common::rastertoy_in(&dir, &["check", "main.wgsl"], &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::write(&main, format!("#import bevy_pbr::mesh_bindings\n{MAIN}")).unwrap();
    let o = common::rastertoy_in(&dir, &["check", "main.wgsl"], &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("main.wgsl:1:") && err.contains("#import"),
        "{err}"
    );
}

/// A real editor: headless Neovim (0.7 or later) with its built-in client runs
/// `rastertoy lsp` through scripts/nvim-lsp.lua and holds the include's error at check's
/// line and column. Outside CI a machine without Neovim skips it, and says so.
#[test]
fn neovim_shows_the_include_error() {
    let has_nvim = Command::new("nvim")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_nvim {
        assert!(std::env::var("CI").is_err(), "CI=true: .ci/run installs neovim");
        eprintln!("skipped: no nvim on PATH (apt-get install neovim)");
        return;
    }
    let (dir, main, lib) = project("neovim");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/nvim-lsp.lua");
    let o = Command::new("nvim")
        .args(["--headless", "-u", "NONE", "-c"])
        .arg(format!("luafile {}", script.display()))
        .arg(&main)
        .current_dir(&dir)
        .env("RASTERTOY", env!("CARGO_BIN_EXE_rastertoy"))
        .env("XDG_CACHE_HOME", dir.join("cache"))
        .output()
        .unwrap();
    // Neovim prints to stderr when headless
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.status.success(), "nvim: {said}");
    let want = format!(
        "{}:2:17: no definition in scope for identifier: `undefined_scale`",
        lib.display()
    );
    assert!(said.contains(&want), "Neovim holds: {said}");
}

/// A GLSL file's error at its GLSL line (as check gives it), and a `// rastertoy:` line
/// that sets what a shader file may not: at that line.
#[test]
fn glsl_files_and_default_lines() {
    let dir = std::fs::canonicalize(common::fresh_dir("lsp", "glsl")).unwrap();
    let frag = dir.join("notes.frag");
    std::fs::write(
        &frag,
        "varying vec2 uv;\nuniform sampler2D myTexture;\nvoid main() {\n    vec4 kd = texture2D(myTexture, uv) * brightness;\n    gl_FragColor = kd;\n}\n",
    )
    .unwrap();
    let check = common::rastertoy_in(&dir, &["check", "--format", "json", "notes.frag"], &[]);
    let want: Value = serde_json::from_slice(&check.stdout).unwrap();
    let wgsl = dir.join("lines.wgsl");
    std::fs::write(
        &wgsl,
        "// a shader\n// rastertoy: --mesh builtin:cube --output elsewhere.png\nfn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n",
    )
    .unwrap();
    let (mut c, _) = Client::ready(&dir);
    open(&mut c, &frag);
    let got = c.diagnostics(&uri(&frag), |d| !d.is_empty());
    assert_eq!(
        got[0]["range"]["start"]["line"].as_u64().unwrap() + 1,
        want[0]["line"].as_u64().unwrap(),
        "{got:?} against {want}"
    );
    assert!(got[0]["message"].as_str().unwrap().contains("brightness"), "{got:?}");
    open(&mut c, &wgsl);
    let got = c.diagnostics(&uri(&wgsl), |d| !d.is_empty());
    assert_eq!(got[0]["range"]["start"]["line"], 1, "{got:?}");
    assert!(got[0]["message"].as_str().unwrap().contains("--output"), "{got:?}");
    c.finish();
}

/// The editor is never kept waiting for a validation: a hover sent right after opening a
/// large file (4000 functions, its validation a noticeable fraction of a second) is
/// answered before that file's diagnostics are published.
#[test]
fn requests_are_answered_while_a_file_validates() {
    let dir = std::fs::canonicalize(common::fresh_dir("lsp", "busy")).unwrap();
    let big = dir.join("big.wgsl");
    let mut text = String::new();
    for i in 0..4000 {
        text.push_str(&format!(
            "fn g{i}(x: f32) -> f32 {{ var a = x; for (var k = 0; k < 3; k++) {{ a = a * 1.0001 + f32(k); }} return a + {i}.0; }}\n"
        ));
    }
    text.push_str("fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(g0(in.uv.x), 0.0, 0.0, 1.0); }\n");
    std::fs::write(&big, &text).unwrap();
    let (mut c, _) = Client::ready(&dir);
    open(&mut c, &big);
    let (l, ch) = find(&text, "Fragment");
    let h = at(&mut c, "textDocument/hover", &big, l, ch + 1);
    assert!(
        h["contents"]["value"]
            .as_str()
            .unwrap_or("")
            .contains("struct Fragment"),
        "{h}"
    );
    let published_first = c
        .held
        .iter()
        .any(|m| m["method"] == "textDocument/publishDiagnostics" && m["params"]["uri"] == uri(&big));
    assert!(!published_first, "the hover waited for the validation");
    c.diagnostics(&uri(&big), |d| d.is_empty());
    c.finish();
}
