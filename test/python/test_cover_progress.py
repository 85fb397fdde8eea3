"""Persisted job progress: resume without re-doing passes, blocked passes retried at the end."""
import json

from orchard_plugins.cover.progress import JobProgress, route_digest

ROUTE = {"passes": [{"pass": p, "direction": 1, "entry": [0, p], "exit": [9, p]} for p in range(4)]}


def test_resume_after_restart_does_not_redo_passes(tmp_path):
    f = tmp_path / "job.json"
    a = JobProgress(f, 4, route_digest(ROUTE))
    assert not a.resumed and a.next_pass() == 0
    a.mark_done(0)
    a.mark_done(1)
    # killed while driving pass 2: a new executive reads the file
    b = JobProgress(f, 4, route_digest(ROUTE))
    assert b.resumed and b.next_pass() == 2
    b.mark_done(2)
    b.mark_done(3)
    assert b.finished and b.summary()["done"] == [0, 1, 2, 3]


def test_blocked_pass_is_retried_at_the_end_then_reported(tmp_path):
    f = tmp_path / "job.json"
    p = JobProgress(f, 4, route_digest(ROUTE))
    p.mark_done(0)
    p.mark_blocked(1)
    assert p.next_pass() == 2
    p.mark_done(2)
    p.mark_done(3)
    assert p.next_pass() == 1 and p.is_retry(1)
    p.mark_blocked(1)
    assert p.finished and p.summary()["failed"] == [1]
    q = JobProgress(f, 4, route_digest(ROUTE))       # the failure survives a restart too
    assert q.finished and q.summary()["failed"] == [1]


def test_other_route_or_broken_file_starts_afresh(tmp_path):
    f = tmp_path / "job.json"
    JobProgress(f, 4, route_digest(ROUTE)).mark_done(0)
    other = {"passes": ROUTE["passes"][::-1]}
    assert JobProgress(f, 4, route_digest(other)).next_pass() == 0
    f.write_text("{not json")
    p = JobProgress(f, 4, route_digest(ROUTE))
    assert not p.resumed and p.next_pass() == 0
    p.mark_done(0)
    assert json.loads(f.read_text())["done"] == [0]


# --------------------------------------------------------------------------- a record it cannot vouch for
import os
import signal
import time

import numpy as np
import pytest

from orchard_plugins.cover.progress import ProgressFileError


def _record(**over):
    d = {"digest": route_digest(ROUTE), "passes": 4, "done": [0, 1], "skipped": [], "failed": [],
         "weeded": {"0": [[0.0, 5.0]]}, "patched": False, "patch_report": {}}
    d.update(over)
    return d


@pytest.mark.parametrize("over", [
    {"done": ["x"]}, {"done": {"a": 1}}, {"done": None}, {"weeded": [[0, 1]]}, {"weeded": "abc"},
    {"patch_report": [1, 2]},
    # read as something else by a lenient reader: the patches skipped, passes rounded, a string split
    {"patched": "false"}, {"done": [0.7, 1.9]}, {"done": [99, -1]}, {"skipped": "01"},
    {"done": [True]}, {"weeded": {"0": [[5.0, 1.0]]}}, {"weeded": {"x": [[0, 1]]}}, {"failed": [2]},
    {"passes": "4"}, {"unknown": 1},
], ids=lambda o: repr(o))
def test_a_record_of_the_wrong_types_is_set_aside_not_crashed_on_nor_misread(tmp_path, over):
    f = tmp_path / "job.json"
    text = json.dumps(_record(**over))
    f.write_text(text)
    said = []
    p = JobProgress(f, 4, route_digest(ROUTE), log=said.append)
    assert not p.resumed and p.next_pass() == 0 and p.done == [] and p.patched is False
    assert p.damaged and p.set_aside.name.startswith("job.json.damaged-") and p.set_aside.read_text() == text
    assert not f.exists()
    assert len(said) == 1 and "not resumed" in said[0] and p.set_aside.name in said[0]
    s = p.summary()
    assert s["damaged"] == p.damaged and s["set_aside"] == str(p.set_aside)
    p.mark_done(0)                          # the job's first pass does not touch the record kept aside
    assert p.set_aside.read_text() == text and json.loads(f.read_text())["done"] == [0]


def test_a_well_formed_record_is_resumed_as_written(tmp_path):
    f = tmp_path / "job.json"
    f.write_text(json.dumps(_record(skipped=[2], failed=[2], patched=True, patch_report={"done": 1})))
    p = JobProgress(f, 4, route_digest(ROUTE), log=pytest.fail)
    assert p.resumed and p.damaged is None and p.done == [0, 1] and p.failed == [2] and p.patched is True
    assert p.weeded == {0: [[0.0, 5.0]]} and p.next_pass() == 3


@pytest.mark.parametrize("content", [b"", b'{"digest": "abc", "pas', b"\x00\xff garbage \x80", b"[1, 2]"],
                         ids=["empty", "truncated", "garbage", "a list"])
def test_a_damaged_file_is_kept_aside_and_said(tmp_path, content):
    f = tmp_path / "job.json"
    f.write_bytes(content)
    said = []
    p = JobProgress(f, 4, route_digest(ROUTE), log=said.append)
    assert not p.resumed and p.next_pass() == 0 and p.set_aside.read_bytes() == content
    assert said and p.summary()["damaged"]


def test_another_routes_record_is_kept_aside_not_overwritten(tmp_path):
    f = tmp_path / "job.json"
    JobProgress(f, 4, route_digest(ROUTE)).mark_done(0)
    before = f.read_text()
    other = {"passes": ROUTE["passes"][::-1]}
    said = []
    p = JobProgress(f, 4, route_digest(other), log=said.append)
    assert not p.resumed and "another route" in p.damaged and p.set_aside.read_text() == before
    p.mark_done(3)
    assert p.set_aside.read_text() == before


def test_the_digest_includes_the_tool():
    narrow = dict(ROUTE, tool={"side": "right", "reach": 1.2, "width": 0.3})
    wide = dict(ROUTE, tool={"side": "right", "reach": 1.2, "width": 1.0})
    left = dict(ROUTE, tool={"side": "left", "reach": 1.2, "width": 0.3})
    far = dict(ROUTE, tool={"side": "right", "reach": 1.5, "width": 0.3})
    assert len({route_digest(r) for r in (narrow, wide, left, far)}) == 4
    assert route_digest(narrow) == route_digest(json.loads(json.dumps(narrow)))


def test_a_progress_file_that_is_a_directory_is_refused_at_start(tmp_path):
    (tmp_path / "job.json").mkdir()
    with pytest.raises(ProgressFileError, match="is a directory"):
        JobProgress(tmp_path / "job.json", 4, route_digest(ROUTE))
    (tmp_path / "file").write_text("x")
    with pytest.raises(ProgressFileError, match="cannot create its folder"):
        JobProgress(tmp_path / "file" / "job.json", 4, route_digest(ROUTE))


def test_each_write_is_fsynced_then_renamed_over_the_record(tmp_path, monkeypatch):
    """The record on disk is the old one or the new one: the new one is written and fsynced in
    the same folder, then renamed over it; a failed rename leaves the old record."""
    f = tmp_path / "job.json"
    p = JobProgress(f, 4, route_digest(ROUTE))
    p.mark_done(0)
    calls = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(os, "fsync", lambda fd: (calls.append(("fsync", os.readlink(f"/proc/self/fd/{fd}"))),
                                                 real_fsync(fd))[1])

    def replace(a, b):
        calls.append(("replace", str(a), str(b)))
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(OSError):
        p.mark_done(1)
    assert json.loads(f.read_text())["done"] == [0]
    (_, synced), (_, src, dst) = calls[:2]
    assert synced == src and os.path.dirname(src) == str(tmp_path) and dst == str(f)
    assert not os.path.exists(src)                        # no stale temporary left behind
    monkeypatch.setattr(os, "replace", real_replace)
    p.mark_done(1)
    assert json.loads(f.read_text())["done"] == [0, 1]


# --------------------------------------------------------------------------- power cut
def _job_step(p: JobProgress) -> bool:
    """One step of a node's job on ``p``, as the cover node takes them: the next pass done (with
    what it weeded) or blocked (every 7th pass once, every 21st again), then the patch report.
    False when there is nothing left to do."""
    k = p.next_pass()
    if k is None:
        if p.patched:
            return False
        p.mark_patched({"planned": 1, "done": 1, "failed": 0, "still_missed": []})
        return True
    if k % 7 == 3 and (not p.is_retry(k) or k % 21 == 3):
        p.mark_blocked(k)
    else:
        p.mark_done(k, {k % 5: [[float(k), k + 0.75]]})
    return True


def _state(path):
    return json.loads(path.read_text()) if path.exists() else None


def test_a_power_cut_at_any_moment_leaves_a_record_that_resumes(tmp_path):
    """50 times: a child process resumes the job from the file and works through it until
    SIGKILLed after a random delay (during a write, between writes, before its first); the
    record left is valid and is the state after the steps the child had reported done, or after
    the one it was writing, and the next child resumes from it."""
    n = 24
    route = {"passes": [{"pass": k, "direction": 1, "entry": [0, k], "exit": [9, k]} for k in range(n)]}
    digest = route_digest(route)
    ref = tmp_path / "ref" / "job.json"                      # the states, step by step, uninterrupted
    states, p = [None], JobProgress(ref, n, digest)
    t0 = time.perf_counter()
    while _job_step(p):
        states.append(_state(ref))
    span = time.perf_counter() - t0
    assert len(states) > n
    rng = np.random.default_rng(7)
    f = tmp_path / "job.json"
    at, positions, torn = 0, set(), 0
    for _ in range(50):
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:                                          # the child: never back into pytest
            os.close(r)
            try:
                q = JobProgress(f, n, digest, log=lambda m: os._exit(3))
                while _job_step(q):
                    os.write(w, b".")
            finally:
                os._exit(0)
        os.close(w)
        time.sleep(float(rng.uniform(0.0, 0.9 * span)))
        os.kill(pid, signal.SIGKILL)
        _, status = os.waitpid(pid, 0)
        acked = 0
        while True:
            b = os.read(r, 65536)
            if not b:
                break
            acked += len(b)
        os.close(r)
        assert not (os.WIFEXITED(status) and os.WEXITSTATUS(status) == 3), "the child found a damaged record"
        torn += (tmp_path / "job.json.tmp").exists()
        said = []
        q = JobProgress(f, n, digest, log=said.append)
        assert not said and q.damaged is None
        got = _state(f)
        assert got in states[at + acked: at + acked + 2], (at, acked)
        at = states.index(got)
        positions.add(at)
        assert q.resumed == (got is not None) and sorted(q.done) == sorted(got["done"] if got else [])
        if at == len(states) - 1:                            # the job finished: the next one from the start
            f.unlink()
            at = 0
    assert len(positions) >= 8, positions                    # the cuts fell all along the job
