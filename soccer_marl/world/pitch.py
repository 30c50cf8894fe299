"""A soccer pitch with goals: its dimensions, its lines and goals in the scene, and the goal rule.

The RoboCup 3D field is rcssserver3d's (``naosoccersim.rb``): 30 x 20 m, goals 2.1 m wide
(between the posts), 0.8 m high (under the bar) and 0.6 m deep, penalty areas 1.8 x 3.9 m, a
centre circle of radius 2 m. Smaller pitches keep its goals (``PITCHES["1v1"]``: 9 x 6 m). The
field's centre is the origin; its length runs along x, the goal lines at ``x = +-length / 2``.

The goals are solid for the ball and the robots: two posts and a bar (cylinders of
``post_radius``, their fronts on the goal line, just outside the mouth, so that the mouth
is ``goal_width`` clear) and a net (thin boxes: back, sides and roof) behind the line. The lines
are visual only, as the dribble area's are.

The goal rule (:meth:`Pitch.goal`): a goal is the ball wholly over the goal line between the
posts and under the bar: its centre past the line by more than its radius, within the mouth's
half width and below the bar, and not past the back of the net (a ball that went round the
goal is behind it, not in it).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

LINE_WIDTH = 0.05
LINE_HEIGHT = 0.001
NET_THICKNESS = 0.02
WHITE = "1 1 1 1"
NET = "0.9 0.9 0.9 0.35"
#: Collision bits of the goals: the world's (``robot.mjcf.WORLD_BIT``), so the ball and every
#: robot touch them.
SOLID = ("1", "1")


@dataclass(frozen=True)
class Pitch:
    """A pitch's dimensions (m)."""

    length: float = 30.0
    width: float = 20.0
    goal_width: float = 2.1  # between the posts' inner faces
    goal_height: float = 0.8  # ground to the bar's underside
    goal_depth: float = 0.6  # goal line to the back of the net
    post_radius: float = 0.05  # posts and bar (rcssserver3d does not set one: ours)
    penalty_length: float = 1.8  # from the goal line into the field
    penalty_width: float = 3.9
    centre_circle_radius: float = 2.0

    def __post_init__(self) -> None:
        for name in ("length", "width", "goal_width", "goal_height", "goal_depth",
                     "post_radius", "penalty_length", "penalty_width", "centre_circle_radius"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"pitch {name} must be a positive number of metres, got "
                                 f"{value!r}")
        if self.goal_width + 2 * self.post_radius >= self.width:
            raise ValueError(f"the goal ({self.goal_width} m and its posts) does not fit the "
                             f"pitch's width of {self.width} m")
        if self.penalty_width >= self.width or 2 * self.penalty_length >= self.length:
            raise ValueError("the penalty areas do not fit the pitch")
        if 2 * self.centre_circle_radius >= min(self.length, self.width):
            raise ValueError("the centre circle does not fit the pitch")

    @property
    def half_length(self) -> float:
        return self.length / 2

    @property
    def half_width(self) -> float:
        return self.width / 2

    def goal(self, ball: tuple[float, float, float] | list[float], radius: float) -> int:
        """The goal the ball ``(x, y, z)`` of ``radius`` is in: +1 the goal at ``x = +length/2``,
        -1 the one at ``x = -length/2``, 0 none (the rule in the module's docstring)."""
        x, y, z = (float(v) for v in ball)
        past = abs(x) - self.half_length
        if radius < past <= self.goal_depth and abs(y) < self.goal_width / 2 \
                and z < self.goal_height:
            return 1 if x > 0 else -1
        return 0

    def in_field(self, x: float, y: float) -> bool:
        """Whether ``(x, y)`` lies on the field, its lines included."""
        return abs(x) <= self.half_length and abs(y) <= self.half_width


#: The pitches by name: RoboCup 3D's field and a 1v1 pitch with the same goals.
PITCHES: dict[str, Pitch] = {
    "robocup": Pitch(),
    "1v1": Pitch(length=9.0, width=6.0, penalty_length=1.0, penalty_width=3.0,
                 centre_circle_radius=1.0),
}


def pitch_named(name: str) -> Pitch:
    """The pitch ``name`` of :data:`PITCHES`, or a ValueError listing them."""
    if name not in PITCHES:
        raise ValueError(f"unknown pitch {name!r}; pitches: {', '.join(PITCHES)}")
    return PITCHES[name]


def _box(worldbody: ET.Element, name: str, centre: tuple[float, float, float],
         half: tuple[float, float, float], rgba: str, solid: bool) -> None:
    contype, conaffinity = SOLID if solid else ("0", "0")
    ET.SubElement(worldbody, "geom", name=name, type="box",
                  pos=" ".join(f"{c:.6g}" for c in centre),
                  size=" ".join(f"{h:.6g}" for h in half), rgba=rgba, contype=contype,
                  conaffinity=conaffinity, group="1")


def _line(worldbody: ET.Element, name: str, x0: float, y0: float, x1: float, y1: float) -> None:
    hx = max(abs(x1 - x0) / 2, LINE_WIDTH / 2)
    hy = max(abs(y1 - y0) / 2, LINE_WIDTH / 2)
    _box(worldbody, name, ((x0 + x1) / 2, (y0 + y1) / 2, 0.0), (hx, hy, LINE_HEIGHT), WHITE,
         solid=False)


def _circle(worldbody: ET.Element, name: str, radius: float, segments: int = 32) -> None:
    """A circle about the centre spot as ``segments`` thin boxes."""
    half = radius * math.tan(math.pi / segments) + LINE_WIDTH / 2
    for k in range(segments):
        a = 2 * math.pi * (k + 0.5) / segments
        ET.SubElement(worldbody, "geom", name=f"{name}_{k}", type="box",
                      pos=f"{radius * math.cos(a):.6g} {radius * math.sin(a):.6g} 0",
                      euler=f"0 0 {math.degrees(a) + 90:.6g}",
                      size=f"{half:.6g} {LINE_WIDTH / 2:.6g} {LINE_HEIGHT:.6g}", rgba=WHITE,
                      contype="0", conaffinity="0", group="1")


def _lines(worldbody: ET.Element, p: Pitch) -> None:
    hl, hw = p.half_length, p.half_width
    _line(worldbody, "touch_south", -hl, -hw, hl, -hw)
    _line(worldbody, "touch_north", -hl, hw, hl, hw)
    _line(worldbody, "halfway", 0.0, -hw, 0.0, hw)
    _circle(worldbody, "centre_circle", p.centre_circle_radius)
    for side, s in (("west", -1.0), ("east", 1.0)):
        _line(worldbody, f"goal_line_{side}", s * hl, -hw, s * hl, hw)
        inner = s * (hl - p.penalty_length)
        half = p.penalty_width / 2
        _line(worldbody, f"penalty_{side}_front", inner, -half, inner, half)
        _line(worldbody, f"penalty_{side}_south", inner, -half, s * hl, -half)
        _line(worldbody, f"penalty_{side}_north", inner, half, s * hl, half)


def _goal(worldbody: ET.Element, p: Pitch, side: str, s: float) -> None:
    """Posts and bar on the goal line at ``x = s * length / 2``, the net behind it."""
    x = s * (p.half_length + p.post_radius)  # the posts' front on the line
    r, w, h, d = p.post_radius, p.goal_width / 2, p.goal_height, p.goal_depth
    rgba = WHITE
    for post, y in (("south", -(w + r)), ("north", w + r)):
        ET.SubElement(worldbody, "geom", name=f"goal_{side}_post_{post}", type="cylinder",
                      pos=f"{x:.6g} {y:.6g} {(h + r) / 2:.6g}",
                      size=f"{r:.6g} {(h + r) / 2:.6g}", rgba=rgba, contype=SOLID[0],
                      conaffinity=SOLID[1], group="1")
    ET.SubElement(worldbody, "geom", name=f"goal_{side}_bar", type="cylinder",
                  pos=f"{x:.6g} 0 {h + r:.6g}", euler="90 0 0",
                  size=f"{r:.6g} {w + 2 * r:.6g}", rgba=rgba, contype=SOLID[0],
                  conaffinity=SOLID[1], group="1")
    t = NET_THICKNESS / 2
    line = s * p.half_length
    back = s * (p.half_length + d + t)
    mid = (line + s * (p.half_length + d)) / 2
    _box(worldbody, f"goal_{side}_net_back", (back, 0.0, h / 2), (t, w + t, h / 2), NET, True)
    for net, y in (("south", -(w + t)), ("north", w + t)):
        _box(worldbody, f"goal_{side}_net_{net}", (mid, y, h / 2), (d / 2, t, h / 2), NET, True)
    _box(worldbody, f"goal_{side}_net_roof", (mid, 0.0, h + t), (d / 2, w + t, t), NET, True)


def build_pitch(worldbody: ET.Element, p: Pitch) -> None:
    """Append the pitch's lines and both goals (the ground plane is the field's)."""
    _lines(worldbody, p)
    for side, s in (("west", -1.0), ("east", 1.0)):
        _goal(worldbody, p, side, s)
