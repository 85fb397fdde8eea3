"""Where episodes run: the local process pool (default) or a Ray cluster (``--ray ADDRESS``).

An engine takes a list of :class:`~.task.Task` and yields ``(index, EpisodeResult)`` as each
episode finishes, in any order. Every engine runs the same function
(:func:`~.task.run_task`) on the same task, and an episode is deterministic for its seed, so
the per-episode figures do not depend on the engine (only the wall-clock figures such as the
decision time do).

Ctrl-C: the local pool's workers ignore SIGINT; the main process cancels what has not started
and terminates the workers at once (an episode that was running is lost and is run again by
``--resume``). On Ray, the pending tasks are cancelled.
"""
from __future__ import annotations

import multiprocessing as mp
import os
import signal
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Iterator, List, Optional, Sequence, Tuple

__all__ = ["LocalEngine", "RayEngine", "make_engine", "EngineError", "probe", "usable_cpus",
           "capped_jobs"]


class EngineError(RuntimeError):
    """The engine cannot run (Ray missing or the cluster unreachable); one-line message."""


def _ignore_sigint():
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def usable_cpus() -> int:
    """The CPUs this process may run on (its affinity mask: a container's or taskset's limit)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def capped_jobs(jobs: int) -> Tuple[int, Optional[str]]:
    """(worker processes, note): more workers than usable CPUs only add processes that wait
    (one per pending episode with the pool's lazy start), so ``jobs`` is capped there."""
    jobs, cpus = max(1, int(jobs)), usable_cpus()
    if jobs > cpus:
        return cpus, f"--jobs {jobs}: capped at the {cpus} CPU(s) this process may use"
    return jobs, None


class LocalEngine:
    """``jobs`` spawned worker processes on this machine (1: in this process), at most one per
    usable CPU (``note`` says when ``jobs`` was capped)."""

    def __init__(self, jobs: int = 2):
        self.jobs, self.note = capped_jobs(jobs)
        self.workers = self.jobs
        self.name = f"local ({self.jobs} job{'s' if self.jobs > 1 else ''})"
        self._pool = None

    def run(self, tasks: Sequence, worker_error) -> Iterator[Tuple[int, object]]:
        from .task import run_task

        if self.jobs == 1:
            for i, task in enumerate(tasks):
                yield i, run_task(task)
            return
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=self.jobs,
                                             mp_context=mp.get_context("spawn"),
                                             initializer=_ignore_sigint)
        pool = self._pool
        clean_exit = False
        try:
            futures = {pool.submit(run_task, task): i for i, task in enumerate(tasks)}
            pending = set(futures)
            while pending:
                done, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
                for fut in done:
                    i = futures[fut]
                    try:
                        res = fut.result()
                    except Exception as exc:  # the worker died (e.g. a crash in the core)
                        res = worker_error(tasks[i], exc)
                    yield i, res
            clean_exit = True
        finally:
            if not clean_exit or getattr(pool, "_broken", False):
                self._terminate()

    def _terminate(self) -> None:
        """Stop the workers now (Ctrl-C, a broken pool): running episodes are abandoned."""
        pool, self._pool = self._pool, None
        if pool is None:
            return
        procs = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            try:
                p.terminate()
            except Exception:
                pass
        for p in procs:
            p.join(timeout=2.0)

    def close(self) -> None:
        """Shut the worker pool down (it is kept between runs, e.g. the candidates of a sweep)."""
        pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _ray():
    try:
        import ray
    except ImportError:
        raise EngineError("--ray needs Ray: pip install 'orchard_plugins[cluster]' on every "
                          "node") from None
    return ray


PROBE_TIMEOUT_S = 3.0  #: [s] how long the TCP probe of the cluster's GCS port waits


def _split_address(address: str) -> Optional[Tuple[str, int]]:
    """(host, port) of ``HOST:PORT`` or ``ray://HOST:PORT``; None for ``auto`` (Ray looks it
    up), with ``RAY_ADDRESS`` taking its place when set, as Ray itself does."""
    text = address.strip()
    if text == "auto":
        text = os.environ.get("RAY_ADDRESS", "").strip()
        if not text or text == "auto":
            return None
    if text.startswith("ray://"):
        text = text[len("ray://"):]
    host, sep, port = text.rpartition(":")
    host = host.strip("[]")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise EngineError(f"--ray {address}: expected HOST:PORT (of 'ray start --head') or auto")
    return host, int(port)


def probe(address: str, timeout: float = PROBE_TIMEOUT_S) -> None:
    """A TCP connect to the cluster's GCS port before Ray is asked to join it: Ray's own connect
    retries for minutes (longer still with an auth token set) and cannot be interrupted with
    Ctrl-C, so an address with nothing behind it must fail here, in seconds."""
    import socket

    where = _split_address(address)
    if where is None:
        return
    host, port = where
    try:
        with socket.create_connection((host, port), timeout=timeout):
            pass
    except ConnectionRefusedError:
        raise EngineError(f"--ray {address}: nothing listening at {host}:{port} (is "
                          f"'ray start --head --port {port}' running there?)") from None
    except socket.timeout:
        raise EngineError(f"--ray {address}: no answer from {host}:{port} within {timeout:g} s "
                          f"(a wrong address, or a firewall)") from None
    except socket.gaierror as exc:
        raise EngineError(f"--ray {address}: unknown host {host} ({exc.strerror})") from None
    except OSError as exc:
        raise EngineError(f"--ray {address}: cannot reach {host}:{port} "
                          f"({exc.strerror or type(exc).__name__})") from None


CONNECT_TIMEOUT_S = 60.0  #: [s] for Ray to join a cluster whose port accepts connections


def _connect(ray, address: str, kwargs, timeout: float = CONNECT_TIMEOUT_S) -> None:
    """``ray.init(**kwargs)`` in a helper thread, waited for here: Ray blocks in its own code
    while it retries, where a Ctrl-C is not seen until it gives up, so the main thread keeps
    the signal and the deadline (a port that accepts but is no Ray head, e.g. another server)."""
    import threading
    import time

    box = {}

    def join():
        try:
            ray.init(**kwargs)
        except BaseException as exc:  # reported by the waiting thread
            box["error"] = exc

    thread = threading.Thread(target=join, name="ray-init", daemon=True)
    thread.start()
    deadline = time.monotonic() + timeout
    while thread.is_alive():   # a Ctrl-C here reaches the caller at once
        thread.join(0.2)
        if thread.is_alive() and time.monotonic() > deadline:
            raise EngineError(f"--ray {address}: the port answers but no Ray cluster joined "
                              f"within {timeout:g} s (not the GCS port of 'ray start --head'?)")
    exc = box.get("error")
    if exc is not None:  # ConnectionError, ValueError, RuntimeError, an auth error, ...
        first = str(exc).splitlines()[0] if str(exc) else ""
        raise EngineError(f"--ray {address}: cannot connect to the cluster "
                          f"({type(exc).__name__}: {first})") from None


class RayEngine:
    """The episodes as Ray tasks (one CPU each) on the cluster at ``address`` (``HOST:PORT`` of
    a ``ray start --head``, or ``auto``). Every node needs the package installed in the Python
    that runs its raylet. At most ``4 x`` the cluster's CPUs are in flight at once."""

    def __init__(self, address: str):
        self.address = address
        ray = _ray()
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
        if not ray.is_initialized():
            host = address.rsplit(":", 1)[0]
            local = {"_node_ip_address": "127.0.0.1"} if host in ("127.0.0.1",
                                                                   "localhost") else {}
            try:
                probe(address)
                _connect(ray, address, dict(address=address, logging_level="ERROR",
                                            log_to_driver=False, **local))
            except KeyboardInterrupt:
                raise EngineError(f"--ray {address}: interrupted while connecting to the "
                                  f"cluster") from None
        self.workers = max(1, int(ray.cluster_resources().get("CPU", 1)))
        self.name = f"ray {address} ({self.workers} CPU)"
        self._remote = ray.remote(num_cpus=1, max_retries=0)(_ray_task)

    def run(self, tasks: Sequence, worker_error) -> Iterator[Tuple[int, object]]:
        ray = _ray()
        limit = 4 * self.workers
        queue = list(enumerate(tasks))[::-1]
        inflight = {}
        clean_exit = False
        try:
            while queue or inflight:
                while queue and len(inflight) < limit:
                    i, task = queue.pop()
                    inflight[self._remote.remote(task)] = i
                done, _ = ray.wait(list(inflight), num_returns=1, timeout=0.5)
                for ref in done:
                    i = inflight.pop(ref)
                    try:
                        res = ray.get(ref)
                    except Exception as exc:  # a worker node died
                        res = worker_error(tasks[i], exc)
                    yield i, res
            clean_exit = True
        finally:
            if not clean_exit:
                for ref in inflight:
                    try:
                        ray.cancel(ref, force=True)
                    except Exception:
                        pass

    def close(self) -> None:
        """Disconnect from the cluster (the cluster itself keeps running)."""
        ray = _ray()
        if ray.is_initialized():
            ray.shutdown()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _ray_task(task):
    from .task import run_task

    return run_task(task)


def make_engine(jobs: int = 2, ray_address: Optional[str] = None):
    """The engine of the ``--jobs`` / ``--ray`` options."""
    return RayEngine(ray_address) if ray_address else LocalEngine(jobs)
