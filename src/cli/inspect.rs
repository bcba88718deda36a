//! `rastertoy inspect`: why one pixel is what it is, headless. The pixel's history
//! through the z-test (or the painter's algorithm) and the values of the user's shader
//! there, as text or JSON.

use super::SessionArgs;
use anyhow::Result;
use rastertoy::raster::{History, PixelInfo, Values};
use rastertoy::{Gpu, Session};
use serde_json::{json, Value};
use std::process::ExitCode;
use std::sync::Arc;

#[derive(clap::Args)]
#[command(
    after_long_help = "The picture is frame 0 at --time, as `render` draws it with the same options; \
    X,Y is a pixel of it (0,0 top-left; with panels side by side, of the whole picture). The history lists \
    every fragment whose coverage test passed at the pixel: its triangle, its depth as the key stores it \
    (after --depth-bits), whether it is the one the pixel shows, and the place the painter's algorithm \
    paints it in (--visibility painter shows the last painted). The values are those of every named value \
    in your fragment() and the functions it calls (each let, each var after each assignment, the \
    arguments, what return gives back), at their line and column in your files; a value computed in a \
    loop gives its first and last value and how many times it ran; vertex()'s are those of the pixel's \
    triangle's three vertices. Exit status: 0, or 1 when the shader or the scene has an error (as `check` \
    and `render` report it; with --json, also as a JSON object with \"errors\")."
)]
pub struct InspectArgs {
    #[command(flatten)]
    pub session: SessionArgs,
    /// The pixel: X,Y from the top-left corner of the picture
    #[arg(long, value_name = "X,Y", value_parser = parse_pixel)]
    pub pixel: (u32, u32),
    /// Print JSON on stdout: pixel, color, triangles [{id, depth, visible, order, …}] and
    /// values [{name, file, line, column, value, …}]
    #[arg(long)]
    pub json: bool,
}

fn parse_pixel(s: &str) -> Result<(u32, u32), String> {
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| format!("`{s}` is not a pixel: give X,Y, such as 120,80"))?;
    let n = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{v}` in --pixel {s} is not a whole number of pixels from 0"))
    };
    Ok((n(x)?, n(y)?))
}

pub fn inspect(args: InspectArgs) -> Result<ExitCode> {
    let spec = args.session.spec();
    let (x, y) = args.pixel;
    if x >= spec.size.0 || y >= spec.size.1 {
        return fail(
            &args,
            format!(
                "pixel ({x}, {y}) is outside the {}×{} picture (--size)",
                spec.size.0, spec.size.1
            ),
        );
    }
    let opened = spec
        .load()
        .and_then(|loaded| Session::from_loaded(Arc::new(Gpu::new()?), &spec, loaded));
    let mut session = match opened {
        Ok(s) => s,
        Err(e) => {
            if args.json {
                println!("{}", json!({ "errors": errors_json(&e) }));
            }
            super::report(&e);
            return Ok(ExitCode::from(1));
        }
    };
    if session.poster.is_some() {
        return fail(
            &args,
            "the picture is larger than the adapter draws at once: inspect a smaller --size".into(),
        );
    }
    let frame = session.frame(0, 30.0);
    let panels = session.spec.panels(&session.module.panels)?;
    // the picture as render draws it, then the panel under the pixel again, probed
    session.render(&frame)?;
    let pane = session.renderer.panel_size(panels.len()).0.max(1);
    let k = ((x / pane) as usize).min(panels.len() - 1);
    let local = x - pane * k as u32;
    let (info, history) = session.renderer.history(&frame, &panels[k], local, y)?;
    let values = match session.renderer.debug_shader(&session.user) {
        Ok(debug) => Some(Ok(session.renderer.shader_values(&debug, &info)?)),
        Err(e) => Some(Err(e)),
    };
    // the panel's name, as the window labels it (none with one panel)
    let panel = (panels.len() > 1)
        .then(|| {
            rastertoy::session::panel_labels(&session.module.panels, &panels)
                .get(k)
                .cloned()
        })
        .flatten();
    let picture = Picture {
        x,
        y,
        panel,
        info: &info,
        history: &history,
        values: values.as_ref(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&picture.json())?);
    } else {
        print!("{}", picture.text());
    }
    Ok(ExitCode::SUCCESS)
}

fn fail(args: &InspectArgs, message: String) -> Result<ExitCode> {
    if args.json {
        println!("{}", json!({ "errors": [{ "severity": "error", "message": message }] }));
    }
    eprintln!("error: {message}");
    Ok(ExitCode::from(1))
}

fn errors_json(e: &rastertoy::SessionError) -> Value {
    match e {
        rastertoy::SessionError::Shader(d) => Value::Array(d.0.iter().map(|d| d.json()).collect()),
        other => json!([{ "severity": "error", "message": other.to_string() }]),
    }
}

/// What `inspect` found at a pixel.
struct Picture<'a> {
    x: u32,
    y: u32,
    panel: Option<String>,
    info: &'a PixelInfo,
    history: &'a History,
    values: Option<&'a Result<Values, String>>,
}

impl Picture<'_> {
    fn color(&self) -> [f64; 4] {
        self.info.output.map(|c| c as f64 / 255.0)
    }

    fn json(&self) -> Value {
        let triangles: Vec<Value> = self
            .history
            .fragments
            .iter()
            .map(|f| {
                json!({
                    "id": f.id,
                    "depth": f.depth,
                    "visible": f.visible,
                    "order": f.order,
                    "centroid_depth": f.centroid_depth,
                    "tie": f.tie,
                    "clipped": f.clipped,
                })
            })
            .collect();
        let mut values = Vec::new();
        let mut errors = Vec::new();
        match self.values {
            Some(Ok(v)) => {
                for r in &v.fragment {
                    values.push(rastertoy::shader::values::json(&v.sites[r.site], r, "fragment", None));
                }
                for (k, vertex) in v.vertices.iter().enumerate() {
                    for r in vertex {
                        values.push(rastertoy::shader::values::json(&v.sites[r.site], r, "vertex", Some(k)));
                    }
                }
                for (pass, recorded) in &v.passes {
                    for r in recorded {
                        values.push(rastertoy::shader::values::json(&v.sites[r.site], r, pass, None));
                    }
                }
            }
            Some(Err(e)) => errors.push(json!({ "severity": "error", "message": e })),
            None => {}
        }
        let mut out = json!({
            "pixel": [self.x, self.y],
            "color": self.color(),
            "visibility": match self.history.visibility {
                rastertoy::raster::Visibility::ZBuffer => "zbuffer",
                rastertoy::raster::Visibility::Painter => "painter",
            },
            "triangles": triangles,
            "values": values,
        });
        if let Some(p) = &self.panel {
            out["panel"] = json!(p);
        }
        if let Some(n) = &self.history.note {
            out["note"] = json!(n);
        }
        if self.history.dropped > 0 {
            out["dropped"] = json!(self.history.dropped);
        }
        if !errors.is_empty() {
            out["errors"] = Value::Array(errors);
        }
        out
    }

    fn text(&self) -> String {
        let c = self.color();
        let mut s = format!("pixel ({}, {})", self.x, self.y);
        if let Some(p) = &self.panel {
            s.push_str(&format!(", panel {p}"));
        }
        s.push_str(&format!(": rgba {:.3} {:.3} {:.3} {:.3}\n\n", c[0], c[1], c[2], c[3]));
        s.push_str(&rastertoy::raster::history_text(self.history));
        match self.values {
            Some(Ok(v)) => s.push_str(&format!("\n{}", rastertoy::raster::values_text(v))),
            Some(Err(e)) => s.push_str(&format!("\nthe shader's values could not be recorded: {e}\n")),
            None => {}
        }
        s
    }
}
