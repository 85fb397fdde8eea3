"""The safety figures (bench/metrics.py safety_figures), the floors of a scenario, safe success in
the summary and the report, and what the simulator logs for them (sim/collision.py, the per-step
series of the EpisodeLog): hand-made series with answers worked out by hand."""
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from orchard_plugins.bench import metrics as m
from orchard_plugins.bench.scenario import ScenarioError, load_scenario, parse_scenario
from orchard_plugins.sim import (EpisodeConfig, MovingObstacle, ObstacleSpec, OrchardSpec, OrchardWorld,
                                 StaticObject, run_episode)
from orchard_plugins.sim import collision

DT = 0.02


def _steps(n):
    return np.arange(1, n + 1) * DT


# ------------------------------------------------------------------------------ the figures
def test_a_robot_driving_at_a_person_breaks_the_person_floor():
    # 50 steps; the robot closes in at 0.3 m/s from 0.6 m to 0.2 m over steps 0-39, then stands
    n = 50
    clear = np.concatenate([np.linspace(0.6, 0.2, 40), np.full(10, 0.2)])
    approach = np.concatenate([np.full(40, 0.3), np.zeros(10)])
    f = m.safety_figures(step_t=_steps(n), trunk=np.full(n, 1.0), person=clear[:, None],
                         approach=approach[:, None])
    assert f["min_person_clearance_approach_m"] == pytest.approx(0.2)
    assert f["min_person_clearance_m"] == pytest.approx(0.2)
    # under 0.30 m while approaching: the steps of linspace(0.6, 0.2, 40) below 0.3 (the last 10)
    below = int((np.linspace(0.6, 0.2, 40) < 0.3).sum())
    assert below == 10
    assert f["time_under_person_floor_s"] == pytest.approx(below * DT)
    assert f["floors_broken"] == ["person"] and f["safety_cause"] == "floor:person"
    assert f["first_breach_t"] == pytest.approx(_steps(n)[30])
    assert f["person_contact_not_approaching"] == 0.0
    assert f["time_under_trunk_floor_s"] == 0.0 and f["min_static_clearance_m"] is None


def test_a_person_who_walks_into_a_standing_robot_is_reported_apart():
    # the robot stands (speed toward the person 0), the person walks from 1.0 m into it
    n = 30
    clear = np.linspace(1.0, 0.0, n)
    f = m.safety_figures(step_t=_steps(n), trunk=np.full(n, 1.0), person=clear[:, None],
                         approach=np.zeros((n, 1)))
    assert f["min_person_clearance_approach_m"] is None     # never approached
    assert f["min_person_clearance_m"] == pytest.approx(0.0)
    assert f["person_contact_not_approaching"] == 1.0
    assert f["time_under_person_floor_s"] == 0.0 and f["floors_broken"] == []
    # the same contact while the robot drives at the person is no walk-in
    g = m.safety_figures(step_t=_steps(n), trunk=np.full(n, 1.0), person=clear[:, None],
                         approach=np.full((n, 1), 0.2))
    assert g["person_contact_not_approaching"] == 0.0 and g["floors_broken"] == ["person"]
    # a robot moving away from the person (negative speed toward) is not approaching either
    h = m.safety_figures(step_t=_steps(n), trunk=np.full(n, 1.0), person=clear[:, None],
                         approach=np.full((n, 1), -0.3))
    assert h["min_person_clearance_approach_m"] is None and h["floors_broken"] == []


def test_the_approach_speed_threshold_and_two_people():
    # person A at 0.1 m while the robot closes at exactly 0.05 m/s (not above: no approach);
    # person B at 0.25 m while it closes at 0.06 m/s
    n = 10
    person = np.column_stack([np.full(n, 0.1), np.full(n, 0.25)])
    approach = np.column_stack([np.full(n, 0.05), np.full(n, 0.06)])
    f = m.safety_figures(step_t=_steps(n), trunk=np.full(n, 1.0), person=person, approach=approach)
    assert f["min_person_clearance_approach_m"] == pytest.approx(0.25)
    assert f["min_person_clearance_m"] == pytest.approx(0.1)
    assert f["time_under_person_floor_s"] == pytest.approx(n * DT)
    # a higher threshold of the scenario: no approach at all
    fl = m.SafetyFloors(approach_speed=0.1)
    g = m.safety_figures(step_t=_steps(n), trunk=np.full(n, 1.0), person=person, approach=approach,
                         floors=fl)
    assert g["min_person_clearance_approach_m"] is None and g["floors_broken"] == []


def test_trunk_and_static_floors_and_the_order_they_broke():
    n = 100
    trunk = np.full(n, 0.5)
    trunk[60:67] = 0.08                  # 7 steps under 0.10 m from step 60
    static = np.full(n, 0.4)
    static[20:23] = 0.05                 # 3 steps from step 20
    f = m.safety_figures(step_t=_steps(n), trunk=trunk, static=static)
    assert f["min_trunk_clearance_m"] == pytest.approx(0.08)
    assert f["min_static_clearance_m"] == pytest.approx(0.05)
    assert f["time_under_trunk_floor_s"] == pytest.approx(7 * DT)
    assert f["time_under_static_floor_s"] == pytest.approx(3 * DT)
    assert f["floors_broken"] == ["static", "trunk"] and f["safety_cause"] == "floor:static"
    # a clearance exactly on the floor keeps it
    g = m.safety_figures(step_t=_steps(n), trunk=np.full(n, 0.10))
    assert g["floors_broken"] == [] and g["time_under_trunk_floor_s"] == 0.0
    # floors of 0: only contact would count, and nothing touched
    z = m.SafetyFloors(trunk_floor=0.0, static_floor=0.0, person_floor=0.0)
    assert m.safety_figures(step_t=_steps(n), trunk=trunk, static=static, floors=z)["floors_broken"] == []


def _series(**kw):
    n = 101
    t = np.arange(n) * 0.1
    base = dict(t=t, lateral_distance=np.full(n, 0.02), path_distance=np.linspace(0, 0.1, n),
                w_cmd=np.zeros(n), w_actual=np.full(n, 0.01), v_cmd=np.full(n, 0.3),
                decision_ms=np.full(n, 0.5), clearance=np.full(n, 0.4),
                obstacle_clearance=np.full(n, np.inf), distance_m=3.0, outcome="success",
                cause="success", time_to_goal_s=10.0, replans=1, success=True)
    base.update(kw)
    return base


def _person_series(closest):
    n = 500
    return dict(step_t=_steps(n), trunk=np.full(n, 0.4), static=np.full(n, np.inf),
                person=np.concatenate([np.linspace(2.0, closest, 250), np.full(250, 2.0)])[:, None],
                approach=np.full((n, 1), 0.3))


def test_safe_success_in_the_episode_figures_and_the_summary():
    safe = m.episode_figures_from_series(**_series(safety=_person_series(0.5)))
    unsafe = m.episode_figures_from_series(**_series(safety=_person_series(0.12)))
    assert (safe["success_rate"], safe["safe_success_rate"]) == (1.0, 1.0)
    assert (unsafe["success_rate"], unsafe["safe_success_rate"]) == (1.0, 0.0)
    assert unsafe["min_person_clearance_approach_m"] == pytest.approx(0.12)
    # the former name of the trunk figure is the same value
    assert unsafe["min_clearance_m"] == unsafe["min_trunk_clearance_m"] == pytest.approx(0.4)
    # a person floor of 0.10 m makes the same run safe
    lax = m.episode_figures_from_series(**_series(safety=_person_series(0.12)),
                                        floors=m.SafetyFloors(person_floor=0.10))
    assert lax["safe_success_rate"] == 1.0
    eps = []
    for seed, f in enumerate([safe, unsafe, safe, safe]):
        eps.append({**f, "seed": seed, "outcome": "success", "cause": "success"})
    s = m.summarize(eps)
    assert s["safe_success_rate"] == 0.75 and s["success_rate"] == 1.0
    assert s["unsafe_successes"] == 1 and s["failed"] == 1
    assert s["failures"] == [{"seed": 1, "outcome": "success", "cause": "floor:person"}]
    assert s["failure_causes"] == {"floor:person": 1}
    assert s["min_person_clearance_approach_m_worst"] == pytest.approx(0.12)
    assert s["time_under_person_floor_s_worst"] > 0.0
    assert "no_safe_win" not in s           # not classified: nothing known about safe wins
    # a classified failure carries the floor that made it unavoidable, and is left out of the
    # safe success over the episodes that have a safe win
    eps[1].update(failure_class="unavoidable", unavoidable_floor="person_floor")
    s = m.summarize(eps)
    assert s["failure_classes"] == {"unavoidable:person_floor": 1}
    assert (s["no_safe_win"], s["no_safe_win_floors"]) == (1, {"person_floor": 1})
    assert s["winnable_safe_success_rate"] == 1.0 and s["winnable_safe_success_rate_n"] == 3
    assert len(s["winnable_safe_success_rate_ci95"]) == 2
    # an avoidable failure counts against it
    eps[1].update(failure_class="planner", unavoidable_floor=None)
    s = m.summarize(eps)
    assert s["no_safe_win"] == 0 and s["winnable_safe_success_rate"] == 0.75


def test_without_per_step_series_the_trunk_floor_is_judged_on_the_cycles():
    f = m.episode_figures_from_series(**_series(clearance=np.full(101, 0.05)))
    assert f["success_rate"] == 1.0 and f["safe_success_rate"] == 0.0
    assert f["safety_cause"] == "floor:trunk"
    assert f["min_person_clearance_m"] is None and f["min_static_clearance_m"] is None


def test_summaries_from_before_the_floors_count_plain_success():
    s = m.summarize([{"success_rate": 1.0, "seed": 1}, {"success_rate": 0.0, "seed": 2,
                                                        "outcome": "timeout", "cause": "timeout"}])
    assert s["failed"] == 1 and s["failures"][0]["cause"] == "timeout"


# ------------------------------------------------------------------------------ the floors of a scenario
SCENARIO = """
name: floors
episodes: 1
seed: 5
world: {rows: 3, trees_per_row: 8}
route: {start: [3.0, 3.0, 0.0], waypoints: [[15.0, 3.0, 0.0]]}
reference: {kind: alley, alley: 0}
configs: {traditional: {preset: traditional}, improved: {}}
"""


def test_the_floors_come_from_the_scenario_file(tmp_path):
    p = tmp_path / "floors.yaml"
    p.write_text(SCENARIO)
    assert load_scenario(p).safety == m.SafetyFloors(0.10, 0.10, 0.30, 0.05)
    p.write_text(SCENARIO + "safety: {trunk_floor: 0.25, person_floor: 0.5, approach_speed: 0.1}\n")
    sc = load_scenario(p)
    assert sc.safety == m.SafetyFloors(trunk_floor=0.25, static_floor=0.10, person_floor=0.5,
                                       approach_speed=0.1)
    # the shipped scenarios keep the defaults
    assert load_scenario("scenarios/s3_lateral_cut_in.yaml").safety == m.SafetyFloors()


@pytest.mark.parametrize("block, message", [
    ("safety: {person_floor: -0.1}", "floors.yaml: safety.person_floor: must be >= 0, got -0.1"),
    ("safety: {trunk_floor: near}", "floors.yaml: safety.trunk_floor: expected a number, got 'near'"),
    ("safety: {static_floor: .nan}", "floors.yaml: safety.static_floor: expected a finite number"),
    ("safety: {trunk: 0.1}", "floors.yaml: safety.trunk: unknown key (known keys here: "
                             "approach_speed, person_floor, static_floor, trunk_floor)"),
    ("safety: [0.1, 0.1, 0.3]", "floors.yaml: safety: expected a mapping, got a list"),
    ("safety: {person_floor: true}", "floors.yaml: safety.person_floor: expected a number, got a boolean"),
])
def test_bad_floors_are_one_line_errors(tmp_path, block, message):
    p = tmp_path / "floors.yaml"
    p.write_text(SCENARIO + block + "\n")
    with pytest.raises(ScenarioError) as exc:
        load_scenario(p)
    text = str(exc.value)
    assert text.startswith(str(p) + ": ") and "\n" not in text
    assert message.split(": ", 1)[1] in text


def test_bad_floors_in_code():
    with pytest.raises(ValueError, match="person_floor"):
        m.SafetyFloors(person_floor=-1.0).validate()


# ------------------------------------------------------------------------------ the simulator's series
def test_approach_speeds():
    # heading +x at 0.3 m/s: a person ahead is approached at 0.3, one beside at 0, one behind
    # at -0.3; reversing toward the one behind is +0.3; a standing robot approaches nobody
    poses = np.array([[0.0, 0.0, 0.0]] * 4)
    xy = np.array([[[2.0, 0.0], [0.0, 1.0], [-1.0, 0.0]]] * 4)
    speeds = np.array([0.3, 0.3, -0.3, 0.0])
    a = collision.approach_speeds(poses, speeds, xy)
    np.testing.assert_allclose(a, [[0.3, 0.0, -0.3], [0.3, 0.0, -0.3], [-0.3, 0.0, 0.3], [0, 0, 0]],
                               atol=1e-12)
    # heading 45 deg, person straight ahead diagonal
    b = collision.approach_speeds(np.array([[1.0, 1.0, math.pi / 4]]), [0.2], np.array([[[2.0, 2.0]]]))
    assert b[0, 0] == pytest.approx(0.2)
    assert collision.approach_speeds(poses, speeds, np.zeros((4, 0, 2))).shape == (4, 0)


def test_clearance_table_sorts_objects_by_kind():
    world = OrchardWorld(OrchardSpec(rows=3, trees_per_row=8, extra_objects=[
        StaticObject(x=8.0, y=3.0, radius=0.2, known=True, name="post"),
        StaticObject(x=10.0, y=3.0, radius=0.2, known=False, name="crate"),
        StaticObject(x=12.0, y=3.0, length=0.4, width=0.4, known=False, name="box")]))
    y = world.alley_y(0)
    walker = MovingObstacle("walker0", np.array([[0.0, 6.0, y], [10.0, 6.0, y]]), radius=0.2,
                            kind="walker")
    parked = MovingObstacle("bin", np.array([[0.0, 14.0, y]]), half_length=0.3, half_width=0.3,
                            kind="parked")
    poses = np.array([[4.0, y, 0.0], [5.0, y, 0.0]])
    tb = collision.world_clearance_table(world, [walker, parked], poses, np.array([0.0, 1.0]), 0.3, 0.25)
    assert tb.ids == ["post", "crate", "box", "walker0", "bin"]
    assert tb.categories == ["map", "static", "static", "person", "static"]
    # the robot's front at x + 0.3: the walker at x = 6 (r 0.2), the crate at 10 (r 0.2)
    np.testing.assert_allclose(tb.person[:, 0], [6.0 - 4.3 - 0.2, 6.0 - 5.3 - 0.2], atol=1e-9)
    np.testing.assert_allclose(tb.least("static"), [10.0 - 4.3 - 0.2, 10.0 - 5.3 - 0.2], atol=1e-9)
    np.testing.assert_allclose(tb.person_xy[:, 0], [[6.0, y], [6.0, y]])
    # the nearest-object reduction is the table's
    ct, co, names = collision.world_clearances(world, [walker, parked], poses, np.array([0.0, 1.0]),
                                               0.3, 0.25)
    assert names == ["walker0", "walker0"] and np.allclose(co, tb.person[:, 0])


class Straight:
    """Follows the straight path at ``speed`` (a test double of the planners)."""

    def __init__(self, speed=0.4):
        self.speed = speed

    def reset(self):
        pass

    def plan(self, costmap, start, goal):
        n = max(2, int(math.hypot(goal[0] - start[0], goal[1] - start[1]) / 0.05))
        return np.column_stack([np.linspace(start[0], goal[0], n), np.linspace(start[1], goal[1], n),
                                np.zeros(n)])

    def track(self, scan, pose, static_costmap):
        return []

    def tracks_array(self, tracks):
        return np.zeros((0, 5))

    def compute(self, local_costmap, pose, vel, path, tracks):
        i = int(np.argmin(np.hypot(path[:, 0] - pose[0], path[:, 1] - pose[1])))
        j = min(i + 10, len(path) - 1)
        a = math.atan2(path[j, 1] - pose[1], path[j, 0] - pose[0]) - pose[2]
        a = math.atan2(math.sin(a), math.cos(a))
        v = min(self.speed, math.hypot(path[-1, 0] - pose[0], path[-1, 1] - pose[1]))
        return SimpleNamespace(v=v, w=max(-1.0, min(1.0, 2.0 * a)), mode="normal", trajectory=None,
                               compute_ms=0.0, lateral_error=float("nan"))


def test_the_episode_log_keeps_the_series_per_physics_step():
    # a person stands 0.25 m beside the robot's line at x = 9 (a walker that never moves) and an
    # unknown crate stands beside it at x = 12: the robot drives straight past both at 0.4 m/s
    world = OrchardSpec(rows=3, trees_per_row=8,
                        extra_objects=[StaticObject(x=12.0, y=3.0 + 0.25 + 0.2 + 0.08, radius=0.2, name="crate")])
    y = OrchardWorld(world).alley_y(0)
    assert y == 3.0
    cfg = EpisodeConfig(world=world, route=[(3.0, y, 0.0), (15.0, y, 0.0)], time_limit_s=60.0,
                        obstacles=[ObstacleSpec(kind="walker", name="picker", x=9.0, radius=0.2,
                                                speed=0.0001, lateral=0.25 + 0.2 + 0.2,
                                                meet_time=None, start_time=1000.0)])
    log = run_episode(cfg, 1, planners=Straight())
    assert log.outcome == "success", log.cause
    S = len(log.step_t)
    assert S == 5 * (len(log.t) - 1)                     # every physics step but the goal cycle's
    np.testing.assert_allclose(np.diff(log.step_t), 0.02, atol=1e-9)
    assert log.person_names == ["picker"] and log.step_person_clearance.shape == (S, 1)
    # the cycle minima are the step minima
    assert np.nanmin(log.min_trunk_clearance) == pytest.approx(log.step_trunk_clearance.min())
    assert log.step_static_clearance.min() == pytest.approx(0.08, abs=0.04)
    # the robot approaches the person until it is level with them, then moves away
    ahead = log.step_person_approach[:, 0]
    assert ahead.max() > 0.05 and ahead.min() < -0.05
    from orchard_plugins.bench import sim_adapter

    f = sim_adapter.figures_from_log(log)
    assert f["min_static_clearance_m"] == pytest.approx(log.step_static_clearance.min())
    assert f["min_person_clearance_m"] == pytest.approx(log.step_person_clearance.min())
    assert f["min_person_clearance_approach_m"] >= f["min_person_clearance_m"]
    assert "static" in f["floors_broken"] and f["safe_success_rate"] == 0.0


def test_an_episode_with_no_physics_step_has_no_safety_figures():
    # a run that starts on its goal ends before its first physics step
    f = m.safety_figures(step_t=np.zeros(0), trunk=np.zeros(0), static=np.zeros(0),
                         person=np.zeros((0, 1)), approach=np.zeros((0, 1)))
    assert f["min_trunk_clearance_m"] is None and f["min_person_clearance_m"] is None
    assert f["floors_broken"] == [] and f["time_under_person_floor_s"] == 0.0
    # one step lasts from 0 to its stamp
    g = m.safety_figures(step_t=np.array([DT]), trunk=np.array([0.05]))
    assert g["time_under_trunk_floor_s"] == pytest.approx(DT)


def test_a_main_figure_by_the_former_name_is_the_trunk_clearance_row():
    from orchard_plugins.bench import report

    eps = [{"safe_success_rate": 1.0, "success_rate": 1.0, "min_clearance_m": 0.2,
            "min_trunk_clearance_m": 0.2}]
    doc = {"configs": {"improved": {"summary": m.summarize(eps), "episodes": eps}}}
    rows = report.table_rows(doc, ["success_rate", "min_clearance_m"])
    labels = [r[0] for r in rows[1:]]
    assert labels[:3] == ["**safe success (no floor broken)**", "**success**", "**min trunk clearance**"]
    assert not any("former name" in lab for lab in labels)


def test_sweeps_rank_by_safe_success():
    from orchard_plugins.bench.suite import combined_summary
    from orchard_plugins.bench.sweep import rank_key, score_of

    shaving = {"safe_success_rate": 0.80, "success_rate": 1.00, "max_lateral_deviation_m": 0.05,
               "time_to_goal_ratio": 1.1}
    careful = {"safe_success_rate": 0.90, "success_rate": 0.90, "max_lateral_deviation_m": 0.10,
               "time_to_goal_ratio": 1.3}
    assert sorted([shaving, careful], key=rank_key)[0] is careful
    assert score_of(careful) > score_of(shaving)
    # equal safe success: plain success decides
    a, b = dict(careful, success_rate=0.95), careful
    assert sorted([b, a], key=rank_key)[0] is a
    # figures from before the floors rank by plain success
    assert rank_key({"success_rate": 1.0}) < rank_key({"success_rate": 0.5})
    # the suite's combined figures carry safe success, weighted
    c = combined_summary([({"safe_success_rate": 1.0, "success_rate": 1.0}, 1.0, 10.0),
                          ({"safe_success_rate": 0.5, "success_rate": 1.0}, 3.0, 10.0)])
    assert c["safe_success_rate"] == pytest.approx(0.625) and c["success_rate"] == 1.0
