"""The 1 Hz ``diagnostics`` publication both driver nodes share (diagnostic_msgs/DiagnosticArray)."""

__all__ = ["start_diagnostics"]


def start_diagnostics(rospy, name, hardware_id, summary):
    """Publishes one DiagnosticStatus a second on ``diagnostics`` from ``summary(errors_before)``
    -> (level "ok" / "warn" / "error", message, values dict with ``callback_errors`` and
    ``cycle_errors``); ``errors_before`` is the error count of the previous publication, so new
    errors warn once. Returns False (and logs a warning) when diagnostic_msgs is not installed."""
    try:  # Debian package python3-diagnostic-msgs
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    except ImportError:
        rospy.logwarn("%s: diagnostic_msgs is not installed: no diagnostics topic", name)
        return False
    pub = rospy.Publisher("diagnostics", DiagnosticArray, queue_size=2)
    levels = {"ok": DiagnosticStatus.OK, "warn": DiagnosticStatus.WARN, "error": DiagnosticStatus.ERROR}
    seen = [0]

    def publish(_event):
        level, message, values = summary(seen[0])
        seen[0] = values["callback_errors"] + values["cycle_errors"]
        st = DiagnosticStatus(name=name, hardware_id=hardware_id, level=levels[level], message=message)
        st.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        arr = DiagnosticArray(status=[st])
        arr.header.stamp = rospy.Time.now()
        pub.publish(arr)

    rospy.Timer(rospy.Duration(1.0), publish)
    return True
