"""`orchard-nav analyze RUN.bag`: the paper's tracking figures from a recorded run.

Exit status: 0 when the report was written (even with missing figures, listed in summary.md),
1 when not a single figure could be computed, 2 when the bag, map, options or ``--route`` are
unusable (then no report is written).
"""
import argparse
import sys
from pathlib import Path

import numpy as np

from ..textio import NotUtf8Error, read_utf8


def _waypoints(text):
    """'x1,y1;x2,y2;...' or a file of 'x y' / 'x,y' lines (# comments)."""
    p = Path(text)
    if p.is_file():
        rows = []
        try:
            lines = read_utf8(p).splitlines()
        except (OSError, NotUtf8Error) as exc:
            raise argparse.ArgumentTypeError(f"{text}: {exc}") from None
        for line in lines:
            line = line.split("#", 1)[0].strip()
            if line:
                rows.append(line.replace(",", " ").split()[:2])
    else:
        rows = [item.split(",") for item in text.split(";") if item.strip()]
    try:
        arr = np.array([[float(a), float(b)] for a, b in rows])
    except (ValueError, TypeError):
        raise argparse.ArgumentTypeError(
            f"waypoints must be 'x1,y1;x2,y2;...' or a file of 'x y' lines, got {text!r}") from None
    if len(arr) == 0 or not np.all(np.isfinite(arr)):
        raise argparse.ArgumentTypeError("waypoints must be finite and at least one")
    return arr


#: ``--route``'s report: set by the cover job's command (``orchard_plugins.cover.cli``), which
#: owns the coverage code, to a callable (args, options, out folder, the loaded run) -> exit
#: status. The analysis does not import the cover job: the cover job builds on the analysis.
#: When it also has ``check(args)`` (the route file, before the bag is read), ``compute(args,
#: options, run)`` -> (coverage, status) and ``write(coverage, out)`` -> status, a route that
#: is refused leaves no report at all (exit 2 means no report).
ROUTE_REPORT = None


def _switch(parser, name, text):
    """--NAME / --no-NAME (argparse.BooleanOptionalAction is Python >= 3.9; Noetic has 3.8)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument(f"--{name}", dest=name, action="store_true", help=text)
    group.add_argument(f"--no-{name}", dest=name, action="store_false")
    parser.set_defaults(**{name: True})


def register(subparsers):
    """Adds the ``analyze`` sub-command."""
    from .analyze import AnalysisOptions
    d = AnalysisOptions()
    p = subparsers.add_parser(
        "analyze", help="tracking figures (paper Figs. 8, 9/11, 12) from a recorded bag",
        description="Reads a ROS 1 bag (or a ROS 2 bag directory) with rosbags and writes "
                    "summary.md, figures.json and plots into --out.")
    p.add_argument("bag", help="RUN.bag (ROS 1) or a ROS 2 bag directory")
    p.add_argument("--plan-topic", default=None,
                   help="global plan, nav_msgs/Path (default: the first of "
                        "/move_base/ImprovedAStarPlanner/plan, /move_base/NavfnROS/plan, ... "
                        "in the bag, or its only */plan topic)")
    p.add_argument("--odom-topic", default=d.odom_topic, help="nav_msgs/Odometry (default %(default)s)")
    p.add_argument("--cmd-topic", default=d.cmd_topic,
                   help="geometry_msgs/Twist commands (default %(default)s)")
    p.add_argument("--pose-topic", default=None,
                   help="take the trajectory from this pose topic (e.g. amcl_pose) instead of "
                        "odometry transformed by /tf")
    p.add_argument("--map", dest="map_path", default=None,
                   help="map_server YAML (+ PGM) for the clearance figures")
    p.add_argument("--waypoints", type=_waypoints, default=None,
                   help="key points in the plan frame: 'x1,y1;x2,y2;...' or a file of 'x y' "
                        "lines (default: --n-waypoints evenly spaced along the first plan)")
    p.add_argument("--n-waypoints", type=int, default=d.n_waypoints,
                   help="number of evenly spaced key points (default %(default)s)")
    p.add_argument("--footprint", type=float, nargs=2, metavar=("LENGTH", "WIDTH"),
                   default=d.footprint, help="robot rectangle [m] for the clearance "
                                             "(default %(default)s)")
    p.add_argument("--time-source", choices=("auto", "header", "record"), default=d.time_source,
                   help="header stamps or record times (default %(default)s: header stamps "
                        "unless they are on another clock)")
    p.add_argument("--sample-rate", type=float, default=d.sample_rate,
                   help="trajectory sampling [Hz] (default %(default)s)")
    p.add_argument("--max-latency", type=float, default=d.max_latency,
                   help="largest command latency searched [s] (default %(default)s)")
    p.add_argument("--cmd-timeout", type=float, default=d.cmd_timeout,
                   help="a command holds this long [s] (default %(default)s)")
    p.add_argument("--stop-speed", type=float, default=d.stop_speed,
                   help="below this speed [m/s] the robot is stopped (default %(default)s)")
    p.add_argument("--stop-min-duration", type=float, default=d.stop_min_duration,
                   help="shortest stop counted [s] (default %(default)s)")
    p.add_argument("--oscillation-threshold", type=float, default=d.oscillation_threshold,
                   help="dead band of |w_cmd| [rad/s] (default %(default)s)")
    p.add_argument("--route", default=None,
                   help="a cover route (route.json of orchard-nav cover): also each row's coverage, "
                        "into coverage.yaml and coverage.md")
    p.add_argument("--tool-topic", default="/orchard_cover_node/tool",
                   help="--route: the tool command, std_msgs/Bool (default %(default)s; without it "
                        "in the bag, the command the route defines)")
    p.add_argument("--route-frame", default="map", help="--route: the route's frame (default %(default)s)")
    p.add_argument("--out", default=None,
                   help="report folder (default: RUN_analysis next to the bag)")
    _switch(p, "plots", "write the PNG plots (default: yes)")
    _switch(p, "progress", "progress bars on long bags (default: yes)")
    p.set_defaults(func=run)
    return p


def run(args):
    from ..bagio import BagError
    from ..outdir import prepare_output_dir
    from .analyze import AnalysisOptions, analyze_bag
    from .mapio import MapError
    from .report import write_report

    opt = AnalysisOptions(
        plan_topic=args.plan_topic, odom_topic=args.odom_topic, cmd_topic=args.cmd_topic,
        pose_topic=args.pose_topic, map_path=args.map_path, waypoints=args.waypoints,
        n_waypoints=args.n_waypoints,
        footprint=tuple(args.footprint) if args.footprint else None,
        time_source=args.time_source, sample_rate=args.sample_rate,
        max_latency=args.max_latency, cmd_timeout=args.cmd_timeout,
        stop_speed=args.stop_speed, stop_min_duration=args.stop_min_duration,
        oscillation_threshold=args.oscillation_threshold, progress=args.progress)
    bag = Path(args.bag)
    out = Path(args.out) if args.out else bag.with_name(bag.stem + "_analysis")
    try:
        opt.validate()
    except ValueError as err:  # "sample_rate must be ..." -> "--sample-rate must be ..."
        name = str(err).split(" ", 1)[0]
        flag = "--" + name.replace("_", "-") if hasattr(args, name) else name
        print(f"orchard-nav analyze: {flag}{str(err)[len(name):]}", file=sys.stderr)
        return 2
    route = getattr(args, "route", None)
    staged = route and all(hasattr(ROUTE_REPORT, k) for k in ("check", "compute", "write"))
    if route:
        if ROUTE_REPORT is None:
            print("orchard-nav analyze: --route: the cover job's command is not installed", file=sys.stderr)
            return 2
        if staged:
            rc = ROUTE_REPORT.check(args)  # a route file that is no route: before the bag is read
            if rc:
                return rc
    created = not out.exists()

    def drop_empty_out():
        if created and out.is_dir() and not any(out.iterdir()):
            out.rmdir()  # a bag that cannot be analysed leaves no empty report folder
    try:
        prepare_output_dir(out)  # a bad --out is found before the bag is read
        result = analyze_bag(args.bag, opt)
    except (BagError, MapError, ValueError) as err:
        drop_empty_out()
        print(f"orchard-nav analyze: {err}", file=sys.stderr)
        return 2
    coverage = None
    if staged:
        coverage, rc = ROUTE_REPORT.compute(args, opt, result.run)
        if rc:
            drop_empty_out()
            return rc
    try:
        write_report(result, out, plots=args.plots)
    except OSError as err:
        print(f"orchard-nav analyze: cannot write the report into {out}: "
              f"{err.strerror or err}", file=sys.stderr)
        return 2
    for p in result.problems:
        print(f"warning: {p}", file=sys.stderr)
    f = result.figures
    shown = [k for k in ("mean_tracking_error_m", "max_tracking_error_m",
                         "angular_velocity_tracking_error_radps", "command_latency_s",
                         "oscillations_per_10m", "replans", "distance_m") if f.get(k) is not None]
    print(f"report: {out}/summary.md")
    for k in shown:
        v = f[k]
        print(f"  {k} = {v:.4g}" if isinstance(v, float) else f"  {k} = {v}")
    if result.missing:
        print(f"  missing: {', '.join(result.missing)} (reasons in summary.md)")
    computed = [k for k, v in f.items() if v is not None]
    if route:
        rc = ROUTE_REPORT.write(coverage, out) if staged else ROUTE_REPORT(args, opt, out, result.run)
        if rc:
            return rc
    return 0 if computed else 1
