"""Scenario sections checked against the simulator's own parameter dataclasses (``OrchardSpec``,
``ObstacleSpec``, ...): the keys, their types and the sign of numbers come from the dataclass
fields and annotations, and the dataclass's ``validate()`` has the last word, so the scenario
schema follows the simulator instead of repeating it."""
from __future__ import annotations

import re
from typing import Any, Dict

from .checked_yaml import ScenarioError, Section, check_number, describe, is_number

__all__ = ["check_fields", "SIGNED_FIELDS", "NULLABLE_FIELDS"]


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
        lo, hi = (check_number(v, source, f"{path}[{i}]", minimum=minimum)
                  for i, v in enumerate(value))
        if lo > hi:
            raise ScenarioError(source, path, f"range low {lo:g} is above high {hi:g}")
        return [lo, hi]
    if not is_number(value):
        raise ScenarioError(source, path, f"expected a number or [low, high], got "
                                          f"{describe(value)}")
    return check_number(value, source, path, minimum=minimum)


def check_fields(data: Any, cls, source: str, path: str) -> Dict[str, Any]:
    """Check a mapping against the fields of a simulator dataclass ``cls`` and return it.

    Unknown keys, wrong types (from the field annotations: ``int``, ``float``,
    ``Optional[float]``, ``str``, ``bool``, ``Range`` = number or [low, high], ``List[X]`` of
    nested dataclasses) and negative sizes/speeds/times raise :class:`ScenarioError` naming the
    field path. Finally ``cls.validate()`` runs and its ValueError is reported at ``path``.
    """
    import dataclasses

    sec = Section(data, path, source)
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
                sec.fail(key, f"expected true or false, got {describe(value)}")
        elif ann == "int":
            value = check_number(value, source, where, integer=True,
                                 minimum=None if signed else 0)
        elif ann in ("float", "Optional[float]"):
            if value is None and (ann != "float" or default is None):
                pass
            else:
                value = check_number(value, source, where, minimum=None if signed else 0.0)
        elif ann == "Range":
            value = _check_range(value, source, where, signed=signed,
                                 nullable=default is None or key in NULLABLE_FIELDS)
        elif ann == "str":
            if not isinstance(value, str):
                sec.fail(key, f"expected a string, got {describe(value)}")
        elif ann.startswith("List[") and ann[5:-1] in _nested_types(cls):
            if not isinstance(value, list):
                sec.fail(key, f"expected a list, got {describe(value)}")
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
