//! Panels side by side, and frames drawn in steps: the output holds several panels
//! (each drawn into the one target, then copied to its place), and a window may draw a
//! panel's resolve in chunks, one submission each (see live/frames.rs).

use super::commands::black_attachment;
use super::frame::Listed;
use super::options::DrawOptions;
use super::options::{Raster, Visibility};
use super::renderer::Renderer;
use super::resources;
use crate::gpu::{GpuError, PendingRead};
use crate::scene::Frame;

impl Renderer {
    /// Renders `panels` side by side, left to right, each in its share of the output's
    /// width (columns left over at the right are black). The frame's camera should have
    /// the aspect of one panel ([`Renderer::panel_size`]).
    pub fn render_panels(&mut self, frame: &Frame, panels: &[DrawOptions]) -> Result<(), GpuError> {
        let n = panels.len();
        let pane = self.panel_size(n);
        if n == 0 || pane.0 == 0 {
            return Err(GpuError::Unsupported(format!(
                "{n} panels side by side need an image at least {n} pixels wide"
            )));
        }
        self.ensure_target(pane)?;
        if n == 1 {
            self.panels = 1;
            return self.draw(frame, &panels[0]);
        }
        if self
            .composite
            .as_ref()
            .is_none_or(|t| (t.width(), t.height()) != self.size)
        {
            self.composite = Some(resources::composite(&self.gpu, self.size)?);
        }
        self.panels = n;
        for (k, opts) in panels.iter().enumerate() {
            self.draw(frame, opts)?;
            self.copy_panel(k as u32 * pane.0, k == 0, false)?;
        }
        Ok(())
    }

    /// Copies the target into the composite at column `x` (the first copy clears it).
    pub(super) fn copy_panel(&self, x: u32, clear: bool, read_back: bool) -> Result<Option<PendingRead>, GpuError> {
        let (Some(target), Some(composite)) = (&self.target, &self.composite) else {
            return Err(GpuError::NotReady("no panel rendered"));
        };
        self.gpu.scoped("copying a panel", || {
            let mut enc = self
                .gpu
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("panels") });
            if clear {
                let view = composite.create_view(&Default::default());
                enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("panels.clear"),
                    color_attachments: &[black_attachment(&view)],
                    ..Default::default()
                });
            }
            enc.copy_texture_to_texture(
                target.output.as_image_copy(),
                wgpu::TexelCopyTextureInfo {
                    texture: composite,
                    mip_level: 0,
                    origin: wgpu::Origin3d { x, y: 0, z: 0 },
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::Extent3d {
                    width: target.width,
                    height: target.height,
                    depth_or_array_layers: 1,
                },
            );
            let read = read_back.then(|| self.gpu.record_texture_read(&mut enc, composite));
            self.gpu.queue.submit([enc.finish()]);
            read.map(|r| r.map())
        })
    }

    /// Begins a frame of `n` panels side by side drawn one step at a time, each step one
    /// submission (see [`Renderer::draw_deferred`]): a window then submits a step only
    /// when the last is done, and never waits on a busy queue.
    pub fn begin_panels(&mut self, n: usize) -> Result<(), GpuError> {
        let pane = self.panel_size(n);
        if n == 0 || pane.0 == 0 {
            return Err(GpuError::Unsupported(format!(
                "{n} panels side by side need an image at least {n} pixels wide"
            )));
        }
        self.ensure_target(pane)?;
        if n > 1
            && self
                .composite
                .as_ref()
                .is_none_or(|t| (t.width(), t.height()) != self.size)
        {
            self.composite = Some(resources::composite(&self.gpu, self.size)?);
        }
        self.panels = n;
        Ok(())
    }

    /// Draws one panel (after [`Renderer::begin_panels`]) as [`Renderer::render`] does,
    /// except that on the compute path the shading of the covered blocks is left to
    /// [`Renderer::resolve_chunk`] calls: a fragment() that takes seconds is then spread
    /// over several submissions, between which a window can show progress, or drop the
    /// frame for a newer shader. Gives the count of blocks to shade, read without waiting
    /// (None on the hardware path, which draws the whole panel).
    pub fn draw_deferred(&mut self, frame: &Frame, opts: &DrawOptions) -> Result<Option<Listed>, GpuError> {
        self.draw_visibility(frame, opts)
    }

    /// Copies the panel just drawn into the side-by-side picture as the `k`-th, in one
    /// submission; with `read_back`, the picture is read back in the same submission.
    pub fn finish_panel(&mut self, k: usize, read_back: bool) -> Result<Option<PendingRead>, GpuError> {
        let x = k as u32 * self.panel_size(self.panels).0;
        self.copy_panel(x, k == 0, read_back)
    }
}

/// The panels of a frame, left to right: one per shader panel (of `shader_panels`,
/// or `only` that one), each as the painter beside the z-buffer when `side_by_side`.
pub fn panels(draw: DrawOptions, side_by_side: bool, shader_panels: usize, only: Option<u32>) -> Vec<DrawOptions> {
    let count = shader_panels.max(1) as u32;
    let chosen: Vec<u32> = match only {
        Some(k) if k < count => vec![k],
        _ => (0..count).collect(),
    };
    let visibilities: &[Visibility] = if side_by_side && draw.raster == Raster::Compute {
        &[Visibility::Painter, Visibility::ZBuffer]
    } else {
        std::slice::from_ref(&draw.visibility)
    };
    chosen
        .iter()
        .flat_map(|&panel| {
            visibilities.iter().map(move |&visibility| DrawOptions {
                visibility,
                panel,
                panel_count: count,
                ..draw
            })
        })
        .collect()
}

/// The names of `panels` as the window and `render` label them: the shader's `@panels`
/// name, with the visibility where `--visibility both` draws the two side by side ("sum,
/// painter"); none when no panel has a name (one panel of a shader without `@panels`).
pub fn panel_labels(shader_panels: &[String], panels: &[DrawOptions]) -> Vec<String> {
    let both = panels.iter().any(|p| p.visibility == Visibility::Painter)
        && panels.iter().any(|p| p.visibility == Visibility::ZBuffer);
    let labels = panels
        .iter()
        .map(|p| {
            let mut words: Vec<&str> = shader_panels
                .get(p.panel as usize)
                .map(String::as_str)
                .into_iter()
                .collect();
            if both {
                words.push(if p.visibility == Visibility::Painter {
                    "painter"
                } else {
                    "zbuffer"
                });
            }
            words.join(", ")
        })
        .collect::<Vec<_>>();
    if labels.iter().all(String::is_empty) {
        return Vec::new();
    }
    labels
}
