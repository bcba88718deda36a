//! A user's shader file: read with a size cap, checked for UTF-8 and NUL bytes.

use super::diagnostics::{Diagnostic, Severity};

/// The largest user source accepted, in bytes.
pub const MAX_SOURCE_BYTES: usize = crate::input::MAX_SHADER_BYTES as usize;

/// A shader file's text, read through the guarded reader (for the `// rastertoy:` lines,
/// before any diagnostics).
pub fn read_text_file(path: &std::path::Path) -> Result<String, crate::input::ReadError> {
    let bytes = crate::input::read_capped(path, "shader", crate::input::MAX_SHADER_BYTES)?;
    String::from_utf8(bytes).map_err(|_| crate::input::ReadError::NotUtf8 {
        path: path.to_path_buf(),
    })
}

/// A user's shader file as read from disk.
#[derive(Clone, Debug, Default)]
pub struct UserShader {
    /// The path as the user gave it (diagnostics print it as is).
    pub name: String,
    pub text: String,
    /// Folders an `#include` may read besides the root file's own folder and those
    /// below it (`--include-dir`)
    pub include_dirs: Vec<std::path::PathBuf>,
    /// Files whose text is not what is on disk (an editor's unsaved buffers, by
    /// canonical path): an `#include` of one reads this text
    pub unsaved: std::sync::Arc<Vec<(std::path::PathBuf, String)>>,
}

/// The default shader, embedded so that rastertoy runs with no files at all.
pub const DEFAULT_SHADER: &str = include_str!("../../playground/default.wgsl");

/// The embedded default shader's name in diagnostics.
pub const DEFAULT_NAME: &str = "playground/default.wgsl";

impl UserShader {
    /// A shader named `name` (as diagnostics print it) of `text`, its includes confined
    /// to its own folder.
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> UserShader {
        UserShader {
            name: name.into(),
            text: text.into(),
            include_dirs: Vec::new(),
            unsaved: Default::default(),
        }
    }

    /// The embedded default (`playground/default.wgsl`).
    pub fn default_shader() -> UserShader {
        UserShader {
            name: DEFAULT_NAME.to_string(),
            text: DEFAULT_SHADER.to_string(),
            include_dirs: Vec::new(),
            unsaved: Default::default(),
        }
    }

    /// Whether this is the embedded default shader.
    pub fn is_default(&self) -> bool {
        self.name == DEFAULT_NAME && self.text == DEFAULT_SHADER
    }

    /// Reads a file; refuses what is not a regular file, too large, not UTF-8, or holds
    /// NUL bytes.
    pub fn load(path: &std::path::Path) -> Result<UserShader, Diagnostic> {
        let name = path.display().to_string();
        let err = |m: String| Diagnostic::file_level(Severity::Error, m, &name);
        if path.is_dir() {
            return Err(err(format!(
                "{name} is a folder, and no image pass is in it: a folder of Shadertoy passes holds image.frag \
                 (or image.glsl) and, beside it, buffer_a.frag … buffer_d.frag and common.frag"
            )));
        }
        let bytes = crate::input::read_capped(path, "shader", crate::input::MAX_SHADER_BYTES)
            .map_err(|e| err(e.to_string()))?;
        UserShader::from_bytes(&name, &bytes)
    }

    /// Checks and wraps raw bytes.
    pub fn from_bytes(name: &str, bytes: &[u8]) -> Result<UserShader, Diagnostic> {
        if bytes.len() > MAX_SOURCE_BYTES {
            return Err(Diagnostic::file_level(
                Severity::Error,
                format!(
                    "{name} is {} bytes; shader files are limited to {MAX_SOURCE_BYTES} bytes",
                    bytes.len()
                ),
                name,
            ));
        }
        let text = match std::str::from_utf8(bytes) {
            Ok(t) => t,
            Err(e) => {
                let valid = &bytes[..e.valid_up_to()];
                let text = String::from_utf8_lossy(valid);
                let mut d = Diagnostic::at(
                    Severity::Error,
                    "the file is not valid UTF-8",
                    name,
                    &text,
                    text.len()..text.len(),
                );
                d.label = format!("invalid byte 0x{:02x} here", bytes[e.valid_up_to()]);
                return Err(d);
            }
        };
        if let Some(i) = text.find('\0') {
            let mut d = Diagnostic::at(Severity::Error, "the file contains a NUL byte", name, text, i..i + 1);
            d.label = "NUL".into();
            return Err(d);
        }
        Ok(UserShader {
            name: name.to_string(),
            text: text.to_string(),
            include_dirs: Vec::new(),
            unsaved: Default::default(),
        })
    }
}
