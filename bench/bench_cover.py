#!/usr/bin/env python3
"""Benchmark of the coverage route planner on a big block (target: the route of 60 rows
x 300 m in < 1 s).

Draws an orchard (rows x trees, 2 m rows, 2 m trees by default, 0.05 m map), detects its rows in
the occupancy grid, and plans the route (items, order, every headland transition with the
improved A*) --repeat times; prints the median times, the route length and the snake order's.
Also prints the row detection accuracy over --orchards generated orchards (0.1 m jitter, 15 %
missing trees): the share of rows within 0.05 m of the planted line.

    PYTHONPATH=python python bench/bench_cover.py [--rows 60] [--length 300] [--side right]
"""
import argparse
import statistics
import time


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rows", type=int, default=60)
    ap.add_argument("--length", type=float, default=300.0, help="[m] row length (default 300)")
    ap.add_argument("--side", default="right", choices=("left", "right", "both"))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--orchards", type=int, default=20, help="orchards for the detection figures (0: skip)")
    args = ap.parse_args(argv)

    import numpy as np
    from orchard_plugins.cover.route import ToolSpec, plan_route
    from orchard_plugins.cover.rows import rows_from_occupancy
    from orchard_plugins.sim.world import OrchardSpec, OrchardWorld, polyline_distance

    trees = int(round(args.length / 2.0)) + 1
    world = OrchardWorld(OrchardSpec(rows=args.rows, trees_per_row=trees), np.random.default_rng(0))
    t0 = time.perf_counter()
    occ = world.occupancy()
    t1 = time.perf_counter()
    c1 = time.process_time()
    rows = rows_from_occupancy(occ, world.resolution)
    t2 = time.perf_counter()
    c2 = time.process_time()
    print(f"block: {args.rows} rows x {(trees - 1) * 2.0:.0f} m, map {occ.shape[1]} x {occ.shape[0]} cells; "
          f"rasterised in {1e3 * (t1 - t0):.0f} ms, {len(rows)} rows detected in {1e3 * (t2 - t1):.0f} ms "
          f"({1e3 * (c2 - c1):.0f} ms CPU)")
    times, cpu, route = [], [], None
    for _ in range(args.repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        route = plan_route(rows, (1.0, 1.0, 0.0), occ, world.resolution, tool=ToolSpec(side=args.side))
        times.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
    tm = route.timings
    print(f"route ({route.method}, tool {args.side}): median {1e3 * statistics.median(times):.0f} ms wall, "
          f"{1e3 * statistics.median(cpu):.0f} ms CPU over {args.repeat} (last run: items {tm['items_ms']:.0f} ms, order {tm['order_ms']:.0f} ms, "
          f"{len(route.segments) - len(route.items)} transitions with the improved A* {tm['transitions_ms']:.0f} ms)")
    print(f"route length {route.length:.1f} m ({len(route.items)} passes, {route.pass_length:.1f} m of passes); "
          f"estimate {route.estimated_cost:.1f} m vs snake order {route.baseline_cost:.1f} m "
          f"({100 * (1 - route.estimated_cost / route.baseline_cost):.1f} % shorter)")
    if args.orchards <= 0:
        return 0
    errs, wrong = [], 0
    rng = np.random.default_rng(1)
    for k in range(args.orchards):
        spec = OrchardSpec(rows=int(rng.integers(3, 9)), trees_per_row=int(rng.integers(10, 31)),
                           row_spacing=float(rng.uniform(1.8, 4.0)), plant_spacing=float(rng.uniform(1.0, 2.0)),
                           position_jitter=0.1, jitter_distribution="uniform", missing_probability=0.15,
                           row_bend=float(rng.choice([0.0, rng.uniform(-0.25, 0.25)])))
        w = OrchardWorld(spec, np.random.default_rng(100 + k))
        det = rows_from_occupancy(w.occupancy(), w.resolution)
        if len(det) != spec.rows:
            wrong += 1
            continue
        for j, r in enumerate(det):
            true = w.row_line(j)
            s = true @ r.u
            sel = (s >= r.s0) & (s <= r.s1)
            errs.append(float(np.mean(polyline_distance(true[sel], r.line))))
    e = np.array(errs)
    print(f"detection over {args.orchards} orchards (uniform 0.1 m jitter, 15 % missing, bends up to 0.25 m): "
          f"{wrong} with a row missed or invented; {len(e)} rows, mean error {e.mean():.3f} m, "
          f"95th percentile {np.percentile(e, 95):.3f} m, within 0.05 m: {100 * np.mean(e <= 0.05):.1f} %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
