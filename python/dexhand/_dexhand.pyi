"""Type stubs of dexhand's Rust extension module (re-exported by ``dexhand``)."""

from __future__ import annotations

import os
from typing import Dict, List, Literal, Mapping, Optional, Sequence, Tuple, TypedDict, Union, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray
from typing_extensions import Required, Unpack

__version__: str

#: The IK methods ``Hand.ik`` takes, as the CLI's ``--method``.
METHODS: List[str]
#: The keyword options of ``Hand.ik`` / ``Hand.ik_batch`` and their meaning.
IK_OPTIONS: Dict[str, str]

#: A joint configuration: ``dof`` values in ``Hand.joint_names`` order, or a dict joint
#: name -> value (joints not named are 0).
_Configuration = Union[ArrayLike, Mapping[str, float]]

class _PoseTarget(TypedDict, total=False):
    """One tip's target as the CLI's ``ik --batch`` lines give it: a position (m, model root
    frame), optionally the whole tip frame (``orientation``, a unit quaternion ``[w, x, y,
    z]``) or one tip-frame ``axis`` (default z) along a ``direction``, and a ``weight``."""

    position: Required[ArrayLike]
    orientation: ArrayLike
    direction: ArrayLike
    axis: ArrayLike
    weight: float

class _Pose(TypedDict):
    """A tip frame: ``position`` ``(3,)``, m, and ``orientation`` ``(4,)``, the unit
    quaternion ``[w, x, y, z]``; root frame."""

    position: NDArray[np.float64]
    orientation: NDArray[np.float64]

#: Fingertip targets: a dict tip name -> (x, y, z) (m, model root frame) or a target dict
#: (an ``fk(q, orientation=True)`` pose is one).
_Targets = Mapping[str, Union[ArrayLike, _PoseTarget, _Pose]]

class _IkOptions(TypedDict, total=False):
    """The keyword options of ``Hand.ik`` / ``Hand.ik_batch`` (see ``IK_OPTIONS``)."""

    damping: str
    k: int
    couplings: bool
    weights: Mapping[str, float]
    orientation_tol: float
    trace: bool
    dx_max: float
    gamma_max: float
    limits: Literal["enforce", "ignore"]
    stall_window: int
    stall_ratio: float
    restarts: int
    restart_below: float
    step_control: Literal["thesis", "adaptive"]

_Status = Literal["converged", "stalled", "max_iterations"]
_Method = Literal[
    "transpose",
    "pinv",
    "dls",
    "dls-values",
    "sdls",
    "reduced-sdls",
    "reduced-sdls-exact",
    "esdls",
    "esdls-estimate",
    "reduced-esdls",
]

class DexhandError(Exception):
    """dexhand could not do what was asked with valid arguments: a model file that cannot be
    read or is malformed, a numerical failure, a diverged simulation, or an internal error.
    Invalid arguments raise ValueError instead."""

class IkResult:
    """The outcome of one IK solve: the best iterate and how the solve ended. A solve that
    does not converge is a result, not an exception: check ``status``."""

    @property
    def q(self) -> NDArray[np.float64]:
        """The best iterate, rad (m for prismatic joints), shape ``(dof,)``."""
    @property
    def status(self) -> _Status:
        """``"converged"``, ``"stalled"`` or ``"max_iterations"``."""
    @property
    def converged(self) -> bool:
        """``status == "converged"``."""
    @property
    def iterations(self) -> int:
        """Steps taken (restarts included)."""
    @property
    def max_error(self) -> float:
        """The best iterate's largest targeted-tip distance to its target, m."""
    @property
    def tip_errors(self) -> Dict[str, float]:
        """Distance to the target per targeted tip, m, in the model's tip order."""
    @property
    def max_orientation_error(self) -> float:
        """The best iterate's largest orientation error, rad (0 without orientation
        targets)."""
    @property
    def tip_orientation_errors(self) -> Dict[str, float]:
        """Orientation error per tip with an orientation or direction target, rad."""
    @property
    def limits_ok(self) -> bool:
        """The best iterate is inside the joint limits (and ``J1 <= J2`` with
        ``couplings=True``)."""
    @property
    def trace(self) -> Optional[NDArray[np.float64]]:
        """With ``trace=True``: the configuration before each step, ``(steps, dof)``."""
    @property
    def trace_errors(self) -> Optional[NDArray[np.float64]]:
        """With ``trace=True``: the largest tip error before each step, m, ``(steps,)``."""

class Hand:
    """A hand model: a kinematic tree of joints with fingertips. Immutable; safe to share
    between threads."""

    @staticmethod
    def shadow() -> Hand:
        """The built-in Shadow Dexterous Hand E3M5 (right): 24 joints, 5 fingertips."""
    @staticmethod
    def load(spec: str) -> Hand:
        """A model from a CLI ``--model`` specification: a built-in name (``shadow``,
        ``thesis``, ``thesis-ff``, ``thesis-printed-ff``), a URDF file, or a DH table
        ``FILE.toml[#official|interpreted|printed[:FF,MF,...]]``. Raises ``DexhandError`` for
        an unreadable or malformed file or an unknown name."""
    @staticmethod
    def from_urdf(
        path: Union[str, os.PathLike[str]], tips: Optional[Sequence[str]] = None
    ) -> Hand:
        """A model from a URDF file; ``tips`` names the fingertip links (default: the
        finger-end leaf links). Raises ``DexhandError`` for an unreadable or malformed
        file."""
    @staticmethod
    def from_dh(
        path: Union[str, os.PathLike[str]],
        table: Literal["official", "interpreted", "printed"] = "official",
        chains: Optional[Sequence[str]] = None,
    ) -> Hand:
        """A model from a DH table file in the format of ``shadow_hand_dh.toml``. Raises
        ``ValueError`` for an unknown table, ``DexhandError`` for an unreadable or malformed
        file."""
    @property
    def name(self) -> str:
        """The model's name."""
    @property
    def dof(self) -> int:
        """Number of joint coordinates."""
    @property
    def joint_names(self) -> List[str]:
        """Joint names, in the order of every ``q``."""
    @property
    def tip_names(self) -> List[str]:
        """Fingertip names, in the order of ``fk`` and ``jacobian``."""
    @property
    def lower(self) -> NDArray[np.float64]:
        """Lower joint limits, ``(dof,)``."""
    @property
    def upper(self) -> NDArray[np.float64]:
        """Upper joint limits, ``(dof,)``."""
    @property
    def independent_joints(self) -> List[str]:
        """The joints that mimic no other (the IK's coordinates), in joint order."""
    @property
    def followers(self) -> Dict[str, Tuple[str, float, float]]:
        """Mimic followers: name -> ``(leader, multiplier, offset)``, chains composed."""
    @property
    def continuous_joints(self) -> List[str]:
        """Continuous joints (unbounded, wrapped by the IK), in joint order."""
    @property
    def velocity_limits(self) -> NDArray[np.float64]:
        """Joint velocity limits, rad/s (m/s), ``(dof,)``: the file's, else 2 rad/s (0.1 m/s)."""
    @property
    def velocity_limit_given(self) -> List[bool]:
        """Per joint, whether the model file gave its velocity limit."""
    @overload
    def fk(
        self, q: _Configuration, orientation: Literal[False] = False
    ) -> Dict[str, NDArray[np.float64]]: ...
    @overload
    def fk(self, q: _Configuration, orientation: Literal[True]) -> Dict[str, _Pose]: ...
    @overload
    def fk(
        self, q: _Configuration, orientation: bool
    ) -> Union[Dict[str, NDArray[np.float64]], Dict[str, _Pose]]:
        """Forward kinematics: tip name -> position ``(3,)``, m, in ``tip_names`` order; with
        ``orientation=True`` tip name -> ``{"position", "orientation"}`` (unit quaternion
        ``[w, x, y, z]``, root frame), a pose target ``ik`` takes. Raises ``ValueError`` for
        a bad ``q``."""
    def jacobian(
        self,
        q: _Configuration,
        tips: Optional[Sequence[str]] = None,
        rows: Literal["position", "pose"] = "position",
    ) -> NDArray[np.float64]:
        """World-aligned Jacobian ``(3 * len(tips), dof)``, m/rad: rows ``3i..3i+3`` are
        ``tips[i]`` (default all tips, in ``tip_names`` order). ``rows="pose"``: ``(6 *
        len(tips), dof)``, rows ``6i..6i+3`` linear, ``6i+3..6i+6`` angular (rad/rad).
        Raises ``ValueError`` for a bad ``q``, an unknown or repeated tip or ``rows``."""
    def ik(
        self,
        targets: _Targets,
        method: _Method = "sdls",
        q0: Optional[_Configuration] = None,
        max_iter: int = 500,
        tol: float = 1e-4,
        **options: Unpack[_IkOptions],
    ) -> IkResult:
        """Whole-hand IK from ``q0`` (default mid-range) onto ``targets`` (positions, poses
        ``{"position", "orientation"}``, directions ``{"position", "direction", "axis"}``,
        each with an optional ``"weight"``), every iterate inside the limits. Options as the
        CLI's ``dexhand ik`` (see ``IK_OPTIONS``). Raises ``ValueError`` for bad targets,
        ``q0``, method or options."""
    def ik_batch(
        self,
        targets_list: Sequence[_Targets],
        method: _Method = "sdls",
        q0: Union[None, _Configuration, Sequence[_Configuration], NDArray[np.float64]] = None,
        max_iter: int = 500,
        tol: float = 1e-4,
        threads: Optional[int] = None,
        **options: Unpack[_IkOptions],
    ) -> List[IkResult]:
        """``ik`` on every problem, in parallel on ``threads`` workers (default: all cores)
        with the GIL released; results in input order, equal to ``ik``'s. ``q0``: none, one
        configuration for all, or one per problem. Raises ``ValueError`` naming the problem,
        before any solve."""
    def problems(self, count: int, seed: int = 1) -> List[Dict[str, NDArray[np.float64]]]:
        """``count`` seeded reachable problems (``dexhand problems --count --seed``)."""

class Retargeter:
    """Human hand keypoints (21 MediaPipe landmarks a frame, m, the data's wrist frame: x the
    palm normal, y from the little finger towards the thumb, z towards the fingers) to joint
    configurations of ``hand`` by whole-hand IK, warm-started frame to frame. ``mode``:
    ``vector``, ``position`` or ``pinch``; ``map``: a TOML map file, or ``None`` for the
    built-in map recognised from the model; ``fps``: the frame rate ``step`` assumes without
    ``t``. Every output keeps the joint limits exactly, the velocity limits at the frame rate
    and a 0.3 rad bound per frame. Raises ``ValueError`` for a bad map entry (naming it) or a bad
    frame (naming its index and field)."""

    def __init__(
        self,
        hand: Hand,
        mode: Literal["vector", "position", "pinch"] = "vector",
        map: Optional[Union[str, os.PathLike]] = None,
        fps: float = 30.0,
    ) -> None: ...
    def step(self, keypoints: ArrayLike, t: Optional[float] = None) -> NDArray[np.float64]:
        """One ``(21, 3)`` frame at time ``t`` (s; default one frame after the previous) ->
        the configuration ``(dof,)``; keeps the state for the next frame."""
    def run(
        self,
        keypoints: ArrayLike,
        times: Optional[Sequence[float]] = None,
        fps: Optional[float] = None,
        offline: bool = True,
    ) -> NDArray[np.float64]:
        """A whole ``(frames, 21, 3)`` array from a fresh state -> ``(frames, dof)``.

        ``offline=True`` looks ahead inside the velocity limits (and fits position mode's
        transform on the whole run); ``offline=False`` tracks causally, as ``step`` does."""
    @property
    def mode(self) -> str: ...
    @property
    def scale(self) -> Optional[float]:
        """Robot length per human length, once known."""
    @property
    def frames(self) -> int:
        """Frames retargeted by ``step`` so far."""
    @property
    def tip_names(self) -> List[str]:
        """The mapped tips, in the rows' order of ``tips()`` and ``targets()``."""
    def tips(self) -> NDArray[np.float64]:
        """The last ``step``'s mapped tip positions, ``(tips, 3)``, m."""
    def targets(self) -> NDArray[np.float64]:
        """The last ``step``'s tip targets, ``(tips, 3)``, m."""

def svd_estimate(
    matrix: ArrayLike, k: int = 3, count: Optional[int] = None
) -> Tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The ``count`` smallest singular triples by the thesis's Algorithm 3 (``k`` inverse
    iterations per value): ``(s, U, V)``, ``s`` descending, ``U`` ``(m, count)``, ``V``
    ``(n, count)``. Raises ``ValueError`` for a bad matrix, ``k`` or ``count``."""

def default_threads() -> int:
    """Worker threads ``Hand.ik_batch`` uses by default (one per core unless
    ``RAYON_NUM_THREADS`` says otherwise)."""

def control_scenarios() -> List[Tuple[str, str]]:
    """``(name, description)`` of every chapter-4 scenario (use ``dexhand.control``)."""

def control_keys() -> List[Tuple[str, str]]:
    """``(key, meaning)`` of every scenario setting (use ``dexhand.control.keys``)."""

def control_run(
    name: str, settings: Optional[Mapping[str, Union[float, int, bool, str]]] = None
) -> Tuple[Dict[str, NDArray[np.float64]], List[Tuple[str, Optional[float], str, str]]]:
    """Runs a scenario (use ``dexhand.control.run``)."""

def _raise_internal_panic() -> None:
    """Raises a Rust panic inside the guard (for the test suite): ``DexhandError``."""

def _raise_ik_numerical_error() -> None:
    """Raises the ``DexhandError`` of a numerical IK failure (for the test suite)."""
