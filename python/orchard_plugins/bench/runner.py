"""Episode runner: every configuration of a scenario (or of every scenario of a suite) over the
same seed list.

The unit of work is a :class:`Task` (scenario, configuration, seed); an engine
(:mod:`.engines`: the local process pool by default, or a Ray cluster) runs
:func:`run_task` on each and hands back an :class:`EpisodeResult` as it finishes. An episode that
raises is kept as an ``error`` outcome with the exception as its cause, so no episode is ever
dropped from a report.

With an :class:`~.store.EpisodeStore`, every finished episode is appended to ``episodes.jsonl``
at once, episodes already there are not run again (``--resume``), and a Ctrl-C returns what has
finished with ``partial=True`` instead of losing it.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence

from tqdm import tqdm

from .scenario import Scenario
from .task import EpisodeResult, Task, run_task, worker_error as _worker_error

__all__ = ["Task", "EpisodeResult", "BenchResult", "run_task", "run_tasks", "run_benchmark",
           "scenario_tasks", "collect", "select_configs"]


@dataclass
class BenchResult:
    """Every episode of a run of one scenario, by configuration (each list in seed order).

    ``partial``: the run was interrupted and some episodes are missing (``expected`` is how
    many the complete run has)."""

    scenario: Scenario
    seeds: List[int]
    results: Dict[str, List[EpisodeResult]] = field(default_factory=dict)
    wall_s: float = 0.0
    jobs: int = 1
    partial: bool = False
    expected: int = 0
    engine: str = ""


def select_configs(scenario: Scenario, names: Optional[Sequence[str]]) -> List[str]:
    """The configurations to run: all of the scenario's, or the named ones (in that order, each
    once: a name given twice would run every seed twice)."""
    if not names:
        return list(scenario.configs)
    names = list(dict.fromkeys(names))
    unknown = [n for n in names if n not in scenario.configs]
    if unknown:
        raise ValueError(f"{scenario.source}: configs: no configuration named "
                         f"{', '.join(unknown)} (the file has {', '.join(scenario.configs)})")
    return list(names)


def _from_record(rec: Dict[str, Any]) -> EpisodeResult:
    return EpisodeResult(rec["config"], int(rec["seed"]), rec["figures"], None,
                         rec.get("decision_ms"), rec.get("bag"), float(rec.get("wall_s", 0.0)),
                         float(rec.get("cpu_s", 0.0)))


def run_tasks(tasks: Sequence[Task], *, engine=None, store=None, progress: bool = True,
              desc: str = "episodes", on_result: Optional[Callable] = None):
    """Run ``tasks`` on ``engine`` (default: 2 local jobs); returns (results in task order with
    None for an episode that did not finish, interrupted flag).

    Episodes already in ``store`` are taken from it; every new one is appended to it as it
    finishes (figures as stored, so a resumed run reports the same values). ``on_result(task,
    result)`` is called for each finished episode (e.g. to update a progress bar's text).
    """
    from .engines import LocalEngine
    from .store import roundtrip

    if engine is None:
        with LocalEngine(2) as engine:
            return run_tasks(tasks, engine=engine, store=store, progress=progress, desc=desc,
                             on_result=on_result)
    out: List[Optional[EpisodeResult]] = [None] * len(tasks)
    todo = []
    for i, task in enumerate(tasks):
        rec = store.get(task.scenario, task.config, task.seed) if store is not None else None
        if rec is not None:
            out[i] = _from_record(rec)
        else:
            todo.append(i)
    bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), desc=desc, unit="ep",
               disable=not progress, dynamic_ncols=True)
    interrupted = False
    runs = engine.run([tasks[i] for i in todo], _worker_error)
    try:
        for j, res in runs:
            i = todo[j]
            res.figures = roundtrip(res.figures)
            worker_died = str(res.figures.get("cause", "")).startswith("error:worker:")
            if store is not None and not worker_died:  # a dead worker's episode is run again
                store.append(tasks[i].scenario, res)
            out[i] = res
            bar.update(1)
            if on_result is not None:
                on_result(tasks[i], res)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        runs.close()
        bar.close()
    return out, interrupted


def scenario_tasks(scenario: Scenario, *, seeds: Sequence[int], configs: Sequence[str],
                   bags: int = 0, bag_dir: Optional[str] = None, traces: int = 1,
                   planners=None, executive: str = "sim") -> List[Task]:
    """Every (configuration, seed) task of one scenario, seed by seed (``executive``: "sim" or
    "move_base", see :class:`Task`)."""
    if bags and not bag_dir:
        raise ValueError("bags > 0 needs a bag_dir")
    tasks = []
    for i, seed in enumerate(seeds):
        for name in configs:
            bag = f"{bag_dir}/{name}_seed{seed}.bag" if i < bags else None
            tasks.append(Task(scenario, name, int(seed), bag, i < traces, planners, executive))
    return tasks


def collect(scenario: Scenario, seeds, configs, tasks, results, *, interrupted: bool, wall_s: float,
            engine) -> BenchResult:
    """The :class:`BenchResult` of one scenario from its tasks' results (missing ones left out)."""
    out = BenchResult(scenario, list(seeds), {n: [] for n in configs},
                      jobs=getattr(engine, "workers", 1), engine=getattr(engine, "name", ""))
    for task, res in zip(tasks, results):
        if task.scenario is scenario and res is not None:
            out.results[task.config].append(res)
    for name in configs:
        out.results[name].sort(key=lambda r: r.seed)
    out.expected = len(seeds) * len(configs)
    out.partial = interrupted or sum(map(len, out.results.values())) < out.expected
    out.wall_s = wall_s
    return out


def run_benchmark(scenario: Scenario, *, episodes: Optional[int] = None, jobs: int = 2,
                  configs: Optional[Sequence[str]] = None, bags: int = 0,
                  bag_dir: Optional[str] = None, traces: int = 1,
                  progress: bool = True, planners=None, store=None, engine=None,
                  executive: str = "sim") -> BenchResult:
    """Run ``episodes`` seeds (default: the scenario's) of every selected configuration.

    Args:
        jobs: local worker processes (1 runs in this process); ignored when ``engine`` is given.
        bags: record ROS 1 bags of the first ``bags`` seeds of every configuration into
            ``bag_dir`` (``<config>_seed<seed>.bag``).
        traces: keep the time series of the first ``traces`` seeds per configuration for plots.
        progress: show a tqdm progress bar on stderr.
        planners: None (the project's planners) or a picklable top-level callable
            ``planner_params -> planners object`` handed to the simulator (see
            :func:`~.sim_adapter.run_one`).
        store: an :class:`~.store.EpisodeStore`: finished episodes are appended to it, the ones
            already in it are not run again.
        engine: an engine of :mod:`.engines` (default: ``LocalEngine(jobs)``).
        executive: "sim" (the stand-in loop) or "move_base" (the real move_base; ``configs``
            are then the ones :func:`~.movebase_executive.runnable_configs` chose).
    """
    from .engines import LocalEngine

    names = select_configs(scenario, configs) if executive == "sim" else list(configs)
    seeds = scenario.seeds(episodes)
    tasks = scenario_tasks(scenario, seeds=seeds, configs=names, bags=bags, bag_dir=bag_dir,
                           traces=traces, planners=planners, executive=executive)
    own = engine is None
    engine = engine or LocalEngine(jobs)
    start = time.perf_counter()
    try:
        results, interrupted = run_tasks(tasks, engine=engine, store=store, progress=progress,
                                         desc=scenario.name)
    finally:
        if own:
            engine.close()
    return collect(scenario, seeds, names, tasks, results, interrupted=interrupted,
                   wall_s=time.perf_counter() - start, engine=engine)
