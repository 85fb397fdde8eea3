"""The emulators' own behaviour: command line, DTR side channel, request answers on a raw pty."""
import os
import time

import serial

from orchard_plugins import _core
from orchard_plugins.drivers import emulators

_rp = _core.rplidar


def test_command_line_runs_and_cleans_up(tmp_path):
    lidar, chassis = tmp_path / "lidar", tmp_path / "chassis"
    assert emulators.main(["--lidar", str(lidar), "--chassis", str(chassis), "--duration", "0.2"]) == 0
    assert not os.path.lexists(lidar) and not os.path.lexists(chassis)


def test_lidar_answers_requests_and_obeys_dtr():
    with emulators.LidarEmulator(motor_default_on=False) as emu:
        emu.spin_up = 0.0
        with emulators.DtrSerial(emu.path, timeout=0.2) as ser:
            assert not emu.motor_on  # pyserial opens with DTR asserted
            dec = _rp.Decoder()
            ser.write(_rp.encode_request(_rp.CMD_GET_HEALTH))
            time.sleep(0.1)
            out = dec.feed(ser.read(100))
            assert [r.type for r in out.responses] == [_rp.RESP_HEALTH]
            ser.write(_rp.encode_request(_rp.CMD_SCAN))
            time.sleep(0.1)
            assert len(dec.feed(ser.read(10000)).samples) == 0  # scanning, but the motor is off
            ser.dtr = False
            assert emu.motor_on
            time.sleep(0.2)
            assert len(dec.feed(ser.read(100000)).samples) > 500
            ser.dtr = True
            assert not emu.motor_on


def test_plain_serial_cannot_set_dtr_on_a_pty():
    with emulators.ChassisEmulator() as emu:
        with serial.Serial(emu.path) as ser:
            try:
                ser.dtr = False
            except OSError:
                pass
            else:
                raise AssertionError("a pty accepted a DTR ioctl: the DtrSerial side channel is moot")
