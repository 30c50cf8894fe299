"""``soccer-marl video``: record one episode between two policies to an mp4 (or a GIF).

The agent's policy drives the learner (``blue`` or the racer); in the dribble the opponent's
policy drives ``red`` inside the environment, as in training (respawned when it falls). Frames
come from the offscreen renderer every ``50 / fps`` walking cycles. mp4 goes through imageio and
its bundled ffmpeg (imageio-ffmpeg); ``.gif`` through Pillow. :class:`EpisodeRecorder` records
any environment made with ``render_mode="rgb_array"`` (``soccer-marl replay --video`` uses it).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from soccer_marl.envs.infos import outcome_name
from soccer_marl.physics_config import CYCLE_DT
from soccer_marl.rollout import play
from soccer_marl.skills import is_normalized


class _Mp4Sink:
    def __init__(self, path: Path, fps: float) -> None:
        try:
            import imageio.v2 as imageio
        except ImportError as exc:
            raise RuntimeError("writing mp4 needs imageio and imageio-ffmpeg (dependencies of "
                               "soccer-marl: reinstall it), or write a .gif") from exc
        try:
            self._writer = imageio.get_writer(str(path), fps=fps, codec="libx264",
                                              macro_block_size=8)
        except Exception as exc:  # imageio reports a missing ffmpeg backend in several ways
            raise RuntimeError(f"cannot write mp4 ({exc}): pip install imageio-ffmpeg, or "
                               f"write a .gif") from exc

    def append(self, frame: np.ndarray) -> None:
        self._writer.append_data(frame)

    def close(self) -> None:
        self._writer.close()


class _GifSink:
    def __init__(self, path: Path, fps: float) -> None:
        self._path, self._duration_ms = path, 1000.0 / fps
        self._frames: list[Any] = []

    def append(self, frame: np.ndarray) -> None:
        from PIL import Image

        self._frames.append(Image.fromarray(frame).quantize(colors=128))

    def close(self) -> None:
        if self._frames:
            self._frames[0].save(self._path, save_all=True, append_images=self._frames[1:],
                                 duration=self._duration_ms, loop=0)


#: The file types a recording can be written as.
SUFFIXES = (".mp4", ".gif")


def check_output(out: str | Path) -> Path:
    """``out`` as a path where a recording can be written: it must end in .mp4 or .gif, not be
    a directory, and its folder must exist or be creatable (ValueError otherwise)."""
    from soccer_marl.files import check_output_file

    return check_output_file(out, SUFFIXES)


def check_fps(fps: float) -> float:
    """``fps`` if it is a positive frame rate (ValueError otherwise)."""
    if not fps > 0 or not np.isfinite(fps):
        raise ValueError(f"fps must be a positive number, got {fps}")
    return fps


class EpisodeRecorder:
    """Writes the frames of an environment made with ``render_mode="rgb_array"`` while it
    runs: one at :meth:`start` (after the reset) and one every ``50 / fps`` walking cycles
    (through the environment's ``cycle_hook``) until :meth:`close`."""

    def __init__(self, env: Any, out: str | Path, fps: float = 25.0) -> None:
        self.env, self.out = env, check_output(out)
        self.every = max(1, round(1.0 / (check_fps(fps) * CYCLE_DT)))
        self.fps = 1.0 / (self.every * CYCLE_DT)
        self.out.parent.mkdir(parents=True, exist_ok=True)
        self._sink = (_Mp4Sink(self.out, self.fps) if self.out.suffix.lower() == ".mp4"
                      else _GifSink(self.out, self.fps))
        self.cycles = self.frames = 0

    def start(self) -> None:
        """The first frame, then one every ``every`` cycles."""
        self._append()
        self.env.cycle_hook = self._grab

    def _append(self) -> None:
        self._sink.append(self.env.render())
        self.frames += 1

    def _grab(self) -> None:
        self.cycles += 1
        if self.cycles % self.every == 0:
            self._append()

    @property
    def seconds(self) -> float:
        """Simulated seconds recorded."""
        return self.cycles * CYCLE_DT

    def close(self) -> None:
        """Stop recording and finish the file."""
        self.env.cycle_hook = None
        self._sink.close()


#: Each task's default learner and opponent (None: the task has none).
DEFAULTS: dict[str, tuple[str, str | None]] = {
    "racing": ("straight", None), "dribble": ("scripted", "scripted"),
    "game": ("scripted-player", "scripted-player")}


def record(task: str, agent: str, opponent: str | None, out: str | Path, seconds: float,
           seed: int = 0, fps: float = 25.0, width: int = 640, height: int = 480,
           progress: bool = False) -> dict[str, Any]:
    """Simulate one episode (at most ``seconds``) and write its frames to ``out``; everything
    is checked (the output, the frame rate, both policies) before the simulation starts.
    ``opponent`` None: the task's default (:data:`DEFAULTS`: the scripted dribbler, as ``eval
    dribble``'s; the scripted player in the game). ``progress``: a progress bar on stderr (when
    it is a terminal)."""
    from policies import make_policy
    from soccer_marl.console import progress_bar
    from soccer_marl.envs.parallel_env import SoccerEnv

    check_output(out)
    check_fps(fps)
    if not seconds > 0:
        raise ValueError(f"seconds must be positive, got {seconds}")
    if task == "racing" and opponent is not None:
        raise ValueError("the racing task has no opponent")
    learner = make_policy(agent, seed=seed, task=task)
    kwargs: dict[str, Any] = {}
    if task not in DEFAULTS:
        raise ValueError(f"unknown task {task!r}; expected one of {list(DEFAULTS)}")
    default_opponent = DEFAULTS[task][1]
    if default_opponent is not None:
        kwargs["opponent"] = make_policy(opponent or default_opponent, seed=seed + 1, task=task)
    env = SoccerEnv(task, render_mode="rgb_array",
                    normalized_actions=is_normalized(learner),
                    render={"width": width, "height": height}, **kwargs)
    (name,) = env.possible_agents
    info: dict[str, Any] = {}
    recorder = None
    try:
        recorder = EpisodeRecorder(env, out, fps)
        limit = round(seconds / env.config.step_seconds)
        with progress_bar(limit, f"recording {recorder.out.name}", "step", progress) as bar:
            episode = play(env, {name: learner}, seed=seed, max_steps=limit,
                           on_reset=lambda *_: recorder.start(),
                           on_step=lambda _: bar.update())
        info = episode.infos[name] if episode.steps else {}
    finally:
        if recorder is not None:
            recorder.close()
        env.close()
    assert recorder is not None
    return {"path": str(recorder.out), "frames": recorder.frames, "fps": recorder.fps,
            "seconds": recorder.seconds,
            "outcome": outcome_name(info) if info.get("outcome") else "recording_limit"}


def _command(args: argparse.Namespace) -> int:
    agent = args.policy or DEFAULTS[args.task][0]
    result = record(args.task, agent, args.opponent, args.out, args.seconds, args.seed,
                    args.fps, args.width, args.height, progress=not args.no_progress)
    print(f"wrote {result['path']}: {result['frames']} frames at {result['fps']:.0f} fps, "
          f"{result['seconds']:.1f} s simulated, outcome {result['outcome']}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``video`` to the top-level parser."""
    from soccer_marl.arguments import non_negative_int, output_file, positive_float, positive_int
    p = sub.add_parser("video", help="record an episode between two policies (mp4 or gif)")
    p.add_argument("--task", choices=tuple(DEFAULTS), default="dribble",
                   help="the task played (the game: on its pitch, with goals)")
    p.add_argument("policy", nargs="?", metavar="POLICY",
                   help="the learner's policy: a registered name (ppo-dribble, scripted, "
                        "straight, random, ...), a policy file or package.module:factory "
                        "(default: scripted for the dribble, scripted-player for the game, "
                        "straight for racing)")
    p.add_argument("--opponent",
                   help="the dribble's or the game's opponent: a policy name or file "
                        "(default: scripted, in the game scripted-player)")
    p.add_argument("--out", type=output_file(*SUFFIXES), default="episode.mp4",
                   help="the video file, .mp4 or .gif")
    p.add_argument("--seconds", type=positive_float, default=30.0,
                   help="longest recording (simulated seconds)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="the episode's reset seed")
    p.add_argument("--fps", type=positive_float, default=25.0,
                   help="frames per simulated second (at most 50, one per walking cycle)")
    p.add_argument("--width", type=positive_int, default=640, help="frame width in pixels")
    p.add_argument("--height", type=positive_int, default=480, help="frame height in pixels")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_command)
