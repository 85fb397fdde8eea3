"""``orchard-nav sweep SUITE.yaml``: search planner parameters over a suite.

The suite's ``sweep`` section (docs/benchmarks.md, "Sweeps") names the parameters and their
ranges (``ImprovedDWAPlanner.NAME`` for the improved DWA, ``ImprovedAStarPlanner.NAME`` for the
improved A*: the sections of config/improved_dwa.yaml and config/improved_astar.yaml), the search
(``grid``, ``random`` or ``tpe``: Optuna's tree-structured Parzen estimator), the number of
candidates, the configuration the candidates start from (``base``, default ``improved``: the
shipped defaults) and the hold-out seeds.

Objective (the same for every search): a candidate with any trunk collision on the tuning seeds
is forbidden; the others are ranked by the suite's weighted success rate (higher first), then
the weighted mean max lateral deviation (lower), then time to goal over nominal time (lower).
The model-based search sees the scalar ``score = S - 0.1 min(D, 1) - 0.01 min(R, 3)`` (S: success
0..1, D: max lateral deviation in m, R: time to goal / nominal), -1 for a forbidden candidate,
which keeps that order except between near-ties. The best ``top`` candidates and the base are
then run on the hold-out seeds (never used while searching) and the winner is the best of them
there.

Output in ``--out``: ``episodes.jsonl`` (every episode, as for bench; ``--resume`` continues),
``sweep.json`` (every candidate, its parameters and figures), ``ranking.md`` (the ranked table
and the hold-out comparison), ``pareto.png`` and the winner's overlays
``config/improved_dwa.yaml`` (and ``config/improved_astar.yaml`` when ImprovedAStarPlanner
parameters were searched).
"""
from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import pathlib
import sys
import time
import warnings
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..planner_config import ASTAR, DWA, LEGACY_SECTIONS, SECTIONS
from .checked_yaml import ScenarioError, Section
from .scenario import PlannerConfig
from .suite import Suite, combined_summary

__all__ = ["SweepSpec", "ParamSpec", "parse_sweep", "candidates_grid", "score_of", "rank_key",
           "run_sweep", "overlay_yaml", "METHODS", "register"]

METHODS = ("grid", "random", "tpe")
OVERLAY_FILES = {DWA: "improved_dwa.yaml", ASTAR: "improved_astar.yaml"}


@dataclasses.dataclass(frozen=True)
class ParamSpec:
    """One searched parameter: ``section.name`` with a [low, high] range (``grid`` points for
    the grid search) or a list of ``values``."""

    key: str
    low: Optional[float] = None
    high: Optional[float] = None
    values: Tuple[Any, ...] = ()
    integer: bool = False
    grid: int = 3

    @property
    def section(self) -> str:
        return self.key.split(".", 1)[0]

    @property
    def name(self) -> str:
        return self.key.split(".", 1)[1]

    def grid_values(self) -> List[Any]:
        if self.values:
            return list(self.values)
        pts = np.linspace(self.low, self.high, self.grid)
        return sorted({int(round(v)) for v in pts}) if self.integer else [float(v) for v in pts]

    def draw(self, rng: np.random.Generator) -> Any:
        if self.values:
            return self.values[int(rng.integers(len(self.values)))]
        if self.integer:
            return int(rng.integers(int(self.low), int(self.high) + 1))
        return float(rng.uniform(self.low, self.high))

    def suggest(self, trial) -> Any:
        if self.values:
            return trial.suggest_categorical(self.key, list(self.values))
        if self.integer:
            return trial.suggest_int(self.key, int(self.low), int(self.high))
        return trial.suggest_float(self.key, float(self.low), float(self.high))


@dataclasses.dataclass(frozen=True)
class SweepSpec:
    params: Tuple[ParamSpec, ...]
    method: str = "tpe"
    candidates: int = 20
    base: str = "improved"
    sampler_seed: int = 0
    holdout_seed: int = 900000
    holdout_episodes: int = 50
    top: int = 3


def parse_sweep(raw: Dict[str, Any], source: str) -> SweepSpec:
    """Check a suite's ``sweep`` section."""
    sec = Section(raw, "sweep", source)
    method = sec.string("method", "tpe", choices=METHODS)
    candidates = sec.number("candidates", 20, integer=True, minimum=1)
    base = sec.string("base", "improved")
    sampler_seed = sec.number("sampler_seed", 0, integer=True, minimum=0)
    holdout_seed = sec.number("holdout_seed", 900000, integer=True, minimum=0)
    holdout_episodes = sec.number("holdout_episodes", 50, integer=True, minimum=1)
    top = sec.number("top", 3, integer=True, minimum=1)
    psec = sec.section("params")
    specs = []
    for key in list(psec.data):
        prefix = key.split(".", 1)[0]
        if prefix not in SECTIONS or "." not in key:
            renamed = (f" ({prefix}. is now {LEGACY_SECTIONS[prefix]}.)" if prefix in LEGACY_SECTIONS
                       else "")
            psec.fail(key, f"expected {DWA}.NAME (improved DWA) or {ASTAR}.NAME (improved A*)"
                           f"{renamed}")
        p = psec.section(key)
        if p.has("values"):
            values = p.raw("values")
            if not isinstance(values, list) or not values or any(
                    isinstance(v, (dict, list)) or v is None for v in values):
                p.fail("values", "expected a non-empty list of numbers, booleans or strings")
            spec = ParamSpec(key, values=tuple(values))
        else:
            low, high = p.number("low"), p.number("high")
            if not high > low:
                p.fail("high", f"must be above low ({low:g}), got {high:g}")
            integer = p.boolean("integer", isinstance(low, int) and isinstance(high, int))
            spec = ParamSpec(key, float(low), float(high), integer=integer,
                             grid=p.number("grid", 3, integer=True, minimum=2))
        p.finish()
        specs.append(spec)
    if not specs:
        psec.fail("", "expected at least one parameter")
    sec.finish()
    return SweepSpec(tuple(specs), method, int(candidates), base, int(sampler_seed),
                     int(holdout_seed), int(holdout_episodes), int(top))


def candidates_grid(spec: SweepSpec) -> List[Dict[str, Any]]:
    """Every combination of the parameters' grid values."""
    keys = [p.key for p in spec.params]
    return [dict(zip(keys, combo)) for combo in
            itertools.product(*(p.grid_values() for p in spec.params))]


def candidate_name(params: Dict[str, Any]) -> str:
    text = json.dumps(params, sort_keys=True)
    return "c" + hashlib.sha1(text.encode()).hexdigest()[:8]


def candidate_config(base: PlannerConfig, name: str, params: Dict[str, Any]) -> PlannerConfig:
    """The base configuration with the candidate's values on top."""
    planners = {s: dict(p) for s, p in base.planners.items()}
    for key, value in params.items():
        section, pname = key.split(".", 1)
        planners.setdefault(section, {})[pname] = value
    return PlannerConfig(name, base.preset, planners)


def candidate_problem(suite: Suite, spec: SweepSpec, params: Dict[str, Any]) -> Optional[str]:
    """Why the planners refuse the candidate's parameters (on the base configuration of any
    suite scenario), or None. The planners judge (``sim_adapter.check_planner_config`` builds
    them as an episode would, so the core's own parameter validation answers), so the sweep
    never spends episodes on a candidate every episode of which would end in that error."""
    from . import sim_adapter

    for e in suite.entries:
        cfg = candidate_config(e.scenario.configs[spec.base], "check", params)
        problem = sim_adapter.check_planner_config(cfg.planner_params())
        if problem is not None:
            return f"{problem[0]}: {problem[1].strip().rstrip(';')}"
    return None


#: draws per wanted candidate before a random or TPE search gives up on finding valid ones
MAX_DRAWS_PER_CANDIDATE = 20


def score_of(c: Dict[str, Any]) -> float:
    """The scalar the model-based search maximises (see the module docstring)."""
    if c.get("trunk_collisions_total"):
        return -1.0
    s = (c.get("success_rate") if c.get("safe_success_rate") is None else c["safe_success_rate"]) or 0.0
    d = c.get("max_lateral_deviation_m")
    r = c.get("time_to_goal_ratio")
    return float(s - 0.1 * min(1.0 if d is None else d, 1.0)
                 - 0.01 * min(3.0 if r is None else r, 3.0))


def rank_key(c: Dict[str, Any]):
    """Sort key: allowed first, then safe success (high; plain success for figures from before
    the safety floors), plain success, max lateral deviation, time (low)."""
    inf = float("inf")
    d, r = c.get("max_lateral_deviation_m"), c.get("time_to_goal_ratio")
    safe = c.get("safe_success_rate")
    return (bool(c.get("trunk_collisions_total")),
            -((c.get("success_rate") if safe is None else safe) or 0.0),
            -(c.get("success_rate") or 0.0), inf if d is None else d, inf if r is None else r)


def pareto_front(rows: Sequence[Dict[str, Any]]) -> List[int]:
    """Indices of the allowed rows no other allowed row beats on all three figures."""
    pts = [(-((r.get("success_rate") if r.get("safe_success_rate") is None else r["safe_success_rate"]) or 0.0),
            r.get("max_lateral_deviation_m") or math.inf,
            r.get("time_to_goal_ratio") or math.inf) if not r.get("trunk_collisions_total")
           else None for r in rows]
    front = []
    for i, p in enumerate(pts):
        if p is None:
            continue
        if not any(q is not None and q != p and all(a <= b for a, b in zip(q, p)) for q in pts):
            front.append(i)
    return front


def overlay_yaml(section: str, config: PlannerConfig, note: str) -> str:
    """A config/improved_dwa.yaml (``ImprovedDWAPlanner``) or improved_astar.yaml
    (``ImprovedAStarPlanner``) overlay: the configuration's section as it stands."""
    import yaml

    body = yaml.safe_dump({section: config.planner_params()[section]}, sort_keys=False,
                          default_flow_style=False)
    return (f"# {note}\n# Overlay: load it after config/{OVERLAY_FILES[section]} (its values replace "
            f"the shipped defaults; every other parameter stays as shipped).\n" + body)


class _Evaluator:
    """Runs a candidate's episodes on every suite scenario (through the episode store)."""

    def __init__(self, suite: Suite, spec: SweepSpec, engine, store, bar, episodes=None,
                 planners=None):
        self.suite, self.spec, self.engine, self.store, self.bar = suite, spec, engine, store, bar
        self.episodes = episodes
        self.planners = planners
        self.interrupted = False

    def tasks(self, name: str, params: Optional[Dict[str, Any]], holdout: bool):
        from .runner import scenario_tasks

        out = []
        for e in self.suite.entries:
            sc = e.scenario
            if params is not None:
                cfg = candidate_config(sc.configs[self.spec.base], name, params)
                sc = dataclasses.replace(sc, configs={**sc.configs, name: cfg})
            seeds = (list(range(self.spec.holdout_seed,
                                self.spec.holdout_seed + self.spec.holdout_episodes)) if holdout
                     else sc.seeds(self.episodes or e.episodes))
            out.append((e, sc, seeds))
        tasks = [t for e, sc, seeds in out for t in scenario_tasks(
            sc, seeds=seeds, configs=[name], traces=0, planners=self.planners)]
        return out, tasks

    def evaluate(self, name: str, params: Optional[Dict[str, Any]], holdout: bool = False):
        """The candidate's combined figures (None if interrupted before it finished)."""
        from .metrics import summarize
        from .runner import run_tasks

        parts, tasks = self.tasks(name, params, holdout)
        new = [0]

        def on_result(task, res):
            new[0] += 1
            self.bar.update(1)

        results, interrupted = run_tasks(tasks, engine=self.engine, store=self.store,
                                         progress=False, on_result=on_result)
        self.bar.update(sum(r is not None for r in results) - new[0])  # from the store
        if interrupted or any(r is None for r in results):
            self.interrupted = True
            return None
        per = {}
        summaries = []
        for e, sc, seeds in parts:
            eps = [r.figures for t, r in zip(tasks, results) if t.scenario is sc]
            s = summarize(eps)
            per[sc.name] = {k: s.get(k) for k in ("episodes", "safe_success_rate", "success_rate", "collision_rate",
                                                  "max_lateral_deviation_m", "time_to_goal_s",
                                                  "trunk_collisions_total", "failed")}
            summaries.append((s, e.weight, sc.nominal_time()))
        combined = combined_summary(summaries)
        combined["score"] = score_of(combined)
        return {"name": name, "params": params, "combined": combined, "scenarios": per}


def run_sweep(suite: Suite, spec: SweepSpec, *, engine, store, out_dir, progress=True,
              episodes=None, planners=None, command: str = "") -> Tuple[Dict[str, Any], bool]:
    """Search, confirm on the hold-out seeds, write the outputs; returns (document, interrupted)."""
    from tqdm import tqdm

    out_dir = pathlib.Path(out_dir)
    per_candidate = sum(episodes or e.episodes for e in suite.entries)
    n = spec.candidates
    grid = candidates_grid(spec) if spec.method == "grid" else None
    if grid is not None:
        n = min(n, len(grid)) if spec.candidates else len(grid)
    holdout_n = (min(spec.top, n) + 1) * spec.holdout_episodes * len(suite.entries)
    bar = tqdm(total=n * per_candidate + holdout_n, desc=f"sweep {suite.name}", unit="ep",
               disable=not progress, dynamic_ncols=True)
    ev = _Evaluator(suite, spec, engine, store, bar, episodes, planners)
    rows: List[Dict[str, Any]] = []
    rejected: List[Dict[str, Any]] = []
    best = [None]

    def valid(params) -> bool:
        """False (and the candidate reported as rejected) if the planners refuse it."""
        problem = candidate_problem(suite, spec, params)
        if problem is not None:
            name = candidate_name(params)
            if all(r["name"] != name for r in rejected):
                rejected.append({"name": name, "params": params, "reason": problem})
        return problem is None

    def out_of_draws(drawn):
        raise ValueError(f"{suite.source}: sweep.params: {drawn} candidate(s) drawn, "
                         f"{len(rejected)} refused by the planner, not one valid left to run "
                         f"(first: {rejected[0]['reason'] if rejected else '-'})")

    def record(row):
        rows.append(row)
        if best[0] is None or rank_key(row["combined"]) < rank_key(best[0]["combined"]):
            best[0] = row
        bar.set_postfix_str(f"best {best[0]['combined']['score']:.4f} ({best[0]['name']})")

    try:
        if spec.method == "tpe":
            import optuna

            optuna.logging.set_verbosity(optuna.logging.WARNING)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                sampler = optuna.samplers.TPESampler(seed=spec.sampler_seed,
                                                     n_startup_trials=max(2, min(5, n // 2)))
                study = optuna.create_study(direction="maximize", sampler=sampler)
            draws = 0
            for _ in range(n):
                while True:
                    if draws >= MAX_DRAWS_PER_CANDIDATE * n:
                        out_of_draws(draws)
                    draws += 1
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        trial = study.ask()
                        params = {p.key: p.suggest(trial) for p in spec.params}
                        if valid(params):
                            break
                        # below a forbidden candidate's -1: the model learns to avoid it
                        study.tell(trial, -2.0)
                row = ev.evaluate(candidate_name(params), params)
                if row is None:
                    break
                study.tell(trial, row["combined"]["score"])
                record(row)
        else:
            if grid is not None:
                cands = [c for c in grid if valid(c)][:n]
                if not cands:
                    out_of_draws(len(grid))
            else:                       # a refused draw is replaced by the next one
                rng = np.random.default_rng(spec.sampler_seed)
                cands, draws = [], 0
                while len(cands) < n:
                    if draws >= MAX_DRAWS_PER_CANDIDATE * n:
                        out_of_draws(draws)
                    draws += 1
                    params = {p.key: p.draw(rng) for p in spec.params}
                    if valid(params):
                        cands.append(params)
            for params in cands:
                row = ev.evaluate(candidate_name(params), params)
                if row is None:
                    break
                record(row)
        holdout = []
        if not ev.interrupted and rows:
            ranked = sorted(rows, key=lambda r: rank_key(r["combined"]))
            seen = set()
            for r in ranked:
                if r["name"] in seen:
                    continue
                seen.add(r["name"])
                if len(holdout) == spec.top:
                    break
                h = ev.evaluate(r["name"], r["params"], holdout=True)
                if h is None:
                    break
                holdout.append(h)
            if not ev.interrupted:
                base = ev.evaluate(spec.base, None, holdout=True)
                if base is not None:
                    base["params"] = {}
                    holdout.append(base)
    finally:
        bar.close()
    doc = write_outputs(suite, spec, rows, holdout, out_dir, ev.interrupted, command, episodes,
                        rejected=rejected)
    return doc, ev.interrupted


def _fmt(v, scale=1.0, d=3):
    return "-" if v is None else f"{scale * v:.{d}f}"


def _row_md(rank, r, keys):
    c = r["combined"]
    vals = " | ".join(str(r["params"].get(k, "")) if not isinstance(r["params"].get(k), float)
                      else f"{r['params'][k]:.4g}" for k in keys)
    return (f"| {rank} | {r['name']} | {c['score']:.4f} | {_fmt(c.get('safe_success_rate'), 100, 1)} | "
            f"{_fmt(c['success_rate'], 100, 1)} | "
            f"{_fmt(c['max_lateral_deviation_m'])} | {_fmt(c['time_to_goal_ratio'])} | "
            f"{c['trunk_collisions_total']} | {vals} |")


def write_outputs(suite, spec, rows, holdout, out_dir, interrupted, command, episodes=None,
                  rejected=()):
    keys = [p.key for p in spec.params]
    head = ("| rank | candidate | score | safe success % | success % | max lateral deviation m | "
            "time to goal / nominal | trunk collisions | " + " | ".join(keys) + " |")
    sep = "|" + "---|" * (8 + len(keys))
    ranked = sorted(rows, key=lambda r: rank_key(r["combined"]))
    lines = [f"# sweep {suite.name}", ""]
    if interrupted:
        lines += [f"**PARTIAL: interrupted after {len(rows)} of {spec.candidates} candidates**; "
                  f"`orchard-nav sweep ... --resume` with the same --out continues.", ""]
    lines += [f"- suite `{suite.source}`: " + ", ".join(
        f"{e.scenario.name} (weight {e.weight:g}, tuning seeds {e.scenario.seed}.."
        f"{e.scenario.seed + (episodes or e.episodes) - 1})" for e in suite.entries),
        f"- search: {spec.method}, {len(rows)} candidate(s), base configuration `{spec.base}`, "
        f"sampler seed {spec.sampler_seed}",
        f"- hold-out seeds {spec.holdout_seed}..{spec.holdout_seed + spec.holdout_episodes - 1} "
        f"per scenario, best {spec.top} and the base",
        f"- command: `{command}`" if command else "", "",
        "Objective: trunk collisions forbidden; then weighted safe success rate (high; then plain "
        "success), max lateral "
        "deviation (low), time to goal over nominal (low); score = S - 0.1 min(D, 1) - "
        "0.01 min(R, 3).", "", "## Tuning seeds, ranked", "", head, sep]
    lines += [_row_md(i + 1, r, keys) for i, r in enumerate(ranked)]
    winner = None
    if holdout:
        confirmed = [h for h in holdout if h["name"] != spec.base]
        best = sorted(confirmed, key=lambda r: rank_key(r["combined"]))
        winner = best[0] if best else None
        lines += ["", "## Hold-out seeds (never seen by the search)", "", head, sep]
        lines += [_row_md(i + 1, r, keys) for i, r in
                  enumerate(sorted(holdout, key=lambda r: rank_key(r["combined"])))]
        base = next((h for h in holdout if h["name"] == spec.base), None)
        if winner is not None and base is not None:
            better = rank_key(winner["combined"]) < rank_key(base["combined"])
            lines += ["", f"Winner `{winner['name']}` vs the shipped defaults (`{spec.base}`) on "
                          f"the hold-out seeds: "
                          f"{'better' if better else 'NOT better (keep the defaults)'}."]
    if rejected:
        lines += ["", "## Rejected by the planner (no episode run)", "",
                  f"{len(rejected)} candidate(s) drawn with parameters the planner refuses; "
                  f"{'skipped' if spec.method == 'grid' else 'each replaced by a new draw'}.",
                  "", "| candidate | " + " | ".join(keys) + " | reason |",
                  "|" + "---|" * (2 + len(keys))]
        lines += ["| " + r["name"] + " | " + " | ".join(
            f"{r['params'].get(k):.4g}" if isinstance(r["params"].get(k), float)
            else str(r["params"].get(k, "")) for k in keys) + " | "
            + r["reason"].replace("|", "/") + " |" for r in rejected]
    lines += ["", "![Pareto front](pareto.png)"]
    lines = [x for x in lines if x is not None]
    (out_dir / "ranking.md").write_text("\n".join(lines) + "\n")
    written = []
    if winner is not None:
        cfg_dir = out_dir / "config"
        cfg_dir.mkdir(exist_ok=True)
        base_cfg = suite.entries[0].scenario.configs[spec.base]
        cfg = candidate_config(base_cfg, winner["name"], winner["params"])
        sections = {p.section for p in spec.params}
        for section in (DWA, ASTAR):
            if section in sections:
                path = cfg_dir / OVERLAY_FILES[section]
                path.write_text(overlay_yaml(section, cfg, f"orchard-nav sweep winner "
                                             f"{winner['name']} on suite {suite.name}"))
                written.append(str(path))
    plot_pareto(rows, out_dir / "pareto.png", spec, holdout)
    from .store import clean

    doc = clean({"suite": suite.name, "method": spec.method, "objective": "see ranking.md",
                 "candidates": ranked, "rejected": list(rejected), "holdout": holdout,
                 "winner": None if winner is None else winner["name"], "overlays": written})
    if interrupted:
        doc["partial"] = True
    (out_dir / "sweep.json").write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n")
    return doc


def plot_pareto(rows, path, spec, holdout):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    ok = [r for r in rows if not r["combined"].get("trunk_collisions_total")]
    bad = [r for r in rows if r["combined"].get("trunk_collisions_total")]

    def xy(rs):
        return ([r["combined"].get("max_lateral_deviation_m") or np.nan for r in rs],
                [100 * (r["combined"].get("success_rate") or 0) for r in rs])

    if ok:
        x, y = xy(ok)
        c = [r["combined"].get("time_to_goal_ratio") or np.nan for r in ok]
        sc = ax.scatter(x, y, c=c, cmap="viridis", s=30, label="candidates (tuning seeds)")
        fig.colorbar(sc, ax=ax, label="time to goal / nominal")
        front = [ok[i] for i in pareto_front(ok)]
        fx, fy = xy(sorted(front, key=lambda r: r["combined"].get("max_lateral_deviation_m") or 0))
        ax.plot(fx, fy, "r-o", mfc="none", ms=10, lw=1, label="Pareto front")
    if bad:
        x, y = xy(bad)
        ax.scatter(x, y, marker="x", color="k", label="trunk collision (forbidden)")
    base = next((h for h in holdout if h["name"] == spec.base), None)
    if base is not None:
        x, y = xy([base])
        ax.scatter(x, y, marker="*", s=160, color="tab:red", label="defaults (hold-out seeds)")
    ax.set_xlabel("max lateral deviation, weighted mean [m]")
    ax.set_ylabel("success, weighted [%]")
    ax.set_title("sweep: success vs max lateral deviation")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ------------------------------------------------------------------------------------- CLI
def cmd_sweep(args) -> int:
    from .cli import INTERRUPTED, _engine, _fail, _out_and_store
    from .engines import EngineError
    from .store import StoreError
    from .suite import load_any, suite_from_scenario

    try:
        suite, scenario = load_any(args.suite)
        if suite is None:
            suite = suite_from_scenario(scenario)
            raw = {}
        else:
            raw = dict(suite.sweep)
        if not raw.get("params"):
            raise ScenarioError(suite.source, "sweep.params", "the suite has no parameters to "
                                                               "search (see docs/benchmarks.md)")
        for opt in ("method", "candidates", "top", "holdout_episodes"):
            if getattr(args, opt, None) is not None:
                raw[opt] = getattr(args, opt)
        spec = parse_sweep(raw, suite.source)
        check_spec(suite, spec, args.episodes)
    except (ScenarioError, ValueError) as exc:
        return _fail(exc)
    if spec.method == "tpe":
        try:
            import optuna  # noqa: F401
        except ImportError:
            return _fail("--method tpe needs Optuna: pip install 'orchard_plugins[tune]' "
                         "(or use --method random / grid)")
    command = " ".join(["orchard-nav", "sweep"] + sys.argv[2:]) if args.command_line is None \
        else args.command_line
    try:
        out_dir, store = _out_and_store(args.out, args.resume,
                                        pathlib.Path("reports") / f"sweep_{suite.name}",
                                        sweep_identity(suite, spec))
        with store, _engine(args.jobs, args.ray) as engine:
            start = time.perf_counter()
            doc, interrupted = run_sweep(suite, spec, engine=engine, store=store,
                                         out_dir=out_dir, progress=not args.quiet,
                                         episodes=args.episodes, command=command)
    except (ValueError, EngineError, StoreError) as exc:
        return _fail(exc)
    print((out_dir / "ranking.md").read_text())
    print(f"sweep {suite.name}: {len(doc['candidates'])} candidate(s) in "
          f"{time.perf_counter() - start:.1f} s on {engine.name}; winner {doc['winner']}")
    for p in doc["overlays"]:
        print(f"overlay: {p}")
    print(f"ranking: {out_dir / 'ranking.md'}  plot: {out_dir / 'pareto.png'}  "
          f"all: {out_dir / 'sweep.json'}")
    if interrupted:
        print(f"PARTIAL: interrupted; continue with the same command and --resume {out_dir}",
              file=sys.stderr)
        return INTERRUPTED
    return 0


def sweep_identity(suite: Suite, spec: SweepSpec) -> Dict[str, Any]:
    """What a ``--resume`` of a sweep folder must match (``store.run_identity``): the suite,
    its scenarios' base configuration, and the search (parameters, method, base, sampler and
    hold-out seeds; not the candidate, top or hold-out counts, which extend the same search)."""
    from .store import run_identity

    search = json.dumps({"params": [dataclasses.asdict(p) for p in spec.params],
                         "method": spec.method, "base": spec.base,
                         "sampler_seed": spec.sampler_seed, "holdout_seed": spec.holdout_seed},
                        sort_keys=True, default=str)
    return run_identity("sweep", suite.name, [(e.scenario, [spec.base]) for e in suite.entries],
                        hashlib.sha1(search.encode()).hexdigest()[:16])


def check_spec(suite: Suite, spec: SweepSpec, episodes: Optional[int]) -> None:
    """Before anything runs: the base configuration exists in every scenario, the ranges build
    planners (checked at both ends), and the hold-out seeds do not overlap the tuning seeds."""
    from . import sim_adapter

    for e in suite.entries:
        sc = e.scenario
        if spec.base not in sc.configs:
            raise ValueError(f"{suite.source}: sweep.base: {sc.source} has no configuration "
                             f"{spec.base!r} (it has {', '.join(sc.configs)})")
        tune = sc.seeds(episodes or e.episodes)
        if spec.holdout_seed <= tune[-1] and tune[0] < spec.holdout_seed + spec.holdout_episodes:
            raise ValueError(f"{suite.source}: sweep.holdout_seed: hold-out seeds "
                             f"{spec.holdout_seed}..{spec.holdout_seed + spec.holdout_episodes - 1}"
                             f" overlap the tuning seeds {tune[0]}..{tune[-1]} of {sc.name}")
        for pick in (0, -1):
            params = {p.key: (p.grid_values()[pick]) for p in spec.params}
            cfg = candidate_config(sc.configs[spec.base], "check", params)
            problem = sim_adapter.check_planner_config(cfg.planner_params())
            if problem is not None:
                raise ValueError(f"{suite.source}: sweep.params ({problem[0]}): {problem[1]}")


def _positive_int(text):
    from .cli import _positive_int as p

    return p(text)


def register(subparsers) -> None:
    from .cli import add_run_options

    p = subparsers.add_parser(
        "sweep", help="search planner parameters over a suite (grid, random, Optuna TPE)",
        description="Score candidate planner parameters on a suite's tuning seeds, confirm the "
                    "best on hold-out seeds, write the ranking, the Pareto plot and the "
                    "winner's config overlays (see docs/benchmarks.md).")
    p.add_argument("suite", help="suite YAML file with a sweep section")
    p.add_argument("--method", choices=METHODS, default=None, help="search (default: the file's, "
                                                                   "else tpe)")
    p.add_argument("--candidates", type=_positive_int, default=None,
                   help="candidates to score (default: the file's, else 20)")
    p.add_argument("--episodes", type=_positive_int, default=None,
                   help="tuning episodes per scenario and candidate (default: the suite's)")
    p.add_argument("--holdout-episodes", type=_positive_int, default=None,
                   help="hold-out episodes per scenario (default: the file's, else 50)")
    p.add_argument("--top", type=_positive_int, default=None,
                   help="best candidates confirmed on the hold-out seeds (default 3)")
    p.add_argument("--jobs", type=_positive_int, default=2, help="local worker processes (default 2)")
    p.add_argument("--out", default=None, help="output folder (default reports/sweep_<suite>)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_run_options(p)
    p.set_defaults(func=cmd_sweep, command_line=None)
