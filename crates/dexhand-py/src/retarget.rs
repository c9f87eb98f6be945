//! `dexhand.Retargeter`: human hand keypoints (21 MediaPipe landmarks a frame, m, the wrist
//! frame) to joint configurations, a frame at a time (`step`) or a whole array (`run`).

use crate::convert::type_name;
use crate::errors::{guard, value_error};
use crate::hand::Hand;
use dexhand::retarget::{
    builtin_map, retarget_offline, BadFrame, HandFrame, OfflineSettings, RetargetMap, RetargetMode,
    RetargetSettings, Retargeter, KEYPOINTS,
};
use dexhand::HandModel;
use nalgebra::Vector3;
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use std::path::PathBuf;

/// Most frames `Retargeter.run` takes in one call (an array of 10 million frames is 5 GB).
const MAX_FRAMES: usize = 10_000_000;

/// Retargets human hand keypoints onto a hand: `Retargeter(hand, mode="vector", map=None,
/// fps=30.0)`. `mode`: `vector` (origin-to-tip vectors, scaled), `position` (each tip follows
/// its keypoint through one similarity transform, fitted on the first frame) or `pinch`
/// (vectors, with human pinches closed on the robot). `map`: a TOML map file (str or
/// os.PathLike), or `None` for the built-in map recognised from the model. `fps`: the frame
/// rate assumed when `step` gets no `t`.
///
/// Every output keeps the joint limits exactly, moves no joint faster than its velocity
/// limit nor by more than 0.3 rad a frame, and holds a keypoint that glitches for one frame.
/// Raises `ValueError` for a bad map entry (naming it) or a bad frame (naming the frame and
/// the field).
#[pyclass(module = "dexhand", name = "Retargeter")]
pub struct PyRetargeter {
    model: HandModel,
    map: RetargetMap,
    mode: RetargetMode,
    fps: f64,
    inner: Retargeter,
}

/// `obj` as a float64 array of shape `(.., 21, 3)` with `dims` dimensions.
fn keypoint_array<'py>(
    obj: &Bound<'py, PyAny>,
    dims: usize,
    what: &str,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    let numpy = obj.py().import("numpy")?;
    let shape_text = if dims == 2 {
        "(21, 3)"
    } else {
        "(frames, 21, 3)"
    };
    let array = numpy
        .call_method1("asarray", (obj, "float64"))
        .map_err(|_| {
            value_error(format!(
                "{what}: expected a {shape_text} array of numbers, got {}",
                type_name(obj)
            ))
        })?;
    let array = array
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| value_error(format!("{what}: expected a {shape_text} array")))?;
    let shape = array.shape().to_vec();
    if shape.len() != dims || shape[dims - 2..] != [KEYPOINTS, 3] {
        return Err(value_error(format!(
            "{what}: expected shape {shape_text}, got {shape:?}"
        )));
    }
    Ok(array.readonly())
}

/// Frame `f`'s keypoints out of a `(.., 21, 3)` array.
fn frame_keypoints(a: &PyReadonlyArrayDyn<'_, f64>, f: Option<usize>) -> [Vector3<f64>; KEYPOINTS] {
    let a = a.as_array();
    let mut k = [Vector3::zeros(); KEYPOINTS];
    for (i, p) in k.iter_mut().enumerate() {
        for c in 0..3 {
            p[c] = match f {
                Some(f) => a[[f, i, c]],
                None => a[[i, c]],
            };
        }
    }
    k
}

impl PyRetargeter {
    fn fresh(&self) -> PyResult<Retargeter> {
        Retargeter::new(
            &self.model,
            &self.map,
            self.mode,
            RetargetSettings::default(),
        )
        .map_err(|e| value_error(e.to_string()))
    }
}

#[pymethods]
impl PyRetargeter {
    #[new]
    #[pyo3(signature = (hand, mode="vector", map=None, fps=30.0))]
    fn new(hand: &Hand, mode: &str, map: Option<&Bound<'_, PyAny>>, fps: f64) -> PyResult<Self> {
        guard(|| {
            let model = hand.model().clone();
            let mode: RetargetMode = mode
                .parse()
                .map_err(|e: dexhand::retarget::UnknownMode| value_error(e.to_string()))?;
            if !(fps > 0.0 && fps.is_finite()) {
                return Err(value_error(format!(
                    "fps = {fps}: expected a finite number > 0"
                )));
            }
            let map = match map.filter(|m| !m.is_none()) {
                Some(m) => {
                    let path: PathBuf = m.extract().map_err(|_| {
                        value_error(format!(
                            "map: expected a str or os.PathLike path, got {}",
                            type_name(m)
                        ))
                    })?;
                    let text = std::fs::read_to_string(&path)
                        .map_err(|e| value_error(format!("map {}: {e}", path.display())))?;
                    RetargetMap::from_toml(&text, &path.display().to_string())
                        .map_err(|e| value_error(e.to_string()))?
                }
                None => builtin_map(&model).map_err(|e| value_error(e.to_string()))?,
            };
            let inner = Retargeter::new(&model, &map, mode, RetargetSettings::default())
                .map_err(|e| value_error(e.to_string()))?;
            Ok(Self {
                model,
                map,
                mode,
                fps,
                inner,
            })
        })
    }

    /// Retargets one frame: `keypoints` a `(21, 3)` array (m), `t` its time (s; default: frame
    /// `n` at `n / fps`, as `run` times it). Returns the joint configuration, shape `(dof,)`,
    /// in `hand.joint_names` order, and keeps the state for the next frame.
    #[pyo3(signature = (keypoints, t=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        keypoints: &Bound<'py, PyAny>,
        t: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let array = keypoint_array(keypoints, 2, "keypoints")?;
            let k = frame_keypoints(&array, None);
            // numbered as an array index, as `run` numbers them
            let frame = self.inner.frames();
            // default: frame n at n / fps (as `run` times it), or one frame after a later
            // `t` given before
            let t = t.unwrap_or_else(|| {
                let n = self.inner.frames();
                let at_rate = n as f64 / self.fps;
                match n {
                    0 => at_rate,
                    _ if at_rate > self.inner.last().t => at_rate,
                    _ => self.inner.last().t + 1.0 / self.fps,
                }
            });
            let step = self
                .inner
                .step(t, &k)
                .map_err(|error| value_error(BadFrame { frame, error }.to_string()))?;
            Ok(PyArray1::from_slice(py, &step.q))
        })
    }

    /// Retargets a whole `(frames, 21, 3)` array from a fresh state (this object's own state
    /// is left as it is), at `fps` or at the `times` given (s, increasing). Offline (the
    /// default) looks ahead inside the velocity limits and fits position mode's transform on
    /// the whole run; `offline=False` tracks causally as `step` does. Returns the
    /// configurations, shape `(frames, dof)`.
    #[pyo3(signature = (keypoints, times=None, fps=None, offline=true))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        keypoints: &Bound<'py, PyAny>,
        times: Option<Vec<f64>>,
        fps: Option<f64>,
        offline: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let array = keypoint_array(keypoints, 3, "keypoints")?;
            let frames = array.as_array().shape()[0];
            if frames > MAX_FRAMES {
                return Err(value_error(format!(
                    "keypoints: {frames} frames, at most {MAX_FRAMES} in one call"
                )));
            }
            let fps = fps.unwrap_or(self.fps);
            if !(fps > 0.0 && fps.is_finite()) {
                return Err(value_error(format!(
                    "fps = {fps}: expected a finite number > 0"
                )));
            }
            if let Some(times) = &times {
                if times.len() != frames {
                    return Err(value_error(format!(
                        "times: expected {frames} values, got {}",
                        times.len()
                    )));
                }
            }
            let n = self.model.dof();
            let mut out = Vec::with_capacity(frames * n);
            if offline {
                let input: Vec<HandFrame> = (0..frames)
                    .map(|f| HandFrame {
                        t: times.as_ref().map_or(f as f64 / fps, |t| t[f]),
                        keypoints: frame_keypoints(&array, Some(f)),
                    })
                    .collect();
                let run = retarget_offline(
                    &self.model,
                    &self.map,
                    self.mode,
                    RetargetSettings::default(),
                    OfflineSettings::default(),
                    &input,
                )
                .map_err(|e| value_error(e.to_string()))?;
                if let Some(bad) = run.rejected.first() {
                    return Err(value_error(bad.to_string()));
                }
                for step in &run.steps {
                    out.extend_from_slice(&step.q);
                }
                let a = Array2::from_shape_vec((frames, n), out)
                    .map_err(|e| value_error(e.to_string()))?;
                return Ok(a.into_pyarray(py));
            }
            let mut r = self.fresh()?;
            for f in 0..frames {
                let k = frame_keypoints(&array, Some(f));
                let t = times.as_ref().map_or(f as f64 / fps, |t| t[f]);
                let step = r
                    .step(t, &k)
                    .map_err(|error| value_error(BadFrame { frame: f, error }.to_string()))?;
                out.extend_from_slice(&step.q);
            }
            let a =
                Array2::from_shape_vec((frames, n), out).map_err(|e| value_error(e.to_string()))?;
            Ok(a.into_pyarray(py))
        })
    }

    /// The mode's name.
    #[getter]
    fn mode(&self) -> &'static str {
        self.mode.name()
    }

    /// The run's scale (robot length per human length), once known (`None` before the first
    /// frame of position mode without a given scale).
    #[getter]
    fn scale(&self) -> Option<f64> {
        self.inner.scale()
    }

    /// Frames retargeted by `step` so far.
    #[getter]
    fn frames(&self) -> usize {
        self.inner.frames()
    }

    /// The mapped tips' names, in the order of `tips()` and `targets()`.
    #[getter]
    fn tip_names(&self) -> Vec<String> {
        self.inner
            .map()
            .tip
            .iter()
            .map(|&t| self.model.tip_names()[t].clone())
            .collect()
    }

    /// The last `step`'s mapped tip positions (FK of its q), shape `(tips, 3)`, m.
    fn tips<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, &self.inner.last().tips)
    }

    /// The last `step`'s tip targets, shape `(tips, 3)`, m.
    fn targets<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, &self.inner.last().targets)
    }
}

/// Points as a `(len, 3)` array.
fn rows<'py>(py: Python<'py>, points: &[Vector3<f64>]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let values: Vec<f64> = points.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    crate::convert::array2(py, points.len(), 3, values)
}
