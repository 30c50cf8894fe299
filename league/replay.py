"""Replay a stored tournament episode and check that it ends as it did (``soccer-marl replay``).

The episode row gives the seed, the two policies and the sides; the tournament row gives the
environment overrides. Replaying plays the episode again in a fresh environment and compares
each side's outcome and the length with the stored ones; with ``video`` it also writes the
episode to an mp4 or GIF through ``soccer_marl.video.EpisodeRecorder`` (rendering reads the
simulation, it does not change it). A replay reproduces its episode on the same code, build and
machine type, as the environment's determinism does (``docs/environment.md``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from league.db import EpisodeDB, check_database_path
from league.episodes import EpisodeResult, EpisodeRunner


@dataclass(frozen=True)
class Replay:
    """The stored and the replayed result of one episode."""

    episode_id: int
    tournament_id: int
    stored: EpisodeResult
    replayed: EpisodeResult
    video: dict[str, Any] | None = None
    #: with ``--web``: the digest of the state the viewer held at the end
    streamed: str | None = None

    @property
    def matches(self) -> bool:
        """Same outcome on both sides and the same length, and the same final state where the
        stored episode kept its digest."""
        a, b = self.stored, self.replayed
        same_state = a.final_state is None or a.final_state == b.final_state
        return same_state and (a.blue_outcome, a.red_outcome, a.steps) == (
            b.blue_outcome, b.red_outcome, b.steps)

    @property
    def streamed_matches(self) -> bool | None:
        """Whether the viewer ended on the stored final state (None: not streamed, or no state
        stored)."""
        if self.streamed is None or self.stored.final_state is None:
            return None
        return self.streamed == self.stored.final_state


def describe(result: EpisodeResult) -> str:
    """One line: who played which side and how it ended."""
    s = result.spec
    winner = result.winner_side or "nobody"
    return (f"blue {s.blue} ({result.blue_outcome}), red {s.red} ({result.red_outcome}); "
            f"{result.end}, won by {winner}, {result.steps} steps ({result.seconds:.1f} s)")


def load(db_path: str | Path, episode_id: int) -> tuple[int, EpisodeResult, dict[str, Any]]:
    """Episode ``episode_id`` of the database at ``db_path``: its tournament's id, the stored
    result and the tournament's environment overrides (KeyError: no such episode)."""
    check_database_path(db_path, must_exist=True)
    with EpisodeDB(db_path) as db:
        tournament_id, stored = db.episode(episode_id)
        env_config = db.tournament(tournament_id)["config"].get("env", {})
    return tournament_id, stored, env_config


def replay_web(db_path: str | Path, episode_id: int, *, host: str = "127.0.0.1",
               port: int | None = None, speed: float = 1.0, hold: float | None = None,
               log: Callable[[str], Any] = print) -> Replay:
    """Play episode ``episode_id`` again in the browser (``soccer-marl watch``'s viewer, the
    timeline scrubbing back over it), then hold its last state for ``hold`` seconds (None:
    until interrupted); the replay, with the digest of the state the viewer held at the end."""
    from league.watch import Broadcast
    from soccer_marl.web.studio import DEFAULT_PORT, WebStream

    tournament_id, stored, env_config = load(db_path, episode_id)
    runner = EpisodeRunner(env_config)
    try:
        runner.policies(stored.spec)  # a policy that cannot load fails before serving
        with WebStream(runner.env.world.model, host=host,
                       port=DEFAULT_PORT if port is None else port,
                       title=f"soccer-marl: episode {episode_id}") as stream:
            log(f"replaying episode {episode_id} at {stream.url} (Ctrl-C to stop)")
            broadcast = Broadcast(runner, stream, speed)
            replayed = broadcast.play(stored.spec, f"episode {episode_id}: {describe(stored)}")
            streamed = stream.streamed_digest()
            result = Replay(episode_id, tournament_id, stored, replayed, streamed=streamed)
            verdict = {True: "the viewer ends on the stored final state",
                       False: "the viewer's final state differs from the stored one",
                       None: "no final state stored to compare"}[result.streamed_matches]
            if not result.matches:
                verdict = f"the replay differs from the stored episode; {verdict}"
            log(f"episode {episode_id} replayed: {describe(replayed)}; {verdict}")
            stream.hold([*broadcast.lines(), verdict], hold)
            return result
    finally:
        runner.close()


def replay(db_path: str | Path, episode_id: int, video: str | Path | None = None,
           fps: float = 25.0, width: int = 640, height: int = 480,
           progress: bool = False) -> Replay:
    """Play episode ``episode_id`` of the database at ``db_path`` again; ``progress``: a
    progress bar on stderr (when it is a terminal)."""
    from soccer_marl.console import progress_bar

    tournament_id, stored, env_config = load(db_path, episode_id)
    recorder = None
    if video is None:
        runner = EpisodeRunner(env_config)
    else:
        from soccer_marl.video import EpisodeRecorder, check_fps, check_output

        check_output(video)
        check_fps(fps)
        runner = EpisodeRunner(env_config, render_mode="rgb_array",
                               render={"width": width, "height": height})
        recorder = EpisodeRecorder(runner.env, video, fps)
    try:
        with progress_bar(stored.steps, f"replaying episode {episode_id}", "step",
                          progress) as bar:
            replayed = runner.play(
                stored.spec, on_reset=None if recorder is None else lambda _: recorder.start(),
                on_step=lambda _: bar.update())
    finally:
        if recorder is not None:
            recorder.close()
        runner.close()
    info = None if recorder is None else {"path": str(recorder.out), "frames": recorder.frames,
                                          "fps": recorder.fps, "seconds": recorder.seconds}
    return Replay(episode_id, tournament_id, stored, replayed, info)
