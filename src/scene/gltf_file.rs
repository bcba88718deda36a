//! glTF 2.0 files (`.gltf` with its buffers and images, or `.glb`) through the `gltf`
//! crate: every triangle primitive of the default scene with its node transforms
//! applied, in node and primitive order (the triangle ids), with positions, normals,
//! uv0, vertex colours and the first base-colour texture.

use super::gltf_check as check;
use super::mesh::{Mesh, MeshError};
use super::texture::TextureData;
use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use std::path::{Path, PathBuf};

struct Builder<'a> {
    buffers: &'a [::gltf::buffer::Data],
    mesh: Mesh,
    /// some primitive had no NORMAL: the mesh's normals are averaged face normals
    missing_normals: bool,
    /// the first base-colour texture's image index
    texture: Option<usize>,
    /// what to say once about the file (see `Mesh::notes`)
    notes: Vec<String>,
}

impl Builder<'_> {
    fn note(&mut self, note: String) {
        if !self.notes.contains(&note) {
            self.notes.push(note);
        }
    }
}

pub(super) fn load_gltf(path: &Path) -> Result<Mesh, MeshError> {
    let name = path.display().to_string();
    let err = |message: String| MeshError::Load {
        path: name.clone(),
        message,
    };
    let bytes =
        crate::input::read_capped(path, "mesh", crate::input::MAX_MESH_BYTES).map_err(|e| err(e.to_string()))?;
    let parts = check::split(&bytes).map_err(|e| err(format!("not a readable glTF 2.0 file: {e}")))?;
    let (json, dropped) = check::prepare_json(parts.json).map_err(err)?;
    let required: Vec<String> = json
        .get("extensionsRequired")
        .and_then(|e| e.as_array())
        .map(|a| a.iter().filter_map(|v| v.as_str().map(str::to_string)).collect())
        .unwrap_or_default();
    let document = serde_json::from_value::<::gltf::json::Root>(json)
        .map_err(|e| err(format!("not a readable glTF 2.0 file: {e}")))
        .and_then(|root| {
            ::gltf::Document::from_json(root).map_err(|e| {
                // an extension the file requires fails validation: say which, and what to do
                match required.iter().find(|ext| e.to_string().contains(ext.as_str())) {
                    Some(ext) => {
                        let why = match ext.as_str() {
                            "KHR_draco_mesh_compression" => {
                                ": its meshes are Draco-compressed; export them without Draco"
                            }
                            "EXT_meshopt_compression" => ": its buffers are meshopt-compressed; export them without it",
                            _ => "",
                        };
                        err(format!(
                            "it requires the extension {ext}, which rastertoy does not read{why} ({e})"
                        ))
                    }
                    None => err(format!("not a readable glTF 2.0 file: {e}")),
                }
            })
        })?;
    let base = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut sources = vec![path.to_path_buf()];
    let buffers = read_buffers(&document, parts.bin, base, &mut sources).map_err(err)?;
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or_else(|| err("it has no scene".into()))?;
    let nodes = check::scene_nodes(&scene, document.nodes().len()).map_err(err)?;
    check_size(&nodes).map_err(err)?;
    let mut b = Builder {
        buffers: &buffers,
        mesh: Mesh::default(),
        missing_normals: false,
        texture: None,
        notes: dropped
            .iter()
            .map(|d| format!("its {d} are not played: the meshes are drawn at rest"))
            .collect(),
    };
    for (node, world) in &nodes {
        b.node(node, *world).map_err(err)?;
    }
    let mut mesh = b.mesh;
    if mesh.indices.is_empty() {
        return Err(MeshError::Empty { path: name });
    }
    if let Some(index) = b.texture {
        let image = document
            .images()
            .nth(index)
            .ok_or_else(|| err("a texture names no image".into()))?;
        mesh.texture = Some(match image.source() {
            // a file beside it: through the guarded reader
            ::gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => {
                let path = check::local_file(base, uri, &format!("image {index}")).map_err(err)?;
                sources.push(path.clone());
                let bytes = crate::input::read_capped(&path, "texture", crate::input::MAX_IMAGE_BYTES)
                    .map_err(|e| err(e.to_string()))?;
                TextureData::decode(&path.display().to_string(), bytes).map_err(|e| err(e.to_string()))?
            }
            source => {
                // a data URI or a buffer view: no file is read (file URIs are the arm above)
                let data = ::gltf::image::Data::from_source(source, Some(base), &buffers)
                    .map_err(|e| err(format!("its base-colour texture (image {index}): {e}")))?;
                to_rgba(&format!("{name} image {index}"), &data).map_err(err)?
            }
        });
    }
    mesh.sources = sources;
    mesh.notes = b.notes.iter().map(|n| format!("{name}: {n}")).collect();
    if b.missing_normals {
        mesh.recompute_normals(Default::default());
        mesh.normals_from_file = false;
    } else {
        mesh.normals_from_file = true;
    }
    Ok(mesh)
}

/// The scene's vertices and triangles, every instance of a mesh counted, within the
/// triangle ids' 32 bits and the memory this process may still take, before anything
/// is copied.
fn check_size(nodes: &[(::gltf::Node, glam::Mat4)]) -> Result<(), String> {
    let (mut vertices, mut triangles) = (0u64, 0u64);
    for (node, _) in nodes {
        for prim in node.mesh().iter().flat_map(|m| m.primitives()) {
            let (v, t) = check::primitive_size(&prim);
            vertices += v;
            triangles += t;
        }
    }
    if triangles >= (u32::MAX / 3) as u64 {
        return Err(format!(
            "its scene has {triangles} triangles (meshes counted once a node that draws them), past the {} that \
             32-bit triangle ids allow",
            u32::MAX / 3
        ));
    }
    // the copy here, and the two the renderer makes of it on the way to the GPU
    let bytes = vertices * (std::mem::size_of::<[f32; 12]>() as u64 + 2 * 64) + triangles * 3 * 12;
    crate::memory::check(
        &format!(
            "its scene of {vertices} vertices and {triangles} triangles (meshes counted once a node that draws them)"
        ),
        bytes,
        0.5,
    )
}

/// The file's buffers: files beside it through the guarded reader (a regular file inside
/// the model's folder, capped as a mesh is; each added to `sources`), data URIs and a
/// .glb's binary chunk decoded in memory.
fn read_buffers(
    document: &::gltf::Document,
    blob: Option<&[u8]>,
    base: &Path,
    sources: &mut Vec<PathBuf>,
) -> Result<Vec<::gltf::buffer::Data>, String> {
    let mut blob = blob.map(<[u8]>::to_vec);
    let mut out = Vec::new();
    for buffer in document.buffers() {
        let data = match buffer.source() {
            ::gltf::buffer::Source::Uri(uri) if !uri.starts_with("data:") => {
                let path = check::local_file(base, uri, &format!("buffer {}", buffer.index()))?;
                sources.push(path.clone());
                ::gltf::buffer::Data(
                    crate::input::read_capped(&path, "mesh buffer", crate::input::MAX_MESH_BYTES)
                        .map_err(|e| e.to_string())?,
                )
            }
            source => ::gltf::buffer::Data::from_source_and_blob(source, None, &mut blob)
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

impl Builder<'_> {
    /// The primitives of `node`'s mesh at `world`; skins and morph targets are drawn at rest.
    fn node(&mut self, node: &::gltf::Node, world: Mat4) -> Result<(), String> {
        let Some(m) = node.mesh() else { return Ok(()) };
        if node.skin().is_some() {
            self.note("its skins are not applied: the meshes are drawn in their bind pose".into());
        }
        for prim in m.primitives() {
            if prim.morph_targets().next().is_some() {
                self.note("its morph targets are not applied: the meshes are drawn at rest".into());
            }
            self.primitive(&prim, world)
                .map_err(|e| format!("mesh {} primitive {}: {e}", m.index(), prim.index()))?;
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
        use ::gltf::Semantic;
        // every accessor this reads is checked before the crate's readers touch it
        let buffer_len = |b: usize| self.buffers.get(b).map_or(0, |d| d.len());
        let Some(position) = prim.get(&Semantic::Positions) else {
            return Err("it has no POSITION attribute".into());
        };
        check::check_accessor(&position, "POSITION", buffer_len)?;
        let n = position.count();
        // the uv set the base-colour texture reads (TEXCOORD_n, n its texCoord)
        let texture = prim.material().pbr_metallic_roughness().base_color_texture();
        let mut uv_set = texture.as_ref().map_or(0, |t| t.tex_coord());
        if uv_set != 0 && prim.get(&Semantic::TexCoords(uv_set)).is_none() {
            self.note(format!(
                "its base-colour texture reads TEXCOORD_{uv_set}, which a primitive does not have: it gets \
                 TEXCOORD_0"
            ));
            uv_set = 0;
        }
        let attributes = [
            ("NORMAL", Semantic::Normals),
            ("TEXCOORD", Semantic::TexCoords(uv_set)),
            ("COLOR", Semantic::Colors(0)),
        ];
        for (what, semantic) in &attributes {
            if let Some(acc) = prim.get(semantic) {
                check::check_accessor(&acc, what, buffer_len)?;
                // every attribute has one value a vertex
                if acc.count() != n {
                    return Err(format!("its {what} has {} values for {n} positions", acc.count()));
                }
            }
        }
        if let Some(indices) = prim.indices() {
            check::check_accessor(&indices, "indices", buffer_len)?;
        }
        if n == 0 {
            return Ok(());
        }
        let reader = prim.reader(|b| self.buffers.get(b.index()).map(|d| &d.0[..]));
        let unreadable = |what: &str| format!("its {what} accessor could not be read");
        let positions: Vec<Vec3> = reader
            .read_positions()
            .ok_or_else(|| unreadable("POSITION"))?
            .map(|p| world.transform_point3(Vec3::from(p)))
            .collect();
        let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
        let normals: Option<Vec<Vec3>> = reader.read_normals().map(|it| {
            it.map(|v| (normal_matrix * Vec3::from(v)).normalize_or_zero())
                .collect()
        });
        let uvs: Option<Vec<Vec2>> = reader
            .read_tex_coords(uv_set)
            .map(|t| t.into_f32().map(Vec2::from).collect());
        let colors: Option<Vec<Vec4>> = reader
            .read_colors(0)
            .map(|c| c.into_rgba_f32().map(Vec4::from).collect());
        let factor = Vec4::from(prim.material().pbr_metallic_roughness().base_color_factor());
        let order: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None if prim.indices().is_some() => return Err(unreadable("index")),
            None => (0..n as u32).collect(),
        };
        if [
            &normals.as_ref().map(Vec::len),
            &uvs.as_ref().map(Vec::len),
            &colors.as_ref().map(Vec::len),
        ]
        .iter()
        .any(|l| l.is_some_and(|l| l != n))
        {
            return Err(unreadable("attribute"));
        }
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
            self.texture = texture.map(|t| t.texture().source().index());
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
