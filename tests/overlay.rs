//! The overlay as egui lays it out, without a window: the error snippet in a monospace
//! font with its `^` under the column, and the controls' window back at full size after
//! the window was made tiny and large again.

mod common;

use common::*;
use rastertoy::live::{overlay, Playground};
use rastertoy::SessionSpec;

/// One pass of the overlay at a window of `size` points; the text it drew.
fn pass(ctx: &egui::Context, p: &mut Playground, size: (f32, f32)) -> Vec<std::sync::Arc<egui::Galley>> {
    // a second a pass, so that egui's animations (a window opening) end
    let time = ctx.input(|i| i.time) + 1.0;
    let input = egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(size.0, size.1))),
        time: Some(time),
        ..Default::default()
    };
    let out = ctx.run_pass(input, |ctx| overlay::ui(ctx, p));
    let mut texts = Vec::new();
    for c in out.shapes {
        collect(&c.shape, &mut texts);
    }
    texts
}

fn collect(shape: &egui::Shape, texts: &mut Vec<std::sync::Arc<egui::Galley>>) {
    match shape {
        egui::Shape::Text(t) => texts.push(t.galley.clone()),
        egui::Shape::Vec(v) => v.iter().for_each(|s| collect(s, texts)),
        _ => {}
    }
}

fn broken_playground(name: &str, text: &str) -> Option<Playground> {
    let file = shader_in("overlay", name, text);
    playground(&SessionSpec {
        shader: Some(file),
        size: (32, 32),
        mesh: "builtin:cube".into(),
        ..Default::default()
    })
}

/// The snippet under an error is monospace: its `^` is as far right as the column it
/// names, measured in the laid-out text (a proportional font put it about 20 characters
/// to the left of the real column, issue 28).
#[test]
fn the_error_snippet_is_monospace_with_the_caret_under_its_column() {
    let text = "fn fragment(in: Fragment) -> vec4<f32> {\n    let wide = vec3<f32>(1.0, 1.0, 1.0) * globals.time;\n    return vec4<f32>(wide, nope);\n}\n";
    let Some(mut p) = broken_playground("snippet", text) else {
        return;
    };
    assert!(!p.errors.is_empty(), "the shader compiled");
    let ctx = overlay::context();
    let mut texts = Vec::new();
    for _ in 0..3 {
        texts = pass(&ctx, &mut p, (800.0, 600.0));
    }
    let snippet = texts
        .iter()
        .find(|g| g.text().contains("return vec4<f32>(wide, nope);") && g.text().contains('^'))
        .unwrap_or_else(|| {
            panic!(
                "no snippet drawn: {:?}",
                texts.iter().map(|g| g.text()).collect::<Vec<_>>()
            )
        });
    for s in &snippet.job.sections {
        assert_eq!(
            s.format.font_id.family,
            egui::FontFamily::Monospace,
            "a snippet section is not monospace"
        );
    }
    // the x of the caret against the x of the column it points at, in the laid-out rows
    let text = snippet.text();
    let x_of = |byte: usize| {
        let ch = text[..byte].chars().count();
        snippet.pos_from_cursor(egui::text::CCursor::new(ch)).min.x
    };
    let line_at = text.find("return vec4").unwrap();
    let column = p.errors[0].start.column as usize; // 1-based
    assert!(
        p.errors[0].line_text[column - 1..].starts_with("nope"),
        "the error is not at `nope`: {}",
        p.errors[0].location()
    );
    let named = line_at + "return vec4<f32>(wide, ".len();
    let caret_line = text[line_at..].find('\n').unwrap() + line_at + 1;
    let caret = caret_line + text[caret_line..].find('^').unwrap();
    let (cx, nx) = (x_of(caret), x_of(named));
    assert!(
        (cx - nx).abs() < 1.0,
        "the ^ is at x {cx}, the column it names at x {nx}"
    );
}

/// After the window was 120×90 and is 800×600 again, the controls' window is as wide
/// as before and its title is whole (it stayed "rasterto…" over a 60 px scroll box).
#[test]
fn the_overlay_grows_back_after_a_tiny_window() {
    let Some(mut p) = playground(&SessionSpec {
        shader: Some(playground_file("blinn_phong.wgsl")),
        size: (32, 32),
        ..Default::default()
    }) else {
        return;
    };
    p.controls.overlay = true;
    let ctx = overlay::context();
    let title = |texts: &[std::sync::Arc<egui::Galley>]| {
        texts
            .iter()
            .find(|g| g.text().starts_with("raster"))
            .cloned()
            .expect("no title drawn")
    };
    // opened, as a click on its title would
    let mut texts = Vec::new();
    for _ in 0..3 {
        texts = pass(&ctx, &mut p, (800.0, 600.0));
    }
    overlay::open_controls(&ctx);
    let mut before = Vec::new();
    for _ in 0..4 {
        before = pass(&ctx, &mut p, (800.0, 600.0));
    }
    let (full, rect) = (
        title(&before),
        overlay::controls_rect(&ctx).expect("the controls' window"),
    );
    assert!(
        !full.elided && full.text().starts_with("rastertoy"),
        "{:?}",
        full.text()
    );
    assert!(rect.height() > 150.0, "the open controls are {rect:?}");
    for _ in 0..4 {
        texts = pass(&ctx, &mut p, (120.0, 90.0));
    }
    let _ = texts;
    let mut after = Vec::new();
    for _ in 0..6 {
        after = pass(&ctx, &mut p, (800.0, 600.0));
    }
    let (back, again) = (
        title(&after),
        overlay::controls_rect(&ctx).expect("the controls' window"),
    );
    assert!(!back.elided, "the title is {:?} after the resize", back.text());
    assert!(
        (again.width() - rect.width()).abs() < 2.0 && (again.height() - rect.height()).abs() < 2.0,
        "the controls were {rect:?}, and {again:?} after 120×90 and back"
    );
}
