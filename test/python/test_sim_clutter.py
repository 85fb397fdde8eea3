"""Grass clutter in the lidar: off, the scans and their random stream are what they were; on,
its returns are short, short-lived and nearer than what the beam really sees; the robot's
grass filter keeps it out of the costmaps, so an S1 episode with clutter still succeeds."""
import dataclasses
import pathlib

import numpy as np
import pytest

from orchard_plugins.sim import Lidar, LidarSpec
from orchard_plugins.sim.scan_filter import ScanPersistence, small_clusters

ROOT = pathlib.Path(__file__).resolve().parents[2]
DISCS = np.array([[3.0, 0.0, 0.3], [0.0, -1.0, 0.1], [-4.0, 2.0, 0.5]])


def still(t):
    return np.zeros((t.size, 3))


def test_clutter_off_takes_exactly_the_draws_of_noise_and_dropout():
    """With clutter off the lidar's stream gives per revolution one normal and one uniform
    draw per beam, as before the clutter model: the ranges follow from a copy of the stream."""
    spec = LidarSpec()
    lid = Lidar(spec, np.random.default_rng(11))
    ref = np.random.default_rng(11)
    for k in range(4):
        sc = lid.scan(0.125 * k, still, DISCS)
        r = lid.true_ranges(still(lid.beam_times(0.125 * k)), DISCS)
        sigma = np.maximum(spec.noise_fraction * np.where(np.isfinite(r), r, 0.0), spec.noise_min)
        meas = r + ref.normal(0.0, 1.0, size=r.size) * sigma
        drop = ref.random(r.size) < spec.dropout
        bad = drop | ~np.isfinite(meas) | (meas < spec.range_min) | (meas > spec.range_max)
        assert np.array_equal(sc.ranges, np.where(bad, np.inf, meas).astype(np.float32))


def test_clutter_on_leaves_the_noise_stream_alone():
    """Beams without a grass return are bit for bit the clutter-off scan's: the clutter draws
    come from a stream of their own."""
    off = Lidar(LidarSpec(), np.random.default_rng(3))
    on = Lidar(LidarSpec(clutter_density=0.05), np.random.default_rng(3))
    grass = 0
    for k in range(5):
        a = off.scan(0.125 * k, still, DISCS).ranges
        b = on.scan(0.125 * k, still, DISCS).ranges
        same = a == b
        grass += int((~same).sum())
        assert (same | (b < a) | np.isinf(a)).all()
    assert grass > 0


def test_clutter_returns_are_near_short_lived_and_at_the_modelled_density():
    spec = LidarSpec(noise_fraction=0.0, noise_min=0.0, dropout=0.0, clutter_density=0.05,
                     clutter_near=0.4, clutter_range=2.5)
    lid = Lidar(spec, np.random.default_rng(7))
    clean = Lidar(dataclasses.replace(spec, clutter_density=0.0), np.random.default_rng(7))
    hits = []
    for k in range(200):
        r = lid.scan(0.125 * k, still, DISCS).ranges
        true = clean.scan(0.125 * k, still, DISCS).ranges
        g = r != true
        assert (r[g] >= 0.4 - 1e-6).all() and (r[g] <= 2.5 + 1e-6).all()
        assert (r[g] < true[g]).all()
        hits.append(g)
    hits = np.array(hits)
    open_sky = np.isinf(clean.scan(0.0, still, DISCS).ranges)
    rate = hits[:, open_sky].mean()
    expect = 1.0 - np.exp(-0.05 * (2.5 - 0.4))
    assert rate == pytest.approx(expect, rel=0.1)
    # short-lived: a beam's grass return in one revolution says nothing of the next one
    again = (hits[1:] & hits[:-1])[:, open_sky].mean()
    assert again == pytest.approx(expect ** 2, abs=0.01)


@pytest.mark.parametrize("field,value,words", [("clutter_density", -0.1, ">= 0"),
                                               ("clutter_density", 20.0, "[0, 10]"),
                                               ("clutter_near", 3.0, "clutter_range")])
def test_bad_clutter_values_are_one_line_naming_the_field(field, value, words):
    from orchard_plugins.bench.scenario import ScenarioError, parse_scenario
    import yaml

    data = yaml.safe_load((ROOT / "scenarios" / "s1_straight_alley.yaml").read_text())
    data["sensor"] = {field: value}
    with pytest.raises(ScenarioError) as err:
        parse_scenario(data, "s1.yaml")
    text = str(err.value)
    assert "\n" not in text and f"sensor.{field}" in text and words in text, text


def test_small_clusters_are_runs_of_at_most_two_agreeing_beams():
    r = np.array([1.0, 1.02, 1.05, np.inf, 2.0, np.inf, 3.0, 3.01, np.inf, 5.0, 1.0])
    assert small_clusters(r).astype(int).tolist() == [0, 0, 0, 0, 1, 0, 1, 1, 0, 1, 0]
    assert not small_clusters(np.full(8, np.inf)).any()
    assert not small_clusters(np.full(8, 2.0)).any()


def _scan(ranges):
    from orchard_plugins.sim.lidar import Scan

    n = len(ranges)
    return Scan(0.0, np.asarray(ranges, dtype=np.float32), 0.0, 2 * np.pi / n, 0.0, 0.15, 12.0,
                0.125, np.zeros(3))


def test_the_grass_filter_drops_a_lone_return_until_it_persists_and_passes_large_ones():
    n = 36
    beams = np.zeros((n, 3))
    f = ScanPersistence(scans=2, radius=0.08)
    lone = np.full(n, np.inf)
    lone[5] = 1.0                                       # one beam: grass or a thin trunk
    lone[20:26] = 2.0                                   # six beams: a person
    outs = [f.filter(_scan(lone), beams).ranges for _ in range(3)]
    assert np.isinf(outs[0][5]) and np.isinf(outs[1][5]) and outs[2][5] == 1.0
    assert all((o[20:26] == 2.0).all() for o in outs)
    moved = lone.copy()
    moved[5], moved[9] = np.inf, 1.0                    # grass somewhere else: dropped again
    assert np.isinf(f.filter(_scan(moved), beams).ranges[9])


def _s1_episode(sensor, sim, seed=1000):
    from orchard_plugins.bench import sim_adapter
    from orchard_plugins.bench.scenario import load_scenario

    sc = load_scenario(ROOT / "scenarios" / "s1_straight_alley.yaml")
    sc = dataclasses.replace(sc, sensor=sensor, sim=sim)
    figures, *_ = sim_adapter.run_one(sc, "improved", seed)
    return figures


def test_an_s1_episode_with_clutter_and_the_grass_filter_still_succeeds():
    figs = _s1_episode({"clutter_density": 0.03}, {"scan_persistence": 3})
    assert figs["outcome"] == "success" and figs["safe_success_rate"] == 1.0
    assert figs["stops"] == 0 and figs["max_lateral_deviation_m"] < 0.06


def test_without_the_grass_filter_clutter_stops_the_robot():
    """The reason the filter exists: every grass return marked in the costmap."""
    figs = _s1_episode({"clutter_density": 0.03}, {})
    assert figs["outcome"] != "success" or figs["stops"] > 0
