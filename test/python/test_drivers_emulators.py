"""The emulators' own behaviour: command line, DTR side channel, request answers on a raw pty."""
import os
import time

import serial

from orchard_plugins import _devices
from orchard_plugins.drivers import emulators

_rp = _devices.rplidar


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


def test_a_pty_carries_no_modem_lines_to_its_master():
    """Why DTR reaches the emulator only in-process (DtrSerial): the Linux pty driver has no
    modem-line state. TIOCMGET / TIOCMBIS fail with ENOTTY on both ends, and even in packet mode
    with EXTPROC (where the master is told of termios changes) a DTR attempt leaves no trace.
    socat's PTY address is the same kernel pty, so it cannot do better."""
    import errno
    import fcntl
    import select
    import struct
    import termios
    import tty

    import pytest

    master, slave = os.openpty()
    try:
        tty.setraw(slave)
        for fd in (master, slave):
            for req in (termios.TIOCMGET, termios.TIOCMBIS):
                with pytest.raises(OSError) as exc:
                    fcntl.ioctl(fd, req, struct.pack("I", termios.TIOCM_DTR))
                assert exc.value.errno == errno.ENOTTY
        fcntl.ioctl(master, termios.TIOCPKT, struct.pack("i", 1))
        attrs = termios.tcgetattr(slave)
        attrs[3] |= 0o200000  # EXTPROC: report termios changes to the master
        termios.tcsetattr(slave, termios.TCSANOW, attrs)
        if select.select([master], [], [], 0.1)[0]:
            os.read(master, 64)  # the EXTPROC change itself
        with pytest.raises(OSError):
            fcntl.ioctl(slave, termios.TIOCMBIC, struct.pack("I", termios.TIOCM_DTR))
        assert not select.select([master], [], [], 0.2)[0]
        attrs[2] ^= termios.HUPCL  # a real termios change is seen, to show the channel works
        termios.tcsetattr(slave, termios.TCSANOW, attrs)
        assert select.select([master], [], [], 0.2)[0]
    finally:
        os.close(master)
        os.close(slave)
