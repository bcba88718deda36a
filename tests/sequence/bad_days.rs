//! `render` on a bad day: job arrays with a step or gaps, more tasks than frames, an
//! encoder that stops taking frames, a stateful replay past its timeout, a file-size
//! limit, signals during a single image, names at the file system's limit, and frame
//! times that overflow.

use super::*;

/// `render` of the moving shader at 40×30, frames 0-6 at 12 fps, into `out`'s frames,
/// as a Slurm task with `env`.
fn slurm_task(shader: &str, out: &Path, env: &[(&str, &str)]) -> Output {
    let mut cmd = render_cmd(shader)
        .size("40x30")
        .frames("0-6")
        .fps("12")
        .out(out.join("f_####.png"));
    for (k, v) in env {
        cmd = cmd.env(k, v);
    }
    cmd.run()
}

#[test]
fn job_arrays_with_a_step_map_by_place_and_gaps_are_refused() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh("arrays");
    let shader = moving(&dir);
    // the whole run, to compare against
    let whole = dir.join("whole");
    let o = render_cmd(&shader)
        .size("40x30")
        .frames("0-6")
        .fps("12")
        .out(whole.join("f_####.png"))
        .run();
    assert!(o.status.success(), "{}", stderr(&o));
    // --array=0-6:2: ids 0, 2, 4, 6 are tasks 1 to 4 of 4, frames 0-1, 2-3, 4-5, 6
    let stepped = dir.join("stepped");
    for id in ["0", "2", "4", "6"] {
        let o = slurm_task(
            &shader,
            &stepped,
            &[
                ("SLURM_ARRAY_TASK_ID", id),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
                ("SLURM_ARRAY_TASK_MIN", "0"),
                ("SLURM_ARRAY_TASK_MAX", "6"),
                ("SLURM_ARRAY_TASK_STEP", "2"),
            ],
        );
        assert!(o.status.success(), "id {id}: {}", stderr(&o));
    }
    assert_eq!(files(&stepped), files(&whole), "every frame once");
    for f in files(&whole) {
        assert_eq!(
            std::fs::read(stepped.join(&f)).unwrap(),
            std::fs::read(whole.join(&f)).unwrap(),
            "{f}"
        );
    }
    // --array=0,1,3,4: refused in every task, with what to do
    let gaps = dir.join("gaps");
    let o = slurm_task(
        &shader,
        &gaps,
        &[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "4"),
            ("SLURM_ARRAY_TASK_STEP", "1"),
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("have gaps") && stderr(&o).contains("--shard"),
        "{}",
        stderr(&o)
    );
    // ten tasks for seven frames: the tasks with none fail, not pass as done
    let o = slurm_task(
        &shader,
        &dir.join("too-many"),
        &[("SLURM_ARRAY_TASK_ID", "9"), ("SLURM_ARRAY_TASK_COUNT", "10")],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("selects no frames"), "{}", stderr(&o));
    // 2^32 + 1 tasks
    let o = slurm_task(
        &shader,
        &dir.join("huge"),
        &[("SLURM_ARRAY_TASK_ID", "0"), ("SLURM_ARRAY_TASK_COUNT", "4294967297")],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("4294967297"), "{}", stderr(&o));
}

/// An encoder that stops taking frames: --timeout names it, and ends it and the run
/// without leaving the video's temporary file.
#[test]
fn a_stuck_encoder_is_named_ended_and_cleaned_up() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh("stuck-encoder");
    let shader = moving(&dir);
    // an ffmpeg that never reads its input, and says who it is
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let pid_file = dir.join("ffmpeg.pid");
    let ffmpeg = bin.join("ffmpeg");
    std::fs::write(
        &ffmpeg,
        format!("#!/bin/sh\necho $$ > {}\nexec sleep 600\n", pid_file.display()),
    )
    .unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&ffmpeg, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let o = render_cmd(&shader)
        .size("320x240")
        .frames("0-299")
        .out(out.join("a.mp4"))
        .args(&["--timeout", "3"])
        .env("PATH", &path)
        .run();
    let said = stderr(&o);
    assert_eq!(o.status.code(), Some(124), "{said}");
    assert!(said.contains("waiting for ffmpeg to take frame"), "{said}");
    assert_eq!(files(&out), Vec::<String>::new(), "left behind");
    let pid: i32 = std::fs::read_to_string(&pid_file).unwrap().trim().parse().unwrap();
    // killed: gone, or a zombie its new parent has not reaped yet (state Z)
    let running = || {
        std::fs::read_to_string(format!("/proc/{pid}/stat"))
            .ok()
            .and_then(|s| s.rsplit(')').next().map(|r| r.trim().to_string()))
            .is_some_and(|r| !r.starts_with('Z'))
    };
    let deadline = std::time::Instant::now() + patient(std::time::Duration::from_secs(5));
    while running() && std::time::Instant::now() < deadline {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(!running(), "ffmpeg ({pid}) was left running");
}

/// A stateful shader's replay counts against --timeout as one stage: frame 100 000 of
/// life is refused after its first frames, with the time it would take, instead of
/// running for hours.
#[test]
fn a_replay_past_its_timeout_is_refused_early() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh("replay-timeout");
    let t = std::time::Instant::now();
    let o = render_cmd("playground/life.wgsl")
        .size("64x48")
        .frames("100000-100000")
        .args(&["--timeout", "5"])
        .out(dir.join("f.png"))
        .run();
    let said = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{said}");
    assert!(
        said.contains("would take about") && said.contains("--timeout"),
        "{said}"
    );
    // it said so after a few frames, far before the 5 s stage ran out
    assert!(t.elapsed() < std::time::Duration::from_secs(60), "{:?}", t.elapsed());
    assert_eq!(files(&dir), Vec::<String>::new());
}

/// A file past `ulimit -f`: an error of the write, not SIGXFSZ's silent death, and no
/// temporary file left.
#[test]
fn a_file_size_limit_is_an_error_and_leaves_nothing() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh("ulimit-f");
    let shader = moving(&dir);
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -f 2 && exec {} render {shader} --size 512x512 -o {}",
            env!("CARGO_BIN_EXE_rastertoy"),
            dir.join("big.png").display()
        ))
        .output()
        .unwrap();
    let said = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{said}");
    assert!(
        said.contains("big.png") && said.to_lowercase().contains("too large"),
        "{said}"
    );
    assert_eq!(files(&dir), ["moving.wgsl"], "left behind");
}

/// SIGTERM during a single image, or during a poster in pieces, leaves no temporary file.
#[test]
fn signals_during_one_image_or_a_poster_leave_no_temporary_file() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh("signals");
    for (name, size, tile) in [
        ("one.png", "1024x768", None),
        ("poster.png", "2048x2048", Some("256x256")),
    ] {
        let mut cmd = render_cmd("playground/default.wgsl").size(size).out(dir.join(name));
        if let Some(t) = tile {
            cmd = cmd.args(&["--tile-size", t]);
        }
        let child = cmd
            .command()
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(700));
        // SAFETY: signals a child of this test
        unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
        let out = child.wait_with_output().unwrap();
        let left: Vec<String> = files(&dir).into_iter().filter(|f| f.starts_with('.')).collect();
        assert!(left.is_empty(), "{name}: {left:?} left ({})", stderr(&out));
        // either it finished its one frame, or it stopped and said so
        let code = out.status.code();
        assert!(
            code == Some(0) || code == Some(143),
            "{name}: {code:?} {}",
            stderr(&out)
        );
        if code == Some(143) {
            assert!(!dir.join(name).exists(), "{name}: a stopped run wrote its file");
        }
    }
}

/// A 250-byte file name renders (the temporary name is short); a 300-byte one is refused
/// before any work.
#[test]
fn names_at_the_file_systems_limit() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh("long-names");
    let long = format!("{}.png", "n".repeat(246));
    let o = render_cmd("").size("32x24").out(dir.join(&long)).run();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join(&long).is_file());
    let longer = format!("{}.png", "n".repeat(296));
    let o = render_cmd("").size("32x24").out(dir.join(&longer)).run();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("at most 255"), "{}", stderr(&o));
}

#[test]
fn frame_times_that_overflow_are_refused() {
    let o = render_cmd("")
        .frames("4-4")
        .fps("1e-38")
        .out("/tmp/never-written.png")
        .run();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("shader time inf"), "{}", stderr(&o));
}
