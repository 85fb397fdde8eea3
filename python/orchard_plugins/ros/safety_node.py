"""rospy node: the independent safety layer between move_base and the base.

Subscribes ``scan`` (sensor_msgs/LaserScan, the raw lidar), ``cmd_vel_in`` (geometry_msgs/Twist:
move_base's output, remapped) and ``odom`` (nav_msgs/Odometry, the current twist for the
rollout; without it the last command sent stands in). Publishes ``cmd_vel`` (geometry_msgs/Twist)
and ``~state`` (std_msgs/String, "clear", "slow: <reason>" or "stop: <reason>").

Every command that comes in is filtered at once (:mod:`orchard_plugins.safety_layer`, the C++
core's stop and slow-down zones on the raw scan), and the last one again at ``~rate`` with the
newest scan. A scan older than ``~scan_timeout`` or a command older than ``~cmd_timeout`` gives
zero, published at ``~rate``, so the wheels are never left turning on a stale command. Until
the laser's pose in ``~base_frame`` is known (``~laser_pose``, else TF) every command is a stop.

Private parameters (defaults): ~footprint (costmap_2d's format: "[[0.30, 0.25], [0.30, -0.25],
[-0.30, -0.25], [-0.30, 0.25]]"), ~robot_radius (0: use ~footprint), ~stop_margin (0.05 m),
~slow_margin (0.10 m), ~slow_min_scale (0.3), ~horizon (1.0 s), ~latency (0.1 s), ~accel_v
(0.5 m/s^2), ~accel_w (1.5 rad/s^2), ~brake_decel (1.0 m/s^2), ~sim_dt (0.02 s), ~scan_timeout
(0.5 s), ~max_invalid_fraction (0.25), ~bisection_steps (10), ~cmd_timeout (0.5 s), ~odom_timeout
(0.5 s), ~rate (20 Hz), ~base_frame (base_link), ~laser_pose ([]: from TF; else [x, y, yaw] of
the laser in ~base_frame), ~footprint_param ("": use ~footprint; else the name of a costmap's
footprint parameter, e.g. /move_base/local_costmap/footprint, read at start with the
robot_radius beside it, so the layer's outline is the planner's).
"""
import math
import sys
import threading

from ..safety_layer import SAFETY_PARAM_NAMES, SafetyLayer, SafetyLayerParams

DEFAULT_FOOTPRINT = [[0.30, 0.25], [0.30, -0.25], [-0.30, -0.25], [-0.30, 0.25]]
#: The node's own parameters besides the layer's (SAFETY_PARAM_NAMES) and their defaults.
NODE_DEFAULTS = {"cmd_timeout": 0.5, "odom_timeout": 0.5, "rate": 20.0, "base_frame": "base_link",
                 "laser_pose": [], "footprint": DEFAULT_FOOTPRINT, "robot_radius": 0.0,
                 "footprint_param": ""}


class SafetyNodeLogic:
    """The node without ROS: messages in (plain values and times), the command to send out.
    Thread-safe (rospy runs each subscriber in its own thread)."""

    def __init__(self, layer: SafetyLayer, cmd_timeout=0.5, odom_timeout=0.5):
        for n, v in (("cmd_timeout", cmd_timeout), ("odom_timeout", odom_timeout)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"~{n} must be a number > 0, got {v!r}")
        self.layer = layer
        self.cmd_timeout, self.odom_timeout = float(cmd_timeout), float(odom_timeout)
        self._lock = threading.Lock()
        self._cmd = None            # (v, w, receive time)
        self._odom = None           # (v, w, receive time)
        self._sent = (0.0, 0.0)     # the last command sent: the twist when odometry is missing
        self.last = None            # (v, w, state, reason) of the last output

    def on_scan(self, ranges, angle_min, angle_increment, range_min, range_max, mount, stamp):
        """Returns '' or why the scan is unusable (then every command is a stop)."""
        with self._lock:
            if mount is None:
                return self.layer.invalidate("no laser pose in the base frame")
            return self.layer.set_scan(ranges, angle_min, angle_increment, range_min, range_max, mount, stamp)

    def on_odom(self, v, w, now):
        with self._lock:
            self._odom = (float(v), float(w), float(now))

    def on_cmd(self, v, w, now):
        """A planner command arrives: the filtered command to publish now."""
        with self._lock:
            self._cmd = (v, w, float(now))
            return self._output(now)

    def tick(self, now):
        """The periodic re-check: the last command with the newest scan, or zero when stale."""
        with self._lock:
            return self._output(now)

    def _output(self, now):
        if self._cmd is None:
            out = (0.0, 0.0, "stop", "no command")
        elif now - self._cmd[2] > self.cmd_timeout:
            out = (0.0, 0.0, "stop", "command stale: %.3f s old (cmd_timeout %.3f s)"
                   % (now - self._cmd[2], self.cmd_timeout))
        else:
            if self._odom is not None and now - self._odom[2] <= self.odom_timeout:
                vel = self._odom[:2]
            else:
                vel = self._sent
            r = self.layer.filter(self._cmd[0], self._cmd[1], vel, now)
            out = (r.v, r.w, r.state, r.reason)
        self._sent = out[:2]
        self.last = out
        return out


def read_params(rospy):
    """(SafetyLayer, node parameters) from the private parameters; a bad value is a ValueError
    or TypeError with one line naming it."""
    defaults = SafetyLayerParams()
    layer_params = {}
    for n in SAFETY_PARAM_NAMES:
        d = getattr(defaults, n)
        v = rospy.get_param("~" + n, d)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"~{n} must be a number, got {v!r}")
        layer_params[n] = type(d)(v)
    node = {n: rospy.get_param("~" + n, d) for n, d in NODE_DEFAULTS.items()}
    src = str(node["footprint_param"] or "")
    if src and rospy.has_param(src):   # the costmap's own footprint (and robot_radius beside it)
        node["footprint"] = rospy.get_param(src)
        node["robot_radius"] = rospy.get_param(src.rsplit("/", 1)[0] + "/robot_radius", 0.0) if "/" in src else 0.0
    for n in ("cmd_timeout", "odom_timeout", "rate", "robot_radius"):
        v = node[n]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"~{n} must be a number, got {v!r}")
    if not node["rate"] > 0:
        raise ValueError(f"~rate must be > 0, got {node['rate']!r}")
    pose = node["laser_pose"]
    if isinstance(pose, str):
        import yaml
        pose = yaml.safe_load(pose) if pose.strip() else []
    if pose not in (None, []):
        try:
            pose = tuple(float(x) for x in pose)
        except (TypeError, ValueError):
            pose = ()
        if len(pose) != 3 or not all(math.isfinite(x) for x in pose):
            raise ValueError(f"~laser_pose must be [] or [x, y, yaw], got {node['laser_pose']!r}")
    node["laser_pose"] = pose or None
    layer = SafetyLayer(footprint=node["footprint"], robot_radius=node["robot_radius"], **layer_params)
    return layer, node


def main(argv=None):
    import rospy
    from geometry_msgs.msg import Twist
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import LaserScan
    from std_msgs.msg import String

    rospy.myargv(argv if argv is not None else sys.argv)
    rospy.init_node("orchard_safety")
    try:
        layer, p = read_params(rospy)
        logic = SafetyNodeLogic(layer, p["cmd_timeout"], p["odom_timeout"])
    except (TypeError, ValueError) as exc:
        rospy.logfatal("orchard_safety: bad parameter: %s", exc)
        return 1
    pub = rospy.Publisher("cmd_vel", Twist, queue_size=5)
    state_pub = rospy.Publisher("~state", String, queue_size=5)
    mounts = {}
    tf_buffer = None
    if p["laser_pose"] is None:
        import tf2_ros
        tf_buffer = tf2_ros.Buffer()
        tf2_ros.TransformListener(tf_buffer)

    def laser_mount(frame):
        if p["laser_pose"] is not None:
            return p["laser_pose"]
        if frame not in mounts:
            try:
                t = tf_buffer.lookup_transform(p["base_frame"], frame, rospy.Time(0)).transform
            except Exception:  # not yet on /tf_static: stop until it is
                return None
            q = t.rotation
            yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
            mounts[frame] = (t.translation.x, t.translation.y, yaw)
        return mounts[frame]

    last_state = [None]

    def send(out):
        v, w, state, reason = out
        msg = Twist()
        msg.linear.x, msg.angular.z = v, w
        pub.publish(msg)
        text = state if not reason else "%s: %s" % (state, reason)
        state_pub.publish(String(data=text))
        if state != last_state[0]:
            (rospy.loginfo if state == "clear" else rospy.logwarn)("orchard_safety: %s", text)
            last_state[0] = state

    def on_scan(m):
        err = logic.on_scan(m.ranges, m.angle_min, m.angle_increment, m.range_min, m.range_max,
                            laser_mount(m.header.frame_id), m.header.stamp.to_sec())
        if err:
            rospy.logwarn_throttle(5.0, "orchard_safety: scan unusable: %s" % err)

    def on_cmd(m):
        send(logic.on_cmd(m.linear.x, m.angular.z, rospy.get_time()))

    def on_odom(m):
        logic.on_odom(m.twist.twist.linear.x, m.twist.twist.angular.z, rospy.get_time())

    rospy.Subscriber("scan", LaserScan, on_scan, queue_size=2)
    rospy.Subscriber("cmd_vel_in", Twist, on_cmd, queue_size=5)
    rospy.Subscriber("odom", Odometry, on_odom, queue_size=5)
    rospy.loginfo("orchard_safety: stop margin %.3f m, slow margin %.3f m, horizon %.2f s",
                  layer.params.stop_margin, layer.params.slow_margin, layer.params.horizon)
    rate = rospy.Rate(p["rate"])
    while not rospy.is_shutdown():
        send(logic.tick(rospy.get_time()))
        try:
            rate.sleep()
        except rospy.exceptions.ROSTimeMovedBackwardsException:
            continue   # a simulator restarted its clock: its new scans and commands come in
        except rospy.ROSInterruptException:
            break
    return 0


if __name__ == "__main__":
    sys.exit(main())
