"""`world: {map: FILE.yaml}`: the simulator's world built from a map_server map (trunks = its
occupied blobs, as the row detector finds them) for scenarios, families and cover jobs."""
import pathlib

import numpy as np
import pytest
import yaml

from orchard_plugins.bench.checked_yaml import ScenarioError
from orchard_plugins.bench.scenario import load_scenario, parse_scenario
from orchard_plugins.sim.world import OrchardSpec, OrchardWorld, StaticObject

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def drawn(tmp_path_factory):
    d = tmp_path_factory.mktemp("map")
    world = OrchardWorld(OrchardSpec(rows=4, trees_per_row=14, position_jitter=0.03,
                                     trunk_diameter_sigma=0.02,
                                     extra_objects=[StaticObject(x=15, y=9, radius=None, length=3,
                                                                 width=0.6, known=True)]),
                         np.random.default_rng(1))
    _, yml = world.write_map(str(d), "orchard")
    return world, pathlib.Path(yml)


def _sorted(t):
    return t[np.lexsort((t[:, 0], np.round(t[:, 1])))]


def test_the_map_world_has_the_maps_trunks_rows_and_size(drawn):
    world, yml = drawn
    mw = OrchardWorld(OrchardSpec(map=str(yml)))
    a, b = _sorted(world.trunks), _sorted(mw.trunks)
    assert len(a) == len(b)
    assert np.abs(a[:, :2] - b[:, :2]).max() < 0.03
    assert np.abs(a[:, 2] - b[:, 2]).max() < 0.02
    assert (mw.width, mw.height) == pytest.approx((world.width, world.height))
    assert mw.n_alleys == 3
    assert [mw.alley_y(k) for k in range(3)] == pytest.approx([3.0, 5.0, 7.0], abs=0.05)
    (box,) = mw.objects                           # the wide blob: a known box
    assert box.is_box and box.known and box.length == pytest.approx(3.0, abs=0.1)
    assert (mw.occupancy() != world.occupancy()).mean() < 0.001


def _s1_on(yml, tmp_path):
    data = yaml.safe_load((ROOT / "scenarios" / "s1_straight_alley.yaml").read_text())
    data["world"] = {"map": str(pathlib.Path(yml).name)}
    data["route"]["waypoints"] = [[12.0, 5.0, 0.0]]
    path = pathlib.Path(yml).parent / "s1_on_map.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_scenario_on_a_map_loads_relative_to_its_file_and_succeeds(drawn, tmp_path, monkeypatch):
    from orchard_plugins.bench import sim_adapter

    _, yml = drawn
    path = _s1_on(yml, tmp_path)
    monkeypatch.chdir(tmp_path)                    # the map is found from the scenario's folder
    sc = load_scenario(path)
    assert pathlib.Path(sc.world["map"]) == yml
    figs, *_ = sim_adapter.run_one(sc, "improved", 1000)
    assert figs["outcome"] == "success" and figs["trunk_collisions"] == 0


@pytest.mark.parametrize("make,words", [
    (lambda d: "missing.yaml", "cannot read"),
    (lambda d: _blank_map(d), "tree row"),
])
def test_a_bad_map_is_one_line_naming_world_map(tmp_path, make, words):
    data = yaml.safe_load((ROOT / "scenarios" / "s1_straight_alley.yaml").read_text())
    data["world"] = {"map": make(tmp_path)}
    with pytest.raises(ScenarioError) as err:
        parse_scenario(data, str(tmp_path / "s.yaml"))
    text = str(err.value)
    assert "\n" not in text and ": world.map: " in text and words in text, text


def _blank_map(d):
    (d / "m.pgm").write_bytes(b"P5\n4 4\n255\n" + bytes([254]) * 16)
    (d / "m.yaml").write_text("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                              "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return "m.yaml"


def test_a_family_on_a_map_draws_its_routes_in_the_maps_alleys(drawn):
    from orchard_plugins.bench.family import parse_family

    _, yml = drawn
    data = {"family": "on_map", "seeds": {"tuning": [0, 9], "holdout": [10, 19]},
            "orchard": {"map": yml.name}, "route": {"kind": "alley"},
            "events": {"count": 1, "kind": {"choice": ["crosser"]}},
            "configs": {"traditional": {"preset": "traditional"}, "improved": {}}}
    fam = parse_family(data, str(yml.parent / "fam.yaml"))
    for seed in range(5):
        ep = fam.episode(seed)
        y = ep.scenario.route.start[1]
        assert min(abs(y - a) for a in (3.0, 5.0, 7.0)) < 0.05
        assert ep.draw.row_spacing == pytest.approx(2.0, abs=0.05)


def test_a_cover_job_names_its_map_relative_to_itself(drawn):
    from orchard_plugins.cover.job import parse_job
    from orchard_plugins.sim.loop import build_world
    from orchard_plugins.sim.episode import EpisodeConfig

    _, yml = drawn
    job = parse_job({"world": {"map": yml.name}, "tool": {"side": "left"}},
                    str(yml.parent / "job.yaml"))
    world, _ = build_world(EpisodeConfig(world=job.orchard_spec()), 0)
    assert len(world.trunks) == 56 and world.n_alleys == 3
