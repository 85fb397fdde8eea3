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
import pathlib
from typing import Any, Dict, Iterable, Optional, Tuple

import numpy as np

__all__ = ["EPISODES_FILE", "EpisodeStore", "StoreError", "clean", "fingerprint"]

EPISODES_FILE = "episodes.jsonl"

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
    sim, route, reference and obstacles, and the configuration's planner parameters."""
    cfg = scenario.configs[config]
    doc = {k: getattr(scenario, k) for k in (
        "nominal_speed", "time_limit_factor", "goal_tolerance_xy", "goal_tolerance_yaw", "world",
        "robot", "sensor", "costmap", "sim", "route", "reference", "obstacles")}
    doc["planner"] = _planner_arguments(cfg.planner_params())
    text = json.dumps(clean(_plain(doc)), sort_keys=True, default=str)
    return hashlib.sha1(text.encode()).hexdigest()[:16]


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


class EpisodeStore:
    """``DIR/episodes.jsonl``, appended to line by line (flushed after every episode).

    ``resume=False`` starts the file anew; ``resume=True`` loads the episodes already there
    (a torn last line from a killed run is skipped) and appends after them.
    """

    def __init__(self, out_dir, *, resume: bool = False):
        self.path = pathlib.Path(out_dir) / EPISODES_FILE
        self.done: Dict[Key, Dict[str, Any]] = {}
        self.skipped_lines = 0
        if resume:
            self._load()
        elif self.path.exists():
            self.path.unlink()
        self._fh = None

    def _load(self) -> None:
        if not self.path.exists():
            return
        with self.path.open() as fh:
            for line in fh:
                try:
                    rec = json.loads(line)
                    key = (str(rec["scenario"]), str(rec["config"]), int(rec["seed"]))
                    rec["figures"]
                except (ValueError, KeyError, TypeError):
                    self.skipped_lines += 1
                    continue
                self.done[key] = rec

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


def records(path) -> Iterable[Dict[str, Any]]:
    """Every readable record of an ``episodes.jsonl`` file."""
    store = EpisodeStore(pathlib.Path(path).parent, resume=True)
    return list(store.done.values())
