"""Where each failure comes from: a post-pass over a finished benchmark run.

A failure is an episode without safe success (docs/benchmark_definition.md): a run that reached
the goal but broke a safety floor is one. Every failed episode of a classified configuration is
run again (the same seed gives the same log), the clairvoyant oracle (:mod:`.oracle`) searches it
for a safe win (with the scenario's floors), and the episode gets a class:

* ``unavoidable``: the oracle's search was exhausted (no command sequence within the robot's
  limits avoids the failure and keeps the floors under the oracle's rules); the floor that made
  it so goes beside it (``unavoidable_floor``: ``person_floor``, ..., ``contact`` when not even a
  contact-free way exists), and the summary counts it as ``unavoidable:<floor>``;
* ``perception``: otherwise, when the configuration's ground-truth twin (the configuration with
  the same preset and parameters and ``perception: ground_truth``) succeeded SAFELY on the same
  seed;
* ``planner``: otherwise (also every avoidable failure of a ground-truth configuration).

The class goes into the episode's figures as ``failure_class`` and the oracle's result as
``oracle`` (status, nodes, seconds, ...), so results.json carries both and report.md counts them.
"""
from __future__ import annotations

import dataclasses
import time
from typing import Dict, List, Optional, Sequence

from .oracle import OracleParams, explain_failure
from .runner import BenchResult

__all__ = ["CLASSES", "ground_truth_twins", "classified_configs", "classify_failures",
           "classes_markdown", "badness"]

#: Failure classes, in report order.
CLASSES = ("unavoidable", "perception", "planner")


def _key(cfg):
    """What the configuration's planners are built from (compared with ==)."""
    from orchard_plugins.planner_config import split_planner_params

    return split_planner_params(cfg.planner_params())


def ground_truth_twins(scenario) -> Dict[str, str]:
    """Sensor configuration -> its ground-truth twin (same preset and parameters, perception
    ground_truth), for every configuration that has one."""
    gts = [c for c in scenario.configs.values() if c.perception == "ground_truth"]
    out = {}
    for c in scenario.configs.values():
        if c.perception == "ground_truth":
            continue
        twin = next((g.name for g in gts if _key(g) == _key(c)), None)
        if twin is not None:
            out[c.name] = twin
    return out


def classified_configs(scenario, names: Optional[Sequence[str]] = None) -> List[str]:
    """The configurations whose failures are classified: ``names``, or by default every
    configuration with a ground-truth twin and the twins themselves."""
    if names is not None:
        unknown = [n for n in names if n not in scenario.configs]
        if unknown:
            raise ValueError(f"classify: no configuration named {', '.join(unknown)}")
        return list(names)
    twins = ground_truth_twins(scenario)
    return [n for n in scenario.configs if n in twins or n in twins.values()]


def _explain(scenario, name: str, seed: int, params, planners):
    """One failed episode run again and searched: (config, seed, OracleResult, the re-run's
    outcome, its badness key, seconds). Top level so worker processes can run it."""
    from . import sim_adapter

    start = time.perf_counter()
    cfg, log = sim_adapter.episode_log(scenario, name, seed, planners=planners)
    oracle = explain_failure(cfg, seed, log, params)
    return name, seed, oracle, str(log.outcome), badness(log), time.perf_counter() - start


def classify_failures(bench: BenchResult, *, configs: Optional[Sequence[str]] = None,
                      params: Optional[OracleParams] = None, planners=None, progress: bool = False,
                      keep_logs: int = 0, jobs: int = 1) -> Dict[str, list]:
    """Classifies the failed episodes of ``bench`` in place (figures ``failure_class`` and
    ``oracle``), in ``jobs`` worker processes (``spawn``; 1: in this process). Returns
    {config: [(EpisodeResult, EpisodeLog, OracleResult), ...]} of the ``keep_logs`` worst
    failures per configuration (:func:`badness`; their logs made again), for the failure
    plots."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    from tqdm import tqdm

    from . import sim_adapter

    scenario = bench.scenario
    twins = ground_truth_twins(scenario)
    params = params or OracleParams()
    if params.floors is None:     # the scenario's floors: a safe win is searched for
        params = dataclasses.replace(params, floors=getattr(scenario, "safety", None))
    # a sensor configuration is classified only when its twin ran (else perception and planner
    # cannot be told apart)
    names = [n for n in classified_configs(scenario, configs) if n in bench.results
             and (n not in twins or twins[n] in bench.results)]
    success = {n: {r.seed: _safe_success(r.figures) for r in res}
               for n, res in bench.results.items()}
    by_key = {(n, r.seed): r for n in names for r in bench.results[n]
              if not _safe_success(r.figures) and r.figures.get("outcome") != "error"}
    tasks = [(scenario, n, seed, params, planners) for n, seed in by_key]
    bar = tqdm(total=len(tasks), desc=f"{scenario.name} oracle", unit="ep", disable=not progress,
               dynamic_ncols=True)
    done = []
    try:
        if jobs <= 1 or len(tasks) <= 1:
            for task in tasks:
                done.append(_explain(*task))
                bar.update(1)
        else:
            with ProcessPoolExecutor(max_workers=int(jobs), mp_context=mp.get_context("spawn")) as pool:
                for out in pool.map(_explain, *zip(*tasks)):
                    done.append(out)
                    bar.update(1)
    finally:
        bar.close()
    ranked: Dict[str, list] = {}
    for name, seed, oracle, rerun, bad, secs in done:
        res = by_key[(name, seed)]
        twin = twins.get(name)
        if oracle.unavoidable:
            cls = "unavoidable"
        elif twin is not None and success.get(twin, {}).get(seed):
            cls = "perception"
        else:
            cls = "planner"
        info = oracle.as_dict()
        info["rerun_outcome"] = rerun
        info["total_seconds"] = round(secs, 3)
        res.figures["failure_class"] = cls
        if cls == "unavoidable" and oracle.floor:
            res.figures["unavoidable_floor"] = oracle.floor
        else:
            res.figures.pop("unavoidable_floor", None)
        res.figures["oracle"] = info
        ranked.setdefault(name, []).append((bad, res, oracle))
    kept: Dict[str, list] = {}
    for name, items in ranked.items():
        for _, res, oracle in sorted(items, key=lambda x: x[0])[:max(0, int(keep_logs))]:
            _, log = sim_adapter.episode_log(scenario, name, res.seed, planners=planners)
            kept.setdefault(name, []).append((res, log, oracle))
    return kept


def _safe_success(figures) -> bool:
    """Safe success of an episode's figures (plain success in figures from before the floors)."""
    v = figures.get("safe_success_rate")
    return bool(figures.get("success_rate") if v is None else v)


def badness(log):
    """Sort key of a failed episode, worst first: collisions by speed at impact (fastest first),
    then the other failures by how far from the goal they ended (farthest first)."""
    import math

    import numpy as np

    if str(log.outcome) == "collision":
        v = float(log.collision_speed)
        return (0, -(v if math.isfinite(v) else 0.0), int(log.seed))
    p = np.asarray(log.pose_true, dtype=float)
    p = p[np.isfinite(p).all(axis=1)]
    goal = np.asarray(log.route, dtype=float)[-1]
    d = float(np.hypot(*(p[-1, :2] - goal[:2]))) if len(p) else 0.0
    return (1, -d, int(log.seed))


def classes_markdown(doc) -> str:
    """Per classified configuration: its failures by class, the oracle's statuses and its cost."""
    lines = []
    for name, cfg in doc["configs"].items():
        eps = [e for e in cfg["episodes"] if e.get("failure_class")]
        if not eps:
            continue
        counts = {c: sum(e["failure_class"] == c for e in eps) for c in CLASSES}
        status: Dict[str, int] = {}
        for e in eps:
            st = (e.get("oracle") or {}).get("status", "?")
            status[st] = status.get(st, 0) + 1
        secs = [float((e.get("oracle") or {}).get("seconds") or 0.0) for e in eps]
        floors: Dict[str, int] = {}
        for e in eps:
            if e["failure_class"] == "unavoidable" and e.get("unavoidable_floor"):
                floors[e["unavoidable_floor"]] = floors.get(e["unavoidable_floor"], 0) + 1
        why = (" (" + ", ".join(f"{k} {v}" for k, v in sorted(floors.items())) + ")") if floors else ""
        lines.append(f"- {name}: " + ", ".join(f"{c} {counts[c]}" + (why if c == "unavoidable" else "")
                                               for c in CLASSES)
                     + f" (oracle: " + ", ".join(f"{k} {v}" for k, v in sorted(status.items()))
                     + f"; {sum(secs) / len(secs):.1f} s per failed episode, max {max(secs):.1f} s)")
    return "\n".join(lines)


def write_failure_plots(kept: Dict[str, list], scenario, out_dir) -> List[str]:
    """One picture per kept failure (``failure_<config>_seed<seed>.png``): trunks and static
    objects, the robot's true trajectory, every obstacle's path (its position at the failure
    marked), the robot's footprint and a cross at the collision / stall point, and the
    oracle's escape when it found one. Returns the file names written."""
    import pathlib

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.patches import Circle, Polygon

    from orchard_plugins.sim.geometry import box_corners

    from . import sim_adapter
    from .oracle import escape_trajectory

    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, items in kept.items():
        for res, log, oracle in items:
            p = np.asarray(log.pose_true, dtype=float)
            ok = np.isfinite(p).all(axis=1)
            p = p[ok]
            t_fail = oracle.failure_t
            k = int(np.clip(np.searchsorted(log.t, t_fail), 0, len(log.t) - 1))
            fx, fy = log.pose_true[k, 0], log.pose_true[k, 1]
            xs = np.concatenate([p[:, 0], np.asarray(log.obstacle_xy)[..., 0].ravel()])
            ys = np.concatenate([p[:, 1], np.asarray(log.obstacle_xy)[..., 1].ravel()])
            xs, ys = xs[np.isfinite(xs)], ys[np.isfinite(ys)]
            x0, x1 = max(fx - 6.0, xs.min() - 1), min(fx + 6.0, xs.max() + 1)
            y0, y1 = max(fy - 3.0, ys.min() - 1), min(fy + 3.0, ys.max() + 1)
            fig, ax = plt.subplots(figsize=(9, 9 * max(y1 - y0, 1) / max(x1 - x0, 1) + 1.2))
            for x, y, r in np.asarray(log.trunks):
                if x0 - 1 <= x <= x1 + 1 and y0 - 1 <= y <= y1 + 1:
                    ax.add_patch(Circle((x, y), r, color="saddlebrown"))
            for o in log.static_objects or []:
                if o.is_box:
                    c = box_corners(np.array([[o.x, o.y, o.length / 2, o.width / 2, o.yaw]]))[0]
                    ax.add_patch(Polygon(c, color="dimgray" if o.known else "orange"))
                else:
                    ax.add_patch(Circle((o.x, o.y), o.radius, color="dimgray" if o.known else "orange"))
            ax.plot(p[:, 0], p[:, 1], "-", color="tab:blue", lw=1.5, label=f"robot ({name})")
            oxy = np.asarray(log.obstacle_xy)
            radii = list(log.obstacle_radii if log.obstacle_radii is not None else [])
            for j, oname in enumerate(log.obstacle_names):
                ax.plot(oxy[:, j, 0], oxy[:, j, 1], "--", color="tab:red", lw=1,
                        label="obstacle paths" if j == 0 else None)
                ax.add_patch(Circle(tuple(oxy[k, j]), radii[j] if j < len(radii) else 0.2,
                                    fill=False, color="tab:red"))
                ax.annotate(oname, tuple(oxy[k, j]), fontsize=7, color="tab:red")
            hl = scenario.robot.get("length", 0.6) / 2
            hw = scenario.robot.get("width", 0.5) / 2
            fp = box_corners(np.array([[fx, fy, hl, hw, log.pose_true[k, 2]]]))[0]
            ax.add_patch(Polygon(fp, fill=False, color="tab:blue"))
            ax.plot([fx], [fy], "x", color="k", ms=10, mew=2,
                    label=f"{log.outcome} at t = {t_fail:.1f} s")
            if oracle.status == "escaped":
                cfg = sim_adapter.config_of(scenario, name)
                esc = escape_trajectory(cfg, res.seed, log, oracle)
                ax.plot(esc[:, 0], esc[:, 1], "-", color="tab:green", lw=1.5, label="oracle's escape")
            ax.set_xlim(x0, x1)
            ax.set_ylim(y0, y1)
            ax.set_aspect("equal")
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]")
            cause = res.figures.get("safety_cause") if log.outcome == "success" else log.cause
            ax.set_title(f"{scenario.name} {name} seed {res.seed}: {cause}; class "
                         f"{res.figures.get('failure_class')} (oracle {oracle.status})", fontsize=9)
            ax.legend(fontsize=7, loc="upper left")
            fname = f"failure_{name}_seed{res.seed}.png"
            fig.tight_layout()
            fig.savefig(out_dir / fname, dpi=110)
            plt.close(fig)
            written.append(fname)
    return written
