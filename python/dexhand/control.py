"""The chapter-4 scenarios: one tendon-driven joint (FFJ3) under sliding-mode
position/speed/current control, hybrid force and torque loops, sampling, delay and PWM, as
the CLI's ``dexhand control`` runs them.

>>> import dexhand
>>> "position" in dexhand.control.list()
True
>>> trace = dexhand.control.run("position", duration=0.3)
>>> trace["t"].shape == trace["theta"].shape
True
"""

from __future__ import annotations

from typing import Dict, List, Optional, Tuple, Union

import numpy as np

from . import _dexhand

#: The type of a setting value: numbers, ``True``/``False`` and choice names.
SettingValue = Union[float, int, bool, str]

__all__ = ["SettingValue", "descriptions", "keys", "list", "run", "run_with_metrics"]


def list() -> List[str]:  # noqa: A001 - the name the API promises (dexhand.control.list)
    """The scenario names, in report order (as ``dexhand control list``)."""
    return [name for name, _ in _dexhand.control_scenarios()]


def descriptions() -> Dict[str, str]:
    """A one-line description of each scenario, by name."""
    return dict(_dexhand.control_scenarios())


def keys() -> Dict[str, str]:
    """Every setting ``run`` accepts, with its unit, range and meaning (as ``dexhand control
    keys``)."""
    return dict(_dexhand.control_keys())


def run_with_metrics(
    name: str, **settings: SettingValue
) -> Tuple[Dict[str, np.ndarray], Dict[str, Optional[float]]]:
    """Runs scenario ``name`` with ``settings`` overriding its defaults (``key=value``, as
    the CLI's ``--set KEY=VALUE``; see :func:`keys`), with the GIL released.

    Returns ``(trace, metrics)``: the recorded trace columns as float64 arrays (``t`` in s
    first) and the scenario's figures of merit (``None`` where one does not exist, e.g. a
    response that never settles).

    Raises ``ValueError`` for an unknown scenario or setting, or a value that does not parse
    or is out of its range; ``DexhandError`` if the simulation diverges.
    """
    trace, metrics = _dexhand.control_run(name, settings)
    return trace, {metric: value for metric, value, _unit, _description in metrics}


def run(name: str, **settings: SettingValue) -> Dict[str, np.ndarray]:
    """Runs scenario ``name`` (see :func:`run_with_metrics`) and returns its trace: a dict
    column name -> float64 array, all of one length (``t`` in s, angles in rad, currents in
    A, voltages in V, forces in N)."""
    return run_with_metrics(name, **settings)[0]
