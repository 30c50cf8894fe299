"""Live matches in the browser: ``soccer-marl watch A B``.

Two policies (or two teams' lineups) play the tournament's episodes (:class:`EpisodeRunner`,
sides swapped every other episode) while every walking cycle's state goes to MuJoCo Studio's
web viewer (:class:`soccer_marl.web.studio.WebStream`), paced to real time times ``speed``
(0: as fast as it plays). An overlay gives the episode, its clock, the score (the episodes won
so far by A and by B: dribbles, or goals in the game), the outcome, each robot's walk request,
the blue agent's reward terms and the curriculum level. Pausing in the browser stops the game's
clock, and the timeline scrubs back over what was shown; after the last episode the viewer
holds its final state until the command is interrupted (or ``hold`` seconds have passed).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from league.episodes import EpisodeResult, EpisodeRunner, EpisodeSpec
from soccer_marl.envs.infos import outcome_name
from soccer_marl.web.studio import DEFAULT_PORT, WebStream

#: Reward terms shown in the overlay: the largest few by size this step.
SHOWN_TERMS = 4


def overlay_lines(env: Any, header: str, infos: dict[str, dict[str, Any]] | None) -> list[str]:
    """The overlay's text for ``env`` now: ``header``, the clock, each robot's walk request,
    and from the last step's ``infos`` the first agent's largest reward terms, the outcome (or
    the score) and the curriculum level."""
    roster = env.task.roster
    lines = [header, f"clock {env.world.data.time:6.1f} s"]
    for i, walker in enumerate(env.walkers):
        ux, uy, ut = walker.engine.request
        lines.append(f"{roster.names[i]:>7} walk {ux:+.2f} {uy:+.2f} m/s {ut:+.2f} rad/s")
    if not infos:
        return lines
    agent = next(iter(infos))
    info = infos[agent]
    terms = sorted(((k.split("/", 1)[1], v) for k, v in info.items()
                    if k.startswith("reward/")), key=lambda kv: -abs(kv[1]))
    shown = ", ".join(f"{k} {v:+.3f}" for k, v in terms[:SHOWN_TERMS] if v)
    if shown:
        lines.append(f"{agent} reward: {shown}")
    level = info.get("curriculum/spawn_level", -1)
    if level is not None and level >= 0:
        lines.append(f"curriculum level {int(level)}")
    ends = {a: outcome_name(i) for a, i in infos.items() if i.get("outcome")}
    if ends:
        lines.append("ended: " + ", ".join(f"{a} {o}" for a, o in ends.items()))
    return lines


@dataclass
class Pacer:
    """Keeps the stream at real time times ``speed`` (0: no waiting)."""

    speed: float = 1.0
    _start_wall: float = field(default=0.0, init=False)
    _start_sim: float = field(default=0.0, init=False)

    def restart(self, sim_time: float) -> None:
        self._start_wall, self._start_sim = time.perf_counter(), sim_time

    def wait(self, sim_time: float, factor: float = 1.0) -> None:
        """Sleep until ``sim_time`` is due (``factor``: the browser's speed setting)."""
        rate = self.speed * factor
        if rate <= 0:
            return
        due = self._start_wall + (sim_time - self._start_sim) / rate
        delay = due - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
        elif delay < -0.5:  # far behind (a slow machine): do not race to catch up
            self.restart(sim_time)


class Broadcast:
    """Streams an :class:`EpisodeRunner`'s environment, cycle by cycle, to a
    :class:`WebStream`."""

    def __init__(self, runner: EpisodeRunner, stream: WebStream, speed: float = 1.0) -> None:
        self.runner, self.stream = runner, stream
        self.pacer = Pacer(speed)
        self.header = ""
        self.infos: dict[str, dict[str, Any]] | None = None

    def lines(self) -> list[str]:
        return overlay_lines(self.runner.env, self.header, self.infos)

    def _cycle(self) -> None:
        env, stream = self.runner.env, self.stream
        stream.show(env.world.data, self.lines())
        paused = False
        while stream.paused and stream.running:  # the browser holds the clock
            paused = True
            stream.show(None, self.lines())
            time.sleep(1 / 30)
        if paused:
            self.pacer.restart(env.world.data.time)
        self.pacer.wait(env.world.data.time, stream.speed)

    def play(self, spec: EpisodeSpec, header: str) -> EpisodeResult:
        """Play ``spec``, streaming it."""
        env = self.runner.env
        self.header, self.infos = header, None

        def started(_: Any) -> None:
            self.pacer.restart(env.world.data.time)
            self.stream.show(env.world.data, self.lines())
            env.cycle_hook = self._cycle

        def stepped(step: Any) -> None:
            self.infos = step.infos

        try:
            return self.runner.play(spec, on_reset=started, on_step=stepped)
        finally:
            env.cycle_hook = None


def describe_end(result: EpisodeResult) -> str:
    """The overlay's last line for a finished episode."""
    winner = result.winner_side
    return (f"{result.end}: {winner} wins" if winner else result.end) + \
        f" after {result.seconds:.1f} s"


def score(results: list[EpisodeResult], a: str, b: str) -> str:
    """The episodes won so far by A and by B (dribbles, or goals in the game)."""
    wins = [r.winner for r in results]
    return f"score {a} {wins.count('a')} - {wins.count('b')} {b}"


def watch(a: str, b: str, *, task: str = "dribble", team_size: int = 1, seed: int = 0,
          episodes: int = 1, max_steps: int | None = None, speed: float = 1.0,
          host: str = "127.0.0.1", port: int = DEFAULT_PORT, hold: float | None = None,
          log: Callable[[str], Any] = print) -> list[EpisodeResult]:
    """Play ``episodes`` episodes of A against B (seeds ``seed``, ``seed + 1``, ...; A blue
    in the even ones) in the browser; the results. The policies are loaded, and the port
    checked, before the viewer starts."""
    env_config: dict[str, Any] = {"task": task}
    if team_size != 1:
        env_config["team_size"] = team_size
    if max_steps is not None:
        env_config["max_steps"] = max_steps
    runner = EpisodeRunner(env_config)
    specs = [EpisodeSpec(i, seed + i, a, b, "blue" if i % 2 == 0 else "red")
             for i in range(episodes)]
    try:
        runner.policies(specs[0])  # a bad spec fails here, before anything is served
        with WebStream(runner.env.world.model, host=host, port=port,
                       title=f"soccer-marl: {a} vs {b}") as stream:
            log(f"watching {a} against {b} at {stream.url} (Ctrl-C to stop)")
            broadcast = Broadcast(runner, stream, speed)
            results: list[EpisodeResult] = []
            for spec in specs:
                header = (f"episode {spec.index + 1}/{episodes}, seed {spec.seed}: "
                          f"blue {spec.blue}, red {spec.red}; {score(results, a, b)}")
                result = broadcast.play(spec, header)
                results.append(result)
                log(f"episode {spec.index + 1}: {describe_end(result)}; "
                    f"{score(results, a, b)}")
            stream.hold([*broadcast.lines(), describe_end(results[-1])], hold)
            return results
    finally:
        runner.close()
