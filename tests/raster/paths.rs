//! The visibility paths against each other and the reference: 32- and 64-bit atomics,
//! the GL backend, the painter beside the z-buffer, quantised depth, and the GPU's own
//! rasterizer beside the compute path.

use super::*;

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
