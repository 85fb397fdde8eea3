"""One planner configuration shape: the ROS one (config/improved_astar.yaml under
ImprovedAStarPlanner, config/improved_dwa.yaml under ImprovedDWAPlanner, the tracker under
ImprovedDWAPlanner/tracker) in the simulator, the benchmark's scenario files and the standalone
navigation node; the former global / local / tracker shape still loads, with a warning."""
import copy
import pathlib
import subprocess
import sys

import numpy as np
import pytest
import yaml

from orchard_plugins import ImprovedAStar, ImprovedDWA, ObstacleTracker
from orchard_plugins.bench.scenario import ScenarioError
from orchard_plugins.bench.store import fingerprint
from orchard_plugins.planner_config import (LegacyShapeWarning, from_legacy_shape, planner_sections,
                                            split_planner_params)
from orchard_plugins.ros.nav_core import NavCore, costmap_spec_from_params
from orchard_plugins.sim import EpisodeConfig, OrchardSpec, OrchardWorld, run_episode
from orchard_plugins.sim.planners import DefaultPlanners
from test_bench_runner import short_scenario

ROOT = pathlib.Path(__file__).resolve().parents[2]
ASTAR, DWA = "ImprovedAStarPlanner", "ImprovedDWAPlanner"


def shipped(name):
    return yaml.safe_load((ROOT / "config" / name).read_text())


def scenario(configs):
    return short_scenario(configs=configs)


def values(params):
    """Every field of a core Params struct (nested structs as dicts, enums by name)."""
    out = {}
    for name in dir(params):
        v = getattr(params, name)
        if name.startswith("_") or callable(v):
            continue
        if isinstance(v, (bool, int, float, str)):
            out[name] = v
        elif hasattr(v, "name") and hasattr(v, "value"):
            out[name] = v.name
        else:
            out[name] = values(v)
    return out


def built(planners):
    """(A*, DWA, tracker) parameter values of DefaultPlanners or a NavCore."""
    if isinstance(planners, NavCore):
        return tuple(values(p.params) for p in (planners.astar, planners.dwa, planners.tracker))
    return tuple(values(p.params) for p in (planners.global_planner, planners.local_planner,
                                            planners.tracker))


def nav_core(astar, dwa):
    """The standalone node's planners from its ~ImprovedAStarPlanner/ and ~ImprovedDWAPlanner/."""
    return NavCore(np.zeros((40, 40), np.uint8), 0.05, (0.0, 0.0), costmap_spec_from_params({}, {}),
                   (0.3, 0.25), astar, dwa)


def test_the_shipped_yaml_files_pasted_into_a_scenario_build_the_plugins_planners():
    astar, dwa = shipped("improved_astar.yaml"), shipped("improved_dwa.yaml")
    sc = scenario({"traditional": {"preset": "traditional"}, "improved": {**astar, **dwa}})
    sim = built(DefaultPlanners(sc.configs["improved"].planner_params()))
    assert sim == built(nav_core(astar[ASTAR], dwa[DWA]))          # what the ROS loader builds
    assert sim == tuple(values(p.params) for p in (ImprovedAStar(), ImprovedDWA(), ObstacleTracker()))
    assert len(sim[0]) > 10 and len(sim[1]) > 50 and len(sim[2]) > 20

    # a value changed in each section reaches the same planner on both sides
    dwa2 = copy.deepcopy(dwa)
    dwa2[DWA]["target_vel_x"] = 0.25
    dwa2[DWA]["tracker"]["birth_hits"] = 4
    astar2 = {ASTAR: dict(astar[ASTAR], r_safe=0.5)}
    sc = scenario({"traditional": {"preset": "traditional"}, "improved": {**astar2, **dwa2}})
    sim = built(DefaultPlanners(sc.configs["improved"].planner_params()))
    assert sim == built(nav_core(astar2[ASTAR], dwa2[DWA]))
    assert (sim[0]["r_safe"], sim[1]["target_vel_x"], sim[2]["birth_hits"]) == (0.5, 0.25, 4)


def test_preset_shorthand_goes_to_both_planners_and_a_sections_own_preset_wins():
    sc = scenario({"traditional": {"preset": "traditional"},
                   "improved": {"preset": "traditional", ASTAR: {"preset": "improved"}}})
    trad = split_planner_params(sc.configs["traditional"].planner_params())
    assert (trad.astar_preset, trad.dwa_preset) == ("traditional", "traditional")
    mixed = split_planner_params(sc.configs["improved"].planner_params())
    assert (mixed.astar_preset, mixed.dwa_preset) == ("improved", "traditional")
    p = DefaultPlanners(sc.configs["improved"].planner_params())
    assert p.local_planner.preset == "traditional" and not p.tracker.params.use_restart


def test_the_documented_example_loads():
    text = (ROOT / "docs" / "benchmarks.md").read_text().split("### Configurations", 1)[1]
    example = yaml.safe_load(text.split("```yaml", 1)[1].split("```", 1)[0])["configs"]
    sc = scenario({"traditional": {"preset": "traditional"}, "improved": {}, **example})
    (name,) = example
    args = split_planner_params(sc.configs[name].planner_params())
    assert (args.astar["r_safe"], args.dwa["target_vel_x"], args.tracker["birth_hits"]) == (0.5, 0.25, 4)


def test_split_drops_the_ros_adapter_keys_and_reads_the_tracker_inside_the_dwa():
    args = split_planner_params({**shipped("improved_astar.yaml"), **shipped("improved_dwa.yaml")})
    assert args.astar_preset == args.dwa_preset == "improved"
    assert "publish_clearance" not in args.astar and "footprint_from_costmap" not in args.astar
    assert "odom_topic" not in args.dwa and "laser_topics" not in args.dwa and "tracker" not in args.dwa
    assert args.tracker["birth_hits"] == 3
    assert split_planner_params(None) == split_planner_params({})


@pytest.mark.parametrize("params, words", [
    ({"preset": "traditional"}, "a preset goes into a section"),
    ({"ImprovedDWAPlaner": {}}, "unknown section 'ImprovedDWAPlaner'"),
    ({"local": {}, DWA: {}}, "mixes the former sections"),
    ({DWA: 3}, "must be a mapping"),
    ({DWA: {"tracker": [1]}}, "must be a mapping"),
])
def test_a_misshapen_configuration_is_a_type_error(params, words):
    with pytest.raises(TypeError, match=words):
        split_planner_params(params)


# ------------------------------------------------------------------ the former shape
LEGACY = {"global": {"r_safe": 0.5}, "local": {"preset": "traditional", "target_vel_x": 0.25},
          "tracker": {"birth_hits": 4}}
CURRENT = {ASTAR: {"r_safe": 0.5}, DWA: {"preset": "traditional", "target_vel_x": 0.25,
                                         "tracker": {"birth_hits": 4}}}


def test_the_former_shape_is_converted_in_one_place_with_a_deprecation_warning():
    with pytest.warns(DeprecationWarning, match="'ImprovedAStarPlanner' \\(was 'global'\\), "
                                                "'ImprovedDWAPlanner' \\(was 'local'\\)") as caught:
        assert from_legacy_shape(copy.deepcopy(LEGACY)) == CURRENT
    assert "'ImprovedDWAPlanner' -> 'tracker' (was 'tracker')" in str(caught[0].message)
    assert issubclass(LegacyShapeWarning, DeprecationWarning)
    with pytest.warns(DeprecationWarning):
        assert planner_sections({"local": {}}) == {ASTAR: {}, DWA: {}}
    with pytest.warns(DeprecationWarning):
        legacy = built(DefaultPlanners(copy.deepcopy(LEGACY)))
    assert legacy == built(DefaultPlanners(CURRENT))


def _episode():
    world = OrchardSpec(rows=3, trees_per_row=5)
    w = OrchardWorld(world)
    y = w.alley_y(0)
    return EpisodeConfig(world=world, route=[(3.0, y, 0.0), (5.0, y, 0.0)],
                         reference_line=w.alley_centerline(0), time_limit_s=8.0)


def test_run_episode_takes_the_former_shape_with_a_warning_and_drives_the_same():
    with pytest.warns(DeprecationWarning, match="ImprovedDWAPlanner") as caught:
        old = run_episode(_episode(), 2, copy.deepcopy(LEGACY))
    assert caught[0].filename == __file__        # the warning points at the caller
    new = run_episode(_episode(), 2, CURRENT)
    assert (old.outcome, old.cause) == (new.outcome, new.cause)
    np.testing.assert_array_equal(old.pose_true, new.pose_true)
    np.testing.assert_array_equal(old.cmd, new.cmd)


def test_a_scenario_in_the_former_shape_loads_with_a_warning_and_keeps_its_fingerprint():
    old_configs = {"traditional": {"preset": "traditional", "local": {"target_vel_x": 0.2},
                                   "tracker": {"birth_hits": 4}},
                   "improved": {"global": {"r_safe": 0.5}}}
    with pytest.warns(DeprecationWarning, match=r"short.yaml: configs\.(traditional|improved): "):
        old = scenario(old_configs)
    new = scenario({"traditional": {"preset": "traditional",
                                    DWA: {"target_vel_x": 0.2, "tracker": {"birth_hits": 4}}},
                    "improved": {ASTAR: {"r_safe": 0.5}}})
    for name in ("traditional", "improved"):
        assert old.configs[name].planner_params() == new.configs[name].planner_params()
        assert fingerprint(old, name) == fingerprint(new, name)
    # the fingerprints episodes.jsonl files hold from before the shape changed: --resume of such
    # a folder reuses its episodes
    assert {c: fingerprint(new, c) for c in new.configs} == {"traditional": "42396706bb889c17",
                                                             "improved": "6ff5c00e75753d4b"}
    with pytest.raises(ScenarioError, match="the former section next to"):
        scenario({"traditional": {"global": {}, ASTAR: {}}, "improved": {}})


def test_a_planner_config_of_the_former_fields_is_refused():
    from orchard_plugins.bench.scenario import PlannerConfig

    with pytest.raises(TypeError, match="unknown planner section 'r_safe'"):
        PlannerConfig("c", None, {"r_safe": 0.5}, {"target_vel_x": 0.2})   # (name, preset, global, local)


def test_the_ros_adapter_keys_do_not_change_the_fingerprint():
    astar, dwa = shipped("improved_astar.yaml"), shipped("improved_dwa.yaml")
    plain = {ASTAR: {k: v for k, v in astar[ASTAR].items() if k not in ("publish_clearance",
                                                                         "footprint_from_costmap")}}
    sc = scenario({"traditional": {**astar, **dwa}, "improved": {**plain, **dwa}})
    assert fingerprint(sc, "traditional") == fingerprint(sc, "improved")


def test_the_command_line_shows_the_warning(tmp_path):
    data = yaml.safe_load((ROOT / "scenarios" / "s1_straight_alley.yaml").read_text())
    data["configs"]["improved"] = {"local": {"target_vel_x": 0.3}}
    path = tmp_path / "old.yaml"
    path.write_text(yaml.safe_dump(data))
    # sweep loads the file, then stops: a scenario has no sweep parameters
    run = subprocess.run([sys.executable, "-c", "import sys; from orchard_plugins.cli import main; "
                          "sys.exit(main())", "sweep", str(path), "--out", str(tmp_path / "o")],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2, run.stderr
    assert "LegacyShapeWarning" in run.stderr and "configs.improved" in run.stderr
    assert "'ImprovedDWAPlanner' (was 'local')" in run.stderr
