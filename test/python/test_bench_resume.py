"""Nothing lost when a long run is interrupted or killed: episodes on disk as they finish, Ctrl-C writes a partial
report, --resume runs only the missing episodes and gives the results.json of an uninterrupted
run; a bad --out or scenario name is refused before the first episode."""
import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest

from orchard_plugins.bench import cli, report
from orchard_plugins.bench.runner import run_benchmark
from orchard_plugins.bench.scenario import ScenarioError, parse_scenario
from orchard_plugins.bench.store import EPISODES_FILE, EpisodeStore

from test_bench_runner import make_planners, short_scenario

SHORT_YAML = """\
name: {name}
episodes: {episodes}
seed: 21
world: {{rows: 3, trees_per_row: 5}}
route: {{start: [4.0, 3.0, 0.0], waypoints: [[{goal}, 3.0, 0.0]]}}
reference: {{kind: alley, alley: 0}}
obstacles: []
configs:
  traditional: {{preset: traditional}}
  improved: {{}}
"""


def write_short(tmp_path, name="short", episodes=4, goal=7.0):
    path = tmp_path / f"{name}.yaml"
    path.write_text(SHORT_YAML.format(name=name, episodes=episodes, goal=goal))
    return path


def without_timing(doc):
    """results.json less the wall-clock figures (decision time), which no two runs share."""
    if isinstance(doc, dict):
        return {k: without_timing(v) for k, v in doc.items() if not k.startswith("decision_ms")}
    if isinstance(doc, list):
        return [without_timing(v) for v in doc]
    return doc


def lines(path):
    return [json.loads(x) for x in pathlib.Path(path).read_text().splitlines()]


_COUNT = {"n": 0}


def interrupting_planners(params):
    """The planners of the test double, but Ctrl-C arrives as the 3rd episode starts."""
    _COUNT["n"] += 1
    if _COUNT["n"] == 3:
        raise KeyboardInterrupt
    return make_planners(params)


@pytest.mark.slow
def test_each_episode_is_on_disk_as_it_finishes_and_resume_completes_the_run(tmp_path):
    sc = short_scenario(episodes=2)
    full_dir, cut_dir = tmp_path / "full", tmp_path / "cut"
    with EpisodeStore(full_dir) as store:
        full = run_benchmark(sc, jobs=1, progress=False, planners=make_planners, store=store)
    assert not full.partial and len(lines(full_dir / EPISODES_FILE)) == 4

    _COUNT["n"] = 0
    with EpisodeStore(cut_dir) as store:
        cut = run_benchmark(sc, jobs=1, progress=False, planners=interrupting_planners,
                            store=store)
    assert cut.partial and cut.expected == 4
    before = lines(cut_dir / EPISODES_FILE)
    assert len(before) == 2                     # the two finished episodes, nothing else
    doc = report.write_all(cut, cut_dir, plots=False)
    assert doc["partial"] is True
    assert "PARTIAL: interrupted, 2 of 4 episodes finished" in (cut_dir / "report.md").read_text()

    with EpisodeStore(cut_dir, resume=True) as store:
        resumed = run_benchmark(sc, jobs=1, progress=False, planners=make_planners, store=store)
        ran = [(r.config, r.seed) for res in resumed.results.values() for r in res]
    after = lines(cut_dir / EPISODES_FILE)
    assert after[:2] == before and len(after) == 4          # only the missing two ran
    assert sorted(ran) == sorted((c, s) for c in ("traditional", "improved") for s in (11, 12))
    assert len({(e["config"], e["seed"]) for e in after}) == 4
    report.write_all(resumed, cut_dir, plots=False)
    report.write_all(full, full_dir, plots=False)
    a = json.loads((cut_dir / "results.json").read_text())
    b = json.loads((full_dir / "results.json").read_text())
    assert "partial" not in a and without_timing(a) == without_timing(b)


def test_resume_refuses_episodes_of_other_parameters(tmp_path):
    sc = short_scenario(episodes=1)
    with EpisodeStore(tmp_path) as store:
        run_benchmark(sc, jobs=1, progress=False, planners=make_planners, store=store,
                      configs=["improved"])
    other = short_scenario(episodes=1, configs={
        "traditional": {"ImprovedDWAPlanner": {"target_vel_x": 0.2}},
        "improved": {"ImprovedDWAPlanner": {"target_vel_x": 0.25}}})
    with pytest.raises(ValueError, match="other parameters"):
        with EpisodeStore(tmp_path, resume=True) as store:
            run_benchmark(other, jobs=1, progress=False, planners=make_planners, store=store,
                          configs=["improved"])



def test_resume_refuses_episodes_judged_by_other_safety_floors(tmp_path):
    """The floors decide an episode's safe success: episodes stored under other floors are
    not reused."""
    sc = short_scenario(episodes=1)
    with EpisodeStore(tmp_path) as store:
        run_benchmark(sc, jobs=1, progress=False, planners=make_planners, store=store,
                      configs=["improved"])
    other = short_scenario(episodes=1, safety={"person_floor": 0.5})
    with pytest.raises(ValueError, match="other parameters"):
        with EpisodeStore(tmp_path, resume=True) as store:
            run_benchmark(other, jobs=1, progress=False, planners=make_planners, store=store,
                          configs=["improved"])

def test_a_torn_last_line_is_skipped_on_resume(tmp_path):
    sc = short_scenario(episodes=1)
    with EpisodeStore(tmp_path) as store:
        run_benchmark(sc, jobs=1, progress=False, planners=make_planners, store=store)
    with open(tmp_path / EPISODES_FILE, "a") as fh:
        fh.write('{"scenario": "short", "config": "impr')          # killed mid-write
    store = EpisodeStore(tmp_path, resume=True)
    assert len(store.done) == 2 and store.skipped_lines == 1


@pytest.mark.slow
def test_ctrl_c_with_two_jobs_writes_a_partial_report_and_resume_matches_a_full_run(tmp_path):
    path = write_short(tmp_path, episodes=6)
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    cut = tmp_path / "cut"
    cmd = [sys.executable, "-m", "orchard_plugins.cli", "bench", str(path), "--jobs", "2",
           "--no-plots", "--quiet"]
    # A shell runs a background job with SIGINT ignored, and an ignored SIGINT is inherited:
    # Python then never raises KeyboardInterrupt and the run ignores the Ctrl-C below (seen
    # when the suite itself was started in the background). A terminal's foreground job has
    # the default disposition; give the child that.
    proc = subprocess.Popen(cmd + ["--out", str(cut)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    store = cut / EPISODES_FILE
    while time.monotonic() < deadline and proc.poll() is None:
        if store.exists() and len(store.read_text().splitlines()) >= 1:
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be interrupted"
    sent = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)           # as a terminal's Ctrl-C: every process
    out, err = proc.communicate(timeout=30)
    stopped_after = time.monotonic() - sent
    assert proc.returncode == 130, err.decode()
    assert b"Traceback" not in err and b"PARTIAL" in err
    assert stopped_after < 10, stopped_after     # a hang guard; typically well under 2 s
    doc = json.loads((cut / "results.json").read_text())
    done = len(lines(store))
    assert doc["partial"] is True and 1 <= done < 12
    assert "PARTIAL" in (cut / "report.md").read_text()

    rc = subprocess.run(cmd + ["--resume", str(cut)], env=env, capture_output=True, timeout=300)
    assert rc.returncode == 0, rc.stderr.decode()
    recs = lines(store)
    assert len(recs) == 12 and len({(r["config"], r["seed"]) for r in recs}) == 12
    full = tmp_path / "full"
    rc = subprocess.run(cmd + ["--out", str(full)], env=env, capture_output=True, timeout=300)
    assert rc.returncode == 0, rc.stderr.decode()
    a = json.loads((cut / "results.json").read_text())
    b = json.loads((full / "results.json").read_text())
    assert "partial" not in a and without_timing(a) == without_timing(b)


@pytest.mark.parametrize("command", ["bench", "demo", "analyze"])
@pytest.mark.parametrize("case", ["file", "under_file", "unwritable"])
def test_a_bad_out_is_refused_before_anything_runs(tmp_path, capsys, command, case):
    from orchard_plugins.cli import main

    afile = tmp_path / "afile"
    afile.write_text("x")
    out = {"file": afile, "under_file": afile / "sub" / "dir",
           "unwritable": pathlib.Path("/proc/orchard_no_such_dir")}[case]
    argv = {"bench": ["bench", str(write_short(tmp_path, episodes=50)), "--jobs", "1",
                      "--quiet"],
            "demo": ["demo", "--jobs", "1", "--quiet"],
            "analyze": ["analyze", str(tmp_path / "missing.bag")]}[command]
    start = time.process_time()
    rc = main(argv + ["--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, err
    assert str(out) in err and "--out" in err
    assert time.process_time() - start < 5          # no episode ran (an episode takes longer)
    assert afile.read_text() == "x"


def test_an_unwritable_existing_folder_is_refused(tmp_path, capsys):
    from orchard_plugins.outdir import OutputDirError, prepare_output_dir

    with pytest.raises(OutputDirError, match="cannot write in the folder"):
        prepare_output_dir("/proc/self")          # exists, writable to nobody, not even root
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    if os.geteuid() != 0:
        with pytest.raises(OutputDirError, match="cannot write"):
            prepare_output_dir(ro)


@pytest.mark.parametrize("name", ["../../../x", "/tmp/abs", "a/b", "..", "a\\b", "", "~/x"])
def test_a_scenario_name_that_is_not_a_plain_file_name_is_refused(name):
    data = {"name": name, "episodes": 1, "seed": 1, "world": {"rows": 3, "trees_per_row": 5},
            "route": {"start": [4.0, 3.0, 0.0], "waypoints": [[7.0, 3.0, 0.0]]},
            "reference": {"kind": "alley", "alley": 0},
            "configs": {"traditional": {"preset": "traditional"}, "improved": {}}}
    with pytest.raises(ScenarioError, match="name: expected a plain file name"):
        parse_scenario(data, "x.yaml")


def test_cli_refuses_a_scenario_name_with_a_path_in_one_line(tmp_path, capsys):
    path = write_short(tmp_path, name="../../escaped")
    rc = cli.main(["bench", str(path), "--jobs", "1", "--quiet"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and "plain file name" in err
    assert not (tmp_path.parent.parent / "escaped").exists()
    assert not pathlib.Path("reports/../../escaped").exists()


def one_scenario_suite(tmp_path, name="solo", low=0.2, high=0.4):
    write_short(tmp_path, name="near", episodes=1, goal=7.0)
    path = tmp_path / f"{name}.yaml"
    path.write_text(
        f"name: {name}\nscenarios: [{{file: near.yaml}}]\n"
        f"sweep: {{method: random, candidates: 1, top: 1, holdout_seed: 500, "
        f"holdout_episodes: 1, params: {{ImprovedDWAPlanner.target_vel_x: "
        f"{{low: {low}, high: {high}}}}}}}\n")
    return path


@pytest.fixture(scope="module")
def finished_runs(tmp_path_factory):
    """A bench of scenario near and a sweep over it, each finished in its own folder."""
    from orchard_plugins.cli import main

    tmp = tmp_path_factory.mktemp("runs")
    near = write_short(tmp, name="near", episodes=1, goal=7.0)
    bench_out, sweep_out = tmp / "bench_near", tmp / "sweep_solo"
    assert main(["bench", str(near), "--jobs", "1", "--quiet", "--no-plots", "--no-classify",
                 "--configs", "improved", "--out", str(bench_out)]) == 0
    assert main(["sweep", str(one_scenario_suite(tmp)), "--jobs", "1", "--quiet",
                 "--out", str(sweep_out)]) == 0
    return tmp, bench_out, sweep_out


def snapshot(folder):
    return {p.name: p.read_bytes() for p in pathlib.Path(folder).iterdir() if p.is_file()}


@pytest.mark.parametrize("case", ["bench_other_scenario", "sweep_other_sweep",
                                  "sweep_other_suite", "bench_into_sweep", "sweep_into_bench"])
def test_resume_into_another_runs_folder_is_refused_and_leaves_it_alone(finished_runs, capsys,
                                                                        tmp_path, case):
    from orchard_plugins.cli import main

    tmp, bench_out, sweep_out = finished_runs
    far = write_short(tmp_path, name="far", episodes=1, goal=9.0)
    near = tmp / "near.yaml"
    cases = {   # (command line, the folder it resumes, a word the refusal must name)
        "bench_other_scenario": lambda: (["bench", str(far), "--configs", "improved",
                                          "--no-plots"], bench_out, "near"),
        "sweep_other_sweep": lambda: (["sweep", str(one_scenario_suite(tmp_path, low=0.25,
                                                                       high=0.35))],
                                      sweep_out, "sweep"),
        "sweep_other_suite": lambda: (["sweep", str(one_scenario_suite(tmp_path, name="duo"))],
                                      sweep_out, "solo"),
        "bench_into_sweep": lambda: (["bench", str(near), "--configs", "improved",
                                      "--no-plots"], sweep_out, "sweep"),
        "sweep_into_bench": lambda: (["sweep", str(one_scenario_suite(tmp_path))], bench_out,
                                     "bench"),
    }
    argv, folder, names = cases[case]()
    before = snapshot(folder)
    capsys.readouterr()
    rc = main(argv + ["--jobs", "1", "--quiet", "--resume", str(folder)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, err
    assert err.startswith(f"orchard-nav: --resume {folder}: ") and names in err
    assert snapshot(folder) == before


def test_resume_of_the_same_finished_run_still_works(finished_runs, capsys):
    from orchard_plugins.cli import main

    tmp, bench_out, _ = finished_runs
    before = (bench_out / EPISODES_FILE).read_text()
    rc = main(["bench", str(tmp / "near.yaml"), "--configs", "improved", "--no-plots",
               "--no-classify", "--jobs", "1", "--quiet", "--resume", str(bench_out)])
    assert rc == 0, capsys.readouterr().err
    assert (bench_out / EPISODES_FILE).read_text() == before     # nothing ran again


def test_a_folder_from_before_the_run_file_is_judged_by_its_episodes(finished_runs, capsys,
                                                                     tmp_path):
    """A bench folder written before run.json existed: its episodes name its scenario."""
    import shutil

    from orchard_plugins.cli import main

    tmp, bench_out, _ = finished_runs
    old = tmp_path / "old"
    shutil.copytree(bench_out, old)
    (old / "run.json").unlink()
    before = snapshot(old)
    far = write_short(tmp_path, name="far", episodes=1, goal=9.0)
    rc = main(["bench", str(far), "--configs", "improved", "--no-plots", "--jobs", "1",
               "--quiet", "--resume", str(old)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and "scenario near" in err, err
    assert snapshot(old) == before
