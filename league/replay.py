"""Replay a stored tournament episode and check that it ends as it did (``soccer-marl replay``).

The episode row gives the seed, the two policies and the sides; the tournament row gives the
environment overrides. Replaying plays the episode again in a fresh environment and compares
each side's outcome and the length with the stored ones; with ``video`` it also writes the
episode to an mp4 or GIF through ``soccer_marl.video.EpisodeRecorder`` (rendering reads the
simulation, it does not change it). A replay reproduces its episode on the same code, build and
machine type, as the environment's determinism does (``docs/environment.md``).
"""

from __future__ import annotations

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

    @property
    def matches(self) -> bool:
        """Same outcome on both sides and the same length."""
        a, b = self.stored, self.replayed
        return (a.blue_outcome, a.red_outcome, a.steps) == (b.blue_outcome, b.red_outcome,
                                                            b.steps)


def describe(result: EpisodeResult) -> str:
    """One line: who played which side and how it ended."""
    s = result.spec
    winner = result.winner_side or "nobody"
    return (f"blue {s.blue} ({result.blue_outcome}), red {s.red} ({result.red_outcome}); "
            f"{result.end}, won by {winner}, {result.steps} steps ({result.seconds:.1f} s)")


def replay(db_path: str | Path, episode_id: int, video: str | Path | None = None,
           fps: float = 25.0, width: int = 640, height: int = 480,
           progress: bool = False) -> Replay:
    """Play episode ``episode_id`` of the database at ``db_path`` again; ``progress``: a
    progress bar on stderr (when it is a terminal)."""
    from soccer_marl.console import progress_bar

    check_database_path(db_path, must_exist=True)
    with EpisodeDB(db_path) as db:
        tournament_id, stored = db.episode(episode_id)
        env_config = db.tournament(tournament_id)["config"].get("env", {})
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
                on_step=bar.update)
    finally:
        if recorder is not None:
            recorder.close()
        runner.close()
    info = None if recorder is None else {"path": str(recorder.out), "frames": recorder.frames,
                                          "fps": recorder.fps, "seconds": recorder.seconds}
    return Replay(episode_id, tournament_id, stored, replayed, info)
