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
