"""Patch passes (orchard_plugins.cover.patch): the spans a job missed, found from its own poses,
weeded from each row's other side, reached through the headlands."""
import math

import numpy as np
import pytest

from orchard_plugins.cover.coverage import row_coverage, tool_command
from orchard_plugins.cover.patch import MIN_SPAN, Span, missed_spans, patch_items, patch_route
from orchard_plugins.cover.route import Route, Segment, ToolSpec, plan_route, with_patches
from orchard_plugins.cover.rows import rows_from_occupancy
from orchard_plugins.sim.world import OrchardSpec, OrchardWorld


@pytest.fixture(scope="module")
def block():
    world = OrchardWorld(OrchardSpec(rows=4, trees_per_row=8), np.random.default_rng(3))
    occ = world.occupancy()
    rows = rows_from_occupancy(occ, world.resolution, (0.0, 0.0, 0.0))
    route = plan_route(rows, (1.0, 1.0, 0.0), occ, world.resolution, (0.0, 0.0), tool=ToolSpec("right", 1.2, 0.3))
    return world, occ, route


def _drive(route, items, drop=None):
    """Poses along ``items`` (index into route.items + patches) every 0.1 m, and their passes;
    ``drop`` (k, s0, s1): item k's poses with s0 <= x <= s1 left out (a detour off the lane)."""
    poses, poc = [], []
    for k, it in items:
        p = it.points
        d = np.concatenate([[0.0], np.hypot(*np.diff(p[:, :2], axis=0).T).cumsum()])
        s = np.arange(0.0, d[-1], 0.1)
        q = np.column_stack([np.interp(s, d, p[:, 0]), np.interp(s, d, p[:, 1]), np.full(len(s), p[1, 2])])
        if drop is not None and drop[0] == k:
            q = q[(q[:, 0] < drop[1]) | (q[:, 0] > drop[2])]
        poses.append(q)
        poc += [k] * len(q)
    return np.concatenate(poses), np.array(poc)


def test_a_whole_drive_misses_nothing(block):
    _, _, route = block
    poses, poc = _drive(route, list(enumerate(route.items)))
    assert missed_spans(route, poses, poc) == []


def test_a_detour_leaves_one_span_and_its_patch_weeds_it_from_the_other_side(block):
    _, _, route = block
    k = 1
    row = route.items[k].covers[0]
    poses, poc = _drive(route, list(enumerate(route.items)), drop=(k, 7.0, 9.0))
    spans = missed_spans(route, poses, poc)
    assert len(spans) == 1 and spans[0].row == row
    # the line points no pose reaches: 7.0 - 0.15 + 0.1 .. 9.0 + 0.15 - 0.1 within one sample
    assert abs(spans[0].s0 - 7.05) <= 0.1 and abs(spans[0].s1 - 8.95) <= 0.1
    (cands,) = patch_items(route, spans)
    assert cands, "no patch for the span"
    for c in cands:
        assert c.p != route.items[k].p                   # the row's other lane
        assert row in c.covers
        lane = c.points[len(c.points) // 2, :2]
        # the tool (right) faces the row: the row is on the right of the driving direction
        heading = c.points[1, :2] - c.points[0, :2]
        to_row = np.array([0.0, route.rows[row].t_mid]) - np.array([0.0, lane @ route.rows[0].n])
        assert heading[0] * to_row[1] - heading[1] * to_row[0] < 0
    c = cands[0]
    patched = with_patches(route, Route(route.rows, route.tool, [c], [Segment("pass", c.points, c.active, c, c.length)]))
    n = len(route.items)
    p2, poc2 = _drive(patched, [(n, cands[0])])
    allp, allc = np.vstack([poses, p2]), np.concatenate([poc, poc2])
    assert missed_spans(patched, allp, allc) == []
    assert row_coverage(route.rows, allp, tool_command(patched, allp, allc), route.tool)[row] == 1.0


def test_short_misses_are_not_patched_and_close_ones_are_merged(block):
    _, _, route = block
    poses, poc = _drive(route, list(enumerate(route.items)), drop=(0, 6.0, 6.1))
    assert missed_spans(route, poses, poc, min_length=MIN_SPAN) == []     # a 0.1 m miss: no trip for it
    q1, c1 = _drive(route, list(enumerate(route.items)), drop=(0, 5.0, 6.0))
    keep = ~((c1 == 0) & (q1[:, 0] >= 7.0) & (q1[:, 0] <= 8.0))
    spans = missed_spans(route, q1[keep], c1[keep])
    assert len(spans) == 1 and spans[0].s1 - spans[0].s0 > 2.5          # 5-6 and 7-8: one patch


def test_patch_transitions_go_round_the_row_ends_not_between_the_trees(block):
    world, occ, route = block
    # spans in rows 0 and 3, the robot at the end of the route
    spans = [Span(0, 8.0, 10.0), Span(3, 6.0, 7.0)]
    plan = patch_route(route, spans, route.segments[-1].points[-1], occ, world.resolution)
    assert plan is not None and len(plan.route.items) == 2 and plan.dropped == 0
    rows = route.rows
    s_lo, s_hi = min(r.s0 for r in rows), max(r.s1 for r in rows)
    for seg in plan.route.segments:
        if seg.kind == "pass":
            continue
        p = seg.points[:, :2]
        inside = (p[:, 0] > s_lo + 0.1) & (p[:, 0] < s_hi - 0.1)
        for r in rows:
            assert np.all(np.abs(p[inside, 1] - r.t_mid) > 0.4), f"a transition crosses row at y={r.t_mid:.1f}"
        assert np.hypot(*np.diff(p, axis=0).T).max() < 40.0
    # waypoints: the gates, each patch's entry, its exit with its heading last
    assert np.isfinite(plan.waypoints[-1, 2]) and np.isnan(plan.waypoints[:-1, 2]).all()
    assert [plan.tags[e] for e in plan.exits] == [0, 1]
    for k, e in enumerate(plan.exits):
        assert np.allclose(plan.waypoints[e, :2], plan.route.items[k].exit)


def test_a_route_with_an_end_pose_returns_to_it_after_the_patches(block):
    world, occ, route = block
    end = (1.0, 1.0, math.pi)
    plan = patch_route(route, [Span(1, 8.0, 9.0)], route.segments[-1].points[-1], occ, world.resolution, end=end)
    assert np.allclose(plan.waypoints[-1], end)
    assert plan.route.segments[-1].kind == "return"


def test_no_spans_no_patches(block):
    world, occ, route = block
    assert patch_route(route, [], (1.0, 1.0, 0.0), occ, world.resolution) is None


def test_the_simulators_patcher_reports_a_patch_it_cannot_plan(block, monkeypatch):
    """The run_episode hook of a job: spans found, no lane for their patch (RouteError): no
    waypoints, the reason kept for the report, and the hook does not run twice."""
    import orchard_plugins.cover.patch as patch
    from orchard_plugins.cover.execute import _Bars, _Patcher
    from orchard_plugins.cover.route import RouteError
    world, occ, route = block
    poses, poc = _drive(route, list(enumerate(route.items)), drop=(1, 7.0, 9.0))
    wps, tags, _ = route.waypoints()
    bars = _Bars(route, False)

    def no_lane(*a, **k):
        raise RouteError("no lane")
    monkeypatch.setattr(patch, "patch_route", no_lane)
    p = _Patcher(route, list(tags), bars, occ, world.resolution, prior_est=poses, prior_poc=poc)
    assert p(0.0, np.zeros((0, 3)), np.zeros(0)) is None
    assert p.error == "no lane" and len(p.spans) == 1
    assert p(1.0, np.zeros((0, 3)), np.zeros(0)) is None


@pytest.mark.parametrize("side", ["left", "both"])
def test_patches_for_other_tool_sides_face_the_row(side):
    world = OrchardWorld(OrchardSpec(rows=4, trees_per_row=8), np.random.default_rng(3))
    occ = world.occupancy()
    rows = rows_from_occupancy(occ, world.resolution, (0.0, 0.0, 0.0))
    route = plan_route(rows, (1.0, 1.0, 0.0), occ, world.resolution, (0.0, 0.0), tool=ToolSpec(side, 1.2, 0.3))
    for r in range(len(rows)):
        (cands,) = patch_items(route, [Span(r, 8.0, 9.0)])
        assert cands, f"row {r}: no patch"
        used = {it.p for it in route.items if r in it.covers}
        for c in cands:
            assert r in c.covers and (c.p not in used or used == {r, r + 1})
        if side == "both" and len(used) == 1:
            assert {c.d for c in cands} == {1, -1}     # either direction weeds it
        plan = patch_route(route, [Span(r, 8.0, 9.0)], route.segments[-1].points[-1], occ, world.resolution)
        assert plan is not None and plan.dropped == 0
