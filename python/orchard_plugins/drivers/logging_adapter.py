"""A logger-shaped object over four callables (e.g. rospy.logdebug/loginfo/logwarn/logerr), so
the drivers log through ``logging`` in Python and through rosout in the ROS nodes."""


class CallableLogger:
    def __init__(self, debug, info, warning, error):
        self._fns = {"debug": debug, "info": info, "warning": warning, "error": error}

    def _log(self, level, msg, *args):
        self._fns[level](msg % args if args else msg)

    def debug(self, msg, *args):
        self._log("debug", msg, *args)

    def info(self, msg, *args):
        self._log("info", msg, *args)

    def warning(self, msg, *args):
        self._log("warning", msg, *args)

    def error(self, msg, *args):
        self._log("error", msg, *args)
