"""`orchard-nav plan`: plan once on a generated orchard and draw the path and its clearance.

Plans with the improved A* (eq. 5-7) and, unless --no-compare, the traditional baseline on the
same lattice, prints a summary per planner and writes a two-panel picture (matplotlib Agg):
the map with both paths, and the clearance along each path against r_safe.
"""
import argparse
import math
import sys
from pathlib import Path

import numpy as np

__all__ = ["register", "main", "run", "MAX_PLAN_BYTES"]

#: [bytes] Memory a plan may take (map, distance field, both planners' buffers, the picture):
#: larger --size / finer --resolution are refused before anything is allocated.
MAX_PLAN_BYTES = 2 * 1024 ** 3
#: [bytes/cell] The estimate: costs 1 + distance field 4 + 13 per planner (two with the
#: comparison) + about 24 for the picture (float32 shading, mask, RGBA resampling).
PLOT_BYTES_PER_CELL = 24


def register(subparsers):
    """Adds the `plan` sub-command to orchard-nav."""
    p = subparsers.add_parser("plan", help="plan on a generated orchard and draw the path",
                              description=__doc__.splitlines()[0])
    add_arguments(p)
    p.set_defaults(func=run)
    return p


def add_arguments(p):
    p.add_argument("--out", default="plan.png", help="picture to write (default plan.png)")
    p.add_argument("--no-plot", action="store_true", help="print the summary only")
    p.add_argument("--traditional", action="store_true",
                   help="plan with the traditional A* only (l3 = 0, no smoothing)")
    p.add_argument("--no-compare", action="store_true",
                   help="do not add the traditional baseline to the improved plan")
    p.add_argument("--start", nargs=2, type=float, default=(1.0, 2.0), metavar=("X", "Y"))
    p.add_argument("--goal", nargs=2, type=float, default=None, metavar=("X", "Y"),
                   help="default: 1 m in from the far corner of the map")
    p.add_argument("--size", nargs=2, type=float, default=(40.0, 20.0), metavar=("W", "H"),
                   help="orchard size [m] (default 40 20)")
    p.add_argument("--resolution", type=float, default=0.05, help="[m/cell] (default 0.05)")
    p.add_argument("--row-spacing", type=float, default=2.0, help="[m] (default 2.0)")
    p.add_argument("--plant-spacing", type=float, default=2.0, help="[m] (default 2.0)")
    p.add_argument("--trunk-diameter", type=float, default=0.15, help="[m] (default 0.15)")
    p.add_argument("--r-safe", type=float, default=None, help="[m] override r_safe")


def _bytes_per_cell(args):
    from . import _core

    planners = 1 if (args.traditional or args.no_compare) else 2
    return (1 + _core.DistanceField.bytes_per_cell + planners * _core.ImprovedAStar.bytes_per_cell
            + (0 if args.no_plot else PLOT_BYTES_PER_CELL))


def picture_path(out):
    """The file matplotlib writes for --out: a name without a suffix gets .png."""
    p = Path(out)
    return p if p.suffix else p.with_name(p.name + ".png")


def check_args(args):
    """One-line message of the first unusable option, or None."""
    w, h = args.size
    if not all(math.isfinite(v) and v > 0 for v in (w, h)):
        return f"--size must be two finite numbers > 0 [m], got {w:g} {h:g}"
    for name in ("resolution", "row_spacing", "plant_spacing", "trunk_diameter"):
        v = getattr(args, name)
        if not (math.isfinite(v) and v > 0):
            return f"--{name.replace('_', '-')} must be a finite number > 0, got {v:g}"
    if args.r_safe is not None and not (math.isfinite(args.r_safe) and args.r_safe >= 0):
        return f"--r-safe must be a finite number >= 0, got {args.r_safe:g}"
    cells = math.ceil(w / args.resolution) * math.ceil(h / args.resolution)
    need = cells * _bytes_per_cell(args)
    if need > MAX_PLAN_BYTES:
        return (f"--size {w:g} {h:g} at --resolution {args.resolution:g} is {cells:.3g} cells, "
                f"about {need / 1024 ** 3:.3g} GiB; the limit is {MAX_PLAN_BYTES / 1024 ** 3:g} GiB "
                f"(a smaller map or a coarser resolution)")
    if not args.no_plot:
        from matplotlib.backend_bases import FigureCanvasBase

        kinds = FigureCanvasBase.get_supported_filetypes()
        suffix = picture_path(args.out).suffix.lower().lstrip(".")
        if suffix not in kinds:
            return (f"--out {args.out}: unknown picture format '.{suffix}' "
                    f"(known: {', '.join('.' + k for k in sorted(kinds))})")
    return None


def run(args):
    from .global_planner import ImprovedAStar, PlanningError
    from .maps import orchard_lattice

    problem = check_args(args)
    if problem:
        print(f"orchard-nav plan: {problem}", file=sys.stderr)
        return 2
    w, h = args.size
    goal = tuple(args.goal) if args.goal is not None else (w - 1.0, h - 2.0)
    cm = orchard_lattice(w, h, args.resolution, args.row_spacing, args.plant_spacing,
                         args.trunk_diameter)
    extra = {} if args.r_safe is None else {"r_safe": args.r_safe}
    modes = ["traditional"] if args.traditional else (
        ["improved"] if args.no_compare else ["improved", "traditional"])
    results = {}
    for mode in modes:
        planner = ImprovedAStar(preset=mode, **extra)
        try:
            r = planner.plan(cm, tuple(args.start) + (0.0,), goal + (0.0,))
        except PlanningError as exc:
            print(f"{mode}: planning failed: {exc}", file=sys.stderr)
            return 2
        results[mode] = (r, planner.params.r_safe)
        print(f"{mode:<12} length {r.length:8.3f} m  min clearance {r.min_clearance:6.3f} m  "
              f"expansions {r.expansions:7d}  {r.compute_ms:7.3f} ms "
              f"(distance field {r.distance_field_ms:.3f}, search {r.search_ms:.3f}, "
              f"smoothing {r.smooth_ms:.3f})")
    if not args.no_plot:
        out = picture_path(args.out)
        try:
            plot(cm, results, out)
        except OSError as exc:
            print(f"orchard-nav plan: cannot write {out}: {exc.strerror or exc}", file=sys.stderr)
            return 2
        print(f"wrote {out}")
    return 0


def plot(cm, results, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    df = cm.distance_field()
    w, h = cm.size_m
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(11, 8.5),
                                  gridspec_kw={"height_ratios": [max(h / w, 0.3) * 2.2, 1]})
    extent = (cm.origin[0], cm.origin[0] + w, cm.origin[1], cm.origin[1] + h)
    ax.imshow(np.minimum(df.data, 1.0), origin="lower", extent=extent, cmap="Greens_r",
              vmin=0, vmax=1.0, interpolation="nearest")
    ax.imshow(np.ma.masked_where(cm.costs < 254, cm.costs), origin="lower", extent=extent,
              cmap="copper", interpolation="nearest")
    colours = {"improved": "tab:blue", "traditional": "tab:red"}
    for mode, (r, r_safe) in results.items():
        p = r.poses
        ax.plot(p[:, 0], p[:, 1], color=colours[mode], lw=1.4,
                label=f"{mode}: {r.length:.2f} m, min clearance {r.min_clearance:.3f} m")
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p[:, :2], axis=0).T))])
        clear = np.array([df.distance_at(x, y) for x, y in p[:, :2]])
        ax2.plot(s, clear, color=colours[mode], lw=1.0, label=mode)
    r_safe = next(iter(results.values()))[1]
    ax2.axhline(r_safe, color="k", ls="--", lw=0.8, label=f"r_safe {r_safe} m")
    ax.set_title("orchard lattice: path and distance to the nearest trunk cell (shade, <= 1 m)")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_aspect("equal")
    ax2.set_xlabel("distance along the path [m]")
    ax2.set_ylabel("clearance [m]")
    ax2.set_ylim(0, 1.2)
    ax2.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main(argv=None):
    """Stand-alone entry: python -m orchard_plugins.plan_cli [options]."""
    p = argparse.ArgumentParser(prog="orchard-nav plan", description=__doc__.splitlines()[0])
    add_arguments(p)
    return run(p.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
