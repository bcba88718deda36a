//! The texture slots, their filters, and texture coordinates the right way up.

use super::*;

/// tex0..tex3 and the hand-written filters, against CPU evaluations of the same formulas.
#[test]
fn textures_and_filters() {
    let Some(gpu) = gpu() else { return };
    // a 4×4 texture with distinct texels: red = 16x + 40, green = 16y + 40
    let mut rgba = Vec::new();
    for y in 0..4u8 {
        for x in 0..4u8 {
            rgba.extend_from_slice(&[16 * x + 40, 16 * y + 40, 200, 255]);
        }
    }
    let tex = TextureData {
        name: "t".into(),
        width: 4,
        height: 4,
        rgba,
    };
    let texel = |x: i32, y: i32| -> Vec2 {
        let (x, y) = (x.rem_euclid(4), y.rem_euclid(4));
        Vec2::new((16 * x + 40) as f32, (16 * y + 40) as f32) / 255.0
    };
    let uv = Vec2::new(0.37, 0.61);
    let p = uv * 4.0 - Vec2::splat(0.5);
    let (i, f) = (p.floor(), p - p.floor());
    let (ix, iy) = (i.x as i32, i.y as i32);
    let nearest = texel((uv.x * 4.0).floor() as i32, (uv.y * 4.0).floor() as i32);
    let bilinear = (texel(ix, iy) * (1.0 - f.x) + texel(ix + 1, iy) * f.x) * (1.0 - f.y)
        + (texel(ix, iy + 1) * (1.0 - f.x) + texel(ix + 1, iy + 1) * f.x) * f.y;
    let cr = |x: f32| {
        let (x2, x3) = (x * x, x * x * x);
        [
            0.5 * (-x3 + 2.0 * x2 - x),
            0.5 * (3.0 * x3 - 5.0 * x2 + 2.0),
            0.5 * (-3.0 * x3 + 4.0 * x2 + x),
            0.5 * (x3 - x2),
        ]
    };
    let (wx, wy) = (cr(f.x), cr(f.y));
    let mut bicubic = Vec2::ZERO;
    for (j, wyj) in wy.iter().enumerate() {
        for (k, wxk) in wx.iter().enumerate() {
            bicubic += texel(ix + k as i32 - 1, iy + j as i32 - 1) * *wxk * *wyj;
        }
    }
    let src = "fn fragment(in: Fragment) -> vec4<f32> {
        let uv = vec2<f32>(0.37, 0.61);
        if in.pixel.x < 1.0 { return sample_nearest(tex2, uv); }
        if in.pixel.x < 2.0 { return sample_bilinear(tex2, uv); }
        if in.pixel.x < 3.0 { return sample_bicubic(tex2, uv); }
        if in.pixel.x < 4.0 { return sample_trilinear(tex2, uv, vec2<f32>(0.0), vec2<f32>(0.0)); }
        return textureLoad(tex0, vec2<i32>(0, 0), 0);
    }";
    let mesh = screen_triangle();
    let mut r = session(&gpu, gpu.has_atomics64, &mesh, &shader(src), (8, 4), false).renderer;
    r.set_texture(2, &tex).unwrap();
    let cam = Camera {
        eye: Vec3::new(0.0, 0.0, 2.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 50.0,
        near: 0.25,
        far: 12.0,
    };
    r.render(&rastertoy::frame_for(&mesh, cam, 0.0), &DrawOptions::default())
        .unwrap();
    let img = r.read_rgba().unwrap();
    let rg = |x: u32| {
        let p = img.get_pixel(x, 2);
        Vec2::new(p[0] as f32, p[1] as f32) / 255.0
    };
    for (name, x, want) in [
        ("nearest", 0, nearest),
        ("bilinear", 1, bilinear),
        ("bicubic", 2, bicubic),
        ("trilinear (level 0)", 3, bilinear),
    ] {
        let got = rg(x);
        assert!(
            (got - want).abs().max_element() <= T,
            "{name}: got {got:?}, want {want:?}"
        );
    }
    // tex0 defaults to the uv grid, whose (0,0) corner is white
    assert_eq!(img.get_pixel(4, 2).0, [255, 255, 255, 255]);
}

/// OBJ's `vt` has v = 0 at the bottom of the image, rastertoy's uv (0, 0) is the top
/// (docs/conventions.md): a quad whose vt (0, 0) is its bottom-left corner, with a
/// texture whose top half is red, shows red at its top, as any OBJ viewer would.
#[test]
fn obj_texture_coordinates_put_the_image_the_right_way_up() {
    let Some(gpu) = gpu() else { return };
    let dir = std::env::temp_dir().join(format!("rastertoy-vt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let obj = dir.join("quad.obj");
    std::fs::write(
        &obj,
        "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n",
    )
    .unwrap();
    let png = dir.join("top-red.png");
    image::RgbaImage::from_fn(8, 8, |_, y| {
        if y < 4 {
            image::Rgba([255, 0, 0, 255])
        } else {
            image::Rgba([0, 0, 255, 255])
        }
    })
    .save(&png)
    .unwrap();
    let shader_file = dir.join("tex.wgsl");
    std::fs::write(
        &shader_file,
        "fn fragment(in: Fragment) -> vec4<f32> { return sample_nearest(tex0, in.uv); }\n",
    )
    .unwrap();
    let spec = rastertoy::SessionSpec {
        shader: Some(shader_file),
        mesh: obj.to_string_lossy().into_owned(),
        textures: [Some(png.to_string_lossy().into_owned()), None, None, None],
        size: (32, 32),
        camera: rastertoy::CameraSpec {
            eye: Some(Vec3::new(0.0, 0.0, 3.0)),
            target: Some(Vec3::ZERO),
            up: Some(Vec3::Y),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut s = rastertoy::Session::open(gpu, &spec).unwrap();
    let img = s.render_image(&s.frame(0, 30.0)).unwrap();
    assert_eq!(
        img.get_pixel(16, 10).0,
        [255, 0, 0, 255],
        "the top of the quad is not red"
    );
    assert_eq!(
        img.get_pixel(16, 22).0,
        [0, 0, 255, 255],
        "the bottom of the quad is not blue"
    );
}
