"""``orchard-nav bench-table``: the table of current figures that README.md and
docs/benchmarks.md show, generated from one committed results summary.

The summary (``docs/results/summary.json``) holds one row per scenario, configuration and way of
driving (``through``: ``sim``, the simulator's closed loop, or ``move_base``, a real move_base on
the simulator). A row has the headline figures of one run, the commit and date it was measured
at and the command that reproduces it::

    {"scenario": "s3_lateral_cut_in", "label": "S3 lateral cut-in",
     "file": "scenarios/s3_lateral_cut_in.yaml", "config": "improved", "through": "sim",
     "episodes": 400, "success_rate": 0.9925, "success_rate_ci95": [0.978, 0.997],
     "safe_success_rate": null, "safe_success_rate_ci95": null,
     "main": null,                      # or {"figure": "max_lateral_deviation_m", "mean", "ci95"}
     "time_to_goal_ratio": 1.12, "trunk_collisions_total": 0,
     "winnable_safe_success_rate": 0.99, "no_safe_win": 0,   # the oracle's safe-win count
     "min_trunk_clearance_worst_m": 0.114,                   # the worst episode's least clearance
     "min_person_clearance_approach_worst_m": 0.266,         # ... to a person it drove toward
     "goals": [["success_rate", ">=", 0.99]],   # the benchmark definition's, judged here
     "commit": "b0e1bfd", "date": "2026-12-24",
     "command": "orchard-nav bench scenarios/s3_lateral_cut_in.yaml --configs improved --jobs 2"}

Safe success (success with no safety floor broken) is the headline and comes first. A figure a
row does not have (``null`` or absent) shows as ``-``, so a column can be filled in
later runs without touching this code. The ``through`` column is shown once any row is not
``sim``.

Usage:

- ``orchard-nav bench-table`` prints the table of the summary;
- ``orchard-nav bench-table REPORT_DIR ... --commit REV`` reads each ``REPORT_DIR/results.json``
  (a scenario's or a suite's) and updates the summary's rows from it (goals, label and the main
  figure's name are kept from the row it replaces);
- ``--write FILE ...`` puts the table between the markers ``<!-- figures:begin -->`` and
  ``<!-- figures:end -->`` of each file; ``--check FILE ...`` exits 1 when one differs.

A marker may select configurations: ``<!-- figures:begin config=improved -->``.
"""
from __future__ import annotations

import datetime
import json
import os
import pathlib
import re
import subprocess
import sys
from typing import Any, Dict, Iterable, List, Optional, Sequence

__all__ = ["load_summary", "render", "replace_blocks", "update_from_results", "register", "main"]

SUMMARY = pathlib.Path("docs") / "results" / "summary.json"


def checkout_root() -> pathlib.Path:
    """The checkout the summary, the scenarios and the docs are in: the current folder when it
    has the summary (an installed package is not inside its checkout), else the source tree
    this module was loaded from."""
    cwd = pathlib.Path.cwd()
    if (cwd / SUMMARY).is_file():
        return cwd
    return pathlib.Path(__file__).resolve().parents[3]


def default_summary() -> pathlib.Path:
    return checkout_root() / SUMMARY

BEGIN = re.compile(r"<!-- figures:begin(?P<opts>[^>]*?)\s*-->")
END = "<!-- figures:end -->"

#: How a figure is written in the table: (label, unit, scale, digits).
FIGURES = {
    "success_rate": ("success", "%", 100.0, 2),
    "safe_success_rate": ("safe success", "%", 100.0, 2),
    "max_lateral_deviation_m": ("max lateral deviation", "m", 1.0, 3),
    "mean_lateral_deviation_m": ("mean lateral deviation", "m", 1.0, 3),
    "mean_tracking_error_m": ("mean tracking error", "m", 1.0, 3),
    "max_tracking_error_m": ("max tracking error", "m", 1.0, 3),
    "min_clearance_m": ("min trunk clearance", "m", 1.0, 3),
    "winnable_safe_success_rate": ("safe success where a safe win exists", "%", 100.0, 2),
    "min_trunk_clearance_worst_m": ("least trunk clearance", "m", 1.0, 3),
    "min_person_clearance_approach_worst_m": ("least person clearance approaching", "m", 1.0, 3),
    "time_to_goal_ratio": ("time / nominal", "x", 1.0, 2),
    "trunk_collisions_total": ("trunk collisions", "", 1.0, 0),
}

HEADER = ["scenario", "configuration", "episodes", "safe success [95 %]", "success [95 %]",
          "main figure", "time / nominal", "trunk collisions",
          "least clearance: trunk / person approaching", "goal", "measured at", "command"]

OPS = {">=": lambda a, b: a >= b, "<=": lambda a, b: a <= b}


def load_summary(path=None) -> Dict[str, Any]:
    path = default_summary() if path is None else path
    doc = json.loads(pathlib.Path(path).read_text(encoding="utf-8"))
    if not isinstance(doc, dict) or not isinstance(doc.get("rows"), list):
        raise ValueError(f"{path}: expected an object with a 'rows' list")
    return doc


def _num(value, digits: int) -> str:
    text = f"{value:.{digits}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".") if digits > 1 else text
    return text


def _value(name: str, value) -> str:
    _, unit, scale, digits = FIGURES[name]
    v = value * scale
    if unit == "%":
        return f"{_num(v, digits)} %"
    if unit == "x":
        return f"{v:.{digits}f}x"
    if unit:
        return f"{v:.{digits}f} {unit}"
    return f"{v:.0f}"


def _interval(name: str, ci) -> str:
    if not ci or ci[0] is None:
        return ""
    _, unit, scale, digits = FIGURES[name]
    d = 1 if unit == "%" else digits
    return f" [{ci[0] * scale:.{d}f}, {ci[1] * scale:.{d}f}]"


def _rate(row, name: str) -> str:
    value = row.get(name)
    if value is None:
        return "-"
    return _value(name, value) + _interval(name, row.get(f"{name}_ci95"))


def _main(row) -> str:
    main = row.get("main")
    if not main or main.get("mean") is None:
        return "-"
    name = main["figure"]
    label = FIGURES.get(name, (name,))[0]
    if name not in FIGURES:
        return f"{label} {main['mean']:.3g}"
    return f"{label} {_value(name, main['mean'])}{_interval(name, main.get('ci95'))}"


def _goal(row) -> str:
    goals = row.get("goals") or []
    if not goals:
        return "-"
    parts, met = [], True
    for name, op, bound in goals:
        value = row["main"]["mean"] if (row.get("main") or {}).get("figure") == name \
            else row.get(name)
        if value is None and name == "winnable_safe_success_rate":
            # a run without a ground-truth twin has no failure classes: safe success over all
            # episodes is a lower bound of it
            value = row.get("safe_success_rate")
        parts.append(f"{op} {_value(name, bound)}")
        met = met and value is not None and OPS[op](value, bound)
    return f"{', '.join(parts)}: {'met' if met else 'NOT met'}"


def _least(row) -> str:
    """The worst episode's trunk clearance and clearance to a person the robot drove toward."""
    trunk = row.get("min_trunk_clearance_worst_m")
    person = row.get("min_person_clearance_approach_worst_m")
    if trunk is None and person is None:
        return "-"
    show = lambda name, v: "-" if v is None else _value(name, v)  # noqa: E731
    return (f"{show('min_trunk_clearance_worst_m', trunk)} / "
            f"{show('min_person_clearance_approach_worst_m', person)}")


def _safe(row) -> str:
    """Safe success, and how many episodes had no safe win at all (the oracle's count)."""
    text = _rate(row, "safe_success_rate")
    if row.get("no_safe_win"):
        text += f", {int(row['no_safe_win'])} with no safe win"
    return text


def _cells(row, through: bool) -> List[str]:
    label = row.get("label") or row["scenario"]
    cells = [label, f"`{row['config']}`"]
    if through:
        cells.append(row.get("through", "sim"))
    trunk = row.get("trunk_collisions_total")
    ratio = row.get("time_to_goal_ratio")
    cells += [str(row.get("episodes", "-")), _safe(row),
              _rate(row, "success_rate"), _main(row),
              "-" if ratio is None else _value("time_to_goal_ratio", ratio),
              "-" if trunk is None else str(int(trunk)), _least(row), _goal(row),
              f"`{row.get('commit', '?')}` {row.get('date', '')}".rstrip(),
              f"`{row['command']}`" if row.get("command") else "-"]
    return cells


def render(summary: Dict[str, Any], configs: Optional[Iterable[str]] = None) -> str:
    """The Markdown table of the summary's rows (of ``configs`` only, when given)."""
    keep = set(configs) if configs else None
    rows = [r for r in summary["rows"] if keep is None or r["config"] in keep]
    through = any(r.get("through", "sim") != "sim" for r in summary["rows"])
    header = HEADER[:2] + (["through"] if through else []) + HEADER[2:]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cells(r, through)) + " |" for r in rows]
    note = summary.get("note")
    if note:
        lines += ["", note]
    return "\n".join(lines)


def _options(text: str) -> Dict[str, List[str]]:
    out = {}
    for item in text.split():
        key, _, value = item.partition("=")
        out[key] = [v for v in value.split(",") if v]
    return out


def replace_blocks(text: str, summary: Dict[str, Any], source: str = "<text>") -> str:
    """``text`` with every marked block replaced by the table it selects."""
    out, pos = [], 0
    for m in BEGIN.finditer(text):
        if m.start() < pos:
            continue
        end = text.find(END, m.end())
        if end < 0:
            raise ValueError(f"{source}: {m.group(0)} without {END}")
        opts = _options(m.group("opts"))
        unknown = set(opts) - {"config"}
        if unknown:
            raise ValueError(f"{source}: unknown marker option(s) {sorted(unknown)}")
        out += [text[pos:m.end()], "\n", render(summary, opts.get("config")), "\n"]
        pos = end
    if not out:
        raise ValueError(f"{source}: no {BEGIN.pattern} ... {END} block")
    out.append(text[pos:])
    return "".join(out)


# ------------------------------------------------------------------ updating from a run's output
def _scenario_file(name: str, hint: Optional[str]) -> Optional[pathlib.Path]:
    root = checkout_root()
    if hint and (root / hint).is_file():
        return root / hint
    for path in sorted((root / "scenarios").rglob("*.yaml")):
        if path.stem == name:
            return path
    return None


def _nominal_time(path: Optional[pathlib.Path]) -> Optional[float]:
    if path is None:
        return None
    from .scenario import load_scenario

    return load_scenario(path, geometry=False).nominal_time()


def _row_from(name: str, config: str, s: Dict[str, Any], old: Dict[str, Any], file_hint,
              commit: str, date: str, through: str) -> Dict[str, Any]:
    path = _scenario_file(name, file_hint or old.get("file"))
    rel = str(path.relative_to(checkout_root())) if path else old.get("file")
    row = {"scenario": name, "label": old.get("label", name), "file": rel, "config": config,
           "through": through, "episodes": s.get("episodes")}
    for fig in ("success_rate", "safe_success_rate"):
        row[fig] = s.get(fig)
        row[f"{fig}_ci95"] = s.get(f"{fig}_ci95")
    main = (old.get("main") or {}).get("figure")
    row["main"] = ({"figure": main, "mean": s.get(main), "ci95": s.get(f"{main}_ci95")}
                   if main else None)
    nominal = _nominal_time(path)
    ttg = s.get("time_to_goal_s")
    row["time_to_goal_ratio"] = round(ttg / nominal, 4) if ttg is not None and nominal else None
    row["trunk_collisions_total"] = s.get("trunk_collisions_total")
    row["winnable_safe_success_rate"] = s.get("winnable_safe_success_rate")
    row["no_safe_win"] = s.get("no_safe_win")
    row["min_trunk_clearance_worst_m"] = s.get("min_trunk_clearance_m_worst")
    row["min_person_clearance_approach_worst_m"] = s.get("min_person_clearance_approach_m_worst")
    row["goals"] = old.get("goals", [])
    row["commit"], row["date"] = commit, date
    row["command"] = old.get("command") or (
        f"orchard-nav bench {rel} --configs {config} --jobs 2" if rel else None)
    return row


def _scenario_docs(doc: Dict[str, Any]):
    """(name, scenario results, file) of a scenario's or a suite's results.json."""
    if "configs" in doc:
        yield doc["scenario"], doc, None
    elif "scenarios" in doc:
        for name, entry in doc["scenarios"].items():
            yield name, entry["results"], entry.get("file")
    else:
        raise ValueError("not a results.json of orchard-nav bench (no 'configs' or 'scenarios')")


def update_from_results(summary: Dict[str, Any], dirs: Sequence, *, commit: str,
                        date: str) -> Dict[str, Any]:
    """The summary with the rows of every run in ``dirs`` replaced (or added)."""
    rows = list(summary["rows"])
    key = lambda r: (r["scenario"], r["config"], r.get("through", "sim"))  # noqa: E731
    for d in dirs:
        path = pathlib.Path(d) / "results.json"
        doc = json.loads(path.read_text(encoding="utf-8"))
        through = doc.get("through", "sim")
        for name, sdoc, file_hint in _scenario_docs(doc):
            for config, cdoc in sdoc["configs"].items():
                k = (name, config, through)
                old = next((r for r in rows if key(r) == k), {})
                new = _row_from(name, config, cdoc["summary"], old, file_hint, commit, date,
                                through)
                if old:
                    rows[rows.index(old)] = new
                else:
                    rows.append(new)
    return {**summary, "rows": rows}


def _head_commit() -> str:
    try:
        return subprocess.run(["git", "-C", str(checkout_root()), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _write_atomic(path: pathlib.Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def cmd_table(args) -> int:
    try:
        summary_path = pathlib.Path(args.summary) if args.summary else default_summary()
        summary = load_summary(summary_path)
        if args.dirs:
            summary = update_from_results(
                summary, args.dirs, commit=args.commit or _head_commit(),
                date=args.date or datetime.date.today().isoformat())
            _write_atomic(summary_path,
                          json.dumps(summary, indent=1, ensure_ascii=False) + "\n")
        stale = []
        for f in args.write or []:
            p = pathlib.Path(f)
            text = p.read_text(encoding="utf-8")
            new = replace_blocks(text, summary, f)
            if new != text:
                _write_atomic(p, new)
        for f in args.check or []:
            text = pathlib.Path(f).read_text(encoding="utf-8")
            if replace_blocks(text, summary, f) != text:
                stale.append(f)
        if not (args.write or args.check):
            print(render(summary, args.config.split(",") if args.config else None))
    except (OSError, ValueError, KeyError, TypeError) as exc:
        print(f"orchard-nav bench-table: error: {exc}", file=sys.stderr)
        return 2
    if stale:
        print("orchard-nav bench-table: not the summary's table: " + ", ".join(stale)
              + f" (run orchard-nav bench-table --write {' '.join(stale)})", file=sys.stderr)
        return 1
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "bench-table", help="the table of current figures (README, docs/benchmarks.md)",
        description="Print, update or write the table of current figures from the committed "
                    "results summary (docs/results/summary.json).")
    p.add_argument("dirs", nargs="*", metavar="REPORT_DIR",
                   help="bench output folders whose results.json update the summary")
    p.add_argument("--summary", default=None,
                   help="the results summary (default docs/results/summary.json)")
    p.add_argument("--commit", default=None, help="commit the runs were made at (default HEAD)")
    p.add_argument("--date", default=None, help="date of the runs (default today)")
    p.add_argument("--config", default=None, help="print only these configurations (a,b)")
    p.add_argument("--write", nargs="+", metavar="FILE", help="rewrite the marked tables")
    p.add_argument("--check", nargs="+", metavar="FILE",
                   help="exit 1 when a marked table is not the summary's")
    p.set_defaults(func=cmd_table)


def main(argv: Optional[list] = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="orchard-nav")
    register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["bench-table", *(argv or [])])
    return args.func(args)
