"""The field: a flat ground plane with the racing track, the dribble area or a soccer pitch.

Lines are visual only (no contact). The racing track runs from x = 0 (start) to x = 18 (finish),
|y| <= 2; the dribble area is x in [-4, 4], y in [-3, 3]; a soccer pitch (``"soccer"``) has its
lines and two solid goals (:mod:`soccer_marl.world.pitch`).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Literal

from soccer_marl.world.pitch import Pitch, build_pitch

Arena = Literal["racing", "dribble", "soccer", "none"]

LINE_WIDTH = 0.05
LINE_HEIGHT = 0.001


@dataclass(frozen=True)
class Rect:
    """An axis-aligned rectangle on the ground (m)."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float

    def contains(self, x: float, y: float, scale: float = 1.0) -> bool:
        """Whether (x, y) lies inside the rectangle scaled about its centre by ``scale``."""
        cx, cy = (self.x_min + self.x_max) / 2, (self.y_min + self.y_max) / 2
        hx, hy = (self.x_max - self.x_min) / 2 * scale, (self.y_max - self.y_min) / 2 * scale
        return abs(x - cx) <= hx and abs(y - cy) <= hy


RACING_TRACK = Rect(0.0, 18.0, -2.0, 2.0)
DRIBBLE_AREA = Rect(-4.0, 4.0, -3.0, 3.0)


def _line(worldbody: ET.Element, name: str, x0: float, y0: float, x1: float, y1: float,
          rgba: str) -> None:
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    hx = max(abs(x1 - x0) / 2, LINE_WIDTH / 2)
    hy = max(abs(y1 - y0) / 2, LINE_WIDTH / 2)
    ET.SubElement(worldbody, "geom", name=name, type="box", pos=f"{cx:.6g} {cy:.6g} 0",
                  size=f"{hx:.6g} {hy:.6g} {LINE_HEIGHT:.6g}", rgba=rgba,
                  contype="0", conaffinity="0", group="1")


def _rect_lines(worldbody: ET.Element, prefix: str, r: Rect, rgba: str) -> None:
    _line(worldbody, f"{prefix}_south", r.x_min, r.y_min, r.x_max, r.y_min, rgba)
    _line(worldbody, f"{prefix}_north", r.x_min, r.y_max, r.x_max, r.y_max, rgba)
    _line(worldbody, f"{prefix}_west", r.x_min, r.y_min, r.x_min, r.y_max, rgba)
    _line(worldbody, f"{prefix}_east", r.x_max, r.y_min, r.x_max, r.y_max, rgba)


def build_field(worldbody: ET.Element, arena: Arena, friction: float,
                pitch: Pitch | None = None) -> None:
    """Append the ground plane and the arena's lines (and, for ``"soccer"``, ``pitch``'s goals;
    default RoboCup 3D's)."""
    ET.SubElement(worldbody, "geom", name="ground", type="plane", size="0 0 0.05",
                  material="grass", friction=f"{friction:.6g} 0.005 0.0001",
                  contype="1", conaffinity="1")
    white = "1 1 1 1"
    if arena == "racing":
        r = RACING_TRACK
        _line(worldbody, "track_south", r.x_min, r.y_min, r.x_max, r.y_min, "0.05 0.05 0.05 1")
        _line(worldbody, "track_north", r.x_min, r.y_max, r.x_max, r.y_max, "0.05 0.05 0.05 1")
        _line(worldbody, "track_start", r.x_min, r.y_min, r.x_min, r.y_max, "0.1 0.9 0.1 1")
        _line(worldbody, "track_finish", r.x_max, r.y_min, r.x_max, r.y_max, "0.9 0.1 0.1 1")
    elif arena == "dribble":
        _rect_lines(worldbody, "area", DRIBBLE_AREA, white)
        _line(worldbody, "area_centre", 0.0, DRIBBLE_AREA.y_min, 0.0, DRIBBLE_AREA.y_max,
              "1 1 1 0.5")
    elif arena == "soccer":
        build_pitch(worldbody, pitch or Pitch())
    elif arena != "none":
        raise ValueError(f"unknown arena {arena!r}; expected 'racing', 'dribble', 'soccer' or "
                         f"'none'")
