"""A short run (1 episode, both configurations) of every shipped scenario with the project's
planners, and the demo with one episode: the files, the simulator and the planners fit together.
The outcomes are whatever the planners achieve (measured, not asserted); an episode that raises
(outcome "error") fails the test."""
import json
import pathlib

import pytest

from orchard_plugins.bench import cli
from orchard_plugins.sim import OUTCOMES

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "scenarios").glob("s*.yaml"))


def _check_results(path, episodes=1):
    doc = json.loads(path.read_text())
    assert {"traditional", "improved"} <= set(doc["configs"]) <= {"traditional", "improved",
                                                                  "improved_gt"}
    for name, cfg in doc["configs"].items():
        assert len(cfg["episodes"]) == episodes
        for e in cfg["episodes"]:
            assert e["outcome"] in OUTCOMES, f"{name} seed {e['seed']}: {e['cause']}"
            assert e["decision_ms_median"] is not None
    return doc


@pytest.mark.slow
@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_every_shipped_scenario_runs(path, tmp_path, capsys):
    rc = cli.main(["bench", str(path), "--episodes", "1", "--jobs", "1", "--out", str(tmp_path),
                   "--no-plots", "--quiet"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "traditional" in out and "improved" in out
    _check_results(tmp_path / "results.json")
    assert (tmp_path / "report.md").is_file()


@pytest.mark.slow
def test_demo_with_one_episode(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the demo finds scenarios/demo.yaml from the checkout
    rc = cli.main(["demo", "--episodes", "1", "--jobs", "2", "--out", str(tmp_path / "demo"),
                   "--quiet"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "demo: 1 episode(s) x 2 configuration(s)" in out
    assert "success" in out and "min trunk clearance" in out
    _check_results(tmp_path / "demo" / "results.json")
    assert (tmp_path / "demo" / "trajectories.png").stat().st_size > 10000
    bags = sorted(p.name for p in (tmp_path / "demo" / "bags").glob("*.bag"))
    assert bags == ["improved_seed7000.bag", "traditional_seed7000.bag"]
