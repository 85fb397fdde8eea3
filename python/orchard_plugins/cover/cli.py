"""`orchard-nav cover MAP.yaml --tool-side right --out DIR`: the coverage route of an orchard block.

MAP.yaml is a map_server map (``image``, ``resolution``, ``origin``: rows are detected in it)
or a cover job file (``world``: a simulator orchard, see scenarios/cover/). Writes to DIR:
route.png (rows, passes numbered in driving order, headland transitions, tool-active segments),
route.yaml and route.json (the route), route.bag (a latched nav_msgs/Path on /cover/route and
the tool-active poses on /cover/tool_active). ``--sim`` (job files only) also drives the route
in the simulator with a progress bar per pass, patches the spans it missed from the rows'
other sides (``cover.patch``; ``--no-patches``: not), and writes coverage.yaml, coverage.md
and sim.png (the driven trajectory over the route).
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import yaml

__all__ = ["register", "run"]


def register(subparsers):
    # `orchard-nav analyze RUN.bag --route route.json`: the rows' coverage of a real run
    from ..analysis import cli as analysis_cli
    from .bag_coverage import analyze_route
    analysis_cli.ROUTE_REPORT = analyze_route
    p = subparsers.add_parser("cover", help="plan (and simulate) the weeding job of an orchard block",
                              description=__doc__.splitlines()[0])
    p.add_argument("map", help="map_server map YAML, or a cover job YAML with a 'world'")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--rows", default=None, help="rows YAML ({rows: [[[x, y], ...], ...]}): overrides detection")
    p.add_argument("--tool-side", choices=("left", "right", "both"), default=None,
                   help="side of the weeding tool (default right, or the job file's)")
    p.add_argument("--reach", type=float, default=None, help="[m] tool reach from base_link (default 1.2)")
    p.add_argument("--tool-width", type=float, default=None, help="[m] weeding head length along the row (default 0.3)")
    p.add_argument("--start", nargs=3, type=float, default=None, metavar=("X", "Y", "YAW"),
                   help="[m, m, rad] start pose (default: the job's, or before the first outer pass)")
    p.add_argument("--end", nargs=3, type=float, default=None, metavar=("X", "Y", "YAW"),
                   help="[m, m, rad] end pose (default: none, the job ends after the last pass)")
    p.add_argument("--run-out", type=float, default=1.0, help="[m] pass extension beyond the trunks (default 1.0)")
    p.add_argument("--robot-size", nargs=2, type=float, default=(0.6, 0.5), metavar=("LENGTH", "WIDTH"),
                   help="[m] footprint (default 0.6 0.5)")
    p.add_argument("--sim", action="store_true", help="also drive the route in the simulator (job files)")
    p.add_argument("--seed", type=int, default=None, help="world and episode seed (default: the job's, or 0)")
    p.add_argument("--no-obstacles", action="store_true", help="--sim without the job's obstacles")
    p.add_argument("--interrupt-at", type=float, default=None, metavar="S",
                   help="--sim: stop the job after S seconds and resume it from where the robot stands "
                        "(finished passes are not driven again, the interrupted one is)")
    p.add_argument("--no-patches", action="store_true",
                   help="--sim: do not patch the spans missed (by the robot's estimate) from the rows' other sides")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.add_argument("--no-plot", action="store_true", help="no pictures")
    p.set_defaults(func=run)
    return p


def _fail(msg: str) -> int:
    print(f"orchard-nav cover: {msg}", file=sys.stderr)
    return 2


def load_job(path):
    """(kind, doc) of MAP.yaml: ("map", map_server dict) or ("job", cover job dict)."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{p}: file not found")
    try:
        doc = yaml.safe_load(p.read_text())
    except yaml.YAMLError as err:
        raise ValueError(f"{p}: not valid YAML: {err}") from None
    if isinstance(doc, dict) and "world" in doc:
        return "job", doc
    if isinstance(doc, dict) and "image" in doc:
        return "map", doc
    raise ValueError(f"{p}: neither a map_server map (no 'image') nor a cover job (no 'world')")


def run(args) -> int:
    from ..analysis.mapio import MapError, load_map
    from .route import RouteError, RouteParams, ToolSpec, plan_route
    from .rows import RowError, load_rows_yaml, rows_from_occupancy
    try:
        kind, doc = load_job(args.map)
    except ValueError as err:
        return _fail(str(err))
    if args.interrupt_at is not None and not (math.isfinite(args.interrupt_at) and args.interrupt_at > 0):
        return _fail(f"--interrupt-at must be a time > 0 s, got {args.interrupt_at}")
    if args.sim and kind != "job":
        return _fail("--sim needs a simulator world: give a cover job YAML (see scenarios/cover/), not a map_server map")
    tool_doc = dict(doc.get("tool") or {}) if kind == "job" else {}
    world = None
    try:
        if kind == "job":
            from ..sim.episode import EpisodeConfig
            from ..sim.loop import build_world
            from ..sim.obstacles import ObstacleSpec
            from ..sim.world import OrchardSpec
            spec = OrchardSpec.from_dict(doc["world"])
            seed = int(args.seed if args.seed is not None else doc.get("seed", 0))
            world, _ = build_world(EpisodeConfig(world=spec), seed)
            occ, res, origin = world.occupancy(), world.resolution, (0.0, 0.0, 0.0)
            obstacles = [ObstacleSpec.from_dict(o) for o in (doc.get("obstacles") or [])]
        else:
            m = load_map(args.map)
            occ, res, origin = m.occupied, m.resolution, m.origin
            if abs(origin[2]) > 1e-9:
                return _fail("maps with a rotated origin are not supported for route planning")
            seed, obstacles = 0, []
        rows = load_rows_yaml(args.rows) if args.rows else rows_from_occupancy(occ, res, origin)
        tool = ToolSpec(side=args.tool_side or tool_doc.get("side", "right"),
                        reach=args.reach if args.reach is not None else float(tool_doc.get("reach", 1.2)),
                        width=args.tool_width if args.tool_width is not None else float(tool_doc.get("width", 0.3)))
        params = RouteParams(run_out=args.run_out, robot_length=args.robot_size[0], robot_width=args.robot_size[1])
        start = args.start or doc.get("start") if kind == "job" else args.start
        if start is None:
            r0 = rows[0]
            s = r0.s0 - params.run_out - 0.5
            t = float(r0.t(s)) - 0.5 * ((rows[1].t_mid - r0.t_mid) if len(rows) > 1 else 2.0)
            xy = r0.to_xy(s, t)
            start = (float(xy[0]), float(xy[1]), math.atan2(r0.u[1], r0.u[0]))
        end = args.end or (doc.get("end") if kind == "job" else None)
        route = plan_route(rows, tuple(float(v) for v in start), occ, res, origin[:2],
                           end=None if end is None else tuple(float(v) for v in end), tool=tool, params=params)
    except (MapError, RowError, RouteError, ValueError) as err:
        return _fail(str(err))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    d = route.to_dict()
    (out / "route.json").write_text(json.dumps(d))
    (out / "route.yaml").write_text(yaml.safe_dump(d, sort_keys=False))
    write_route_bag(route, str(out / "route.bag"))
    trunks = world.trunks[:, :2] if world is not None else _blobs(occ, res, origin)
    if not args.no_plot:
        from .plot import draw_route
        draw_route(route, str(out / "route.png"), trunks)
    print(f"rows {len(rows)}, passes {len(route.items)} ({route.method}), route {route.length:.1f} m "
          f"(passes {route.pass_length:.1f} m), snake order {route.baseline_cost:.1f} m "
          f"(estimate; this order {route.estimated_cost:.1f} m), planned in {route.compute_ms:.0f} ms")
    print(f"wrote {out / 'route.json'}, route.yaml, route.bag" + ("" if args.no_plot else ", route.png"))
    if not args.sim:
        return 0
    from .execute import drive_route
    log, rep = drive_route(route, spec, seed, [] if args.no_obstacles else obstacles,
                           progress=not args.no_progress, interrupt_at_s=args.interrupt_at,
                           patches=not args.no_patches)
    (out / "coverage.yaml").write_text(yaml.safe_dump(rep.to_dict(), sort_keys=False))
    (out / "coverage.md").write_text(rep.table() + "\n")
    if not args.no_plot:
        from .coverage import tool_command
        from .route import with_patches
        from .plot import draw_route
        on = tool_command(with_patches(route, log.patches), log.pose_true, log.pass_of_cycle)
        from .execute import static_objects
        draw_route(route, str(out / "sim.png"), trunks, log.pose_true, on, patches=log.patches,
                   objects=static_objects(log),
                   title=f"driven: {rep.distance_m:.1f} m, min row coverage {100 * min(rep.rows):.1f} %"
                   + (f", {len(log.patches.items)} patch passes" if log.patches is not None else ""))
    print(rep.table())
    return 0 if log.outcome == "success" else 1


def _blobs(occ, res, origin):
    from .rows import trunk_blobs
    return trunk_blobs(occ, res, origin)


def write_route_bag(route, path: str) -> str:
    """route.bag: the route as a latched nav_msgs/Path (/cover/route) and its tool-active poses
    (/cover/tool_active)."""
    from ..bagio import BagWriter
    poses = route.poses
    keep = np.ones(len(poses), dtype=bool)
    keep[1:] = np.hypot(*np.diff(poses[:, :2], axis=0).T) > 1e-9   # no repeated points
    with BagWriter(path, overwrite=True) as bag:
        bag.path(0.0, "/cover/route", poses[keep], latching=True)
        bag.path(0.0, "/cover/tool_active", poses[route.active], latching=True)
    return path
