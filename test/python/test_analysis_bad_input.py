"""Bad recordings: each gets a message that names the problem, and the figures that are still
sound are computed (the rest are None with their reason)."""
import json
import os

import numpy as np
import pytest

from orchard_plugins.analysis import AnalysisOptions, analyze_bag
from orchard_plugins.analysis.mapio import MapError, load_map
from orchard_plugins.analysis.synthetic import PLAN_TOPIC, make_synthetic_run, write_synthetic_bag
from orchard_plugins.bagio import BagError, BagWriter, ros1_typestore
from orchard_plugins.cli import main as cli_main

OPT = AnalysisOptions(progress=False)


@pytest.fixture(scope="module")
def run():
    return make_synthetic_run(70.0, offset_amplitude=0.0, replan_times=())


def write_parts(path, run, *, odom=True, cmd=True, plan=True, tf=True, plan_frame="map",
                odom_stamp=None, duplicate_every=0):
    """The synthetic run with parts left out or damaged."""
    with BagWriter(path) as bag:
        if odom:
            for i, t in enumerate(run.t_odom):
                x, y, yaw = run.pose_odom[i]
                stamp = None if odom_stamp is None else odom_stamp(i, t)
                bag.odom(t, x, y, yaw, run.v_act[i], run.w_act[i], stamp=stamp)
                if duplicate_every and i % duplicate_every == 0:
                    bag.odom(t, x, y, yaw, run.v_act[i], run.w_act[i], stamp=stamp)
        if cmd:
            for t, v, w in zip(run.t_cmd, run.v_cmd, run.w_cmd):
                bag.cmd_vel(t, v, w)
        if plan:
            for t, poses in run.plans:
                bag.path(t, PLAN_TOPIC, poses, frame=plan_frame)
        if tf:
            for t in run.t_odom[::5]:
                bag.tf(t, [("map", "odom", *run.map_T_odom)])
    return path


def test_empty_bag(tmp_path, capsys):
    p = tmp_path / "empty.bag"
    with BagWriter(p):
        pass
    res = analyze_bag(p, OPT)
    assert all(v is None for v in res.figures.values())
    assert any("empty" in m for m in res.problems)
    assert "no odometry" in res.missing["distance_m"]
    rc = cli_main(["analyze", str(p), "--out", str(tmp_path / "o"), "--no-progress"])
    assert rc == 1
    data = json.loads((tmp_path / "o" / "figures.json").read_text())
    assert data["mean_tracking_error_m"] is None and data["problems"]
    assert "the bag is empty" in (tmp_path / "o" / "summary.md").read_text()


@pytest.mark.parametrize("content, match", [
    (b"", "empty file"),
    (b"#ROSBAG V2.0\n" + b"\x00" * 100, "cannot"),
    (None, "not a ROS 1 bag"),
])
def test_unreadable_bag(tmp_path, capsys, content, match):
    p = tmp_path / "bad.bag"
    p.write_bytes(os.urandom(4000) if content is None else content)
    with pytest.raises(BagError, match=match):
        analyze_bag(p, OPT)
    assert cli_main(["analyze", str(p), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "bad.bag" in err and not (tmp_path / "o").exists()


def test_missing_file(tmp_path, capsys):
    assert cli_main(["analyze", str(tmp_path / "nope.bag")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_no_commands_keeps_tracking(tmp_path, run):
    res = analyze_bag(write_parts(tmp_path / "r.bag", run, cmd=False), OPT)
    assert res.figures["mean_tracking_error_m"] == pytest.approx(0.05, abs=1e-3)
    for key in ("linear_velocity_tracking_error_mps", "command_latency_s",
                "oscillations_per_10m"):
        assert res.figures[key] is None
        assert "no commands" in res.missing[key] and "Twist" in res.missing[key]
    assert any("commands" in p for p in res.problems)


def test_no_plan_keeps_velocities(tmp_path, run):
    res = analyze_bag(write_parts(tmp_path / "r.bag", run, plan=False), OPT)
    assert res.figures["mean_tracking_error_m"] is None
    assert "no global plan" in res.missing["mean_tracking_error_m"]
    assert res.figures["replans"] is None
    assert res.figures["command_latency_s"] == pytest.approx(run.truth["command_latency_s"],
                                                             abs=0.02)
    assert res.figures["distance_m"] == pytest.approx(run.truth["distance_m"], rel=1e-3)


def test_plan_topic_asked_for_is_missing(tmp_path, run):
    p = write_parts(tmp_path / "r.bag", run)
    res = analyze_bag(p, AnalysisOptions(plan_topic="/my/plan", progress=False))
    assert "topic /my/plan is not in the bag" in res.missing["mean_tracking_error_m"]
    assert any("/my/plan" in m for m in res.problems)


def test_wrong_type_for_a_topic(tmp_path, run):
    p = write_parts(tmp_path / "r.bag", run)
    res = analyze_bag(p, AnalysisOptions(cmd_topic=PLAN_TOPIC, progress=False))
    assert any("nav_msgs/msg/Path, expected geometry_msgs/msg/Twist" in m for m in res.problems)
    assert res.figures["linear_velocity_tracking_error_mps"] is None


def test_odometry_on_another_topic_is_found(tmp_path, run):
    p = tmp_path / "r.bag"
    write_synthetic_bag(p, run, odom_topic="/wheel/odom")
    res = analyze_bag(p, OPT)
    assert res.inputs["topics"]["odometry"] == "/wheel/odom"
    assert any("/odom is not in the bag; using /wheel/odom" in m for m in res.problems)
    assert res.figures["mean_tracking_error_m"] == pytest.approx(0.05, abs=1e-3)


def test_no_odometry_at_all(tmp_path, run):
    res = analyze_bag(write_parts(tmp_path / "r.bag", run, odom=False), OPT)
    assert res.figures["mean_tracking_error_m"] is None
    assert "no trajectory" in res.missing["mean_tracking_error_m"]
    assert "Odometry" in res.missing["mean_tracking_error_m"]
    assert res.figures["replans"] == 0 and res.figures["goals"] == run.truth["goals"]
    assert res.figures["oscillations"] == run.truth["oscillations"]


def test_plan_in_another_frame_without_transform(tmp_path, run):
    res = analyze_bag(write_parts(tmp_path / "r.bag", run, tf=False), OPT)
    why = res.missing["mean_tracking_error_m"]
    assert "plan frame 'map'" in why and "trajectory frame 'odom'" in why and "/tf" in why
    assert any("plan frame 'map'" in m for m in res.problems)
    # still sound: velocities, oscillations, re-plans, distance
    assert res.figures["angular_velocity_tracking_error_radps"] is not None
    assert res.figures["replans"] == 0
    assert res.figures["distance_m"] == pytest.approx(run.truth["distance_m"], rel=1e-3)


def test_plan_frame_unknown_to_tf(tmp_path, run):
    res = analyze_bag(write_parts(tmp_path / "r.bag", run, plan_frame="world"), OPT)
    why = res.missing["mean_tracking_error_m"]
    assert "plan frame 'world'" in why and "map->odom" in why


def test_unsorted_header_stamps(tmp_path, run):
    # record times in order, header stamps of neighbours swapped (a driver's jitter)
    def stamp(i, t):
        return t + (0.02 if i % 10 == 0 else (-0.02 if i % 10 == 1 else 0.0))
    res = analyze_bag(write_parts(tmp_path / "r.bag", run, odom_stamp=stamp), OPT)
    assert any("/odom: timestamps not in order" in m for m in res.problems)
    assert res.figures["mean_tracking_error_m"] == pytest.approx(0.05, abs=1e-3)


def test_duplicate_timestamps(tmp_path, run):
    res = analyze_bag(write_parts(tmp_path / "r.bag", run, duplicate_every=7), OPT)
    dup = [m for m in res.problems if "duplicate" in m]
    assert dup and dup[0].startswith("/odom: ") and str(len(run.t_odom[::7])) in dup[0]
    assert res.figures["mean_tracking_error_m"] == pytest.approx(0.05, abs=1e-3)
    assert res.figures["command_latency_s"] == pytest.approx(run.truth["command_latency_s"],
                                                             abs=0.02)


def test_header_stamps_on_another_clock(tmp_path, run):
    p = tmp_path / "r.bag"
    write_synthetic_bag(p, run, odom_stamp_offset=3600.0)
    res = analyze_bag(p, OPT)
    assert res.inputs["time_base"] == "record"
    assert any("different clock" in m and "/odom" in m for m in res.problems)
    assert res.figures["mean_tracking_error_m"] == pytest.approx(0.05, abs=1e-3)
    assert res.figures["command_latency_s"] == pytest.approx(run.truth["command_latency_s"],
                                                             abs=0.02)


def test_zero_header_stamps(tmp_path, run):
    res = analyze_bag(write_parts(tmp_path / "r.bag", run, odom_stamp=lambda i, t: 0.0), OPT)
    assert any("/odom: header stamps are zero" in m for m in res.problems)
    assert res.figures["mean_tracking_error_m"] == pytest.approx(0.05, abs=1e-3)


def test_nan_messages_dropped(tmp_path, run):
    p = write_parts(tmp_path / "r.bag", run)
    # append NaN odometry written around the writer's guard (a broken driver)
    store = ros1_typestore()
    T = store.types
    p2 = tmp_path / "nan.bag"
    with BagWriter(p2) as bag:
        for i, t in enumerate(run.t_odom):
            x, y, yaw = run.pose_odom[i]
            if i % 100 == 50:
                x = float("nan")
            msg = T["nav_msgs/msg/Odometry"](
                header=T["std_msgs/msg/Header"](seq=i, stamp=T["builtin_interfaces/msg/Time"](
                    sec=int(t), nanosec=int(round((t % 1) * 1e9)) % 1_000_000_000),
                    frame_id="odom"), child_frame_id="base_link",
                pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=T["geometry_msgs/msg/Pose"](
                    position=T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
                    orientation=T["geometry_msgs/msg/Quaternion"](
                        x=0.0, y=0.0, z=np.sin(yaw / 2), w=np.cos(yaw / 2))),
                    covariance=np.zeros(36)),
                twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=T["geometry_msgs/msg/Twist"](
                    linear=T["geometry_msgs/msg/Vector3"](x=run.v_act[i], y=0.0, z=0.0),
                    angular=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=run.w_act[i])),
                    covariance=np.zeros(36)))
            bag.write("/odom", "nav_msgs/msg/Odometry", t, msg)
        for t, v, w in zip(run.t_cmd, run.v_cmd, run.w_cmd):
            bag.cmd_vel(t, v, w)
        for t, poses in run.plans:
            bag.path(t, PLAN_TOPIC, poses)
        bag.tf(run.t_odom[0], [("map", "odom", *run.map_T_odom)])
    res = analyze_bag(p2, AnalysisOptions(progress=False, tf_tolerance=1e6))
    n_bad = len(range(50, len(run.t_odom), 100))
    assert any(f"/odom: {n_bad} message(s) with NaN" in m for m in res.problems)
    assert res.figures["mean_tracking_error_m"] == pytest.approx(0.05, abs=1e-3)


def test_silent_odometry_gap(tmp_path, run):
    # odometry silent from 20 s to 30 s: those samples are skipped, not interpolated across
    keep = (run.t_odom - run.t_odom[0] < 20) | (run.t_odom - run.t_odom[0] > 30)
    p = tmp_path / "gap.bag"
    with BagWriter(p) as bag:
        for i in np.flatnonzero(keep):
            bag.odom(run.t_odom[i], *run.pose_odom[i], run.v_act[i], run.w_act[i])
        for t, poses in run.plans:
            bag.path(t, PLAN_TOPIC, poses)
        bag.tf_static(run.t_odom[0], [("map", "odom", *run.map_T_odom)])
    res = analyze_bag(p, OPT)
    assert any("gaps > 0.5 s of /odom" in m for m in res.problems)
    assert res.figures["tracking_samples"] == pytest.approx(701 - 99, abs=2)
    assert res.figures["max_tracking_error_m"] == pytest.approx(0.05, abs=1e-3)


def test_steady_commands_give_no_latency(tmp_path):
    p = tmp_path / "steady.bag"
    with BagWriter(p) as bag:
        for i in range(500):
            t = 1.0 + 0.02 * i
            bag.odom(t, 0.3 * 0.02 * i, 0.0, 0.0, 0.3, 0.0)
            if i % 5 == 0:
                bag.cmd_vel(t, 0.3, 0.0)
    res = analyze_bag(p, OPT)
    assert res.figures["command_latency_s"] is None
    assert "do not vary" in res.missing["command_latency_s"]
    assert res.figures["linear_velocity_tracking_error_mps"] == pytest.approx(0.0, abs=1e-9)
    assert res.figures["oscillations"] == 0


def test_empty_plans_only(tmp_path, run):
    p = tmp_path / "e.bag"
    with BagWriter(p) as bag:
        for i in range(0, len(run.t_odom), 5):
            bag.odom(run.t_odom[i], *run.pose_odom[i], run.v_act[i], run.w_act[i])
        bag.path(run.t_odom[0], PLAN_TOPIC, np.zeros((0, 3)), frame="odom")
    res = analyze_bag(p, OPT)
    assert "every global plan in the bag is empty" in res.missing["mean_tracking_error_m"]


def test_bad_options():
    for kw, match in [(dict(sample_rate=0), "sample_rate"), (dict(max_latency=-1), "max_latency"),
                      (dict(time_source="gps"), "time_source"),
                      (dict(footprint=(0.6, -1)), "footprint"),
                      (dict(waypoints=np.zeros((0, 2))), "waypoints"),
                      (dict(n_waypoints=0), "n_waypoints")]:
        with pytest.raises(ValueError, match=match):
            AnalysisOptions(**kw).validate()


# --- maps -----------------------------------------------------------------------------------
def write_map(folder, occupied_boxes, *, size=(400, 80), res=0.05, origin=(-2.0, -2.0, 0.0)):
    """A map_server PGM/YAML pair; boxes (x0, y0, x1, y1) [m] are occupied (black)."""
    from PIL import Image
    w, h = size
    img = np.full((h, w), 254, dtype=np.uint8)
    xs = origin[0] + (np.arange(w) + 0.5) * res
    ys = origin[1] + (np.arange(h) + 0.5) * res
    for x0, y0, x1, y1 in occupied_boxes:
        cols = (xs >= x0) & (xs <= x1)
        rows = (ys >= y0) & (ys <= y1)
        img[np.ix_(rows, cols)] = 0
    Image.fromarray(np.flipud(img)).save(folder / "map.pgm")
    (folder / "map.yaml").write_text(
        f"image: map.pgm\nresolution: {res}\norigin: [{origin[0]}, {origin[1]}, {origin[2]}]\n"
        "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return folder / "map.yaml"


def test_clearance_with_a_map(tmp_path):
    # 14 s straight along +x at y = 0.05 (before the first turn); a box 1.0 m left of the line
    run = make_synthetic_run(14.0, offset_amplitude=0.0, replan_times=())
    p = tmp_path / "r.bag"
    write_synthetic_bag(p, run)
    m = write_map(tmp_path, [(1.0, 1.0, 2.0, 1.5)])
    res = analyze_bag(p, AnalysisOptions(map_path=str(m), progress=False))
    f = res.figures
    assert f["min_clearance_centre_m"] == pytest.approx(1.0 - 0.05, abs=0.05)
    assert f["min_clearance_m"] == pytest.approx(1.0 - 0.05 - 0.25, abs=0.05)  # half width
    nofp = analyze_bag(p, AnalysisOptions(map_path=str(m), footprint=None, progress=False))
    assert nofp.figures["min_clearance_m"] == nofp.figures["min_clearance_centre_m"]
    rc = cli_main(["analyze", str(p), "--map", str(m), "--out", str(tmp_path / "o"),
                   "--no-progress"])
    assert rc == 0 and (tmp_path / "o" / "fig9_trajectory.png").is_file()


def test_map_without_obstacles_and_off_map(tmp_path):
    run = make_synthetic_run(14.0, offset_amplitude=0.0, replan_times=())
    p = tmp_path / "r.bag"
    write_synthetic_bag(p, run)
    m = write_map(tmp_path, [], size=(40, 40), origin=(50.0, 50.0, 0.0))
    res = analyze_bag(p, AnalysisOptions(map_path=str(m), progress=False))
    assert res.figures["min_clearance_m"] is None
    assert "off the map" in res.missing["min_clearance_centre_m"]


@pytest.mark.parametrize("text, match", [
    ("image: none.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", "not found"),
    ("resolution: 0.05\norigin: [0, 0, 0]\n", "lacks 'image'"),
    ("image: map.pgm\nresolution: -1\norigin: [0, 0, 0]\n", "resolution must be > 0"),
    ("image: map.pgm\nresolution: 0.05\norigin: [0, 0]\n", "origin must be"),
    ("image: [unclosed\n", "not valid YAML"),
])
def test_bad_map_files(tmp_path, capsys, text, match):
    (tmp_path / "map.pgm").write_bytes(b"P5\n2 2\n255\n\x00\x00\x00\x00")
    y = tmp_path / "bad.yaml"
    y.write_text(text)
    with pytest.raises(MapError, match=match):
        load_map(y)
    bag = tmp_path / "e.bag"
    with BagWriter(bag) as b:
        b.cmd_vel(1.0, 0.0, 0.0)
    assert cli_main(["analyze", str(bag), "--map", str(y)]) == 2
    assert match.split("'")[0].split(" ")[0] in capsys.readouterr().err


def test_garbage_map_image(tmp_path):
    (tmp_path / "map.pgm").write_bytes(os.urandom(300))
    y = tmp_path / "m.yaml"
    y.write_text("image: map.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    with pytest.raises(MapError, match="cannot read the map image"):
        load_map(y)


def test_map_loading_and_distance_field(tmp_path):
    """Occupied pixels, row order (image top = map top) and the core's distance field against
    scipy's exact EDT."""
    from scipy import ndimage
    m = load_map(write_map(tmp_path, [(0.0, 0.5, 0.3, 0.7)], size=(60, 40),
                           origin=(-1.0, -1.0, 0.0)))
    assert m.occupied.shape == (40, 60) and m.resolution == 0.05
    rows, cols = np.nonzero(m.occupied)
    ys = m.origin[1] + (rows + 0.5) * m.resolution
    xs = m.origin[0] + (cols + 0.5) * m.resolution
    assert ys.min() >= 0.5 and ys.max() <= 0.7 and xs.min() >= 0.0 and xs.max() <= 0.3
    ref = ndimage.distance_transform_edt(~m.occupied) * m.resolution
    np.testing.assert_allclose(m.distance, ref, atol=1e-5)
    c, inside = m.clearance(np.array([[0.15, 0.0], [100.0, 0.0]]))
    assert inside.tolist() == [True, False] and np.isnan(c[1])
    assert c[0] == pytest.approx(0.5 - 0.025, abs=0.05)


def test_no_transform_but_amcl_pose(tmp_path, run):
    """Odometry cannot be moved into the plan frame, but /amcl_pose is there: it becomes the
    trajectory, and the report says so."""
    p = tmp_path / "r.bag"
    write_synthetic_bag(p, run, with_tf=False, amcl_rate=10.0)
    res = analyze_bag(p, OPT)
    assert any("no transform" in m and "using /amcl_pose" in m for m in res.problems)
    assert res.inputs["trajectory_frame"] == "map" and res.inputs["topics"]["pose"] == "/amcl_pose"
    assert res.figures["mean_tracking_error_m"] == pytest.approx(0.05, abs=2e-3)
