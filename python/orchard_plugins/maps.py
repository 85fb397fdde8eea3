"""Generated orchard maps: trunk lattices and disc rasterisation (numpy, vectorised).

The arrays follow costmap_2d: rows are y, columns are x, cell (0, 0) has its lower-left corner at
the origin, 254 (LETHAL) marks an obstacle, 0 is free.
"""
import numpy as np

__all__ = ["rasterize_discs", "orchard_lattice", "lattice_trunks", "grid_shape"]

LETHAL = 254


def grid_shape(width_m, height_m, resolution):
    """(rows, cols) of a width_m x height_m map at `resolution` (rounded to whole cells)."""
    if not (np.isfinite(resolution) and resolution > 0):
        raise ValueError(f"resolution must be finite and > 0, got {resolution!r}")
    if not (np.isfinite(width_m) and np.isfinite(height_m) and width_m > 0 and height_m > 0):
        raise ValueError(f"map size must be finite and > 0, got {width_m!r} x {height_m!r}")
    return int(round(height_m / resolution)), int(round(width_m / resolution))


def rasterize_discs(centers, radii, width_m, height_m, resolution=0.05, origin=(0.0, 0.0),
                    cover="overlap", out=None, value=LETHAL):
    """uint8 (rows, cols) array with `value` (254) in every cell a disc covers, 0 elsewhere.

    centers: (N, 2) world x, y [m]; radii: (N,) or a scalar [m]. ``cover="overlap"`` marks every
    cell whose square the disc touches (like an obstacle layer marking the cells its surface hits
    fall in: conservative); ``cover="centre"`` marks the cells whose centre lies inside the disc.
    ``out`` (a uint8 array of the right shape) is marked in place instead of a new array.
    Vectorised over discs: one numpy pass over an (N, K, K) stencil.
    """
    rows, cols = grid_shape(width_m, height_m, resolution)
    if out is None:
        out = np.zeros((rows, cols), dtype=np.uint8)
    elif out.shape != (rows, cols) or out.dtype != np.uint8:
        raise ValueError(f"out must be a uint8 array of shape {(rows, cols)}")
    c = np.asarray(centers, dtype=np.float64).reshape(-1, 2)
    r = np.broadcast_to(np.asarray(radii, dtype=np.float64), (c.shape[0],))
    if c.shape[0] == 0:
        return out
    if not (np.all(np.isfinite(c)) and np.all(np.isfinite(r)) and np.all(r >= 0)):
        raise ValueError("centers and radii must be finite, radii >= 0")
    if cover not in ("overlap", "centre"):
        raise ValueError(f"cover must be 'overlap' or 'centre', got {cover!r}")
    ox, oy = float(origin[0]), float(origin[1])
    # Cell coordinates of the centres (continuous, in cells).
    fx = (c[:, 0] - ox) / resolution
    fy = (c[:, 1] - oy) / resolution
    rc = r / resolution
    k = int(np.ceil(rc.max())) + 1
    off = np.arange(-k, k + 1)
    ix = np.floor(fx).astype(np.int64)[:, None, None] + off[None, None, :]  # (N, 1, K)
    iy = np.floor(fy).astype(np.int64)[:, None, None] + off[None, :, None]  # (N, K, 1)
    if cover == "centre":
        dx = ix + 0.5 - fx[:, None, None]
        dy = iy + 0.5 - fy[:, None, None]
        inside = dx * dx + dy * dy <= (rc * rc)[:, None, None]
    else:
        # Distance from the disc centre to the nearest point of the cell square [i, i + 1).
        dx = np.maximum(0.0, np.maximum(ix - fx[:, None, None], fx[:, None, None] - (ix + 1)))
        dy = np.maximum(0.0, np.maximum(iy - fy[:, None, None], fy[:, None, None] - (iy + 1)))
        inside = dx * dx + dy * dy < (rc * rc)[:, None, None]
    ix_b, iy_b = np.broadcast_arrays(ix, iy)
    inside &= (ix_b >= 0) & (ix_b < cols) & (iy_b >= 0) & (iy_b < rows)
    out[iy_b[inside], ix_b[inside]] = value
    return out


def lattice_trunks(width_m=40.0, height_m=20.0, row_spacing=2.0, plant_spacing=2.0, first_x=2.0,
                   first_y=1.0, origin=(0.0, 0.0)):
    """(N, 2) trunk centres: x = first_x, first_x + plant_spacing, ... < width_m and y = first_y,
    first_y + row_spacing, ... < height_m (relative to the origin)."""
    xs = np.arange(first_x, width_m - 1e-9, plant_spacing) + origin[0]
    ys = np.arange(first_y, height_m - 1e-9, row_spacing) + origin[1]
    gx, gy = np.meshgrid(xs, ys)
    return np.column_stack([gx.ravel(), gy.ravel()])


def orchard_lattice(width_m=40.0, height_m=20.0, resolution=0.05, row_spacing=2.0,
                    plant_spacing=2.0, trunk_diameter=0.15, first_x=2.0, first_y=1.0,
                    origin=(0.0, 0.0), cover="overlap"):
    """Costmap of an orchard: trunks of `trunk_diameter` on a plant_spacing x row_spacing lattice
    (for the defaults, trunks centred at x = 2, 4, ..., 38 and y = 1, 3, ..., 19)."""
    from .global_planner import Costmap

    centres = lattice_trunks(width_m, height_m, row_spacing, plant_spacing, first_x, first_y, origin)
    costs = rasterize_discs(centres, trunk_diameter / 2.0, width_m, height_m, resolution, origin,
                            cover=cover)
    return Costmap(costs, resolution=resolution, origin=origin)
