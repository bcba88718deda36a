//! Triangle meshes and their vertex normals. Loading: obj.rs (OBJ files) and
//! builtin.rs (the built-in shapes).

use glam::{Vec2, Vec3, Vec4};
use std::path::Path;

/// An indexed triangle mesh. Triangle `i` is `indices[i]`: its id in the
/// visibility buffer.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub uvs: Vec<Vec2>,
    pub colors: Vec<Vec4>,
    pub indices: Vec<[u32; 3]>,
    /// Where the normals came from.
    pub normals_from_file: bool,
    pub has_uv: bool,
    /// a glTF file's base-colour texture (bound as tex0 unless the user gives one)
    pub texture: Option<super::texture::TextureData>,
    /// the files it was read from (a glTF's buffers and images too), for hot reload
    pub sources: Vec<std::path::PathBuf>,
    /// what the loader says once about the file: what of it is not drawn (a glTF's
    /// skins, morph targets, animations), and what stands in
    pub notes: Vec<String>,
}

/// How face normals are weighted when vertex normals are averaged.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum NormalWeighting {
    /// N_v = Σ n̂_i / ‖Σ n̂_i‖ (the notes' formula)
    #[default]
    Unweighted,
    /// weighted by face area
    Area,
    /// weighted by the face's angle at the vertex
    Angle,
}

/// Where vertex normals come from (`--normals`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Normals {
    /// from the file (averaged face normals where it has none)
    #[default]
    File,
    /// averaged face normals, N_v = ΣN_i/‖ΣN_i‖
    Unweighted,
    /// averaged face normals weighted by face area
    Area,
    /// averaged face normals weighted by the face's angle at the vertex
    Angle,
    /// each triangle its own face normal (its vertices split), for flat shading of a
    /// mesh that has smooth normals or none
    Flat,
}

impl Normals {
    /// The averaging asked for (None keeps the file's normals).
    pub fn weighting(self) -> Option<NormalWeighting> {
        match self {
            Normals::File => None,
            Normals::Unweighted => Some(NormalWeighting::Unweighted),
            Normals::Area => Some(NormalWeighting::Area),
            Normals::Angle => Some(NormalWeighting::Angle),
            Normals::Flat => None,
        }
    }
}

/// Vertex keys that weld bit-identical positions, so that seams (uv or normal splits)
/// share one averaged normal.
pub fn weld_keys(positions: &[Vec3]) -> Vec<u32> {
    let mut first = std::collections::HashMap::new();
    positions
        .iter()
        .enumerate()
        .map(|(i, p)| *first.entry(p.to_array().map(f32::to_bits)).or_insert(i as u32))
        .collect()
}

/// What can go wrong with a mesh.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    #[error("cannot load {path}: {message}")]
    Load { path: String, message: String },
    #[error("{path} has no triangles")]
    Empty { path: String },
    #[error("{path}: face {face} uses vertex {index}, but the file has {count} positions")]
    BadIndex {
        path: String,
        face: usize,
        index: u32,
        count: usize,
    },
    #[error("unknown built-in mesh {0:?}: use {list}", list = super::builtin::names())]
    UnknownBuiltin(String),
    #[error("built-in mesh {name}: {message}")]
    BadBuiltin { name: String, message: String },
    /// A vertex that no picture can hold: not a number, infinite, or so far out that
    /// 32-bit floats cannot frame or project it.
    #[error("{path}: {message}")]
    Coordinates { path: String, message: String },
}

/// The largest coordinate a vertex may have: past it, the framing camera's distance and
/// the projection overflow 32-bit floats.
pub const MAX_COORDINATE: f32 = 1e18;

impl Mesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// Replaces the normals with averaged face normals (welded positions).
    pub fn recompute_normals(&mut self, weighting: NormalWeighting) {
        let key = weld_keys(&self.positions);
        self.weighted_face_normals(&key, weighting);
    }

    /// As [`Mesh::load`], with the vertex normals `normals` asks for.
    pub fn load_with_normals(spec: &str, normals: Normals) -> Result<Mesh, MeshError> {
        Ok(Mesh::load(spec)?.with_normals(normals))
    }

    /// The mesh with the vertex normals `normals` asks for (the file's are kept for
    /// `Normals::File`).
    pub fn with_normals(mut self, normals: Normals) -> Mesh {
        if let Some(w) = normals.weighting() {
            self.recompute_normals(w);
        }
        if normals == Normals::Flat {
            self.split_flat();
        }
        self
    }

    /// Loads `builtin:…`, a glTF 2.0 file (`.gltf`, `.glb`) or an OBJ file.
    pub fn load(spec: &str) -> Result<Mesh, MeshError> {
        let mesh = if let Some(name) = spec.strip_prefix("builtin:") {
            super::builtin::builtin(name)?
        } else if super::gltf_file::is_gltf(Path::new(spec)) {
            super::gltf_file::load_gltf(Path::new(spec))?
        } else {
            let mut mesh = super::obj::load_obj(Path::new(spec))?;
            mesh.sources = vec![Path::new(spec).to_path_buf()];
            mesh
        };
        mesh.check_coordinates(spec)?;
        Ok(mesh)
    }

    /// Every vertex a triangle uses is a finite number within [`MAX_COORDINATE`]: the
    /// error names the first that is not, and the mesh's bounds.
    pub fn check_coordinates(&self, name: &str) -> Result<(), MeshError> {
        let used = self.indices.iter().flatten().map(|&i| i as usize);
        let Some(bad) = used.clone().find(|&i| {
            self.positions
                .get(i)
                .is_some_and(|p| !p.is_finite() || p.abs().max_element() > MAX_COORDINATE)
        }) else {
            return Ok(());
        };
        let p = self.positions[bad];
        let message = if !p.is_finite() {
            format!(
                "vertex {bad} is at ({}, {}, {}): a vertex must be a finite number",
                p.x, p.y, p.z
            )
        } else {
            let (lo, hi) = used.fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), i| {
                let q = self.positions[i];
                (lo.min(q), hi.max(q))
            });
            format!(
                "its bounds run from ({}, {}, {}) to ({}, {}, {}): vertex {bad} is past ±{MAX_COORDINATE:e}, too far \
                 out for 32-bit floats to frame or project (scale the mesh down)",
                lo.x, lo.y, lo.z, hi.x, hi.y, hi.z
            )
        };
        Err(MeshError::Coordinates {
            path: name.to_string(),
            message,
        })
    }

    /// Centre and radius of the bounding sphere: the box centre and the farthest vertex.
    /// Vertices that are not finite are left out (they draw nothing).
    pub fn bounding_sphere(&self) -> (Vec3, f32) {
        let finite = || self.positions.iter().filter(|p| p.is_finite());
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for p in finite() {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return (Vec3::ZERO, 1.0);
        }
        let c = (lo + hi) * 0.5;
        let r = finite().map(|p| p.distance(c)).fold(0.0f32, f32::max);
        (c, if r > 0.0 && r.is_finite() { r } else { 1.0 })
    }

    /// Gives every triangle three vertices of its own, with the face normal
    /// n = (b − a) × (c − a) / ‖…‖: flat shading from any mesh.
    pub fn split_flat(&mut self) {
        let mut m = Mesh {
            normals_from_file: true,
            has_uv: self.has_uv,
            ..Default::default()
        };
        for t in &self.indices {
            let p = t.map(|i| self.positions[i as usize]);
            let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
            let base = m.positions.len() as u32;
            for &i in t {
                let i = i as usize;
                m.positions.push(self.positions[i]);
                m.normals.push(n);
                m.uvs.push(self.uvs.get(i).copied().unwrap_or_default());
                m.colors.push(self.colors.get(i).copied().unwrap_or(glam::Vec4::ONE));
            }
            m.indices.push([base, base + 1, base + 2]);
        }
        *self = m;
    }

    /// Fills `normals` with averaged face normals, N_v = ΣN_i / ‖ΣN_i‖, summed
    /// over the faces around each position (`key` maps a vertex to its position,
    /// so that uv seams do not split the average). Unweighted: N_i is unit length.
    pub fn average_face_normals(&mut self, key: &[u32]) {
        self.weighted_face_normals(key, NormalWeighting::Unweighted);
    }

    /// As [`Mesh::average_face_normals`], with each face normal weighted:
    /// unweighted N_i = n̂_i; area N_i = (b − a) × (c − a) (twice the area times n̂_i);
    /// angle N_i = θ_i·n̂_i, θ_i the face's angle at the vertex.
    pub fn weighted_face_normals(&mut self, key: &[u32], weighting: NormalWeighting) {
        let slots = key.iter().copied().max().map_or(0, |m| m as usize + 1);
        let mut sum = vec![Vec3::ZERO; slots];
        for t in &self.indices {
            let p = t.map(|i| self.positions[i as usize]);
            let n = (p[1] - p[0]).cross(p[2] - p[0]);
            let len = n.length();
            if !(len > 0.0 && len.is_finite()) {
                continue;
            }
            for (k, &i) in t.iter().enumerate() {
                let w = match weighting {
                    NormalWeighting::Unweighted => n / len,
                    NormalWeighting::Area => n,
                    NormalWeighting::Angle => {
                        let e1 = (p[(k + 1) % 3] - p[k]).normalize_or_zero();
                        let e2 = (p[(k + 2) % 3] - p[k]).normalize_or_zero();
                        n / len * e1.dot(e2).clamp(-1.0, 1.0).acos()
                    }
                };
                sum[key[i as usize] as usize] += w;
            }
        }
        self.normals = key
            .iter()
            .map(|&k| {
                let s = sum[k as usize];
                if s.length_squared() > 0.0 {
                    s.normalize()
                } else {
                    Vec3::Y
                }
            })
            .collect();
        self.normals_from_file = false;
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn flat_normals_give_each_triangle_its_face_normal() {
        let mut m = super::super::builtin::builtin("sphere:8").unwrap();
        let triangles = m.triangle_count();
        m.split_flat();
        assert_eq!(m.triangle_count(), triangles);
        assert_eq!(m.positions.len(), 3 * triangles);
        for t in &m.indices {
            let p = t.map(|i| m.positions[i as usize]);
            let n = t.map(|i| m.normals[i as usize]);
            assert!(n[0] == n[1] && n[1] == n[2]);
            assert!((n[0].length() - 1.0).abs() < 1e-5 || n[0] == Vec3::ZERO);
            assert!(n[0].dot(p[1] - p[0]).abs() < 1e-5 && n[0].dot(p[2] - p[0]).abs() < 1e-5);
        }
    }

    use super::*;

    /// Non-finite vertices draw nothing, so they must not move the framing camera (a
    /// NaN centre once gave "near inf, far NaN" for a mesh with one bad vertex).
    #[test]
    fn bounding_sphere_ignores_non_finite_vertices() {
        let m = Mesh {
            positions: vec![
                Vec3::new(-1.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(f32::NAN, 0.0, 0.0),
                Vec3::new(0.0, f32::INFINITY, 0.0),
            ],
            ..Default::default()
        };
        assert_eq!(m.bounding_sphere(), (Vec3::ZERO, 1.0));
        let only_bad = Mesh {
            positions: vec![Vec3::splat(f32::NAN)],
            ..Default::default()
        };
        assert_eq!(only_bad.bounding_sphere(), (Vec3::ZERO, 1.0));
    }
}
