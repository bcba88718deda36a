//! Every file rastertoy reads for the user (shaders, includes, meshes, textures) comes
//! through [`read_capped`]: a regular file only (a FIFO would block, a device never
//! ends), and never more than its kind's cap plus one byte, so that a wrong path costs
//! an error, not the machine's memory.

use std::io::Read;
use std::path::{Path, PathBuf};

/// Shader files and includes.
pub const MAX_SHADER_BYTES: u64 = 4 << 20;
/// OBJ files: 2 GiB holds a scan of some 20 million triangles.
pub const MAX_MESH_BYTES: u64 = 2 << 30;
/// Image files (PNG, JPEG).
pub const MAX_IMAGE_BYTES: u64 = 512 << 20;

/// Why a user's file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// It does not exist, or cannot be opened or read.
    #[error("cannot read {}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    /// A folder, a FIFO, a device or a socket.
    #[error("{} is not a regular file ({kind}): a {what} must be a file", path.display())]
    NotAFile {
        path: PathBuf,
        kind: &'static str,
        what: String,
    },
    /// Past its kind's cap.
    #[error("{} is more than {cap} bytes ({}): {what} files are limited to that", path.display(), human(*cap))]
    TooLarge { path: PathBuf, cap: u64, what: String },
    /// A text file that is not UTF-8.
    #[error("{} is not valid UTF-8", path.display())]
    NotUtf8 { path: PathBuf },
}

/// Reads `path`, a `what` ("shader", "mesh", "texture") of at most `cap` bytes.
/// The error names the file and what is wrong.
pub fn read_capped(path: &Path, what: &str, cap: u64) -> Result<Vec<u8>, ReadError> {
    let io = |source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(ReadError::NotAFile {
            path: path.to_path_buf(),
            kind: kind(&meta),
            what: what.to_string(),
        });
    }
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::with_capacity(meta.len().min(cap) as usize);
    file.take(cap + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > cap {
        return Err(ReadError::TooLarge {
            path: path.to_path_buf(),
            cap,
            what: what.to_string(),
        });
    }
    Ok(bytes)
}

fn kind(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if meta.is_dir() {
        "a folder"
    } else {
        "not a plain file"
    }
}

/// 4194304 → "4 MiB".
pub fn human(bytes: u64) -> String {
    match bytes {
        b if b >= 1 << 30 && b % (1 << 30) == 0 => format!("{} GiB", b >> 30),
        b if b >= 1 << 20 => format!("{} MiB", b >> 20),
        b => format!("{b} bytes"),
    }
}

/// Why an image could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The extension is not one rastertoy writes.
    #[error("cannot write {}: rastertoy writes .png (or .jpg) images, not {}", path.display(), extension_words(extension))]
    Format { path: PathBuf, extension: Option<String> },
    /// The folder is missing, or is a file.
    #[error("cannot write {}: {}", path.display(), folder_words(folder))]
    Folder { path: PathBuf, folder: PathBuf },
    /// The temporary file could not be made in the folder.
    #[error("cannot write into {}: {source}", folder.display())]
    Create { folder: PathBuf, source: std::io::Error },
    /// Writing, syncing or renaming failed.
    #[error("cannot write {}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    /// The encoder failed.
    #[error("cannot write {}: {source}", path.display())]
    Encode { path: PathBuf, source: image::ImageError },
    /// A file name longer than a file system takes (255 bytes).
    #[error("cannot write {}: its file name is {bytes} bytes, and file systems take at most 255", path.display())]
    NameTooLong { path: PathBuf, bytes: usize },
}

/// Whether a file system takes `path`'s file name (at most 255 bytes), checked before
/// any work rather than when the file is written.
pub fn check_name_length(path: &Path) -> Result<(), WriteError> {
    let bytes = path.file_name().map_or(0, |n| n.as_encoded_bytes().len());
    if bytes > 255 {
        return Err(WriteError::NameTooLong {
            path: path.to_path_buf(),
            bytes,
        });
    }
    Ok(())
}

fn extension_words(extension: &Option<String>) -> String {
    extension
        .as_ref()
        .map_or("a file without an extension".to_string(), |e| format!(".{e}"))
}

fn folder_words(folder: &Path) -> String {
    if folder.exists() {
        format!("{} is a file, not a folder", folder.display())
    } else {
        format!("the folder {} does not exist", folder.display())
    }
}

/// The format `path` asks for (PNG or JPEG, by its extension) and its folder, which
/// must exist: checked before any work, so that a typo costs nothing.
pub fn check_image_path(path: &Path) -> Result<(image::ImageFormat, PathBuf), WriteError> {
    check_name_length(path)?;
    let extension = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    let format = match extension.as_deref() {
        Some("png") => image::ImageFormat::Png,
        Some("jpg") | Some("jpeg") => image::ImageFormat::Jpeg,
        _ => {
            return Err(WriteError::Format {
                path: path.to_path_buf(),
                extension,
            })
        }
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(WriteError::Folder {
            path: path.to_path_buf(),
            folder: dir,
        });
    }
    Ok((format, dir))
}

/// A new file to write `path`'s content into before it is renamed to `path`: hidden, in
/// the same folder (so the rename is atomic), named `.rt-<64 random bits>.tmp` (ending
/// in `.ext` when `ext` is given: ffmpeg picks the container by it) and created
/// exclusively, so that two writers of one output (two processes on a shared folder,
/// each pid 1 of its own container or on two hosts) never write the same temporary
/// file. Short: a final name of 255 bytes still has a temporary one.
/// The file is removed when the [`crate::process::Temporary`] is dropped unless it was
/// committed, and when the process ends at once (a `--timeout`).
pub fn create_temporary(path: &Path, ext: Option<&str>) -> std::io::Result<(crate::process::Temporary, std::fs::File)> {
    use std::hash::{BuildHasher, Hasher};
    static COUNT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    loop {
        // RandomState is seeded from the operating system's randomness, per process
        let mut h = std::collections::hash_map::RandomState::new().build_hasher();
        h.write_u64(COUNT.fetch_add(1, std::sync::atomic::Ordering::Relaxed));
        h.write_u128(
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos()),
        );
        h.write_u32(std::process::id());
        let name = match ext {
            Some(e) => format!(".rt-{:016x}.tmp.{e}", h.finish()),
            None => format!(".rt-{:016x}.tmp", h.finish()),
        };
        let tmp = dir.join(name);
        match std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => return Ok((crate::process::Temporary::new(tmp), f)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
}

/// Writes `bytes` to `path` through a temporary file renamed over it: a reader never
/// sees half a file.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let (tmp, mut file) = create_temporary(path, None)?;
    file.write_all(bytes)?;
    file.sync_all()?;
    drop(file);
    tmp.commit(path)
}

/// Whether a temporary name ([`create_temporary`]) belongs to rastertoy: what an
/// interrupted run may leave behind.
pub fn is_temporary(name: &str) -> bool {
    name.starts_with(".rt-") && name.contains(".tmp")
}

/// Writes `img` to `path` as PNG or JPEG (by its extension), without ever leaving a
/// partial file under that name or touching an existing file before the new one is
/// complete: the format is checked first, the image is encoded into a temporary file
/// in the same folder, and the temporary file is renamed over `path`.
pub fn write_image(path: &Path, img: &image::RgbaImage) -> Result<(), WriteError> {
    write_image_with(path, img, false)
}

/// As [`write_image`]; `fast`: PNG with fast compression and the Sub filter (a
/// sequence's frames, where encoding would otherwise hold the renderer back; files
/// about a seventh larger).
pub fn write_image_with(path: &Path, img: &image::RgbaImage, fast: bool) -> Result<(), WriteError> {
    write_image_as(path, img, fast, true)
}

/// As [`write_image`], only if no file is named `path`: a [`WriteError::Io`] of kind
/// [`std::io::ErrorKind::AlreadyExists`] otherwise (the window's screenshots, which
/// never replace one another).
pub fn write_new_image(path: &Path, img: &image::RgbaImage) -> Result<(), WriteError> {
    write_image_as(path, img, false, false)
}

fn write_image_as(path: &Path, img: &image::RgbaImage, fast: bool, replace: bool) -> Result<(), WriteError> {
    let (format, dir) = check_image_path(path)?;
    let file_name = path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let (tmp, file) = create_temporary(&dir.join(&file_name), None).map_err(|source| WriteError::Create {
        folder: dir.clone(),
        source,
    })?;
    let io = |source| WriteError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = out_file(file, format, img, fast).map_err(|e| match e {
        Failed::Encode(source) => WriteError::Encode {
            path: path.to_path_buf(),
            source,
        },
        Failed::Io(e) => io(e),
    })?;
    file.sync_all().map_err(io)?;
    if replace {
        tmp.commit(path).map_err(io)
    } else {
        tmp.commit_new(path).map_err(io)
    }
}

enum Failed {
    Encode(image::ImageError),
    Io(std::io::Error),
}

/// `img` encoded as `format` into `file`.
fn out_file(
    file: std::fs::File,
    format: image::ImageFormat,
    img: &image::RgbaImage,
    fast: bool,
) -> Result<std::fs::File, Failed> {
    let mut out = std::io::BufWriter::new(file);
    let encoded = match format {
        // JPEG has no alpha
        image::ImageFormat::Jpeg => image::DynamicImage::ImageRgba8(img.clone())
            .to_rgb8()
            .write_to(&mut out, format),
        image::ImageFormat::Png if fast => {
            use image::codecs::png::{CompressionType, FilterType, PngEncoder};
            img.write_with_encoder(PngEncoder::new_with_quality(
                &mut out,
                CompressionType::Fast,
                FilterType::Sub,
            ))
        }
        _ => img.write_to(&mut out, format),
    };
    encoded.map_err(Failed::Encode)?;
    out.into_inner().map_err(|e| Failed::Io(e.into_error()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_fifos_folders_and_big_files_are_refused() {
        let e = read_capped(Path::new("/dev/zero"), "shader", 16)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a regular file (a device)"), "{e}");
        let e = read_capped(Path::new("/tmp"), "mesh", 16).unwrap_err().to_string();
        assert!(e.contains("a folder"), "{e}");
        let dir = std::env::temp_dir().join(format!("rastertoy-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fifo = dir.join("fifo");
        let _ = std::fs::remove_file(&fifo);
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let e = read_capped(&fifo, "shader", 16).unwrap_err().to_string();
            assert!(e.contains("a FIFO"), "{e}");
        }
        let big = dir.join("big");
        std::fs::write(&big, [b'x'; 17]).unwrap();
        let e = read_capped(&big, "shader", 16).unwrap_err().to_string();
        assert!(e.contains("more than 16 bytes"), "{e}");
        std::fs::write(&big, [b'x'; 16]).unwrap();
        assert_eq!(read_capped(&big, "shader", 16).unwrap().len(), 16);
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Two writers of one output get two temporary files (created exclusively), named
    /// short and hidden, and a dropped one is removed.
    #[test]
    fn temporaries_are_unique_short_and_removed_when_dropped() {
        let dir = std::env::temp_dir().join(format!("rastertoy-tmp-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join(format!("{}.png", "n".repeat(251)));
        let (a, _) = create_temporary(&out, None).unwrap();
        let (b, _) = create_temporary(&out, None).unwrap();
        assert_ne!(a.path(), b.path());
        for t in [&a, &b] {
            let name = t.path().file_name().unwrap().to_string_lossy().to_string();
            assert!(is_temporary(&name) && name.len() < 30, "{name}");
            assert!(t.path().is_file());
        }
        let (video, _) = create_temporary(&out, Some("mp4")).unwrap();
        assert!(video.path().to_string_lossy().ends_with(".mp4"));
        let kept = a.path().to_path_buf();
        drop(b);
        a.commit(&out).unwrap();
        assert!(out.is_file() && !kept.exists());
        drop(video);
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        assert_eq!(left.len(), 1, "{left:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
