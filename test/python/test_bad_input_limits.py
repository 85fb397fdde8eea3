"""Upper bounds on every size and rate a user can type, checked before anything is allocated (a
huge map or rate must not exhaust memory or hang the run), and one-line errors (naming the
option, file or parameter) where a traceback or a pybind11 dump came out."""
import copy
import pathlib

import pytest
import yaml

from orchard_plugins import ImprovedAStar, ImprovedDWA, ObstacleTracker
from orchard_plugins.analysis import AnalysisOptions
from orchard_plugins.analysis.mapio import MapError, load_map
from orchard_plugins.analysis.synthetic import make_synthetic_run, write_synthetic_bag
from orchard_plugins.bench.scenario import ScenarioError, load_scenario, parse_scenario
from orchard_plugins.cli import main as cli_main

ROOT = pathlib.Path(__file__).resolve().parents[2]
S3 = ROOT / "scenarios" / "s3_lateral_cut_in.yaml"
NOT_UTF8 = b"name: x\nepisodes: 1\n\xff\xfe\x00garbage\n"


def one_line_error(capsys):
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1, err
    return err


# -------------------------------------------------------------------- orchard-nav plan
@pytest.mark.parametrize("argv, message", [
    (["--size", "100000", "100000"], "--size 100000 100000 at --resolution 0.05 is 4e+12 cells"),
    (["--size", "40", "20", "--resolution", "1e-5"], "the limit is 2 GiB"),
    (["--size", "0", "0"], "--size must be two finite numbers > 0 [m], got 0 0"),
    (["--size", "inf", "5"], "--size must be two finite numbers > 0 [m], got inf 5"),
    (["--size", "nan", "5"], "--size must be two finite numbers > 0"),
    (["--resolution", "-0.05"], "--resolution must be a finite number > 0, got -0.05"),
    (["--out", "x.xyz"], "--out x.xyz: unknown picture format '.xyz' (known: "),
])
def test_plan_refuses_unusable_options_in_one_line(argv, message, capsys):
    assert cli_main(["plan"] + argv) == 2
    assert message in one_line_error(capsys)


def test_plan_prints_the_file_it_wrote(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert cli_main(["plan", "--size", "10", "6", "--no-compare", "--out", "pic"]) == 0
    assert (tmp_path / "pic.png").is_file()
    assert "wrote pic.png" in capsys.readouterr().out


# -------------------------------------------------------------------- orchard-nav analyze
@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    p = tmp_path_factory.mktemp("bag") / "run.bag"
    write_synthetic_bag(p, make_synthetic_run(40.0, offset_amplitude=0.0, replan_times=()))
    return p


@pytest.mark.parametrize("argv, message", [
    (["--sample-rate", "1e7"], "--sample-rate must be <= 1000 Hz, got 10000000.0"),
    (["--n-waypoints", "100000000"], "--n-waypoints must be <= 10000, got 100000000"),
    (["--max-latency", "1e6"], "--max-latency must be <= 500 s"),
])
def test_analyze_refuses_sizes_and_rates_over_the_limit(bag, tmp_path, argv, message, capsys):
    assert cli_main(["analyze", str(bag), "--out", str(tmp_path / "o"), "--no-progress"] + argv) == 2
    assert message in one_line_error(capsys)
    assert not (tmp_path / "o").exists()  # refused before reading the bag


def test_analysis_options_bounds():
    with pytest.raises(ValueError, match="latency_step must be >= 0.001 s"):
        AnalysisOptions(latency_step=1e-9).validate()


def test_analyze_out_on_a_file_is_one_line(bag, tmp_path, capsys):
    target = tmp_path / "taken"
    target.write_text("a file\n")
    assert cli_main(["analyze", str(bag), "--out", str(target), "--no-progress", "--no-plots"]) == 2
    # found before the bag is read (the up-front --out check), in one line naming the path
    assert f"--out {target}: is a file, not a folder" in one_line_error(capsys)


def test_map_file_not_utf8_names_the_file(tmp_path, bag, capsys):
    m = tmp_path / "map.yaml"
    m.write_bytes(b"P5\n10 10\n255\n" + bytes(range(256)))
    with pytest.raises(MapError, match=r"map.yaml: not UTF-8 text \(byte 0x80 at offset 141\)"):
        load_map(m)
    assert cli_main(["analyze", str(bag), "--map", str(m), "--out", str(tmp_path / "o"),
                     "--no-progress"]) == 2
    assert "map.yaml: not UTF-8 text" in one_line_error(capsys)


# -------------------------------------------------------------------- scenarios
def _scenario(mutate):
    data = yaml.safe_load(S3.read_text())
    mutate(data)
    return data


@pytest.mark.parametrize("key, value, message", [
    ("rows", 100000, "world.rows: must be <= 500, got 100000"),
    ("trees_per_row", 10 ** 7, "world.trees_per_row: must be <= 5000, got 10000000"),
    ("resolution", 0.001, "world.resolution: 0.001 m on a 32 x 10 m orchard gives 3.2e+08 map cells, "
                          "more than the limit 2e+07"),
])
def test_scenario_world_sizes_are_bounded(key, value, message):
    data = _scenario(lambda d: d["world"].__setitem__(key, value))
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data, "s.yaml", geometry=False)
    assert str(info.value).startswith("s.yaml: " + message)


@pytest.mark.parametrize("section, key, value, message", [
    ("sensor", "beams", 10 ** 9, "s.yaml: sensor.beams: must be <= 100000, got 1000000000"),
    ("sensor", "rate_hz", 1e6, "s.yaml: sensor.rate_hz: must be <= 100 Hz"),
    ("costmap", "local_width", 1e5, "s.yaml: costmap.local_width: must be <= 100 m"),
    ("sim", "physics_hz", 1e7, "s.yaml: sim.physics_hz: must be <= 1000 Hz"),
])
def test_scenario_sensor_costmap_and_sim_rates_are_bounded(section, key, value, message):
    def mutate(d):
        d.setdefault(section, {})
        d[section] = dict(d[section] or {}, **{key: value})
    with pytest.raises(ScenarioError) as info:
        parse_scenario(_scenario(mutate), "s.yaml", geometry=False)
    assert message in str(info.value)


def test_scenario_file_not_utf8_is_one_line(tmp_path):
    p = tmp_path / "bin.yaml"
    p.write_bytes(NOT_UTF8)
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    assert str(info.value) == f"{p}: not UTF-8 text (byte 0xff at offset 20)"


def test_scenario_planner_parameter_of_the_wrong_type_is_one_line():
    data = _scenario(lambda d: d["configs"]["improved"].__setitem__("ImprovedAStarPlanner", {"r_safe": "far"}))
    with pytest.raises(ScenarioError) as info:
        parse_scenario(copy.deepcopy(data), "s.yaml", geometry=False)
    assert str(info.value) == ("s.yaml: configs.improved.ImprovedAStarPlanner: ImprovedAStar: "
                               "parameter 'r_safe' must be a number, got 'far'")


# -------------------------------------------------------------------- Python API
@pytest.mark.parametrize("make, message", [
    (lambda: ImprovedAStar(r_safe="far"), "ImprovedAStar: parameter 'r_safe' must be a number, got 'far'"),
    (lambda: ImprovedAStar(smooth="yes"), "ImprovedAStar: parameter 'smooth' must be true or false, got 'yes'"),
    (lambda: ImprovedAStar(max_expansions=1.5), "ImprovedAStar: parameter 'max_expansions' must be an integer, got 1.5"),
    (lambda: ImprovedAStar(preset=3), "ImprovedAStar: preset must be a string ('improved' or 'traditional'), got 3"),
    (lambda: ImprovedDWA(max_vel_x="fast"), "ImprovedDWA: parameter 'max_vel_x' must be a number, got 'fast'"),
    (lambda: ImprovedDWA(preset=3), "ImprovedDWA: preset must be a string ('improved' or 'traditional'), got 3"),
    (lambda: ObstacleTracker(preset=3), "ObstacleTracker: preset must be a string ('improved' or 'traditional'), got 3"),
])
def test_parameter_of_the_wrong_type_is_a_one_line_type_error(make, message):
    with pytest.raises(TypeError) as info:
        make()
    assert str(info.value) == message
