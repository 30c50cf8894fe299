"""CMA-ES over parameters scaled to the unit box, scored in parallel, robust to lucky draws.

The walk (``soccer_marl.walking.tuning``) and the kick (``soccer_marl.walking.kick_tuning``) are
tuned the same way, as the paper's team and UT Austin Villa tuned theirs: every candidate of a
generation is scored on the same seed, the seeds change each generation, and at the end the
distribution's mean and the best candidates of the run are scored again on fresh seeds, the
best of them chosen (the mean is more robust than the luckiest candidate of one generation).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import yaml

from soccer_marl.files import write_text_atomic
from soccer_marl.workers import WorkerPool

P = TypeVar("P")
Bounds = Mapping[str, tuple[float, float]]

#: Generation-best candidates kept for the final re-scoring.
FINALISTS = 3


def to_unit(params: Any, bounds: Bounds) -> np.ndarray:
    """The fields ``bounds`` names of the dataclass ``params``, each scaled to [0, 1]."""
    return np.array([(getattr(params, k) - lo) / (hi - lo) for k, (lo, hi) in bounds.items()])


def from_unit(x: np.ndarray, base: P, bounds: Bounds) -> P:
    """``base`` with the fields ``bounds`` names read from the unit vector ``x`` (clipped)."""
    values = {k: lo + float(np.clip(v, 0.0, 1.0)) * (hi - lo)
              for v, (k, (lo, hi)) in zip(x, bounds.items(), strict=True)}
    return dataclasses.replace(base, **values)  # type: ignore[type-var]


def write_params(path: str | Path, params: Any, header: str = "") -> None:
    """The dataclass ``params`` as YAML (``header`` as comments above), written atomically."""
    data = {k: float(v) for k, v in dataclasses.asdict(params).items()}
    comments = "".join(f"# {line}\n" for line in header.splitlines()) if header else ""
    write_text_atomic(path, comments + yaml.safe_dump(data, sort_keys=False))


@dataclass(frozen=True)
class SearchResult:
    """The chosen point (unit box), its mean score over the fresh seeds, and what it was."""

    x: np.ndarray
    score: float
    label: str  # "distribution mean" or "generation-best candidate k"


def search(x0: Sequence[float], sigma: float, evaluate: Callable[[Any], float],
           job: Callable[[np.ndarray, int], Any], *, generations: int, popsize: int,
           workers: int, seed: int, final_seeds: int,
           on_generation: Callable[[int, np.ndarray, list[float]], Any] | None = None,
           final_progress: Callable[[int, int], Any] | None = None) -> SearchResult:
    """Maximise ``evaluate(job(x, seed))`` over the unit box from ``x0`` (clipped into it).

    ``evaluate`` runs in worker processes (a module-level function); ``job`` builds its
    picklable argument. ``on_generation(generation, mean, scores)`` follows every generation
    (write the mean out there: a run stopped midway keeps it); ``final_progress(done, total)``
    every job of the final scoring."""
    import cma

    es = cma.CMAEvolutionStrategy(np.clip(np.asarray(x0, dtype=float), 0.0, 1.0), sigma, {
        "bounds": [0.0, 1.0], "popsize": popsize, "seed": seed + 1, "verbose": -9})
    rng = np.random.default_rng(seed)
    finalists: list[tuple[float, np.ndarray]] = []
    with WorkerPool(workers) as pool:
        for gen in range(generations):
            xs = es.ask()
            draw = int(rng.integers(1 << 30))
            scores = list(pool.map(evaluate, [job(x, draw) for x in xs]))
            es.tell(xs, [-s for s in scores])
            i = int(np.argmax(scores))
            finalists = sorted([*finalists, (scores[i], np.array(xs[i]))],
                               key=lambda f: -f[0])[:FINALISTS]
            if on_generation is not None:
                on_generation(gen, np.asarray(es.mean), scores)
        candidates = [np.asarray(es.mean)] + [x for _, x in finalists]
        seeds = [int(rng.integers(1 << 30)) for _ in range(final_seeds)]
        jobs = [job(x, s) for x in candidates for s in seeds]
        flat = []
        for result in pool.map(evaluate, jobs):
            flat.append(result)
            if final_progress is not None:
                final_progress(len(flat), len(jobs))
    totals = [float(np.mean(flat[k * len(seeds):(k + 1) * len(seeds)]))
              for k in range(len(candidates))]
    k = int(np.argmax(totals))
    label = "distribution mean" if k == 0 else f"generation-best candidate {k}"
    return SearchResult(candidates[k], totals[k], label)


def tune(base: P, out: str | Path, bounds: Bounds, evaluate: Callable[[Any], float],
         settings: Any, *, what: str, generations: int, popsize: int, sigma: float,
         workers: int, seed: int, final_seeds: int, note: str = "",
         progress: Callable[[int, float, float], Any] | None = None,
         final_progress: Callable[[int, int], Any] | None = None) -> tuple[P, float]:
    """:func:`search` over the fields ``bounds`` names of the dataclass ``base``, each
    candidate scored by ``evaluate((x, base, seed, settings))``; the distribution's mean
    written to ``out`` (YAML) after every generation, the chosen parameters at the end. Returns
    them and their mean score over the fresh seeds. ``progress(generation, median, best)``
    follows every generation, ``final_progress(done, total)`` every job of the final scoring."""
    def generation(gen: int, mean: np.ndarray, scores: list[float]) -> None:
        write_params(out, from_unit(mean, base, bounds),
                     f"CMA-ES tuned {what}: distribution mean after generation {gen + 1}; "
                     f"generation median score {float(np.median(scores)):.3f}, best "
                     f"{max(scores):.3f}")
        if progress:
            progress(gen, float(np.median(scores)), float(max(scores)))

    found = search(to_unit(base, bounds), sigma, evaluate,
                   lambda x, draw: (x, base, draw, settings), generations=generations,
                   popsize=popsize, workers=workers, seed=seed, final_seeds=final_seeds,
                   on_generation=generation, final_progress=final_progress)
    best = from_unit(found.x, base, bounds)
    write_params(out, best, f"CMA-ES tuned {what} ({generations} generations of {popsize}"
                 f"{note}): {found.label}, mean score {found.score:.3f} over {final_seeds} "
                 f"fresh seeds")
    return best, found.score
