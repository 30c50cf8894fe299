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

from soccer_marl.world.physics_config import CYCLE_DT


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


def check_output(out: str | Path) -> Path:
    """``out`` as a path, which must end in .mp4 or .gif."""
    out = Path(out)
    if out.suffix.lower() not in (".mp4", ".gif"):
        raise ValueError(f"--out must end in .mp4 or .gif, got {out.name!r}")
    return out


class EpisodeRecorder:
    """Writes the frames of an environment made with ``render_mode="rgb_array"`` while it
    runs: one at :meth:`start` (after the reset) and one every ``50 / fps`` walking cycles
    (through the environment's ``cycle_hook``) until :meth:`close`."""

    def __init__(self, env: Any, out: str | Path, fps: float = 25.0) -> None:
        self.env, self.out = env, check_output(out)
        self.every = max(1, round(1.0 / (fps * CYCLE_DT)))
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


def record(task: str, agent: str, opponent: str | None, out: str | Path, seconds: float,
           seed: int = 0, fps: float = 25.0, width: int = 640, height: int = 480
           ) -> dict[str, Any]:
    """Simulate one episode (at most ``seconds``) and write its frames to ``out``."""
    from policies import make_policy
    from soccer_marl.envs.parallel_env import SoccerEnv

    check_output(out)
    if task == "racing" and opponent is not None:
        raise ValueError("the racing task has no opponent")
    learner = make_policy(agent, seed=seed)
    kwargs: dict[str, Any] = {}
    if task == "dribble":
        kwargs["opponent"] = make_policy(opponent or "frozen", seed=seed + 1)
    env = SoccerEnv(task, render_mode="rgb_array",
                    normalized_actions=bool(getattr(learner, "normalized", False)),
                    render={"width": width, "height": height}, **kwargs)
    (name,) = env.possible_agents
    info: dict[str, Any] = {}
    recorder = None
    try:
        obs, _ = env.reset(seed=seed)
        learner.reset()
        recorder = EpisodeRecorder(env, out, fps)
        recorder.start()
        limit = round(seconds / env.config.step_seconds)
        for _ in range(limit):
            obs, _, _, _, infos = env.step({name: learner.act(obs[name])})
            info = infos[name]
            if not env.agents:
                break
    finally:
        if recorder is not None:
            recorder.close()
        env.close()
    assert recorder is not None
    return {"path": str(recorder.out), "frames": recorder.frames, "fps": recorder.fps,
            "seconds": recorder.seconds, "outcome": info.get("outcome", "recording_limit")}


def _command(args: argparse.Namespace) -> int:
    agent = args.agent or ("scripted" if args.task == "dribble" else "straight")
    result = record(args.task, agent, args.opponent, args.out, args.seconds, args.seed,
                    args.fps, args.width, args.height)
    print(f"wrote {result['path']}: {result['frames']} frames at {result['fps']:.0f} fps, "
          f"{result['seconds']:.1f} s simulated, outcome {result['outcome']}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``video`` to the top-level parser."""
    p = sub.add_parser("video", help="record an episode between two policies (mp4 or gif)")
    p.add_argument("--task", choices=("dribble", "racing"), default="dribble")
    p.add_argument("--agent", help="the learner's policy: frozen, scripted, straight, random or "
                                   "package.module:factory (default: scripted / straight)")
    p.add_argument("--opponent", help="dribble only: the opponent's policy (default frozen)")
    p.add_argument("--out", default="episode.mp4", help="output file, .mp4 or .gif")
    p.add_argument("--seconds", type=float, default=30.0, help="longest recording (simulated)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--fps", type=float, default=25.0)
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.set_defaults(func=_command)
