"""rospy node for the RPLIDAR A1: publishes ``scan`` (sensor_msgs/LaserScan) per revolution,
and ``diagnostics`` (diagnostic_msgs/DiagnosticArray, 1 Hz: ERROR when the driver thread died
or the device is not scanning, WARN after callback errors).

Conventions of the common ROS rplidar driver (rplidar_ros): frame ``laser``, ROS angle
= pi - device angle, range_min 0.15 m, range_max 12 m, ``~inverted``, ``~angle_compensate``
(360 beams per revolution, 1 deg apart), time_increment = scan_time / (beams - 1), the header
stamp at the first sample. The scan assembly is the C++ device library's
(``_devices.rplidar.build_scan``).

Private parameters: ~serial_port (/dev/ttyUSB0), ~serial_baudrate (115200), ~frame_id (laser),
~inverted (false), ~angle_compensate (true), ~range_min (0.15 m), ~range_max (12.0 m),
~scan_timeout (1.0 s), ~reconnect_interval (0.5 s), ~scan_mode ("auto": legacy EXPRESS_SCAN when
GET_INFO reports firmware >= 1.17, else SCAN; "standard"; "express"; rplidar_ros's spellings
"Standard" / "Express" and "" (its default) are accepted).
"""
import sys

from .. import _devices
from ..drivers.logging_adapter import CallableLogger
from ..drivers.rplidar import LidarParams, RplidarA1
from .diagnostics import start_diagnostics

_rp = _devices.rplidar


def make_scan_message(rev, data, frame_id):
    """sensor_msgs/LaserScan from a driver Revolution and the core's LaserScanData."""
    import rospy
    from sensor_msgs.msg import LaserScan

    msg = LaserScan()
    msg.header.stamp = rospy.Time.from_sec(rev.stamp)
    msg.header.frame_id = frame_id
    n = len(data.ranges)
    msg.angle_min = data.angle_min
    msg.angle_max = data.angle_max
    msg.angle_increment = data.angle_increment
    msg.scan_time = rev.scan_time
    msg.time_increment = rev.scan_time / (n - 1) if n > 1 else 0.0
    msg.ranges = data.ranges.tolist()
    msg.intensities = data.intensities.tolist()
    return msg


def diagnostic_summary(driver, errors_before=0):
    """(level, message, values) of the driver's diagnostics: "error" when the worker thread died
    or the device is not scanning, "warn" for callback / loop errors since `errors_before` (a
    count of stats()), else "ok"."""
    stats = driver.stats()
    errors = stats["callback_errors"] + stats["cycle_errors"]
    if driver.worker_error:
        level, message = "error", driver.worker_error
    elif not driver.scanning:
        level, message = "error", "not scanning" + (": " + driver.last_error if driver.last_error else "")
    elif errors > errors_before:
        level, message = "warn", "%d callback/loop errors, last: %s" % (errors, driver.last_callback_error)
    else:
        level, message = "ok", "scanning (%s)" % driver.scan_mode_active
    values = {"connected": driver.connected, "scanning": driver.scanning,
              "scan_mode": driver.scan_mode_active or "-", "worker_error": driver.worker_error or "-",
              "last_error": driver.last_error or "-", "last_callback_error": driver.last_callback_error or "-"}
    values.update(stats)
    return level, message, values


def read_params(rospy):
    """LidarParams from the private parameters; the dataclass holds the defaults."""
    p = LidarParams()
    for field in ("serial_port", "serial_baudrate", "scan_timeout", "reconnect_interval"):
        default = getattr(p, field)
        setattr(p, field, type(default)(rospy.get_param("~" + field, default)))
    p.scan_mode = str(rospy.get_param("~scan_mode", p.scan_mode)).strip().lower() or "auto"
    p.validate()
    return p


def read_scan_params(rospy):
    """ScanBuildParams from the private parameters; the C++ struct holds the defaults
    (range_min 0.15 m, range_max 12 m, angle_compensate true, inverted false)."""
    build = _rp.ScanBuildParams()
    for field in ("inverted", "angle_compensate", "range_min", "range_max"):
        default = getattr(build, field)
        setattr(build, field, type(default)(rospy.get_param("~" + field, default)))
    build.validate()
    return build


def main(argv=None):
    import rospy
    from sensor_msgs.msg import LaserScan

    rospy.myargv(argv if argv is not None else sys.argv)
    rospy.init_node("rplidar_node")
    try:
        params = read_params(rospy)
        build = read_scan_params(rospy)
    except (TypeError, ValueError) as exc:
        rospy.logfatal("rplidar_node: bad parameter: %s", exc)
        return 1
    frame_id = rospy.get_param("~frame_id", "laser")
    pub = rospy.Publisher("scan", LaserScan, queue_size=10)

    def on_scan(rev):
        data = _rp.build_scan(rev.samples, build)
        if data.status != _rp.ScanStatus.OK:
            rospy.logwarn_throttle(5.0, "rplidar_node: revolution skipped: %s" % data.reason)
            return
        msg = make_scan_message(rev, data, frame_id)
        msg.range_min, msg.range_max = build.range_min, build.range_max
        pub.publish(msg)

    logger = CallableLogger(rospy.logdebug, rospy.loginfo, rospy.logwarn, rospy.logerr)
    driver = RplidarA1(params, on_scan=on_scan, logger=logger)
    start_diagnostics(rospy, "rplidar", params.serial_port, lambda before: diagnostic_summary(driver, before))
    rospy.loginfo("rplidar_node: opening %s at %d baud, scan_mode %s", params.serial_port,
                  params.serial_baudrate, params.scan_mode)
    driver.start()
    rospy.on_shutdown(driver.stop)
    rospy.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
