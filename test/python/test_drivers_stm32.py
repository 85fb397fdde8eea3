"""STM32 chassis driver against the chassis emulator on a real pty, end to end through pyserial."""
import logging
import math
import time

import pytest

from orchard_plugins import _devices
from orchard_plugins.drivers.emulators import ChassisEmulator
from orchard_plugins.drivers.stm32_base import BaseParams, Stm32Base

_base = _devices.base


def wait_for(cond, timeout=2.0, period=0.01):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(period)
    return cond()


@pytest.fixture
def chassis():
    emu = ChassisEmulator().start()
    yield emu
    emu.close()


def make_driver(emu, **kw):
    params = BaseParams(port=emu.path, rate=50.0, **kw)
    return Stm32Base(params).start()


def keep_commanding(drv, v, w, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        drv.set_command(v, w)
        time.sleep(0.02)


def test_command_reaches_wheels_by_inverse_eq1(chassis):
    drv = make_driver(chassis)
    try:
        assert wait_for(lambda: drv.link_ok)
        keep_commanding(drv, 0.3, 0.5, 0.3)
        # v_l = 0.3 - 0.5 * 0.21 = 0.195 m/s, v_r = 0.405 m/s.
        assert chassis.last_command == (195, 405)
        assert drv.zero_reason == ""
    finally:
        drv.stop()
    assert wait_for(lambda: chassis.last_command == (0, 0))  # stop() sends a last zero


def test_saturation_keeps_curvature(chassis):
    drv = make_driver(chassis, max_wheel_speed=0.5)
    try:
        assert wait_for(lambda: drv.link_ok)
        keep_commanding(drv, 1.0, 2.0, 0.2)
        left, right = chassis.last_command
        assert right == 500  # the faster wheel at its limit
        v, w = _devices.twist_from_wheel_speeds(left / 1000, right / 1000, 0.42)
        assert w / v == pytest.approx(2.0, rel=0.01)
    finally:
        drv.stop()


def test_odometry_follows_the_chassis(chassis):
    drv = make_driver(chassis)
    try:
        assert wait_for(lambda: drv.link_ok)
        keep_commanding(drv, 0.4, 0.8, 1.0)
        time.sleep(0.8)  # stale command -> zero, chassis decelerates, odometry settles
        ex, ey, eyaw = chassis.pose
        assert math.hypot(ex, ey) > 0.2
        # Same wheel travel (quantised to ticks) -> same arc, up to the last unsent state.
        assert drv.odom.x == pytest.approx(ex, abs=0.01)
        assert drv.odom.y == pytest.approx(ey, abs=0.01)
        assert drv.odom.yaw == pytest.approx(eyaw, abs=0.02)
        assert drv.battery is not None and drv.battery.voltage_mv == 24100
    finally:
        drv.stop()


def test_stale_command_is_replaced_by_zero(chassis, caplog):
    caplog.set_level(logging.INFO)
    drv = make_driver(chassis, cmd_timeout=0.3)
    try:
        assert wait_for(lambda: drv.link_ok)
        keep_commanding(drv, 0.3, 0.0, 0.2)
        assert chassis.last_command == (300, 300)
        t0 = time.monotonic()
        assert wait_for(lambda: chassis.last_command == (0, 0), timeout=1.0)
        assert time.monotonic() - t0 < 0.3 + 0.5  # timeout + a cycle, with slack for a loaded machine
        assert drv.zero_reason == "command older than cmd_timeout"
        assert "cmd_timeout" in caplog.text
    finally:
        drv.stop()


def test_nan_command_stops(chassis):
    drv = make_driver(chassis)
    try:
        assert wait_for(lambda: drv.link_ok)
        keep_commanding(drv, 0.3, 0.0, 0.2)
        keep_commanding(drv, float("nan"), 0.0, 0.1)
        assert chassis.last_command == (0, 0)
        assert drv.zero_reason.startswith("invalid command")
    finally:
        drv.stop()


def test_estop_from_host_and_button(chassis):
    drv = make_driver(chassis)
    try:
        assert wait_for(lambda: drv.link_ok)
        drv.set_estop(True)
        keep_commanding(drv, 0.3, 0.0, 0.2)
        assert chassis.last_command == (0, 0)
        assert chassis.host_estop
        drv.set_estop(False)
        keep_commanding(drv, 0.3, 0.0, 0.2)
        assert chassis.last_command == (300, 300)
        assert not chassis.host_estop
        chassis.press_estop(True)
        assert wait_for(lambda: drv.status is not None and drv.status.fault_flags & _base.FAULT_ESTOP)
        assert chassis.speed == [0.0, 0.0]
    finally:
        drv.stop()


@pytest.mark.parametrize("fault", ["garbage", "truncated", "crc"])
def test_corrupt_feedback_is_counted_and_survived(chassis, fault):
    drv = make_driver(chassis)
    try:
        assert wait_for(lambda: drv.link_ok)
        for _ in range(5):
            if fault == "garbage":
                chassis.inject_garbage(b"\xaa\x55\xff\x00\x13\xaa" * 3)
            elif fault == "truncated":
                chassis.truncate_next()
            else:
                chassis.corrupt_next()
            keep_commanding(drv, 0.2, 0.0, 0.05)
        keep_commanding(drv, 0.2, 0.0, 0.2)
        s = drv.stats()
        if fault == "garbage":
            assert s["bytes_dropped"] >= 5 * 18 - 5 * 6 and s["length_errors"] >= 5
        else:
            assert s["crc_errors"] >= 5
        assert drv.link_ok and chassis.last_command == (200, 200)
        assert s["frames"] > 10
    finally:
        drv.stop()


def test_silent_chassis_gets_zero_commands(chassis, caplog):
    drv = make_driver(chassis, link_timeout=0.2)
    try:
        assert wait_for(lambda: drv.link_ok)
        keep_commanding(drv, 0.3, 0.0, 0.1)
        assert chassis.last_command == (300, 300)
        chassis.set_silent(True)
        keep_commanding(drv, 0.3, 0.0, 0.5)  # fresh commands, but the link is down
        assert not drv.link_ok
        assert chassis.last_command == (0, 0)
        assert "no valid frame" in caplog.text
        chassis.set_silent(False)
        keep_commanding(drv, 0.3, 0.0, 0.3)
        assert drv.link_ok and chassis.last_command == (300, 300)
    finally:
        drv.stop()


def test_vanish_and_return_never_resumes_a_stale_command(chassis, caplog):
    drv = make_driver(chassis, cmd_timeout=5.0, reconnect_interval=0.1)
    try:
        assert wait_for(lambda: drv.link_ok)
        keep_commanding(drv, 0.3, 0.0, 0.1)
        chassis.vanish()
        assert wait_for(lambda: not drv.connected, timeout=2.0)
        assert "serial error" in caplog.text
        chassis.reappear()
        assert wait_for(lambda: drv.link_ok, timeout=3.0)
        time.sleep(0.2)
        # The command is well within cmd_timeout, yet the driver must not resume it.
        assert chassis.last_command == (0, 0)
        assert drv.reconnects >= 1
        keep_commanding(drv, 0.1, 0.0, 0.2)
        assert chassis.last_command == (100, 100)
    finally:
        drv.stop()


def test_missing_port_retries_without_raising(tmp_path):
    drv = Stm32Base(BaseParams(port=str(tmp_path / "nothing"), reconnect_interval=0.05))
    for _ in range(3):
        drv.step()  # must not raise
        time.sleep(0.06)
    assert not drv.connected and "nothing" in drv.last_error


def test_chassis_watchdog_stops_wheels_when_host_goes_quiet(chassis):
    drv = make_driver(chassis)
    assert wait_for(lambda: drv.link_ok)
    keep_commanding(drv, 0.3, 0.0, 0.3)
    drv._worker.stop()  # the host hangs: no more frames, not even the stop() zero
    assert wait_for(lambda: chassis.watchdog_tripped, timeout=1.0)
    assert wait_for(lambda: chassis.speed == [0.0, 0.0], timeout=1.0)
    drv._close()


def test_params_rate_is_bounded_by_what_the_link_carries():
    # One 11-byte WHEEL_COMMAND a cycle at 10 bits a byte: 115200 baud carries 1047 Hz.
    assert BaseParams().max_rate() == pytest.approx(115200 / 110)
    BaseParams(rate=1000.0)
    with pytest.raises(ValueError, match=r"rate 1e\+09 Hz is more than the link can carry at 115200 baud: at most 1047 Hz"):
        BaseParams(rate=1e9)
    with pytest.raises(ValueError, match="at most 87 Hz"):
        BaseParams(baud=9600, rate=100.0)


@pytest.mark.parametrize("field, value", [("baud", "fast"), ("baud", 115200.5), ("baud", True),
                                          ("chassis_watchdog_ms", "300"), ("rate", "fast")])
def test_params_of_the_wrong_type_name_the_field(field, value):
    with pytest.raises(TypeError, match=f"^{field} must be an? (integer|number), got {value!r}$"):
        BaseParams(**{field: value})


def test_params_validate():
    with pytest.raises(ValueError):
        BaseParams(track_width=0.0).validate()
    with pytest.raises(ValueError):
        BaseParams(cmd_timeout=float("nan")).validate()
