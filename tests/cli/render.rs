//! What `render`, `info` and `--help` give: pictures, ids against the reference, frame
//! numbers, `--set` and textures, outputs that never clobber, timeouts, the largest sizes.

use super::*;

#[test]
fn render_default_writes_a_shaded_sphere() {
    if gpu().is_none() {
        return;
    }
    let out = tmp("default.png");
    let o = rastertoy(&["render", "--size", "160x120", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&out).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (160, 120));
    let centre = img.get_pixel(80, 60);
    let corner = img.get_pixel(0, 0);
    assert_ne!(centre, corner, "the sphere is missing");
    assert!(centre[0] > centre[2], "the default material is warm: {centre:?}");
}

/// `--help` of the playground (`rastertoy` alone and `rastertoy run`) lists the window's
/// keys and mouse, as the README's table does.
#[test]
fn help_lists_the_window_keys_and_mouse() {
    for args in [&["--help"][..], &["-h"], &["run", "--help"], &["run", "-h"]] {
        let o = rastertoy(args);
        let h = String::from_utf8_lossy(&o.stdout);
        for s in [
            "left drag",
            "wheel",
            "Shift + left drag",
            "Space",
            "→ / ←",
            "R   ",
            "S or F12",
            "Ctrl+click",
            "F1 or Tab",
            "Esc",
        ] {
            assert!(h.contains(s), "{args:?} lacks {s:?}: {h}");
        }
    }
}

#[test]
fn help_documents_the_defaults() {
    let o = rastertoy(&["render", "--help"]);
    let h = String::from_utf8_lossy(&o.stdout);
    for s in [
        "--mesh",
        "builtin:sphere",
        "800x600",
        "--view",
        "triangle-id",
        "--atomics",
        "--cull",
        "--eye",
        "re-framed",
    ] {
        assert!(h.contains(s), "render --help lacks {s}");
    }
}

#[test]
fn info_names_adapter_and_atomics() {
    if gpu().is_none() {
        return;
    }
    let o = rastertoy(&["info"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("adapter:") && s.contains("backend:") && s.contains("atomics:"),
        "{s}"
    );
}

/// The acceptance check: --view triangle-id of corpus meshes at 320×240 with an
/// explicit camera matches the CPU reference on ≥ 99.9% of pixels, and
/// --atomics 32 writes the same bytes as --atomics 64.
#[test]
fn triangle_id_images_match_cpu_reference_and_atomics_agree() {
    if gpu().is_none() {
        return;
    }
    let Some(files) = corpus() else { return };
    for f in files {
        let mesh = Mesh::load(f.to_str().unwrap()).unwrap();
        let (c, r) = mesh.bounding_sphere();
        let eye = c + glam::Vec3::new(1.5 * r, 0.8 * r, 2.2 * r);
        let eye_s = format!("{},{},{}", eye.x, eye.y, eye.z);
        let target_s = format!("{},{},{}", c.x, c.y, c.z);
        let stem = f.file_stem().unwrap().to_string_lossy().to_string();
        let mut bytes = Vec::new();
        for atomics in ["64", "32"] {
            let out = tmp(&format!("{stem}-{atomics}.png"));
            let o = rastertoy(&[
                "render",
                "--mesh",
                f.to_str().unwrap(),
                "--size",
                "320x240",
                "--view",
                "triangle-id",
                "--eye",
                &eye_s,
                "--target",
                &target_s,
                "--atomics",
                atomics,
                "-o",
                out.to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{}", stderr(&o));
            bytes.push(std::fs::read(&out).unwrap());
        }
        assert!(
            bytes[0] == bytes[1],
            "{stem}: --atomics 32 and 64 wrote different files"
        );
        let img = image::load_from_memory(&bytes[0]).unwrap().to_rgba8();
        let ids = ids_from_image(&img);
        // the CLI's camera: explicit eye and target, default near/far and fov
        let spec = rastertoy::CameraSpec {
            eye: Some(eye),
            target: Some(c),
            ..Default::default()
        };
        let cam = spec.resolve(&mesh, 320.0 / 240.0);
        let cpu = cpu_reference(&mesh, cam, (320, 240), Cull::None, Accumulate::MinKey).ids();
        let a = agreement(&ids, &cpu);
        eprintln!("{stem}: CLI triangle-id vs CPU reference {a:.5}");
        assert!(a >= 0.999, "{stem}: agreement {a}");
        assert!(covered(&ids) > 5000, "{stem}: too little covered");
    }
}

#[test]
fn frame_sequences_are_numbered() {
    if gpu().is_none() {
        return;
    }
    let pattern = tmp("seq-{frame}.png");
    let o = rastertoy(&[
        "render",
        "--size",
        "32x24",
        "--frames",
        "3",
        "-o",
        pattern.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for i in 0..3 {
        assert!(tmp(&format!("seq-{i:04}.png")).exists(), "frame {i} missing");
    }
}

#[test]
fn set_and_textures_from_the_command_line() {
    if gpu().is_none() {
        return;
    }
    let shader = tmp("param.wgsl");
    std::fs::write(&shader, "// @param level: f32 = 0.5 range(0, 1)\nfn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(params.level, sample_nearest(tex1, vec2<f32>(0.1, 0.1)).r, 0.0, 1.0); }\n").unwrap();
    let out = tmp("param.png");
    let s = shader.to_str().unwrap();
    let o = rastertoy(&[
        "render",
        s,
        "--size",
        "16x16",
        "--mesh",
        "builtin:cube",
        "--set",
        "level=1",
        "--tex1",
        "builtin:white",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let px = image::open(&out).unwrap().to_rgba8().get_pixel(8, 8).0;
    assert_eq!(&px[..2], &[255, 255], "--set and --tex1 did not arrive: {px:?}");
    for (args, msg) in [
        (vec!["--set", "levl=1"], "this shader has: level"),
        (vec!["--set", "level=2"], "outside range(0, 1)"),
        (vec!["--tex0", "/no/such.png"], "cannot load texture"),
    ] {
        let mut a = vec!["render", s, "--size", "8x8", "-o", out.to_str().unwrap()];
        a.extend(args);
        let o = rastertoy(&a);
        assert_eq!(o.status.code(), Some(1));
        assert!(stderr(&o).contains(msg), "{}", stderr(&o));
    }
}

/// Output files: a format rastertoy cannot write is refused before the existing file is
/// touched; a .jpg is written as JPEG; a missing folder is named; a failed write leaves
/// neither a partial file nor a temporary one.
#[test]
fn outputs_never_clobber_or_leave_partial_files() {
    let dir = tmp("outputs");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let keep = dir.join("keep.bmp");
    std::fs::write(&keep, "precious").unwrap();
    let o = rastertoy(&["render", "-o", keep.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("the output's extension says what to write: .png or .jpg"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "precious");
    // the window's --screenshot too, before any window opens
    let o = rastertoy(&["run", "--screenshot", keep.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("not .bmp"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "precious");
    let o = rastertoy(&["render", "-o", dir.join("no/such/folder/x.png").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
    if gpu().is_none() {
        return;
    }
    let jpg = dir.join("shot.jpg");
    std::fs::write(&jpg, "precious").unwrap();
    let o = rastertoy(&["render", "--size", "64x48", "-o", jpg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&jpg).expect("a JPEG");
    assert_eq!((img.width(), img.height()), (64, 48));
    // the name is a folder: the write fails, the folder stays, no temporary file is left
    let taken = dir.join("taken.png");
    std::fs::create_dir_all(taken.join("inside")).unwrap();
    let o = rastertoy(&["render", "--size", "64x48", "-o", taken.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(taken.join("inside").is_dir());
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

/// A shader that takes minutes (lavapipe compiles this private array for over 5
/// minutes) says it is still at it, and `--timeout` ends `render` with the stage named
/// and status 124.
#[test]
fn render_says_what_takes_long_and_times_out() {
    if gpu().is_none() {
        return;
    }
    let slow = tmp("slow-compile.wgsl");
    std::fs::write(
        &slow,
        "var<private> big: array<vec4<f32>, 1024>;\n\
         fn fragment(in: Fragment) -> vec4<f32> { big[u32(in.pixel.x)] = vec4<f32>(1.0); return big[u32(in.pixel.y)]; }\n",
    )
    .unwrap();
    let t0 = std::time::Instant::now();
    let o = rastertoy(&[
        "render",
        slow.to_str().unwrap(),
        "--size",
        "8x8",
        "--timeout",
        "6",
        "-o",
        tmp("slow.png").to_str().unwrap(),
    ]);
    let took = t0.elapsed();
    assert_eq!(o.status.code(), Some(124), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("still rendering frame 0"), "{e}");
    assert!(e.contains("--timeout 6 s ran out while rendering frame 0"), "{e}");
    // the 6 s, and the time to stop and say so, for this machine
    let limit = std::time::Duration::from_secs(6) + patient(std::time::Duration::from_secs(9));
    assert!(took < limit, "took {took:?}");
}

/// The built-ins' caps in --help are what renders: each largest N renders (meshes past
/// a binding in parts) and N + 1 is refused with the range.
#[test]
fn every_builtins_largest_size_renders_and_one_more_is_refused() {
    if gpu().is_none() {
        return;
    }
    let out = tmp("largest.png");
    for (name, max) in [("sphere", 4096), ("plane", 2048), ("torus", 2048), ("icosphere", 8)] {
        let mesh = format!("builtin:{name}:{max}");
        let o = rastertoy(&[
            "render",
            "--mesh",
            &mesh,
            "--size",
            "32x24",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{mesh}: {}", stderr(&o));
        let past = format!("builtin:{name}:{}", max + 1);
        let o = rastertoy(&[
            "render",
            "--mesh",
            &past,
            "--size",
            "32x24",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(1), "{past}: {}", stderr(&o));
        assert!(stderr(&o).contains(&format!("1..={max}")), "{past}: {}", stderr(&o));
    }
}

/// A closed stderr or stdout (`2>&1 | head -1`, a log collector that died) loses the
/// messages, never the work: the frames are written, and the run exits as it would.
#[test]
fn a_closed_stderr_or_stdout_never_stops_the_work() {
    let dir = tmp("closed-pipes");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // "made the folder …" is the first message, before any frame
    let pattern = dir.join("new-folder").join("f_####.png");
    let mut child = Command::new(env!("CARGO_BIN_EXE_rastertoy"))
        .args([
            "render",
            "--frames",
            "0-2",
            "--size",
            "32x24",
            "-o",
            pattern.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // the reader goes away at once
    drop(child.stderr.take());
    let status = child.wait().unwrap();
    assert!(status.success(), "{status}");
    for f in 0..3 {
        let p = dir.join("new-folder").join(format!("f_{f:04}.png"));
        assert!(p.is_file(), "{} was not written", p.display());
    }
    // stdout too: check prints its verdicts there
    let mut child = Command::new(env!("CARGO_BIN_EXE_rastertoy"))
        .args(["check", "playground/default.wgsl", "playground/zbuffer.wgsl"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
}

/// `-o -` with stdout closed (`>&-`) says so, and writes nothing, before any work.
#[test]
fn raw_frames_to_a_closed_stdout_are_refused() {
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "exec {} render --frames 3 -o - >&-",
            env!("CARGO_BIN_EXE_rastertoy")
        ))
        .output()
        .unwrap();
    let said = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{said}");
    assert!(said.contains("stdout is closed"), "{said}");
    assert!(!said.contains("wrote"), "{said}");
}

/// `--orbit DEG` turns the eye about the target by DEG a second: at time 1, 90 degrees
/// from 0,0,3 is 3,0,0. With `--light-space camera` the lights turn with it (the same
/// picture of the sphere from every side); with `world` they stay, so the sphere seen
/// from behind its lights is darker.
#[test]
fn orbit_turns_the_camera_and_world_lights_stay() {
    if gpu().is_none() {
        return;
    }
    let shot = |name: &str, args: &[&str]| {
        let out = tmp(name);
        let mut all = vec!["render", "--size", "96x72", "-o", out.to_str().unwrap()];
        all.extend_from_slice(args);
        let o = rastertoy(&all);
        assert!(o.status.success(), "{}", stderr(&o));
        image::open(&out).unwrap().to_rgba8()
    };
    let mean = |img: &image::RgbaImage| img.pixels().map(|p| p.0[0] as f64).sum::<f64>() / img.pixels().len() as f64;
    let turned = shot("orbit-turned.png", &["--eye", "0,0,3", "--orbit", "90", "--time", "1"]);
    let placed = shot("orbit-placed.png", &["--eye", "3,0,0"]);
    let off = turned
        .pixels()
        .zip(placed.pixels())
        .filter(|(a, b)| a.0.iter().zip(b.0).any(|(x, y)| x.abs_diff(y) > 2))
        .count();
    assert!(off < 20, "--orbit 90 at time 1 is not --eye 3,0,0: {off} pixels differ");
    // camera lights: the far side looks as the near side; world lights: darker from behind
    let front = shot("orbit-front.png", &["--eye", "0,0,3", "--light-space", "world"]);
    let back = shot(
        "orbit-back.png",
        &[
            "--eye",
            "0,0,3",
            "--orbit",
            "180",
            "--time",
            "1",
            "--light-space",
            "world",
        ],
    );
    let back_camera = shot(
        "orbit-back-camera.png",
        &["--eye", "0,0,3", "--orbit", "180", "--time", "1"],
    );
    let camera_front = shot("orbit-front-camera.png", &["--eye", "0,0,3"]);
    assert!(
        mean(&back) < 0.7 * mean(&front),
        "world lights: {} from behind, {} in front",
        mean(&back),
        mean(&front)
    );
    assert!(
        (mean(&back_camera) - mean(&camera_front)).abs() < 2.0,
        "camera lights: {} against {}",
        mean(&back_camera),
        mean(&camera_front)
    );
    let o = rastertoy(&["render", "--orbit", "inf", "-o", tmp("orbit-inf.png").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--orbit"), "{}", stderr(&o));
}
