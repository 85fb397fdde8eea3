"""Reports of a benchmark run: results.json, report.md, plots and the console table.

``results.json`` is exactly ``{"scenario": NAME, "configs": {CONFIG: {"summary": {...},
"episodes": [{...}, ...]}}}``, plus ``"partial": true`` when the run was interrupted: every figure of :data:`~.metrics.FIGURES` per episode (with its
seed, outcome and cause) and, in the summary, each figure's mean with ``<figure>_ci95`` beside it
(``None`` where no episode has the figure; JSON has no NaN) and the scenario's ``safety_floors``.

The headline is safe success (``safe_success_rate``: the goal reached in time with no safety
floor broken); plain success is the second row of every table.
"""
from __future__ import annotations

import dataclasses
import json
import pathlib
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from .metrics import FIGURES, RATE_FIGURES, WORST_FIGURES, summarize
from .runner import BenchResult
from .store import clean

__all__ = ["FIGURE_LABELS", "build_results", "write_results", "write_report", "write_plots",
           "format_table", "table_markdown", "check_goals", "goals_markdown", "failures_markdown",
           "results_section", "write_all"]

#: Row label and unit of every figure in the tables.
FIGURE_LABELS = {
    "safe_success_rate": ("safe success (no floor broken)", "%"),
    "success_rate": ("success", "%"),
    "collision_rate": ("collisions", "%"),
    "trunk_collisions": ("trunk collisions per episode", ""),
    "max_lateral_deviation_m": ("max lateral deviation", "m"),
    "mean_lateral_deviation_m": ("mean lateral deviation", "m"),
    "oscillations_per_10m": ("oscillations per 10 m", ""),
    "decision_ms_median": ("decision time, median", "ms"),
    "decision_ms_p99": ("decision time, p99", "ms"),
    "mean_tracking_error_m": ("mean tracking error", "m"),
    "max_tracking_error_m": ("max tracking error", "m"),
    "mean_w_tracking_error_rad_s": ("mean angular velocity tracking error", "rad/s"),
    "min_trunk_clearance_m": ("min trunk clearance", "m"),
    "min_static_clearance_m": ("min clearance to unmapped static objects", "m"),
    "min_person_clearance_approach_m": ("min person clearance while approaching", "m"),
    "min_person_clearance_m": ("min person clearance (any time)", "m"),
    "person_contact_not_approaching": ("person touched a robot not approaching them", "%"),
    "time_under_trunk_floor_s": ("time under the trunk floor", "s"),
    "time_under_static_floor_s": ("time under the static-object floor", "s"),
    "time_under_person_floor_s": ("time under the person floor", "s"),
    "min_clearance_m": ("min trunk clearance (former name)", "m"),
    "min_obstacle_clearance_m": ("min obstacle clearance", "m"),
    "time_to_goal_s": ("time to goal (successes)", "s"),
    "replans": ("re-plans", ""),
    "stops": ("stops", ""),
    "distance_m": ("distance driven", "m"),
}


def build_results(bench: BenchResult) -> Dict[str, Any]:
    """The results.json document of a run."""
    configs = {}
    floors = getattr(bench.scenario, "safety", None)
    for name, episodes in bench.results.items():
        eps = [dict(r.figures) for r in episodes]
        summary = summarize(eps)
        if floors is not None:
            summary["safety_floors"] = dataclasses.asdict(floors)
        configs[name] = {"summary": summary, "episodes": eps}
    doc = {"scenario": bench.scenario.name, "configs": configs}
    if bench.partial:  # interrupted: some episodes missing (an uninterrupted run has no key)
        doc["partial"] = True
    return clean(doc)


def write_results(doc: Dict[str, Any], path) -> pathlib.Path:
    path = pathlib.Path(path)
    path.write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n")
    return path


# ------------------------------------------------------------------------------------ tables
def _fmt(name: str, value: Optional[float], digits: int = 3) -> str:
    if value is None:
        return "-"
    if name in RATE_FIGURES:
        return f"{100.0 * value:.1f}"
    if abs(value) >= 100:
        return f"{value:.0f}"
    return f"{value:.{digits}f}"


def _cell(summary: Dict[str, Any], name: str) -> str:
    """``mean [low, high]``, with ``(n=K)`` when only K of the episodes have the figure."""
    mean, ci = summary.get(name), summary.get(f"{name}_ci95")
    if mean is None:
        return "-"
    n, total = summary.get(f"{name}_n"), summary.get("episodes")
    count = f" (n={n})" if n is not None and total is not None and n < total else ""
    if ci is None:
        return _fmt(name, mean) + count
    return f"{_fmt(name, mean)} [{_fmt(name, ci[0])}, {_fmt(name, ci[1])}]{count}"


#: Always the first two rows: the headline and plain success beside it.
HEADLINE = ("safe_success_rate", "success_rate")
#: Not a row of the tables: the former name of min_trunk_clearance_m (kept in results.json).
HIDDEN = ("min_clearance_m",)


def _current(figures: Sequence[str]) -> List[str]:
    """A scenario's main figures, the trunk clearance's former name by its current row."""
    return list(dict.fromkeys("min_trunk_clearance_m" if f == "min_clearance_m" else f
                              for f in figures))


def _order(figures: Sequence[str]) -> List[str]:
    figures = _current(figures)
    main = [f for f in figures if f in FIGURES and f not in HEADLINE]
    return list(HEADLINE) + main + [f for f in FIGURES if f not in main and f not in HEADLINE
                                    and f not in HIDDEN]


def _change(name: str, base: Dict[str, Any], other: Dict[str, Any]) -> str:
    a, b = base.get(name), other.get(name)
    if a is None or b is None:
        return "-"
    if name in RATE_FIGURES:
        return f"{100.0 * (b - a):+.1f} pt"
    if abs(a) < 1e-12:
        return "-"
    return f"{100.0 * (b - a) / abs(a):+.1f}%"


def table_rows(doc: Dict[str, Any], figures: Sequence[str] = ()) -> List[List[str]]:
    """Rows [figure, unit, CONFIG..., change] of the comparison table (mean [95% CI])."""
    names = list(doc["configs"])
    compare = "traditional" in names and len(names) > 1
    header = ["figure", "unit"] + names
    # the column compares `improved` (else the last other configuration) with traditional
    other = "improved" if "improved" in names else next(
        (n for n in reversed(names) if n != "traditional"), None)
    if compare:
        header.append(f"{other} vs traditional")
    rows = [header]
    sums = {n: doc["configs"][n]["summary"] for n in names}
    main = set(_current(figures)) | {HEADLINE[0]}
    for fig in _order(figures):
        label, unit = FIGURE_LABELS[fig]
        if fig in RATE_FIGURES:
            unit = "%"
        row = [f"**{label}**" if fig in main else label, unit]
        row += [_cell(sums[n], fig) for n in names]
        if compare:
            row.append(_change(fig, sums["traditional"], sums[other]))
        rows.append(row)
    return rows


def _markdown(rows: List[List[str]]) -> str:
    out = ["| " + " | ".join(rows[0]) + " |", "|" + "---|" * len(rows[0])]
    out += ["| " + " | ".join(r) + " |" for r in rows[1:]]
    return "\n".join(out)


def table_markdown(doc: Dict[str, Any], figures: Sequence[str] = ()) -> str:
    """The comparison table in Markdown (as in report.md and docs/benchmarks.md)."""
    return _markdown(table_rows(doc, figures))


def format_table(doc: Dict[str, Any], figures: Sequence[str] = (), *, markup: bool = False) -> str:
    """The comparison table as plain text for the console (mean [95% CI] per configuration)."""
    rows = [[c.replace("**", "") for c in r] for r in table_rows(doc, figures)]
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = []
    for k, r in enumerate(rows):
        lines.append("  ".join(c.ljust(w) if i < 2 else c.rjust(w)
                               for i, (c, w) in enumerate(zip(r, widths))))
        if k == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


# ------------------------------------------------------------------------------------ goals
from .scenario import GOAL_PATTERN as _GOAL  # noqa: E402


def _goal_value(doc, fig: str, config: str):
    sums = doc["configs"]
    if fig == "oscillation_reduction":
        base = sums.get("traditional", {}).get("summary", {}).get("oscillations_per_10m")
        mine = sums.get(config, {}).get("summary", {}).get("oscillations_per_10m")
        if base is None or mine is None or base <= 0:
            return None
        return 1.0 - mine / base
    return sums.get(config, {}).get("summary", {}).get(fig)


def check_goals(doc: Dict[str, Any], goals: Dict[str, str], config: str = "improved"):
    """[(figure, goal, measured, met, worst)] for goals like ``{"success_rate": ">= 0.995"}``.

    Goals are judged on the summary mean (docs/benchmark_definition.md reports every figure as a mean);
    ``worst`` is the worst episode's value for :data:`~.metrics.WORST_FIGURES` (None otherwise),
    shown beside it. ``oscillation_reduction`` is 1 - improved / traditional mean oscillations
    per 10 m.
    """
    out = []
    for fig, text in goals.items():
        m = _GOAL.match(str(text))
        if not m:
            raise ValueError(f"goal for {fig}: expected e.g. '<= 0.05', got {text!r}")
        op, target = m.group(1), float(m.group(2))
        value = _goal_value(doc, fig, config)
        met = None if value is None else {"<=": value <= target, ">=": value >= target,
                                          "<": value < target, ">": value > target}[op]
        worst = doc["configs"].get(config, {}).get("summary", {}).get(f"{fig}_worst") \
            if fig in WORST_FIGURES else None
        out.append((fig, f"{op} {target:g}", value, met, worst))
    return out


def goals_markdown(doc: Dict[str, Any], goals: Dict[str, str], config: str = "improved") -> str:
    """The goals table: figure, goal, mean measured on ``config``, met, worst episode."""
    lines = [f"Goals (docs/benchmark_definition.md), judged on the mean of `{config}`:", "",
             "| figure | goal | measured (mean) | met | worst episode |", "|---|---|---|---|---|"]
    for fig, goal, value, met, worst in check_goals(doc, goals, config):
        shown = "-" if value is None else f"{value:.4g}"
        lines.append(f"| {fig} | {goal} | {shown} | "
                     f"{'-' if met is None else ('yes' if met else 'NO')} | "
                     f"{'-' if worst is None else f'{worst:.4g}'} |")
    return "\n".join(lines)


# ------------------------------------------------------------------------------------ report.md
def _timing(bench: BenchResult) -> str:
    """Per-episode CPU time, which a loaded machine inflates less than wall time."""
    cpu = np.array([r.cpu_s for res in bench.results.values() for r in res], dtype=float)
    if cpu.size == 0:
        return "no episodes"
    return (f"CPU time per episode median {np.median(cpu):.2f} s, total {cpu.sum():.0f} s "
            f"(= {cpu.sum() / 2:.0f} s of wall time on 2 idle cores)")


def failures_markdown(doc: Dict[str, Any]) -> str:
    """One line per configuration: failed episodes out of all, by cause."""
    lines = []
    for name, cfg in doc["configs"].items():
        s = cfg["summary"]
        counts: Dict[str, int] = {}
        for f in s["failures"]:
            counts[str(f["cause"])] = counts.get(str(f["cause"]), 0) + 1
        causes = ", ".join(f"{c} x {n}" for c, n in
                           sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))
        lines.append(f"- {name}: {s['failed']} of {s['episodes']} failed"
                     + (f" ({causes})" if causes else ""))
    return "\n".join(lines)


def results_section(doc: Dict[str, Any], scenario, command: str, note: str = "") -> str:
    """A scenario's results for docs/benchmarks.md from its results.json document: the command,
    the comparison table, the goals and the failures."""
    n = doc["configs"][next(iter(doc["configs"]))]["summary"]["episodes"]
    parts = [f"### {scenario.name}", "", f"    {command}", "",
             f"{n} episodes per configuration, seeds {scenario.seed}..{scenario.seed + n - 1}."
             + (f" {note}" if note else ""), "", table_markdown(doc, scenario.figures), ""]
    if scenario.goals:
        parts += [goals_markdown(doc, scenario.goals), ""]
    parts += [failures_markdown(doc), ""]
    return "\n".join(parts)


def partial_note(bench: BenchResult) -> List[str]:
    """The banner of an interrupted run's report."""
    done = sum(len(v) for v in bench.results.values())
    return [f"**PARTIAL: interrupted, {done} of {bench.expected} episodes finished**; "
            f"`--resume` with the same --out runs the missing ones.", ""]


def write_report(bench: BenchResult, doc: Dict[str, Any], path, *, command: str = "",
                 goals: Optional[Dict[str, str]] = None, plots: Sequence[str] = (),
                 failure_plots: Sequence[str] = ()) -> pathlib.Path:
    sc = bench.scenario
    n = len(bench.seeds)
    lines = [f"# {sc.name}", ""] + (partial_note(bench) if bench.partial else []) + \
        ([sc.description, ""] if sc.description else []) + [
             f"- scenario file: `{sc.source}`",
             f"- episodes: {n} per configuration, seeds {bench.seeds[0]}..{bench.seeds[-1]} "
             f"(the same for every configuration)" if n else "- episodes: 0",
             f"- nominal time {sc.nominal_time():.1f} s, time limit {sc.time_limit():.1f} s "
             f"(goal {sc.goal_tolerance_xy} m / {sc.goal_tolerance_yaw} rad)",
             f"- wall time {bench.wall_s:.1f} s with {bench.jobs} job(s)"
             f"{f' ({bench.engine})' if bench.engine.startswith('ray') else ''}; "
             f"{_timing(bench)}"]
    if command:
        lines.append(f"- command: `{command}`")
    fl = getattr(sc, "safety", None)
    if fl is not None:
        lines.append(f"- safety floors: trunk {fl.trunk_floor:g} m, unmapped static object "
                     f"{fl.static_floor:g} m, person {fl.person_floor:g} m while the robot drives "
                     f"toward them faster than {fl.approach_speed:g} m/s")
    lines += ["", "Mean [95% interval] per configuration: Wilson interval for rates, Student-t "
                  "for the other figures; the headline is safe success (the goal reached in time "
                  "with no safety floor broken), plain success beside it; the scenario's main "
                  "figures are in bold; time to goal over successful episodes only.", "",
              _markdown(table_rows(doc, sc.figures)), ""]
    for name, cfg in doc["configs"].items():
        s = cfg["summary"]
        lines.append(f"- {name}: worst episode: max lateral deviation "
                     f"{_fmt('x', s.get('max_lateral_deviation_m_worst'))} m, min trunk "
                     f"clearance {_fmt('x', s.get('min_trunk_clearance_m_worst'))} m, min "
                     f"unmapped static object clearance "
                     f"{_fmt('x', s.get('min_static_clearance_m_worst'))} m, min person "
                     f"clearance while approaching "
                     f"{_fmt('x', s.get('min_person_clearance_approach_m_worst'))} m (any time "
                     f"{_fmt('x', s.get('min_person_clearance_m_worst'))} m), min obstacle "
                     f"clearance {_fmt('x', s.get('min_obstacle_clearance_m_worst'))} m; trunk "
                     f"collisions in all episodes: {s.get('trunk_collisions_total')}; arrived "
                     f"but broke a floor: {s.get('unsafe_successes', 0)}")
        if s.get("winnable_safe_success_rate_n") is not None:
            why = ", ".join(f"{k} {v}" for k, v in s.get("no_safe_win_floors", {}).items())
            rate, ci = s.get("winnable_safe_success_rate"), s.get("winnable_safe_success_rate_ci95")
            shown = "-" if rate is None else f"{100 * rate:.1f} %" + (
                "" if ci is None else f" [{100 * ci[0]:.1f}, {100 * ci[1]:.1f}]")
            lines.append(f"- {name}: safe success over the {s['winnable_safe_success_rate_n']} "
                         f"episodes that have a safe win: {shown}; no safe win: "
                         f"{s['no_safe_win']}" + (f" ({why})" if why else ""))
    if goals:
        lines += ["", goals_markdown(doc, goals)]
    lines += ["", "## Failed episodes", "", failures_markdown(doc), ""]
    lines += _classes_section(doc, failure_plots)
    any_failed = False
    for name, cfg in doc["configs"].items():
        fails = cfg["summary"]["failures"]
        if not fails:
            continue
        any_failed = True
        lines.append(f"**{name}**: {len(fails)} of {cfg['summary']['episodes']}")
        lines.append("")
        for f in fails:
            lines.append(f"- seed {f['seed']}: {f['outcome']} ({f['cause']})"
                         + (f", class {f['class']}" if f.get("class") else ""))
        lines.append("")
    if not any_failed:
        lines.append("None.")
    if plots:
        lines += ["", "## Plots", ""] + [f"![{p}]({p})" for p in plots]
    path = pathlib.Path(path)
    path.write_text("\n".join(lines) + "\n")
    return path


def _classes_section(doc: Dict[str, Any], failure_plots: Sequence[str]) -> List[str]:
    """report.md's failure classes (bench/classify.py) and the worst failures' pictures."""
    from .classify import classes_markdown

    text = classes_markdown(doc)
    if not text:
        return []
    out = ["## Failure classes", "", "A failure is a run without safe success (a run that "
           "arrived but broke a floor is one). unavoidable: the clairvoyant oracle found no safe "
           "way (the floor that made it so beside it); perception: the ground-truth twin "
           "succeeded safely on the seed; planner: the rest (docs/benchmarks.md).", "", text, ""]
    if failure_plots:
        out += [f"![{p}]({p})" for p in failure_plots] + [""]
    return out


# ------------------------------------------------------------------------------------ plots
_COLOURS = {"traditional": "tab:red", "improved": "tab:blue"}


def _colour(name: str, i: int) -> str:
    return _COLOURS.get(name, f"C{i + 2}")


def _first_traces(bench: BenchResult):
    out = {}
    for name, results in bench.results.items():
        tr = next((r.trace for r in results if r.trace is not None), None)
        if tr is not None:
            out[name] = tr
    return out


def write_plots(bench: BenchResult, out_dir) -> List[str]:
    """Trajectories over the orchard, lateral deviation over distance, v and w commanded vs
    actual (the paper's Fig. 8), decision-time histogram. Returns the file names written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle, Polygon

    out_dir = pathlib.Path(out_dir)
    traces = _first_traces(bench)
    written: List[str] = []
    if traces:
        any_tr = next(iter(traces.values()))
        xmin, ymin, xmax, ymax = any_tr["bounds"]
        aspect = (ymax - ymin) / max(xmax - xmin, 1e-9)
        fig, ax = plt.subplots(figsize=(11, float(np.clip(11 * aspect + 2.4, 4.0, 12.0))))
        trunks = np.asarray(any_tr["trunks"]).reshape(-1, 3)
        ax.add_collection(PatchCollection([Circle((x, y), r) for x, y, r in trunks],
                                          facecolor="saddlebrown", edgecolor="none"))
        for box in any_tr.get("boxes", []):
            ax.add_patch(Polygon(box, closed=True, facecolor="0.5", alpha=0.7))
        for i, (name, tr) in enumerate(traces.items()):
            c = _colour(name, i)
            for k, plan in enumerate(tr["plans"]):
                plan = np.asarray(plan)
                if len(plan):
                    ax.plot(plan[:, 0], plan[:, 1], "--", color=c, lw=0.8, alpha=0.6,
                            label=f"{name} global plan" if k == 0 else None)
            ax.plot(tr["x"], tr["y"], color=c, lw=1.6,
                    label=f"{name} driven (seed {tr['seed']}, {tr['outcome']})")
            if tr["outcome"] == "collision" and len(tr["x"]):
                ax.plot(tr["x"][-1], tr["y"][-1], "x", color=c, ms=10, mew=2,
                        label=f"{name} collision ({tr['cause']})")
            obs = np.asarray(tr.get("obstacles", np.zeros((0, 0, 2))))
            if obs.size:
                radii = tr.get("obstacle_radii") or [0.2] * obs.shape[1]
                for j in range(obs.shape[1]):
                    ax.plot(obs[:, j, 0], obs[:, j, 1], ":", color=c, lw=1.2,
                            label=f"obstacles in the {name} run" if j == 0 else None)
                    ax.add_patch(Circle(obs[-1, j], radii[j], facecolor="none", edgecolor=c))
        start, goal = bench.scenario.route.start, bench.scenario.route.goal()
        ax.plot(*start[:2], "go", label="start")
        wps = np.array([w[:2] for w in bench.scenario.route.waypoints])
        ax.plot(wps[:, 0], wps[:, 1], "k^", ms=5, label="waypoints")
        ax.plot(*goal[:2], "r*", ms=12, label="goal")
        ax.set_xlim(xmin, xmax)
        ax.set_ylim(ymin, ymax)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(f"{bench.scenario.name}: trajectories")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=7, ncol=3)
        fig.tight_layout()
        fig.savefig(out_dir / "trajectories.png", dpi=120, bbox_inches="tight")
        plt.close(fig)
        written.append("trajectories.png")

        fig, ax = plt.subplots(figsize=(8, 3.5))
        for i, (name, tr) in enumerate(traces.items()):
            ax.plot(tr["s"], tr["lateral"], color=_colour(name, i), label=name)
        ax.set_xlabel("distance travelled [m]")
        ax.set_ylabel("lateral deviation [m]")
        ref = bench.scenario.reference.kind
        ax.set_title(f"lateral deviation to the {'global path' if ref == 'global_path' else 'reference line'}")
        ax.grid(alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(out_dir / "lateral_deviation.png", dpi=120)
        plt.close(fig)
        written.append("lateral_deviation.png")

        fig, axes = plt.subplots(2, len(traces), figsize=(5.5 * len(traces), 5), squeeze=False,
                                 sharex="col")
        for i, (name, tr) in enumerate(traces.items()):
            a, b = axes[0, i], axes[1, i]
            a.plot(tr["t"], tr["v_cmd"], label="v commanded")
            a.plot(tr["t"], tr["v_act"], label="v odometry", alpha=0.8)
            b.plot(tr["t"], tr["w_cmd"], label="w commanded")
            b.plot(tr["t"], tr["w_act"], label="w odometry", alpha=0.8)
            a.set_title(name)
            a.set_ylabel("v [m/s]")
            b.set_ylabel("w [rad/s]")
            b.set_xlabel("t [s]")
            for axx in (a, b):
                axx.grid(alpha=0.3)
                axx.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out_dir / "velocities.png", dpi=120)
        plt.close(fig)
        written.append("velocities.png")

    samples = {n: np.concatenate([np.asarray(r.decision_ms, float).ravel() for r in res
                                  if r.decision_ms is not None] or [np.zeros(0)])
               for n, res in bench.results.items()}
    samples = {n: v[np.isfinite(v)] for n, v in samples.items()}  # the goal cycle has none
    if any(v.size for v in samples.values()):
        fig, ax = plt.subplots(figsize=(7, 3.5))
        hi = max(float(np.percentile(v, 99.9)) for v in samples.values() if v.size)
        bins = np.linspace(0.0, max(hi, 1e-3), 60)
        for i, (name, v) in enumerate(samples.items()):
            if v.size:
                ax.hist(np.clip(v, 0, bins[-1]), bins=bins, alpha=0.6, color=_colour(name, i),
                        label=f"{name} (median {np.median(v):.3f} ms)")
        ax.set_xlabel("local planning cycle [ms]")
        ax.set_ylabel("cycles")
        ax.set_title("decision time per cycle")
        ax.legend()
        fig.tight_layout()
        fig.savefig(out_dir / "decision_time.png", dpi=120)
        plt.close(fig)
        written.append("decision_time.png")
    return written


def write_all(bench: BenchResult, out_dir, *, plots: bool = True, command: str = "",
              goals: Optional[Dict[str, str]] = None,
              failure_plots: Sequence[str] = ()) -> Dict[str, Any]:
    """results.json, report.md and (unless ``plots`` is False) the plots into ``out_dir``."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    doc = build_results(bench)
    write_results(doc, out_dir / "results.json")
    written = write_plots(bench, out_dir) if plots else []
    write_report(bench, doc, out_dir / "report.md", command=command, goals=goals, plots=written,
                 failure_plots=failure_plots)
    return doc
