"""RPLIDAR A1 driver against the lidar emulator on a real pty, end to end through pyserial.

The stream tests run in both scan modes: SCAN (5-byte samples, 8000 samples/s) and legacy
EXPRESS_SCAN (84-byte capsules, the A1's 4000 samples/s). test_rplidar_express_driver.py has
the express-only cases (mode choice, fall back, geometry).
"""
import logging
import time

import numpy as np
import pytest
import serial

from orchard_plugins import _devices
from orchard_plugins.drivers.emulators import DtrSerial, LidarEmulator
from orchard_plugins.drivers.rplidar import LidarParams, RplidarA1

_rp = _devices.rplidar


def wait_for(cond, timeout=3.0, period=0.01):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(period)
    return cond()


RATE = {"standard": 8000.0, "express": 4000.0}  # [samples/s] emulated A1 per mode


@pytest.fixture(params=["standard", "express"])
def lidar(request):
    emu = LidarEmulator(sample_rate=RATE["standard"], express_rate=RATE["express"], scan_hz=8.0,
                        motor_default_on=False, express=request.param == "express")
    emu.spin_up = 0.05
    emu.start()
    yield emu
    emu.close()


def start_driver(emu, serial_class=DtrSerial, **kw):
    """The driver in scan_mode "auto": express on the express-capable emulator (firmware 1.29),
    SCAN after one refused EXPRESS_SCAN on the other (kw can set scan_mode to skip that)."""
    revs = []
    kw = dict(dict(spin_up_time=0.3, scan_timeout=0.3, reconnect_interval=0.1, response_timeout=0.3), **kw)
    params = LidarParams(serial_port=emu.path, **kw)
    drv = RplidarA1(params, on_scan=revs.append, serial_class=serial_class).start()
    return drv, revs


def mode_of(emu):
    return "express" if emu.express else "standard"


def test_streams_revolutions_at_the_a1_rate(lidar):
    drv, revs = start_driver(lidar)
    mode = mode_of(lidar)
    per_rev = RATE[mode] / 8.0  # 1000 (SCAN) or 500 (EXPRESS_SCAN) samples per revolution at 8 Hz
    try:
        assert wait_for(lambda: len(revs) >= 4)
        assert lidar.motor_on  # DTR cleared by the driver
        assert drv.info.model == 0x18 and drv.info.firmware_minor == 29
        assert drv.health.status == _rp.HealthStatus.GOOD
        assert drv.scan_mode_active == mode and lidar.mode == mode
        counts = [len(r.samples) for r in revs[1:4]]
        assert all(abs(c - per_rev) <= 33 for c in counts), counts  # express: +-1 capsule
        r = revs[2]
        assert r.samples["start"][0] == 1 and r.samples["start"][1:].sum() == 0
        assert 0.05 < r.scan_time < 0.3
        scan = _rp.build_scan(r.samples)
        assert scan.status == _rp.ScanStatus.OK and len(scan.ranges) == 360
        finite = np.isfinite(scan.ranges)
        assert finite.mean() > 0.9 and np.all(scan.ranges[finite] < 4.5)  # room corner: 4.19 m
        assert drv.stats()["bytes_dropped"] == 0
        if mode == "express":
            assert drv.stats()["capsules"] > 0 and drv.stats()["capsule_failures"] == 0
    finally:
        drv.stop()
    assert wait_for(lambda: not lidar.scanning and not lidar.motor_on)  # STOP sent, DTR asserted


def test_motor_needs_dtr(lidar, caplog):
    """A plain Serial cannot set DTR on a pty: the driver warns once, the motor stays off, no
    scan, and the driver keeps trying (restarts) without crashing."""
    drv, revs = start_driver(lidar, serial_class=serial.Serial)
    try:
        assert wait_for(lambda: drv.scan_restarts >= 2, timeout=4.0)
        assert revs == [] and not lidar.motor_on
        assert caplog.text.count("motor control unavailable") == 1
        assert "restarting the scan" in caplog.text
        assert drv._worker.alive
    finally:
        drv.stop()


class RefusingDtrSerial(serial.Serial):
    """A port whose driver rejects the modem-line ioctl with some other error than ENOTTY."""

    def _update_dtr_state(self):
        raise serial.SerialException("DTR not supported by this adapter")


def test_port_refusing_dtr_does_not_crash_the_driver(caplog):
    # Motor on by default (an adapter that ties the motor enable high): the scan works anyway.
    with LidarEmulator(motor_default_on=True, express=False) as emu:
        emu.spin_up = 0.0
        drv, revs = start_driver(emu, serial_class=RefusingDtrSerial, scan_mode="standard")
        try:
            assert wait_for(lambda: len(revs) >= 2)
            assert caplog.text.count("motor control unavailable") == 1
        finally:
            drv.stop()  # the last DTR attempt fails quietly too
        assert "Traceback" not in caplog.text


@pytest.mark.parametrize("fault", ["garbage", "lost_byte", "check_bit"])
def test_stream_faults_cost_single_samples(lidar, fault):
    drv, revs = start_driver(lidar)
    try:
        assert wait_for(lambda: len(revs) >= 2)
        for _ in range(5):
            if fault == "garbage":
                lidar.inject_garbage(b"\x00\xff\x13\x37\xa5\x5a\x00")
            elif fault == "lost_byte":
                lidar.drop_byte()
            else:
                lidar.clear_check_bit()
            time.sleep(0.03)
        n = len(revs)
        assert wait_for(lambda: len(revs) >= n + 2)
        s = drv.stats()
        failures = s["capsule_failures"] if lidar.express else s["check_failures"]
        assert failures >= 5
        assert s["bytes_dropped"] >= 5
        assert failures <= 15  # each fault costs one or two resyncs, not a flood
        assert drv.reconnects == 0 and drv.scan_restarts == 0
        snap = list(revs)  # the driver thread keeps appending
        total = sum(len(r.samples) for r in snap[1:])
        per_rev = RATE[mode_of(lidar)] / 8.0
        # SCAN: a fault costs a sample or two; EXPRESS_SCAN: at most the one broken capsule (32)
        lost = 40 if not lidar.express else 5 * 32 + 40
        assert total >= per_rev * (len(snap) - 1) - lost
    finally:
        drv.stop()


def test_silent_device_restarts_then_recovers(lidar, caplog):
    drv, revs = start_driver(lidar, response_timeout=0.2)
    try:
        assert wait_for(lambda: len(revs) >= 2)
        lidar.set_silent(True)
        assert wait_for(lambda: drv.scan_restarts >= 1 and drv.reconnects >= 1, timeout=4.0)
        assert "no samples" in caplog.text
        lidar.set_silent(False)
        n = len(revs)
        assert wait_for(lambda: len(revs) >= n + 2, timeout=4.0)
    finally:
        drv.stop()


def test_unplug_and_replug(lidar, caplog):
    drv, revs = start_driver(lidar)
    try:
        assert wait_for(lambda: len(revs) >= 2)
        lidar.vanish()
        assert wait_for(lambda: not drv.connected, timeout=3.0)
        assert "serial error" in caplog.text or "failed" in caplog.text
        time.sleep(0.3)  # a few failed reopen attempts
        lidar.reappear()
        n = len(revs)
        assert wait_for(lambda: len(revs) >= n + 2, timeout=5.0)
        assert drv.reconnects >= 1
    finally:
        drv.stop()


def test_health_error_is_reset_once(lidar, caplog):
    lidar.health_status, lidar.health_error = 2, 0x42
    drv, revs = start_driver(lidar)
    try:
        assert wait_for(lambda: len(revs) >= 1)
        assert _rp.CMD_RESET in lidar.requests_seen
        assert "health ERROR" in caplog.text
    finally:
        drv.stop()


def test_persistent_health_error_never_scans(lidar, caplog):
    lidar.health_status, lidar.health_error = 2, 0x42
    lidar.reset_clears_error = False
    drv, revs = start_driver(lidar)
    try:
        assert wait_for(lambda: "persists after a reset" in drv.last_error, timeout=4.0)
        assert revs == [] and _rp.CMD_SCAN not in lidar.requests_seen
    finally:
        drv.stop()


def test_params_validate():
    with pytest.raises(TypeError, match="serial_baudrate must be an integer, got 'fast'"):
        LidarParams(serial_baudrate="fast").validate()
    with pytest.raises(ValueError):
        LidarParams(scan_timeout=0).validate()
