"""RPLIDAR driver in EXPRESS_SCAN against the emulator on a real pty: the mode decision by
firmware, the fall back to SCAN, and the decoded geometry (angle compensation applied)."""
import numpy as np
import pytest

from orchard_plugins import _devices
from orchard_plugins.drivers.emulators import DtrSerial, LidarEmulator, room_ranges
from orchard_plugins.drivers.rplidar import LidarParams, RplidarA1

from test_drivers_rplidar import wait_for

_rp = _devices.rplidar


def run_driver(emu, **kw):
    revs = []
    kw = dict(dict(spin_up_time=0.3, scan_timeout=0.3, reconnect_interval=0.1, response_timeout=0.3), **kw)
    drv = RplidarA1(LidarParams(serial_port=emu.path, **kw), on_scan=revs.append, serial_class=DtrSerial).start()
    return drv, revs


def emulator(**kw):
    emu = LidarEmulator(**dict(dict(scan_hz=8.0, motor_default_on=False), **kw))
    emu.spin_up = 0.05
    return emu.start()


def test_express_geometry_and_rate():
    """Express revolutions carry the A1's 4000 samples/s, and every decoded (angle, range) pair
    lies on the room: the compensation (about -0.9 deg at these ranges) is applied with its sign.
    Without it the mean error is about 0.95 % and the 95th percentile 2.6 %."""
    with emulator(dropout=0.0) as emu:
        drv, revs = run_driver(emu)
        try:
            assert wait_for(lambda: len(revs) >= 4)
            assert drv.scan_mode_active == "express" and emu.mode == "express"
            assert _rp.CMD_EXPRESS_SCAN in emu.requests_seen and _rp.CMD_SCAN not in emu.requests_seen
            snap = revs[1:4]
            assert all(abs(len(r.samples) - 500) <= 33 for r in snap), [len(r.samples) for r in snap]
            s = np.concatenate([r.samples for r in snap])
            angle, rng = s["angle_q6"] / 64.0, s["distance_q2"] / 4000.0
            truth = room_ranges(angle)
            err = np.abs(rng - truth) / truth
            assert np.mean(err) < 0.006 and np.percentile(err, 95) < 0.015, (np.mean(err), np.percentile(err, 95))
            scan = _rp.build_scan(snap[0].samples)
            assert scan.status == _rp.ScanStatus.OK and np.isfinite(scan.ranges).mean() > 0.95
            st = drv.stats()
            assert st["capsule_failures"] == 0 and st["bytes_dropped"] == 0 and st["express_fallbacks"] == 0
        finally:
            drv.stop()
        assert wait_for(lambda: not emu.scanning and not emu.motor_on)


def test_old_firmware_gets_standard_scan():
    with emulator(firmware=(1, 15), express=False) as emu:
        drv, revs = run_driver(emu)
        try:
            assert wait_for(lambda: len(revs) >= 2)
            assert drv.scan_mode_active == "standard"
            assert _rp.CMD_EXPRESS_SCAN not in emu.requests_seen
            assert drv.stats()["express_fallbacks"] == 0
        finally:
            drv.stop()


def test_unanswered_express_falls_back_to_scan_once(caplog):
    """Firmware 1.29 but no express answer: one EXPRESS_SCAN, then SCAN, also after a restart."""
    with emulator(express=False) as emu:
        drv, revs = run_driver(emu)
        try:
            assert wait_for(lambda: len(revs) >= 2)
            assert drv.scan_mode_active == "standard" and drv.express_fallbacks == 1
            assert "not answered" in caplog.text and "falling back to SCAN" in caplog.text
            emu.set_silent(True)  # forces a scan restart
            assert wait_for(lambda: drv.scan_restarts >= 1, timeout=3.0)
            emu.set_silent(False)
            n = len(revs)
            assert wait_for(lambda: len(revs) >= n + 2, timeout=4.0)
            assert emu.requests_seen.count(_rp.CMD_EXPRESS_SCAN) == 1
        finally:
            drv.stop()


class HealthAnsweringLidar(LidarEmulator):
    """Answers EXPRESS_SCAN with another response (an error reply of a confused firmware)."""

    def _handle(self, command, payload=b""):
        if command == _rp.CMD_EXPRESS_SCAN:
            self._respond(_rp.RESP_HEALTH, _rp.encode_health(_rp.DeviceHealth(_rp.HealthStatus.ERROR, 1)))
            return
        super()._handle(command, payload)


def test_wrong_answer_to_express_falls_back(caplog):
    emu = HealthAnsweringLidar(scan_hz=8.0, motor_default_on=False)
    emu.spin_up = 0.05
    with emu:
        drv, revs = run_driver(emu)
        try:
            assert wait_for(lambda: len(revs) >= 2)
            assert drv.scan_mode_active == "standard" and drv.express_fallbacks == 1
            assert "answered with data type 0x06" in caplog.text
        finally:
            drv.stop()


@pytest.mark.parametrize("mode,firmware,expected", [("standard", (1, 29), "standard"), ("express", (1, 10), "express")])
def test_scan_mode_parameter_overrides_the_firmware_rule(mode, firmware, expected):
    with emulator(firmware=firmware) as emu:
        drv, revs = run_driver(emu, scan_mode=mode)
        try:
            assert wait_for(lambda: len(revs) >= 2)
            assert drv.scan_mode_active == expected and emu.mode == expected
        finally:
            drv.stop()


def test_express_survives_replug():
    with emulator() as emu:
        drv, revs = run_driver(emu)
        try:
            assert wait_for(lambda: len(revs) >= 2)
            emu.vanish()
            assert wait_for(lambda: not drv.connected, timeout=3.0)
            emu.reappear()
            n = len(revs)
            assert wait_for(lambda: len(revs) >= n + 2, timeout=5.0)
            assert drv.scan_mode_active == "express" and drv.reconnects >= 1
        finally:
            drv.stop()
