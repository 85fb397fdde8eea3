"""Progress of a weeding job, persisted so an executive resumes without re-doing passes.

The file (JSON, written atomically: a temporary file then ``os.replace``) holds the route's
digest, the passes done, the passes skipped once (blocked: their goal aborted after the
navigation's recovery) and the passes that failed again on their retry. The order of work: the
route's passes in order, skipping the done and the skipped ones; when none is left, every
skipped pass once more, in order; a pass that fails on its retry is reported as failed. A file
for another route (a different digest) is not resumed: the job starts afresh.

It also holds what the tool weeded, by the executive's own pose estimate: per row the weeded
intervals along it (``add_weeded``, as each pass or patch pass completes), from which the patch
passes over what was missed are planned at the end of the route (``cover.patch``), and whether
they have been driven (``patched``): a restart neither re-weeds what is recorded nor patches
twice.
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Dict, List, Optional

__all__ = ["JobProgress", "route_digest"]


def route_digest(route_dict: dict) -> str:
    """A digest of a route's passes (order, pass, direction, entry, exit)."""
    key = json.dumps([[p["pass"], p["direction"], p["entry"], p["exit"]] for p in route_dict["passes"]])
    return hashlib.sha1(key.encode()).hexdigest()[:16]


class JobProgress:
    """Which passes of a route are done, skipped or failed, kept in ``path``."""

    def __init__(self, path, n_passes: int, digest: str):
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
        if self.path.is_file():
            try:
                d = json.loads(self.path.read_text())
            except (OSError, ValueError):
                d = None
            if isinstance(d, dict) and d.get("digest") == digest and d.get("passes") == self.n:
                self.done = [int(k) for k in d.get("done", [])]
                self.skipped = [int(k) for k in d.get("skipped", [])]
                self.failed = [int(k) for k in d.get("failed", [])]
                try:
                    self.weeded = {int(r): [[float(a), float(b)] for a, b in iv]
                                   for r, iv in (d.get("weeded") or {}).items()}
                except (TypeError, ValueError):
                    self.weeded = {}     # a damaged record: the spans count as missed, and are patched
                self.patched = bool(d.get("patched", False))
                self.patch_report = dict(d.get("patch_report") or {})
                self.resumed = True

    def _save(self):
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_suffix(self.path.suffix + ".tmp")
        tmp.write_text(json.dumps({"digest": self.digest, "passes": self.n, "done": self.done,
                                   "skipped": self.skipped, "failed": self.failed,
                                   "weeded": {str(r): iv for r, iv in sorted(self.weeded.items())},
                                   "patched": self.patched, "patch_report": self.patch_report}))
        os.replace(tmp, self.path)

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
                **({"patches": self.patch_report} if self.patched else {})}
