"""Improved A* through the Python API: the issue's "Tests must show" list.

References are independent: scipy.sparse.csgraph Dijkstra for optimality, scipy cdist for the
distance field, numpy geometry for curvature and clearance.
"""
import math

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial.distance import cdist

from orchard_plugins import Costmap, ImprovedAStar, PlanningError
from orchard_plugins import _core
from orchard_plugins.maps import orchard_lattice

R_SAFE = 0.4


@pytest.fixture(scope="module")
def lattice():
    return orchard_lattice()  # 40 x 20 m, 0.05 m, 2 m x 2 m lattice, 0.15 m trunks


def lattice_pairs(cm, n, seed):
    """Start/goal pairs in the lattice's free space (clearance >= 0.5 m), across rows."""
    rng = np.random.default_rng(seed)
    d = cm.distance_field().data
    free = np.argwhere(d >= 0.5)
    pairs = [((1.0, 2.0, 0.0), (39.0, 18.0, 0.0))]
    while len(pairs) < n:
        a, b = free[rng.integers(len(free), size=2)]
        if abs(int(a[0]) - int(b[0])) * cm.resolution > 2.5:
            yaw = float(rng.uniform(-math.pi, math.pi))
            pairs.append((cm.cell_to_world(a[1], a[0]) + (0.0,), cm.cell_to_world(b[1], b[0]) + (yaw,)))
    return pairs


# ------------------------------------------------------------------------------------------------
# The penalty keeps r_safe where free space allows; the baseline comes closer.

def test_penalty_keeps_r_safe_while_traditional_comes_closer(lattice):
    improved = ImprovedAStar()
    traditional = ImprovedAStar(preset="traditional")
    # "Free space allows it": a plan exists when r_safe is made a hard constraint.
    feasible = ImprovedAStar(preset="traditional", inscribed_radius=R_SAFE)
    closer = 0
    pairs = lattice_pairs(lattice, 12, seed=3)
    for start, goal in pairs:
        feasible.plan(lattice, start, goal)  # raises if r_safe were impossible here
        ri = improved.plan(lattice, start, goal)
        rt = traditional.plan(lattice, start, goal)
        assert ri.min_clearance >= R_SAFE - 1e-6, (start, goal, ri.min_clearance)
        # Re-measure independently of the planner: distance of every pose to every trunk cell.
        obstacles = np.argwhere(lattice.costs == 254)[:, ::-1] * lattice.resolution + lattice.resolution / 2
        near = cdist(ri.poses[:, :2], obstacles).min()
        assert near >= R_SAFE - lattice.resolution * 0.75  # pose vs cell-centre quantisation
        closer += rt.min_clearance < R_SAFE - 1e-6
        # The clearance costs little length.
        assert ri.length <= rt.length * 1.05
    # The baseline's only constraint is the inscribed radius (0.25 m): it cuts past trunks.
    assert closer >= len(pairs) // 2
    rt = traditional.plan(lattice, *pairs[0])
    assert rt.min_clearance < 0.3


# ------------------------------------------------------------------------------------------------
# Traditional A* is optimal: brute-force Dijkstra (scipy) on small random maps.

def reference_graph(costs, resolution, inscribed, allow_unknown, penalty=None):
    """Sparse graph of the planner's move rules: 8-connected, cells traversable when cost < 253
    (or unknown and allowed) and clearance >= inscribed, no diagonal past a blocked orthogonal.
    `penalty(d)` adds step * penalty(d_dest) to each edge."""
    h, w = costs.shape
    df = _core.DistanceField()
    df.update(costs, resolution, (0.0, 0.0))
    d = np.array(df.data, dtype=np.float64)
    trav = ((costs < 253) | ((costs == 255) & allow_unknown)) & (d >= np.float32(inscribed))
    rows, cols, weights = [], [], []
    idx = np.arange(h * w).reshape(h, w)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dx == 0 and dy == 0:
                continue
            ys = slice(max(0, -dy), h - max(0, dy))
            xs = slice(max(0, -dx), w - max(0, dx))
            yd = slice(max(0, dy), h - max(0, -dy) if dy < 0 else h)
            xd = slice(max(0, dx), w - max(0, -dx) if dx < 0 else w)
            ok = trav[ys, xs] & trav[yd, xd]
            if dx and dy:  # both orthogonal cells open
                ok &= trav[ys, xd] & trav[yd, xs]
            step = resolution * (math.sqrt(2.0) if dx and dy else 1.0)
            wgt = np.full(ok.shape, step)
            if penalty is not None:
                wgt = wgt * (1.0 + penalty(d[yd, xd]))
            rows.append(idx[ys, xs][ok])
            cols.append(idx[yd, xd][ok])
            weights.append(wgt[ok])
    g = coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
                   shape=(h * w, h * w)).tocsr()
    return g, trav, d


@pytest.mark.parametrize("seed", range(12))
def test_traditional_astar_is_optimal_against_dijkstra(seed):
    rng = np.random.default_rng(seed)
    h, w = rng.integers(8, 30, size=2)
    density = rng.uniform(0.02, 0.3)
    costs = np.where(rng.random((h, w)) < density, 254, 0).astype(np.uint8)
    costs[rng.random((h, w)) < 0.05] = 255
    res = 0.1
    inscribed = float(rng.choice([0.0, 0.1, 0.15]))
    allow_unknown = bool(seed % 2)
    graph, trav, _ = reference_graph(costs, res, inscribed, allow_unknown)
    cm = Costmap(costs, resolution=res)
    planner = ImprovedAStar(preset="traditional", inscribed_radius=inscribed,
                            allow_unknown=allow_unknown)
    free = np.flatnonzero(trav.ravel())
    if len(free) < 2:
        pytest.skip("map too full")
    for _ in range(6):
        s, g = rng.choice(free, size=2, replace=False)
        ref = dijkstra(graph, indices=s)[g]
        start = cm.cell_to_world(s % w, s // w)
        goal = cm.cell_to_world(g % w, g // w)
        if np.isinf(ref):
            with pytest.raises(PlanningError) as err:
                planner.plan(cm, start, goal)
            assert err.value.status == "no_path"
        else:
            r = planner.plan(cm, start, goal)
            assert r.length == pytest.approx(ref, rel=1e-5, abs=1e-9)


@pytest.mark.parametrize("seed", range(6))
def test_improved_astar_minimises_the_penalised_cost(seed):
    """With l1 = l2 = 1 the search is optimal for eq. 5's accumulated cost too."""
    rng = np.random.default_rng(100 + seed)
    h, w = 24, 30
    costs = np.where(rng.random((h, w)) < 0.04, 254, 0).astype(np.uint8)
    res, l3, alpha = 0.1, 1.0, 10.0

    def penalty(d):
        return np.where(d < R_SAFE, l3 * np.exp(alpha * (R_SAFE - d)), 0.0)

    graph, trav, d = reference_graph(costs, res, 0.1, True, penalty)
    cm = Costmap(costs, resolution=res)
    # The reference graph's hard constraint is inscribed_radius alone (no trunk floor on top).
    planner = ImprovedAStar(l3=l3, alpha=alpha, inscribed_radius=0.1, smooth=False, min_trunk_clearance=0.0)
    free = np.flatnonzero(trav.ravel())
    for _ in range(5):
        s, g = rng.choice(free, size=2, replace=False)
        ref = dijkstra(graph, indices=s)[g]
        start = cm.cell_to_world(s % w, s // w)
        goal = cm.cell_to_world(g % w, g // w)
        if np.isinf(ref):
            continue
        r = planner.plan(cm, start, goal)
        # Cost of the returned cell path under the same edge weights.
        cells = np.floor(r.poses[:, :2] / res).astype(int)
        steps = np.hypot(*np.diff(r.poses[:, :2], axis=0).T)
        dd = d.reshape(h, w)[cells[1:, 1], cells[1:, 0]]
        cost = float(np.sum(steps * (1.0 + penalty(dd))))
        assert cost == pytest.approx(ref, rel=1e-5)


# ------------------------------------------------------------------------------------------------
# The distance field against brute force.

@pytest.mark.parametrize("seed", range(10))
def test_distance_field_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    h, w = rng.integers(1, 60, size=2)
    costs = np.zeros((h, w), np.uint8)
    costs[rng.random((h, w)) < rng.uniform(0.0, 0.2)] = 254
    costs[rng.random((h, w)) < 0.05] = 255  # unknown: not an obstacle
    res = float(rng.choice([0.05, 0.1, 0.25]))
    cm = Costmap(costs, resolution=res, origin=(-1.0, 3.0))
    d = cm.distance_field().data
    assert d.shape == (h, w) and d.dtype == np.float32
    obstacles = np.argwhere(costs == 254)
    if len(obstacles) == 0:
        assert np.all(np.isposinf(d))
        return
    cells = np.argwhere(np.ones((h, w), bool))
    ref = cdist(cells, obstacles).min(axis=1).reshape(h, w) * res
    np.testing.assert_allclose(d, ref, rtol=1e-6, atol=1e-6)


def test_distance_field_is_a_zero_copy_view_kept_alive():
    costs = np.zeros((30, 40), np.uint8)
    costs[10, 10] = 254
    df = _core.DistanceField()
    assert df.update(costs, 0.1, (0.0, 0.0)) is True
    assert df.update(costs, 0.1, (0.0, 0.0)) is False  # cached
    view = df.data
    assert not view.flags.writeable
    assert np.shares_memory(view, df.data)
    assert df.compute_count == 1
    del df
    assert view[10, 12] == pytest.approx(0.2)
    # A size change allocates a new buffer; the old view stays valid.
    df = _core.DistanceField()
    df.update(costs, 0.1, (0.0, 0.0))
    old = df.data
    df.update(np.zeros((5, 5), np.uint8), 0.1, (0.0, 0.0))
    assert old.shape == (30, 40) and old[10, 10] == 0.0
    assert np.all(np.isposinf(df.data))


# ------------------------------------------------------------------------------------------------
# Smoothing lowers curvature peaks and never breaks the clearance rule.

def curvature(xy):
    """Menger curvature [1/m] of consecutive point triples."""
    a, b, c = xy[:-2], xy[1:-1], xy[2:]
    ab = np.hypot(*(b - a).T)
    bc = np.hypot(*(c - b).T)
    ca = np.hypot(*(a - c).T)
    cross = np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    denom = ab * bc * ca
    return np.where(denom > 1e-12, 2.0 * cross / np.maximum(denom, 1e-12), 0.0)


@pytest.mark.parametrize("layout", ["standard", "tight"])
def test_smoothing_lowers_curvature_and_keeps_clearance(layout):
    if layout == "standard":
        cm = orchard_lattice()
    else:  # gaps too narrow to keep r_safe when crossing a row
        cm = orchard_lattice(20, 12, plant_spacing=0.8, first_x=0.8)
    smooth = ImprovedAStar()
    raw = ImprovedAStar(smooth=False)
    pairs = lattice_pairs(cm, 8, seed=5) if layout == "standard" else [
        ((0.4, 2.0, 0.0), (19.6, 10.0, 1.0)), ((5.2, 2.0, 0.0), (14.4, 8.0, 0.0)),
        ((10.0, 0.2, 0.0), (10.4, 11.6, 0.0))]
    for start, goal in pairs:
        rs = smooth.plan(cm, start, goal)
        rr = raw.plan(cm, start, goal)
        k_s, k_r = curvature(rs.poses[:, :2]), curvature(rr.poses[:, :2])
        assert k_s.max() < k_r.max(), (start, goal)
        # Clearance rule: r_safe kept where the raw path kept it, never below the raw minimum.
        assert rs.min_clearance >= min(R_SAFE, rr.min_clearance) - 1e-6
        assert rs.min_clearance >= smooth.params.inscribed_radius
        # Uniform spacing of one resolution, goal yaw on the last pose.
        ds = np.hypot(*np.diff(rs.poses[:, :2], axis=0).T)
        assert ds.max() <= cm.resolution + 1e-9
        assert rs.poses[-1, 2] == pytest.approx(goal[2])
        np.testing.assert_allclose(rs.poses[0, :2], start[:2])
        np.testing.assert_allclose(rs.poses[-1, :2], goal[:2])


def test_smooth_path_binding_reports_corners():
    costs = np.zeros((60, 60), np.uint8)
    costs[11, 33] = 254
    df = _core.DistanceField()
    df.update(costs, 0.05, (0.0, 0.0))
    p = _core.SmootherParams()
    p.simplify = False
    pts = np.array([[0.025, 0.025], [2.125, 0.025], [2.125, 2.125]])
    poses, stats = _core.smooth_path(pts, 0.0, df, p)
    assert poses.shape[1] == 3
    assert stats.corners_full == 0 and stats.corners_reduced + stats.corners_raw == 1
    assert min(df.distance_at(x, y) for x, y, _ in poses) >= 0.4
    with pytest.raises(ValueError, match="float64"):
        _core.smooth_path(pts.astype(np.float32), 0.0, df, p)


# ------------------------------------------------------------------------------------------------
# Every bad input: its own status or a clear exception.

@pytest.fixture()
def small():
    costs = np.zeros((20, 20), np.uint8)
    costs[10, 10] = 254
    return Costmap(costs, resolution=0.1)


@pytest.mark.parametrize("start, goal, status", [
    ((-0.5, 0.5), (1.5, 1.5), "start_off_map"),
    ((0.5, 0.5), (2.5, 1.5), "goal_off_map"),
    ((1.05, 1.05), (0.5, 0.5), "start_occupied"),
    ((0.5, 0.5), (1.05, 1.05), "goal_occupied"),
    ((0.5, 0.5), (1.05, 1.25), "goal_occupied"),  # within the inscribed radius
    ((math.nan, 0.5), (1.5, 1.5), "non_finite_start"),
    ((0.5, 0.5, math.inf), (1.5, 1.5), "non_finite_start"),
    ((0.5, 0.5), (1.5, -math.inf), "non_finite_goal"),
])
def test_bad_start_goal_statuses(small, start, goal, status):
    with pytest.raises(PlanningError) as err:
        ImprovedAStar().plan(small, start, goal)
    assert err.value.status == status
    assert isinstance(err.value, RuntimeError)
    assert status in str(err.value)


def test_goal_inside_obstacle_within_tolerance_is_moved(small):
    r = ImprovedAStar(default_tolerance=0.5).plan(small, (0.5, 0.5), (1.05, 1.05, 0.2))
    assert r.goal_adjusted and r.status == "ok"
    assert r.poses[-1, 2] == pytest.approx(0.2)
    x, y = r.poses[-1, :2]
    assert 0.25 <= math.hypot(x - 1.05, y - 1.05) <= 0.5


@pytest.mark.parametrize("tol", [10.0, 1.08e8, 1e300])
def test_huge_goal_tolerance_is_a_large_finite_one(tol):
    # At 0.05 m, ceil(1.08e8 / 0.05) overflowed the int search radius: goal_occupied
    # instead of the adjusted goal a 10 m tolerance gives.
    costs = np.zeros((40, 40), np.uint8)
    costs[20, 20] = 254
    cm = Costmap(costs, resolution=0.05)
    goal = (1.025, 1.025, 0.2)  # the centre of the lethal cell
    r = ImprovedAStar(default_tolerance=tol).plan(cm, (0.3, 0.3), goal)
    ref = ImprovedAStar(default_tolerance=10.0).plan(cm, (0.3, 0.3), goal)
    assert r.goal_adjusted
    np.testing.assert_array_equal(r.poses, ref.poses)


def test_no_path_empty_map_and_limits():
    costs = np.zeros((20, 20), np.uint8)
    costs[:, 10] = 254  # a wall across the map
    cm = Costmap(costs, resolution=0.1)
    with pytest.raises(PlanningError) as err:
        ImprovedAStar().plan(cm, (0.2, 0.2), (1.8, 1.8))
    assert err.value.status == "no_path"
    with pytest.raises(PlanningError) as err:
        ImprovedAStar(max_expansions=3).plan(cm, (0.2, 0.2), (0.2, 1.8))
    assert err.value.status == "expansion_limit"
    with pytest.raises(PlanningError) as err:
        ImprovedAStar().plan(Costmap(np.zeros((0, 5), np.uint8)), (0.0, 0.0), (0.1, 0.1))
    assert err.value.status == "empty_map"
    # The core reports a non-positive resolution itself (the Python Costmap refuses it first).
    p = _core.ImprovedAStar()
    assert p.plan(costs, 0.0, (0.0, 0.0), (0.2, 0.2, 0.0), (0.2, 1.8, 0.0)).status.name == "invalid_resolution"
    assert p.plan(costs, -0.1, (0.0, 0.0), (0.2, 0.2, 0.0), (0.2, 1.8, 0.0)).status.name == "invalid_resolution"
    assert p.plan(costs, 0.1, (math.nan, 0.0), (0.2, 0.2, 0.0), (0.2, 1.8, 0.0)).status.name == "invalid_map"


@pytest.mark.parametrize("costs, match", [
    (np.zeros((10, 10), np.float64), "uint8"),
    (np.zeros((10, 10), np.int8), "uint8"),
    (np.zeros((10,), np.uint8), "2-D"),
    (np.zeros((4, 10, 10), np.uint8), "2-D"),
    (np.zeros((10, 20), np.uint8)[:, ::2], "C-contiguous"),
    (np.zeros((10, 10), np.uint8).T[:, 1:], "C-contiguous"),
    ([[0, 0], [0, 0]], "numpy array"),
])
def test_bad_arrays_raise_value_error(costs, match):
    with pytest.raises(ValueError, match=match):
        Costmap(costs)


@pytest.mark.parametrize("resolution", [0.0, -0.05, math.nan, math.inf, "a"])
def test_bad_resolution_raises(resolution):
    with pytest.raises(ValueError, match="resolution"):
        Costmap(np.zeros((4, 4), np.uint8), resolution=resolution)


def test_core_binding_rejects_bad_arrays_too():
    p = _core.ImprovedAStar()
    with pytest.raises(ValueError, match="uint8"):
        p.plan(np.zeros((4, 4), np.float32), 0.05, (0.0, 0.0), (0.0, 0.0, 0.0), (0.1, 0.1, 0.0))
    with pytest.raises(ValueError, match="C-contiguous"):
        p.plan(np.zeros((4, 8), np.uint8)[:, ::2], 0.05, (0.0, 0.0), (0.0, 0.0, 0.0), (0.1, 0.1, 0.0))


def test_parameters_by_name_and_unknown_names():
    p = ImprovedAStar(r_safe=0.5, l3=2.0, heuristic="euclidean", allow_unknown=False).params
    assert (p.r_safe, p.l3, p.heuristic.name, p.allow_unknown) == (0.5, 2.0, "euclidean", False)
    with pytest.raises(TypeError, match="r_saf"):
        ImprovedAStar(r_saf=0.4)
    with pytest.raises(ValueError, match="l1"):
        ImprovedAStar(l1=0.0)
    with pytest.raises(ValueError, match="resample_step"):
        ImprovedAStar(resample_step=1e-9)
    with pytest.raises(ValueError, match="alpha"):
        ImprovedAStar(alpha=1e4)
    with pytest.raises(ValueError, match="heuristic"):
        ImprovedAStar(heuristic="manhattan")
    with pytest.raises(ValueError, match="preset"):
        ImprovedAStar(preset="fancy")
    trad = ImprovedAStar(preset="traditional").params
    assert trad.l3 == 0.0 and trad.smooth is False
    # Every C++ field is bound by name with its default.
    d = _core.AStarParams()
    assert {n: getattr(d, n) for n in ("l1", "l2", "l3", "alpha", "r_safe", "inscribed_radius",
                                       "default_tolerance")} == {
        "l1": 1.0, "l2": 1.0, "l3": 1.0, "alpha": 10.0, "r_safe": 0.4, "inscribed_radius": 0.33,
        "default_tolerance": 0.0}
    assert trad.inscribed_radius == 0.25   # the baseline keeps the footprint's half width


def test_result_fields_and_caching(lattice):
    planner = ImprovedAStar()
    r1 = planner.plan(lattice, (1.0, 2.0, 0.0), (39.0, 18.0, 0.5))
    r2 = planner.plan(lattice, (1.0, 2.0, 0.0), (39.0, 18.0, 0.5))
    assert r1.poses.shape[1] == 3 and r1.poses.dtype == np.float64
    assert not r1.distance_field_cached and r2.distance_field_cached
    assert r1.length == pytest.approx(np.hypot(*np.diff(r1.poses[:, :2], axis=0).T).sum())
    assert r1.expansions > 0 and r1.compute_ms > 0
    assert r1.compute_ms >= r1.search_ms
    np.testing.assert_array_equal(r1.poses, r2.poses)
    assert planner.memory_bytes <= 16 * lattice.costs.size + 2_000_000


def test_costmap_helpers_and_inflation():
    costs = np.zeros((10, 20), np.uint8)
    costs[0, 0] = 254
    cm = Costmap(costs, resolution=0.05, origin=(1.0, -2.0))
    assert cm.world_to_cell(1.07, -1.96) == (1, 0)
    assert cm.cell_to_world(1, 0) == pytest.approx((1.075, -1.975))
    with pytest.raises(ValueError, match="outside"):
        cm.world_to_cell(0.9, -1.96)
    inf = cm.inflated(inscribed_radius=0.1, inflation_radius=0.3, cost_scaling_factor=5.0)
    assert inf.costs[0, 0] == 254 and inf.costs[0, 2] == 253  # d = 0.1
    assert inf.costs[0, 4] == int(252 * math.exp(-5.0 * (0.2 - 0.1)))
    assert inf.costs[0, 7] == 0  # d = 0.35 > 0.3
    assert cm.costs[0, 2] == 0  # the original is untouched
    with pytest.raises(TypeError, match="radius_x"):
        cm.inflated(radius_x=1.0)
    with pytest.raises(ValueError, match="inflation_radius"):
        cm.inflated(inflation_radius=-1.0)


def test_start_inside_inflation_escapes_outward():
    """Replanning from a pose inside an inflated band (as the fusion loop does after a dodge)."""
    costs = np.zeros((40, 60), np.uint8)
    costs[20, 20] = 254
    cm = Costmap(costs, resolution=0.05).inflated(inscribed_radius=0.39, inflation_radius=0.55)
    start = (1.05 + 0.2, 1.025, 0.0)  # 0.2 m from the trunk cell, cost 253 there
    assert cm.costs[cm.world_to_cell(*start[:2])[::-1]] == 253
    r = ImprovedAStar().plan(cm, start, (2.9, 1.9, 0.0))
    assert r.goal_adjusted is False and r.raw.start_escaped
    assert "start" in r.message
    with pytest.raises(PlanningError) as err:
        ImprovedAStar(escape_start=False).plan(cm, start, (2.9, 1.9, 0.0))
    assert err.value.status == "start_occupied"


def test_core_params_are_copies_and_assignment_is_validated():
    core = ImprovedAStar().core
    core.params.r_safe = 9.0  # a copy: no effect
    assert core.params.r_safe == 0.4
    p = core.params
    p.l3 = 0.0
    core.params = p
    assert core.params.l3 == 0.0
    p.alpha = -1.0
    with pytest.raises(ValueError, match="alpha"):
        core.params = p


def test_keep_side_passes_a_bin_on_the_kept_side(lattice):
    """A bin in alley y = 2 of the lattice, 0.05 m right of its centre line: without keep_side
    the path takes the wider left gap; keep_side -1 (a tool on the right) passes it on the right,
    +1 on the left; an unknown side is refused."""
    costs = np.array(lattice.costs, copy=True)
    ys, xs = np.mgrid[0:costs.shape[0], 0:costs.shape[1]]
    res = lattice.resolution
    costs[np.hypot((xs + 0.5) * res - 9.0, (ys + 0.5) * res - 1.95) <= 0.2] = 254
    cm = Costmap(costs, res, (0.0, 0.0))

    def y_at_the_bin(**kw):
        poses = ImprovedAStar(**kw).plan(cm, (5.0, 2.0, 0.0), (13.0, 2.0, 0.0)).poses
        return float(poses[np.argmin(np.abs(poses[:, 0] - 9.0)), 1])

    assert y_at_the_bin() > 2.15
    assert y_at_the_bin(keep_side=-1) < 1.75
    assert y_at_the_bin(keep_side=1) > 2.15
    with pytest.raises(ValueError, match="keep_side"):
        ImprovedAStar(keep_side=2)
