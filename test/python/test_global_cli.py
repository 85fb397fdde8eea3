"""`orchard-nav plan` and the benchmark script run headless and say what they did."""
import pathlib
import runpy
import sys

from orchard_plugins import cli

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_plan_writes_a_picture(tmp_path, capsys):
    out = tmp_path / "plan.png"
    assert cli.main(["plan", "--out", str(out), "--size", "12", "8"]) == 0
    assert out.stat().st_size > 10_000
    text = capsys.readouterr().out
    assert "improved" in text and "traditional" in text and "min clearance" in text


def test_plan_reports_a_failure(capsys):
    assert cli.main(["plan", "--no-plot", "--size", "12", "8", "--goal", "2.0", "1.0"]) == 2
    assert "goal_occupied" in capsys.readouterr().err


def test_bench_script_prints_figures(capsys, monkeypatch):
    monkeypatch.setattr(sys, "argv", ["bench_global_planner.py"])
    mod = runpy.run_path(str(ROOT / "bench" / "bench_global_planner.py"))
    assert mod["main"](["--reps", "2", "--maps", "small"]) == 0
    text = capsys.readouterr().out
    assert "40x20 m" in text and "cached" in text and "B/cell" in text
