"""Issue 13, items 8 and 9: upper bounds on every size and rate a user can type, and one-line
errors (naming the option, file or parameter) where a traceback or a pybind11 dump came out."""
import pathlib

import pytest
import yaml

from orchard_plugins.analysis import AnalysisOptions
from orchard_plugins.analysis.synthetic import make_synthetic_run, write_synthetic_bag
from orchard_plugins.bench.scenario import ScenarioError, parse_scenario
from orchard_plugins.cli import main as cli_main

ROOT = pathlib.Path(__file__).resolve().parents[2]
S3 = ROOT / "scenarios" / "s3_lateral_cut_in.yaml"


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
