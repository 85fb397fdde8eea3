"""The planners' YAML files (config/improved_astar.yaml, improved_dwa.yaml) hold exactly the C++
defaults of the core's Params structs, and the C++ adapters read every field by that name."""
import math
import pathlib
import re

import pytest
import yaml

from orchard_plugins import _core

ROOT = pathlib.Path(__file__).resolve().parents[2]

#: Keys that belong to the ROS adapters, not to a core Params struct.
ASTAR_ADAPTER = {"preset", "publish_clearance", "footprint_from_costmap"}
DWA_ADAPTER = {"preset", "odom_topic", "laser_topics", "map_topic", "scan_timeout",
               "plan_retransform_distance", "plan_retransform_angle", "publish_markers", "tracker",
               "footprint_from_costmap"}


def fields(obj):
    return {n for n in dir(obj) if not n.startswith("_") and not callable(getattr(obj, n))}


def load(name, key):
    return yaml.safe_load((ROOT / "config" / name).read_text())[key]


def same(yaml_value, cpp_value):
    if hasattr(cpp_value, "name"):  # enums (heuristic) are written by name
        return yaml_value == cpp_value.name
    if isinstance(cpp_value, bool) or isinstance(yaml_value, bool):
        return type(yaml_value) is bool and yaml_value == cpp_value
    if isinstance(cpp_value, float):
        return isinstance(yaml_value, (int, float)) and math.isclose(yaml_value, cpp_value,
                                                                     rel_tol=0, abs_tol=1e-12)
    return yaml_value == cpp_value


@pytest.mark.parametrize("yaml_file,key,params,adapter", [
    ("improved_astar.yaml", "ImprovedAStarPlanner", _core.AStarParams, ASTAR_ADAPTER),
    ("improved_dwa.yaml", "ImprovedDWAPlanner", _core.DWAParams, DWA_ADAPTER),
])
def test_yaml_defaults_equal_cpp_defaults(yaml_file, key, params, adapter):
    cfg = load(yaml_file, key)
    cpp = params()
    names = fields(cpp) - {"smoother_params"}  # derived, not a parameter
    assert set(cfg) - adapter == names, "YAML keys and C++ fields differ"
    wrong = {n: (cfg[n], getattr(cpp, n)) for n in names if not same(cfg[n], getattr(cpp, n))}
    assert not wrong, f"YAML value != C++ default: {wrong}"
    assert cfg["preset"] == "improved"


def test_tracker_yaml_defaults_equal_cpp_defaults():
    cfg = load("improved_dwa.yaml", "ImprovedDWAPlanner")["tracker"]
    cpp = _core.ObstacleTrackerParams()
    assert set(cfg) == fields(cpp)
    wrong = {n: (cfg[n], getattr(cpp, n)) for n in cfg if not same(cfg[n], getattr(cpp, n))}
    assert not wrong


def test_same_comparison_can_fail():
    assert not same(0.5, 0.4)
    assert not same(1, True)
    assert not same("euclidean", _core.AStarParams().heuristic)


def _loaded_names(source, pattern):
    return set(re.findall(pattern, (ROOT / "src" / "ros" / source).read_text()))


def test_cpp_adapters_read_every_field():
    # ros_params.cpp: ORCHARD_LOAD(p, name); improved_astar_planner.cpp: loadParam(nh, "name", ...)
    dwa = _loaded_names("ros_params.cpp", r"ORCHARD_LOAD\(p, (\w+)\);")
    assert fields(_core.DWAParams()) | fields(_core.ObstacleTrackerParams()) == dwa
    astar = _loaded_names("improved_astar_planner.cpp", r'loadParam\(nh, "(\w+)"')
    astar |= _loaded_names("improved_astar_planner.cpp", r'nh\.param\("(heuristic)"')
    assert fields(_core.AStarParams()) - {"smoother_params"} == astar


def test_presets_in_yaml_are_known_to_the_core():
    for name in ("improved", "traditional"):
        _core.AStarParams.preset(name)
        _core.DWAParams.preset(name)
