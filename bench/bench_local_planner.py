#!/usr/bin/env python3
"""Decision time of one DWA cycle, traditional vs improved.

One cycle = distance field of the local costmap (recomputed: the window moves with the robot, so
its contents change every cycle) + sampling, eq. 2 rollouts and scoring. Setting: 20 x 40 samples,
2.0 s horizon at 0.1 s, a 4 m x 4 m local costmap at 0.05 m cut from an orchard alley (2 m rows,
0.15 m trunks every 2 m), 5 tracked obstacles around the robot, robot driving along the alley at
0.3 m/s. The time is the core's own (``DWAResult.compute_ms``, steady clock); the wall time of the
Python call is printed too. Usage:

    PYTHONPATH=python python bench/bench_local_planner.py [--cycles 2000] [--vx 20 --vth 40]
"""
import argparse
import sys
import time

import numpy as np

import orchard_plugins as op

RES = 0.05


class _Grid:
    def __init__(self, costs, resolution, origin):
        self.costs, self.resolution, self.origin = costs, resolution, origin


def orchard_alley(length=40.0):
    nx, ny = int((length + 8.0) / RES), int(8.0 / RES)
    x0, y0 = -4.0, -4.0
    X, Y = np.meshgrid(x0 + (np.arange(nx) + 0.5) * RES, y0 + (np.arange(ny) + 0.5) * RES)
    costs = np.zeros((ny, nx), np.uint8)
    for ty in (-1.0, 1.0):
        for tx in np.arange(-2.0, length + 4.0, 2.0):
            costs[(X - tx) ** 2 + (Y - ty) ** 2 <= (0.075 + RES / 2) ** 2] = 254
    return _Grid(costs, RES, (x0, y0))


def local_window(world, x, y, size=4.0):
    n = int(round(size / RES))
    ix = int(np.floor((x - size / 2 - world.origin[0]) / RES))
    iy = int(np.floor((y - size / 2 - world.origin[1]) / RES))
    out = np.zeros((n, n), np.uint8)
    H, W = world.costs.shape
    y0, x0, y1, x1 = max(iy, 0), max(ix, 0), min(iy + n, H), min(ix + n, W)
    out[y0 - iy:y1 - iy, x0 - ix:x1 - ix] = world.costs[y0:y1, x0:x1]
    return _Grid(out, RES, (world.origin[0] + ix * RES, world.origin[1] + iy * RES))


def obstacles_around(x, t):
    """5 tracked obstacles: two crossers ahead, one walking toward the robot, two standing."""
    return [op.Obstacle(x + 2.5, 0.9 - 0.2 * (t % 4.0), 0.0, -0.2, 0.2),
            op.Obstacle(x + 3.0, -0.8, 0.0, 0.15, 0.2),
            op.Obstacle(x + 3.5, 0.3, -0.3, 0.0, 0.25),
            op.Obstacle(x - 1.0, 0.6, 0.0, 0.0, 0.2),
            op.Obstacle(x + 1.5, -1.3, 0.0, 0.0, 0.15)]


def run(preset, cycles, vx, vth, world, path):
    dwa = op.ImprovedDWA(preset=preset, vx_samples=vx, vth_samples=vth, sim_time=2.0,
                         sim_granularity=0.1)
    # Pre-cut the windows so that the timed loop holds nothing but the planner call.
    xs = [(k * 0.03) % 30.0 for k in range(cycles)]
    windows = [local_window(world, x, 0.05) for x in xs]
    core_ms, wall_ms, modes = [], [], {}
    for k, x in enumerate(xs):
        if k % 50 == 0:
            dwa.reset()  # no stall / escape state from the teleporting robot
        obs = obstacles_around(x, 0.1 * k)
        t0 = time.perf_counter()
        cmd = dwa.compute(windows[k], (x, 0.05, 0.02), (0.3, 0.0), path, obs)
        wall_ms.append((time.perf_counter() - t0) * 1e3)
        core_ms.append(cmd.compute_ms)
        modes[cmd.mode] = modes.get(cmd.mode, 0) + 1
        assert cmd.n_samples >= vx * vth
    return np.array(core_ms), np.array(wall_ms), modes


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=2000)
    ap.add_argument("--vx", type=int, default=20)
    ap.add_argument("--vth", type=int, default=40)
    args = ap.parse_args(argv)
    world = orchard_alley()
    xs = np.arange(0.0, 40.0, 0.05)
    path = np.column_stack([xs, np.zeros_like(xs), np.zeros_like(xs)])
    print(f"DWA decision time: {args.vx} x {args.vth} samples, 2.0 s at 0.1 s, 4 m x 4 m local "
          f"costmap at 0.05 m (distance field recomputed every cycle), 5 tracked obstacles, "
          f"{args.cycles} cycles, one core")
    print(f"{'planner':<12} {'median ms':>10} {'p99 ms':>8} {'mean ms':>8} {'wall median':>12}"
          f"  modes")
    medians = {}
    for preset in ("traditional", "improved"):
        run(preset, 50, args.vx, args.vth, world, path)  # warm-up
        core, wall, modes = run(preset, args.cycles, args.vx, args.vth, world, path)
        medians[preset] = np.median(core)
        print(f"{preset:<12} {np.median(core):>10.3f} {np.percentile(core, 99):>8.3f} "
              f"{core.mean():>8.3f} {np.median(wall):>12.3f}  {modes}")
    print(f"improved / traditional median: {medians['improved'] / medians['traditional']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
