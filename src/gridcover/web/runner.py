"""Runs for the simulator server, in worker processes that can be stopped.

A compiled planner kernel cannot be interrupted from Python, so the server never runs one in
its own process: each run goes to one of a few worker processes (``spawn``), and a run that
passes the time-out has its worker terminated and replaced. The server process stays
responsive whatever a run does, and concurrent users' runs proceed in parallel, one per
worker; more wait in a bounded queue.

Protocol on each worker's pipe: the worker sends ``("ready",)`` once TRACC's kernels are
compiled (or loaded from numba's disk cache); then for each job it receives it answers
``("ok", payload)``, ``("user", message)`` for a :class:`GridcoverError`, or
``("fail", message)`` for anything else. A job for a planner the worker has not warmed up
(or for a sensor or motion model whose kernel variant it has not: the footprint's, for
any sensor but the cross) is first answered ``("compiling",)`` and, once compiled,
``("warm",)``. Once ready, a worker warms up every other planner in a background thread
(:func:`gridcover.api.warmup`), then every planner's footprint variant, the workers in
different orders so that on a first start they share the compiling; a job never waits for
it (the kernels run without the GIL), except for its own planner and variant. When the
background warm-up is done (every planner, its footprint variant and, for a planner with
8-connected motion, those variants too) the worker sets its ``warmed`` event: the pool's
:meth:`RunPool.status` (``/api/health``) says ``ready`` once every worker has.
"""

from __future__ import annotations

import contextlib
import io
import multiprocessing as mp
import queue
import threading
from dataclasses import dataclass
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess
from typing import Any

import numpy as np

__all__ = ["RunBusyError", "RunFailedError", "RunPool", "RunTimeoutError", "execute"]


class RunTimeoutError(Exception):
    """A run took longer than the pool's time-out (its worker was stopped)."""


class RunBusyError(Exception):
    """Too many runs are waiting, or no worker became free in time (answered 429, with
    ``retry_after`` seconds in a ``Retry-After`` header)."""

    def __init__(self, message: str, retry_after: int = 1) -> None:
        super().__init__(message)
        self.retry_after = retry_after


class RunFailedError(Exception):
    """A worker failed for a reason that is not the user's input."""


def execute(job: dict[str, Any]) -> Any:
    """Do one job (in a worker): ``op`` ``"run"`` (compact arrays) or ``"json"`` (the
    ``gridcover.result/1`` text). Also used in-process by tests."""
    from gridcover.api import cover
    from gridcover.grid import Grid

    h, w = int(job["height"]), int(job["width"])
    cells = np.frombuffer(job["cells"], np.uint8).reshape(h, w)
    start = (int(job["start"][0]), int(job["start"][1]))
    grid = Grid(cells, start=start, name=str(job.get("name", "<sim>")))
    r = cover(
        grid,
        start=start,
        planner=job["planner"],
        budget=job.get("budget"),
        sensor=job.get("sensor"),
        **_motion_kw(job.get("motion")),
        **job["params"],
    )
    if job.get("op") == "json":
        buf = io.StringIO()
        r.write_json(buf)
        return buf.getvalue()

    def flat(a: Any) -> bytes:
        a = np.asarray(a, np.int64).reshape(-1, 2)
        out: bytes = (a[:, 0] * w + a[:, 1]).astype("<i4").tobytes()
        return out

    return {
        "meta": r.to_dict_meta(),
        "path": flat(r.path),
        "kinds": np.ascontiguousarray(r.step_kinds, np.uint8).tobytes(),
        "obstacles_found": flat(r.obstacles_found),
        "unsensed": flat(r.unsensed),
        "blocked": flat(r.blocked),
    }


def _motion_kw(motion: Any) -> dict[str, Any]:
    """``motion=`` for :func:`gridcover.cover` when it is not the 4-move default (so a
    library without motion models still runs every 4-move job)."""
    return {} if motion in (None, 4) else {"motion": int(motion)}


def _warm_key(planner: str, sensor: str | None = None, motion: int | None = None) -> str:
    """What a run needs compiled: its planner, in the kernels' variant for its sensor (the
    cross's, or the footprint's for any other) and its motion model."""
    wide = not str(sensor or "cross").startswith("cross")
    m = int(motion or 4)
    return planner + (" <footprint>" if wide else "") + (f" <motion {m}>" if m != 4 else "")


_WARM: set[str] = set()
_WARM_LOCK = threading.Lock()


def _warm_up(name: str, sensor: str | None = None, motion: int | None = None) -> None:
    """Compile (or load from the disk cache) planner ``name`` on a tiny field, once per
    variant (:func:`_warm_key`): for the cross and 4 moves with :func:`gridcover.api.warmup`,
    else with one run of that sensor kind and motion."""
    key = _warm_key(name, sensor, motion)
    with _WARM_LOCK:  # the background warm-up and a job may want the same planner
        if key in _WARM:
            return
        with contextlib.suppress(Exception):  # one that fails here fails again, later
            if key == name:
                from gridcover.api import warmup

                warmup([name])
            else:
                from gridcover.api import cover

                wide = key.startswith(name + " <footprint>")
                field = np.zeros((3, 3), np.uint8)
                r = cover(
                    field,
                    start=(0, 0),
                    planner=name,
                    sensor="square" if wide else None,
                    **_motion_kw(motion),
                )
                r.write_json(io.StringIO())
        _WARM.add(key)


def _warm_the_rest(order: int) -> None:
    """Warm up every registered planner, starting ``order`` places into the list, so that
    two workers starting together compile different planners first (the other then loads
    them from numba's disk cache): first the cross's variants, then the footprint's, then
    those of 8-connected motion for a planner that has it."""
    from gridcover.planners import PLANNERS, planner_names

    names = planner_names()
    k = order % max(1, len(names))
    for name in names[k:] + names[:k]:
        _warm_up(name)
    for name in names[k:] + names[:k]:
        _warm_up(name, "square")
    for name in names[k:] + names[:k]:
        if 8 in tuple(getattr(PLANNERS[name], "motions", (4,))):
            _warm_up(name, None, 8)
            _warm_up(name, "square", 8)


def _warm_all(order: int, warmed: Any) -> None:  # pragma: no cover - a child process
    _warm_the_rest(order)
    if warmed is not None:
        warmed.set()


def _worker(conn: Connection, order: int = 0, warmed: Any = None) -> None:  # pragma: no cover
    from gridcover.errors import GridcoverError

    _warm_up("tracc")  # the default planner, before the worker says it is ready
    conn.send(("ready",))
    threading.Thread(target=_warm_all, args=(order, warmed), daemon=True).start()
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            return  # the server went away
        name, sensor, motion = str(job.get("planner")), job.get("sensor"), job.get("motion")
        if _warm_key(name, sensor, motion) not in _WARM:
            conn.send(("compiling",))  # not counted in the run's time
            _warm_up(name, sensor, motion)
            conn.send(("warm",))  # the time-out counts from here
        try:
            conn.send(("ok", execute(job)))
        except GridcoverError as e:
            conn.send(("user", str(e)))
        except MemoryError:
            conn.send(("fail", "out of memory"))
        except Exception as e:  # reported to the client, the worker lives on
            conn.send(("fail", f"{type(e).__name__}: {e}"))


@dataclass
class _Worker:
    proc: BaseProcess
    conn: Connection
    warmed: Any  # a multiprocessing Event the worker sets once it has compiled everything
    ready: bool = False  # it has reported ready (the default planner compiled)


class RunPool:
    """A few worker processes; :meth:`run` sends one job and waits at most ``timeout`` s.

    Parameters
    ----------
    workers
        Worker processes (each runs one job at a time).
    timeout
        Seconds a run may take before its worker is stopped and :class:`RunTimeoutError`
        raised.
    max_waiting
        Jobs that may wait for a worker at once; one more raises :class:`RunBusyError`.
    wait
        Seconds a job may wait for a free worker (including a first start's compilation).
    """

    def __init__(
        self, workers: int = 2, timeout: float = 30.0, max_waiting: int = 16, wait: float = 180.0
    ) -> None:
        self.workers = max(1, workers)
        self.timeout = timeout
        self.max_waiting = max_waiting
        self.wait = wait
        self._ctx = mp.get_context("spawn")
        self._idle: queue.Queue[_Worker] = queue.Queue()
        self._all: list[_Worker] = []
        self._lock = threading.Lock()
        self._waiting = 0
        self._closed = False
        self._spawned = 0
        self._admitted = 0  # runs waiting for a worker or running, now
        self.peak_admitted = 0  #: the most runs admitted at once (waiting or running)
        self.refused = 0  #: runs refused as busy (429)
        self.compiles = 0  #: runs that had to wait for their worker to compile a kernel

    def start(self) -> None:
        """Start the workers; each joins the idle queue once it reports ready."""
        for _ in range(self.workers):
            self._spawn()

    def _spawn(self) -> None:
        if self._closed:
            return
        parent, child = self._ctx.Pipe()
        self._spawned += 1
        warmed = self._ctx.Event()
        proc = self._ctx.Process(
            target=_worker,
            args=(child, 3 * self._spawned, warmed),
            name="gridcover-sim-worker",
            daemon=True,
        )
        proc.start()
        child.close()
        wk = _Worker(proc, parent, warmed)
        with self._lock:
            self._all.append(wk)
        threading.Thread(target=self._await_ready, args=(wk,), daemon=True).start()

    def _await_ready(self, wk: _Worker) -> None:
        try:
            ok = wk.conn.poll(600) and wk.conn.recv() == ("ready",)
        except (EOFError, OSError):
            ok = False
        if ok and not self._closed:
            wk.ready = True
            self._idle.put(wk)
        else:
            self._discard(wk)

    def _discard(self, wk: _Worker) -> None:
        with self._lock:
            if wk in self._all:
                self._all.remove(wk)
        if wk.proc.is_alive():
            wk.proc.terminate()
            wk.proc.join(5)
            if wk.proc.is_alive():
                wk.proc.kill()
                wk.proc.join(5)
        wk.conn.close()

    def run(self, job: dict[str, Any]) -> Any:
        """Send ``job`` to a free worker and return its answer (blocking; call it from a
        thread). Raises :class:`GridcoverError` for the user's bad input, or one of
        :class:`RunTimeoutError`, :class:`RunBusyError`, :class:`RunFailedError`."""
        with self._lock:
            if self._closed:
                raise RunBusyError("the server is shutting down", retry_after=5)
            if self._waiting >= self.max_waiting:
                self.refused += 1
                raise RunBusyError(
                    f"{self._waiting} runs are already waiting for the {self.workers} "
                    "worker(s); try again in a moment"
                )
            self._waiting += 1
            self._admitted += 1
            self.peak_admitted = max(self.peak_admitted, self._admitted)
        try:
            return self._run_admitted(job)
        finally:
            with self._lock:
                self._admitted -= 1

    def _run_admitted(self, job: dict[str, Any]) -> Any:
        from gridcover.errors import GridcoverError

        try:
            wk = self._idle.get(timeout=self.wait)
        except queue.Empty:
            with self._lock:
                self.refused += 1
            raise RunBusyError(
                f"no worker became free within {self.wait:g} s; try again later", retry_after=10
            ) from None
        finally:
            with self._lock:
                self._waiting -= 1
        try:
            wk.conn.send(job)
            limit = self.timeout
            while True:
                if not wk.conn.poll(limit):
                    self._discard(wk)
                    self._spawn()
                    raise RunTimeoutError(
                        f"the run took longer than the {self.timeout:g} s limit and was "
                        "stopped; try a smaller field or a move budget"
                    )
                answer = wk.conn.recv()
                if answer[0] == "compiling":  # a planner's first run compiles it first
                    with self._lock:
                        self.compiles += 1
                    limit = self.wait
                elif answer[0] == "warm":
                    limit = self.timeout
                else:
                    break
        except (EOFError, OSError, BrokenPipeError):
            self._discard(wk)
            self._spawn()
            raise RunFailedError("the run's worker process died; it has been replaced") from None
        self._idle.put(wk)
        status = answer[0]
        if status == "ok":
            return answer[1]
        if status == "user":
            raise GridcoverError(answer[1])
        raise RunFailedError(f"the run failed: {answer[1]}")

    def status(self) -> dict[str, Any]:
        """What ``/api/health`` reports: ``ready`` once every worker is up and has compiled
        every planner's kernels (a run then waits for no compilation); the workers up
        (``workers_ready``: they take runs) and fully warm; the runs ``running`` and
        ``waiting`` now; the most ever admitted at once and the bound on it; the runs
        refused as busy; the runs that had to wait for a compilation."""
        with self._lock:
            workers = list(self._all)
            waiting, admitted = self._waiting, self._admitted
            counts = {
                "peak_admitted": self.peak_admitted,
                "refused": self.refused,
                "compiles": self.compiles,
            }
        up = sum(1 for wk in workers if wk.ready)
        warm = sum(1 for wk in workers if wk.ready and wk.warmed.is_set())
        return {
            "ready": not self._closed and warm >= self.workers,
            "workers": self.workers,
            "workers_ready": up,
            "workers_warm": warm,
            "running": admitted - waiting,
            "waiting": waiting,
            "max_admitted": self.workers + self.max_waiting,
            **counts,
        }

    def close(self) -> None:
        """Stop every worker."""
        self._closed = True
        with self._lock:
            workers = list(self._all)
        for wk in workers:
            self._discard(wk)
