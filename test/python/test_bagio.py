"""bagio: bags written here read back with the same numbers, carry the real ROS md5sums, open in
Debian's rosbag, and every bad input gets a clear error."""
import math
import os
from pathlib import Path

import numpy as np
import pytest

from orchard_plugins.bagio import BagError, BagReader, BagWriter, read_bag, ros1_typestore

PLAN = "/move_base/ImprovedAStarPlanner/plan"


def write_sample(path):
    with BagWriter(path) as bag:
        for i in range(50):
            t = 100.0 + 0.02 * i
            bag.odom(t, 0.01 * i, 0.5, 0.1, 0.5, 0.05 * (-1) ** i)
            if i % 5 == 0:
                bag.cmd_vel(t, 0.3, -0.2)
                bag.tf(t, [("map", "odom", 1.0, 2.0, 0.1), ("odom", "base_link", 0.01 * i, 0.5, 0.1)])
            if i % 6 == 0:
                ranges = np.full(360, 4.0, dtype=np.float32)
                ranges[::7] = np.inf
                bag.scan(t, -math.pi, 2 * math.pi / 360, ranges, 0.15, 12.0, scan_time=0.125,
                         time_increment=0.125 / 360)
        bag.tf_static(100.0, [("base_link", "laser", 0.1, 0.0, math.pi)])
        bag.path(100.0, PLAN, [[0, 0, 0], [1, 0, 0], [2, 1, 0.5]])
        bag.path(100.5, "/move_base/ImprovedDWAPlanner/local_plan", [[0, 0], [1, 1]], frame="odom")
        bag.markers(100.2, "/obstacles", [[1.0, 2.0, 0.2], [3.0, -1.0, 0.25]])
        bag.pose_with_cov(100.3, "/amcl_pose", 1.5, -0.5, 2.0, covariance=[0.01, 0.02, 0.003])
        bag.pose(100.0, "/move_base_simple/goal", 5.0, 0.0, -1.0)
        bag.bool_msg(100.1, "/orchard_cover_node/tool", True)
        bag.bool_msg(100.4, "/orchard_cover_node/tool", False)
    return bag


def test_round_trip_every_type(tmp_path):
    p = tmp_path / "run.bag"
    bag = write_sample(p)
    assert bag.counts["/odom"] == 50 and bag.counts["/cmd_vel"] == 10
    topics, data = read_bag(p)
    assert topics["/odom"] == ("nav_msgs/msg/Odometry", 50)
    assert topics["/tf"] == ("tf2_msgs/msg/TFMessage", 10)
    odom = data["/odom"]
    np.testing.assert_allclose(odom.t, 100.0 + 0.02 * np.arange(50), atol=1e-9)
    np.testing.assert_allclose(odom.stamp, odom.t, atol=1e-9)
    np.testing.assert_allclose(odom["x"], 0.01 * np.arange(50))
    np.testing.assert_allclose(odom["yaw"], 0.1, atol=1e-12)
    np.testing.assert_allclose(odom["w"], 0.05 * (-1.0) ** np.arange(50))
    assert odom.frame == "odom" and odom.child_frame == "base_link"
    cmd = data["/cmd_vel"]
    assert np.all(np.isnan(cmd.stamp))
    np.testing.assert_allclose(cmd["v"], 0.3)
    np.testing.assert_allclose(cmd["w"], -0.2)
    scan = data["/scan"]
    assert scan["ranges"].shape == (9, 360) and scan.frame == "laser"
    assert np.isinf(scan["ranges"][0, 0]) and scan["ranges"][0, 1] == pytest.approx(4.0)
    np.testing.assert_allclose(scan["scan_time"], 0.125)
    tf = data["/tf"]
    assert tf.items[0][0][:2] == ("map", "odom")
    assert tf.items[0][0][3:] == pytest.approx((1.0, 2.0, 0.1))
    assert data["/tf_static"].items[0][0][5] == pytest.approx(math.pi)
    plan = data[PLAN]
    assert plan.frame == "map"
    np.testing.assert_allclose(plan.items[0], [[0, 0, 0], [1, 0, 0], [2, 1, 0.5]], atol=1e-12)
    local = data["/move_base/ImprovedDWAPlanner/local_plan"]
    np.testing.assert_allclose(local.items[0][:, 2], [math.pi / 4, math.pi / 4])   # headings
    np.testing.assert_allclose(data["/obstacles"].items[0], [[1.0, 2.0, 0.2], [3.0, -1.0, 0.25]])
    amcl = data["/amcl_pose"]
    assert (amcl["x"][0], amcl["y"][0], amcl["yaw"][0]) == pytest.approx((1.5, -0.5, 2.0))
    assert data["/move_base_simple/goal"]["yaw"][0] == pytest.approx(-1.0)
    tool = data["/orchard_cover_node/tool"]
    assert tool.msgtype == "std_msgs/msg/Bool" and tool["data"].tolist() == [1.0, 0.0]


def test_read_subset_and_missing_topic(tmp_path):
    p = tmp_path / "run.bag"
    write_sample(p)
    with BagReader(p) as bag:
        got = bag.read(["/odom", "/nope"])
    assert set(got) == {"/odom"}


def _genmsg_md5(msgtype):
    genmsg = pytest.importorskip("genmsg")
    from genmsg import msg_loader
    search = {p: [f"/usr/share/{p}/msg"] for p in
              ("std_msgs", "geometry_msgs", "nav_msgs", "sensor_msgs", "visualization_msgs")}
    if not Path("/usr/share/nav_msgs/msg").is_dir():
        pytest.skip("Debian's ROS message definitions are not installed")
    ctx = genmsg.MsgContext.create_default()
    spec = msg_loader.load_msg_by_type(ctx, msgtype, search)
    msg_loader.load_depends(ctx, spec, search)
    return genmsg.compute_md5(ctx, spec)


@pytest.mark.parametrize("msgtype", ["nav_msgs/Odometry", "geometry_msgs/Twist",
                                     "sensor_msgs/LaserScan", "nav_msgs/Path",
                                     "visualization_msgs/MarkerArray",
                                     "geometry_msgs/PoseWithCovarianceStamped",
                                     "geometry_msgs/PoseStamped", "std_msgs/Bool"])
def test_md5_matches_ros_definitions(msgtype):
    """The md5sums in our connection headers equal those genmsg computes from the installed
    .msg files, so rviz/rosbag play accept the bag."""
    pkg, name = msgtype.split("/")
    _, md5 = ros1_typestore().generate_msgdef(f"{pkg}/msg/{name}")
    assert md5 == _genmsg_md5(msgtype)


def test_tfmessage_md5_matches_debian():
    tf2 = pytest.importorskip("tf2_msgs.msg")
    _, md5 = ros1_typestore().generate_msgdef("tf2_msgs/msg/TFMessage")
    assert md5 == tf2.TFMessage._md5sum


def test_debian_rosbag_reads_our_bag(tmp_path):
    rosbag = pytest.importorskip("rosbag")
    p = tmp_path / "run.bag"
    write_sample(p)
    with rosbag.Bag(str(p)) as bag:
        info = bag.get_type_and_topic_info()
        assert info.topics["/odom"].msg_type == "nav_msgs/Odometry"
        assert info.topics["/odom"].message_count == 50
        assert info.topics["/tf"].msg_type == "tf2_msgs/TFMessage"
        msgs = {}
        for topic, msg, t in bag.read_messages():
            msgs.setdefault(topic, (msg, t))
    odom, t = msgs["/odom"]
    assert t.to_sec() == pytest.approx(100.0) and odom.header.stamp.to_sec() == pytest.approx(100.0)
    assert odom.child_frame_id == "base_link" and odom.twist.twist.linear.x == pytest.approx(0.5)
    assert len(msgs[PLAN][0].poses) == 3
    assert msgs["/obstacles"][0].markers[1].type == 3   # CYLINDER
    assert msgs["/amcl_pose"][0].pose.covariance[35] == pytest.approx(0.003)


def test_latched_topics_are_marked(tmp_path):
    p = tmp_path / "l.bag"
    with BagWriter(p) as bag:
        bag.tf_static(1.0, [("base_link", "laser", 0, 0, 0)])
        bag.path(1.0, "/plan", [[0, 0, 0], [1, 0, 0]], latching=True)
        bag.odom(1.0, 0, 0, 0, 0, 0)
    from rosbags.rosbag1 import Reader
    with Reader(p) as r:
        latch = {c.topic: c.ext.latching for c in r.connections}
    assert latch == {"/tf_static": 1, "/plan": 1, "/odom": 0}


def test_compression_and_overwrite(tmp_path):
    p = tmp_path / "c.bag"
    with BagWriter(p, compression="bz2") as bag:
        bag.cmd_vel(1.0, 0.1, 0.2)
    with pytest.raises(BagError, match="exists already"):
        BagWriter(p)
    with BagWriter(p, overwrite=True, compression="lz4") as bag:
        bag.cmd_vel(2.0, 0.3, 0.4)
    _, data = read_bag(p)
    assert data["/cmd_vel"]["v"][0] == pytest.approx(0.3)
    with pytest.raises(ValueError, match="compression"):
        BagWriter(tmp_path / "d.bag", compression="zip")


def test_writer_bad_input(tmp_path):
    with BagWriter(tmp_path / "b.bag") as bag:
        with pytest.raises(ValueError, match="finite"):
            bag.odom(1.0, float("nan"), 0, 0, 0, 0)
        with pytest.raises(ValueError, match="bag time"):
            bag.cmd_vel(-1.0, 0, 0)
        with pytest.raises(ValueError, match="bag time"):
            bag.cmd_vel(float("inf"), 0, 0)
        with pytest.raises(ValueError, match="absolute"):
            bag.cmd_vel(1.0, 0, 0, topic="cmd_vel")
        with pytest.raises(ValueError, match=r"\(N, 3\)"):
            bag.path(1.0, "/plan", np.zeros((3, 4)))
        with pytest.raises(ValueError, match="NaN"):
            bag.path(1.0, "/plan", [[0, 0, 0], [np.nan, 0, 0]])
        with pytest.raises(ValueError, match="obstacles"):
            bag.markers(1.0, "/obs", [[0, 0]])
        with pytest.raises(ValueError, match="intensities"):
            bag.scan(1.0, 0, 0.1, [1, 2, 3], 0.1, 10, intensities=[1])
        with pytest.raises(ValueError, match="covariance"):
            bag.pose_with_cov(1.0, "/amcl_pose", 0, 0, 0, covariance=[1, 2])
        with pytest.raises(ValueError, match="at least one"):
            bag.tf(1.0, [])
        bag.cmd_vel(1.0, 0, 0)
        with pytest.raises(BagError, match="already carries"):
            bag.odom(1.0, 0, 0, 0, 0, 0, topic="/cmd_vel")
        bag.path(1.0, "/plan", np.zeros((0, 3)))      # an empty plan is a valid message
    with pytest.raises(BagError, match="not open"):
        bag.cmd_vel(2.0, 0, 0)
    _, data = read_bag(tmp_path / "b.bag")
    assert data["/plan"].items[0].shape == (0, 3)


def test_out_of_order_writes_read_sorted(tmp_path):
    p = tmp_path / "o.bag"
    with BagWriter(p) as bag:
        for t in (3.0, 1.0, 2.0):
            bag.cmd_vel(t, t, 0)
    _, data = read_bag(p)
    np.testing.assert_allclose(data["/cmd_vel"].t, [1, 2, 3])
    np.testing.assert_allclose(data["/cmd_vel"]["v"], [1, 2, 3])


def test_reader_bad_files(tmp_path):
    with pytest.raises(BagError, match="no such file"):
        BagReader(tmp_path / "missing.bag")
    empty = tmp_path / "empty.bag"
    empty.write_bytes(b"")
    with pytest.raises(BagError, match="empty file"):
        BagReader(empty)
    junk = tmp_path / "junk.bag"
    junk.write_bytes(os.urandom(5000))
    with pytest.raises(BagError, match="not a ROS 1 bag"):
        BagReader(junk)
    other = tmp_path / "notes.txt"
    other.write_text("hello")
    with pytest.raises(BagError, match="neither"):
        BagReader(other)
    folder = tmp_path / "folder"
    folder.mkdir()
    with pytest.raises(BagError, match="metadata.yaml"):
        BagReader(folder)
    # a real bag under another suffix
    good = tmp_path / "run.bag"
    write_sample(good)
    renamed = tmp_path / "run.dat"
    renamed.write_bytes(good.read_bytes())
    with pytest.raises(BagError, match="suffix"):
        BagReader(renamed)


def test_reader_truncated_and_corrupted(tmp_path):
    good = tmp_path / "run.bag"
    write_sample(good)
    raw = good.read_bytes()
    cut = tmp_path / "cut.bag"
    cut.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(BagError, match="cut.bag"):
        with BagReader(cut) as bag:
            bag.read()
    # garbage in the middle of the message data, index intact
    bad = bytearray(raw)
    mid = 4096 + 200
    bad[mid:mid + 3000] = os.urandom(3000)
    corrupt = tmp_path / "corrupt.bag"
    corrupt.write_bytes(bytes(bad))
    try:
        with BagReader(corrupt) as bag:
            bag.read()
    except BagError as err:
        assert "corrupt.bag" in str(err)


def test_empty_bag(tmp_path):
    p = tmp_path / "e.bag"
    with BagWriter(p):
        pass
    with BagReader(p) as bag:
        assert bag.topics == {}
        assert bag.message_count == 0
        assert bag.read() == {}


def test_ros2_bag(tmp_path):
    """ROS 2 bags are read through the same reader (rosbags' AnyReader)."""
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_HUMBLE)
    T = store.types
    d = tmp_path / "ros2bag"
    with Writer(d, version=8) as w:
        conn = w.add_connection("/cmd_vel", "geometry_msgs/msg/Twist", typestore=store)
        for i in range(3):
            V3 = T["geometry_msgs/msg/Vector3"]
            msg = T["geometry_msgs/msg/Twist"](linear=V3(x=0.1 * i, y=0.0, z=0.0),
                                               angular=V3(x=0.0, y=0.0, z=-0.1 * i))
            w.write(conn, int((5 + i) * 1e9), store.serialize_cdr(msg, "geometry_msgs/msg/Twist"))
    with BagReader(d) as bag:
        assert bag.is_ros2
        data = bag.read()
    np.testing.assert_allclose(data["/cmd_vel"]["v"], [0, 0.1, 0.2])
    np.testing.assert_allclose(data["/cmd_vel"].t, [5, 6, 7])
    db3 = next(d.glob("*.db3"))
    with BagReader(db3) as bag:      # the storage file names its bag directory
        assert "/cmd_vel" in bag.topics


def test_progress_bar_on_long_read(tmp_path, capsys):
    p = tmp_path / "long.bag"
    with BagWriter(p) as bag:
        for i in range(3000):
            bag.cmd_vel(1.0 + 0.001 * i, 0.1, 0.0)
    with BagReader(p) as bag:
        data = bag.read(progress=True, progress_min=1000)
    assert len(data["/cmd_vel"]) == 3000
    assert "reading long.bag" in capsys.readouterr().err


def _slow_read(path, topic):
    """Reference: rosbags' own deserialisation, message by message."""
    from rosbags.highlevel import AnyReader
    out = []
    with AnyReader([Path(path)], default_typestore=ros1_typestore()) as r:
        conns = [c for c in r.connections if c.topic == topic]
        for c, ns, raw in r.messages(connections=conns):
            out.append((ns, r.deserialize(raw, c.msgtype)))
    return out


@pytest.mark.parametrize("children", [("base_link",), ("base_link", "base_footprint")])
def test_bulk_odometry_decoding_matches_rosbags(tmp_path, children):
    """The numpy fast path (uniform layout) and its fallback (frame names of different
    lengths) give rosbags' values."""
    rng = np.random.default_rng(5)
    p = tmp_path / "o.bag"
    vals = rng.normal(size=(200, 5))
    with BagWriter(p) as bag:
        for i, (x, y, yaw, v, w) in enumerate(vals):
            bag.odom(10.0 + 0.02 * i, x, y, yaw, v, w, child=children[i % len(children)],
                     stamp=20.0 + 0.013 * i)
            bag.cmd_vel(10.0 + 0.02 * i, v, -w)
    _, data = read_bag(p)
    odom, cmd = data["/odom"], data["/cmd_vel"]
    ref = _slow_read(p, "/odom")
    np.testing.assert_allclose(odom.t, [ns * 1e-9 for ns, _ in ref])
    np.testing.assert_allclose(odom.stamp, [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
                                            for _, m in ref], atol=1e-9)
    np.testing.assert_allclose(odom["x"], [m.pose.pose.position.x for _, m in ref])
    np.testing.assert_allclose(odom["w"], [m.twist.twist.angular.z for _, m in ref])
    np.testing.assert_allclose(np.cos(odom["yaw"] - vals[:, 2]), 1.0, atol=1e-12)
    np.testing.assert_allclose(cmd["v"], vals[:, 3])
    np.testing.assert_allclose(cmd["w"], -vals[:, 4])
    assert odom.child_frame == "base_link"
    assert set(odom.frame_ids) == {"odom"}
