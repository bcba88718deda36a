//! naga's words as a WGSL user writes them: types in WGSL spelling (`vec3<f32>`, never
//! `Vector { size: Tri, … }`), no arena handles (`[12]`), operators as symbols, and the
//! user's renamed declarations (see compose.rs) under their own names.

use super::compose::SHADOW_PREFIX;

/// A parsed piece of Rust `Debug` output.
#[derive(Clone, Debug, PartialEq)]
enum Dv {
    /// `Name`, `Name(args)` or `Name { field: value }`
    Item(String, Vec<(String, Dv)>),
    /// `[12]`: an arena handle
    Handle(usize),
    Number(String),
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
}

impl Parser<'_> {
    fn ws(&mut self) {
        while self.i < self.s.len() && self.s[self.i] == b' ' {
            self.i += 1;
        }
    }

    fn eat(&mut self, c: u8) -> bool {
        self.ws();
        if self.s.get(self.i) == Some(&c) {
            self.i += 1;
            true
        } else {
            false
        }
    }

    fn word(&mut self) -> Option<String> {
        self.ws();
        let start = self.i;
        while self.i < self.s.len() && (self.s[self.i].is_ascii_alphanumeric() || self.s[self.i] == b'_') {
            self.i += 1;
        }
        (self.i > start).then(|| String::from_utf8_lossy(&self.s[start..self.i]).to_string())
    }

    fn value(&mut self, depth: usize) -> Option<Dv> {
        if depth > 16 {
            return None;
        }
        self.ws();
        if self.eat(b'[') {
            let n = self.word()?.parse().ok()?;
            return self.eat(b']').then_some(Dv::Handle(n));
        }
        let w = self.word()?;
        if w.as_bytes()[0].is_ascii_digit() {
            return Some(Dv::Number(w));
        }
        let mut fields = Vec::new();
        if self.eat(b'(') {
            loop {
                fields.push((String::new(), self.value(depth + 1)?));
                if self.eat(b')') {
                    break;
                }
                if !self.eat(b',') {
                    return None;
                }
            }
        } else if self.eat(b'{') {
            loop {
                if self.eat(b'}') {
                    break;
                }
                let name = self.word()?;
                if !self.eat(b':') {
                    return None;
                }
                fields.push((name, self.value(depth + 1)?));
                let _ = self.eat(b',');
            }
        }
        Some(Dv::Item(w, fields))
    }
}

impl Dv {
    fn field(&self, name: &str) -> Option<&Dv> {
        match self {
            Dv::Item(_, f) => f.iter().find(|(n, _)| n == name).map(|(_, v)| v),
            _ => None,
        }
    }

    fn arg(&self) -> Option<&Dv> {
        match self {
            Dv::Item(_, f) => f.first().map(|(_, v)| v),
            _ => None,
        }
    }

    fn name(&self) -> &str {
        match self {
            Dv::Item(n, _) => n,
            _ => "",
        }
    }
}

fn scalar(v: &Dv) -> Option<String> {
    let v = if v.name() == "Scalar" && v.field("kind").is_none() {
        v.arg()?
    } else {
        v
    };
    let width: u32 = match v.field("width")? {
        Dv::Number(n) => n.parse().ok()?,
        _ => return None,
    };
    Some(match v.field("kind")?.name() {
        "Float" => format!("f{}", width * 8),
        "Sint" => format!("i{}", width * 8),
        "Uint" => format!("u{}", width * 8),
        "Bool" => "bool".into(),
        "AbstractFloat" => "an abstract float (a literal such as 1.0)".into(),
        "AbstractInt" => "an abstract integer (a literal such as 1)".into(),
        _ => return None,
    })
}

fn size(v: &Dv) -> Option<&'static str> {
    Some(match v.name() {
        "Bi" => "2",
        "Tri" => "3",
        "Quad" => "4",
        _ => return None,
    })
}

fn space(v: &Dv) -> String {
    match v.name() {
        "Storage" => "storage".into(),
        other => other.to_lowercase(),
    }
}

/// The WGSL spelling of a `TypeInner` (or `Scalar`) in Debug form.
fn wgsl(v: &Dv, module: Option<&naga::Module>) -> Option<String> {
    let handle_type = |h: &Dv| match (h, module) {
        (Dv::Handle(n), Some(m)) => m.types.iter().nth(*n).map(|(t, _)| super::ty_to_string(m, t)),
        _ => None,
    };
    Some(match v {
        Dv::Handle(_) => handle_type(v)?,
        Dv::Number(_) => return None,
        Dv::Item(name, _) => match name.as_str() {
            "Scalar" => scalar(v)?,
            "Vector" => format!("vec{}<{}>", size(v.field("size")?)?, scalar(v.field("scalar")?)?),
            "Matrix" => format!(
                "mat{}x{}<{}>",
                size(v.field("columns")?)?,
                size(v.field("rows")?)?,
                scalar(v.field("scalar")?)?
            ),
            "Atomic" => format!("atomic<{}>", scalar(v.arg()?)?),
            "Pointer" => format!(
                "ptr<{}, {}>",
                space(v.field("space")?),
                handle_type(v.field("base")?).unwrap_or_else(|| "…".into())
            ),
            "ValuePointer" => {
                let s = scalar(v.field("scalar")?)?;
                let inner = match v.field("size").and_then(|s| s.arg()) {
                    Some(n) => format!("vec{}<{s}>", size(n)?),
                    None => s,
                };
                format!("ptr<{}, {inner}>", space(v.field("space")?))
            }
            "Array" => {
                let base = handle_type(v.field("base")?).unwrap_or_else(|| "…".into());
                match v.field("size")? {
                    s if s.name() == "Constant" => match s.arg() {
                        Some(Dv::Number(n)) => format!("array<{base}, {n}>"),
                        _ => format!("array<{base}, N>"),
                    },
                    _ => format!("array<{base}>"),
                }
            }
            "Struct" => "a struct".into(),
            "Sampler" => match v.field("comparison")?.name() {
                "true" => "sampler_comparison".into(),
                _ => "sampler".into(),
            },
            "Image" => {
                let dim = match v.field("dim")?.name() {
                    "D1" => "1d",
                    "D2" => "2d",
                    "D3" => "3d",
                    "Cube" => "cube",
                    _ => return None,
                };
                let arrayed = if v.field("arrayed")?.name() == "true" {
                    "_array"
                } else {
                    ""
                };
                let class = v.field("class")?;
                match class.name() {
                    "Sampled" => {
                        let kind = match class.field("kind")?.name() {
                            "Float" => "f32",
                            "Sint" => "i32",
                            _ => "u32",
                        };
                        let ms = if class.field("multi")?.name() == "true" {
                            "multisampled_"
                        } else {
                            ""
                        };
                        format!("texture_{ms}{dim}{arrayed}<{kind}>")
                    }
                    "Depth" => format!("texture_depth_{dim}{arrayed}"),
                    "Storage" => format!(
                        "texture_storage_{dim}{arrayed}<{}, {}>",
                        class.field("format")?.name().to_lowercase(),
                        class
                            .field("access")?
                            .name()
                            .to_lowercase()
                            .replace("store", "write")
                            .replace("load", "read")
                    ),
                    _ => return None,
                }
            }
            _ => return None,
        },
    })
}

/// Debug names of naga's binary operators and their WGSL symbols.
const OPERATORS: [(&str, &str); 18] = [
    ("Add", "+"),
    ("Subtract", "-"),
    ("Multiply", "*"),
    ("Divide", "/"),
    ("Modulo", "%"),
    ("Equal", "=="),
    ("NotEqual", "!="),
    ("LessEqual", "<="),
    ("GreaterEqual", ">="),
    ("Less", "<"),
    ("Greater", ">"),
    ("And", "&"),
    ("ExclusiveOr", "^"),
    ("InclusiveOr", "|"),
    ("LogicalAnd", "&&"),
    ("LogicalOr", "||"),
    ("ShiftLeft", "<<"),
    ("ShiftRight", ">>"),
];

/// The WGSL symbol of a naga binary operator's Debug name.
pub fn operator(debug: &str) -> &str {
    OPERATORS.iter().find(|(n, _)| *n == debug).map_or(debug, |(_, s)| s)
}

/// Words that start a Debug form of a type.
const TYPE_WORDS: [&str; 13] = [
    "Scalar",
    "Vector",
    "Matrix",
    "Atomic",
    "Pointer",
    "ValuePointer",
    "Array",
    "Struct",
    "Image",
    "Sampler",
    "Handle",
    "Some(",
    "None",
];

/// `text` with naga's internal spellings replaced (see the module comment). `module`
/// resolves type handles to their names.
pub fn readable(text: &str, module: Option<&naga::Module>) -> String {
    let mut text = text.replace(SHADOW_PREFIX, "");
    // "Expression [4] is invalid: …" says nothing the rest does not
    while let Some(i) = text.find("Expression [") {
        let Some(j) = text[i..].find("] is invalid: ").map(|j| i + j) else {
            break;
        };
        text.replace_range(i..j + "] is invalid: ".len(), "");
    }
    text = text
        .replace("{AbstractFloat}", "abstract float")
        .replace("{AbstractInt}", "abstract int");
    // "Function [18] 'fragment' is invalid" and kin: name the thing
    for (what, word) in [
        ("Function", "function"),
        ("Global variable", "global variable"),
        ("Local variable", "local variable"),
        ("Constant", "constant"),
        ("Override", "override"),
        ("Type", "type"),
    ] {
        let pat = format!("{what} [");
        while let Some(i) = text.find(&pat) {
            let Some(j) = text[i..].find("] '").map(|j| i + j) else {
                break;
            };
            let Some(k) = text[j + 3..].find('\'').map(|k| j + 3 + k) else {
                break;
            };
            let name = text[j + 3..k].to_string();
            text = format!("{}{word} `{name}`{}", &text[..i], &text[k + 1..]);
        }
    }
    // Debug forms of types, handles, and Some(...) around them
    let mut out = String::new();
    let mut rest = text.as_str();
    'scan: while !rest.is_empty() {
        let boundary = out.chars().last().is_none_or(|c| !c.is_ascii_alphanumeric());
        if boundary && (rest.starts_with('[') || TYPE_WORDS.iter().any(|w| rest.starts_with(w))) {
            let mut p = Parser {
                s: rest.as_bytes(),
                i: 0,
            };
            if let Some(mut v) = p.value(0) {
                // Some(x), Handle(x): the x
                while matches!(v.name(), "Some" | "Handle") {
                    match v.arg() {
                        Some(a) => v = a.clone(),
                        None => break,
                    }
                }
                let says_type = out.trim_end().to_lowercase().ends_with("type");
                let spelled = match (&v, says_type) {
                    (Dv::Handle(_), false) => Some("this expression".to_string()),
                    (Dv::Item(n, _), _) if n == "None" => Some("nothing".to_string()),
                    _ => wgsl(&v, module).map(|s| format!("`{s}`")),
                };
                if let Some(s) = spelled {
                    out.push_str(&s);
                    rest = &rest[p.i..];
                    continue 'scan;
                }
            }
        }
        let c = rest.chars().next().unwrap_or(' ');
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    let mut out = out.replace("naga::ir::Function this expression", "in this function");
    // naga's labels name the arena they point into: "naga::ir::GlobalVariable [3]"
    while let Some(i) = out.find("naga::ir::") {
        let rest = &out[i + "naga::ir::".len()..];
        let word = rest.chars().take_while(|c| c.is_ascii_alphanumeric()).count();
        let tail = rest[word..]
            .strip_prefix(" this expression")
            .unwrap_or(&rest[word..])
            .to_string();
        out = format!("{}here{tail}", &out[..i]);
    }
    // naga's own words for the common mistakes
    for (naga, plain) in [
        (
            "Abstract types may only appear in constant expressions",
            "this value has no concrete type here (an abstract number): check the types the operator combines, or write the literal with a type (`1.0`, `1i`, `1u`)",
        ),
        ("Cannot access at the index", "this index is outside the array"),
        (
            "Type isn't compatible with address space Handle",
            "a module-scope `var` needs an address space, such as `var<private> name: f32;`",
        ),
    ] {
        out = out.replace(naga, plain);
    }
    if out.contains("Accessing with index") && out.contains("can't be done") {
        out = "this cannot be indexed with that: an index must be an `i32` or `u32`, into an array, vector or matrix"
            .into();
    }
    for (debug, symbol) in OPERATORS {
        out = out.replace(&format!("Operation {debug} "), &format!("`{symbol}` "));
    }
    out
}

/// Levenshtein distance (for "did you mean").
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// The nearest of `candidates` to `name`, if near enough to be a typo.
pub fn did_you_mean<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).clamp(1, 3);
    candidates
        .into_iter()
        .filter(|c| *c != name && !c.starts_with("rt_") && !c.starts_with("Rt"))
        .map(|c| (distance(&name.to_lowercase(), &c.to_lowercase()), distance(name, c), c))
        .filter(|(d, _, _)| *d <= limit)
        .min_by_key(|(d, exact, c)| (*d, *exact, c.len()))
        .map(|(_, _, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn debug_types_become_wgsl() {
        let m = "Operation Multiply can't work with [1] (of type Vector { size: Tri, scalar: Scalar { kind: Float, width: 4 } }) and [2] (of type Vector { size: Bi, scalar: Scalar { kind: Float, width: 4 } })";
        assert_eq!(
            readable(m, None),
            "`*` can't work with this expression (of type `vec3<f32>`) and this expression (of type `vec2<f32>`)"
        );
        assert_eq!(
            readable(
                "Image { dim: D2, arrayed: false, class: Sampled { kind: Float, multi: false } }",
                None
            ),
            "`texture_2d<f32>`"
        );
        assert_eq!(
            readable("Atomic(Scalar { kind: Uint, width: 4 })", None),
            "`atomic<u32>`"
        );
        assert_eq!(
            readable("in Function [3] 'rt_shadow_max' and Global variable [6] 'input'", None),
            "in function `max` and global variable `input`"
        );
        assert_eq!(
            readable("Accessing [3] via a negative index", None),
            "Accessing this expression via a negative index"
        );
        assert_eq!(
            readable(
                "The `return` expression Some([49]) does not match the declared return type None",
                None
            ),
            "The `return` expression this expression does not match the declared return type nothing"
        );
    }

    #[test]
    fn suggestions() {
        assert_eq!(did_you_mean("materal", ["material", "matrix", "mat"]), Some("material"));
        assert_eq!(did_you_mean("materal", ["Material", "material"]), Some("material"));
        assert_eq!(did_you_mean("x", ["material"]), None);
        assert_eq!(did_you_mean("lamber", ["lambert", "rt_lamber"]), Some("lambert"));
    }
}
