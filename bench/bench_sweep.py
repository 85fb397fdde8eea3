#!/usr/bin/env python3
"""Scale figure of the episode engines: episodes per second of S1 (improved configuration) on 1
and 2 local worker processes and on a local Ray cluster of 2 one-CPU nodes (started and stopped
by this script on 127.0.0.1), and the overhead per episode of each path.

Overhead per episode = (wall time x workers - sum of the episodes' own wall time in the
workers) / episodes: everything that is not running an episode (pickling, scheduling, result
transfer, idle workers at the end of the batch). It is quoted as a % of an S1 episode's CPU time
(median, from the 1-job run); the goal for the Ray path is < 5%. The dispatch column measures
the same with ``--dispatch`` near-empty episodes (S1 with a 0.01 x time limit), where the idle
tail of a batch no longer counts: the cost of handing one episode to the engine and back. Each engine is warmed up first
(worker start-up and imports are not counted). On a machine shared with other jobs the figures
move by tens of %; run it on an idle machine for numbers to compare.

    nice -n 5 .venv/bin/python bench/bench_sweep.py [--episodes 16] [--no-ray]
"""
import argparse
import pathlib
import statistics
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]


def measure(engine, tasks, warm):
    from orchard_plugins.bench.runner import run_tasks

    run_tasks(warm, engine=engine, progress=False)            # worker start-up, imports
    start = time.perf_counter()
    results, interrupted = run_tasks(tasks, engine=engine, progress=False)
    wall = time.perf_counter() - start
    assert not interrupted and all(r is not None for r in results)
    busy = sum(r.wall_s for r in results)
    return {"wall": wall, "eps": len(tasks) / wall, "overhead": (wall * engine.workers - busy)
            / len(tasks), "cpu": [r.cpu_s for r in results], "workers": engine.workers}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=16, help="timed episodes per engine (16)")
    ap.add_argument("--dispatch", type=int, default=40,
                    help="near-empty episodes per engine for the dispatch overhead (40)")
    ap.add_argument("--no-ray", action="store_true", help="skip the Ray cluster")
    args = ap.parse_args(argv)

    from orchard_plugins.bench.engines import LocalEngine, RayEngine
    from orchard_plugins.bench.runner import Task
    from orchard_plugins.bench.scenario import load_scenario

    import dataclasses

    sc = load_scenario(ROOT / "scenarios" / "s1_straight_alley.yaml")
    tasks = [Task(sc, "improved", sc.seed + i) for i in range(args.episodes)]
    # Dispatch cost alone: S1 cut to a 0.01 x time limit (the episode ends at once), many of them,
    # so the idle tail of a batch and the episode's own length do not enter the figure.
    short = dataclasses.replace(sc, time_limit_factor=0.01)
    quick = [Task(short, "improved", sc.seed + i) for i in range(args.dispatch)]
    warm = [Task(sc, "improved", sc.seed + 10000 + i) for i in range(2)]
    rows = []
    for jobs in (1, 2):
        with LocalEngine(jobs) as engine:
            m = measure(engine, tasks, warm)
            m["dispatch"] = measure(engine, quick, warm[:0])["overhead"]
            rows.append((f"local, {jobs} worker{'s' if jobs > 1 else ''}", m))
    if not args.no_ray:
        from orchard_plugins.bench.ray_local import LocalRayCluster

        with LocalRayCluster(nodes=2) as address:
            engine = RayEngine(address)
            try:
                m = measure(engine, tasks, warm)
                m["dispatch"] = measure(engine, quick, warm[:0])["overhead"]
                rows.append(("ray, 2 nodes x 1 CPU", m))
            finally:
                engine.close()
    cpu = statistics.median(rows[0][1]["cpu"])
    print(f"S1 improved, {args.episodes} episodes per engine; S1 episode CPU time median "
          f"{cpu:.3f} s (1-worker run)")
    print(f"{'engine':24s} {'episodes/s':>10s} {'wall s':>8s} {'overhead/episode':>17s} "
          f"{'% of S1 CPU':>11s} {'dispatch/episode':>17s} {'% of S1 CPU':>11s}")
    for name, m in rows:
        print(f"{name:24s} {m['eps']:10.2f} {m['wall']:8.1f} {1000 * m['overhead']:14.1f} ms "
              f"{100 * m['overhead'] / cpu:10.1f}% {1000 * m['dispatch']:14.1f} ms "
              f"{100 * m['dispatch'] / cpu:10.1f}%")
    if len(rows) == 3:
        d = rows[2][1]["dispatch"]
        print(f"ray path dispatch overhead: {1000 * d:.1f} ms per episode = {100 * d / cpu:.1f}% "
              f"of an S1 episode's CPU time (goal < 5%)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
