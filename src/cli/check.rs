//! `rastertoy check`: validate shader files, as `render` would, without rendering.

use rastertoy::{Gpu, UserShader};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct CheckArgs {
    /// Shader files to validate
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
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
    for f in &args.files {
        let result = UserShader::load(f)
            .map_err(|d| vec![d])
            .and_then(|u| rastertoy::compose(&u, caps));
        // what render would refuse too: the file's `// rastertoy:` lines
        let result = result.and_then(|m| match super::check_default_lines(f) {
            Ok(()) => Ok(m),
            Err(e) => Err(vec![rastertoy::Diagnostic::file_level(
                rastertoy::shader::diagnostics::Severity::Error,
                e,
                &f.display().to_string(),
            )]),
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
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
