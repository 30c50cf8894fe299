"""Tournament episodes on a Ray cluster (``soccer-marl tournament ... --ray auto|ADDRESS``).

The same episodes as the local worker processes (:func:`league.tournament.schedule`: the same
per-episode seeds, policy specs and sides), played by Ray actors, each keeping one
:class:`~league.episodes.EpisodeRunner` as a local worker does, so the results are the same
for the same seeds; only where they are played changes. ``auto`` joins the cluster Ray finds
(``RAY_ADDRESS``, or one ``ray start`` began on this machine) or starts one on this machine;
an ADDRESS (``HOST:PORT``, ``ray://HOST:PORT``) joins that cluster. A Ray already initialised in
this process is used as it is (and left running).

Policy files travel with the actors: a node whose file at the spec's path differs (or is
missing) gets the driver's bytes through Ray's object store, keyed by their sha256; the
package itself (``soccer-marl``) must be installed on every node. Ray is the optional extra
``pip install -e ".[ray]"`` (Ray core only).
"""

from __future__ import annotations

import contextlib
import dataclasses
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from league.episodes import EpisodeResult, EpisodeRunner, EpisodeSpec
from policies import file_sha256, is_policy_path

INSTALL_HINT = "pip install -e '.[ray]' (Ray core)"


def import_ray() -> Any:
    """The ``ray`` module; ValueError in one line when it is not installed."""
    try:
        import ray
    except ImportError:
        raise ValueError(f"--ray needs ray, which is not installed: {INSTALL_HINT}") from None
    return ray


@contextlib.contextmanager
def connected(address: str) -> Iterator[Any]:
    """``ray`` connected to the cluster ``address`` names (``auto``: see the module doc) for
    the block; a connection made here is closed at its end."""
    ray = import_ray()
    if ray.is_initialized():
        yield ray
        return
    try:
        if address == "auto":
            ray.init(include_dashboard=False, logging_level="WARNING", log_to_driver=False)
        else:
            ray.init(address=address, logging_level="WARNING", log_to_driver=False)
    except (ConnectionError, ValueError, RuntimeError) as exc:
        raise ValueError(f"cannot connect to Ray at {address!r}: "
                         f"{' '.join(str(exc).split())[:300]}") from None
    try:
        yield ray
    finally:
        ray.shutdown()


class EpisodeActor:
    """A Ray actor's episode runner: the local path of every policy file, then episodes."""

    def __init__(self, env_config: Mapping[str, Any],
                 files: Mapping[str, tuple[str, Any]]) -> None:
        import ray

        self.runner = EpisodeRunner(env_config)
        self._folder = tempfile.TemporaryDirectory(prefix="soccer-marl-policies-")
        self.paths: dict[str, str] = {}
        for spec, (sha, ref) in files.items():
            if Path(spec).is_file() and file_sha256(spec) == sha:
                continue  # this node sees the driver's file
            local = Path(self._folder.name) / f"{sha}{Path(spec).suffix}"
            if not local.exists():
                local.write_bytes(ray.get(ref))
            self.paths[spec] = str(local)

    def play(self, specs: Sequence[EpisodeSpec]) -> list[EpisodeResult]:
        """Play ``specs``; each result holds the spec as given (not the local file paths)."""
        out = []
        for spec in specs:
            local = dataclasses.replace(spec, a=self.paths.get(spec.a, spec.a),
                                        b=self.paths.get(spec.b, spec.b))
            out.append(dataclasses.replace(self.runner.play(local), spec=spec))
        return out


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text[:300] or type(exc).__name__


def play(specs: Sequence[EpisodeSpec], env_config: Mapping[str, Any], address: str,
         actors: int = 0, chunk: int = 4) -> Iterator[EpisodeResult]:
    """Results of ``specs`` played by ``actors`` Ray actors (0: one per CPU of the cluster) as
    they finish (any order); :class:`~soccer_marl.workers.WorkerError` when an actor fails."""
    from soccer_marl.workers import WorkerError

    with connected(address) as ray:
        from ray.util import ActorPool

        if actors < 1:
            actors = max(int(ray.cluster_resources().get("CPU", 1)), 1)
        files = {spec: (file_sha256(spec), ray.put(Path(spec).read_bytes()))
                 for spec in {s for e in specs for s in (e.a, e.b)}
                 if is_policy_path(spec) and Path(spec).is_file()}
        remote = ray.remote(num_cpus=1)(EpisodeActor)
        pool = ActorPool([remote.remote(dict(env_config), files)
                          for _ in range(min(actors, max(len(specs), 1)))])
        chunks = [list(specs[k:k + chunk]) for k in range(0, len(specs), chunk)]
        try:
            for results in pool.map_unordered(lambda actor, part: actor.play.remote(part),
                                               chunks):
                yield from results
        except ray.exceptions.RayError as exc:
            raise WorkerError(f"a Ray actor failed: {_one_line(exc)}") from None
