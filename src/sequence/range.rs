//! Frame ranges in the grammar Blender, Flamenco and OpenJD share, and output names
//! with `{frame}` or `#` padding.

use std::path::{Path, PathBuf};

/// The most frames one range may list.
pub const MAX_FRAMES: usize = 1_000_000;
/// The largest frame number.
pub const MAX_FRAME: u32 = 99_999_999;

/// What is wrong with a `--frames` value; `spec` is the value, `item` the part of a
/// list at fault.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RangeError {
    #[error(
        "{token:?} in --frames {spec:?} is not a frame number: --frames takes N (frames 0 to N-1), A-B, A-B:STEP \
         or a list like 1,5,9-12"
    )]
    NotANumber { token: String, spec: String },
    #[error("frame {token} in --frames {spec:?} is past the largest, {MAX_FRAME}")]
    PastLargest { token: String, spec: String },
    #[error("--frames 0 renders nothing: give at least 1 (or a range such as 0-11)")]
    Nothing,
    #[error("--frames {0} is more than {MAX_FRAMES} frames in one run")]
    TooMany(u32),
    #[error("{item:?} in --frames {spec:?}: a step needs a range, A-B:STEP")]
    StepWithoutRange { item: String, spec: String },
    #[error("{item:?} in --frames {spec:?} goes down from {first} to {last}: write the smaller frame first ({last}-{first})")]
    Descending {
        item: String,
        spec: String,
        first: u32,
        last: u32,
    },
    #[error("{item:?} in --frames {spec:?}: the step must be at least 1")]
    ZeroStep { item: String, spec: String },
    #[error("--frames {spec:?} lists more than {MAX_FRAMES} frames")]
    ListTooLong { spec: String },
}

/// `--frames`: `N` (frames 0..N−1), `A-B` (both included), `A-B:STEP`, or a list of
/// those and single frames, `1,5,9-12`. Sorted, each frame once.
pub fn parse_frames(s: &str) -> Result<Vec<u32>, RangeError> {
    let s = s.trim();
    let spec = || s.to_string();
    let number = |t: &str| -> Result<u32, RangeError> {
        let t = t.trim();
        if t.is_empty() || !t.bytes().all(|b| b.is_ascii_digit()) {
            return Err(RangeError::NotANumber {
                token: t.to_string(),
                spec: spec(),
            });
        }
        t.parse::<u32>()
            .ok()
            .filter(|&n| n <= MAX_FRAME)
            .ok_or_else(|| RangeError::PastLargest {
                token: t.to_string(),
                spec: spec(),
            })
    };
    if !s.contains([',', '-', ':']) {
        let n = number(s)?;
        if n == 0 {
            return Err(RangeError::Nothing);
        }
        if n as usize > MAX_FRAMES {
            return Err(RangeError::TooMany(n));
        }
        return Ok((0..n).collect());
    }
    let mut frames = Vec::new();
    for item in s.split(',') {
        let item = item.trim();
        let (span, step) = match item.split_once(':') {
            Some((a, b)) => (a, Some(b)),
            None => (item, None),
        };
        let (first, last) = match span.split_once('-') {
            Some((a, b)) => (number(a)?, number(b)?),
            None if step.is_none() => {
                let f = number(span)?;
                (f, f)
            }
            None => {
                return Err(RangeError::StepWithoutRange {
                    item: item.to_string(),
                    spec: spec(),
                })
            }
        };
        if first > last {
            return Err(RangeError::Descending {
                item: item.to_string(),
                spec: spec(),
                first,
                last,
            });
        }
        let step = match step {
            Some(t) => {
                let k = number(t)?;
                if k == 0 {
                    return Err(RangeError::ZeroStep {
                        item: item.to_string(),
                        spec: spec(),
                    });
                }
                k
            }
            None => 1,
        };
        let count = (last - first) / step + 1;
        if frames.len() + count as usize > MAX_FRAMES {
            return Err(RangeError::ListTooLong { spec: spec() });
        }
        frames.extend((first..=last).step_by(step as usize));
    }
    frames.sort_unstable();
    frames.dedup();
    Ok(frames)
}

/// Where frame `frame` of a sequence goes: `{frame}` becomes the number padded to 4
/// digits, the last run of `#` in the file name the number padded to its length; with
/// neither, and more than one frame, `-NNNN` goes before the extension.
pub fn frame_path(output: &Path, frame: u32, several: bool) -> PathBuf {
    let text = output.to_string_lossy();
    if text.contains("{frame}") {
        return PathBuf::from(text.replace("{frame}", &format!("{frame:04}")));
    }
    let name = output
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    if let Some(end) = name.rfind('#') {
        let start = name[..end].rfind(|c| c != '#').map_or(0, |i| i + 1);
        let width = end + 1 - start;
        let replaced = format!("{}{frame:0width$}{}", &name[..start], &name[end + 1..]);
        return output.with_file_name(replaced);
    }
    if !several {
        return output.to_path_buf();
    }
    let stem = output
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    let ext = output
        .extension()
        .map(|e| e.to_string_lossy().to_string())
        .unwrap_or_else(|| "png".into());
    output.with_file_name(format!("{stem}-{frame:04}.{ext}"))
}

/// Whether `output` names each frame (`{frame}` or `#`).
pub fn has_pattern(output: &Path) -> bool {
    let text = output.to_string_lossy();
    text.contains("{frame}") || output.file_name().is_some_and(|n| n.to_string_lossy().contains('#'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grammar() {
        assert_eq!(parse_frames("3"), Ok(vec![0, 1, 2]));
        assert_eq!(parse_frames("0-11").unwrap().len(), 12);
        assert_eq!(parse_frames("2-10:4"), Ok(vec![2, 6, 10]));
        assert_eq!(parse_frames("1,5,9-12"), Ok(vec![1, 5, 9, 10, 11, 12]));
        assert_eq!(parse_frames(" 9-12, 1 ,5,10"), Ok(vec![1, 5, 9, 10, 11, 12]));
        assert_eq!(parse_frames("7-7"), Ok(vec![7]));
        for (bad, says) in [
            ("5-3", "goes down from 5 to 3"),
            ("1-10:0", "the step must be at least 1"),
            ("abc", "is not a frame number"),
            ("0", "renders nothing"),
            ("", "is not a frame number"),
            ("1,,2", "is not a frame number"),
            ("-3", "is not a frame number"),
            ("1-", "is not a frame number"),
            ("4:2", "a step needs a range"),
            ("0-999999999", "past the largest"),
            ("0-2000000", "more than"),
            ("1.5", "is not a frame number"),
        ] {
            let e = parse_frames(bad).unwrap_err().to_string();
            assert!(e.contains(says), "{bad:?}: {e}");
        }
    }

    #[test]
    fn names() {
        let p = |s: &str, f, several| frame_path(Path::new(s), f, several).to_string_lossy().to_string();
        assert_eq!(p("d/frame_####.png", 37, true), "d/frame_0037.png");
        assert_eq!(p("d/f#.png", 37, true), "d/f37.png");
        assert_eq!(p("d/a##b###.png", 5, true), "d/a##b005.png");
        assert_eq!(p("out{frame}.png", 3, true), "out0003.png");
        assert_eq!(p("x.png", 3, true), "x-0003.png");
        assert_eq!(p("x.png", 3, false), "x.png");
        assert_eq!(
            p("d#/x.png", 3, true),
            "d#/x-0003.png",
            "only the file name is a pattern"
        );
        assert!(has_pattern(Path::new("a/b_##.png")) && !has_pattern(Path::new("a#/b.png")));
    }
}
