"""Who plays: two teams of players, each player one robot of the world.

Blue attacks +x, red attacks -x. A roster of team size ``n`` has ``2 n`` players in world order,
blue's first: with ``n = 1`` they are named ``"blue"`` and ``"red"`` (the 1v1 dribble's agent
names), otherwise ``"blue_0" .. "blue_{n-1}"``, then ``"red_0" .. "red_{n-1}"``. Everything a
task says about teammates and opponents goes through :class:`Roster`, so that no task counts
robots by hand.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

#: The teams, in world order, and the direction each attacks along x.
TEAMS = ("blue", "red")
ATTACK_SIGN = {"blue": 1.0, "red": -1.0}
#: The largest team the 8 x 6 m dribble area holds (the spawns are checked for it too).
MAX_TEAM_SIZE = 3


@dataclass(frozen=True)
class Player:
    """One player: its team, its index in the team, its robot (world order) and its name."""

    team: str
    index: int
    robot: int
    name: str

    @property
    def sign(self) -> float:
        """+1 when the player attacks +x (blue), -1 when it attacks -x (red)."""
        return ATTACK_SIGN[self.team]


@dataclass(frozen=True)
class Roster:
    """Two teams of ``team_size`` players each."""

    team_size: int = 1

    def __post_init__(self) -> None:
        if isinstance(self.team_size, bool) or not isinstance(self.team_size, int) \
                or not 1 <= self.team_size <= MAX_TEAM_SIZE:
            raise ValueError(f"team_size must be an integer from 1 to {MAX_TEAM_SIZE}, got "
                             f"{self.team_size!r}")

    @cached_property
    def players(self) -> tuple[Player, ...]:
        """Every player, in world order."""
        n = self.team_size
        return tuple(Player(team, i, t * n + i, team if n == 1 else f"{team}_{i}")
                     for t, team in enumerate(TEAMS) for i in range(n))

    @property
    def names(self) -> tuple[str, ...]:
        """The players' names, in world order."""
        return tuple(p.name for p in self.players)

    @cached_property
    def signs(self) -> tuple[float, ...]:
        """Each robot's attacking direction along x, in world order."""
        return tuple(p.sign for p in self.players)

    def team(self, robot: int) -> str:
        """The team of robot ``robot``."""
        return self.players[robot].team

    def members(self, team: str) -> tuple[int, ...]:
        """The robots of ``team``, in order."""
        if team not in TEAMS:
            raise ValueError(f"unknown team {team!r}; teams are {list(TEAMS)}")
        start = TEAMS.index(team) * self.team_size
        return tuple(range(start, start + self.team_size))

    @cached_property
    def _teammates(self) -> tuple[tuple[int, ...], ...]:
        return tuple(tuple(r for r in self.members(p.team) if r != p.robot)
                     for p in self.players)

    @cached_property
    def _opponents(self) -> tuple[tuple[int, ...], ...]:
        return tuple(self.members(TEAMS[1 - TEAMS.index(p.team)]) for p in self.players)

    def teammates(self, robot: int) -> tuple[int, ...]:
        """The other robots of ``robot``'s team, in order."""
        return self._teammates[robot]

    def opponents(self, robot: int) -> tuple[int, ...]:
        """The robots of the other team, in order."""
        return self._opponents[robot]
