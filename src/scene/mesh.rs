//! Triangle meshes: OBJ files through tobj, built-in shapes, vertex normals.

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
    #[error(
        "unknown built-in mesh {0:?}: use builtin:cube, builtin:sphere[:N], builtin:plane[:N], builtin:triangle, \
         builtin:cyclic or builtin:interpenetrating"
    )]
    UnknownBuiltin(String),
    #[error("built-in mesh {name}: {message}")]
    BadBuiltin { name: String, message: String },
}

impl Mesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// Replaces the normals with averaged face normals (welded positions).
    pub fn recompute_normals(&mut self, weighting: NormalWeighting) {
        let key = weld_keys(&self.positions);
        self.weighted_face_normals(&key, weighting);
    }

    /// As [`Mesh::load`], then recomputes the normals with `weighting` (None keeps them).
    pub fn load_with_normals(spec: &str, weighting: Option<NormalWeighting>) -> Result<Mesh, MeshError> {
        let mut mesh = Mesh::load(spec)?;
        if let Some(w) = weighting {
            mesh.recompute_normals(w);
        }
        Ok(mesh)
    }

    /// Loads `builtin:…` or an OBJ file.
    pub fn load(spec: &str) -> Result<Mesh, MeshError> {
        if let Some(name) = spec.strip_prefix("builtin:") {
            builtin(name)
        } else {
            load_obj(Path::new(spec))
        }
    }

    /// Centre and radius of the bounding sphere: the box centre and the farthest vertex.
    pub fn bounding_sphere(&self) -> (Vec3, f32) {
        if self.positions.is_empty() {
            return (Vec3::ZERO, 1.0);
        }
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for p in &self.positions {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let c = (lo + hi) * 0.5;
        let r = self.positions.iter().map(|p| p.distance(c)).fold(0.0f32, f32::max);
        (c, if r > 0.0 { r } else { 1.0 })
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

fn load_obj(path: &Path) -> Result<Mesh, MeshError> {
    let name = path.display().to_string();
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _) = tobj::load_obj(path, &opts).map_err(|e| MeshError::Load {
        path: name.clone(),
        message: e.to_string(),
    })?;
    // Unify (position, uv, normal) triples into GPU vertices, in file order.
    let mut mesh = Mesh::default();
    let mut position_of: Vec<u32> = Vec::new();
    let mut map = std::collections::HashMap::new();
    let mut base_p = 0u32;
    let has_uv = models
        .iter()
        .all(|m| !m.mesh.texcoord_indices.is_empty() || m.mesh.indices.is_empty());
    let has_n = models
        .iter()
        .all(|m| !m.mesh.normal_indices.is_empty() || m.mesh.indices.is_empty());
    let mut all_positions = Vec::new();
    for m in &models {
        let tm = &m.mesh;
        let count = tm.positions.len() / 3;
        for face in 0..tm.indices.len() / 3 {
            let mut tri = [0u32; 3];
            for k in 0..3 {
                let j = face * 3 + k;
                let p = tm.indices[j];
                if p as usize >= count {
                    return Err(MeshError::BadIndex {
                        path: name,
                        face,
                        index: p,
                        count,
                    });
                }
                let t = if has_uv {
                    tm.texcoord_indices.get(j).copied()
                } else {
                    None
                };
                let n = if has_n { tm.normal_indices.get(j).copied() } else { None };
                let key = (
                    base_p + p,
                    t.map(|t| (m.name.clone(), t)),
                    n.map(|n| (m.name.clone(), n)),
                );
                let next = mesh.positions.len() as u32;
                let v = *map.entry(key).or_insert_with(|| {
                    let pi = p as usize;
                    mesh.positions.push(Vec3::new(
                        tm.positions[3 * pi],
                        tm.positions[3 * pi + 1],
                        tm.positions[3 * pi + 2],
                    ));
                    let uv = t
                        .and_then(|t| tm.texcoords.get(2 * t as usize..2 * t as usize + 2))
                        .map_or(Vec2::ZERO, |s| Vec2::new(s[0], s[1]));
                    mesh.uvs.push(uv);
                    let nn = n
                        .and_then(|n| tm.normals.get(3 * n as usize..3 * n as usize + 3))
                        .map_or(Vec3::ZERO, |s| Vec3::new(s[0], s[1], s[2]));
                    mesh.normals.push(nn);
                    let col = tm
                        .vertex_color
                        .get(3 * pi..3 * pi + 3)
                        .map_or(Vec4::ONE, |s| Vec4::new(s[0], s[1], s[2], 1.0));
                    mesh.colors.push(col);
                    position_of.push(base_p + p);
                    next
                });
                tri[k] = v;
            }
            mesh.indices.push(tri);
        }
        for i in 0..count {
            all_positions.push(i);
        }
        base_p += count as u32;
    }
    if mesh.indices.is_empty() {
        return Err(MeshError::Empty { path: name });
    }
    mesh.has_uv = has_uv;
    if has_n && mesh.normals.iter().all(|n| n.length_squared() > 0.0) {
        mesh.normals = mesh.normals.iter().map(|n| n.normalize()).collect();
        mesh.normals_from_file = true;
    } else {
        mesh.average_face_normals(&position_of);
    }
    Ok(mesh)
}

fn parse_n(name: &str, arg: Option<&str>, default: u32, max: u32) -> Result<u32, MeshError> {
    let Some(a) = arg else { return Ok(default) };
    let n: u32 = a.parse().map_err(|_| MeshError::BadBuiltin {
        name: name.to_string(),
        message: format!("{a:?} is not a whole number"),
    })?;
    if n == 0 || n > max {
        return Err(MeshError::BadBuiltin {
            name: name.to_string(),
            message: format!("N must be 1..={max}, not {n}"),
        });
    }
    Ok(n)
}

/// `cube`, `sphere[:N]` (N segments around, N/2 rings: about N² triangles) and
/// `plane[:N]` (N×N quads in the xz plane, 2N² triangles).
pub fn builtin(spec: &str) -> Result<Mesh, MeshError> {
    let mut parts = spec.splitn(2, ':');
    let name = parts.next().unwrap_or("");
    let arg = parts.next();
    match name {
        "cube" if arg.is_none() => Ok(cube()),
        "sphere" => Ok(sphere(parse_n("sphere", arg, 48, 4096)?.max(3))),
        "plane" => Ok(plane(parse_n("plane", arg, 1, 2048)?)),
        "triangle" if arg.is_none() => Ok(rgb_triangle()),
        "cyclic" if arg.is_none() => Ok(cyclic()),
        "interpenetrating" if arg.is_none() => Ok(interpenetrating()),
        _ => Err(MeshError::UnknownBuiltin(spec.to_string())),
    }
}

fn finish(mut m: Mesh) -> Mesh {
    m.colors = vec![Vec4::ONE; m.positions.len()];
    m.has_uv = true;
    m.normals_from_file = true;
    m
}

/// A unit cube (−1..1), 24 vertices so each face has its own normal and uv.
pub fn cube() -> Mesh {
    let mut m = Mesh::default();
    let faces = [
        (Vec3::X, Vec3::NEG_Z, Vec3::Y),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, Vec3::NEG_Z),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
    ];
    for (n, u, v) in faces {
        let base = m.positions.len() as u32;
        for (s, t) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            m.positions.push(n + u * s + v * t);
            m.normals.push(n);
            m.uvs.push(Vec2::new((s + 1.0) * 0.5, (1.0 - t) * 0.5));
        }
        // counter-clockwise seen from outside
        m.indices.push([base, base + 1, base + 2]);
        m.indices.push([base, base + 2, base + 3]);
    }
    finish(m)
}

/// A unit UV sphere with `n` segments and `n/2` rings (poles are fans).
pub fn sphere(n: u32) -> Mesh {
    let mut m = Mesh::default();
    let rings = (n / 2).max(2);
    for r in 0..=rings {
        let v = r as f32 / rings as f32;
        let theta = v * std::f32::consts::PI;
        for s in 0..=n {
            let u = s as f32 / n as f32;
            let phi = u * std::f32::consts::TAU;
            let p = Vec3::new(theta.sin() * phi.cos(), theta.cos(), -theta.sin() * phi.sin());
            m.positions.push(p);
            m.normals.push(p);
            m.uvs.push(Vec2::new(u, v));
        }
    }
    let row = n + 1;
    for r in 0..rings {
        for s in 0..n {
            let a = r * row + s;
            let b = a + row;
            if r != 0 {
                m.indices.push([a, b, a + 1]);
            }
            if r != rings - 1 {
                m.indices.push([a + 1, b, b + 1]);
            }
        }
    }
    finish(m)
}

/// An N×N grid of quads spanning −1..1 in x and z at y = 0, facing +y.
pub fn plane(n: u32) -> Mesh {
    let mut m = Mesh::default();
    for j in 0..=n {
        for i in 0..=n {
            let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
            m.positions.push(Vec3::new(u * 2.0 - 1.0, 0.0, v * 2.0 - 1.0));
            m.normals.push(Vec3::Y);
            m.uvs.push(Vec2::new(u, v));
        }
    }
    let row = n + 1;
    for j in 0..n {
        for i in 0..n {
            let a = j * row + i;
            m.indices.push([a, a + row, a + 1]);
            m.indices.push([a + 1, a + row, a + row + 1]);
        }
    }
    finish(m)
}

fn flat(mut m: Mesh) -> Mesh {
    let n = m.positions.len();
    if m.colors.is_empty() {
        m.colors = vec![Vec4::ONE; n];
    }
    if m.uvs.is_empty() {
        m.uvs = vec![Vec2::ZERO; n];
    }
    let key: Vec<u32> = (0..n as u32).collect();
    m.average_face_normals(&key);
    m
}

/// One triangle with a red, a green and a blue corner (barycentric interpolation).
pub fn rgb_triangle() -> Mesh {
    flat(Mesh {
        positions: vec![
            Vec3::new(-1.0, -0.8, 0.0),
            Vec3::new(1.0, -0.8, 0.0),
            Vec3::new(0.0, 0.95, 0.0),
        ],
        colors: vec![
            Vec4::new(1.0, 0.0, 0.0, 1.0),
            Vec4::new(0.0, 1.0, 0.0, 1.0),
            Vec4::new(0.0, 0.0, 1.0, 1.0),
        ],
        uvs: vec![Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0), Vec2::new(0.5, 0.0)],
        indices: vec![[0, 1, 2]],
        has_uv: true,
        ..Default::default()
    })
}

/// Three mutually overlapping triangles, each in front of the next (the cyclic case
/// of the notes): no order of whole triangles paints them right. Each is a long wedge
/// that rises in depth along its length; the three are turned by 120° about the view
/// axis. Their centroids lie at the same depth, so the painter breaks the tie by id.
pub fn cyclic() -> Mesh {
    let mut m = Mesh::default();
    let colours = [
        Vec4::new(0.9, 0.25, 0.2, 1.0),
        Vec4::new(0.2, 0.75, 0.3, 1.0),
        Vec4::new(0.25, 0.4, 0.95, 1.0),
    ];
    for (k, colour) in colours.iter().enumerate() {
        let a = k as f32 * std::f32::consts::TAU / 3.0;
        let rot = |p: Vec3| Vec3::new(p.x * a.cos() - p.y * a.sin(), p.x * a.sin() + p.y * a.cos(), p.z);
        let base = m.positions.len() as u32;
        // far, wide end at x = −1.2; near tip at x = +1.2 (z rises towards the camera)
        for p in [
            Vec3::new(-1.2, 0.05, -0.5),
            Vec3::new(1.2, 0.35, 0.5),
            Vec3::new(-1.2, 0.65, -0.5),
        ] {
            m.positions.push(rot(p));
            m.colors.push(*colour);
        }
        m.indices.push([base, base + 1, base + 2]);
    }
    flat(m)
}

/// Two triangles that pass through each other: each is in front on one side.
pub fn interpenetrating() -> Mesh {
    let mut m = Mesh::default();
    let tris = [
        (
            [
                Vec3::new(-1.0, -0.7, -0.6),
                Vec3::new(1.0, -0.5, 0.6),
                Vec3::new(0.0, 0.9, 0.0),
            ],
            Vec4::new(0.9, 0.4, 0.2, 1.0),
        ),
        (
            [
                Vec3::new(-1.0, 0.6, 0.6),
                Vec3::new(0.0, -0.9, 0.0),
                Vec3::new(1.0, 0.7, -0.6),
            ],
            Vec4::new(0.2, 0.6, 0.9, 1.0),
        ),
    ];
    for (ps, colour) in tris {
        let base = m.positions.len() as u32;
        for p in ps {
            m.positions.push(p);
            m.colors.push(colour);
        }
        m.indices.push([base, base + 1, base + 2]);
    }
    flat(m)
}
