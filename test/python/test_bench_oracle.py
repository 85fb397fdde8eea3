"""The clairvoyant oracle (bench/oracle.py) and the failure classes (bench/classify.py): an
exact replay of the episode, a way found where one exists, none where the robot is trapped, and
the classes written into results.json and counted in report.md."""
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from orchard_plugins.bench import classify, oracle
from orchard_plugins.bench.runner import run_benchmark
from orchard_plugins.bench.scenario import ScenarioError, parse_scenario
from orchard_plugins.sim import EpisodeConfig, ObstacleSpec, OrchardSpec, OrchardWorld, run_episode


class BlindPlanners:
    """Follows the straight global path at ``speed``; with ``careful`` it stops while a track is
    within 1.6 m ahead of the robot's centre and 0.8 m of the path (it only sees tracks, so it
    is blind with the sensor path of this test double, which returns no tracks)."""

    def __init__(self, speed=0.5, careful=False, stop_x=math.inf):
        self.speed, self.careful, self.stop_x = speed, careful, stop_x

    def reset(self):
        pass

    def plan(self, costmap, start, goal):
        n = max(2, int(math.hypot(goal[0] - start[0], goal[1] - start[1]) / 0.05))
        yaw = math.atan2(goal[1] - start[1], goal[0] - start[0])
        return np.column_stack([np.linspace(start[0], goal[0], n),
                                np.linspace(start[1], goal[1], n), np.full(n, yaw)])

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
        if pose[0] >= self.stop_x:
            v = 0.0
        if self.careful:
            for t in tracks:
                ahead = (t.x - pose[0]) * math.cos(pose[2]) + (t.y - pose[1]) * math.sin(pose[2])
                side = -(t.x - pose[0]) * math.sin(pose[2]) + (t.y - pose[1]) * math.cos(pose[2])
                if 0.0 < ahead < 1.6 and abs(side) < 0.8:
                    v = 0.0
        return SimpleNamespace(v=v, w=max(-1.0, min(1.0, 2.0 * a)),
                               mode="stop" if v == 0.0 else "normal", trajectory=None,
                               compute_ms=0.0, lateral_error=float("nan"))


def _crosser_cfg(**kw):
    world = OrchardSpec(rows=3, trees_per_row=8)
    y = OrchardWorld(world).alley_y(0)
    base = dict(world=world, route=[(3.0, y, 0.0), (15.0, y, 0.0)],
                obstacles=[ObstacleSpec(kind="crosser", name="picker", x=9.0, radius=0.2,
                                        speed=0.2, side=1, meet_time=3.0)],
                time_limit_s=40.0)
    base.update(kw)
    return EpisodeConfig(**base)


def test_replay_is_exact():
    cfg = _crosser_cfg()
    log = run_episode(cfg, 3, planners=BlindPlanners())
    assert log.outcome == "collision" and log.cause == "collision:obstacle:picker"
    _, robot, obstacles, k, err = oracle.replay(cfg, 3, log, float(log.t[-1]))
    assert err == 0.0 and k == len(log.t) - 1
    assert np.array_equal(obstacles[0].position(float(log.t[k])), log.obstacle_xy[k, 0])


def test_oracle_finds_the_way_past_a_crosser():
    cfg = _crosser_cfg()
    log = run_episode(cfg, 3, planners=BlindPlanners())
    assert log.outcome == "collision"
    res = oracle.explain_failure(cfg, 3, log)
    assert res.status == "escaped" and not res.unavoidable
    assert res.failure_t == pytest.approx(log.collision_time)
    assert res.start_t == pytest.approx(res.failure_t - 4.0, abs=0.1)
    assert res.replay_error_m == 0.0
    # the escape really is contact-free against the obstacles stepped along it
    path = oracle.escape_trajectory(cfg, 3, log, res)
    assert path.shape[0] > 5 and path[-1, 0] > log.pose_true[-1, 0] + 1.0
    # deterministic
    again = oracle.explain_failure(cfg, 3, log)
    assert (again.status, again.nodes, again.commands) == (res.status, res.nodes, res.commands)


def test_oracle_finds_no_way_when_the_robot_is_trapped():
    # a box as wide as the alley (dense rows: no gap to leave by) runs head-on at 1.5 m/s and
    # the robot cannot reverse: from 1 s before the impact nothing brakes or swerves in time
    world = OrchardSpec(rows=3, trees_per_row=24, plant_spacing=0.5, trunk_diameter=0.3)
    y = OrchardWorld(world).alley_y(0)
    cfg = EpisodeConfig(world=world, route=[(3.0, y, 0.0), (12.0, y, 0.0)], time_limit_s=40.0,
                        obstacles=[ObstacleSpec(kind="walker", name="cart", x=8.0, length=0.6,
                                                width=1.5, speed=1.5, meet_time=None,
                                                start_time=4.0)])
    log = run_episode(cfg, 1, planners=BlindPlanners())
    assert log.outcome == "collision" and log.cause == "collision:obstacle:cart"
    res = oracle.explain_failure(cfg, 1, log, oracle.OracleParams(backs=(1.0,)))
    assert res.status == "exhausted" and res.unavoidable
    assert 0 < res.nodes < oracle.OracleParams().node_budget
    # a budget too small to decide says so rather than calling it unavoidable
    res = oracle.explain_failure(cfg, 1, log, oracle.OracleParams(backs=(1.0,), node_budget=3))
    assert res.status == "budget" and not res.unavoidable


def test_timeout_behind_a_blocked_alley_is_avoidable_through_another_alley():
    # the robot stalls at x = 8 behind a box that closes alley 0: the route check finds the way
    # through the next alley, without a branch search
    world = OrchardSpec(rows=3, trees_per_row=8)
    y = OrchardWorld(world).alley_y(0)
    cfg = EpisodeConfig(world=world, route=[(3.0, y, 0.0), (15.0, y, 0.0)], time_limit_s=50.0,
                        obstacles=[ObstacleSpec(kind="parked", name="bin", x=10.0, length=0.8,
                                                width=1.6)])
    log = run_episode(cfg, 2, planners=BlindPlanners(stop_x=8.0))
    assert log.outcome == "timeout"
    res = oracle.explain_failure(cfg, 2, log)
    assert res.status == "route" and res.nodes == 0 and not res.unavoidable
    assert res.failure_t < 30.0                          # where it stalled, not the time limit
    # with too little time left for the detour the check does not pass it
    short = EpisodeConfig(**{**cfg.__dict__, "time_limit_s": res.failure_t + 5.0})
    log = run_episode(short, 2, planners=BlindPlanners(stop_x=8.0))
    res = oracle.explain_failure(short, 2, log, oracle.OracleParams(node_budget=50))
    assert res.status in ("exhausted", "budget")


def test_failure_time_is_where_the_robot_stalled_not_the_start():
    """A timed-out robot drove from x = 4 to x = 9 in 20 s and stayed there; its last global path,
    planned from the stall, runs back past the start (a detour). The failure is where it
    stalled, about t = 18-20 s, not at the start (where progress along that path is largest)."""
    t = np.arange(0.0, 60.0, 0.1)
    x = np.minimum(4.0 + 0.25 * t, 9.0) + 0.05 * np.sin(3 * t) * (t > 20)   # a little dither
    pose = np.stack([x, np.full_like(t, 5.0), np.zeros_like(t)], axis=1)
    back = np.array([[9.0, 5.0, math.pi], [2.0, 5.0, math.pi], [2.0, 7.0, 0.0], [24.0, 7.0, 0.0]])
    log = SimpleNamespace(outcome="timeout", collision_time=math.nan, t=t, pose_true=pose,
                          global_plans=[(0.0, np.array([[4.0, 5.0, 0.0], [24.0, 5.0, 0.0]])), (30.0, back)])
    assert 17.5 <= oracle.failure_time(log) <= 20.0     # from 0.5 m before x = 9 (STALL_RADIUS)
    log.outcome, log.collision_time = "collision", 12.5
    assert oracle.failure_time(log) == 12.5


def test_bad_oracle_params():
    with pytest.raises(ValueError, match="segment_s"):
        oracle.OracleParams(segment_s=0.0).validate()
    with pytest.raises(ValueError, match="backs"):
        oracle.OracleParams(backs=()).validate()


# ------------------------------------------------------------------------------ classes
def make_planners(params):
    return BlindPlanners(careful=bool(params["ImprovedDWAPlanner"].get("use_lateral_braking", False)))


def _scenario(configs):
    return parse_scenario({
        "name": "cut", "episodes": 2, "seed": 3,
        "world": {"rows": 3, "trees_per_row": 8},
        "route": {"start": [3.0, 3.0, 0.0], "waypoints": [[15.0, 3.0, 0.0]]},
        "reference": {"kind": "alley", "alley": 0},
        "sim": {"time_limit_s": 40.0},
        "obstacles": [{"kind": "crosser", "name": "picker", "x": 9.0, "radius": 0.2,
                       "speed": 0.2, "side": 1, "meet_time": 3.0}],
        "configs": configs}, "cut.yaml")


def test_perception_key_and_twins():
    sc = _scenario({"traditional": {"preset": "traditional"}, "improved": {},
                    "improved_gt": {"perception": "ground_truth"}})
    assert sc.configs["improved_gt"].perception == "ground_truth"
    assert sc.configs["improved"].perception is None
    assert classify.ground_truth_twins(sc) == {"improved": "improved_gt"}
    assert classify.classified_configs(sc) == ["improved", "improved_gt"]
    # a run without the twin: the sensor configuration is not classified
    from orchard_plugins.bench.runner import BenchResult, EpisodeResult
    alone = BenchResult(sc, [3], {"improved": [EpisodeResult("improved", 3, {"success_rate": 0.0,
                                                                            "outcome": "collision"})]})
    assert classify.classify_failures(alone) == {}
    assert "failure_class" not in alone.results["improved"][0].figures
    with pytest.raises(ScenarioError, match="perception"):
        _scenario({"traditional": {}, "improved": {"perception": "telepathy"}})


@pytest.mark.slow
def test_classes_written_and_counted(tmp_path):
    from orchard_plugins.bench import report

    # "careful" stops for tracks: blind with the sensor path (no tracks), it succeeds with
    # ground truth -> the sensor configuration's failures are "perception"; the blind one's
    # ground-truth twin fails too -> "planner"
    careful, blind = {"use_lateral_braking": True}, {"use_lateral_braking": False}
    sc = _scenario({"traditional": {"ImprovedDWAPlanner": blind},
                    "improved": {"ImprovedDWAPlanner": careful},
                    "improved_gt": {"ImprovedDWAPlanner": careful, "perception": "ground_truth"},
                    "blind_gt": {"ImprovedDWAPlanner": blind, "perception": "ground_truth"}})
    bench = run_benchmark(sc, jobs=1, progress=False, planners=make_planners)
    for r in bench.results["improved_gt"]:
        assert r.figures["outcome"] == "success"
    kept = classify.classify_failures(bench, planners=make_planners, keep_logs=1, jobs=2)
    imp = [r.figures for r in bench.results["improved"]]
    trad = [r.figures for r in bench.results["traditional"]]
    assert all(f["outcome"] == "collision" for f in imp + trad)
    assert [f["failure_class"] for f in imp] == ["perception", "perception"]
    assert [f["failure_class"] for f in trad] == ["planner", "planner"]   # twin blind_gt fails
    assert all(f["oracle"]["status"] == "escaped" for f in imp + trad)
    assert all(f["oracle"]["seconds"] > 0 for f in imp)
    names = classify.write_failure_plots(kept, sc, tmp_path)
    assert sorted(names)[0].startswith("failure_blind_gt_seed") and len(names) == 3
    assert all((tmp_path / n).stat().st_size > 5000 for n in names)
    doc = report.write_all(bench, tmp_path, plots=False, failure_plots=names)
    saved = json.loads((tmp_path / "results.json").read_text())
    assert saved["configs"]["improved"]["summary"]["failure_classes"] == {"perception": 2}
    assert saved["configs"]["improved"]["episodes"][0]["failure_class"] == "perception"
    text = (tmp_path / "report.md").read_text()
    assert "## Failure classes" in text
    assert "- improved: unavoidable 0, perception 2, planner 0" in text
    assert "seed 3: collision (collision:obstacle:picker), class perception" in text
    assert f"![{names[0]}]({names[0]})" in text
    assert doc["configs"]["improved_gt"]["summary"]["failed"] == 0


def test_change_column_compares_improved_with_traditional():
    from orchard_plugins.bench import metrics, report

    eps = {"traditional": [{"success_rate": 0.0, "safe_success_rate": 0.0}],
           "improved": [{"success_rate": 1.0, "safe_success_rate": 1.0}],
           "improved_gt": [{"success_rate": 0.0, "safe_success_rate": 0.0}]}
    doc = {"configs": {n: {"summary": metrics.summarize(e), "episodes": e} for n, e in eps.items()}}
    rows = report.table_rows(doc, ["success_rate"])
    assert rows[0][-1] == "improved vs traditional"
    # the headline first, plain success beside it
    assert rows[1][0] == "**safe success (no floor broken)**" and rows[1][-1] == "+100.0 pt"
    assert rows[2][0] == "**success**" and rows[2][-1] == "+100.0 pt"


# ------------------------------------------------------------------------------ safe wins
from orchard_plugins.bench import metrics, sim_adapter  # noqa: E402
from orchard_plugins.sim import StaticObject  # noqa: E402

FLOORS = metrics.SafetyFloors()


def _crate_cfg():
    """An unknown crate whose side is 0.05 m from a robot driving the alley's centre line."""
    y = OrchardWorld(OrchardSpec(rows=3, trees_per_row=8)).alley_y(0)
    world = OrchardSpec(rows=3, trees_per_row=8, extra_objects=[
        StaticObject(x=9.0, y=y + 0.25 + 0.2 + 0.05, radius=0.2, name="crate")])
    return EpisodeConfig(world=world, route=[(3.0, y, 0.0), (15.0, y, 0.0)], time_limit_s=40.0)


def _corridor_world():
    """Dense rows (no gap to leave the alley by) and two unknown walls across it that leave a
    corridor 0.07 m wider than the robot on each side: the only way on breaks the 0.10 m floor
    of a static object, without contact."""
    dense = dict(rows=3, trees_per_row=24, plant_spacing=0.5, trunk_diameter=0.3)
    y = OrchardWorld(OrchardSpec(**dense)).alley_y(0)
    gap = 0.5 + 2 * 0.07
    walls = [StaticObject(x=9.0, y=y + gap / 2 + 0.5, length=1.0, width=1.0, radius=None, name="wallL"),
             StaticObject(x=9.0, y=y - gap / 2 - 0.5, length=1.0, width=1.0, radius=None, name="wallR")]
    return OrchardSpec(**dense, extra_objects=walls), y


#: a short search for the corridor (it is exhausted within a few hundred segments)
CORRIDOR_ORACLE = dict(backs=(1.0,), horizon_s=1.5, pass_m=0.1, node_budget=20000)


def test_an_unsafe_arrival_is_escaped_by_a_safe_win():
    cfg = _crate_cfg()
    log = run_episode(cfg, 2, planners=BlindPlanners())
    f = sim_adapter.figures_from_log(log)
    assert log.outcome == "success" and f["safe_success_rate"] == 0.0
    assert f["floors_broken"] == ["static"] and f["min_static_clearance_m"] < 0.10
    res = oracle.explain_failure(cfg, 2, log, oracle.OracleParams(floors=FLOORS))
    assert res.status == "escaped" and res.breach and res.floor is None
    assert res.failure_t == pytest.approx(f["first_breach_t"])
    assert oracle.first_breach_time(log, FLOORS) == pytest.approx(f["first_breach_t"])
    # the escape, driven again cycle by cycle, keeps every floor and touches nothing
    ep, robot, obstacles, _, _ = oracle.replay(cfg, 2, log, res.start_t)
    oracle._no_slip(robot)
    rules = oracle.Rules(0.0, FLOORS)
    for t, v, w in res.commands:
        for c in range(res.segment_cycles):
            assert ep.cycle(robot, obstacles, t + c * ep.dt_c, v, w, v == 0.0, rules) == ""
    # a floor nobody broke is no failure to search: the same log with a lower floor is safe
    low = metrics.SafetyFloors(static_floor=0.01)
    assert oracle.first_breach_time(log, low) is None


def test_a_squeeze_with_no_safe_win_is_unavoidable_with_its_floor():
    world, y = _corridor_world()
    cfg = EpisodeConfig(world=world, route=[(3.0, y, 0.0), (12.0, y, 0.0)], time_limit_s=40.0)
    log = run_episode(cfg, 1, planners=BlindPlanners())
    f = sim_adapter.figures_from_log(log)
    assert log.outcome == "success" and f["floors_broken"] == ["static"]
    assert 0.0 < f["min_static_clearance_m"] < 0.07 + 1e-3
    res = oracle.explain_failure(cfg, 1, log, oracle.OracleParams(floors=FLOORS, **CORRIDOR_ORACLE))
    assert res.status == "exhausted" and res.unavoidable and res.breach
    assert res.floor == "static_floor" and res.pruned["static_floor"] > 0
    assert res.as_dict()["floor"] == "static_floor"
    # without floors the same start has a contact-free way through
    free = oracle.explain_failure(cfg, 1, log, oracle.OracleParams(
        floors=metrics.SafetyFloors(0.0, 0.0, 0.0), **CORRIDOR_ORACLE))
    assert free.status != "exhausted"


def test_a_pass_that_only_comes_too_close_to_a_person_is_unavoidable_by_the_person_floor():
    # a person stands in a dense alley 0.22 m left of the centre line: the room beside them
    # (trunk floor kept on the right) leaves at most 0.25 m to their side, under the 0.30 m
    # floor while the robot drives at them; without the person floor there is a way past
    world = OrchardSpec(rows=3, trees_per_row=24, plant_spacing=0.5, trunk_diameter=0.3)
    y = OrchardWorld(world).alley_y(0)
    cfg = EpisodeConfig(world=world, route=[(3.0, y, 0.0), (12.0, y, 0.0)], time_limit_s=40.0,
                        obstacles=[ObstacleSpec(kind="walker", name="picker", x=8.0, radius=0.2,
                                                lateral=0.22, meet_time=None, start_time=1000.0)])
    log = run_episode(cfg, 1, planners=BlindPlanners())
    assert log.outcome == "collision"
    breach = oracle.first_breach_time(log, FLOORS)
    assert breach < log.collision_time
    params = oracle.OracleParams(floors=FLOORS, backs=(1.5,), horizon_s=3.0, pass_m=0.3,
                                 speeds=(0.0, 1.0), yaw_rates=(-0.5, 0.0, 0.5), node_budget=20000)
    res = oracle.explain_failure(cfg, 1, log, params)
    assert res.status == "exhausted" and res.breach and res.failure_t == pytest.approx(breach)
    assert res.floor == "person_floor"


def test_an_exhausted_search_with_no_way_even_without_floors_names_contact():
    # the trapped robot of test_oracle_finds_no_way_when_the_robot_is_trapped, with floors
    world = OrchardSpec(rows=3, trees_per_row=24, plant_spacing=0.5, trunk_diameter=0.3)
    y = OrchardWorld(world).alley_y(0)
    cfg = EpisodeConfig(world=world, route=[(3.0, y, 0.0), (12.0, y, 0.0)], time_limit_s=40.0,
                        obstacles=[ObstacleSpec(kind="walker", name="cart", x=8.0, length=0.6,
                                                width=1.5, speed=1.5, meet_time=None,
                                                start_time=4.0)])
    log = run_episode(cfg, 1, planners=BlindPlanners())
    res = oracle.explain_failure(cfg, 1, log, oracle.OracleParams(backs=(1.0,), floors=FLOORS))
    assert res.status == "exhausted" and res.floor == "contact"


def _safe_scenario(world, y, goal_x, configs, seed=2, **extra):
    return parse_scenario({
        "name": "safe", "episodes": 1, "seed": seed, "world": world,
        "route": {"start": [3.0, y, 0.0], "waypoints": [[goal_x, y, 0.0]]},
        "reference": {"kind": "alley", "alley": 0}, "sim": {"time_limit_s": 40.0},
        "configs": configs, **extra}, "safe.yaml")


BLIND3 = {"traditional": {}, "improved": {}, "improved_gt": {"perception": "ground_truth"}}


def test_classes_are_judged_on_safe_success():
    # every configuration arrives but passes the crate too close: the twin's arrival is no safe
    # success, so the sensor configuration's failure is the planner's, not perception's
    y = OrchardWorld(OrchardSpec(rows=3, trees_per_row=8)).alley_y(0)
    world = {"rows": 3, "trees_per_row": 8,
             "extra_objects": [{"x": 9.0, "y": y + 0.5, "radius": 0.2, "name": "crate"}]}
    sc = _safe_scenario(world, y, 15.0, BLIND3)
    assert sc.safety == FLOORS
    bench = run_benchmark(sc, jobs=1, progress=False, planners=make_planners)
    for name in BLIND3:
        f = bench.results[name][0].figures
        assert f["outcome"] == "success" and f["safe_success_rate"] == 0.0
    classify.classify_failures(bench, planners=make_planners)
    f = bench.results["improved"][0].figures
    assert f["failure_class"] == "planner" and f["oracle"]["status"] == "escaped"
    assert f["oracle"]["breach"] is True
    assert bench.results["improved_gt"][0].figures["failure_class"] == "planner"
    # with a floor the runs keep, nothing is a failure and nothing is classified
    lax = _safe_scenario(world, y, 15.0, BLIND3, safety={"static_floor": 0.01})
    bench = run_benchmark(lax, jobs=1, progress=False, planners=make_planners)
    assert all(bench.results[n][0].figures["safe_success_rate"] == 1.0 for n in BLIND3)
    classify.classify_failures(bench, planners=make_planners)
    assert all("failure_class" not in bench.results[n][0].figures for n in BLIND3)


def test_unavoidable_classes_carry_their_floor_into_the_report(tmp_path):
    from orchard_plugins.bench import report

    world, y = _corridor_world()
    wd = {"rows": 3, "trees_per_row": 24, "plant_spacing": 0.5, "trunk_diameter": 0.3,
          "extra_objects": [dict(x=o.x, y=o.y, length=o.length, width=o.width, radius=None,
                                 name=o.name) for o in world.extra_objects]}
    sc = _safe_scenario(wd, y, 12.0, {"traditional": {}, "improved": {},
                                      "improved_gt": {"perception": "ground_truth"}}, seed=1)
    bench = run_benchmark(sc, jobs=1, progress=False, planners=make_planners)
    classify.classify_failures(bench, planners=make_planners,
                               params=oracle.OracleParams(**CORRIDOR_ORACLE))
    f = bench.results["improved"][0].figures
    assert f["failure_class"] == "unavoidable" and f["unavoidable_floor"] == "static_floor"
    doc = report.write_all(bench, tmp_path, plots=False)
    s = doc["configs"]["improved"]["summary"]
    assert s["failure_classes"] == {"unavoidable:static_floor": 1}
    assert s["failures"] == [{"seed": 1, "outcome": "success", "cause": "floor:static",
                              "class": "unavoidable:static_floor"}]
    assert s["safety_floors"] == {"trunk_floor": 0.1, "static_floor": 0.1, "person_floor": 0.3,
                                  "approach_speed": 0.05}
    assert (s["no_safe_win"], s["no_safe_win_floors"]) == (1, {"static_floor": 1})
    assert s["winnable_safe_success_rate"] is None and s["winnable_safe_success_rate_n"] == 0
    text = (tmp_path / "report.md").read_text()
    assert "- improved: safe success over the 0 episodes that have a safe win: -; no safe win: 1 " \
           "(static_floor 1)" in text
    assert "- improved: unavoidable 1 (static_floor 1), perception 0, planner 0" in text
    assert "seed 1: success (floor:static), class unavoidable:static_floor" in text
    assert "- safety floors: trunk 0.1 m, unmapped static object 0.1 m, person 0.3 m" in text
    rows = [r for r in text.splitlines() if r.startswith("| ")]
    assert rows[1].startswith("| **safe success (no floor broken)** | % | 0.0 [")
    assert rows[2].startswith("| success | % | 100.0 [")


def test_the_replay_brakes_where_the_safety_layer_stopped_the_robot():
    # the loop brakes in a cycle the safety layer stopped, whatever the planner's mode said; the
    # replay reads those cycles from the layer's summary in the log
    log = SimpleNamespace(safety_layer={"t": np.array([0.0, 0.1, 0.2, 0.3]),
                                        "state": np.array(["pass", "stop", "slow", "stop"], dtype=object)})
    assert oracle._guard_stops(log, 0.1) == {1, 3}
    assert oracle._guard_stops(SimpleNamespace(), 0.1) == set()
    assert oracle._guard_stops(SimpleNamespace(safety_layer=None), 0.1) == set()
