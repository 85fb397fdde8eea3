#!/usr/bin/env python3
"""Benchmark of the improved A* global planner: prints figures, asserts nothing.

Maps: orchard lattices at 0.05 m, 0.15 m trunks on a 2 m x 2 m lattice (x = 2, 4, ...; y = 1, 3,
...). 40 x 20 m from (1, 2) to (39, 18) and 200 x 100 m from (1, 2) to (199, 98). For the improved
planner and the traditional baseline, in one process:

- cached: the same map again (the distance field is reused: only its content hash is computed);
- cold: the map changed since the last call (one free cell toggled between cost 0 and 1, which
  changes no path), so the distance field is recomputed; the planner's buffers are reused;
- first: the first call of a new planner (buffers allocated, pages faulted in);

median milliseconds of the distance field update, the search and the smoothing separately,
expansions, path length, minimum clearance and the planner's own memory per cell.

Usage: python bench/bench_global_planner.py [--reps 30] [--maps small,large] [--json out.json]
       python bench/bench_global_planner.py --sweep   # the l3 / alpha measurements of the docs
"""
import argparse
import json
import os
import statistics
import sys
import time

import numpy as np

from orchard_plugins import Costmap, ImprovedAStar
from orchard_plugins.maps import orchard_lattice

MAPS = {
    "small": dict(size=(40.0, 20.0), start=(1.0, 2.0, 0.0), goal=(39.0, 18.0, 0.0),
                  targets=dict(cached=1.0, cold=5.0)),
    "large": dict(size=(200.0, 100.0), start=(1.0, 2.0, 0.0), goal=(199.0, 98.0, 0.0),
                  targets=dict(cached=15.0, cold=80.0)),
}
MODES = ("improved", "traditional")
BYTES_PER_CELL_TARGET = 16.0


def median(xs):
    return statistics.median(xs) if xs else float("nan")


def bench_map(name, spec, reps):
    w, h = spec["size"]
    base = orchard_lattice(w, h)
    rows = []
    for mode in MODES:
        planner = ImprovedAStar(preset=mode)
        costs = base.costs.copy()
        cm = Costmap(costs, base.resolution, base.origin)
        t0 = time.perf_counter()
        first = planner.plan(cm, spec["start"], spec["goal"])
        first_wall = (time.perf_counter() - t0) * 1e3
        cached, cold, cached_cpu, cold_cpu = [], [], [], []
        for _ in range(reps):
            c0 = time.thread_time()
            cached.append(planner.plan(cm, spec["start"], spec["goal"]))
            cached_cpu.append((time.thread_time() - c0) * 1e3)
        for _ in range(reps):
            costs[0, 0] ^= 1  # a changed map: cost 0 <-> 1 (free either way)
            c0 = time.thread_time()
            cold.append(planner.plan(cm, spec["start"], spec["goal"]))
            cold_cpu.append((time.thread_time() - c0) * 1e3)
        assert all(r.distance_field_cached for r in cached)
        assert not any(r.distance_field_cached for r in cold)
        cells = costs.size
        rows.append(dict(
            map=name, mode=mode, cells=cells,
            first_ms=first.compute_ms, first_wall_ms=first_wall,
            cached_ms=median([r.compute_ms for r in cached]),
            cached_df_ms=median([r.distance_field_ms for r in cached]),
            cached_search_ms=median([r.search_ms for r in cached]),
            cached_smooth_ms=median([r.smooth_ms for r in cached]),
            cold_ms=median([r.compute_ms for r in cold]),
            cached_cpu_ms=median(cached_cpu), cold_cpu_ms=median(cold_cpu),
            cold_df_ms=median([r.distance_field_ms for r in cold]),
            cold_search_ms=median([r.search_ms for r in cold]),
            expansions=first.expansions, length=first.length, min_clearance=first.min_clearance,
            poses=len(first.poses), heap_peak=planner.core.heap_peak,
            memory_bytes=planner.memory_bytes, bytes_per_cell=planner.memory_bytes / cells,
            fixed_bytes_per_cell=planner.core.bytes_per_cell,
            targets=spec["targets"],
        ))
    return rows


def print_table(rows, reps):
    print(f"improved A* benchmark: median of {reps} runs per figure, one process, one thread")
    if hasattr(os, "getloadavg"):
        print("machine load average (1/5/15 min): %.2f %.2f %.2f on %d CPUs"
              % (*os.getloadavg(), os.cpu_count() or 0))
    hdr = (f"{'map':<14}{'mode':<12}{'cached ms':>10}{'(df/search/smooth)':>22}{'cold ms':>9}"
           f"{'(df/search)':>14}{'first ms':>9}{'expans.':>9}{'length m':>10}{'min cl m':>9}"
           f"{'B/cell':>8}")
    print(hdr)
    print("-" * len(hdr))
    cpu_lines = []
    for r in rows:
        w, h = MAPS[r["map"]]["size"]
        print(f"{f'{w:.0f}x{h:.0f} m':<14}{r['mode']:<12}{r['cached_ms']:>10.3f}"
              f"{r['cached_df_ms']:>8.3f}/{r['cached_search_ms']:.3f}/{r['cached_smooth_ms']:.3f}"
              .ljust(14 + 12 + 10 + 22) +
              f"{r['cold_ms']:>9.2f}{r['cold_df_ms']:>8.2f}/{r['cold_search_ms']:.2f}".ljust(23) +
              f"{r['first_ms']:>9.2f}{r['expansions']:>9d}{r['length']:>10.3f}"
              f"{r['min_clearance']:>9.3f}{r['bytes_per_cell']:>8.2f}")
        cpu_lines.append(f"  {f'{w:.0f}x{h:.0f} m':<12}{r['mode']:<12} cached {r['cached_cpu_ms']:8.3f} ms"
                         f"   cold {r['cold_cpu_ms']:8.3f} ms")
    print()
    print("same runs, thread CPU time (excludes time the OS gave other processes; includes the "
          "Python call):")
    print("\n".join(cpu_lines))
    print()
    print("targets (wall-clock medians above; improved and traditional alike):")
    ok_all = True
    for r in rows:
        t = r["targets"]
        checks = [("cached", r["cached_ms"], t["cached"]), ("cold", r["cold_ms"], t["cold"]),
                  ("bytes/cell", r["bytes_per_cell"], BYTES_PER_CELL_TARGET)]
        for label, v, lim in checks:
            ok = v <= lim
            ok_all &= ok
            print(f"  {r['map']:<6} {r['mode']:<12} {label:<11} {v:9.3f} <= {lim:<6} "
                  f"{'met' if ok else 'NOT MET'}")
    print(f"memory: distance field 4 + g 8 + state 1 = {rows[0]['fixed_bytes_per_cell']} B/cell "
          "fixed, plus the open list (16 B per entry) and the touched-cell list (4 B per entry); "
          "B/cell above is the total the planner holds after the run")
    return ok_all


def sweep(_args):
    """Clearance vs length for l3 and alpha (the measurements behind the defaults)."""
    rng = np.random.default_rng(2)
    layouts = {
        "standard 2 m lattice": orchard_lattice(40, 20),
        "tight 0.8 m plant spacing": orchard_lattice(20, 20, plant_spacing=0.8, first_x=0.8),
    }
    print("l3/alpha sweep, smoothing off, 30 random start/goal pairs crossing rows per layout")
    for lname, cm in layouts.items():
        d = cm.distance_field().data
        free = np.argwhere(d >= 0.45)
        pairs = []
        while len(pairs) < 30:
            a, b = free[rng.integers(len(free), size=2)]
            if abs(int(a[0]) - int(b[0])) > 60:
                pairs.append((cm.cell_to_world(a[1], a[0]), cm.cell_to_world(b[1], b[0])))
        trad = ImprovedAStar(preset="traditional")
        base = [trad.plan(cm, s, g) for s, g in pairs]
        print(f"\n{lname}: traditional mean min clearance "
              f"{np.mean([b.min_clearance for b in base]):.3f} m")
        print(f"{'l3':>6}{'alpha':>7}{'mean min cl':>13}{'worst':>8}{'length x':>10}{'expans. x':>11}"
              f"{'search ms':>11}")
        for l3 in (0.25, 1.0, 4.0):
            for alpha in (0.0, 5.0, 10.0, 20.0):
                p = ImprovedAStar(l3=l3, alpha=alpha, smooth=False)
                rs = [p.plan(cm, s, g) for s, g in pairs]
                print(f"{l3:>6}{alpha:>7}{np.mean([r.min_clearance for r in rs]):>13.3f}"
                      f"{np.min([r.min_clearance for r in rs]):>8.3f}"
                      f"{np.mean([r.length / b.length for r, b in zip(rs, base)]):>10.4f}"
                      f"{np.mean([r.expansions / b.expansions for r, b in zip(rs, base)]):>11.2f}"
                      f"{np.mean([r.search_ms for r in rs]):>11.3f}")
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=30, help="repetitions per figure (default 30)")
    ap.add_argument("--maps", default="small,large", help="comma list of: small, large")
    ap.add_argument("--json", help="also write the figures to this JSON file")
    ap.add_argument("--sweep", action="store_true", help="run the l3/alpha sweep instead")
    args = ap.parse_args(argv)
    if args.sweep:
        return sweep(args)
    if args.reps < 1:
        ap.error("--reps must be >= 1")
    names = [m.strip() for m in args.maps.split(",") if m.strip()]
    for n in names:
        if n not in MAPS:
            ap.error(f"unknown map {n!r} (known: {', '.join(MAPS)})")
    rows = []
    for n in names:
        rows.extend(bench_map(n, MAPS[n], args.reps))
    print_table(rows, args.reps)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
