//! Instance, adapter and device selection, feature detection and error scopes.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// What can go wrong while getting or using a GPU.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter matched the backends and name asked for.
    #[error(
        "no GPU adapter found ({wanted}).\n\
         rastertoy needs a Vulkan or OpenGL driver; without a GPU, Mesa's software \
         Vulkan driver works: on Debian/Ubuntu run `apt-get install mesa-vulkan-drivers`.\n\
         Adapters seen: {seen}"
    )]
    NoAdapter { wanted: String, seen: String },
    /// The adapter refused the device.
    #[error("could not open the GPU device on {adapter}: {message}")]
    Device { adapter: String, message: String },
    /// A wgpu validation or out-of-memory error inside an error scope.
    #[error("GPU error while {what}: {message}")]
    Scope { what: String, message: String },
    /// Something asked for needs device features the adapter lacks.
    #[error("{needed_for} needs {missing}, which {adapter} lacks")]
    MissingFeatures {
        adapter: String,
        /// the missing features, as wgpu names them
        missing: String,
        /// what needs them (an option, a path)
        needed_for: String,
    },
    /// A size or count beyond what the device (or rastertoy) can hold.
    #[error("{what} needs {needed}, over the limit of {limit}")]
    Limit {
        what: String,
        needed: String,
        limit: String,
    },
    /// A draw was asked for before everything it needs was set.
    #[error("cannot render yet: {0}")]
    NotReady(&'static str),
    /// A combination of options that this path cannot draw.
    #[error("{0}")]
    Unsupported(String),
    /// Mapping a buffer for readback failed.
    #[error("GPU readback failed: {0}")]
    Readback(String),
    /// rastertoy's own wiring is wrong (a bug: the tests catch these).
    #[error("internal error (please report it): {0}")]
    Internal(String),
    /// A signal asked the work to stop, and it stopped where it could (between a
    /// poster's pieces).
    #[error("stopped by a signal")]
    Interrupted,
}

/// The error for `required` features that `available` lacks (None when it has them all).
pub fn missing_features(
    adapter: &wgpu::AdapterInfo,
    available: wgpu::Features,
    required: wgpu::Features,
    needed_for: &str,
) -> Option<GpuError> {
    let missing = required - available;
    (!missing.is_empty()).then(|| GpuError::MissingFeatures {
        adapter: describe(adapter),
        missing: format!("{missing:?}"),
        needed_for: needed_for.to_string(),
    })
}

/// Which visibility path to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Atomics {
    /// 64-bit when the adapter has it, else 32-bit
    #[default]
    Auto,
    /// one 64-bit atomicMin of (depth | id)
    #[value(name = "64")]
    Bits64,
    /// a depth pass, then an id pass, with 32-bit atomics
    #[value(name = "32")]
    Bits32,
}

/// The features the 64-bit visibility key needs.
pub const ATOMICS64: wgpu::Features = wgpu::Features::SHADER_INT64.union(wgpu::Features::SHADER_INT64_ATOMIC_MIN_MAX);

/// An open device, with what we learnt about it.
pub struct Gpu {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// The device was opened with [`ATOMICS64`].
    pub has_atomics64: bool,
    /// The device can run the hardware reference path (PRIMITIVE_INDEX).
    pub has_hardware_path: bool,
    uncaptured: Arc<Mutex<Vec<String>>>,
    /// readback buffers done with, for the next readback of the same size (a window
    /// reads a frame back every frame: fresh buffers of 64 MiB cost page faults)
    spare_staging: Arc<Mutex<Vec<wgpu::Buffer>>>,
}

fn backend_rank(b: wgpu::Backend) -> u32 {
    match b {
        wgpu::Backend::Vulkan => 0,
        wgpu::Backend::Metal | wgpu::Backend::Dx12 => 1,
        wgpu::Backend::Gl => 2,
        _ => 3,
    }
}

fn type_rank(t: wgpu::DeviceType) -> u32 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    }
}

fn describe(info: &wgpu::AdapterInfo) -> String {
    format!("{} ({:?})", info.name, info.backend)
}

impl Gpu {
    /// Opens the best adapter: Vulkan before GL, hardware before software.
    /// `WGPU_BACKEND` (e.g. `vulkan`, `gl`) and `WGPU_ADAPTER_NAME` (a substring)
    /// narrow the choice.
    pub fn new() -> Result<Gpu, GpuError> {
        Gpu::for_display(None::<fn() -> Option<Box<dyn wgpu::wgt::WgpuHasDisplayHandle>>>)
    }

    /// As [`Gpu::new`], for presenting to windows of a display (`display` is called
    /// for each instance made; GL needs the display at instance creation).
    pub fn for_display(
        display: Option<impl Fn() -> Option<Box<dyn wgpu::wgt::WgpuHasDisplayHandle>>>,
    ) -> Result<Gpu, GpuError> {
        let display = |_: ()| display.as_ref().and_then(|d| d());
        if let Some(b) = wgpu::Backends::from_env() {
            return Gpu::open(b, display(()));
        }
        // GL only when there is no Vulkan adapter: EGL is slow to start and noisy.
        match Gpu::open(
            wgpu::Backends::VULKAN | wgpu::Backends::METAL | wgpu::Backends::DX12,
            display(()),
        ) {
            Err(GpuError::NoAdapter { .. }) => Gpu::open(wgpu::Backends::all(), display(())),
            other => other,
        }
    }

    /// Opens the best adapter among `backends` (`WGPU_ADAPTER_NAME` still applies).
    pub fn with_backends(backends: wgpu::Backends) -> Result<Gpu, GpuError> {
        Gpu::open(backends, None)
    }

    fn open(
        backends: wgpu::Backends,
        display: Option<Box<dyn wgpu::wgt::WgpuHasDisplayHandle>>,
    ) -> Result<Gpu, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = backends;
        desc.display = display;
        let instance = wgpu::Instance::new(desc);
        let name = std::env::var("WGPU_ADAPTER_NAME").ok().map(|n| n.to_lowercase());
        let adapters = pollster::block_on(instance.enumerate_adapters(backends));
        let seen = if adapters.is_empty() {
            "none".to_string()
        } else {
            adapters
                .iter()
                .map(|a| describe(&a.get_info()))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let adapter = adapters
            .into_iter()
            .filter(|a| {
                let info = a.get_info();
                name.as_ref().is_none_or(|n| info.name.to_lowercase().contains(n))
            })
            .min_by_key(|a| {
                let info = a.get_info();
                (backend_rank(info.backend), type_rank(info.device_type))
            });
        let Some(adapter) = adapter else {
            let mut wanted = format!("backends {backends:?}");
            if let Some(n) = &name {
                wanted.push_str(&format!(", WGPU_ADAPTER_NAME containing {n:?}"));
            }
            return Err(GpuError::NoAdapter { wanted, seen });
        };
        let info = adapter.get_info();
        let has_atomics64 = adapter.features().contains(ATOMICS64);
        // primitive_index for the hardware reference path (`--raster hardware`), where present
        let optional = wgpu::Features::PRIMITIVE_INDEX | wgpu::Features::TIMESTAMP_QUERY;
        let mut required_features = adapter.features() & optional;
        if has_atomics64 {
            required_features |= ATOMICS64;
        }
        let required_limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("rastertoy"),
            required_features,
            required_limits,
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device {
            adapter: describe(&info),
            message: e.to_string(),
        })?;
        // wgpu's default handler panics; keep errors as data and log them instead.
        let uncaptured = Arc::new(Mutex::new(Vec::new()));
        let sink = uncaptured.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            log::error!("uncaptured GPU error: {e}");
            if let Ok(mut v) = sink.lock() {
                v.push(e.to_string());
            }
        }));
        Ok(Gpu {
            instance,
            adapter,
            device,
            queue,
            info,
            has_atomics64,
            has_hardware_path: required_features.contains(wgpu::Features::PRIMITIVE_INDEX),
            uncaptured,
            spare_staging: Arc::new(Mutex::new(Vec::new())),
        })
    }

    /// Resolves `--atomics` against what the device has.
    pub fn atomics(&self, wanted: Atomics) -> Result<bool, GpuError> {
        match wanted {
            Atomics::Auto => Ok(self.has_atomics64),
            Atomics::Bits32 => Ok(false),
            Atomics::Bits64 => match missing_features(&self.info, self.device.features(), ATOMICS64, "--atomics 64") {
                Some(e) => Err(e),
                None => Ok(true),
            },
        }
    }

    /// Runs `f` inside validation and out-of-memory error scopes.
    pub fn scoped<T>(&self, what: &str, f: impl FnOnce() -> T) -> Result<T, GpuError> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = f();
        let v = pollster::block_on(validation.pop());
        let o = pollster::block_on(oom.pop());
        match v.or(o) {
            Some(e) => Err(GpuError::Scope {
                what: what.to_string(),
                message: e.to_string(),
            }),
            None => Ok(out),
        }
    }

    /// Fails with [`GpuError::MissingFeatures`] unless the device has `required`.
    pub fn require(&self, required: wgpu::Features, needed_for: &str) -> Result<(), GpuError> {
        match missing_features(&self.info, self.device.features(), required, needed_for) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Errors that escaped every scope since the last call.
    pub fn take_uncaptured(&self) -> Vec<String> {
        self.uncaptured
            .lock()
            .map(|mut v| std::mem::take(&mut *v))
            .unwrap_or_default()
    }

    /// One line: adapter, backend, driver.
    pub fn summary(&self) -> String {
        format!(
            "{} — {:?} ({:?}), driver {} {}",
            self.info.name, self.info.backend, self.info.device_type, self.info.driver, self.info.driver_info
        )
    }

    /// Blocks until the queue is idle.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| GpuError::Readback(e.to_string()))
    }

    /// Copies into a fresh MAP_READ buffer of `size` bytes and reads it. (Storage
    /// buffers and textures cannot be mapped, hence the separate staging buffer.)
    pub fn read_copy(
        &self,
        what: &str,
        size: u64,
        copy: impl FnOnce(&mut wgpu::CommandEncoder, &wgpu::Buffer),
    ) -> Result<Vec<u8>, GpuError> {
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(what),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        self.scoped(what, || {
            let mut enc = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(what) });
            copy(&mut enc, &staging);
            self.queue.submit([enc.finish()]);
        })?;
        self.read_buffer(&staging)
    }

    /// Reads an RGBA8 texture (mip 0) as an image. Waits for the GPU.
    pub fn read_texture_rgba8(&self, texture: &wgpu::Texture) -> Result<image::RgbaImage, GpuError> {
        let pending = self.start_texture_read(texture)?;
        self.wait()?;
        // Another thread's poll on this device may be the one that runs the callback,
        // just after our wait returns: give it a moment.
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
        loop {
            if let Some(done) = pending.try_take(self) {
                return done;
            }
            if std::time::Instant::now() > deadline {
                return Err(GpuError::Readback("the map callback never ran".into()));
            }
            std::thread::sleep(std::time::Duration::from_micros(200));
        }
    }

    /// Starts reading an RGBA8 texture back: the copy is submitted and the buffer's map
    /// requested, and nothing waits. [`PendingRead::try_take`] gives the image once the
    /// GPU is done, so that a window can keep handling events meanwhile.
    pub fn start_texture_read(&self, texture: &wgpu::Texture) -> Result<PendingRead, GpuError> {
        self.scoped("reading the frame back", || {
            let mut enc = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("readback.texture"),
            });
            let read = self.record_texture_read(&mut enc, texture);
            self.queue.submit([enc.finish()]);
            read.map()
        })
    }

    /// Records the copy of an RGBA8 texture into a buffer to read, in `enc`; once `enc`
    /// is submitted, [`TextureRead::map`] asks for the buffer.
    pub fn record_texture_read(&self, enc: &mut wgpu::CommandEncoder, texture: &wgpu::Texture) -> TextureRead {
        let (w, h) = (texture.width(), texture.height());
        // bytes_per_row must be a multiple of 256 (COPY_BYTES_PER_ROW_ALIGNMENT)
        let row = (w * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let size = row as u64 * h as u64;
        let spare = self
            .spare_staging
            .lock()
            .ok()
            .and_then(|mut v| v.iter().position(|b| b.size() == size).map(|i| v.swap_remove(i)));
        let staging = spare.unwrap_or_else(|| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback.texture"),
                size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        });
        enc.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &staging,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        TextureRead {
            staging,
            size: (w, h),
            row,
            spare: self.spare_staging.clone(),
        }
    }

    /// Records the copy of the first `size` bytes of `buffer` (COPY_SRC) into a buffer to
    /// read, in `enc`; once `enc` is submitted, [`BufferRead::map`] asks for it.
    pub fn record_buffer_read(&self, enc: &mut wgpu::CommandEncoder, buffer: &wgpu::Buffer, size: u64) -> BufferRead {
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback.bytes"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        enc.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
        BufferRead(staging)
    }

    /// A fence after everything submitted so far (nothing waits for it).
    pub fn fence(&self) -> Fence {
        let done = Arc::new(AtomicBool::new(false));
        let flag = done.clone();
        self.queue
            .on_submitted_work_done(move || flag.store(true, Ordering::SeqCst));
        Fence(done)
    }

    /// Reads a whole buffer that has MAP_READ usage.
    pub fn read_buffer(&self, buffer: &wgpu::Buffer) -> Result<Vec<u8>, GpuError> {
        let slice = buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        match rx.recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(GpuError::Readback(e.to_string())),
            Err(_) => return Err(GpuError::Readback("map callback never ran".into())),
        }
        let data = slice
            .get_mapped_range()
            .map_err(|e| GpuError::Readback(e.to_string()))?
            .to_vec();
        buffer.unmap();
        Ok(data)
    }
}

/// The work submitted before it, done or not (see [`Gpu::fence`]).
pub struct Fence(Arc<AtomicBool>);

impl Fence {
    /// Whether the GPU is done (polls the device without blocking).
    pub fn is_done(&self, gpu: &Gpu) -> bool {
        let _ = gpu.device.poll(wgpu::PollType::Poll);
        self.0.load(Ordering::SeqCst)
    }
}

/// A buffer copy recorded, not yet submitted (see [`Gpu::record_buffer_read`]).
pub struct BufferRead(wgpu::Buffer);

impl BufferRead {
    /// Asks for the bytes; call after submitting the encoder the copy was recorded in.
    pub fn map(self) -> PendingBytes {
        PendingBytes(Mapping::start(self.0))
    }
}

/// A staging buffer being mapped for reading.
struct Mapping {
    staging: wgpu::Buffer,
    state: Arc<Mutex<Option<Result<(), String>>>>,
}

impl Mapping {
    fn start(staging: wgpu::Buffer) -> Mapping {
        let state = Arc::new(Mutex::new(None));
        let sink = state.clone();
        staging.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            if let Ok(mut s) = sink.lock() {
                *s = Some(r.map_err(|e| e.to_string()));
            }
        });
        Mapping { staging, state }
    }

    /// `read` of the mapped bytes, once the GPU has copied them (polls the device
    /// without blocking); the buffer is unmapped after.
    fn try_read<T>(&self, gpu: &Gpu, read: impl FnOnce(&[u8]) -> T) -> Option<Result<T, GpuError>> {
        let _ = gpu.device.poll(wgpu::PollType::Poll);
        let done = self.state.lock().ok()?.take()?;
        Some(done.map_err(GpuError::Readback).and_then(|()| {
            let data = self
                .staging
                .slice(..)
                .get_mapped_range()
                .map_err(|e| GpuError::Readback(e.to_string()))?;
            let out = read(&data);
            drop(data);
            self.staging.unmap();
            Ok(out)
        }))
    }
}

/// A few bytes on their way back (see [`BufferRead::map`]).
pub struct PendingBytes(Mapping);

impl PendingBytes {
    /// The bytes, once the GPU has copied them (polls the device without blocking).
    pub fn try_take(&self, gpu: &Gpu) -> Option<Result<Vec<u8>, GpuError>> {
        self.0.try_read(gpu, <[u8]>::to_vec)
    }
}

/// A texture copy recorded, not yet submitted (see [`Gpu::record_texture_read`]).
pub struct TextureRead {
    staging: wgpu::Buffer,
    size: (u32, u32),
    row: u32,
    spare: Arc<Mutex<Vec<wgpu::Buffer>>>,
}

impl TextureRead {
    /// Asks for the buffer; call after submitting the encoder the copy was recorded in.
    pub fn map(self) -> PendingRead {
        PendingRead {
            mapping: Mapping::start(self.staging),
            size: self.size,
            row: self.row,
            spare: self.spare,
        }
    }
}

/// A texture readback in flight (see [`Gpu::start_texture_read`]).
pub struct PendingRead {
    mapping: Mapping,
    size: (u32, u32),
    row: u32,
    spare: Arc<Mutex<Vec<wgpu::Buffer>>>,
}

impl PendingRead {
    /// The image, waiting for it without waiting for later work (a sequence renders the
    /// next frame meanwhile). A frame that never ends is its caller's watchdog's to end.
    pub fn wait_for(&self, gpu: &Gpu) -> Result<image::RgbaImage, GpuError> {
        loop {
            if let Some(done) = self.try_take(gpu) {
                return done;
            }
            std::thread::sleep(std::time::Duration::from_micros(100));
        }
    }

    /// The image, once the GPU has finished (polls the device without blocking).
    pub fn try_take(&self, gpu: &Gpu) -> Option<Result<image::RgbaImage, GpuError>> {
        let (w, h) = self.size;
        let pixels = self.mapping.try_read(gpu, |data| {
            let mut pixels = Vec::with_capacity((w * h * 4) as usize);
            for y in 0..h as usize {
                let at = y * self.row as usize;
                pixels.extend_from_slice(&data[at..at + w as usize * 4]);
            }
            pixels
        })?;
        Some(pixels.and_then(|pixels| {
            if let Ok(mut v) = self.spare.lock() {
                // two: a window's frame and its progress
                if v.len() < 2 {
                    v.push(self.mapping.staging.clone());
                }
            }
            image::RgbaImage::from_raw(w, h, pixels).ok_or_else(|| GpuError::Readback("image size mismatch".into()))
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info() -> wgpu::AdapterInfo {
        let mut i = wgpu::AdapterInfo::new(wgpu::DeviceType::Cpu, wgpu::Backend::Gl);
        i.name = "test adapter".into();
        i
    }

    /// A bug once said "--atomics 64 needs SHADER_INT64" for every missing feature,
    /// PRIMITIVE_INDEX (the hardware path) included.
    #[test]
    fn missing_features_name_what_is_missing_and_for_what() {
        let e = missing_features(&info(), ATOMICS64, wgpu::Features::PRIMITIVE_INDEX, "--raster hardware")
            .expect("missing");
        let m = e.to_string();
        assert!(m.contains("PRIMITIVE_INDEX") && m.contains("--raster hardware"), "{m}");
        assert!(!m.contains("atomics") && !m.contains("INT64"), "{m}");
        let e = missing_features(&info(), wgpu::Features::SHADER_INT64, ATOMICS64, "--atomics 64").expect("missing");
        let m = e.to_string();
        assert!(
            m.contains("SHADER_INT64_ATOMIC_MIN_MAX") && m.contains("--atomics 64"),
            "{m}"
        );
        assert!(missing_features(&info(), ATOMICS64, ATOMICS64, "x").is_none());
    }
}
