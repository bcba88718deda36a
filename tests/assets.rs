//! The project's own textures in assets/ are made by the project: each file equals what
//! its generator in src/scene/texture.rs makes. `RASTERTOY_UPDATE_GOLDEN=1` rewrites them.

use rastertoy::scene::texture::{checkerboard, tiny16, uv_grid, TextureData};
use std::path::Path;

#[test]
fn assets_are_generated_by_the_project() {
    let update = std::env::var("RASTERTOY_UPDATE_GOLDEN").is_ok_and(|v| v == "1");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let made: [(&str, TextureData); 3] = [
        ("uv-grid.png", uv_grid(256)),
        ("checkerboard.png", checkerboard(128, 8)),
        ("tiny-16.png", tiny16()),
    ];
    for (name, t) in made {
        let path = dir.join(name);
        let img = image::RgbaImage::from_raw(t.width, t.height, t.rgba).unwrap();
        if update {
            img.save(&path).unwrap();
            continue;
        }
        let on_disk = image::open(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .to_rgba8();
        assert!(
            on_disk == img,
            "{name} differs from its generator (RASTERTOY_UPDATE_GOLDEN=1 rewrites it)"
        );
    }
}
