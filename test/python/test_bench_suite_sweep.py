"""Suites (one combined report over several scenario files) and `orchard-nav sweep` (grid,
random and Optuna TPE search; hold-out confirmation; ranked table, Pareto plot, config overlays;
Ctrl-C keeps the finished candidates and --resume continues)."""
import json
import pathlib

import pytest
import yaml

from orchard_plugins.bench import sweep as sw
from orchard_plugins.bench.scenario import ScenarioError
from orchard_plugins.bench.store import EpisodeStore
from orchard_plugins.bench.suite import combined_summary, load_suite
from orchard_plugins.bench.engines import LocalEngine

from test_bench_resume import write_short
from test_bench_runner import make_planners

ROOT = pathlib.Path(__file__).resolve().parents[2]


def write_suite(tmp_path, sweep=None, episodes=(2, 1), weights=(1.0, 3.0)):
    write_short(tmp_path, name="near", episodes=5, goal=7.0)
    write_short(tmp_path, name="far", episodes=5, goal=9.0)
    doc = {"name": "pair", "scenarios": [
        {"file": "near.yaml", "episodes": episodes[0], "weight": weights[0]},
        {"file": "far.yaml", "episodes": episodes[1], "weight": weights[1]}]}
    if sweep is not None:
        doc["sweep"] = sweep
    path = tmp_path / "pair.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_load_suite_reads_the_scenarios_with_counts_and_weights(tmp_path):
    suite = load_suite(write_suite(tmp_path))
    assert [e.scenario.name for e in suite.entries] == ["near", "far"]
    assert [(e.episodes, e.weight) for e in suite.entries] == [(2, 1.0), (1, 3.0)]


@pytest.mark.parametrize("doc, message", [
    ({"name": "x", "scenarios": []}, "scenarios: expected a non-empty list"),
    ({"name": "x", "scenarios": [{"file": "near.yaml", "weight": 0}]}, "weight"),
    ({"name": "x", "scenarios": [{"file": "near.yaml"}, {"file": "near.yaml"}]}, "twice"),
    ({"name": "x", "scenarios": [{"file": "nope.yaml"}]}, "nope.yaml: cannot read"),
    ({"name": "x/y", "scenarios": [{"file": "near.yaml"}]}, "plain file name"),
    ({"name": "x", "scenarios": [{"file": "near.yaml", "episode": 3}]}, "episode"),
])
def test_bad_suites_get_one_line_errors(tmp_path, doc, message):
    write_short(tmp_path, name="near")
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(ScenarioError, match=message):
        load_suite(path)


def test_combined_figures_are_weighted():
    c = combined_summary([({"success_rate": 1.0, "max_lateral_deviation_m": 0.1,
                            "time_to_goal_s": 20.0, "trunk_collisions_total": 0, "episodes": 4},
                           1.0, 10.0),
                          ({"success_rate": 0.5, "max_lateral_deviation_m": 0.3,
                            "time_to_goal_s": 30.0, "trunk_collisions_total": 1, "episodes": 2},
                           3.0, 10.0)])
    assert c["success_rate"] == pytest.approx(0.625)
    assert c["max_lateral_deviation_m"] == pytest.approx(0.25)
    assert c["time_to_goal_ratio"] == pytest.approx(2.75)
    assert c["trunk_collisions_total"] == 1 and c["episodes"] == 6


@pytest.mark.slow
def test_bench_accepts_a_suite_and_writes_one_combined_report(tmp_path, capsys):
    from orchard_plugins.cli import main

    out = tmp_path / "out"
    rc = main(["bench", str(write_suite(tmp_path)), "--jobs", "1", "--quiet", "--no-plots",
               "--out", str(out)])
    printed = capsys.readouterr().out
    assert rc == 0, printed
    doc = json.loads((out / "results.json").read_text())
    assert doc["suite"] == "pair" and set(doc["scenarios"]) == {"near", "far"}
    assert doc["scenarios"]["far"]["weight"] == 3.0
    assert set(doc["combined"]) == {"traditional", "improved"}
    near = json.loads((out / "near" / "results.json").read_text())
    assert len(near["configs"]["improved"]["episodes"]) == 2
    assert len((out / "episodes.jsonl").read_text().splitlines()) == 2 * (2 + 1)
    md = (out / "report.md").read_text()
    assert "suite (weighted)" in md and "near/report.md" in md
    assert "suite pair: 6 of 6 episode(s)" in printed


def test_parse_sweep_checks_the_section():
    ok = sw.parse_sweep({"method": "grid", "params": {
        "ImprovedDWAPlanner.target_vel_x": {"low": 0.2, "high": 0.3, "grid": 2},
        "ImprovedDWAPlanner.vx_samples": {"values": [10, 20]}}}, "s.yaml")
    assert len(sw.candidates_grid(ok)) == 4
    for raw, message in [({"params": {"target_vel_x": {"low": 0, "high": 1}}}, "ImprovedDWAPlanner.NAME"),
                         ({"params": {"local.target_vel_x": {"low": 0, "high": 1}}},   # the former name
                          r"\(local\. is now ImprovedDWAPlanner\.\)"),
                         ({"params": {"ImprovedDWAPlanner.x": {"low": 1, "high": 1}}}, "must be above low"),
                         ({"method": "bayes", "params": {"ImprovedDWAPlanner.x": {"values": [1]}}},
                          "expected one of grid, random, tpe"),
                         ({"params": {}}, "at least one parameter"),
                         ({"params": {"ImprovedDWAPlanner.x": {"values": []}}}, "non-empty list")]:
        with pytest.raises(ScenarioError, match=message):
            sw.parse_sweep(raw, "s.yaml")


def test_objective_forbids_trunk_collisions_then_ranks_success_deviation_time():
    a = {"success_rate": 1.0, "max_lateral_deviation_m": 0.2, "time_to_goal_ratio": 1.2,
         "trunk_collisions_total": 0}
    b = dict(a, max_lateral_deviation_m=0.1)
    c = dict(a, success_rate=0.9, max_lateral_deviation_m=0.01)
    d = dict(a, success_rate=1.0, max_lateral_deviation_m=0.0, trunk_collisions_total=1)
    e = dict(b, time_to_goal_ratio=1.1)
    order = sorted([a, b, c, d, e], key=sw.rank_key)
    assert order == [e, b, a, c, d]
    assert sw.score_of(d) == -1.0 and sw.score_of(e) > sw.score_of(b) > sw.score_of(c)
    assert sw.pareto_front([a, b, c, d, e]) == [2, 4]    # c (deviation) and e; d is forbidden


def small_sweep(method, **extra):
    spec = {"method": method, "candidates": 3, "holdout_seed": 500, "holdout_episodes": 1,
            "top": 2, "sampler_seed": 7,
            "params": {"ImprovedDWAPlanner.target_vel_x": {"low": 0.2, "high": 0.4}}}
    spec.update(extra)
    return spec


_N = {"n": 0, "at": 0}


def interrupting(params):
    _N["n"] += 1
    if _N["n"] == _N["at"]:
        raise KeyboardInterrupt
    return make_planners(params)


@pytest.mark.slow
@pytest.mark.parametrize("method", ["random", "tpe"])
def test_sweep_interrupted_and_resumed_gives_the_uninterrupted_result(tmp_path, method):
    suite = load_suite(write_suite(tmp_path, small_sweep(method), episodes=(1, 1)))
    spec = sw.parse_sweep(suite.sweep, suite.source)
    with LocalEngine(1) as engine, EpisodeStore(tmp_path / "full") as store:
        full, cut = sw.run_sweep(suite, spec, engine=engine, store=store,
                                 out_dir=tmp_path / "full", progress=False, planners=make_planners)
    assert not cut and len(full["candidates"]) == 3 and full["winner"]
    _N.update(n=0, at=4)                    # Ctrl-C as the 2nd candidate's 2nd episode starts
    out = tmp_path / "cut"
    out.mkdir()
    with LocalEngine(1) as engine, EpisodeStore(out) as store:
        part, cut = sw.run_sweep(suite, spec, engine=engine, store=store, out_dir=out,
                                 progress=False, planners=interrupting)
    assert cut and part["partial"] and len(part["candidates"]) == 1
    assert "PARTIAL" in (out / "ranking.md").read_text()
    kept = (out / "episodes.jsonl").read_text().splitlines()
    assert len(kept) == 3
    with LocalEngine(1) as engine, EpisodeStore(out, resume=True) as store:
        done, cut = sw.run_sweep(suite, spec, engine=engine, store=store, out_dir=out,
                                 progress=False, planners=make_planners)
    assert not cut
    assert (out / "episodes.jsonl").read_text().splitlines()[:3] == kept
    assert done["candidates"] == full["candidates"] and done["holdout"] == full["holdout"]
    assert done["winner"] == full["winner"]


@pytest.mark.slow
def test_sweep_cli_tpe_writes_ranking_pareto_and_overlay(tmp_path, capsys):
    from orchard_plugins.cli import main

    suite = write_suite(tmp_path, small_sweep("tpe", candidates=3, top=1), episodes=(1, 1))
    out = tmp_path / "sw"
    rc = main(["sweep", str(suite), "--jobs", "1", "--quiet", "--out", str(out)])
    printed = capsys.readouterr().out
    assert rc == 0, printed
    doc = json.loads((out / "sweep.json").read_text())
    assert doc["method"] == "tpe" and len(doc["candidates"]) == 3
    assert [h["name"] for h in doc["holdout"]][-1] == "improved"     # the defaults, confirmed
    assert all(h["scenarios"]["near"]["episodes"] == 1 for h in doc["holdout"])
    overlay = yaml.safe_load((out / "config" / "improved_dwa.yaml").read_text())
    winner = next(c for c in doc["candidates"] if c["name"] == doc["winner"])
    searched = winner["params"]["ImprovedDWAPlanner.target_vel_x"]
    assert overlay == {"ImprovedDWAPlanner": {"target_vel_x": searched}}
    assert not (out / "config" / "improved_astar.yaml").exists()   # no ImprovedAStarPlanner parameter searched
    assert (out / "pareto.png").stat().st_size > 1000
    assert "## Hold-out seeds" in (out / "ranking.md").read_text()
    ranked = [c["name"] for c in doc["candidates"]]
    assert ranked == [c["name"] for c in sorted(doc["candidates"],
                                                key=lambda c: sw.rank_key(c["combined"]))]


@pytest.mark.parametrize("extra, message", [
    ({"holdout_seed": 21}, "overlap the tuning seeds"),
    ({"base": "nope"}, "no configuration 'nope'"),
    ({"params": {"ImprovedDWAPlanner.target_vel_x": {"low": -5.0, "high": 0.3}}}, "sweep.params"),
])
def test_sweep_refuses_a_bad_section_before_running(tmp_path, capsys, extra, message):
    from orchard_plugins.cli import main

    suite = write_suite(tmp_path, small_sweep("random", **extra))
    rc = main(["sweep", str(suite), "--jobs", "1", "--quiet", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and message in err and len(err.splitlines()) == 1
    assert not (tmp_path / "o" / "episodes.jsonl").exists()


def test_shipped_sweep_suite_loads():
    suite = load_suite(ROOT / "scenarios" / "suites" / "dwa_threat_speed_s3_s4.yaml")
    spec = sw.parse_sweep(suite.sweep, suite.source)
    sw.check_spec(suite, spec, None)
    assert [e.scenario.name for e in suite.entries] == ["s3_lateral_cut_in", "s4_head_on"]


def threat_sweep(method, **extra):
    """threat_warn_on above threat_stop_on is refused by the planner: (0.7, 0.45) of the grid,
    and about one draw in seven of the ranges."""
    values = method == "grid"
    spec = {"method": method, "candidates": 3, "holdout_seed": 500, "holdout_episodes": 1,
            "top": 1, "sampler_seed": 5, "params": {
                "ImprovedDWAPlanner.threat_warn_on": ({"values": [0.2, 0.7]} if values else
                                                      {"low": 0.2, "high": 0.7}),
                "ImprovedDWAPlanner.threat_stop_on": ({"values": [0.45, 0.9]} if values else
                                                      {"low": 0.45, "high": 0.9})}}
    spec.update(extra)
    return spec


@pytest.mark.slow
@pytest.mark.parametrize("method, candidates", [("grid", 4), ("random", 8), ("tpe", 6)])
def test_candidates_the_planner_rejects_never_run_and_are_reported(tmp_path, method, candidates):
    suite = load_suite(write_suite(tmp_path, threat_sweep(method, candidates=candidates),
                                   episodes=(1, 1)))
    spec = sw.parse_sweep(suite.sweep, suite.source)
    out = tmp_path / "o"
    out.mkdir()
    with LocalEngine(1) as engine, EpisodeStore(out) as store:
        doc, cut = sw.run_sweep(suite, spec, engine=engine, store=store, out_dir=out,
                                progress=False, planners=make_planners)
    assert not cut
    key_w, key_s = "ImprovedDWAPlanner.threat_warn_on", "ImprovedDWAPlanner.threat_stop_on"
    assert doc["rejected"], "no candidate was rejected: the test does not test anything"
    for r in doc["rejected"]:
        assert r["params"][key_w] > r["params"][key_s]
        assert "invalid DWA parameters" in r["reason"] and "ImprovedDWAPlanner" in r["reason"]
    ran = {json.loads(x)["config"] for x in (out / "episodes.jsonl").read_text().splitlines()}
    assert not ran & {r["name"] for r in doc["rejected"]}
    assert all(c["params"][key_w] <= c["params"][key_s] for c in doc["candidates"])
    assert not any("error" in str(c["combined"].get("failure_classes", "")) for c in doc["candidates"])
    # the budget goes to valid candidates: the grid's 3 valid points, the others redrawn
    assert len(doc["candidates"]) == (3 if method == "grid" else candidates)
    md = (out / "ranking.md").read_text()
    assert "## Rejected by the planner" in md
    assert all(r["name"] in md for r in doc["rejected"])

