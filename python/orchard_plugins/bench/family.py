"""Scenario families: files that give ranges and choices in place of values; every seed draws
one whole ordinary scenario (orchard, route, sensors and robot, events) from them.

A family file has a top-level ``family:`` key (its name)::

    family: orchards
    seeds: {tuning: [0, 9999], holdout: [1000000, 1009999]}   # inclusive ranges
    episodes: 20            # how many seeds a run takes from the start of its range
    orchard:                # OrchardSpec fields, plus row_length [m] (gives trees_per_row)
      row_bend_fraction: {uniform: [0.0, 0.3]}    # row_bend as a fraction of half the alley
      row_spacing: {uniform: [1.8, 4.0]}
      rows: 6
    route: {kind: {choice: [alley, serpentine, multi_point]}, alleys: {integer: [2, 4]}}
                            # alley: fixed start alley, length: [m] of an alley route
    sensor: {...}   robot: {...}   sim: {...}          # LidarSpec / RobotSpec / EpisodeConfig
    events:
      count: {integer: [0, 4]}
      kind: {choice: [crosser, walker, stop_and_go, standing, parked, blocked]}
      crosser: {speed: {uniform: [0.2, 0.5]}}          # per-kind overrides of EVENT_DEFAULTS
      mixes: [../mixes/two_crossers.yaml]              # whole obstacle lists drawn as members
      mix_probability: 0.5
    configs: {...}   safety: {...}   figures: [...]   goals: {...}   # as in a scenario

A draw is a mapping with one key: ``{uniform: [low, high]}``, ``{integer: [low, high]}``
(both ends included) or ``{choice: [a, b, ...]}``; anything else is a fixed value.

Why the draws are keyed by name: every drawn value comes from its own numpy Generator seeded
by (episode seed, the field's path, e.g. ``"orchard.row_spacing"`` or ``"events[2].speed"``),
so adding, removing or reordering keys in the file never changes any other draw, and a seed
always gives the same episode. The drawn episode is an ordinary scenario mapping checked by
:func:`~.scenario.parse_scenario`, so the simulator still draws its own per-episode noise from
the same seed, as for a shipped scenario.

The tuning range is for development, the hold-out range for every reported figure; the two
may not overlap (a figure on seeds that were tuned on says nothing about a user's orchard).
"""
from __future__ import annotations

import copy
import hashlib
import math
import pathlib
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .checked_yaml import (ScenarioError, Section, check_number, describe,
                           plain_name, read_yaml)

__all__ = ["Family", "Draw", "DrawnEpisode", "is_family", "load_family", "parse_family",
           "draw_rng", "EVENT_KINDS", "EVENT_DEFAULTS", "ROUTE_KINDS", "by_draw_tables",
           "by_draw_markdown", "SEED_RANGES"]

#: Event kinds a family draws from: the simulator's obstacle kinds, a person who stands in the
#: lane and then steps aside ("standing") and a parked box as wide as the alley ("blocked").
EVENT_KINDS = ("crosser", "walker", "stop_and_go", "standing", "parked", "blocked")
ROUTE_KINDS = ("alley", "serpentine", "multi_point")
SEED_RANGES = ("tuning", "holdout")
DRAW_KEYS = ("uniform", "integer", "choice")

#: How each event kind is drawn unless the family overrides a field (ObstacleSpec fields; a
#: draw mapping is drawn by the family, a plain [lo, hi] by the simulator per episode).
EVENT_DEFAULTS: Dict[str, Dict[str, Any]] = {
    "crosser": {"radius": {"uniform": [0.15, 0.25]}, "speed": {"uniform": [0.2, 0.5]},
                "side": {"choice": [-1, 1]}, "meet_time": {"uniform": [2.0, 4.0]}},
    "walker": {"radius": 0.25, "speed": {"uniform": [0.2, 0.5]},
               "lateral": {"uniform": [-0.5, 0.5]}, "meet_time": None, "start_time": 0.0,
               "travel": 24.0},
    "stop_and_go": {"radius": 0.25, "speed": {"uniform": [0.3, 0.5]},
                    "lateral": {"uniform": [-0.3, 0.3]}, "meet_time": None, "start_time": 0.0,
                    "travel": 24.0, "go_time": {"uniform": [1.0, 3.0]},
                    "stop_time": {"uniform": [2.0, 6.0]}},
    # stands at its spot until start_time, then walks out of the lane sideways
    "standing": {"radius": 0.25, "speed": {"uniform": [0.3, 0.6]},
                 "lateral": {"uniform": [-0.4, 0.4]}, "meet_time": None,
                 "start_time": {"uniform": [5.0, 30.0]}, "go_time": 100.0, "stop_time": 0.0},
    "parked": {"radius": {"uniform": [0.1, 0.25]}, "lateral": {"uniform": [-0.4, 0.4]},
               "meet_time": None},
    "blocked": {"length": 1.5, "lateral": 0.0, "meet_time": None},
}
#: The band edges of the by-draw tables (row spacing and trunk diameter [m]).
ROW_BANDS = (1.8, 2.5, 3.2, 4.0)
TRUNK_BANDS = (0.08, 0.15, 0.22, 0.30)
#: [1/m] grass clutter bands: bare, weedy, unmown (a table only when some seed drew clutter)
CLUTTER_BANDS = (0.0, 0.01, 0.03, 0.05)
#: Free width [m] a blocking box leaves on each side (S6's: the 0.5 m robot cannot pass).
BLOCK_GAP = 0.33


# --------------------------------------------------------------------------------------------
# Draws.
# --------------------------------------------------------------------------------------------
def _path_key(path: str) -> int:
    return int.from_bytes(hashlib.sha256(path.encode("utf-8")).digest()[:8], "little")


def draw_rng(seed: int, path: str) -> np.random.Generator:
    """The Generator of one drawn field: seeded by the episode seed and the field's path."""
    return np.random.default_rng([int(seed), _path_key(path)])


def is_draw(value: Any) -> bool:
    return isinstance(value, dict) and len(value) == 1 and next(iter(value)) in DRAW_KEYS


def check_draw(value: Any, source: str, path: str, *, integer: bool = False):
    """A draw mapping checked: ``uniform``/``integer`` need [low, high] numbers with low <=
    high, ``choice`` a non-empty list. Returns it with plain numbers."""
    key, arg = next(iter(value.items()))
    where = f"{path}.{key}"
    if key == "choice":
        if not isinstance(arg, list) or not arg:
            raise ScenarioError(source, where, f"expected a non-empty list of choices, got "
                                               f"{describe(arg)}")
        return {"choice": list(arg)}
    if not isinstance(arg, list) or len(arg) != 2:
        raise ScenarioError(source, where, f"expected [low, high], got {describe(arg)}")
    whole = key == "integer" or integer
    lo, hi = (check_number(v, source, f"{where}[{i}]", integer=whole) for i, v in enumerate(arg))
    if lo > hi:
        raise ScenarioError(source, where, f"low {lo:g} is above high {hi:g}")
    return {key: [lo, hi]}


def draw(value: Any, seed: int, path: str):
    """One field's value for ``seed``: a draw mapping drawn from its own Generator, anything
    else as it is."""
    if not is_draw(value):
        return copy.deepcopy(value)
    key, arg = next(iter(value.items()))
    rng = draw_rng(seed, path)
    if key == "uniform":
        return float(rng.uniform(arg[0], arg[1]))
    if key == "integer":
        return int(rng.integers(int(arg[0]), int(arg[1]) + 1))
    return copy.deepcopy(arg[int(rng.integers(len(arg)))])


def _corners(value):
    """The extreme values a field can take (both ends of a range, every choice)."""
    if not is_draw(value):
        return [value]
    key, arg = next(iter(value.items()))
    return list(arg) if key == "choice" else [arg[0], arg[1]]


# --------------------------------------------------------------------------------------------
# The family file.
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Draw:
    """What one seed drew, for the by-draw tables."""

    route: str
    row_spacing: float
    plant_spacing: float
    trunk_diameter: float
    events: Tuple[str, ...]
    mix: Optional[str] = None
    clutter: float = 0.0          #: [1/m] the lidar's grass clutter density

    def as_dict(self) -> Dict[str, Any]:
        return {"route": self.route, "row_spacing": round(self.row_spacing, 4),
                "plant_spacing": round(self.plant_spacing, 4),
                "trunk_diameter": round(self.trunk_diameter, 4), "events": list(self.events),
                "mix": self.mix, "clutter": round(self.clutter, 5)}


@dataclass(frozen=True)
class DrawnEpisode:
    seed: int
    scenario: Any          #: the drawn Scenario (episodes 1, seed = this seed)
    draw: Draw


@dataclass(frozen=True)
class Family:
    name: str
    description: str
    source: str
    tuning: Tuple[int, int]
    holdout: Tuple[int, int]
    episodes: int
    top: Dict[str, Any]          #: nominal_speed, time limit, tolerances, configs, figures, ...
    orchard: Dict[str, Any]
    route: Dict[str, Any]
    robot: Dict[str, Any]
    sensor: Dict[str, Any]
    costmap: Dict[str, Any]
    sim: Dict[str, Any]
    events: Dict[str, Any]
    mixes: Tuple[Tuple[str, Tuple[Dict[str, Any], ...]], ...] = field(default=())

    def seeds(self, which: str = "holdout", episodes: Optional[int] = None) -> List[int]:
        """The first ``episodes`` (default: the file's) seeds of the tuning or hold-out range."""
        lo, hi = self.tuning if which == "tuning" else self.holdout
        n = self.episodes if episodes is None else int(episodes)
        if n > hi - lo + 1:
            raise ValueError(f"{self.source}: seeds.{which}: {n} episodes asked, the range "
                             f"{lo}..{hi} has {hi - lo + 1}")
        return list(range(lo, lo + n))

    # -------------------------------------------------------------- one episode
    def scenario_data(self, seed: int) -> Tuple[Dict[str, Any], Draw]:
        """The ordinary scenario mapping seed ``seed`` draws, and what it drew."""
        seed = int(seed)
        world = {k: draw(v, seed, f"orchard.{k}") for k, v in self.orchard.items()
                 if k not in ("row_length", "row_bend_fraction")}
        world.setdefault("rows", 4)
        world.setdefault("row_spacing", 2.0)
        world.setdefault("plant_spacing", 2.0)
        world.setdefault("trunk_diameter", 0.15)
        if "row_length" in self.orchard:
            length = float(draw(self.orchard["row_length"], seed, "orchard.row_length"))
            world["trees_per_row"] = max(2, int(round(length / world["plant_spacing"])) + 1)
        world.setdefault("trees_per_row", 14)
        # a bend drawn as a fraction of the half alley can never close the alley, whatever
        # row spacing is drawn with it
        if "row_bend_fraction" in self.orchard:
            world["row_bend"] = float(draw(self.orchard["row_bend_fraction"], seed,
                                           "orchard.row_bend_fraction")) * world["row_spacing"] / 2
        world.pop("row_bend_fraction", None)
        if world.get("map"):         # the map's detected layout, not the lattice defaults
            from ..sim.world import map_layout

            lay = map_layout(world["map"])
            geo = _Geometry({**world, **lay["layout"]}, lay["row_ys"])
            world_draw = {**world, **lay["layout"]}
        else:
            geo = _Geometry(world)
            world_draw = world
        route, reference, alley, x_span = self._route(seed, geo)
        obstacles, kinds, mix = self._events(seed, geo, alley, x_span, route["kind"])
        data = {"name": self.name, "description": f"{self.name} seed {seed}",
                "episodes": 1, "seed": seed, **copy.deepcopy(self.top), "world": world,
                "robot": {k: draw(v, seed, f"robot.{k}") for k, v in self.robot.items()},
                "sensor": {k: draw(v, seed, f"sensor.{k}") for k, v in self.sensor.items()},
                "costmap": {k: draw(v, seed, f"costmap.{k}") for k, v in self.costmap.items()},
                "sim": {k: draw(v, seed, f"sim.{k}") for k, v in self.sim.items()},
                "route": route["route"], "reference": reference, "obstacles": obstacles}
        d = Draw(route["kind"], float(world_draw["row_spacing"]),
                 float(world_draw["plant_spacing"]), float(world_draw["trunk_diameter"]),
                 tuple(kinds), mix, float(data["sensor"].get("clutter_density", 0.0)))
        return data, d

    def episode(self, seed: int) -> DrawnEpisode:
        """Seed ``seed``'s episode as a checked :class:`~.scenario.Scenario`; a draw the
        simulator refuses raises ScenarioError naming the seed and the field."""
        from .scenario import parse_scenario

        data, d = self.scenario_data(seed)
        try:
            sc = parse_scenario(data, self.source)
        except ScenarioError as exc:
            raise ScenarioError(self.source, exc.path,
                                f"{exc.problem} (as drawn for seed {seed})") from None
        return DrawnEpisode(int(seed), sc, d)

    def _route(self, seed, geo):
        kind = draw(self.route.get("kind", "alley"), seed, "route.kind")
        n_alleys = geo.rows - 1
        xa, xb = geo.tree_x(0) + 1.0, geo.tree_x(geo.trees - 1) - 1.0
        if kind == "serpentine" and n_alleys < 2:
            kind = "alley"            # one alley: nothing to turn into
        if kind == "serpentine":
            m = int(draw(self.route.get("alleys", 2), seed, "route.alleys"))
            m = max(2, min(m, n_alleys))
            k0 = int(draw({"integer": [0, n_alleys - m]}, seed, "route.alley"))
            xe, xw = geo.tree_x(geo.trees - 1) + geo.hx / 2, geo.tree_x(0) - geo.hx / 2
            wps, east = [], True
            for j in range(m):
                y = geo.alley_y(k0 + j)
                if j:
                    wps.append([xe if not east else xw, y])      # headland, next alley
                wps.append([xb if east else xa, y])
                if j < m - 1:
                    wps.append([xe if east else xw, y])          # out into the headland
                east = not east
            wps[-1] = wps[-1] + [0.0 if not east else math.pi]
            start = [xa, geo.alley_y(k0), 0.0]
            return ({"kind": kind, "route": {"start": start, "waypoints": wps}},
                    {"kind": "global_path"}, k0, (xa + 4.0, xb - 2.0))
        k0 = int(draw(self.route.get("alley", {"integer": [0, n_alleys - 1]}), seed,
                      "route.alley"))
        if not 0 <= k0 < n_alleys:
            raise ScenarioError(self.source, "route.alley", f"alley {k0} does not exist (the "
                                                            f"orchard has alleys 0..{n_alleys - 1})")
        if "length" in self.route:
            xb = min(xb, xa + float(draw(self.route["length"], seed, "route.length")))
        y0 = geo.alley_y(k0)
        start = [xa, y0, 0.0]
        if kind == "multi_point":
            n = int(draw(self.route.get("points", {"integer": [3, 5]}), seed, "route.points"))
            first = float(draw({"uniform": [min(xa + 10.0, xb), xb]}, seed, "route.points[0].x"))
            wps, prev = [[first, y0]], (first, y0)
            for i in range(1, max(1, n)):
                k = int(draw({"integer": [0, n_alleys - 1]}, seed, f"route.points[{i}].alley"))
                x = float(draw({"uniform": [xa, xb]}, seed, f"route.points[{i}].x"))
                if math.hypot(x - prev[0], geo.alley_y(k) - prev[1]) < 3.0:
                    x = xb if x - xa < xb - x else xa     # keep consecutive points 3 m apart
                wps.append([x, geo.alley_y(k)])
                prev = (x, geo.alley_y(k))
            return ({"kind": kind, "route": {"start": start, "waypoints": wps}},
                    {"kind": "global_path"}, k0, (xa + 4.0, max(first - 1.0, xa + 4.0)))
        return ({"kind": "alley", "route": {"start": start, "waypoints": [[xb, y0, 0.0]]}},
                {"kind": "alley", "alley": k0}, k0, (xa + 4.0, xb - 2.0))

    def _events(self, seed, geo, alley, x_span, route_kind):
        ev = self.events
        if self.mixes and float(draw({"uniform": [0.0, 1.0]}, seed, "events.mix")) < \
                float(ev.get("mix_probability", 0.5)):
            name, obstacles = self.mixes[int(draw({"integer": [0, len(self.mixes) - 1]}, seed,
                                                  "events.mix_choice"))]
            return ([copy.deepcopy(dict(o)) for o in obstacles],
                    [str(o.get("kind")) for o in obstacles] + [f"mix:{name}"], name)
        count = int(draw(ev.get("count", 0), seed, "events.count"))
        kinds_choice = ev.get("kind", {"choice": list(EVENT_KINDS)})
        out, kinds = [], []
        for i in range(count):
            at = f"events[{i}]"
            kind = draw(kinds_choice, seed, f"{at}.kind")
            if kind == "blocked" and (route_kind != "alley" or geo.rows < 3):
                kind = "parked"       # an alley can only be blocked where another one leads on
            spec = dict(EVENT_DEFAULTS[kind])
            spec.update(ev.get(kind) or {})
            o = {k: draw(v, seed, f"{at}.{k}") for k, v in spec.items()}
            lo, hi = x_span
            if kind == "blocked":
                lo, hi = (lo + hi) / 2 - 2.0, (lo + hi) / 2 + 2.0
                o.setdefault("width", round(geo.row_spacing - geo.trunk - 2 * BLOCK_GAP, 3))
            o["x"] = float(draw({"uniform": [lo, max(lo, hi)]}, seed, f"{at}.x"))
            if kind == "parked" or kind == "standing":
                room = max(0.0, geo.row_spacing / 2 - geo.trunk / 2 - 0.6)
                o["lateral"] = float(np.clip(o.get("lateral", 0.0), -room, room))
            o["alley"] = int(alley)
            o["name"] = f"{kind}{i}"
            if kind == "standing":
                o["heading"] = math.pi / 2 if (o["lateral"] >= 0) else -math.pi / 2
                o["travel"] = geo.row_spacing
                o["kind"] = "stop_and_go"
            elif kind == "blocked":
                o["kind"] = "parked"
            else:
                o["kind"] = kind
            out.append(o)
            kinds.append(kind)
        return out, kinds, None


class _Geometry:
    """The drawn orchard's layout (as sim/world.py lays it out) for the route and events."""

    def __init__(self, world, row_ys=None):
        self.row_ys = None if row_ys is None else [float(y) for y in row_ys]
        self.rows = int(world["rows"]) if row_ys is None else len(self.row_ys)
        self.trees = int(world["trees_per_row"])
        self.row_spacing = float(world["row_spacing"])
        self.plant_spacing = float(world["plant_spacing"])
        self.trunk = float(world["trunk_diameter"])
        self.hx = float(world.get("headland_x", 3.0))
        self.hy = float(world.get("headland_y", 2.0))

    def tree_x(self, i):
        return self.hx + i * self.plant_spacing

    def alley_y(self, k):
        if self.row_ys is not None:
            return 0.5 * (self.row_ys[k] + self.row_ys[k + 1])
        return self.hy + (k + 0.5) * self.row_spacing


# --------------------------------------------------------------------------------------------
# Loading.
# --------------------------------------------------------------------------------------------
def is_family(data: Any) -> bool:
    """A YAML document is a family when it has a top-level ``family`` key."""
    return isinstance(data, dict) and "family" in data


def _seed_range(sec: Section, key: str) -> Tuple[int, int]:
    raw = sec.raw(key)
    if not isinstance(raw, list) or len(raw) != 2:
        sec.fail(key, f"expected [first, last] seeds, got {describe(raw)}")
    lo, hi = (check_number(v, sec.source, f"{sec.at(key)}[{i}]", integer=True, minimum=0)
              for i, v in enumerate(raw))
    if lo > hi:
        sec.fail(key, f"first seed {lo} is above last {hi}")
    return lo, hi


def _check_section(sec_data: Dict[str, Any], cls, source: str, path: str,
                   extra: Sequence[str] = ()) -> Dict[str, Any]:
    """A section of draws, checked: every draw well formed, and both ends of every range (and
    every choice) accepted by the simulator's dataclass ``cls`` (field by field, the others at
    their fixed values or their low end)."""
    from .sim_fields import check_fields

    out = {}
    for key, value in sec_data.items():
        if is_draw(value):
            value = check_draw(value, source, f"{path}.{key}")
        elif isinstance(value, dict) and any(k in DRAW_KEYS for k in value):
            raise ScenarioError(source, f"{path}.{key}", f"a draw has one key of "
                                                         f"{', '.join(DRAW_KEYS)}, got "
                                                         f"{', '.join(map(str, value))}")
        out[key] = value
    if cls is None:
        return out
    base = {k: _corners(v)[0] for k, v in out.items() if k not in extra}
    for key, value in out.items():
        if key in extra or not is_draw(value):
            continue
        for corner in _corners(value):
            trial = dict(base, **{key: corner})
            check_fields(trial, cls, source, path)
    check_fields(base, cls, source, path)
    return out


def parse_family(data: Any, source: str = "<family>") -> Family:
    """Check a family mapping and build a :class:`Family`; the first problem raises
    :class:`ScenarioError` naming the file and the field. The first seed of each range is
    drawn once, so a draw the simulator refuses is reported at load time, not mid-run."""
    from . import sim_adapter

    top = Section(data, "", source)
    name = top.string("family")
    plain_name(Section({"family": name}, "", source), "family", name)
    description = top.string("description", "")
    seeds = top.section("seeds")
    tuning, holdout = _seed_range(seeds, "tuning"), _seed_range(seeds, "holdout")
    seeds.finish()
    if tuning[0] <= holdout[1] and holdout[0] <= tuning[1]:
        top.fail("seeds", f"the tuning range {tuning[0]}..{tuning[1]} overlaps the hold-out "
                          f"range {holdout[0]}..{holdout[1]}")
    episodes = top.number("episodes", 20, integer=True, minimum=1)
    targets = sim_adapter.section_targets()
    from .scenario import resolve_world_map

    orchard = _check_section(resolve_world_map(top.mapping("orchard", {}), source),
                             targets["world"], source, "orchard",
                             extra=("row_length", "row_bend_fraction"))
    for key in ("row_length",):
        if key in orchard:
            for c in _corners(orchard[key]):
                check_number(c, source, f"orchard.{key}", positive=True)
    if "row_bend_fraction" in orchard:
        for c in _corners(orchard["row_bend_fraction"]):
            check_number(c, source, "orchard.row_bend_fraction", minimum=0.0, maximum=0.6)
    route = top.section("route", {})
    rdata = {}
    rkind = route.raw("kind", "alley")
    rkind = check_draw(rkind, source, "route.kind") if is_draw(rkind) else rkind
    for c in _corners(rkind):
        if c not in ROUTE_KINDS:
            route.fail("kind", f"expected one of {', '.join(ROUTE_KINDS)}, got {describe(c)}")
    rdata["kind"] = rkind
    for key, least in (("alleys", 2), ("points", 1), ("alley", 0), ("length", 2.0)):
        if route.has(key):
            whole = key != "length"
            v = route.raw(key)
            v = check_draw(v, source, f"route.{key}", integer=whole) if is_draw(v) else v
            for c in _corners(v):
                check_number(c, source, f"route.{key}", integer=whole, minimum=least)
            rdata[key] = v
    route.finish()
    sections = {}
    for key, cls in (("robot", targets["robot"]), ("sensor", targets["sensor"]),
                     ("costmap", targets["costmap"]), ("sim", targets["sim"])):
        sections[key] = _check_section(top.mapping(key, {}), cls, source, key)
    ev = top.section("events", {})
    events: Dict[str, Any] = {}
    count = ev.raw("count", 0)
    count = check_draw(count, source, "events.count", integer=True) if is_draw(count) else count
    for c in _corners(count):
        check_number(c, source, "events.count", integer=True, minimum=0, maximum=8)
    events["count"] = count
    kind = ev.raw("kind", {"choice": list(EVENT_KINDS)})
    kind = check_draw(kind, source, "events.kind") if is_draw(kind) else kind
    for c in _corners(kind):
        if c not in EVENT_KINDS:
            ev.fail("kind", f"expected one of {', '.join(EVENT_KINDS)}, got {describe(c)}")
    events["kind"] = kind
    for k in EVENT_KINDS:
        if ev.has(k):
            over = ev.mapping(k)
            for bad in ("kind", "alley", "x", "name"):
                if bad in over:
                    ev.fail(f"{k}.{bad}", "set by the family (the route's alley and extent)")
            trial = dict(EVENT_DEFAULTS[k], **over)
            checked = _check_section(trial, targets["obstacle"], source, f"events.{k}")
            events[k] = {kk: checked[kk] for kk in over}
    mixes = []
    raw_mixes = ev.raw("mixes", [])
    if not isinstance(raw_mixes, list):
        ev.fail("mixes", f"expected a list of scenario files, got {describe(raw_mixes)}")
    from .scenario import load_scenario

    for i, m in enumerate(raw_mixes):
        if not isinstance(m, str):
            ev.fail(f"mixes[{i}]", f"expected a scenario file, got {describe(m)}")
        path = pathlib.Path(source).parent / m
        try:
            member = load_scenario(path)
        except ScenarioError as exc:
            raise ScenarioError(source, f"events.mixes[{i}]", str(exc)) from None
        mixes.append((member.name, tuple(dict(o) for o in member.obstacles)))
    if ev.has("mix_probability"):
        events["mix_probability"] = ev.number("mix_probability", minimum=0.0, maximum=1.0)
    ev.finish()
    kept = {}
    for key in ("nominal_speed", "time_limit_factor", "goal_tolerance_xy", "goal_tolerance_yaw",
                "configs", "figures", "goals", "safety"):
        if top.has(key):
            kept[key] = top.raw(key)
    top.raw("configs")
    top.finish()
    fam = Family(name, description, source, tuning, holdout, int(episodes), kept, orchard,
                 rdata, sections["robot"], sections["sensor"], sections["costmap"],
                 sections["sim"], events, tuple(mixes))
    fam.episode(tuning[0])
    fam.episode(holdout[0])
    return fam


def load_family(path) -> Family:
    return parse_family(read_yaml(path), str(pathlib.Path(path)))


# --------------------------------------------------------------------------------------------
# By what was drawn.
# --------------------------------------------------------------------------------------------
def _band(value: float, edges: Sequence[float]) -> str:
    for lo, hi in zip(edges[:-1], edges[1:]):
        if value < hi or hi == edges[-1]:
            if value >= lo or lo == edges[0]:
                return f"{lo:g}-{hi:g}"
    return f">{edges[-1]:g}" if value > edges[-1] else f"<{edges[0]:g}"


def by_draw_tables(draws: Dict[int, Draw], results: Dict[str, Sequence[Any]]) -> Dict[str, Any]:
    """Per configuration: safe success and success by event kind (an episode counts once under
    each kind it has; ``none`` for no event), by row-spacing band, by trunk-diameter band and by
    route kind. ``results``: {config: [EpisodeResult or figures dict with 'seed']}."""
    out: Dict[str, Any] = {}
    for config, res in results.items():
        cells: Dict[str, Dict[str, List[Tuple[float, float]]]] = {
            "event": {}, "row_spacing_m": {}, "trunk_diameter_m": {}, "route": {}}
        for r in res:
            figs = r.figures if hasattr(r, "figures") else r
            seed = int(figs["seed"])
            d = draws[seed]
            ok = (float(figs.get("safe_success_rate") or 0.0), float(figs.get("success_rate") or 0.0))
            for k in (sorted(set(d.events)) or ["none"]):
                cells["event"].setdefault(k, []).append(ok)
            cells["row_spacing_m"].setdefault(_band(d.row_spacing, ROW_BANDS), []).append(ok)
            cells["trunk_diameter_m"].setdefault(_band(d.trunk_diameter, TRUNK_BANDS), []).append(ok)
            cells["route"].setdefault(d.route, []).append(ok)
            if any(x.clutter > 0 for x in draws.values()):
                cells.setdefault("clutter_per_m", {}).setdefault(
                    _band(d.clutter, CLUTTER_BANDS), []).append(ok)
        out[config] = {by: {k: {"episodes": len(v),
                                "safe_success_rate": float(np.mean([a for a, _ in v])),
                                "success_rate": float(np.mean([b for _, b in v]))}
                            for k, v in sorted(table.items())}
                       for by, table in cells.items()}
    return out


def by_draw_markdown(tables: Dict[str, Any]) -> str:
    """The by-draw tables as markdown: one table per configuration, rows ``by / value``; the
    worst cell (lowest safe success) is named under it."""
    lines = []
    for config, t in tables.items():
        lines += [f"**{config}**", "", "| by | drawn | episodes | safe success | success |",
                  "|---|---|---|---|---|"]
        worst = None
        for by, table in t.items():
            for k, c in table.items():
                lines.append(f"| {by} | {k} | {c['episodes']} | "
                             f"{100 * c['safe_success_rate']:.1f} % | "
                             f"{100 * c['success_rate']:.1f} % |")
                if worst is None or c["safe_success_rate"] < worst[2]:
                    worst = (by, k, c["safe_success_rate"])
        if worst is not None:
            lines += ["", f"Worst cell: {worst[0]} {worst[1]} ({100 * worst[2]:.1f} % safe "
                          f"success)."]
        lines.append("")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# Running a family (``orchard-nav bench FAMILY.yaml``).
# --------------------------------------------------------------------------------------------
def run_family(fam: Family, *, seed_range: str = "holdout", episodes: Optional[int] = None,
               configs: Optional[Sequence[str]] = None, engine=None, store=None,
               progress: bool = True, classify: bool = True, jobs: int = 1, bags: int = 0,
               bag_dir: Optional[str] = None):
    """Every selected configuration on the first ``episodes`` seeds of ``seed_range``; returns
    (BenchResult over the whole family, {seed: DrawnEpisode}). The BenchResult's scenario is
    the first seed's (its route is the one the trajectory plot shows); each episode runs its
    own drawn scenario, and the failure classes are searched against it."""
    import dataclasses
    import time

    from .runner import BenchResult, run_tasks, select_configs
    from .task import Task

    if seed_range not in SEED_RANGES:
        raise ValueError(f"seed range must be one of {', '.join(SEED_RANGES)}, got {seed_range!r}")
    seeds = fam.seeds(seed_range, episodes)
    drawn = {s: fam.episode(s) for s in seeds}
    first = drawn[seeds[0]].scenario
    names = select_configs(first, configs)
    if bags and not bag_dir:
        raise ValueError("bags > 0 needs a bag_dir")
    tasks = [Task(drawn[s].scenario, c, s, f"{bag_dir}/{c}_seed{s}.bag" if i < bags else None,
                  i == 0) for i, s in enumerate(seeds) for c in names]
    start = time.perf_counter()
    results, interrupted = run_tasks(tasks, engine=engine, store=store, progress=progress,
                                     desc=fam.name)
    lo, hi = fam.holdout if seed_range == "holdout" else fam.tuning
    rep = dataclasses.replace(first, description=(
        f"{fam.description}. Seeds {seeds[0]}..{seeds[-1]} of the {seed_range} range "
        f"{lo}..{hi}; every figure below is on them." if fam.description else ""),
        source=fam.source)
    bench = BenchResult(rep, list(seeds), {n: [] for n in names},
                        jobs=getattr(engine, "workers", 1), engine=getattr(engine, "name", ""))
    for task, res in zip(tasks, results):
        if res is not None:
            bench.results[task.config].append(res)
    for n in names:
        bench.results[n].sort(key=lambda r: r.seed)
    bench.expected = len(seeds) * len(names)
    bench.partial = interrupted or sum(map(len, bench.results.values())) < bench.expected
    bench.wall_s = time.perf_counter() - start
    if classify and not bench.partial:
        _classify_each(bench, drawn, progress=progress, jobs=jobs)
    return bench, drawn


def _classify_each(bench, drawn, *, progress, jobs):
    """The oracle's failure classes, one drawn episode at a time (each seed has its own
    orchard, route and events, so the search must run on that seed's scenario)."""
    from .classify import _safe_success, classify_failures
    from .runner import BenchResult

    for seed in bench.seeds:
        per = {n: [r for r in res if r.seed == seed] for n, res in bench.results.items()}
        if all(_safe_success(r.figures) for rs in per.values() for r in rs):
            continue
        mini = BenchResult(drawn[seed].scenario, [seed], per)
        classify_failures(mini, progress=False, keep_logs=0, jobs=jobs)


def family_document(fam: Family, bench, drawn, seed_range: str) -> Dict[str, Any]:
    """The ``family`` block of results.json: the seed range the figures are on, what every
    seed drew and the by-draw tables."""
    lo, hi = fam.holdout if seed_range == "holdout" else fam.tuning
    draws = {s: d.draw for s, d in drawn.items()}
    return {"family": fam.name, "source": fam.source, "seed_range": seed_range,
            "range": [lo, hi], "seeds": [bench.seeds[0], bench.seeds[-1]],
            "tuning": list(fam.tuning), "holdout": list(fam.holdout),
            "draws": {str(s): d.as_dict() for s, d in draws.items()},
            "by_draw": by_draw_tables(draws, bench.results)}


def write_family(fam: Family, bench, drawn, seed_range: str, out_dir, *, plots: bool = True,
                 command: str = "") -> Dict[str, Any]:
    """report.md and results.json of a family run: the scenario report of the whole run with
    the seed range in its head and the by-draw tables at its end."""
    from .report import write_all, write_results
    from .store import clean

    out_dir = pathlib.Path(out_dir)
    doc = write_all(bench, out_dir, plots=plots, command=command, goals=bench.scenario.goals)
    block = family_document(fam, bench, drawn, seed_range)
    doc["family"] = block
    write_results(clean(doc), out_dir / "results.json")
    report = out_dir / "report.md"
    text = report.read_text().splitlines()
    head = [f"- family file: `{fam.source}`; figures on the **{seed_range}** seeds "
            f"{block['seeds'][0]}..{block['seeds'][1]} (range {block['range'][0]}.."
            f"{block['range'][1]}; tuning {fam.tuning[0]}..{fam.tuning[1]}, hold-out "
            f"{fam.holdout[0]}..{fam.holdout[1]})",
            "- every seed draws its own orchard, route and events: the nominal time and time "
            "limit in this list are the first seed's"]
    at = next((i for i, line in enumerate(text) if line.startswith("- scenario file:")), 2)
    text[at:at + 1] = head
    text += ["", "## By what was drawn", "",
             "Safe success and success per cell; an episode counts once under each event kind "
             "it drew (`none`: no event). Bands are [low, high) in metres.", "",
             by_draw_markdown(block["by_draw"])]
    report.write_text("\n".join(text) + "\n")
    return doc
