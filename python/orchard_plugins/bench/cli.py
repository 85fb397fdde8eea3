"""``orchard-nav bench`` and ``orchard-nav demo``.

``bench SCENARIO.yaml``: every configuration of the scenario over the same seeds, in parallel
worker processes (or on a Ray cluster, ``--ray``), then results.json, report.md, plots and
(``--bags K``) ROS 1 bags of the first K seeds into ``--out`` (default ``reports/<scenario>/``).
Every finished episode is appended to ``OUT/episodes.jsonl`` at once; Ctrl-C writes a partial
report and ``--resume OUT`` runs only the missing episodes. ``bench SUITE.yaml``: every scenario
of a suite, one combined report (:mod:`.suite`).

``demo``: the paper's multi-point orchard run with a lateral cut-in (``scenarios/demo.yaml``),
both configurations; prints the comparison table, writes the picture of the run and a bag per
configuration.
"""
from __future__ import annotations

import os
import pathlib
import shlex
import sys
from typing import Optional

__all__ = ["register", "cmd_bench", "cmd_demo", "find_scenario", "main"]


def find_scenario(name: str) -> pathlib.Path:
    """A shipped scenario file by name (``demo.yaml``): ``$ORCHARD_SCENARIOS``, ./scenarios,
    the copy installed inside the package (pip), then the source checkout's scenarios/."""
    candidates = []
    env = os.environ.get("ORCHARD_SCENARIOS")
    if env:
        candidates.append(pathlib.Path(env) / name)
    candidates.append(pathlib.Path.cwd() / "scenarios" / name)
    package = pathlib.Path(__file__).resolve().parents[1]
    candidates.append(package / "scenarios" / name)
    candidates.append(package.parents[1] / "scenarios" / name)
    for c in candidates:
        if c.is_file():
            return c
    raise FileNotFoundError(f"scenario {name} not found (looked in "
                            f"{', '.join(str(c.parent) for c in candidates)}; set "
                            f"ORCHARD_SCENARIOS to the project's scenarios/ folder)")


def _positive_int(text: str) -> int:
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def _positive_float(text: str) -> float:
    import argparse
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be finite and > 0, got {text}")
    return value


def _count(text: str) -> int:
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def _print_table(doc, figures, file=None):
    from .report import format_table

    print(format_table(doc, figures), file=file or sys.stdout)


def _classify(bench, out_dir, *, classify: bool, failure_plots: int, plots: bool, progress: bool,
              jobs: int):
    """The failure classes (bench/classify.py) and the worst failures' pictures."""
    if not classify or bench.partial:
        return []
    from .classify import classify_failures, write_failure_plots

    kept = classify_failures(bench, progress=progress, keep_logs=failure_plots if plots else 0,
                             jobs=jobs)
    return write_failure_plots(kept, bench.scenario, out_dir) if kept else []


INTERRUPTED = 130  # exit status after Ctrl-C (128 + SIGINT), with the partial report written


def _fail(message) -> int:
    print(f"orchard-nav: {message}", file=sys.stderr)
    return 2


def _out_and_store(out, resume, default, identity=None):
    """The checked output folder and its episode store (before any episode runs); with
    ``identity`` (:func:`~.store.run_identity`) the folder is claimed for this run, and a
    ``--resume`` of a folder that holds another run is refused."""
    from ..outdir import prepare_output_dir
    from .store import EpisodeStore

    if resume and out and pathlib.Path(out) != pathlib.Path(resume):
        raise ValueError(f"--resume {resume} and --out {out}: a resumed run writes into the "
                         f"folder it resumes; give one of them")
    option = "--resume" if resume else "--out"
    if resume and not pathlib.Path(resume).is_dir():
        raise ValueError(f"--resume {resume}: no such folder (resume the --out of an earlier run)")
    out_dir = prepare_output_dir(resume or out or default, option)
    store = EpisodeStore(out_dir, resume=bool(resume))
    for line, problem in store.problems:
        print(f"orchard-nav: warning: {store.path} line {line}: {problem}; skipped, the episode "
              f"runs again", file=sys.stderr)
    if identity is not None:
        store.claim(identity)
    return out_dir, store


def _engine(jobs, ray):
    from .engines import make_engine

    engine = make_engine(jobs, ray)
    if getattr(engine, "note", None):
        print(f"orchard-nav: {engine.note}", file=sys.stderr)
    return engine


def _config_names(configs, scenarios):
    """The ``--configs`` names, each once (None: all); an empty list is refused, as it would
    otherwise silently mean every configuration."""
    if configs is None:
        return None
    names = list(dict.fromkeys(c.strip() for c in configs.split(",") if c.strip()))
    if not names:
        have = list(dict.fromkeys(c for sc in scenarios for c in sc.configs))
        raise ValueError(f"--configs: expected comma-separated configuration names, got "
                         f"{configs!r} (the file has {', '.join(have)}; leave the option out "
                         f"for all)")
    return names


def _print_scenario(bench, doc, out_dir, figures, plots):
    from .report import _timing, check_goals

    scenario = bench.scenario
    n = len(bench.seeds)
    print(f"{scenario.name}: {n} episode(s) x {len(bench.results)} configuration(s) in "
          f"{bench.wall_s:.1f} s on {bench.engine} ({_timing(bench)})")
    _print_table(doc, figures if figures is not None else scenario.figures)
    for name, cfg in doc["configs"].items():
        fails = cfg["summary"]["failures"]
        if fails:
            shown = ", ".join(f"seed {f['seed']}: {f['cause']}" for f in fails[:5])
            more = f" (+{len(fails) - 5} more)" if len(fails) > 5 else ""
            print(f"{name}: {len(fails)} failed: {shown}{more}")
            if cfg["summary"].get("failure_classes"):
                print(f"{name}: failure classes: " + ", ".join(
                    f"{k} {v}" for k, v in sorted(cfg["summary"]["failure_classes"].items())))
    if scenario.goals and not bench.partial:
        for fig, goal, value, met, _ in check_goals(doc, scenario.goals):
            shown = "-" if value is None else f"{value:.4g}"
            verdict = "-" if met is None else ("met" if met else "MISSED")
            print(f"goal {fig} {goal}: {shown} {verdict}")
    print(f"report: {out_dir / 'report.md'}  results: {out_dir / 'results.json'}")
    if plots:
        print(f"plots: {out_dir}/*.png")
    for b in [r.bag for res in bench.results.values() for r in res if r.bag]:
        print(f"bag: {b}")


def _run(scenario_path, *, episodes, jobs, out, configs, bags, plots, progress, command,
         figures=None, resume=None, ray=None, classify=True, failure_plots=3,
         seed_range=None, executive="sim", rtf=None) -> int:
    from .engines import EngineError
    from .report import write_all
    from .runner import run_benchmark
    from .scenario import ScenarioError
    from .store import StoreError
    from .suite import load_any

    try:
        from .checked_yaml import read_yaml
        from .family import is_family

        if executive != "sim" and is_family(read_yaml(scenario_path)):
            return _fail(f"{scenario_path}: --executive {executive} runs one scenario file "
                         f"(not a family or a suite)")
        if is_family(read_yaml(scenario_path)):
            return _run_family(scenario_path, episodes=episodes, jobs=jobs, out=out,
                               configs=configs, plots=plots, progress=progress, command=command,
                               resume=resume, ray=ray, classify=classify,
                               seed_range=seed_range or "holdout", bags=bags)
        if seed_range is not None:
            return _fail(f"{scenario_path}: --seed-range is for family files (a top-level "
                         f"'family' key); a scenario runs its own seeds")
        suite, scenario = load_any(scenario_path)
    except ScenarioError as exc:
        return _fail(exc)
    if suite is not None and executive != "sim":
        return _fail(f"{scenario_path}: --executive {executive} runs one scenario file "
                     f"(not a family or a suite)")
    if suite is not None:
        return _run_suite(suite, episodes=episodes, jobs=jobs, out=out, configs=configs,
                          plots=plots, progress=progress, command=command, resume=resume,
                          ray=ray, bags=bags)
    try:
        from .runner import select_configs

        names = _config_names(configs, [scenario])
        from .store import run_identity

        kind = "bench"
        if executive == "move_base":   # the real move_base (bench/movebase_executive.py)
            from .movebase_executive import MoveBaseUnavailable, prepare

            if bags:
                return _fail("--bags: the move_base executive records no bags yet")
            try:
                scenario, names, skipped = prepare(scenario, names)
            except MoveBaseUnavailable as exc:
                return _fail(exc)
            if skipped:
                print(f"orchard-nav: move_base runs {', '.join(names)}; left out (the stand-in "
                      f"loop's only): {', '.join(skipped)}", file=sys.stderr)
            if rtf is not None:
                os.environ["ORCHARD_MOVEBASE_RTF"] = str(rtf)
            classify, kind = False, "bench:move_base"   # the oracle re-runs the stand-in loop
        else:
            stock = [n for n, c in scenario.configs.items()
                     if getattr(c, "executive_planners", None) == "stock"]
            if names and set(names) & set(stock):
                return _fail(f"{scenario.source}: configuration "
                             f"{', '.join(n for n in names if n in stock)} runs the stock "
                             f"planners, which only --executive move_base has")
            names = select_configs(scenario, names or [n for n in scenario.configs
                                                       if n not in stock])
        identity = run_identity(kind, scenario.name, [(scenario, names)])
        out_dir, store = _out_and_store(out, resume, pathlib.Path("reports") / scenario.name,
                                        identity)
        with store, _engine(jobs, ray) as engine:
            bench = run_benchmark(scenario, episodes=episodes, configs=names, bags=bags,
                                  bag_dir=str(out_dir / "bags"), traces=1, progress=progress,
                                  store=store, engine=engine, executive=executive)
    except (ValueError, EngineError, StoreError) as exc:
        return _fail(exc)
    from .engines import capped_jobs

    fplots = _classify(bench, out_dir, classify=classify, failure_plots=failure_plots,
                       plots=plots, progress=progress, jobs=capped_jobs(jobs)[0])
    doc = write_all(bench, out_dir, plots=plots, command=command, goals=scenario.goals,
                    failure_plots=fplots)
    _print_scenario(bench, doc, out_dir, figures, plots)
    return _exit_status(bench, out_dir, command)


def _exit_status(bench, out_dir, command) -> int:
    """0 after a whole run; after Ctrl-C the line that says how to continue, and 130."""
    if bench.partial:
        print(f"PARTIAL: interrupted; {out_dir / 'episodes.jsonl'} keeps every finished episode; "
              f"continue with: {command} --resume {out_dir}", file=sys.stderr)
        return INTERRUPTED
    return 0


def _run_family(path, *, episodes, jobs, out, configs, plots, progress, command, resume, ray,
                classify, seed_range, bags=0) -> int:
    """A scenario family: every configuration on the first seeds of its hold-out (or tuning)
    range, each seed its own drawn episode; report.md adds the by-draw tables."""
    from .engines import EngineError, capped_jobs
    from .family import load_family, run_family, write_family
    from .runner import select_configs
    from .scenario import ScenarioError
    from .store import StoreError, run_identity

    try:
        fam = load_family(path)
        seeds = fam.seeds(seed_range, episodes)
        first = fam.episode(seeds[0]).scenario
        names = _config_names(configs, [first])
        identity = run_identity("bench", f"{fam.name}:{seed_range}",
                                [(first, select_configs(first, names))])
        out_dir, store = _out_and_store(out, resume, pathlib.Path("reports") / fam.name,
                                        identity)
        with store, _engine(jobs, ray) as engine:
            bench, drawn = run_family(fam, seed_range=seed_range, episodes=episodes,
                                      configs=names, engine=engine, store=store,
                                      progress=progress, classify=classify,
                                      jobs=capped_jobs(jobs)[0], bags=bags,
                                      bag_dir=str(out_dir / "bags"))
    except (ValueError, EngineError, StoreError, ScenarioError) as exc:
        return _fail(exc)
    doc = write_family(fam, bench, drawn, seed_range, out_dir, plots=plots, command=command)
    _print_scenario(bench, doc, out_dir, None, plots)
    return _exit_status(bench, out_dir, command)


def _run_suite(suite, *, episodes, jobs, out, configs, plots, progress, command, resume, ray,
               bags) -> int:
    """Every scenario of a suite in one run: per-scenario reports in OUT/<scenario>/, the
    combined report.md and results.json in OUT/."""
    import time

    from .engines import EngineError
    from .report import write_all
    from .runner import collect, run_tasks, scenario_tasks, select_configs
    from .store import StoreError, clean
    from .report import write_results
    from .suite import combined_for, combined_markdown

    try:
        names = _config_names(configs, [e.scenario for e in suite.entries])
        plan = []
        for e in suite.entries:
            sel = select_configs(e.scenario, names)
            plan.append((e, sel, e.scenario.seeds(episodes or e.episodes)))
        from .store import run_identity

        identity = run_identity("bench", suite.name, [(e.scenario, sel) for e, sel, _ in plan])
        out_dir, store = _out_and_store(out, resume, pathlib.Path("reports") / suite.name,
                                        identity)
        tasks = []
        for e, sel, seeds in plan:
            tasks += scenario_tasks(e.scenario, seeds=seeds, configs=sel, bags=bags,
                                    bag_dir=str(out_dir / e.scenario.name / "bags"))
        start = time.perf_counter()
        with store, _engine(jobs, ray) as engine:
            results, interrupted = run_tasks(tasks, engine=engine, store=store,
                                             progress=progress, desc=suite.name)
    except (ValueError, EngineError, StoreError) as exc:
        return _fail(exc)
    wall = time.perf_counter() - start
    docs, partial = {}, interrupted
    for e, sel, seeds in plan:
        bench = collect(e.scenario, seeds, sel, tasks, results, interrupted=interrupted,
                        wall_s=wall, engine=engine)
        partial = partial or bench.partial
        sub = out_dir / e.scenario.name
        docs[e.scenario.name] = write_all(bench, sub, plots=plots, command=command,
                                          goals=e.scenario.goals)
        _print_scenario(bench, docs[e.scenario.name], sub, None, plots)
    all_configs = list(dict.fromkeys(c for _, sel, _ in plan for c in sel))
    table = combined_markdown(suite, docs, all_configs)
    doc = {"suite": suite.name, "source": suite.source,
           "scenarios": {e.scenario.name: {"file": e.scenario.source, "weight": e.weight,
                                           "episodes": len(seeds), "results": f"{e.scenario.name}/results.json"}
                         for e, _, seeds in plan},
           "combined": {c: combined_for(suite, docs, c) for c in all_configs}}
    if partial:
        doc["partial"] = True
    write_results(clean(doc), out_dir / "results.json")
    done = sum(r is not None for r in results)
    lines = [f"# suite {suite.name}", ""]
    if partial:
        lines += [f"**PARTIAL: interrupted, {done} of {len(tasks)} episodes finished**; "
                  f"`--resume` with the same --out runs the missing ones.", ""]
    lines += ([suite.description, ""] if suite.description else []) + [
        f"- suite file: `{suite.source}`", f"- wall time {wall:.1f} s on {engine.name}",
        f"- command: `{command}`", "",
        "Per scenario and weighted over the suite (weights from the suite file); time to goal "
        "over successful episodes, divided by the scenario's nominal time. Each scenario's full "
        "report is in its folder.", "", table, ""]
    lines += [f"- [{e.scenario.name}]({e.scenario.name}/report.md)" for e in suite.entries]
    (out_dir / "report.md").write_text("\n".join(lines) + "\n")
    print(f"suite {suite.name}: {done} of {len(tasks)} episode(s) in {wall:.1f} s on "
          f"{engine.name}")
    print(table)
    print(f"report: {out_dir / 'report.md'}  results: {out_dir / 'results.json'}")
    if partial:
        print(f"PARTIAL: interrupted; continue with: {command} --resume {out_dir}",
              file=sys.stderr)
        return INTERRUPTED
    return 0


def _command_line(name: str, args) -> str:
    """The command that reproduces this run (for report.md)."""
    parts = ["orchard-nav", name]
    if name == "bench":
        parts.append(str(args.scenario))
    for opt in ("episodes", "jobs", "out", "configs", "bags", "ray", "seed_range", "rtf"):
        value = getattr(args, opt, None)
        if value is not None and not (opt == "bags" and value == 0):
            parts += [f"--{opt.replace('_', '-')}", str(value)]
    if getattr(args, "executive", "sim") != "sim":
        parts += ["--executive", args.executive]
    if getattr(args, "no_plots", False):
        parts.append("--no-plots")
    if getattr(args, "no_classify", False):
        parts.append("--no-classify")
    if getattr(args, "failure_plots", 3) != 3:
        parts += ["--failure-plots", str(args.failure_plots)]
    return " ".join(shlex.quote(p) for p in parts)


def cmd_bench(args) -> int:
    command = _command_line("bench", args)
    return _run(args.scenario, episodes=args.episodes, jobs=args.jobs, out=args.out,
                configs=args.configs, bags=args.bags, plots=not args.no_plots,
                progress=not args.quiet, command=command, resume=args.resume, ray=args.ray,
                classify=not args.no_classify, failure_plots=args.failure_plots,
                seed_range=getattr(args, "seed_range", None),
                executive=getattr(args, "executive", "sim"), rtf=getattr(args, "rtf", None))


def cmd_demo(args) -> int:
    try:
        path = find_scenario("demo.yaml")
    except FileNotFoundError as exc:
        print(f"orchard-nav: {exc}", file=sys.stderr)
        return 2
    command = _command_line("demo", args)
    return _run(path, episodes=args.episodes, jobs=args.jobs,
                out=None if args.resume else (args.out or "reports/demo"), configs=None, bags=1,
                plots=not args.no_plots, progress=not args.quiet, command=command,
                resume=args.resume)


def add_run_options(parser, ray: bool = True) -> None:
    """``--resume DIR`` and ``--ray ADDRESS`` (bench and sweep)."""
    parser.add_argument("--resume", default=None, metavar="DIR",
                        help="continue an interrupted run in DIR: its episodes.jsonl is kept and "
                             "only the missing episodes run")
    if ray:
        parser.add_argument("--ray", default=None, metavar="ADDRESS",
                            help="run the episodes on the Ray cluster at ADDRESS (HOST:PORT of "
                                 "'ray start --head', or 'auto'); needs the [cluster] extra")


def register(subparsers) -> None:
    """Add ``bench`` and ``demo`` to ``orchard-nav``'s sub-commands."""
    bench = subparsers.add_parser(
        "bench", help="run a scenario benchmark (every configuration, same seeds)",
        description="Run every planner configuration of a scenario over the same seed list "
                    "and write report.md, results.json, plots and bags.")
    bench.add_argument("scenario", help="scenario or suite YAML file (see docs/benchmarks.md)")
    bench.add_argument("--episodes", type=_positive_int, default=None,
                       help="episodes per configuration (default: the file's)")
    bench.add_argument("--jobs", type=_positive_int, default=2,
                       help="worker processes (default 2)")
    bench.add_argument("--out", default=None, help="output folder (default reports/<scenario>)")
    bench.add_argument("--configs", default=None,
                       help="comma-separated configurations to run (default: all)")
    bench.add_argument("--bags", type=_count, default=0,
                       help="record ROS 1 bags of the first K seeds of every configuration")
    bench.add_argument("--no-plots", action="store_true", help="skip the plots")
    bench.add_argument("--quiet", action="store_true", help="no progress bar")
    add_run_options(bench)
    bench.add_argument("--no-classify", action="store_true",
                       help="skip the failure classes (the oracle re-runs every failed episode "
                            "of the configurations with a ground-truth twin)")
    bench.add_argument("--failure-plots", type=_count, default=3,
                       help="pictures of the N worst failures per classified configuration "
                            "(default 3)")
    bench.add_argument("--seed-range", choices=("holdout", "tuning"), default=None,
                       help="a family file's seeds to run: the hold-out range (default; every "
                            "reported figure is on it) or the tuning range (for development)")
    bench.add_argument("--executive", choices=("sim", "move_base"), default="sim",
                       help="what drives the robot: sim (the stand-in loop, default) or move_base "
                            "(the real move_base with the plugins, on the simulator node; needs "
                            "ORCHARD_MOVEBASE_SETUP; adds a stock-planner configuration)")
    bench.add_argument("--rtf", type=_positive_float, default=None,
                       help="--executive move_base: simulated seconds per wall second "
                            "(default 4)")
    bench.set_defaults(func=cmd_bench)

    demo = subparsers.add_parser(
        "demo", help="the paper's multi-point orchard run with a lateral cut-in, both planners",
        description="Run scenarios/demo.yaml (S2's route plus a crosser) with the traditional "
                    "and the improved planners, print the comparison and write the picture of "
                    "the run and a bag per configuration.")
    demo.add_argument("--out", default=None, help="output folder (default reports/demo)")
    demo.add_argument("--episodes", type=_positive_int, default=None,
                      help="episodes per configuration (default: demo.yaml's)")
    demo.add_argument("--jobs", type=_positive_int, default=2, help="worker processes (default 2)")
    demo.add_argument("--no-plots", action="store_true", help="skip the plots")
    demo.add_argument("--quiet", action="store_true", help="no progress bar")
    demo.add_argument("--resume", default=None, metavar="DIR",
                      help="continue an interrupted run in DIR (runs only the missing episodes)")
    demo.set_defaults(func=cmd_demo)


def main(argv: Optional[list] = None) -> int:
    """``python -m orchard_plugins.bench.cli bench ...`` (same as ``orchard-nav bench ...``)."""
    import argparse

    parser = argparse.ArgumentParser(prog="orchard-nav")
    sub = parser.add_subparsers(dest="command")
    sub.required = True
    register(sub)
    argv = list(sys.argv[1:] if argv is None else argv)
    args = parser.parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
