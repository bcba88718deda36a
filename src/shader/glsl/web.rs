//! What shaders from the web do that naga's GLSL front end, its WGSL writer or a compute
//! pass does not take as it is, and the rewrites (token by token, before naga reads the
//! file) that make them run: docs/glsl.md, "What shaders from the web do".

use super::scan::Rewrite;
use crate::shader::lex::{Kind, Token};
use std::ops::Range;

/// The byte ranges of the lines in an `#else` or `#elif` branch (at any depth): the
/// scan reads the first branch of each `#if` for the braces.
pub(super) fn inactive_lines(t: &str) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut stack: Vec<bool> = Vec::new();
    let mut at = 0;
    for line in t.split_inclusive('\n') {
        let range = at..at + line.len();
        at += line.len();
        let d = line.trim_start();
        let word = d.strip_prefix('#').map(|r| {
            r.trim_start()
                .split(|c: char| !c.is_ascii_alphabetic())
                .next()
                .unwrap_or("")
        });
        match word {
            Some("if" | "ifdef" | "ifndef") => stack.push(false),
            Some("else" | "elif") => {
                if let Some(top) = stack.last_mut() {
                    *top = true;
                }
            }
            Some("endif") => {
                stack.pop();
            }
            _ => {}
        }
        if stack.iter().any(|&b| b) {
            out.push(range);
        }
    }
    out
}

/// A function that can end without a `return` (GLSL leaves the value undefined, and
/// WebGL runs it) gets `return TYPE(0);` at its end, which naga's front end wants.
pub(super) fn fall_off_returns(toks: &[&Token], t: &str, edits: &mut Vec<(Range<usize>, String)>) {
    const TYPES: [&str; 22] = [
        "float", "int", "uint", "bool", "vec2", "vec3", "vec4", "ivec2", "ivec3", "ivec4", "uvec2", "uvec3", "uvec4",
        "bvec2", "bvec3", "bvec4", "mat2", "mat3", "mat4", "mat2x2", "mat3x3", "mat4x4",
    ];
    let mut depth = 0;
    let mut k = 0;
    while k < toks.len() {
        let tok = toks[k];
        if tok.punct('{') {
            depth += 1;
        } else if tok.punct('}') {
            depth -= 1;
        }
        let header = depth == 0
            && TYPES.iter().any(|ty| tok.is(t, ty))
            && toks.get(k + 1).is_some_and(|n| n.kind == Kind::Ident)
            && toks.get(k + 2).is_some_and(|n| n.punct('('));
        if !header {
            k += 1;
            continue;
        }
        // the parameters' `)`, then the body's `{` (a prototype ends with `;`)
        let mut i = k + 3;
        let mut parens = 1;
        while i < toks.len() && parens > 0 {
            if toks[i].punct('(') {
                parens += 1;
            } else if toks[i].punct(')') {
                parens -= 1;
            }
            i += 1;
        }
        if !toks.get(i).is_some_and(|n| n.punct('{')) {
            k = i;
            continue;
        }
        let mut braces = 0;
        let mut j = i;
        while j < toks.len() {
            if toks[j].punct('{') {
                braces += 1;
            } else if toks[j].punct('}') {
                braces -= 1;
                if braces == 0 {
                    break;
                }
            }
            j += 1;
        }
        let Some(close) = toks.get(j) else { break };
        let ty = tok.text(t);
        let zero = if ty == "bool" {
            "false".to_string()
        } else {
            format!("{ty}(0)")
        };
        edits.push((close.range.start..close.range.start, format!(" return {zero}; ")));
        k = j + 1;
    }
}

/// `const int N = 4;` inside a function, then `vec2 taps[N];`: naga's front end takes a
/// global constant's or a literal's size only, so the literal stands in the brackets.
pub(super) fn local_array_sizes(toks: &[Token], t: &str, edits: &mut Vec<(Range<usize>, String)>) {
    let mut consts: Vec<(String, String)> = Vec::new();
    for w in toks.windows(6) {
        if w[0].is(t, "const") && w[1].is(t, "int") && w[2].kind == Kind::Ident && w[3].punct('=') {
            if w[4].kind == Kind::Number && w[5].punct(';') {
                consts.push((w[2].text(t).to_string(), w[4].text(t).to_string()));
            }
            continue;
        }
        // NAME[ N ] where N is a local constant declared before (a declaration: `[N]`)
        if w[0].kind == Kind::Ident && w[1].kind == Kind::Ident && w[2].punct('[') && w[4].punct(']') {
            if let Some((_, v)) = consts.iter().rev().find(|(n, _)| w[3].is(t, n)) {
                edits.push((w[3].range.clone(), v.clone()));
            }
        }
    }
}

/// `const int[] a = int[](1, 2, 3);` (or `int a[] = …`): naga's front end takes arrays
/// of a given size only, so the size the constructor gives is written into every `[]`
/// of the statement.
pub(super) fn unsized_arrays(toks: &[Token], edits: &mut Vec<(Range<usize>, String)>) {
    for k in 0..toks.len().saturating_sub(2) {
        let is_ctor = k > 0
            && toks[k - 1].kind == Kind::Ident
            && toks[k].punct('[')
            && toks[k + 1].punct(']')
            && toks[k + 2].punct('(');
        if !is_ctor {
            continue;
        }
        // the constructor's arguments, counted at its own depth
        let (mut depth, mut n, mut any) = (0, 1, false);
        for tok in &toks[k + 3..] {
            match tok.kind {
                Kind::Punct('(') | Kind::Punct('[') | Kind::Punct('{') => depth += 1,
                Kind::Punct(')') | Kind::Punct(']') | Kind::Punct('}') if depth == 0 => break,
                Kind::Punct(')') | Kind::Punct(']') | Kind::Punct('}') => depth -= 1,
                Kind::Punct(',') if depth == 0 => n += 1,
                _ => {}
            }
            any = true;
        }
        if !any {
            continue;
        }
        let start = toks[..k]
            .iter()
            .rposition(|p| p.punct(';') || p.punct('{') || p.punct('}'))
            .map_or(0, |i| i + 1);
        for i in start..=k {
            if toks[i].punct('[') && toks.get(i + 1).is_some_and(|c| c.punct(']')) {
                edits.push((toks[i].range.start..toks[i + 1].range.end, format!("[{n}]")));
            }
        }
    }
}

/// dFdx, dFdy and fwidth need the neighbouring pixels of a fragment shader's quad, which
/// a compute pass does not have: they go to stand-ins (dFdx and dFdy 0, fwidth a tiny
/// width), and a note says so. dot and normalize go to overloads that take a float too.
pub(super) fn derivatives(toks: &[Token], t: &str, r: &mut Rewrite) {
    // a constant's initializer keeps the built-ins, which naga evaluates there (a
    // function of ours is no constant expression): `const vec3 l = normalize(…);`
    let mut constant = Vec::new();
    for (k, tok) in toks.iter().enumerate() {
        if tok.is(t, "const") && toks.get(k + 1).is_some_and(|n| !n.is(t, "in")) {
            let end = toks[k..].iter().find(|n| n.punct(';')).map_or(t.len(), |n| n.range.end);
            constant.push(tok.range.start..end);
        }
    }
    for (k, tok) in toks.iter().enumerate() {
        if constant.iter().any(|c| c.contains(&tok.range.start)) {
            continue;
        }
        let (stand_in, derivative) = match tok.text(t) {
            "dFdx" | "dFdxFine" | "dFdxCoarse" => ("glsl_dfdx", true),
            "dFdy" | "dFdyFine" | "dFdyCoarse" => ("glsl_dfdy", true),
            "fwidth" | "fwidthFine" | "fwidthCoarse" => ("glsl_fwidth", true),
            // GLSL's dot and normalize take a float too; naga's take vectors only
            "dot" => ("glsl_dot", false),
            "normalize" => ("glsl_normalize", false),
            // naga's WGSL writer has none of these
            "isnan" => ("glsl_isnan", false),
            "isinf" => ("glsl_isinf", false),
            "outerProduct" => ("glsl_outer", false),
            _ => continue,
        };
        if toks.get(k + 1).is_some_and(|n| n.punct('(')) {
            r.edits.push((tok.range.clone(), stand_in.into()));
            r.derivatives |= derivative;
        }
    }
}

/// `discard` in `mainImage` leaves the pixel as it was: a flag, and a return.
pub(super) fn discards(toks: &[Token], t: &str, edits: &mut Vec<(Range<usize>, String)>) {
    let Some(at) = super::scan::main_image_at(toks, t) else {
        return;
    };
    let Some(open) = (at..toks.len()).find(|&i| toks[i].punct('{')) else {
        return;
    };
    let mut depth = 0;
    for tok in &toks[open..] {
        if tok.punct('{') {
            depth += 1;
        } else if tok.punct('}') {
            depth -= 1;
            if depth == 0 {
                break;
            }
        } else if tok.is(t, "discard") {
            edits.push((tok.range.clone(), "{ glsl_discarded = true; return; }".into()));
        }
    }
}

/// The GLSL bodies of the stand-ins the rewrites call (they stand before the user's
/// text in naga's GLSL).
pub(super) fn stand_ins() -> String {
    let mut s = String::new();
    for ty in ["float", "vec2", "vec3", "vec4"] {
        s.push_str(&format!(
            "{ty} glsl_dfdx({ty} x) {{ return {ty}(0.0); }}\n\
             {ty} glsl_dfdy({ty} x) {{ return {ty}(0.0); }}\n\
             {ty} glsl_fwidth({ty} x) {{ return {ty}(0.0001); }}\n"
        ));
    }
    s.push_str(
        "float glsl_dot(float a, float b) { return a * b; }\nfloat glsl_normalize(float x) { return sign(x); }\n",
    );
    // NaN and infinity by their bits (exact, whatever a compiler assumes of floats)
    s.push_str(
        "bool glsl_isnan(float x) { return (floatBitsToUint(x) & 0x7fffffffu) > 0x7f800000u; }\n\
         bool glsl_isinf(float x) { return (floatBitsToUint(x) & 0x7fffffffu) == 0x7f800000u; }\n",
    );
    for (n, b, parts) in [
        (2, "bvec2", "x, y"),
        (3, "bvec3", "x, y, z"),
        (4, "bvec4", "x, y, z, w"),
    ] {
        for f in ["isnan", "isinf"] {
            let each: Vec<String> = parts.split(", ").map(|c| format!("glsl_{f}(v.{c})")).collect();
            s.push_str(&format!(
                "{b} glsl_{f}(vec{n} v) {{ return {b}({}); }}\n",
                each.join(", ")
            ));
        }
    }
    s.push_str(
        "mat2 glsl_outer(vec2 c, vec2 r) { return mat2(c * r.x, c * r.y); }\n\
         mat3 glsl_outer(vec3 c, vec3 r) { return mat3(c * r.x, c * r.y, c * r.z); }\n\
         mat4 glsl_outer(vec4 c, vec4 r) { return mat4(c * r.x, c * r.y, c * r.z, c * r.w); }\n",
    );
    for ty in ["vec2", "vec3", "vec4"] {
        s.push_str(&format!(
            "float glsl_dot({ty} a, {ty} b) {{ return dot(a, b); }}\n\
             {ty} glsl_normalize({ty} x) {{ return normalize(x); }}\n"
        ));
    }
    s
}
