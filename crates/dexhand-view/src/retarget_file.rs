//! Reading the two JSON-lines files of a retargeted run: the retargeter's output (one line
//! per input frame) and its input, the human keypoints. Both are read whole and checked
//! line by line; an error names the file, the line and the field.
//!
//! - Output line: `{"t": s, "q": {JOINT: rad, ...}, "tips": [{"name", "position": [x, y, z],
//!   "target": [x, y, z]}, ...], "time_us": us, "status": "converged" | ...}`, optionally
//!   `"keypoint_of_tip": {TIP: index}`. A frame with `"status": "skipped"` (the retargeter
//!   left a bad input frame out) may have no `q`, and its `t` may be missing or out of order:
//!   it is shown at the time of the frame before it (of the first solved frame, at the
//!   start).
//! - Input line: `{"t": s, "keypoints": [[x, y, z] x 21]}` (MediaPipe order, m). Each line is
//!   read on its own ([`read_keypoints`]): a bad one is an error only where the output did not
//!   skip that frame.
//!
//! Blank lines are ignored; other fields are ignored.

use crate::ViewError;
use serde_json::{Map, Value};
use std::path::Path;

/// Keypoints per frame (MediaPipe's hand landmarks).
pub const KEYPOINTS: usize = 21;

/// The `status` of a frame the retargeter left out.
pub const SKIPPED: &str = "skipped";

/// One fingertip of an output line.
#[derive(Debug, Clone, PartialEq)]
pub struct TipLine {
    /// The tip's name.
    pub name: String,
    /// Where the robot's tip is, m, robot base frame (`None`: not given).
    pub position: Option<[f64; 3]>,
    /// Where it was asked to be, m, robot base frame (`None`: not given).
    pub target: Option<[f64; 3]>,
}

/// One line of a retarget output file.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputLine {
    /// 1-based line in the file.
    pub line: usize,
    /// Time, s.
    pub t: f64,
    /// Joint angles by name, in file order (`None`: a skipped frame without them).
    pub q: Option<Vec<(String, f64)>>,
    /// The fingertips.
    pub tips: Vec<TipLine>,
    /// Solve time, us (`NaN`: not given).
    pub time_us: f64,
    /// `status` (empty when not given).
    pub status: String,
    /// `keypoint_of_tip`: which keypoint each tip followed (position mode).
    pub keypoint_of_tip: Vec<(String, usize)>,
}

/// One line of a keypoints file.
#[derive(Debug, Clone, PartialEq)]
pub struct KeypointLine {
    /// 1-based line in the file.
    pub line: usize,
    /// Time, s.
    pub t: f64,
    /// The 21 keypoints, m, human wrist frame.
    pub points: [[f64; 3]; KEYPOINTS],
}

/// The error for `field` of `line` of `file`.
fn bad(
    file: &Path,
    line: usize,
    field: impl Into<String>,
    message: impl Into<String>,
) -> ViewError {
    ViewError::Line {
        file: file.to_path_buf(),
        line,
        field: field.into(),
        message: message.into(),
    }
}

/// A non-blank line as a JSON object (or why it is not one), with its 1-based line number.
type NumberedObject = (usize, Result<Map<String, Value>, ViewError>);

/// The non-blank lines of `file`, each as a JSON object or the error saying why not.
///
/// # Errors
/// [`ViewError::Io`], or [`ViewError::NoFrames`] for a file without lines.
fn objects(file: &Path) -> Result<Vec<NumberedObject>, ViewError> {
    let text = std::fs::read_to_string(file).map_err(|source| ViewError::Io {
        path: file.to_path_buf(),
        source,
    })?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let object = match serde_json::from_str::<Value>(line) {
            Ok(Value::Object(m)) => Ok(m),
            Ok(_) => Err(bad(file, i + 1, "", "the line is not a JSON object")),
            Err(e) => {
                // serde's "at line 1 column C" is about this one line: keep the column
                let text = e.to_string();
                let what = text.split(" at line ").next().unwrap_or(&text);
                let message = format!("the line is not JSON ({what} at column {})", e.column());
                Err(bad(file, i + 1, "", message))
            }
        };
        out.push((i + 1, object));
    }
    if out.is_empty() {
        return Err(ViewError::NoFrames {
            file: file.to_path_buf(),
            reason: "no lines",
        });
    }
    Ok(out)
}

/// A finite number.
fn number(v: &Value) -> Option<f64> {
    v.as_f64().filter(|x| x.is_finite())
}

/// `[x, y, z]` of finite numbers.
fn point(v: &Value) -> Option<[f64; 3]> {
    match v.as_array()?.as_slice() {
        [x, y, z] => Some([number(x)?, number(y)?, number(z)?]),
        _ => None,
    }
}

/// The time `t` of a line: a finite number, not below the previous line's.
fn time(
    file: &Path,
    line: usize,
    m: &Map<String, Value>,
    previous: Option<f64>,
) -> Result<f64, ViewError> {
    let t = match m.get("t") {
        None => return Err(bad(file, line, "t", "is missing")),
        Some(v) => number(v).ok_or_else(|| bad(file, line, "t", "is not a finite number"))?,
    };
    match previous {
        Some(p) if t < p => Err(bad(
            file,
            line,
            "t",
            format!("decreases ({t} after {p}); frames must be in time order"),
        )),
        _ => Ok(t),
    }
}

/// Reads a retarget output file.
///
/// # Errors
/// [`ViewError::Io`], [`ViewError::NoFrames`] for a file without lines, [`ViewError::Line`]
/// for a line that is not a JSON object, a missing or non-finite `t` or one below the
/// previous line's, a missing `q` on a frame that is not skipped, a `q` entry or `time_us`
/// that is not a finite number, a malformed `tips` entry or `keypoint_of_tip`.
pub fn read_output(file: &Path) -> Result<Vec<OutputLine>, ViewError> {
    let mut out: Vec<OutputLine> = Vec::new();
    for (line, m) in objects(file)? {
        let m = m?;
        let status = match m.get("status") {
            None | Some(Value::Null) => String::new(),
            Some(Value::String(s)) => s.clone(),
            Some(_) => return Err(bad(file, line, "status", "is not a string")),
        };
        // a skipped frame's time may be what made it bad: it takes the previous frame's
        // (leading skipped frames take the first solved frame's, set below)
        let previous = out.iter().rev().map(|f| f.t).find(|t| !t.is_nan());
        let t = if status == SKIPPED {
            previous.unwrap_or(f64::NAN)
        } else {
            time(file, line, &m, previous)?
        };
        let q = match m.get("q") {
            None | Some(Value::Null) if status == SKIPPED => None,
            None | Some(Value::Null) => {
                return Err(bad(
                    file,
                    line,
                    "q",
                    format!("is missing (only a frame with status `{SKIPPED}` may leave it out)"),
                ))
            }
            Some(Value::Object(q)) => Some(
                q.iter()
                    .map(|(name, v)| {
                        number(v).map(|x| (name.clone(), x)).ok_or_else(|| {
                            bad(file, line, format!("q.{name}"), "is not a finite number")
                        })
                    })
                    .collect::<Result<Vec<_>, _>>()?,
            ),
            Some(_) => {
                return Err(bad(file, line, "q", "is not an object of joint angles"));
            }
        };
        let tips = match m.get("tips") {
            None | Some(Value::Null) => Vec::new(),
            Some(Value::Array(tips)) => tips
                .iter()
                .enumerate()
                .map(|(k, tip)| tip_line(file, line, k, tip))
                .collect::<Result<Vec<_>, _>>()?,
            Some(_) => return Err(bad(file, line, "tips", "is not an array")),
        };
        let time_us = match m.get("time_us") {
            None | Some(Value::Null) => f64::NAN,
            Some(v) => {
                number(v).ok_or_else(|| bad(file, line, "time_us", "is not a finite number"))?
            }
        };
        let keypoint_of_tip = match m.get("keypoint_of_tip") {
            None | Some(Value::Null) => Vec::new(),
            Some(Value::Object(k)) => k
                .iter()
                .map(|(tip, v)| {
                    v.as_u64()
                        .filter(|&i| (i as usize) < KEYPOINTS)
                        .map(|i| (tip.clone(), i as usize))
                        .ok_or_else(|| {
                            bad(
                                file,
                                line,
                                format!("keypoint_of_tip.{tip}"),
                                format!("is not a keypoint index (0 to {})", KEYPOINTS - 1),
                            )
                        })
                })
                .collect::<Result<Vec<_>, _>>()?,
            Some(_) => return Err(bad(file, line, "keypoint_of_tip", "is not an object")),
        };
        if let Some(first) = out
            .iter()
            .position(|f| f.t.is_nan())
            .filter(|_| !t.is_nan())
        {
            for f in &mut out[first..] {
                f.t = t;
            }
        }
        out.push(OutputLine {
            line,
            t,
            q,
            tips,
            time_us,
            status,
            keypoint_of_tip,
        });
    }
    Ok(out)
}

/// `tips[k]` of a line.
fn tip_line(file: &Path, line: usize, k: usize, tip: &Value) -> Result<TipLine, ViewError> {
    let field = |f: &str| format!("tips[{k}].{f}");
    let name = tip
        .get("name")
        .and_then(Value::as_str)
        .ok_or_else(|| bad(file, line, field("name"), "is missing or not a string"))?;
    let xyz = |f: &str| match tip.get(f) {
        None | Some(Value::Null) => Ok(None),
        Some(v) => point(v)
            .map(Some)
            .ok_or_else(|| bad(file, line, field(f), "is not [x, y, z] of finite numbers")),
    };
    Ok(TipLine {
        name: name.to_string(),
        position: xyz("position")?,
        target: xyz("target")?,
    })
}

/// Reads a keypoints file: per non-blank line, its keypoints or why they cannot be read (a
/// line that is not a JSON object, a missing, non-finite or decreasing `t`, `keypoints` that
/// are not 21 points of three finite numbers); `t` is checked against the previous good line.
///
/// # Errors
/// [`ViewError::Io`], [`ViewError::NoFrames`] for a file without lines.
pub fn read_keypoints(file: &Path) -> Result<Vec<Result<KeypointLine, ViewError>>, ViewError> {
    let mut out = Vec::new();
    let mut previous = None;
    for (line, m) in objects(file)? {
        let frame = m.and_then(|m| keypoint_line(file, line, &m, previous));
        if let Ok(f) = &frame {
            previous = Some(f.t);
        }
        out.push(frame);
    }
    Ok(out)
}

/// One line of a keypoints file.
fn keypoint_line(
    file: &Path,
    line: usize,
    m: &Map<String, Value>,
    previous: Option<f64>,
) -> Result<KeypointLine, ViewError> {
    let t = time(file, line, m, previous)?;
    let list = match m.get("keypoints") {
        None => return Err(bad(file, line, "keypoints", "is missing")),
        Some(Value::Array(list)) => list,
        Some(_) => return Err(bad(file, line, "keypoints", "is not an array")),
    };
    if list.len() != KEYPOINTS {
        return Err(bad(
            file,
            line,
            "keypoints",
            format!("has {} points, not {KEYPOINTS}", list.len()),
        ));
    }
    let mut points = [[0.0; 3]; KEYPOINTS];
    for (k, v) in list.iter().enumerate() {
        points[k] = point(v).ok_or_else(|| {
            bad(
                file,
                line,
                format!("keypoints[{k}]"),
                "is not [x, y, z] of finite numbers",
            )
        })?;
    }
    Ok(KeypointLine { line, t, points })
}
