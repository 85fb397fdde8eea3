"""The table of current figures: generated from the committed results summary, so the README,
docs/benchmarks.md and the measured figures cannot drift apart, and updated from a run's
results.json without hand-copying numbers."""
import copy
import json
import pathlib

import pytest

from orchard_plugins import cli
from orchard_plugins.bench import table

ROOT = pathlib.Path(__file__).resolve().parents[2]
#: The documents that show the table (each between figures markers).
SHOWN_IN = ["README.md", "docs/benchmarks.md"]

ROW = {"scenario": "s3_lateral_cut_in", "label": "S3 lateral cut-in",
       "file": "scenarios/s3_lateral_cut_in.yaml", "config": "improved", "through": "sim",
       "episodes": 400, "success_rate": 0.9925, "success_rate_ci95": [0.978, 0.997],
       "safe_success_rate": None, "main": None, "time_to_goal_ratio": 1.12,
       "trunk_collisions_total": 0, "goals": [["success_rate", ">=", 0.99]],
       "commit": "b0e1bfd", "date": "2026-12-24",
       "command": "orchard-nav bench scenarios/s3_lateral_cut_in.yaml --configs improved --jobs 2"}


def summary(*rows):
    return {"format": 1, "rows": [copy.deepcopy(r) for r in rows]}


def test_the_committed_summary_renders_every_row():
    doc = table.load_summary()
    text = table.render(doc)
    assert len(doc["rows"]) >= 6
    for row in doc["rows"]:
        assert row["command"].startswith("orchard-nav bench ")
        assert (ROOT / row["file"]).is_file(), row["file"]
    assert text.count("\n| ") == len(doc["rows"])  # one line a row after the header


@pytest.mark.parametrize("doc", SHOWN_IN)
def test_the_docs_show_the_summarys_table(doc):
    text = (ROOT / doc).read_text(encoding="utf-8")
    assert "<!-- figures:begin" in text, f"{doc} has no figures block"
    assert table.replace_blocks(text, table.load_summary(), doc) == text, (
        f"{doc}: the figures table is not the one docs/results/summary.json gives; run "
        f"orchard-nav bench-table --write {doc}")


def test_an_absent_figure_is_a_dash_and_a_present_one_is_shown():
    line = table.render(summary(ROW)).splitlines()[2]
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[4] == "99.25 % [97.8, 99.7]"
    assert cells[3] == "-"  # safe success not measured
    assert cells[5] == "-"  # no main figure besides success
    assert cells[8] == "-"  # no clearances measured
    assert cells[9] == ">= 99 %: met"
    row = dict(ROW, safe_success_rate=0.97, safe_success_rate_ci95=[0.948, 0.983])
    cells = [c.strip() for c in table.render(summary(row)).splitlines()[2].strip("|").split("|")]
    assert cells[3] == "97 % [94.8, 98.3]"


def test_the_worst_clearances_and_the_episodes_with_no_safe_win_are_shown():
    row = dict(ROW, safe_success_rate=0.99, safe_success_rate_ci95=[0.975, 0.996], no_safe_win=3,
               min_trunk_clearance_worst_m=0.1141, min_person_clearance_approach_worst_m=None,
               winnable_safe_success_rate=0.985,
               goals=[["winnable_safe_success_rate", ">=", 0.99]])
    cells = [c.strip() for c in table.render(summary(row)).splitlines()[2].strip("|").split("|")]
    assert cells[3] == "99 % [97.5, 99.6], 3 with no safe win"
    assert cells[8] == "0.114 m / -"
    assert cells[9] == ">= 99 %: NOT met"  # judged on the winnable episodes' rate


def test_a_goal_is_judged_on_the_row():
    worse = dict(ROW, success_rate=0.985)
    assert ">= 99 %: NOT met" in table.render(summary(worse))
    s1 = dict(ROW, goals=[["max_lateral_deviation_m", "<=", 0.05]],
              main={"figure": "max_lateral_deviation_m", "mean": 0.06, "ci95": [0.05, 0.07]})
    assert "max lateral deviation 0.060 m [0.050, 0.070]" in table.render(summary(s1))
    assert "<= 0.050 m: NOT met" in table.render(summary(s1))


def test_the_through_column_appears_once_a_row_is_driven_by_move_base():
    assert "| through |" not in table.render(summary(ROW))
    mb = dict(ROW, through="move_base", config="improved")
    text = table.render(summary(ROW, mb))
    assert "| through |" in text and "| move_base |" in text


def test_a_marker_selects_configurations_and_a_drift_is_found():
    trad = dict(ROW, config="traditional", success_rate=0.1475, goals=[])
    doc = summary(ROW, trad)
    text = "intro\n<!-- figures:begin config=traditional -->\nold\n<!-- figures:end -->\nend\n"
    new = table.replace_blocks(text, doc)
    assert "`traditional`" in new and "`improved`" not in new
    assert new.startswith("intro\n") and new.endswith("<!-- figures:end -->\nend\n")
    assert table.replace_blocks(new, doc) == new
    assert table.replace_blocks(new.replace("14.75", "14.8"), doc) != new.replace("14.75", "14.8")
    with pytest.raises(ValueError, match="without"):
        table.replace_blocks("<!-- figures:begin -->\n", doc)
    with pytest.raises(ValueError, match="no "):
        table.replace_blocks("no block here\n", doc)
    with pytest.raises(ValueError, match="unknown marker"):
        table.replace_blocks("<!-- figures:begin scenario=s3 -->\n<!-- figures:end -->", doc)


def _results(success, episodes, ttg):
    return {"summary": {"episodes": episodes, "success_rate": success,
                        "success_rate_ci95": [success - 0.02, min(1.0, success + 0.01)],
                        "safe_success_rate": success - 0.01, "safe_success_rate_ci95": None,
                        "time_to_goal_s": ttg, "trunk_collisions_total": 0,
                        "max_lateral_deviation_m": 0.3, "winnable_safe_success_rate": success,
                        "no_safe_win": 1, "min_trunk_clearance_m_worst": 0.2,
                        "min_person_clearance_approach_m_worst": 0.31}}


def test_a_run_updates_its_rows_and_keeps_their_goals(tmp_path):
    run = tmp_path / "s3"
    run.mkdir()
    (run / "results.json").write_text(json.dumps({
        "scenario": "s3_lateral_cut_in",
        "configs": {"improved": _results(0.995, 400, 70.0),
                    "improved_gt": _results(1.0, 400, 69.0)}}))
    suite = tmp_path / "suite"
    suite.mkdir()
    (suite / "results.json").write_text(json.dumps({"suite": "x", "scenarios": {
        "s4_head_on": {"file": "scenarios/s4_head_on.yaml", "weight": 1, "episodes": 20,
                       "results": {"scenario": "s4_head_on",
                                   "configs": {"improved": _results(0.95, 20, 72.0)}}}}}))
    new = table.update_from_results(summary(ROW), [run, suite], commit="abc1234",
                                    date="2026-12-25")
    rows = {(r["scenario"], r["config"]): r for r in new["rows"]}
    assert set(rows) == {("s3_lateral_cut_in", "improved"), ("s3_lateral_cut_in", "improved_gt"),
                         ("s4_head_on", "improved")}
    s3 = rows["s3_lateral_cut_in", "improved"]
    assert s3["goals"] == ROW["goals"] and s3["label"] == "S3 lateral cut-in"
    assert s3["commit"] == "abc1234" and s3["success_rate"] == 0.995
    assert s3["safe_success_rate"] == pytest.approx(0.985)
    assert s3["winnable_safe_success_rate"] == 0.995 and s3["no_safe_win"] == 1
    assert s3["min_trunk_clearance_worst_m"] == 0.2
    assert s3["min_person_clearance_approach_worst_m"] == 0.31
    # S3's route is 20 m at 0.3 m/s: 66.7 s nominal
    assert s3["time_to_goal_ratio"] == pytest.approx(70.0 / (20.0 / 0.3), abs=1e-3)
    assert rows["s4_head_on", "improved"]["command"] == (
        "orchard-nav bench scenarios/s4_head_on.yaml --configs improved --jobs 2")


def test_the_command_writes_checks_and_updates(tmp_path, capsys):
    sfile = tmp_path / "summary.json"
    sfile.write_text(json.dumps(summary(ROW)))
    doc = tmp_path / "page.md"
    doc.write_text("<!-- figures:begin -->\n<!-- figures:end -->\n")
    assert cli.main(["bench-table", "--summary", str(sfile), "--check", str(doc)]) == 1
    assert "bench-table --write" in capsys.readouterr().err
    assert cli.main(["bench-table", "--summary", str(sfile), "--write", str(doc)]) == 0
    assert cli.main(["bench-table", "--summary", str(sfile), "--check", str(doc)]) == 0
    assert "99.25 %" in doc.read_text()
    assert cli.main(["bench-table", "--summary", str(sfile)]) == 0
    assert "S3 lateral cut-in" in capsys.readouterr().out
    run = tmp_path / "run"
    run.mkdir()
    (run / "results.json").write_text(json.dumps(
        {"scenario": "s3_lateral_cut_in", "configs": {"improved": _results(0.9975, 400, 70.0)}}))
    assert cli.main(["bench-table", str(run), "--summary", str(sfile), "--commit", "abc1234",
                     "--write", str(doc)]) == 0
    assert json.loads(sfile.read_text())["rows"][0]["commit"] == "abc1234"
    assert "99.75 %" in doc.read_text()
    # bad input is one line on stderr and exit 2, not a traceback
    (tmp_path / "bad.json").write_text("[1, 2]")
    assert cli.main(["bench-table", "--summary", str(tmp_path / "bad.json")]) == 2
    assert cli.main(["bench-table", "--summary", str(tmp_path / "missing.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(e.startswith("orchard-nav bench-table: error:") for e in err)


def test_the_summary_and_scenarios_are_the_current_checkouts(tmp_path, monkeypatch):
    """An installed package is not inside its checkout (pip install . copies it into the venv):
    the summary and the scenario files come from the folder the command runs in when it has a
    summary, as bench-table is run from the checkout."""
    (tmp_path / "docs" / "results").mkdir(parents=True)
    (tmp_path / "docs" / "results" / "summary.json").write_text(json.dumps(summary(ROW)))
    (tmp_path / "scenarios").mkdir()
    (tmp_path / "scenarios" / "s3_lateral_cut_in.yaml").write_text(
        (ROOT / "scenarios" / "s3_lateral_cut_in.yaml").read_text())
    monkeypatch.chdir(tmp_path)
    assert table.checkout_root() == tmp_path
    assert table.load_summary()["rows"][0]["commit"] == "b0e1bfd"
    assert table._scenario_file("s3_lateral_cut_in", None) == tmp_path / "scenarios" / "s3_lateral_cut_in.yaml"


def test_without_failure_classes_safe_success_is_the_winnable_rates_lower_bound():
    goals = [["winnable_safe_success_rate", ">=", 0.99]]
    row = dict(ROW, goals=goals, safe_success_rate=0.995, winnable_safe_success_rate=None)
    assert ">= 99 %: met" in table.render(summary(row))
    row = dict(ROW, goals=goals, safe_success_rate=0.98, winnable_safe_success_rate=None)
    assert ">= 99 %: NOT met" in table.render(summary(row))
