"""Benchmark figures on hand-made series with answers worked out by hand."""
import math

import numpy as np
import pytest

from orchard_plugins.bench import metrics as m


def test_resample_at_10hz_interpolates_linearly():
    t = np.array([0.0, 0.5, 1.0])
    v = np.array([0.0, 1.0, 0.0])
    got = m.resample(t, v)
    # grid 0.0, 0.1, ..., 1.0 (11 samples): a triangle peaking at t = 0.5
    np.testing.assert_allclose(got, [0, .2, .4, .6, .8, 1, .8, .6, .4, .2, 0], atol=1e-12)


def test_resample_rejects_bad_time():
    with pytest.raises(ValueError, match="increase"):
        m.resample([0.0, 0.0, 1.0], [1, 2, 3])
    with pytest.raises(ValueError, match="samples"):
        m.resample([0.0, 1.0], [1.0])


def test_deviation_stats_uses_absolute_distance_sampled_at_10hz():
    # 50 Hz samples of a deviation that is 0.1 m for the first second and -0.3 m for one sample
    t = np.arange(0, 2.001, 0.02)
    d = np.where(t < 1.0, 0.1, 0.0)
    d[75] = -0.3  # t = 1.50: on the 10 Hz grid
    mx, mean = m.deviation_stats(t, d)
    assert mx == pytest.approx(0.3)
    grid = np.abs(np.interp(np.arange(0, 2.0001, 0.1), t, d))
    assert mean == pytest.approx(grid.mean())
    # a spike between two 10 Hz samples is not seen: the figure is sampled at 10 Hz (docs/benchmark_definition.md)
    d2 = np.zeros_like(t)
    d2[76] = 1.0  # t = 1.52
    assert m.deviation_stats(t, d2)[0] == pytest.approx(0.0)


def test_deviation_stats_without_samples():
    assert m.deviation_stats([], []) == (None, None)


def test_oscillations_per_10m():
    # left-right-left-right above 0.05 rad/s: 3 sign changes over 20 m -> 1.5 per 10 m
    w = [0.0, 0.2, 0.01, -0.2, -0.02, 0.3, -0.1]
    assert m.oscillations_per_10m(w, 20.0) == pytest.approx(1.5)
    # noise under the threshold is not an oscillation
    assert m.oscillations_per_10m([0.04, -0.04, 0.04], 10.0) == 0.0
    # no distance, no rate
    assert m.oscillations_per_10m(w, 0.1) is None


def test_count_stops_ignores_the_final_stop_at_the_goal():
    t = np.arange(0, 10.0, 0.1)
    v = np.full_like(t, 0.3)
    v[20:30] = 0.0      # a 1 s stop, then moving again: counts
    v[50:51] = 0.0      # 0.1 s dip: too short to count
    v[80:] = 0.0        # standing at the goal: no motion after it
    assert m.count_stops(t, v) == 1
    # standing at the start before moving is not a stop
    v0 = np.concatenate([np.zeros(10), np.full(10, 0.3)])
    assert m.count_stops(np.arange(20) * 0.1, v0) == 0


def test_decision_stats():
    d = np.arange(1, 101, dtype=float)  # 1..100 ms
    med, p99 = m.decision_stats(d)
    assert med == pytest.approx(50.5)
    assert p99 == pytest.approx(99.01)   # numpy linear: 1 + 0.99 * 99
    assert m.decision_stats([np.nan]) == (None, None)


def test_mean_ci95_is_the_student_t_interval():
    mean, ci, n = m.mean_ci95([1, 2, 3, 4, 5])
    # sd = sqrt(2.5) = 1.5811; t(0.975, 4) = 2.7764; half = 2.7764 * 1.5811 / sqrt(5) = 1.9632
    assert (mean, n) == (3.0, 5)
    assert ci[0] == pytest.approx(3 - 1.96324, abs=1e-4)
    assert ci[1] == pytest.approx(3 + 1.96324, abs=1e-4)
    # None and NaN are left out, not counted as zero
    mean, ci, n = m.mean_ci95([2.0, None, float("nan"), 4.0])
    assert (mean, n) == (3.0, 2)
    # t(0.975, 1) = 12.706; sd = 1.4142; half = 12.706 * 1.4142 / 1.4142 = 12.706
    assert ci[1] - mean == pytest.approx(12.7062, abs=1e-3)
    assert m.mean_ci95([7.0]) == (7.0, None, 1)   # one value: no interval
    assert m.mean_ci95([None]) == (None, None, 0)


def test_wilson_ci95():
    rate, ci = m.wilson_ci95(8, 10)
    # Wilson, z = 1.95996: centre (8 + z^2/2) / (10 + z^2) = 0.7167, half 0.2265
    assert rate == 0.8
    assert ci[0] == pytest.approx(0.4902, abs=1e-4)
    assert ci[1] == pytest.approx(0.9433, abs=1e-4)
    # all successes: the upper bound is 1 and the lower bound below 1 (unlike a normal interval)
    rate, ci = m.wilson_ci95(400, 400)
    assert rate == 1.0 and ci[1] == pytest.approx(1.0) and ci[0] == pytest.approx(0.99049, abs=1e-4)
    assert m.wilson_ci95(0, 0) == (None, None)


def _series(n=101, dt=0.1):
    t = np.arange(n) * dt
    return dict(t=t, lateral_distance=np.full(n, 0.02), path_distance=np.linspace(0, 0.1, n),
                w_cmd=np.zeros(n), w_actual=np.full(n, 0.01), v_cmd=np.full(n, 0.3),
                decision_ms=np.full(n, 0.5), clearance=np.linspace(1.0, 0.4, n),
                obstacle_clearance=np.full(n, np.inf), distance_m=3.0, outcome="success",
                cause="success", time_to_goal_s=10.0, replans=1, success=True)


def test_episode_figures_known_answers():
    f = m.episode_figures_from_series(**_series())
    assert set(f) == set(m.FIGURES) | set(m.SAFETY_KEYS)
    assert f["safe_success_rate"] == 1.0 and f["floors_broken"] == [] and f["safety_cause"] is None
    assert f["success_rate"] == 1.0 and f["collision_rate"] == 0.0 and f["trunk_collisions"] == 0
    assert f["max_lateral_deviation_m"] == pytest.approx(0.02)
    assert f["mean_lateral_deviation_m"] == pytest.approx(0.02)
    assert f["max_tracking_error_m"] == pytest.approx(0.1)
    assert f["mean_tracking_error_m"] == pytest.approx(0.05)
    assert f["mean_w_tracking_error_rad_s"] == pytest.approx(0.01)
    assert f["min_clearance_m"] == pytest.approx(0.4)
    assert f["min_obstacle_clearance_m"] is None     # no obstacles: inf everywhere
    assert f["oscillations_per_10m"] == 0.0
    assert f["decision_ms_median"] == pytest.approx(0.5)
    assert f["time_to_goal_s"] == 10.0 and f["replans"] == 1 and f["stops"] == 0


def test_episode_figures_of_a_trunk_collision():
    s = _series()
    s.update(outcome="collision", cause="collision:trunk", success=False, time_to_goal_s=None)
    f = m.episode_figures_from_series(**s)
    assert (f["success_rate"], f["collision_rate"], f["trunk_collisions"]) == (0.0, 1.0, 1)
    assert f["time_to_goal_s"] is None
    s.update(cause="collision:obstacle:crosser0")
    f = m.episode_figures_from_series(**s)
    assert (f["collision_rate"], f["trunk_collisions"]) == (1.0, 0)


def test_summarize_keeps_failures_and_leaves_missing_figures_out():
    eps = []
    for seed in range(4):
        s = _series()
        if seed == 2:
            s.update(outcome="timeout", cause="timeout", success=False, time_to_goal_s=None)
        f = m.episode_figures_from_series(**s)
        f.update(seed=seed, outcome=s["outcome"], cause=s["cause"])
        eps.append(f)
    out = m.summarize(eps)
    assert out["episodes"] == 4 and out["failed"] == 1
    assert out["failures"] == [{"seed": 2, "outcome": "timeout", "cause": "timeout"}]
    assert out["success_rate"] == 0.75 and len(out["success_rate_ci95"]) == 2
    assert out["time_to_goal_s"] == 10.0 and out["time_to_goal_s_n"] == 3
    assert out["min_clearance_m_worst"] == pytest.approx(0.4)
    for name in m.FIGURES:
        assert name in out and f"{name}_ci95" in out
    assert math.isclose(out["max_lateral_deviation_m_worst"], 0.02)
