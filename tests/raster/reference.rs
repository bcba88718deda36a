//! The rasterizer against the CPU reference of the same rules: built-in and corpus meshes,
//! watertight grids, near-plane clipping, degenerate triangles, culling, 16 million
//! triangles, and perspective-correct attributes against a ray cast.

use super::*;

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
