//! `rastertoy import FILE.json DIR`: a Shadertoy API export
//! (`{"Shader": {"info": …, "renderpass": [...]}}`) read offline into a folder of passes
//! that rastertoy opens as it is: one file a pass (image.frag, buffer_a.frag …,
//! common.frag), each with its channels' wiring in a `// rastertoy:` line, and
//! IMPORT.md, what the export held and what could not be mapped.

use super::channels::{Channel, Filter, Source};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A file the import writes: (name in the folder, text).
pub struct Imported {
    pub files: Vec<(String, String)>,
    /// what could not be mapped, one line each
    pub notes: Vec<String>,
    pub title: String,
}

#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    #[error("{path}: {why}")]
    Read { path: PathBuf, why: String },
    #[error("{0}")]
    Format(String),
    #[error("{path} exists and holds {file}: give another folder, or --force to write over the import's files")]
    Exists { path: PathBuf, file: String },
    #[error("cannot write {path}: {why}")]
    Write { path: PathBuf, why: String },
}

/// Shadertoy's ids of Buffer A … D's outputs (and inputs), old and new.
const BUFFER_IDS: [[&str; 2]; 4] = [
    ["4dXGR8", "257"],
    ["XsXGR8", "258"],
    ["4sXGR8", "259"],
    ["XdfGR8", "260"],
];

fn text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Number(n) => n.to_string(),
        Value::Bool(b) => b.to_string(),
        _ => String::new(),
    }
}

/// Which buffer (0..4) an output or input names by Shadertoy's own ids, or by the
/// picture Shadertoy shows for it (`/media/previz/buffer00.png`).
fn known_buffer(v: &Value) -> Option<usize> {
    let id = text(&v["id"]);
    if let Some(b) = BUFFER_IDS.iter().position(|ids| ids.contains(&id.as_str())) {
        return Some(b);
    }
    let src = text(&v["src"]);
    (0..4).find(|b| src.ends_with(&format!("buffer0{b}.png")))
}

/// The buffer of each pass (by its index), and (output id, buffer) for every output.
type Buffers = (Vec<Option<usize>>, Vec<(String, usize)>);

/// The buffer (0..4) of every buffer pass, by index in `passes`, and the output ids that
/// name each: by Shadertoy's ids, by the pass's name (`Buffer B`, `Buf B`), or else the
/// first buffer free, in the export's order.
fn buffers(passes: &[Value]) -> Result<Buffers, String> {
    let mut of = vec![None; passes.len()];
    let mut used = [false; 4];
    let outputs = |p: &Value| p["outputs"].as_array().cloned().unwrap_or_default();
    let by_name = |p: &Value| {
        let name = text(&p["name"]).to_ascii_lowercase();
        let letter = name.trim().chars().last()?;
        (name.starts_with("buf")).then_some(())?;
        "abcd".find(letter)
    };
    for round in 0..3 {
        for (i, p) in passes.iter().enumerate() {
            if text(&p["type"]) != "buffer" || of[i].is_some() {
                continue;
            }
            let b = match round {
                0 => outputs(p).iter().find_map(known_buffer),
                1 => by_name(p),
                _ => used.iter().position(|u| !u),
            };
            if let Some(b) = b.filter(|b| !used[*b]) {
                used[b] = true;
                of[i] = Some(b);
            } else if round == 2 {
                return Err(format!("more than four buffer passes (\"{}\")", text(&p["name"])));
            }
        }
    }
    let mut ids = Vec::new();
    for (i, p) in passes.iter().enumerate() {
        if let Some(b) = of[i] {
            ids.extend(outputs(p).iter().map(|o| (text(&o["id"]), b)));
        }
    }
    Ok((of, ids))
}

/// Reads a Shadertoy export's text into the files of its folder.
pub fn import(json: &str) -> Result<Imported, ImportError> {
    let v: Value = serde_json::from_str(json).map_err(|e| {
        ImportError::Format(format!(
            "not JSON ({e}): an export is what Shadertoy's API gives, {{\"Shader\": …}}"
        ))
    })?;
    // {"Shader": {…}}, a list of shaders (the first), or the shader itself
    let shader = match &v {
        Value::Array(list) => list.first().cloned().unwrap_or(Value::Null),
        _ => v.get("Shader").cloned().unwrap_or(v.clone()),
    };
    let passes = shader["renderpass"]
        .as_array()
        .ok_or_else(|| ImportError::Format("no \"renderpass\" list: this is not a Shadertoy export".into()))?;
    let info = &shader["info"];
    let title = format!(
        "\"{}\" by {}{}",
        text(&info["name"]),
        text(&info["username"]),
        match text(&info["id"]) {
            id if id.is_empty() => String::new(),
            id => format!(", https://www.shadertoy.com/view/{id}"),
        }
    );
    let mut out = Imported {
        files: Vec::new(),
        notes: Vec::new(),
        title: title.clone(),
    };
    // the textures, one slot each, by their source
    let mut textures: Vec<String> = Vec::new();
    let mut seen = [false; 6];
    let (buffer_of, output_ids) = buffers(passes).map_err(ImportError::Format)?;
    let input_buffer = |input: &Value| {
        let id = text(&input["id"]);
        output_ids
            .iter()
            .find(|(o, _)| !id.is_empty() && *o == id)
            .map(|(_, b)| *b)
            .or_else(|| known_buffer(input))
    };
    for (i, pass) in passes.iter().enumerate() {
        let name = text(&pass["name"]);
        let file = match (text(&pass["type"]).as_str(), buffer_of[i]) {
            ("image", _) => Some((4, "image.frag")),
            ("common", _) => Some((5, "common.frag")),
            ("buffer", Some(b)) => Some((
                b,
                ["buffer_a.frag", "buffer_b.frag", "buffer_c.frag", "buffer_d.frag"][b],
            )),
            _ => None,
        };
        let Some((id, file)) = file else {
            out.notes.push(format!(
                "the {} pass \"{name}\" is not imported: rastertoy has no {} pass",
                text(&pass["type"]),
                text(&pass["type"])
            ));
            continue;
        };
        if std::mem::replace(&mut seen[id], true) {
            return Err(ImportError::Format(format!("two passes write {file}")));
        }
        let mut wiring = Vec::new();
        if id != 5 {
            let inputs = pass["inputs"].as_array().cloned().unwrap_or_default();
            for input in &inputs {
                let Some(k) = input["channel"].as_u64().filter(|k| *k < 4) else {
                    continue;
                };
                let ctype = text(&input["ctype"]);
                let source = match ctype.as_str() {
                    "buffer" => {
                        let b = input_buffer(input);
                        if b.is_none() {
                            out.notes.push(format!(
                                "iChannel{k} of {name} reads a buffer that no pass of the export writes: it reads black"
                            ));
                        }
                        b.map_or(Source::Black, Source::Buffer)
                    }
                    "keyboard" => Source::Keyboard,
                    "texture" => {
                        let src = text(&input["src"]);
                        let slot = textures.iter().position(|t| *t == src).or_else(|| {
                            (textures.len() < 4).then(|| {
                                textures.push(src.clone());
                                textures.len() - 1
                            })
                        });
                        if slot.is_none() {
                            out.notes.push(format!(
                                "iChannel{k} of {name} reads {src}, a fifth texture: rastertoy has four (tex0 … tex3), so it reads black"
                            ));
                        }
                        slot.map_or(Source::Black, Source::Texture)
                    }
                    "video" | "webcam" => {
                        out.notes.push(format!(
                            "iChannel{k} of {name} is a {ctype} input ({}): it reads the scene instead, so a filter \
                             made for a camera runs over the mesh",
                            text(&input["src"])
                        ));
                        Source::Scene
                    }
                    other => {
                        out.notes.push(format!(
                            "iChannel{k} of {name} is a {other} input ({}), which rastertoy does not have: it reads black",
                            text(&input["src"])
                        ));
                        Source::Black
                    }
                };
                let mut c = Channel::new(source);
                let s = &input["sampler"];
                c.filter = match text(&s["filter"]).as_str() {
                    "nearest" => Filter::Nearest,
                    "mipmap" => Filter::Mipmap,
                    _ => Filter::Linear,
                };
                c.repeat = text(&s["wrap"]) == "repeat";
                c.flip = text(&s["vflip"]) != "false";
                wiring.push(format!("--channel{k} {}", c.spec()));
            }
        }
        let mut head = format!("// {name} of {title}\n// imported by rastertoy import\n");
        if !wiring.is_empty() {
            head.push_str(&format!("// rastertoy: {}\n", wiring.join(" ")));
        }
        let code = text(&pass["code"]);
        out.files.push((file.to_string(), format!("{head}{code}\n")));
    }
    if !seen[4] {
        return Err(ImportError::Format(
            "the export has no image pass: rastertoy opens a folder by its image.frag".into(),
        ));
    }
    for (slot, src) in textures.iter().enumerate() {
        let default = ["builtin:uv-grid", "builtin:checker", "builtin:white", "builtin:white"][slot];
        out.notes.push(format!(
            "tex{slot} stands for {src}, a Shadertoy picture the export does not hold: it reads {default} \
             until you give one (add --tex{slot} FILE to image.frag's `// rastertoy:` line, or to the command line)"
        ));
    }
    let mut readme = format!("# {title}\n\nImported by `rastertoy import`. Open it with `rastertoy DIR`.\n\n");
    readme.push_str("Files: ");
    readme.push_str(&out.files.iter().map(|(f, _)| f.as_str()).collect::<Vec<_>>().join(", "));
    readme.push_str(".\n\n");
    if out.notes.is_empty() {
        readme.push_str("Everything in the export was mapped.\n");
    } else {
        readme.push_str("Not mapped, or mapped to a stand-in:\n\n");
        for n in &out.notes {
            readme.push_str(&format!("- {n}\n"));
        }
    }
    out.files.push(("IMPORT.md".into(), readme));
    Ok(out)
}

/// Reads `json` and writes its folder `dir`; refuses to write over a file there unless
/// `force`.
pub fn import_file(json: &Path, dir: &Path, force: bool) -> Result<Imported, ImportError> {
    let bytes = crate::input::read_capped(json, "Shadertoy export", 64 << 20).map_err(|e| ImportError::Read {
        path: json.to_path_buf(),
        why: e.to_string(),
    })?;
    let text = String::from_utf8(bytes).map_err(|_| ImportError::Read {
        path: json.to_path_buf(),
        why: "not UTF-8 text".into(),
    })?;
    let imported = import(&text)?;
    if !force {
        if let Some((f, _)) = imported.files.iter().find(|(f, _)| dir.join(f).exists()) {
            return Err(ImportError::Exists {
                path: dir.to_path_buf(),
                file: f.clone(),
            });
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| ImportError::Write {
        path: dir.to_path_buf(),
        why: e.to_string(),
    })?;
    for (f, t) in &imported.files {
        let path = dir.join(f);
        crate::input::write_atomically(&path, t.as_bytes()).map_err(|e| ImportError::Write {
            path: path.clone(),
            why: e.to_string(),
        })?;
    }
    Ok(imported)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four textures take the four slots; a fifth reads black, on iChannel0 too (where an
    /// unwired channel would read the scene), and the notes say so.
    #[test]
    fn a_fifth_texture_reads_black() {
        let tex = |k: u32, src: &str| serde_json::json!({"channel": k, "ctype": "texture", "src": src});
        let json = serde_json::json!({"Shader": {"info": {"name": "t", "username": "u"}, "renderpass": [
            {"type": "buffer", "name": "Buffer A", "code": "", "outputs": [{"id": 257}],
             "inputs": [tex(0, "/a.png"), tex(1, "/b.png"), tex(2, "/c.png"), tex(3, "/d.png")]},
            {"type": "image", "name": "Image", "code": "", "inputs": [tex(0, "/e.png"), tex(1, "/a.png")]}
        ]}});
        let i = import(&json.to_string()).unwrap();
        let image = &i.files.iter().find(|(f, _)| f == "image.frag").unwrap().1;
        assert!(image.contains("--channel0 black --channel1 tex0"), "{image}");
        assert!(
            i.notes.iter().any(|n| n.contains("/e.png") && n.contains("fifth")),
            "{:?}",
            i.notes
        );
    }
}
