//! The bench's scenes: the real meshes of the corpus where it is there, the built-ins
//! everywhere, and the sweep over triangle counts and resolutions.

use super::BenchError;
use crate::scene::texture::TextureData;
use crate::scene::{Camera, CameraSpec, Mesh};
use crate::UserShader;
use glam::{Vec2, Vec3, Vec4};
use std::path::Path;

/// One bench scene.
pub struct Scene {
    pub name: String,
    pub mesh: Mesh,
    pub size: (u32, u32),
    pub shader: UserShader,
    pub tex0: Option<TextureData>,
    /// None: the camera frames the mesh
    pub camera: Option<Camera>,
}

impl Scene {
    /// The scene's camera for its size.
    pub fn camera(&self) -> Camera {
        self.camera
            .unwrap_or_else(|| CameraSpec::default().resolve(&self.mesh, self.size.0 as f32 / self.size.1 as f32))
    }

    fn new(name: &str, mesh: Mesh, size: (u32, u32)) -> Scene {
        Scene {
            name: name.into(),
            mesh,
            size,
            shader: UserShader::default_shader(),
            tex0: None,
            camera: None,
        }
    }
}

/// 8 full-screen quads at different depths (overdraw 8, large triangles).
pub fn overdraw_quads() -> Mesh {
    let mut m = Mesh::default();
    for k in 0..8 {
        let z = -1.0 - k as f32 * 0.25;
        let base = m.positions.len() as u32;
        for (x, y) in [(-4.0, -4.0), (4.0, -4.0), (4.0, 4.0), (-4.0, 4.0)] {
            m.positions.push(Vec3::new(x, y, z));
            m.uvs.push(Vec2::new((x + 4.0) / 8.0, (y + 4.0) / 8.0));
            m.colors.push(Vec4::new(0.3 + 0.08 * k as f32, 0.5, 0.7, 1.0));
        }
        // far quads first, so the compute and hardware depth tests both work for their keep
        m.indices.push([base, base + 1, base + 2]);
        m.indices.push([base, base + 2, base + 3]);
    }
    let key: Vec<u32> = (0..m.positions.len() as u32).collect();
    m.average_face_normals(&key);
    m.has_uv = true;
    m
}

/// The fixed scenes whose name `wanted` accepts: the bunny and spot from `corpus` (the
/// folder of the public meshes, `$RASTERTOY_MESH_CORPUS`), the 1M-triangle sphere and
/// the overdraw quads. Scenes that cannot load are returned as reasons, to print.
pub fn catalogue(
    corpus: Option<&Path>,
    wanted: impl Fn(&str) -> bool,
) -> Result<(Vec<Scene>, Vec<String>), BenchError> {
    let mut scenes = Vec::new();
    let mut skipped = Vec::new();
    let no_corpus = "no mesh corpus: pass --corpus DIR or set RASTERTOY_MESH_CORPUS";
    if wanted("bunny") {
        match corpus.map(|c| Mesh::load(&c.join("stanford-bunny.obj").to_string_lossy())) {
            Some(Ok(mesh)) => scenes.push(Scene::new("bunny", mesh, (1280, 720))),
            Some(Err(e)) => skipped.push(format!("bunny: {e}")),
            None => skipped.push(format!("bunny: {no_corpus}")),
        }
    }
    if wanted("sphere-1m") {
        scenes.push(Scene::new("sphere-1m", Mesh::load("builtin:sphere:1000")?, (1280, 720)));
    }
    if wanted("overdraw") {
        let mut s = Scene::new("overdraw", overdraw_quads(), (1280, 720));
        s.camera = Some(Camera {
            eye: Vec3::ZERO,
            target: Vec3::new(0.0, 0.0, -1.0),
            up: Vec3::Y,
            fov_y_deg: 45.0,
            near: 0.5,
            far: 10.0,
        });
        scenes.push(s);
    }
    if wanted("spot-1080p") {
        match corpus {
            None => skipped.push(format!("spot-1080p: {no_corpus}")),
            Some(c) => {
                let spot = Mesh::load(&c.join("spot/spot_triangulated.obj").to_string_lossy());
                let tex = TextureData::load(&c.join("spot/spot_texture.png").to_string_lossy());
                match (spot, tex) {
                    (Ok(mesh), Ok(t)) => {
                        let mut s = Scene::new("spot-1080p", mesh, (1920, 1080));
                        s.shader = UserShader::from_bytes(
                            "playground/texture.wgsl",
                            include_bytes!("../../playground/texture.wgsl"),
                        )
                        .map_err(|d| crate::SessionError::Shader(d.into()))?;
                        s.tex0 = Some(t);
                        scenes.push(s);
                    }
                    (Err(e), _) => skipped.push(format!("spot-1080p: {e}")),
                    (_, Err(e)) => skipped.push(format!("spot-1080p: {e}")),
                }
            }
        }
    }
    Ok((scenes, skipped))
}

/// Scaling: the cost against triangle count (sphere:N has about N² triangles; 2000 gives
/// 4M, whose 2M 64-byte vertex records just fit a 128 MiB binding) and against resolution.
pub fn sweep_cases() -> Result<Vec<Scene>, BenchError> {
    let mut cases = Vec::new();
    for n in [32u32, 100, 316, 1000, 2000] {
        let mesh = Mesh::load(&format!("builtin:sphere:{n}"))?;
        let label = format!("{} triangles @ 1280x720", mesh.triangle_count());
        cases.push(Scene::new(&label, mesh, (1280, 720)));
    }
    for side in [256u32, 512, 1024, 2048] {
        let label = format!("99k triangles @ {side}x{side}");
        cases.push(Scene::new(&label, Mesh::load("builtin:sphere:316")?, (side, side)));
    }
    Ok(cases)
}
