"""Orchard world layout, random draws, map export (map_server PGM + YAML) and spec validation."""
import numpy as np
import pytest
import yaml

from orchard_plugins.sim import OrchardSpec, OrchardWorld, StaticObject, draw_value, polyline_distance


def test_regular_layout_positions_and_alleys():
    w = OrchardWorld(OrchardSpec(rows=3, trees_per_row=4, headland_x=3.0, headland_y=2.0))
    assert w.trunks.shape == (12, 3)
    # row j at y = 2 + 2 j, tree i at x = 3 + 2 i, radius 0.075
    assert np.allclose(np.unique(w.trunks[:, 1]), [2.0, 4.0, 6.0])
    assert np.allclose(np.unique(w.trunks[:, 0]), [3.0, 5.0, 7.0, 9.0])
    assert np.allclose(w.trunks[:, 2], 0.075)
    assert w.alley_y(0) == pytest.approx(3.0) and w.alley_y(1) == pytest.approx(5.0)
    assert w.width == pytest.approx(12.0) and w.height == pytest.approx(8.0)
    line = w.alley_centerline(1, 3.0, 9.0)
    assert np.allclose(line[:, 1], 5.0) and line[0, 0] == 3.0 and line[-1, 0] == 9.0
    assert w.gap_x(0) == pytest.approx(4.0)
    with pytest.raises(ValueError):
        w.alley_y(2)


def test_random_draws_follow_seed_and_probabilities():
    spec = OrchardSpec(rows=6, trees_per_row=40, missing_probability=0.25, position_jitter=0.03,
                       trunk_diameter_sigma=0.02)
    a = OrchardWorld(spec, np.random.default_rng(7))
    b = OrchardWorld(spec, np.random.default_rng(7))
    c = OrchardWorld(spec, np.random.default_rng(8))
    assert np.array_equal(a.trunks, b.trunks)
    assert not np.array_equal(a.trunks, c.trunks) or len(a.trunks) != len(c.trunks)
    kept = len(a.trunks) / 240
    assert 0.65 < kept < 0.85
    assert np.std(a.trunks[:, 2] * 2) == pytest.approx(0.02, rel=0.3)


def test_map_export_pgm_yaml(tmp_path):
    spec = OrchardSpec(rows=2, trees_per_row=2, headland_x=1.0, headland_y=1.0,
                       extra_objects=[StaticObject(x=2.0, y=2.0, radius=0.2, known=True),
                                      StaticObject(x=1.0, y=2.0, radius=0.2, known=False)])
    w = OrchardWorld(spec)
    pgm, yml = w.write_map(str(tmp_path))
    with open(yml) as f:
        meta = yaml.safe_load(f)
    assert meta["resolution"] == 0.05 and meta["origin"] == [0.0, 0.0, 0.0]
    assert meta["occupied_thresh"] == 0.65 and meta["free_thresh"] == 0.196 and meta["negate"] == 0
    with open(pgm, "rb") as f:
        raw = f.read()
    assert raw.startswith(b"P5\n")
    parts = raw.split(b"\n", 4)
    wdt, hgt = map(int, parts[2].split())
    img = np.frombuffer(parts[4], dtype=np.uint8).reshape(hgt, wdt)
    occ = img[::-1] == 0           # back to row 0 at y = 0
    assert np.array_equal(occ, w.occupancy())
    # trunk at (1, 1): cell (20, 20) occupied; the unknown object at (1, 2) is not in the map
    assert occ[20, 20] and occ[40, 40] and not occ[40, 20]
    costs = w.static_costs()
    assert costs.dtype == np.uint8 and set(np.unique(costs)) <= {0, 254}


@pytest.mark.parametrize("field,value", [("rows", 1), ("row_spacing", 0.0), ("trunk_diameter", np.nan),
                                         ("missing_probability", 1.5), ("position_jitter", -1.0),
                                         ("trunk_diameter", 3.0)])
def test_bad_spec_names_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        OrchardWorld(OrchardSpec(**{field: value}))


def test_from_dict_rejects_unknown_fields():
    with pytest.raises(ValueError, match="rowz"):
        OrchardSpec.from_dict({"rowz": 3})
    s = OrchardSpec.from_dict({"rows": 3, "extra_objects": [{"x": 1, "y": 2, "radius": 0.3}]})
    assert s.extra_objects[0].radius == 0.3


def test_draw_value_and_polyline_distance():
    rng = np.random.default_rng(0)
    assert draw_value(rng, 0.3) == 0.3
    v = draw_value(rng, [0.2, 0.5])
    assert 0.2 <= v <= 0.5
    with pytest.raises(ValueError):
        draw_value(rng, [0.5, 0.2])
    with pytest.raises(ValueError):
        draw_value(rng, float("nan"))
    line = np.array([[0.0, 0.0], [10.0, 0.0]])
    assert np.allclose(polyline_distance(np.array([[5.0, 0.3], [-3.0, 4.0]]), line), [0.3, 5.0])
