#!/usr/bin/env python3
"""Benchmark of `orchard-nav analyze` on a synthetic one-hour bag.

The bag (written once, then reused from --bag if it exists): /odom at 50 Hz, /cmd_vel at 10 Hz,
/scan at 8 Hz with 360 beams, /tf map->odom->base_link at 10 Hz, a global plan per goal every
30 s plus re-plans, from orchard_plugins.analysis.synthetic (a robot with known offset and
latency). Times the whole analysis (bag reading + figures; report writing with plots timed
separately) --repeat times, prints the median and the figures beside their truth.

    PYTHONPATH=python python bench/bench_analysis.py [--duration 3600] [--repeat 3] [--plots]
"""
import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=3600.0, help="run length [s] (default 1 h)")
    ap.add_argument("--repeat", type=int, default=3, help="timed analyses (default 3)")
    ap.add_argument("--bag", default=None, help="bag file to write/reuse (default: a temp file)")
    ap.add_argument("--out", default=None, help="report folder (default: a temp folder)")
    ap.add_argument("--plots", action="store_true", help="also time writing the report with plots")
    ap.add_argument("--target", type=float, default=30.0, help="target [s] (default 30)")
    args = ap.parse_args(argv)

    from orchard_plugins.analysis import AnalysisOptions, analyze_bag, write_report
    from orchard_plugins.analysis.synthetic import make_synthetic_run, write_synthetic_bag

    tmp = tempfile.TemporaryDirectory(prefix="bench_analysis_")
    bag = Path(args.bag) if args.bag else Path(tmp.name) / "hour.bag"
    run = make_synthetic_run(args.duration, replan_times=tuple(range(10, int(args.duration), 120)))
    if not bag.exists():
        t = time.perf_counter()
        write_synthetic_bag(bag, run, scan_rate=8.0, beams=360, tf_rate=10.0, progress=True)
        print(f"wrote {bag} ({bag.stat().st_size / 1e6:.0f} MB) in {time.perf_counter() - t:.1f} s")
    opt = AnalysisOptions(progress=False)
    times = []
    for _ in range(max(1, args.repeat)):
        t = time.perf_counter()
        result = analyze_bag(bag, opt)
        times.append(time.perf_counter() - t)
    med = statistics.median(times)
    print(f"analysis of a {args.duration / 3600:.2f} h bag (odom 50 Hz, cmd_vel 10 Hz, scan 8 Hz x 360, "
          f"tf 10 Hz): median {med:.2f} s over {len(times)} run(s) "
          f"(min {min(times):.2f}, max {max(times):.2f}); target < {args.target:.0f} s: "
          f"{'met' if med < args.target else 'NOT met'}")
    tm = result.inputs["timings_s"]
    print(f"last run: reading {tm['read']:.2f} s, figures {tm['figures']:.2f} s")
    if args.plots:
        out = Path(args.out) if args.out else Path(tmp.name) / "report"
        t = time.perf_counter()
        write_report(result, out, plots=True)
        print(f"report with plots written to {out} in {time.perf_counter() - t:.2f} s")
    print(f"{'figure':58s} {'measured':>12s} {'truth':>12s}")
    for key, value in result.figures.items():
        truth = run.truth.get(key)
        fmt = (lambda v: "-" if v is None else (f"{v:.5g}" if isinstance(v, float) else str(v)))
        print(f"{key:58s} {fmt(value):>12s} {fmt(truth):>12s}")
    for p in result.problems:
        print("problem:", p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
