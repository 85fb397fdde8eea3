"""The physics step of the simulated world, the one both the closed loop (``loop.run_episode``)
and the ROS simulator node (``ros.sim_node.SimCore``) advance.

Per physics step of ``dt`` from time ``t``, in this order: every obstacle's meet-time trigger
(on the robot's true state) and its yielding to the robot's true footprint (``stop_distance``),
obstacle by obstacle; the robot's motion (latency, limits, slip, odometry); the true pose and
the odometry appended to their histories at ``t + dt``; every lidar revolution completed by
``t + dt`` (its beams cast at their own times, from the pose history). After the steps of one
call, the footprint clearances of all of them in one batched ``step_clearance_table`` call (the
loop advances the five steps of a control cycle in one call for that batch): to the nearest
trunk and object for the contact check, and per kind of object for the safety figures (the
nearest static object the map does not have; every person, with the robot's speed toward them).

Localisation is not part of the step: each caller advances it where it always has (the loop
once per control cycle, the node after every physics step, for its map -> odom TF). Its error
comes from the robot's random stream, as the slip does, so moving it would change every later
draw of an episode.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional, Sequence

import numpy as np

from .collision import approach_speeds, known_flags, step_clearance_table
from .lidar import Lidar, Scan
from .obstacles import MovingObstacle
from .pose_history import PoseHistory
from .robot import Robot
from .world import OrchardWorld

__all__ = ["Physics", "PhysicsSteps"]


@dataclass
class PhysicsSteps:
    """What one ``Physics.step`` call did. Per step (S,): its end time, the robot's true pose,
    true speed and distance driven, the footprint's clearance [m] to the nearest trunk (inf
    when no trunk is within 2 m) and to the nearest other object (known or not, parked or
    moving) with that object's id; and the revolutions completed, oldest first.

    For the safety figures: the clearance to the nearest static object the map does not have
    (S,) (unknown world objects and parked obstacles; inf when there is none), to each person
    (S, P) (the moving obstacles, named ``person_names``) and the robot's true speed toward each
    person (S, P) [m/s] (``collision.approach_speeds``)."""

    times: np.ndarray
    poses: np.ndarray
    speeds: np.ndarray
    distances: np.ndarray
    trunk_clearance: np.ndarray
    other_clearance: np.ndarray
    nearest_other: List[str]
    scans: List[Scan]
    static_clearance: Optional[np.ndarray] = None
    person_clearance: Optional[np.ndarray] = None
    person_approach: Optional[np.ndarray] = None
    person_names: List[str] = field(default_factory=list)

    def first_contact(self) -> Optional[int]:
        """Index of the first step whose footprint touches a trunk or an object, or None."""
        hit = np.nonzero((self.trunk_clearance <= 0.0) | (self.other_clearance <= 0.0))[0]
        return int(hit[0]) if hit.size else None


class Physics:
    """The world, the robot, the obstacles and the lidar advanced together at ``dt``.

    ``t0`` is the time of the robot's current pose (the first history entry and the stamp of
    the first revolution). ``capacity`` sizes the pose histories; ``window_s`` bounds them to
    that many seconds (None: the whole run). ``cast_scans`` False keeps the lidar's schedule
    but casts nothing (ray casting is most of an episode's CPU time; the lidar's noise stream
    is its own, so nothing else changes).
    """

    def __init__(self, world: OrchardWorld, robot: Robot, obstacles: Sequence[MovingObstacle],
                 lidar: Lidar, dt: float, t0: float = 0.0, capacity: int = 1024,
                 window_s: Optional[float] = None, cast_scans: bool = True):
        self.world, self.robot, self.obstacles, self.lidar = world, robot, list(obstacles), lidar
        self.dt = float(dt)
        self.cast_scans = bool(cast_scans)
        self.half_length, self.half_width = robot.spec.half_length, robot.spec.half_width
        self._discs, disc_ids = world.discs()     # trunks first, then disc objects (known or not)
        n_trunks = len(world.trunks)
        self._obj_discs, self._obj_disc_ids = self._discs[n_trunks:], disc_ids[n_trunks:]
        self._boxes, self._box_ids = world.boxes()
        self._disc_known, self._box_known = known_flags(world)
        window = None if window_s is None else int(math.ceil(window_s / self.dt)) + 1
        self.history = PoseHistory(capacity, window)        # true poses, for the ray casting
        self.odom_history = PoseHistory(capacity, window)   # wheel odometry, for the per-beam TF
        self.history.add(t0, robot.pose)
        self.odom_history.add(t0, robot.odom)
        self.next_scan = float(t0)   # stamp of the next revolution

    def step(self, t: float, n: int = 1) -> PhysicsSteps:
        """Advances ``n`` physics steps from time ``t`` (step j runs from ``t + j dt``; the
        caller's clock, so that its times stay exactly what it computes)."""
        r, dt, hl, hw = self.robot, self.dt, self.half_length, self.half_width
        period = self.lidar.spec.period
        poses = np.empty((n, 3))
        speeds = np.empty(n)
        distances = np.empty(n)
        scans: List[Scan] = []
        for j in range(n):
            tp = t + j * dt
            for o in self.obstacles:
                o.maybe_trigger(tp, r.pose[0], r.pose[1], r.pose[2], r.true_v)
                # in the ROS node too: its walkers wait for the robot as an episode's do
                o.yield_to(tp, dt, r.pose, hl, hw)
            x0, y0 = r.pose[0], r.pose[1]
            r.step(tp, dt)
            distances[j] = math.hypot(r.pose[0] - x0, r.pose[1] - y0)
            speeds[j] = r.true_v
            poses[j] = r.pose
            self.history.add(tp + dt, r.pose)
            self.odom_history.add(tp + dt, r.odom)
            while self.next_scan + period <= tp + dt + 1e-9:
                if self.cast_scans:
                    scans.append(self.lidar.scan(self.next_scan, self.history.at, self._discs,
                                                 self._boxes, self.obstacles))
                self.next_scan += period
        times = t + dt * np.arange(1, n + 1)
        table = step_clearance_table(poses, times, self.world.trunks, self._obj_discs,
                                     self._obj_disc_ids, self._boxes, self._box_ids, self.obstacles,
                                     hl, hw, self._disc_known, self._box_known)
        co, names = table.nearest()
        return PhysicsSteps(times, poses, speeds, distances, table.trunk, co, names, scans,
                            static_clearance=table.least("static"), person_clearance=table.person,
                            person_approach=approach_speeds(poses, speeds, table.person_xy),
                            person_names=[table.ids[i] for i in table.person_cols])
