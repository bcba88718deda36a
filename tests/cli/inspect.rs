//! `rastertoy inspect`: the pixel history on the cyclic triangles (the z-buffer keeps the
//! nearer, the painter's order shows why it fails), the values of a shader against the
//! uv view, a loop's first and last values and count, an include file's name, GLSL, and
//! the errors.

use super::*;
use serde_json::Value;

fn inspect(args: &[&str]) -> (Output, Value) {
    let mut all = vec!["inspect", "--json"];
    all.extend_from_slice(args);
    let o = rastertoy(&all);
    let v = serde_json::from_slice(&o.stdout).unwrap_or(Value::Null);
    (o, v)
}

fn ids_view(shader: &str, visibility: &str, name: &str) -> Vec<Option<u32>> {
    let out = tmp(name);
    let o = rastertoy(&[
        "render",
        shader,
        "--size",
        "160x120",
        "--visibility",
        visibility,
        "--view",
        "triangle-id",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    ids_from_image(&image::open(&out).unwrap().to_rgba8())
}

/// The first of `v`'s values that `pred` takes (`what` names it when there is none).
fn value_where<'a>(v: &'a Value, what: &str, pred: impl Fn(&Value) -> bool) -> &'a Value {
    v["values"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| pred(x))
        .unwrap_or_else(|| panic!("no value {what} in {v:#}"))
}

/// The value named `name` of fragment() in `v`'s values.
fn value<'a>(v: &'a Value, name: &str) -> &'a Value {
    value_where(v, name, |x| x["name"] == name && x["stage"] == "fragment")
}

/// At a pixel where the painter and the z-buffer show different triangles of the cyclic
/// three, the history lists both with their depths; the z-buffer's visible one is the
/// nearer, and the painter paints the other last (so it shows the farther one).
#[test]
fn history_of_the_cyclic_overlap() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh_dir("cli", "inspect-cyclic");
    let shader = dir.join("cyclic.wgsl");
    std::fs::write(
        &shader,
        "// rastertoy: --mesh builtin:cyclic --eye 0,0,5.5 --target 0,0,0\n\
         fn fragment(in: Fragment) -> vec4<f32> { return in.color; }\n",
    )
    .unwrap();
    let shader = shader.to_str().unwrap();
    let z = ids_view(shader, "zbuffer", "cyclic-z.png");
    let p = ids_view(shader, "painter", "cyclic-p.png");
    let at = (0..z.len())
        .find(|&i| z[i].is_some() && p[i].is_some() && z[i] != p[i])
        .expect("the painter and the z-buffer agree everywhere");
    let pixel = format!("{},{}", at % 160, at / 160);
    for (visibility, shown) in [("zbuffer", z[at].unwrap()), ("painter", p[at].unwrap())] {
        let (o, v) = inspect(&[
            shader,
            "--size",
            "160x120",
            "--pixel",
            &pixel,
            "--visibility",
            visibility,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let t = v["triangles"].as_array().unwrap();
        assert!(t.len() >= 2, "{visibility} at {pixel}: {v:#}");
        let visible: Vec<&Value> = t.iter().filter(|f| f["visible"] == true).collect();
        assert_eq!(visible.len(), 1, "{v:#}");
        assert_eq!(
            visible[0]["id"], shown,
            "{visibility}: the visible one is the one the picture shows"
        );
        let depth = |f: &Value| f["depth"].as_f64().unwrap();
        let nearest = t.iter().map(depth).fold(f64::INFINITY, f64::min);
        let last_painted = t.iter().max_by_key(|f| f["order"].as_u64().unwrap()).unwrap();
        match visibility {
            "zbuffer" => {
                assert_eq!(depth(visible[0]), nearest, "the z-buffer keeps the nearest: {v:#}");
                assert_ne!(
                    last_painted["id"], visible[0]["id"],
                    "the painter would paint another last"
                );
            }
            _ => {
                assert_eq!(
                    last_painted["id"], visible[0]["id"],
                    "the painter shows its last: {v:#}"
                );
                assert!(depth(visible[0]) > nearest, "and it is not the nearest: {v:#}");
            }
        }
        // the colour is the pixel's, in 0..1
        let c = v["color"].as_array().unwrap();
        assert_eq!(c.len(), 4);
        assert!(c.iter().all(|x| (0.0..=1.0).contains(&x.as_f64().unwrap())));
    }
    // the text names the nearer and the painter's mistake
    let o = rastertoy(&["inspect", shader, "--size", "160x120", "--pixel", &pixel]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("visible: the nearest"), "{text}");
    assert!(text.contains("the painter's algorithm would paint triangle"), "{text}");
}

/// `let a = in.uv.x * 2.0;` is twice the pixel's interpolated u, which --view uv shows;
/// a loop gives its first and last values and its count; a value in an included file
/// names that file.
#[test]
fn values_of_the_users_shader() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh_dir("cli", "inspect-values");
    std::fs::write(
        dir.join("twice.wgsl"),
        "fn twice(x: f32) -> f32 {\n    let doubled = x * 2.0;\n    return doubled;\n}\n",
    )
    .unwrap();
    let shader = dir.join("values.wgsl");
    std::fs::write(
        &shader,
        "// rastertoy: --mesh builtin:plane\n\
         #include \"twice.wgsl\"\n\
         fn fragment(in: Fragment) -> vec4<f32> {\n    \
             let a = in.uv.x * 2.0;\n    \
             var sum = 0.0;\n    \
             for (var i = 0; i < 5; i++) {\n        \
                 let step = f32(i) * 0.5;\n        \
                 sum += step;\n    \
             }\n    \
             let b = twice(in.uv.y);\n    \
             if a > 100.0 {\n        \
                 let never = 1.0;\n        \
                 return vec4<f32>(never);\n    \
             }\n    \
             return vec4<f32>(a * 0.5, b * 0.5, sum / 10.0, 1.0);\n\
         }\n",
    )
    .unwrap();
    let s = shader.to_str().unwrap();
    let uv = tmp("inspect-uv.png");
    let o = rastertoy(&[
        "render",
        s,
        "--size",
        "64x48",
        "--view",
        "uv",
        "-o",
        uv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let uv = image::open(&uv).unwrap().to_rgba8();
    for (x, y) in [(26u32, 26u32), (40, 22)] {
        let (o, v) = inspect(&[s, "--size", "64x48", "--pixel", &format!("{x},{y}")]);
        assert!(o.status.success(), "{}", stderr(&o));
        let a = value(&v, "a");
        let u = uv.get_pixel(x, y)[0] as f64 / 255.0;
        let got = a["value"].as_f64().unwrap();
        assert!((got / 2.0 - u).abs() <= 1.0 / 255.0, "a = {got} at ({x}, {y}), u = {u}");
        assert_eq!((a["line"].as_u64(), a["column"].as_u64()), (Some(4), Some(9)), "{a}");
        assert!(a["file"].as_str().unwrap().ends_with("values.wgsl"));
        // the loop: 5 iterations, i·0.5 from 0 to 2, the sum 0 … 5
        let step = value(&v, "step");
        assert_eq!(
            (step["count"].as_u64(), step["first"].as_f64(), step["value"].as_f64()),
            (Some(5), Some(0.0), Some(2.0))
        );
        let sums: Vec<&Value> = v["values"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|x| x["name"] == "sum")
            .collect();
        let in_loop = sums.iter().find(|x| x["line"] == 8).expect("sum += step");
        assert_eq!(
            (in_loop["count"].as_u64(), in_loop["value"].as_f64()),
            (Some(5), Some(5.0))
        );
        // the include's values name its file; the branch not taken records nothing
        let doubled = value(&v, "doubled");
        assert!(doubled["file"].as_str().unwrap().ends_with("twice.wgsl"), "{doubled}");
        assert_eq!(doubled["line"], 2);
        let b = value(&v, "b")["value"].as_f64().unwrap();
        assert_eq!(doubled["value"].as_f64().unwrap(), b);
        assert!(
            v["values"].as_array().unwrap().iter().all(|x| x["name"] != "never"),
            "{v:#}"
        );
        // and the returned colour is the pixel's
        let ret = value_where(&v, "fragment()'s return", |x| {
            x["name"] == "return" && x["function"] == "fragment"
        });
        let c = v["color"].as_array().unwrap();
        for k in 0..3 {
            let r = ret["value"][k].as_f64().unwrap();
            assert!((r - c[k].as_f64().unwrap()).abs() <= 1.0 / 255.0, "{ret} vs {c:?}");
        }
    }
    // the vertices of the pixel's triangle: default_vertex is rastertoy's, and a user's
    // vertex() gives its values for each of the three
    let with_vertex = dir.join("vertex.wgsl");
    std::fs::write(
        &with_vertex,
        "// rastertoy: --mesh builtin:plane\n\
         fn vertex(in: VertexInput) -> VertexOutput {\n    \
             let lifted = in.position + vec3<f32>(0.0, 0.1, 0.0);\n    \
             var o = default_vertex(in);\n    \
             o.world_position = lifted;\n    \
             return o;\n\
         }\n\
         fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n",
    )
    .unwrap();
    let (o, v) = inspect(&[with_vertex.to_str().unwrap(), "--size", "64x48", "--pixel", "32,24"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lifted: Vec<&Value> = v["values"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|x| x["name"] == "lifted")
        .collect();
    assert_eq!(lifted.len(), 3, "one a vertex: {v:#}");
    let vertices: Vec<u64> = lifted.iter().map(|x| x["vertex"].as_u64().unwrap()).collect();
    assert_eq!(vertices, [0, 1, 2]);
    assert!(
        lifted
            .iter()
            .all(|x| (x["value"][1].as_f64().unwrap() - 0.1).abs() < 1e-6),
        "{lifted:?}"
    );
}

/// A background pixel lists no triangle and no values; a shader error, a pixel outside
/// the picture and a bad --pixel are errors, with JSON for --json.
#[test]
fn inspect_errors_and_the_background() {
    if gpu().is_none() {
        return;
    }
    let (o, v) = inspect(&["--size", "64x48", "--pixel", "0,0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(v["triangles"].as_array().map(Vec::len), Some(0), "{v:#}");
    assert_eq!(v["values"].as_array().map(Vec::len), Some(0), "{v:#}");
    let dir = fresh_dir("cli", "inspect-errors");
    let bad = dir.join("bad.wgsl");
    std::fs::write(
        &bad,
        "fn fragment(in: Fragment) -> vec4<f32> {\n    return vec4<f32>(nope);\n}\n",
    )
    .unwrap();
    let (o, v) = inspect(&[bad.to_str().unwrap(), "--pixel", "1,1"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("nope"), "{}", stderr(&o));
    assert_eq!(v["errors"][0]["line"], 2, "{v:#}");
    let (o, v) = inspect(&["--size", "64x48", "--pixel", "64,0"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("outside the 64×48 picture"), "{}", stderr(&o));
    assert!(v["errors"].is_array());
    // the hardware path keeps no visibility buffer: no history, no triangle, and no
    // values of a triangle that is not the pixel's (it once read stale keys)
    let (o, v) = inspect(&["--size", "64x48", "--pixel", "32,24", "--raster", "hardware"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(v["note"].as_str().unwrap().contains("hardware path"), "{v:#}");
    assert_eq!(v["triangles"].as_array().map(Vec::len), Some(0), "{v:#}");
    assert!(
        v["values"].as_array().unwrap().iter().all(|x| x["stage"] != "fragment"),
        "{v:#}"
    );
    let o = rastertoy(&["inspect", "--pixel", "12"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("give X,Y"), "{}", stderr(&o));
}

/// GLSL gives its values at the GLSL's lines: a file in the notes' style, and a Shadertoy
/// folder whose Common's function names common.frag.
#[test]
fn values_of_glsl_shaders() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh_dir("cli", "inspect-glsl");
    let notes = dir.join("notes.frag");
    std::fs::write(
        &notes,
        "// rastertoy: --mesh builtin:plane\n\
         varying vec2 uv;\n\
         void main()\n\
         {\n    \
             float a = uv.x * 2.0;\n    \
             gl_FragColor = vec4(a * 0.5, 0.0, 0.0, 1.0);\n\
         }\n",
    )
    .unwrap();
    let (o, v) = inspect(&[notes.to_str().unwrap(), "--size", "64x48", "--pixel", "32,24"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let a = value(&v, "a");
    assert_eq!(
        (a["line"].as_u64(), a["file"].as_str()),
        (Some(5), notes.to_str()),
        "{a}"
    );
    let u = a["value"].as_f64().unwrap() / 2.0;
    let red = v["color"][0].as_f64().unwrap();
    assert!((u - red).abs() <= 1.0 / 255.0, "a/2 = {u}, the pixel's red {red}");
    // a Shadertoy folder: Common's luma() and the image pass's loop
    let folder = dir.join("toy");
    std::fs::create_dir_all(&folder).unwrap();
    std::fs::write(
        folder.join("common.frag"),
        "float luma(vec3 c) {\n    return dot(c, vec3(0.3, 0.6, 0.1));\n}\n",
    )
    .unwrap();
    std::fs::write(
        folder.join("image.frag"),
        "void mainImage(out vec4 fragColor, in vec2 fragCoord)\n\
         {\n    \
             float total = 0.0;\n    \
             for (int i = 0; i < 4; i++) {\n        \
                 total += float(i);\n    \
             }\n    \
             float l = luma(vec3(fragCoord / iResolution.xy, 0.5));\n    \
             fragColor = vec4(vec3(l), total / 6.0);\n\
         }\n",
    )
    .unwrap();
    let (o, v) = inspect(&[folder.to_str().unwrap(), "--size", "64x48", "--pixel", "16,12"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let in_image = |name: &str, line: u64| {
        value_where(&v, &format!("{name} at line {line}"), |x| {
            x["name"] == name && x["line"] == line && x["stage"] == "image"
        })
        .clone()
    };
    let total = in_image("total", 5);
    assert_eq!(
        (total["count"].as_u64(), total["value"].as_f64()),
        (Some(4), Some(6.0)),
        "{total}"
    );
    assert!(total["file"].as_str().unwrap().ends_with("image.frag"));
    let coord = in_image("fragCoord", 1);
    // Shadertoy's fragCoord: y up
    assert_eq!(coord["value"], serde_json::json!([16.5, 35.5]), "{coord}");
    let ret = in_image("return", 2);
    assert!(ret["file"].as_str().unwrap().ends_with("common.frag"), "{ret}");
    assert_eq!(ret["function"], "luma");
}

/// view_independence.wgsl, as its text says: with the lights fixed in the world, a facet's
/// `diffuse` is the same from every eye and its `specular` is not; with the lights beside
/// the camera, `diffuse` changes with the eye too.
#[test]
fn diffuse_does_not_depend_on_the_eye() {
    let shader = "playground/view_independence.wgsl";
    // the last value of a fragment() variable at its last line (the loop over the lights)
    let last = |v: &Value, name: &str| -> Vec<f64> {
        let x = v["values"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|x| x["name"] == name && x["stage"] == "fragment")
            .max_by_key(|x| x["line"].as_u64())
            .unwrap_or_else(|| panic!("no {name} in {v:#}"));
        x["value"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_f64().unwrap())
            .collect()
    };
    let (o, start) = inspect(&[shader, "--pixel", "430,250"]);
    if common::gpu().is_none() {
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        start["triangles"][0]["id"], 95,
        "the pixel shows another facet: {start:#}"
    );
    let (d0, s0) = (last(&start, "diffuse"), last(&start, "specular"));
    assert!(s0[0] > 0.5, "no highlight on facet 95 from the starting eye: {s0:?}");
    let at = |space: &str, eye: &str| {
        let args = [shader, "--panel", "diffuse", "--light-space", space, "--eye", eye];
        let mut all = args.to_vec();
        all.extend(["--target", "0.5193,0.6401,0.5419", "--pixel", "400,300"]);
        let (o, v) = inspect(&all);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(v["triangles"][0]["id"], 95, "from {eye}");
        (last(&v, "diffuse"), last(&v, "specular"))
    };
    let mut camera_reds = Vec::new();
    for eye in ["2.5,1.5,-0.5", "0.5,3,1", "-1,1.5,2.5"] {
        let (d, s) = at("world", eye);
        for c in 0..3 {
            assert!(
                (d[c] - d0[c]).abs() < 0.01,
                "world lights, eye {eye}: diffuse {d:?} against {d0:?}"
            );
        }
        assert!(s[0] < 0.1, "eye {eye}: the highlight did not move: {s:?}");
        camera_reds.push(at("camera", eye).0[0]);
    }
    let spread =
        camera_reds.iter().cloned().fold(f64::MIN, f64::max) - camera_reds.iter().cloned().fold(f64::MAX, f64::min);
    assert!(
        spread > 0.3,
        "lights beside the camera: diffuse's red {camera_reds:?} hardly changes"
    );
}
