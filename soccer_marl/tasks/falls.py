"""Why a robot fell: what happened to it in the second before, read once per policy step.

A fall is put down to the first of these that held within :data:`WINDOW` policy steps before it
(1 s at 10 Hz):

* ``"opponent"``: the two robots touched (a MuJoCo contact between their bodies at the end of
  a step) or their torsos came within :data:`TOUCH_DISTANCE` (closer than two upright Naos
  stand without touching);
* ``"ball"``: the ball touched the robot (a foot on or behind it, a leg pushing it);
* ``"request"``: the walking request changed abruptly, by more than :data:`JUMP` of the
  action limits in one component between two steps (the walking engine follows a new request
  from its next step on, and a sharp one can topple it), or asked for a turn faster than
  :data:`FAST_TURN`;
* ``"other"``: none of these (the walk itself).

Contacts are read at the end of each policy step, not every 20 ms cycle: a push that lasts
less than a step can be missed, which the torso distance covers for robots in each other's
way. The causes only label falls; nothing here changes the physics.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np

from soccer_marl.jit import kernel
from soccer_marl.world.world import World

#: Fall causes in the order they are tested; codes are 1-based (0: no fall).
CAUSES = ("opponent", "ball", "request", "other")
#: Policy steps before a fall that count (1 s at 10 Hz).
WINDOW = 10
#: Torso to torso (m) at which two robots count as in contact.
TOUCH_DISTANCE = 0.35
#: A change of a request component between two steps, as a share of its limit, that is abrupt.
JUMP = 0.5
#: A requested turn (rad/s) that counts as fast.
FAST_TURN = 2.0


def cause_code(name: str | None) -> int:
    """The code of fall cause ``name`` (None: 0, no fall)."""
    if name is None:
        return 0
    if name not in CAUSES:
        raise ValueError(f"unknown fall cause {name!r}; causes are {list(CAUSES)}")
    return CAUSES.index(name) + 1


def cause_name(code: int | float) -> str | None:
    """The name of fall cause ``code`` (0: None)."""
    index = int(code)
    if index != code or not 0 <= index <= len(CAUSES):
        raise ValueError(f"unknown fall cause code {code!r}; codes are 0..{len(CAUSES)}")
    return None if index == 0 else CAUSES[index - 1]


class FallCauses:
    """The step of each robot's latest touch of the other robot, of the ball, and of an abrupt
    request; :meth:`cause` reads them at a fall."""

    def __init__(self, world: World, limits: Sequence[float]) -> None:
        m = world.model
        self._data = world.data
        n = len(world.robots)
        roots = [int(m.body_rootid[h.torso_body]) for h in world.robots]
        body_robot = np.full(m.nbody, -1, dtype=np.intp)
        for b in range(m.nbody):
            root = int(m.body_rootid[b])
            if root in roots:
                body_robot[b] = roots.index(root)
        #: the robot each geom belongs to (-1: none), and the ball's robot index ``n``
        self._geom_robot = body_robot[m.geom_bodyid].copy()
        ball = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "ball")
        if ball >= 0:
            self._geom_robot[m.geom_bodyid == ball] = n
        self._n = n
        #: the change of each request component between two steps that is abrupt
        jx, jy, jt = (float(JUMP * v) for v in limits)  # ux, uy, utheta
        self._jumps = (jx, jy, jt)
        self.reset()

    def reset(self) -> None:
        """A new episode: nothing has happened yet."""
        never = -(WINDOW + 1)
        self._step = 0
        self._robot_touch = np.full(self._n, never, dtype=np.int64)
        self._ball_touch = np.full(self._n, never, dtype=np.int64)
        self._abrupt = [never] * self._n
        self._last: list[tuple[float, ...] | None] = [None] * self._n

    def observe(self, step: int, positions: Sequence[tuple[float, float]],
                requests: Sequence[Sequence[float]]) -> None:
        """After policy step ``step``: the robots' torso positions (m) and the requests they
        walked with during it."""
        self._step = step
        n = self._n
        if self._data.ncon:
            touches(self._geom_robot, self._data.contact.geom, n, step, self._robot_touch,
                    self._ball_touch)
        jx, jy, jt = self._jumps
        for i in range(n):
            for j in range(i + 1, n):
                (xi, yi), (xj, yj) = positions[i], positions[j]
                if math.hypot(xi - xj, yi - yj) < TOUCH_DISTANCE:
                    self._robot_touch[i] = self._robot_touch[j] = step
            ux, uy, ut = requests[i]
            request = (float(ux), float(uy), float(ut))
            last = self._last[i]
            if abs(request[2]) > FAST_TURN or (last is not None and (
                    abs(request[0] - last[0]) > jx or abs(request[1] - last[1]) > jy
                    or abs(request[2] - last[2]) > jt)):
                self._abrupt[i] = step
            self._last[i] = request

    def touching(self, robot: int) -> bool:
        """Whether robot ``robot`` touched another robot at the latest step observed."""
        return bool(self._robot_touch[robot] == self._step)

    def cause(self, robot: int) -> str:
        """What robot ``robot``'s fall (now) is put down to: one of :data:`CAUSES`."""
        since = self._step - WINDOW
        for name, last in (("opponent", self._robot_touch), ("ball", self._ball_touch),
                           ("request", self._abrupt)):
            if last[robot] >= since:
                return name
        return "other"


@kernel
def touches(owner: np.ndarray, geoms: np.ndarray, robots: int, step: int,
            robot_touch: np.ndarray, ball_touch: np.ndarray) -> None:
    """Mark ``step`` in ``robot_touch`` for each robot in a contact with another robot and in
    ``ball_touch`` for each robot in a contact with the ball: ``geoms`` holds the contacts' two
    geoms per row, ``owner`` each geom's robot (-1: none; ``robots``: the ball)."""
    for c in range(geoms.shape[0]):
        i, j = owner[geoms[c, 0]], owner[geoms[c, 1]]
        if i < 0 or j < 0 or i == j:
            continue
        if i < robots and j < robots:
            robot_touch[i] = step
            robot_touch[j] = step
        elif i < robots:  # j is the ball
            ball_touch[i] = step
        elif j < robots:
            ball_touch[j] = step
