//! What the editor is told of the prelude: every item's one-line doc, read from the
//! tables of docs/shader-api.md (the contract, so the two cannot drift), its WGSL
//! signature from the prelude's own source, and the fields of its structs.

use std::collections::BTreeMap;

const SHADER_API: &str = include_str!("../../../docs/shader-api.md");

/// The prelude's WGSL: the one every shader is composed with, then the screen passes'.
pub fn prelude_sources() -> [(&'static str, &'static str); 2] {
    [
        ("prelude.wgsl", rastertoy::shader::compose::PRELUDE),
        ("passes.wgsl", rastertoy::raster::wgsl::PASSES),
    ]
}

/// One documented item: a struct's field, a function, a constant or a global.
#[derive(Clone, Debug, PartialEq)]
pub struct Item {
    /// "Fragment.uv", "lambert", "BUFFER_A", "globals", "tex0"
    pub key: String,
    /// its type (fields, globals) or its WGSL signature (functions)
    pub signature: String,
    /// the doc's words for it
    pub doc: String,
}

/// The prelude's items by key.
pub struct Docs {
    pub items: BTreeMap<String, Item>,
}

/// The struct a table's fields belong to, from the section, the line before the table
/// and the table's header.
fn owner(section: &str, before: &str, header: &str) -> Option<&'static str> {
    let h = header.trim();
    if h == "field" && before.starts_with("`Material`") {
        return Some("Material");
    }
    for s in ["VertexInput", "VertexOutput", "Pass", "ScenePixel"] {
        if h == format!("`{s}` field") {
            return Some(s);
        }
    }
    if h == "field" {
        if section.contains("`Fragment`") {
            return Some("Fragment");
        }
        if section.contains("`globals`") {
            return Some("Globals");
        }
    }
    None
}

/// The cells of a Markdown table row (`| a | b |`), `\|` kept inside a cell.
fn cells(row: &str) -> Vec<String> {
    let inner = row.trim().trim_start_matches('|').trim_end_matches('|');
    let mut out = vec![String::new()];
    let mut chars = inner.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                out.last_mut().unwrap().push('|');
                chars.next();
            }
            '|' => out.push(String::new()),
            c => out.last_mut().unwrap().push(c),
        }
    }
    out.into_iter().map(|c| c.trim().to_string()).collect()
}

/// The backticked names at the start of a cell: "`duv_dx`, `duv_dy`" → both;
/// "`lambert(n, l) -> f32`" → ("lambert", the whole); "`ka: vec4<f32>`" → ("ka", type).
fn names(cell: &str) -> Vec<(String, String)> {
    cell.split('`')
        .skip(1)
        .step_by(2)
        .map(|code| {
            let name: String = code.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            let rest = code[name.len()..].trim_start_matches(':').trim().to_string();
            (name, rest)
        })
        .filter(|(n, _)| !n.is_empty())
        .collect()
}

/// `fn name(...) -> T` of each function in `source`, by name.
fn signatures(source: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for (i, _) in source.match_indices("\nfn ") {
        let rest = &source[i + 1..];
        let Some(end) = rest.find('{') else { continue };
        let sig = rest[..end].split_whitespace().collect::<Vec<_>>().join(" ");
        let name: String = sig[3..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        out.insert(name, sig);
    }
    out
}

/// The fields of every struct in `source`: (struct, field, type, the comment above it).
fn struct_fields(source: &str) -> Vec<(String, String, String, String)> {
    let mut out = Vec::new();
    let mut current: Option<String> = None;
    let mut comment = Vec::new();
    for line in source.lines() {
        let t = line.trim();
        if let Some(rest) = t.strip_prefix("struct ") {
            current = Some(rest.trim_end_matches('{').trim().to_string());
            comment.clear();
            continue;
        }
        let Some(name) = &current else { continue };
        if t.starts_with('}') {
            current = None;
        } else if let Some(c) = t.strip_prefix("//") {
            comment.push(c.trim().to_string());
        } else if let Some((field, ty)) = t.trim_end_matches(',').split_once(':') {
            let field = field.trim().to_string();
            if !field.starts_with('_') {
                out.push((name.clone(), field, ty.trim().to_string(), comment.join(" ")));
            }
            comment.clear();
        }
    }
    out
}

impl Docs {
    pub fn load() -> Docs {
        let mut items = BTreeMap::new();
        let sigs: BTreeMap<String, String> = prelude_sources().iter().flat_map(|(_, s)| signatures(s)).collect();
        let (mut section, mut header, mut before) = (String::new(), String::new(), String::new());
        let mut in_table = false;
        for line in SHADER_API.lines() {
            if line.starts_with("## ") {
                section = line.to_string();
                in_table = false;
                continue;
            }
            if !line.trim_start().starts_with('|') {
                in_table = false;
                if !line.trim().is_empty() {
                    before = line.trim().to_string();
                }
                continue;
            }
            let row = cells(line);
            if !in_table {
                header = row.first().cloned().unwrap_or_default();
                in_table = true;
                continue;
            }
            if row.iter().all(|c| c.chars().all(|ch| ch == '-' || ch == ':')) {
                continue;
            }
            let Some(first) = row.first() else { continue };
            let rest: Vec<&str> = row[1..]
                .iter()
                .map(String::as_str)
                .filter(|c| !c.is_empty() && *c != "—")
                .collect();
            for (name, tail) in names(first) {
                let (key, signature, doc) = match owner(&section, &before, &header) {
                    // a field: its type in the next cell, or after its name (Material's)
                    Some(s) if !tail.is_empty() => (format!("{s}.{name}"), tail.clone(), rest.join("; ")),
                    Some(s) => (
                        format!("{s}.{name}"),
                        rest.first().copied().unwrap_or("").to_string(),
                        rest[1.min(rest.len())..].join("; "),
                    ),
                    None if tail.starts_with('(') => {
                        let sig = sigs.get(&name).cloned().unwrap_or_else(|| format!("{name}{tail}"));
                        (name.clone(), sig, rest.join("; "))
                    }
                    // constants, channels, textures: the doc's words
                    None => (name.clone(), String::new(), rest.join("; ")),
                };
                items.entry(key.clone()).or_insert(Item { key, signature, doc });
            }
        }
        // every struct field the sources declare, typed as they declare it; documented
        // by the doc's table where it has one, else by the comment above it
        for (_, source) in prelude_sources() {
            for (st, field, ty, comment) in struct_fields(source) {
                let key = format!("{st}.{field}");
                let doc = items
                    .get(&key)
                    .map(|i: &Item| i.doc.clone())
                    .filter(|d| !d.is_empty())
                    .unwrap_or(comment);
                items.insert(
                    key.clone(),
                    Item {
                        key,
                        signature: ty,
                        doc,
                    },
                );
            }
        }
        // the helpers the doc names in prose rather than a table still have signatures
        for (name, sig) in &sigs {
            if !name.starts_with("rt_") {
                items.entry(name.clone()).or_insert(Item {
                    key: name.clone(),
                    signature: sig.clone(),
                    doc: String::new(),
                });
            }
        }
        for (name, ty, doc) in [
            (
                "globals",
                "Globals",
                "the frame's uniforms: camera, time, lights, material (docs/shader-api.md, \"Uniforms\")",
            ),
            (
                "params",
                "Params",
                "this file's `// @param` values (docs/shader-api.md, \"Parameters\")",
            ),
        ] {
            items.insert(
                name.into(),
                Item {
                    key: name.into(),
                    signature: ty.into(),
                    doc: doc.into(),
                },
            );
        }
        Docs { items }
    }

    /// The fields of struct `ty` (from the doc's tables), in the doc's order where it has
    /// one.
    pub fn fields(&self, ty: &str) -> Vec<&Item> {
        let prefix = format!("{ty}.");
        self.items.values().filter(|i| i.key.starts_with(&prefix)).collect()
    }

    /// The type of `ty`'s field `field` ("vec2<f32>", "array<Light, 4>").
    pub fn field_type(&self, ty: &str, field: &str) -> Option<&str> {
        self.items.get(&format!("{ty}.{field}")).map(|i| i.signature.as_str())
    }

    /// The prelude's functions, constants and globals (what completes anywhere).
    pub fn top_level(&self) -> Vec<&Item> {
        self.items.values().filter(|i| !i.key.contains('.')).collect()
    }

    /// The return type of function `name`, from its signature.
    pub fn returns(&self, name: &str) -> Option<String> {
        let sig = &self.items.get(name)?.signature;
        Some(sig.rsplit_once("->")?.1.trim().to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_doc_tables_become_items() {
        let d = Docs::load();
        let uv = &d.items["Fragment.uv"];
        assert_eq!(uv.signature, "vec2<f32>");
        assert!(uv.doc.contains("perspective-correct texture coordinates"), "{uv:?}");
        assert!(d.items.contains_key("Fragment.duv_dy"));
        assert_eq!(d.field_type("Globals", "lights"), Some("array<Light, 4>"));
        assert_eq!(d.field_type("Material", "ka"), Some("vec4<f32>"));
        assert_eq!(
            d.items["lambert"].signature,
            "fn lambert(n: vec3<f32>, l: vec3<f32>) -> f32"
        );
        assert!(d.items["lambert"].doc.contains("max(0, n·l)"));
        assert_eq!(d.returns("scene_at").as_deref(), Some("ScenePixel"));
        assert!(d.items["BUFFER_A"].doc.contains("the buffer"));
        assert!(d.fields("Pass").iter().any(|f| f.key == "Pass.uv"));
        assert!(!d.items.keys().any(|k| k.starts_with("rt_")));
        // Light's fields come from the prelude's struct (the doc has them in prose)
        assert_eq!(d.field_type("Light", "position"), Some("vec4<f32>"));
        assert!(d.items["Material.ka"].doc.contains("ambient coefficient"));
        assert!(!d.items.contains_key("Globals.ka"));
        assert!(!d.items.contains_key("Globals._keys"));
    }
}
