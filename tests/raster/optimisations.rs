//! Every optimisation changes only the speed: hierarchical z, native 64-bit arithmetic,
//! the resolve's skip and touched tiles, each switch off, a mesh in parts, and staged
//! frames give the same keys and pixels as without them.

use super::*;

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
