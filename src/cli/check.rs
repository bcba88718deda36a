//! `rastertoy check`: validate shader files and meshes, as `render` would, without
//! rendering.

use rastertoy::shader::diagnostics::Severity;
use rastertoy::{Diagnostic, Gpu, Mesh, UserShader};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct CheckArgs {
    /// Shader files to validate (a .obj, .gltf or .glb is checked as a mesh)
    #[arg(required_unless_present = "mesh")]
    pub files: Vec<PathBuf>,
    /// A mesh to check as render would load it, without rendering (OBJ or glTF; repeatable)
    #[arg(long, value_name = "FILE")]
    pub mesh: Vec<PathBuf>,
    /// A folder the shaders' `#include`s may read besides their own folder and those
    /// below it (repeatable)
    #[arg(long, value_name = "DIR")]
    pub include_dir: Vec<PathBuf>,
    /// Output format: text (codespan-style, on stderr) or json (an array of diagnostics on stdout)
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Text,
    Json,
}

pub fn check(args: CheckArgs) -> ExitCode {
    // Validate against what this machine's device would accept, when there is one.
    let caps = match Gpu::new() {
        Ok(g) => rastertoy::shader::capabilities(g.device.features()),
        Err(_) => naga::valid::Capabilities::default(),
    };
    let mut ok = true;
    let mut all = Vec::new();
    let is_mesh = |f: &Path| {
        f.extension()
            .is_some_and(|e| ["obj", "gltf", "glb"].iter().any(|m| e.eq_ignore_ascii_case(m)))
    };
    let (meshes, shaders): (Vec<&PathBuf>, Vec<&PathBuf>) = args.files.iter().partition(|f| is_mesh(f));
    for f in args.mesh.iter().chain(meshes) {
        let diagnostics = match check_mesh(f) {
            Ok(said) => {
                if args.format == Format::Text {
                    println!("{said}");
                }
                Vec::new()
            }
            Err(d) => {
                ok = false;
                vec![d]
            }
        };
        match args.format {
            Format::Text => rastertoy::shader::diagnostics::eprint_all(&diagnostics),
            Format::Json => all.extend(diagnostics.iter().map(|d| d.json())),
        }
    }
    // a refused `// rastertoy:` option is a usage error, as in render and run
    let mut usage = false;
    let shaders: Vec<PathBuf> = shaders
        .into_iter()
        .map(|f| rastertoy::shader::glsl::project::shader_path(f))
        .collect();
    for f in &shaders {
        // what render would refuse too: the file's `// rastertoy:` lines, and the scene
        // they set
        let lines = super::check_default_lines(f).map_err(|e| {
            let m = match e {
                super::LineError::Usage(m) => {
                    usage = true;
                    m
                }
                super::LineError::Scene(m) => m,
            };
            vec![Diagnostic::file_level(Severity::Error, m, &f.display().to_string())]
        });
        let result = lines.and_then(|()| {
            UserShader::load(f)
                .map(|u| UserShader {
                    include_dirs: args.include_dir.clone(),
                    ..u
                })
                .map_err(|d| vec![d])
                .and_then(|u| rastertoy::compose(&u, caps))
        });
        let diagnostics = match result {
            Ok(m) => {
                if args.format == Format::Text {
                    println!("{}: ok", f.display());
                }
                m.warnings
            }
            Err(d) => {
                ok = false;
                d
            }
        };
        match args.format {
            Format::Text => rastertoy::shader::diagnostics::eprint_all(&diagnostics),
            Format::Json => all.extend(diagnostics.iter().map(|d| d.json())),
        }
    }
    if args.format == Format::Json {
        println!("{}", serde_json::Value::Array(all));
    }
    if usage {
        ExitCode::from(2)
    } else if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// A mesh as `render` would load it: "m.gltf: ok, 12 triangles and 24 vertices" and
/// what the loader says of the file, or the error.
fn check_mesh(f: &Path) -> Result<String, Diagnostic> {
    let name = f.display().to_string();
    let mesh = Mesh::load(&name).map_err(|e| Diagnostic::file_level(Severity::Error, e.to_string(), &name))?;
    let mut said = format!(
        "{name}: ok, {} and {}",
        rastertoy::plural(mesh.triangle_count() as u64, "triangle"),
        match mesh.positions.len() {
            1 => "1 vertex".to_string(),
            n => format!("{n} vertices"),
        }
    );
    for n in &mesh.notes {
        said.push_str(&format!("\nnote: {n}"));
    }
    Ok(said)
}
