"""Scenario files: every shipped one loads; every kind of mistake gets one message naming the
file and the field path."""
import copy
import pathlib

import pytest
import yaml

from orchard_plugins.bench.scenario import ScenarioError, load_scenario, parse_scenario

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))
S3 = ROOT / "scenarios" / "s3_lateral_cut_in.yaml"


def test_every_bench_scenario_is_shipped():
    names = {p.stem.split("_")[0] for p in SCENARIOS}
    assert {"s1", "s2", "s3", "s4", "s5", "s6", "demo"} <= names


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_shipped_scenarios_load(path):
    sc = load_scenario(path)
    assert {"traditional", "improved"} <= set(sc.configs)
    assert sc.episodes >= 1 and sc.route.length() > 0
    assert sc.seeds(3) == [sc.seed, sc.seed + 1, sc.seed + 2]


def test_bench_scenarios_match_bench_md():
    s1 = load_scenario(ROOT / "scenarios/s1_straight_alley.yaml")
    assert s1.route.length() == pytest.approx(20.0) and s1.reference.kind == "alley"
    assert s1.obstacles == ()
    s2 = load_scenario(ROOT / "scenarios/s2_multi_point.yaml")
    assert len(s2.route.waypoints) == 4 and s2.reference.kind == "global_path"
    s3 = load_scenario(S3)
    (crosser,) = s3.obstacles
    assert crosser["kind"] == "crosser" and crosser["radius"] * 2 == pytest.approx(0.4)
    assert crosser["speed"] == pytest.approx(0.2) and crosser["meet_time"] == [2.0, 4.0]
    assert s3.episodes >= 400
    (walker,) = load_scenario(ROOT / "scenarios/s4_head_on.yaml").obstacles
    assert walker["kind"] == "walker" and walker["speed"] == [0.2, 0.5]
    (objects,) = load_scenario(ROOT / "scenarios/s5_unknown_objects.yaml").obstacles
    assert objects["count"] == [1, 3] and objects["radius"] == [0.1, 0.25]
    (tractor,) = load_scenario(ROOT / "scenarios/s6_blocked_alley.yaml").obstacles
    assert (tractor["length"], tractor["width"]) == (1.5, 1.2)


def test_planner_params_put_the_preset_into_both_planners():
    sc = load_scenario(S3)
    assert sc.configs["traditional"].planner_params() == {
        "ImprovedAStarPlanner": {"preset": "traditional"}, "ImprovedDWAPlanner": {"preset": "traditional"}}
    assert sc.configs["improved"].planner_params() == {"ImprovedAStarPlanner": {}, "ImprovedDWAPlanner": {}}



def test_a_configuration_switches_the_safety_layer_and_its_fingerprint_says_so():
    """`safety_layer: true` in a configuration turns the layer on for it alone, with the sim
    section's parameters; a configuration without the key keeps its former fingerprint."""
    from orchard_plugins.bench.sim_adapter import config_of
    from orchard_plugins.bench.store import fingerprint

    data = _base()
    data["sim"] = {"safety_layer": {"enabled": False, "stop_margin": 0.07}}
    data["configs"]["guarded"] = {"safety_layer": True}
    sc = parse_scenario(data, "s3.yaml")
    on, off = config_of(sc, "guarded").safety_layer, config_of(sc, "traditional").safety_layer
    assert on.enabled and on.params == {"stop_margin": 0.07}
    assert not off.enabled          # no key: the sim section's
    plain = parse_scenario(_base(), "s3.yaml")
    data = _base()
    data["configs"]["improved"] = {"safety_layer": False}
    data["configs"]["bare"] = {}
    other = parse_scenario(data, "s3.yaml")
    assert fingerprint(other, "improved") != fingerprint(plain, "improved")
    assert fingerprint(other, "bare") != fingerprint(other, "improved")
    data["configs"]["improved"] = {"safety_layer": "yes"}
    with pytest.raises(ScenarioError, match=r"configs\.improved\.safety_layer: expected true or false"):
        parse_scenario(data, "s3.yaml")

def _base():
    return yaml.safe_load(S3.read_text())


def _error(mutate, source="scenarios/s3.yaml"):
    data = _base()
    mutate(data)
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data, source)
    return str(info.value)


def _set(*path_and_value):
    *path, value = path_and_value

    def mutate(d):
        for key in path[:-1]:
            d = d[key]
        d[path[-1]] = value
    return mutate


def _drop(*path):
    def mutate(d):
        for key in path[:-1]:
            d = d[key]
        del d[path[-1]]
    return mutate


@pytest.mark.parametrize("mutate, message", [
    # wrong type
    (_set("obstacles", 0, "speed", "fast"),
     "scenarios/s3.yaml: obstacles[0].speed: expected a number or [low, high], got 'fast'"),
    (_set("episodes", "many"), "scenarios/s3.yaml: episodes: expected an integer, got 'many'"),
    (_set("episodes", 2.5), "scenarios/s3.yaml: episodes: expected an integer, got 2.5"),
    (_set("world", "row_spacing", "wide"),
     "scenarios/s3.yaml: world.row_spacing: expected a number, got 'wide'"),
    (_set("route", "start", [1, 2]),
     "scenarios/s3.yaml: route.start: expected [x, y, yaw], got a list"),
    (_set("route", "waypoints", 0, 1, "five"),
     "scenarios/s3.yaml: route.waypoints[0][1]: expected a number, got 'five'"),
    (_set("obstacles", {"kind": "crosser"}),
     "scenarios/s3.yaml: obstacles: expected a list, got a mapping"),
    (_set("configs", "improved", {"ImprovedDWAPlanner": {"weights": [1, 2]}}),
     "scenarios/s3.yaml: configs.improved.ImprovedDWAPlanner.weights: expected a number, boolean "
     "or string, got a list"),
    (_set("configs", "improved", {"ImprovedDWAPlanner": {"tracker": {"birth_hits": None}}}),
     "scenarios/s3.yaml: configs.improved.ImprovedDWAPlanner.tracker.birth_hits: expected a "
     "number, boolean or string, got nothing (null)"),
    (_set("configs", "improved", {"ImprovedDWAPlanner": {"tracker": 3}}),
     "scenarios/s3.yaml: configs.improved.ImprovedDWAPlanner.tracker: expected a mapping, got 3"),
    (_set("configs", "improved", {"local": {}, "ImprovedDWAPlanner": {}}),
     "scenarios/s3.yaml: configs.improved.local: the former section next to "
     "ImprovedAStarPlanner / ImprovedDWAPlanner: use only the latter"),
    (_set("world", "extra_objects", [{"x": 5.0, "radius": "big"}]),
     "scenarios/s3.yaml: world.extra_objects[0].radius: expected a number, got 'big'"),
    (_set("seed", True), "scenarios/s3.yaml: seed: expected an integer, got a boolean (True)"),
    (_set("nominal_speed", float("nan")),
     "scenarios/s3.yaml: nominal_speed: expected a finite number, got nan"),
    # planner configurations are judged by the planners themselves
    (_set("configs", "improved", {"ImprovedAStarPlanner": {"r_safee": 0.4}}),
     "scenarios/s3.yaml: configs.improved.ImprovedAStarPlanner: ImprovedAStar got an unknown "
     "parameter 'r_safee'"),
    (_set("configs", "improved", {"ImprovedDWAPlanner": {"tracker": {"birth_hitz": 3}}}),
     "scenarios/s3.yaml: configs.improved.ImprovedDWAPlanner.tracker: ObstacleTracker() got an "
     "unexpected keyword argument 'birth_hitz'"),
    (_set("configs", "improved", {"preset": "fancy"}),
     "scenarios/s3.yaml: configs.improved.preset: unknown preset 'fancy'"),
    # missing field
    (_drop("episodes"), "scenarios/s3.yaml: episodes: missing required field"),
    (_drop("route", "waypoints"), "scenarios/s3.yaml: route.waypoints: missing required field"),
    (_drop("obstacles", 0, "kind"), "scenarios/s3.yaml: obstacles[0].kind: missing required field"),
    (_drop("configs", "improved"),
     "scenarios/s3.yaml: configs: missing configuration 'improved'"),
    (_drop("world"), "scenarios/s3.yaml: world: missing required field"),
    # unknown key
    (_set("colour", "red"), "scenarios/s3.yaml: colour: unknown key"),
    (_set("obstacles", 0, "sped", 0.2), "scenarios/s3.yaml: obstacles[0].sped: unknown key"),
    (_set("world", "trees", 3), "scenarios/s3.yaml: world.trees: unknown key"),
    (_set("robot", {"max_speed": 0.4}), "scenarios/s3.yaml: robot.max_speed: unknown key"),
    (_set("sim", {"route": []}),
     "scenarios/s3.yaml: sim.route: set by the scenario's 'route' key instead"),
    (_set("obstacles", 0, "kind", "ufo"),
     "scenarios/s3.yaml: obstacles[0].kind: expected one of crosser, walker, stop_and_go, "
     "parked, got 'ufo'"),
    (_set("reference", "kind", "centre"),
     "scenarios/s3.yaml: reference.kind: expected one of alley, line, global_path, got 'centre'"),
    (_set("figures", ["success", "nonsense"]),
     "scenarios/s3.yaml: figures[0]: unknown figure 'success'"),
    (_set("goals", {"success_rate": "high"}),
     "scenarios/s3.yaml: goals.success_rate: expected a comparison such as '<= 0.05'"),
    # negative speeds and sizes, bad ranges
    (_set("obstacles", 0, "speed", -0.2),
     "scenarios/s3.yaml: obstacles[0].speed: must be >= 0, got -0.2"),
    (_set("obstacles", 0, "speed", [0.5, 0.2]),
     "scenarios/s3.yaml: obstacles[0].speed: range low 0.5 is above high 0.2"),
    (_set("obstacles", 0, "radius", [0.1, 0.2, 0.3]),
     "scenarios/s3.yaml: obstacles[0].radius: a range is [low, high], got 3 values"),
    (_set("robot", {"v_max": -0.5}), "scenarios/s3.yaml: robot.v_max: must be >= 0, got -0.5"),
    (_set("nominal_speed", -0.3), "scenarios/s3.yaml: nominal_speed: must be > 0, got -0.3"),
    (_set("episodes", 0), "scenarios/s3.yaml: episodes: must be >= 1, got 0"),
    (_set("world", "rows", 1), "scenarios/s3.yaml: world.rows: must be >= 2"),
    # impossible geometry
    (_set("route", "waypoints", [[5.0, 4.0, 0.0]]),
     "scenarios/s3.yaml: route.waypoints[0]: (5, 4) is inside the trunk at (5.00, 4.00)"),
    (_set("route", "waypoints", [[5.1, 4.2, 0.0]]),
     "scenarios/s3.yaml: route.waypoints[0]: (5.1, 4.2) is 0.15 m from the trunk at (5.00, 4.00); "
     "the robot needs 0.25 m"),
    (_set("route", "waypoints", [[50.0, 5.0]]),
     "scenarios/s3.yaml: route.waypoints[0]: (50, 5) is outside the world [0, 32] x [0, 10] m"),
    (_set("route", "start", [-1.0, 5.0, 0.0]),
     "scenarios/s3.yaml: route.start: (-1, 5) is outside the world"),
    (_set("route", "waypoints", [[4.0, 5.0]]),
     "scenarios/s3.yaml: route.waypoints[0]: coincides with the previous point of the route"),
    (_set("obstacles", 0, "alley", 7),
     "scenarios/s3.yaml: obstacles[0].alley: alley 7 does not exist (the world has alleys 0..2)"),
    (_set("obstacles", 0, "x", [8.0, 50.0]),
     "scenarios/s3.yaml: obstacles[0].x[1]: 50 m is outside the world [0, 32] m"),
    (_set("reference", "alley", 3),
     "scenarios/s3.yaml: reference.alley: alley 3 does not exist"),
    (_set("reference", {"kind": "line", "points": [[0, 5], [40, 5]]}),
     "scenarios/s3.yaml: reference.points[1]: (40, 5) is outside the world"),
])
def test_bad_scenarios_name_the_field(mutate, message):
    assert _error(mutate).startswith(message)


def test_error_is_a_value_error_with_its_parts():
    data = _base()
    data["obstacles"][0]["speed"] = "fast"
    with pytest.raises(ValueError) as info:
        parse_scenario(data, "x.yaml")
    assert info.value.source == "x.yaml" and info.value.path == "obstacles[0].speed"


def test_file_level_errors(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("episodes: [1, 2\n")
    with pytest.raises(ScenarioError, match=r"bad.yaml: not valid YAML at line 2"):
        load_scenario(bad)
    empty = tmp_path / "empty.yaml"
    empty.write_text("# nothing\n")
    with pytest.raises(ScenarioError, match="empty.yaml: the file is empty"):
        load_scenario(empty)
    with pytest.raises(ScenarioError, match="missing.yaml: cannot read the file"):
        load_scenario(tmp_path / "missing.yaml")
    top = tmp_path / "list.yaml"
    top.write_text("- 1\n- 2\n")
    with pytest.raises(ScenarioError, match="list.yaml: expected a mapping, got a list"):
        load_scenario(top)


def test_a_valid_variation_loads_and_keeps_defaults():
    data = _base()
    data.pop("nominal_speed")
    data.pop("name")
    data["obstacles"][0]["speed"] = [0.1, 0.3]
    data["robot"] = {"v_max": 0.4}
    sc = parse_scenario(copy.deepcopy(data), "v.yaml")
    assert sc.nominal_speed == 0.3 and sc.time_limit_factor == 3.0
    assert sc.goal_tolerance_xy == 0.2 and sc.goal_tolerance_yaw == 0.3
    assert sc.obstacles[0]["speed"] == [0.1, 0.3] and sc.robot == {"v_max": 0.4}
    assert sc.time_limit() == pytest.approx(3 * 20.0 / 0.3)
    assert sc.name == "v"  # from the file name when the file gives none
    data["name"] = "named"
    assert parse_scenario(data, "v.yaml").name == "named"


def test_docs_list_every_key_and_figure():
    import dataclasses

    from orchard_plugins import sim
    from orchard_plugins.bench.metrics import FIGURES

    doc = (ROOT / "docs" / "benchmarks.md").read_text()
    for cls in (sim.OrchardSpec, sim.ObstacleSpec, sim.RobotSpec, sim.LidarSpec, sim.CostmapSpec,
                sim.StaticObject):
        for f in dataclasses.fields(cls):
            assert f"| `{f.name}` |" in doc, f"{cls.__name__}.{f.name} is not in the docs"
    for f in dataclasses.fields(sim.EpisodeConfig):
        assert f"`{f.name}`" in doc or f.name in (
            "world", "robot", "lidar", "costmap", "obstacles", "route", "reference_line",
            "time_limit_factor", "nominal_speed", "goal_xy_tolerance", "goal_yaw_tolerance")
    for fig in FIGURES:
        assert f"`{fig}`" in doc
    for key in ("name", "description", "episodes", "seed", "nominal_speed", "time_limit_factor",
                "goal_tolerance_xy", "goal_tolerance_yaw", "world", "route", "reference",
                "obstacles", "configs", "figures", "goals"):
        assert f"| `{key}` |" in doc


@pytest.mark.parametrize("path", sorted((ROOT / "scenarios" / "mixes").glob("*.yaml")), ids=lambda p: p.stem)
def test_the_mixes_beyond_the_benchmark_load(path):
    """scenarios/mixes/: obstacle mixes the planners are also run on (docs/benchmarks.md)."""
    sc = load_scenario(path)
    assert {"traditional", "improved", "improved_gt"} <= set(sc.configs)
    assert sc.obstacles and sc.route.length() > 0
