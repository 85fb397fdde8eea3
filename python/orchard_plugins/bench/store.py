"""The episode store: every finished episode appended to ``episodes.jsonl`` as it finishes.

One JSON object per line: ``scenario``, ``config``, ``seed``, ``fp`` (fingerprint of the
scenario and the configuration's parameters), ``figures`` (the per-episode figure dict of
results.json), ``decision_ms`` (the per-cycle decision times, for the histogram), ``bag``,
``wall_s`` and ``cpu_s``. A run that is interrupted keeps every line written; ``--resume`` loads
them and runs only the (scenario, configuration, seed) triples that are missing.

Figures are stored JSON-clean (NaN -> null) and a fresh episode's figures go through the same
round trip before they are reported, so a resumed run and an uninterrupted one build their
results.json from identical values.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import pathlib
from typing import Any, Dict, Iterable, List, Optional, Tuple

import numpy as np

__all__ = ["EPISODES_FILE", "RUN_FILE", "EpisodeStore", "StoreError", "clean", "fingerprint",
           "run_identity"]

EPISODES_FILE = "episodes.jsonl"
#: what the folder's run is: kind (bench or sweep), scenario or suite name, and per scenario
#: its first seed and each configuration's fingerprint (a sweep: the base and its search)
RUN_FILE = "run.json"

Key = Tuple[str, str, int]


class StoreError(ValueError):
    """An episode store that does not belong to this run (one-line message)."""


def clean(value: Any) -> Any:
    """JSON-safe: NaN/inf -> None, numpy scalars and arrays -> Python."""
    if isinstance(value, dict):
        return {str(k): clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean(v) for v in value]
    if isinstance(value, np.ndarray):
        return clean(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def roundtrip(value: Any) -> Any:
    """``value`` as it comes back from the store."""
    return json.loads(json.dumps(clean(value), allow_nan=False))


def fingerprint(scenario, config: str) -> str:
    """What decides an episode besides its seed: the scenario's world, robot, sensor, costmap,
    sim, route, reference and obstacles, the safety floors that judge a safe success, and the
    configuration's planner parameters."""
    cfg = scenario.configs[config]
    doc = {k: getattr(scenario, k) for k in (
        "nominal_speed", "time_limit_factor", "goal_tolerance_xy", "goal_tolerance_yaw", "world",
        "robot", "sensor", "costmap", "sim", "route", "reference", "obstacles")}
    # the floors that judge a safe success, when they are not the defaults (left out then, so
    # folders written before the floors existed resume under the default floors)
    safety = getattr(scenario, "safety", None)
    if safety is not None and safety != type(safety)():
        doc["safety"] = safety
    doc["planner"] = _planner_arguments(cfg.planner_params())
    # what a configuration sets beside its planners (absent: the sim section's, already above;
    # left out then, so the fingerprints of configurations without them stay what they were)
    for key in ("perception", "safety_layer", "executive_planners"):
        if getattr(cfg, key, None) is not None:
            doc[key] = getattr(cfg, key)
    text = json.dumps(clean(_plain(doc)), sort_keys=True, default=str)
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def run_identity(kind: str, name: str, scenarios, search: Optional[str] = None) -> Dict[str, Any]:
    """The identity of a run (``RUN_FILE``): ``scenarios`` is a list of (scenario, configuration
    names) pairs; ``search`` the fingerprint of a sweep's search (parameters and settings)."""
    return {"kind": kind, "name": name, "search": search,
            "scenarios": {sc.name: {"seed": int(sc.seed),
                                    "configs": {c: fingerprint(sc, c) for c in configs}}
                          for sc, configs in scenarios}}


def _planner_arguments(params) -> Dict[str, Any]:
    """What the planners are built from (the ROS adapter keys, which change nothing, left out),
    under the labels the fingerprints have always used: a configuration written in the ROS
    shape has the fingerprint of the same configuration in the former global / local / tracker
    shape, so ``--resume`` reuses the episodes of a folder written before the change."""
    from orchard_plugins.planner_config import split_planner_params

    args = split_planner_params(params)

    def with_preset(preset, kwargs):
        return kwargs if preset is None else {"preset": preset, **kwargs}

    return {"global": with_preset(args.astar_preset, args.astar),
            "local": with_preset(args.dwa_preset, args.dwa), "tracker": args.tracker}


def _plain(value):
    import dataclasses

    if dataclasses.is_dataclass(value):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _decision(ms) -> Optional[list]:
    if ms is None:
        return None
    return [None if not math.isfinite(x) else round(float(x), 5)
            for x in np.asarray(ms, float).ravel()]


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def record_problem(rec) -> Optional[str]:
    """What makes an ``episodes.jsonl`` record unusable (the field and what it holds), or None.
    A record is JSON written by this module, but a file edited, merged or written by another
    version can hold any JSON; such a record is skipped and its episode runs again rather than
    failing deep in the report."""
    if not isinstance(rec, dict):
        return f"expected a JSON object, got {type(rec).__name__}"
    for name in ("scenario", "config"):
        if not isinstance(rec.get(name), str):
            return f"{name}: expected a string, got {rec.get(name)!r:.40}"
    seed = rec.get("seed")
    if not isinstance(seed, int) or isinstance(seed, bool):
        return f"seed: expected an integer, got {seed!r:.40}"
    figs = rec.get("figures")
    if not isinstance(figs, dict):
        return f"figures: expected a mapping of figures, got {figs!r:.40}"
    from .metrics import FIGURES, RATE_FIGURES, WORST_FIGURES

    numeric = set(FIGURES) | set(RATE_FIGURES) | set(WORST_FIGURES) | {"trunk_collisions"}
    for k, v in figs.items():
        if k in numeric and v is not None and not _number(v):
            return f"figures.{k}: expected a number or null, got {v!r:.40}"
        if isinstance(v, dict):
            return f"figures.{k}: expected a number, string or list, got a mapping"
    ms = rec.get("decision_ms")
    if ms is not None and not (isinstance(ms, list) and all(x is None or _number(x) for x in ms)):
        return f"decision_ms: expected a list of numbers, got {ms!r:.40}"
    if rec.get("bag") is not None and not isinstance(rec["bag"], str):
        return f"bag: expected a path or null, got {rec['bag']!r:.40}"
    for name in ("wall_s", "cpu_s"):
        if name in rec and not _number(rec[name]):
            return f"{name}: expected a number, got {rec[name]!r:.40}"
    return None


class EpisodeStore:
    """``DIR/episodes.jsonl``, appended to line by line (flushed after every episode).

    ``resume=False`` starts the file anew; ``resume=True`` loads the episodes already there
    (a torn last line from a killed run is skipped) and appends after them.
    """

    def __init__(self, out_dir, *, resume: bool = False):
        self.path = pathlib.Path(out_dir) / EPISODES_FILE
        self.resume = resume
        self.done: Dict[Key, Dict[str, Any]] = {}
        self.skipped_lines = 0
        self.problems: List[Tuple[int, str]] = []   #: (line number, why it was skipped)
        if resume:
            self._load()
        elif self.path.exists():
            self.path.unlink()
        self._fh = None

    def _load(self) -> None:
        if not self.path.exists():
            return
        with self.path.open() as fh:
            for number, line in enumerate(fh, 1):
                if not line.strip():
                    continue
                try:
                    rec = json.loads(line)
                except ValueError:
                    rec, problem = None, "not a JSON record (cut short by a kill?)"
                else:
                    problem = record_problem(rec)
                if problem is not None:
                    self.skipped_lines += 1
                    self.problems.append((number, problem))
                    continue
                self.done[(rec["scenario"], rec["config"], rec["seed"])] = rec

    def claim(self, identity: Dict[str, Any]) -> None:
        """Record which run this folder holds (``RUN_FILE``) before any episode runs; on resume
        first refuse a folder that holds another run (another kind, scenario or suite, another
        first seed, a configuration with other parameters, another sweep), so that its
        episodes, results and ranking are never appended to or replaced."""
        folder = self.path.parent
        run_file = folder / RUN_FILE
        if self.resume:
            old = None
            if run_file.exists():
                try:
                    old = json.loads(run_file.read_text())
                    if not isinstance(old, dict):
                        raise ValueError
                except (OSError, ValueError):
                    raise StoreError(f"--resume {folder}: {RUN_FILE} is damaged; resume only a "
                                     f"folder written by bench or sweep (or use a new --out)"
                                     ) from None
                _same_run(folder, old, identity)
                merged = dict(identity, scenarios={
                    n: {"seed": v["seed"], "configs": {
                        **(old.get("scenarios", {}).get(n, {}).get("configs") or {}),
                        **v["configs"]}} for n, v in identity["scenarios"].items()})
                identity = merged
            else:
                self._legacy_check(folder, identity)
        folder.mkdir(parents=True, exist_ok=True)
        tmp = run_file.with_name(f".{RUN_FILE}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps(identity, indent=1, sort_keys=True) + "\n")
        os.replace(tmp, run_file)

    def _legacy_check(self, folder: pathlib.Path, identity: Dict[str, Any]) -> None:
        """A folder written before ``RUN_FILE`` existed: its kind from the files a sweep or a
        bench writes, its scenarios from its episodes."""
        kind = identity["kind"]
        if kind == "bench" and (folder / "sweep.json").exists():
            raise StoreError(_other(folder, "a sweep", kind))
        if kind == "sweep" and (folder / "results.json").exists() and not (
                folder / "sweep.json").exists():
            raise StoreError(_other(folder, "a bench run", kind))
        foreign = sorted({k[0] for k in self.done} - set(identity["scenarios"]))
        if foreign:
            raise StoreError(f"--resume {folder}: the folder holds episodes of scenario "
                             f"{', '.join(foreign)}, not of {', '.join(identity['scenarios'])}; "
                             f"resume only the same run (or use a new --out)")

    def get(self, scenario, config: str, seed: int) -> Optional[Dict[str, Any]]:
        """The stored record of this episode, or None; a record of the same key made with other
        parameters is refused (:class:`StoreError`)."""
        rec = self.done.get((scenario.name, config, int(seed)))
        if rec is None:
            return None
        fp = fingerprint(scenario, config)
        if rec.get("fp") != fp:
            raise StoreError(f"{self.path}: {scenario.name} / {config} / seed {seed} was run with "
                             f"another scenario file or other parameters; resume only the same "
                             f"run (or use a new --out)")
        return rec

    def append(self, scenario, result) -> Dict[str, Any]:
        """Write one finished episode (an ``EpisodeResult``) and return its stored record."""
        rec = {"scenario": scenario.name, "config": result.config, "seed": int(result.seed),
               "fp": fingerprint(scenario, result.config), "figures": clean(result.figures),
               "decision_ms": _decision(result.decision_ms), "bag": result.bag,
               "wall_s": float(result.wall_s), "cpu_s": float(result.cpu_s)}
        line = json.dumps(rec, allow_nan=False)
        if self._fh is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._fh = self.path.open("a")
        self._fh.write(line + "\n")
        self._fh.flush()
        rec = json.loads(line)
        self.done[(rec["scenario"], rec["config"], rec["seed"])] = rec
        return rec

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _other(folder, holds: str, kind: str) -> str:
    return (f"--resume {folder}: the folder holds {holds}, not a {kind} run; resume it with the "
            f"command that wrote it (or use a new --out)")


def _same_run(folder, old: Dict[str, Any], new: Dict[str, Any]) -> None:
    """Refuse (StoreError) when ``old`` (the folder's RUN_FILE) is not the run ``new``."""
    kind, name = old.get("kind"), old.get("name")
    what = f"a {kind} of {name}" if kind == "sweep" else f"the bench run of {name}"
    if kind != new["kind"]:
        raise StoreError(_other(folder, what, new["kind"]))
    if name != new["name"]:
        raise StoreError(f"--resume {folder}: the folder holds {what}, not of {new['name']}; "
                         f"resume only the same run (or use a new --out)")
    if old.get("search") != new.get("search"):
        raise StoreError(f"--resume {folder}: the folder holds another sweep of {name} (other "
                         f"parameters to search or other search settings); resume only the same "
                         f"sweep (or use a new --out)")
    scen = old.get("scenarios") or {}
    if set(scen) != set(new["scenarios"]):
        raise StoreError(f"--resume {folder}: the folder's run has the scenarios "
                         f"{', '.join(sorted(scen))}, not {', '.join(sorted(new['scenarios']))}; "
                         f"resume only the same run (or use a new --out)")
    for sname, v in new["scenarios"].items():
        was = scen[sname] or {}
        if was.get("seed") != v["seed"]:
            raise StoreError(f"--resume {folder}: {sname} was run from seed {was.get('seed')}, "
                             f"not {v['seed']}; resume only the same run (or use a new --out)")
        for cname, fp in v["configs"].items():
            old_fp = (was.get("configs") or {}).get(cname)
            if old_fp is not None and old_fp != fp:
                raise StoreError(f"--resume {folder}: {sname} / {cname} was run with another "
                                 f"scenario file or other parameters; resume only the same run "
                                 f"(or use a new --out)")


def records(path) -> Iterable[Dict[str, Any]]:
    """Every readable record of an ``episodes.jsonl`` file."""
    store = EpisodeStore(pathlib.Path(path).parent, resume=True)
    return list(store.done.values())
