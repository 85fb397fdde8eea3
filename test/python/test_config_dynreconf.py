"""cfg/ImprovedAStarPlanner.cfg and cfg/ImprovedDWAPlanner.cfg (dynamic_reconfigure) hold every
field of the core's AStarParams / DWAParams under its own name, with the C++ in-class default,
a range that contains it, and the plugins' C++ conversions name every field.

The .cfg files are run with a recording stand-in for dynamic_reconfigure's ParameterGenerator, so
this test needs no ROS package; the real generator runs in test_ros_catkin_build.py."""
import math
import pathlib
import re
import runpy
import sys
import types

import pytest

from orchard_plugins import _core

ROOT = pathlib.Path(__file__).resolve().parents[2]
CFG = ROOT / "cfg"


def fields(obj):
    return {n for n in dir(obj) if not n.startswith("_") and not callable(getattr(obj, n))}


class _Group:
    def __init__(self, gen, name):
        self.gen, self.name = gen, name

    def add(self, name, paramtype, level, description, default=None, min=None, max=None,
            edit_method=""):
        assert name not in self.gen.params, f"{name} added twice"
        self.gen.params[name] = dict(type=paramtype, default=default, min=min, max=max,
                                     edit_method=edit_method, group=self.name,
                                     description=description, level=level)

    def add_group(self, name, type="", state=True):
        return _Group(self.gen, name)


class _Recorder(_Group):
    """Records what a .cfg declares (the subset of ParameterGenerator the cfg files use)."""
    instances = []

    def __init__(self):
        super().__init__(self, "Default")
        self.params = {}
        self.generated = None
        _Recorder.instances.append(self)

    def const(self, name, type, value, descr):
        return dict(name=name, type=type, value=value)

    def enum(self, constants, description):
        return {"enum": constants}

    def generate(self, pkgname, nodename, name):
        self.generated = (pkgname, nodename, name)


def run_cfg(path, monkeypatch):
    module = types.ModuleType("dynamic_reconfigure.parameter_generator_catkin")
    module.ParameterGenerator = _Recorder
    for t in ("bool", "int", "double", "str"):
        setattr(module, f"{t}_t", t)
    package = types.ModuleType("dynamic_reconfigure")
    package.parameter_generator_catkin = module
    monkeypatch.setitem(sys.modules, "dynamic_reconfigure", package)
    monkeypatch.setitem(sys.modules, "dynamic_reconfigure.parameter_generator_catkin", module)
    _Recorder.instances.clear()
    runpy.run_path(str(path), run_name="__main__")
    assert len(_Recorder.instances) == 1
    return _Recorder.instances[0]


def same(cfg_value, cpp_value):
    if hasattr(cpp_value, "name"):  # enums (heuristic) are strings in the cfg, as in the YAML
        return cfg_value == cpp_value.name
    if isinstance(cpp_value, bool) or isinstance(cfg_value, bool):
        return type(cfg_value) is bool and cfg_value == cpp_value
    if isinstance(cpp_value, float):
        return isinstance(cfg_value, float) and math.isclose(cfg_value, cpp_value, rel_tol=0,
                                                             abs_tol=1e-12)
    return type(cfg_value) is int and cfg_value == cpp_value


def cfg_type(cpp_value):
    if hasattr(cpp_value, "name"):
        return "str"
    return {bool: "bool", int: "int", float: "double"}[type(cpp_value)]


CASES = [
    ("ImprovedAStarPlanner.cfg", "ImprovedAStarPlanner", _core.AStarParams, {"smoother_params"}),
    ("ImprovedDWAPlanner.cfg", "ImprovedDWAPlanner", _core.DWAParams, set()),
]


@pytest.mark.parametrize("cfg_file,name,params,derived", CASES)
def test_cfg_defaults_equal_cpp_defaults(cfg_file, name, params, derived, monkeypatch):
    gen = run_cfg(CFG / cfg_file, monkeypatch)
    assert gen.generated == ("orchard_plugins", "orchard_plugins", name)
    cpp = params()
    names = fields(cpp) - derived
    assert set(gen.params) == names, "cfg parameters and C++ fields differ"
    wrong_type = {n: (gen.params[n]["type"], cfg_type(getattr(cpp, n))) for n in names
                  if gen.params[n]["type"] != cfg_type(getattr(cpp, n))}
    assert not wrong_type
    wrong = {n: (gen.params[n]["default"], getattr(cpp, n)) for n in names
             if not same(gen.params[n]["default"], getattr(cpp, n))}
    assert not wrong, f"cfg default != C++ default: {wrong}"


@pytest.mark.parametrize("cfg_file,name,params,derived", CASES)
def test_cfg_ranges_contain_the_defaults(cfg_file, name, params, derived, monkeypatch):
    gen = run_cfg(CFG / cfg_file, monkeypatch)
    for n, p in gen.params.items():
        if p["type"] in ("bool", "str"):
            assert p["min"] is None and p["max"] is None, n
            continue
        assert p["min"] is not None and p["max"] is not None, f"{n}: no range"
        assert p["min"] <= p["default"] <= p["max"], n
        assert type(p["min"]) is type(p["max"]) is type(p["default"]), n
        assert p["description"].strip(), n


def test_cfg_heuristic_enum_is_what_the_adapter_parses(monkeypatch):
    gen = run_cfg(CFG / "ImprovedAStarPlanner.cfg", monkeypatch)
    values = [c["value"] for c in gen.params["heuristic"]["edit_method"]["enum"]]
    assert values == [h.name for h in (_core.Heuristic.octile, _core.Heuristic.euclidean,
                                       _core.Heuristic.zero)]
    src = (ROOT / "src" / "ros" / "ros_params.cpp").read_text()
    body = src[src.index("bool parseHeuristic("):src.index("const char* heuristicName(")]
    assert set(values) <= set(re.findall(r'name == "(\w+)"', body))


def test_cfg_values_pass_validate(monkeypatch):
    # The defaults the server starts from must be accepted by the callback's validate().
    for cfg_file, _, params, _derived in CASES:
        gen = run_cfg(CFG / cfg_file, monkeypatch)
        p = params()
        for n, spec in gen.params.items():
            value = spec["default"]
            if n == "heuristic":
                value = getattr(_core.Heuristic, value)
            setattr(p, n, value)
        assert p.validate() == "", cfg_file


def _macro_fields(source, macro):
    text = (ROOT / "src" / "ros" / source).read_text()
    m = re.search(r"#define " + macro + r"\(X\)((?:.*\\\n)*.*)", text)  # continued lines
    assert m, macro
    return set(re.findall(r"X\((\w+)\)", m.group(1)))


def test_cpp_config_conversions_name_every_field():
    astar = _macro_fields("ros_params.cpp", "ORCHARD_ASTAR_CONFIG_FIELDS") | {"heuristic"}
    assert astar == fields(_core.AStarParams()) - {"smoother_params"}
    dwa = _macro_fields("ros_params.cpp", "ORCHARD_DWA_CONFIG_FIELDS")
    assert dwa == fields(_core.DWAParams())


def test_recorder_and_comparison_can_fail(monkeypatch, tmp_path):
    bad = tmp_path / "Bad.cfg"
    bad.write_text("from dynamic_reconfigure.parameter_generator_catkin import *\n"
                   "gen = ParameterGenerator()\n"
                   "gen.add('r_safe', double_t, 0, 'x', 0.5, 0.0, 1.0)\n"
                   "gen.generate('orchard_plugins', 'orchard_plugins', 'Bad')\n")
    gen = run_cfg(bad, monkeypatch)
    assert not same(gen.params["r_safe"]["default"], _core.AStarParams().r_safe)
    assert not same(1, 1.0) and not same(1, True) and not same("zero", _core.Heuristic.octile)
