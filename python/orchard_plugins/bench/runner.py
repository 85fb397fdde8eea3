"""Parallel episode runner: every configuration of a scenario over the same seed list.

Episodes run in worker processes started with the ``spawn`` method (safe with threads, the same on
every platform); each worker loads the scenario once and runs (configuration, seed) tasks through
:func:`orchard_plugins.bench.sim_adapter.run_one`. An episode that raises is kept as an
``error`` outcome with the exception as its cause, so no episode is ever dropped from a report.
"""
from __future__ import annotations

import multiprocessing as mp
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence

from tqdm import tqdm

from .scenario import Scenario

__all__ = ["EpisodeResult", "BenchResult", "run_benchmark", "select_configs"]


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


@dataclass
class BenchResult:
    """Every episode of a run, by configuration (each list in seed order)."""

    scenario: Scenario
    seeds: List[int]
    results: Dict[str, List[EpisodeResult]] = field(default_factory=dict)
    wall_s: float = 0.0
    jobs: int = 1


def select_configs(scenario: Scenario, names: Optional[Sequence[str]]) -> List[str]:
    """The configurations to run: all of the scenario's, or the named ones (in that order)."""
    if not names:
        return list(scenario.configs)
    unknown = [n for n in names if n not in scenario.configs]
    if unknown:
        raise ValueError(f"{scenario.source}: configs: no configuration named "
                         f"{', '.join(unknown)} (the file has {', '.join(scenario.configs)})")
    return list(names)


_WORKER: Dict[str, Any] = {}


def _init_worker(scenario: Scenario, planners):
    _WORKER["scenario"] = scenario
    _WORKER["planners"] = planners


def _run_task(config: str, seed: int, bag_path: Optional[str], keep_trace: bool,
              scenario: Optional[Scenario] = None, planners=None) -> EpisodeResult:
    from . import sim_adapter

    if scenario is None:
        scenario, planners = _WORKER["scenario"], _WORKER["planners"]
    start, cpu = time.perf_counter(), time.process_time()
    try:
        figures, trace, decision_ms, bag = sim_adapter.run_one(
            scenario, config, seed, bag_path=bag_path, keep_trace=keep_trace, planners=planners)
    except Exception as exc:  # the episode is reported with its cause, never dropped
        last = traceback.extract_tb(exc.__traceback__)[-1]
        figures = sim_adapter.error_figures(
            f"error:{type(exc).__name__}: {exc} ({last.filename.rsplit('/', 1)[-1]}:"
            f"{last.lineno})")
        trace, decision_ms, bag = None, None, None
    figures = {"seed": int(seed), **figures}
    return EpisodeResult(config, int(seed), figures, trace, decision_ms, bag,
                         time.perf_counter() - start, time.process_time() - cpu)


def run_benchmark(scenario: Scenario, *, episodes: Optional[int] = None, jobs: int = 2,
                  configs: Optional[Sequence[str]] = None, bags: int = 0,
                  bag_dir: Optional[str] = None, traces: int = 1,
                  progress: bool = True, planners=None) -> BenchResult:
    """Run ``episodes`` seeds (default: the scenario's) of every selected configuration.

    Args:
        jobs: worker processes (1 runs in this process).
        bags: record ROS 1 bags of the first ``bags`` seeds of every configuration into
            ``bag_dir`` (``<config>_seed<seed>.bag``).
        traces: keep the time series of the first ``traces`` seeds per configuration for plots.
        progress: show a tqdm progress bar on stderr.
        planners: None (the project's planners) or a picklable top-level callable
            ``planner_params -> planners object`` handed to the simulator (see
            :func:`~.sim_adapter.run_one`).
    """
    names = select_configs(scenario, configs)
    seeds = scenario.seeds(episodes)
    if bags and not bag_dir:
        raise ValueError("bags > 0 needs a bag_dir")
    tasks = []
    for i, seed in enumerate(seeds):
        for name in names:
            bag = f"{bag_dir}/{name}_seed{seed}.bag" if i < bags else None
            tasks.append((name, seed, bag, i < traces))
    out = BenchResult(scenario, seeds, {n: [] for n in names}, jobs=max(1, int(jobs)))
    start = time.perf_counter()
    bar = tqdm(total=len(tasks), desc=scenario.name, unit="ep", disable=not progress,
               dynamic_ncols=True)
    try:
        if out.jobs == 1:
            for task in tasks:
                out.results[task[0]].append(_run_task(*task, scenario=scenario,
                                                      planners=planners))
                bar.update(1)
        else:
            ctx = mp.get_context("spawn")
            with ProcessPoolExecutor(max_workers=out.jobs, mp_context=ctx,
                                     initializer=_init_worker,
                                     initargs=(scenario, planners)) as pool:
                futures = {pool.submit(_run_task, *task): task for task in tasks}
                for fut in as_completed(futures):
                    try:
                        res = fut.result()
                    except Exception as exc:  # the worker died (e.g. a crash in the core)
                        name, seed = futures[fut][:2]
                        from . import sim_adapter

                        figures = {"seed": int(seed), **sim_adapter.error_figures(
                            f"error:worker:{type(exc).__name__}: {exc}")}
                        res = EpisodeResult(name, int(seed), figures)
                    out.results[res.config].append(res)
                    bar.update(1)
    finally:
        bar.close()
    for name in names:
        out.results[name].sort(key=lambda r: r.seed)
    out.wall_s = time.perf_counter() - start
    return out
