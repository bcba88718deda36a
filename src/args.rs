//! The arguments every session command shares (`run`, `render`, `test` cases and the
//! manifest's `args`), and the rules of a shader file's `// rastertoy:` lines. They live
//! in the library so that [`crate::testing`] parses a case's arguments exactly as
//! `rastertoy render` does.

use crate::raster::{Cull, Raster, View, MAX_SIZE};
use crate::scene::{Filter, LightSpace, Normals};
use crate::{Atomics, CameraSpec, SessionSpec, VisibilityChoice};
use glam::Vec3;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct SessionArgs {
    /// The shader: a .wgsl file with fn fragment(in: Fragment) -> vec4<f32>, a GLSL file (.frag, .glsl: the
    /// notes' style or Shadertoy's mainImage), or a folder of Shadertoy passes (image.frag, buffer_a.frag …,
    /// common.frag) [default: the embedded playground/default.wgsl]
    pub shader: Option<PathBuf>,
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub inputs: InputArgs,
    /// Shader time in seconds (of the first frame)
    #[arg(long, default_value_t = 0.0)]
    pub time: f32,
}

#[derive(clap::Args)]
pub struct SceneArgs {
    /// Mesh: an OBJ or glTF (.gltf, .glb) file, or builtin:NAME (--help lists them)
    #[arg(long, default_value = "builtin:sphere", long_help = mesh_help())]
    pub mesh: String,
    /// Image size in pixels, WxH, at most 16384 each way. One render holds 8 bytes a pixel
    /// (of one panel) in the adapter's storage binding (4096×4096 on lavapipe's 128 MiB):
    /// past that, `render` draws tiles and the window renders smaller and scales
    #[arg(long, default_value = "800x600", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Camera position x,y,z. Given --eye or --target, nothing is re-framed; given neither, the camera frames the mesh's bounding sphere
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    /// Point the camera looks at, x,y,z [default: the bounding sphere's centre]
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub target: Option<Vec3>,
    /// Up direction x,y,z
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, default_value = "0,1,0")]
    pub up: Vec3,
    /// Vertical field of view in degrees
    #[arg(long, default_value_t = 45.0)]
    pub fov: f32,
    /// Where the default lights are: beside the camera, moving with it (camera), or fixed
    /// around the mesh whatever the camera does (world: what the view-independence of
    /// diffuse light needs)
    #[arg(long, value_enum, default_value = "camera")]
    pub light_space: LightSpace,
    /// Turn the camera about its target by DEG degrees a second of shader time (around
    /// --up): frame f at time t looks from the eye turned by DEG·t
    #[arg(long, value_name = "DEG", default_value_t = 0.0, allow_hyphen_values = true)]
    pub orbit: f32,
    /// Near plane distance [default: max((d−r)/2, r/1000), d = eye to sphere centre, r = radius]
    #[arg(long)]
    pub near: Option<f32>,
    /// Far plane distance [default: 2(d + r)]
    #[arg(long)]
    pub far: Option<f32>,
    /// Face culling; counter-clockwise as seen from the camera is the front
    #[arg(long, value_enum, default_value = "none")]
    pub cull: Cull,
    /// What to write: your shader, or a built-in debug view
    #[arg(long, value_enum, default_value = "shaded")]
    pub view: View,
    /// Visibility path: one 64-bit atomicMin, or a 32-bit depth pass then id pass
    #[arg(long, value_enum, default_value = "auto")]
    pub atomics: Atomics,
    /// Visible-surface algorithm: the z-buffer, the painter's algorithm (back to front by
    /// centroid depth, no depth test), or both side by side (painter left)
    #[arg(long, value_enum, default_value = "zbuffer")]
    pub visibility: VisibilityChoice,
    /// Quantise depth to N bits (1..=24) before the z-test, to show z-fighting [default: full f32]
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=24))]
    pub depth_bits: Option<u32>,
    /// Rasterizer: rastertoy's compute rasterizer, or the GPU's own (a render pipeline
    /// running the same fragment()), for comparison
    #[arg(long, value_enum, default_value = "compute")]
    pub raster: Raster,
    /// Clear the screen passes' buffers every N frames (before frames N, 2N, …): a stateful
    /// shader then loops, and a sequence's range or shard runs at most N−1 frames before it
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub reset_every: Option<u32>,
    /// Vertex normals: from the file (else averaged), or averaged from face normals,
    /// unweighted (N_v = ΣN_i/‖ΣN_i‖), area- or angle-weighted
    #[arg(long, value_enum, default_value = "file")]
    pub normals: Normals,
}

#[derive(clap::Args)]
pub struct InputArgs {
    /// Set a shader parameter declared with `// @param` (repeatable), e.g. --set gloss=64
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Texture tex0: a PNG/JPEG file, builtin:uv-grid, builtin:checker[:N], builtin:tiny16 or builtin:white [default: builtin:uv-grid]
    #[arg(long)]
    pub tex0: Option<String>,
    /// Texture tex1 [default: builtin:checker]
    #[arg(long)]
    pub tex1: Option<String>,
    /// Texture tex2 [default: builtin:white]
    #[arg(long)]
    pub tex2: Option<String>,
    /// Texture tex3 [default: builtin:white]
    #[arg(long)]
    pub tex3: Option<String>,
    /// The filter that sample_filtered() uses (globals.texture_filter)
    #[arg(long, value_enum, default_value = "bilinear")]
    pub filter: Filter,
    /// Draw only this one of the shader's `// @panels`, by name or number from 1, e.g.
    /// --panel Gouraud [default: all of them, side by side]
    #[arg(long, value_name = "NAME")]
    pub panel: Option<String>,
    /// A folder the shader's `#include`s may read besides its own folder and those below
    /// it (repeatable); an include elsewhere is refused, and never quoted
    #[arg(long, value_name = "DIR")]
    pub include_dir: Vec<PathBuf>,
}

/// `--mesh`'s long help: the formats, and every built-in with what it is.
fn mesh_help() -> String {
    let mut s = String::from(
        "Mesh: a Wavefront OBJ file (v, vt, vn, f; polygons are split into fans; \
         `v x y z r g b` vertex colours), a glTF 2.0 file (.gltf with its .bin and images, or \
         .glb: the default scene's triangles, its base-colour texture as tex0), or one of the \
         built-ins:\n",
    );
    for (name, what) in crate::scene::BUILTINS {
        s.push_str(&format!("  builtin:{name:<22} {what}\n"));
    }
    s
}

impl SessionArgs {
    /// The session these arguments ask for.
    pub fn spec(&self) -> SessionSpec {
        let (s, i) = (&self.scene, &self.inputs);
        SessionSpec {
            shader: self.shader.as_deref().map(crate::shader::glsl::project::shader_path),
            mesh: s.mesh.clone(),
            normals: s.normals,
            textures: [i.tex0.clone(), i.tex1.clone(), i.tex2.clone(), i.tex3.clone()],
            sets: i.set.clone(),
            size: s.size,
            camera: CameraSpec {
                eye: s.eye,
                target: s.target,
                up: Some(s.up),
                fov_y_deg: Some(s.fov),
                near: s.near,
                far: s.far,
            },
            light_space: s.light_space,
            orbit: s.orbit,
            atomics: s.atomics,
            raster: s.raster,
            view: s.view,
            cull: s.cull,
            visibility: s.visibility,
            depth_bits: s.depth_bits.unwrap_or(0),
            filter: i.filter,
            time: self.time,
            panel: i.panel.clone(),
            include_dirs: i.include_dir.clone(),
            posters: Default::default(),
            reset_every: s.reset_every,
        }
    }
}

pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WxH, like 800x600, not {s:?}"))?;
    let w: u32 = w.trim().parse().map_err(|_| format!("bad width in {s:?}"))?;
    let h: u32 = h.trim().parse().map_err(|_| format!("bad height in {s:?}"))?;
    if w == 0 || h == 0 || w > MAX_SIZE || h > MAX_SIZE {
        return Err(format!("each side must be 1..={MAX_SIZE}, got {w}x{h}"));
    }
    Ok((w, h))
}

pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("expected x,y,z, not {s:?}"));
    }
    let mut v = [0.0f32; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = p.trim().parse().map_err(|_| format!("{p:?} is not a number"))?;
        if !slot.is_finite() {
            return Err(format!("{p:?} is not finite"));
        }
    }
    Ok(Vec3::from_array(v))
}

/// What a `// rastertoy:` line may set: the scene (mesh, textures, camera, parameters,
/// views, size), never where anything is written or what else runs. A shader file is
/// shared; opening one must not overwrite the opener's files.
pub const FILE_OPTIONS: &[&str] = &[
    "--mesh",
    "--normals",
    "--tex0",
    "--tex1",
    "--tex2",
    "--tex3",
    "--filter",
    "--set",
    "--panel",
    "--eye",
    "--target",
    "--up",
    "--fov",
    "--near",
    "--far",
    "--light-space",
    "--orbit",
    "--cull",
    "--view",
    "--visibility",
    "--depth-bits",
    "--atomics",
    "--raster",
    "--size",
    "--time",
    "--reset-every",
];

/// A `// rastertoy:` line that sets what it may not, or an option without its value.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FileOptionError {
    #[error(
        "{file}:{line}: a `// rastertoy:` line may set the scene only ({}), and `{word}` is not one of \
         those: output paths and anything else that writes come from your command line, never \
         from a shader file",
        FILE_OPTIONS.join(" ")
    )]
    NotAScene { file: String, line: usize, word: String },
    #[error("{file}:{line}: `{word}` in the `// rastertoy:` line needs a value")]
    NoValue { file: String, line: usize, word: String },
}

/// Checks the words of a `// rastertoy:` line (line `n` of `file`): only
/// [`FILE_OPTIONS`], each with its value.
pub fn check_file_options(file: &str, n: usize, words: &[String]) -> Result<(), FileOptionError> {
    let mut i = 0;
    while i < words.len() {
        let w = &words[i];
        let (opt, inline) = match w.split_once('=') {
            Some((o, _)) => (o, true),
            None => (w.as_str(), false),
        };
        let at = || (file.to_string(), n, w.clone());
        if !FILE_OPTIONS.contains(&opt) {
            let (file, line, word) = at();
            return Err(FileOptionError::NotAScene { file, line, word });
        }
        if !inline && words.get(i + 1).is_none() {
            let (file, line, word) = at();
            return Err(FileOptionError::NoValue { file, line, word });
        }
        i += if inline { 1 } else { 2 };
    }
    Ok(())
}

/// The `// rastertoy:` lines of a shader's text: (line number from 1, its words). A
/// Shadertoy pass's channel wiring (`--channel0 buffer_a`) is the shader's, read where
/// it is translated, and is not among them.
pub fn file_default_lines(text: &str) -> Vec<(usize, Vec<String>)> {
    text.lines()
        .enumerate()
        .filter_map(|(n, line)| {
            let rest = line.trim_start().strip_prefix("// rastertoy:")?;
            let words: Vec<String> = rest.split_whitespace().map(str::to_string).collect();
            Some((n + 1, crate::shader::glsl::channels::split_words(&words).1))
        })
        .collect()
}

#[cfg(test)]
mod fuzz {
    //! The command line's value parsers and the `// rastertoy:` line check on generated
    //! words: they never panic, and what they accept is what they say.
    use super::*;

    fn words(seed: u64) -> Vec<String> {
        let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut next = move || {
            x ^= x >> 12;
            x ^= x << 25;
            x ^= x >> 27;
            x.wrapping_mul(0x2545_F491_4F6C_DD1D)
        };
        let pieces = [
            "--mesh",
            "--size",
            "-o",
            "--output=x.png",
            "--set",
            "k=1",
            "1,2,3",
            "nan",
            "inf",
            "-1e39",
            "16384x1",
            "0x0",
            "x",
            "",
            "=",
            "--fov",
            "--eye",
            "1,,2",
            "1,2,3,4",
            "99999999999x2",
            "--frames",
            "builtin:cube",
            "é",
            "--set=k=2",
            "--near",
            "--time",
        ];
        (0..next() % 8)
            .map(|_| pieces[(next() % pieces.len() as u64) as usize].to_string())
            .collect()
    }

    #[test]
    fn value_parsers_and_the_file_line_check_never_panic() {
        for seed in 0..20_000u64 {
            let w = words(seed);
            let joined = w.concat();
            if let Ok((a, b)) = parse_size(&joined) {
                assert!((1..=MAX_SIZE).contains(&a) && (1..=MAX_SIZE).contains(&b), "{joined:?}");
            }
            if let Ok(v) = parse_vec3(&joined) {
                assert!(v.is_finite(), "{joined:?}");
            }
            if check_file_options("f.wgsl", 1, &w).is_ok() {
                // accepted words are scene options, each with a value
                let mut i = 0;
                while i < w.len() {
                    let opt = w[i].split('=').next().unwrap_or_default();
                    assert!(FILE_OPTIONS.contains(&opt), "{w:?}");
                    i += if w[i].contains('=') { 1 } else { 2 };
                }
            }
        }
    }
}
