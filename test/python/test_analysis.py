"""The analysis against runs whose figures are known by construction (analysis.synthetic): a
robot driving a known lateral offset from the plan, with a known command latency, stops,
oscillations, goals and re-plans, recorded in odom with the plan in map."""
import json

import numpy as np
import pytest

from orchard_plugins.analysis import AnalysisOptions, analyze_bag, write_report
from orchard_plugins.analysis.synthetic import make_synthetic_run, write_synthetic_bag
from orchard_plugins.cli import main as cli_main


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    run = make_synthetic_run(120.0, replan_times=(10.0, 40.0))
    path = tmp_path_factory.mktemp("syn") / "run.bag"
    write_synthetic_bag(path, run, scan_rate=8.0, amcl_rate=5.0)
    return run, path, analyze_bag(path, AnalysisOptions(progress=False))


def latency_tolerance(opt=AnalysisOptions()):
    # half an odometry period (twist steps fall between samples) plus the lag grid
    return 0.5 / 50.0 + opt.latency_step


def test_tracking_error_equals_the_offset(synthetic):
    run, _, res = synthetic
    f, truth = res.figures, run.truth
    # plan polylines at 0.05 m spacing cut the 1 m turns by 0.3 mm: tolerance 1 mm
    assert f["mean_tracking_error_m"] == pytest.approx(truth["mean_tracking_error_m"], abs=1e-3)
    assert f["max_tracking_error_m"] == pytest.approx(truth["max_tracking_error_m"], abs=1e-3)
    assert f["p95_tracking_error_m"] == pytest.approx(truth["p95_tracking_error_m"], abs=1e-3)
    assert f["tracking_samples"] == 1201          # 120 s at 10 Hz, both ends
    # the robot is left of the plan: signed errors are the offset itself
    off = np.interp(res.series["track_t"], run.t_odom, run.offset)
    np.testing.assert_allclose(res.series["track_signed"], off, atol=1e-3)
    # distance-weighted: stops weigh nothing, the offset is the same everywhere
    assert f["distance_weighted_mean_tracking_error_m"] == pytest.approx(0.05, abs=2e-3)
    assert res.missing.keys() == {"min_clearance_m", "min_clearance_centre_m"}
    assert res.problems == []


def test_key_point_errors(synthetic):
    run, _, res = synthetic
    assert res.waypoints.shape == (20, 2)
    first_plan = run.plans[0][1]
    np.testing.assert_allclose(res.waypoints[0], first_plan[0, :2], atol=1e-9)
    np.testing.assert_allclose(res.waypoints[-1], first_plan[-1, :2], atol=1e-9)
    # truth: the offset where the reference passes the key point
    idx = [np.argmin(np.hypot(*(run.ref[:, :2] - wp).T)) for wp in res.waypoints]
    np.testing.assert_allclose(res.waypoint_errors, np.abs(run.offset[idx]), atol=3e-3)
    assert res.figures["mean_waypoint_error_m"] == pytest.approx(res.waypoint_errors.mean())


def test_velocity_tracking_and_latency(synthetic):
    run, _, res = synthetic
    f, truth = res.figures, run.truth
    assert f["command_latency_s"] == pytest.approx(truth["command_latency_s"],
                                                   abs=latency_tolerance())
    assert f["command_latency_correlation"] > 0.95
    assert f["linear_velocity_tracking_error_mps"] == pytest.approx(
        truth["linear_velocity_tracking_error_mps"], rel=0.02)
    assert f["angular_velocity_tracking_error_radps"] == pytest.approx(
        truth["angular_velocity_tracking_error_radps"], rel=0.02)
    # with the latency taken out, the base follows its commands exactly
    assert f["linear_velocity_tracking_error_latency_compensated_mps"] < \
        0.2 * f["linear_velocity_tracking_error_mps"]
    assert f["angular_velocity_tracking_error_latency_compensated_radps"] < \
        0.2 * f["angular_velocity_tracking_error_radps"]


def test_oscillations_stops_replans_distance(synthetic):
    run, _, res = synthetic
    f, truth = res.figures, run.truth
    assert f["oscillations"] == truth["oscillations"] == 15
    assert f["oscillations_per_10m"] == pytest.approx(truth["oscillations_per_10m"], rel=1e-3)
    assert f["stops"] == truth["stops"] == 2
    assert f["stopped_time_s"] == pytest.approx(2 * truth["stopped_time_per_stop_s"], abs=0.05)
    assert f["replans"] == truth["replans"] == 2
    assert f["goals"] == truth["goals"] == 4
    assert f["plan_messages"] == 6
    assert f["distance_m"] == pytest.approx(truth["distance_m"], rel=1e-3)
    assert f["duration_s"] == pytest.approx(truth["duration_s"], abs=1e-6)


@pytest.mark.parametrize("kw", [
    dict(offset=-0.12, offset_amplitude=0.0, latency=0.24),
    dict(offset=0.02, offset_amplitude=0.015, offset_period=7.0, latency=0.04),
])
def test_other_truths(tmp_path, kw):
    """Other offsets and latencies: the figures follow the truth, not fixed numbers."""
    run = make_synthetic_run(90.0, replan_times=(), **kw)
    p = tmp_path / "r.bag"
    write_synthetic_bag(p, run)
    res = analyze_bag(p, AnalysisOptions(progress=False))
    f = res.figures
    assert f["mean_tracking_error_m"] == pytest.approx(run.truth["mean_tracking_error_m"], abs=1e-3)
    assert f["max_tracking_error_m"] == pytest.approx(run.truth["max_tracking_error_m"], abs=1e-3)
    assert f["command_latency_s"] == pytest.approx(run.truth["command_latency_s"],
                                                   abs=latency_tolerance())
    assert np.sign(np.median(res.series["track_signed"])) == np.sign(kw["offset"])
    assert f["replans"] == 0 and f["goals"] == run.truth["goals"]


def test_pose_topic_gives_the_same_tracking(synthetic):
    run, path, res = synthetic
    amcl = analyze_bag(path, AnalysisOptions(pose_topic="amcl_pose", progress=False))
    assert amcl.inputs["topics"]["pose"] == "/amcl_pose"
    assert amcl.inputs["trajectory_frame"] == "map"
    # amcl_pose at 5 Hz, linearly interpolated: within a few mm of the odometry+tf result
    assert amcl.figures["mean_tracking_error_m"] == pytest.approx(
        res.figures["mean_tracking_error_m"], abs=3e-3)
    assert amcl.figures["command_latency_s"] == res.figures["command_latency_s"]


def test_report_folder(synthetic, tmp_path):
    _, path, res = synthetic
    written = write_report(res, tmp_path / "out")
    names = {p.name for p in written}
    assert {"summary.md", "figures.json", "fig8_velocity.png", "fig9_trajectory.png",
            "fig12_tracking_error.png"} <= names
    data = json.loads((tmp_path / "out" / "figures.json").read_text())
    for key in ("mean_tracking_error_m", "max_tracking_error_m", "p95_tracking_error_m",
                "linear_velocity_tracking_error_mps", "angular_velocity_tracking_error_radps",
                "command_latency_s", "oscillations_per_10m", "replans", "distance_m",
                "duration_s"):
        assert data[key] is not None, key
    assert data["min_clearance_m"] is None
    assert data["missing"]["min_clearance_m"] == "no map given (--map)"
    assert len(data["waypoint_errors_m"]) == 20
    text = (tmp_path / "out" / "summary.md").read_text()
    assert "mean tracking error" in text and "no map given" in text
    assert "![fig12_tracking_error.png]" in text
    import re
    rows = [ln for ln in text.splitlines() if ln.startswith("| ") and "`" in ln]
    assert len(rows) >= 20
    for ln in rows:     # three cells per figure row: escaped pipes do not split cells
        assert len(re.findall(r"(?<!\\)\|", ln)) == 4, ln


def test_cli(synthetic, tmp_path, capsys):
    _, path, res = synthetic
    out = tmp_path / "cli"
    rc = cli_main(["analyze", str(path), "--out", str(out), "--no-plots", "--no-progress",
                   "--waypoints", "0,0;3,0.05"])
    assert rc == 0
    assert not list(out.glob("*.png"))
    data = json.loads((out / "figures.json").read_text())
    assert data["mean_tracking_error_m"] == pytest.approx(res.figures["mean_tracking_error_m"])
    # key points given: the robot passes 0.05 m (+-3 mm) from (0, 0) and ~0 from (3, 0.05)
    assert data["waypoint_errors_m"][0] == pytest.approx(0.05, abs=3e-3)
    assert data["waypoint_errors_m"][1] < 0.01
    stdout = capsys.readouterr().out
    assert "mean_tracking_error_m" in stdout and "summary.md" in stdout
    # default output folder next to the bag
    assert cli_main(["analyze", str(path), "--no-plots", "--no-progress"]) == 0
    assert (path.parent / "run_analysis" / "summary.md").is_file()


def test_cli_waypoint_file_and_bad_values(synthetic, tmp_path, capsys):
    _, path, _ = synthetic
    wp = tmp_path / "wp.txt"
    wp.write_text("# x y\n0 0\n3, 0.05\n")
    assert cli_main(["analyze", str(path), "--out", str(tmp_path / "o"), "--no-plots",
                     "--no-progress", "--waypoints", str(wp)]) == 0
    assert len(json.loads((tmp_path / "o" / "figures.json").read_text())["waypoints_m"]) == 2
    with pytest.raises(SystemExit):
        cli_main(["analyze", str(path), "--waypoints", "a,b"])
    assert "waypoints must be" in capsys.readouterr().err
    assert cli_main(["analyze", str(path), "--sample-rate", "0", "--no-plots"]) == 2
    assert "--sample-rate must be" in capsys.readouterr().err  # the option, as typed


def test_ros2_bag(tmp_path):
    """A ROS 2 bag (rosbags' rosbag2 writer, Humble types) of the same kind of run."""
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore
    run = make_synthetic_run(70.0, offset_amplitude=0.0, replan_times=())
    store = get_typestore(Stores.ROS2_HUMBLE)
    T = store.types

    def header(t, frame):
        ns = int(round(t * 1e9))
        return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](
            sec=ns // 10**9, nanosec=ns % 10**9), frame_id=frame)

    def pose(x, y, yaw):
        return T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=float(np.sin(yaw / 2)),
                                                          w=float(np.cos(yaw / 2))))

    def twist(v, w):
        V3 = T["geometry_msgs/msg/Vector3"]
        return T["geometry_msgs/msg/Twist"](linear=V3(x=float(v), y=0.0, z=0.0),
                                            angular=V3(x=0.0, y=0.0, z=float(w)))

    d = tmp_path / "ros2run"
    with Writer(d, version=8) as w:
        c_odom = w.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=store)
        c_cmd = w.add_connection("/cmd_vel", "geometry_msgs/msg/Twist", typestore=store)
        c_plan = w.add_connection("/plan", "nav_msgs/msg/Path", typestore=store)
        c_tf = w.add_connection("/tf", "tf2_msgs/msg/TFMessage", typestore=store)
        msgs = []
        for i in range(0, len(run.t_odom), 2):
            t = run.t_odom[i]
            m = T["nav_msgs/msg/Odometry"](
                header=header(t, "odom"), child_frame_id="base_link",
                pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose(*run.pose_odom[i]),
                                                               covariance=np.zeros(36)),
                twist=T["geometry_msgs/msg/TwistWithCovariance"](
                    twist=twist(run.v_act[i], run.w_act[i]), covariance=np.zeros(36)))
            msgs.append((t, c_odom, m, "nav_msgs/msg/Odometry"))
            if i % 50 == 0:
                tr = T["geometry_msgs/msg/TransformStamped"](
                    header=header(t, "map"), child_frame_id="odom",
                    transform=T["geometry_msgs/msg/Transform"](
                        translation=T["geometry_msgs/msg/Vector3"](
                            x=run.map_T_odom[0], y=run.map_T_odom[1], z=0.0),
                        rotation=pose(0, 0, run.map_T_odom[2]).orientation))
                msgs.append((t, c_tf, T["tf2_msgs/msg/TFMessage"](transforms=[tr]),
                             "tf2_msgs/msg/TFMessage"))
        for t, v, wz in zip(run.t_cmd, run.v_cmd, run.w_cmd):
            msgs.append((t, c_cmd, twist(v, wz), "geometry_msgs/msg/Twist"))
        for t, poses in run.plans:
            ps = [T["geometry_msgs/msg/PoseStamped"](header=header(t, "map"), pose=pose(*p))
                  for p in poses]
            msgs.append((t, c_plan, T["nav_msgs/msg/Path"](header=header(t, "map"), poses=ps),
                         "nav_msgs/msg/Path"))
        for t, conn, m, typ in sorted(msgs, key=lambda x: x[0]):
            w.write(conn, int(round(t * 1e9)), store.serialize_cdr(m, typ))
    res = analyze_bag(d, AnalysisOptions(progress=False))
    assert res.inputs["topics"]["plan"] == "/plan"
    assert res.figures["mean_tracking_error_m"] == pytest.approx(0.05, abs=1e-3)
    # odometry at 25 Hz here: half of its period plus the lag grid
    assert res.figures["command_latency_s"] == pytest.approx(run.truth["command_latency_s"],
                                                             abs=0.5 / 25.0 + 0.005)
    assert res.figures["goals"] == run.truth["goals"]
