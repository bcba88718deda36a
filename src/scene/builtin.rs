//! The built-in meshes (`builtin:NAME[:N]`), made by the project.

use super::mesh::{Mesh, MeshError};
use glam::{Vec2, Vec3, Vec4};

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

/// Every built-in, with what it is (for `--help` and the error of an unknown name).
pub const BUILTINS: &[(&str, &str)] = &[
    ("cube", "a cube, −1..1, a normal and uvs per face"),
    (
        "sphere[:N]",
        "a UV sphere of N segments and N/2 rings (about N² triangles; N = 48, at most 4096)",
    ),
    (
        "icosphere[:N]",
        "an icosahedron subdivided N times (20·4^N triangles; N = 3, at most 8)",
    ),
    (
        "torus[:N]",
        "a torus of N segments around and N/2 around the tube (N² triangles; N = 48, at most 2048)",
    ),
    (
        "plane[:N]",
        "N×N quads in the xz plane, −1..1 (2N² triangles; N = 1, at most 2048)",
    ),
    ("triangle", "one triangle with a red, a green and a blue corner"),
    (
        "cyclic",
        "three triangles that overlap in a cycle (no painter's order exists)",
    ),
    ("interpenetrating", "two triangles that pass through each other"),
    (
        "layers",
        "two overlapping squares 0.01 apart, blue under red: nearly coplanar, for z-fighting",
    ),
    (
        "cut-cube",
        "a cube whose faces are cut into 2, 4 or 8 triangles, in fans from a corner or the centre: its averaged normals depend on the weighting",
    ),
    (
        "stage",
        "a unit sphere (centre 0,0,0) above a floor 6×6 at y = −1.6: where a shadow would fall",
    ),
];

/// `builtin:cube, builtin:sphere[:N], …`
pub fn names() -> String {
    BUILTINS
        .iter()
        .map(|(n, _)| format!("builtin:{n}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A built-in mesh by its name (see [`BUILTINS`]).
pub fn builtin(spec: &str) -> Result<Mesh, MeshError> {
    let mut parts = spec.splitn(2, ':');
    let name = parts.next().unwrap_or("");
    let arg = parts.next();
    match name {
        "cube" if arg.is_none() => Ok(cube()),
        "sphere" => Ok(sphere(parse_n("sphere", arg, 48, 4096)?.max(3))),
        "plane" => Ok(plane(parse_n("plane", arg, 1, 2048)?)),
        // 0 subdivisions is the icosahedron itself
        "icosphere" if arg == Some("0") => Ok(icosphere(0)),
        "icosphere" => Ok(icosphere(parse_n("icosphere", arg, 3, 8)?)),
        "torus" => Ok(torus(parse_n("torus", arg, 48, 2048)?.max(3))),
        "triangle" if arg.is_none() => Ok(rgb_triangle()),
        "cyclic" if arg.is_none() => Ok(cyclic()),
        "interpenetrating" if arg.is_none() => Ok(interpenetrating()),
        "layers" if arg.is_none() => Ok(layers()),
        "stage" if arg.is_none() => Ok(stage()),
        "cut-cube" if arg.is_none() => Ok(cut_cube()),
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

/// Two 2×2 squares in the xz plane that overlap over half their area: a blue one at
/// y = 0 (triangles 0 and 1) and a red one 0.01 above it, shifted by 1 in x. Nearly
/// coplanar surfaces: z-fighting, when depth has too few bits for the gap.
pub fn layers() -> Mesh {
    let mut m = Mesh::default();
    for (x0, y, colour) in [
        (-1.5, 0.0, Vec4::new(0.2, 0.35, 0.9, 1.0)),
        (-0.5, 0.01, Vec4::new(0.9, 0.25, 0.2, 1.0)),
    ] {
        let base = m.positions.len() as u32;
        for (x, z) in [(0.0, 1.0), (2.0, 1.0), (2.0, -1.0), (0.0, -1.0)] {
            m.positions.push(Vec3::new(x0 + x, y, z));
            m.colors.push(colour);
            m.uvs.push(Vec2::new(x / 2.0, (1.0 - z) / 2.0));
            m.normals.push(Vec3::Y);
        }
        // counter-clockwise seen from above
        m.indices.push([base, base + 1, base + 2]);
        m.indices.push([base, base + 2, base + 3]);
    }
    m.has_uv = true;
    m.normals_from_file = true;
    m
}

/// A unit icosphere: an icosahedron whose faces are split in four `levels` times, the
/// new vertices pushed out to the sphere. Each triangle has its own three vertices, so
/// that the uv (longitude, latitude) can wrap without a smeared seam; the normals are
/// the exact sphere normals.
pub fn icosphere(levels: u32) -> Mesh {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let corners = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ];
    let v: Vec<Vec3> = corners
        .iter()
        .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
        .collect();
    // counter-clockwise seen from outside
    const FACES: [[usize; 3]; 20] = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let mut tris: Vec<[Vec3; 3]> = FACES.iter().map(|f| f.map(|i| v[i])).collect();
    for _ in 0..levels {
        let mut next = Vec::with_capacity(tris.len() * 4);
        for [a, b, c] in tris {
            let (ab, bc, ca) = ((a + b).normalize(), (b + c).normalize(), (c + a).normalize());
            next.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        tris = next;
    }
    let mut m = Mesh::default();
    for tri in tris {
        let mut uv = tri.map(|p| {
            Vec2::new(
                0.5 + (-p.z).atan2(p.x) / std::f32::consts::TAU,
                p.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI,
            )
        });
        // a triangle across the seam at u = 0/1: bring its small u's up by one
        let (lo, hi) = (
            uv.iter().map(|t| t.x).fold(1.0f32, f32::min),
            uv.iter().map(|t| t.x).fold(0.0f32, f32::max),
        );
        if hi - lo > 0.5 {
            for t in &mut uv {
                if t.x < 0.5 {
                    t.x += 1.0;
                }
            }
        }
        // at a pole the longitude is arbitrary: take the other two's
        for k in 0..3 {
            if tri[k].y.abs() > 0.9999 {
                uv[k].x = (uv[(k + 1) % 3].x + uv[(k + 2) % 3].x) * 0.5;
            }
        }
        let base = m.positions.len() as u32;
        for k in 0..3 {
            m.positions.push(tri[k]);
            m.normals.push(tri[k]);
            m.uvs.push(uv[k]);
        }
        m.indices.push([base, base + 1, base + 2]);
    }
    finish(m)
}

/// A torus about the y axis: ring radius 1, tube radius 0.4, `n` segments around the
/// ring and `n/2` around the tube (u around the ring, v around the tube).
pub fn torus(n: u32) -> Mesh {
    let (major, minor) = (1.0f32, 0.4f32);
    let around = (n / 2).max(3);
    let mut m = Mesh::default();
    for j in 0..=around {
        let v = j as f32 / around as f32;
        let theta = v * std::f32::consts::TAU;
        for i in 0..=n {
            let u = i as f32 / n as f32;
            let phi = u * std::f32::consts::TAU;
            let ring = Vec3::new(phi.cos(), 0.0, -phi.sin());
            let normal = ring * theta.cos() + Vec3::Y * theta.sin();
            m.positions.push(ring * major + normal * minor);
            m.normals.push(normal);
            m.uvs.push(Vec2::new(u, v));
        }
    }
    let row = n + 1;
    for j in 0..around {
        for i in 0..n {
            let a = j * row + i;
            // counter-clockwise seen from outside the tube
            m.indices.push([a, a + 1, a + row]);
            m.indices.push([a + 1, a + row + 1, a + row]);
        }
    }
    finish(m)
}

/// How a face of [`cut_cube`] is cut into triangles.
#[derive(Clone, Copy)]
enum Cut {
    /// two, along the diagonal from the first corner
    Diagonal,
    /// four, in a fan from the first corner through the midpoints of the far edges
    CornerFan,
    /// four, in a fan from the centre
    CentreFan,
    /// eight, in a fan from the centre through the edges' midpoints
    FineFan,
}

/// A cube (−1..1) whose six faces are cut differently: a corner of it touches one, two or
/// four triangles of each face, so an unweighted average of the triangles' normals leans
/// towards the finely cut faces, an area-weighted one towards the large triangles, and an
/// angle-weighted one neither (a face's angles at a corner add up to 90° however it is
/// cut). Each face has its own vertices, normal (the face's) and uvs.
pub fn cut_cube() -> Mesh {
    let mut m = Mesh::default();
    let faces = [
        (Vec3::Z, Vec3::X, Vec3::Y, Cut::CornerFan),
        (Vec3::X, Vec3::NEG_Z, Vec3::Y, Cut::Diagonal),
        (Vec3::Y, Vec3::X, Vec3::NEG_Z, Cut::FineFan),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y, Cut::CentreFan),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z, Cut::Diagonal),
        (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y, Cut::CornerFan),
    ];
    for (n, u, v, cut) in faces {
        // the face's points by (s, t) in −1..1, counter-clockwise seen from outside
        let base = m.positions.len() as u32;
        let mut point = |s: f32, t: f32| {
            m.positions.push(n + u * s + v * t);
            m.normals.push(n);
            m.uvs.push(Vec2::new((s + 1.0) * 0.5, (1.0 - t) * 0.5));
            m.positions.len() as u32 - 1 - base
        };
        // the corners, then the midpoints of the edges, then the centre
        let c = [point(-1.0, -1.0), point(1.0, -1.0), point(1.0, 1.0), point(-1.0, 1.0)];
        let mid = [point(0.0, -1.0), point(1.0, 0.0), point(0.0, 1.0), point(-1.0, 0.0)];
        let centre = point(0.0, 0.0);
        let tris: Vec<[u32; 3]> = match cut {
            Cut::Diagonal => vec![[c[0], c[1], c[2]], [c[0], c[2], c[3]]],
            Cut::CornerFan => vec![
                [c[0], c[1], mid[1]],
                [c[0], mid[1], c[2]],
                [c[0], c[2], mid[2]],
                [c[0], mid[2], c[3]],
            ],
            Cut::CentreFan => (0..4).map(|k| [centre, c[k], c[(k + 1) % 4]]).collect(),
            Cut::FineFan => (0..4)
                .flat_map(|k| [[centre, c[k], mid[k]], [centre, mid[k], c[(k + 1) % 4]]])
                .collect(),
        };
        m.indices.extend(tris.iter().map(|t| t.map(|i| i + base)));
    }
    finish(m)
}

/// A unit sphere at the origin above a floor (−3..3 in x and z, at y = −1.6), one mesh:
/// the sphere's triangles first.
pub fn stage() -> Mesh {
    let mut m = sphere(32);
    let floor = plane(12);
    let base = m.positions.len() as u32;
    m.positions
        .extend(floor.positions.iter().map(|p| *p * 3.0 + Vec3::new(0.0, -1.6, 0.0)));
    m.normals.extend(&floor.normals);
    m.uvs.extend(&floor.uvs);
    m.indices.extend(floor.indices.iter().map(|t| t.map(|i| i + base)));
    finish(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle of a closed built-in faces outwards (its geometric normal agrees
    /// with its vertex normals), so that back-face culling keeps the outside.
    #[test]
    fn closed_builtins_face_outwards() {
        for (name, m) in [
            ("icosphere", icosphere(2)),
            ("torus", torus(16)),
            ("sphere", sphere(16)),
            ("cube", cube()),
            ("cut-cube", cut_cube()),
        ] {
            for t in &m.indices {
                let p = t.map(|i| m.positions[i as usize]);
                let face = (p[1] - p[0]).cross(p[2] - p[0]);
                let n: Vec3 = t.iter().map(|&i| m.normals[i as usize]).sum();
                assert!(face.dot(n) > 0.0, "{name}: triangle {t:?} faces inwards");
            }
        }
        assert_eq!(icosphere(0).triangle_count(), 20);
        assert_eq!(icosphere(3).triangle_count(), 1280);
        assert_eq!(torus(48).triangle_count(), 48 * 48);
    }

    /// On the cut cube, angle-weighted normals point along the corners' diagonals, as on
    /// any cube, whatever the cuts; unweighted and area-weighted ones lean, each its own way.
    #[test]
    fn only_angle_weighting_ignores_how_the_faces_are_cut() {
        use crate::scene::mesh::NormalWeighting;
        let corner = Vec3::new(1.0, 1.0, 1.0);
        let at = |w: NormalWeighting| {
            let mut m = cut_cube();
            m.recompute_normals(w);
            let i = m.positions.iter().position(|p| *p == corner).unwrap();
            m.normals[i]
        };
        let diagonal = corner.normalize();
        assert!(at(NormalWeighting::Angle).distance(diagonal) < 1e-5);
        let (unweighted, area) = (at(NormalWeighting::Unweighted), at(NormalWeighting::Area));
        eprintln!("at (1, 1, 1): unweighted {unweighted}, area {area}");
        // the right face has one triangle at the corner, the top and the front two each,
        // of areas 2, 1 (two of ½) and 2 (two of 1)
        assert!(
            unweighted.distance(Vec3::new(1.0, 2.0, 2.0) / 3.0) < 1e-5,
            "{unweighted}"
        );
        assert!(area.distance(Vec3::new(2.0, 1.0, 2.0) / 3.0) < 1e-5, "{area}");
    }

    #[test]
    fn every_listed_builtin_loads() {
        for (name, _) in BUILTINS {
            let bare = name.split('[').next().unwrap_or(name);
            assert!(builtin(bare).is_ok(), "{bare}");
        }
        assert!(builtin("icosphere:9").is_err());
        assert!(builtin("donut").is_err());
    }
}
