"""Simulator speed: per-component times of one control cycle and whole-episode times.

    python -m orchard_plugins.sim.benchmark [--episodes N] [--quick]

Prints the median (and 90th percentile) CPU time of each simulator step (lidar revolution,
obstacle-layer update, rolling local costmap, collision checks of one cycle, robot physics
step) on the reference orchard, then S1-like (20 m alley) and S3-like (plus a lateral
crosser) episodes for the improved and traditional planner presets: wall and CPU seconds per
episode, the shares of CPU time spent inside the local planner and inside the tracker and
global planner calls, and the CPU time per control cycle of the simulator itself (world,
lidar, robot, costmaps, collisions, logging).
CPU time (``time.process_time``) is reported beside wall time because the machine is shared.
"""
from __future__ import annotations

import argparse
import time
from typing import List, Optional

import numpy as np

from .planners import DefaultPlanners
from ..costmaps import CostmapSpec, OrchardCostmaps
from ..planner_config import ASTAR, DWA
from .episode import EpisodeConfig
from .lidar import Lidar, LidarSpec
from .collision import step_clearances
from .loop import run_episode
from .obstacles import MovingObstacle, ObstacleSpec
from .pose_history import PoseHistory
from .robot import Robot, RobotSpec
from .world import OrchardSpec, OrchardWorld


def _time(fn, n: int) -> np.ndarray:
    fn()
    out = np.empty(n)
    for i in range(n):
        t0 = time.process_time()
        fn()
        out[i] = time.process_time() - t0
    return out * 1e3


def _components(n: int) -> List[tuple]:
    world = OrchardWorld(OrchardSpec())
    discs, _ = world.discs()
    boxes, _ = world.boxes()
    lidar = Lidar(LidarSpec(), np.random.default_rng(0))
    ob = MovingObstacle("c", [(0.0, 12.0, 4.0), (10.0, 12.0, 0.0)], radius=0.2, start_time=0.0)
    hist = PoseHistory(64)
    for i in range(20):
        hist.add(i * 0.02, np.array([10.0 + 0.006 * i, 3.0, 0.01 * i]))
    scan = lidar.scan(0.1, hist.at, discs, boxes, [ob])
    cms = OrchardCostmaps(world.static_costs(), (0.0, 0.0), CostmapSpec())
    poses = hist.at(lidar.beam_times(0.1))
    robot = Robot(RobotSpec(), (10.0, 3.0, 0.0))
    robot.command(0.0, 0.3, 0.1)
    steps = np.array([[10.0 + 0.006 * i, 3.0, 0.0] for i in range(5)])
    times = np.arange(1, 6) * 0.02
    empty = np.zeros((0, 3))
    return [
        ("lidar revolution (360 beams, 56 trunks, 1 mover)",
         _time(lambda: lidar.scan(0.1, hist.at, discs, boxes, [ob]), n)),
        ("obstacle layer update (per-beam poses)",
         _time(lambda: cms.update_scan(scan.ranges, scan.angle_min, scan.angle_increment, poses, 0.15), n)),
        ("rolling local costmap 4x4 m + inflation", _time(lambda: cms.local_costmap((10.0, 3.0, 0.0)), n)),
        ("global costmap + inflation", _time(lambda: cms.global_costmap(), max(n // 10, 5))),
        ("collision checks of one cycle (5 steps)",
         _time(lambda: step_clearances(steps, times, world.trunks, empty, [], boxes, [], [ob], 0.3, 0.25), n)),
        ("robot physics step", _time(lambda: robot.step(0.5, 0.02), n)),
    ]


class _TimedPlanners(DefaultPlanners):
    """The project's planners, with the CPU time of their calls summed per kind."""

    def __init__(self, params):
        super().__init__(params)
        self.cpu = {"compute": 0.0, "track": 0.0, "plan": 0.0}

    def _timed(self, name, fn, *args, **kw):
        t0 = time.process_time()
        try:
            return fn(*args, **kw)
        finally:
            self.cpu[name] += time.process_time() - t0

    def compute(self, *args, **kw):
        return self._timed("compute", super().compute, *args, **kw)

    def track(self, *args, **kw):
        return self._timed("track", super().track, *args, **kw)

    def plan(self, *args, **kw):
        return self._timed("plan", super().plan, *args, **kw)


def _episodes(n_ep: int, presets) -> List[tuple]:
    world = OrchardWorld(OrchardSpec())
    y = world.alley_y(0)
    base = dict(route=[(3.0, y, 0.0), (23.0, y, 0.0)], reference_line=world.alley_centerline(0))
    scen = {"S1-like": EpisodeConfig(**base),
            "S3-like": EpisodeConfig(**base, obstacles=[ObstacleSpec(kind="crosser", radius=0.2, speed=0.2,
                                                                      meet_time=[2.0, 4.0], x_min=8.0,
                                                                      x_max=18.0)])}
    rows = []
    for name, cfg in scen.items():
        for preset in presets:
            pp = {ASTAR: {"preset": preset}, DWA: {"preset": preset}}
            wall, cpu, dwa, other, cyc, ok = [], [], [], [], [], 0
            for seed in range(1, n_ep + 1):
                w0, c0 = time.perf_counter(), time.process_time()
                P = _TimedPlanners(pp)
                log = run_episode(cfg, seed, pp, planners=P)
                wall.append(time.perf_counter() - w0)
                cpu.append(time.process_time() - c0)
                dwa.append(P.cpu["compute"])
                other.append(P.cpu["track"] + P.cpu["plan"])
                cyc.append(len(log.t))
                ok += log.outcome == "success"
            wall, cpu, dwa, other, cyc = map(np.asarray, (wall, cpu, dwa, other, cyc))
            sim_ms = (cpu - dwa - other) / cyc * 1e3
            rows.append((name, preset, n_ep, ok, float(np.median(cyc)), float(np.median(wall)),
                         float(np.median(cpu)), float(np.median(dwa / cpu)), float(np.median(other / cpu)),
                         float(np.median(sim_ms))))
    return rows


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=5, help="episodes per scenario and preset")
    ap.add_argument("--samples", type=int, default=300, help="timing samples per component")
    ap.add_argument("--quick", action="store_true", help="components only, no episodes")
    args = ap.parse_args(argv)
    print("| simulator step | median ms (CPU) | p90 ms |")
    print("|---|---|---|")
    for name, ms in _components(args.samples):
        print(f"| {name} | {np.median(ms):.3f} | {np.percentile(ms, 90):.3f} |")
    if args.quick:
        return 0
    print()
    print("| episode | preset | episodes | successes | cycles | wall s | CPU s | local planner | "
          "tracker + global planner | simulator ms/cycle |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in _episodes(args.episodes, ("improved", "traditional")):
        print(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]} | {r[4]:.0f} | {r[5]:.2f} | {r[6]:.2f} | {r[7]:.0%} | "
              f"{r[8]:.0%} | {r[9]:.2f} |")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
