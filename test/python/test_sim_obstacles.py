"""Moving obstacles: motion, drawing from a Generator, and the meet-time trigger."""
import math

import numpy as np
import pytest

from orchard_plugins.sim import MovingObstacle, ObstacleSpec, OrchardSpec, OrchardWorld, draw_obstacles


def _world():
    return OrchardWorld(OrchardSpec(rows=3, trees_per_row=12))


def test_piecewise_motion_and_release():
    o = MovingObstacle("a", [(0.0, 0.0, 0.0), (2.0, 1.0, 0.0), (4.0, 1.0, 0.0)], radius=0.2, start_time=1.0)
    assert np.allclose(o.position(0.5), [0.0, 0.0])
    assert np.allclose(o.position(2.0), [0.5, 0.0])
    assert np.allclose(o.position(10.0), [1.0, 0.0])
    assert np.allclose(o.position(np.array([1.0, 3.0])), [[0.0, 0.0], [1.0, 0.0]])
    assert np.allclose(o.velocity(2.0), [0.5, 0.0])


def test_crosser_meets_robot_on_true_time_to_meet():
    w = _world()
    spec = ObstacleSpec(kind="crosser", x=10.0, side=1, meet_time=3.0, speed=0.2, radius=0.2)
    (o,) = draw_obstacles([spec], w, np.random.default_rng(0))
    gx = o.meet_point[0]
    assert gx == pytest.approx(w.gap_x(3))   # the gap nearest x = 10
    assert o.position(0.0)[1] == pytest.approx(w.alley_y(0) + 1.0)   # on the +y row line
    # a robot driving +x at 0.3 m/s on the centre line: release when (gx - x) / 0.3 <= 3 s
    y = w.alley_y(0)
    released_at = None
    for i in range(2000):
        t = i * 0.02
        x = 3.0 + 0.3 * t
        if o.maybe_trigger(t, x, y, 0.0, 0.3):
            released_at = (t, x)
            break
    assert released_at is not None
    t_rel, x_rel = released_at
    assert (gx - x_rel) / 0.3 <= 3.0 < (gx - x_rel + 0.3 * 0.02) / 0.3 + 1e-9
    # it walks toward -y at 0.2 m/s from then on
    assert o.position(t_rel + 2.5)[1] == pytest.approx(w.alley_y(0) + 1.0 - 0.5)
    # no release while the robot stands still or drives away
    o.reset()
    assert not o.maybe_trigger(0.0, gx - 0.5, y, 0.0, 0.0)
    assert not o.maybe_trigger(0.0, gx + 0.5, y, 0.0, 0.3)
    assert not o.maybe_trigger(0.0, gx - 0.5, y, math.pi, 0.3)


def test_draws_are_seeded_and_kinds_work():
    w = _world()
    specs = [ObstacleSpec(kind="crosser", speed=[0.1, 0.3], meet_time=[2.0, 4.0]),
             ObstacleSpec(kind="walker", x=15.0, speed=[0.2, 0.5], start_time=0.0, meet_time=None),
             ObstacleSpec(kind="stop_and_go", x=12.0, speed=0.4, go_time=1.0, stop_time=2.0, travel=1.2,
                          meet_time=None),
             ObstacleSpec(kind="parked", name="tractor", x=14.0, length=1.5, width=1.2),
             ObstacleSpec(kind="parked", count=[1, 3], radius=[0.1, 0.25], lateral=[-0.5, 0.5])]
    a = draw_obstacles(specs, w, np.random.default_rng(5), (3.0, 23.0))
    b = draw_obstacles(specs, w, np.random.default_rng(5), (3.0, 23.0))
    assert [o.name for o in a] == [o.name for o in b]
    for oa, ob in zip(a, b):
        assert np.array_equal(oa.waypoints, ob.waypoints)
    names = [o.name for o in a]
    assert "tractor" in names and len(set(names)) == len(names)
    walker = a[1]
    assert walker.position(2.0)[0] < walker.position(0.0)[0]     # toward -x
    sg = a[2]
    # moves 0.4 m in 1 s, stands 2 s, moves again
    assert np.allclose(sg.position(1.0), [11.6, w.alley_y(0)])
    assert np.allclose(sg.position(2.5), [11.6, w.alley_y(0)])
    assert np.allclose(sg.position(4.0), [11.2, w.alley_y(0)])
    tractor = a[3]
    assert tractor.is_box and tractor.geometry(0.0)[2:4].tolist() == [0.75, 0.6]


def test_bad_specs():
    with pytest.raises(ValueError, match="kind"):
        ObstacleSpec(kind="flying").validate()
    with pytest.raises(ValueError, match="unknown"):
        ObstacleSpec.from_dict({"kind": "crosser", "sped": 1})


def test_stop_distance_makes_a_walker_wait_for_the_robot():
    w = _world()
    spec = ObstacleSpec(kind="walker", x=10.0, speed=0.5, meet_time=None, start_time=0.0, stop_distance=0.5)
    (o,) = draw_obstacles([spec], w, np.random.default_rng(0))
    robot = (8.0, w.alley_y(0), 0.0)       # front at 8.3: the walker (r 0.2) waits at 8.3 + 0.2 + 0.5
    t = 0.0
    for _ in range(500):
        o.yield_to(t, 0.02, robot, 0.3, 0.25)
        t += 0.02
    assert o.position(t)[0] == pytest.approx(9.0, abs=0.011)
    assert o.paused > 5.0
    # the robot goes away: the walker walks on
    for _ in range(50):
        o.yield_to(t, 0.02, (0.0, 0.0, 0.0), 0.3, 0.25)
        t += 0.02
    assert o.position(t)[0] < 8.6
