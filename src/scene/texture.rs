//! Textures: PNG/JPEG files and the project's own generated ones.

/// An RGBA8 image, stored as given (no sRGB decode: values reach the shader as is).
#[derive(Clone, Debug, PartialEq)]
pub struct TextureData {
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

#[derive(Debug, thiserror::Error)]
pub enum TextureError {
    #[error("cannot load texture {path}: {message}")]
    Load { path: String, message: String },
    #[error(
        "unknown built-in texture {0:?}: use builtin:uv-grid, builtin:checker[:N], builtin:tiny16 or builtin:white"
    )]
    UnknownBuiltin(String),
}

/// The largest texture side read (the common GPU limit; the adapter's own limit is
/// checked when the texture is uploaded).
pub const MAX_TEXTURE_SIDE: u32 = 16384;

impl TextureData {
    /// `builtin:uv-grid`, `builtin:checker[:N]`, `builtin:white`, or an image file.
    pub fn load(spec: &str) -> Result<TextureData, TextureError> {
        if let Some(b) = spec.strip_prefix("builtin:") {
            let mut parts = b.splitn(2, ':');
            return match (parts.next(), parts.next()) {
                (Some("uv-grid"), None) => Ok(uv_grid(256)),
                (Some("checker"), n) => {
                    let n = match n {
                        None => 8,
                        Some(n) => n
                            .parse()
                            .ok()
                            .filter(|&n: &u32| (1..=256).contains(&n))
                            .ok_or_else(|| TextureError::UnknownBuiltin(spec.to_string()))?,
                    };
                    Ok(checkerboard(n * 2, n))
                }
                (Some("white"), None) => Ok(solid("builtin:white", [255; 4])),
                (Some("tiny16"), None) => Ok(tiny16()),
                _ => Err(TextureError::UnknownBuiltin(spec.to_string())),
            };
        }
        let fail = |message: String| TextureError::Load {
            path: spec.to_string(),
            message,
        };
        let bytes = crate::input::read_capped(std::path::Path::new(spec), "texture", crate::input::MAX_IMAGE_BYTES)
            .map_err(|e| fail(e.to_string()))?;
        TextureData::decode(spec, bytes)
    }

    /// An image file's texture from its bytes (`name` for messages), with the decoder's
    /// limits.
    pub fn decode(name: &str, bytes: Vec<u8>) -> Result<TextureData, TextureError> {
        let fail = |message: String| TextureError::Load {
            path: name.to_string(),
            message,
        };
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| fail(e.to_string()))?;
        // the decoder may take what the largest texture needs, and no more; and a
        // quarter of what this process may still allocate (the decoded image, its RGBA
        // copy and its mip chain follow)
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_TEXTURE_SIDE);
        limits.max_image_height = Some(MAX_TEXTURE_SIDE);
        let largest = MAX_TEXTURE_SIDE as u64 * MAX_TEXTURE_SIDE as u64 * 8;
        let allowance = crate::memory::allowance(0.25);
        limits.max_alloc = Some(allowance.as_ref().map_or(largest, |(a, _)| largest.min(*a)));
        reader.limits(limits);
        let img = reader.decode().map_err(|e| match e {
            image::ImageError::Limits(_) => fail(format!(
                "images are read up to {MAX_TEXTURE_SIDE}×{MAX_TEXTURE_SIDE} pixels (the largest texture a GPU \
                 takes) and within a quarter of the memory this process may still take ({}), and this one is \
                 larger or would need more to decode",
                allowance.map_or("no limit known".into(), |(_, w)| w)
            )),
            other => fail(other.to_string()),
        })?;
        let rgba = img.to_rgba8();
        Ok(TextureData {
            name: name.to_string(),
            width: rgba.width(),
            height: rgba.height(),
            rgba: rgba.into_raw(),
        })
    }

    /// The mip chain, level 0 first, each level a 2×2 box filter of the one above
    /// (odd sizes round down, never below 1).
    pub fn mip_chain(&self) -> Vec<(u32, u32, Vec<u8>)> {
        let mut levels = vec![(self.width, self.height, self.rgba.clone())];
        while let Some((w, h, data)) = levels.last().filter(|(w, h, _)| *w > 1 || *h > 1) {
            let (nw, nh) = ((*w / 2).max(1), (*h / 2).max(1));
            let mut next = vec![0u8; (nw * nh * 4) as usize];
            for y in 0..nh {
                for x in 0..nw {
                    for c in 0..4 {
                        let mut sum = 0u32;
                        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                            let sx = (2 * x + dx).min(w - 1);
                            let sy = (2 * y + dy).min(h - 1);
                            sum += data[((sy * w + sx) * 4 + c) as usize] as u32;
                        }
                        next[((y * nw + x) * 4 + c) as usize] = ((sum + 2) / 4) as u8;
                    }
                }
            }
            levels.push((nw, nh, next));
        }
        levels
    }
}

fn solid(name: &str, c: [u8; 4]) -> TextureData {
    TextureData {
        name: name.into(),
        width: 1,
        height: 1,
        rgba: c.to_vec(),
    }
}

/// A uv grid: u in red, v in green, lines every 1/8, a marker at uv (0,0).
pub fn uv_grid(size: u32) -> TextureData {
    let mut rgba = Vec::with_capacity((size * size * 4) as usize);
    let cell = (size / 8).max(1);
    for y in 0..size {
        for x in 0..size {
            let (u, v) = ((x as f32 + 0.5) / size as f32, (y as f32 + 0.5) / size as f32);
            let line = x % cell == 0 || y % cell == 0 || x == size - 1 || y == size - 1;
            let origin = x < cell / 2 && y < cell / 2;
            let px = if origin {
                [255, 255, 255, 255]
            } else if line {
                [20, 20, 20, 255]
            } else {
                [(u * 255.0) as u8, (v * 255.0) as u8, 90, 255]
            };
            rgba.extend_from_slice(&px);
        }
    }
    TextureData {
        name: "builtin:uv-grid".into(),
        width: size,
        height: size,
        rgba,
    }
}

/// `n`×`n` black and white squares over `size`×`size` texels.
pub fn checkerboard(size: u32, n: u32) -> TextureData {
    let mut rgba = Vec::with_capacity((size * size * 4) as usize);
    for y in 0..size {
        for x in 0..size {
            let on = ((x * n / size) + (y * n / size)) % 2 == 0;
            let c = if on { 235 } else { 25 };
            rgba.extend_from_slice(&[c, c, c, 255]);
        }
    }
    TextureData {
        name: format!("builtin:checker:{n}"),
        width: size,
        height: size,
        rgba,
    }
}

/// A 16×16 picture with hard edges and smooth ramps, for magnification: a red ring on a
/// blue-to-yellow gradient with a white diagonal.
pub fn tiny16() -> TextureData {
    let mut rgba = Vec::with_capacity(16 * 16 * 4);
    for y in 0..16u32 {
        for x in 0..16u32 {
            let (fx, fy) = (x as f32 - 7.5, y as f32 - 7.5);
            let r = (fx * fx + fy * fy).sqrt();
            let px = if (4.5..6.5).contains(&r) {
                [230, 40, 40, 255]
            } else if x == y {
                [250, 250, 250, 255]
            } else {
                let t = (x + y) as f32 / 30.0;
                [
                    (40.0 + 200.0 * t) as u8,
                    (60.0 + 170.0 * t) as u8,
                    (200.0 - 160.0 * t) as u8,
                    255,
                ]
            };
            rgba.extend_from_slice(&px);
        }
    }
    TextureData {
        name: "builtin:tiny16".into(),
        width: 16,
        height: 16,
        rgba,
    }
}

/// The textures bound when the user names none: tex0 a uv grid, tex1 a checkerboard,
/// tex2 and tex3 white.
pub fn defaults() -> [TextureData; 4] {
    [
        uv_grid(256),
        checkerboard(16, 8),
        solid("builtin:white", [255; 4]),
        solid("builtin:white", [255; 4]),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mip_chain_halves_to_one_texel() {
        let t = checkerboard(16, 8);
        let chain = t.mip_chain();
        assert_eq!(
            chain.iter().map(|l| (l.0, l.1)).collect::<Vec<_>>(),
            vec![(16, 16), (8, 8), (4, 4), (2, 2), (1, 1)]
        );
        // squares of 2 texels: level 1 keeps them, level 2 averages to grey
        assert_eq!(chain[1].2[0], 235);
        assert_eq!(chain[2].2[0], 130);
    }

    #[test]
    fn builtin_specs() {
        assert_eq!(TextureData::load("builtin:checker:4").unwrap().width, 8);
        assert!(TextureData::load("builtin:nope").is_err());
        assert!(TextureData::load("/no/such.png").is_err());
    }
}
