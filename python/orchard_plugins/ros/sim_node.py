"""The orchard simulator as a ROS node (``orchard_sim_node``): a stand-in for the robot, its
drivers and its localisation.

Publishes ``/clock`` (sim time: run the other nodes with ``/use_sim_time`` true), ``scan``
(sensor_msgs/LaserScan, RPLIDAR A1 model), ``odom`` (nav_msgs/Odometry, wheel odometry),
``/tf`` (odom -> base_link, and map -> odom as the localisation stand-in: true pose plus the
simulated AMCL-like error), ``/tf_static`` (base_link -> laser), the latched ``map``
(nav_msgs/OccupancyGrid of the trunks and known objects), ``~ground_truth`` (nav_msgs/Odometry,
true pose in map), ``~collisions`` (std_msgs/UInt32, latched, footprint contacts so far) and
``~min_clearance`` (std_msgs/Float64MultiArray ``[trunk, object]``: the true footprint's least
distance so far to a trunk and to any other object, inf before there is any).
Subscribes ``cmd_vel`` (geometry_msgs/Twist; a command older than ``~cmd_timeout`` stops the
robot) and ``~mute`` (std_msgs/String: comma-separated sensors to silence, "scan", "odom";
"" restores them) for failure tests.

The physics, lidar, robot and world models are the simulator's (``orchard_plugins.sim``), and
so is the physics step (``orchard_plugins.sim.physics``, the one an episode advances); this
module only steps it in (scaled) real time and converts to and from messages. Parameters and
their defaults: ``DEFAULTS`` (docs/ros.md).
"""
from __future__ import annotations

import math
import sys
import threading
import time
from typing import Optional

import numpy as np

from ..se2 import compose_inverse, quaternion_from_yaw
from ..sim.lidar import Lidar, LidarSpec
from ..sim.obstacles import draw_obstacles
from ..sim.physics import Physics
from ..sim.robot import Robot, RobotSpec
from ..sim.world import OrchardSpec, OrchardWorld

__all__ = ["DEFAULTS", "SimCore", "SimNode", "main"]

#: Private parameters of the node and their defaults (units in docs/ros.md).
DEFAULTS = {
    "world": {},             # OrchardSpec fields (orchard_plugins.sim.world)
    "robot": {},             # RobotSpec fields
    "lidar": {},             # LidarSpec fields
    "obstacles": [],         # ObstacleSpec dicts (moving / parked obstacles)
    "start": None,           # [x, y, yaw] [m, m, rad]; None: headland before alley 0
    "seed": 0,               # random streams of world, obstacles, lidar and robot noise
    "noise": True,           # false: no slip, no localisation error, no range noise or dropouts
    "physics_rate": 50.0,    # [Hz] integration and collision checks
    "odom_rate": 20.0,       # [Hz] odom and tf
    "real_time_factor": 1.0,  # sim seconds per wall second
    "cmd_timeout": 0.5,      # [s] sim time without cmd_vel before the robot is stopped
    "map_frame": "map",
    "odom_frame": "odom",
    "base_frame": "base_link",
    "laser_frame": "laser",
    "publish_map_odom": True,  # map -> odom from the simulated localisation
    "start_time": 1.0,       # [s] sim time of the first step (0 means "latest" to tf)
}


#: [s] pose history kept (or two lidar revolutions, if longer): the node runs for ever, the
#: ray casting looks back one revolution
_HISTORY_S = 4.0


class SimCore:
    """The simulation state without ROS: step() advances one physics step (``sim.physics``:
    obstacles, robot, lidar, collision checks) and the localisation, and returns the scan
    (``orchard_plugins.sim.lidar.Scan``) completed in it or None."""

    def __init__(self, params: dict):
        p = dict(DEFAULTS)
        p.update(params or {})
        self.p = p
        ss = np.random.SeedSequence(int(p["seed"]))
        rw, ro, rl, rr = (np.random.default_rng(s) for s in ss.spawn(4))
        self.world = OrchardWorld(OrchardSpec.from_dict(dict(p["world"] or {})), rw)
        robot = dict(p["robot"] or {})
        lidar = dict(p["lidar"] or {})
        if not p["noise"]:
            robot.update(slip_sigma=0.0, loc_sigma_xy=0.0, loc_sigma_yaw=0.0)
            lidar.update(noise_fraction=0.0, noise_min=0.0, dropout=0.0)
        self.robot_spec = RobotSpec.from_dict(robot)
        self.lidar = Lidar(LidarSpec.from_dict(lidar), rl)
        start = p["start"]
        if start is None:
            start = (0.5 * self.world.spec.headland_x, self.world.alley_y(0), 0.0)
        start = tuple(float(v) for v in start)
        if len(start) != 3 or not all(math.isfinite(v) for v in start):
            raise ValueError(f"~start must be three finite numbers [x, y, yaw], got {p['start']!r}")
        self.robot = Robot(self.robot_spec, start, rr)
        self.obstacles = draw_obstacles(list(p["obstacles"] or []), self.world, ro)
        for n in ("physics_rate", "odom_rate", "real_time_factor", "cmd_timeout"):
            v = float(p[n])
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"~{n} must be finite and > 0, got {p[n]!r}")
        if self.lidar.spec.rate_hz > float(p["physics_rate"]):
            # step() hands over one revolution at most: it cannot complete two in one step
            raise ValueError(f"~lidar rate_hz ({self.lidar.spec.rate_hz!r}) must not exceed "
                             f"~physics_rate ({p['physics_rate']!r})")
        self.dt = 1.0 / float(p["physics_rate"])
        self.t = float(p["start_time"])
        self.physics = Physics(self.world, self.robot, self.obstacles, self.lidar, self.dt, t0=self.t,
                               window_s=max(_HISTORY_S, 2.0 * self.lidar.spec.period))
        self.collisions = 0
        self.in_contact = False
        self.min_clearance = math.inf         # [m] footprint to anything, so far
        self.min_trunk_clearance = math.inf   # [m] footprint to a trunk, so far
        self.min_object_clearance = math.inf  # [m] footprint to any other object, so far
        self.estimate = self.robot.estimate()

    def command(self, v: float, w: float, brake: bool = False):
        self.robot.command(self.t, v, w, brake)

    def step(self):
        """One physics step, then the localisation (every step here: the map -> odom TF is
        published at the odom rate; an episode localises once per control cycle instead).
        Returns the Scan completed during the step, or None."""
        ph = self.physics.step(self.t)
        self.t = float(ph.times[-1])
        self.estimate = self.robot.localize(self.dt)
        trunk, other = float(ph.trunk_clearance[0]), float(ph.other_clearance[0])
        self.min_trunk_clearance = min(self.min_trunk_clearance, trunk)
        self.min_object_clearance = min(self.min_object_clearance, other)
        self.min_clearance = min(self.min_clearance, trunk, other)
        contact = ph.first_contact() is not None
        if contact and not self.in_contact:   # a contact counts once, however long it lasts
            self.collisions += 1
        self.in_contact = contact
        return ph.scans[0] if ph.scans else None

    def map_to_odom(self):
        """map -> odom such that map -> odom -> base_link is the estimated pose."""
        return compose_inverse(tuple(self.estimate), tuple(self.robot.odom))


class SimNode:
    """SimCore on ROS: publishers, the cmd_vel watchdog and the (scaled) real-time loop."""

    def __init__(self, params: dict):
        import rospy
        import tf2_ros
        from geometry_msgs.msg import Twist
        from nav_msgs.msg import OccupancyGrid, Odometry
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import LaserScan
        from std_msgs.msg import Float64MultiArray, String, UInt32

        self.rospy = rospy
        self.core = SimCore(params)
        self.p = self.core.p
        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        self.scan_pub = rospy.Publisher("scan", LaserScan, queue_size=5)
        self.odom_pub = rospy.Publisher("odom", Odometry, queue_size=10)
        self.truth_pub = rospy.Publisher("~ground_truth", Odometry, queue_size=10)
        self.map_pub = rospy.Publisher("map", OccupancyGrid, queue_size=1, latch=True)
        self.collision_pub = rospy.Publisher("~collisions", UInt32, queue_size=1, latch=True)
        # True minimum clearances so far (footprint rectangle to trunks / to any other object,
        # parked or moving), std_msgs/Float64MultiArray [trunk, object] at the odom rate.
        self.clearance_pub = rospy.Publisher("~min_clearance", Float64MultiArray, queue_size=1)
        self.tf = tf2_ros.TransformBroadcaster()
        self.tf_static = tf2_ros.StaticTransformBroadcaster()
        self._lock = threading.Lock()
        self._cmd: Optional[tuple] = None  # (v, w) received, not yet applied
        self._last_cmd_t = -math.inf       # [s] sim time of the last cmd_vel
        self._stopped = True
        self.muted = set()
        self._published_collisions = -1
        rospy.Subscriber("cmd_vel", Twist, self._on_cmd, queue_size=5)
        rospy.Subscriber("~mute", String, self._on_mute, queue_size=5)
        self._publish_map()
        self._publish_static_tf()

    # ------------------------------------------------------------------ inputs
    def _on_cmd(self, msg):
        with self._lock:
            self._cmd = (float(msg.linear.x), float(msg.angular.z))

    def _on_mute(self, msg):
        names = {s.strip() for s in msg.data.split(",") if s.strip()}
        unknown = names - {"scan", "odom"}
        if unknown:
            self.rospy.logwarn("orchard_sim: ~mute: unknown sensor(s) %s (scan, odom)", sorted(unknown))
        with self._lock:
            self.muted = names & {"scan", "odom"}
        self.rospy.loginfo("orchard_sim: muted sensors: %s", sorted(self.muted) or "none")

    # ------------------------------------------------------------------ outputs
    def _stamp(self, t):
        return self.rospy.Time.from_sec(t)

    def _publish_map(self):
        from nav_msgs.msg import OccupancyGrid
        occ = self.core.world.occupancy()
        m = OccupancyGrid()
        m.header.frame_id = self.p["map_frame"]
        m.header.stamp = self._stamp(self.core.t)
        m.info.map_load_time = m.header.stamp
        m.info.resolution = float(self.core.world.resolution)
        m.info.height, m.info.width = occ.shape
        m.info.origin.orientation.w = 1.0
        m.data = np.where(occ, 100, 0).astype(np.int8).ravel().tolist()
        self.map_pub.publish(m)

    def _transform(self, parent, child, t, pose):
        from geometry_msgs.msg import TransformStamped
        ts = TransformStamped()
        ts.header.frame_id = parent
        ts.header.stamp = self._stamp(t)
        ts.child_frame_id = child
        ts.transform.translation.x, ts.transform.translation.y = float(pose[0]), float(pose[1])
        q = quaternion_from_yaw(float(pose[2]))
        (ts.transform.rotation.x, ts.transform.rotation.y, ts.transform.rotation.z,
         ts.transform.rotation.w) = q
        return ts

    def _publish_static_tf(self):
        s = self.core.lidar.spec
        self.tf_static.sendTransform(self._transform(self.p["base_frame"], self.p["laser_frame"],
                                                     self.core.t, (s.mount_x, s.mount_y, s.mount_yaw)))

    def _odometry(self, frame, pose, v, w, t):
        from nav_msgs.msg import Odometry
        o = Odometry()
        o.header.frame_id = frame
        o.header.stamp = self._stamp(t)
        o.child_frame_id = self.p["base_frame"]
        o.pose.pose.position.x, o.pose.pose.position.y = float(pose[0]), float(pose[1])
        q = quaternion_from_yaw(float(pose[2]))
        (o.pose.pose.orientation.x, o.pose.pose.orientation.y, o.pose.pose.orientation.z,
         o.pose.pose.orientation.w) = q
        o.twist.twist.linear.x = float(v)
        o.twist.twist.angular.z = float(w)
        return o

    def _publish_state(self, muted):
        c, t = self.core, self.core.t
        r = c.robot
        if "odom" not in muted:
            self.odom_pub.publish(self._odometry(self.p["odom_frame"], r.odom, r.enc_v, r.enc_w, t))
            tfs = [self._transform(self.p["odom_frame"], self.p["base_frame"], t, r.odom)]
            if self.p["publish_map_odom"]:
                tfs.append(self._transform(self.p["map_frame"], self.p["odom_frame"], t, c.map_to_odom()))
            self.tf.sendTransform(tfs)
        self.truth_pub.publish(self._odometry(self.p["map_frame"], r.pose, r.true_v, r.true_w, t))
        from std_msgs.msg import Float64MultiArray
        self.clearance_pub.publish(Float64MultiArray(data=[c.min_trunk_clearance, c.min_object_clearance]))
        if c.collisions != self._published_collisions:
            from std_msgs.msg import UInt32
            self.collision_pub.publish(UInt32(c.collisions))
            if c.collisions > 0:
                self.rospy.logwarn("orchard_sim: collision %d at (%.2f, %.2f)", c.collisions,
                                   r.pose[0], r.pose[1])
            self._published_collisions = c.collisions

    def _publish_scan(self, scan):
        from sensor_msgs.msg import LaserScan
        m = LaserScan()
        m.header.frame_id = self.p["laser_frame"]
        m.header.stamp = self._stamp(scan.stamp)
        m.angle_min = float(scan.angle_min)
        m.angle_increment = float(scan.angle_increment)
        m.angle_max = float(scan.angle_min + (len(scan.ranges) - 1) * scan.angle_increment)
        m.time_increment = float(scan.time_increment)
        m.scan_time = float(scan.scan_time)
        m.range_min = float(scan.range_min)
        m.range_max = float(scan.range_max)
        m.ranges = np.asarray(scan.ranges, dtype=np.float32).tolist()
        self.scan_pub.publish(m)

    # ------------------------------------------------------------------ loop
    def _apply_command(self):
        c = self.core
        with self._lock:
            cmd, self._cmd = self._cmd, None
        if cmd is not None:
            c.command(cmd[0], cmd[1])
            self._last_cmd_t = c.t
            self._stopped = False
        elif not self._stopped and c.t - self._last_cmd_t > float(self.p["cmd_timeout"]):
            c.command(0.0, 0.0, brake=True)
            self._stopped = True
            self.rospy.logwarn("orchard_sim: no cmd_vel for %.2f s: stopping", float(self.p["cmd_timeout"]))

    def spin(self, max_steps: Optional[int] = None):
        from rosgraph_msgs.msg import Clock
        c = self.core
        rtf = float(self.p["real_time_factor"])
        odom_every = max(1, int(round(float(self.p["physics_rate"]) / float(self.p["odom_rate"]))))
        wall0, t0 = time.monotonic(), c.t
        steps = 0
        self.clock_pub.publish(Clock(clock=self._stamp(c.t)))
        self._publish_state(set())
        while not self.rospy.is_shutdown() and (max_steps is None or steps < max_steps):
            self._apply_command()
            scan = c.step()
            steps += 1
            self.clock_pub.publish(Clock(clock=self._stamp(c.t)))
            with self._lock:
                muted = set(self.muted)
            if steps % odom_every == 0:
                self._publish_state(muted)
            if scan is not None and "scan" not in muted:
                self._publish_scan(scan)
            lag = wall0 + (c.t - t0) / rtf - time.monotonic()
            if lag > 0:
                time.sleep(lag)


def _read_params():
    import rospy
    p = {}
    for k, v in DEFAULTS.items():
        p[k] = rospy.get_param("~" + k, v)
    return p


def main(argv=None):
    import rospy
    argv = sys.argv if argv is None else argv
    rospy.init_node("orchard_sim", argv=argv)
    try:
        node = SimNode(_read_params())
    except (ValueError, TypeError) as e:
        rospy.logfatal("orchard_sim: bad parameters: %s", e)
        return 2
    rospy.loginfo("orchard_sim: %s, robot at (%.2f, %.2f), %.1fx real time",
                  node.core.world.summary(), node.core.robot.pose[0], node.core.robot.pose[1],
                  float(node.p["real_time_factor"]))
    try:
        node.spin()
    except rospy.ROSInterruptException:
        pass
    except rospy.ROSException:
        if not rospy.is_shutdown():  # publishing to a topic closed by the shutdown is fine
            raise
    return 0


if __name__ == "__main__":
    sys.exit(main())
