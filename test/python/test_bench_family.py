"""Scenario families: a seed always draws the same episode, whatever the order of the file's
keys; every bad range is one line naming the field; the by-draw tables count what was drawn."""
import copy
import json
import pathlib

import numpy as np
import pytest
import yaml

from orchard_plugins.bench.checked_yaml import ScenarioError
from orchard_plugins.bench.family import (Draw, by_draw_markdown, by_draw_tables, draw,
                                          draw_rng, load_family, parse_family)

ROOT = pathlib.Path(__file__).resolve().parents[2]
FAMILIES = sorted((ROOT / "scenarios" / "families").glob("*.yaml"))
ORCHARDS = ROOT / "scenarios" / "families" / "orchards.yaml"


def base():
    return yaml.safe_load(ORCHARDS.read_text())


def parse(data, source=None):
    return parse_family(data, source or str(ORCHARDS))


def reordered(value):
    """The same mapping with every key order reversed, at every depth."""
    if isinstance(value, dict):
        return {k: reordered(value[k]) for k in reversed(list(value))}
    if isinstance(value, list):
        return [reordered(v) for v in value]
    return value


@pytest.mark.parametrize("path", FAMILIES, ids=lambda p: p.stem)
def test_shipped_families_load_and_keep_tuning_apart_from_holdout(path):
    fam = load_family(path)
    assert fam.tuning[1] < fam.holdout[0] or fam.holdout[1] < fam.tuning[0]
    ep = fam.episode(fam.seeds("holdout")[0])
    assert {"traditional", "improved"} <= set(ep.scenario.configs)


def test_shipped_families_are_the_three_of_the_benchmarks():
    assert {p.stem for p in FAMILIES} >= {"orchards", "people", "clutter"}


def test_a_seed_draws_the_same_episode_every_time_and_seeds_differ():
    a, b = parse(base()), parse(base())
    for seed in (0, 7, 1000003):
        assert a.scenario_data(seed) == b.scenario_data(seed)
    worlds = {json.dumps(a.scenario_data(s)[0]["world"], sort_keys=True) for s in range(6)}
    assert len(worlds) == 6


def test_draws_do_not_depend_on_the_order_of_the_keys():
    data = base()
    flipped = reordered(copy.deepcopy(data))
    assert list(flipped) != list(data)
    a, b = parse(data), parse(flipped)
    for seed in range(12):
        (da, wa), (db, wb) = a.scenario_data(seed), b.scenario_data(seed)
        assert json.dumps(da, sort_keys=True) == json.dumps(db, sort_keys=True)
        assert wa == wb


def test_a_new_drawn_key_changes_no_other_draw():
    data = base()
    more = copy.deepcopy(data)
    more["sensor"] = {"range_max": {"uniform": [8.0, 12.0]}, **more["sensor"]}
    a, b = parse(data), parse(more)
    for seed in range(8):
        da, db = a.scenario_data(seed)[0], b.scenario_data(seed)[0]
        assert da["world"] == db["world"] and da["obstacles"] == db["obstacles"]
        assert da["route"] == db["route"]
        assert db["sensor"]["range_max"] != da["sensor"].get("range_max")


def test_every_draw_has_its_own_stream_keyed_by_seed_and_name():
    spec = {"uniform": [0.0, 1.0]}
    assert draw(spec, 5, "orchard.row_spacing") == draw(spec, 5, "orchard.row_spacing")
    assert draw(spec, 5, "orchard.row_spacing") != draw(spec, 5, "orchard.plant_spacing")
    assert draw(spec, 5, "orchard.row_spacing") != draw(spec, 6, "orchard.row_spacing")
    assert draw_rng(5, "x").random() == draw_rng(5, "x").random()
    assert draw({"integer": [0, 4]}, 3, "events.count") in range(5)
    assert draw({"choice": ["a", "b"]}, 3, "k") in ("a", "b")
    assert draw(0.3, 3, "k") == 0.3


def test_the_draws_stay_in_their_ranges():
    fam = parse(base())
    for seed in range(40):
        data, d = fam.scenario_data(seed)
        assert 1.8 <= d.row_spacing <= 4.0 and 1.0 <= d.plant_spacing <= 3.0
        assert 0.08 <= d.trunk_diameter <= 0.30
        assert len(d.events) <= 4 and d.route in ("alley", "serpentine", "multi_point")
        assert 0.005 <= data["sensor"]["noise_fraction"] <= 0.02
        assert 0.01 <= data["robot"]["loc_sigma_xy"] <= 0.05


def test_every_kind_and_route_is_drawn_and_the_episodes_are_valid_scenarios():
    fam = parse(base())
    kinds, routes = set(), set()
    for seed in range(60):
        ep = fam.episode(seed)           # parse_scenario checks every drawn value and the geometry
        kinds |= set(ep.draw.events)
        routes.add(ep.draw.route)
        if ep.draw.route == "serpentine":
            ys = {round(w[1], 6) for w in ep.scenario.route.waypoints}
            assert 2 <= len(ys) <= 4
    assert kinds == {"crosser", "walker", "stop_and_go", "standing", "parked", "blocked"}
    assert routes == {"alley", "serpentine", "multi_point"}


def _mutate(data, path, value):
    keys = path.split(".")
    d = data
    for k in keys[:-1]:
        d = d.setdefault(k, {})
    if value is KeyError:
        del d[keys[-1]]
    else:
        d[keys[-1]] = value


BAD = [
    ("orchard.row_spacing", {"uniform": [4.0, 1.8]}, "orchard.row_spacing.uniform",
     "low 4 is above high 1.8"),
    ("orchard.row_spacing", {"uniform": [1.8]}, "orchard.row_spacing.uniform", "[low, high]"),
    ("orchard.row_spacing", {"uniform": [1.8, "wide"]}, "orchard.row_spacing.uniform[1]",
     "expected a number"),
    ("orchard.row_spacing", {"uniform": [-1.0, 2.0]}, "orchard.row_spacing", ">= 0"),
    ("orchard.trunk_diameter", {"uniform": [0.08, 1.2]}, "orchard.trunk_diameter", "smaller"),
    ("orchard.missing_probability", {"uniform": [0.0, 1.5]}, "orchard.missing_probability",
     "[0, 1]"),
    ("orchard.rows", {"integer": [1.5, 4]}, "orchard.rows.integer[0]", "integer"),
    ("orchard.row_spacing", {"uniform": [1.8, 4.0], "choice": [2]}, "orchard.row_spacing",
     "one key"),
    ("orchard.row_length", {"uniform": [-5.0, 20.0]}, "orchard.row_length", "> 0"),
    ("orchard.row_bend_fraction", {"uniform": [0.0, 0.9]}, "orchard.row_bend_fraction", "<= 0.6"),
    ("sensor.dropout", {"uniform": [0.0, 1.5]}, "sensor.dropout", "[0, 1]"),
    ("robot.loc_sigma_xy", {"uniform": [-0.1, 0.1]}, "robot.loc_sigma_xy", ">= 0"),
    ("robot.teleport", 1.0, "robot.teleport", "unknown key"),
    ("route.kind", {"choice": []}, "route.kind.choice", "non-empty"),
    ("route.kind", {"choice": ["alley", "zigzag"]}, "route.kind", "zigzag"),
    ("route.alleys", {"integer": [1, 4]}, "route.alleys", ">= 2"),
    ("events.count", {"integer": [0, 20]}, "events.count", "<= 8"),
    ("events.kind", {"choice": ["crosser", "dragon"]}, "events.kind", "dragon"),
    ("events.crosser", {"speed": {"uniform": [0.5, 0.2]}}, "events.crosser.speed.uniform",
     "above high"),
    ("events.walker", {"speed": {"uniform": [-0.5, 0.2]}}, "events.walker.speed", ">= 0"),
    ("events.crosser", {"x": 3.0}, "events.crosser.x", "set by the family"),
    ("seeds.holdout", [50, 60], "seeds", "overlaps"),
    ("seeds.tuning", [9, 3], "seeds.tuning", "above last"),
    ("seeds.tuning", KeyError, "seeds.tuning", "missing"),
    ("episodes", 0, "episodes", ">= 1"),
]


@pytest.mark.parametrize("path,value,field,words", BAD, ids=[f"{b[0]}-{i}" for i, b in enumerate(BAD)])
def test_every_bad_range_is_one_line_naming_the_field(path, value, field, words):
    data = base()
    _mutate(data, path, value)
    with pytest.raises(ScenarioError) as err:
        parse(data)
    text = str(err.value)
    assert "\n" not in text
    assert f": {field}: " in text and words in text, text
    assert text.startswith(str(ORCHARDS))


def test_people_draws_the_shipped_mixes_as_members():
    fam = load_family(ROOT / "scenarios" / "families" / "people.yaml")
    mixes = {fam.episode(s).draw.mix for s in range(40)}
    assert {"fast_crosser", "two_crossers", "stop_and_go"} <= mixes
    two = next(fam.episode(s) for s in range(40) if fam.episode(s).draw.mix == "two_crossers")
    assert [o["name"] for o in two.scenario.obstacles] == ["left", "right"]
    assert "mix:two_crossers" in two.draw.events
    s1 = yaml.safe_load((ROOT / "scenarios" / "s1_straight_alley.yaml").read_text())
    for s in range(10):
        sc = fam.episode(s).scenario
        assert {k: sc.world[k] for k in s1["world"]} == s1["world"]
        assert sc.route.start == tuple(s1["route"]["start"])
        assert {o["kind"] for o in sc.obstacles} <= {"crosser", "walker", "stop_and_go"}


def test_clutter_is_a_static_orchard_with_grass_and_the_sensor_ranges():
    fam = load_family(ROOT / "scenarios" / "families" / "clutter.yaml")
    densities = []
    for s in fam.seeds("tuning", 10):
        sc = fam.episode(s).scenario
        assert sc.obstacles == () and sc.sim["scan_persistence"] == 3
        densities.append(sc.sensor["clutter_density"])
    assert 0.0 <= min(densities) < max(densities) <= 0.05
    assert {"improved", "improved_gt"} <= set(fam.episode(fam.holdout[0]).scenario.configs)


def test_a_bad_family_file_is_one_line_from_the_cli(tmp_path, capsys):
    from orchard_plugins.bench.cli import main

    data = base()
    data["orchard"]["plant_spacing"] = {"uniform": [3.0, 1.0]}
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["bench", str(path), "--quiet", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "orchard.plant_spacing.uniform: low 3 is above high 1" in err


def test_the_seed_range_option_is_only_for_families(tmp_path, capsys):
    from orchard_plugins.bench.cli import main

    code = main(["bench", str(ROOT / "scenarios" / "s1_straight_alley.yaml"), "--seed-range",
                 "tuning", "--quiet", "--out", str(tmp_path / "o")])
    assert code == 2 and "family" in capsys.readouterr().err


def test_hold_out_is_the_default_range_and_tuning_is_picked_by_name():
    fam = parse(base())
    assert fam.seeds()[0] == fam.holdout[0]
    assert fam.seeds("tuning", 3) == [fam.tuning[0], fam.tuning[0] + 1, fam.tuning[0] + 2]
    with pytest.raises(ValueError, match="has 2"):
        parse_family({**base(), "seeds": {"tuning": [0, 1], "holdout": [10, 11]}},
                     str(ORCHARDS)).seeds("tuning", 5)


def _res(seed, safe, ok):
    return {"seed": seed, "safe_success_rate": float(safe), "success_rate": float(ok)}


def test_by_draw_tables_count_each_kind_band_and_route():
    draws = {1: Draw("alley", 2.0, 2.0, 0.10, ("crosser", "crosser", "parked")),
             2: Draw("serpentine", 3.5, 1.5, 0.25, ()),
             3: Draw("alley", 2.4, 2.0, 0.20, ("parked",)),
             4: Draw("multi_point", 4.0, 2.0, 0.30, ("walker",))}
    results = {"improved": [_res(1, 0, 1), _res(2, 1, 1), _res(3, 1, 1), _res(4, 0, 0)]}
    t = by_draw_tables(draws, results)["improved"]
    assert t["event"]["crosser"] == {"episodes": 1, "safe_success_rate": 0.0, "success_rate": 1.0}
    assert t["event"]["parked"]["episodes"] == 2 and t["event"]["parked"]["safe_success_rate"] == 0.5
    assert t["event"]["none"]["episodes"] == 1 and t["event"]["walker"]["success_rate"] == 0.0
    assert t["row_spacing_m"]["1.8-2.5"]["episodes"] == 2
    assert t["row_spacing_m"]["3.2-4"]["episodes"] == 2      # 4.0 falls in the top band
    assert t["trunk_diameter_m"]["0.08-0.15"]["episodes"] == 1
    assert t["trunk_diameter_m"]["0.22-0.3"]["episodes"] == 2
    assert t["route"]["alley"]["episodes"] == 2
    assert "clutter_per_m" not in t                          # no seed drew grass
    draws[2] = Draw("serpentine", 3.5, 1.5, 0.25, (), None, 0.04)
    t2 = by_draw_tables(draws, results)["improved"]
    assert t2["clutter_per_m"]["0.03-0.05"]["episodes"] == 1
    assert t2["clutter_per_m"]["0-0.01"]["episodes"] == 3
    md = by_draw_markdown({"improved": t})
    assert "| event | crosser | 1 | 0.0 % | 100.0 % |" in md
    assert "| row_spacing_m | 3.2-4 | 2 | 50.0 % | 50.0 % |" in md
    assert "Worst cell: event crosser" in md


def test_a_family_bench_writes_the_by_draw_tables_on_the_holdout_seeds(tmp_path):
    """One short episode per seed end to end: report.md names the seed range, results.json
    has every seed's draw and the tables."""
    from orchard_plugins.bench.cli import main

    data = {"family": "tiny", "seeds": {"tuning": [0, 9], "holdout": [100, 109]}, "episodes": 2,
            "orchard": {"rows": 3, "row_length": 10.0,
                        "row_spacing": {"uniform": [1.8, 4.0]},
                        "trunk_diameter": {"uniform": [0.08, 0.3]}},
            "route": {"kind": "alley"},
            "events": {"count": {"integer": [0, 1]}, "kind": {"choice": ["parked"]}},
            "configs": {"traditional": {"preset": "traditional"}, "improved": {}}}
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    assert main(["bench", str(path), "--configs", "improved", "--jobs", "1", "--quiet",
                 "--no-plots", "--out", str(out)]) == 0
    doc = json.loads((out / "results.json").read_text())
    fam = doc["family"]
    assert fam["seed_range"] == "holdout" and fam["seeds"] == [100, 101]
    assert set(fam["draws"]) == {"100", "101"}
    cells = fam["by_draw"]["improved"]
    assert sum(c["episodes"] for c in cells["row_spacing_m"].values()) == 2
    report = (out / "report.md").read_text()
    assert "figures on the **holdout** seeds 100..101" in report
    assert "## By what was drawn" in report and "| route | alley | 2 |" in report


def test_a_sim_section_does_not_rename_the_scenario():
    """parse_scenario once reused the name variable for the sim section's keys, so a scenario
    (and every drawn family episode) with a sim section was named after its last sim key."""
    from orchard_plugins.bench.scenario import parse_scenario

    data = yaml.safe_load((ROOT / "scenarios" / "s1_straight_alley.yaml").read_text())
    data["sim"] = {"scan_persistence": 3}
    assert parse_scenario(data, "s1.yaml").name == "s1_straight_alley"
    fam = load_family(ROOT / "scenarios" / "families" / "clutter.yaml")
    assert fam.episode(fam.holdout[0]).scenario.name == "clutter"


def _tiny(tmp_path):
    data = {"family": "tiny", "seeds": {"tuning": [0, 9], "holdout": [100, 109]}, "episodes": 1,
            "orchard": {"rows": 3, "row_length": 10.0}, "route": {"kind": "alley"},
            "configs": {"traditional": {"preset": "traditional"}, "improved": {}}}
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_family_run_resumes_and_refuses_the_other_seed_range(tmp_path, capsys):
    from orchard_plugins.bench.cli import main

    path, out = _tiny(tmp_path), tmp_path / "out"
    common = ["--configs", "improved", "--jobs", "1", "--quiet", "--no-plots", "--no-classify"]
    assert main(["bench", str(path), "--out", str(out), "--bags", "1", *common]) == 0
    assert (out / "bags" / "improved_seed100.bag").is_file()
    assert main(["bench", str(path), "--episodes", "2", "--resume", str(out), *common]) == 0
    lines = (out / "episodes.jsonl").read_text().splitlines()
    assert [json.loads(x)["seed"] for x in lines] == [100, 101]    # seed 100 not run again
    capsys.readouterr()
    assert main(["bench", str(path), "--seed-range", "tuning", "--resume", str(out), *common]) == 2
    assert "tiny:holdout, not of tiny:tuning" in capsys.readouterr().err
    doc = json.loads((out / "results.json").read_text())
    assert doc["family"]["seed_range"] == "holdout"


def test_a_standing_person_stands_in_the_lane_then_steps_out_of_it():
    from orchard_plugins.sim.obstacles import ObstacleSpec, draw_obstacles
    from orchard_plugins.sim.world import OrchardSpec, OrchardWorld

    fam = parse(base())
    ep = next(fam.episode(s) for s in range(200) if "standing" in fam.episode(s).draw.events)
    spec = next(o for o in ep.scenario.obstacles if o["name"].startswith("standing"))
    world = OrchardWorld(OrchardSpec.from_dict(dict(ep.scenario.world)))
    (person,) = draw_obstacles([ObstacleSpec.from_dict(dict(spec, count=1))], world,
                               np.random.default_rng(0))
    yc = world.alley_y(spec["alley"])
    start = float(spec["start_time"])
    half = world.spec.row_spacing / 2
    assert abs(person.position(start - 0.1)[1] - yc) < half      # in the lane until released
    assert abs(person.position(start + 60.0)[1] - yc) >= half - 1e-6   # then out of it


def test_a_serpentine_in_an_orchard_of_one_alley_is_an_alley_route():
    data = base()
    data["orchard"]["rows"] = 2
    data["route"]["kind"] = "serpentine"
    data["events"]["kind"] = {"choice": ["crosser", "blocked"]}
    fam = parse(data)
    for seed in range(6):
        ep = fam.episode(seed)
        assert ep.draw.route == "alley" and "blocked" not in ep.draw.events
