//! One input frame, `{"t": s, "keypoints": [[x, y, z] x 21]}` (metres, the data's wrist
//! frame, MediaPipe order), and the errors of bad frames, each naming its field.

use super::map::KEYPOINTS;
use nalgebra::Vector3;

/// The largest keypoint coordinate accepted (m, absolute value): a hand is centimetres from
/// its wrist, and a detector's wildest outlier is metres.
pub const MAX_KEYPOINT_COORDINATE: f64 = 10.0;

/// One frame of human hand keypoints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandFrame {
    /// s: the frame's time, increasing from frame to frame.
    pub t: f64,
    /// m, the data's wrist frame: the 21 keypoints in MediaPipe order.
    pub keypoints: [Vector3<f64>; KEYPOINTS],
}

/// What is wrong with one frame; [`BadFrame`] adds the frame's number.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameError {
    /// The line is not JSON (or not an object).
    #[error("not a JSON object: {message}")]
    Json {
        /// The parser's message.
        message: String,
    },
    /// A field is absent.
    #[error("field `{field}` is missing")]
    Missing {
        /// `t` or `keypoints`.
        field: &'static str,
    },
    /// A field has the wrong shape or type.
    #[error("field `{field}`: {reason}")]
    Shape {
        /// The field (`keypoints`, `keypoints[3]`, `t`).
        field: String,
        /// What it should be.
        reason: String,
    },
    /// A value is NaN, infinite or beyond [`MAX_KEYPOINT_COORDINATE`].
    #[error(
        "field `{field}` = {} is not a finite coordinate within {MAX_KEYPOINT_COORDINATE} m",
        short(*.value)
    )]
    NotFinite {
        /// The field (`keypoints[3][1]`, `t`).
        field: String,
        /// The value.
        value: f64,
    },
    /// `t` is not after the previous frame's.
    #[error("field `t` = {t} is not after the previous frame's {previous}")]
    NotIncreasing {
        /// The frame's time.
        t: f64,
        /// The previous frame's time.
        previous: f64,
    },
}

/// `value` written short: `1e300`, not 301 digits.
fn short(value: f64) -> String {
    if value.is_finite() && value.abs() >= 1e4 {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

/// A bad frame and its number as its caller counts frames: the 1-based line of a JSON-lines
/// file (the CLI), the 0-based index into an array (Python).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("frame {frame}: {error}")]
pub struct BadFrame {
    /// The frame's number (a line, or an index).
    pub frame: usize,
    /// What is wrong.
    pub error: FrameError,
}

/// Parses one JSON line into a frame (checking shapes and finiteness; whether `t` increases
/// is the retargeter's check). Unknown fields are ignored, so annotated recordings can be
/// replayed.
///
/// # Errors
/// [`FrameError`] naming the field.
pub fn parse_frame(line: &str) -> Result<HandFrame, FrameError> {
    let value: serde_json::Value = serde_json::from_str(line).map_err(|e| {
        // `NaN` and `Infinity` are what JSON writers emit for non-finite floats
        let token = ["NaN", "Infinity"]
            .into_iter()
            .find_map(|w| line.find(w).map(|at| (w, at)));
        match token {
            Some((w, at)) => FrameError::Shape {
                field: field_before(line, at).into(),
                reason: format!("`{w}` is not a finite number"),
            },
            None => FrameError::Json {
                message: e.to_string(),
            },
        }
    })?;
    let object = value.as_object().ok_or_else(|| FrameError::Json {
        message: "expected an object `{\"t\": .., \"keypoints\": ..}`".into(),
    })?;
    let t = object.get("t").ok_or(FrameError::Missing { field: "t" })?;
    let t = t.as_f64().ok_or_else(|| FrameError::Shape {
        field: "t".into(),
        reason: format!("expected a number (s), got {t}"),
    })?;
    check_finite("t", t, f64::MAX)?;
    let rows = object
        .get("keypoints")
        .ok_or(FrameError::Missing { field: "keypoints" })?;
    let rows = rows.as_array().ok_or_else(|| FrameError::Shape {
        field: "keypoints".into(),
        reason: "expected an array of 21 [x, y, z]".into(),
    })?;
    if rows.len() != KEYPOINTS {
        return Err(FrameError::Shape {
            field: "keypoints".into(),
            reason: format!("expected {KEYPOINTS} keypoints, got {}", rows.len()),
        });
    }
    let mut keypoints = [Vector3::zeros(); KEYPOINTS];
    for (k, row) in rows.iter().enumerate() {
        let shape = || FrameError::Shape {
            field: format!("keypoints[{k}]"),
            reason: "expected [x, y, z] (m)".into(),
        };
        let row = row.as_array().filter(|r| r.len() == 3).ok_or_else(shape)?;
        for (c, v) in row.iter().enumerate() {
            let v = v.as_f64().ok_or_else(shape)?;
            keypoints[k][c] = v;
        }
    }
    check_keypoints(&keypoints)?;
    Ok(HandFrame { t, keypoints })
}

/// The field (`t` or `keypoints`) whose key comes last before byte `at` of `line`.
fn field_before(line: &str, at: usize) -> &'static str {
    let before = &line[..at];
    match (before.rfind("\"t\""), before.rfind("\"keypoints\"")) {
        (Some(t), Some(k)) if t > k => "t",
        (_, Some(_)) => "keypoints",
        _ => "t",
    }
}

/// Checks that every coordinate is finite and within [`MAX_KEYPOINT_COORDINATE`].
///
/// # Errors
/// [`FrameError::NotFinite`] naming the first bad coordinate.
pub(crate) fn check_keypoints(keypoints: &[Vector3<f64>; KEYPOINTS]) -> Result<(), FrameError> {
    for (k, p) in keypoints.iter().enumerate() {
        for c in 0..3 {
            if !(p[c].abs() <= MAX_KEYPOINT_COORDINATE) {
                return Err(FrameError::NotFinite {
                    field: format!("keypoints[{k}][{c}]"),
                    value: p[c],
                });
            }
        }
    }
    Ok(())
}

/// `Ok` when `value` is finite and `|value| <= bound`.
pub(crate) fn check_finite(field: &'static str, value: f64, bound: f64) -> Result<(), FrameError> {
    if value.abs() <= bound {
        Ok(())
    } else {
        Err(FrameError::NotFinite {
            field: field.into(),
            value,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(t: &str, keypoints: &str) -> String {
        format!("{{\"t\": {t}, \"keypoints\": {keypoints}}}")
    }

    fn points(n: usize) -> String {
        format!("[{}]", vec!["[0.0, 0.01, 0.1]"; n].join(", "))
    }

    #[test]
    fn a_good_frame_parses() {
        let f = parse_frame(&line("0.5", &points(21))).unwrap();
        assert_eq!(f.t, 0.5);
        assert_eq!(f.keypoints[20], Vector3::new(0.0, 0.01, 0.1));
    }

    #[test]
    fn bad_frames_name_their_field() {
        for (text, needle) in [
            (
                line("0", &points(20)),
                "`keypoints`: expected 21 keypoints, got 20",
            ),
            (line("NaN", &points(21)), "`t`: `NaN`"),
            (
                line("0", &points(20).replace("]]", "], [NaN, 0, 0]]")),
                "`keypoints`: `NaN`",
            ),
            (
                line(
                    "0",
                    &points(21).replacen("[0.0, 0.01, 0.1]", "[0.0, 0.01]", 1),
                ),
                "`keypoints[0]`",
            ),
            (
                line("0", &points(21).replacen("0.01", "1e300", 1)),
                "`keypoints[0][1]` = 1e300",
            ),
            (line("\"a\"", &points(21)), "`t`: expected a number"),
            ("{\"keypoints\": []}".to_string(), "`t` is missing"),
            ("{\"t\": 0}".to_string(), "`keypoints` is missing"),
            ("{\"t\": 0,".to_string(), "not a JSON object"),
            ("[1, 2]".to_string(), "not a JSON object"),
        ] {
            let e = parse_frame(&text).unwrap_err().to_string();
            assert!(e.contains(needle), "{text}: {e}");
        }
    }
}
