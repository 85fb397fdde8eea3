"""The unit of work of a benchmark: one episode (:class:`Task`), run by :func:`run_task` in
whatever process an engine (:mod:`.engines`) chose, and its :class:`EpisodeResult`. The runner
and the engines both import this module (and not each other)."""
from __future__ import annotations

import time
import traceback
from dataclasses import dataclass
from typing import Any, Callable, Dict, Optional

from .scenario import Scenario

__all__ = ["Task", "EpisodeResult", "run_task", "worker_error"]


@dataclass
class EpisodeResult:
    """One episode: its figures (with seed, outcome, cause), an optional trace for plots, the
    per-cycle decision times (ms), the bag written for it, if any, and its wall-clock and CPU
    time (s) in the worker."""

    config: str
    seed: int
    figures: Dict[str, Any]
    trace: Optional[Dict[str, Any]] = None
    decision_ms: Any = None
    bag: Optional[str] = None
    wall_s: float = 0.0
    cpu_s: float = 0.0


@dataclass(frozen=True)
class Task:
    """One episode to run: configuration ``config`` of ``scenario`` with ``seed``."""

    scenario: Scenario
    config: str
    seed: int
    bag: Optional[str] = None
    keep_trace: bool = False
    planners: Optional[Callable] = None
    #: "sim" (the stand-in loop) or "move_base" (the real move_base, bench/movebase_executive.py)
    executive: str = "sim"


def run_task(task: Task) -> EpisodeResult:
    """Run one episode (in whatever process the engine chose)."""
    from . import sim_adapter

    start, cpu = time.perf_counter(), time.process_time()
    try:
        if task.executive == "move_base":
            from . import movebase_executive

            figures, trace, decision_ms, bag = movebase_executive.run_one(
                task.scenario, task.config, task.seed)
            trace = trace if task.keep_trace else None
        else:
            figures, trace, decision_ms, bag = sim_adapter.run_one(
                task.scenario, task.config, task.seed, bag_path=task.bag,
                keep_trace=task.keep_trace, planners=task.planners)
    except Exception as exc:  # the episode is reported with its cause, never dropped
        last = traceback.extract_tb(exc.__traceback__)[-1]
        figures = sim_adapter.error_figures(
            f"error:{type(exc).__name__}: {exc} ({last.filename.rsplit('/', 1)[-1]}:"
            f"{last.lineno})")
        trace, decision_ms, bag = None, None, None
    figures = {"seed": int(task.seed), **figures}
    return EpisodeResult(task.config, int(task.seed), figures, trace, decision_ms, bag,
                         time.perf_counter() - start, time.process_time() - cpu)


def worker_error(task: Task, exc: BaseException) -> EpisodeResult:
    """The result of an episode whose worker process died (``error:worker:...``)."""
    from . import sim_adapter

    figures = {"seed": int(task.seed), **sim_adapter.error_figures(
        f"error:worker:{type(exc).__name__}: {exc}")}
    return EpisodeResult(task.config, int(task.seed), figures)
