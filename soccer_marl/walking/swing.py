"""Swing-foot trajectory: from the lift-off pose to the landing pose with a lift height.

The horizontal motion follows a velocity profile with raised-cosine ramps and a constant-speed
plateau: zero speed at lift-off and landing (no scuffing), and a peak speed of only
``1 / (1 - ramp)`` times the mean, which keeps the swing hip within SimSpark's joint speed
limit at fast walking speeds.
"""

from __future__ import annotations

import math

from soccer_marl.jit import kernel


@kernel
def swing_progress(s: float, ramp: float = 0.25) -> float:
    """Horizontal progress in [0, 1] for phase ``s`` in [0, 1]; ``ramp`` in (0, 0.5] is the
    fraction of the swing spent accelerating (and, at the end, decelerating)."""
    s = min(max(s, 0.0), 1.0)
    late = s > 0.5  # the second half mirrors the first
    if late:
        s = 1.0 - s
    peak = 1.0 / (1.0 - ramp)
    if s < ramp:
        k = peak * (s / 2.0 - ramp / (2.0 * math.pi) * math.sin(math.pi * s / ramp))
    else:
        k = peak * (ramp / 2.0 + (s - ramp))
    return 1.0 - k if late else k


@kernel
def swing_lift(s: float, height: float) -> float:
    """Lift above the ground for phase ``s``: zero, with zero speed, at lift-off and landing."""
    s = min(max(s, 0.0), 1.0)
    return height * (0.5 - 0.5 * math.cos(2.0 * math.pi * s))
