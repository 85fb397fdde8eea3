"""costmap_2d-style layers against hand-made cases: marking, ray-trace clearing, footprint
clearing, inflation values, the rolling window's origin and the blocked-path test."""
import math

import numpy as np
import pytest

from orchard_plugins.costmaps import INSCRIBED_SAMPLES, LETHAL_POSES, CostmapSpec, OrchardCostmaps, path_blocked


def _cms(**kw):
    static = np.zeros((100, 100), dtype=np.uint8)   # 5 x 5 m at 0.05
    static[50, 80] = 254                            # one lethal cell at (4.025, 2.525)
    return OrchardCostmaps(static, (0.0, 0.0), CostmapSpec(**kw), (0.30, 0.25))


def _one_beam(r):
    return np.array([r], dtype=np.float32)


def test_marking_then_clearing_along_the_ray():
    cm = _cms()
    # a beam from (1, 2.5) along +x hitting at 1.0 m -> cell (x=40, y=50) marked
    cm.update_scan(_one_beam(1.0), 0.0, 0.01, (1.0, 2.5, 0.0))
    assert cm.obstacle[50, 40] == 254 and cm.obstacle.sum() == 254
    # the obstacle moved away: a longer return through the same cell clears it, marks 2.0 m
    cm.update_scan(_one_beam(2.0), 0.0, 0.01, (1.0, 2.5, 0.0))
    assert cm.obstacle[50, 40] == 0 and cm.obstacle[50, 60] == 254
    # the static layer is never cleared by rays
    cm.update_scan(_one_beam(4.0), 0.0, 0.01, (1.0, 2.5, 0.0))
    assert cm.master()[50, 80] == 254


def test_ranges_limits_and_inf():
    cm = _cms(obstacle_range=1.5, raytrace_range=2.0)
    cm.update_scan(_one_beam(1.8), 0.0, 0.01, (1.0, 2.5, 0.0))    # beyond obstacle_range: no mark
    assert cm.obstacle.max() == 0
    cm.update_scan(_one_beam(1.0), 0.0, 0.01, (1.0, 2.5, 0.0))
    cm.update_scan(_one_beam(np.inf), 0.0, 0.01, (1.0, 2.5, 0.0))  # inf_is_valid False: no clearing
    assert cm.obstacle[50, 40] == 254
    cm2 = _cms(inf_is_valid=True, raytrace_range=2.0)
    cm2.update_scan(_one_beam(1.0), 0.0, 0.01, (1.0, 2.5, 0.0))
    cm2.update_scan(_one_beam(np.inf), 0.0, 0.01, (1.0, 2.5, 0.0))
    assert cm2.obstacle[50, 40] == 0
    # a non-finite sensor pose is ignored
    cm2.update_scan(_one_beam(1.0), 0.0, 0.01, (np.nan, 2.5, 0.0))
    assert cm2.obstacle.max() == 0


def test_footprint_clearing():
    cm = _cms()
    cm.obstacle[50, 40] = 254
    cm.obstacle[50, 50] = 254
    cm.clear_footprint((2.0, 2.5, 0.0))       # rectangle x in [1.7, 2.3]: cell 40 (2.025) cleared
    assert cm.obstacle[50, 40] == 0 and cm.obstacle[50, 50] == 254


def test_inflation_values_follow_costmap_2d():
    cm = _cms(inflation_radius=0.55, cost_scaling_factor=10.0)
    g = cm.global_costs()
    assert g[50, 80] == 254
    assert g[50, 84] == 253                       # 0.20 m <= inscribed 0.25
    d = 0.35                                      # 7 cells
    assert g[50, 87] == int(252 * math.exp(-10.0 * (d - 0.25)))
    assert g[50, 92] == 0                         # 0.60 m > inflation radius


def test_rolling_window_origin_and_content():
    cm = _cms()
    costs, origin = cm.local_window((3.03, 2.51, 0.0))
    assert costs.shape == (80, 80)
    # centre cell of the window holds the robot; origin on the map's cell grid
    assert origin[0] == pytest.approx((60 - 40) * 0.05) and origin[1] == pytest.approx((50 - 40) * 0.05)
    ix, iy = int((4.025 - origin[0]) / 0.05), int((2.525 - origin[1]) / 0.05)
    assert costs[iy, ix] == 254 and costs[iy, ix - 4] == 253
    # near the map edge the outside is free
    costs, origin = cm.local_window((0.1, 0.1, 0.0))
    assert origin[0] < 0 and costs[0, 0] == 0


def test_blocked_path_test():
    cm = _cms()
    path = np.column_stack([np.linspace(0.5, 4.5, 81), np.full(81, 2.52)])
    assert cm.lethal_along(path).any()
    assert not cm.lethal_along(path + [0.0, 1.0]).any()
    assert not cm.lethal_along(np.array([[-5.0, -5.0]])).any()


def test_bad_spec():
    with pytest.raises(ValueError, match="raytrace_range"):
        _cms(raytrace_range=-1.0)
    with pytest.raises(ValueError, match="unknown"):
        CostmapSpec.from_dict({"obstacle_rnge": 2})


def test_per_beam_sensor_poses():
    cm = _cms()
    # two beams at angle 0 of the laser frame, taken from two poses: (1, 2.5, 0) and (1, 2.5, pi/2)
    poses = np.array([[1.0, 2.5, 0.0], [1.0, 2.5, math.pi / 2 - 0.01]])
    cm.update_scan(np.array([1.0, 1.0]), 0.0, 0.01, poses)
    assert cm.obstacle[50, 40] == 254 and cm.obstacle[70, 20] == 254
    with pytest.raises(ValueError, match="sensor_pose"):
        cm.update_scan(np.array([1.0, 1.0]), 0.0, 0.01, np.zeros((3, 3)))
    # a beam whose pose is not finite is skipped, the others are used
    cm2 = _cms()
    cm2.update_scan(np.array([1.0, 1.0]), 0.0, 0.01, np.array([[np.nan, 2.5, 0.0], [1.0, 2.5, 0.0]]))
    assert cm2.obstacle.sum() == 254


def test_blocked_path_grid_frees_moving_tracks_but_not_standing_ones():
    """``master_without_movers``: a moving track's cells are freed (a walker's trail is the local
    planner's business); a track the tracker holds standing keeps them, whatever its filtered
    velocity (a bin's wandering centre must not hide it from the blocked-path test)."""
    from types import SimpleNamespace
    cm = _cms()
    cm.update_scan(_one_beam(1.0), 0.0, 0.01, (1.0, 2.5, 0.0))      # marks (2.025, 2.525)
    assert cm.master()[50, 40] == 254
    walker = SimpleNamespace(x=2.0, y=2.5, vx=-0.4, vy=0.0, radius=0.2, standing=False)
    assert cm.master_without_movers([walker])[50, 40] == 0
    held = SimpleNamespace(x=2.0, y=2.5, vx=-0.4, vy=0.0, radius=0.2, standing=True)
    assert cm.master_without_movers([held])[50, 40] == 254
    slow = SimpleNamespace(x=2.0, y=2.5, vx=-0.05, vy=0.0, radius=0.2)  # no flag: by its speed
    assert cm.master_without_movers([slow])[50, 40] == 254
    assert cm.master()[50, 80] == 254 and cm.master_without_movers([walker])[50, 80] == 254


def test_standing_tracks_mark_their_disc_and_the_next_scan_clears_what_it_sees():
    """A standing track's disc is marked lethal in the obstacle layer (both costmaps and the
    lethal-along test see it); moving, non-finite and unflagged tracks mark nothing. The next
    scan's ray-tracing clears the disc cells its beams pass through (a disc a little too big or
    off centre) and leaves the far half, where no beam reaches."""
    from types import SimpleNamespace
    cm = _cms()
    bin_ = SimpleNamespace(x=2.0, y=2.5, vx=0.05, vy=0.0, radius=0.2, standing=True, age=2.0)
    walker = SimpleNamespace(x=1.0, y=1.0, vx=0.4, vy=0.0, radius=0.2, standing=False, age=2.0)
    young = SimpleNamespace(x=3.5, y=1.0, vx=0.0, vy=0.0, radius=0.2, standing=True, age=0.5)
    nan = SimpleNamespace(x=float("nan"), y=3.0, vx=0.0, vy=0.0, radius=0.2, standing=True, age=2.0)
    noflag = SimpleNamespace(x=3.0, y=3.0, vx=0.0, vy=0.0, radius=0.2, age=2.0)
    fast = SimpleNamespace(x=3.5, y=3.5, vx=0.3, vy=0.0, radius=0.2, standing=True, age=2.0)
    cm.mark_standing_tracks([bin_, walker, young, nan, noflag, fast], 1.0, 0.15)
    m = cm.master()
    assert m[50, 40] == 254 and m[50, 43] == 254 and m[53, 40] == 254   # centre, +x and +y edge
    assert m[50, 45] == 0                                               # beyond the radius
    assert m[20, 20] == 0 and m[60, 60] == 0 and m[20, 70] == 0         # walker, no flag, young
    assert m[70, 70] == 0                                               # held standing, 0.3 m/s
    disc = int((m == 254).sum()) - 1                                    # less the map's own cell
    assert abs(disc - math.pi * 4 ** 2) < 12                            # a 0.2 m disc at 0.05 m
    costs, origin = cm.local_window((2.0, 2.5, 0.0))
    i, j = int((2.0 - origin[0]) / 0.05), int((2.5 - origin[1]) / 0.05)
    assert costs[j, i] == 254
    assert cm.lethal_along(np.array([[2.0, 2.5], [1.0, 1.0]])).tolist() == [True, False]
    assert cm.master_without_movers([bin_, walker])[50, 40] == 254
    # a beam from (1, 2.5) along +x ends on the bin's near face at x = 1.9: the disc's cells
    # before it (x in [1.8, 1.9)) are cleared, the face and the far half stay
    cm.update_scan(_one_beam(0.9), 0.0, 0.01, (1.0, 2.5, 0.0))
    m = cm.master()
    assert m[50, 36] == 0 and m[50, 38] == 254 and m[50, 42] == 254
    cm.reset_obstacles()
    assert cm.master()[50, 40] == 0 and cm.master()[50, 80] == 254
    cm.mark_standing_tracks([young], 0.0)           # no age asked for: the young one marks
    assert cm.master()[20, 70] == 254


def test_a_standing_track_is_marked_only_within_the_range_its_beams_can_clear():
    """Given the laser's pose, a standing track's disc is marked only when all of it lies
    within raytrace_range (costmap_2d: nothing is marked farther than it can be cleared): a far
    disc, its centre off by the yaw error times the range, would stay in the map for good."""
    from types import SimpleNamespace
    cm = _cms()
    reach = cm.spec.raytrace_range
    near = SimpleNamespace(x=2.0, y=2.5, vx=0.0, vy=0.0, radius=0.2, standing=True, age=2.0)
    for sensor_x, marked in ((2.0 - reach + 0.25, True), (2.0 - reach + 0.15, False)):
        cm.reset_obstacles()
        cm.mark_standing_tracks([near], 0.0, math.inf, (sensor_x, 2.5, 0.0))
        assert bool(cm.master()[50, 40] == 254) is marked, (sensor_x, reach)
    # per-beam poses (N, 3): the scan's middle beam stands for the laser
    beams = np.array([[2.0 - reach - 1.0, 2.5, 0.0], [2.0 - reach + 0.5, 2.5, 0.0], [2.0, 2.5 + reach, 0.0]])
    cm.reset_obstacles()
    cm.mark_standing_tracks([near], 0.0, math.inf, beams)
    assert cm.master()[50, 40] == 254
    cm.reset_obstacles()
    cm.mark_standing_tracks([near], 0.0, math.inf, None)      # no pose: every range, as before
    assert cm.master()[50, 40] == 254


def test_standing_track_layer_switch_follows_the_preset_unless_set():
    from orchard_plugins.costmaps import standing_track_layer_on
    traditional = {"ImprovedDWAPlanner": {"preset": "traditional"}}
    assert standing_track_layer_on(CostmapSpec(), None)
    assert standing_track_layer_on(CostmapSpec(), {"ImprovedDWAPlanner": {"preset": "improved"}})
    assert not standing_track_layer_on(CostmapSpec(), traditional)
    assert not standing_track_layer_on(CostmapSpec(standing_track_layer=False), {})
    assert standing_track_layer_on(CostmapSpec(standing_track_layer=True), traditional)


def _alley_plan():
    cms = OrchardCostmaps(np.zeros((80, 300), dtype=np.uint8), (0.0, 0.0), CostmapSpec(), (0.30, 0.25))
    # plan poses every 0.1 m along y = 2.0 from x = 1.025: a one-cell line at x in [8.25, 8.30)
    # lies between two poses
    path = np.column_stack([1.025 + 0.1 * np.arange(130), np.full(130, 2.0), np.zeros(130)])
    return cms, path


def test_path_blocked_without_the_planners_test_the_two_tests():
    cms, path = _alley_plan()
    pose, skip = (5.2, 2.0, 0.0), math.hypot(0.30, 0.25)
    for test in (INSCRIBED_SAMPLES, LETHAL_POSES):
        assert not path_blocked(cms, path, pose, skip=skip, ahead=3.0, without_check=test)
    cms.obstacle[30:50, 165] = 254                  # one cell wide, across the path
    assert path_blocked(cms, path, pose, skip=skip, ahead=3.5, without_check=INSCRIBED_SAMPLES)
    assert not path_blocked(cms, path, pose, skip=skip, ahead=2.5, without_check=INSCRIBED_SAMPLES)
    # the simulator's older test looks at the poses only: it steps over the line
    assert not path_blocked(cms, path, pose, skip=skip, ahead=None, without_check=LETHAL_POSES)
    cms.obstacle[30:50, 160:166] = 254
    assert path_blocked(cms, path, pose, skip=skip, ahead=None, without_check=LETHAL_POSES)
    assert not path_blocked(cms, path, pose, skip=skip, ahead=2.5, without_check=LETHAL_POSES)
    assert not path_blocked(cms, None, pose, skip=skip, without_check=LETHAL_POSES)
    with pytest.raises(ValueError):
        path_blocked(cms, path, pose, skip=skip, without_check="bored")


def test_path_blocked_with_the_planners_test_window_and_off():
    from orchard_plugins import ImprovedAStar
    cms, path = _alley_plan()
    cms.obstacle[40:44, 200:204] = 254              # an object on the path at x = 10 m
    astar = ImprovedAStar()
    c = astar.params.path_check_clearance
    seen = []

    def check(master, p, q, distance, skip):
        seen.append((master.costs.shape, distance))
        return bool(astar.check_path(master, p, q, distance, skip + c).blocked)

    pose, skip = (5.2, 2.0, 0.0), math.hypot(0.30, 0.25)
    assert path_blocked(cms, path, pose, skip=skip, check=check, tracks=())
    assert seen[-1] == (cms.shape, 1e6)             # the whole map, the rest of the path
    assert not path_blocked(cms, path, pose, skip=skip, check=check, distance=3.0)
    assert path_blocked(cms, path, pose, skip=skip, check=check, distance=5.0, window=7.0)
    assert seen[-1][0][1] < cms.shape[1]            # a window around the robot
    # a planner whose test is off: the test without it decides
    assert path_blocked(cms, path, pose, skip=skip, check=lambda *a: None, without_check=LETHAL_POSES)
