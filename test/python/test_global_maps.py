"""Generated orchard maps: lattice geometry and the vectorised disc rasteriser."""
import numpy as np
import pytest

from orchard_plugins.maps import lattice_trunks, orchard_lattice, rasterize_discs


def test_lattice_trunk_positions():
    t = lattice_trunks()
    assert len(t) == 19 * 10
    assert set(np.round(t[:, 0], 6)) == set(np.arange(2.0, 39.0, 2.0))
    assert set(np.round(t[:, 1], 6)) == set(np.arange(1.0, 20.0, 2.0))
    cm = orchard_lattice()
    assert cm.costs.shape == (400, 800) and cm.resolution == 0.05
    # Each 0.15 m trunk centred on a cell corner covers the 4 x 4 cells its disc touches.
    assert (cm.costs == 254).sum() == 190 * 16
    assert cm.costs[cm.world_to_cell(2.01, 1.01)[::-1]] == 254
    assert cm.costs[cm.world_to_cell(3.0, 2.0)[::-1]] == 0


@pytest.mark.parametrize("cover", ["overlap", "centre"])
@pytest.mark.parametrize("seed", range(4))
def test_rasterize_discs_matches_brute_force(cover, seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 30))
    centres = np.column_stack([rng.uniform(-0.5, 5.5, n), rng.uniform(-0.5, 3.5, n)])
    radii = rng.uniform(0.0, 0.6, n)
    res, origin = 0.1, (0.2, -0.3)
    out = rasterize_discs(centres, radii, 5.0, 3.0, res, origin, cover=cover)
    rows, cols = out.shape
    ref = np.zeros_like(out)
    for r in range(rows):
        for c in range(cols):
            x0, y0 = origin[0] + c * res, origin[1] + r * res
            for (cx, cy), rad in zip(centres, radii):
                if cover == "centre":
                    inside = (x0 + res / 2 - cx) ** 2 + (y0 + res / 2 - cy) ** 2 <= rad ** 2
                else:
                    dx = max(0.0, x0 - cx, cx - (x0 + res))
                    dy = max(0.0, y0 - cy, cy - (y0 + res))
                    inside = dx * dx + dy * dy < rad ** 2
                if inside:
                    ref[r, c] = 254
                    break
    # Floating point at exact tangency may differ; allow none here (random radii).
    np.testing.assert_array_equal(out, ref)


def test_rasterize_discs_bad_input():
    with pytest.raises(ValueError, match="resolution"):
        rasterize_discs([[1, 1]], [0.1], 2, 2, 0.0)
    with pytest.raises(ValueError, match="finite"):
        rasterize_discs([[np.nan, 1]], [0.1], 2, 2, 0.1)
    with pytest.raises(ValueError, match="cover"):
        rasterize_discs([[1, 1]], [0.1], 2, 2, 0.1, cover="any")
    out = np.zeros((20, 20), np.uint8)
    assert rasterize_discs(np.zeros((0, 2)), [], 2, 2, 0.1, out=out) is out
