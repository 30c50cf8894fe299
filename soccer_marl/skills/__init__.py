"""Skills: what an agent's action commands, with its space, units, scaling and clipping.

Walking (:class:`~soccer_marl.skills.walk.WalkSkill`): an action is a walking request for the
omnidirectional engine (racing, the dribble). Kicking (:class:`~soccer_marl.skills.kick.
KickSkill`, the game): a walking request and a kick request beside it. Each task names its
skill (``Task.skill``). Everything that turns a policy's output into what a robot does (the
environment, its internal opponents, tournaments, evaluations, exports) goes through a skill.
"""

from soccer_marl.skills.kick import KickSkill
from soccer_marl.skills.walk import WalkSkill, is_normalized

__all__ = ["KickSkill", "WalkSkill", "is_normalized"]
