"""Worker pools that fail fast: a worker that cannot start, or dies, ends the run with a clear
error instead of being replaced (as ``multiprocessing.Pool`` would, forever)."""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, BrokenExecutor, Future, ProcessPoolExecutor, wait
from typing import Any, TypeVar

T = TypeVar("T")
R = TypeVar("R")

GUARD_HINT = ("a script that starts worker processes must put its work under "
              '`if __name__ == "__main__":` (the spawn start method re-imports the script in '
              "every worker)")


class WorkerError(RuntimeError):
    """A worker process could not start, or died: the run ends instead of respawning it."""


def check_not_bootstrapping(what: str) -> None:
    """Raise RuntimeError when called while a spawned worker process is still starting: an
    unguarded script re-imported by the worker would otherwise start ``what`` there too."""
    if getattr(multiprocessing.current_process(), "_inheriting", False):
        raise RuntimeError(f"{what} was started while a worker process was starting up: "
                           f"{GUARD_HINT}")


_START_ERROR: str | None = None


def _exit_with_parent() -> None:
    parent = multiprocessing.parent_process()
    if parent is not None:
        parent.join()
        os._exit(1)


def _start_worker(initializer: Callable[..., Any] | None, initargs: tuple[Any, ...]) -> None:
    """In a worker: the parent handles Ctrl-C (and stops the workers), a parent killed outright
    takes the worker with it, and an initializer that fails is reported by the worker's first
    task instead of killing the worker."""
    global _START_ERROR
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_exit_with_parent, name="exit-with-parent", daemon=True).start()
    if initializer is not None:
        try:
            initializer(*initargs)
        except Exception as exc:  # reported to the parent by _call
            _START_ERROR = f"{type(exc).__name__}: {exc}"


def _call(fn: Callable[[T], R], items: Sequence[T]) -> list[R]:
    if _START_ERROR is not None:
        raise WorkerError(f"a worker process could not start: {_START_ERROR}")
    return [fn(item) for item in items]


class WorkerPool:
    """``workers`` spawned processes that fail fast.

    Built on ``concurrent.futures.ProcessPoolExecutor``, which breaks (rather than starting
    another process, as ``multiprocessing.Pool`` does) when a worker dies; a worker whose
    ``initializer`` raises reports the error with its first task. Either ends the run with a
    :class:`WorkerError`. Leaving the pool by an exception (KeyboardInterrupt included) stops
    the workers at once. Refuses to start inside a worker that is still starting up
    (:func:`check_not_bootstrapping`).
    """

    def __init__(self, workers: int, initializer: Callable[..., Any] | None = None,
                 initargs: tuple[Any, ...] = ()) -> None:
        if workers < 1:
            raise ValueError(f"workers must be at least 1, got {workers}")
        check_not_bootstrapping("a worker pool")
        self._executor = ProcessPoolExecutor(
            workers, mp_context=multiprocessing.get_context("spawn"),
            initializer=_start_worker, initargs=(initializer, initargs))

    def __enter__(self) -> WorkerPool:
        return self

    def __exit__(self, exc_type: Any, *exc: object) -> None:
        self.close(terminate=exc_type is not None)

    def close(self, terminate: bool = False) -> None:
        """Shut the pool down; ``terminate`` stops the workers without waiting for them."""
        if terminate:
            stop = getattr(self._executor, "terminate_workers", None)  # Python >= 3.14
            if stop is not None:
                stop()
            else:
                for process in list(getattr(self._executor, "_processes", {}).values()):
                    process.terminate()
        self._executor.shutdown(wait=True, cancel_futures=True)

    def _results(self, future: Future) -> list[Any]:
        try:
            return future.result()
        except BrokenExecutor as exc:
            raise WorkerError(f"a worker process died or could not start ({exc}); "
                              f"{GUARD_HINT}") from None

    def map(self, fn: Callable[[T], R], items: Iterable[T]) -> Iterator[R]:
        """``fn`` of every item, in order, one item per task (all submitted at once, each
        result yielded as soon as it and those before it are in)."""
        futures = [self._executor.submit(_call, fn, [item]) for item in items]
        return (r for future in futures for r in self._results(future))

    def unordered(self, fn: Callable[[T], R], items: Sequence[T], chunk: int = 1
                  ) -> Iterator[R]:
        """``fn`` of every item as the results come in (any order), ``chunk`` items a task."""
        pending = {self._executor.submit(_call, fn, list(items[k:k + chunk]))
                   for k in range(0, len(items), chunk)}
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                yield from self._results(future)
