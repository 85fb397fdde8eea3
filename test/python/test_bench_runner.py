"""Runner, results.json, report and CLI on the real simulator with a tiny test-double planner
(a straight-line global plan and a pure-pursuit follower), so these tests do not depend on the
planners' tuning; the shipped scenarios with the project's planners are in test_bench_scenarios_run.
"""
import json
import math
import pathlib
from types import SimpleNamespace

import numpy as np
import pytest

from orchard_plugins.bench import metrics, report
from orchard_plugins.bench.runner import run_benchmark
from orchard_plugins.bench.scenario import parse_scenario

ROOT = pathlib.Path(__file__).resolve().parents[2]


class PursuitPlanners:
    """Test double with the simulator's planner interface. ``target_vel_x`` comes from the DWA's
    parameters so two configurations behave differently."""

    def __init__(self, params):
        self.speed = float(params["ImprovedDWAPlanner"].get("target_vel_x", 0.3))

    def reset(self):
        pass

    def plan(self, costmap, start, goal):
        n = max(2, int(math.hypot(goal[0] - start[0], goal[1] - start[1]) / 0.05))
        xy = np.linspace(start[:2], goal[:2], n)
        yaw = math.atan2(goal[1] - start[1], goal[0] - start[0])
        return np.column_stack([xy, np.full(n, yaw)])

    def track(self, scan, sensor_pose, static_costmap):
        return []

    def tracks_array(self, tracks):
        return np.zeros((0, 5))

    def compute(self, local_costmap, pose, velocity, path, tracks):
        i = int(np.argmin(np.hypot(path[:, 0] - pose[0], path[:, 1] - pose[1])))
        j = min(i + 10, len(path) - 1)
        dx, dy = path[j, 0] - pose[0], path[j, 1] - pose[1]
        alpha = math.atan2(dy, dx) - pose[2]
        alpha = math.atan2(math.sin(alpha), math.cos(alpha))
        d = max(math.hypot(dx, dy), 1e-3)
        v = min(self.speed, d)
        w = float(np.clip(2.0 * v * math.sin(alpha) / d, -1.0, 1.0))
        return SimpleNamespace(v=v, w=w, mode="normal", trajectory=None, compute_ms=0.01,
                               lateral_error=float("nan"))


def make_planners(params):
    return PursuitPlanners(params)


def short_scenario(**extra):
    data = {
        "name": "short", "episodes": 2, "seed": 11,
        "world": {"rows": 3, "trees_per_row": 5},
        "route": {"start": [4.0, 3.0, 0.0], "waypoints": [[7.0, 3.0, 0.0]]},
        "reference": {"kind": "alley", "alley": 0},
        "obstacles": [],
        "figures": ["max_lateral_deviation_m"],
        "goals": {"trunk_collisions": "<= 0", "max_lateral_deviation_m": "<= 0.05"},
        "configs": {"traditional": {"ImprovedDWAPlanner": {"target_vel_x": 0.2}},
                    "improved": {"ImprovedDWAPlanner": {"target_vel_x": 0.3}}},
    }
    data.update(extra)
    return parse_scenario(data, "short.yaml")


@pytest.mark.slow
def test_same_seeds_for_every_config_and_figures_per_episode():
    sc = short_scenario()
    bench = run_benchmark(sc, jobs=1, progress=False, planners=make_planners)
    assert bench.seeds == [11, 12]
    for name in ("traditional", "improved"):
        res = bench.results[name]
        assert [r.seed for r in res] == [11, 12]
        for r in res:
            assert r.figures["outcome"] == "success", r.figures["cause"]
            assert r.figures["seed"] == r.seed
            assert set(metrics.FIGURES) <= set(r.figures)
    slow, fast = (bench.results[n][0].figures["time_to_goal_s"] for n in ("traditional", "improved"))
    assert slow > fast   # 0.2 vs 0.3 m/s over the same 3 m


@pytest.mark.slow
def test_parallel_spawn_gives_the_same_figures_as_in_process():
    sc = short_scenario(episodes=2)
    serial = run_benchmark(sc, jobs=1, progress=False, planners=make_planners)
    parallel = run_benchmark(sc, jobs=2, progress=False, planners=make_planners)
    for name in serial.results:
        for a, b in zip(serial.results[name], parallel.results[name]):
            fa = {k: v for k, v in a.figures.items() if not k.startswith("decision_ms")}
            fb = {k: v for k, v in b.figures.items() if not k.startswith("decision_ms")}
            assert fa == fb


@pytest.mark.slow
def test_a_failing_episode_is_kept_with_its_cause():
    # a 0.1 s time limit: every episode times out, and each is still reported
    sc = short_scenario(time_limit_factor=0.01)
    bench = run_benchmark(sc, jobs=1, progress=False, planners=make_planners)
    doc = report.build_results(bench)
    for name in ("traditional", "improved"):
        eps = doc["configs"][name]["episodes"]
        assert [e["outcome"] for e in eps] == ["timeout", "timeout"]
        assert doc["configs"][name]["summary"]["success_rate"] == 0.0
        assert doc["configs"][name]["summary"]["failures"] == [
            {"seed": 11, "outcome": "timeout", "cause": "timeout"},
            {"seed": 12, "outcome": "timeout", "cause": "timeout"}]
        assert doc["configs"][name]["summary"]["failure_causes"] == {"timeout": 2}
    assert "- improved: 2 of 2 failed (timeout x 2)" in report.failures_markdown(doc)


def broken_planners(params):
    raise RuntimeError("planner exploded")


def test_an_episode_that_raises_is_an_error_outcome():
    sc = short_scenario(episodes=1)
    bench = run_benchmark(sc, jobs=1, progress=False, planners=broken_planners)
    f = bench.results["improved"][0].figures
    assert f["outcome"] == "error" and "planner exploded" in f["cause"]
    assert f["success_rate"] == 0.0 and f["seed"] == 11


@pytest.mark.slow
def test_results_json_schema_report_and_plots(tmp_path):
    sc = short_scenario()
    bench = run_benchmark(sc, jobs=1, progress=False, planners=make_planners, bags=1,
                          bag_dir=str(tmp_path / "bags"))
    doc = report.write_all(bench, tmp_path, plots=True, command="orchard-nav bench short.yaml",
                           goals=sc.goals)
    loaded = json.loads((tmp_path / "results.json").read_text())
    assert loaded == doc
    assert set(loaded) == {"scenario", "configs"} and loaded["scenario"] == "short"
    for name in ("traditional", "improved"):
        cfg = loaded["configs"][name]
        assert set(cfg) == {"summary", "episodes"}
        assert len(cfg["episodes"]) == 2
        for e in cfg["episodes"]:
            assert {"seed", "outcome", "cause"} <= set(e) and set(metrics.FIGURES) <= set(e)
        for fig in metrics.FIGURES:
            assert fig in cfg["summary"] and f"{fig}_ci95" in cfg["summary"]
        assert cfg["summary"]["success_rate"] == 1.0
        lo, hi = cfg["summary"]["success_rate_ci95"]
        assert 0.0 < lo < 1.0 and hi == pytest.approx(1.0)
    md = (tmp_path / "report.md").read_text()
    assert "| figure | unit | traditional | improved | improved vs traditional |" in md
    assert "orchard-nav bench short.yaml" in md and "Goals (docs/benchmark_definition.md)" in md
    for png in ("trajectories.png", "lateral_deviation.png", "velocities.png", "decision_time.png"):
        assert (tmp_path / png).stat().st_size > 1000
        assert f"]({png})" in md
    bags = sorted(p.name for p in (tmp_path / "bags").glob("*.bag"))
    assert bags == ["improved_seed11.bag", "traditional_seed11.bag"]


def test_check_goals_and_console_table():
    doc = {"configs": {
        "traditional": {"summary": {"oscillations_per_10m": 2.0, "success_rate": 0.8}},
        "improved": {"summary": {"oscillations_per_10m": 0.1, "success_rate": 0.99,
                                 "max_lateral_deviation_m_worst": 0.07,
                                 "max_lateral_deviation_m": 0.03}}}}
    got = report.check_goals(doc, {"oscillation_reduction": ">= 0.9",
                                   "success_rate": ">= 0.995",
                                   "max_lateral_deviation_m": "<= 0.05",
                                   "mean_tracking_error_m": "<= 0.025"})
    assert got[0][0] == "oscillation_reduction" and got[0][2] == pytest.approx(0.95) and got[0][3]
    assert got[1][3] is False                      # 0.99 < 0.995
    assert got[2][2] == 0.03 and got[2][3] is True   # judged on the mean ...
    assert got[2][4] == 0.07                         # ... the worst episode shown beside it
    assert got[3][2] is None and got[3][3] is None   # not measured: neither met nor missed
    table = report.format_table({"configs": {
        n: {"summary": {**d["summary"], "success_rate_ci95": [0.5, 1.0]}}
        for n, d in doc["configs"].items()}}, ["success_rate"])
    lines = table.splitlines()
    assert lines[0].split()[:4] == ["figure", "unit", "traditional", "improved"]
    assert "80.0 [50.0, 100.0]" in table and "+19.0 pt" in table


def test_cli_bench_writes_the_report(tmp_path, capsys):
    from orchard_plugins.bench import cli

    path = ROOT / "scenarios" / "s1_straight_alley.yaml"
    rc = cli.main(["bench", str(tmp_path / "nope.yaml")])
    assert rc == 2 and "nope.yaml: cannot read the file" in capsys.readouterr().err
    rc = cli.main(["bench", str(path), "--configs", "improved,unknown", "--out", str(tmp_path)])
    assert rc == 2 and "no configuration named unknown" in capsys.readouterr().err


def test_table_cell_shows_how_many_episodes_have_the_figure():
    summary = {"episodes": 10, "time_to_goal_s": 80.0, "time_to_goal_s_ci95": [70.0, 90.0],
               "time_to_goal_s_n": 4, "replans": 2.0, "replans_ci95": None, "replans_n": 10}
    table = report.format_table({"configs": {"improved": {"summary": summary}}},
                                ["time_to_goal_s", "replans"])
    assert "80.000 [70.000, 90.000] (n=4)" in table
    assert "2.000" in table and "2.000 (n=" not in table   # every episode has it: no count


def test_orchard_nav_has_bench_and_demo():
    from orchard_plugins.bench import cli as bench_cli
    from orchard_plugins.cli import build_parser

    parser = build_parser()
    args = parser.parse_args(["bench", "s3.yaml", "--episodes", "5", "--jobs", "3",
                              "--configs", "improved", "--bags", "2", "--no-plots"])
    assert args.func is bench_cli.cmd_bench
    assert (args.scenario, args.episodes, args.jobs, args.configs, args.bags, args.no_plots) == (
        "s3.yaml", 5, 3, "improved", 2, True)
    args = parser.parse_args(["demo", "--episodes", "1", "--out", "x"])
    assert args.func is bench_cli.cmd_demo and (args.episodes, args.out, args.jobs) == (1, "x", 2)
    assert parser.parse_args(["bench", "s.yaml"]).jobs == 2
    with pytest.raises(SystemExit):
        parser.parse_args(["bench", "s.yaml", "--jobs", "0"])


def dying_planners(params):
    import os

    os._exit(3)  # a worker process that dies outright (as a crash in the core would)


@pytest.mark.slow
def test_a_dead_worker_does_not_lose_episodes():
    sc = short_scenario(episodes=1)
    bench = run_benchmark(sc, jobs=2, progress=False, planners=dying_planners)
    for name in ("traditional", "improved"):
        (res,) = bench.results[name]
        assert res.seed == 11 and res.figures["outcome"] == "error"
        assert res.figures["cause"].startswith("error:worker:BrokenProcessPool")
