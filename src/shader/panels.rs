//! `// @panels A | B | C`: the shader is drawn once per panel, side by side, each panel
//! with its own whole view of the mesh; `globals.panel` says which one is being drawn.

use super::diagnostics::{Diagnostic, Severity};
use crate::scene::Normals;

/// At most this many panels (each needs its own pass over the mesh).
pub const MAX_PANELS: usize = 8;

/// Finds the `// @panels` line of one file (the first of all the files counts; a second
/// is an error).
pub fn parse_panels(file: &str, text: &str, out: &mut Vec<String>, errors: &mut Vec<Diagnostic>) {
    let mut seen = !out.is_empty();
    for (line, rest) in super::params::tagged_lines(text, "@panels") {
        let mut err = |m: String| {
            let mut d = Diagnostic::at(Severity::Error, m, file, text, line.clone());
            d.label = "in this @panels".into();
            d.notes
                .push("the form is `// @panels flat | Gouraud | Phong`: 2 to 8 names".into());
            errors.push(d);
        };
        if seen {
            err("a shader has one @panels line; this is a second".into());
            continue;
        }
        seen = true;
        let names: Vec<String> = rest.split('|').map(|n| n.trim().to_string()).collect();
        if names.iter().any(String::is_empty) {
            err("a panel name is empty".into());
        } else if names.len() < 2 || names.len() > MAX_PANELS {
            err(format!("{} panels: a shader can have 2 to {MAX_PANELS}", names.len()));
        } else {
            *out = names;
        }
    }
}

/// `// @panel-normals unweighted | area | angle`: the vertex normals each panel draws with
/// (`--normals`'s averagings, or `file`), one per `// @panels` name.
#[derive(Clone, Debug, Default)]
pub struct PanelNormals {
    pub normals: Vec<Normals>,
    /// the error if the count differs from the panels' (the line is known only here)
    mismatch: Option<Diagnostic>,
}

impl PanelNormals {
    /// The diagnostic when `panels` names differ in number from the normals given.
    pub fn check(&self, panels: usize) -> Option<Diagnostic> {
        let mut d = self.mismatch.clone()?;
        if self.normals.len() == panels {
            return None;
        }
        d.message = format!(
            "{} panel normals for {panels} panels: give one per `// @panels` name",
            self.normals.len()
        );
        Some(d)
    }
}

/// Finds the `// @panel-normals` line of one file (the first of all the files counts).
pub fn parse_panel_normals(file: &str, text: &str, out: &mut PanelNormals, errors: &mut Vec<Diagnostic>) {
    for (line, rest) in super::params::tagged_lines(text, "@panel-normals") {
        let diagnostic = |m: String| {
            let mut d = Diagnostic::at(Severity::Error, m, file, text, line.clone());
            d.label = "in this @panel-normals".into();
            d.notes.push(
                "the form is `// @panel-normals unweighted | area | angle`, one per panel: file, unweighted, area \
                 or angle (flat splits the mesh's vertices: use Fragment.face_normal for face normals)"
                    .into(),
            );
            d
        };
        if out.mismatch.is_some() {
            errors.push(diagnostic(
                "a shader has one @panel-normals line; this is a second".into(),
            ));
            continue;
        }
        let mut normals = Vec::new();
        for name in rest.split('|').map(str::trim) {
            match <Normals as clap::ValueEnum>::from_str(name, true) {
                Ok(Normals::Flat) | Err(_) => {
                    errors.push(diagnostic(format!("{name:?} is not file, unweighted, area or angle")));
                    return;
                }
                Ok(n) => normals.push(n),
            }
        }
        *out = PanelNormals {
            normals,
            mismatch: Some(diagnostic(String::new())),
        };
    }
}

/// A `--panel` that names none of the shader's panels.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PanelError {
    #[error("--panel {0:?}: this shader has no // @panels line")]
    NoPanels(String),
    #[error(
        "--panel {choice:?}: the shader's panels are {} (or 1 to {})",
        names.iter().map(|n| format!("{n:?}")).collect::<Vec<_>>().join(", "),
        names.len()
    )]
    Unknown { choice: String, names: Vec<String> },
}

/// The panel `choice` names: one of `names` (any case) or its number from 1.
pub fn find_panel(names: &[String], choice: &str) -> Result<u32, PanelError> {
    let c = choice.trim();
    if let Some(k) = names.iter().position(|n| n.eq_ignore_ascii_case(c)) {
        return Ok(k as u32);
    }
    if let Ok(k) = c.parse::<usize>() {
        if (1..=names.len()).contains(&k) {
            return Ok(k as u32 - 1);
        }
    }
    if names.is_empty() {
        return Err(PanelError::NoPanels(c.to_string()));
    }
    Err(PanelError::Unknown {
        choice: c.to_string(),
        names: names.to_vec(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(src: &str) -> (Vec<String>, Vec<Diagnostic>) {
        let (mut p, mut e) = (Vec::new(), Vec::new());
        parse_panels("s.wgsl", src, &mut p, &mut e);
        (p, e)
    }

    #[test]
    fn panels_are_named_and_found() {
        let (p, e) = parse("// x\n  // @panels flat | Gouraud |Phong\n");
        assert!(e.is_empty());
        assert_eq!(p, ["flat", "Gouraud", "Phong"]);
        assert_eq!(find_panel(&p, "gouraud"), Ok(1));
        assert_eq!(find_panel(&p, "3"), Ok(2));
        assert!(find_panel(&p, "4")
            .unwrap_err()
            .to_string()
            .contains("\"flat\", \"Gouraud\", \"Phong\""));
    }

    #[test]
    fn panel_normals_are_one_a_panel() {
        let parse = |src: &str| {
            let (mut n, mut e) = (PanelNormals::default(), Vec::new());
            parse_panel_normals("s.wgsl", src, &mut n, &mut e);
            (n, e)
        };
        let (n, e) = parse("// @panel-normals file | Unweighted | area |angle\n");
        assert!(e.is_empty());
        assert_eq!(
            n.normals,
            [Normals::File, Normals::Unweighted, Normals::Area, Normals::Angle]
        );
        assert!(n.check(4).is_none());
        let d = n.check(3).unwrap();
        assert!(d.message.contains("4 panel normals for 3 panels"), "{}", d.message);
        for bad in ["// @panel-normals flat | area\n", "// @panel-normals area | wobbly\n"] {
            let (_, e) = parse(bad);
            assert_eq!(e.len(), 1, "{bad}");
        }
        assert!(PanelNormals::default().check(3).is_none());
    }

    #[test]
    fn bad_panel_lines_are_errors_at_their_line() {
        for src in [
            "// @panels one\n",
            "// @panels a | | b\n",
            "// @panels a|b\n// @panels c|d\n",
        ] {
            let (_, e) = parse(src);
            assert_eq!(e.len(), 1, "{src:?}");
        }
        // a second line after a bad first one is still a second
        let (_, e) = parse("// @panels one\n// @panels a | b\n");
        assert_eq!(e.len(), 2);
        assert!(parse("// @panelsX | Y\n").0.is_empty());
        let (_, e) = parse("// @panels a | b | c | d | e | f | g | h | i\n");
        assert!(e[0].message.contains("9 panels"));
    }
}
