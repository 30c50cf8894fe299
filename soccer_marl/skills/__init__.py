"""Skills: what an agent's action commands, with its space, units, scaling and clipping.

Walking (:class:`~soccer_marl.skills.walk.WalkSkill`) is the one skill now: an action is a
walking request for the omnidirectional engine. Everything that turns a policy's output into
what a robot does (the environment, its internal opponents, tournaments, evaluations, exports)
goes through a skill.
"""

from soccer_marl.skills.walk import WalkSkill, is_normalized

__all__ = ["WalkSkill", "is_normalized"]
