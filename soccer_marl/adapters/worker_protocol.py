"""The worker processes of :class:`~soccer_marl.adapters.rsl_rl.RslRlVecEnv`: each steps its
copies on a one-byte request (their rows of the shared buffers hold actions and results) and
serves the rare pickled commands (reset, a new curriculum, new opponents, rollouts, close)."""

from __future__ import annotations

import contextlib
import pickle
import signal
from collections.abc import Mapping, Sequence
from multiprocessing import shared_memory
from typing import Any

import torch

from soccer_marl.adapters.copies import Buffers, Copies

STEP, DONE = b"s", b"k"  # the step request and its reply (a pickle never equals either)


def worker(conn: Any, memory_name: str, num_envs: int, rows: slice, sizes: Mapping[str, int],
            task: str, seeds: Sequence[int], kwargs: Mapping[str, Any],
            info_keys: Sequence[str], pairs: Sequence[int] = ()) -> None:
    """A worker process: step on each one-byte request, serve pickled (command, arguments)
    requests otherwise, until "close" or until the parent goes away."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and closes us
    torch.set_num_threads(1)
    memory = shared_memory.SharedMemory(name=memory_name)
    copies = None
    try:
        copies = Copies(task, seeds, kwargs, info_keys,
                         Buffers(memory.buf, num_envs, sizes, rows), pairs=pairs)
        conn.send(("ok", None))
        while True:
            request = conn.recv_bytes()
            try:
                if request == STEP:
                    copies.step()
                    conn.send_bytes(DONE)
                    continue
                command, arguments = pickle.loads(request)
                if command == "close":
                    return
                conn.send(("ok", getattr(copies, command)(*arguments)))
            except (ValueError, FileNotFoundError) as exc:  # a bad argument: the caller's error
                conn.send(("invalid", " ".join(str(exc).split())))
            except Exception as exc:  # noqa: BLE001 - reported to the parent, which raises it
                conn.send(("error", f"{type(exc).__name__}: {exc}"))
    except (EOFError, BrokenPipeError, KeyboardInterrupt):  # the parent died or was killed
        pass
    except Exception as exc:  # noqa: BLE001 - the copies could not be built
        with contextlib.suppress(OSError):
            conn.send(("error", f"{type(exc).__name__}: {exc}"))
    finally:
        if copies is not None:
            copies.close()
            copies.buffers = None  # type: ignore[assignment] - release the views first
        del copies
        with contextlib.suppress(BufferError):
            memory.close()
        conn.close()
