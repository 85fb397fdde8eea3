"""bench options and episode records that would waste or double work, or end in a traceback:
--jobs beyond the CPUs this process may use, a configuration named twice, an empty --configs,
and a resumed episodes.jsonl record that is JSON of the wrong shape."""
import json
import os

import pytest

from orchard_plugins.bench.engines import LocalEngine
from orchard_plugins.bench.store import EPISODES_FILE, EpisodeStore

from test_bench_resume import write_short

CPUS = len(os.sched_getaffinity(0))


def bench(tmp_path, capsys, *extra, out="o"):
    from orchard_plugins.cli import main

    path = tmp_path / "short.yaml"
    if not path.exists():
        write_short(tmp_path, episodes=1)
    rc = main(["bench", str(path), "--quiet", "--no-plots", "--no-classify",
               "--out", str(tmp_path / out), *extra])
    cap = capsys.readouterr()
    return rc, cap.out, cap.err.strip()


def test_jobs_beyond_the_cpus_are_capped_with_a_note(tmp_path, capsys):
    rc, out, err = bench(tmp_path, capsys, "--jobs", "1000", "--configs", "improved")
    assert rc == 0, err
    assert err == (f"orchard-nav: --jobs 1000: capped at the {CPUS} CPU(s) this process may "
                   f"use")
    assert f"on local ({CPUS} job{'s' if CPUS > 1 else ''})" in out
    assert LocalEngine(1000).jobs == CPUS


def test_a_configuration_named_twice_runs_each_seed_once(tmp_path, capsys):
    rc, out, err = bench(tmp_path, capsys, "--jobs", "1", "--configs", "improved,improved")
    assert rc == 0, err
    recs = [json.loads(x) for x in (tmp_path / "o" / EPISODES_FILE).read_text().splitlines()]
    assert [(r["config"], r["seed"]) for r in recs] == [("improved", 21)]
    doc = json.loads((tmp_path / "o" / "results.json").read_text())
    assert list(doc["configs"]) == ["improved"]
    assert len(doc["configs"]["improved"]["episodes"]) == 1


@pytest.mark.parametrize("value", ["", ",", " , "])
def test_an_empty_configs_list_is_refused(tmp_path, capsys, value):
    rc, out, err = bench(tmp_path, capsys, "--jobs", "1", "--configs", value)
    assert rc == 2 and len(err.splitlines()) == 1, err
    assert err.startswith("orchard-nav: --configs: ") and "traditional, improved" in err
    assert not (tmp_path / "o" / EPISODES_FILE).exists()


BAD_RECORDS = [
    ("figures", 5), ("figures", [1, 2]), ("figures", {"success_rate": "yes"}),
    ("seed", "abc"), ("seed", 1.5), ("seed", None), ("config", 3), ("scenario", ["short"]),
    ("decision_ms", "fast"), ("wall_s", "slow"), ("bag", 7),
]


@pytest.mark.parametrize("field, value", BAD_RECORDS, ids=[f"{f}={v!r}" for f, v in BAD_RECORDS])
def test_a_record_of_the_wrong_shape_is_skipped_with_a_warning_naming_its_line(
        tmp_path, capsys, field, value):
    rc, _, err = bench(tmp_path, capsys, "--jobs", "1", "--configs", "improved")
    assert rc == 0, err
    path = tmp_path / "o" / EPISODES_FILE
    rec = json.loads(path.read_text())
    rec[field] = value
    path.write_text(json.dumps(rec) + "\n")
    rc, out, err = bench(tmp_path, capsys, "--jobs", "1", "--configs", "improved", "--resume",
                         str(tmp_path / "o"), out="o")
    assert rc == 0, err
    assert "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"orchard-nav: warning: {path} line 1: ")
    assert field in lines[0] and "skipped" in lines[0]
    recs = [json.loads(x) for x in path.read_text().splitlines()]
    assert len(recs) == 2 and recs[1]["seed"] == 21 and isinstance(recs[1]["figures"], dict)


def test_a_record_of_the_wrong_shape_does_not_reach_the_report(tmp_path):
    write_short(tmp_path, episodes=1)
    (tmp_path / EPISODES_FILE).write_text(json.dumps({
        "scenario": "short", "config": "improved", "seed": 21, "fp": "x", "figures": 5}) + "\n")
    store = EpisodeStore(tmp_path, resume=True)
    assert store.done == {} and store.skipped_lines == 1
    assert store.problems and store.problems[0][0] == 1 and "figures" in store.problems[0][1]
