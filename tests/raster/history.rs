//! The inspector's pixel history against the CPU reference's fragments at the same
//! pixel: the same triangles with the same stored depths (within a few ulps), on the 64-bit and 32-bit paths,
//! on the GL backend, with the mesh in parts, with quantised depth and with the painter.

use super::*;
use rastertoy::raster::History;
use rastertoy::Visibility;

/// The fragments of `h` as (id, depth bits, clipped), sorted (by id first).
fn gpu_fragments(h: &History) -> Vec<(u32, u32, bool)> {
    let mut v: Vec<_> = h
        .fragments
        .iter()
        .map(|f| (f.id, f.depth.to_bits(), f.clipped))
        .collect();
    v.sort();
    v
}

struct Case {
    name: String,
    gpu: std::sync::Arc<rastertoy::Gpu>,
    atomics64: bool,
    parts: Option<usize>,
    opts: DrawOptions,
}

/// Probes a grid of pixels of `mesh` in each case; each pixel's history must list the
/// reference's fragments (at most one pixel in 20 may differ, as the whole image may by
/// 0.1%), exactly one visible where any is, the one the visibility buffer holds.
fn check(mesh: &Mesh, size: (u32, u32), cases: &[Case]) {
    let cam = rastertoy::CameraSpec::default().resolve(mesh, size.0 as f32 / size.1 as f32);
    let user = default_shader();
    let (w, h) = (size.0 as f32, size.1 as f32);
    let pixels: Vec<(u32, u32)> = (0..20)
        .map(|i| {
            (
                (w * (0.28 + 0.1 * (i % 5) as f32)) as u32,
                (h * (0.24 + 0.15 * (i / 5) as f32)) as u32,
            )
        })
        .collect();
    for c in cases {
        let mut s = session(&c.gpu, c.atomics64, mesh, &user, size, false);
        if let Some(t) = c.parts {
            s.renderer.set_mesh_in_parts(mesh, usize::MAX, t).unwrap();
        }
        let frame = rastertoy::frame_for(mesh, cam, 0.0);
        s.renderer.render(&frame, &c.opts).unwrap();
        let keys = s.renderer.read_visibility().unwrap();
        let mode = match c.opts.visibility {
            Visibility::ZBuffer => Accumulate::MinKey,
            Visibility::Painter => Accumulate::Painter,
        };
        let (mut differ, mut covered) = (0, 0);
        for &(x, y) in &pixels {
            let mut cpu = rastertoy::raster::cpu::CpuRaster::new(size.0, size.1, Cull::None, mode);
            cpu.depth_bits = c.opts.depth_bits;
            cpu.probe = Some((x, y));
            let aspect = size.0 as f32 / size.1 as f32;
            let clip = rastertoy::raster::cpu::clip_positions(&mesh.positions, cam.proj(aspect) * cam.view());
            cpu.draw(&clip, &mesh.indices);
            let mut want: Vec<_> = cpu.probed.iter().map(|&(id, d, cl)| (id, d.to_bits(), cl)).collect();
            want.sort();
            // the GPU's history of the same pixel
            let (info, h) = s.renderer.history(&frame, &c.opts, x, y).unwrap();
            assert!(h.note.is_none(), "{}: {:?}", c.name, h.note);
            let got = gpu_fragments(&h);
            // the same triangles, each depth within a few ulps: the GPU's projection
            // rounds as its arithmetic does (the whole image agrees on ids, not bits)
            let same = got.len() == want.len()
                && got
                    .iter()
                    .zip(&want)
                    .all(|(g, w)| g.0 == w.0 && g.2 == w.2 && (g.1 as i64 - w.1 as i64).abs() <= 4);
            if !same {
                differ += 1;
                eprintln!("{} ({x}, {y}): GPU {got:?}, CPU {want:?}", c.name);
            }
            let visible: Vec<u32> = h.fragments.iter().filter(|f| f.visible).map(|f| f.id).collect();
            let key = keys[(y * size.0 + x) as usize];
            let empty = match c.opts.visibility {
                Visibility::ZBuffer => key[0] == u32::MAX,
                Visibility::Painter => key[1] == 0,
            };
            if empty {
                assert!(visible.is_empty(), "{}: a visible fragment on an empty pixel", c.name);
            } else {
                covered += 1;
                assert_eq!(
                    visible,
                    vec![key[0]],
                    "{} ({x}, {y}): the visible one is the key's",
                    c.name
                );
                assert_eq!(info.triangle.map(|t| t.id), Some(key[0]));
            }
        }
        eprintln!(
            "{}: {differ} of {} pixels differ, {covered} covered",
            c.name,
            pixels.len()
        );
        assert!(covered >= 10, "{}: the probes miss the mesh", c.name);
        assert!(
            differ <= 1,
            "{}: {differ} pixels' histories differ from the reference",
            c.name
        );
        assert!(c.gpu.take_uncaptured().is_empty(), "{}: uncaptured GPU errors", c.name);
    }
}

#[test]
fn history_lists_the_reference_fragments_on_every_path() {
    let Some(vk) = gpu() else { return };
    let gl = gl_gpu();
    // a sphere drawn with no culling: its front and its back at each pixel
    let mesh = Mesh::load("builtin:sphere:32").unwrap();
    let mut cases = Vec::new();
    let z = DrawOptions::default();
    let bits8 = DrawOptions {
        depth_bits: 8,
        ..Default::default()
    };
    let painter = DrawOptions {
        visibility: Visibility::Painter,
        ..Default::default()
    };
    for atomics64 in [true, false] {
        if atomics64 && !vk.has_atomics64 {
            continue;
        }
        let bits = if atomics64 { "64" } else { "32" };
        for (what, opts) in [("z-buffer", z), ("8-bit depth", bits8), ("painter", painter)] {
            cases.push(Case {
                name: format!("{bits}-bit {what}"),
                gpu: vk.clone(),
                atomics64,
                parts: None,
                opts,
            });
        }
        cases.push(Case {
            name: format!("{bits}-bit, in parts of 300 triangles"),
            gpu: vk.clone(),
            atomics64,
            parts: Some(300),
            opts: z,
        });
    }
    if let Some(gl) = gl {
        cases.push(Case {
            name: "GL".into(),
            gpu: gl,
            atomics64: false,
            parts: None,
            opts: z,
        });
    }
    check(&mesh, (96, 72), &cases);
    // two large squares one behind the other: their triangles are binned to tiles, where
    // hierarchical z would cull the far one's (the history draws without it)
    let quad = |z: f32| {
        [
            Vec3::new(-1.0, -1.0, z),
            Vec3::new(1.0, -1.0, z),
            Vec3::new(1.0, 1.0, z),
            Vec3::new(-1.0, 1.0, z),
        ]
    };
    let planes = mesh_from(
        [quad(0.0), quad(-0.5)].concat(),
        vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]],
    );
    check(&planes, (320, 240), &cases[..1]);
}
