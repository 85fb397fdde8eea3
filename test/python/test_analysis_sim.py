"""The analysis of a bag the simulator writes, against the simulator's own log of the episode:
the localisation estimate against the plan in force, the commands against the odometry twist,
the re-plans it counted."""
import numpy as np
import pytest

from orchard_plugins.analysis import AnalysisOptions, analyze_bag
from orchard_plugins.analysis.metrics import count_oscillations, lateral_errors

sim = pytest.importorskip("orchard_plugins.sim")


@pytest.fixture(scope="module")
def episode(tmp_path_factory):
    world = sim.OrchardSpec(rows=3, trees_per_row=6)
    w = sim.OrchardWorld(world)
    y = w.alley_y(0)
    cfg = sim.EpisodeConfig(world=world, route=[(3.0, y, 0.0), (11.0, y, 0.0)],
                            reference_line=w.alley_centerline(0))
    log = sim.run_episode(cfg, seed=3, planner_params={"ImprovedAStarPlanner": {"preset": "improved"},
                                                       "ImprovedDWAPlanner": {"preset": "improved"}},
                          record=True)
    path = tmp_path_factory.mktemp("sim") / "episode.bag"
    log.write_bag(str(path))
    return log, path, analyze_bag(path, AnalysisOptions(progress=False))


def test_tracking_matches_the_simulator_log(episode):
    log, _, res = episode
    ok = np.isfinite(log.pose_est).all(axis=1) & np.isfinite(log.odom_pose).all(axis=1)
    t, est = log.t[ok], log.pose_est[ok]
    plan_t = np.array([p[0] for p in log.global_plans])
    which = np.searchsorted(plan_t, t, side="right") - 1
    err = np.full(len(t), np.nan)
    for j in np.unique(which[which >= 0]):
        sel = which == j
        err[sel] = lateral_errors(est[sel, :2], np.asarray(log.global_plans[j][1])[:, :2])
    err = err[np.isfinite(err)]
    f = res.figures
    assert res.problems == []
    assert f["tracking_samples"] == pytest.approx(err.size, abs=1)
    assert f["mean_tracking_error_m"] == pytest.approx(err.mean(), abs=2e-4)
    assert f["max_tracking_error_m"] == pytest.approx(err.max(), abs=2e-4)


def test_commands_and_counts_match_the_simulator_log(episode):
    log, _, res = episode
    f = res.figures
    ok = np.isfinite(log.cmd).all(axis=1) & np.isfinite(log.odom_pose).all(axis=1)
    cmd, tw = log.cmd[ok], np.nan_to_num(log.odom_twist[ok])
    assert f["linear_velocity_tracking_error_mps"] == pytest.approx(
        np.abs(cmd[:, 0] - tw[:, 0]).mean(), abs=1e-6)
    assert f["angular_velocity_tracking_error_radps"] == pytest.approx(
        np.abs(cmd[:, 1] - tw[:, 1]).mean(), abs=1e-6)
    assert f["oscillations"] == count_oscillations(cmd[:, 1])
    assert f["replans"] == log.replans
    assert f["plan_messages"] == len(log.global_plans)
    # the simulator's base answers 0.1 s late (docs/benchmark_definition.md), seen through 10 Hz odometry
    assert f["command_latency_s"] == pytest.approx(0.1, abs=0.05 + 0.005)
    # wheel odometry against the true distance: slip noise of a few percent
    assert f["distance_m"] == pytest.approx(log.distance, rel=0.05)
