"""ObstacleTracker through Python: ray-cast scans, API, accuracy target, bad input."""
import math

import numpy as np
import pytest

from orchard_plugins import Obstacle, ObstacleTracker

N_BEAMS = 360
ANGLE_MIN = -math.pi
INC = 2 * math.pi / N_BEAMS


class Grid:
    def __init__(self, costs, resolution, origin):
        self.costs, self.resolution, self.origin = costs, resolution, origin


def cast(sensor, discs, rng, noise=0.01):
    """RPLIDAR-like scan of discs (x, y, r): 1% range noise (>= 5 mm), inf for no return."""
    sx, sy, syaw = sensor
    a = syaw + ANGLE_MIN + np.arange(N_BEAMS) * INC
    dx, dy = np.cos(a), np.sin(a)
    best = np.full(N_BEAMS, np.inf)
    for x, y, r in discs:
        fx, fy = sx - x, sy - y
        b = fx * dx + fy * dy
        disc = b * b - (fx * fx + fy * fy - r * r)
        hit = disc >= 0
        t = np.full(N_BEAMS, np.inf)
        t[hit] = -b[hit] - np.sqrt(disc[hit])
        t[t <= 0] = np.inf
        best = np.minimum(best, t)
    finite = np.isfinite(best)
    best[finite] += rng.normal(0, 1, finite.sum()) * np.maximum(0.005, noise * best[finite])
    return best.astype(np.float32)


def trunk_map(trunks, res=0.05):
    x0, y0, nx, ny = -5.0, -3.0, 400, 120
    X, Y = np.meshgrid(x0 + (np.arange(nx) + 0.5) * res, y0 + (np.arange(ny) + 0.5) * res)
    costs = np.zeros((ny, nx), np.uint8)
    for x, y, r in trunks:
        costs[(X - x) ** 2 + (Y - y) ** 2 <= (r + res / 2) ** 2] = 254
    return Grid(costs, res, (x0, y0))


TRUNKS = [(x, y, 0.075) for x in np.arange(-4.0, 13.0, 2.0) for y in (-1.0, 1.0)]


@pytest.mark.parametrize("seed", range(5))
def test_crosser_speed_and_heading_within_target_after_one_second(seed):
    rng = np.random.default_rng(seed)
    static = trunk_map(TRUNKS)
    tracker = ObstacleTracker()
    for k in range(9):  # 8 Hz, 1 s
        t = k / 8.0
        scene = TRUNKS + [(3.0, 0.9 - 0.2 * t, 0.2)]
        tracks = tracker.update(cast((0.0, 0.0, 0.0), scene, rng), ANGLE_MIN, INC,
                                (0.0, 0.0, 0.0), 50.0 + t, static)
        assert tracker.last_result.status == "ok"
    assert len(tracks) == 1
    o = tracks[0]
    assert isinstance(o, Obstacle)
    assert math.hypot(o.vx, o.vy) == pytest.approx(0.2, abs=0.05)
    heading_error = abs(math.atan2(math.sin(math.atan2(o.vy, o.vx) + math.pi / 2),
                                   math.cos(math.atan2(o.vy, o.vx) + math.pi / 2)))
    assert heading_error < math.radians(15)
    assert o.radius == pytest.approx(0.2, abs=0.08)
    assert o.age == pytest.approx(1.0)
    assert o.id >= 1
    cov = np.asarray(o.covariance)
    assert cov.shape == (4, 4) and np.all(np.linalg.eigvalsh(cov) > 0)


@pytest.mark.parametrize("seed", range(3))
def test_standing_test_bin_stands_and_a_walker_moves(seed):
    """A bin seen from a robot driving past is reported standing on every scan;
    a person standing in a gap who starts across at 0.2 m/s is reported moving within 1 s."""
    rng = np.random.default_rng(100 + seed)
    static = trunk_map(TRUNKS)
    bins = ObstacleTracker()
    n = 0
    for k in range(97):  # 12 s at 8 Hz, the sensor driving at 0.3 m/s
        t = k / 8.0
        sensor = (-2.0 + 0.3 * t, 0.0, 0.0)
        for o in bins.update(cast(sensor, TRUNKS + [(3.0, 0.35, 0.15)], rng), ANGLE_MIN, INC,
                             sensor, 10.0 + t, static):
            n += 1
            assert o.standing, (t, o)
    assert n > 50
    walker = ObstacleTracker()
    moving_at = None
    for k in range(41):  # stands 3 s, then walks toward the robot's lane
        t = k / 8.0
        y = 0.9 - 0.2 * max(0.0, t - 3.0)
        tracks = walker.update(cast((0.0, 0.0, 0.0), TRUNKS + [(3.0, y, 0.2)], rng), ANGLE_MIN, INC,
                               (0.0, 0.0, 0.0), 10.0 + t, static)
        if tracks and t < 3.0:
            assert tracks[0].standing
        if tracks and t >= 3.0 and not tracks[0].standing and moving_at is None:
            moving_at = t
    assert moving_at is not None and moving_at - 3.0 <= 1.0
    assert math.hypot(tracks[0].vx, tracks[0].vy) == pytest.approx(0.2, abs=0.08)


def test_sensor_pose_is_applied_in_the_map_frame():
    rng = np.random.default_rng(1)
    tracker = ObstacleTracker()
    sensor = (2.0, 1.0, math.pi / 2)  # looking along +y
    for k in range(4):
        tracks = tracker.update(cast(sensor, [(2.0, 3.0, 0.2)], rng), ANGLE_MIN, INC, sensor,
                                k * 0.125)
    assert len(tracks) == 1
    assert tracks[0].x == pytest.approx(2.0, abs=0.06)
    assert tracks[0].y == pytest.approx(3.0, abs=0.06)


def test_garbage_scans_and_poses_get_a_status_not_a_crash():
    tracker = ObstacleTracker()
    rng = np.random.default_rng(2)
    for k in range(3):
        tracker.update(cast((0, 0, 0), [(2.0, 0.0, 0.2)], rng), ANGLE_MIN, INC, (0, 0, 0), k * 0.1)
    junk = np.full(N_BEAMS, np.nan, np.float32)
    junk[::7] = np.inf
    junk[::11] = -3.0
    assert len(tracker.update(junk, ANGLE_MIN, INC, (0, 0, 0), 0.3)) == 1  # a miss, track kept
    assert tracker.last_result.status == "ok" and tracker.last_result.n_points == 0
    tracker.update(junk, ANGLE_MIN, INC, (float("nan"), 0, 0), 0.4)
    assert tracker.last_result.status == "invalid_pose"
    tracker.update(junk, ANGLE_MIN, INC, (0, 0, 0), 0.1)
    assert tracker.last_result.status == "stale_stamp"
    tracker.update(np.zeros(0, np.float32), ANGLE_MIN, INC, (0, 0, 0), 0.5)
    assert tracker.last_result.status == "invalid_scan"
    with pytest.raises(ValueError):
        tracker.update(np.zeros((2, 3)), ANGLE_MIN, INC, (0, 0, 0), 0.6)
    with pytest.raises(ValueError):
        tracker.update(junk, ANGLE_MIN, INC, (0, 0), 0.6)
    with pytest.raises(ValueError):
        ObstacleTracker(range_max=-1.0)
    # A list of Python floats works as well as a float32 array.
    tracker.update([float("inf")] * N_BEAMS, ANGLE_MIN, INC, (0, 0, 0), 0.7)
    assert tracker.last_result.status == "ok"
    tracker.reset()
    assert tracker.update(junk, ANGLE_MIN, INC, (0, 0, 0), 0.0) == []


def test_tracks_feed_the_dwa():
    from orchard_plugins import ImprovedDWA
    rng = np.random.default_rng(3)
    tracker = ObstacleTracker()
    # 1.25 s of scans: a track is a threat once the tracker holds it moving (1 s old and fast in
    # two updates; younger, its velocity is mostly the noise of a partial view)
    for k in range(11):
        t = k / 8.0
        tracks = tracker.update(cast((0, 0, 0), [(1.6, 1.0 - 0.2 * t, 0.2)], rng), ANGLE_MIN, INC,
                                (0, 0, 0), t)
    xs = np.arange(0, 8, 0.05)
    path = np.column_stack([xs, 0 * xs, 0 * xs])
    cmd = ImprovedDWA().compute(Grid(np.zeros((80, 80), np.uint8), 0.05, (-2, -2)), (0, 0, 0),
                                (0.3, 0), path, tracks)
    assert cmd.threat > 0.0 and cmd.mode in ("warn", "stop")


def test_a_turning_laser_projected_beam_by_beam_tracks_no_trunks():
    """The robot turns on the spot at 0.9 rad/s, a revolution takes 0.15 s: from the scan's one
    pose the far trunks' returns fall beside the trunks and are tracked; from each beam's pose
    (``beam_poses`` from the first beam's pose to the last's) none is."""
    from orchard_plugins.local_planner import beam_poses
    rng = np.random.default_rng(4)
    grid = trunk_map(TRUNKS)
    single, per_beam = ObstacleTracker(), ObstacleTracker()
    w, period = 0.9, 0.15
    ghosts = 0
    dynamic = [0, 0]   # returns off the map's trunks: one pose, per-beam poses
    for k in range(20):
        t = k * period
        first, last = (3.0, 0.0, w * t), (3.0, 0.0, w * (t + period * (N_BEAMS - 1) / N_BEAMS))
        poses = beam_poses(first, last, N_BEAMS)
        assert poses.shape == (N_BEAMS, 3)
        # each beam cast from its own pose: the beam i of a scan from poses[i]
        ranges = np.array([cast(tuple(p), TRUNKS, rng)[i] for i, p in enumerate(poses)], np.float32)
        ghosts = max(ghosts, len(single.update(ranges, ANGLE_MIN, INC, first, t, grid)))
        assert per_beam.update(ranges, ANGLE_MIN, INC, poses, t, grid) == []
        assert per_beam.last_result.status == "ok"
        dynamic[0] += single.last_result.n_dynamic_points
        dynamic[1] += per_beam.last_result.n_dynamic_points  # a far trunk's edge in the noise
    assert ghosts > 0
    assert 10 * dynamic[1] < dynamic[0], dynamic
    with pytest.raises(ValueError):   # one pose per beam, or one pose
        per_beam.update(ranges, ANGLE_MIN, INC, poses[:-1], 10.0, grid)
    bad = poses.copy()
    bad[:, 0] = np.nan
    per_beam.update(ranges, ANGLE_MIN, INC, bad, 10.0, grid)
    assert per_beam.last_result.status == "invalid_pose"


def test_beam_poses_take_the_shorter_arc_and_check_their_input():
    from orchard_plugins.local_planner import beam_poses
    p = beam_poses((0.0, 0.0, 3.1), (0.2, 0.0, -3.1), 3)
    assert p[1, 0] == pytest.approx(0.1)
    assert abs(p[1, 2]) == pytest.approx(math.pi)
    assert beam_poses((0, 0, 0), (1, 1, 1), 0).shape == (0, 3)
    with pytest.raises(ValueError):
        beam_poses((0, 0), (1, 1, 1), 3)


def test_the_tracker_takes_the_local_planners_preset():
    """The traditional preset keeps the tracker the paper's baseline was measured with (no
    restart of a track that left its gate), in the simulator's planners and the nav node's."""
    from orchard_plugins.ros.nav_core import NavCore, costmap_spec_from_params
    from orchard_plugins.sim.planners import DefaultPlanners

    assert ObstacleTracker().params.use_restart
    assert not ObstacleTracker("traditional").params.use_restart
    assert ObstacleTracker("traditional", use_restart=True).params.use_restart  # keywords on top
    with pytest.raises(ValueError, match="unknown preset"):
        ObstacleTracker("fast")
    with pytest.raises(TypeError):
        ObstacleTracker(3)
    assert not DefaultPlanners({"ImprovedDWAPlanner": {"preset": "traditional"}}).tracker.params.use_restart
    assert DefaultPlanners({"ImprovedDWAPlanner": {}}).tracker.params.use_restart
    for dwa, restart in (({"preset": "traditional"}, False), ({}, True)):
        nav = NavCore(np.zeros((40, 40), np.uint8), 0.05, (0.0, 0.0), costmap_spec_from_params({}, {}),
                      (0.3, 0.25), {}, dwa)
        assert nav.tracker.params.use_restart is restart
