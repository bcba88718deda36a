//! glTF 2.0 files (`.gltf` with its buffers and images, or `.glb`) through the `gltf`
//! crate: every triangle primitive of the default scene with its node transforms
//! applied, in node and primitive order (the triangle ids), with positions, normals,
//! uv0, vertex colours and the first base-colour texture.

use super::mesh::{Mesh, MeshError};
use super::texture::TextureData;
use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use std::path::Path;

struct Builder<'a> {
    buffers: &'a [::gltf::buffer::Data],
    base: Option<&'a Path>,
    mesh: Mesh,
    /// some primitive had no NORMAL: the mesh's normals are averaged face normals
    missing_normals: bool,
    /// the first base-colour texture's image index
    texture: Option<usize>,
}

pub(super) fn load_gltf(path: &Path) -> Result<Mesh, MeshError> {
    let name = path.display().to_string();
    let err = |message: String| MeshError::Load {
        path: name.clone(),
        message,
    };
    let bytes =
        crate::input::read_capped(path, "mesh", crate::input::MAX_MESH_BYTES).map_err(|e| err(e.to_string()))?;
    let gltf = ::gltf::Gltf::from_slice(&bytes).map_err(|e| {
        // an extension the file requires fails validation: say which, and what to do
        let required = ::gltf::Gltf::from_slice_without_validation(&bytes)
            .ok()
            .and_then(|g| g.document.extensions_required().next().map(str::to_string));
        match required {
            Some(ext) if e.to_string().contains(&ext) => {
                let why = match ext.as_str() {
                    "KHR_draco_mesh_compression" => ": its meshes are Draco-compressed; export them without Draco",
                    "EXT_meshopt_compression" => ": its buffers are meshopt-compressed; export them without it",
                    _ => "",
                };
                err(format!(
                    "it requires the extension {ext}, which rastertoy does not read{why} ({e})"
                ))
            }
            _ => err(format!("not a readable glTF 2.0 file: {e}")),
        }
    })?;
    let base = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let buffers = read_buffers(&gltf, base).map_err(err)?;
    let scene = gltf
        .document
        .default_scene()
        .or_else(|| gltf.document.scenes().next())
        .ok_or_else(|| err("it has no scene".into()))?;
    let mut b = Builder {
        buffers: &buffers,
        base: Some(base),
        mesh: Mesh::default(),
        missing_normals: false,
        texture: None,
    };
    for node in scene.nodes() {
        b.visit(&node, Mat4::IDENTITY).map_err(err)?;
    }
    let mut mesh = b.mesh;
    if mesh.indices.is_empty() {
        return Err(MeshError::Empty { path: name });
    }
    mesh.sources = vec![path.to_path_buf()];
    for buffer in gltf.document.buffers() {
        if let ::gltf::buffer::Source::Uri(uri) = buffer.source() {
            if !uri.starts_with("data:") {
                mesh.sources.push(base.join(percent_decoded(uri)));
            }
        }
    }
    if let Some(index) = b.texture {
        let image = gltf
            .document
            .images()
            .nth(index)
            .ok_or_else(|| err("a texture names no image".into()))?;
        if let ::gltf::image::Source::Uri { uri, .. } = image.source() {
            if !uri.starts_with("data:") {
                mesh.sources.push(base.join(percent_decoded(uri)));
            }
        }
        mesh.texture = Some(match image.source() {
            // a file beside it: through the guarded reader
            ::gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => {
                let path = base.join(percent_decoded(uri));
                let bytes = crate::input::read_capped(&path, "texture", crate::input::MAX_IMAGE_BYTES)
                    .map_err(|e| err(e.to_string()))?;
                TextureData::decode(&path.display().to_string(), bytes).map_err(|e| err(e.to_string()))?
            }
            source => {
                let data = ::gltf::image::Data::from_source(source, b.base, &buffers)
                    .map_err(|e| err(format!("its base-colour texture (image {index}): {e}")))?;
                to_rgba(&format!("{name} image {index}"), &data).map_err(err)?
            }
        });
    }
    if b.missing_normals {
        mesh.recompute_normals(Default::default());
        mesh.normals_from_file = false;
    } else {
        mesh.normals_from_file = true;
    }
    Ok(mesh)
}

/// The file's buffers: files beside it through the guarded reader (a regular file, capped
/// as a mesh is), data URIs and a .glb's binary chunk decoded in memory.
fn read_buffers(gltf: &::gltf::Gltf, base: &Path) -> Result<Vec<::gltf::buffer::Data>, String> {
    let mut blob = gltf.blob.clone();
    let mut out = Vec::new();
    for buffer in gltf.document.buffers() {
        let data = match buffer.source() {
            ::gltf::buffer::Source::Uri(uri) if !uri.starts_with("data:") => {
                let path = base.join(percent_decoded(uri));
                ::gltf::buffer::Data(
                    crate::input::read_capped(&path, "mesh buffer", crate::input::MAX_MESH_BYTES)
                        .map_err(|e| e.to_string())?,
                )
            }
            source => ::gltf::buffer::Data::from_source_and_blob(source, Some(base), &mut blob)
                .map_err(|e| format!("buffer {}: {e}", buffer.index()))?,
        };
        if data.len() < buffer.length() {
            return Err(format!(
                "buffer {} holds {} bytes, and the file says {}",
                buffer.index(),
                data.len(),
                buffer.length()
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// A relative URI's path, its %XX escapes decoded.
fn percent_decoded(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        match (
            bytes[i],
            bytes.get(i + 1).copied().and_then(hex),
            bytes.get(i + 2).copied().and_then(hex),
        ) {
            (b'%', Some(h), Some(l)) => {
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            (b, _, _) => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

impl Builder<'_> {
    fn visit(&mut self, node: &::gltf::Node, parent: Mat4) -> Result<(), String> {
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(m) = node.mesh() {
            for prim in m.primitives() {
                self.primitive(&prim, world)
                    .map_err(|e| format!("mesh {} primitive {}: {e}", m.index(), prim.index()))?;
            }
        }
        for child in node.children() {
            self.visit(&child, world)?;
        }
        Ok(())
    }

    fn primitive(&mut self, prim: &::gltf::Primitive, world: Mat4) -> Result<(), String> {
        use ::gltf::mesh::Mode;
        let mode = prim.mode();
        if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
            return Err(format!(
                "it is drawn as {mode:?}: rastertoy draws triangles, not points or lines"
            ));
        }
        if prim.attributes().any(|(_, a)| a.sparse().is_some()) || prim.indices().is_some_and(|a| a.sparse().is_some())
        {
            return Err("it uses a sparse accessor, which rastertoy does not read".into());
        }
        use ::gltf::Semantic;
        let reader = prim.reader(|b| self.buffers.get(b.index()).map(|d| &d.0[..]));
        // an accessor the file names, which the reader cannot read: it does not fit its buffer
        let unreadable = |what: &str| format!("its {what} accessor does not fit the buffer it points into");
        let positions: Vec<Vec3> = match reader.read_positions() {
            Some(p) => p.map(|p| world.transform_point3(Vec3::from(p))).collect(),
            None if prim.get(&Semantic::Positions).is_some() => return Err(unreadable("POSITION")),
            None => return Err("it has no POSITION attribute".into()),
        };
        let n = positions.len();
        // every attribute has one value a vertex
        let check = |what: &str, semantic: Semantic, len: Option<usize>| match len {
            None if prim.get(&semantic).is_some() => Err(unreadable(what)),
            Some(k) if k != n => Err(format!("its {what} has {k} values for {n} positions")),
            _ => Ok(()),
        };
        let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
        let normals: Option<Vec<Vec3>> = reader.read_normals().map(|it| {
            it.map(|v| (normal_matrix * Vec3::from(v)).normalize_or_zero())
                .collect()
        });
        let uvs: Option<Vec<Vec2>> = reader
            .read_tex_coords(0)
            .map(|t| t.into_f32().map(Vec2::from).collect());
        let colors: Option<Vec<Vec4>> = reader
            .read_colors(0)
            .map(|c| c.into_rgba_f32().map(Vec4::from).collect());
        check("NORMAL", Semantic::Normals, normals.as_ref().map(Vec::len))?;
        check("TEXCOORD_0", Semantic::TexCoords(0), uvs.as_ref().map(Vec::len))?;
        check("COLOR_0", Semantic::Colors(0), colors.as_ref().map(Vec::len))?;
        let factor = Vec4::from(prim.material().pbr_metallic_roughness().base_color_factor());
        let order: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None if prim.indices().is_some() => return Err(unreadable("index")),
            None => (0..n as u32).collect(),
        };
        let mut triangles: Vec<[u32; 3]> = match mode {
            Mode::TriangleStrip => (2..order.len())
                .map(|i| {
                    if i % 2 == 0 {
                        [order[i - 2], order[i - 1], order[i]]
                    } else {
                        [order[i - 1], order[i - 2], order[i]]
                    }
                })
                .collect(),
            Mode::TriangleFan => (2..order.len()).map(|i| [order[0], order[i - 1], order[i]]).collect(),
            _ => order.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        };
        if let Some(bad) = triangles.iter().flatten().find(|&&i| i as usize >= n) {
            return Err(format!("an index is {bad}, but it has {n} vertices"));
        }
        // a mirroring transform turns counter-clockwise faces clockwise: turn them back
        if world.determinant() < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        if normals.is_none() {
            self.missing_normals = true;
        }
        if self.texture.is_none() {
            self.texture = prim
                .material()
                .pbr_metallic_roughness()
                .base_color_texture()
                .map(|t| t.texture().source().index());
        }
        let m = &mut self.mesh;
        let base = m.positions.len() as u32;
        m.positions.extend(&positions);
        m.normals.extend(normals.unwrap_or_else(|| vec![Vec3::ZERO; n]));
        m.has_uv = (m.has_uv || base == 0) && uvs.is_some();
        m.uvs.extend(uvs.unwrap_or_else(|| vec![Vec2::ZERO; n]));
        m.colors.extend(
            colors
                .unwrap_or_else(|| vec![Vec4::ONE; n])
                .into_iter()
                .map(|c| c * factor),
        );
        m.indices.extend(triangles.iter().map(|t| t.map(|i| i + base)));
        Ok(())
    }
}

/// A glTF image as RGBA8 (16-bit and float channels scaled to 8 bits).
fn to_rgba(name: &str, data: &::gltf::image::Data) -> Result<TextureData, String> {
    use ::gltf::image::Format::*;
    let (channels, bytes_per) = match data.format {
        R8 => (1, 1),
        R8G8 => (2, 1),
        R8G8B8 => (3, 1),
        R8G8B8A8 => (4, 1),
        R16 => (1, 2),
        R16G16 => (2, 2),
        R16G16B16 => (3, 2),
        R16G16B16A16 => (4, 2),
        R32G32B32FLOAT => (3, 4),
        R32G32B32A32FLOAT => (4, 4),
    };
    let count = data.width as usize * data.height as usize;
    if data.pixels.len() < count * channels * bytes_per {
        return Err(format!("{name} is shorter than its size says"));
    }
    let value = |px: usize, c: usize| -> u8 {
        let at = (px * channels + c) * bytes_per;
        match bytes_per {
            1 => data.pixels[at],
            2 => (u16::from_le_bytes([data.pixels[at], data.pixels[at + 1]]) >> 8) as u8,
            _ => {
                let f = f32::from_le_bytes(data.pixels[at..at + 4].try_into().unwrap_or([0; 4]));
                (f.clamp(0.0, 1.0) * 255.0).round() as u8
            }
        }
    };
    let mut rgba = Vec::with_capacity(count * 4);
    for px in 0..count {
        let c = |k: usize| if k < channels { value(px, k) } else { 0 };
        let (r, g, b, a) = match channels {
            1 => (c(0), c(0), c(0), 255),
            2 => (c(0), c(0), c(0), c(1)),
            3 => (c(0), c(1), c(2), 255),
            _ => (c(0), c(1), c(2), c(3)),
        };
        rgba.extend_from_slice(&[r, g, b, a]);
    }
    Ok(TextureData {
        name: name.to_string(),
        width: data.width,
        height: data.height,
        rgba,
    })
}

/// Whether `path` names a glTF file.
pub fn is_gltf(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}
