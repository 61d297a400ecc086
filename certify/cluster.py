"""A Dask cluster for the work that can use more machines than this one (`dask.distributed`).

`connect` opens one client per scheduler address and keeps it for the process, so that every branch and
bound of a run (one per constant) shares a connection. `Chunks` evaluates a function over row chunks of
arrays as tasks on that cluster, in order; a branch and bound uses it in place of its forked workers when a
scheduler is given (``certify SPEC --scheduler ADDRESS``, `certify.bounds.jobs`). Inside a task that already
runs on the cluster (a sweep's point, `certify.sweep`), the chunks go to the same cluster through
``worker_client``, which hands the task's thread back to its worker while it waits, so that a cluster of
one-thread workers cannot deadlock on a point waiting for its own chunks.

The chunks are what the forked workers would evaluate, split the same way: results do not depend on where
they run, so a certificate made on a cluster equals one made on this machine.
"""

from __future__ import annotations

import contextlib
import socket
import uuid
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from .errors import UsageError

__all__ = ["CONNECT_TIMEOUT_S", "TASK_PREFIX", "Chunks", "connect", "open_client"]

CONNECT_TIMEOUT_S = 20  # seconds to reach a scheduler before saying it cannot be reached
TASK_PREFIX = "certify-chunk"  # the chunks' task names on the cluster's dashboard
_CLIENTS: dict[str, Any] = {}


def open_client(address: str, timeout: float = CONNECT_TIMEOUT_S, *, default: bool = False):
    """A new `distributed.Client` of the scheduler at ``address``, once it has a worker (the process's
    default client when ``default``): the one place that says why a scheduler is unusable. Raises
    `certify.errors.UsageError` (exit 2) when it cannot be reached, or has no worker, within ``timeout`` s."""
    from distributed import Client

    # nothing listening there is said now (`_refused`), not after Dask's retries for ``timeout`` s
    why = _refused(address, timeout)
    if not why:
        try:
            client = Client(address, timeout=timeout, set_as_default=default)
        except (OSError, TimeoutError, ValueError) as exc:
            why = str(exc) or exc.__class__.__name__
    if why:
        raise UsageError(f"--scheduler {address}: cannot reach a Dask scheduler there ({why})")
    try:
        client.wait_for_workers(1, timeout=timeout)
    except TimeoutError:
        client.close()
        raise UsageError(f"--scheduler {address}: the scheduler has no worker (none joined within "
                         f"{timeout:g} s)") from None
    return client


def _refused(address: str, timeout: float) -> str:
    """Why a TCP connection to ``address`` was refused ("" when it was not, or the address is not TCP's):
    the host answered that no process listens on the port. Anything slower or less certain (no route, a
    timeout, a TLS address) is left to Dask's own connection, with its retries."""
    from distributed.comm import parse_address
    from distributed.comm.addressing import parse_host_port

    try:
        scheme, location = parse_address(address)
        if scheme != "tcp":
            return ""
        host, port = parse_host_port(location)
        socket.create_connection((host, port), timeout=timeout).close()
    except ConnectionRefusedError as exc:
        return f"nothing listens on port {port} of {host}: {exc.strerror or exc}"
    except (OSError, ValueError, TypeError):
        return ""
    return ""


def connect(address: str):
    """The process's `distributed.Client` of the scheduler at ``address`` (`open_client` on first use, then
    kept: every branch and bound of a run shares it)."""
    client = _CLIENTS.get(address)
    if client is None or client.status != "running":
        client = _CLIENTS[address] = open_client(address)
    return client


def _in_task() -> bool:
    """Whether this code runs inside a task on a Dask worker."""
    try:
        from distributed import get_worker

        get_worker()
    except (ImportError, ValueError):
        return False
    return True


@contextlib.contextmanager
def _client(address: str) -> Iterator[Any]:
    if _in_task():
        from distributed import worker_client

        with worker_client(separate_thread=True) as c:  # the task's thread goes back to its worker
            yield c
    else:
        yield connect(address)


def _apply(fn: Callable, *args: np.ndarray) -> np.ndarray:
    return np.asarray(fn(*args), float)


class Chunks:
    """``fn(*arrays)`` over row chunks of its arguments as tasks on the cluster at ``address``, concatenated
    in order: at most one chunk per worker thread, each of at least ``min_rows`` rows; in-process when the
    call has fewer rows than two chunks. A lost worker's chunk is retried (``RETRIES``) on another."""

    RETRIES = 3

    def __init__(self, fn: Callable, address: str, min_rows: int = 64):
        self.fn, self.address, self.min_rows = fn, address, min_rows
        self._sent: tuple[Any, Any] | None = None  # (client, future of fn on every worker)

    def __enter__(self) -> Chunks:
        return self

    def __exit__(self, *exc) -> None:
        if self._sent is not None:
            with contextlib.suppress(Exception):  # the cluster may be gone already
                self._sent[1].release()  # the cluster forgets fn
        self._sent = None

    def _fn_on(self, c):
        """``fn`` sent to every worker once per client (a closure can be large: enclosures, models)."""
        if self._sent is None or self._sent[0] is not c:
            self._sent = (c, c.scatter(self.fn, broadcast=True, hash=False))
        return self._sent[1]

    def __call__(self, *arrays: np.ndarray) -> np.ndarray:
        rows = len(arrays[0])
        if rows < 2 * self.min_rows:
            return _apply(self.fn, *arrays)
        with _client(self.address) as c:
            threads = sum(c.nthreads().values())
            k = min(max(threads, 1), rows // self.min_rows)
            if k <= 1:
                return _apply(self.fn, *arrays)
            fn = self._fn_on(c)
            parts = np.array_split(np.arange(rows), k)
            tag = uuid.uuid4().hex
            futures = [c.submit(_apply, fn, *(a[i] for a in arrays), key=f"{TASK_PREFIX}-{tag}-{j}",
                                retries=self.RETRIES) for j, i in enumerate(parts)]
            out = c.gather(futures)
        return np.concatenate(out)
