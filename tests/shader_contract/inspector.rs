//! The pixel inspector reads what the resolve computed, on every visibility path.

use super::*;

/// The pixel inspector reads one pixel's data back and agrees with the ray cast.
#[test]
fn inspector_reads_one_pixel() {
    let Some(mut p) = probe("fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(in.uv, 0.5, 1.0); }") else {
        return;
    };
    let img = p.run();
    let info = p.renderer.inspect(16, 16).unwrap();
    assert_eq!(info.output, img.get_pixel(16, 16).0);
    let t = info.triangle.expect("a triangle at the centre");
    assert_eq!((t.id, t.vertices), (0, [0, 1, 2]));
    let (mesh, cam) = scene();
    let want = truth(&mesh, &cam, 16, 16);
    assert!(
        (t.barycentric - want.bary).abs().max_element() < 1e-4,
        "{:?} vs {:?}",
        t.barycentric,
        want.bary
    );
    assert!((t.depth - want.ndc_z).abs() < 1e-5);
    assert!((t.linear_depth - want.view_depth).abs() < 1e-4);
    let bg = p.renderer.inspect(0, 0).unwrap();
    assert!(bg.triangle.is_none(), "the corner is background");
    assert!(p.renderer.inspect(999, 0).is_err());
}

/// The inspector tells a background pixel from a triangle with the painter too (whose
/// empty key is zero, and whose id word is 0 there) and in the overdraw view (whose id
/// word is a count).
#[test]
fn inspector_knows_the_background_in_every_visibility() {
    let Some(gpu) = gpu() else { return };
    let mesh = Mesh::load("builtin:triangle").unwrap();
    let cam = camera(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 0.1, 10.0);
    let mut s = session(&gpu, gpu.has_atomics64, &mesh, &default_shader(), (32, 32), false);
    let frame = rastertoy::frame_for(&mesh, cam, 0.0);
    for opts in [
        DrawOptions::default(),
        DrawOptions {
            visibility: rastertoy::Visibility::Painter,
            ..Default::default()
        },
        DrawOptions {
            view: rastertoy::View::Overdraw,
            ..Default::default()
        },
    ] {
        s.renderer.render(&frame, &opts).unwrap();
        let corner = s.renderer.inspect(0, 0).unwrap();
        assert!(
            corner.triangle.is_none(),
            "{opts:?}: the corner is background, got {:?}",
            corner.triangle
        );
        let centre = s.renderer.inspect(16, 16).unwrap();
        if opts.view != rastertoy::View::Overdraw {
            assert_eq!(centre.triangle.map(|t| t.id), Some(0), "{opts:?}");
        }
    }
}
