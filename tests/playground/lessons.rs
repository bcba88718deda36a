//! What each lesson's text says, rendered and measured: z-fighting's stripes, square
//! texels, barycentric areas, Blinn-Phong's streak, no shadows, the fill rule's counts,
//! clipping before the divide.

use super::*;

/// The pixels of `img` that are not `bg`-like: the brightest channel over 60 (the
/// playground's background is a dark gradient).
fn covered(p: &image::Rgba<u8>) -> bool {
    p.0[..3].iter().any(|&c| c > 60)
}

/// zfighting.wgsl: with its 10 depth bits, at least 10% of the covered pixels differ
/// from f32 precision (24 bits), and at f32 precision the nearer (red) layer wins every
/// pixel where the two overlap.
#[test]
fn z_fighting_fights_and_full_precision_has_one_winner() {
    if common::gpu().is_none() {
        return;
    }
    let size = ["--size", "320x240"];
    let fighting = render("zf-10", "playground/zfighting.wgsl", &size);
    let clean = render(
        "zf-24",
        "playground/zfighting.wgsl",
        &[size[0], size[1], "--depth-bits", "24"],
    );
    let (mut cover, mut differ) = (0usize, 0usize);
    for (a, b) in fighting.pixels().zip(clean.pixels()) {
        if covered(b) {
            cover += 1;
            differ += usize::from(a != b);
        }
    }
    // the overlap: columns in the middle of the squares' width, between the red square's
    // top and bottom in each (below it the blue one is seen beside it, not through it)
    let (w, h) = clean.dimensions();
    let red = |x: u32, y: u32| {
        let p = clean.get_pixel(x, y).0;
        covered(clean.get_pixel(x, y)) && p[0] > p[2]
    };
    let mut blue_in_overlap = 0;
    for x in w * 4 / 9..w * 5 / 9 {
        let rows: Vec<u32> = (0..h).filter(|&y| red(x, y)).collect();
        let (Some(&top), Some(&bottom)) = (rows.first(), rows.last()) else {
            continue;
        };
        blue_in_overlap += (top..=bottom).filter(|&y| !red(x, y)).count();
    }
    let share = differ as f64 / cover as f64;
    eprintln!(
        "zfighting.wgsl: {:.1}% of {cover} covered pixels differ at 10 bits",
        share * 100.0
    );
    assert!(cover > 5000, "the layers cover {cover} pixels");
    assert!(share >= 0.10, "only {:.1}% differ", share * 100.0);
    assert_eq!(blue_in_overlap, 0, "the far layer shows through at full precision");
}

/// magnification.wgsl: texels are square. A 16×16 texture with every texel its own
/// colour, nearest filtering, no grid: the runs of one colour along a row and along a
/// column are as long, to 5%.
#[test]
fn magnification_texels_are_square() {
    if common::gpu().is_none() {
        return;
    }
    let tex = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("texels-16.png");
    image::RgbaImage::from_fn(16, 16, |x, y| image::Rgba([(x * 16) as u8, (y * 16) as u8, 128, 255]))
        .save(&tex)
        .unwrap();
    let img = render(
        "mag-square",
        "playground/magnification.wgsl",
        &[
            "--size",
            "960x300",
            "--panel",
            "nearest",
            "--set",
            "grid=0",
            "--tex0",
            tex.to_str().unwrap(),
        ],
    );
    // the mean length of the whole runs (not the first or last, cut by the border)
    let runs = |values: Vec<[u8; 4]>| {
        let mut cuts = vec![0usize];
        for i in 1..values.len() {
            if values[i] != values[i - 1] {
                cuts.push(i);
            }
        }
        let whole: Vec<usize> = cuts.windows(2).skip(1).map(|c| c[1] - c[0]).collect();
        assert!(whole.len() >= 2, "too few texels seen: {cuts:?}");
        whole.iter().sum::<usize>() as f64 / whole.len() as f64
    };
    let (w, h) = img.dimensions();
    let across = runs((0..w).map(|x| img.get_pixel(x, h / 2).0).collect());
    let down = runs((0..h).map(|y| img.get_pixel(w / 2, y).0).collect());
    eprintln!("magnification: a texel is {across:.1} × {down:.1} pixels");
    assert!(
        (across / down - 1.0).abs() < 0.05,
        "texels are {across:.1} × {down:.1} pixels"
    );
}

/// zfighting.wgsl's Try lines, measured: the blue layer's share of the squares' pixels
/// falls from 8 to 11 depth bits, and from 12 bits it is only its own uncovered part, as
/// with 24; with gap = 0.003, 12 and 14 bits fight too and 16 is clean.
#[test]
fn z_fighting_try_lines_show_what_they_say() {
    if common::gpu().is_none() {
        return;
    }
    let blue_share = |bits: &str, gap: &str| {
        let test = format!("zfight-try-{bits}-{gap}");
        let img = render(
            &test,
            "playground/zfighting.wgsl",
            &[
                "--size",
                "400x300",
                "--depth-bits",
                bits,
                "--set",
                &format!("gap={gap}"),
            ],
        );
        let (mut blue, mut red) = (0u32, 0u32);
        for p in img.pixels() {
            let (r, b) = (p[0] as i32, p[2] as i32);
            if b > r + 40 {
                blue += 1;
            } else if r > b + 40 {
                red += 1;
            }
        }
        blue as f64 / (blue + red).max(1) as f64
    };
    let clean = blue_share("24", "0.05");
    let (b8, b11, b12) = (
        blue_share("8", "0.05"),
        blue_share("11", "0.05"),
        blue_share("12", "0.05"),
    );
    assert!(
        b8 > b11 + 0.05 && b11 > clean + 0.05,
        "8 bits {b8}, 11 bits {b11}, f32 {clean}"
    );
    assert!(
        (b12 - clean).abs() < 0.005,
        "12 bits should be clean: {b12} against {clean}"
    );
    let (g12, g14, g16) = (
        blue_share("12", "0.003"),
        blue_share("14", "0.003"),
        blue_share("16", "0.003"),
    );
    let clean_close = blue_share("24", "0.003");
    assert!(
        g12 > g14 + 0.02 && g14 > clean_close + 0.05,
        "gap 0.003: 12 bits {g12}, 14 bits {g14}, f32 {clean_close}"
    );
    assert!(
        (g16 - clean_close).abs() < 0.005,
        "gap 0.003, 16 bits should be clean: {g16}"
    );
}

/// barycentric_areas.wgsl: each colour's share of the triangle's pixels is P's coordinate
/// for the corner it leaves out, for the default P and another.
#[test]
fn barycentric_areas_are_the_weights() {
    if common::gpu().is_none() {
        return;
    }
    for (alpha, beta) in [(0.5f64, 0.3f64), (0.6, 0.2), (0.2, 0.7)] {
        let test = format!("bary-areas-{alpha}-{beta}");
        let (a, b) = (alpha.to_string(), beta.to_string());
        let img = render(
            &test,
            "playground/barycentric_areas.wgsl",
            &[
                "--size",
                "400x300",
                "--set",
                &format!("alpha={a}"),
                "--set",
                &format!("beta={b}"),
            ],
        );
        // the three fill colours (0.85, 0.2, 0.2), (0.2, 0.75, 0.3), (0.25, 0.35, 0.9)
        let fills = [[217, 51, 51], [51, 191, 77], [64, 89, 230]];
        let mut n = [0f64; 3];
        for p in img.pixels() {
            for (k, f) in fills.iter().enumerate() {
                if (0..3).map(|i| (p[i] as i32 - f[i]).abs()).sum::<i32>() < 12 {
                    n[k] += 1.0;
                }
            }
        }
        let total: f64 = n.iter().sum();
        let want = [alpha, beta, 1.0 - alpha - beta];
        for k in 0..3 {
            let share = n[k] / total;
            assert!(
                (share - want[k]).abs() < 0.02,
                "P = {want:?}: the shares are {:?}",
                n.map(|x| x / total)
            );
        }
    }
}

/// The bounding box (width, height) and count of the pixels of columns `x0..x1` whose red
/// is above half: a highlight on a dark surface.
fn highlight(img: &image::RgbaImage, x0: u32, x1: u32) -> (u32, u32, usize) {
    let (mut lo, mut hi, mut n) = ((u32::MAX, u32::MAX), (0, 0), 0);
    for (x, y, p) in img.enumerate_pixels() {
        if (x0..x1).contains(&x) && p.0[0] > 128 {
            (lo, hi, n) = ((lo.0.min(x), lo.1.min(y)), (hi.0.max(x), hi.1.max(y)), n + 1);
        }
    }
    assert!(n > 0, "no highlight in columns {x0}..{x1}");
    (hi.0 - lo.0 + 1, hi.1 - lo.1 + 1, n)
}

/// blinn_vs_phong.wgsl: with Blinn-Phong's exponent 4× Phong's, the grazing floor gets a
/// streak (tall and thin) against a round blob, as its text says; head-on on a sphere
/// the two highlights are alike.
#[test]
fn blinn_phong_streaks_where_phong_is_round() {
    if common::gpu().is_none() {
        return;
    }
    let floor = render("bvp-floor", "playground/blinn_vs_phong.wgsl", &["--size", "400x300"]);
    let (bw, bh, _) = highlight(&floor, 0, 200);
    let (pw, ph, _) = highlight(&floor, 200, 400);
    eprintln!("floor: Blinn-Phong {bw} × {bh}, Phong {pw} × {ph}");
    assert!(
        bh as f32 > 3.0 * bw as f32,
        "Blinn-Phong's highlight is no streak: {bw} × {bh}"
    );
    assert!(
        (ph as f32) < 1.2 * pw as f32,
        "Phong's highlight is no blob: {pw} × {ph}"
    );
    let head_on = [
        "--size",
        "400x300",
        "--mesh",
        "builtin:sphere:64",
        "--eye",
        "0.5,2,-5",
        "--target",
        "0,0,0",
    ];
    let sphere = render("bvp-sphere", "playground/blinn_vs_phong.wgsl", &head_on);
    let (_, _, b) = highlight(&sphere, 0, 200);
    let (_, _, p) = highlight(&sphere, 200, 400);
    eprintln!("sphere: {b} and {p} pixels");
    assert!(
        (b as f32 / p as f32 - 1.0).abs() < 0.15,
        "head-on, {b} against {p} pixels"
    );
}

/// no_shadows.wgsl: the local panel lights the floor under the sphere as brightly as the
/// floor beside it; the shadow-ray panel darkens a patch of it (a shadow), and nowhere
/// else do the panels differ.
#[test]
fn local_shading_draws_no_shadow() {
    if common::gpu().is_none() {
        return;
    }
    let img = render("no-shadows", "playground/no_shadows.wgsl", &["--size", "400x300"]);
    let luma = |x: u32, y: u32| img.get_pixel(x, y).0[..3].iter().map(|&c| c as u32).sum::<u32>();
    let (mut shadow, mut other) = (0, 0);
    let mut darkest_left = u32::MAX;
    for y in 0..300 {
        for x in 0..200 {
            let (l, r) = (luma(x, y), luma(x + 200, y));
            if r + 90 < l {
                shadow += 1;
                darkest_left = darkest_left.min(l);
            } else if l.abs_diff(r) > 3 {
                other += 1;
            }
        }
    }
    eprintln!("shadow {shadow} pixels, the local panel there at least {darkest_left}, elsewhere {other} differ");
    assert!(
        shadow > 200 * 300 / 50,
        "the shadow-ray panel has no shadow: {shadow} pixels"
    );
    // where the right panel has its shadow, the left floor is lit (the floor's light
    // grey, not the sphere's dark underside)
    assert!(
        darkest_left > 250,
        "the local panel is dark under the sphere: {darkest_left}"
    );
    assert_eq!(other, 0, "the panels differ outside the shadow");
}

/// coverage.wgsl: the square with its corners on pixel centres covers 8 × 8 pixels (the
/// top-left rule keeps its top row and left column, drops its bottom row and right
/// column) split 36 and 28 between its triangles, the diagonal's 7 centres to one; moved
/// off the centres, still 64.
#[test]
fn the_fill_rule_covers_the_square_once() {
    if common::gpu().is_none() {
        return;
    }
    // a shift of a fraction of a pixel moves the square's first covered column or row by one
    for (k, (shift, dx, dy)) in [("shift_x=0", 0, 0), ("shift_x=0.3", 1, 0), ("shift_y=0.5", 0, 1)]
        .into_iter()
        .enumerate()
    {
        let ids = render(
            &format!("coverage-{k}"),
            "playground/coverage.wgsl",
            &["--size", "200x100", "--view", "triangle-id", "--set", shift],
        );
        let mut count = [0usize; 2];
        for (x, y, p) in ids.enumerate_pixels() {
            // --view triangle-id writes id + 1 in the low bits (0: uncovered)
            let id = u32::from_be_bytes([0, p.0[0], p.0[1], p.0[2]]);
            match id {
                0 => {}
                1 | 2 => {
                    count[id as usize - 1] += 1;
                    // unshifted, the square's pixels are 96..104 × 46..54 (its middle (100.5, 50.5))
                    let inside = (96 + dx..104 + dx).contains(&x) && (46 + dy..54 + dy).contains(&y);
                    assert!(inside, "{shift}: ({x}, {y}) covered");
                }
                _ => panic!("{shift}: id {id} at ({x}, {y})"),
            }
        }
        assert_eq!(count, [36, 28], "{shift}");
    }
}

/// pipeline.wgsl: dividing by w without clipping throws the corner behind the eye above
/// the horizon (the middle panel covers sky), while the clipped triangle (right) stays on
/// the floor; with that corner ahead of the eye, the two agree.
#[test]
fn dividing_before_clipping_goes_wrong_behind_the_eye() {
    if common::gpu().is_none() {
        return;
    }
    // the triangle's pixels: a mix of pure red, green and blue has a channel of at least
    // a third (85), the dark background none above 60
    // (the white rings round the divided corners are left out: the triangle never has
    // all three channels up)
    let coloured = |p: &image::Rgba<u8>| match p.0[..3].iter().all(|&c| c == 255) {
        true => None,
        false => Some(p.0[..3].iter().any(|&c| c > 70)),
    };
    let masks = |test: &str, behind: &str| {
        let img = render(
            test,
            "playground/pipeline.wgsl",
            &["--size", "480x200", "--set", behind],
        );
        let mask = |x0: u32| -> Vec<Option<bool>> {
            (0..200)
                .flat_map(|y| (x0..x0 + 160).map(move |x| (x, y)))
                .map(|(x, y)| coloured(img.get_pixel(x, y)))
                .collect()
        };
        (mask(160), mask(320))
    };
    let (divided, clipped) = masks("pipeline-behind", "behind=1");
    let top = |m: &[Option<bool>], rows: usize| m[..rows * 160].iter().filter(|&&c| c == Some(true)).count();
    assert!(
        top(&divided, 50) > 500,
        "the divided triangle does not reach the sky: {}",
        top(&divided, 50)
    );
    assert_eq!(top(&clipped, 100), 0, "the clipped triangle is above the horizon");
    assert!(top(&clipped, 200) > 2000, "the clipped triangle is missing");
    let (divided, clipped) = masks("pipeline-ahead", "behind=0");
    let both: Vec<(bool, bool)> = divided
        .iter()
        .zip(&clipped)
        .filter_map(|(a, b)| Some(((*a)?, (*b)?)))
        .collect();
    let union = both.iter().filter(|(a, b)| *a || *b).count();
    let differ = both.iter().filter(|(a, b)| a != b).count();
    eprintln!("ahead of the eye: {differ} of {union} pixels differ");
    assert!(
        differ * 50 < union,
        "ahead of the eye, {differ} of {union} pixels differ"
    );
}

/// `// @panel-normals`: each panel draws the normals its entry names, as `--normals`
/// does for the whole picture (byte for byte), alone (`--panel`) too; a count that is
/// not the panels' is an error at its line.
#[test]
fn each_panel_draws_its_own_normals() {
    if common::gpu().is_none() {
        return;
    }
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let body = "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(in.normal * 0.5 + 0.5, 1.0); }\n";
    let panels = write(
        "panel-normals.wgsl",
        &format!("// @panels a | b | c\n// @panel-normals unweighted | angle | area\n{body}"),
    );
    let plain = write("panel-normals-plain.wgsl", &format!("// @panels a | b | c\n{body}"));
    let mesh = ["--mesh", "builtin:cut-cube", "--size", "300x100"];
    let three = render("panel-normals", &panels, &mesh);
    for (k, normals) in ["unweighted", "angle", "area"].iter().enumerate() {
        let mut args = mesh.to_vec();
        args.extend(["--normals", normals]);
        let whole = render(&format!("panel-normals-{normals}"), &plain, &args);
        let x0 = k as u32 * 100;
        let same = (0..100).all(|y| (x0..x0 + 100).all(|x| three.get_pixel(x, y) == whole.get_pixel(x, y)));
        assert!(same, "panel {k} is not --normals {normals}");
    }
    // alone, the second panel still draws angle-weighted normals
    let mut alone_args = mesh.to_vec();
    alone_args.extend(["--panel", "b", "--size", "100x100"]);
    let alone = render("panel-normals-alone", &panels, &alone_args);
    let mut angle_args = mesh.to_vec();
    angle_args.extend(["--panel", "b", "--size", "100x100", "--normals", "angle"]);
    assert_eq!(alone, render("panel-normals-angle-alone", &plain, &angle_args));
    let bad = write(
        "panel-normals-bad.wgsl",
        &format!("// @panels a | b\n\n// @panel-normals unweighted | angle | area\n{body}"),
    );
    let o = Command::new(env!("CARGO_BIN_EXE_rastertoy"))
        .args(["check", &bad])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("panel-normals-bad.wgsl:3:")
            && err.contains("3 panel normals for 2 panels"),
        "{err}"
    );
}
