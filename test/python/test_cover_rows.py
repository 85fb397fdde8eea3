"""Row detection of the coverage job (orchard_plugins.cover.rows) on generated orchard maps."""
import math

import numpy as np
import pytest

from orchard_plugins.cover import RowError, RowParams, detect_rows, load_rows_yaml, rows_from_occupancy
from orchard_plugins.sim.world import OrchardSpec, OrchardWorld, StaticObject, polyline_distance

# (rows, trees_per_row, row_spacing, plant_spacing, row_bend, seed)
ORCHARDS = [
    (4, 14, 2.0, 2.0, 0.0, 1),     # S1's geometry (square lattice: rows told apart by length)
    (6, 14, 2.0, 2.0, 0.15, 2),    # S1's geometry, bowed rows
    (5, 20, 3.0, 1.5, 0.0, 3),
    (8, 16, 2.5, 1.0, 0.2, 4),
    (3, 30, 4.0, 2.0, -0.25, 5),
    (7, 12, 1.8, 1.2, 0.1, 6),
]


def _world(rows, trees, rs, ps, bend, seed, **kw):
    spec = OrchardSpec(rows=rows, trees_per_row=trees, row_spacing=rs, plant_spacing=ps,
                       position_jitter=0.1, jitter_distribution="uniform", missing_probability=0.15,
                       row_bend=bend, **kw)
    return OrchardWorld(spec, np.random.default_rng(seed))


def _errors(world, rows, lines=None):
    """Mean distance [m] of each true row line (over the detected span) to the detected row
    (or to ``lines``, one polyline per row)."""
    out = []
    for j, r in enumerate(rows):
        true = world.row_line(j)
        s = true @ r.u
        sel = (s >= r.s0) & (s <= r.s1)
        out.append(float(np.mean(polyline_distance(true[sel], r.line if lines is None else lines[j]))))
    return out


def _oracle_lines(world, bent):
    """Least-squares fits through the *true* trunk centres of each row (it knows which trunk is
    in which row, and their exact centres): what the trees themselves allow."""
    out = []
    for j in range(int(world.spec.rows)):
        tr = world.trunks[world.trunk_rc[:, 0] == j]
        c = np.polyfit(tr[:, 0], tr[:, 1], 2 if bent else 1)
        xs = np.linspace(tr[:, 0].min(), tr[:, 0].max(), 400)
        out.append(np.stack([xs, np.polyval(c, xs)], 1))
    return out


@pytest.mark.parametrize("case", ORCHARDS, ids=[f"{c[0]}x{c[1]}-bend{c[4]}" for c in ORCHARDS])
def test_rows_within_5cm_of_truth_with_jitter_and_missing_trees(tmp_path, case):
    world = _world(*case)
    _, yml = world.write_map(str(tmp_path))
    rows = detect_rows(yml)
    assert len(rows) == case[0], "a row was missed or invented"
    # each detected row is the true row j (sorted across the block) and close to it
    for j, r in enumerate(rows):
        mid = r.line[len(r.line) // 2]
        assert abs(mid[1] - (world.row_y(j) + world.bend_offset((mid[0] - world.tree_x(0)) / case[3]))) < 0.3
    err = np.array(_errors(world, rows))
    # Every row within 5 cm of the planted line, unless the trees themselves do not allow it:
    # with +-0.1 m jitter the mean offset of a row's ~12 trunks is off by > 2 cm now and then,
    # and then no fit through them is within 5 cm; such a row must still be within 1 cm of
    # the oracle's fit through the true centres.
    oracle = np.array(_errors(world, rows, _oracle_lines(world, case[4] != 0)))
    assert np.all((err <= 0.05) | (err <= oracle + 0.01)), (err, oracle)
    assert np.mean(err <= 0.05) >= 0.85, err
    # the row direction is along +x (rows are longer than the block is wide)
    assert abs(rows[0].u[1]) < 0.05


def test_a_straight_fit_of_a_bowed_row_would_fail():
    """The parabola is needed: a plain line through a 0.2 m bow misses the 5 cm target."""
    world = _world(6, 14, 2.0, 2.0, 0.2, 2)
    occ = world.occupancy()
    bent = rows_from_occupancy(occ, world.resolution)
    straight = rows_from_occupancy(occ, world.resolution, params=RowParams(bend_gain=1e9))
    assert max(_errors(world, bent)) <= 0.05
    assert max(_errors(world, straight)) > 0.05


def test_objects_in_the_map_are_not_rows():
    spec_objs = [StaticObject(x=1.0, y=1.0, length=1.5, width=1.0, known=True, name="shed"),
                 StaticObject(x=15.0, y=5.0, radius=0.1, known=True, name="post")]
    world = _world(4, 14, 2.0, 2.0, 0.0, 7, extra_objects=spec_objs)
    rows = rows_from_occupancy(world.occupancy(), world.resolution)
    assert len(rows) == 4
    assert max(_errors(world, rows)) <= 0.05


def test_rotated_map_origin(tmp_path):
    """A map whose origin is shifted: rows come out in the map frame."""
    world = _world(4, 14, 2.0, 2.0, 0.0, 8)
    rows = rows_from_occupancy(world.occupancy(), world.resolution, origin=(10.0, -5.0, 0.0))
    assert len(rows) == 4
    assert rows[0].line[0, 0] == pytest.approx(world.trunks[world.trunk_rc[:, 0] == 0][:, 0].min() + 10.0, abs=0.05)
    assert np.mean(rows[0].line[:, 1]) == pytest.approx(world.row_y(0) - 5.0, abs=0.05)


def test_explicit_rows_yaml_overrides(tmp_path):
    f = tmp_path / "rows.yaml"
    f.write_text("rows:\n  - [[0, 0], [10, 0]]\n  - {points: [[0, 3], [5, 3.1], [10, 3]]}\n")
    rows = load_rows_yaml(f)
    assert len(rows) == 2
    assert rows[0].s1 - rows[0].s0 == pytest.approx(10.0)
    assert rows[1].t(5.0) == pytest.approx(3.1, abs=1e-6)


@pytest.mark.parametrize("text,msg", [
    ("rows: []\n", "non-empty list"),
    ("rows:\n  - [[0, 0]]\n", ">= 2 finite"),
    ("rows:\n  - [[0, 0], [0, 0]]\n", "coincide"),
    ("rows:\n  - [[0, 'a'], [1, 1]]\n", "must be"),
    ("rows: [\n", "not valid YAML"),
])
def test_bad_rows_yaml(tmp_path, text, msg):
    f = tmp_path / "rows.yaml"
    f.write_text(text)
    with pytest.raises(RowError, match=msg):
        load_rows_yaml(f)


def test_empty_map_is_a_clear_error():
    with pytest.raises(RowError, match="trunks found"):
        rows_from_occupancy(np.zeros((100, 100), dtype=bool), 0.05)


def test_world_defaults_unchanged():
    """jitter_distribution/row_bend defaults keep every existing world identical."""
    spec = OrchardSpec(position_jitter=0.05, missing_probability=0.1)
    a = OrchardWorld(spec, np.random.default_rng(3)).trunks
    rng = np.random.default_rng(3)
    n = spec.rows * spec.trees_per_row
    jit = rng.normal(0.0, 1.0, size=(n, 2)) * 0.05
    rng.normal(0.0, 1.0, size=n)
    keep = rng.random(n) >= 0.1
    rr, ii = np.meshgrid(np.arange(spec.rows), np.arange(spec.trees_per_row), indexing="ij")
    x = spec.headland_x + ii.ravel() * spec.plant_spacing + jit[:, 0]
    y = spec.headland_y + rr.ravel() * spec.row_spacing + jit[:, 1]
    np.testing.assert_allclose(a[:, :2], np.stack([x, y], 1)[keep])
    with pytest.raises(ValueError, match="jitter_distribution"):
        OrchardSpec(jitter_distribution="cauchy").validate()
    with pytest.raises(ValueError, match="row_bend"):
        OrchardSpec(row_bend=1.5).validate()
    assert math.isfinite(OrchardWorld(OrchardSpec(row_bend=0.2)).bend_offset(6.5))


# (rows, trees_per_row, row_spacing, plant_spacing, jitter): blocks wider than they are long,
# where "the longer lines are the rows" would pick the cross-lines
WIDE_BLOCKS = [(13, 9, 2.0, 1.5, 0.0), (13, 9, 2.0, 1.5, 0.1), (10, 6, 2.0, 1.8, 0.0),
               (10, 6, 2.0, 1.8, 0.1)]


@pytest.mark.parametrize("case", WIDE_BLOCKS, ids=[f"{c[0]}x{c[1]}-{c[3]}/{c[2]}-jitter{c[4]}"
                                                  for c in WIDE_BLOCKS])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_block_wider_than_long_gives_its_true_rows(case, seed):
    """The trunks stand closer along a row than the rows stand apart: that, not the lines'
    length, tells the rows from the cross-lines."""
    n_rows, trees, rs, ps, jitter = case
    spec = OrchardSpec(rows=n_rows, trees_per_row=trees, row_spacing=rs, plant_spacing=ps,
                       position_jitter=jitter, jitter_distribution="uniform",
                       missing_probability=0.15 if jitter else 0.0)
    world = OrchardWorld(spec, np.random.default_rng(seed))
    rows = rows_from_occupancy(world.occupancy(), world.resolution)
    assert len(rows) == n_rows
    assert abs(rows[0].u[1]) < 0.05                     # along the planted rows (+x)
    assert max(_errors(world, rows)) <= 0.05 + jitter


def test_a_square_lattice_in_a_square_block_asks_for_the_rows():
    """Equal spacing both ways and a block as long as it is wide: nothing in the map tells the
    rows, so the detection says so instead of guessing."""
    world = OrchardWorld(OrchardSpec(rows=6, trees_per_row=6, row_spacing=2.0, plant_spacing=2.0),
                         np.random.default_rng(0))
    with pytest.raises(RowError, match=r"cannot tell the rows from the cross-lines.*--rows"):
        rows_from_occupancy(world.occupancy(), world.resolution)


def test_the_cover_command_refuses_a_square_block_map_in_one_line(tmp_path):
    """A map of a square lattice in a square block: the command asks for the rows in one line
    and writes no route."""
    import subprocess
    import sys

    world = OrchardWorld(OrchardSpec(rows=6, trees_per_row=6, row_spacing=2.0, plant_spacing=2.0),
                         np.random.default_rng(0))
    _, yml = world.write_map(str(tmp_path))
    r = subprocess.run([sys.executable, "-m", "orchard_plugins.cli", "cover", yml, "--out",
                        str(tmp_path / "o"), "--no-plot"], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 2, r.stdout + r.stderr
    err = r.stderr.strip().splitlines()
    assert len(err) == 1 and "--rows" in err[0] and "cannot tell the rows" in err[0]
    assert not (tmp_path / "o" / "route.json").exists()


def test_a_job_world_of_a_square_lattice_plans_its_rows(tmp_path):
    """A job's simulated world plants its rows along x: the same square block as a job file
    plans its 4 rows of 5 trees (the end-to-end cover test's block), where its map could not
    tell them from the cross-lines."""
    import json

    import yaml

    from orchard_plugins.cli import main

    job = tmp_path / "job.yaml"
    job.write_text(yaml.safe_dump({"name": "square", "start": [1.0, 1.0, 0.0], "world": {
        "rows": 4, "trees_per_row": 5, "row_spacing": 2.0, "plant_spacing": 2.0}}))
    assert main(["cover", str(job), "--out", str(tmp_path / "o"), "--no-plot"]) == 0
    passes = json.loads((tmp_path / "o" / "route.json").read_text())["passes"]
    assert sorted(r for p in passes for r in p["rows"]) == [0, 1, 2, 3]
    world = OrchardWorld(OrchardSpec(rows=4, trees_per_row=5, row_spacing=2.0, plant_spacing=2.0),
                         np.random.default_rng(0))
    with pytest.raises(RowError, match="cannot tell the rows"):
        rows_from_occupancy(world.occupancy(), world.resolution)
