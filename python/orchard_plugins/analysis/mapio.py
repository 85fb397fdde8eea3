"""map_server maps (YAML + PGM/PNG) for the clearance figure of the bag analysis.

The YAML keys are map_server's: ``image``, ``resolution`` [m/cell], ``origin`` [x, y, yaw] of the
lower-left pixel, ``negate``, ``occupied_thresh``, ``free_thresh`` (and ``mode``, of which only the
occupied test matters here). A pixel is occupied when its occupancy probability
p = (255 - value) / 255 (value / 255 with ``negate: 1``) is above ``occupied_thresh``.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Tuple

import numpy as np
import yaml

from ..textio import NotUtf8Error, read_utf8

__all__ = ["MapError", "OccupancyMap", "load_map", "footprint_outline"]


class MapError(ValueError):
    """A map file that cannot be used, with a message that names the problem."""


@dataclass
class OccupancyMap:
    """A 2-D occupancy grid: ``occupied[row, col]`` with row 0 at the bottom (y grows with row)."""

    occupied: np.ndarray     # (H, W) bool
    resolution: float        # [m/cell]
    origin: Tuple[float, float, float]   # (x [m], y [m], yaw [rad]) of cell (0, 0)'s corner
    frame: str = "map"
    _dist: Optional[np.ndarray] = None

    @property
    def distance(self) -> np.ndarray:
        """[m] distance of every cell centre to the nearest occupied cell centre (0 inside), by
        the core's exact distance field (``_core.DistanceField``, the planners' own)."""
        if self._dist is None:
            if not self.occupied.any():
                self._dist = np.full(self.occupied.shape, np.inf)
            else:
                from .. import _core
                field = _core.DistanceField()
                costs = np.where(self.occupied, _core.COST_LETHAL, _core.COST_FREE).astype(np.uint8)
                field.update(costs, self.resolution, (0.0, 0.0), int(_core.COST_LETHAL))
                self._dist = np.array(field.data, dtype=np.float64)
        return self._dist

    def to_cells(self, xy: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Fractional (col, row) of world points (N, 2) in the map frame."""
        ox, oy, oth = self.origin
        dx, dy = xy[..., 0] - ox, xy[..., 1] - oy
        c, s = np.cos(-oth), np.sin(-oth)
        return (c * dx - s * dy) / self.resolution, (s * dx + c * dy) / self.resolution

    def clearance(self, xy: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Distance [m] from each point to the nearest occupied cell's edge (nearest cell, minus
        half a cell; 0 inside an occupied cell) and an inside-the-map mask. Points off the map
        get NaN."""
        col, row = self.to_cells(np.asarray(xy, dtype=np.float64))
        ci, ri = np.floor(col).astype(np.int64), np.floor(row).astype(np.int64)
        h, w = self.occupied.shape
        inside = (ci >= 0) & (ci < w) & (ri >= 0) & (ri < h)
        out = np.full(ci.shape, np.nan)
        d = self.distance[ri[inside], ci[inside]]
        out[inside] = np.maximum(d - 0.5 * self.resolution, 0.0)
        return out, inside


def load_map(yaml_path) -> OccupancyMap:
    """Loads a map_server YAML file and the image it names (PGM, PNG: whatever Pillow reads)."""
    p = Path(yaml_path)
    if not p.is_file():
        raise MapError(f"{p}: map file not found")
    try:
        meta = yaml.safe_load(read_utf8(p))
    except NotUtf8Error as err:
        raise MapError(f"{p}: {err}: is this the map YAML (not its image)?") from None
    except OSError as err:
        raise MapError(f"{p}: cannot read the file ({err.strerror})") from None
    except yaml.YAMLError as err:
        raise MapError(f"{p}: not valid YAML: {err}") from None
    if not isinstance(meta, dict):
        raise MapError(f"{p}: expected a map_server YAML mapping")
    for key in ("image", "resolution", "origin"):
        if key not in meta:
            raise MapError(f"{p}: map YAML lacks '{key}'")
    try:
        res = float(meta["resolution"])
        origin = tuple(float(v) for v in meta["origin"])
        occ_th = float(meta.get("occupied_thresh", 0.65))
        negate = int(meta.get("negate", 0))
    except (TypeError, ValueError):
        raise MapError(f"{p}: resolution, origin, occupied_thresh, negate must be numbers") from None
    if not (np.isfinite(res) and res > 0):
        raise MapError(f"{p}: resolution must be > 0, got {meta['resolution']!r}")
    if len(origin) != 3 or not all(np.isfinite(origin)):
        raise MapError(f"{p}: origin must be [x, y, yaw], got {meta['origin']!r}")
    image = Path(meta["image"])
    if not image.is_absolute():
        image = p.parent / image
    if not image.is_file():
        raise MapError(f"{p}: map image {image} not found")
    from PIL import Image, UnidentifiedImageError
    try:
        with Image.open(image) as img:
            grey = np.asarray(img.convert("L"), dtype=np.float64)
    except (UnidentifiedImageError, OSError) as err:
        raise MapError(f"{image}: cannot read the map image: {err}") from None
    prob = grey / 255.0 if negate else (255.0 - grey) / 255.0
    occupied = np.flipud(prob > occ_th)          # image row 0 is the top of the map
    return OccupancyMap(np.ascontiguousarray(occupied), res, origin,
                        str(meta.get("frame_id", "map")))


def footprint_outline(length: float, width: float, spacing: float = 0.025) -> np.ndarray:
    """Points (K, 2) [m] along the outline of a rectangle ``length`` x ``width`` centred on
    base_link, at most ``spacing`` apart (corners included)."""
    hx, hy = 0.5 * length, 0.5 * width
    corners = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy], [hx, hy]])
    pts = []
    for a, b in zip(corners[:-1], corners[1:]):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) / spacing)))
        f = np.arange(n)[:, None] / n
        pts.append(a + (b - a) * f)
    return np.vstack(pts)
