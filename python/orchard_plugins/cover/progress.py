"""Progress of a weeding job, persisted so an executive resumes without re-doing passes.

The file (JSON) holds the route's digest, the passes done, the passes skipped once (blocked:
their goal aborted after the navigation's recovery) and the passes that failed again on their
retry. The order of work: the route's passes in order, skipping the done and the skipped ones;
when none is left, every skipped pass once more, in order; a pass that fails on its retry is
reported as failed.

It also holds what the tool weeded, by the executive's own pose estimate: per row the weeded
intervals along it (``add_weeded``, as each pass or patch pass completes), from which the patch
passes over what was missed are planned at the end of the route (``cover.patch``), and whether
they have been driven (``patched``): a restart neither re-weeds what is recorded nor patches
twice.

A robot loses power at any moment, and a restarted executive must neither crash on what it
finds nor trust a record it cannot vouch for:

- every write is atomic: a temporary file in the same folder, flushed and fsynced, then
  ``os.replace`` (and the folder fsynced), so the file is always the old record or the new one;
- the record is read strictly (types, ranges, consistency): a value that is not exactly what
  this module writes (``"false"`` for a flag, 0.7 for a pass, a pass the route does not have)
  makes the whole file damaged, never a guess;
- a damaged file (unreadable, truncated, empty, not JSON, wrong types, another route's digest)
  is kept aside as ``NAME.damaged-<UTC time>``, said in the log (``log``) and in ``summary()``
  (``damaged``, ``set_aside``), and the job starts afresh;
- a path that cannot hold the file (a directory, a folder that cannot be created or written)
  raises ``ProgressFileError`` in the constructor, before the job drives anything.

``check_route`` refuses a route.json an executive cannot drive pass by pass (empty poses, fewer
pass segments than passes, a pass naming a row the route does not have, a one-point row ...),
with a message naming the problem; ``route_digest`` keys the file to the route and its tool.
"""
from __future__ import annotations

import hashlib
import json
import logging
import math
import os
import time
from pathlib import Path
from typing import Callable, Dict, List, Optional

__all__ = ["JobProgress", "ProgressFileError", "route_digest", "check_route", "read_route_json"]

_KEYS = {"digest", "passes", "done", "skipped", "failed", "weeded", "patched", "patch_report"}


class ProgressFileError(ValueError):
    """A progress file path that cannot hold the job's progress (a directory, an unwritable
    folder, ...)."""


def route_digest(route_dict: dict) -> str:
    """A digest of a route's passes (order, pass, direction, rows, entry, exit) and its tool
    (side, reach, width): a progress record is only resumed for the very route and tool it was
    made with (a wider head or another side weeds other spans)."""
    tool = route_dict.get("tool") or {}
    key = json.dumps({"passes": [[p["pass"], p["direction"], p.get("rows"), p["entry"], p["exit"]]
                                 for p in route_dict["passes"]],
                      "tool": {k: tool[k] for k in sorted(tool)}}, sort_keys=True)
    return hashlib.sha1(key.encode()).hexdigest()[:16]


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def read_route_json(path) -> dict:
    """route.json read and checked (``check_route``); ValueError (a RouteError when it is JSON
    but not a drivable route) whose message names the file."""
    from .route import RouteError
    p = Path(path)
    try:
        text = p.read_text()
    except IsADirectoryError:
        raise ValueError(f"{p} is a directory, not a route.json") from None
    except UnicodeDecodeError:
        raise ValueError(f"{p.name} is not JSON: not UTF-8 text ({p})") from None
    except OSError as err:
        raise ValueError(f"cannot read {p}: {err.strerror or err}") from None
    try:
        d = json.loads(text)
    except ValueError as err:
        raise ValueError(f"{p.name} is not JSON: {err} ({p})") from None
    try:
        check_route(d)
    except RouteError as err:
        raise RouteError(f"{p}: {err}") from None
    return d


def check_route(d) -> None:
    """Raises RouteError naming the problem when ``d`` (a route.json's content) cannot be driven
    and measured pass by pass: its passes and its pass segments must pair one to one, each pass
    must name rows the route has, each segment must have poses (x, y, yaw) and a tool flag per
    pose, each row a line of at least two distinct points, the tool a side, reach and width."""
    from .route import SIDES, RouteError

    def fail(msg):
        raise RouteError(msg)
    if not isinstance(d, dict):
        fail(f"not a route: a {type(d).__name__}, not a mapping")
    for k in ("tool", "rows", "passes", "segments"):
        if k not in d:
            fail(f"not a route: no '{k}'")
    for k in ("rows", "passes", "segments"):
        if not isinstance(d[k], list):
            fail(f"not a route: '{k}' is a {type(d[k]).__name__}, not a list")
    t = d["tool"]
    if not isinstance(t, dict):
        fail(f"tool is a {type(t).__name__}, not a mapping")
    if t.get("side") not in SIDES:
        fail(f"tool side must be one of {SIDES}, got {t.get('side')!r}")
    for k in ("reach", "width"):
        if not (_is_num(t.get(k)) and t[k] > 0):
            fail(f"tool {k} must be a number > 0, got {t.get(k)!r}")
    rows = d["rows"]
    if not rows:
        fail("the route has no rows")
    for i, r in enumerate(rows):
        pts = r.get("points") if isinstance(r, dict) else None
        if not isinstance(pts, list) or not all(isinstance(q, list) and len(q) == 2 and all(map(_is_num, q))
                                                for q in pts):
            fail(f"row {i}: 'points' must be a list of [x, y] numbers")
        if len(pts) < 2:
            fail(f"row {i} has {len(pts)} point(s): a row is a line of at least 2")
        if math.hypot(pts[-1][0] - pts[0][0], pts[-1][1] - pts[0][1]) < 1e-6:
            fail(f"row {i} has no length: its first and last points coincide")
    segs = d["segments"]
    for j, s in enumerate(segs):
        if not isinstance(s, dict) or not isinstance(s.get("kind"), str):
            fail(f"segment {j} is not a segment (a mapping with a 'kind')")
        poses, on = s.get("poses"), s.get("tool_on")
        if not isinstance(poses, list) or not poses:
            fail(f"segment {j} ({s['kind']}) has no poses")
        if not all(isinstance(q, list) and len(q) == 3 and all(map(_is_num, q)) for q in poses):
            fail(f"segment {j} ({s['kind']}): poses must be [x, y, yaw] numbers")
        if not isinstance(on, list) or len(on) != len(poses) or not all(isinstance(v, bool) for v in on):
            fail(f"segment {j} ({s['kind']}): tool_on must be one true/false per pose "
                 f"({len(poses)} poses, got {len(on) if isinstance(on, list) else on!r})")
        if not _is_num(s.get("length_m", 0.0)):
            fail(f"segment {j} ({s['kind']}): length_m must be a number")
    pass_segs = [s for s in segs if s["kind"] == "pass"]
    passes = d["passes"]
    if not passes:
        fail("the route has no passes")
    if len(pass_segs) != len(passes):
        fail(f"{len(passes)} passes but {len(pass_segs)} pass segments: each pass needs its segment")
    for k, (p, s) in enumerate(zip(passes, pass_segs)):
        if not isinstance(p, dict):
            fail(f"pass {k} is not a mapping")
        for key in ("pass", "direction"):
            if not _is_int(p.get(key)):
                fail(f"pass {k}: '{key}' must be an integer, got {p.get(key)!r}")
        if p["direction"] not in (-1, 1):
            fail(f"pass {k}: direction must be 1 or -1, got {p['direction']}")
        if "order" in p and p["order"] != k:
            fail(f"pass {k}: 'order' is {p['order']!r}, not its place in the list")
        pr = p.get("rows")
        if not isinstance(pr, list) or not all(_is_int(r) for r in pr):
            fail(f"pass {k}: 'rows' must be a list of row numbers")
        bad = [r for r in pr if not 0 <= r < len(rows)]
        if bad:
            fail(f"pass {k} names row {bad[0]}: the route has rows 0-{len(rows) - 1}")
        for key, q in (("entry", s["poses"][0]), ("exit", s["poses"][-1])):
            v = p.get(key)
            if not (isinstance(v, list) and len(v) == 2 and all(map(_is_num, v))):
                fail(f"pass {k}: '{key}' must be [x, y]")
            if math.hypot(v[0] - q[0], v[1] - q[1]) > 0.05:
                fail(f"pass {k}: its {key} ({v[0]:.2f}, {v[1]:.2f}) is not where its segment "
                     f"{'starts' if key == 'entry' else 'ends'} ({q[0]:.2f}, {q[1]:.2f})")


class JobProgress:
    """Which passes of a route are done, skipped or failed, kept in ``path``.

    ``log``: called with one line when a damaged record is set aside (the node passes
    ``rospy.logwarn``; default: this module's logger). After construction ``damaged`` is the
    reason the record found was not resumed (None: none, or none was found) and ``set_aside``
    the path it was moved to."""

    def __init__(self, path, n_passes: int, digest: str, log: Optional[Callable[[str], None]] = None):
        self.path = Path(path)
        self.n = int(n_passes)
        self.digest = digest
        self.done: List[int] = []
        self.skipped: List[int] = []
        self.failed: List[int] = []
        self.weeded: Dict[int, List[List[float]]] = {}   #: row -> [[s0, s1], ...] [m] weeded
        self.patched = False                                 #: the patch passes have been driven
        self.patch_report: dict = {}                         #: what the patch passes did
        self.resumed = False
        self.damaged: Optional[str] = None
        self.set_aside: Optional[Path] = None
        self._log = log or logging.getLogger(__name__).warning
        self._check_path()
        if not self.path.exists():
            return
        try:
            d = json.loads(self.path.read_text())
        except UnicodeDecodeError:
            return self._reject("not UTF-8 text")
        except ValueError as err:
            return self._reject("empty" if not self.path.stat().st_size else f"not JSON ({err})")
        except OSError as err:
            raise ProgressFileError(f"progress file {self.path}: cannot read it: {err.strerror or err}") from None
        why = self._load(d)
        if why:
            self._reject(why)

    def _check_path(self):
        """The file's folder exists (created) and takes a new file; the path is not a folder."""
        p = self.path
        if p.is_dir():
            raise ProgressFileError(f"progress file {p} is a directory")
        if p.exists() and not p.is_file():
            raise ProgressFileError(f"progress file {p} is not a regular file")
        try:
            p.parent.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise ProgressFileError(f"progress file {p}: cannot create its folder {p.parent}: "
                                    f"{err.strerror or err}") from None
        if not os.access(p.parent, os.W_OK | os.X_OK):
            raise ProgressFileError(f"progress file {p}: its folder {p.parent} is not writable")
        if p.exists() and not os.access(p, os.R_OK):
            raise ProgressFileError(f"progress file {p} is not readable")

    def _load(self, d) -> Optional[str]:
        """Takes the record ``d`` when it is exactly what ``_save`` writes for this route; else
        the reason it is not (nothing taken)."""
        if not isinstance(d, dict):
            return f"not a progress record (a {type(d).__name__})"
        extra = sorted(set(d) - _KEYS)
        if extra:
            return f"unknown field(s) {extra}"
        if d.get("digest") != self.digest:
            return f"another route's record (digest {d.get('digest')!r}, this route's {self.digest})"
        if not _is_int(d.get("passes")) or d["passes"] != self.n:
            return f"'passes' is {d.get('passes')!r}, the route has {self.n}"
        lists = {}
        for k in ("done", "skipped", "failed"):
            v = d.get(k, [])
            if not isinstance(v, list) or not all(_is_int(x) for x in v):
                return f"'{k}' must be a list of pass numbers, got {v!r}"
            bad = [x for x in v if not 0 <= x < self.n]
            if bad:
                return f"'{k}' names pass {bad[0]}: the route has passes 0-{self.n - 1}"
            if len(set(v)) != len(v):
                return f"'{k}' names a pass twice: {v}"
            lists[k] = v
        if not set(lists["failed"]) <= set(lists["skipped"]):
            return "'failed' names a pass that was never skipped"
        if set(lists["failed"]) & set(lists["done"]):
            return "a pass is both done and failed"
        w = d.get("weeded", {})
        if not isinstance(w, dict):
            return f"'weeded' must be a mapping row -> intervals, got {w!r}"
        weeded = {}
        for r, iv in w.items():
            if not (isinstance(r, str) and r.isdigit()):
                return f"'weeded' row {r!r} is not a row number"
            if not isinstance(iv, list) or not all(isinstance(x, list) and len(x) == 2 and all(map(_is_num, x))
                                                   and x[0] <= x[1] for x in iv):
                return f"'weeded' row {r}: intervals must be [from, to] numbers, got {iv!r}"
            weeded[int(r)] = [[float(a), float(b)] for a, b in iv]
        patched = d.get("patched", False)
        if not isinstance(patched, bool):
            return f"'patched' must be true or false, got {patched!r}"
        rep = d.get("patch_report", {})
        if not isinstance(rep, dict):
            return f"'patch_report' must be a mapping, got {rep!r}"
        self.done, self.skipped, self.failed = list(lists["done"]), list(lists["skipped"]), list(lists["failed"])
        self.weeded, self.patched, self.patch_report = weeded, patched, dict(rep)
        self.resumed = True
        return None

    def _reject(self, why: str):
        """Keeps the record aside (never overwritten by this job's first pass) and says so."""
        stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
        aside = self.path.with_name(f"{self.path.name}.damaged-{stamp}")
        i = 1
        while aside.exists():
            aside = self.path.with_name(f"{self.path.name}.damaged-{stamp}-{i}")
            i += 1
        try:
            os.replace(self.path, aside)
        except OSError as err:
            raise ProgressFileError(f"progress file {self.path} is damaged ({why}) and cannot be moved "
                                    f"aside: {err.strerror or err}") from None
        self.damaged, self.set_aside = why, aside
        self._log(f"progress file {self.path} not resumed: {why}; kept as {aside.name}, the job starts afresh")

    def _save(self):
        record = json.dumps({"digest": self.digest, "passes": self.n, "done": self.done,
                             "skipped": self.skipped, "failed": self.failed,
                             "weeded": {str(r): iv for r, iv in sorted(self.weeded.items())},
                             "patched": self.patched, "patch_report": self.patch_report})
        tmp = self.path.with_name(self.path.name + ".tmp")
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        try:
            with os.fdopen(fd, "w") as f:
                f.write(record)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, self.path)
        except BaseException:
            try:
                tmp.unlink()
            except OSError:
                pass
            raise
        try:                 # the rename itself survives a power cut once the folder is synced
            dfd = os.open(self.path.parent, os.O_RDONLY)
        except OSError:
            return
        try:
            os.fsync(dfd)
        except OSError:
            pass
        finally:
            os.close(dfd)

    def next_pass(self) -> Optional[int]:
        """The pass to drive next, or None when every pass is done or failed."""
        for k in range(self.n):
            if k not in self.done and k not in self.skipped and k not in self.failed:
                return k
        for k in self.skipped:
            if k not in self.done and k not in self.failed:
                return k
        return None

    def is_retry(self, k: int) -> bool:
        return k in self.skipped

    def mark_done(self, k: int, weeded: Optional[dict] = None):
        """Pass ``k`` is done; ``weeded``: the intervals its tool weeded (``add_weeded``)."""
        if k not in self.done:
            self.done.append(int(k))
        if weeded:
            self.add_weeded(weeded, save=False)
        self._save()

    def mark_blocked(self, k: int):
        """A pass whose goal aborted: skipped the first time (retried at the end), failed the second."""
        if k in self.skipped:
            if k not in self.failed:
                self.failed.append(int(k))
        else:
            self.skipped.append(int(k))
        self._save()

    def add_weeded(self, intervals: dict, save: bool = True):
        """Adds weeded intervals ({row: [[s0, s1], ...]} [m]) and merges each row's."""
        for r, iv in intervals.items():
            allv = sorted(self.weeded.get(int(r), []) + [[float(a), float(b)] for a, b in iv])
            merged: List[List[float]] = []
            for a, b in allv:
                if merged and a <= merged[-1][1] + 1e-9:
                    merged[-1][1] = max(merged[-1][1], b)
                else:
                    merged.append([a, b])
            self.weeded[int(r)] = merged
        if save:
            self._save()

    def mark_patched(self, report: dict):
        """The patch passes are driven: ``report`` (planned, done, failed, still missed) kept."""
        self.patched = True
        self.patch_report = dict(report)
        self._save()

    @property
    def finished(self) -> bool:
        return self.next_pass() is None

    def summary(self) -> dict:
        return {"passes": self.n, "done": sorted(self.done),
                "skipped_then_done": sorted(k for k in self.skipped if k in self.done),
                "failed": sorted(self.failed), "resumed": self.resumed,
                **({"damaged": self.damaged, "set_aside": str(self.set_aside)} if self.damaged else {}),
                **({"patches": self.patch_report} if self.patched else {})}
