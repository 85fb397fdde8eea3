"""The launch files parse, their arguments resolve (defaults and overrides), every file they
reference exists, and roslaunch's own check passes where all their packages are installed."""
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
LAUNCH = ROOT / "launch"
pytestmark = pytest.mark.ros


@pytest.fixture(autouse=True)
def ros_package_path(monkeypatch, tmp_path):
    paths = [str(ROOT)] + [p for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    if "/usr/share" not in paths:
        paths.append("/usr/share")
    monkeypatch.setenv("ROS_PACKAGE_PATH", os.pathsep.join(paths))
    monkeypatch.setenv("ROS_HOME", str(tmp_path))
    import rospkg
    rospkg.RosPack().list()  # fresh crawl with this path


def load(name, args=()):
    import roslaunch.config
    return roslaunch.config.load_config_default([(str(LAUNCH / name), list(args))], None)


def node_types(config):
    return {(n.package, n.type, n.name) for n in config.nodes}


def test_every_launch_file_is_covered():
    assert {p.name for p in LAUNCH.glob("*.launch")} == {
        "robot.launch", "drivers.launch", "move_base.launch", "sim.launch", "move_base_sim.launch",
        "cover.launch", "amcl_sim.launch"}


def test_robot_launch_brings_up_the_paper_stack():
    cfg = load("robot.launch")
    types = {(p, t) for p, t, _ in node_types(cfg)}
    assert types == {("map_server", "map_server"), ("amcl", "amcl"), ("move_base", "move_base"),
                     ("orchard_plugins", "stm32_base_node"), ("orchard_plugins", "rplidar_a1_node"),
                     ("tf2_ros", "static_transform_publisher"), ("orchard_plugins", "orchard_safety_node")}
    p = cfg.params
    assert p["/move_base/base_global_planner"].value == "orchard_plugins/ImprovedAStarPlanner"
    assert p["/move_base/base_local_planner"].value == "orchard_plugins/ImprovedDWAPlanner"
    assert p["/move_base/global_costmap/resolution"].value == 0.05
    assert p["/move_base/ImprovedAStarPlanner/r_safe"].value == 0.4
    assert p["/amcl/odom_model_type"].value == "diff-corrected"
    assert p["/stm32_base/port"].value == "/dev/ttyACM0"
    assert p["/rplidar/serial_port"].value == "/dev/ttyUSB0"
    map_server = next(n for n in cfg.nodes if n.type == "map_server")
    map_file = pathlib.Path(map_server.args)
    assert map_file.is_file() and (map_file.parent / "orchard_40x20.pgm").is_file()


def test_robot_launch_arguments_override():
    cfg = load("robot.launch", ["base_port:=/dev/ttyS5", "lidar_port:=/dev/ttyACM1",
                                "base_frame:=chassis", "with_drivers:=false",
                                "global_planner:=global_planner/GlobalPlanner",
                                "map_file:=/tmp/other.yaml"])
    p = cfg.params
    assert p["/move_base/base_global_planner"].value == "global_planner/GlobalPlanner"
    assert p["/move_base/global_costmap/robot_base_frame"].value == "chassis"
    assert p["/amcl/base_frame_id"].value == "chassis"
    assert "/stm32_base/port" not in p  # drivers off
    assert next(n for n in cfg.nodes if n.type == "map_server").args == "/tmp/other.yaml"


def test_drivers_launch_parameters_and_laser_transform():
    cfg = load("drivers.launch", ["base_port:=/dev/ttyS3", "laser_frame:=lidar", "laser_z:=0.4"])
    p = cfg.params
    assert p["/stm32_base/port"].value == "/dev/ttyS3"
    assert p["/stm32_base/track_width"].value == 0.42
    assert p["/rplidar/frame_id"].value == "lidar"
    tf = next(n for n in cfg.nodes if n.type == "static_transform_publisher")
    assert tf.args.split() == ["0.0", "0.0", "0.4", "0.0", "0", "0", "base_link", "lidar"]


def test_sim_launch_wires_the_nodes():
    cfg = load("sim.launch", ["real_time_factor:=3.0", "dwa_preset:=traditional"])
    assert {(p, t) for p, t, _ in node_types(cfg)} == {("orchard_plugins", "orchard_sim_node"),
                                                       ("orchard_plugins", "orchard_nav_node")}
    p = cfg.params
    assert p["/use_sim_time"].value is True
    assert p["/orchard_sim/real_time_factor"].value == 3.0
    assert p["/orchard_sim/world/trees_per_row"].value == 19
    assert p["/move_base/ImprovedDWAPlanner/preset"].value == "traditional"
    assert p["/move_base/local_costmap/inflation_layer/inflation_radius"].value == 0.55
    # the nav node's own parameters as it reads them (NavParams, move_base's names) are valid
    from orchard_plugins.ros.nav_core import NavParams
    names = NavParams.__dataclass_fields__
    nav = NavParams(**{k: p["/move_base/" + k].value for k in names if "/move_base/" + k in p})
    nav.validate()
    assert (nav.planner_frequency, nav.planner_patience, nav.max_planning_retries) == (0.0, 5.0, 3)
    assert nav.sensor_timeout == 1.0


def test_move_base_sim_equal_terms_arguments():
    """Both stacks get the same robot, limits and planning rate from the arguments; the failing
    stock configuration of docs/ros.md comes from arguments alone."""
    cfg = load("move_base_sim.launch")
    p = cfg.params
    assert p["/move_base/local_costmap/footprint"].value == [[0.3, 0.25], [0.3, -0.25], [-0.3, -0.25], [-0.3, 0.25]]
    assert p["/move_base/planner_frequency"].value == 0.0
    assert "/move_base/DWAPlannerROS/max_vel_x" not in p
    stock = ["global_planner:=global_planner/GlobalPlanner", "local_planner:=dwa_local_planner/DWAPlannerROS"]
    cfg = load("move_base_sim.launch", stock + ["footprint:=[]", "robot_radius:=0.46", "planner_frequency:=1.0",
                                                "max_vel_x:=0.4", "max_vel_theta:=0.8", "acc_lim_x:=0.5",
                                                "acc_lim_theta:=1.5"])
    p = cfg.params
    assert p["/move_base/base_local_planner"].value == "dwa_local_planner/DWAPlannerROS"
    for cm in ("global_costmap", "local_costmap"):
        assert p["/move_base/%s/footprint" % cm].value == "[]"  # costmap_2d: none, use robot_radius
        assert p["/move_base/%s/robot_radius" % cm].value == 0.46
    assert p["/move_base/planner_frequency"].value == 1.0
    for planner in ("ImprovedDWAPlanner", "DWAPlannerROS"):
        assert p["/move_base/%s/max_vel_x" % planner].value == 0.4
        assert p["/move_base/%s/max_vel_theta" % planner].value == 0.8
        assert p["/move_base/%s/acc_lim_x" % planner].value == 0.5
        assert p["/move_base/%s/acc_lim_theta" % planner].value == 1.5
    assert p["/move_base/DWAPlannerROS/max_vel_trans"].value == 0.4


def test_bad_argument_value_is_an_error():
    import roslaunch.core
    with pytest.raises((roslaunch.core.RLException, ValueError), match="maybe"):
        load("robot.launch", ["with_drivers:=maybe"])


@pytest.mark.parametrize("name", ["sim.launch"])
def test_roslaunch_check_passes(name):
    """roslaunch's own check (rlutil.check_roslaunch, as rostest's roslaunch_check): the file
    loads, its packages are found and declared, its node executables exist."""
    import roslaunch.rlutil
    assert roslaunch.rlutil.check_roslaunch(str(LAUNCH / name)) is None


def test_roslaunch_nodes_command_lists_the_nodes():
    out = subprocess.run([sys.executable, "-m", "roslaunch", "--nodes", str(LAUNCH / "sim.launch")],
                         capture_output=True, text=True, timeout=60, env=dict(os.environ))
    if out.returncode != 0 and "No module named roslaunch.__main__" in out.stderr:
        out = subprocess.run(["roslaunch", "--nodes", str(LAUNCH / "sim.launch")],
                             capture_output=True, text=True, timeout=60, env=dict(os.environ))
    assert out.returncode == 0, out.stderr
    assert set(out.stdout.split()) == {"/orchard_sim", "/move_base"}


def test_cover_launch_wires_the_cover_node():
    cfg = load("cover.launch", ["route_file:=/tmp/route.json", "goal_timeout:=120"])
    assert {(p, t) for p, t, _ in node_types(cfg)} == {("orchard_plugins", "orchard_cover_node")}
    p = cfg.params
    assert p["/orchard_cover_node/route_file"].value == "/tmp/route.json"
    assert p["/orchard_cover_node/goal_timeout"].value == 120
    assert p["/orchard_cover_node/action"].value == "move_base"


@pytest.mark.parametrize("name", ["robot.launch", "drivers.launch", "move_base.launch", "sim.launch",
                                  "move_base_sim.launch", "cover.launch", "amcl_sim.launch"])
def test_nodes_with_private_parameters_clear_them_first(name):
    """Every node that reads private parameters starts from the launch file's values only:
    roslaunch leaves a stopped launch's parameters on a running roscore, so a simulator started
    after another world would otherwise read that world's extra objects and headlands (a
    restarted bring-up, or the next end-to-end test on a shared roscore, did exactly that)."""
    args = ["route_file:=/tmp/route.json"] if name == "cover.launch" else []
    cfg = load(name, args)
    ours = [n for n in cfg.nodes if n.package in ("orchard_plugins", "move_base", "amcl")]
    assert ours
    cleared = {c.rstrip("/") for c in cfg.clear_params}
    for n in ours:
        assert "/" + n.name in cleared, f"{name}: node {n.name} does not clear its private parameters"
