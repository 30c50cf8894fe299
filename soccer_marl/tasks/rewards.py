"""Reward terms of the tasks: raw terms as plain functions, weights from configuration.

A task's reward is ``sum(weight[name] * raw[name])`` over its terms. Each variant keeps its own
table of weights, so switching ``variant`` switches the whole equation:

* ``"paper"``: the paper's equations 11 (racing) and 12 (dribble);
* ``"released"``: what the authors' released code computed (racing: the forward term capped at
  0.9 m/s; dribble: the opponent term counted only while the agent is within 0.75 m of the ball,
  0.1 min(ux, 0) added, no penalty when the opponent completes its dribble);
* ``"tuned"`` (dribble only): equation 12 without the proximity bonus, which PPO farms by
  standing beside the ball for the whole episode (the SB3 and league configs train with it);
* ``"robust"`` (dribble only; the environment's default and ``configs/train/ppo-dribble.yaml``'s,
  docs/departures.md): ``"tuned"`` with what equation 12 leaves free charged for: leaving the
  area (``out``, which otherwise ends an episode before the opponent can score: a learner
  walks out), the ball over a side line (``ball_out``), a fall at three times equation 12's
  weight (``fell``), body contact with the opponent (``contact``, the cause of nearly every
  fall), fast turning (``turning``, the requested turn rate squared: learners otherwise
  settle on spinning on the spot at 2-3 rad/s while they push the ball), time (``time``, a
  constant cost each step, so that standing beside the ball is no longer free); the approach
  aimed behind the ball (``behind``), which pays for walking round a ball the learner has
  passed; and the ball's progress measured toward the middle of the attacked end line
  (``ball_aim``) instead of along x (``ball_progress``), so that pushing the ball toward a
  side line costs what pushing it toward the line pays.

Two dribble terms are differences of a potential, so they steer exploration without paying
for standing still: ``behind``, the approach term aimed at a point ``behind_distance`` behind
the ball instead of the ball (weighted in ``"robust"`` only), and ``facing``, a turn toward the
attacked end line (weighted 0 in every variant, there to be switched on); ``ball_aim`` is one
too. ``out``, ``ball_out``, ``time``, ``ball_aim``, ``contact`` and ``turning`` are weighted 0 in
the paper's, the released and the tuned variants. ``knockdown`` (the other robot fell after
contact with the agent, which ends a match before either can dribble) is weighted 0 in every
variant, there to be switched on.

``correction`` (racing and dribble) is a residual learner's correction to its base's request
(``action_base``, ``policies.residual``): the sum of its walking values squared, each as a
fraction of the action limits (0 without a base). Weighted 0 in every variant, it is there to
be switched on (``configs/train/ppo-dribble.yaml`` does): a residual learner then pays for
each departure from its base, so it departs where the departure wins more than it costs.

Every term's raw value and weighted contribution goes into the infos (``reward_raw/<term>``,
``reward/<term>``: ``soccer_marl.envs.infos``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Literal

Variant = Literal["paper", "released", "tuned", "robust"]

#: Term names, in the order they are reported.
RACING_TERMS = ("forward", "spin_sideways", "effort", "lateral_offset", "finish", "left_track",
                "fell", "correction")
DRIBBLE_TERMS = ("approach", "proximity", "opponent_approach", "ball_progress", "dribbled",
                 "opponent_dribbled", "fell", "backward", "behind", "facing", "out",
                 "ball_out", "time", "ball_aim", "contact", "turning", "knockdown",
                 "correction")


@dataclass(frozen=True)
class RacingWeights:
    """Weights of equation 11: v_x - 0.005 (v_theta^2 + v_y^2) - 0.05 |u|^2 - 0.05 y^2
    + 50 finish - 10 leave track - 10 fell."""

    forward: float = 1.0  # v_x, m/s (released: min(v_x, forward_cap))
    spin_sideways: float = -0.005  # v_theta^2 + v_y^2
    effort: float = -0.05  # ux^2 + uy^2 + utheta^2 of the (clipped) request, SI units
    lateral_offset: float = -0.05  # y^2, m^2
    finish: float = 50.0  # crossed the finish line
    left_track: float = -10.0  # left the track
    fell: float = -10.0  # torso centre below 0.2 m
    correction: float = 0.0  # a residual learner's correction, squared fractions of the limits


@dataclass(frozen=True)
class DribbleWeights:
    """Weights of equation 12: (d_sb(t-1) - d_sb(t)) + 0.05 exp(-d_sb) - (d_ob(t-1) - d_ob(t))
    + 5 dx_ball + 10 dribbled - 10 opponent dribbled - 1 fell (+ 0.1 min(ux, 0), released)."""

    approach: float = 1.0  # d_sb(t-1) - d_sb(t), m
    proximity: float = 0.05  # exp(-d_sb(t))
    opponent_approach: float = -1.0  # d_ob(t-1) - d_ob(t), m (released: gated)
    ball_progress: float = 5.0  # ball displacement in the attacking direction, m
    dribbled: float = 10.0  # the ball crossed the end line the agent attacks
    opponent_dribbled: float = -10.0  # the ball crossed the end line the agent defends
    fell: float = -1.0  # the agent fell
    backward: float = 0.0  # min(ux, 0), m/s
    behind: float = 0.0  # k(t-1) - k(t), k = distance to the point behind the ball, m
    facing: float = 0.0  # cos(yaw(t)) - cos(yaw(t-1)), yaw from the attacking direction
    out: float = 0.0  # the agent left the area
    ball_out: float = 0.0  # the ball crossed a side line
    time: float = 0.0  # 1 every step
    ball_aim: float = 0.0  # a(t-1) - a(t), a: ball to the attacked end line's middle, m
    contact: float = 0.0  # the agent's body against the other robot's
    turning: float = 0.0  # utheta^2 of the (clipped) request, (rad/s)^2
    knockdown: float = 0.0  # the other robot fell, put down to contact with it (a match ends)
    correction: float = 0.0  # a residual learner's correction, squared fractions of the limits


#: The "robust" variant's weights (docs/departures.md, docs/training.md).
ROBUST = DribbleWeights(proximity=0.0, ball_progress=0.0, fell=-3.0, behind=1.0, out=-10.0,
                        ball_out=-3.0, time=-0.01, ball_aim=5.0, contact=-0.2,
                        turning=-0.02)


@dataclass(frozen=True)
class RacingReward:
    """Which racing equation, and the weights of each."""

    variant: Variant = "paper"
    paper: RacingWeights = field(default_factory=RacingWeights)
    released: RacingWeights = field(default_factory=RacingWeights)
    forward_cap: float = 0.9  # m/s, the released variant's cap on the forward term

    @property
    def weights(self) -> RacingWeights:
        """The weights of the selected variant."""
        return getattr(self, self.variant)

    def validate(self) -> None:
        if self.variant in ("tuned", "robust"):
            raise ValueError(f"reward variant {self.variant!r} is the dribble's; racing has "
                             f"'paper' and 'released'")
        _check_finite(self.paper, self.released)


@dataclass(frozen=True)
class DribbleReward:
    """Which dribble equation, and the weights of each."""

    variant: Variant = "robust"
    paper: DribbleWeights = field(default_factory=DribbleWeights)
    released: DribbleWeights = field(
        default_factory=lambda: DribbleWeights(opponent_dribbled=0.0, backward=0.1))
    tuned: DribbleWeights = field(default_factory=lambda: DribbleWeights(proximity=0.0))
    robust: DribbleWeights = field(default_factory=lambda: ROBUST)
    gate_distance: float = 0.75  # m, the released variant's gate on the opponent term
    behind_distance: float = 0.2  # m from the ball's centre, away from the attacked end line
    aim_width: float = 1.5  # m: ball_aim's target, the attacked end line within this of y = 0

    @property
    def weights(self) -> DribbleWeights:
        """The weights of the selected variant."""
        return getattr(self, self.variant)

    def validate(self) -> None:
        _check_finite(self.paper, self.released, self.tuned, self.robust)
        if not self.gate_distance > 0:
            raise ValueError(f"gate_distance must be positive, got {self.gate_distance}")
        if not self.behind_distance >= 0:
            raise ValueError(f"behind_distance must be non-negative, got {self.behind_distance}")
        if not self.aim_width >= 0:
            raise ValueError(f"aim_width must be non-negative, got {self.aim_width}")


def _check_finite(*tables: object) -> None:
    for table in tables:
        for f in dataclasses.fields(table):  # type: ignore[arg-type]
            if not math.isfinite(getattr(table, f.name)):
                raise ValueError(f"reward weight {f.name} must be finite")


def racing_terms(vx: float, vy: float, vyaw: float, y: float,
                 request: tuple[float, float, float], finished: bool, left_track: bool,
                 fell: bool, config: RacingReward, correction: float = 0.0) -> dict[str, float]:
    """Raw racing terms from the track-frame velocities (m/s, rad/s), the lateral offset y (m),
    the request (m/s, m/s, rad/s), the step's events and a residual's ``correction`` size."""
    forward = min(vx, config.forward_cap) if config.variant == "released" else vx
    ux, uy, ut = request
    return {"forward": forward, "spin_sideways": vyaw * vyaw + vy * vy,
            "effort": ux * ux + uy * uy + ut * ut, "lateral_offset": y * y,
            "finish": float(finished), "left_track": float(left_track), "fell": float(fell),
            "correction": correction}


def dribble_terms(d_sb_prev: float, d_sb: float, d_ob_prev: float, d_ob: float,
                  ball_progress: float, ux: float, dribbled: bool, opponent_dribbled: bool,
                  fell: bool, config: DribbleReward, behind: tuple[float, float] = (0.0, 0.0),
                  facing: tuple[float, float] = (0.0, 0.0), out: bool = False,
                  ball_out: bool = False, aim: tuple[float, float] = (0.0, 0.0),
                  contact: bool = False, turn: float = 0.0,
                  knockdown: bool = False, correction: float = 0.0) -> dict[str, float]:
    """Raw dribble terms from the self-ball and opponent-ball distances (m) before and after
    the step, the ball's displacement in the agent's attacking direction (m), the forward
    request (m/s) and the step's events; ``behind`` and ``facing`` are (before, after) of the
    distance to the point behind the ball (m) and of the cosine of the heading from the
    attacking direction; ``out``: the agent left the area; ``ball_out``: the ball crossed a side
    line; ``aim``: (before, after) of the ball's distance to the middle of the attacked end line
    (its points within ``aim_width`` of y = 0), m; ``contact``: the agent's body touched the
    other robot's; ``turn``: the requested turn rate, rad/s; ``knockdown``: the other robot
    fell, its fall put down to contact with the other robot; ``correction``: a residual's
    correction, its walking values' squared fractions of the limits summed."""
    opponent = d_ob_prev - d_ob
    if config.variant == "released" and not d_sb < config.gate_distance:
        opponent = 0.0
    return {"approach": d_sb_prev - d_sb, "proximity": math.exp(-d_sb),
            "opponent_approach": opponent, "ball_progress": ball_progress,
            "dribbled": float(dribbled), "opponent_dribbled": float(opponent_dribbled),
            "fell": float(fell), "backward": min(ux, 0.0), "behind": behind[0] - behind[1],
            "facing": facing[1] - facing[0], "out": float(out), "ball_out": float(ball_out),
            "time": 1.0, "ball_aim": aim[0] - aim[1], "contact": float(contact),
            "turning": turn * turn, "knockdown": float(knockdown), "correction": correction}


def weigh(raw: dict[str, float], weights: object) -> tuple[float, dict[str, float]]:
    """The reward and each term's weighted contribution."""
    weighted = {name: getattr(weights, name) * value for name, value in raw.items()}
    return sum(weighted.values()), weighted
