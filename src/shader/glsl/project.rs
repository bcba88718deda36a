//! A Shadertoy shader of several passes, as a folder: `image.frag` and, beside it,
//! `buffer_a.frag` … `buffer_d.frag` and `common.frag` (or `.glsl`, `.fs`; the names may
//! be written `bufferA`, `buffer-a`, `Buffer A`, as other tools write them). Opening the
//! image file, or the folder, opens them all.

use super::EXTENSIONS;
use crate::shader::diagnostics::{Diagnostic, Severity};
use crate::shader::source::UserShader;
use std::path::{Path, PathBuf};

/// A pass's name, as a file's stem spells it: lower case, without `_`, `-` and spaces.
fn stem_key(path: &Path) -> Option<String> {
    let ext = path.extension()?.to_string_lossy().to_ascii_lowercase();
    if !EXTENSIONS.contains(&ext.as_str()) {
        return None;
    }
    let stem = path.file_stem()?.to_string_lossy().to_ascii_lowercase();
    Some(stem.chars().filter(|c| !matches!(c, '_' | '-' | ' ')).collect())
}

/// The stems of the parts of a folder, by their key: the four buffers, then Common.
const PARTS: [&str; 5] = ["buffera", "bufferb", "bufferc", "bufferd", "common"];

/// Whether `path` is a buffer or Common of a folder of passes (its folder holds an image
/// file): part of that shader, not a shader of its own.
pub fn is_part_file(path: &Path) -> bool {
    stem_key(path).is_some_and(|s| PARTS.contains(&s.as_str()))
        && path
            .parent()
            .and_then(|d| image_file(if d.as_os_str().is_empty() { Path::new(".") } else { d }))
            .is_some()
}

/// Whether `path` is the image pass of a folder of passes (a file named `image`).
pub fn is_image_file(path: &Path) -> bool {
    stem_key(path).as_deref() == Some("image")
}

/// The image pass file of folder `dir`, if it holds one.
pub fn image_file(dir: &Path) -> Option<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && is_image_file(p))
        .collect();
    found.sort();
    found.into_iter().next()
}

/// The shader file a path on the command line means: a folder of passes means its image
/// file; any other path is itself.
pub fn shader_path(path: &Path) -> PathBuf {
    if path.is_dir() {
        if let Some(image) = image_file(path) {
            return image;
        }
    }
    path.to_path_buf()
}

/// The passes of the folder whose image file is `image`: the buffers (index 0..4) and
/// Common, each read as a shader; errors for a part that cannot be read.
pub struct Parts {
    pub buffers: [Option<UserShader>; 4],
    pub common: Option<UserShader>,
}

pub fn parts(image: &UserShader) -> Result<Parts, Vec<Diagnostic>> {
    let mut out = Parts {
        buffers: Default::default(),
        common: None,
    };
    let path = Path::new(&image.name);
    if !is_image_file(path) {
        return Ok(out);
    }
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(out);
    };
    let mut files: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    files.sort();
    let mut errors = Vec::new();
    for f in files {
        let Some(k) = stem_key(&f).and_then(|s| PARTS.iter().position(|p| *p == s)) else {
            continue;
        };
        // the name as the image's is written (`dir/buffer_a.frag`)
        let name = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.join(f.file_name().unwrap_or_default()),
            _ => PathBuf::from(f.file_name().unwrap_or_default()),
        };
        let slot = if k < 4 { &mut out.buffers[k] } else { &mut out.common };
        if let Some(first) = slot {
            errors.push(Diagnostic::file_level(
                Severity::Error,
                format!("two files are the same pass: {} and {}", first.name, name.display()),
                &image.name,
            ));
            continue;
        }
        match UserShader::load(&name) {
            Ok(u) => {
                *slot = Some(UserShader {
                    include_dirs: image.include_dirs.clone(),
                    ..u
                })
            }
            Err(d) => errors.push(d),
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}
