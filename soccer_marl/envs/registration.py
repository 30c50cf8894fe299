"""Registered ids of the environments, for ``pettingzoo.make`` and ``gymnasium.make``.

=====================  ================================================================
``SoccerMarl/Racing-v0``   pettingzoo "parallel" and "aec"; gymnasium: the racer alone
``SoccerMarl/Dribble-v0``  pettingzoo: both robots agents by default; gymnasium: the learner
                           against the scripted opponent by default (``opponent=...``)
``SoccerMarl/Game-v0``     pettingzoo: both robots agents by default (the game with goals);
                           gymnasium: the learner against the scripted player by default
=====================  ================================================================

Registration stores entry-point strings only; nothing heavy is imported until ``make``.
"""

from __future__ import annotations

IDS = {"racing": "SoccerMarl/Racing-v0", "dribble": "SoccerMarl/Dribble-v0",
       "game": "SoccerMarl/Game-v0"}
_DONE = False


def register_envs() -> None:
    """Register every id with PettingZoo (parallel and AEC) and Gymnasium; idempotent."""
    global _DONE
    if _DONE:
        return
    import gymnasium
    import pettingzoo

    for task, env_id in IDS.items():
        pettingzoo.register("parallel", env_id, "soccer_marl.envs.parallel_env:parallel_env",
                            kwargs={"task": task})
        pettingzoo.register("aec", env_id, "soccer_marl.envs.parallel_env:env",
                            kwargs={"task": task})
        gymnasium.register(env_id, "soccer_marl.envs.single_agent:SingleAgentEnv",
                           kwargs={"task": task})
    _DONE = True
