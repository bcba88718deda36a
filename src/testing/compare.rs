//! Comparing a rendered image with its golden: the per-channel rule (a tolerance and a
//! budget of pixels allowed past it), FLIP (NVIDIA's perceptual metric, through the
//! `nv-flip` crate, the one wgpu's and vello's image tests use), the diff image, and the
//! hints that explain a failure (an image moved by a pixel or two, one constant change).

use image::RgbaImage;

/// How close an image must be to its golden.
///
/// Without FLIP thresholds a case passes when at most `max_pixels` pixels have a channel
/// (R, G, B or A) that differs by more than `channel`. With `flip_mean` or
/// `flip_percentile` set, FLIP judges instead: its mean error, and its error at a
/// percentile, must not exceed them. Both sets of numbers are always reported.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Tolerance {
    /// the largest per-channel difference (0..=255) that still counts as equal
    pub channel: u8,
    /// how many pixels may differ by more than `channel`
    pub max_pixels: u64,
    /// the largest mean FLIP error (0..=1)
    pub flip_mean: Option<f32>,
    /// (percentile 0..=100, the largest FLIP error at it)
    pub flip_percentile: Option<(f32, f32)>,
}

impl Tolerance {
    /// Exact: every channel of every pixel equal.
    pub const EXACT: Tolerance = Tolerance {
        channel: 0,
        max_pixels: 0,
        flip_mean: None,
        flip_percentile: None,
    };

    /// Whether FLIP, not the per-channel rule, judges.
    pub fn uses_flip(&self) -> bool {
        self.flip_mean.is_some() || self.flip_percentile.is_some()
    }

    /// The rule in words: "exact", "tolerance 2, up to 10 pixels", "FLIP mean ≤ 0.01".
    pub fn describe(&self) -> String {
        if self.uses_flip() {
            let mut parts = Vec::new();
            if let Some(m) = self.flip_mean {
                parts.push(format!("FLIP mean ≤ {m}"));
            }
            if let Some((p, v)) = self.flip_percentile {
                parts.push(format!("FLIP p{p} ≤ {v}"));
            }
            parts.join(", ")
        } else if self.channel == 0 && self.max_pixels == 0 {
            "exact".into()
        } else {
            format!(
                "tolerance {} per channel, up to {} over it",
                self.channel,
                crate::plural(self.max_pixels, "pixel")
            )
        }
    }
}

/// What a comparison found.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    pub width: u32,
    pub height: u32,
    /// pixels with any channel different at all
    pub differing: u64,
    /// pixels with a channel different by more than the tolerance
    pub over: u64,
    /// the largest difference in R, G, B and A
    pub max_diff: [u8; 4],
    /// the pixel of the largest difference: (x, y, expected, actual)
    pub worst: Option<(u32, u32, [u8; 4], [u8; 4])>,
    /// the box around the pixels over the tolerance: (x0, y0, x1, y1), inclusive
    pub bounds: Option<(u32, u32, u32, u32)>,
    /// FLIP's mean error (0 = identical, RGB only)
    pub flip_mean: f32,
    /// (percentile, FLIP's error at it)
    pub flip_percentile: (f32, f32),
    /// sentences that say what the difference looks like
    pub hints: Vec<String>,
}

/// A golden and a render of different sizes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the sizes differ: the golden is {}x{}, the render {}x{}", .golden.0, .golden.1, .render.0, .render.1)]
pub struct SizeMismatch {
    pub golden: (u32, u32),
    pub render: (u32, u32),
}

/// A comparison past its tolerance: why, in one sentence with its numbers.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct OverTolerance(pub String);

/// Compares `actual` with `expected` under `tol`. Err: the sizes differ (both named).
pub fn compare(expected: &RgbaImage, actual: &RgbaImage, tol: &Tolerance) -> Result<Comparison, SizeMismatch> {
    if expected.dimensions() != actual.dimensions() {
        return Err(SizeMismatch {
            golden: expected.dimensions(),
            render: actual.dimensions(),
        });
    }
    let (w, h) = expected.dimensions();
    let mut c = Comparison {
        width: w,
        height: h,
        differing: 0,
        over: 0,
        max_diff: [0; 4],
        worst: None,
        bounds: None,
        flip_mean: 0.0,
        flip_percentile: (tol.flip_percentile.map(|p| p.0).unwrap_or(99.0), 0.0),
        hints: Vec::new(),
    };
    let mut worst = 0u8;
    // the signed change of each channel over the differing pixels: (min, max)
    let mut change = [(i16::MAX, i16::MIN); 4];
    for (x, y, e) in expected.enumerate_pixels() {
        let a = actual.get_pixel(x, y);
        if e == a {
            continue;
        }
        c.differing += 1;
        let mut far = 0u8;
        for ch in 0..4 {
            let d = e.0[ch].abs_diff(a.0[ch]);
            c.max_diff[ch] = c.max_diff[ch].max(d);
            far = far.max(d);
            let s = a.0[ch] as i16 - e.0[ch] as i16;
            change[ch] = (change[ch].0.min(s), change[ch].1.max(s));
        }
        if far > worst || c.worst.is_none() {
            worst = far;
            c.worst = Some((x, y, e.0, a.0));
        }
        if far > tol.channel {
            c.over += 1;
            c.bounds = Some(match c.bounds {
                None => (x, y, x, y),
                Some((x0, y0, x1, y1)) => (x0.min(x), y0.min(y), x1.max(x), y1.max(y)),
            });
        }
    }
    if c.differing > 0 {
        let (mean, at) = flip(expected, actual, c.flip_percentile.0);
        c.flip_mean = mean;
        c.flip_percentile.1 = at;
        c.hints = hints(expected, actual, tol, &c, &change);
    }
    Ok(c)
}

/// Whether `c` passes under `tol`: Err says why not, in one sentence with its numbers.
pub fn judge(c: &Comparison, tol: &Tolerance) -> Result<(), OverTolerance> {
    if tol.uses_flip() {
        let mut why = Vec::new();
        if let Some(m) = tol.flip_mean {
            if c.flip_mean > m {
                why.push(format!("FLIP mean {:.4} is over {m}", c.flip_mean));
            }
        }
        if let Some((p, v)) = tol.flip_percentile {
            if c.flip_percentile.1 > v {
                why.push(format!("FLIP p{p} {:.4} is over {v}", c.flip_percentile.1));
            }
        }
        return if why.is_empty() {
            Ok(())
        } else {
            Err(OverTolerance(why.join("; ")))
        };
    }
    if c.over > tol.max_pixels {
        let total = c.width as u64 * c.height as u64;
        return Err(OverTolerance(format!(
            "{} of {total} ({:.2}%) differ by more than {} in a channel (allowed: {}); the largest difference is {} (R {} G {} B {} A {}); FLIP mean {:.4}, p{} {:.4}",
            crate::plural(c.over, "pixel"),
            100.0 * c.over as f64 / total.max(1) as f64,
            tol.channel,
            tol.max_pixels,
            c.max_diff.iter().max().copied().unwrap_or(0),
            c.max_diff[0],
            c.max_diff[1],
            c.max_diff[2],
            c.max_diff[3],
            c.flip_mean,
            c.flip_percentile.0,
            c.flip_percentile.1,
        )));
    }
    Ok(())
}

/// FLIP between the RGB of the two images: (mean, the error at `percentile`).
fn flip(expected: &RgbaImage, actual: &RgbaImage, percentile: f32) -> (f32, f32) {
    let rgb = |img: &RgbaImage| {
        let data: Vec<u8> = img.pixels().flat_map(|p| [p.0[0], p.0[1], p.0[2]]).collect();
        nv_flip::FlipImageRgb8::with_data(img.width(), img.height(), &data)
    };
    let error = nv_flip::flip(rgb(expected), rgb(actual), nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let mut pool = nv_flip::FlipPool::from_image(&error);
    let at = pool.get_percentile((percentile / 100.0).clamp(0.0, 1.0), false);
    (pool.mean(), at)
}

/// Sentences about the shape of a difference: a shift of the whole picture by a pixel or
/// two (a camera or mesh that moved), one constant change (a colour constant edited), or
/// a difference confined to a small box.
fn hints(
    expected: &RgbaImage,
    actual: &RgbaImage,
    tol: &Tolerance,
    c: &Comparison,
    change: &[(i16, i16); 4],
) -> Vec<String> {
    let mut out = Vec::new();
    let names = ["red", "green", "blue", "alpha"];
    let constant: Vec<String> = (0..4)
        .filter(|&ch| change[ch].0 == change[ch].1 && change[ch].0 != 0)
        .map(|ch| format!("{:+} in {}", change[ch].0, names[ch]))
        .collect();
    let unchanged = (0..4).filter(|&ch| change[ch] == (0, 0)).count();
    if !constant.is_empty() && constant.len() + unchanged == 4 {
        out.push(format!(
            "every differing pixel changed by the same amount ({}): a colour or constant in the shader changed, not the geometry",
            constant.join(", ")
        ));
    } else if (2..4).contains(&unchanged) {
        let changed: Vec<&str> = (0..4).filter(|&ch| change[ch] != (0, 0)).map(|ch| names[ch]).collect();
        out.push(format!(
            "only {} changed (every pixel's other channels are equal): a colour, not the coverage",
            changed.join(" and ")
        ));
    }
    if c.over > 0 && (c.width as u64 * c.height as u64) <= 4_000_000 {
        if let Some((dx, dy, left)) = best_shift(expected, actual, tol.channel) {
            // perspective moves near and far parts differently: half explained is a shift
            if left * 2 < c.over {
                out.push(format!(
                    "the render looks like the golden moved by {dx:+} px in x and {dy:+} px in y ({} over tolerance after undoing it, {} before): the camera, the mesh or the size moved",
                    left, c.over
                ));
            }
        }
    }
    if let Some((x0, y0, x1, y1)) = c.bounds {
        let area = (x1 - x0 + 1) as u64 * (y1 - y0 + 1) as u64;
        if area * 10 < c.width as u64 * c.height as u64 {
            out.push(format!(
                "the pixels over tolerance lie in the box x {x0}..={x1}, y {y0}..={y1} ({}% of the image)",
                (100 * area).div_ceil(c.width as u64 * c.height as u64)
            ));
        }
    }
    out
}

/// The shift (dx, dy), |d| ≤ 2, that leaves the fewest pixels over `channel` when the
/// render is moved back by it, with that count (the overlap only).
fn best_shift(expected: &RgbaImage, actual: &RgbaImage, channel: u8) -> Option<(i32, i32, u64)> {
    let (w, h) = (expected.width() as i32, expected.height() as i32);
    let mut best: Option<(i32, i32, u64)> = None;
    for dy in -2i32..=2 {
        for dx in -2i32..=2 {
            if (dx, dy) == (0, 0) || w <= 2 * dx.abs() || h <= 2 * dy.abs() {
                continue;
            }
            let mut over = 0u64;
            for y in 0.max(-dy)..h.min(h - dy) {
                for x in 0.max(-dx)..w.min(w - dx) {
                    let e = expected.get_pixel(x as u32, y as u32).0;
                    let a = actual.get_pixel((x + dx) as u32, (y + dy) as u32).0;
                    if (0..4).any(|ch| e[ch].abs_diff(a[ch]) > channel) {
                        over += 1;
                    }
                }
            }
            if best.is_none_or(|b| over < b.2) {
                best = Some((dx, dy, over));
            }
        }
    }
    best
}

/// The diff image: the golden's grey dimmed (16 + 0.3 × grey), pixels over the tolerance
/// in red (brighter the larger the difference), pixels that differ within it in yellow.
pub fn diff_image(expected: &RgbaImage, actual: &RgbaImage, channel: u8) -> RgbaImage {
    RgbaImage::from_fn(expected.width(), expected.height(), |x, y| {
        let e = expected.get_pixel(x, y).0;
        let a = actual.get_pixel(x, y).0;
        let d = (0..4).map(|ch| e[ch].abs_diff(a[ch])).max().unwrap_or(0);
        if d > channel {
            let v = 128 + (d as u16 * 127 / 255) as u8;
            image::Rgba([v, 0, 0, 255])
        } else if d > 0 {
            image::Rgba([200, 180, 0, 255])
        } else {
            let grey = (e[0] as u32 * 54 + e[1] as u32 * 183 + e[2] as u32 * 19) / 256;
            let g = (16 + grey * 3 / 10) as u8;
            image::Rgba([g, g, g, 255])
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grey(w: u32, h: u32) -> RgbaImage {
        RgbaImage::from_fn(w, h, |x, y| {
            image::Rgba([(x * 7 % 256) as u8, (y * 5 % 256) as u8, 100, 255])
        })
    }

    #[test]
    fn one_step_in_one_channel_passes_at_tolerance_one_and_fails_at_zero() {
        let e = grey(32, 32);
        let mut a = e.clone();
        a.get_pixel_mut(3, 4).0[1] += 1;
        let exact = compare(&e, &a, &Tolerance::EXACT).unwrap();
        assert_eq!((exact.differing, exact.over), (1, 1));
        assert!(judge(&exact, &Tolerance::EXACT).is_err());
        let one = Tolerance {
            channel: 1,
            ..Tolerance::EXACT
        };
        let c = compare(&e, &a, &one).unwrap();
        assert_eq!((c.differing, c.over, c.max_diff), (1, 0, [0, 1, 0, 0]));
        assert!(judge(&c, &one).is_ok());
        // the pixel budget: one pixel over is allowed by max_pixels 1
        let budget = Tolerance {
            max_pixels: 1,
            ..Tolerance::EXACT
        };
        assert!(judge(&compare(&e, &a, &budget).unwrap(), &budget).is_ok());
    }

    #[test]
    fn sizes_that_differ_name_both() {
        let e = grey(4, 3);
        let a = grey(3, 4);
        let err = compare(&e, &a, &Tolerance::EXACT).unwrap_err().to_string();
        assert!(err.contains("4x3") && err.contains("3x4"), "{err}");
    }

    #[test]
    fn a_shift_by_one_pixel_is_named() {
        let e = RgbaImage::from_fn(40, 40, |x, y| {
            let inside = (x as i32 - 20).pow(2) + (y as i32 - 20).pow(2) < 100;
            image::Rgba(if inside { [250, 250, 250, 255] } else { [0, 0, 0, 255] })
        });
        let a = RgbaImage::from_fn(40, 40, |x, y| *e.get_pixel(x.saturating_sub(1), y));
        let c = compare(&e, &a, &Tolerance::EXACT).unwrap();
        assert!(c.over > 0);
        assert!(
            c.hints.iter().any(|h| h.contains("+1 px in x and +0 px in y")),
            "{:?}",
            c.hints
        );
    }

    #[test]
    fn flip_judges_when_asked_and_grows_with_the_difference() {
        let e = grey(64, 64);
        let small = RgbaImage::from_fn(64, 64, |x, y| {
            let mut p = *e.get_pixel(x, y);
            p.0[0] = p.0[0].saturating_add(2);
            p
        });
        let large = RgbaImage::from_fn(64, 64, |x, y| {
            let mut p = *e.get_pixel(x, y);
            p.0[0] = p.0[0].saturating_add(90);
            p
        });
        let tol = Tolerance {
            flip_mean: Some(0.05),
            ..Tolerance::EXACT
        };
        let cs = compare(&e, &small, &tol).unwrap();
        let cl = compare(&e, &large, &tol).unwrap();
        assert!(cs.flip_mean < cl.flip_mean, "{} {}", cs.flip_mean, cl.flip_mean);
        assert!(judge(&cs, &tol).is_ok(), "{}", cs.flip_mean);
        assert!(judge(&cl, &tol).is_err(), "{}", cl.flip_mean);
        assert_eq!(compare(&e, &e, &tol).unwrap().flip_mean, 0.0);
        assert!(cs.hints.iter().any(|h| h.contains("+2 in red")), "{:?}", cs.hints);
    }

    #[test]
    fn the_diff_marks_pixels_over_the_tolerance_red() {
        let e = grey(8, 8);
        let mut a = e.clone();
        a.get_pixel_mut(1, 1).0[0] ^= 0x80;
        a.get_pixel_mut(2, 2).0[2] += 1;
        let d = diff_image(&e, &a, 0);
        assert_eq!(d.get_pixel(1, 1).0[1], 0);
        assert!(d.get_pixel(1, 1).0[0] >= 128);
        assert_eq!(d.get_pixel(2, 2).0, [128, 0, 0, 255]);
        let d1 = diff_image(&e, &a, 1);
        assert_eq!(d1.get_pixel(2, 2).0, [200, 180, 0, 255]);
        assert!(d1.get_pixel(5, 5).0[0] < 96);
    }
}
