//! What the playground says about pixels: screenshots of the frame shown, and the
//! inspector (a Ctrl+click), which reads back one pixel of any panel.

use super::Playground;
use crate::raster::{history_text, values_text, History, PixelInfo, Values};
use glam::{Vec2, Vec4};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

impl Playground {
    /// The name S gives a screenshot: the shader's name and the time (UTC),
    /// `zbuffer-2026-12-14-211504.png`, in the current folder.
    pub fn screenshot_name(&self) -> PathBuf {
        let secs = SystemTime::now()
            .duration_since(SystemTime::UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0);
        let d = civil_date(secs);
        let t = d.w as u64;
        let stem = self
            .opts
            .spec
            .shader
            .as_deref()
            .and_then(Path::file_stem)
            .map_or("default".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from(format!(
            "{stem}-{:04}-{:02}-{:02}-{:02}{:02}{:02}.png",
            d.x as u32,
            d.y as u32,
            d.z as u32,
            t / 3600,
            t / 60 % 60,
            t % 60
        ))
    }

    /// Writes the last frame's pixels to `path` (or [`Playground::screenshot_name`]),
    /// and says where, with the whole path.
    /// Without a path, the name is [`Playground::screenshot_name`], with `-2`, `-3`, … when
    /// a file has it already (several within a second): a screenshot never replaces a file.
    pub fn screenshot(&mut self, path: Option<&Path>) {
        // the frame as shown; tests and scripts that draw without the window read it back
        let image = match self.last_image.clone() {
            Some(img) => img,
            None => match self.session.renderer.read_rgba() {
                Ok(img) => img,
                Err(e) => return self.say(format!("screenshot failed: {e}")),
            },
        };
        let written = match path {
            Some(p) => crate::input::write_image(p, &image).map(|()| p.to_path_buf()),
            None => {
                let first = self.screenshot_name();
                let mut n = 1;
                loop {
                    let name = match n {
                        1 => first.clone(),
                        _ => first.with_file_name(format!(
                            "{}-{n}.png",
                            first.file_stem().unwrap_or_default().to_string_lossy()
                        )),
                    };
                    match crate::input::write_new_image(&name, &image) {
                        Err(crate::input::WriteError::Io { source, .. })
                            if source.kind() == std::io::ErrorKind::AlreadyExists && n < 1000 =>
                        {
                            n += 1
                        }
                        r => break r.map(|()| name),
                    }
                }
            }
        };
        match written {
            Ok(path) => {
                let full = std::path::absolute(&path).unwrap_or(path);
                self.say(format!("screenshot written to {}", full.display()))
            }
            Err(e) => self.say(e.to_string()),
        }
    }

    /// The inspector on the pixel under `window` (a window position).
    pub fn inspect(&mut self, window: Vec2) {
        let cursor = match self.scaled {
            Some(((rw, rh), (ww, wh))) => window * Vec2::new(rw as f32 / ww as f32, rh as f32 / wh as f32),
            None => window,
        };
        let (mut x, y) = (cursor.x.max(0.0) as u32, cursor.y.max(0.0) as u32);
        let n = self.last_panels.max(1);
        let pane = self.session.renderer.panel_size(n).0.max(1);
        let k = ((x / pane) as usize).min(n - 1);
        x -= pane * k as u32;
        self.explain(k, x, y);
    }

    /// The inspector one pixel over (Ctrl+arrow keys), within the panel.
    pub fn inspect_step(&mut self, dx: i32, dy: i32) {
        let Some((k, x, y)) = self.inspected_pixel else { return };
        let n = self.last_panels.max(1);
        let (pane, h) = self.session.renderer.panel_size(n);
        let x = (x as i64 + dx as i64).clamp(0, pane.max(1) as i64 - 1) as u32;
        let y = (y as i64 + dy as i64).clamp(0, h.max(1) as i64 - 1) as u32;
        self.explain(k, x, y);
    }

    /// Inspects pixel (x, y) of panel `k`: the panel is drawn again with the probing
    /// raster (its pixel history), then the shader's values there are recorded.
    pub(super) fn explain(&mut self, k: usize, x: u32, y: u32) {
        let Some((panels, frame)) = self.last_drawn.clone() else {
            return;
        };
        let Some(opts) = panels.get(k) else { return };
        let (info, history) = match self.session.renderer.history(&frame, opts, x, y) {
            Ok(r) => r,
            Err(e) => return self.say(format!("inspector: {e}")),
        };
        // the next frame draws every panel again, the last one last
        if self.debug_shader.as_ref().is_none_or(|(g, _)| *g != self.generation) {
            let user = self.root_shader().unwrap_or_else(|| self.session.user.clone());
            self.debug_shader = Some((self.generation, self.session.renderer.debug_shader(&user)));
        }
        let values = match &self.debug_shader {
            Some((_, Ok(debug))) => match self.session.renderer.shader_values(debug, &info) {
                Ok(v) => Some(Ok(v)),
                Err(e) => Some(Err(e.to_string())),
            },
            Some((_, Err(e))) => Some(Err(e.clone())),
            None => None,
        };
        let names = self.panel_names();
        let panel = if self.last_panels.max(1) > 1 {
            names.get(k).cloned().unwrap_or_default()
        } else {
            String::new()
        };
        // the cross goes on the pixel, in window coordinates
        let pane = self.session.renderer.panel_size(self.last_panels.max(1)).0;
        let mut at = Vec2::new((x + pane * k as u32) as f32 + 0.5, y as f32 + 0.5);
        if let Some(((rw, rh), (ww, wh))) = self.scaled {
            at *= Vec2::new(ww as f32 / rw as f32, wh as f32 / rh as f32);
        }
        let named = if panel.is_empty() {
            String::new()
        } else {
            format!("panel {panel}: ")
        };
        let explained = Explained {
            history,
            values,
            generation: self.generation,
        };
        eprintln!(
            "{named}{}\n  {}",
            inspector_text(&info).replace('\n', "\n  "),
            explained.text().trim_end().replace('\n', "\n  ")
        );
        self.inspector = Some(info);
        self.inspected = Some((panel, at));
        self.inspected_pixel = Some((k, x, y));
        self.explained = Some(explained);
    }

    /// After a save that installed a new shader, the open inspector's values again.
    pub(super) fn refresh_inspector(&mut self) {
        let stale = self.explained.as_ref().is_some_and(|e| e.generation != self.generation);
        if let (true, Some((k, x, y))) = (stale, self.inspected_pixel) {
            self.explain(k, x, y);
        }
    }
}

/// The inspected pixel's history and the shader's values there.
pub struct Explained {
    pub history: History,
    /// None on a background pixel; an error when the values could not be recorded
    pub values: Option<Result<Values, String>>,
    /// the shader generation they were recorded with
    pub generation: u64,
}

impl Explained {
    /// The history and the values, as the terminal shows them.
    pub fn text(&self) -> String {
        format!("{}\n{}", self.history_text(), self.values_text())
    }

    pub fn history_text(&self) -> String {
        history_text(&self.history)
    }

    pub fn values_text(&self) -> String {
        match &self.values {
            Some(Ok(v)) => values_text(v),
            Some(Err(e)) => format!("the shader's values could not be recorded: {e}\n"),
            None => "background: fragment() does not run here\n".into(),
        }
    }
}

/// The inspector panel's text.
pub fn inspector_text(info: &PixelInfo) -> String {
    let mut s = format!(
        "pixel ({}, {})\nfragment() returned rgba {:?}\n",
        info.x, info.y, info.output
    );
    match &info.triangle {
        None => s.push_str("no triangle (background)"),
        Some(t) => {
            s.push_str(&format!(
                "triangle {}  vertices {} {} {}\n\
                 barycentric  (perspective) {:.4} {:.4} {:.4}\n\
                 barycentric  (screen)      {:.4} {:.4} {:.4}\n\
                 depth  NDC {:.6}   linear {:.4}\n\
                 normal {:.3} {:.3} {:.3}\n\
                 uv     {:.4} {:.4}\n\
                 colour {:.3} {:.3} {:.3} {:.3}",
                t.id,
                t.vertices[0],
                t.vertices[1],
                t.vertices[2],
                t.barycentric.x,
                t.barycentric.y,
                t.barycentric.z,
                t.barycentric_screen.x,
                t.barycentric_screen.y,
                t.barycentric_screen.z,
                t.depth,
                t.linear_depth,
                t.normal.x,
                t.normal.y,
                t.normal.z,
                t.uv.x,
                t.uv.y,
                t.color.x,
                t.color.y,
                t.color.z,
                t.color.w
            ));
        }
    }
    s
}

/// Year, month, day and seconds since midnight (UTC) of a Unix time.
pub fn civil_date(secs: u64) -> Vec4 {
    let days = (secs / 86400) as i64;
    let rem = (secs % 86400) as f32;
    // Howard Hinnant's days-to-civil
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    Vec4::new(y as f32, m as f32, d as f32, rem)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    pub(super) fn civil_dates() {
        assert_eq!(civil_date(0), Vec4::new(1970.0, 1.0, 1.0, 0.0));
        // 2026-12-13 12:00:00 UTC
        assert_eq!(civil_date(1_797_163_200), Vec4::new(2026.0, 12.0, 13.0, 43200.0));
    }
}
