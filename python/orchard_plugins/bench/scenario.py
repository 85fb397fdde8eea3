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
simulator's own parameter dataclasses (``OrchardSpec``, ``ObstacleSpec``, ...; ``sim_fields``), so
a key the simulator does not know is an error here, with its path. Values may be ranges
``[low, high]`` wherever the simulator draws them per episode; the simulator draws them from the
episode's seed, never from the planner configuration, so every configuration meets the same
obstacles. The typed YAML reader and :class:`ScenarioError` are ``checked_yaml``'s.
"""
from __future__ import annotations

import copy
import math
import pathlib
import re
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from ..planner_config import (ASTAR_ADAPTER_KEYS, DWA, DWA_ADAPTER_KEYS, LEGACY_SECTIONS, SECTIONS,
                              TRACKER, from_legacy_shape)
from .checked_yaml import (REQUIRED, ScenarioError, Section, check_point, describe, plain_name,
                           read_yaml)
from .sim_fields import check_fields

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
    "resolve_world_map",
    "REFERENCE_KINDS",
    "REQUIRED_CONFIGS",
]


#: What the lateral deviation is measured against (see :class:`Reference`).
REFERENCE_KINDS = ("alley", "line", "global_path")
#: Configuration names every scenario must define (docs/benchmark_definition.md compares these two).
REQUIRED_CONFIGS = ("traditional", "improved")
#: A goal is a comparison with a number: ``"<= 0.05"``, ``">= 0.995"``.
GOAL_PATTERN = re.compile(r"^\s*(<=|>=|<|>)\s*([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*$")
#: Goal figures that are not per-episode figures: ``oscillation_reduction`` (1 - improved /
#: traditional oscillations) and ``winnable_safe_success_rate`` (safe success over the episodes
#: that have a safe win: it needs the failure classes, so a run with --no-classify leaves it open).
GOAL_ONLY_FIGURES = ("oscillation_reduction", "winnable_safe_success_rate")
#: Robot footprint half-width (m) used by the "impossible geometry" checks when the scenario's
#: robot section does not give a footprint: the benchmark definition's reference robot is 0.50 m wide.
DEFAULT_HALF_WIDTH = 0.25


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
    """A named planner configuration: the planners' parameters in the ROS shape (``planners``:
    ``{"ImprovedAStarPlanner": {...}, "ImprovedDWAPlanner": {..., "tracker": {...}}}``, see
    ``orchard_plugins.planner_config``), ``preset``: shorthand for a preset of both planners,
    and the perception."""

    name: str
    preset: Optional[str] = None
    planners: Dict[str, Dict[str, Any]] = field(default_factory=dict)
    perception: Optional[str] = None   #: "sensor" | "ground_truth" (None: the sim section's)
    #: the independent safety layer on (True) or off (False) for this configuration, with the
    #: sim section's parameters (None: the sim section's ``safety_layer.enabled``)
    safety_layer: Optional[bool] = None
    #: the planners this configuration runs inside move_base (``--executive move_base``):
    #: None / "ours" the package's plugins, "stock" global_planner + dwa_local_planner on the
    #: same robot and limits (the stand-in loop has no stock planners and refuses it)
    executive_planners: Optional[str] = None

    def __post_init__(self):
        unknown = [k for k in self.planners if k not in SECTIONS]
        if unknown:   # e.g. the former global / local dictionaries in the former field order
            raise TypeError(f"PlannerConfig {self.name!r}: unknown planner section {unknown[0]!r} "
                            f"(expected {' or '.join(SECTIONS)})")

    def planner_params(self) -> Dict[str, Any]:
        """The ``planner_params`` argument of ``run_episode``: both sections, the shorthand
        preset in each that does not set its own (``ImprovedAStar(preset=...)``,
        ``ImprovedDWA(preset=...)``, the DWA's also the tracker's)."""
        out = {s: copy.deepcopy(dict(self.planners.get(s) or {})) for s in SECTIONS}
        if self.preset is not None:
            out = {s: {"preset": self.preset, **params} for s, params in out.items()}
        return out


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
    safety: Any = None   #: the SafetyFloors a run must keep for a safe success (None: defaults)

    def __post_init__(self):
        if self.safety is None:
            from .metrics import SafetyFloors

            object.__setattr__(self, "safety", SafetyFloors())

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
                                          f"points, got {describe(value)}")
    pts = tuple(check_point(p, source, f"{path}[{i}]", (2,)) for i, p in enumerate(value))
    for i in range(1, len(pts)):
        if pts[i] == pts[i - 1]:
            raise ScenarioError(source, f"{path}[{i}]", "repeats the previous point")
    return pts


def _parse_route(sec: Section) -> Route:
    start = sec.point("start", size=(3,))
    raw = sec.raw("waypoints")
    if not isinstance(raw, list) or not raw:
        sec.fail("waypoints", f"expected a non-empty list of [x, y] or [x, y, yaw], got "
                              f"{describe(raw)}")
    wps = tuple(check_point(p, sec.source, sec.at(f"waypoints[{i}]"), (2, 3))
                for i, p in enumerate(raw))
    prev = start[:2]
    for i, wp in enumerate(wps):
        if math.hypot(wp[0] - prev[0], wp[1] - prev[1]) < 1e-6:
            sec.fail(f"waypoints[{i}]", "coincides with the previous point of the route")
        prev = wp[:2]
    sec.finish()
    return Route(start, wps)


def _parse_reference(sec: Section) -> Reference:
    kind = sec.string("kind", choices=REFERENCE_KINDS)
    alley, pts = None, ()
    if kind == "alley":
        alley = sec.number("alley", integer=True, minimum=0)
    elif kind == "line":
        pts = _parse_line(sec.raw("points"), sec.source, sec.at("points"))
    sec.finish()
    return Reference(kind, alley, pts)


def _parse_config(name: str, sec: Section) -> PlannerConfig:
    preset = sec.string("preset", None)
    perception = sec.string("perception", None, choices=("sensor", "ground_truth"))
    safety_layer = sec.boolean("safety_layer") if sec.has("safety_layer") else None
    executive_planners = sec.string("executive_planners", None, choices=("ours", "stock"))
    legacy = [k for k in LEGACY_SECTIONS if sec.has(k)]
    if legacy and any(sec.has(s) for s in SECTIONS):
        sec.fail(legacy[0], f"the former section next to {' / '.join(SECTIONS)}: use only the latter")
    if legacy:
        planners = from_legacy_shape({k: sec.mapping(k, {}) for k in legacy},
                                     f"{sec.source}: {sec.path}")
    else:
        planners = {s: sec.mapping(s, {}) for s in SECTIONS if sec.has(s)}
    for section, params in planners.items():
        psec = Section(params, sec.at(section), sec.source)
        # the ROS adapters' keys (laser_topics is a list) are dropped by planner_config
        adapter = DWA_ADAPTER_KEYS if section == DWA else ASTAR_ADAPTER_KEYS
        _check_values(psec, [k for k in params if k not in adapter and (section, k) != (DWA, TRACKER)])
        if section == DWA and params.get(TRACKER) is not None:
            tracker = psec.section(TRACKER)
            _check_values(tracker, list(tracker.data))
    sec.finish()
    return PlannerConfig(name, preset, planners, perception, safety_layer, executive_planners)


def _check_values(sec: Section, keys) -> None:
    """Planner parameters are numbers, booleans or strings."""
    for key in keys:
        value = sec.data[key]
        if isinstance(value, (dict, list)) or value is None:
            sec.fail(key, f"expected a number, boolean or string, got {describe(value)}")
        if isinstance(value, float) and not math.isfinite(value):
            sec.fail(key, f"expected a finite number, got {value!r}")


def _parse_safety(sec: Section):
    """The ``safety`` section: the floors [m] of a safe success and the approach speed [m/s]
    above which a person's floor applies (defaults: metrics.SafetyFloors)."""
    from .metrics import SafetyFloors

    d = SafetyFloors()
    floors = SafetyFloors(**{n: sec.number(n, getattr(d, n), minimum=0.0)
                             for n in ("trunk_floor", "static_floor", "person_floor",
                                       "approach_speed")})
    sec.finish()
    return floors


def resolve_world_map(world: Dict[str, Any], source: str) -> Dict[str, Any]:
    """``world: {map: FILE.yaml}`` with FILE relative to the file that names it (as a suite
    names its scenarios), so the run does not depend on the working directory."""
    value = world.get("map") if isinstance(world, dict) else None
    if isinstance(value, str) and value.strip() and not pathlib.Path(value).is_absolute():
        world = dict(world, map=str(pathlib.Path(source).parent / value))
    return world


def parse_scenario(data: Any, source: str = "<scenario>", *, geometry: bool = True) -> Scenario:
    """Check a scenario mapping (as read from YAML) and build a :class:`Scenario`.

    Raises :class:`ScenarioError` naming ``source`` and the field path at the first problem.
    With ``geometry`` (default) the route and obstacles are also checked against the orchard the
    simulator builds from ``world`` (:func:`check_geometry`).
    """
    from . import sim_adapter
    from .metrics import FIGURES

    top = Section(data, "", source)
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
        raw = top.mapping(key, REQUIRED if key == "world" else {})
        if key == "sim":
            for sim_key in raw:
                if sim_key in sim_adapter.SCENARIO_KEYS:
                    top.fail(f"sim.{sim_key}", f"set by the scenario's "
                                               f"'{sim_adapter.SCENARIO_KEYS[sim_key]}' key instead")
        if key == "world":
            raw = resolve_world_map(raw, source)
        cls = targets.get(key)
        sections[key] = check_fields(raw, cls, source, key) if cls is not None else raw
    route = _parse_route(top.section("route"))
    reference = _parse_reference(top.section("reference"))
    raw_obs = top.raw("obstacles", [])
    if raw_obs is None:
        raw_obs = []
    if not isinstance(raw_obs, list):
        top.fail("obstacles", f"expected a list, got {describe(raw_obs)}")
    obs_cls = targets.get("obstacle")
    obstacles = []
    for i, o in enumerate(raw_obs):
        path = f"obstacles[{i}]"
        if obs_cls is None:
            obstacles.append(dict(Section(o, path, source).data))
            continue
        kind = Section(o, path, source).data.get("kind")
        kinds = sim_adapter.obstacle_kinds()
        if kind is None:
            raise ScenarioError(source, f"{path}.kind", "missing required field")
        if kind not in kinds:
            raise ScenarioError(source, f"{path}.kind", f"expected one of {', '.join(kinds)}, "
                                                        f"got {describe(kind)}")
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
        top.fail("figures", f"expected a list of figure names, got {describe(raw_fig)}")
    for i, fig in enumerate(raw_fig):
        if fig not in FIGURES:
            top.fail(f"figures[{i}]", f"unknown figure {fig!r} (known: {', '.join(FIGURES)})")
    safety = _parse_safety(top.section("safety", {}))
    goals = top.mapping("goals", {})
    for fig, text in goals.items():
        if fig not in FIGURES and fig not in GOAL_ONLY_FIGURES:
            top.fail(f"goals.{fig}", f"unknown figure (known: "
                                     f"{', '.join(FIGURES + GOAL_ONLY_FIGURES)})")
        if not isinstance(text, str) or not GOAL_PATTERN.match(text):
            top.fail(f"goals.{fig}", f"expected a comparison such as '<= 0.05', got "
                                     f"{describe(text)}")
    top.finish()
    scenario = Scenario(name, description, source, episodes, seed, nominal_speed,
                        time_limit_factor, goal_xy, goal_yaw, sections["world"],
                        sections["robot"], sections["sensor"], sections["costmap"],
                        sections["sim"], route, reference, tuple(obstacles), configs,
                        tuple(raw_fig), goals, safety)
    if geometry:
        check_geometry(scenario, **sim_adapter.world_geometry(scenario))
    return scenario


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
