"""Orchard worlds from parameters: trunk rows, alleys, headlands, objects the map does not know.

Layout (REP 103, metres, map frame): tree rows run along +x. Row ``j`` (0 .. rows-1) lies on
``y = headland_y + j * row_spacing``; tree ``i`` of a row stands at ``x = headland_x + i *
plant_spacing``. Alley ``k`` (0 .. rows-2) is the lane between row ``k`` and row ``k + 1``; its
centre line is ``y = headland_y + (k + 0.5) * row_spacing``. The map covers ``[0, width] x [0,
height]`` with its origin at (0, 0).

Every random draw comes from the ``numpy.random.Generator`` handed in, so one seed gives one world.
"""
from __future__ import annotations

import dataclasses
import functools
import math
import os
from dataclasses import dataclass, field
from typing import ClassVar, List, Optional, Tuple

import numpy as np

__all__ = ["StaticObject", "OrchardSpec", "OrchardWorld", "draw_value", "polyline_distance",
           "rasterize_static", "map_layout"]


def draw_value(rng: np.random.Generator, value):
    """A scalar stays as it is; a pair ``[lo, hi]`` is drawn uniformly from that interval.

    This is how every spec field that may be random is read (scenario files write ``0.3`` or
    ``[0.2, 0.5]``). A draw is always taken for a pair, even when ``lo == hi``, so the number of
    draws (and so every later draw) does not depend on the values.
    """
    if value is None:
        return None
    if isinstance(value, (list, tuple, np.ndarray)):
        if len(value) != 2:
            raise ValueError(f"a random range must be [lo, hi], got {value!r}")
        lo, hi = float(value[0]), float(value[1])
        if not (np.isfinite(lo) and np.isfinite(hi)) or hi < lo:
            raise ValueError(f"a random range must be finite with lo <= hi, got {value!r}")
        return float(rng.uniform(lo, hi))
    v = float(value)
    if not np.isfinite(v):
        raise ValueError(f"value must be finite, got {value!r}")
    return v


@dataclass
class StaticObject:
    """A static object in the world: a disc (``radius``) or an oriented box (``length`` x ``width``).

    ``known`` objects are drawn into the map (static layer); unknown ones exist only for the lidar
    and the collision check (the paper's "unknown obstacles").
    """

    x: float = 0.0            #: [m] centre x
    y: float = 0.0            #: [m] centre y
    radius: Optional[float] = 0.25  #: [m] disc radius; None for a box
    length: Optional[float] = None  #: [m] box size along its yaw
    width: Optional[float] = None   #: [m] box size across its yaw
    yaw: float = 0.0          #: [rad] box orientation
    known: bool = False       #: drawn into the map when True
    name: str = ""            #: id used in collision causes ("collision:obstacle:<name>")

    @property
    def is_box(self) -> bool:
        return self.length is not None and self.width is not None

    def validate(self):
        vals = [self.x, self.y, self.yaw]
        if not all(np.isfinite(v) for v in vals):
            raise ValueError(f"StaticObject {self.name!r}: x, y, yaw must be finite")
        if self.is_box:
            if not (self.length > 0 and self.width > 0):
                raise ValueError(f"StaticObject {self.name!r}: length and width must be > 0")
        elif self.radius is None or not (self.radius > 0):
            raise ValueError(f"StaticObject {self.name!r}: radius must be > 0 (or give length and width)")


@dataclass
class OrchardSpec:
    """Parameters of an orchard. Units: metres, probabilities in [0, 1].

    Upper bounds (checked by validate(), so a scenario fails at load time, not in every
    episode): at most MAX_ROWS rows, MAX_TREES_PER_ROW trees a row, and a map of at most
    MAX_MAP_CELLS cells (the simulator holds the map, two costmaps, their distance fields and
    the planners' buffers: about 40 bytes a cell, 0.8 GB at the limit).
    """

    MAX_ROWS: ClassVar[int] = 500
    MAX_TREES_PER_ROW: ClassVar[int] = 5000
    MAX_MAP_CELLS: ClassVar[int] = 20_000_000

    rows: int = 4                    #: number of tree rows (alleys = rows - 1)
    trees_per_row: int = 14          #: trunks per row
    row_spacing: float = 2.0         #: [m] distance between rows (alley width, centre to centre)
    plant_spacing: float = 2.0       #: [m] distance between trunks in a row
    trunk_diameter: float = 0.15     #: [m] mean trunk diameter
    trunk_diameter_sigma: float = 0.0  #: [m] 1-sigma variation of the diameter (clipped at 0.05 m)
    position_jitter: float = 0.0     #: [m] jitter of each trunk position (x and y): the 1-sigma
                                     #: of a normal draw, or the bound of a uniform one
    jitter_distribution: str = "normal"  #: "normal" or "uniform" (x, y each in +-position_jitter)
    row_bend: float = 0.0            #: [m] sagitta of a parabolic bow of every row (toward +y
                                     #: at its middle, 0 at its first and last tree); 0: straight
    missing_probability: float = 0.0  #: probability that a tree is missing
    headland_x: float = 3.0          #: [m] free margin before the first and after the last tree
    headland_y: float = 2.0          #: [m] free margin outside the outer rows
    extra_objects: List[StaticObject] = field(default_factory=list)  #: fixed extra objects
    resolution: float = 0.05         #: [m/cell] map and costmap resolution
    #: a map_server map YAML: the world is the map's (its lower-left corner at (0, 0)); the
    #: trunks are its occupied blobs no wider than MAP_MAX_TRUNK, as the row detector finds
    #: them, each the disc whose raster has the blob's area; wider blobs are known boxes (their
    #: bounding rectangles); positions are from the map's corner; the rows, trees and
    #: spacings above are then the detected layout's, for alley indices and gaps
    map: Optional[str] = None
    MAP_MAX_TRUNK: ClassVar[float] = 0.6

    def validate(self):
        if self.map is not None:
            if not isinstance(self.map, str) or not self.map.strip():
                raise ValueError(f"OrchardSpec.map must be a map_server YAML file, got {self.map!r}")
            map_layout(self.map)      # the map must read and hold a world
        if int(self.rows) < 2:
            raise ValueError("OrchardSpec.rows must be >= 2 (an alley needs two rows)")
        if int(self.rows) > self.MAX_ROWS:
            raise ValueError(f"OrchardSpec.rows must be <= {self.MAX_ROWS}, got {self.rows!r}")
        if int(self.trees_per_row) < 1:
            raise ValueError("OrchardSpec.trees_per_row must be >= 1")
        if int(self.trees_per_row) > self.MAX_TREES_PER_ROW:
            raise ValueError(f"OrchardSpec.trees_per_row must be <= {self.MAX_TREES_PER_ROW}, "
                             f"got {self.trees_per_row!r}")
        for name in ("row_spacing", "plant_spacing", "trunk_diameter", "resolution"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"OrchardSpec.{name} must be finite and > 0, got {v!r}")
        for name in ("trunk_diameter_sigma", "position_jitter", "headland_x", "headland_y"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"OrchardSpec.{name} must be finite and >= 0, got {v!r}")
        if self.jitter_distribution not in ("normal", "uniform"):
            raise ValueError("OrchardSpec.jitter_distribution must be 'normal' or 'uniform'")
        if not np.isfinite(self.row_bend) or abs(self.row_bend) >= self.row_spacing / 2:
            raise ValueError("OrchardSpec.row_bend must be finite and below half the row spacing")
        if not (0.0 <= self.missing_probability <= 1.0):
            raise ValueError("OrchardSpec.missing_probability must be in [0, 1]")
        if self.trunk_diameter >= min(self.row_spacing, self.plant_spacing):
            raise ValueError("OrchardSpec.trunk_diameter must be smaller than the row and plant spacing")
        width = 2.0 * self.headland_x + (int(self.trees_per_row) - 1) * self.plant_spacing
        height = 2.0 * self.headland_y + (int(self.rows) - 1) * self.row_spacing
        cells = (width / self.resolution) * (height / self.resolution)
        if cells > self.MAX_MAP_CELLS:
            raise ValueError(f"OrchardSpec.resolution {self.resolution:g} m on a {width:g} x {height:g} m "
                             f"orchard gives {cells:.3g} map cells, more than the limit "
                             f"{self.MAX_MAP_CELLS:.3g} (use fewer or closer rows and trees, "
                             f"narrower headlands or a coarser resolution)")
        for o in self.extra_objects:
            o.validate()

    @classmethod
    def from_dict(cls, d: dict) -> "OrchardSpec":
        """Builds a spec from a plain dict (scenario YAML); unknown keys raise a ValueError."""
        d = dict(d or {})
        names = {f.name for f in dataclasses.fields(cls)}
        bad = set(d) - names
        if bad:
            raise ValueError(f"OrchardSpec: unknown field(s) {sorted(bad)}")
        objs = d.pop("extra_objects", [])
        spec = cls(**d, extra_objects=[o if isinstance(o, StaticObject) else StaticObject(**o) for o in objs])
        spec.validate()
        return spec


class OrchardWorld:
    """A drawn orchard: trunk discs, extra objects, bounds, map export.

    Attributes:
        spec: the OrchardSpec it was drawn from.
        trunks: (N, 3) float array of trunk ``x, y, radius`` [m].
        trunk_rc: (N, 2) int array of (row, index in row) for each trunk.
        objects: list of StaticObject (extra objects, known and unknown).
        width, height: [m] world (and map) size; origin is (0, 0).
    """

    def __init__(self, spec: OrchardSpec, rng: Optional[np.random.Generator] = None):
        spec.validate()
        self.spec = spec
        self._bend = float(spec.row_bend)
        self._row_ys = None
        if spec.map is not None:
            self._from_map(spec)
            return
        rng = np.random.default_rng(0) if rng is None else rng
        nr, nt = int(spec.rows), int(spec.trees_per_row)
        rows, idx = np.meshgrid(np.arange(nr), np.arange(nt), indexing="ij")
        rows, idx = rows.ravel(), idx.ravel()
        x = spec.headland_x + idx * spec.plant_spacing
        y = spec.headland_y + rows * spec.row_spacing + self.bend_offset(idx)
        # Draw every random number for every tree (missing or not) so the count never varies.
        if spec.jitter_distribution == "uniform":
            jitter = rng.uniform(-1.0, 1.0, size=(rows.size, 2)) * spec.position_jitter
        else:
            jitter = rng.normal(0.0, 1.0, size=(rows.size, 2)) * spec.position_jitter
        diam = spec.trunk_diameter + rng.normal(0.0, 1.0, size=rows.size) * spec.trunk_diameter_sigma
        keep = rng.random(rows.size) >= spec.missing_probability
        diam = np.clip(diam, 0.05, None)
        self.trunks = np.stack([x + jitter[:, 0], y + jitter[:, 1], diam / 2.0], axis=1)[keep]
        self.trunk_rc = np.stack([rows, idx], axis=1)[keep]
        self.objects: List[StaticObject] = []
        for i, o in enumerate(spec.extra_objects):
            o = dataclasses.replace(o, name=o.name or f"object{i}")
            self.objects.append(o)
        self.width = 2.0 * spec.headland_x + (nt - 1) * spec.plant_spacing
        self.height = 2.0 * spec.headland_y + (nr - 1) * spec.row_spacing

    def _from_map(self, spec: OrchardSpec) -> None:
        """The world of a map_server map: its trunks, its wide blobs as known boxes, its size;
        ``spec`` becomes the detected layout (rows along x) so alley indices and gaps mean
        what they mean in a drawn orchard."""
        lay = map_layout(spec.map)
        self.trunks = lay["trunks"].copy()
        self.trunk_rc = lay["trunk_rc"].copy()
        self.objects = [dataclasses.replace(o) for o in lay["objects"]]
        self.objects += [dataclasses.replace(o, name=o.name or f"object{i}")
                         for i, o in enumerate(spec.extra_objects)]
        self.width, self.height = lay["width"], lay["height"]
        self._row_ys = lay["row_ys"]
        self.spec = dataclasses.replace(spec, **lay["layout"])
        self._bend = 0.0

    # ----------------------------------------------------------------- geometry helpers
    @property
    def resolution(self) -> float:
        return float(self.spec.resolution)

    @property
    def n_alleys(self) -> int:
        if self._row_ys is not None:
            return max(len(self._row_ys) - 1, 0)
        return int(self.spec.rows) - 1

    def row_y(self, j: int) -> float:
        """[m] y of tree row ``j``."""
        if self._row_ys is not None:
            return float(self._row_ys[j])
        return self.spec.headland_y + j * self.spec.row_spacing

    def bend_offset(self, i) -> np.ndarray:
        """[m] y offset of the planted row line at (fractional) tree index ``i`` (``row_bend``'s
        parabola: 0 at the first and last tree, ``row_bend`` half way)."""
        n = max(int(self.spec.trees_per_row) - 1, 1)
        u = np.asarray(i, dtype=float) / n
        return self._bend * 4.0 * u * (1.0 - u)

    def row_line(self, j: int, step: float = 0.05) -> np.ndarray:
        """(N, 2) the planted line of tree row ``j`` from its first to its last tree position
        (with ``row_bend``; trunk jitter and missing trees are not in it): the ground truth of
        the row detection."""
        n = max(2, int(np.ceil((int(self.spec.trees_per_row) - 1) * self.spec.plant_spacing / step)) + 1)
        i = np.linspace(0.0, int(self.spec.trees_per_row) - 1, n)
        return np.stack([self.tree_x(i), self.row_y(j) + self.bend_offset(i)], axis=1)

    def alley_y(self, k: int) -> float:
        """[m] y of the centre line of alley ``k`` (between rows k and k+1)."""
        if not 0 <= k < self.n_alleys:
            raise ValueError(f"alley index {k} out of range 0..{self.n_alleys - 1}")
        if self._row_ys is not None:
            return 0.5 * float(self._row_ys[k] + self._row_ys[k + 1])
        return self.spec.headland_y + (k + 0.5) * self.spec.row_spacing

    def tree_x(self, i: float) -> float:
        """[m] x of tree ``i`` of a row (fractional i gives points between trees)."""
        return self.spec.headland_x + i * self.spec.plant_spacing

    def gap_x(self, i: int) -> float:
        """[m] x of the inter-tree gap between tree ``i`` and ``i + 1``."""
        return self.tree_x(i + 0.5)

    def alley_centerline(self, k: int, x0: Optional[float] = None, x1: Optional[float] = None,
                         step: float = 0.05) -> np.ndarray:
        """(N, 2) polyline of alley ``k``'s centre line from ``x0`` to ``x1`` (default: the
        whole world width), sampled every ``step`` metres. The S1/S3 reference line."""
        x0 = 0.0 if x0 is None else float(x0)
        x1 = self.width if x1 is None else float(x1)
        n = max(2, int(np.ceil(abs(x1 - x0) / step)) + 1)
        xs = np.linspace(x0, x1, n)
        return np.stack([xs, np.full(n, self.alley_y(k))], axis=1)

    def bounds(self) -> Tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) of the world [m]."""
        return (0.0, 0.0, self.width, self.height)

    def discs(self, known_only: bool = False) -> Tuple[np.ndarray, List[str]]:
        """(N, 3) x, y, r of every static disc (trunks first, then disc objects) and their ids."""
        objs = [o for o in self.objects if not o.is_box and (o.known or not known_only)]
        arr = np.concatenate([self.trunks, np.array([[o.x, o.y, o.radius] for o in objs],
                                                    dtype=float).reshape(-1, 3)])
        ids = ["trunk"] * len(self.trunks) + [o.name for o in objs]
        return arr, ids

    def boxes(self, known_only: bool = False) -> Tuple[np.ndarray, List[str]]:
        """(M, 5) cx, cy, half length, half width, yaw of every static box object and their ids."""
        objs = [o for o in self.objects if o.is_box and (o.known or not known_only)]
        arr = np.array([[o.x, o.y, o.length / 2, o.width / 2, o.yaw] for o in objs],
                       dtype=float).reshape(-1, 5)
        return arr, [o.name for o in objs]

    # ----------------------------------------------------------------- map export
    def grid_shape(self) -> Tuple[int, int]:
        """(height, width) of the map in cells."""
        from ..maps import grid_shape
        return grid_shape(self.width, self.height, self.resolution)

    def occupancy(self) -> np.ndarray:
        """(H, W) bool grid, row 0 at y = 0: True where a trunk or a *known* object covers the
        cell (what the map server would serve)."""
        discs, _ = self.discs(known_only=True)
        boxes, _ = self.boxes(known_only=True)
        return rasterize_static(discs, boxes, self.width, self.height, self.resolution, (0.0, 0.0))

    def static_costs(self) -> np.ndarray:
        """(H, W) uint8 static layer: 254 (lethal) on occupied cells, 0 elsewhere."""
        return np.where(self.occupancy(), np.uint8(254), np.uint8(0)).astype(np.uint8)

    def to_costmap(self):
        """The static layer as the global planner's ``orchard_plugins.Costmap`` (not inflated)."""
        from ..costmaps import make_costmap
        return make_costmap(self.static_costs(), self.resolution, (0.0, 0.0))

    def write_map(self, directory: str, name: str = "orchard", occupied_thresh: float = 0.65,
                  free_thresh: float = 0.196) -> Tuple[str, str]:
        """Writes a map_server map: ``name.pgm`` (P5, 0 = occupied, 254 = free, top row = highest
        y) and ``name.yaml`` (image, resolution, origin, negate 0, occupied_thresh, free_thresh).
        Returns (pgm path, yaml path)."""
        os.makedirs(directory, exist_ok=True)
        occ = self.occupancy()
        img = np.where(occ, 0, 254).astype(np.uint8)[::-1]  # PGM rows run top (max y) to bottom
        pgm = os.path.join(directory, name + ".pgm")
        with open(pgm, "wb") as f:
            f.write(b"P5\n# orchard_plugins.sim OrchardWorld\n%d %d\n255\n" % (img.shape[1], img.shape[0]))
            f.write(np.ascontiguousarray(img).tobytes())
        yml = os.path.join(directory, name + ".yaml")
        with open(yml, "w") as f:
            f.write(f"image: {name}.pgm\nresolution: {self.resolution:.6g}\norigin: [0.0, 0.0, 0.0]\n"
                    f"negate: 0\noccupied_thresh: {occupied_thresh}\nfree_thresh: {free_thresh}\n"
                    "mode: trinary\n")
        return pgm, yml

    def summary(self) -> dict:
        return {"trunks": int(len(self.trunks)), "objects": len(self.objects),
                "width_m": self.width, "height_m": self.height}


def polyline_distance(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Distance [m] of each of ``points`` (K, 2) to the polyline ``line`` (N, 2 or 3):
    ``analysis.metrics.project_to_path`` (the core's path projection, the one the local
    planner's re-plan trigger uses), exact over every segment. Non-finite points give NaN; an
    empty line gives inf. Line poses that are not finite are passed over, as the core's path
    passes them over (a line without a finite pose gives 0)."""
    from ..analysis.metrics import project_to_path
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    line = np.asarray(line, dtype=float)
    if line.ndim != 2 or line.shape[0] == 0 or line.shape[1] < 2:
        return np.full(p.shape[0], np.inf)
    out = np.full(p.shape[0], np.nan)
    ok = np.isfinite(p).all(axis=1)
    if ok.any():
        line = line[np.isfinite(line[:, :2]).all(axis=1)]
        out[ok] = project_to_path(p[ok], line)[0] if len(line) else 0.0
    return out


# --------------------------------------------------------------------------- rasterisation
def _cell_centres(width_m, height_m, res, origin):
    from ..maps import grid_shape
    h, w = grid_shape(width_m, height_m, res)
    xs = origin[0] + (np.arange(w) + 0.5) * res
    ys = origin[1] + (np.arange(h) + 0.5) * res
    return xs, ys, w, h


def rasterize_boxes(boxes, width_m, height_m, res, origin):
    """(H, W) bool: cells whose centre lies inside an oriented box (M, 5) (the simulator's own
    geometry; boxes are not in the planner's map API)."""
    xs, ys, w, h = _cell_centres(width_m, height_m, res, origin)
    occ = np.zeros((h, w), dtype=bool)
    for cx, cy, hl, hw, yaw in np.asarray(boxes, dtype=float).reshape(-1, 5):
        rr = math.hypot(hl, hw) + res
        i0, i1 = max(int((cx - rr - origin[0]) / res), 0), min(int((cx + rr - origin[0]) / res) + 1, w)
        j0, j1 = max(int((cy - rr - origin[1]) / res), 0), min(int((cy + rr - origin[1]) / res) + 1, h)
        if i0 >= i1 or j0 >= j1:
            continue
        X, Y = np.meshgrid(xs[i0:i1] - cx, ys[j0:j1] - cy)
        c, s = math.cos(yaw), math.sin(yaw)
        lx, ly = X * c + Y * s, -X * s + Y * c
        occ[j0:j1, i0:i1] |= (np.abs(lx) <= hl + res / 2) & (np.abs(ly) <= hw + res / 2)
    return occ


def rasterize_static(discs, boxes, width_m, height_m, res, origin):
    """(H, W) bool occupancy of discs (N, 3) (``maps.rasterize_discs``, every cell a disc
    touches) and boxes (M, 5) on a grid with the given origin."""
    from ..maps import rasterize_discs
    discs = np.asarray(discs, dtype=float).reshape(-1, 3)
    occ = rasterize_discs(discs[:, :2], discs[:, 2], width_m, height_m, res, origin) >= 254
    if len(boxes):
        occ = occ | rasterize_boxes(boxes, width_m, height_m, res, origin)
    return occ


def map_layout(path: str) -> dict:
    """What a map_server map gives the simulator (cached per file and modification time): the
    trunks (N, 3) x, y, r [m] with the map's lower-left corner at (0, 0), their (row, index),
    the wide blobs as known boxes, the world's size, the detected rows' y and the layout
    fields of OrchardSpec (rows, trees_per_row, spacings, trunk diameter, headlands). Raises
    ValueError ("OrchardSpec.map ...") for a map that cannot be read or holds no orchard."""
    try:
        mtime = os.stat(path).st_mtime_ns
    except OSError as exc:
        raise ValueError(f"OrchardSpec.map cannot read {path} ({exc.strerror})") from None
    return _map_layout(os.path.abspath(path), mtime)


@functools.lru_cache(maxsize=8)
def _map_layout(path: str, mtime: int) -> dict:
    from scipy import ndimage

    from ..analysis.mapio import MapError, load_map
    from ..cover.rows import RowError, RowParams, rows_from_points, trunk_blobs

    try:
        m = load_map(path)
    except MapError as exc:
        raise ValueError(f"OrchardSpec.map {exc}") from None
    if abs(float(m.origin[2])) > 1e-9:
        raise ValueError("OrchardSpec.map has a rotated origin, which the simulator does not "
                         "support (rotate the image instead)")
    occ = np.asarray(m.occupied, dtype=bool)
    res = float(m.resolution)
    h, w = occ.shape
    if h * w > OrchardSpec.MAX_MAP_CELLS:
        raise ValueError(f"OrchardSpec.map has {h * w} cells, more than the limit "
                         f"{OrchardSpec.MAX_MAP_CELLS:.3g}")
    max_d = OrchardSpec.MAP_MAX_TRUNK
    lab, nlab = ndimage.label(occ, structure=np.ones((3, 3), dtype=bool))
    objs = ndimage.find_objects(lab) if nlab else []
    ext = np.array([[sl[0].stop - sl[0].start, sl[1].stop - sl[1].start] for sl in objs],
                   dtype=float).reshape(-1, 2) * res
    small = np.nonzero(ext.max(axis=1) <= max_d + res)[0] + 1 if nlab else np.zeros(0, int)
    centers = trunk_blobs(occ, res, (0.0, 0.0, 0.0), max_d)      # the row detector's trunks
    cells = np.asarray(ndimage.sum(occ, lab, small), dtype=float).reshape(-1)
    # the disc whose raster (every cell it touches, as write_map and a marking costmap draw
    # it) has the blob's area A: pi r^2 + 4 r res + res^2 = A
    area = cells * res * res
    radii = np.maximum((-4 * res + np.sqrt(16 * res * res - 4 * np.pi * (res * res - area)))
                       / (2 * np.pi), res / 2)
    trunks = np.column_stack([centers.reshape(-1, 2), radii]) if len(radii) else np.zeros((0, 3))
    objects = []
    for i, sl in enumerate(objs):
        if i + 1 in set(small.tolist()):
            continue
        x0, x1 = sl[1].start * res, sl[1].stop * res
        y0, y1 = sl[0].start * res, sl[0].stop * res
        objects.append(StaticObject(x=(x0 + x1) / 2, y=(y0 + y1) / 2, radius=None,
                                    length=x1 - x0, width=y1 - y0, known=True,
                                    name=f"map_object{len(objects)}"))
    try:
        rows = rows_from_points(trunks[:, :2], RowParams(), angle=0.0) if len(trunks) else []
    except RowError:
        rows = []
    if len(rows) < 2:
        raise ValueError(f"OrchardSpec.map {path}: {len(rows)} tree row(s) along x found in "
                         f"its {len(trunks)} trunk blob(s); the simulator needs two rows for "
                         f"an alley")
    row_ys = np.array(sorted(float(np.mean(r.trunks[:, 1])) for r in rows))
    rc = np.zeros((len(trunks), 2), dtype=int)
    for j, y in enumerate(row_ys):
        rc[np.abs(trunks[:, 1] - y) < 0.5 * float(np.min(np.diff(row_ys))), 0] = j
    xs = np.sort(np.concatenate([r.trunks[:, 0] for r in rows]))
    steps = np.concatenate([np.diff(np.sort(r.trunks[:, 0])) for r in rows])
    plant = float(np.median(steps)) if len(steps) else 2.0
    row_spacing = float(np.median(np.diff(row_ys)))
    diameter = float(min(2.0 * np.median(radii), 0.9 * min(plant, row_spacing)))
    layout = {"rows": len(row_ys), "row_spacing": row_spacing, "plant_spacing": plant,
              "trees_per_row": int(round((xs[-1] - xs[0]) / plant)) + 1,
              "trunk_diameter": diameter, "trunk_diameter_sigma": 0.0, "position_jitter": 0.0,
              "row_bend": 0.0, "missing_probability": 0.0,
              "headland_x": float(xs[0]), "headland_y": float(row_ys[0])}
    return {"trunks": trunks, "trunk_rc": rc, "objects": objects, "width": w * res,
            "height": h * res, "row_ys": row_ys, "layout": layout}
