"""The benches' workload: the environment of a task and the learner's policy in it."""

from __future__ import annotations

from typing import Any


def workload(task: str) -> tuple[Any, Any]:
    """The bench's environment of ``task`` and the learner's policy in it: the dribble with
    the scripted dribbler on both sides, racing with GoStraight at 0.5 m/s."""
    from policies import GoStraight, ScriptedDribbler
    from soccer_marl.envs.parallel_env import SoccerEnv

    if task == "dribble":
        return SoccerEnv("dribble", opponent="scripted"), ScriptedDribbler()
    return SoccerEnv("racing"), GoStraight(0.5)
