//! The compute rasterizer against the CPU reference, on the real adapter (lavapipe in CI).

mod common;

use common::*;
use glam::{Vec2, Vec3};
use rastertoy::raster::cpu::Accumulate;
use rastertoy::raster::{Switch, Tuning};
use rastertoy::{Cull, DrawOptions, Mesh, View};

fn check_against_cpu(
    name: &str,
    mesh: &Mesh,
    cam: rastertoy::Camera,
    size: (u32, u32),
    cull: Cull,
    min_agreement: f64,
) {
    let Some(gpu) = gpu() else { return };
    let module = default_shader();
    let opts = DrawOptions {
        view: View::TriangleId,
        cull,
        ..Default::default()
    };
    let out = render(&gpu, gpu.has_atomics64, mesh, cam, size, opts, &module);
    let gpu_ids = ids_from_image(&out.image);
    let vis_ids: Vec<Option<u32>> = out
        .visibility
        .iter()
        .map(|k| (k[0] != u32::MAX).then_some(k[0]))
        .collect();
    assert_eq!(
        gpu_ids, vis_ids,
        "{name}: the triangle-id image disagrees with the visibility buffer"
    );
    let cpu = cpu_reference(mesh, cam, size, cull, Accumulate::MinKey).ids();
    let a = agreement(&gpu_ids, &cpu);
    let cov = covered(&cpu);
    eprintln!("{name}: agreement {:.5} over {} px, {cov} covered", a, gpu_ids.len());
    assert!(cov > 0, "{name}: the reference covers nothing; the test scene is wrong");
    if a < min_agreement {
        let p = save_failure(name, &out.image);
        panic!("{name}: GPU and CPU agree on {a:.5} of pixels (< {min_agreement}); image at {p}");
    }
}

#[test]
fn builtin_meshes_match_cpu_reference() {
    for spec in [
        "builtin:cube",
        "builtin:sphere:48",
        "builtin:plane:8",
        "builtin:sphere:300",
    ] {
        let mesh = Mesh::load(spec).unwrap();
        for (k, size) in [(320u32, 240u32), (97, 61)].into_iter().enumerate() {
            let spec_cam = rastertoy::CameraSpec::default();
            let cam = spec_cam.resolve(&mesh, size.0 as f32 / size.1 as f32);
            check_against_cpu(&format!("{spec}-{k}"), &mesh, cam, size, Cull::None, 0.999);
        }
    }
}

#[test]
fn corpus_meshes_match_cpu_reference() {
    let Some(files) = corpus() else { return };
    for f in files {
        let mesh = Mesh::load(f.to_str().unwrap()).unwrap();
        let name = f.file_stem().unwrap().to_string_lossy().to_string();
        let (c, r) = mesh.bounding_sphere();
        // an explicit camera from the side, and the framing camera with culling
        let cam = camera(c + Vec3::new(-2.2 * r, 0.6 * r, 1.4 * r), c, 0.05 * r, 10.0 * r);
        check_against_cpu(&format!("{name}-explicit"), &mesh, cam, (320, 240), Cull::None, 0.999);
        let framed = rastertoy::CameraSpec::default().resolve(&mesh, 320.0 / 240.0);
        check_against_cpu(&format!("{name}-back"), &mesh, framed, (320, 240), Cull::Back, 0.999);
    }
}

/// A grid over more than the whole view with jittered interior vertices: every pixel
/// must be covered exactly once, on the CPU and on the GPU (overdraw view counts
/// every fragment, with no depth test).
fn jittered_grid(cells: u32, seed: u32) -> Mesh {
    let mut rng = seed;
    let mut next = move || {
        rng ^= rng << 13;
        rng ^= rng >> 17;
        rng ^= rng << 5;
        (rng as f32 / u32::MAX as f32) - 0.5
    };
    let n = cells + 1;
    let mut pos = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let mut p = Vec2::new(i as f32, j as f32) / cells as f32 * 2.0 - 1.0;
            if i > 0 && j > 0 && i < cells && j < cells {
                p += Vec2::new(next(), next()) * (1.4 / cells as f32);
            }
            pos.push(Vec3::new(p.x * 1.6, p.y * 1.6, 0.0));
        }
    }
    let mut idx = Vec::new();
    for j in 0..cells {
        for i in 0..cells {
            let a = j * n + i;
            // alternate the diagonal so both orientations of shared edges occur
            if (i + j) % 2 == 0 {
                idx.push([a, a + 1, a + n + 1]);
                idx.push([a, a + n + 1, a + n]);
            } else {
                idx.push([a, a + 1, a + n]);
                idx.push([a + 1, a + n + 1, a + n]);
            }
        }
    }
    mesh_from(pos, idx)
}

#[test]
fn jittered_grid_is_watertight() {
    let Some(gpu) = gpu() else { return };
    let module = default_shader();
    let size = (160u32, 120u32);
    let cam = camera(Vec3::new(0.0, 0.0, 2.0), Vec3::ZERO, 0.1, 10.0);
    // 64 cells: small triangles (setup walks them); 5 cells: large, binned triangles
    for cells in [64u32, 5, 13] {
        let mesh = jittered_grid(cells, 0x9e37_79b9 ^ cells);
        let cpu = cpu_reference(&mesh, cam, size, Cull::None, Accumulate::Count);
        assert!(
            cpu.keys.iter().all(|&c| c == 1),
            "CPU reference: grid {cells} is not covered exactly once"
        );
        let opts = DrawOptions {
            view: View::Overdraw,
            ..Default::default()
        };
        let out = render(&gpu, gpu.has_atomics64, &mesh, cam, size, opts, &module);
        let bad: Vec<(usize, u32)> = out
            .visibility
            .iter()
            .enumerate()
            .filter(|(_, k)| k[0] != 1)
            .map(|(i, k)| (i, k[0]))
            .take(10)
            .collect();
        assert!(
            bad.is_empty(),
            "grid {cells}: pixels not covered exactly once (index, count): {bad:?}"
        );
    }
}

#[test]
fn triangle_crossing_near_plane_is_clipped_not_dropped() {
    // A long floor triangle from behind the camera to far ahead.
    let mesh = mesh_from(
        vec![
            Vec3::new(-3.0, -1.0, 5.0),
            Vec3::new(3.0, -1.0, 5.0),
            Vec3::new(0.0, -1.0, -20.0),
        ],
        vec![[0, 1, 2]],
    );
    let cam = camera(Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.0, 0.0, -1.0), 0.1, 100.0);
    let size = (200, 150);
    let cpu = cpu_reference(&mesh, cam, size, Cull::None, Accumulate::MinKey).ids();
    // most of the lower half of the screen is floor
    assert!(
        covered(&cpu) > 200 * 150 / 4,
        "the CPU reference dropped the clipped triangle"
    );
    check_against_cpu("near-plane", &mesh, cam, size, Cull::None, 0.999);
    // and a triangle wholly behind the camera draws nothing
    let behind = mesh_from(
        vec![
            Vec3::new(-1.0, -1.0, 2.0),
            Vec3::new(1.0, -1.0, 2.0),
            Vec3::new(0.0, 1.0, 2.0),
        ],
        vec![[0, 1, 2]],
    );
    let Some(gpu) = gpu() else { return };
    let out = render(
        &gpu,
        gpu.has_atomics64,
        &behind,
        cam,
        size,
        ids_view(),
        &default_shader(),
    );
    assert_eq!(
        covered(&ids_from_image(&out.image)),
        0,
        "geometry behind the camera produced pixels"
    );
}

#[test]
fn full_screen_triangle_covers_every_pixel() {
    let Some(gpu) = gpu() else { return };
    // far larger than the view; also exercises the guard-band clip
    let mesh = mesh_from(
        vec![
            Vec3::new(-500.0, -500.0, -5.0),
            Vec3::new(1500.0, -500.0, -5.0),
            Vec3::new(-500.0, 1500.0, -5.0),
        ],
        vec![[0, 1, 2]],
    );
    let cam = camera(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), 0.1, 100.0);
    let size = (1280, 720);
    let out = render(&gpu, gpu.has_atomics64, &mesh, cam, size, ids_view(), &default_shader());
    let ids = ids_from_image(&out.image);
    assert!(
        ids.iter().all(|&i| i == Some(0)),
        "a full-screen triangle left {} pixels uncovered",
        ids.iter().filter(|i| i.is_none()).count()
    );
    check_against_cpu("full-screen", &mesh, cam, (320, 180), Cull::None, 1.0);
}

#[test]
fn degenerate_triangles_draw_nothing_and_do_not_break_neighbours() {
    let Some(gpu) = gpu() else { return };
    let nan = f32::NAN;
    let mesh = mesh_from(
        vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.5, 0.5, 0.0),
            Vec3::new(nan, 0.0, 0.0),
            Vec3::new(f32::INFINITY, 0.0, 0.0),
        ],
        vec![
            [0, 1, 1], // repeated vertex
            [0, 2, 3], // collinear? no: a thin real triangle
            [0, 3, 3], // zero area
            [0, 1, 4], // NaN vertex
            [0, 5, 2], // infinite vertex
            [3, 3, 3], // a point
            [0, 1, 2], // the real triangle
        ],
    );
    let cam = camera(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 0.1, 10.0);
    let size = (120, 90);
    let out = render(&gpu, gpu.has_atomics64, &mesh, cam, size, ids_view(), &default_shader());
    let ids = ids_from_image(&out.image);
    for bad in [0u32, 2, 3, 4, 5] {
        assert!(!ids.contains(&Some(bad)), "degenerate triangle {bad} produced pixels");
    }
    assert!(ids.contains(&Some(6)), "the real triangle is missing");
    check_against_cpu("degenerate", &mesh, cam, size, Cull::None, 1.0);
}

#[test]
fn culling_keeps_counter_clockwise_front_faces() {
    let Some(gpu) = gpu() else { return };
    // counter-clockwise as seen from +z (the camera): a front face
    let ccw = mesh_from(
        vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2]],
    );
    let cam = camera(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 0.1, 10.0);
    let size = (64, 48);
    let count = |cull| {
        let opts = DrawOptions {
            view: View::TriangleId,
            cull,
            ..Default::default()
        };
        covered(&ids_from_image(
            &render(&gpu, gpu.has_atomics64, &ccw, cam, size, opts, &default_shader()).image,
        ))
    };
    let all = count(Cull::None);
    assert!(all > 100);
    assert_eq!(count(Cull::Back), all, "--cull back removed a front face");
    assert_eq!(count(Cull::Front), 0, "--cull front kept a front face");
}

#[test]
fn atomics_32_and_64_give_identical_images() {
    let Some(gpu) = gpu() else { return };
    if !gpu.has_atomics64 {
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("CI=true: the Vulkan adapter should have 64-bit atomics");
        }
        skip("no 64-bit atomics here");
        return;
    }
    let module = default_shader();
    let mut meshes = vec![Mesh::load("builtin:sphere:200").unwrap(), jittered_grid(9, 7)];
    if let Some(files) = corpus() {
        meshes.extend(files.iter().map(|f| Mesh::load(f.to_str().unwrap()).unwrap()));
    }
    for (k, mesh) in meshes.iter().enumerate() {
        let cam = rastertoy::CameraSpec::default().resolve(mesh, 4.0 / 3.0);
        for view in [View::Shaded, View::TriangleId] {
            let opts = DrawOptions {
                view,
                ..Default::default()
            };
            let a = render(&gpu, true, mesh, cam, (256, 192), opts, &module);
            let b = render(&gpu, false, mesh, cam, (256, 192), opts, &module);
            let (n, first) = differences(&a.visibility, &b.visibility);
            assert_eq!(
                n, 0,
                "mesh {k}: {n} visibility keys differ between 64 and 32 bits, first {first:?}"
            );
            let (n, first) = differences(a.image.as_raw(), b.image.as_raw());
            assert_eq!(
                n, 0,
                "mesh {k} {view:?}: {n} image bytes differ between 64 and 32 bits, first {first:?}"
            );
        }
    }
}

#[test]
fn gl_backend_32_bit_path_matches_vulkan() {
    let (Some(vk), Some(gl)) = (gpu(), gl_gpu()) else {
        return;
    };
    assert!(
        !gl.has_atomics64 || gl.info.backend != wgpu::Backend::Gl,
        "GL unexpectedly has 64-bit atomics"
    );
    let module = default_shader();
    let mut meshes = vec![Mesh::load("builtin:sphere:64").unwrap()];
    if let Some(files) = corpus() {
        meshes.extend(files.iter().map(|f| Mesh::load(f.to_str().unwrap()).unwrap()));
    }
    for mesh in &meshes {
        let cam = rastertoy::CameraSpec::default().resolve(mesh, 4.0 / 3.0);
        let a = render(&vk, false, mesh, cam, (256, 192), ids_view(), &module);
        let b = render(&gl, false, mesh, cam, (256, 192), ids_view(), &module);
        let ia = ids_from_image(&a.image);
        let ib = ids_from_image(&b.image);
        // Coverage is exact integer arithmetic on snapped vertices; the vertices come
        // from float math (the vertex transform, the w divide) that two compilers may
        // round differently, which can move an edge pixel.
        let (n, first) = differences(&ia, &ib);
        eprintln!("GL vs Vulkan: {n} of {} triangle ids differ, first {first:?}", ia.len());
        assert!(
            agreement(&ia, &ib) >= 0.999,
            "GL and Vulkan disagree on {n} triangle ids, first {first:?}"
        );
        // (near depth 1, an ulp of clip z grows into many ulps of NDC z)
        let worst = a
            .visibility
            .iter()
            .zip(&b.visibility)
            .filter(|(x, _)| x[0] != u32::MAX)
            .map(|(x, y)| (f32::from_bits(x[1]) - f32::from_bits(y[1])).abs())
            .fold(0.0f32, f32::max);
        eprintln!("GL vs Vulkan, 32-bit path on both: depth differs by at most {worst:e}");
        assert!(worst <= 1e-4, "depth differs by {worst} between GL and Vulkan");
    }
}

/// uv on a plane seen at a slant: the interpolated uv must be the analytic uv of the
/// point where the pixel-centre ray meets the plane (perspective-correct), not the
/// screen-space (affine) one.
#[test]
fn perspective_correct_uv_on_a_slanted_plane() {
    let Some(gpu) = gpu() else { return };
    let mesh = Mesh::load("builtin:plane:1").unwrap(); // two triangles, x,z in −1..1, uv = ((x+1)/2, (z+1)/2)
    let size = (160u32, 120u32);
    let cam = camera(Vec3::new(0.0, 0.6, 1.6), Vec3::new(0.0, 0.0, -0.4), 0.1, 10.0);
    let module = shader("fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(in.uv, 0.0, 1.0); }");
    let out = render(
        &gpu,
        gpu.has_atomics64,
        &mesh,
        cam,
        size,
        DrawOptions::default(),
        &module,
    );
    let aspect = size.0 as f32 / size.1 as f32;
    let inv = (cam.proj(aspect) * cam.view()).inverse();
    let (mut checked, mut worst) = (0, 0.0f32);
    for y in 0..size.1 {
        for x in 0..size.0 {
            let ndc = Vec2::new(
                (x as f32 + 0.5) / size.0 as f32 * 2.0 - 1.0,
                1.0 - (y as f32 + 0.5) / size.1 as f32 * 2.0,
            );
            let p0 = inv.project_point3(ndc.extend(0.0));
            let p1 = inv.project_point3(ndc.extend(1.0));
            let d = p1 - p0;
            if d.y.abs() < 1e-6 {
                continue;
            }
            let t = -p0.y / d.y;
            let hit = p0 + d * t;
            // skip pixels near the plane's border, where coverage rules decide
            if t <= 0.0 || hit.x.abs() > 0.97 || hit.z.abs() > 0.97 {
                continue;
            }
            let uv = Vec2::new((hit.x + 1.0) / 2.0, (hit.z + 1.0) / 2.0);
            let px = out.image.get_pixel(x, y);
            let got = Vec2::new(px[0] as f32 / 255.0, px[1] as f32 / 255.0);
            worst = worst.max((got - uv).abs().max_element());
            checked += 1;
        }
    }
    eprintln!("checked {checked} px, worst |uv − analytic| = {worst}");
    assert!(checked > 4000, "the plane covers too little of the view ({checked})");
    // 8-bit output: half a step of rounding plus float slack
    assert!(
        worst <= 0.6 / 255.0 + 1e-4,
        "uv differs from the analytic value by {worst}"
    );
}

fn ids_of(v: &[[u32; 2]], painter: bool) -> Vec<Option<u32>> {
    v.iter()
        .map(|k| {
            if (painter && k[1] == 0) || (!painter && k[0] == u32::MAX) {
                None
            } else {
                Some(k[0])
            }
        })
        .collect()
}

/// The cyclic-overlap scene: the painter's algorithm and the z-buffer disagree exactly
/// on the pixels the CPU reference predicts, and the z-buffer matches the reference.
#[test]
fn painter_fails_where_the_z_buffer_is_right() {
    let Some(gpu) = gpu() else { return };
    let module = default_shader();
    for (spec, min_disagree) in [("builtin:cyclic", 100usize), ("builtin:interpenetrating", 100)] {
        let mesh = Mesh::load(spec).unwrap();
        let cam = camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 0.5, 10.0);
        let size = (200, 160);
        let cpu_z = cpu_reference(&mesh, cam, size, Cull::None, Accumulate::MinKey).ids();
        let cpu_p = cpu_reference(&mesh, cam, size, Cull::None, Accumulate::Painter).ids();
        for atomics64 in [true, false] {
            if atomics64 && !gpu.has_atomics64 {
                continue;
            }
            let z = render(&gpu, atomics64, &mesh, cam, size, DrawOptions::default(), &module);
            let painter = DrawOptions {
                visibility: rastertoy::Visibility::Painter,
                ..Default::default()
            };
            let p = render(&gpu, atomics64, &mesh, cam, size, painter, &module);
            let (gz, gp) = (ids_of(&z.visibility, false), ids_of(&p.visibility, true));
            let (nz, first) = differences(&gz, &cpu_z);
            assert_eq!(nz, 0, "{spec}: z-buffer vs CPU reference, first {first:?}");
            let (np, first) = differences(&gp, &cpu_p);
            assert_eq!(np, 0, "{spec}: painter vs CPU painter reference, first {first:?}");
            let disagree: Vec<usize> = (0..gz.len()).filter(|&i| gz[i] != gp[i]).collect();
            let predicted: Vec<usize> = (0..gz.len()).filter(|&i| cpu_z[i] != cpu_p[i]).collect();
            assert_eq!(
                disagree, predicted,
                "{spec}: the painter is wrong on other pixels than predicted"
            );
            assert!(
                disagree.len() >= min_disagree,
                "{spec}: painter and z-buffer agree almost everywhere ({})",
                disagree.len()
            );
            // both cover the same pixels: only the owner differs
            assert_eq!(covered(&gz), covered(&gp));
        }
    }
}

/// Quantised depth: a shallow pair of overlapping planes z-fights at 8 bits, and the
/// GPU agrees with the reference at that precision.
#[test]
fn depth_bits_quantise_the_z_test() {
    let Some(gpu) = gpu() else { return };
    let mesh = mesh_from(
        vec![
            Vec3::new(-2.0, -2.0, 0.0),
            Vec3::new(2.0, -2.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
            Vec3::new(-2.0, 2.0, 0.01),
            Vec3::new(0.0, -2.0, -0.01),
            Vec3::new(2.0, 2.0, 0.01),
        ],
        vec![[0, 1, 2], [3, 4, 5]],
    );
    let cam = camera(Vec3::new(0.3, 0.2, 6.0), Vec3::ZERO, 0.5, 100.0);
    let size = (160, 120);
    let module = default_shader();
    let full = ids_from_image(&render(&gpu, gpu.has_atomics64, &mesh, cam, size, ids_view(), &module).image);
    let opts = DrawOptions {
        view: View::TriangleId,
        depth_bits: 8,
        ..Default::default()
    };
    let coarse = ids_from_image(&render(&gpu, gpu.has_atomics64, &mesh, cam, size, opts, &module).image);
    let mut cpu = rastertoy::raster::cpu::CpuRaster::new(size.0, size.1, Cull::None, Accumulate::MinKey);
    cpu.depth_bits = 8;
    let vp = cam.proj(size.0 as f32 / size.1 as f32) * cam.view();
    cpu.draw(
        &rastertoy::raster::cpu::clip_positions(&mesh.positions, vp),
        &mesh.indices,
    );
    let a = agreement(&coarse, &cpu.ids());
    assert!(a >= 0.999, "8-bit depth: GPU vs CPU agreement {a}");
    let changed = full.iter().zip(&coarse).filter(|(a, b)| a != b).count();
    assert!(
        changed > 200,
        "8-bit depth should z-fight: only {changed} pixels changed owner"
    );
}

/// The GPU's own rasterizer, running the same fragment(), agrees with the compute path
/// on ≥ 99.5% of triangle ids (edge pixels may differ: the two rasterizers' rules do).
#[test]
fn hardware_path_agrees_with_compute() {
    let Some(gpu) = gpu() else { return };
    if !gpu.has_hardware_path {
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("CI=true: lavapipe should offer PRIMITIVE_INDEX for the hardware path");
        }
        skip("no PRIMITIVE_INDEX here");
        return;
    }
    let module = default_shader();
    let mut meshes = vec![("sphere".to_string(), Mesh::load("builtin:sphere:64").unwrap())];
    if let Some(files) = corpus() {
        meshes.extend(files.iter().map(|f| {
            (
                f.file_stem().unwrap().to_string_lossy().to_string(),
                Mesh::load(f.to_str().unwrap()).unwrap(),
            )
        }));
    }
    let size = (320u32, 240u32);
    for (name, mesh) in &meshes {
        let cam = rastertoy::CameraSpec::default().resolve(mesh, size.0 as f32 / size.1 as f32);
        let mut s = session(&gpu, gpu.has_atomics64, mesh, &module, size, true);
        let r = &mut s.renderer;
        let frame = rastertoy::frame_for(mesh, cam, 0.0);
        let mut ids = Vec::new();
        for raster in [rastertoy::raster::Raster::Compute, rastertoy::raster::Raster::Hardware] {
            r.render(
                &frame,
                &DrawOptions {
                    view: View::TriangleId,
                    raster,
                    ..Default::default()
                },
            )
            .unwrap();
            ids.push(ids_from_image(&r.read_rgba().unwrap()));
        }
        assert!(gpu.take_uncaptured().is_empty());
        let a = agreement(&ids[0], &ids[1]);
        eprintln!("{name}: hardware vs compute triangle ids {a:.5}");
        assert!(covered(&ids[1]) > 1000, "{name}: the hardware path drew little");
        assert!(a >= 0.995, "{name}: hardware and compute agree on {a:.5} of pixels");
    }
}

/// Large triangles at random depths and slopes, some interpenetrating, over a
/// `w`-wide screen-filling area: work for the tile pass and for hierarchical z.
fn large_random_triangles(count: u32, seed: u32) -> Mesh {
    let mut rng = seed.wrapping_mul(2654435761).wrapping_add(1);
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 17;
        rng ^= rng << 5;
        rng as f32 / u32::MAX as f32
    };
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for k in 0..count {
        let base = positions.len() as u32;
        let z = -1.5 - 2.0 * next();
        for _ in 0..3 {
            positions.push(Vec3::new(
                next() * 6.0 - 3.0,
                next() * 6.0 - 3.0,
                z + next() * 1.2 - 0.6,
            ));
        }
        indices.push([base, base + 1, base + 2]);
        let _ = k;
    }
    mesh_from(positions, indices)
}

/// Hierarchical z skips tile items, and changes no pixel: the visibility keys with and
/// without it are identical (both atomics paths, sizes with partial tiles), and equal
/// the CPU reference; in the scenes with whole-tile occluders it really skips items.
#[test]
fn hierarchical_z_skips_work_and_changes_nothing() {
    let Some(gpu) = gpu() else { return };
    let module = default_shader();
    let quads = rastertoy::bench::overdraw_quads();
    let mut near_first = quads.clone();
    near_first.indices.reverse();
    let cam = camera(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), 0.5, 10.0);
    let scenes: Vec<(&str, Mesh, bool)> = vec![
        ("overdraw far first", quads, true),
        ("overdraw near first", near_first, true),
        ("random large", large_random_triangles(40, 3), false),
        ("random large 2", large_random_triangles(12, 11), false),
    ];
    let paths: &[bool] = if gpu.has_atomics64 { &[true, false] } else { &[false] };
    for (name, mesh, expect_skips) in &scenes {
        for &atomics64 in paths {
            for size in [(320u32, 240u32), (97, 61)] {
                let mut keys = Vec::new();
                let mut skipped = Vec::new();
                for hiz in [true, false] {
                    let mut s = session(&gpu, atomics64, mesh, &module, size, false);
                    let r = &mut s.renderer;
                    let opts = DrawOptions {
                        view: View::TriangleId,
                        tuning: Tuning::default().with(Switch::Hiz, hiz),
                        ..Default::default()
                    };
                    r.render(&rastertoy::frame_for(mesh, cam, 0.0), &opts).expect("render");
                    keys.push(r.read_visibility().expect("visibility"));
                    skipped.push(r.raster_counts().expect("counts").hiz_skipped);
                }
                let what = format!("{name}, {size:?}, 64-bit atomics {atomics64}");
                let (n, first) = differences(&keys[0], &keys[1]);
                assert_eq!(n, 0, "{what}: hierarchical z changed {n} keys, first {first:?}");
                assert_eq!(skipped[1], 0, "{what}: items skipped with hierarchical z off");
                if *expect_skips {
                    assert!(skipped[0] > 0, "{what}: hierarchical z skipped nothing");
                }
                eprintln!("{what}: {} tile items skipped", skipped[0]);
                let cpu = cpu_reference(mesh, cam, size, Cull::None, Accumulate::MinKey).ids();
                let ids: Vec<Option<u32>> = keys[0].iter().map(|k| (k[0] != u32::MAX).then_some(k[0])).collect();
                assert!(covered(&cpu) > 0);
                let a = agreement(&ids, &cpu);
                assert!(a >= 0.999, "{what}: agreement with the CPU reference {a}");
            }
        }
    }
}

/// The edge arithmetic on native i64 and on the u32-pair emulation decide every pixel
/// alike: identical visibility keys, small and large triangles, both atomics paths.
#[test]
fn native_and_emulated_wide_arithmetic_agree() {
    let Some(gpu) = gpu() else { return };
    if !gpu.device.features().contains(wgpu::Features::SHADER_INT64) {
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("CI=true: the Vulkan adapter should have SHADER_INT64");
        }
        skip("no SHADER_INT64 here");
        return;
    }
    let module = default_shader();
    let meshes = [
        Mesh::load("builtin:sphere:120").unwrap(),
        jittered_grid(9, 5),
        large_random_triangles(30, 5),
        rastertoy::bench::overdraw_quads(),
    ];
    for (k, mesh) in meshes.iter().enumerate() {
        let cam = rastertoy::CameraSpec::default().resolve(mesh, 4.0 / 3.0);
        for atomics64 in [true, false] {
            let keys: Vec<Vec<[u32; 2]>> = [true, false]
                .into_iter()
                .map(|native_wide| {
                    let opts = DrawOptions {
                        view: View::TriangleId,
                        tuning: Tuning::default().with(Switch::NativeWide, native_wide),
                        ..Default::default()
                    };
                    render(&gpu, atomics64, mesh, cam, (200, 150), opts, &module).visibility
                })
                .collect();
            let (n, first) = differences(&keys[0], &keys[1]);
            assert_eq!(
                n, 0,
                "mesh {k}, 64-bit atomics {atomics64}: {n} keys differ, first {first:?}"
            );
            assert!(keys[0].iter().any(|k| k[0] != u32::MAX), "mesh {k}: nothing drawn");
        }
    }
}

/// The two-step resolve (background for the empty 8×8 tiles, fragment() only in the
/// others) writes the very image of the resolve over every tile: shaded and debug
/// views, sizes with partial tiles, both visibility algorithms.
#[test]
fn resolve_skipping_empty_tiles_changes_no_pixel() {
    let Some(gpu) = gpu() else { return };
    let module = default_shader();
    let mesh = Mesh::load("builtin:sphere:40").unwrap();
    for size in [(97u32, 61u32), (160, 120)] {
        let cam = rastertoy::CameraSpec::default().resolve(&mesh, size.0 as f32 / size.1 as f32);
        for (view, visibility) in [
            (View::Shaded, rastertoy::Visibility::ZBuffer),
            (View::TriangleId, rastertoy::Visibility::ZBuffer),
            (View::Shaded, rastertoy::Visibility::Painter),
            (View::Overdraw, rastertoy::Visibility::ZBuffer),
        ] {
            let images: Vec<image::RgbaImage> = [true, false]
                .into_iter()
                .map(|resolve_skip| {
                    let opts = DrawOptions {
                        view,
                        visibility,
                        tuning: Tuning::default().with(Switch::ResolveSkip, resolve_skip),
                        ..Default::default()
                    };
                    render(&gpu, gpu.has_atomics64, &mesh, cam, size, opts, &module).image
                })
                .collect();
            let (n, first) = differences(images[0].as_raw(), images[1].as_raw());
            assert_eq!(
                n, 0,
                "{size:?} {view:?} {visibility:?}: {n} bytes differ, first {first:?}"
            );
            let background = images[0].get_pixel(0, 0);
            assert!(
                images[0].pixels().any(|p| p != background),
                "{size:?} {view:?}: the sphere is missing, the test shows nothing"
            );
        }
    }
}

/// The raster's touched-tile marks change no pixel: with them off, the resolve reads the
/// keys of every tile. Small triangles (walked by setup), large ones (binned for the tile
/// pass), clipped ones, a mesh in parts, both atomics paths, the z-buffer and the
/// painter; fragment() is red and background() blue, so that a covered pixel drawn as
/// background shows.
#[test]
fn touched_tiles_change_no_pixel() {
    let Some(gpu) = gpu() else { return };
    let module = shader(
        "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0, 0.0, 0.0, 1.0); }
fn background(pixel: vec2<f32>) -> vec4<f32> { return vec4<f32>(0.0, 0.0, 1.0, 1.0); }",
    );
    let size = (161u32, 97u32);
    let sphere = Mesh::load("builtin:sphere:40").unwrap();
    let scenes = [
        (
            "sphere",
            rastertoy::CameraSpec::default().resolve(&sphere, size.0 as f32 / size.1 as f32),
            sphere.clone(),
        ),
        (
            "inside a cube (all clipped)",
            camera(Vec3::new(0.2, 0.1, 0.3), Vec3::new(1.0, 0.2, -1.0), 0.05, 10.0),
            Mesh::load("builtin:cube").unwrap(),
        ),
        (
            "large random",
            camera(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), 0.5, 10.0),
            large_random_triangles(12, 5),
        ),
    ];
    let paths: &[bool] = if gpu.has_atomics64 { &[true, false] } else { &[false] };
    let mut empty = 0;
    for (name, cam, mesh) in &scenes {
        let frame = rastertoy::frame_for(mesh, *cam, 0.0);
        for &atomics64 in paths {
            let mut s = session(&gpu, atomics64, mesh, &module, size, false);
            for parts in [None, Some((60usize, 50usize))] {
                match parts {
                    None => s.renderer.set_mesh(mesh).unwrap(),
                    Some((v, t)) => s.renderer.set_mesh_in_parts(mesh, v, t).unwrap(),
                }
                for visibility in [rastertoy::Visibility::ZBuffer, rastertoy::Visibility::Painter] {
                    let mut images = Vec::new();
                    for touched in [true, false] {
                        let opts = DrawOptions {
                            visibility,
                            tuning: Tuning::default().with(Switch::TouchedTiles, touched),
                            ..Default::default()
                        };
                        s.renderer.render(&frame, &opts).unwrap();
                        images.push(s.renderer.read_rgba().unwrap());
                    }
                    let what = format!("{name}, 64-bit {atomics64}, parts {parts:?}, {visibility:?}");
                    let (n, first) = differences(images[0].as_raw(), images[1].as_raw());
                    assert_eq!(n, 0, "{what}: {n} bytes differ, first {first:?}");
                    let red = images[0].pixels().filter(|p| p.0 == [255, 0, 0, 255]).count();
                    assert!(red > 50, "{what}: {red} covered pixels: the scene shows too little");
                    empty += images[0].pixels().filter(|p| p.0 == [0, 0, 255, 255]).count();
                }
            }
            assert!(gpu.take_uncaptured().is_empty());
        }
    }
    assert!(empty > 1000, "only {empty} background pixels: no tile went unmarked");
}

/// Every optimisation switch changes only the speed: with each one off, the visibility
/// keys equal those with all on (small, large and near-clipped triangles, both atomics
/// paths).
#[test]
fn optimisation_switches_change_no_key() {
    let Some(gpu) = gpu() else { return };
    let module = default_shader();
    let on = Tuning::default();
    let switches = [Switch::SplitSetup, Switch::TileCull, Switch::EarlyOut, Switch::RowWalk]
        .map(|s| (s.name(), on.with(s, false)));
    let sphere = Mesh::load("builtin:sphere:120").unwrap();
    let cube = Mesh::load("builtin:cube").unwrap();
    let scenes = [
        (
            "sphere",
            rastertoy::CameraSpec::default().resolve(&sphere, 4.0 / 3.0),
            sphere.clone(),
        ),
        (
            "inside a cube (all clipped)",
            camera(Vec3::new(0.2, 0.1, 0.3), Vec3::new(1.0, 0.2, -1.0), 0.05, 10.0),
            cube,
        ),
        (
            "large random",
            camera(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), 0.5, 10.0),
            large_random_triangles(30, 9),
        ),
    ];
    let paths: &[bool] = if gpu.has_atomics64 { &[true, false] } else { &[false] };
    for (name, cam, mesh) in &scenes {
        for &atomics64 in paths {
            let keys = |tuning: Tuning| {
                let opts = DrawOptions {
                    view: View::TriangleId,
                    tuning,
                    ..Default::default()
                };
                render(&gpu, atomics64, mesh, *cam, (160, 120), opts, &module).visibility
            };
            let all_on = keys(on);
            assert!(
                all_on.iter().filter(|k| k[0] != u32::MAX).count() > 100,
                "{name}: too little drawn"
            );
            for (switch, tuning) in &switches {
                let (n, first) = differences(&all_on, &keys(*tuning));
                assert_eq!(
                    n, 0,
                    "{name}, 64-bit {atomics64}, {switch} off: {n} keys differ, first {first:?}"
                );
            }
        }
    }
}

/// A mesh past one storage binding is drawn in parts. Parts of a few hundred vertices
/// change no key and no pixel against one part: on the z-buffer (64- and 32-bit), the
/// painter, the overdraw view, the triangle-id view and the shaded one.
#[test]
fn a_mesh_drawn_in_parts_is_the_mesh_drawn_whole() {
    let Some(gpu) = gpu() else { return };
    let mut meshes = vec![
        ("sphere", Mesh::load("builtin:sphere:40").unwrap()),
        ("cyclic", Mesh::load("builtin:cyclic").unwrap()),
    ];
    if std::env::var_os("RASTERTOY_MESH_CORPUS").is_some() {
        if let Some(bunny) = corpus()
            .unwrap_or_default()
            .iter()
            .find(|f| f.to_string_lossy().contains("bunny"))
        {
            meshes.push(("bunny", Mesh::load(bunny.to_str().unwrap()).unwrap()));
        }
    }
    let size = (160u32, 120u32);
    let module = default_shader();
    for (name, mesh) in &meshes {
        let cam = rastertoy::CameraSpec::default().resolve(mesh, size.0 as f32 / size.1 as f32);
        let frame = rastertoy::frame_for(mesh, cam, 0.0);
        for atomics64 in [true, false] {
            if atomics64 && !gpu.has_atomics64 {
                continue;
            }
            let mut s = session(&gpu, atomics64, mesh, &module, size, false);
            for opts in [
                DrawOptions::default(),
                DrawOptions {
                    view: View::TriangleId,
                    ..Default::default()
                },
                DrawOptions {
                    view: View::Overdraw,
                    ..Default::default()
                },
                DrawOptions {
                    visibility: rastertoy::Visibility::Painter,
                    ..Default::default()
                },
            ] {
                let mut out = Vec::new();
                // one triangle a part only for the small mesh: each part is its own dispatches
                let mut configs = vec![None, Some((300usize, 250usize))];
                if mesh.indices.len() < 50 {
                    configs.push(Some((3, 1)));
                }
                for parts in configs {
                    match parts {
                        None => s.renderer.set_mesh(mesh).unwrap(),
                        Some((v, t)) => s.renderer.set_mesh_in_parts(mesh, v, t).unwrap(),
                    }
                    let n = s.renderer.mesh_parts();
                    s.renderer.render(&frame, &opts).unwrap();
                    out.push((
                        n,
                        s.renderer.read_visibility().unwrap(),
                        s.renderer.read_rgba().unwrap(),
                    ));
                }
                assert!(gpu.take_uncaptured().is_empty());
                assert_eq!(out[0].0, 1);
                assert!(out[1].0 > 1 || mesh.indices.len() <= 250, "{name}: not split");
                for k in 1..out.len() {
                    let (n, first) = differences(&out[0].1, &out[k].1);
                    assert_eq!(
                        n, 0,
                        "{name} {opts:?} in {} parts: keys differ, first {first:?}",
                        out[k].0
                    );
                    let (n, first) = differences(out[0].2.as_raw(), out[k].2.as_raw());
                    assert_eq!(
                        n, 0,
                        "{name} {opts:?} in {} parts: pixels differ, first {first:?}",
                        out[k].0
                    );
                }
            }
        }
    }
}

/// A mesh of 16 million triangles (builtin:sphere:4000: 8 million vertices, past
/// lavapipe's 128 MiB binding, so drawn in parts) renders, and its triangle ids agree with
/// the CPU reference on a crop of its surface.
#[test]
fn sixteen_million_triangles_render_and_agree_with_the_reference() {
    let Some(gpu) = gpu() else { return };
    let mesh = Mesh::load("builtin:sphere:4000").unwrap();
    assert!(mesh.triangle_count() > 15_900_000);
    // a crop: a few degrees of the surface, where triangles are a few pixels wide
    let cam = rastertoy::Camera {
        eye: Vec3::new(0.3, 0.2, 1.5),
        target: Vec3::new(0.0, 0.05, 0.95),
        up: Vec3::Y,
        fov_y_deg: 2.0,
        near: 0.05,
        far: 4.0,
    };
    let mut s = session(
        &gpu,
        gpu.has_atomics64,
        &Mesh::load("builtin:triangle").unwrap(),
        &default_shader(),
        (96, 72),
        false,
    );
    s.renderer.set_mesh(&mesh).unwrap();
    eprintln!("16M triangles in {} parts", s.renderer.mesh_parts());
    let frame = rastertoy::frame_for(&mesh, cam, 0.0);
    let opts = DrawOptions {
        view: View::TriangleId,
        ..Default::default()
    };
    s.renderer.render(&frame, &opts).unwrap();
    let gpu_ids = ids_from_image(&s.renderer.read_rgba().unwrap());
    assert!(gpu.take_uncaptured().is_empty());
    let cpu = cpu_reference(&mesh, cam, (96, 72), Cull::None, Accumulate::MinKey).ids();
    let a = agreement(&gpu_ids, &cpu);
    let distinct: std::collections::HashSet<_> = cpu.iter().flatten().collect();
    eprintln!(
        "16M-triangle crop: agreement {a:.5}, {} pixels covered, {} triangles seen",
        covered(&cpu),
        distinct.len()
    );
    assert!(
        covered(&cpu) > 96 * 72 / 2 && distinct.len() > 200,
        "the crop shows too little of the mesh"
    );
    assert!(a >= 0.9998, "GPU and CPU agree on {a:.5} of the crop");
}

/// `VertexInput.index` is the mesh's vertex index in a mesh drawn in parts too (each part
/// numbers its own vertices, and copies the ones it shares).
#[test]
fn vertex_index_is_the_meshs_in_parts() {
    let Some(gpu) = gpu() else { return };
    let user = shader(
        "fn vertex(in: VertexInput) -> VertexOutput {
            var o = default_vertex(in);
            o.color = vec4<f32>(f32(in.index % 7u) / 6.0, f32(in.index % 5u) / 4.0, 0.0, 1.0);
            return o;
        }
        fn fragment(in: Fragment) -> vec4<f32> { return in.color; }",
    );
    let mesh = Mesh::load("builtin:sphere:24").unwrap();
    let size = (96u32, 72u32);
    let cam = rastertoy::CameraSpec::default().resolve(&mesh, size.0 as f32 / size.1 as f32);
    let frame = rastertoy::frame_for(&mesh, cam, 0.0);
    let mut s = session(&gpu, gpu.has_atomics64, &mesh, &user, size, false);
    s.renderer.render(&frame, &DrawOptions::default()).unwrap();
    let whole = s.renderer.read_rgba().unwrap();
    s.renderer.set_mesh_in_parts(&mesh, 100, 90).unwrap();
    assert!(s.renderer.mesh_parts() > 3);
    s.renderer.render(&frame, &DrawOptions::default()).unwrap();
    let parts = s.renderer.read_rgba().unwrap();
    let (n, first) = differences(whole.as_raw(), parts.as_raw());
    assert_eq!(n, 0, "in parts, vertex() saw other indices: first {first:?}");
}

/// The bench's stage times on a CPU adapter: with each stage submitted and waited for
/// alone, a frame draws the same pixels, and every stage of the frame has a wall time
/// (both atomics paths, a mesh in parts, the hardware path).
#[test]
fn staged_stages_change_no_pixel() {
    let Some(gpu) = gpu() else { return };
    let module = default_shader();
    let size = (161u32, 97u32);
    let sphere = Mesh::load("builtin:sphere:40").unwrap();
    let cam = rastertoy::CameraSpec::default().resolve(&sphere, size.0 as f32 / size.1 as f32);
    let frame = rastertoy::frame_for(&sphere, cam, 0.0);
    // another view between the plain frame and the staged one: a staged frame that ran
    // nothing would leave this one's pixels
    let aside = rastertoy::frame_for(&sphere, camera(Vec3::new(1.5, 2.0, 2.5), Vec3::ZERO, 0.1, 20.0), 0.0);
    let paths: &[bool] = if gpu.has_atomics64 { &[true, false] } else { &[false] };
    for &atomics64 in paths {
        let mut s = session(&gpu, atomics64, &sphere, &module, size, false);
        for parts in [None, Some((300usize, 400usize))] {
            if let Some((v, t)) = parts {
                s.renderer.set_mesh_in_parts(&sphere, v, t).unwrap();
            }
            let what = format!("64-bit {atomics64}, parts {parts:?}");
            let opts = DrawOptions::default();
            s.renderer.render(&frame, &opts).unwrap();
            let plain = s.renderer.read_rgba().unwrap();
            assert!(
                s.renderer.staged_times().is_empty(),
                "{what}: stage walls without staging"
            );
            s.renderer.render(&aside, &opts).unwrap();
            assert_ne!(
                plain,
                s.renderer.read_rgba().unwrap(),
                "{what}: the other view looks the same"
            );
            s.renderer.set_staged(true);
            s.renderer.render(&frame, &opts).unwrap();
            let staged = s.renderer.read_rgba().unwrap();
            let (n, first) = differences(plain.as_raw(), staged.as_raw());
            assert_eq!(n, 0, "{what}: {n} bytes differ when staged, first {first:?}");
            let names: Vec<&str> = s.renderer.staged_times().iter().map(|t| t.0).collect();
            for stage in ["vertex", "setup/bin", "raster", "resolve"] {
                assert!(names.contains(&stage), "{what}: no {stage} among {names:?}");
            }
            assert!(
                s.renderer.staged_times().iter().all(|t| t.1.is_finite() && t.1 >= 0.0),
                "{what}: {:?}",
                s.renderer.staged_times()
            );
            s.renderer.set_staged(false);
            s.renderer.render(&frame, &opts).unwrap();
            assert!(s.renderer.staged_times().is_empty(), "{what}: staging stayed on");
        }
        assert!(gpu.take_uncaptured().is_empty());
    }
    if gpu.has_hardware_path {
        let mut s = session(&gpu, true, &sphere, &module, size, true);
        let opts = DrawOptions {
            raster: rastertoy::Raster::Hardware,
            ..Default::default()
        };
        s.renderer.render(&frame, &opts).unwrap();
        let plain = s.renderer.read_rgba().unwrap();
        s.renderer.render(&aside, &opts).unwrap();
        s.renderer.set_staged(true);
        s.renderer.render(&frame, &opts).unwrap();
        assert!(
            plain == s.renderer.read_rgba().unwrap(),
            "hardware path: staged, the frame differs"
        );
        let names: Vec<&str> = s.renderer.staged_times().iter().map(|t| t.0).collect();
        assert_eq!(names, ["vertex", "raster+shade"], "hardware path");
    }
}
