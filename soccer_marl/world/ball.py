"""The RoboCup 3D ball: radius 0.042 m, mass 0.026 kg, with rolling resistance."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

BALL_RADIUS = 0.042
BALL_MASS = 0.026
GRAVITY = 9.81

#: Empirical excess of the pyramidal cone's gain over its rigid-cone estimate, fitted at timestep
#: 5 ms for sliding friction 0.5-1.2 and decelerations 0.25-2 m/s^2 (see :func:`rolling_gain`).
PYRAMIDAL_RESIDUAL = 0.31
DEFAULT_CONE = "pyramidal"


def rolling_gain(cone: str, grip: float) -> float:
    """Ratio of the rolling friction coefficient MuJoCo needs to the ideal one.

    ``grip`` is ``a / (mu_slide g)``: while the ball decelerates at ``a`` its contact must also
    carry a sliding friction force ``m a`` (that is what keeps it rolling), a fraction ``grip`` of
    the most the sliding friction can give. MuJoCo's friction cones share the normal force between
    the friction directions, so less is left to bound the rolling torque:

    * elliptic cone: ``(F / mu_s N)^2 + (tau / mu_r N)^2 <= 1`` leaves ``sqrt(1 - grip^2)``;
    * pyramidal cone: the edge forces of all directions add up to the normal force, which leaves
      ``1 - grip``; its soft solution spreads force over unneeded edges too, which costs a further
      ``1 + PYRAMIDAL_RESIDUAL * grip`` (measured).

    With the ball's nearly hard contact (``contact_solimp``) a ball then stops within 1 % of the
    ideal distance at timesteps 2.5-10 ms for the defaults (grip 0.064), and within 3 % up to grip
    0.25 (tests/test_ball.py); beyond that the elliptic estimate fails.
    """
    if not 0 <= grip < 1:
        raise ValueError(f"a ball decelerating at {grip:g} of its sliding friction cannot roll")
    if cone == "elliptic":
        return 1.0 / math.sqrt(1.0 - grip * grip)
    if cone == "pyramidal":
        return (1.0 + PYRAMIDAL_RESIDUAL * grip) / (1.0 - grip)
    raise ValueError(f"no rolling-friction calibration for cone {cone!r}")


@dataclass(frozen=True)
class BallConfig:
    """The ball and how fast it stops rolling.

    ``rolling_deceleration`` (m/s^2) is what a freely rolling ball loses per second. For a solid
    sphere with a rolling-resistance torque ``mu_roll * m * g`` the ideal relation is
    ``a = mu_roll * g / (1.4 r)``; MuJoCo's friction cones transmit less than that torque, so the
    coefficient written into the model is the ideal one times :func:`rolling_gain`. The default
    0.5 m/s^2 stops a ball rolling at 1 m/s in 1.0 m (see docs/physics.md for the figure's source
    and the calibration). ``contact_solimp`` makes the ball's contacts nearly hard, so that the
    rolling resistance acts as a constant deceleration down to rest instead of fading into a slow
    exponential creep at low speed.
    """

    radius: float = BALL_RADIUS
    mass: float = BALL_MASS
    rolling_deceleration: float = 0.5
    sliding_friction: float = 0.8
    torsional_friction: float = 0.005
    contact_solimp: tuple[float, float, float] = (0.99, 0.99, 0.001)

    def validate(self) -> None:
        for name in ("radius", "mass", "rolling_deceleration", "sliding_friction"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"ball {name} must be positive, got {value!r}")
        if self.grip >= 1:
            raise ValueError(f"rolling_deceleration {self.rolling_deceleration} needs more than "
                             f"the sliding friction {self.sliding_friction} can give")
        d0, d1, width = self.contact_solimp
        if not (0 < d0 < 1 and 0 < d1 < 1 and width > 0):
            raise ValueError(f"ball contact_solimp must be (d0, d1, width) with 0 < d < 1 and "
                             f"width > 0, got {self.contact_solimp!r}")

    @property
    def ideal_rolling_friction(self) -> float:
        """Rolling friction coefficient (m) of the rigid-body formula: ``1.4 r a / g``."""
        return self.rolling_deceleration * 1.4 * self.radius / GRAVITY

    def rolling_friction_for(self, cone: str) -> float:
        """MuJoCo's rolling friction coefficient (m) that gives ``rolling_deceleration`` in a model
        with friction cone ``cone``."""
        return self.ideal_rolling_friction * rolling_gain(cone, self.grip)

    @property
    def grip(self) -> float:
        """Fraction of the sliding friction that rolling at ``rolling_deceleration`` uses."""
        return self.rolling_deceleration / (self.sliding_friction * GRAVITY)

    @property
    def rolling_friction(self) -> float:
        """MuJoCo's rolling friction coefficient (m) with the default (pyramidal) friction cone."""
        return self.rolling_friction_for(DEFAULT_CONE)

    def stopping_distance(self, speed: float) -> float:
        """Distance (m) a ball rolling at ``speed`` (m/s) covers before it stops."""
        return speed * speed / (2.0 * self.rolling_deceleration)


def build_ball(worldbody: ET.Element, config: BallConfig, pos: tuple[float, float],
               cone: str = DEFAULT_CONE) -> None:
    """Append the ball (a free body named ``ball``) to ``worldbody``; ``cone`` is the model's
    friction cone, which sets the rolling friction coefficient."""
    body = ET.SubElement(worldbody, "body", name="ball",
                         pos=f"{pos[0]:.9g} {pos[1]:.9g} {config.radius:.9g}")
    ET.SubElement(body, "freejoint", name="ball")
    ET.SubElement(body, "geom", name="ball", type="sphere", size=f"{config.radius:.9g}",
                  mass=f"{config.mass:.9g}", condim="6", rgba="1 0.95 0.9 1",
                  priority="1",
                  friction=f"{config.sliding_friction:.9g} {config.torsional_friction:.9g} "
                           f"{config.rolling_friction_for(cone):.9g}",
                  solimp=" ".join(f"{v:.9g}" for v in config.contact_solimp),
                  contype="1", conaffinity="1")
