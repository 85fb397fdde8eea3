"""`orchard-nav cover MAP.yaml --tool-side right --out DIR`: the coverage route of an orchard block.

MAP.yaml is a map_server map (``image``, ``resolution``, ``origin``: rows are detected in it)
or a cover job file (``world``: a simulator orchard, see scenarios/cover/). Writes to DIR:
route.png (rows, passes numbered in driving order, headland transitions, tool-active segments),
route.yaml and route.json (the route), route.bag (a latched nav_msgs/Path on /cover/route and
the tool-active poses on /cover/tool_active). ``--sim`` (job files only) also drives the route
in the simulator with a progress bar per pass, patches the spans it missed from the rows'
other sides (``cover.patch``; ``--no-patches``: not), and writes coverage.yaml, coverage.md
and sim.png (the driven trajectory over the route).

Job files are checked field by field before anything is planned (``cover.job``), and so is
--out: one run at a time writes into it (an fcntl lock; a second run is refused at once) and
each file is moved into place whole (``OutFolder``). Exit status: 0 done (with ``--sim``: the
job finished and weeded every row to its goal, ``min_row_coverage``), 1 the simulated job
failed or missed its goal, 2 bad input or a route that cannot be driven, 130 Ctrl-C (with
``--sim`` the coverage of what was driven is written first).
"""
from __future__ import annotations

import fcntl
import json
import math
import os
import sys
from pathlib import Path
from typing import Optional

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
    p.add_argument("--min-row-coverage", type=float, default=None, metavar="F",
                   help="--sim: the goal, every row weeded at least this fraction (default: the job's "
                        "min_row_coverage, or 0.99); below it the run exits 1")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.add_argument("--no-plot", action="store_true", help="no pictures")
    p.set_defaults(func=run)
    return p


def _fail(msg: str) -> int:
    print(f"orchard-nav cover: {msg}", file=sys.stderr)
    return 2


#: exit status after Ctrl-C (128 + SIGINT), the partial coverage report written (as bench's)
INTERRUPTED = 130
#: the files a run writes into --out: the route's, then a --sim run's
ROUTE_OUTPUTS = ("route.json", "route.yaml", "route.bag", "route.png")
SIM_OUTPUTS = ("coverage.yaml", "coverage.md", "sim.png")
OUTPUTS = ROUTE_OUTPUTS + SIM_OUTPUTS
#: [m] farthest map origin accepted: past it a map's cell arithmetic (origin + index *
#: resolution, in float64) no longer resolves centimetres (UTM northings reach 1e7 m)
MAX_MAP_ORIGIN = 1e8
#: [m/s] the nominal speed a route's duration is estimated at (``execute.episode_config``'s)
NOMINAL_SPEED = 0.3


def load_job(path):
    """(kind, doc) of MAP.yaml: ("map", map_server dict) or ("job", a checked ``job.CoverJob``)."""
    from .job import load_input
    return load_input(path)


class OutFolder:
    """--out for one run: checked before anything is planned, held with an fcntl lock for the
    run, so a second ``cover`` into it is refused at once instead of mixing its files with this
    one's, and written by whole files: each is written into a hidden staging folder inside it
    and moved into place with ``os.replace``, and cover's files of an earlier run that this run
    does not rewrite (a --sim run's coverage.yaml under a plan-only run's route) are removed, so
    the folder holds one run's outputs only."""

    LOCK = ".cover.lock"

    def __init__(self, path):
        self.path = Path(path)
        self.fd: Optional[int] = None
        self.created = False
        self.committed = False
        self.staging: Optional[Path] = None

    def open(self) -> None:
        """Raises ValueError with a one-line message when --out cannot be used."""
        p = self.path
        if p.exists() and not p.is_dir():
            raise ValueError(f"--out {p} exists and is not a folder")
        self.created = not p.exists()
        try:
            p.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            self.created = False
            raise ValueError(f"--out {p}: cannot create the folder ({err.strerror})") from None
        for name in OUTPUTS:
            q = p / name
            if q.is_dir():
                self._undo()
                raise ValueError(f"{q} is a folder: remove it or choose another --out")
            if q.exists() and not q.is_file():
                self._undo()
                raise ValueError(f"{q} exists and is not a regular file: remove it or choose another --out")
        try:
            self.fd = os.open(p / self.LOCK, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as err:
            self._undo()
            raise ValueError(f"--out {p}: cannot write into the folder ({err.strerror})") from None
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            try:
                pid = os.read(self.fd, 32).decode("ascii", "replace").strip() or "unknown"
            except OSError:
                pid = "unknown"
            os.close(self.fd)
            self.fd = None
            raise ValueError(f"--out {p} is being written by another orchard-nav cover (pid {pid}): "
                             "wait for it to finish or choose another --out") from None
        os.ftruncate(self.fd, 0)
        os.write(self.fd, f"{os.getpid()}\n".encode())
        import shutil
        for old in p.glob(".cover-tmp-*"):      # a killed run's staging: with the lock held, no one's
            shutil.rmtree(old, ignore_errors=True)

    def stage(self) -> Path:
        """An empty staging folder inside --out (same file system: the moves are renames)."""
        import tempfile
        if self.staging is None:
            self.staging = Path(tempfile.mkdtemp(prefix=".cover-tmp-", dir=self.path))
        return self.staging

    def commit(self, names, replaces=()) -> None:
        """Moves the staged files ``names`` into --out and removes cover's files ``replaces``
        (of an earlier run) that are not among them."""
        for name in replaces:
            if name not in names and (self.path / name).is_file():
                (self.path / name).unlink()
        for name in names:
            os.replace(self.stage() / name, self.path / name)
        self.committed = True

    def _undo(self):
        if self.created:
            try:
                self.path.rmdir()
            except OSError:
                pass
            self.created = False

    def close(self) -> None:
        import shutil
        if self.staging is not None:
            shutil.rmtree(self.staging, ignore_errors=True)
            self.staging = None
        if self.fd is not None:
            if self.created and not self.committed:     # nothing written: leave no folder behind
                try:
                    (self.path / self.LOCK).unlink()
                except OSError:
                    pass
            os.close(self.fd)
            self.fd = None
        if not self.committed:
            self._undo()


def run(args) -> int:
    try:
        return _run(args)
    except KeyboardInterrupt:      # outside the simulated job (whose Ctrl-C writes a partial report)
        print("orchard-nav cover: interrupted", file=sys.stderr)
        return INTERRUPTED


def _run(args) -> int:
    from ..analysis.mapio import MapError, load_map
    if args.interrupt_at is not None:
        if not args.sim:
            return _fail("--interrupt-at needs --sim (it interrupts the simulated job)")
        if not (math.isfinite(args.interrupt_at) and args.interrupt_at > 0):
            return _fail(f"--interrupt-at must be a time > 0 s, got {args.interrupt_at}")
    if args.min_row_coverage is not None:
        if not args.sim:
            return _fail("--min-row-coverage needs --sim (it is the goal of the simulated job)")
        if not 0.0 <= args.min_row_coverage <= 1.0:
            return _fail(f"--min-row-coverage must be in [0, 1], got {args.min_row_coverage}")
    try:
        kind, job = load_job(args.map)
    except ValueError as err:
        return _fail(str(err))
    if args.sim and kind != "job":   # rehearse the job on the grower's own map
        from .job import CoverJob
        kind, job = "job", CoverJob(str(args.map), {"map": str(Path(args.map).resolve())})
        try:
            job.orchard_spec()
        except ValueError as err:
            return _fail(str(err))
    m = None
    if kind == "map":
        try:
            m = load_map(args.map)
        except MapError as err:
            return _fail(str(err))
        if max(abs(m.origin[0]), abs(m.origin[1])) > MAX_MAP_ORIGIN:
            return _fail(f"{args.map}: origin ({m.origin[0]:g}, {m.origin[1]:g}) is more than {MAX_MAP_ORIGIN:g} m "
                         "from 0: map coordinates that large lose the map's resolution; move the origin")
        if abs(m.origin[2]) > 1e-9:
            return _fail("maps with a rotated origin are not supported for route planning")
    out = OutFolder(args.out)
    try:
        out.open()
    except ValueError as err:
        return _fail(str(err))
    try:
        return _plan_and_drive(args, kind, job, m, out)
    finally:
        out.close()


def _plan_and_drive(args, kind, job, m, out: "OutFolder") -> int:
    from .job import check_job_geometry
    from .route import RouteError, RouteParams, ToolSpec, plan_route
    from .rows import RowError, load_rows_yaml, rows_from_occupancy
    from ..analysis.mapio import MapError
    world = spec = None
    tool_doc = job.tool if kind == "job" else {}
    try:
        params = RouteParams(run_out=args.run_out, robot_length=args.robot_size[0], robot_width=args.robot_size[1])
        params.validate()
        if kind == "job":
            from ..sim.episode import EpisodeConfig
            from ..sim.loop import build_world
            spec = job.orchard_spec()
            seed = int(args.seed if args.seed is not None else job.seed)
            if seed < 0:
                return _fail(f"--seed must be >= 0, got {seed}")
            world, _ = build_world(EpisodeConfig(world=spec), seed)
            check_job_geometry(job, world, params.half_width,
                               [(args.start, "--start", "") if args.start else (job.start, job.source, "start"),
                                (args.end, "--end", "") if args.end else (job.end, job.source, "end")])
            occ, res, origin = world.occupancy(), world.resolution, (0.0, 0.0, 0.0)
            obstacles = job.obstacle_specs()
            trunks = world.trunks
        else:
            occ, res, origin = m.occupied, m.resolution, m.origin
            seed, obstacles, trunks = 0, [], None
        # A job's simulated world plants its rows along x, so their direction is known, not
        # guessed: a square lattice in a block about as long as it is wide looks the same both
        # ways, and a map of it is refused until the rows are given (--rows).
        angle = 0.0 if kind == "job" else None
        rows = load_rows_yaml(args.rows) if args.rows else rows_from_occupancy(occ, res, origin, angle=angle)
        tool = ToolSpec(side=args.tool_side or tool_doc.get("side", "right"),
                        reach=args.reach if args.reach is not None else float(tool_doc.get("reach", 1.2)),
                        width=args.tool_width if args.tool_width is not None else float(tool_doc.get("width", 0.3)))
        start = (args.start or job.start) if kind == "job" else args.start
        if start is None:
            r0 = rows[0]
            s = r0.s0 - params.run_out - 0.5
            t = float(r0.t(s)) - 0.5 * ((rows[1].t_mid - r0.t_mid) if len(rows) > 1 else 2.0)
            xy = r0.to_xy(s, t)
            start = (float(xy[0]), float(xy[1]), math.atan2(r0.u[1], r0.u[0]))
        end = args.end or (job.end if kind == "job" else None)
        route = plan_route(rows, tuple(float(v) for v in start), occ, res, origin[:2],
                           end=None if end is None else tuple(float(v) for v in end), tool=tool, params=params,
                           trunks=trunks)
    except (MapError, RowError, RouteError, ValueError, OverflowError) as err:
        return _fail(str(err))
    if args.interrupt_at is not None:
        nominal = route.length / NOMINAL_SPEED
        if args.interrupt_at >= nominal:
            return _fail(f"--interrupt-at {args.interrupt_at:g} s is beyond the end of the job (its route takes "
                         f"about {nominal:.0f} s at {NOMINAL_SPEED} m/s): it would never interrupt it")
    d = route.to_dict()
    trunks_xy = world.trunks[:, :2] if world is not None else _blobs(occ, res, origin)
    stage = out.stage()
    try:
        (stage / "route.json").write_text(json.dumps(d))
        (stage / "route.yaml").write_text(yaml.safe_dump(d, sort_keys=False))
        write_route_bag(route, str(stage / "route.bag"))
        names = ["route.json", "route.yaml", "route.bag"]
        if not args.no_plot:
            from .plot import draw_route
            draw_route(route, str(stage / "route.png"), trunks_xy)
            names.append("route.png")
        out.commit(names, OUTPUTS)       # an earlier run's coverage is not this route's
    except OSError as err:
        return _fail(f"cannot write into --out {out.path}: {err.strerror or err}")
    print(f"rows {len(rows)}, passes {len(route.items)} ({route.method}), route {route.length:.1f} m "
          f"(passes {route.pass_length:.1f} m), snake order {route.baseline_cost:.1f} m "
          f"(estimate; this order {route.estimated_cost:.1f} m), planned in {route.compute_ms:.0f} ms")
    print(f"wrote {out.path / 'route.json'}, route.yaml, route.bag" + ("" if args.no_plot else ", route.png"))
    if not args.sim:
        return 0
    from .execute import INTERRUPTED as STOPPED, drive_route
    try:
        log, rep = drive_route(route, spec, seed, [] if args.no_obstacles else obstacles,
                               progress=not args.no_progress, interrupt_at_s=args.interrupt_at,
                               patches=not args.no_patches)
    except ValueError as err:      # the simulator refused the episode (the route files stay written)
        return _fail(f"the simulated job could not run: {err}")
    interrupted = log.outcome == STOPPED
    goal = args.min_row_coverage if args.min_row_coverage is not None else job.min_row_coverage
    worst = int(np.argmin(rep.rows))
    met = bool(rep.rows[worst] >= goal)
    doc = rep.to_dict()
    doc["goal"] = {"min_row_coverage": goal, "met": met}
    try:
        (stage / "coverage.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
        (stage / "coverage.md").write_text(rep.table() + "\n")
        out.commit(["coverage.yaml", "coverage.md"])
        if not args.no_plot:
            from .coverage import tool_command
            from .route import with_patches
            from .plot import draw_route
            on = tool_command(with_patches(route, log.patches), log.pose_true, log.pass_of_cycle)
            from .execute import static_objects
            draw_route(route, str(stage / "sim.png"), trunks_xy, log.pose_true, on, patches=log.patches,
                       objects=static_objects(log),
                       title=f"driven: {rep.distance_m:.1f} m, min row coverage {100 * min(rep.rows):.1f} %"
                       + (f", {len(log.patches.items)} patch passes" if log.patches is not None else ""))
            out.commit(["sim.png"])
    except OSError as err:
        return _fail(f"cannot write into --out {out.path}: {err.strerror or err}")
    print(rep.table())
    if interrupted:
        print(f"PARTIAL: interrupted; {out.path / 'coverage.yaml'} reports what was driven "
              f"({rep.passes_done} of {rep.passes_total} passes)", file=sys.stderr)
        return INTERRUPTED
    if args.interrupt_at is not None and rep.resumed_from_pass is None and log.outcome == "success":
        print(f"orchard-nav cover: note: the job finished at {rep.time_s:.0f} s, before --interrupt-at "
              f"{args.interrupt_at:g} s: it was not interrupted", file=sys.stderr)
    if not met:
        print(f"orchard-nav cover: goal not met: row {worst} weeded {100 * rep.rows[worst]:.1f} % "
              f"< {100 * goal:.1f} % (min_row_coverage)", file=sys.stderr)
    return 0 if log.outcome == "success" and met else 1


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
