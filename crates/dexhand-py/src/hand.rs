//! `dexhand.Hand`: a hand model (immutable) with forward kinematics, Jacobians and IK.

use crate::convert::{array1, array2, configuration, count, flag, names, text, type_name};
use crate::errors::{
    dexhand_error, guard, ik_error, input_error, internal_error_message, model_error, value_error,
};
use crate::ik_options::IkRequest;
use crate::ik_result::IkResult;
use crate::targets::targets as read_targets;
use dexhand::ik::problems::ReachableProblems;
use dexhand::ik::{IkError, IkReport, IkSolve, Targets};
use dexhand::kinematics::{compute_jacobians, forward_kinematics};
use dexhand::model::io::dh::{load_dh_file, DhTableKind};
use dexhand::model::io::urdf::load_urdf;
use dexhand::model::load_model;
use dexhand::{HandData, HandModel};
use nalgebra::{DMatrix, UnitQuaternion};
use numpy::{PyArray1, PyArray2, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use rayon::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// A hand model: a kinematic tree of joints with fingertips (the Shadow Hand is built in).
///
/// Build one with `Hand.shadow()`, `Hand.load(spec)`, `Hand.from_urdf(path)` or
/// `Hand.from_dh(path)`. Configurations `q` are a sequence of `dof` values in
/// `joint_names` order (rad, m for prismatic joints) or a dict joint name -> value (joints
/// not named are 0). Positions are in m in the model's root frame. Immutable and safe to share
/// between threads.
#[pyclass(frozen, module = "dexhand", name = "Hand")]
pub struct Hand {
    model: HandModel,
}

/// One problem of a batch, converted while the GIL is held.
struct Problem {
    targets: Targets,
    q0: Option<Vec<f64>>,
}

/// Solves one problem with a fresh driver, so the result depends on the problem alone (not
/// on which problems a worker solved before: some methods warm-start from the last solve).
fn solve_one(
    model: &HandModel,
    request: &IkRequest,
    problem: &Problem,
) -> Result<IkReport, IkError> {
    let mut ik = IkSolve::new(model, request.method, request.settings)?;
    ik.solve(model, &problem.targets, problem.q0.as_deref())
}

/// Most problems `Hand.problems` makes in one call: they are returned at once, as dicts of
/// arrays of about 1.3 kB each (100,000 take 130 MB and 4 s), so a million is about 1.3 GB
/// (`dexhand problems --count` streams more to a file in constant memory).
const MAX_PROBLEMS: usize = 1_000_000;

/// Most worker threads `Hand.ik_batch` starts.
const MAX_THREADS: usize = 1024;

impl Hand {
    /// The Python object of a loaded model.
    fn wrap(model: HandModel) -> Self {
        Self { model }
    }

    /// The model.
    pub(crate) fn model(&self) -> &HandModel {
        &self.model
    }

    /// Path argument: str or os.PathLike.
    fn path(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<PathBuf> {
        obj.extract::<PathBuf>().map_err(|_| {
            value_error(format!(
                "{what}: expected a str or os.PathLike path, got {}",
                type_name(obj)
            ))
        })
    }

    /// Tip indices of `tips` (all tips in model order for `None`), no repeats.
    fn tip_indices(&self, tips: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<usize>> {
        let Some(tips) = tips.filter(|t| !t.is_none()) else {
            return Ok((0..self.model.n_tips()).collect());
        };
        let list = names(tips, "tips")?;
        if list.is_empty() {
            return Err(value_error("tips: no tip named"));
        }
        let mut out = Vec::with_capacity(list.len());
        for name in &list {
            let t = self.model.tip_index(name).ok_or_else(|| {
                input_error(dexhand::InputError::UnknownTip {
                    name: name.clone(),
                    known: self.model.tip_names().join(", "),
                })
            })?;
            if out.contains(&t) {
                return Err(input_error(dexhand::InputError::Repeated(name.clone())));
            }
            out.push(t);
        }
        Ok(out)
    }

    /// The batch's start configurations: `None`, one configuration for every problem, or a
    /// sequence / 2-D array of one per problem.
    fn batch_q0(&self, q0: Option<&Bound<'_, PyAny>>, n: usize) -> PyResult<Vec<Option<Vec<f64>>>> {
        let Some(q0) = q0.filter(|q| !q.is_none()) else {
            return Ok(vec![None; n]);
        };
        let per_problem = if let Ok(a) = q0.cast::<PyUntypedArray>() {
            a.ndim() == 2
        } else if q0.is_instance_of::<PyList>() || q0.is_instance_of::<PyTuple>() {
            // a list of configurations (dicts or sequences), not a list of numbers
            match q0.get_item(0) {
                Ok(first) => {
                    first.is_instance_of::<PyDict>()
                        || first.is_instance_of::<PyList>()
                        || first.is_instance_of::<PyTuple>()
                        || first.cast::<PyUntypedArray>().is_ok()
                }
                Err(_) => false,
            }
        } else {
            false
        };
        if !per_problem {
            let q = configuration(&self.model, q0, "q0")?;
            return Ok(vec![Some(q); n]);
        }
        let items: Vec<Bound<'_, PyAny>> = q0
            .try_iter()
            .and_then(|it| it.collect::<PyResult<Vec<_>>>())
            .map_err(|_| value_error("q0: expected one configuration per problem"))?;
        if items.len() != n {
            return Err(value_error(format!(
                "q0: {} configurations for {n} problems",
                items.len()
            )));
        }
        items
            .iter()
            .enumerate()
            .map(|(i, q)| configuration(&self.model, q, &format!("q0[{i}]")).map(Some))
            .collect()
    }
}

#[pymethods]
impl Hand {
    /// The built-in Shadow Dexterous Hand E3M5 (right): 24 joints, tips fftip, mftip, rftip,
    /// lftip, thtip.
    #[staticmethod]
    fn shadow() -> PyResult<Self> {
        guard(|| Ok(Self::wrap(load_model("shadow").map_err(model_error)?)))
    }

    /// A model from a specification, as the CLI's `--model` takes it: a built-in name
    /// (`shadow`, `thesis`, `thesis-ff`, `thesis-printed-ff`), a URDF file, or a DH table
    /// `FILE.toml[#official|interpreted|printed[:FF,MF,...]]`.
    ///
    /// Raises `DexhandError` when the file cannot be read or is malformed, or the name is
    /// unknown.
    #[staticmethod]
    fn load(spec: &Bound<'_, PyAny>) -> PyResult<Self> {
        guard(|| {
            let spec = text(spec, "spec")?;
            Ok(Self::wrap(load_model(&spec).map_err(model_error)?))
        })
    }

    /// A model from a URDF file (str or os.PathLike). `tips`: the fingertip link names
    /// (default: the finger-end leaf links).
    ///
    /// Raises `DexhandError` when the file cannot be read, is malformed, is not one tree, or
    /// names an unknown tip link.
    #[staticmethod]
    #[pyo3(signature = (path, tips=None))]
    fn from_urdf(path: &Bound<'_, PyAny>, tips: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        guard(|| {
            let path = Self::path(path, "path")?;
            let tips = match tips.filter(|t| !t.is_none()) {
                None => None,
                Some(t) => Some(names(t, "tips")?),
            };
            Ok(Self::wrap(
                load_urdf(&path, tips.as_deref()).map_err(model_error)?,
            ))
        })
    }

    /// A model from a DH table file in the format of `shadow_hand_dh.toml` (lengths in mm).
    /// `table`: `"official"` (default), `"interpreted"` or `"printed"`; `chains`: the chains
    /// to build (`FF`, `MF`, `RF`, `LF`, `TH`; default all).
    ///
    /// Raises `ValueError` for an unknown table name, `DexhandError` when the file cannot be
    /// read or is malformed.
    #[staticmethod]
    #[pyo3(
        signature = (path, table=None, chains=None),
        text_signature = "(path, table='official', chains=None)"
    )]
    fn from_dh(
        path: &Bound<'_, PyAny>,
        table: Option<&Bound<'_, PyAny>>,
        chains: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        guard(|| {
            let path = Self::path(path, "path")?;
            let table = match table.filter(|t| !t.is_none()) {
                Some(t) => text(t, "table")?,
                None => "official".to_string(),
            };
            let kind = DhTableKind::parse(&table).ok_or_else(|| {
                value_error(format!(
                    "table: unknown DH table '{table}' (official, interpreted, printed)"
                ))
            })?;
            let chains = match chains.filter(|c| !c.is_none()) {
                None => None,
                Some(c) => Some(names(c, "chains")?),
            };
            Ok(Self::wrap(
                load_dh_file(&path, kind, chains.as_deref()).map_err(model_error)?,
            ))
        })
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> String {
        self.model.name().to_string()
    }

    /// Number of joint coordinates.
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// Joint names, in the order of every `q`.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().to_vec()
    }

    /// Fingertip names, in the order of `fk` and `jacobian`.
    #[getter]
    fn tip_names(&self) -> Vec<String> {
        self.model.tip_names().to_vec()
    }

    /// Lower joint limits, rad (m), shape `(dof,)`.
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.model.lower())
    }

    /// Upper joint limits, rad (m), shape `(dof,)`.
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.model.upper())
    }

    /// The independent joints (every joint that mimics no other), in joint order: the
    /// coordinates the IK solves in.
    #[getter]
    fn independent_joints(&self) -> Vec<String> {
        let names = self.model.joint_names();
        self.model
            .independent_joints()
            .iter()
            .map(|&j| names[j].clone())
            .collect()
    }

    /// The mimic followers: follower name -> `(leader, multiplier, offset)`, with
    /// `q[follower] = multiplier * q[leader] + offset` and the leader independent (chains of
    /// mimics composed).
    #[getter]
    fn followers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let names = self.model.joint_names();
        let out = PyDict::new(py);
        for j in 0..self.model.dof() {
            if let Some(f) = self.model.follow(j) {
                let relation = (names[f.leader].clone(), f.multiplier, f.offset);
                out.set_item(&names[j], relation)?;
            }
        }
        Ok(out)
    }

    /// The continuous joints (revolute without limits: unbounded, wrapped by the IK), in
    /// joint order.
    #[getter]
    fn continuous_joints(&self) -> Vec<String> {
        let names = self.model.joint_names();
        (0..self.model.dof())
            .filter(|&j| self.model.is_continuous(j))
            .map(|j| names[j].clone())
            .collect()
    }

    /// Joint velocity limits, rad/s (m/s), shape `(dof,)`: the model file's, else the
    /// default (2 rad/s, 0.1 m/s; see `velocity_limit_given`).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.model.velocity_limits())
    }

    /// Per joint, whether the model file gave its velocity limit.
    #[getter]
    fn velocity_limit_given(&self) -> Vec<bool> {
        (0..self.model.dof())
            .map(|j| self.model.velocity_limit_given(j))
            .collect()
    }

    /// Forward kinematics: a dict tip name -> position (float64 array of shape `(3,)`, m,
    /// root frame), in `tip_names` order. With `orientation=True`, each tip's value is a dict
    /// `{"position": (3,), "orientation": (4,)}`, the orientation the tip frame's unit
    /// quaternion `[w, x, y, z]` (root frame) as `dexhand fk --json` prints it: the pose
    /// target form `ik` takes.
    ///
    /// Raises `ValueError` for a wrong length, an unknown joint, a value that is not finite,
    /// or an `orientation` that is not a bool.
    #[pyo3(signature = (q, orientation=None), text_signature = "(self, q, orientation=False)")]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        orientation: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let orientation = match orientation.filter(|o| !o.is_none()) {
                Some(o) => flag(o, "orientation")?,
                None => false,
            };
            let data = self.kinematics(q)?;
            let out = PyDict::new(py);
            for (t, name) in self.model.tip_names().iter().enumerate() {
                let p = data.tip_position(t);
                let position = array1(py, p.as_slice());
                if orientation {
                    let r = UnitQuaternion::from_rotation_matrix(&data.tip_poses[t].rotation);
                    let pose = PyDict::new(py);
                    pose.set_item("position", position)?;
                    pose.set_item("orientation", array1(py, &[r.w, r.i, r.j, r.k]))?;
                    out.set_item(name, pose)?;
                } else {
                    out.set_item(name, position)?;
                }
            }
            Ok(out)
        })
    }

    /// The fingertips' Jacobian, world-aligned, shape `(k * len(tips), dof)`. `rows`:
    /// `"position"` (default, `k = 3`: rows `3i..3i+3` are `d p / d q` of tip `tips[i]`,
    /// m/rad) or `"pose"` (`k = 6`: rows `6i..6i+3` the linear part as before, rows
    /// `6i+3..6i+6` the angular velocity of the tip frame per joint rate, rad/rad). `tips`:
    /// tip names (default all, in `tip_names` order).
    ///
    /// Raises `ValueError` for a bad `q`, an unknown or repeated tip, or unknown `rows`.
    #[pyo3(
        signature = (q, tips=None, rows=None),
        text_signature = "(self, q, tips=None, rows='position')"
    )]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        tips: Option<&Bound<'py, PyAny>>,
        rows: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let angular = match rows.filter(|r| !r.is_none()) {
                None => false,
                Some(r) => match text(r, "rows")?.as_str() {
                    "position" => false,
                    "pose" => true,
                    other => {
                        return Err(value_error(format!(
                            "rows: '{other}' is neither 'position' nor 'pose'"
                        )))
                    }
                },
            };
            let tips = self.tip_indices(tips)?;
            let mut data = self.kinematics(q)?;
            compute_jacobians(&self.model, &mut data);
            let blocks: &[&DMatrix<f64>] = if angular {
                &[&data.jacobian_position, &data.jacobian_orientation]
            } else {
                &[&data.jacobian_position]
            };
            let n = self.model.dof();
            let mut values = Vec::with_capacity(3 * blocks.len() * tips.len() * n);
            for &t in &tips {
                for block in blocks {
                    for r in 3 * t..3 * t + 3 {
                        values.extend(block.row(r).iter());
                    }
                }
            }
            array2(py, 3 * blocks.len() * tips.len(), n, values)
        })
    }

    /// Whole-hand inverse kinematics: move the targeted fingertips onto `targets` from `q0`
    /// (default: mid-range), every iterate inside the joint limits. `targets`: a dict tip
    /// name -> `[x, y, z]` (m, root frame) or a target dict, the forms of the CLI's `ik
    /// --batch` lines: `{"position": [x, y, z], "orientation": [w, x, y, z]}` (the whole tip
    /// frame, a unit quaternion, root frame), `{"position": ..., "direction": [x, y, z],
    /// "axis": [x, y, z]}` (the tip-frame axis, default z, along the direction; any non-zero
    /// lengths), each with an optional `"weight"` (in [1e-6, 1e6]).
    ///
    /// `method`: `transpose`, `pinv`, `dls`, `dls-values`, `sdls` (default), `reduced-sdls`,
    /// `reduced-sdls-exact`, `esdls`, `esdls-estimate`, `reduced-esdls`. `max_iter` and
    /// `tol` (m, on every targeted tip) as the CLI's `--max-iter` and `--tol`. Options:
    /// `damping` (str, dls and dls-values, as `--damping`), `k` (int, as `--k`),
    /// `couplings` (bool, as `--couplings`), `weights` (dict tip -> weight), `orientation_tol`
    /// (rad), `trace` (bool), `dx_max`, `gamma_max`, `limits` (`"enforce"` | `"ignore"`),
    /// `stall_window`, `stall_ratio`, `restarts`, `restart_below` (the driver settings; see
    /// `IK_OPTIONS`).
    ///
    /// The GIL is released during the solve, so Python threads can solve in parallel.
    /// Returns an `IkResult`; not converging is a status, not an exception. Raises
    /// `ValueError` for bad targets, `q0`, method or options.
    #[pyo3(
        signature = (targets, method=None, q0=None, max_iter=None, tol=None, **options),
        text_signature = "(self, targets, method='sdls', q0=None, max_iter=500, tol=1e-4, **options)"
    )]
    fn ik(
        &self,
        targets: &Bound<'_, PyAny>,
        method: Option<&Bound<'_, PyAny>>,
        q0: Option<&Bound<'_, PyAny>>,
        max_iter: Option<&Bound<'_, PyAny>>,
        tol: Option<&Bound<'_, PyAny>>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<IkResult> {
        guard(|| {
            let request = self.request(targets.py(), method, max_iter, tol, options)?;
            let problem = Problem {
                targets: read_targets(&self.model, targets, "targets", &request.weights)?,
                q0: match q0.filter(|q| !q.is_none()) {
                    None => None,
                    Some(q) => Some(configuration(&self.model, q, "q0")?),
                },
            };
            let report = self
                .solve(targets.py(), &request, &[problem], None)?
                .pop()
                .ok_or_else(|| dexhand_error("internal error in dexhand: no result"))?
                .map_err(ik_error)?;
            Ok(IkResult::from_report(
                &self.model,
                report,
                request.settings.record_trace,
            ))
        })
    }

    /// Solves many IK problems in parallel on all cores (or `threads` worker threads), with
    /// the GIL released: other Python threads run meanwhile. `targets_list`: a sequence of
    /// target dicts as `ik` takes them; `q0`: `None` (mid-range), one configuration for all,
    /// or one per problem (a sequence of configurations or a `(len, dof)` array). Other
    /// arguments as `ik`. Each problem is solved by a fresh solver, so the results equal
    /// `ik`'s on the same problem whatever the thread count.
    ///
    /// Returns the `IkResult`s in input order. Raises `ValueError` (naming the problem) for
    /// bad input, before any solve (`threads` is 1 to 1024).
    #[pyo3(
        signature = (targets_list, method=None, q0=None, max_iter=None, tol=None, threads=None, **options),
        text_signature = "(self, targets_list, method='sdls', q0=None, max_iter=500, tol=1e-4, threads=None, **options)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn ik_batch(
        &self,
        py: Python<'_>,
        targets_list: &Bound<'_, PyAny>,
        method: Option<&Bound<'_, PyAny>>,
        q0: Option<&Bound<'_, PyAny>>,
        max_iter: Option<&Bound<'_, PyAny>>,
        tol: Option<&Bound<'_, PyAny>>,
        threads: Option<&Bound<'_, PyAny>>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Vec<IkResult>> {
        guard(|| {
            let request = self.request(py, method, max_iter, tol, options)?;
            let threads = match threads.filter(|t| !t.is_none()) {
                None => None,
                Some(t) => match count(t, "threads")? {
                    n @ 1..=MAX_THREADS => Some(n),
                    n => {
                        return Err(value_error(format!(
                            "threads = {n}: expected 1..={MAX_THREADS}"
                        )))
                    }
                },
            };
            if targets_list.cast::<PyDict>().is_ok() {
                return Err(value_error(
                    "targets_list: expected a sequence of target dicts, got one dict (use ik)",
                ));
            }
            let items: Vec<Bound<'_, PyAny>> = targets_list
                .try_iter()
                .and_then(|it| it.collect::<PyResult<Vec<_>>>())
                .map_err(|_| {
                    value_error(format!(
                        "targets_list: expected a sequence of target dicts, got {}",
                        type_name(targets_list)
                    ))
                })?;
            let q0s = self.batch_q0(q0, items.len())?;
            let mut problems = Vec::with_capacity(items.len());
            for (i, (item, q0)) in items.iter().zip(q0s).enumerate() {
                let what = format!("targets_list[{i}]");
                let targets = read_targets(&self.model, item, &what, &request.weights)?;
                problems.push(Problem { targets, q0 });
            }
            self.solve(py, &request, &problems, threads)?
                .into_iter()
                .enumerate()
                .map(|(i, r)| {
                    r.map(|report| {
                        IkResult::from_report(&self.model, report, request.settings.record_trace)
                    })
                    .map_err(|e| match e {
                        IkError::Input(e) => value_error(format!("problem {i}: {e}")),
                        e => dexhand_error(format!("problem {i}: {e}")),
                    })
                })
                .collect()
        })
    }

    /// `count` seeded reachable IK problems (every tip targeted at its FK position in a
    /// random in-limit configuration), exactly those of the CLI's `dexhand problems --count
    /// COUNT --seed SEED`: a list of target dicts tip -> xyz. Raises `ValueError` for a
    /// negative count or seed, or more than a million problems.
    #[pyo3(signature = (count, seed=None), text_signature = "(self, count, seed=1)")]
    fn problems<'py>(
        &self,
        py: Python<'py>,
        count: &Bound<'py, PyAny>,
        seed: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        guard(|| {
            let n = crate::convert::count(count, "count")?;
            if n > MAX_PROBLEMS {
                return Err(value_error(format!(
                    "count = {n}: at most {MAX_PROBLEMS} problems per call (all are returned \
                     at once; `dexhand problems --count` streams more to a file)"
                )));
            }
            let seed = match seed.filter(|s| !s.is_none()) {
                None => 1,
                Some(s) => u64::try_from(crate::convert::count(s, "seed")?)
                    .map_err(|_| value_error("seed: too large"))?,
            };
            // one problem at a time into its dict: only the dicts are held
            ReachableProblems::new(&self.model, seed)
                .take(n)
                .map(|p| {
                    let d = PyDict::new(py);
                    for t in p.targets.targeted() {
                        let v = p.targets.position(t).expect("targeted tip");
                        d.set_item(&self.model.tip_names()[t], array1(py, &[v.x, v.y, v.z]))?;
                    }
                    Ok(d)
                })
                .collect()
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Hand(name={:?}, dof={}, tips={:?})",
            self.model.name(),
            self.model.dof(),
            self.model.tip_names()
        )
    }
}

impl Hand {
    /// The request of `ik` / `ik_batch` (defaults: 500 iterations, 1e-4 m, as the CLI).
    fn request(
        &self,
        py: Python<'_>,
        method: Option<&Bound<'_, PyAny>>,
        max_iter: Option<&Bound<'_, PyAny>>,
        tol: Option<&Bound<'_, PyAny>>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<IkRequest> {
        let defaults = dexhand::ik::IkSettings::default();
        let max_iter = match max_iter.filter(|m| !m.is_none()) {
            Some(m) => m.clone(),
            None => defaults.max_iterations.into_pyobject(py)?.into_any(),
        };
        let tol = match tol.filter(|t| !t.is_none()) {
            Some(t) => t.clone(),
            None => defaults.tolerance.into_pyobject(py)?.into_any(),
        };
        let method = match method.filter(|m| !m.is_none()) {
            Some(m) => text(m, "method")?,
            None => "sdls".to_string(),
        };
        IkRequest::parse(&self.model, &method, &max_iter, &tol, options)
    }

    /// Solves `problems`: one without `threads` on this thread, else in parallel on rayon's
    /// pool (or a pool of `threads` workers). The GIL is released for the solves (other
    /// Python threads run, or solve too); a panic is caught without the GIL.
    fn solve(
        &self,
        py: Python<'_>,
        request: &IkRequest,
        problems: &[Problem],
        threads: Option<usize>,
    ) -> PyResult<Vec<Result<IkReport, IkError>>> {
        let model = &self.model;
        let solve_all = move || -> Vec<Result<IkReport, IkError>> {
            if let ([problem], None) = (problems, threads) {
                return vec![solve_one(model, request, problem)];
            }
            problems
                .par_iter()
                .map(|p| solve_one(model, request, p))
                .collect()
        };
        let outcome = py.detach(move || {
            catch_unwind(AssertUnwindSafe(|| match threads {
                None => Ok(solve_all()),
                Some(n) => rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map(|pool| pool.install(solve_all))
                    .map_err(|e| format!("cannot start {n} worker threads: {e}")),
            }))
            .unwrap_or_else(|payload| Err(internal_error_message(payload.as_ref())))
        });
        outcome.map_err(dexhand_error)
    }

    /// Forward kinematics of the configuration `q` (the argument of that name), with every
    /// tip position finite.
    fn kinematics(&self, q: &Bound<'_, PyAny>) -> PyResult<HandData> {
        let q = configuration(&self.model, q, "q")?;
        let mut data = HandData::new(&self.model);
        forward_kinematics(&self.model, &mut data, &q).map_err(input_error)?;
        if let Some(t) =
            (0..self.model.n_tips()).find(|&t| !data.tip_position(t).iter().all(|v| v.is_finite()))
        {
            return Err(value_error(format!(
                "q: the position of {} is not finite (prismatic joint values too large?)",
                self.model.tip_names()[t]
            )));
        }
        Ok(data)
    }
}
