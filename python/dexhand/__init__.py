"""dexhand: whole-hand kinematics, SDLS-family inverse kinematics and tendon-driven joint
control for dexterous robot hands, with a Rust core.

- :class:`Hand`: a hand model (``Hand.shadow()``, ``Hand.load(spec)``,
  ``Hand.from_urdf(path)``, ``Hand.from_dh(path)``) with forward kinematics (``fk``,
  positions or poses), the fingertip Jacobian (``jacobian``, position or pose rows) and
  whole-hand inverse kinematics onto positions, poses or directions (``ik``, and ``ik_batch``
  in parallel with the GIL released).
- :class:`IkResult`: the outcome of one solve.
- :class:`Retargeter`: human hand keypoints (21 MediaPipe landmarks a frame) to joint motion
  (``step`` a frame, ``run`` a whole ``(frames, 21, 3)`` array).
- :func:`svd_estimate`: the thesis's Algorithm 3 (smallest singular triples).
- :mod:`dexhand.control`: the chapter-4 tendon-driven joint-control scenarios.

Arrays are numpy ``float64`` in SI units (m, rad). Invalid arguments raise ``ValueError``;
:class:`DexhandError` means dexhand could not do what valid arguments asked (an unreadable or
malformed model file, a numerical failure, an internal error).
"""

from ._dexhand import (
    IK_OPTIONS,
    METHODS,
    DexhandError,
    Hand,
    IkResult,
    Retargeter,
    __version__,
    default_threads,
    svd_estimate,
)
from . import control

__all__ = [
    "IK_OPTIONS",
    "METHODS",
    "DexhandError",
    "Hand",
    "IkResult",
    "Retargeter",
    "__version__",
    "control",
    "default_threads",
    "svd_estimate",
]
