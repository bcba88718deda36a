//! What the editor asks of a text, answered from the text alone (no GPU, no naga): the
//! word at a position, the type of the expression before a `.`, and the hover, the
//! completions and the definition there.

use super::docs::{Docs, Item};
use std::ops::Range;

/// The byte offset of LSP position (`line` from 0, `character` in UTF-16 units) in `text`.
pub fn offset_at(text: &str, line: u32, character: u32) -> usize {
    let mut start = 0;
    for _ in 0..line {
        match text[start..].find('\n') {
            Some(i) => start += i + 1,
            None => return text.len(),
        }
    }
    let end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let mut units = 0;
    for (i, c) in text[start..end].char_indices() {
        if units >= character as usize {
            return start + i;
        }
        units += c.len_utf16();
    }
    end
}

/// The LSP position (line from 0, UTF-16 character) of byte `offset` in `text`.
pub fn position_of(text: &str, offset: usize) -> (u32, u32) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() as u32;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    let character = text[start..offset].chars().map(char::len_utf16).sum::<usize>() as u32;
    (line, character)
}

/// The LSP position of 1-based `line` and character `column` (as diagnostics count).
pub fn position_of_line_column(text: &str, line: usize, column: usize) -> (u32, u32) {
    let start = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum::<usize>();
    let line_text = text[start.min(text.len())..].lines().next().unwrap_or("");
    let units = line_text
        .chars()
        .take(column.saturating_sub(1))
        .map(char::len_utf16)
        .sum::<usize>();
    (line.saturating_sub(1) as u32, units as u32)
}

fn is_word(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The identifier around byte `offset` (touching it on either side).
pub fn word_at(text: &str, offset: usize) -> Option<(Range<usize>, &str)> {
    let offset = offset.min(text.len());
    let start = text[..offset].rfind(|c: char| !is_word(c)).map_or(0, |i| i + 1);
    let end = text[offset..]
        .find(|c: char| !is_word(c))
        .map_or(text.len(), |i| offset + i);
    (start < end).then(|| (start..end, &text[start..end]))
}

/// The expression before the `.` that ends just before byte `at` ("in", "globals.lights[i]",
/// "scene_at(c)"), if there is a `.` there.
pub fn receiver_before(text: &str, at: usize) -> Option<String> {
    let before = text[..at].trim_end();
    let before = before.strip_suffix('.')?;
    // back over the expression, a character at a time (never inside one: `α.` is text too)
    let mut i = before.len();
    let mut depth = 0i32;
    for (at, c) in before.char_indices().rev() {
        match c {
            ')' | ']' => depth += 1,
            '(' | '[' if depth > 0 => depth -= 1,
            '(' | '[' => break,
            c if depth > 0 || is_word(c) || c == '.' => {}
            _ => break,
        }
        i = at;
    }
    let expr = before[i..].trim();
    (!expr.is_empty()).then(|| expr.to_string())
}

/// The type the last declaration of `name` in `text` gives it (the text before the
/// cursor: the nearest one in scope, as a rule): a parameter or a typed `let`/`var`
/// (`in: Fragment`), or the type of what it is set to (`let s = scene_at(c)`).
fn declared_type(name: &str, text: &str, docs: &Docs, depth: u32) -> Option<String> {
    let mut best = None;
    for (i, _) in text.match_indices(name) {
        let before_ok = text[..i].chars().next_back().is_none_or(|c| !is_word(c));
        let after = &text[i + name.len()..];
        if !before_ok || after.chars().next().is_some_and(is_word) {
            continue;
        }
        let after = after.trim_start();
        if let Some(ty) = after.strip_prefix(':') {
            let ty: String = ty.trim_start().chars().take_while(|c| is_word(*c)).collect();
            if !ty.is_empty() {
                best = Some(ty);
                continue;
            }
        }
        let decl = text[..i].trim_end();
        if (decl.ends_with("let") || decl.ends_with("var")) && after.starts_with('=') && depth < 4 {
            let value: String = after[1..].chars().take_while(|c| *c != ';' && *c != '\n').collect();
            best = type_of(value.trim(), text, docs, depth + 1).or(best);
        }
    }
    best
}

/// The index of the `)` that closes the `(` at byte `open` of `expr`.
fn matching_close(expr: &str, open: usize) -> Option<usize> {
    let mut depth = 0;
    for (i, c) in expr[open..].char_indices() {
        match c {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth == 0 {
                    return Some(open + i);
                }
            }
            _ => {}
        }
    }
    None
}

/// The type of expression `expr` in `text`, as far as the prelude's types tell it.
pub fn type_of(expr: &str, text: &str, docs: &Docs, depth: u32) -> Option<String> {
    // the head (an identifier or a call) and the chain after it
    let head_len = match expr.find('(') {
        Some(open) if expr[..open].find(['.', '[']).is_none() => {
            matching_close(expr, open).map_or(expr.len(), |c| c + 1)
        }
        _ => expr.find(['.', '[']).unwrap_or(expr.len()),
    };
    let (head, mut chain) = expr.split_at(head_len);
    let mut ty = if let Some(call) = head.strip_suffix(')') {
        let name = call.split('(').next()?.trim();
        docs.returns(name)?
    } else if let Some(open) = head.find('(') {
        // a call with a chain: scene_at(vec2<i32>(in.pixel)).depth
        let close = matching_close(expr, open)?;
        let name = expr[..open].trim();
        chain = &expr[close + 1..];
        docs.returns(name)?
    } else {
        match head {
            "globals" => "Globals".to_string(),
            "params" => "Params".to_string(),
            _ => declared_type(head, text, docs, depth)?,
        }
    };
    while !chain.is_empty() {
        if let Some(rest) = chain.strip_prefix('[') {
            let close = rest.find(']')?;
            chain = &rest[close + 1..];
            // array<T, N> → T
            let inner = ty.strip_prefix("array<")?.split(',').next()?.trim().to_string();
            ty = inner;
        } else if let Some(rest) = chain.strip_prefix('.') {
            let field_len = rest.find(['.', '[']).unwrap_or(rest.len());
            let field = &rest[..field_len];
            chain = &rest[field_len..];
            ty = docs.field_type(&ty, field)?.to_string();
        } else {
            return None;
        }
    }
    Some(ty)
}

/// The file's `// @param`s, read as the composer reads them (a declaration with an error
/// is left out: the diagnostics say why): each name, and its declaration after the colon
/// (`f32 = 32 range(1, 128)`).
pub fn params_of(text: &str) -> Vec<(String, String)> {
    let (mut params, mut errors) = (Vec::new(), Vec::new());
    rastertoy::shader::params::parse_annotations("", text, &mut params, &mut errors);
    params
        .into_iter()
        .map(|p| {
            let n = p.ty.components();
            let default = match n {
                1 => p.default[0].to_string(),
                _ => {
                    let parts: Vec<String> = p.default[..n].iter().map(f32::to_string).collect();
                    format!("{}({})", p.ty.wgsl(), parts.join(", "))
                }
            };
            let range = p
                .range
                .map(|(lo, hi)| format!(" range({lo}, {hi})"))
                .unwrap_or_default();
            (p.name, format!("{} = {default}{range}", p.ty.wgsl()))
        })
        .collect()
}

/// What the hover at byte `offset` of `text` shows (Markdown), if anything.
pub fn hover(text: &str, offset: usize, docs: &Docs) -> Option<String> {
    let (range, word) = word_at(text, offset)?;
    let line_start = text[..range.start].rfind('\n').map_or(0, |i| i + 1);
    let line = &text[line_start..text[range.start..].find('\n').map_or(text.len(), |i| range.start + i)];
    // the @param line itself, or `params.name`
    let params = params_of(text);
    let on_param_line = line.trim_start().starts_with("//") && line.contains("@param");
    let receiver = receiver_before(text, range.start);
    if on_param_line || receiver.as_deref() == Some("params") {
        if let Some((name, decl)) = params.iter().find(|(n, _)| n == word) {
            return Some(format!("```wgsl\n// @param {name}: {decl}\n```\nA parameter of this file: `params.{name}`, a slider in the window, `--set {name}=…` on the command line."));
        }
    }
    if let Some(r) = receiver {
        let ty = type_of(&r, &text[..range.start], docs, 0)?;
        let item = docs.items.get(&format!("{ty}.{word}"))?;
        return Some(render(item, &format!("{ty}.{}", word)));
    }
    if let Some(item) = docs.items.get(word) {
        return Some(render(item, word));
    }
    let fields = docs.fields(word);
    if !fields.is_empty() {
        let list: Vec<String> = fields
            .iter()
            .map(|f| format!("    {}: {},", f.key.split('.').nth(1).unwrap_or(""), f.signature))
            .collect();
        return Some(format!(
            "```wgsl\nstruct {word} {{\n{}\n}}\n```\n{}",
            list.join("\n"),
            struct_doc(word)
        ));
    }
    None
}

fn struct_doc(name: &str) -> &'static str {
    match name {
        "Fragment" => "The input of `fragment()`: one covered pixel, its attributes interpolated perspective-correct.",
        "Globals" => "The frame's uniforms, `globals`: camera, time, lights, material.",
        "VertexInput" => "The input of `vertex()`: one mesh vertex.",
        "VertexOutput" => "What `vertex()` returns, interpolated into `Fragment`.",
        "Pass" => "The pixel a screen pass (`buffer_a` … `buffer_d`, `image`) computes.",
        "ScenePixel" => "What the rasterizer left at a pixel this frame (`scene_at`).",
        "Material" => "Blinn-Phong coefficients (`globals.material`).",
        _ => "",
    }
}

fn render(item: &Item, name: &str) -> String {
    let code = if item.signature.starts_with("fn ") {
        item.signature.clone()
    } else if item.signature.is_empty() {
        name.to_string()
    } else {
        format!("{name}: {}", item.signature)
    };
    if item.doc.is_empty() {
        format!("```wgsl\n{code}\n```")
    } else {
        format!("```wgsl\n{code}\n```\n{}", item.doc)
    }
}

/// One completion: its label, its kind (LSP CompletionItemKind) and its detail.
pub type Completion = (String, u32, String);

const FIELD: u32 = 5;
const FUNCTION: u32 = 3;
const CONSTANT: u32 = 21;
const VARIABLE: u32 = 6;
const STRUCT: u32 = 22;

/// The completions at byte `offset`: the fields after `x.` (the file's parameters after
/// `params.`), else the prelude's functions, constants, globals and structs.
pub fn complete(text: &str, offset: usize, docs: &Docs) -> Vec<Completion> {
    // the start of the word being typed
    let start = text[..offset].rfind(|c: char| !is_word(c)).map_or(0, |i| i + 1);
    if let Some(r) = receiver_before(text, start) {
        if r == "params" {
            return params_of(text).into_iter().map(|(n, d)| (n, FIELD, d)).collect();
        }
        let Some(ty) = type_of(&r, &text[..start], docs, 0) else {
            return Vec::new();
        };
        return docs
            .fields(&ty)
            .into_iter()
            .map(|f| {
                (
                    f.key.split('.').nth(1).unwrap_or("").to_string(),
                    FIELD,
                    f.signature.clone(),
                )
            })
            .collect();
    }
    let mut out: Vec<Completion> = docs
        .top_level()
        .into_iter()
        .map(|i| {
            let kind = if i.signature.starts_with("fn ") {
                FUNCTION
            } else if i
                .key
                .chars()
                .all(|c| c.is_uppercase() || c == '_' || c.is_ascii_digit())
            {
                CONSTANT
            } else {
                VARIABLE
            };
            (i.key.clone(), kind, i.signature.clone())
        })
        .collect();
    for s in [
        "Fragment",
        "Globals",
        "VertexInput",
        "VertexOutput",
        "Pass",
        "ScenePixel",
        "Material",
        "Light",
    ] {
        out.push((s.to_string(), STRUCT, struct_doc(s).to_string()));
    }
    out
}

/// Where `name` is declared in `text` (`fn name`, `struct name`, `const`, `var`, `let`,
/// `alias`, `override`): the byte range of the name.
pub fn declaration(text: &str, name: &str) -> Option<Range<usize>> {
    for keyword in ["fn", "struct", "const", "var", "alias", "override", "let"] {
        for (i, _) in text.match_indices(keyword) {
            let before_ok = text[..i].chars().next_back().is_none_or(|c| !is_word(c));
            let rest = &text[i + keyword.len()..];
            if !before_ok || !rest.starts_with([' ', '<', '\t']) {
                continue;
            }
            // `var<uniform> globals`: past the address space
            let rest_start = i + keyword.len();
            let skip = if rest.starts_with('<') {
                rest.find('>').map_or(0, |k| k + 1)
            } else {
                0
            };
            let after = &text[rest_start + skip..];
            let trimmed = after.trim_start();
            let at = rest_start + skip + (after.len() - trimmed.len());
            if trimmed.starts_with(name) && !trimmed[name.len()..].starts_with(is_word) {
                return Some(at..at + name.len());
            }
        }
    }
    None
}

/// The target of an `#include "path"` line around byte `offset`, if it is on one.
pub fn include_at(text: &str, offset: usize) -> Option<String> {
    let start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = text[start..].lines().next()?;
    rastertoy::shader::include_target(line)?.ok().map(str::to_string)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHADER: &str = "// @param gloss: f32 = 32.0 range(1, 128)\n\
        fn fragment(in: Fragment) -> vec4<f32> {\n\
        \x20   let s = scene_at(vec2<i32>(in.pixel));\n\
        \x20   let m = globals.material;\n\
        \x20   let l = globals.lights[0].position;\n\
        \x20   return vec4<f32>(in.uv, params.gloss, 1.0);\n\
        }\n";

    #[test]
    fn types_of_what_comes_before_a_dot() {
        let d = Docs::load();
        let t = |e: &str| type_of(e, SHADER, &d, 0);
        assert_eq!(t("in").as_deref(), Some("Fragment"));
        assert_eq!(t("globals").as_deref(), Some("Globals"));
        assert_eq!(t("globals.lights[0]").as_deref(), Some("Light"));
        assert_eq!(t("m").as_deref(), Some("Material"));
        assert_eq!(t("s").as_deref(), Some("ScenePixel"));
        assert_eq!(t("scene_at(c).normal").as_deref(), Some("vec3<f32>"));
        assert_eq!(t("scene_at(vec2<i32>(in.pixel)).uv").as_deref(), Some("vec2<f32>"));
        assert_eq!(
            receiver_before("x = globals.lights[i].", 22).as_deref(),
            Some("globals.lights[i]")
        );
        assert_eq!(receiver_before("f(in.", 5).as_deref(), Some("in"));
        // non-ASCII text before the dot: whole characters, no panic
        assert_eq!(
            receiver_before("let x = αβ.", "let x = αβ.".len()).as_deref(),
            Some("αβ")
        );
        assert_eq!(receiver_before("« ª.", "« ª.".len()).as_deref(), Some("ª"));
    }

    #[test]
    fn hover_completion_and_positions() {
        let d = Docs::load();
        let at = |needle: &str| SHADER.find(needle).unwrap() + 1;
        let uv = hover(SHADER, at("uv, params"), &d).unwrap();
        assert!(
            uv.contains("Fragment.uv: vec2<f32>") && uv.contains("perspective-correct"),
            "{uv}"
        );
        let frag = hover(SHADER, at("Fragment)"), &d).unwrap();
        assert!(
            frag.contains("struct Fragment") && frag.contains("uv: vec2<f32>"),
            "{frag}"
        );
        let gloss = hover(SHADER, at("gloss, 1.0"), &d).unwrap();
        assert!(gloss.contains("range(1, 128)"), "{gloss}");
        let text = "fn fragment(in: Fragment) -> vec4<f32> { let x = in.";
        let labels: Vec<String> = complete(text, text.len(), &d).into_iter().map(|c| c.0).collect();
        assert!(
            labels.contains(&"uv".to_string()) && labels.contains(&"normal".to_string()),
            "{labels:?}"
        );
        let p = format!("{SHADER}fn f() {{ let g = params.");
        assert_eq!(complete(&p, p.len(), &d)[0].0, "gloss");
        let two = "fn vertex(in: VertexInput) -> VertexOutput { return default_vertex(in); }\n\
                   fn fragment(in: Fragment) -> vec4<f32> { let x = in.";
        assert!(
            complete(two, two.len(), &d).iter().any(|c| c.0 == "barycentric"),
            "the nearer `in`"
        );
        let g = "fn f() { globals.";
        assert!(complete(g, g.len(), &d).iter().any(|c| c.0 == "time"));
        for (text, word, want) in [
            ("let c = globals.time;", "globals", "Globals"),
            ("let l = globals.lights[0];", "lights", "array<Light, 4>"),
            ("let m = globals.material.ks;", "ks", "specular coefficient"),
            (
                "let s = scene_at(vec2<i32>(0));",
                "scene_at",
                "fn scene_at(pixel: vec2<i32>) -> ScenePixel",
            ),
            (
                "let x = load_channel(BUFFER_A, c, ADDRESS_CLAMP);",
                "BUFFER_A",
                "the buffer",
            ),
        ] {
            let h = hover(text, text.find(word).unwrap() + 1, &d).unwrap_or_default();
            assert!(h.contains(want), "{word}: {h}");
        }
        let any = "fn f() { lam";
        assert!(complete(any, any.len(), &d)
            .iter()
            .any(|c| c.0 == "lambert" && c.1 == FUNCTION));
        // UTF-16 positions: "é" is one unit, "𝛼" two
        let t = "é𝛼x\nab";
        assert_eq!(offset_at(t, 0, 3), "é𝛼".len());
        assert_eq!(position_of(t, t.find('x').unwrap()), (0, 3));
        assert_eq!(position_of_line_column(t, 2, 2), (1, 1));
        assert_eq!(
            declaration("struct Q { a: f32 }\nfn helper() {}", "helper"),
            Some(23..29)
        );
        assert_eq!(
            include_at("#include \"lib/a.wgsl\"\n", 3).as_deref(),
            Some("lib/a.wgsl")
        );
    }
}
