//! Posters: images larger than one render target (the visibility buffer must fit one
//! storage binding) drawn in pieces (the "tiles" of `--tile-size`). Each piece projects
//! with the whole image's camera and moves its screen positions by its origin in whole
//! pixels (`Crop`), so the pieces' pixels are exactly the whole image's: no seams.

use super::options::DrawOptions;
use super::renderer::{Crop, Renderer};
use crate::gpu::GpuError;
use crate::scene::Frame;

/// How an image of `full` pixels is cut: pieces of `piece` pixels (the last row and
/// column cropped), `columns` × `rows` of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PosterPlan {
    pub full: (u32, u32),
    pub piece: (u32, u32),
    pub columns: u32,
    pub rows: u32,
}

impl PosterPlan {
    /// Tiles of at most `max` pixels for a `full` image.
    pub fn new(full: (u32, u32), max: (u32, u32)) -> PosterPlan {
        let piece = (full.0.min(max.0).max(1), full.1.min(max.1).max(1));
        PosterPlan {
            full,
            piece,
            columns: full.0.div_ceil(piece.0),
            rows: full.1.div_ceil(piece.1),
        }
    }

    /// The largest square piece this device renders whole (8 bytes a pixel in one
    /// storage binding, within the largest texture side).
    pub fn largest_piece(limits: &wgpu::Limits) -> (u32, u32) {
        let pixels = limits.max_storage_buffer_binding_size as u64 / 8;
        let side = ((pixels as f64).sqrt().floor() as u32)
            .min(limits.max_texture_dimension_2d)
            .min(super::MAX_SIZE);
        (side, side)
    }

    pub fn count(&self) -> u32 {
        self.columns * self.rows
    }

    /// The bytes the whole image takes in memory (RGBA8).
    pub fn image_bytes(&self) -> u64 {
        self.full.0 as u64 * self.full.1 as u64 * 4
    }

    /// "7680×4320 in 2×2 tiles of 4096×4096; 127 MiB for the image".
    pub fn describe(&self) -> String {
        format!(
            "rendering {}×{} in {}×{} tiles of at most {}×{} (the visibility buffer of one render must fit one storage \
             binding); the image takes {} MiB of memory",
            self.full.0,
            self.full.1,
            self.columns,
            self.rows,
            self.piece.0,
            self.piece.1,
            self.image_bytes().div_ceil(1 << 20)
        )
    }

    /// Each piece's origin, row by row.
    pub fn origins(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        (0..self.rows).flat_map(move |r| (0..self.columns).map(move |c| (c * self.piece.0, r * self.piece.1)))
    }
}

/// Renders `frame` (one panel, `opts`) as `plan`'s pieces and puts them together.
pub fn render_in_pieces(
    renderer: &mut Renderer,
    frame: &Frame,
    opts: &DrawOptions,
    plan: &PosterPlan,
) -> Result<image::RgbaImage, GpuError> {
    let mut image = image::RgbaImage::new(plan.full.0, plan.full.1);
    renderer.resize(plan.piece.0, plan.piece.1)?;
    for origin in plan.origins() {
        // a poster takes long: Ctrl-C or SIGTERM stop it between pieces, nothing written
        if crate::process::stop_requested().is_some() {
            return Err(GpuError::Interrupted);
        }
        renderer.set_crop(Some(Crop {
            origin,
            full: plan.full,
        }));
        let drawn = renderer.render(frame, opts).and_then(|()| renderer.read_rgba());
        renderer.set_crop(None);
        let piece = drawn?;
        // the last column and row hang over the image's edge: only what is inside is kept
        let w = plan.piece.0.min(plan.full.0 - origin.0);
        let h = plan.piece.1.min(plan.full.1 - origin.1);
        for y in 0..h {
            let src = &piece.as_raw()[(y * plan.piece.0 * 4) as usize..((y * plan.piece.0 + w) * 4) as usize];
            let start = (((origin.1 + y) * plan.full.0 + origin.0) * 4) as usize;
            image.as_mut()[start..start + src.len()].copy_from_slice(src);
        }
    }
    Ok(image)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plans_cover_the_image() {
        let p = PosterPlan::new((7680, 4320), (4096, 4096));
        assert_eq!((p.columns, p.rows, p.count()), (2, 2, 4));
        assert_eq!(
            p.origins().collect::<Vec<_>>(),
            [(0, 0), (4096, 0), (0, 4096), (4096, 4096)]
        );
        let small = PosterPlan::new((100, 50), (4096, 4096));
        assert_eq!((small.piece, small.count()), ((100, 50), 1));
        let odd = PosterPlan::new((257, 100), (64, 64));
        assert_eq!((odd.columns, odd.rows), (5, 2));
    }
}
