//! Property tests on generated inputs, on stable Rust with a seeded generator (no
//! nightly fuzzer): the OBJ loader, the shader surface (`// @param`, `// @panels`,
//! `#include`, the diagnostics' mapping back into the user's files) and geometry through
//! the GPU against the CPU reference. Each runs a few thousand cases in `cargo test`;
//! `cargo test --release --test fuzz -- --ignored` runs 100 000 of each (the long run),
//! and a failure prints the seed of its case.

mod common;

use std::path::PathBuf;

/// xorshift64*: small, seeded, the same everywhere.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
    fn float(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (self.next() >> 40) as f32 / (1u64 << 24) as f32 * (hi - lo)
    }
}

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Deletes, duplicates, swaps or inserts a few pieces of `text`.
fn mutate(rng: &mut Rng, text: &str, pieces: &[&str]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(s.len() + 1);
        match rng.below(5) {
            0 if !s.is_empty() => {
                let end = (at + 1 + rng.below(12)).min(s.len());
                s.drain(at.min(end)..end);
            }
            1 => {
                let p: Vec<char> = rng.pick(pieces).chars().collect();
                s.splice(at..at, p);
            }
            2 if !s.is_empty() => {
                let from = rng.below(s.len());
                let piece: Vec<char> = s[from..(from + 1 + rng.below(20)).min(s.len())].to_vec();
                s.splice(at..at, piece);
            }
            3 => s.truncate(at),
            _ => {
                let c = *rng.pick(&[
                    '{', '}', '(', ')', ';', ',', '<', '>', '"', '/', '*', '\n', '0', '.', 'é', '\t',
                ]);
                let at = at.min(s.len());
                s.insert(at, c);
            }
        }
    }
    s.into_iter().collect()
}

const OBJ_PIECES: &[&str] = &[
    "v 0 0 0\n",
    "v 1e30 -1e30 nan\n",
    "v inf 0 0\n",
    "vt 0.5 0.5\n",
    "vn 0 0 1\n",
    "f 1 2 3\n",
    "f 1/1/1 2/2/2 3/3/3\n",
    "f 1//1 2//1 3//1 4//1\n",
    "f -1 -2 -3\n",
    "f 0 1 2\n",
    "f 4294967295 1 2\n",
    "f 1 2\n",
    "f\n",
    "o part\n",
    "g group\n",
    "usemtl m\n",
    "mtllib x.mtl\n",
    "# note\n",
    "v 1 2 3 0.5 0.5 0.5\n",
    "s off\n",
    "l 1 2\n",
    "p 1\n",
    "\\\n",
    " ",
    "/",
    "-",
    "999999999999999999999",
];

const OBJ_SEED: &str = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n\
f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\nf 1 2 3 4\n";

/// The OBJ loader never panics; a mesh it gives has every index in range, and never
/// more triangles than the pre-check that guards memory counted.
fn obj_cases(cases: u64) {
    let mut loaded = 0u64;
    for seed in 0..cases {
        let mut rng = Rng::new(seed);
        let text = mutate(&mut rng, OBJ_SEED, OBJ_PIECES);
        let result = std::panic::catch_unwind(|| rastertoy::scene::obj::load_obj_bytes("fuzz.obj", text.as_bytes()));
        let Ok(result) = result else {
            panic!("seed {seed}: the OBJ loader panicked on {text:?}")
        };
        if let Ok(m) = result {
            loaded += 1;
            let n = m.positions.len() as u32;
            assert!(
                m.indices.iter().flatten().all(|&i| i < n),
                "seed {seed}: an index out of range in {text:?}"
            );
            assert_eq!(m.normals.len(), m.positions.len(), "seed {seed}");
            assert_eq!(m.uvs.len(), m.positions.len(), "seed {seed}");
            let counted = rastertoy::scene::obj::count_triangles(text.as_bytes());
            assert!(
                m.triangle_count() as u64 <= counted,
                "seed {seed}: {} triangles, {counted} counted, in {text:?}",
                m.triangle_count()
            );
        }
    }
    eprintln!("OBJ fuzz: {cases} files, {loaded} loaded, the rest refused");
    assert!(
        loaded > cases / 20 && loaded < cases,
        "the cases do not exercise both outcomes"
    );
}

#[test]
fn obj_loader() {
    obj_cases(3000);
}

#[test]
#[ignore]
fn obj_loader_long_run() {
    obj_cases(100_000);
}

const SHADER_PIECES: &[&str] = &[
    "// @param k: f32 = 1.0 range(0, 2)\n",
    "// @param v: vec3f = vec3(1, 2\n",
    "// @param : u32\n",
    "// @param x: f64 = 1\n",
    "// @panels a | b\n",
    "// @panels | |\n",
    "// @panels a|b|c|d|e|f|g|h|i\n",
    "#include \"inc-a.wgsl\"\n",
    "#include \"inc-cycle.wgsl\"\n",
    "#include \"missing.wgsl\"\n",
    "#include \"\n",
    "#include \"/dev/null\"\n",
    "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n",
    "fn max(a: f32, b: f32) -> f32 { return a; }\n",
    "@fragment ",
    "enable f16;\n",
    "diagnostic(off, derivative_uniformity);\n",
    "/* ",
    "*/",
    "params.k",
    "globals.panel",
    "Material(",
    "fn rt_x() {}\n",
    "struct S { a: f32 }\n",
    "\u{0}",
];

/// Every diagnostic points into a file that exists in the composition (the user's, or
/// plainly ours), at a line that file has.
fn check_diagnostics(seed: u64, text: &str, diagnostics: &[rastertoy::Diagnostic]) {
    for d in diagnostics {
        assert!(d.start.line >= 1 && d.start.column >= 1, "seed {seed}: {d:?}");
        let ours = d.file.starts_with('<');
        if !ours {
            let file_text = if d.file.ends_with("fuzz.wgsl") {
                text.to_string()
            } else {
                std::fs::read_to_string(&d.file).unwrap_or_default()
            };
            let lines = file_text.split('\n').count().max(1);
            assert!(
                d.start.line <= lines,
                "seed {seed}: line {} of {} in {}: {}",
                d.start.line,
                lines,
                d.file,
                d.message
            );
        }
        let _ = d.render();
    }
}

fn shader_cases(cases: u64) {
    std::fs::write(tmp("inc-a.wgsl"), "fn helper(x: f32) -> f32 { return x * 2.0; }\n").unwrap();
    std::fs::write(tmp("inc-cycle.wgsl"), "#include \"inc-cycle.wgsl\"\nfn c() {}\n").unwrap();
    let seeds: Vec<String> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/playground"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "wgsl"))
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    let name = tmp("fuzz.wgsl").to_string_lossy().into_owned();
    let mut accepted = 0u64;
    for seed in 0..cases {
        let mut rng = Rng::new(seed);
        let text = mutate(
            &mut rng,
            rng_pick_string(&mut Rng::new(seed ^ 77), &seeds),
            SHADER_PIECES,
        );
        let user = rastertoy::UserShader::new(name.clone(), text.clone());
        let result = std::panic::catch_unwind(|| rastertoy::compose(&user, naga::valid::Capabilities::default()));
        match result {
            Err(_) => panic!("seed {seed}: compose panicked on {text:?}"),
            Ok(Err(d)) => check_diagnostics(seed, &text, &d),
            Ok(Ok(m)) => {
                accepted += 1;
                check_diagnostics(seed, &text, &m.warnings);
                // any byte of the composed module maps into one of its files, within it
                let c = &m.composition;
                for _ in 0..16 {
                    let at = rng.below(c.source.len() + 1);
                    if let Some((f, off)) = c.locate(at) {
                        assert!(
                            off <= f.text.len(),
                            "seed {seed}: offset {at} maps to {off} past {}",
                            f.name
                        );
                    }
                }
            }
        }
    }
    report_shader_cases(cases, accepted);
}

fn report_shader_cases(cases: u64, accepted: u64) {
    eprintln!("shader fuzz: {cases} sources, {accepted} accepted, the rest refused with located errors");
    assert!(
        accepted > cases / 20 && accepted < cases,
        "the cases do not exercise both outcomes"
    );
}

fn rng_pick_string<'a>(rng: &mut Rng, items: &'a [String]) -> &'a str {
    rng.pick(items).as_str()
}

#[test]
fn shader_surface() {
    shader_cases(3000);
}

#[test]
#[ignore]
fn shader_surface_long_run() {
    shader_cases(100_000);
}

/// Random triangles that cross the near plane, reach past the guard band (32× the
/// view) or have huge coordinates, through the GPU and the CPU reference of the same
/// rules: the same owner on every pixel, and no hang.
fn geometry_cases(cases: u64) {
    use common::*;
    use rastertoy::raster::cpu::Accumulate;
    use rastertoy::{Cull, DrawOptions, View};
    let Some(gpu) = gpu() else { return };
    let module = default_shader();
    let size = (48u32, 36u32);
    let mut differing = 0usize;
    let mut pixels = 0usize;
    let mut session = None;
    let mut covered_pixels = 0usize;
    for seed in 0..cases {
        let mut rng = Rng::new(seed);
        let mut positions = Vec::new();
        let mut indices = Vec::new();
        for t in 0..1 + rng.below(6) {
            for _ in 0..3 {
                let scale = *rng.pick(&[1.0f32, 1.0, 3.0, 40.0, 1e4, 1e7]);
                // z around the eye (at +3): some vertices behind it or on the near plane
                let choices = [rng.float(-2.0, 2.0), rng.float(2.0, 3.5), 2.9, 3.0];
                let z = *rng.pick(&choices);
                let (x, y) = (rng.float(-1.0, 1.0) * scale, rng.float(-1.0, 1.0) * scale);
                positions.push(glam::Vec3::new(x, y, z));
            }
            indices.push([3 * t as u32, 3 * t as u32 + 1, 3 * t as u32 + 2]);
        }
        let mesh = mesh_from(positions, indices);
        let cam = camera(glam::Vec3::new(0.0, 0.0, 3.0), glam::Vec3::ZERO, 0.1, 20.0);
        let opts = DrawOptions {
            view: View::TriangleId,
            ..Default::default()
        };
        // one session, a new mesh a case
        let s = session.get_or_insert_with(|| common::session(&gpu, gpu.has_atomics64, &mesh, &module, size, false));
        s.renderer.set_mesh(&mesh).unwrap();
        s.renderer
            .render(&rastertoy::frame_for(&mesh, cam, 0.0), &opts)
            .unwrap();
        let got = ids_from_image(&s.renderer.read_rgba().unwrap());
        let want = cpu_reference(&mesh, cam, size, Cull::None, Accumulate::MinKey).ids();
        let (n, first) = differences(&got, &want);
        if n > 0 {
            eprintln!("seed {seed}: {n} pixels differ, first {first:?}");
        }
        differing += n;
        pixels += got.len();
        covered_pixels += covered(&want);
    }
    eprintln!("geometry fuzz: {cases} scenes, {covered_pixels} of {pixels} pixels covered, {differing} differ");
    assert!(
        covered_pixels * 10 > pixels,
        "the scenes cover too little to test anything"
    );
    assert_eq!(differing, 0, "the GPU and the CPU reference disagree");
}

#[test]
fn geometry_against_the_reference() {
    geometry_cases(400);
}

#[test]
#[ignore]
fn geometry_long_run() {
    geometry_cases(20_000);
}
