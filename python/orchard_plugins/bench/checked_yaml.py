"""A checked reader over YAML mappings, for the benchmark's input files (scenarios, suites,
sweeps): typed getters with defaults, rejection of unknown keys, and one error type,
:class:`ScenarioError`, whose message names the file and the field path
(``scenarios/s3.yaml: obstacles[0].speed: expected a number, got 'fast'``)."""
from __future__ import annotations

import math
import pathlib
from typing import Any, Dict, Optional, Sequence, Tuple

import yaml

from ..textio import NotUtf8Error, read_utf8

__all__ = ["ScenarioError", "Section", "REQUIRED", "describe", "is_number", "check_number",
           "check_point", "plain_name", "read_yaml"]


class ScenarioError(ValueError):
    """A scenario file is malformed; the message is ``SOURCE: FIELD.PATH: what is wrong``."""

    def __init__(self, source: str, path: str, message: str):
        self.source = source
        self.path = path
        self.problem = message
        super().__init__(f"{source}: {path}: {message}" if path else f"{source}: {message}")


#: The default of a field that must be given (a missing one is an error).
REQUIRED = object()


def describe(value: Any) -> str:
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


def is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


class Section:
    """A mapping being read; remembers which keys were used so the rest can be rejected."""

    def __init__(self, data: Any, path: str, source: str):
        self.source = source
        self.path = path
        if not isinstance(data, dict):
            self.fail("", f"expected a mapping, got {describe(data)}")
        for key in data:
            if not isinstance(key, str):
                self.fail("", f"keys must be strings, got {describe(key)}")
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

    def raw(self, key: str, default: Any = REQUIRED) -> Any:
        self.used.add(key)
        if key not in self.data:
            if default is REQUIRED:
                self.fail(key, "missing required field")
            return default
        return self.data[key]

    def number(self, key: str, default: Any = REQUIRED, *, minimum: Optional[float] = None,
               maximum: Optional[float] = None, positive: bool = False, integer: bool = False):
        value = self.raw(key, default)
        if value is default and default is not REQUIRED:
            return value
        return check_number(value, self.source, self.at(key), minimum=minimum, maximum=maximum,
                            positive=positive, integer=integer)

    def string(self, key: str, default: Any = REQUIRED, choices: Optional[Sequence[str]] = None):
        value = self.raw(key, default)
        if value is default and default is not REQUIRED:
            return value
        if not isinstance(value, str):
            self.fail(key, f"expected a string, got {describe(value)}")
        if choices is not None and value not in choices:
            self.fail(key, f"expected one of {', '.join(choices)}, got {value!r}")
        return value

    def boolean(self, key: str, default: Any = REQUIRED) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            self.fail(key, f"expected true or false, got {describe(value)}")
        return value

    def mapping(self, key: str, default: Any = REQUIRED) -> Dict[str, Any]:
        value = self.raw(key, default)
        if value is None:
            value = {}
        if not isinstance(value, dict):
            self.fail(key, f"expected a mapping, got {describe(value)}")
        for name in value:
            if not isinstance(name, str):
                self.fail(key, f"keys must be strings, got {describe(name)}")
        return dict(value)

    def section(self, key: str, default: Any = REQUIRED) -> "Section":
        return Section(self.mapping(key, default), self.at(key), self.source)

    def point(self, key: str, default: Any = REQUIRED, size: Tuple[int, ...] = (2,)):
        value = self.raw(key, default)
        if value is default and default is not REQUIRED:
            return value
        return check_point(value, self.source, self.at(key), size)

    def finish(self):
        unknown = [k for k in self.data if k not in self.used]
        if unknown:
            known = ", ".join(sorted(self.used))
            self.fail(unknown[0], f"unknown key (known keys here: {known})")


def check_number(value, source, path, *, minimum=None, maximum=None, positive=False,
                 integer=False):
    what = "an integer" if integer else "a number"
    if not is_number(value):
        raise ScenarioError(source, path, f"expected {what}, got {describe(value)}")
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


def check_point(value, source, path, sizes=(2,)):
    if not isinstance(value, (list, tuple)) or len(value) not in sizes:
        want = " or ".join({2: "[x, y]", 3: "[x, y, yaw]"}[n] for n in sizes)
        raise ScenarioError(source, path, f"expected {want}, got {describe(value)}")
    return tuple(check_number(v, source, f"{path}[{i}]") for i, v in enumerate(value))


def plain_name(sec: "Section", key: str, default: str) -> str:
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
