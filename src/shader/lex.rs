//! A small WGSL tokenizer for the checks rastertoy makes before naga parses a file:
//! directives to hoist, hook functions and their attributes, module-scope names,
//! statement sizes. It skips whitespace and comments (nested block comments included)
//! and never fails: whatever it does not know is punctuation.

use std::ops::Range;

/// What a token is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Ident,
    Number,
    /// one character of punctuation (`{`, `;`, `@`, `<`, …)
    Punct(char),
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Token {
    pub kind: Kind,
    /// byte range in the text
    pub range: Range<usize>,
}

impl Token {
    pub fn text<'a>(&self, src: &'a str) -> &'a str {
        &src[self.range.clone()]
    }

    pub fn is(&self, src: &str, word: &str) -> bool {
        self.kind == Kind::Ident && self.text(src) == word
    }

    pub fn punct(&self, c: char) -> bool {
        self.kind == Kind::Punct(c)
    }
}

/// The tokens of `src`, and where an unterminated block comment starts (if one does).
pub fn tokens(src: &str) -> (Vec<Token>, Option<usize>) {
    lex(src, true)
}

/// [`tokens`] of GLSL text, whose block comments do not nest (`/* a /* b */` ends there).
pub fn glsl_tokens(src: &str) -> (Vec<Token>, Option<usize>) {
    lex(src, false)
}

fn lex(src: &str, nesting: bool) -> (Vec<Token>, Option<usize>) {
    let b = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if c == b'/' && b.get(i + 1) == Some(&b'*') {
            let start = i;
            let mut depth = 0usize;
            loop {
                if i >= b.len() {
                    return (out, Some(start));
                }
                if b[i] == b'/' && b.get(i + 1) == Some(&b'*') && (nesting || depth == 0) {
                    depth += 1;
                    i += 2;
                } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if c.is_ascii_alphabetic() || c == b'_' || c >= 0x80 {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_' || b[i] >= 0x80) {
                i += 1;
            }
            // stay on a character boundary (identifiers may be Unicode)
            while i < b.len() && !src.is_char_boundary(i) {
                i += 1;
            }
            out.push(Token {
                kind: Kind::Ident,
                range: start..i,
            });
        } else if c.is_ascii_digit() || (c == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'.' || b[i] == b'_') {
                // an exponent's sign: 1e-5
                if (b[i] == b'e' || b[i] == b'E' || b[i] == b'p' || b[i] == b'P')
                    && matches!(b.get(i + 1), Some(b'-') | Some(b'+'))
                {
                    i += 1;
                }
                i += 1;
            }
            out.push(Token {
                kind: Kind::Number,
                range: start..i,
            });
        } else {
            let ch = src[i..].chars().next().unwrap_or('?');
            out.push(Token {
                kind: Kind::Punct(ch),
                range: i..i + ch.len_utf8(),
            });
            i += ch.len_utf8();
        }
    }
    (out, None)
}

/// The global directives at the start of a file (`enable …;`, `requires …;`,
/// `diagnostic(…);`): their byte ranges, each up to and with its `;`.
pub fn leading_directives(src: &str, toks: &[Token]) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut k = 0;
    while let Some(t) = toks.get(k) {
        if !(t.is(src, "enable") || t.is(src, "requires") || t.is(src, "diagnostic")) {
            break;
        }
        let Some(end) = toks[k..].iter().position(|t| t.punct(';')) else {
            break;
        };
        out.push(t.range.start..toks[k + end].range.end);
        k += end + 1;
    }
    out
}

/// A module-scope declaration: its keyword, name and where the name is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Declaration {
    pub keyword: String,
    pub name: String,
    pub range: Range<usize>,
    /// index of the keyword's token
    pub token: usize,
}

/// The module-scope declarations of a file (`fn`, `struct`, `alias`, `const`,
/// `override`, `var`), found at brace depth 0.
pub fn declarations(src: &str, toks: &[Token]) -> Vec<Declaration> {
    let mut out = Vec::new();
    let mut depth = 0i64;
    let mut k = 0;
    while k < toks.len() {
        let t = &toks[k];
        match t.kind {
            Kind::Punct('{') => depth += 1,
            Kind::Punct('}') => depth -= 1,
            Kind::Ident if depth == 0 => {
                let word = t.text(src);
                if matches!(word, "fn" | "struct" | "alias" | "const" | "override" | "var") {
                    // var<private> name: skip the address space
                    let mut n = k + 1;
                    if word == "var" && toks.get(n).is_some_and(|t| t.punct('<')) {
                        while n < toks.len() && !toks[n].punct('>') {
                            n += 1;
                        }
                        n += 1;
                    }
                    if let Some(name) = toks.get(n).filter(|t| t.kind == Kind::Ident) {
                        out.push(Declaration {
                            keyword: word.to_string(),
                            name: name.text(src).to_string(),
                            range: name.range.clone(),
                            token: k,
                        });
                    }
                }
            }
            _ => {}
        }
        k += 1;
    }
    out
}

/// The attributes (`@name` or `@name(...)`) right before token `k`: their ranges.
pub fn attributes_before(toks: &[Token], k: usize) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut i = k;
    loop {
        // an attribute ends with an identifier, or with its argument list's `)`
        let Some(prev) = i.checked_sub(1) else { break };
        let end = toks[prev].range.end;
        let name_at = if toks[prev].punct(')') {
            let mut depth = 0i64;
            let mut j = prev;
            loop {
                if toks[j].punct(')') {
                    depth += 1;
                } else if toks[j].punct('(') {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                match j.checked_sub(1) {
                    Some(p) => j = p,
                    None => return out,
                }
            }
            j.checked_sub(1)
        } else {
            Some(prev)
        };
        let Some(name_at) = name_at.filter(|&n| toks[n].kind == Kind::Ident) else {
            break;
        };
        let Some(at) = name_at.checked_sub(1).filter(|&a| toks[a].punct('@')) else {
            break;
        };
        out.push(toks[at].range.start..end);
        i = at;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(src: &str) -> Vec<String> {
        tokens(src).0.iter().map(|t| t.text(src).to_string()).collect()
    }

    #[test]
    fn comments_and_numbers() {
        assert_eq!(
            words("a /* b /* c */ d */ e // f\n1.5e-3 0x1fu .5"),
            ["a", "e", "1.5e-3", "0x1fu", ".5"]
        );
        assert_eq!(tokens("x /* open /* */").1, Some(2));
        assert_eq!(words("v.xyz += 1;"), ["v", ".", "xyz", "+", "=", "1", ";"]);
    }

    #[test]
    fn directives_declarations_attributes() {
        let src = "enable f16;\ndiagnostic(off, derivative_uniformity);\n@fragment fn fragment(in: Fragment) -> vec4<f32> { let max = 1.0; }\nvar<private> big: f32;\nstruct S { x: f32 }";
        let (t, _) = tokens(src);
        let d = leading_directives(src, &t);
        assert_eq!(
            d.iter().map(|r| &src[r.clone()]).collect::<Vec<_>>(),
            ["enable f16;", "diagnostic(off, derivative_uniformity);"]
        );
        let decls = declarations(src, &t);
        let names: Vec<(&str, &str)> = decls.iter().map(|d| (d.keyword.as_str(), d.name.as_str())).collect();
        assert_eq!(names, [("fn", "fragment"), ("var", "big"), ("struct", "S")]);
        let attrs = attributes_before(&t, decls[0].token);
        assert_eq!(attrs.iter().map(|r| &src[r.clone()]).collect::<Vec<_>>(), ["@fragment"]);
        let src = "@compute @workgroup_size(8, 8) fn f() {}";
        let (t, _) = tokens(src);
        let k = t.iter().position(|t| t.is(src, "fn")).unwrap();
        let attrs = attributes_before(&t, k);
        assert_eq!(
            attrs.iter().map(|r| &src[r.clone()]).collect::<Vec<_>>(),
            ["@workgroup_size(8, 8)", "@compute"]
        );
    }
}
