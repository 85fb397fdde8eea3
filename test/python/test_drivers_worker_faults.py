"""Driver worker threads under faults (a robot must not lose its base or lidar to one bad
callback): a failing callback or cycle is logged, counted
and survived; a worker that dies anyway sends zero speed and shows as an error in the driver's
status and the nodes' diagnostics. Against the pty emulators, end to end through pyserial."""
import logging

import pytest

from orchard_plugins.drivers.emulators import ChassisEmulator, DtrSerial, LidarEmulator
from orchard_plugins.drivers.rplidar import LidarParams, RplidarA1
from orchard_plugins.drivers.stm32_base import BaseParams, Stm32Base
from orchard_plugins.drivers.worker import Worker
from orchard_plugins.ros import rplidar_node, stm32_base_node
from test_drivers_stm32 import keep_commanding, wait_for


class Fatal(BaseException):
    """Not an Exception: escapes every `except Exception` and ends the worker thread."""


@pytest.fixture
def chassis():
    emu = ChassisEmulator().start()
    yield emu
    emu.close()


@pytest.fixture
def lidar():
    emu = LidarEmulator(scan_hz=8.0, motor_default_on=False, express=False)
    emu.spin_up = 0.05
    emu.start()
    yield emu
    emu.close()


def test_worker_records_the_exception_that_ended_it():
    seen = []

    def target():
        raise Fatal("boom")

    w = Worker(target, "t", on_crash=seen.append).start()
    assert wait_for(lambda: not w.alive)
    assert w.crashed == "Fatal: boom" and isinstance(seen[0], Fatal)
    w.stop()


def test_chassis_driver_survives_a_failing_odom_callback(chassis, caplog):
    calls = []

    def on_odom(o):
        calls.append(o)
        raise RuntimeError("subscriber bug")

    drv = Stm32Base(BaseParams(port=chassis.path, rate=50.0), on_odom=on_odom).start()
    try:
        with caplog.at_level(logging.ERROR):
            assert wait_for(lambda: len(calls) >= 5, timeout=3.0)
        keep_commanding(drv, 0.3, 0.0, 0.4)  # still commanding: the worker went on
        assert chassis.last_command == (300, 300) and drv.link_ok and drv.zero_reason == ""
        assert drv.stats()["callback_errors"] >= 5
        assert "RuntimeError: subscriber bug" in drv.last_callback_error
        assert drv.worker_error == ""
        assert "subscriber bug" in caplog.text
        # The node's diagnostics warn about the new errors.
        level, message, values = stm32_base_node.diagnostic_summary(drv)
        assert level == "warn" and "subscriber bug" in message
        assert int(values["callback_errors"]) >= 5
    finally:
        drv.stop()


def test_chassis_driver_survives_a_failing_cycle_and_sends_zero(chassis):
    drv = Stm32Base(BaseParams(port=chassis.path, rate=50.0)).start()
    try:
        assert wait_for(lambda: drv.link_ok)
        original = drv._send_command
        failures = [3]

        def flaky(now):
            if failures[0] > 0:
                failures[0] -= 1
                raise ValueError("unexpected state")
            return original(now)

        drv._send_command = flaky
        assert wait_for(lambda: failures[0] == 0)
        assert wait_for(lambda: drv.commands_sent > 0 and drv.stats()["cycle_errors"] == 3)
        drv.set_command(0.2, 0.0)
        assert wait_for(lambda: chassis.last_command == (200, 200))
        assert drv.worker_error == ""
    finally:
        drv.stop()


def test_chassis_driver_that_dies_sends_zero_and_reports_an_error(chassis):
    drv = Stm32Base(BaseParams(port=chassis.path, rate=50.0)).start()
    try:
        assert wait_for(lambda: drv.link_ok)
        keep_commanding(drv, 0.3, 0.0, 0.3)
        assert chassis.last_command == (300, 300)
        drv.set_command(0.3, 0.0)

        def fatal(now):
            raise Fatal("thread killed")

        drv._send_command = fatal
        assert wait_for(lambda: not drv._worker.alive, timeout=3.0)
        assert wait_for(lambda: chassis.last_command == (0, 0))  # zero went out before the end
        assert not drv.connected and not drv.link_ok
        assert drv.zero_reason == "driver thread stopped: Fatal: thread killed"
        assert drv.worker_error == drv.zero_reason
        level, message, values = stm32_base_node.diagnostic_summary(drv)
        assert level == "error" and message == drv.worker_error
        assert values["worker_error"] == drv.worker_error
    finally:
        drv.stop()


def test_lidar_driver_survives_a_failing_scan_callback(lidar):
    calls = []

    def on_scan(rev):
        calls.append(rev)
        raise KeyError("subscriber bug")

    params = LidarParams(serial_port=lidar.path, scan_mode="standard", spin_up_time=0.3,
                         scan_timeout=0.3, reconnect_interval=0.1, response_timeout=0.3)
    drv = RplidarA1(params, on_scan=on_scan, serial_class=DtrSerial).start()
    try:
        assert wait_for(lambda: len(calls) >= 4, timeout=5.0)  # revolutions keep coming
        assert drv.stats()["callback_errors"] >= 4
        assert drv.scanning and drv.worker_error == "" and drv.reconnects == 0
        level, message, _ = rplidar_node.diagnostic_summary(drv)
        assert level == "warn" and "KeyError" in message
    finally:
        drv.stop()


def test_lidar_driver_that_dies_stops_scanning_and_reports_an_error(lidar):
    params = LidarParams(serial_port=lidar.path, scan_mode="standard", spin_up_time=0.3,
                         scan_timeout=0.3, reconnect_interval=0.1, response_timeout=0.3)
    revs = []
    drv = RplidarA1(params, on_scan=revs.append, serial_class=DtrSerial).start()
    try:
        assert wait_for(lambda: len(revs) >= 2, timeout=5.0)
        level, _, _ = rplidar_node.diagnostic_summary(drv)
        assert level == "ok"

        def fatal():
            raise Fatal("thread killed")

        drv._read_once = fatal
        assert wait_for(lambda: not drv._worker.alive, timeout=3.0)
        assert not drv.connected and not drv.scanning
        assert drv.worker_error == "driver thread stopped: Fatal: thread killed"
        assert wait_for(lambda: not lidar.motor_on)  # the device was stopped on the way out
        level, message, _ = rplidar_node.diagnostic_summary(drv)
        assert level == "error" and message == drv.worker_error
    finally:
        drv.stop()
