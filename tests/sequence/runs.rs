//! Ranges, names, shards, resuming, interrupted and killed runs, GIF, APNG, video, raw
//! frames and posters.

use super::*;

#[test]
fn bad_ranges_are_clear_errors() {
    for (range, says) in [
        ("5-3", "goes down from 5 to 3"),
        ("1-10:0", "the step must be at least 1"),
        ("abc", "is not a frame number"),
        ("0", "renders nothing"),
    ] {
        let o = render_cmd("").frames(range).out("/tmp/never-written-####.png").run();
        assert_eq!(o.status.code(), Some(1), "{range}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{range}: {}", stderr(&o));
    }
}

#[test]
fn ranges_name_their_frames_and_shards_write_the_same_bytes() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh("shards");
    let shader = moving(&dir);
    for range in ["0-6", "3-20:4"] {
        let whole = dir.join(format!("whole-{range}"));
        let pattern = whole.join("f_####.png");
        let small = render_cmd(&shader).size("40x30").frames(range).fps("12");
        let o = small.clone().out(&pattern).run();
        assert!(o.status.success(), "{}", stderr(&o));
        let expected = files(&whole);
        let want: Vec<String> = rastertoy::sequence::parse_frames(range)
            .unwrap()
            .iter()
            .map(|f| format!("f_{f:04}.png"))
            .collect();
        assert_eq!(expected, want, "{range}");
        for n in 1..=4u32 {
            let sharded = dir.join(format!("shards-{range}-{n}"));
            let pattern = sharded.join("f_####.png");
            for m in 1..=n {
                let o = small
                    .clone()
                    .args(&["--shard", &format!("{m}/{n}")])
                    .out(&pattern)
                    .run();
                assert!(o.status.success(), "{}", stderr(&o));
                assert!(
                    stderr(&o).contains(&format!("shard {m}/{n} (from --shard): frames")),
                    "{}",
                    stderr(&o)
                );
            }
            assert_eq!(files(&sharded), expected, "{range} in {n} shards");
            for f in &expected {
                assert_eq!(
                    std::fs::read(whole.join(f)).unwrap(),
                    std::fs::read(sharded.join(f)).unwrap(),
                    "{f} of {range} in {n} shards"
                );
            }
        }
    }
    // a job array picks the shard: Slurm's task id from its minimum
    let slurm = dir.join("slurm");
    let o = render_cmd(&shader)
        .size("40x30")
        .frames("0-6")
        .fps("12")
        .out(slurm.join("f_####.png"))
        .env("SLURM_ARRAY_TASK_ID", "11")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .env("SLURM_ARRAY_TASK_MIN", "10")
        .run();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("shard 2/3 (from SLURM_ARRAY_TASK_ID=11"),
        "{}",
        stderr(&o)
    );
    assert_eq!(files(&slurm), ["f_0003.png", "f_0004.png"]);
    // a single image in an array task renders whole: the environment shards sequences only
    let single = dir.join("single.png");
    let o = render_cmd(&shader)
        .size("40x30")
        .out(&single)
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .env("JOB_COMPLETION_INDEX", "1")
        .run();
    assert!(o.status.success() && single.is_file(), "{}", stderr(&o));
    for f in files(&slurm) {
        assert_eq!(
            std::fs::read(slurm.join(&f)).unwrap(),
            std::fs::read(dir.join("whole-0-6").join(&f)).unwrap()
        );
    }
}

#[test]
fn a_killed_run_leaves_only_complete_frames_and_ctrl_c_stops_then_resumes() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh("killed");
    let shader = moving(&dir);
    let long = render_cmd(&shader).size("160x120").frames("0-399");
    let run = |out: &Path| {
        let mut c = long.clone().out(out.join("f_####.png")).command();
        c.stdout(Stdio::null()).stderr(Stdio::piped());
        c.spawn().unwrap()
    };
    // SIGKILL: nothing can be finished; what is there under a final name is whole
    let killed = dir.join("sigkill");
    std::fs::create_dir_all(&killed).unwrap();
    let mut child = run(&killed);
    wait_for_frames(&killed, 5, &mut child);
    child.kill().unwrap();
    child.wait().unwrap();
    let n = all_complete(&killed);
    assert!((5..400).contains(&n), "{n} frames");

    // Ctrl-C (SIGINT): stops after the frame in flight, says how far it got
    let stopped = dir.join("sigint");
    std::fs::create_dir_all(&stopped).unwrap();
    let mut child = run(&stopped);
    wait_for_frames(&stopped, 5, &mut child);
    // SAFETY: signals a child of this test
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    let said = stderr(&out);
    assert!(said.contains("stopped by Ctrl-C after frame"), "{said}");
    assert!(said.contains("--skip-existing resumes"), "{said}");
    let done = all_complete(&stopped);
    assert!(said.contains(&format!("wrote {done} of 400 frames")), "{done}: {said}");
    assert!(
        files(&stopped).iter().all(|f| !f.starts_with('.')),
        "no temporary files: {:?}",
        files(&stopped)
    );

    // --skip-existing renders the rest, and only the rest
    let o = long.args(&["--skip-existing"]).out(stopped.join("f_####.png")).run();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(&format!("skipping {done} frames that exist")),
        "{}",
        stderr(&o)
    );
    assert_eq!(all_complete(&stopped), 400);
}

#[test]
fn gif_apng_and_raw_frames_decode_back() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh("animations");
    let shader = moving(&dir);
    let gif = dir.join("a.gif");
    let o = twelve(&shader, gif.to_str().unwrap(), "0-11");
    assert!(stderr(&o).contains("12 frames in 1.00 s"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("the same picture"), "{}", stderr(&o));
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(std::fs::File::open(&gif).unwrap()).unwrap();
    assert_eq!((decoder.width(), decoder.height()), (48, 36));
    let mut delays = Vec::new();
    while let Some(f) = decoder.read_next_frame().unwrap() {
        assert_eq!((f.width, f.height), (48, 36));
        delays.push(f.delay);
    }
    // 1/12 s is 8⅓ hundredths: 8s and 9s that end each frame on its time, 1 s in all
    // (all 8s played 0.96 s)
    assert_eq!(delays.len(), 12);
    assert!(delays.iter().all(|d| *d == 8 || *d == 9), "{delays:?}");
    assert_eq!(delays.iter().map(|d| *d as u32).sum::<u32>(), 100, "{delays:?}");
    // a shader that does not move makes the same frame twelve times, and is told so
    let still = dir.join("still.wgsl");
    std::fs::write(
        &still,
        "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(in.uv, 0.5, 1.0); }\n",
    )
    .unwrap();
    let o = twelve(still.to_str().unwrap(), dir.join("still.gif").to_str().unwrap(), "0-11");
    assert!(
        stderr(&o).contains("its 12 frames are the same picture"),
        "{}",
        stderr(&o)
    );

    let apng = dir.join("a.apng");
    twelve(&shader, apng.to_str().unwrap(), "0-11");
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&apng).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let control = reader.info().animation_control.expect("an animated PNG");
    assert_eq!(control.num_frames, 12);
    assert_eq!((reader.info().width, reader.info().height), (48, 36));
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let mut decoded = Vec::new();
    for _ in 0..12 {
        let info = reader.next_frame(&mut buf).unwrap();
        decoded.push(buf[..info.buffer_size()].to_vec());
    }

    // raw RGBA on stdout: the same pixels as the PNG frames
    let raw = twelve(&shader, "-", "0-11");
    assert_eq!(raw.stdout.len(), 12 * 48 * 36 * 4);
    for (k, frame) in decoded.iter().enumerate() {
        assert_eq!(
            &raw.stdout[k * 48 * 36 * 4..(k + 1) * 48 * 36 * 4],
            &frame[..],
            "frame {k}"
        );
    }
    // a frame of the APNG is frame f of a PNG sequence
    let png5 = dir.join("five.png");
    twelve(&shader, png5.to_str().unwrap(), "5-5");
    assert_eq!(image::open(&png5).unwrap().to_rgba8().into_raw(), decoded[5]);
}

#[test]
fn video_goes_through_ffmpeg_and_says_so_without_it() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh("video");
    let shader = moving(&dir);
    let mp4 = dir.join("a.mp4");
    // without ffmpeg on PATH: refused before any work, with what to do instead
    let empty = dir.join("empty-path");
    std::fs::create_dir_all(&empty).unwrap();
    let o = render_cmd(&shader)
        .frames("0-5")
        .out(&mp4)
        .env("PATH", empty.to_str().unwrap())
        .run();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("needs ffmpeg") && stderr(&o).contains("frame_####.png"),
        "{}",
        stderr(&o)
    );
    assert!(!mp4.exists());
    if rastertoy::sequence::encode::find_ffmpeg().is_none() {
        skip("no ffmpeg on PATH: the .mp4 encode is not checked (it never fails CI)");
        return;
    }
    let o = render_cmd(&shader)
        .size("64x48")
        .frames("0-23")
        .fps("24")
        .out(&mp4)
        .run();
    assert!(o.status.success(), "{}", stderr(&o));
    let probe = Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(&mp4)
        .args(["-f", "null", "-"])
        .output();
    if let Ok(p) = probe {
        assert!(p.status.success(), "{}", String::from_utf8_lossy(&p.stderr));
    }
    assert!(std::fs::metadata(&mp4).unwrap().len() > 100);
}

#[test]
fn a_tiled_poster_equals_the_whole_render() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh("poster");
    let shader = moving(&dir);
    let cases: [&[&str]; 6] = [
        &["playground/default.wgsl"],
        &["playground/texture.wgsl"],
        &[&shader, "--mesh", "builtin:torus", "--view", "barycentric"],
        &[
            "playground/default.wgsl",
            "--mesh",
            "builtin:cube",
            "--eye",
            "1.5,1,1.6",
            "--view",
            "depth",
        ],
        &[
            "playground/default.wgsl",
            "--visibility",
            "painter",
            "--mesh",
            "builtin:cyclic",
        ],
        // one panel alone, with its own normals (// @panel-normals)
        &["playground/normals.wgsl", "--atomics", "32", "--panel", "angle"],
    ];
    for (k, args) in cases.iter().enumerate() {
        let whole = dir.join(format!("{k}-whole.png"));
        let tiled = dir.join(format!("{k}-tiled.png"));
        let poster = render_cmd("").size("203x141");
        let o = poster.clone().out(&whole).args(args).run();
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let o = poster.args(&["--tile-size", "64x50"]).out(&tiled).args(args).run();
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("in 4×3 tiles of at most 64×50"), "{}", stderr(&o));
        let (w, t) = (
            image::open(&whole).unwrap().to_rgba8(),
            image::open(&tiled).unwrap().to_rgba8(),
        );
        let differ = w.pixels().zip(t.pixels()).filter(|(a, b)| a != b).count();
        assert_eq!(
            differ, 0,
            "{args:?}: {differ} pixels differ between the whole and the tiled render"
        );
    }
    // a --tile-size past the adapter is clamped to the image before it is checked
    let tall = dir.join("tall.png");
    let o = render_cmd("")
        .size("96x5000")
        .args(&["--tile-size", "16384x4096"])
        .out(&tall)
        .run();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("in 1×2 tiles of at most 96×4096"), "{}", stderr(&o));
    // what cannot be tiled says why
    let o = render_cmd("")
        .size("203x141")
        .args(&["--tile-size", "64x50", "--raster", "hardware"])
        .out(dir.join("hw.png"))
        .run();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("larger than --tile-size 64x50, and the hardware path draws whole images only"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn an_8k_poster_of_spot_renders() {
    let Some(meshes) = corpus() else { return };
    if gpu().is_none() {
        return;
    }
    let Some(spot) = meshes.iter().find(|m| m.to_string_lossy().contains("spot")) else {
        skip("no spot mesh in the corpus");
        return;
    };
    let dir = fresh("8k");
    let out = dir.join("spot-8k.png");
    let o = render_cmd("")
        .args(&["--mesh", spot.to_str().unwrap()])
        .size("7680x4320")
        .out(&out)
        .run();
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&out).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (7680, 4320));
    // spot is in the middle, on the background
    assert_ne!(img.get_pixel(3840, 2160), img.get_pixel(10, 10));
}
