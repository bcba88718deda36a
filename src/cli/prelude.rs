//! `rastertoy prelude -o FILE`: the prelude as a WGSL file of its own, for editors whose
//! language server knows nothing of rastertoy (wgsl-analyzer: docs/editors.md). Every
//! declaration a shader may use, with its comments; the screen passes' functions as
//! declarations whose bodies are stand-ins (rastertoy's own bodies read its internal
//! bindings); with a shader, its `// @param`s as `params`.

use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct PreludeArgs {
    /// A shader whose `// @param`s are written as `params` (without one, `params` is left
    /// out: each file declares its own)
    pub shader: Option<PathBuf>,
    /// Where to write it (- for stdout)
    #[arg(short, long, default_value = "-")]
    pub output: PathBuf,
}

/// The prelude's text: the shading prelude, the screen passes' constants, structs and
/// functions (stand-in bodies), and `params_wgsl` (a shader's `Params`) when given.
pub fn prelude_text(params_wgsl: Option<&str>) -> String {
    let mut out = format!(
        "// rastertoy {} prelude: what every rastertoy shader can use without declaring it\n\
         // (docs/shader-api.md). Written by `rastertoy prelude` for editors; rastertoy itself\n\
         // never reads this file. The screen passes' functions have stand-in bodies here.\n\n",
        env!("CARGO_PKG_VERSION")
    );
    out.push_str(rastertoy::shader::compose::PRELUDE);
    out.push_str("\n// ---- screen passes (docs/shader-api.md, \"Screen passes\") ----\n\n");
    let passes = rastertoy::raster::wgsl::PASSES;
    // the constants and structs: everything before the first binding
    let head_end = passes.find("\n@group").unwrap_or(passes.len());
    let head = &passes[..head_end];
    // past the file's opening comment
    let body_start = head.find("\nconst").map_or(0, |i| i + 1);
    out.push_str(&head[body_start..]);
    out.push('\n');
    // the public functions, each with the comment above it and a stand-in body
    let lines: Vec<&str> = passes.lines().collect();
    for (i, l) in lines.iter().enumerate() {
        let Some(rest) = l.strip_prefix("fn ") else { continue };
        if rest.starts_with("rt_") {
            continue;
        }
        let mut k = i;
        while k > 0 && lines[k - 1].starts_with("//") {
            k -= 1;
        }
        for c in &lines[k..i] {
            out.push_str(c);
            out.push('\n');
        }
        let sig = l.trim_end().trim_end_matches('{').trim_end();
        let ret = sig.rsplit_once("->").map_or("vec4<f32>", |(_, r)| r.trim());
        out.push_str(&format!(
            "{sig} {{\n    var stand_in: {ret};\n    return stand_in;\n}}\n\n"
        ));
    }
    if let Some(p) = params_wgsl {
        out.push_str("// ---- this shader's // @param values ----\n\n");
        out.push_str(p);
    }
    out
}

pub fn prelude(args: PreludeArgs) -> ExitCode {
    let params = match &args.shader {
        None => None,
        Some(path) => {
            let user = match rastertoy::UserShader::load(path) {
                Ok(u) => u,
                Err(d) => {
                    rastertoy::shader::diagnostics::eprint_all(&[d]);
                    return ExitCode::from(1);
                }
            };
            // its parameters as rastertoy declares them (the whole shader composed: a
            // broken one says why and writes nothing)
            match rastertoy::compose(&user, naga::valid::Capabilities::all()) {
                Ok(m) => Some(m.params.wgsl()),
                Err(d) => {
                    rastertoy::shader::diagnostics::eprint_all(&d);
                    return ExitCode::from(1);
                }
            }
        }
    };
    let text = prelude_text(params.as_deref());
    if args.output.as_os_str() == "-" {
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        // a closed pipe (`| head`) is not an error
        let _ = out.write_all(text.as_bytes()).and_then(|()| out.flush());
        return ExitCode::SUCCESS;
    }
    match rastertoy::input::write_atomically(&args.output, text.as_bytes()) {
        Ok(()) => {
            eprintln!("wrote {} ({} lines)", args.output.display(), text.lines().count());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: cannot write {}: {e}", args.output.display());
            ExitCode::from(1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The written prelude is WGSL that naga accepts on its own, with and without a
    /// shader's parameters, and it declares the passes' functions.
    #[test]
    fn the_prelude_file_is_valid_wgsl() {
        for params in [
            None,
            Some("struct Params {\n    gloss: f32,\n}\n@group(0) @binding(1) var<uniform> params: Params;\n"),
        ] {
            let text = prelude_text(params);
            let module = naga::front::wgsl::parse_str(&text).unwrap_or_else(|e| panic!("{}", e.emit_to_string(&text)));
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
                .validate(&module)
                .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&text)));
            for f in ["scene_at", "load_channel", "sample_channel", "lambert", "blinn_phong"] {
                assert!(text.contains(&format!("fn {f}(")), "{f}");
            }
            assert!(!text.contains("fn rt_pass"), "internal functions");
        }
    }
}
