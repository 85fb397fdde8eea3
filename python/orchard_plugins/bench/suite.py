"""Suites: several scenario files run as one benchmark, with one combined report.

A suite file is YAML with a ``scenarios`` list (see docs/benchmarks.md, "Suites")::

    name: orchard_s3_s4
    description: cut-ins and head-on walkers
    scenarios:
      - file: s3_lateral_cut_in.yaml   # relative to the suite file
        episodes: 30                   # default: the scenario file's
        weight: 2.0                    # weight in the combined figures (default 1)
      - file: s4_head_on.yaml
    sweep: {...}                       # optional: what ``orchard-nav sweep`` searches

``orchard-nav bench SUITE.yaml`` runs every configuration of every scenario (one progress bar,
one episode store), writes each scenario's usual report into ``OUT/<scenario>/`` and the
combined ``OUT/report.md`` and ``OUT/results.json``.
"""
from __future__ import annotations

import pathlib
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

from .checked_yaml import Section, plain_name, read_yaml
from .scenario import Scenario, load_scenario

__all__ = ["SuiteEntry", "Suite", "is_suite", "load_suite", "load_any", "suite_from_scenario",
           "combined_summary", "combined_for", "combined_markdown", "COMBINED_FIGURES"]

#: Figures of the combined table: weighted over the suite's scenarios.
COMBINED_FIGURES = ("success_rate", "collision_rate", "max_lateral_deviation_m",
                    "time_to_goal_ratio")


@dataclass(frozen=True)
class SuiteEntry:
    scenario: Scenario
    episodes: int
    weight: float = 1.0

    def seeds(self) -> List[int]:
        return self.scenario.seeds(self.episodes)


@dataclass(frozen=True)
class Suite:
    name: str
    description: str
    source: str
    entries: Tuple[SuiteEntry, ...]
    sweep: Dict[str, Any] = field(default_factory=dict)


def is_suite(data: Any) -> bool:
    """A YAML document is a suite when it has a ``scenarios`` list."""
    return isinstance(data, dict) and "scenarios" in data


def load_suite(path) -> Suite:
    """Read and check a suite file and every scenario file it names."""
    path = pathlib.Path(path)
    source = str(path)
    top = Section(read_yaml(path), "", source)
    name = plain_name(top, "name", path.stem)
    description = top.string("description", "")
    raw = top.raw("scenarios")
    if not isinstance(raw, list) or not raw:
        top.fail("scenarios", "expected a non-empty list of {file: ..., episodes: ..., weight: ...}")
    entries = []
    for i, item in enumerate(raw):
        sec = Section({"file": item} if isinstance(item, str) else item, f"scenarios[{i}]",
                      source)
        file = pathlib.Path(sec.string("file"))
        if not file.is_absolute():
            file = path.parent / file
        scenario = load_scenario(file)
        episodes = sec.number("episodes", scenario.episodes, integer=True, minimum=1)
        weight = sec.number("weight", 1.0, positive=True)
        sec.finish()
        if any(e.scenario.name == scenario.name for e in entries):
            sec.fail("file", f"scenario {scenario.name!r} is in the suite twice (names must "
                             f"differ: they name the report folders)")
        entries.append(SuiteEntry(scenario, int(episodes), float(weight)))
    sweep = top.mapping("sweep", {})
    top.finish()
    return Suite(name, description, source, tuple(entries), dict(sweep))


def suite_from_scenario(scenario: Scenario, episodes: Optional[int] = None) -> Suite:
    """A one-scenario suite (``sweep`` accepts a scenario file too)."""
    return Suite(scenario.name, scenario.description, scenario.source,
                 (SuiteEntry(scenario, int(episodes or scenario.episodes)),))


def load_any(path) -> Tuple[Optional[Suite], Optional[Scenario]]:
    """(suite, None) for a suite file, (None, scenario) for a scenario file."""
    data = read_yaml(path)
    if is_suite(data):
        return load_suite(path), None
    return None, load_scenario(path)


def combined_summary(summaries: Sequence[Tuple[Dict[str, Any], float, float]]) -> Dict[str, Any]:
    """Weighted figures over scenarios from ``[(summary, weight, nominal time), ...]``: success and
    collision rate, mean max lateral deviation, time to goal over nominal time (successes), and
    the trunk collisions of every episode (any one is a failure of the suite)."""
    out: Dict[str, Any] = {}
    keys = {"safe_success_rate": "safe_success_rate", "success_rate": "success_rate",
            "collision_rate": "collision_rate",
            "max_lateral_deviation_m": "max_lateral_deviation_m",
            "time_to_goal_ratio": "time_to_goal_s"}
    for fig, src in keys.items():
        num = den = 0.0
        for summary, weight, nominal in summaries:
            value = summary.get(src)
            if value is None:
                continue
            if fig == "time_to_goal_ratio":
                value = value / nominal
            num += weight * value
            den += weight
        out[fig] = num / den if den else None
    out["trunk_collisions_total"] = int(sum(s.get("trunk_collisions_total") or 0
                                            for s, _, _ in summaries))
    out["episodes"] = int(sum(s.get("episodes") or 0 for s, _, _ in summaries))
    return out


def combined_markdown(suite: Suite, docs: Dict[str, Dict[str, Any]], configs: Sequence[str]) -> str:
    """The combined table: one row per scenario and configuration, then the weighted rows."""
    head = ("| scenario | weight | config | episodes | safe success % | success % | collisions % | "
            "max lateral deviation m | time to goal / nominal | trunk collisions |")
    lines = [head, "|" + "---|" * 10]

    def row(label, weight, cfg, s):
        def f(v, scale=1.0, d=3):
            return "-" if v is None else f"{scale * v:.{d}f}"
        return (f"| {label} | {weight} | {cfg} | {s.get('episodes')} | "
                f"{f(s.get('safe_success_rate'), 100, 1)} | "
                f"{f(s.get('success_rate'), 100, 1)} | {f(s.get('collision_rate'), 100, 1)} | "
                f"{f(s.get('max_lateral_deviation_m'))} | {f(s.get('time_to_goal_ratio'))} | "
                f"{s.get('trunk_collisions_total')} |")

    for e in suite.entries:
        doc = docs[e.scenario.name]
        for cfg in configs:
            s = dict(doc["configs"].get(cfg, {}).get("summary", {}))
            if not s:
                continue
            ttg = s.get("time_to_goal_s")
            s["time_to_goal_ratio"] = None if ttg is None else ttg / e.scenario.nominal_time()
            lines.append(row(e.scenario.name, f"{e.weight:g}", cfg, s))
    for cfg in configs:
        lines.append(row("**suite (weighted)**", "", cfg, combined_for(suite, docs, cfg)))
    return "\n".join(lines)


def combined_for(suite: Suite, docs: Dict[str, Dict[str, Any]], config: str) -> Dict[str, Any]:
    parts = [(docs[e.scenario.name]["configs"][config]["summary"], e.weight,
              e.scenario.nominal_time())
             for e in suite.entries if config in docs[e.scenario.name]["configs"]]
    return combined_summary(parts)

