"""The closed loop with people who move in ways a single crosser does not: one who steps into the
lane and stands there, one who walks down the alley toward the robot in stretches with pauses,
and two crossers from opposite tree rows a few seconds apart. Each test drives six seeds and
asks for the rate the project reaches today with margin below it (scenarios/mixes/ runs such
people over more seeds: docs/benchmarks.md, "Current figures" and "Known limits"); every episode must be free of
trunk collisions and re-plan storms, and the ones that succeed must show the behaviour."""
import numpy as np

from orchard_plugins.sim import EpisodeConfig, ObstacleSpec, OrchardSpec, OrchardWorld, run_episode

IMPROVED = {"ImprovedAStarPlanner": {}, "ImprovedDWAPlanner": {}}
SEEDS = range(6)


def _cfg(obstacles, trees=10, x1=17.0):
    world = OrchardSpec(rows=3, trees_per_row=trees)
    w = OrchardWorld(world)
    y = w.alley_y(0)
    cfg = EpisodeConfig(world=world, route=[(3.0, y, 0.0), (x1, y, 0.0)], obstacles=obstacles,
                        reference_line=w.alley_centerline(0))
    return cfg, y


def _runs(make):
    out = []
    for seed in SEEDS:
        cfg, y = make()
        log = run_episode(cfg, seed, IMPROVED)
        assert not log.cause.startswith("collision:trunk"), f"seed {seed}: {log.cause}"
        # One re-plan a second at most (replan_min_interval_s): a storm is one for most seconds.
        assert log.replans <= 20, f"seed {seed}: {log.replans} re-plans"
        out.append((seed, log, cfg, y))
    return out


def test_a_person_who_stands_in_the_lane_is_waited_for_and_the_robot_goes_when_they_leave():
    # From the right-hand tree row into the lane centre (0.6 m at 0.4 m/s) when the robot is 4 s
    # from them, 6 s standing there, then on to the other side of the lane. The failures: the
    # robot goes round the standing person on the side they then walk to, and they walk into it
    # (at 0-0.1 m/s). With the safety floors 2 of these 6 seeds succeed (4 with the floors at 0):
    # the planner keeps the 0.10 m trunk floor to a standing track, so it no longer slips past
    # between the person and the tree row and waits, then goes round beside them. A person who
    # stands is a standing track to the planner; holding the person floor to a track that has
    # walked is the known limit this measures (docs/local_planner.md, "Known limitations").
    def make():
        return _cfg([ObstacleSpec(kind="stop_and_go", name="picker", x=10.0, lateral=-0.6, heading=np.pi / 2,
                                  radius=0.25, speed=0.4, go_time=1.5, stop_time=6.0, travel=1.2, meet_time=4.0)])
    runs = _runs(make)
    ok = [(s, log, cfg) for s, log, cfg, _ in runs if log.outcome == "success"]
    assert len(ok) >= 2, [(s, log.cause) for s, log, _, _ in runs]
    for s, log, cfg in ok:
        # Well inside the time limit (3x nominal): no waiting it out. Today 69-80 s (the global
        # plan often goes round the standing person through the next alley's gaps).
        assert log.time_to_goal < 2.0 * 14.0 / cfg.nominal_speed + 6.0, (s, log.time_to_goal)


def test_a_walker_who_comes_in_pauses_is_passed_aside():
    # Down the alley toward the robot at 0.4 m/s, 2 s walking, 4 s standing, 0.1 m off the
    # centre line, never yielding. Today: 9 of 10 seeds.
    def make():
        return _cfg([ObstacleSpec(kind="stop_and_go", name="walker", x=16.0, lateral=0.1, radius=0.25, speed=0.4,
                                  go_time=2.0, stop_time=4.0, travel=16.0, meet_time=None, start_time=0.0)],
                    trees=11, x1=19.0)
    runs = _runs(make)
    ok = [(s, log, y) for s, log, _, y in runs if log.outcome == "success"]
    assert len(ok) >= 4, [(s, log.cause) for s, log, _, _ in runs]
    for s, log, y in ok:
        # Where the walker is level with the robot, the robot is well off the centre line.
        level = np.abs(log.obstacle_xy[:, 0, 0] - log.pose_true[:, 0]) < 0.3
        assert level.any(), s
        assert np.abs(log.pose_true[level, 1] - y).min() > 0.3, s


def test_two_crossers_from_opposite_rows():
    # One from the left row at x = 8 m, one from the right row at x = 11 m, both at 0.3 m/s and
    # released 3 s before the robot reaches their gap. Today: 7 of 10 seeds (the failures:
    # collisions with a crosser who walks into the robot's side).
    def make():
        return _cfg([ObstacleSpec(kind="crosser", name="left", x=8.0, side=1, radius=0.2, speed=0.3, meet_time=3.0),
                     ObstacleSpec(kind="crosser", name="right", x=11.0, side=-1, radius=0.2, speed=0.3, meet_time=3.0)])
    runs = _runs(make)
    ok = [(s, log, cfg) for s, log, cfg, _ in runs if log.outcome == "success"]
    assert len(ok) >= 3, [(s, log.cause) for s, log, _, _ in runs]
    for s, log, cfg in ok:
        assert log.time_to_goal < 2.0 * 14.0 / cfg.nominal_speed, (s, log.time_to_goal)  # today 57-74 s
