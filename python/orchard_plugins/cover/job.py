"""The input of ``orchard-nav cover``: a map_server map or a cover job file, read and checked.

A cover job (``scenarios/cover/*.yaml``) is read with the scenario files' checked reader
(``bench.checked_yaml``) and its ``world`` and ``obstacles`` are checked against the simulator's
own dataclasses (``bench.sim_fields``), so a job file is held to the same rules as a scenario:
an unknown key, a value of the wrong type or sign, an obstacle in an alley the world does not
have, or a start inside a trunk is one error naming the file and the field
(``job.yaml: tool.reach: expected a number, got 'far'``), found before anything is planned.

Keys (all but ``world`` optional): ``name``, ``description``, ``seed`` (integer >= 0, default
0), ``world`` (``OrchardSpec`` fields), ``start`` and ``end`` ([x, y, yaw], m, m, rad),
``tool`` (``side`` left | right | both, ``reach`` and ``width`` in m), ``obstacles`` (a list
of ``ObstacleSpec`` fields, as in scenarios), ``min_row_coverage`` (the goal of a ``--sim``
run: every row weeded at least this fraction, default 0.99; below it the run exits 1).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..bench.checked_yaml import ScenarioError, Section, describe, read_yaml

__all__ = ["CoverJob", "ScenarioError", "load_input", "parse_job", "check_job_geometry",
           "DEFAULT_TOOL", "DEFAULT_MIN_ROW_COVERAGE"]

#: the tool a job gets for the keys it leaves out (``route.ToolSpec``'s defaults)
DEFAULT_TOOL = {"side": "right", "reach": 1.2, "width": 0.3}
#: the goal of a job (docs/coverage.md): every row weeded to at least 99 %
DEFAULT_MIN_ROW_COVERAGE = 0.99


@dataclass
class CoverJob:
    """A checked cover job file."""

    source: str
    world: Dict[str, Any]                  #: OrchardSpec fields, checked
    seed: int = 0
    name: str = ""
    start: Optional[Tuple[float, float, float]] = None
    end: Optional[Tuple[float, float, float]] = None
    tool: Dict[str, Any] = field(default_factory=lambda: dict(DEFAULT_TOOL))
    obstacles: List[Dict[str, Any]] = field(default_factory=list)  #: ObstacleSpec fields, checked
    min_row_coverage: float = DEFAULT_MIN_ROW_COVERAGE

    def orchard_spec(self):
        from ..sim.world import OrchardSpec
        return OrchardSpec.from_dict(dict(self.world))

    def obstacle_specs(self) -> list:
        from ..sim.obstacles import ObstacleSpec
        return [ObstacleSpec.from_dict(dict(o)) for o in self.obstacles]


def load_input(path) -> Tuple[str, Any]:
    """("map", map_server dict) or ("job", :class:`CoverJob`) of MAP.yaml; a file that is neither,
    or a job file with a bad field, raises a ValueError (:class:`ScenarioError` for a job)."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{p}: file not found")
    data = read_yaml(p)
    if isinstance(data, dict) and "world" in data:
        return "job", parse_job(data, str(p))
    if isinstance(data, dict) and "image" in data:
        return "map", data
    raise ValueError(f"{p}: neither a map_server map (no 'image') nor a cover job (no 'world')")


def parse_job(data: Any, source: str = "<job>") -> CoverJob:
    """A :class:`CoverJob` from a job mapping as read from YAML; the first problem raises
    :class:`ScenarioError` naming ``source`` and the field."""
    from ..bench import sim_adapter
    from ..bench.sim_fields import check_fields
    from .route import SIDES

    top = Section(data, "", source)
    name = top.string("name", "")
    top.string("description", "")
    seed = top.number("seed", 0, integer=True, minimum=0)
    from ..bench.scenario import resolve_world_map

    raw_world = top.raw("world")
    world = check_fields(resolve_world_map(raw_world, source) if isinstance(raw_world, dict) else raw_world,
                         sim_adapter.section_targets()["world"], source, "world")
    start = top.point("start", None, size=(3,))
    end = top.point("end", None, size=(3,))
    tsec = top.section("tool", {})
    tool = {"side": tsec.string("side", DEFAULT_TOOL["side"], choices=SIDES),
            "reach": tsec.number("reach", DEFAULT_TOOL["reach"], positive=True),
            "width": tsec.number("width", DEFAULT_TOOL["width"], positive=True)}
    tsec.finish()
    raw_obs = top.raw("obstacles", [])
    if raw_obs is None:
        raw_obs = []
    if not isinstance(raw_obs, list):
        top.fail("obstacles", f"expected a list, got {describe(raw_obs)}")
    obstacles = []
    kinds = sim_adapter.obstacle_kinds()
    obs_cls = sim_adapter.section_targets()["obstacle"]
    for i, o in enumerate(raw_obs):
        path = f"obstacles[{i}]"
        kind = Section(o, path, source).data.get("kind", "crosser")
        if kind not in kinds:
            raise ScenarioError(source, f"{path}.kind", f"expected one of {', '.join(kinds)}, got {describe(kind)}")
        obstacles.append(check_fields(o, obs_cls, source, path))
    goal = top.number("min_row_coverage", DEFAULT_MIN_ROW_COVERAGE, minimum=0.0, maximum=1.0)
    top.finish()
    return CoverJob(source, world, int(seed), name, start, end, tool, obstacles, float(goal))


def check_job_geometry(job: CoverJob, world, half_width: float,
                       poses: Sequence[Tuple[Optional[Sequence[float]], str, str]] = ()) -> None:
    """The job's obstacles and poses against the orchard the simulator built from it: an
    obstacle's alley must exist and its along-alley positions lie in the world; each of
    ``poses`` ((x, y, yaw) or None, source, field: the start and end, from the job or the
    command line) inside the world and its footprint's half width ``half_width`` clear of every
    trunk. Raises :class:`ScenarioError`."""
    xmin, ymin, xmax, ymax = world.bounds()
    for k, obs in enumerate(job.obstacles):
        alley = int(obs.get("alley", 0))
        if not 0 <= alley < world.n_alleys:
            raise ScenarioError(job.source, f"obstacles[{k}].alley", f"alley {alley} does not exist (the world "
                                                                     f"has alleys 0..{world.n_alleys - 1})")
        for key in ("x", "x_min", "x_max"):
            val = obs.get(key)
            if val is None:
                continue
            for j, v in enumerate(val if isinstance(val, list) else [val]):
                if not xmin <= v <= xmax:
                    sub = f"[{j}]" if isinstance(val, list) else ""
                    raise ScenarioError(job.source, f"obstacles[{k}].{key}{sub}",
                                        f"{v:g} m is outside the world [{xmin:g}, {xmax:g}] m")
    trunks = np.asarray(world.trunks, dtype=float).reshape(-1, 3)
    for pose, source, path in poses:
        if pose is None:
            continue
        x, y = float(pose[0]), float(pose[1])
        if not (xmin <= x <= xmax and ymin <= y <= ymax):
            raise ScenarioError(source, path, f"({x:g}, {y:g}) is outside the world "
                                              f"[{xmin:g}, {xmax:g}] x [{ymin:g}, {ymax:g}] m")
        if len(trunks):
            d = np.hypot(trunks[:, 0] - x, trunks[:, 1] - y) - trunks[:, 2]
            i = int(np.argmin(d))
            if d[i] < half_width:
                where = "inside" if d[i] < 0 else f"{d[i]:.2f} m from"
                raise ScenarioError(source, path, f"({x:g}, {y:g}) is {where} the trunk at "
                                                  f"({trunks[i, 0]:.2f}, {trunks[i, 1]:.2f}); the robot "
                                                  f"needs {half_width:.2f} m")
