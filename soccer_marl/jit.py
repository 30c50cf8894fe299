"""Compiled numeric kernels of the per-cycle hot path (numba).

The walking engine's joint targets (LIPM, swing profile, leg inverse kinematics) and the
robots' perception run once per robot and 20 ms cycle; as Python they cost more than the
physics step. :func:`kernel` compiles such a function with numba in nopython mode, caching the
machine code beside the module (``__pycache__``) so that later processes load it instead of
compiling again. The functions stay callable from Python with the same arguments and give the
same numbers: numba keeps the order of the floating-point operations and calls the C library's
functions, as CPython's ``math`` does (``tests/test_jit.py`` checks that the environments step
the same trajectories, bit for bit, as with every kernel run as Python).

``NUMBA_DISABLE_JIT=1`` in the environment runs every kernel as plain Python (for debugging;
several times slower).

A kernel called every cycle with arguments of fixed types (the engine's joint targets, the
perception) goes through :func:`bound`: its machine code for those types,
called without numba's per-call type dispatch, which costs about as much as the short kernels
themselves.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

import numba

F = TypeVar("F", bound=Callable[..., object])


def kernel(function: F) -> F:
    """``function`` compiled by numba (nopython, cached on disk, releasing the GIL)."""
    return numba.njit(cache=True, nogil=True)(function)  # type: ignore[no-any-return]


def bound(function: Callable[..., Any], *example: object) -> Callable[..., Any]:
    """Kernel ``function``'s machine code for the types of the arguments ``example`` (compiled
    or loaded now), to be called without numba's per-call dispatch (about 1 us less a call).

    Only for a call site whose arguments always have exactly these types (the same dtypes,
    dimensions and memory layouts, as arrays the caller owns): the code does not check them.
    Without the JIT (``NUMBA_DISABLE_JIT=1``) ``function`` itself."""
    overloads = getattr(function, "overloads", None)
    if overloads is None:  # the JIT is off: a plain function
        return function
    types = tuple(function.typeof_pyval(a) for a in example)  # type: ignore[attr-defined]
    if types not in overloads:
        function.compile(types)  # type: ignore[attr-defined]
    return overloads[types].entry_point  # type: ignore[no-any-return]


@kernel
def clamp(value: float, low: float, high: float) -> float:
    """``min(max(value, low), high)`` as Python's builtins give it, compiled: the first
    argument wins ties, so signed zeros come through as they do in plain Python."""
    value = low if low > value else value
    return high if high < value else value
