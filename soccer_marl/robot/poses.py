"""Named joint poses of the Nao, in degrees by SimSpark joint name, and their vector form."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

#: Arms hang beside the body (aj1 near -90 deg), legs slightly crouched, feet flat.
STAND_DEG: dict[str, float] = {
    "laj1": -90.0, "raj1": -90.0, "laj2": 8.0, "raj2": -8.0,
    "llj3": 20.0, "rlj3": 20.0, "llj4": -40.0, "rlj4": -40.0, "llj5": 20.0, "rlj5": 20.0,
}


def pose_vector(names: Sequence[str], degrees: Mapping[str, float]) -> np.ndarray:
    """Angles (rad) in the order of ``names``; joints not in ``degrees`` are zero."""
    unknown = set(degrees) - set(names)
    if unknown:
        raise ValueError(f"pose names unknown joints {sorted(unknown)}")
    return np.array([math.radians(degrees.get(n, 0.0)) for n in names])
