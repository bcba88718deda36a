//! User parameters: `// @param name: type = default [range(min, max)]` lines in a
//! shader file become members of the uniform struct `params`.
//!
//! Types: f32, i32, u32, vec2<f32>, vec3<f32>, vec4<f32> (also vec2f, vec3f, vec4f).
//! Defaults of vectors are comma lists, optionally wrapped: `vec3(1, 0.5, 0)`.

use super::diagnostics::{Diagnostic, Severity};
use super::reserved::RESERVED;

/// A parameter's WGSL type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamType {
    F32,
    I32,
    U32,
    Vec2,
    Vec3,
    Vec4,
}

impl ParamType {
    fn parse(s: &str) -> Option<ParamType> {
        Some(match s {
            "f32" => ParamType::F32,
            "i32" => ParamType::I32,
            "u32" => ParamType::U32,
            "vec2<f32>" | "vec2f" => ParamType::Vec2,
            "vec3<f32>" | "vec3f" => ParamType::Vec3,
            "vec4<f32>" | "vec4f" => ParamType::Vec4,
            _ => return None,
        })
    }

    pub fn components(self) -> usize {
        match self {
            ParamType::F32 | ParamType::I32 | ParamType::U32 => 1,
            ParamType::Vec2 => 2,
            ParamType::Vec3 => 3,
            ParamType::Vec4 => 4,
        }
    }

    pub fn wgsl(self) -> &'static str {
        match self {
            ParamType::F32 => "f32",
            ParamType::I32 => "i32",
            ParamType::U32 => "u32",
            ParamType::Vec2 => "vec2<f32>",
            ParamType::Vec3 => "vec3<f32>",
            ParamType::Vec4 => "vec4<f32>",
        }
    }

    /// (alignment, size) in a uniform buffer (WGSL's layout rules).
    pub fn layout(self) -> (u32, u32) {
        match self {
            ParamType::F32 | ParamType::I32 | ParamType::U32 => (4, 4),
            ParamType::Vec2 => (8, 8),
            ParamType::Vec3 => (16, 12),
            ParamType::Vec4 => (16, 16),
        }
    }
}

/// One declared parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub name: String,
    pub ty: ParamType,
    pub default: [f32; 4],
    pub range: Option<(f32, f32)>,
    /// `file:line` of the declaration.
    pub declared_at: String,
    pub offset: u32,
}

/// A `--set name=value` that cannot be applied.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParamError {
    #[error("--set expects name=value, not {0:?}")]
    Syntax(String),
    #[error("unknown parameter `{name}`{}", if known.is_empty() {
        ": this shader declares no // @param".to_string()
    } else {
        format!("; this shader has: {}", known.join(", "))
    })]
    Unknown { name: String, known: Vec<String> },
    #[error("--set {name}: {message}")]
    BadValue { name: String, message: String },
    #[error("--set {name}={value} is outside range({}, {}) declared at {declared_at}", range.0, range.1)]
    OutOfRange {
        name: String,
        value: f32,
        range: (f32, f32),
        declared_at: String,
    },
}

/// The parameters of a shader, in declaration order, with their uniform layout.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParamLayout {
    pub params: Vec<Param>,
    /// Size of `struct Params` in bytes (at least 16).
    pub size: u32,
}

fn parse_values(ty: ParamType, text: &str) -> Result<[f32; 4], String> {
    let mut t = text.trim();
    for prefix in [
        "vec2<f32>",
        "vec3<f32>",
        "vec4<f32>",
        "vec2f",
        "vec3f",
        "vec4f",
        "vec2",
        "vec3",
        "vec4",
    ] {
        if let Some(rest) = t.strip_prefix(prefix) {
            t = rest.trim();
            break;
        }
    }
    let t = t.strip_prefix('(').and_then(|s| s.strip_suffix(')')).unwrap_or(t);
    let parts: Vec<&str> = t.split(',').map(str::trim).collect();
    let n = ty.components();
    if parts.len() != n && parts.len() != 1 {
        return Err(format!(
            "{} needs {n} value{}, got {}",
            ty.wgsl(),
            if n == 1 { "" } else { "s" },
            parts.len()
        ));
    }
    let mut out = [0.0f32; 4];
    for k in 0..n {
        let p = parts[if parts.len() == 1 { 0 } else { k }];
        let v: f64 = p.parse().map_err(|_| format!("{p:?} is not a number"))?;
        if !v.is_finite() {
            return Err(format!("{p:?} is not finite"));
        }
        match ty {
            ParamType::I32 if v.fract() != 0.0 || v < i32::MIN as f64 || v > i32::MAX as f64 => {
                return Err(format!("{p} is not an i32"))
            }
            ParamType::U32 if v.fract() != 0.0 || v < 0.0 || v > u32::MAX as f64 => {
                return Err(format!("{p} is not a u32"))
            }
            _ => {}
        }
        out[k] = v as f32;
    }
    Ok(out)
}

fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    c.next().is_some_and(|f| f.is_ascii_alphabetic() || f == '_') && c.all(|x| x.is_ascii_alphanumeric() || x == '_')
}

/// The lines `// @TAG …` of `text`: (the line's range without its indent and line
/// break, what follows the tag).
pub fn tagged_lines<'a>(text: &'a str, tag: &'a str) -> impl Iterator<Item = (std::ops::Range<usize>, &'a str)> + 'a {
    let mut offset = 0;
    text.split_inclusive('\n').filter_map(move |line| {
        let start = offset;
        offset += line.len();
        let trimmed = line.trim_start();
        let rest = trimmed.strip_prefix("//")?.trim_start().strip_prefix(tag)?;
        // the tag is a word: `// @parameters` is a comment, not a `// @param`
        if rest.chars().next().is_some_and(|c| !c.is_whitespace()) {
            return None;
        }
        let at = start + (line.len() - trimmed.len());
        Some((at..at + trimmed.trim_end().len(), rest))
    })
}

/// Finds the `// @param` lines of one file.
pub fn parse_annotations(file: &str, text: &str, out: &mut Vec<Param>, errors: &mut Vec<Diagnostic>) {
    for (line, rest) in tagged_lines(text, "@param") {
        let err = |m: String, errors: &mut Vec<Diagnostic>| {
            let mut d = Diagnostic::at(Severity::Error, m, file, text, line.clone());
            d.label = "in this @param".into();
            d.notes
                .push("the form is `// @param name: f32 = 1.0 range(0, 2)`".into());
            errors.push(d);
        };
        let rest = rest.trim();
        let Some((name, rest)) = rest.split_once(':') else {
            err("a @param needs `name: type = default`".into(), errors);
            continue;
        };
        let name = name.trim();
        if !is_identifier(name) {
            err(format!("{name:?} is not a valid parameter name"), errors);
            continue;
        }
        if RESERVED.contains(&name) || name.starts_with("__") {
            err(
                format!("`{name}` is a WGSL keyword or reserved word; choose another parameter name"),
                errors,
            );
            continue;
        }
        let (ty_text, rest) = rest.split_once('=').unwrap_or((rest, ""));
        let Some(ty) = ParamType::parse(ty_text.trim()) else {
            err(
                format!(
                    "unsupported parameter type `{}`: use f32, i32, u32, vec2f, vec3f or vec4f",
                    ty_text.trim()
                ),
                errors,
            );
            continue;
        };
        let (default_text, range_text) = match rest.find("range(") {
            Some(i) => (&rest[..i], Some(&rest[i + 6..])),
            None => (rest, None),
        };
        if default_text.trim().is_empty() {
            err(format!("parameter `{name}` needs a default value (`= ...`)"), errors);
            continue;
        }
        let default = match parse_values(ty, default_text) {
            Ok(v) => v,
            Err(m) => {
                err(format!("bad default for `{name}`: {m}"), errors);
                continue;
            }
        };
        let range = match range_text {
            None => None,
            Some(r) => {
                let inner = r.trim().strip_suffix(')').unwrap_or(r).trim();
                let parsed = inner
                    .split_once(',')
                    .and_then(|(a, b)| Some((a.trim().parse::<f32>().ok()?, b.trim().parse::<f32>().ok()?)));
                match parsed {
                    Some((lo, hi)) if lo <= hi && lo.is_finite() && hi.is_finite() => Some((lo, hi)),
                    _ => {
                        err(
                            format!("bad range for `{name}`: expected range(min, max) with min <= max"),
                            errors,
                        );
                        continue;
                    }
                }
            }
        };
        if let Some((lo, hi)) = range {
            if default[..ty.components()].iter().any(|v| *v < lo || *v > hi) {
                err(
                    format!("the default of `{name}` lies outside range({lo}, {hi})"),
                    errors,
                );
                continue;
            }
        }
        if out.iter().any(|p| p.name == name) {
            err(format!("parameter `{name}` is declared twice"), errors);
            continue;
        }
        let line_no = super::diagnostics::position(text, line.start).line;
        out.push(Param {
            name: name.into(),
            ty,
            default,
            range,
            declared_at: format!("{file}:{line_no}"),
            offset: 0,
        });
    }
}

impl ParamLayout {
    /// Lays the parameters out as WGSL would.
    pub fn new(mut params: Vec<Param>) -> ParamLayout {
        let mut offset = 0u32;
        for p in &mut params {
            let (align, size) = p.ty.layout();
            offset = offset.div_ceil(align) * align;
            p.offset = offset;
            offset += size;
        }
        ParamLayout {
            params,
            size: offset.div_ceil(16).max(1) * 16,
        }
    }

    /// The WGSL declaration spliced after the user's code.
    pub fn wgsl(&self) -> String {
        let mut s = String::from("struct Params {\n");
        if self.params.is_empty() {
            s.push_str("    _none: f32,\n");
        }
        for p in &self.params {
            s.push_str(&format!("    {}: {},\n", p.name, p.ty.wgsl()));
        }
        s.push_str("}\n@group(0) @binding(1) var<uniform> params: Params;\n");
        s
    }

    /// The defaults.
    pub fn defaults(&self) -> Vec<[f32; 4]> {
        self.params.iter().map(|p| p.default).collect()
    }

    /// Parses `name=value` into `values`, checking name, type and range.
    pub fn set(&self, values: &mut [[f32; 4]], assignment: &str) -> Result<(), ParamError> {
        let (name, value) = assignment
            .split_once('=')
            .ok_or_else(|| ParamError::Syntax(assignment.to_string()))?;
        let name = name.trim();
        let Some(i) = self.params.iter().position(|p| p.name == name) else {
            return Err(ParamError::Unknown {
                name: name.to_string(),
                known: self.params.iter().map(|p| p.name.clone()).collect(),
            });
        };
        let p = &self.params[i];
        let v = parse_values(p.ty, value).map_err(|message| ParamError::BadValue {
            name: name.to_string(),
            message,
        })?;
        if let Some((lo, hi)) = p.range {
            if let Some(bad) = v[..p.ty.components()].iter().find(|x| **x < lo || **x > hi) {
                return Err(ParamError::OutOfRange {
                    name: name.to_string(),
                    value: *bad,
                    range: (lo, hi),
                    declared_at: p.declared_at.clone(),
                });
            }
        }
        values[i] = v;
        Ok(())
    }

    /// The uniform buffer's bytes for `values`.
    pub fn bytes(&self, values: &[[f32; 4]]) -> Vec<u8> {
        let mut out = vec![0u8; self.size as usize];
        for (p, v) in self.params.iter().zip(values) {
            for k in 0..p.ty.components() {
                let word = match p.ty {
                    ParamType::I32 => (v[k] as i32).to_le_bytes(),
                    ParamType::U32 => (v[k] as u32).to_le_bytes(),
                    _ => v[k].to_le_bytes(),
                };
                let o = p.offset as usize + 4 * k;
                out[o..o + 4].copy_from_slice(&word);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_word_that_starts_with_the_tag_is_a_comment() {
        let (p, e) = parse("// @parameters of this shader: none\n// @param k: f32 = 1\n");
        assert!(e.is_empty(), "{e:?}");
        assert_eq!(p.len(), 1);
    }

    fn parse(src: &str) -> (Vec<Param>, Vec<Diagnostic>) {
        let (mut p, mut e) = (Vec::new(), Vec::new());
        parse_annotations("t.wgsl", src, &mut p, &mut e);
        (p, e)
    }

    #[test]
    fn annotations_parse() {
        let (p, e) = parse("// @param gloss: f32 = 32.0 range(1, 256)\n  // @param tint: vec3f = vec3(1, 0.5, 0)\n// @param n: u32 = 4\n");
        assert!(e.is_empty(), "{e:?}");
        assert_eq!(p.len(), 3);
        assert_eq!(p[0].range, Some((1.0, 256.0)));
        assert_eq!(p[1].default, [1.0, 0.5, 0.0, 0.0]);
        assert_eq!(p[1].declared_at, "t.wgsl:2");
    }

    #[test]
    fn bad_annotations_are_located() {
        let (_, e) = parse("\n// @param x: f64 = 1\n// @param y: f32 = 9 range(0, 1)\n// @param z: f32\n");
        assert_eq!(e.len(), 3);
        assert_eq!((e[0].start.line, e[0].start.column), (2, 1));
        assert!(e[1].message.contains("outside range"));
        assert!(e[2].message.contains("default"));
    }

    /// The layout agrees with naga's for a struct with every type.
    #[test]
    fn layout_matches_naga() {
        let (p, _) = parse("// @param a: f32 = 1\n// @param b: vec3f = 1\n// @param c: vec2f = 1\n// @param d: u32 = 1\n// @param e: vec4f = 1\n// @param f: i32 = -1\n");
        let layout = ParamLayout::new(p);
        let module = naga::front::wgsl::parse_str(&layout.wgsl()).unwrap();
        let mut l = naga::proc::Layouter::default();
        l.update(module.to_ctx()).unwrap();
        let (_, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some("Params"))
            .unwrap();
        let naga::TypeInner::Struct { members, span } = &ty.inner else {
            panic!()
        };
        assert_eq!(*span, layout.size);
        let ours: Vec<u32> = layout.params.iter().map(|p| p.offset).collect();
        let theirs: Vec<u32> = members.iter().map(|m| m.offset).collect();
        assert_eq!(ours, theirs);
        let bytes = layout.bytes(&layout.defaults());
        let f_off = layout.params[5].offset as usize;
        assert_eq!(i32::from_le_bytes(bytes[f_off..f_off + 4].try_into().unwrap()), -1);
    }

    #[test]
    fn reserved_names_are_refused_at_the_declaration() {
        let (p, e) = parse("// @param filter: f32 = 1\n");
        assert!(p.is_empty());
        assert!(e[0].message.contains("reserved"), "{}", e[0].message);
        assert_eq!(e[0].start.line, 1);
    }

    #[test]
    fn set_checks_names_and_ranges() {
        let (p, _) = parse("// @param gloss: f32 = 32.0 range(1, 256)\n");
        let layout = ParamLayout::new(p);
        let mut v = layout.defaults();
        layout.set(&mut v, "gloss=64").unwrap();
        assert_eq!(v[0][0], 64.0);
        assert!(layout
            .set(&mut v, "glos=1")
            .unwrap_err()
            .to_string()
            .contains("this shader has: gloss"));
        assert!(layout
            .set(&mut v, "gloss=1000")
            .unwrap_err()
            .to_string()
            .contains("outside range(1, 256)"));
        assert!(layout.set(&mut v, "gloss=abc").is_err());
    }
}
