"""Coverage route (orchard_plugins.cover.route): exact order vs brute force, tool sides, transitions."""
import math

import numpy as np
import pytest

from orchard_plugins.cover.coverage import row_coverage
from orchard_plugins.cover.route import (RouteError, RouteParams, ToolSpec, _cost_matrix, _frame_of,
                                         make_items, order_items, plan_route, sequence_cost, snake_items)
from orchard_plugins.cover.rows import Row, rows_from_occupancy
from orchard_plugins.sim.world import OrchardSpec, OrchardWorld, polyline_distance


def _rows(R, rng, spacing=2.0, length=20.0, jag=0.0):
    """R straight rows along +x with ends staggered by up to ``jag`` metres."""
    u, n = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    out = []
    for j in range(R):
        s0 = 3.0 + rng.uniform(0, jag)
        s1 = 3.0 + length - rng.uniform(0, jag)
        out.append(Row(u, n, np.array([0.0, 2.0 + j * spacing]), s0, s1))
    return out


def _brute_force(items, C, L, R, upper):
    """Every sequence of items (depth first, cheapest next item first) that covers all rows,
    starting from the feasible cost ``upper``; a branch is cut only when its cost so far plus a
    lower bound of any completion reaches the best found. The bound: every row still to weed is
    first weeded by some item j, which costs at least its pass plus the cheapest transition into
    it, c_j = L_j + min_i C[i, j], and weeds at most |covers_j| rows first; so a completion costs
    at least the sum over the remaining rows r of min over the items j weeding r of
    c_j / |covers_j|. A partial sequence is also dropped when another one that weeded the same
    rows and ended at the same item cost no more (what follows depends on those two only): a
    dominance table, without which 10 rows take minutes."""
    m = len(items)
    cover = [set(it.covers) for it in items]
    c_in = L + C[:m + 1, :m].min(axis=0)
    lb_row = np.array([min(c_in[j] / len(cover[j]) for j in range(m) if r in cover[j]) for r in range(R)])
    best = [upper + 1e-6, None]

    seen = {}

    def dfs(seq, covered, cost, last):
        key = (frozenset(covered), last)
        if seen.get(key, math.inf) <= cost + 1e-12:
            return
        seen[key] = cost
        left = R - len(covered)
        if left == 0:
            total = cost + C[last, m + 1]
            if total < best[0] - 1e-9:
                best[0], best[1] = total, list(seq)
            return
        if cost + sum(lb_row[r] for r in range(R) if r not in covered) >= best[0] - 1e-9:
            return
        for j in sorted(range(m), key=lambda j: C[last, j] + L[j]):
            if cover[j] - covered and j not in seq:
                seq.append(j)
                dfs(seq, covered | cover[j], cost + C[last, j] + L[j], j)
                seq.pop()

    dfs([], set(), 0.0, m)
    return best[0], best[1]


CASES = [(R, side, seed) for R in range(1, 11) for side, seed in (("right", R), ("left", 50 + R), ("both", 100 + R))]


@pytest.mark.parametrize("R,side,seed", CASES, ids=[f"{c[0]}rows-{c[1]}" for c in CASES])
def test_exact_order_matches_brute_force(R, side, seed):
    rng = np.random.default_rng(seed)
    rows = _rows(R, rng, spacing=rng.uniform(1.5, 3.0), length=rng.uniform(8, 30), jag=rng.uniform(0, 4))
    start = np.array([rng.uniform(-2, 30), rng.uniform(-2, 2 + 3 * R), 0.0])
    end = None if seed % 2 else np.array([rng.uniform(0, 30), rng.uniform(0, 3 * R), 0.0])
    p = RouteParams()
    items = make_items(rows, ToolSpec(side=side, reach=1.6), p)
    seq, method, cost, snake = order_items(items, R, start, end, p)
    assert method == "exact"
    u, n = _frame_of(items)
    C = _cost_matrix(items, u, n, start, end)
    L = np.array([it.length for it in items])
    bf, bf_seq = _brute_force(items, C, L, R, snake)
    assert cost == pytest.approx(sequence_cost(seq, C, L))
    assert cost == pytest.approx(bf, abs=1e-5), (seq, bf_seq)
    assert cost <= snake + 1e-9
    assert set().union(*[items[i].covers for i in seq]) == set(range(R))


def test_one_sided_tool_weeds_each_row_from_its_side():
    """With a right-hand tool every row is on the robot's right while its pass is driven: checked
    on the route's own poses by the coverage function (an alleys-only serpentine fails it)."""
    rng = np.random.default_rng(0)
    rows = _rows(6, rng)
    tool = ToolSpec(side="right")
    route = plan_route(rows, (0.0, 0.0, 0.0), tool=tool)
    cov = row_coverage(rows, route.poses, route.active, tool)
    assert min(cov) == pytest.approx(1.0)
    items = make_items(rows, tool, RouteParams())
    snake = [items[i] for i in snake_items(items, 6, (0.0, 0.0))][:5]    # the serpentine part only
    pts = np.concatenate([it.points for it in snake])
    act = np.concatenate([it.active for it in snake])
    assert min(row_coverage(rows, pts, act, tool)) < 0.01


def test_heuristic_beats_snake_and_nears_exact():
    rng = np.random.default_rng(3)
    rows = _rows(12, rng, jag=3.0)
    exact = plan_route(rows, (0.0, 0.0, 0.0), tool=ToolSpec(side="right"))
    heur = plan_route(rows, (0.0, 0.0, 0.0), tool=ToolSpec(side="right"), params=RouteParams(exact_max_rows=4))
    assert exact.method == "exact" and heur.method == "heuristic"
    assert heur.estimated_cost <= 1.02 * exact.estimated_cost
    assert heur.estimated_cost < heur.baseline_cost
    big = plan_route(_rows(40, rng, length=100.0), (0.0, 0.0, 0.0), tool=ToolSpec(side="left"))
    assert big.method == "heuristic" and big.estimated_cost < 0.9 * big.baseline_cost
    assert len(big.items) == 40


@pytest.fixture(scope="module")
def s1_block():
    world = OrchardWorld(OrchardSpec(rows=6, trees_per_row=14), np.random.default_rng(0))
    occ = world.occupancy()
    return world, occ, rows_from_occupancy(occ, world.resolution)


@pytest.mark.parametrize("side", ["right", "both"])
def test_transitions_clear_of_trunks_and_map_edge(s1_block, side):
    world, occ, rows = s1_block
    p = RouteParams()
    route = plan_route(rows, (1.0, 1.0, 0.0), occ, world.resolution, end=(1.0, 1.0, math.pi),
                       tool=ToolSpec(side=side), params=p)
    trans = [s for s in route.segments if s.kind != "pass"]
    assert any(len(s.points) > 2 for s in trans), "no transition was planned"
    for s in trans:
        xy = s.points[:, :2]
        d = np.hypot(xy[:, None, 0] - world.trunks[None, :, 0], xy[:, None, 1] - world.trunks[None, :, 1])
        assert (d - world.trunks[None, :, 2]).min() >= p.half_width - 0.05
        edge = np.minimum.reduce([xy[:, 0], xy[:, 1], world.width - xy[:, 0], world.height - xy[:, 1]])
        assert edge.min() >= p.half_width - 0.05
    # the planned length adds up, and the passes follow the alley centre lines
    assert route.length == pytest.approx(sum(s.length for s in route.segments))
    for it in route.items:
        if 1 <= it.p <= 5:
            assert np.abs(polyline_distance(it.points[it.active, :2], world.alley_centerline(it.p - 1))).max() < 0.06


def test_bad_inputs(s1_block):
    world, occ, rows = s1_block
    with pytest.raises(RouteError, match="tool side"):
        plan_route(rows, (1.0, 1.0, 0.0), tool=ToolSpec(side="middle"))
    with pytest.raises(RouteError, match="reach"):
        plan_route(rows, (1.0, 1.0, 0.0), tool=ToolSpec(reach=0.5))
    with pytest.raises(RouteError, match="start"):
        plan_route(rows, (1.0, float("nan"), 0.0))
    with pytest.raises(RouteError, match="no rows"):
        plan_route([], (1.0, 1.0, 0.0))
    # a headland too short to turn in: the block's map cut 0.4 m beyond the last trunks
    narrow = OrchardWorld(OrchardSpec(rows=4, trees_per_row=8, headland_x=0.45), np.random.default_rng(0))
    nocc = narrow.occupancy()
    with pytest.raises(RouteError, match="no room to turn|no path|clearance"):
        plan_route(rows_from_occupancy(nocc, 0.05), (0.6, 1.0, 0.0), nocc, 0.05,
                   params=RouteParams(run_out=0.3))


def test_unreachable_strip_beside_an_object():
    """A strip is unreachable where every position on its tool side within reach is closer to an
    object than the planner passes (cover.coverage.unreachable): an object 0.3 m from a row's
    line, on the side its pass weeds it from, hides about its own width of that row; the same
    object in the middle of the alley (passed on the tool's side) or beside the other row of the
    alley (weeded from elsewhere) hides nothing."""
    from orchard_plugins.cover.coverage import unreachable
    u, n = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    rows = [Row(u, n, np.array([0.0, 2.0 + 2 * j]), 3.0, 23.0) for j in range(3)]   # y = 2, 4, 6
    route = plan_route(rows, (1.0, 1.0, 0.0), tool=ToolSpec(side="right"))
    weeds_row0 = [it for it in route.items if it.covers == (0,)][0]
    assert weeds_row0.p == 1 and weeds_row0.d == 1          # from alley 1 (y = 3), driven along +x
    lost = lambda obj: [float(m.sum()) * 0.05 for m in unreachable(route, np.array(obj))]
    near = lost([[10.0, 2.7, 0.2]])                          # 0.5 m from row 0's line, r 0.2 m
    assert 0.2 <= near[0] <= 0.6 and near[1:] == [0.0, 0.0]
    assert lost([[10.0, 3.0, 0.2]]) == [0.0, 0.0, 0.0]
    assert lost(np.zeros((0, 3))) == [0.0, 0.0, 0.0]


def test_a_job_keeps_detours_on_the_tool_side():
    """A one-sided tool weeds the row beside an object only when the robot passes the object on
    the tool's side: the job's global planner keeps that side (REP 103: +1 left, -1 right)."""
    from types import SimpleNamespace

    from orchard_plugins.cover.execute import JOB_PLANNER_PARAMS, job_planner_params

    for side, keep in (("right", -1), ("left", 1), ("both", 0)):
        pp = job_planner_params(SimpleNamespace(tool=SimpleNamespace(side=side)))
        astar = pp["ImprovedAStarPlanner"]
        assert astar["keep_side"] == keep
        assert astar["default_tolerance"] == JOB_PLANNER_PARAMS["ImprovedAStarPlanner"]["default_tolerance"]
        assert astar["inscribed_radius"] == 0.30    # half width 0.25 m + 0.05 m: a tool-side gap beside an object
    assert "keep_side" not in JOB_PLANNER_PARAMS["ImprovedAStarPlanner"]   # the shared dictionary is not changed
