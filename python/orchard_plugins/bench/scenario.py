"""Benchmark scenarios: the YAML schema, the loader and its validation.

A scenario is data (``scenarios/*.yaml``): the orchard, the robot and sensor overrides, the route,
the reference line the lateral deviation is measured against, the moving and unknown obstacles
(with the distributions they are drawn from), the episode count and first seed, and the planner
configurations to compare. Every key, its default and its unit is listed in docs/benchmarks.md.

Loading never half-succeeds: the first problem raises :class:`ScenarioError` whose message names
the file and the field path, e.g. ``scenarios/s3.yaml: obstacles[0].speed: expected a number, got
'fast'``. Geometry (a waypoint inside a trunk or outside the world) is checked against the
simulator's orchard by :func:`check_geometry`, which :func:`load_scenario` calls when the
simulator is importable.

Obstacles, the world, the robot and the sensor sections are checked field by field against the
simulator's own parameter dataclasses (``OrchardSpec``, ``ObstacleSpec``, ...), so a key the
simulator does not know is an error here, with its path. Values may be ranges ``[low, high]``
wherever the simulator draws them per episode; the simulator draws them from the episode's seed,
never from the planner configuration, so every configuration meets the same obstacles.
"""
from __future__ import annotations

import math
import pathlib
import re
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import yaml

from ..textio import NotUtf8Error, read_utf8

__all__ = [
    "ScenarioError",
    "PlannerConfig",
    "Route",
    "Reference",
    "Scenario",
    "load_scenario",
    "parse_scenario",
    "check_fields",
    "check_geometry",
    "seeds_of",
    "REFERENCE_KINDS",
    "REQUIRED_CONFIGS",
]

#: What the lateral deviation is measured against (see :class:`Reference`).
REFERENCE_KINDS = ("alley", "line", "global_path")
#: Configuration names every scenario must define (docs/benchmark_definition.md compares these two).
REQUIRED_CONFIGS = ("traditional", "improved")
#: A goal is a comparison with a number: ``"<= 0.05"``, ``">= 0.995"``.
GOAL_PATTERN = re.compile(r"^\s*(<=|>=|<|>)\s*([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*$")
#: Goal figures derived from two configurations: 1 - improved / traditional oscillations.
GOAL_ONLY_FIGURES = ("oscillation_reduction",)
#: Robot footprint half-width (m) used by the "impossible geometry" checks when the scenario's
#: robot section does not give a footprint: the benchmark definition's reference robot is 0.50 m wide.
DEFAULT_HALF_WIDTH = 0.25


class ScenarioError(ValueError):
    """A scenario file is malformed; the message is ``SOURCE: FIELD.PATH: what is wrong``."""

    def __init__(self, source: str, path: str, message: str):
        self.source = source
        self.path = path
        self.problem = message
        super().__init__(f"{source}: {path}: {message}" if path else f"{source}: {message}")


# --------------------------------------------------------------------------------------------
# A small checked reader over one YAML mapping: typed getters, defaults, unknown-key rejection.
# --------------------------------------------------------------------------------------------
_REQUIRED = object()


def _describe(value: Any) -> str:
    if isinstance(value, str):
        return repr(value)
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"a boolean ({value})"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    return repr(value)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


class _Section:
    """A mapping being read; remembers which keys were used so the rest can be rejected."""

    def __init__(self, data: Any, path: str, source: str):
        self.source = source
        self.path = path
        if not isinstance(data, dict):
            self.fail("", f"expected a mapping, got {_describe(data)}")
        for key in data:
            if not isinstance(key, str):
                self.fail("", f"keys must be strings, got {_describe(key)}")
        self.data = data
        self.used: set = set()

    def at(self, key: str) -> str:
        if key.startswith("["):
            return f"{self.path}{key}"
        return f"{self.path}.{key}" if self.path else key

    def fail(self, key: str, message: str):
        raise ScenarioError(self.source, self.at(key) if key else self.path, message)

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = _REQUIRED) -> Any:
        self.used.add(key)
        if key not in self.data:
            if default is _REQUIRED:
                self.fail(key, "missing required field")
            return default
        return self.data[key]

    def number(self, key: str, default: Any = _REQUIRED, *, minimum: Optional[float] = None,
               maximum: Optional[float] = None, positive: bool = False, integer: bool = False):
        value = self.raw(key, default)
        if value is default and default is not _REQUIRED:
            return value
        return _check_number(value, self.source, self.at(key), minimum=minimum, maximum=maximum,
                             positive=positive, integer=integer)

    def string(self, key: str, default: Any = _REQUIRED, choices: Optional[Sequence[str]] = None):
        value = self.raw(key, default)
        if value is default and default is not _REQUIRED:
            return value
        if not isinstance(value, str):
            self.fail(key, f"expected a string, got {_describe(value)}")
        if choices is not None and value not in choices:
            self.fail(key, f"expected one of {', '.join(choices)}, got {value!r}")
        return value

    def boolean(self, key: str, default: Any = _REQUIRED) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            self.fail(key, f"expected true or false, got {_describe(value)}")
        return value

    def mapping(self, key: str, default: Any = _REQUIRED) -> Dict[str, Any]:
        value = self.raw(key, default)
        if value is None:
            value = {}
        if not isinstance(value, dict):
            self.fail(key, f"expected a mapping, got {_describe(value)}")
        for name in value:
            if not isinstance(name, str):
                self.fail(key, f"keys must be strings, got {_describe(name)}")
        return dict(value)

    def section(self, key: str, default: Any = _REQUIRED) -> "_Section":
        return _Section(self.mapping(key, default), self.at(key), self.source)

    def point(self, key: str, default: Any = _REQUIRED, size: Tuple[int, ...] = (2,)):
        value = self.raw(key, default)
        if value is default and default is not _REQUIRED:
            return value
        return _check_point(value, self.source, self.at(key), size)

    def finish(self):
        unknown = [k for k in self.data if k not in self.used]
        if unknown:
            known = ", ".join(sorted(self.used))
            self.fail(unknown[0], f"unknown key (known keys here: {known})")


def _check_number(value, source, path, *, minimum=None, maximum=None, positive=False,
                  integer=False):
    what = "an integer" if integer else "a number"
    if not _is_number(value):
        raise ScenarioError(source, path, f"expected {what}, got {_describe(value)}")
    if integer and not float(value).is_integer():
        raise ScenarioError(source, path, f"expected {what}, got {value!r}")
    if not math.isfinite(value):
        raise ScenarioError(source, path, f"expected a finite number, got {value!r}")
    if positive and value <= 0:
        raise ScenarioError(source, path, f"must be > 0, got {value!r}")
    if minimum is not None and value < minimum:
        raise ScenarioError(source, path, f"must be >= {minimum:g}, got {value!r}")
    if maximum is not None and value > maximum:
        raise ScenarioError(source, path, f"must be <= {maximum:g}, got {value!r}")
    return int(value) if integer else float(value)


def _check_point(value, source, path, sizes=(2,)):
    if not isinstance(value, (list, tuple)) or len(value) not in sizes:
        want = " or ".join({2: "[x, y]", 3: "[x, y, yaw]"}[n] for n in sizes)
        raise ScenarioError(source, path, f"expected {want}, got {_describe(value)}")
    return tuple(_check_number(v, source, f"{path}[{i}]") for i, v in enumerate(value))


# --------------------------------------------------------------------------------------------
# Sections checked against the simulator's parameter dataclasses (OrchardSpec, ObstacleSpec, ...)
# --------------------------------------------------------------------------------------------
#: Numeric fields of simulator dataclasses that may be negative (positions, angles, sides);
#: every other numeric field (speeds, sizes, times, counts, spacings) must be >= 0.
SIGNED_FIELDS = frozenset({"x", "y", "yaw", "lateral", "heading", "side", "x_min", "x_max",
                           "v_min", "theta", "origin_x", "origin_y"})
#: Range fields that may be null although their default is not (the simulator reads null as
#: "not used": ``meet_time: null`` releases the obstacle at ``start_time`` instead).
NULLABLE_FIELDS = frozenset({"meet_time"})


def _check_range(value, source, path, *, signed, nullable):
    """A simulator "Range": a number, [lo, hi] (drawn uniformly per episode), or null."""
    if value is None:
        if nullable:
            return None
        raise ScenarioError(source, path, "expected a number or [low, high], got nothing (null)")
    minimum = None if signed else 0.0
    if isinstance(value, (list, tuple)):
        if len(value) != 2:
            raise ScenarioError(source, path, f"a range is [low, high], got {len(value)} values")
        lo, hi = (_check_number(v, source, f"{path}[{i}]", minimum=minimum)
                  for i, v in enumerate(value))
        if lo > hi:
            raise ScenarioError(source, path, f"range low {lo:g} is above high {hi:g}")
        return [lo, hi]
    if not _is_number(value):
        raise ScenarioError(source, path, f"expected a number or [low, high], got "
                                          f"{_describe(value)}")
    return _check_number(value, source, path, minimum=minimum)


def check_fields(data: Any, cls, source: str, path: str) -> Dict[str, Any]:
    """Check a mapping against the fields of a simulator dataclass ``cls`` and return it.

    Unknown keys, wrong types (from the field annotations: ``int``, ``float``,
    ``Optional[float]``, ``str``, ``bool``, ``Range`` = number or [low, high], ``List[X]`` of
    nested dataclasses) and negative sizes/speeds/times raise :class:`ScenarioError` naming the
    field path. Finally ``cls.validate()`` runs and its ValueError is reported at ``path``.
    """
    import dataclasses

    sec = _Section(data, path, source)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    defaults = cls()
    out: Dict[str, Any] = {}
    for key, value in sec.data.items():
        if key not in fields:
            sec.fail(key, f"unknown key (known keys here: {', '.join(sorted(fields))})")
        ann = str(fields[key].type).replace("typing.", "").replace(" ", "")
        default = getattr(defaults, key)
        where = sec.at(key)
        signed = key in SIGNED_FIELDS
        if ann == "bool":
            if not isinstance(value, bool):
                sec.fail(key, f"expected true or false, got {_describe(value)}")
        elif ann == "int":
            value = _check_number(value, source, where, integer=True,
                                  minimum=None if signed else 0)
        elif ann in ("float", "Optional[float]"):
            if value is None and (ann != "float" or default is None):
                pass
            else:
                value = _check_number(value, source, where, minimum=None if signed else 0.0)
        elif ann == "Range":
            value = _check_range(value, source, where, signed=signed,
                                 nullable=default is None or key in NULLABLE_FIELDS)
        elif ann == "str":
            if not isinstance(value, str):
                sec.fail(key, f"expected a string, got {_describe(value)}")
        elif ann.startswith("List[") and ann[5:-1] in _nested_types(cls):
            if not isinstance(value, list):
                sec.fail(key, f"expected a list, got {_describe(value)}")
            inner = _nested_types(cls)[ann[5:-1]]
            value = [check_fields(v, inner, source, f"{where}[{i}]") for i, v in
                     enumerate(value)]
        out[key] = value
    try:
        _build(cls, out).validate()
    except (TypeError, ValueError) as exc:
        # "OrchardSpec.rows must be >= 2 (...)" -> "world.rows: must be >= 2 (...)"
        message = str(exc)
        match = re.match(r"^\w+\.(\w+) (.*)$", message, re.S)
        if match and match.group(1) in fields:
            raise ScenarioError(source, sec.at(match.group(1)), match.group(2)) from None
        raise ScenarioError(source, path, message) from None
    return out


def _nested_types(cls) -> Dict[str, Any]:
    import sys

    module = sys.modules.get(cls.__module__)
    return {name: obj for name, obj in vars(module).items() if isinstance(obj, type)}


def _build(cls, values: Dict[str, Any]):
    """An instance of ``cls`` from checked values (nested dataclass lists built too)."""
    if hasattr(cls, "from_dict"):
        try:
            return cls.from_dict(dict(values))
        except TypeError:
            pass
    return cls(**values)


# --------------------------------------------------------------------------------------------
# The scenario's parts.
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Route:
    """Start pose and waypoints (world frame, m and rad); the last waypoint is the goal."""

    start: Tuple[float, float, float]
    waypoints: Tuple[Tuple[float, ...], ...]

    def poses(self) -> List[Tuple[float, float, float]]:
        """Every waypoint as a pose; a missing yaw is the heading of the segment into it."""
        out = []
        prev = self.start
        for wp in self.waypoints:
            if len(wp) == 3:
                pose = wp
            else:
                pose = (wp[0], wp[1], math.atan2(wp[1] - prev[1], wp[0] - prev[0]))
            out.append(tuple(float(v) for v in pose))
            prev = wp
        return out

    def goal(self) -> Tuple[float, float, float]:
        """The goal pose; its yaw is the last segment's heading when the file gives none."""
        return self.poses()[-1]

    def polyline(self) -> np.ndarray:
        """(N, 2) start and waypoints."""
        return np.array([self.start[:2]] + [w[:2] for w in self.waypoints], dtype=float)

    def length(self) -> float:
        """Length of the straight polyline start -> waypoints (m): the nominal travel distance."""
        return float(np.hypot(*np.diff(self.polyline(), axis=0).T).sum())


@dataclass(frozen=True)
class Reference:
    """What lateral deviation is measured against.

    ``alley``: the centre line of alley ``alley`` (S1, S3); ``line``: the polyline ``points``;
    ``global_path``: the current global path (S2, S4-S6).
    """

    kind: str
    alley: Optional[int] = None
    points: Tuple[Tuple[float, float], ...] = ()


@dataclass(frozen=True)
class PlannerConfig:
    """A named planner parameter set: optional preset plus global, local and tracker overrides."""

    name: str
    preset: Optional[str]
    global_params: Dict[str, Any]
    local_params: Dict[str, Any]
    tracker_params: Dict[str, Any] = field(default_factory=dict)
    perception: Optional[str] = None   #: "sensor" | "ground_truth" (None: the sim section's)

    def planner_params(self) -> Dict[str, Any]:
        """The ``planner_params`` argument of ``run_episode``: ``{"global": {...}, "local":
        {...}, "tracker": {...}}``; a preset goes into both planners' sections (``ImprovedAStar(
        preset=...)``, ``ImprovedDWA(preset=...)``), the overrides on top of it."""
        g, lo = dict(self.global_params), dict(self.local_params)
        if self.preset is not None:
            g, lo = {"preset": self.preset, **g}, {"preset": self.preset, **lo}
        return {"global": g, "local": lo, "tracker": dict(self.tracker_params)}


@dataclass(frozen=True)
class Scenario:
    """A loaded and checked scenario file."""

    name: str
    description: str
    source: str
    episodes: int
    seed: int
    nominal_speed: float
    time_limit_factor: float
    goal_tolerance_xy: float
    goal_tolerance_yaw: float
    world: Dict[str, Any]
    robot: Dict[str, Any]
    sensor: Dict[str, Any]
    costmap: Dict[str, Any]
    sim: Dict[str, Any]
    route: Route
    reference: Reference
    obstacles: Tuple[Dict[str, Any], ...]
    configs: Dict[str, PlannerConfig]
    figures: Tuple[str, ...] = field(default=())
    goals: Dict[str, str] = field(default_factory=dict)

    def seeds(self, episodes: Optional[int] = None) -> List[int]:
        """The seed list ``seed .. seed + episodes - 1`` (the same for every configuration)."""
        return seeds_of(self.seed, self.episodes if episodes is None else episodes)

    def nominal_time(self) -> float:
        """Route length over the nominal speed (s); the time limit is ``time_limit_factor`` x."""
        return self.route.length() / self.nominal_speed

    def time_limit(self) -> float:
        return self.time_limit_factor * self.nominal_time()


def seeds_of(first: int, episodes: int) -> List[int]:
    return list(range(int(first), int(first) + int(episodes)))


# --------------------------------------------------------------------------------------------
# Parsing.
# --------------------------------------------------------------------------------------------
def _parse_line(value, source, path, minimum_points=2):
    if not isinstance(value, list) or len(value) < minimum_points:
        raise ScenarioError(source, path, f"expected a list of at least {minimum_points} [x, y] "
                                          f"points, got {_describe(value)}")
    pts = tuple(_check_point(p, source, f"{path}[{i}]", (2,)) for i, p in enumerate(value))
    for i in range(1, len(pts)):
        if pts[i] == pts[i - 1]:
            raise ScenarioError(source, f"{path}[{i}]", "repeats the previous point")
    return pts


def _parse_route(sec: _Section) -> Route:
    start = sec.point("start", size=(3,))
    raw = sec.raw("waypoints")
    if not isinstance(raw, list) or not raw:
        sec.fail("waypoints", f"expected a non-empty list of [x, y] or [x, y, yaw], got "
                              f"{_describe(raw)}")
    wps = tuple(_check_point(p, sec.source, sec.at(f"waypoints[{i}]"), (2, 3))
                for i, p in enumerate(raw))
    prev = start[:2]
    for i, wp in enumerate(wps):
        if math.hypot(wp[0] - prev[0], wp[1] - prev[1]) < 1e-6:
            sec.fail(f"waypoints[{i}]", "coincides with the previous point of the route")
        prev = wp[:2]
    sec.finish()
    return Route(start, wps)


def _parse_reference(sec: _Section) -> Reference:
    kind = sec.string("kind", choices=REFERENCE_KINDS)
    alley, pts = None, ()
    if kind == "alley":
        alley = sec.number("alley", integer=True, minimum=0)
    elif kind == "line":
        pts = _parse_line(sec.raw("points"), sec.source, sec.at("points"))
    sec.finish()
    return Reference(kind, alley, pts)


def _parse_config(name: str, sec: _Section) -> PlannerConfig:
    preset = sec.string("preset", None)
    g = sec.mapping("global", {})
    lo = sec.mapping("local", {})
    tr = sec.mapping("tracker", {})
    perception = sec.string("perception", None, choices=("sensor", "ground_truth"))
    for part, params in (("global", g), ("local", lo), ("tracker", tr)):
        for key, value in params.items():
            if isinstance(value, (dict, list)) or value is None:
                sec.fail(f"{part}.{key}", f"expected a number, boolean or string, got "
                                          f"{_describe(value)}")
            if isinstance(value, float) and not math.isfinite(value):
                sec.fail(f"{part}.{key}", f"expected a finite number, got {value!r}")
    sec.finish()
    return PlannerConfig(name, preset, g, lo, tr, perception)


def parse_scenario(data: Any, source: str = "<scenario>", *, geometry: bool = True) -> Scenario:
    """Check a scenario mapping (as read from YAML) and build a :class:`Scenario`.

    Raises :class:`ScenarioError` naming ``source`` and the field path at the first problem.
    With ``geometry`` (default) the route and obstacles are also checked against the orchard the
    simulator builds from ``world`` (:func:`check_geometry`).
    """
    from . import sim_adapter
    from .metrics import FIGURES

    top = _Section(data, "", source)
    stem = pathlib.Path(source).stem
    name = plain_name(top, "name", stem)
    description = top.string("description", "")
    episodes = top.number("episodes", integer=True, minimum=1)
    seed = top.number("seed", integer=True, minimum=0)
    nominal_speed = top.number("nominal_speed", 0.3, positive=True)
    time_limit_factor = top.number("time_limit_factor", 3.0, positive=True)
    goal_xy = top.number("goal_tolerance_xy", 0.2, positive=True)
    goal_yaw = top.number("goal_tolerance_yaw", 0.3, positive=True)
    targets = sim_adapter.section_targets()
    sections = {}
    for key in ("world", "robot", "sensor", "costmap", "sim"):
        raw = top.mapping(key, _REQUIRED if key == "world" else {})
        if key == "sim":
            for name in raw:
                if name in sim_adapter.SCENARIO_KEYS:
                    top.fail(f"sim.{name}", f"set by the scenario's "
                                            f"'{sim_adapter.SCENARIO_KEYS[name]}' key instead")
        cls = targets.get(key)
        sections[key] = check_fields(raw, cls, source, key) if cls is not None else raw
    route = _parse_route(top.section("route"))
    reference = _parse_reference(top.section("reference"))
    raw_obs = top.raw("obstacles", [])
    if raw_obs is None:
        raw_obs = []
    if not isinstance(raw_obs, list):
        top.fail("obstacles", f"expected a list, got {_describe(raw_obs)}")
    obs_cls = targets.get("obstacle")
    obstacles = []
    for i, o in enumerate(raw_obs):
        path = f"obstacles[{i}]"
        if obs_cls is None:
            obstacles.append(dict(_Section(o, path, source).data))
            continue
        kind = _Section(o, path, source).data.get("kind")
        kinds = sim_adapter.obstacle_kinds()
        if kind is None:
            raise ScenarioError(source, f"{path}.kind", "missing required field")
        if kind not in kinds:
            raise ScenarioError(source, f"{path}.kind", f"expected one of {', '.join(kinds)}, "
                                                        f"got {_describe(kind)}")
        obstacles.append(check_fields(o, obs_cls, source, path))
    cfg_sec = top.section("configs")
    configs = {}
    for cname in list(cfg_sec.data):
        configs[cname] = _parse_config(cname, cfg_sec.section(cname))
        problem = sim_adapter.check_planner_config(configs[cname].planner_params())
        if problem is not None:
            section, message = problem
            where = "preset" if configs[cname].preset is not None and "preset" in message \
                else section
            cfg_sec.fail(f"{cname}.{where}", message)
    for need in REQUIRED_CONFIGS:
        if need not in configs:
            top.fail("configs", f"missing configuration '{need}' (every scenario compares "
                                f"{' and '.join(REQUIRED_CONFIGS)})")
    raw_fig = top.raw("figures", [])
    if not isinstance(raw_fig, list) or not all(isinstance(f, str) for f in raw_fig):
        top.fail("figures", f"expected a list of figure names, got {_describe(raw_fig)}")
    for i, fig in enumerate(raw_fig):
        if fig not in FIGURES:
            top.fail(f"figures[{i}]", f"unknown figure {fig!r} (known: {', '.join(FIGURES)})")
    goals = top.mapping("goals", {})
    for fig, text in goals.items():
        if fig not in FIGURES and fig not in GOAL_ONLY_FIGURES:
            top.fail(f"goals.{fig}", f"unknown figure (known: "
                                     f"{', '.join(FIGURES + GOAL_ONLY_FIGURES)})")
        if not isinstance(text, str) or not GOAL_PATTERN.match(text):
            top.fail(f"goals.{fig}", f"expected a comparison such as '<= 0.05', got "
                                     f"{_describe(text)}")
    top.finish()
    scenario = Scenario(name, description, source, episodes, seed, nominal_speed,
                        time_limit_factor, goal_xy, goal_yaw, sections["world"],
                        sections["robot"], sections["sensor"], sections["costmap"],
                        sections["sim"], route, reference, tuple(obstacles), configs,
                        tuple(raw_fig), goals)
    if geometry:
        check_geometry(scenario, **sim_adapter.world_geometry(scenario))
    return scenario


def plain_name(sec: "_Section", key: str, default: str) -> str:
    """A ``name`` field that is used as a folder name under reports/: a plain file name (no
    path separator, no ``..``, not absolute, not empty)."""
    value = sec.string(key, default)
    if (not value.strip() or "/" in value or "\\" in value or "\0" in value or ".." in value
            or pathlib.PurePath(value).is_absolute() or value.startswith("~")):
        sec.fail(key, f"expected a plain file name (it names the output folder reports/<name>), "
                      f"got {value!r}")
    return value


def read_yaml(path) -> Any:
    """The YAML document of ``path``; a file that cannot be read, is not UTF-8, is not YAML or
    is empty raises :class:`ScenarioError` naming it."""
    path = pathlib.Path(path)
    source = str(path)
    try:
        text = read_utf8(path)
    except OSError as exc:
        raise ScenarioError(source, "", f"cannot read the file ({exc.strerror})") from None
    except NotUtf8Error as exc:
        raise ScenarioError(source, "", str(exc)) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ScenarioError(source, "", f"not valid YAML{where}: "
                                        f"{getattr(exc, 'problem', exc)}") from None
    if data is None:
        raise ScenarioError(source, "", "the file is empty")
    return data


def load_scenario(path, *, geometry: bool = True) -> Scenario:
    """Read and check a scenario YAML file (see :func:`parse_scenario`)."""
    return parse_scenario(read_yaml(path), str(pathlib.Path(path)), geometry=geometry)


# --------------------------------------------------------------------------------------------
# Geometry.
# --------------------------------------------------------------------------------------------
def check_geometry(scenario: Scenario, *, trunks: np.ndarray,
                   bounds: Tuple[float, float, float, float], n_alleys: int,
                   half_width: float = DEFAULT_HALF_WIDTH) -> None:
    """Reject impossible geometry.

    Route points must lie inside the world and where the robot can stand: at least its footprint
    half-width ``half_width`` (m) from every trunk surface; line references inside the world;
    alley indices (reference and obstacles) below ``n_alleys``; obstacle along-alley positions
    inside the world. ``trunks`` is (N, 3) trunk centre x, y and radius (m), ``bounds`` is
    ``(xmin, ymin, xmax, ymax)`` (m).
    """
    src = scenario.source
    trunks = np.asarray(trunks, dtype=float).reshape(-1, 3)
    xmin, ymin, xmax, ymax = bounds

    def inside(p, path):
        if not (xmin <= p[0] <= xmax and ymin <= p[1] <= ymax):
            raise ScenarioError(src, path, f"({p[0]:g}, {p[1]:g}) is outside the world "
                                           f"[{xmin:g}, {xmax:g}] x [{ymin:g}, {ymax:g}] m")

    def clear(p, path, keep):
        if len(trunks) == 0:
            return
        d = np.hypot(trunks[:, 0] - p[0], trunks[:, 1] - p[1]) - trunks[:, 2]
        i = int(np.argmin(d))
        if d[i] < keep:
            where = "inside" if d[i] < 0 else f"{d[i]:.2f} m from"
            raise ScenarioError(src, path, f"({p[0]:g}, {p[1]:g}) is {where} the trunk at "
                                           f"({trunks[i, 0]:.2f}, {trunks[i, 1]:.2f}); the "
                                           f"robot needs {keep:.2f} m")

    def alley_ok(k, path):
        if not 0 <= k < n_alleys:
            raise ScenarioError(src, path, f"alley {k} does not exist (the world has alleys "
                                           f"0..{n_alleys - 1})")

    route = scenario.route
    inside(route.start, "route.start")
    clear(route.start, "route.start", half_width)
    for i, wp in enumerate(route.waypoints):
        inside(wp, f"route.waypoints[{i}]")
        clear(wp, f"route.waypoints[{i}]", half_width)
    if scenario.reference.kind == "alley":
        alley_ok(scenario.reference.alley, "reference.alley")
    for i, p in enumerate(scenario.reference.points):
        inside(p, f"reference.points[{i}]")
    for k, obs in enumerate(scenario.obstacles):
        if "alley" in obs:
            alley_ok(int(obs["alley"]), f"obstacles[{k}].alley")
        for key in ("x", "x_min", "x_max"):
            val = obs.get(key)
            if val is None:
                continue
            for j, v in enumerate(val if isinstance(val, list) else [val]):
                if not xmin <= v <= xmax:
                    sub = f"[{j}]" if isinstance(val, list) else ""
                    raise ScenarioError(src, f"obstacles[{k}].{key}{sub}",
                                        f"{v:g} m is outside the world [{xmin:g}, {xmax:g}] m")
