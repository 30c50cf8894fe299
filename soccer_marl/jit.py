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
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

import numba

F = TypeVar("F", bound=Callable[..., object])


def kernel(function: F) -> F:
    """``function`` compiled by numba (nopython, cached on disk, releasing the GIL)."""
    return numba.njit(cache=True, nogil=True)(function)  # type: ignore[no-any-return]
