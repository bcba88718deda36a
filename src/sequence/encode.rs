//! Where a sequence's frames go, by the output's extension: image files (PNG, JPEG),
//! one GIF, one animated PNG, a video through `ffmpeg`, or raw RGBA on stdout. Every
//! file is written under a temporary name in its folder and renamed when complete, so
//! an interrupted run never leaves a partial file under the final name.

use crate::process::Temporary;
use image::RgbaImage;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why a sequence's frames could not be written.
#[derive(Debug, thiserror::Error)]
pub enum EncodeError {
    /// `-o`'s extension names no format rastertoy writes.
    #[error(
        "{}: the output's extension says what to write: .png or .jpg (one file per frame), .gif, \
         .apng (an animated PNG), .mp4, .webm, .mkv or .mov (a video, by ffmpeg), or - for raw RGBA on stdout",
        .0.display()
    )]
    UnknownFormat(PathBuf),
    /// A GIF's sides are 16-bit.
    #[error("a GIF is at most 65535 pixels a side, not {0}x{1}")]
    GifTooLarge(u32, u32),
    /// An APNG counts its frames in 32 bits.
    #[error("too many frames for one APNG")]
    TooManyFrames,
    /// The file could not be made, written or renamed.
    #[error("could not write {}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("could not write {}: {source}", path.display())]
    Gif { path: PathBuf, source: gif::EncodingError },
    #[error("could not write {}: {source}", path.display())]
    Png { path: PathBuf, source: png::EncodingError },
    /// A video needs ffmpeg on PATH.
    #[error(
        "{} needs ffmpeg, and there is none on PATH: install it (apt-get install ffmpeg), or write PNG \
         frames (-o frames/frame_####.png) and assemble them later with ffmpeg -framerate {fps} -i \
         frames/frame_%04d.png out.{extension}",
        path.display()
    )]
    NoFfmpeg { path: PathBuf, fps: f32, extension: String },
    #[error("could not start ffmpeg: {0}")]
    FfmpegStart(std::io::Error),
    /// ffmpeg closed its input.
    #[error("ffmpeg stopped taking frames for {} ({source}); its messages are above", path.display())]
    FfmpegStopped { path: PathBuf, source: std::io::Error },
    #[error("ffmpeg: {0}")]
    FfmpegWait(std::io::Error),
    /// ffmpeg ended with an error.
    #[error("ffmpeg failed ({status}) writing {}; its messages are above", path.display())]
    FfmpegFailed {
        path: PathBuf,
        status: std::process::ExitStatus,
    },
    /// Stdout was closed when rastertoy began (`>&-`).
    #[error("-o - writes the frames to stdout, and stdout is closed")]
    StdoutClosed,
    /// The program reading the raw frames went away.
    #[error("stdout: {0} (the program reading the frames stopped?)")]
    Stdout(std::io::Error),
    /// A frame after the sink was finished or abandoned.
    #[error("the {0} is closed")]
    Closed(&'static str),
    /// A GIF's indexed frame given to a sink of RGBA frames.
    #[error("an indexed frame where RGBA was expected")]
    Indexed,
    /// Image files are not a sink.
    #[error("image files are written one per frame, not by a sink")]
    NotASink,
    /// An image file of a sequence.
    #[error(transparent)]
    Image(#[from] crate::input::WriteError),
    /// The writers ended before the frames did.
    #[error("the writer stopped")]
    WriterStopped,
    /// A worker's error, as the other frames report it.
    #[error(transparent)]
    Worker(std::sync::Arc<EncodeError>),
}

/// What `-o` asks for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Format {
    /// one image file per frame (PNG or JPEG)
    Images,
    Gif,
    /// an animated PNG (`.apng`)
    Apng,
    /// a video by `ffmpeg` (`.mp4`, `.webm`, `.mkv`, `.mov`): the container's extension
    Video(String),
    /// raw RGBA8 frames on stdout (`-o -`)
    Raw,
}

impl Format {
    pub fn of(output: &Path) -> Result<Format, EncodeError> {
        if output == Path::new("-") {
            return Ok(Format::Raw);
        }
        let ext = output
            .extension()
            .map(|e| e.to_string_lossy().to_lowercase())
            .unwrap_or_default();
        Ok(match ext.as_str() {
            "png" | "jpg" | "jpeg" => Format::Images,
            "gif" => Format::Gif,
            "apng" => Format::Apng,
            "mp4" | "webm" | "mkv" | "mov" => Format::Video(ext),
            _ => return Err(EncodeError::UnknownFormat(output.to_path_buf())),
        })
    }

    /// One file (or stream) for the whole sequence.
    pub fn is_single_file(&self) -> bool {
        !matches!(self, Format::Images)
    }
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> EncodeError + '_ {
    |source| EncodeError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn gif_error(path: &Path) -> impl FnOnce(gif::EncodingError) -> EncodeError + '_ {
    |source| EncodeError::Gif {
        path: path.to_path_buf(),
        source,
    }
}

fn png_error(path: &Path) -> impl FnOnce(png::EncodingError) -> EncodeError + '_ {
    |source| EncodeError::Png {
        path: path.to_path_buf(),
        source,
    }
}

/// A frame on its way into a sink: as rendered, or already as a GIF's palette and indices.
pub enum Prepared {
    Rgba(RgbaImage),
    Indexed { palette: Vec<u8>, indices: Vec<u8> },
}

/// One animation or video being written.
pub trait Sink: Send {
    /// The work on a frame that needs no other frame (a GIF's palette), which may run
    /// on any thread, for frames out of order.
    fn prepare(&self) -> fn(RgbaImage) -> Prepared {
        Prepared::Rgba
    }
    /// Adds the next frame.
    fn frame(&mut self, frame: Prepared) -> Result<(), EncodeError>;
    /// Completes the file (`frames` were given). Ok: what was written, for the user.
    fn finish(self: Box<Self>, frames: usize) -> Result<String, EncodeError>;
    /// Gives up: nothing is left under the final name.
    fn abandon(self: Box<Self>);
}

/// Opens the sink of a single-file `format` at `output`: `size` and `fps` of its frames,
/// `count` frames in all.
pub fn open(
    format: &Format,
    output: &Path,
    size: (u32, u32),
    fps: f32,
    count: usize,
) -> Result<Box<dyn Sink>, EncodeError> {
    match format {
        Format::Gif => Ok(Box::new(GifSink::new(output, size, fps)?)),
        Format::Apng => Ok(Box::new(ApngSink::new(output, size, fps, count)?)),
        Format::Video(ext) => Ok(Box::new(VideoSink::new(output, ext, size, fps)?)),
        Format::Raw => {
            // a closed stdout takes the frames into nothing: say so before any work
            if crate::process::stdout_closed() {
                return Err(EncodeError::StdoutClosed);
            }
            Ok(Box::new(RawSink { out: std::io::stdout() }))
        }
        Format::Images => Err(EncodeError::NotASink),
    }
}

/// Moves `tmp` to `path`, or says why not (and removes `tmp`).
fn commit(tmp: Temporary, path: &Path) -> Result<(), EncodeError> {
    tmp.commit(path).map_err(io_error(path))
}

struct GifSink {
    path: PathBuf,
    tmp: Option<Temporary>,
    encoder: Option<gif::Encoder<std::io::BufWriter<std::fs::File>>>,
    size: (u16, u16),
    fps: f32,
    /// frames written, and the hundredths of a second they last
    written: u64,
    shown: u64,
}

/// How long GIF frame `k` (from 0) of a sequence at `fps` shows, in the hundredths of a
/// second GIF counts in: frame k ends at round(100 (k + 1) / fps) hundredths, so that
/// the sequence lasts what its frames do (30 fps: 3, 4, 3, 3, 4, 3, … and 60 frames
/// in exactly 2 s, not 60 × 3). At least 1.
pub fn gif_delay(k: u64, fps: f32) -> u16 {
    let end = |k: u64| (100.0 * k as f64 / fps as f64).round();
    (end(k + 1) - end(k)).clamp(1.0, u16::MAX as f64) as u16
}

impl GifSink {
    fn new(path: &Path, (w, h): (u32, u32), fps: f32) -> Result<GifSink, EncodeError> {
        if w > u16::MAX as u32 || h > u16::MAX as u32 {
            return Err(EncodeError::GifTooLarge(w, h));
        }
        let (tmp, file) = crate::input::create_temporary(path, None).map_err(io_error(path))?;
        let tmp = Some(tmp);
        let mut encoder =
            gif::Encoder::new(std::io::BufWriter::new(file), w as u16, h as u16, &[]).map_err(gif_error(path))?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(gif_error(path))?;
        Ok(GifSink {
            path: path.to_path_buf(),
            tmp,
            encoder: Some(encoder),
            size: (w as u16, h as u16),
            fps,
            written: 0,
            shown: 0,
        })
    }
}

/// `image` as 256 colours: NeuQuant's palette (the `color_quant` crate), with
/// Floyd–Steinberg error diffusion, so that a smooth gradient keeps its local average
/// instead of breaking into bands. Returns (RGB palette, one index a pixel).
pub fn quantize(image: &RgbaImage) -> (Vec<u8>, Vec<u8>) {
    quantize_with(image, true)
}

fn quantize_with(image: &RgbaImage, dither: bool) -> (Vec<u8>, Vec<u8>) {
    let (w, h) = (image.width() as usize, image.height() as usize);
    let opaque: Vec<u8> = image.pixels().flat_map(|p| [p.0[0], p.0[1], p.0[2], 255]).collect();
    let nq = color_quant::NeuQuant::new(3, 256, &opaque);
    let palette = nq.color_map_rgb();
    let mut indices = vec![0u8; w * h];
    // the error carried to this row and the next, per channel
    let mut here = vec![[0.0f32; 3]; w + 2];
    let mut below = vec![[0.0f32; 3]; w + 2];
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let want: [f32; 3] = std::array::from_fn(|c| (opaque[i * 4 + c] as f32 + here[x + 1][c]).clamp(0.0, 255.0));
            let k = nq.index_of(&[want[0].round() as u8, want[1].round() as u8, want[2].round() as u8, 255]);
            indices[i] = k as u8;
            for c in (0..3).filter(|_| dither) {
                let e = want[c] - palette[k * 3 + c] as f32;
                here[x + 2][c] += e * 7.0 / 16.0;
                below[x][c] += e * 3.0 / 16.0;
                below[x + 1][c] += e * 5.0 / 16.0;
                below[x + 2][c] += e * 1.0 / 16.0;
            }
        }
        std::mem::swap(&mut here, &mut below);
        below.iter_mut().for_each(|e| *e = [0.0; 3]);
    }
    (palette, indices)
}

fn quantized(image: RgbaImage) -> Prepared {
    let (palette, indices) = quantize(&image);
    Prepared::Indexed { palette, indices }
}

impl Sink for GifSink {
    fn prepare(&self) -> fn(RgbaImage) -> Prepared {
        quantized
    }

    fn frame(&mut self, frame: Prepared) -> Result<(), EncodeError> {
        let (palette, indices) = match frame {
            Prepared::Indexed { palette, indices } => (palette, indices),
            Prepared::Rgba(image) => quantize(&image),
        };
        let delay = gif_delay(self.written, self.fps);
        self.written += 1;
        self.shown += delay as u64;
        let frame = gif::Frame {
            width: self.size.0,
            height: self.size.1,
            delay,
            palette: Some(palette),
            buffer: std::borrow::Cow::Owned(indices),
            ..Default::default()
        };
        let encoder = self.encoder.as_mut().ok_or(EncodeError::Closed("GIF"))?;
        encoder.write_frame(&frame).map_err(gif_error(&self.path))
    }

    fn finish(mut self: Box<Self>, frames: usize) -> Result<String, EncodeError> {
        let encoder = self.encoder.take().ok_or(EncodeError::Closed("GIF"))?;
        let mut file = encoder.into_inner().map_err(gif_error(&self.path))?;
        file.flush().map_err(io_error(&self.path))?;
        drop(file);
        commit(self.tmp.take().ok_or(EncodeError::Closed("file"))?, &self.path)?;
        Ok(format!(
            "{} ({frames} frames in {:.2} s; GIF counts in hundredths of a second, so each shows for {})",
            self.path.display(),
            self.shown as f64 / 100.0,
            {
                let delays = || (0..frames.max(1) as u64).map(|k| gif_delay(k, self.fps) as u32 * 10);
                match (delays().min().unwrap_or(0), delays().max().unwrap_or(0)) {
                    (a, b) if a != b => format!("{a} or {b} ms"),
                    (a, _) => format!("{a} ms"),
                }
            }
        ))
    }

    fn abandon(mut self: Box<Self>) {
        self.encoder = None;
        self.tmp = None;
    }
}

struct ApngSink {
    path: PathBuf,
    tmp: Option<Temporary>,
    writer: Option<png::Writer<std::io::BufWriter<std::fs::File>>>,
}

impl ApngSink {
    fn new(path: &Path, (w, h): (u32, u32), fps: f32, count: usize) -> Result<ApngSink, EncodeError> {
        let (tmp, file) = crate::input::create_temporary(path, None).map_err(io_error(path))?;
        let tmp = Some(tmp);
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let frames = u32::try_from(count).map_err(|_| EncodeError::TooManyFrames)?;
        enc.set_animated(frames, 0).map_err(png_error(path))?;
        let (num, den) = frame_delay(fps);
        enc.set_frame_delay(num, den).map_err(png_error(path))?;
        let writer = enc.write_header().map_err(png_error(path))?;
        Ok(ApngSink {
            path: path.to_path_buf(),
            tmp,
            writer: Some(writer),
        })
    }
}

/// 1/fps seconds as a fraction of u16s (exact for whole and many decimal rates).
pub fn frame_delay(fps: f32) -> (u16, u16) {
    for den_scale in [1u32, 10, 100, 1000] {
        let den = fps as f64 * den_scale as f64;
        if (den - den.round()).abs() < 0.01 && den.round() >= 1.0 && den.round() <= u16::MAX as f64 {
            return (den_scale as u16, den.round() as u16);
        }
    }
    let ms = (1000.0 / fps as f64).round().clamp(1.0, u16::MAX as f64);
    (ms as u16, 1000)
}

/// The RGBA bytes of a frame that was not quantized.
fn rgba(frame: &Prepared) -> Result<&[u8], EncodeError> {
    match frame {
        Prepared::Rgba(image) => Ok(image.as_raw()),
        Prepared::Indexed { .. } => Err(EncodeError::Indexed),
    }
}

impl Sink for ApngSink {
    fn frame(&mut self, frame: Prepared) -> Result<(), EncodeError> {
        let data = rgba(&frame)?;
        let writer = self.writer.as_mut().ok_or(EncodeError::Closed("APNG"))?;
        writer.write_image_data(data).map_err(png_error(&self.path))
    }

    fn finish(mut self: Box<Self>, frames: usize) -> Result<String, EncodeError> {
        let writer = self.writer.take().ok_or(EncodeError::Closed("APNG"))?;
        writer.finish().map_err(png_error(&self.path))?;
        commit(self.tmp.take().ok_or(EncodeError::Closed("file"))?, &self.path)?;
        Ok(format!("{} ({frames} frames, an animated PNG)", self.path.display()))
    }

    fn abandon(mut self: Box<Self>) {
        self.writer = None;
        self.tmp = None;
    }
}

/// `ffmpeg` on PATH, or None.
pub fn find_ffmpeg() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("ffmpeg"))
        .find(|p| p.is_file())
}

struct VideoSink {
    path: PathBuf,
    tmp: Option<Temporary>,
    child: std::process::Child,
    stdin: Option<std::process::ChildStdin>,
}

impl VideoSink {
    fn new(path: &Path, ext: &str, (w, h): (u32, u32), fps: f32) -> Result<VideoSink, EncodeError> {
        let ffmpeg = find_ffmpeg().ok_or_else(|| EncodeError::NoFfmpeg {
            path: path.to_path_buf(),
            fps,
            extension: ext.to_string(),
        })?;
        // ffmpeg picks the container by the extension: it stays last
        let (tmp, _) = crate::input::create_temporary(path, Some(ext)).map_err(io_error(path))?;
        let codec: &[&str] = match ext {
            "webm" => &["-c:v", "libvpx-vp9", "-b:v", "0", "-crf", "30", "-pix_fmt", "yuv420p"],
            _ => &["-c:v", "libx264", "-crf", "18", "-pix_fmt", "yuv420p"],
        };
        let mut cmd = std::process::Command::new(ffmpeg);
        cmd.args([
            "-hide_banner",
            "-loglevel",
            "error",
            "-y",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgba",
        ])
        .args(["-s", &format!("{w}x{h}"), "-framerate", &fps.to_string(), "-i", "-"])
        // 4:2:0 needs even sides
        .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
        .args(codec)
        .arg(tmp.path())
        .stdin(std::process::Stdio::piped());
        // its own process group: Ctrl-C stops rastertoy, which then ends the video itself
        #[cfg(unix)]
        std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
        let mut child = cmd.spawn().map_err(EncodeError::FfmpegStart)?;
        // a --timeout ends rastertoy at once: ffmpeg, in its own group, must end with it
        crate::process::register_child(child.id());
        let stdin = child.stdin.take();
        Ok(VideoSink {
            path: path.to_path_buf(),
            tmp: Some(tmp),
            child,
            stdin,
        })
    }
}

impl Sink for VideoSink {
    fn frame(&mut self, frame: Prepared) -> Result<(), EncodeError> {
        let data = rgba(&frame)?;
        let stdin = self.stdin.as_mut().ok_or(EncodeError::Closed("video"))?;
        stdin.write_all(data).map_err(|source| EncodeError::FfmpegStopped {
            path: self.path.clone(),
            source,
        })
    }

    fn finish(mut self: Box<Self>, frames: usize) -> Result<String, EncodeError> {
        drop(self.stdin.take());
        let status = self.child.wait().map_err(EncodeError::FfmpegWait)?;
        crate::process::forget_child(self.child.id());
        if !status.success() {
            self.tmp = None;
            return Err(EncodeError::FfmpegFailed {
                path: self.path.clone(),
                status,
            });
        }
        commit(self.tmp.take().ok_or(EncodeError::Closed("file"))?, &self.path)?;
        Ok(format!("{} ({frames} frames, by ffmpeg)", self.path.display()))
    }

    fn abandon(mut self: Box<Self>) {
        drop(self.stdin.take());
        let _ = self.child.kill();
        let _ = self.child.wait();
        crate::process::forget_child(self.child.id());
        self.tmp = None;
    }
}

struct RawSink {
    out: std::io::Stdout,
}

impl Sink for RawSink {
    fn frame(&mut self, frame: Prepared) -> Result<(), EncodeError> {
        let data = rgba(&frame)?;
        let mut lock = self.out.lock();
        lock.write_all(data)
            .and_then(|()| lock.flush())
            .map_err(EncodeError::Stdout)
    }

    fn finish(self: Box<Self>, frames: usize) -> Result<String, EncodeError> {
        Ok(format!("{frames} raw RGBA8 frames to stdout"))
    }

    fn abandon(self: Box<Self>) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_by_extension() {
        let of = |p: &str| Format::of(Path::new(p)).ok();
        assert_eq!(of("a/b.PNG"), Some(Format::Images));
        assert_eq!(of("x.gif"), Some(Format::Gif));
        assert_eq!(of("x.apng"), Some(Format::Apng));
        assert_eq!(of("x.webm"), Some(Format::Video("webm".into())));
        assert_eq!(of("-"), Some(Format::Raw));
        assert!(Format::of(Path::new("x.bmp")).unwrap_err().to_string().contains(".gif"));
    }

    #[test]
    fn gif_frames_last_what_the_sequence_does() {
        let total = |n: u64, fps: f32| (0..n).map(|k| gif_delay(k, fps) as u64).sum::<u64>();
        // 60 frames at 30 fps are 2 s (they were 60 × 3 hundredths: 1.8 s)
        assert_eq!(total(60, 30.0), 200);
        assert_eq!(
            (0..6).map(|k| gif_delay(k, 30.0)).collect::<Vec<_>>(),
            [3, 4, 3, 3, 4, 3]
        );
        assert_eq!(total(12, 12.0), 100);
        assert_eq!(total(50, 25.0), 200);
        assert!((0..1000).all(|k| gif_delay(k, 200.0) >= 1));
    }

    #[test]
    fn frame_delays_are_exact_where_they_can_be() {
        assert_eq!(frame_delay(30.0), (1, 30));
        assert_eq!(frame_delay(12.0), (1, 12));
        assert_eq!(frame_delay(29.97), (100, 2997));
        assert_eq!(frame_delay(1.0 / 3.0), (3000, 1000));
        assert_eq!(frame_delay(0.5), (10, 5));
    }

    #[test]
    fn a_gradient_keeps_its_local_average_through_the_palette() {
        // a smooth gradient over two directions: 65 536 colours for a 256-colour palette
        let img = RgbaImage::from_fn(256, 256, |x, y| {
            image::Rgba([x as u8, y as u8, ((x + y) / 2) as u8, 255])
        });
        let worst = |dither| {
            let (palette, indices) = quantize_with(&img, dither);
            block_error(&img, &palette, &indices)
        };
        let (dithered, plain) = (worst(true), worst(false));
        // on average a block keeps its colour within a level, far better than without
        // dithering; at the gradient's extremes NeuQuant's palette falls short of the
        // image's most saturated colours, which no dithering can reach
        assert!(
            dithered.0 < 1.0 && dithered.0 * 2.0 < plain.0 && dithered.1 < 5.0,
            "8×8 block averages off by {:.2} levels on average and {:.2} at worst dithered, {:.2} and {:.2} without",
            dithered.0,
            dithered.1,
            plain.0,
            plain.1
        );
    }

    /// The mean and the largest difference of an 8×8 block's average, inside the image
    /// (error diffusion loses what it pushes past the edges).
    fn block_error(img: &RgbaImage, palette: &[u8], indices: &[u8]) -> (f32, f32) {
        let back = |i: usize| {
            let k = indices[i] as usize * 3;
            [palette[k] as f32, palette[k + 1] as f32, palette[k + 2] as f32]
        };
        let (mut worst, mut sum, mut n) = (0.0f32, 0.0f32, 0.0f32);
        for by in 1..img.height() / 8 - 1 {
            for bx in 1..img.width() / 8 - 1 {
                let (mut a, mut b) = ([0.0f32; 3], [0.0f32; 3]);
                for y in by * 8..by * 8 + 8 {
                    for x in bx * 8..bx * 8 + 8 {
                        let q = back((y * img.width() + x) as usize);
                        let p = img.get_pixel(x, y).0;
                        for c in 0..3 {
                            a[c] += p[c] as f32 / 64.0;
                            b[c] += q[c] / 64.0;
                        }
                    }
                }
                for c in 0..3 {
                    worst = worst.max((a[c] - b[c]).abs());
                    sum += (a[c] - b[c]).abs();
                    n += 1.0;
                }
            }
        }
        (sum / n, worst)
    }
}
