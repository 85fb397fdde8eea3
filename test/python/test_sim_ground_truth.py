"""Perfect perception (EpisodeConfig.perception = "ground_truth"): the planners get the true
obstacle states and a costmap rasterised from the true geometry; the sensor path is unchanged."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from orchard_plugins.sim import (EpisodeConfig, ObstacleSpec, OrchardSpec, OrchardWorld,
                                 StaticObject, build_world, run_episode)
from orchard_plugins.costmaps import LETHAL, OrchardCostmaps
from orchard_plugins.sim.ground_truth import GroundTruthPerception


class RecordingPlanners:
    """Straight line, constant speed; records the tracks and local costmaps it is handed."""

    def __init__(self, speed=0.3):
        self.speed, self.scans, self.seen = speed, 0, []

    def reset(self):
        pass

    def plan(self, costmap, start, goal):
        n = max(2, int(math.hypot(goal[0] - start[0], goal[1] - start[1]) / 0.05))
        yaw = math.atan2(goal[1] - start[1], goal[0] - start[0])
        return np.column_stack([np.linspace(start[0], goal[0], n),
                                np.linspace(start[1], goal[1], n), np.full(n, yaw)])

    def track(self, scan, pose, static_costmap):
        self.scans += 1
        return []

    def tracks_array(self, tracks):
        return np.array([(t.x, t.y, t.vx, t.vy, t.radius) for t in tracks]).reshape(-1, 5)

    def compute(self, local_costmap, pose, vel, path, tracks):
        self.seen.append(([SimpleNamespace(**vars(t)) for t in tracks], local_costmap))
        return SimpleNamespace(v=self.speed, w=0.0, mode="normal", trajectory=None,
                               compute_ms=0.0, lateral_error=float("nan"))


def _cfg(**kw):
    world = OrchardSpec(rows=3, trees_per_row=8,
                        extra_objects=[StaticObject(x=11.0, y=4.6, radius=0.15, name="bin")])
    w = OrchardWorld(world)
    y = w.alley_y(0)
    base = dict(world=world, route=[(3.0, y, 0.0), (14.0, y, 0.0)],
                obstacles=[ObstacleSpec(kind="crosser", name="picker", x=9.0, radius=0.25,
                                        speed=0.3, side=1, meet_time=3.0),
                           ObstacleSpec(kind="walker", name="walker", x=13.0, lateral=0.6,
                                        radius=0.2, speed=0.4, meet_time=6.0,
                                        stop_distance=0.3)],
                time_limit_s=30.0)
    base.update(kw)
    return EpisodeConfig(**base)


def test_ground_truth_tracks_are_the_true_states():
    P = RecordingPlanners()
    log = run_episode(_cfg(perception="ground_truth"), 5, planners=P)
    assert P.scans == 0                                  # the tracker is never fed
    assert len(P.seen) == len(log.t) - (log.outcome == "success")
    names = list(log.obstacle_names)
    checked = moving = walked = 0
    for k, (tracks, _) in enumerate(P.seen):
        for tr in tracks:
            if tr.id - 1 < 1:                            # the unknown static object "bin"
                assert (tr.x, tr.y, tr.radius, tr.vx, tr.vy) == (11.0, 4.6, 0.15, 0.0, 0.0)
                assert not tr.walked                     # never seen to walk
                continue
            j = tr.id - 2
            # walked: once 0.5 m (the tracker's moving_displacement) from where it was first
            # tracked, and from then on (a person who stops stays one)
            first = next(k0 for k0, (tk, _) in enumerate(P.seen) if any(q.id == tr.id for q in tk))
            far = np.hypot(*(log.obstacle_xy[:k + 1, j] - log.obstacle_xy[first, j]).T).max()
            assert tr.walked == (far >= 0.5 - 1e-9), (names[j], k, far)
            walked += tr.walked
            # position: exactly the true centre at the cycle time (no delay, no noise)
            assert (tr.x, tr.y) == tuple(log.obstacle_xy[k, j]), names[j]
            assert tr.radius == pytest.approx(log.obstacle_radii[j])
            assert np.all(tr.covariance == 0.0)
            # velocity: the true one (central difference of the logged true positions where
            # the motion is uniform over both neighbouring cycles)
            if 1 <= k < len(log.t) - 1:
                d1 = log.obstacle_xy[k] - log.obstacle_xy[k - 1]
                d2 = log.obstacle_xy[k + 1] - log.obstacle_xy[k]
                if np.allclose(d1[j], d2[j], atol=1e-9):
                    assert (tr.vx, tr.vy) == pytest.approx(tuple(d2[j] / 0.1), abs=1e-6)
                    moving += bool(np.hypot(*d2[j]) > 1e-3)
            checked += 1
    assert checked > 50 and moving > 10 and walked > 0


def test_ground_truth_costmap_is_the_true_geometry():
    cfg = _cfg()
    world, obstacles = build_world(cfg, 5)
    cms = OrchardCostmaps(world.static_costs(), (0.0, 0.0), cfg.costmap, (0.3, 0.25))
    gt = GroundTruthPerception(world, obstacles, cms, mark_range=2.5, track_range=12.0)
    picker = next(o for o in obstacles if o.name == "picker")
    picker.release_time = 0.0
    x, y = picker.position(2.0)

    def cell(px, py):
        return cms.obstacle[int(py / cms.res), int(px / cms.res)]

    tracks = gt.update(2.0, (x - 2.0, y))               # 2 m from the laser: marked and tracked
    assert cell(x, y) == LETHAL and cell(x + 0.2, y) == LETHAL and cell(x + 0.4, y) == 0
    assert cell(11.0, 4.6) == 0                          # the bin is 6+ m away: not yet perceived
    assert {t.id for t in tracks} >= {2}                 # the picker
    assert next(t for t in tracks if t.id == 2).vy == pytest.approx(-0.3)
    # 1 s later it has moved: the layer follows (no trail), the track keeps its age
    tracks = gt.update(3.0, (x - 2.0, y))
    assert cell(x, y - 0.3) == LETHAL and cell(x, y + 0.25) == 0
    assert next(t for t in tracks if t.id == 2).age == pytest.approx(1.0)
    # a yielding obstacle reports zero velocity
    picker.yielding = True
    assert next(t for t in gt.update(3.1, (x - 2.0, y)) if t.id == 2).vy == 0.0


def test_sensor_path_unchanged_and_bad_value():
    P = RecordingPlanners()
    log = run_episode(_cfg(), 5, planners=P)
    assert P.scans > 0 and all(not tracks for tracks, _ in P.seen)
    with pytest.raises(ValueError, match="perception"):
        run_episode(_cfg(perception="oracle"), 5, planners=RecordingPlanners())
