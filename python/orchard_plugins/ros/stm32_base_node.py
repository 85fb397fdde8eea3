"""rospy node for the STM32 chassis.

Subscribes ``cmd_vel`` (geometry_msgs/Twist) and ``e_stop`` (std_msgs/Bool); publishes ``odom``
(nav_msgs/Odometry, ``~odom_frame`` -> ``~base_frame``, with covariances), the same transform on
tf (``~publish_tf``), ``battery`` (sensor_msgs/BatteryState) and ``diagnostics``
(diagnostic_msgs/DiagnosticArray, 1 Hz: link, faults, counters). Wheel speeds, saturation,
odometry and the command watchdog are the driver's (:mod:`orchard_plugins.drivers.stm32_base`).

Private parameters (defaults): ~port (/dev/ttyACM0), ~baud (115200), ~track_width (0.42 m),
~max_wheel_speed (1.0 m/s), ~cmd_timeout (0.5 s), ~rate (20 Hz), ~ticks_per_meter (2000),
~link_timeout (0.5 s), ~reconnect_interval (0.5 s), ~chassis_watchdog_ms (300 ms),
~odom_frame (odom), ~base_frame (base_link), ~publish_tf (true),
~pose_covariance_diagonal ([0.001, 0.001, 1e6, 1e6, 1e6, 0.03]),
~twist_covariance_diagonal ([0.001, 0.001, 1e6, 1e6, 1e6, 0.03]).
"""
import sys

from .. import _devices
from ..drivers.logging_adapter import CallableLogger
from ..drivers.stm32_base import BaseParams, Stm32Base
from ..se2 import quaternion_from_yaw
from .diagnostics import start_diagnostics

_base = _devices.base
DEFAULT_COVARIANCE = [0.001, 0.001, 1e6, 1e6, 1e6, 0.03]
FAULT_NAMES = {
    _base.FAULT_ESTOP: "e-stop", _base.FAULT_WATCHDOG: "chassis watchdog",
    _base.FAULT_LEFT_MOTOR: "left motor", _base.FAULT_RIGHT_MOTOR: "right motor",
    _base.FAULT_OVER_CURRENT: "over-current", _base.FAULT_UNDER_VOLTAGE: "under-voltage",
    _base.FAULT_OVER_TEMPERATURE: "over-temperature", _base.FAULT_COMMAND_CLIPPED: "command clipped",
}


def read_params(rospy):
    p = BaseParams()
    for field in ("port", "baud", "track_width", "max_wheel_speed", "cmd_timeout", "rate", "ticks_per_meter",
                  "link_timeout", "reconnect_interval", "chassis_watchdog_ms"):
        default = getattr(p, field)
        setattr(p, field, type(default)(rospy.get_param("~" + field, default)))
    p.validate()
    return p


def _diag6(values):
    values = [float(v) for v in values]
    if len(values) != 6:
        raise ValueError("covariance diagonals need 6 values, got %d" % len(values))
    cov = [0.0] * 36
    for i, v in enumerate(values):
        cov[7 * i] = v
    return cov


def fault_text(flags):
    return ", ".join(name for bit, name in FAULT_NAMES.items() if flags & bit) or "none"


def diagnostic_summary(driver, callback_errors_before=0):
    """(level, message, values) of the driver's diagnostics: level "error" when the worker
    thread died or the link is down, "warn" for chassis faults or for callback / cycle errors
    since `callback_errors_before` (a count of stats()), else "ok"."""
    flags = driver.status.fault_flags if driver.status is not None else 0
    stats = driver.stats()
    errors = stats["callback_errors"] + stats["cycle_errors"]
    if driver.worker_error:
        level, message = "error", driver.worker_error
    elif not driver.link_ok:
        level, message = "error", "no link to the chassis"
    elif flags:
        level, message = "warn", "faults: " + fault_text(flags)
    elif errors > callback_errors_before:
        level, message = "warn", "%d callback/cycle errors, last: %s" % (errors, driver.last_callback_error)
    else:
        level, message = "ok", "ok"
    values = {"connected": driver.connected, "link_ok": driver.link_ok, "e_stop": driver.estop,
              "fault_flags": "0x%04X" % flags, "zero_reason": driver.zero_reason or "-",
              "wheel_command_mm_s": "%d %d" % driver.last_wheel_command,
              "worker_error": driver.worker_error or "-", "last_callback_error": driver.last_callback_error or "-"}
    values.update(stats)
    return level, message, values


def main(argv=None):
    import rospy
    import tf2_ros
    from geometry_msgs.msg import TransformStamped, Twist
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import BatteryState
    from std_msgs.msg import Bool

    rospy.myargv(argv if argv is not None else sys.argv)
    rospy.init_node("stm32_base_node")
    try:
        params = read_params(rospy)
        pose_cov = _diag6(rospy.get_param("~pose_covariance_diagonal", DEFAULT_COVARIANCE))
        twist_cov = _diag6(rospy.get_param("~twist_covariance_diagonal", DEFAULT_COVARIANCE))
    except (TypeError, ValueError) as exc:
        rospy.logfatal("stm32_base_node: bad parameter: %s", exc)
        return 1
    odom_frame = rospy.get_param("~odom_frame", "odom")
    base_frame = rospy.get_param("~base_frame", "base_link")
    publish_tf = bool(rospy.get_param("~publish_tf", True))

    odom_pub = rospy.Publisher("odom", Odometry, queue_size=20)
    battery_pub = rospy.Publisher("battery", BatteryState, queue_size=2)
    tf_pub = tf2_ros.TransformBroadcaster() if publish_tf else None

    def on_odom(o):
        stamp = rospy.Time.from_sec(o.stamp)
        _, _, qz, qw = quaternion_from_yaw(o.yaw)
        msg = Odometry()
        msg.header.stamp = stamp
        msg.header.frame_id = odom_frame
        msg.child_frame_id = base_frame
        msg.pose.pose.position.x, msg.pose.pose.position.y = o.x, o.y
        msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = qz, qw
        msg.pose.covariance = pose_cov
        msg.twist.twist.linear.x, msg.twist.twist.angular.z = o.v, o.w
        msg.twist.covariance = twist_cov
        odom_pub.publish(msg)
        if tf_pub is not None:
            t = TransformStamped()
            t.header.stamp = stamp
            t.header.frame_id = odom_frame
            t.child_frame_id = base_frame
            t.transform.translation.x, t.transform.translation.y = o.x, o.y
            t.transform.rotation.z, t.transform.rotation.w = qz, qw
            tf_pub.sendTransform(t)

    def on_battery(b):
        msg = BatteryState()
        msg.header.stamp = rospy.Time.now()
        msg.voltage = b.voltage_mv / 1000.0
        msg.current = -b.current_ma / 1000.0  # BatteryState: negative while discharging
        msg.percentage = float("nan") if b.percentage > 100 else b.percentage / 100.0
        msg.charge = msg.capacity = msg.design_capacity = float("nan")
        msg.power_supply_status = (BatteryState.POWER_SUPPLY_STATUS_DISCHARGING if b.current_ma > 0
                                   else BatteryState.POWER_SUPPLY_STATUS_CHARGING if b.current_ma < 0
                                   else BatteryState.POWER_SUPPLY_STATUS_NOT_CHARGING)
        msg.present = True
        battery_pub.publish(msg)

    logger = CallableLogger(rospy.logdebug, rospy.loginfo, rospy.logwarn, rospy.logerr)
    driver = Stm32Base(params, on_odom=on_odom, on_battery=on_battery, logger=logger)

    def on_cmd(msg):
        driver.set_command(msg.linear.x, msg.angular.z)

    def on_estop(msg):
        if bool(msg.data) != driver.estop:
            rospy.logwarn("stm32_base_node: e-stop %s", "ENGAGED" if msg.data else "released")
        driver.set_estop(msg.data)

    rospy.Subscriber("cmd_vel", Twist, on_cmd, queue_size=1)
    rospy.Subscriber("e_stop", Bool, on_estop, queue_size=1)
    start_diagnostics(rospy, "stm32_base", params.port, lambda before: diagnostic_summary(driver, before))
    rospy.loginfo("stm32_base_node: %s at %d baud, track width %.3f m", params.port, params.baud, params.track_width)
    driver.start()
    rospy.on_shutdown(driver.stop)
    rospy.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
