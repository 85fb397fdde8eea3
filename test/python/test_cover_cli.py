"""`orchard-nav cover`: route files, picture, bag; --sim coverage report; clear errors."""
import json

import numpy as np
import pytest
import yaml

from orchard_plugins.cli import main
from orchard_plugins.sim.world import OrchardSpec, OrchardWorld


@pytest.fixture(scope="module")
def small_map(tmp_path_factory):
    d = tmp_path_factory.mktemp("map")
    world = OrchardWorld(OrchardSpec(rows=4, trees_per_row=8, position_jitter=0.05, missing_probability=0.1),
                         np.random.default_rng(5))
    _, yml = world.write_map(str(d))
    return yml


def test_cover_writes_route_picture_and_bag(small_map, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["cover", small_map, "--tool-side", "right", "--out", str(out)]) == 0
    d = json.loads((out / "route.json").read_text())
    assert yaml.safe_load((out / "route.yaml").read_text())["passes"] == d["passes"]
    assert len(d["rows"]) == 4 and len(d["passes"]) == 4
    assert sorted(r for p in d["passes"] for r in p["rows"]) == [0, 1, 2, 3]
    assert (out / "route.png").stat().st_size > 10000
    from rosbags.highlevel import AnyReader
    with AnyReader([out / "route.bag"]) as reader:
        conns = {c.topic: c for c in reader.connections}
        assert conns["/cover/route"].msgtype == "nav_msgs/msg/Path"
        msgs = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections=[conns["/cover/route"]])]
    assert len(msgs) == 1 and len(msgs[0].poses) > 100
    assert "passes 4" in capsys.readouterr().out


def test_cover_rows_file_overrides_detection(small_map, tmp_path):
    rows = tmp_path / "rows.yaml"
    rows.write_text("rows:\n  - [[3, 2], [17, 2]]\n  - [[3, 4], [17, 4]]\n")
    out = tmp_path / "out"
    assert main(["cover", small_map, "--rows", str(rows), "--tool-side", "both", "--out", str(out), "--no-plot"]) == 0
    d = json.loads((out / "route.json").read_text())
    assert len(d["rows"]) == 2 and len(d["passes"]) == 1


@pytest.mark.parametrize("argv,msg", [
    (["missing.yaml"], "not found"),
    (["MAP", "--reach", "0.4"], "reach"),
    (["MAP", "--interrupt-at", "-1"], "--interrupt-at"),
])
def test_cover_bad_input(small_map, tmp_path, capsys, argv, msg):
    argv = [small_map if a == "MAP" else a for a in argv]
    assert main(["cover", *argv, "--out", str(tmp_path / "o")]) == 2
    assert msg in capsys.readouterr().err


@pytest.mark.slow
def test_cover_sim_covers_every_row(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text("world: {rows: 3, trees_per_row: 6}\nseed: 1\nstart: [1.0, 1.0, 0.0]\ntool: {side: left}\n")
    out = tmp_path / "out"
    assert main(["cover", str(job), "--out", str(out), "--sim", "--no-progress", "--no-plot"]) == 0
    rep = yaml.safe_load((out / "coverage.yaml").read_text())
    assert rep["outcome"] == "success" and rep["passes_skipped"] == []
    # 95 % on its least-covered row with the 0.2 m goal tolerance at the passes' entries: the
    # robot stopped up to 0.2 m off the line there and was still beyond the tool's reach at the
    # first trunk; 100 % with the job's 0.05 m (cover.execute.JOB_GOAL_TOLERANCE)
    assert min(rep["rows"]) >= 0.99
    assert rep["trunk_collisions"] == 0
    assert abs(rep["distance_over_route"] - 1.0) <= 0.05


@pytest.mark.slow
def test_cover_sim_rehearses_the_job_on_a_map(tmp_path):
    """A grower's own map_server map: the simulator's world is built from it (the trunks are
    its occupied blobs), so the job runs without a job file."""
    world = OrchardWorld(OrchardSpec(rows=3, trees_per_row=6), np.random.default_rng(1))
    _, yml = world.write_map(str(tmp_path / "map"))
    out = tmp_path / "out"
    assert main(["cover", yml, "--out", str(out), "--sim", "--no-progress", "--no-plot",
                 "--tool-side", "left", "--start", "1.0", "1.0", "0.0"]) == 0
    rep = yaml.safe_load((out / "coverage.yaml").read_text())
    assert rep["outcome"] == "success" and min(rep["rows"]) >= 0.99
    assert rep["trunk_collisions"] == 0


def test_cover_sim_refuses_a_map_without_rows(tmp_path, capsys):
    (tmp_path / "m.pgm").write_bytes(b"P5\n4 4\n255\n" + bytes([254]) * 16)
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"
                                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    assert main(["cover", str(tmp_path / "m.yaml"), "--sim", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "tree row" in err


@pytest.mark.slow
def test_cover_sim_interrupted_and_resumed(tmp_path):
    """Stopped in the middle of the job and resumed from where the robot stood: the passes
    finished before are not driven again, the interrupted one is, and the rows are covered as in
    one go."""
    job = tmp_path / "job.yaml"
    job.write_text("world: {rows: 3, trees_per_row: 6}\nseed: 1\nstart: [1.0, 1.0, 0.0]\ntool: {side: left}\n")
    out = tmp_path / "out"
    assert main(["cover", str(job), "--out", str(out), "--sim", "--no-progress", "--no-plot",
                 "--interrupt-at", "60"]) == 0
    rep = yaml.safe_load((out / "coverage.yaml").read_text())
    assert rep["outcome"] == "success" and rep["passes_done"] == 3 and rep["passes_skipped"] == []
    assert rep["resumed_from_pass"] in (1, 2)   # 60 s in: the second or the third pass
    assert min(rep["rows"]) >= 0.99
    assert rep["trunk_collisions"] == 0


@pytest.mark.slow
def test_cover_sim_patches_what_an_object_left_unweeded(tmp_path):
    """A bin beside a trunk of row 1 leaves its tool side 0.43 m wide, too narrow for the
    0.5 m footprint: the pass goes round the bin's far side, beyond the tool's reach, and 3 m of
    the row stay unweeded. The robot finds the span from its own pose estimate at the end of the
    route and weeds it from the row's other lane."""
    job = tmp_path / "job.yaml"
    job.write_text("world: {rows: 3, trees_per_row: 6}\nseed: 1\nstart: [1.0, 1.0, 0.0]\ntool: {side: left}\n"
                   "obstacles:\n  - {kind: parked, name: bin, alley: 0, count: 1, radius: 0.2, x: 9.0, lateral: 0.3}\n")
    reps = {}
    for name, extra, rc in (("without", ["--no-patches"], 1), ("with", [], 0)):   # 1: below the 99 % goal
        out = tmp_path / name
        assert main(["cover", str(job), "--out", str(out), "--sim", "--no-progress", "--no-plot", *extra]) == rc
        reps[name] = yaml.safe_load((out / "coverage.yaml").read_text())
    without, with_ = reps["without"], reps["with"]
    assert without["rows"][1] < 0.9 and "patches" not in without
    assert min(with_["rows"]) >= 0.99 and with_["patches_done"] == 1
    (p,) = with_["patches"]
    assert p["row"] == 1 and p["pass"] == 2           # the row's other lane (the route weeds it from pass 1)
    assert with_["trunk_collisions"] == 0
    assert abs(with_["distance_over_route_and_patches"] - 1.0) <= 0.05
