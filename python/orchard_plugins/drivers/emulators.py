"""Device emulators on pseudo-terminals: an RPLIDAR A1 and the STM32 chassis.

Each emulator owns a pty pair and a thread. The driver opens a stable path (a symlink to the
pty's slave side, like a udev alias /dev/rplidar), so "the device vanishes" (the pty is closed
and the link removed) and "comes back" (a new pty, the same link) look to the driver like a USB
unplug and replug. The byte codecs are the C++ device library's (``orchard_plugins._devices``), the
same code the drivers use.

A pty has no modem lines (setting DTR on it fails with ENOTTY), so the lidar's DTR motor control
reaches the emulator through :class:`DtrSerial`, a ``serial.Serial`` whose DTR changes are
forwarded to the emulator listening on that path (in-process only). Without it the emulated
motor follows ``motor_default_on``.

Fault injection (both devices): :meth:`inject_garbage`, :meth:`set_silent`, :meth:`vanish` /
:meth:`reappear`; the lidar also drops a byte or clears a check bit, the chassis truncates frames
and corrupts CRCs.
"""
import errno
import logging
import math
import os
import select
import tempfile
import threading
import time
import tty

import numpy as np
import serial

from .. import _devices
from .worker import Worker

log = logging.getLogger(__name__)
_rp = _devices.rplidar
_base = _devices.base

# DTR listeners by device path (see DtrSerial).
_DTR_LISTENERS = {}
_DTR_LOCK = threading.Lock()


class DtrSerial(serial.Serial):
    """``serial.Serial`` that forwards DTR changes to an emulator registered on the same path.

    Real ports get the ioctl as usual; on a pty (no modem lines) the ioctl error is swallowed
    because the emulator is told directly.
    """

    def _update_dtr_state(self):
        with _DTR_LOCK:
            listener = _DTR_LISTENERS.get(os.path.abspath(self.portstr or ""))
        if listener is not None:
            listener(bool(self._dtr_state))
        try:
            super()._update_dtr_state()
        except OSError as exc:
            if exc.errno not in (errno.ENOTTY, errno.EINVAL) or listener is None:
                raise


class PtyDevice:
    """A pty-backed device with a stable link path and a worker thread.

    Subclasses implement ``_on_bytes(data)`` (host -> device) and ``_tick(now)`` (periodic).
    """

    tick_period = 0.005  # [s]

    def __init__(self, link_path=None, name="device"):
        self.name = name
        self._tmpdir = None
        if link_path is None:
            self._tmpdir = tempfile.mkdtemp(prefix="orchard_%s_" % name)
            link_path = os.path.join(self._tmpdir, name)
        self.path = os.path.abspath(link_path)
        self._master = None
        self._slave = None
        self._lock = threading.RLock()
        self._worker = Worker(self._run, "emu-" + name, join_timeout=2.0)
        self.silent = False
        self._garbage = bytearray()
        self.bytes_written = 0
        self.bytes_lost = 0  # written while nobody read (pty buffer full)
        self.present = False

    # -- life cycle ------------------------------------------------------------------------
    def start(self):
        self._open_pty()
        self._worker.start()
        return self

    def close(self):
        self._worker.stop()
        self._close_pty()
        if self._tmpdir is not None:
            try:
                os.rmdir(self._tmpdir)
            except OSError:
                pass

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.close()

    def vanish(self):
        """Unplug: close the pty (the driver's reads fail) and remove the link."""
        with self._lock:
            self._close_pty()
        log.info("%s: vanished", self.name)

    def reappear(self):
        """Plug back in: a new pty behind the same link path."""
        with self._lock:
            self._open_pty()
            self._on_reappear()
        log.info("%s: back at %s", self.name, self.path)

    def set_silent(self, silent=True):
        """Stop (or resume) sending anything; requests are still read."""
        self.silent = bool(silent)

    def inject_garbage(self, data):
        """Send these bytes before the next regular output."""
        with self._lock:
            self._garbage.extend(data)

    # -- internals -------------------------------------------------------------------------
    def _open_pty(self):
        master, slave = os.openpty()
        tty.setraw(slave)  # no echo, no line discipline before the driver configures it
        os.set_blocking(master, False)
        self._master, self._slave = master, slave
        tmp = self.path + ".new"
        if os.path.lexists(tmp):
            os.unlink(tmp)
        os.symlink(os.ttyname(slave), tmp)
        os.replace(tmp, self.path)
        self.present = True

    def _close_pty(self):
        self.present = False
        if os.path.lexists(self.path):
            os.unlink(self.path)
        for fd in (self._master, self._slave):
            if fd is not None:
                try:
                    os.close(fd)
                except OSError:
                    pass
        self._master = self._slave = None

    def _on_reappear(self):
        pass

    def _write(self, data):
        """Device -> host; garbage first. Bytes that do not fit in the pty are lost, as on a UART."""
        if self.silent or self._master is None:
            return
        if self._garbage:
            data = bytes(self._garbage) + data
            self._garbage.clear()
        if not data:
            return
        try:
            n = os.write(self._master, data)
        except BlockingIOError:
            n = 0
        except OSError:
            return
        self.bytes_written += n
        self.bytes_lost += len(data) - n

    def _run(self):
        while not self._worker.stopping.is_set():
            with self._lock:
                master = self._master
            if master is None:
                time.sleep(self.tick_period)
                continue
            try:
                ready, _, _ = select.select([master], [], [], self.tick_period)
            except (OSError, ValueError):
                ready = []
            with self._lock:
                if self._master is None or self._master != master:
                    continue
                if ready:
                    try:
                        data = os.read(master, 4096)
                    except (BlockingIOError, OSError):
                        data = b""
                    if data:
                        self._on_bytes(data)
                self._tick(time.monotonic())

    def _on_bytes(self, data):
        raise NotImplementedError

    def _tick(self, now):
        raise NotImplementedError


def room_ranges(angles_deg, half_x=3.0, half_y=2.0, offset=(0.5, -0.3)):
    """Ranges [m] from a lidar at `offset` inside an axis-aligned box (device angles, clockwise)."""
    th = -np.radians(angles_deg)  # clockwise device angle -> counter-clockwise
    c, s = np.cos(th), np.sin(th)
    ox, oy = offset
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(c > 0, (half_x - ox) / c, np.where(c < 0, (-half_x - ox) / c, np.inf))
        ty = np.where(s > 0, (half_y - oy) / s, np.where(s < 0, (-half_y - oy) / s, np.inf))
    return np.minimum(tx, ty)


def express_dtheta_deg(distance_m, baseline=0.025, bias=1.5):
    """Angle compensation [deg] the emulated A1 reports for a return at `distance_m`.

    A model, not Slamtec's optics: the parallax of a triangulation baseline, atan(baseline / d),
    less a constant bias, so both signs occur (about +1.4 deg at 0.5 m, -0.8 deg at 2 m).
    """
    d = np.maximum(np.asarray(distance_m, dtype=float), 0.05)
    return np.degrees(np.arctan(baseline / d)) - bias


class LidarEmulator(PtyDevice):
    """RPLIDAR A1 on a pty: answers requests, streams SCAN samples or legacy EXPRESS_SCAN
    capsules, obeys DTR for the motor.

    Parameters
    ----------
    sample_rate : float  [samples/s] in SCAN mode (A1 datasheet: 8000; standard SCAN on a real
        115200-baud link is limited to 2304 by the line rate, a pty has no such limit)
    scan_hz : float  [Hz] revolutions per second (A1: 5.5 typical, up to 10)
    ranges_fn : callable(angles_deg) -> ranges [m]; default: a 6 x 4 m room
    dropout : float  fraction of samples with no return (distance 0)
    motor_default_on : bool  motor state when no DTR is ever set through DtrSerial
    express : bool  answer EXPRESS_SCAN (legacy capsules); False: ignore the request, as a
        firmware without express mode does
    express_rate : float  [samples/s] in EXPRESS_SCAN mode: the A1's 4000 (GET_SAMPLERATE's
        express 250 us); 84-byte capsules of 32 samples, 125 capsules/s at 8 Hz
    firmware : (major, minor)  reported by GET_INFO; 1.17 and later announce express support
    """

    spin_up = 0.2  # [s] after the motor starts before samples flow

    def __init__(self, link_path=None, sample_rate=8000.0, scan_hz=8.0, ranges_fn=None, dropout=0.02,
                 motor_default_on=True, seed=1, health=(0, 0), model=0x18, firmware=(1, 29), hardware=7,
                 express=True, express_rate=4000.0):
        super().__init__(link_path, name="rplidar")
        self.sample_rate = float(sample_rate)
        self.scan_hz = float(scan_hz)
        self.ranges_fn = ranges_fn or room_ranges
        self.dropout = float(dropout)
        self.rng = np.random.default_rng(seed)
        self.health_status, self.health_error = health
        self.reset_clears_error = True
        self.info = _rp.DeviceInfo()
        self.info.model = model
        self.info.firmware_major, self.info.firmware_minor = firmware
        self.info.hardware = hardware
        self.info.serial = bytes(range(0xA0, 0xB0))
        self.express = bool(express)
        self.express_rate = float(express_rate)
        self.motor_on = bool(motor_default_on)
        self._motor_since = time.monotonic()
        self.scanning = False
        self.mode = None  # "standard" or "express" while scanning
        self._requests = _rp.RequestDecoder()
        self.requests_seen = []  # command bytes in arrival order
        self._angle = 0.0  # [deg] current device angle
        self._last_emit = None
        self._capsule_due = 0.0  # [capsules] owed since the last tick (fraction)
        self._next_capsule_start = True
        self._drop_bytes = 0
        self._clear_check_bits = 0
        self.samples_sent = 0
        self.capsules_sent = 0
        self.revolutions_sent = 0

    def start(self):
        with _DTR_LOCK:
            _DTR_LISTENERS[self.path] = self._on_dtr
        return super().start()

    def close(self):
        with _DTR_LOCK:
            _DTR_LISTENERS.pop(self.path, None)
        super().close()

    # -- faults ----------------------------------------------------------------------------
    def drop_byte(self, count=1):
        """Lose `count` single bytes of the next sample chunks (one per chunk)."""
        with self._lock:
            self._drop_bytes += count

    def clear_check_bit(self, count=1):
        """Clear the C bit of the first sample of the next `count` chunks (express: flip a bit
        inside the first capsule, so its checksum fails)."""
        with self._lock:
            self._clear_check_bits += count

    # -- device behaviour ------------------------------------------------------------------
    def _on_dtr(self, dtr_asserted):
        # A1 USB adapter: DTR asserted stops the motor, DTR cleared lets it spin.
        on = not dtr_asserted
        with self._lock:
            if on != self.motor_on:
                self.motor_on = on
                self._motor_since = time.monotonic()

    def _on_reappear(self):
        self.scanning = False
        self.mode = None
        self._requests = _rp.RequestDecoder()

    def _on_bytes(self, data):
        for req in self._requests.feed(data):
            self.requests_seen.append(req.command)
            self._handle(req.command, req.payload)

    def _respond(self, resp_type, payload):
        self._write(_rp.encode_descriptor(_rp.known_descriptor(resp_type)) + payload)

    def _handle(self, command, payload=b""):
        if command in (_rp.CMD_SCAN, _rp.CMD_FORCE_SCAN):
            self._respond(_rp.RESP_SCAN, b"")
            self._start_streaming("standard")
        elif command == _rp.CMD_EXPRESS_SCAN:
            # Legacy mode only (working_mode 0); no express support: no answer at all.
            if self.express and len(payload) == 5 and payload[0] == 0:
                self._respond(_rp.RESP_EXPRESS_SCAN, b"")
                self._start_streaming("express")
        elif command == _rp.CMD_STOP:
            self.scanning = False
            self.mode = None
        elif command == _rp.CMD_RESET:
            self.scanning = False
            self.mode = None
            if self.reset_clears_error:
                self.health_status, self.health_error = 0, 0
            # The A1 prints a boot banner after a reset: text the host must skip.
            self._write(b"RP LIDAR System.\r\nFirmware Ver 1.29 - rc0, HW Ver 7\r\nModel: 24\r\n")
        elif command == _rp.CMD_GET_HEALTH:
            self._respond(_rp.RESP_HEALTH, _rp.encode_health(
                _rp.DeviceHealth(_rp.HealthStatus(self.health_status), self.health_error)))
        elif command == _rp.CMD_GET_INFO:
            self._respond(_rp.RESP_INFO, _rp.encode_info(self.info))
        elif command == _rp.CMD_GET_SAMPLERATE:
            rate = _rp.SampleRate(int(round(1e6 / self.sample_rate)), int(round(1e6 / self.express_rate)))
            self._respond(_rp.RESP_SAMPLERATE, _rp.encode_sample_rate(rate))
        # Unknown commands: no answer.

    def _start_streaming(self, mode):
        self.scanning = True
        self.mode = mode
        self._last_emit = time.monotonic()
        self._capsule_due = 0.0
        self._next_capsule_start = True

    def _tick(self, now):
        if not self.scanning:
            return
        if not self.motor_on or now - self._motor_since < self.spin_up:
            self._last_emit = now  # no samples while the motor is stopped or spinning up
            return
        if self.mode == "express":
            self._tick_express(now)
            return
        n = int((now - self._last_emit) * self.sample_rate)
        if n <= 0:
            return
        self._last_emit += n / self.sample_rate
        step = 360.0 * self.scan_hz / self.sample_rate  # [deg/sample]
        angles = self._angle + step * np.arange(n)
        # S flag on the first sample past each 0 deg crossing (also across chunk boundaries).
        wraps = np.floor(angles / 360.0)
        start = (np.diff(wraps, prepend=np.floor((self._angle - step) / 360.0)) > 0).astype(np.uint8)
        angles = np.mod(angles, 360.0)
        self._angle = float(np.mod(self._angle + step * n, 360.0))
        self.revolutions_sent += int(start.sum())
        r = np.asarray(self.ranges_fn(angles), dtype=float)
        r = r * (1.0 + 0.005 * self.rng.standard_normal(n))
        dist_q2 = np.clip(np.round(r * 4000.0), 0, 65535)
        dist_q2[(self.rng.random(n) < self.dropout) | ~np.isfinite(r) | (r > 12.0)] = 0
        quality = np.where(dist_q2 > 0, 47, 0).astype(np.uint8)
        angle_q6 = np.minimum(np.round(angles * 64.0), 23039).astype(np.uint16)
        chunk = bytearray(_rp.encode_samples(angle_q6, dist_q2.astype(np.uint16), quality, start))
        if self._clear_check_bits > 0:
            self._clear_check_bits -= 1
            chunk[1] &= 0xFE
        if self._drop_bytes > 0 and len(chunk) > 3:
            self._drop_bytes -= 1
            del chunk[3]
        self.samples_sent += n
        self._write(bytes(chunk))

    def _tick_express(self, now):
        per = _rp.SAMPLES_PER_CAPSULE
        self._capsule_due += (now - self._last_emit) * self.express_rate / per
        self._last_emit = now
        n = int(self._capsule_due)
        if n <= 0:
            return
        self._capsule_due -= n
        step = 360.0 * self.scan_hz / self.express_rate  # [deg/sample]
        # omega of capsules i and i + 1, quantised as the device sends them
        omega = np.mod(np.round((self._angle + step * per * np.arange(n + 1)) * 64.0), 23040)
        span = np.mod(omega[1:] - omega[:-1], 23040)  # AngleDiff, [deg/64]
        raw = omega[:-1, None] / 64.0 + span[:, None] / 64.0 * np.arange(per)[None, :] / per  # [deg]
        self._angle = float(np.mod(self._angle + step * per * n, 360.0))
        # Each sample's true direction is its raw angle minus the compensation the device reports.
        guess = np.asarray(self.ranges_fn(np.mod(raw, 360.0)), dtype=float)
        dtheta_q3 = np.clip(np.round(express_dtheta_deg(guess) * 8.0), -32, 31).astype(np.int8)
        true_angle = np.mod(raw - dtheta_q3 / 8.0, 360.0)
        r = np.asarray(self.ranges_fn(true_angle.ravel()), dtype=float).reshape(n, per)
        r = r * (1.0 + 0.005 * self.rng.standard_normal((n, per)))
        dist_mm = np.clip(np.round(r * 1000.0), 0, 16383)
        dist_mm[(self.rng.random((n, per)) < self.dropout) | ~np.isfinite(r) | (r > 12.0)] = 0
        start = np.zeros(n, np.uint8)
        start[0] = 1 if self._next_capsule_start else 0
        self._next_capsule_start = False
        chunk = bytearray(_rp.encode_capsules(omega[:-1].astype(np.uint16), start, dist_mm.astype(np.uint16),
                                              dtheta_q3))
        if self._clear_check_bits > 0:
            self._clear_check_bits -= 1
            chunk[40] ^= 0x04  # a distance bit: the capsule's checksum fails
        if self._drop_bytes > 0 and len(chunk) > 3:
            self._drop_bytes -= 1
            del chunk[3]
        self.samples_sent += n * per
        self.capsules_sent += n
        self.revolutions_sent += int(np.count_nonzero(np.diff(np.mod(raw.ravel(), 360.0)) < 0))
        self._write(bytes(chunk))


class ChassisEmulator(PtyDevice):
    """STM32 chassis on a pty: obeys wheel commands, integrates its wheels, reports state.

    It sends WHEEL_STATE at `state_hz`, STATUS at `status_hz`, BATTERY at `battery_hz`, holds
    the wheels at zero when no WHEEL_COMMAND / HEARTBEAT arrived for its watchdog (CONFIG sets it,
    default 300 ms), and during an e-stop (host EStop frame or :meth:`press_estop`). Wheel speeds
    follow the set-points with a per-wheel acceleration limit. `pose` is the ground truth
    integrated with the core's exact arc.
    """

    def __init__(self, link_path=None, track_width=0.42, ticks_per_meter=2000.0, max_wheel_speed=1.0,
                 wheel_accel=3.0, state_hz=50.0, status_hz=10.0, battery_hz=1.0, watchdog_ms=300):
        super().__init__(link_path, name="stm32")
        self.track_width = float(track_width)
        self.ticks_per_meter = float(ticks_per_meter)
        self.max_wheel_speed = float(max_wheel_speed)
        self.wheel_accel = float(wheel_accel)
        self.periods = (1.0 / state_hz, 1.0 / status_hz, 1.0 / battery_hz)
        self.default_watchdog_ms = int(watchdog_ms)
        self.watchdog_ms = int(watchdog_ms)
        self._decoder = _base.FrameDecoder()
        self._t0 = time.monotonic()
        self._last_tick = None
        self._next = [0.0, 0.0, 0.0]
        self._seq = 0
        self.target = [0.0, 0.0]  # [m/s] set-points in force
        self.speed = [0.0, 0.0]  # [m/s] actual wheel speeds
        self._ticks = [0.0, 0.0]
        self.pose = (0.0, 0.0, 0.0)
        self.last_command = None  # (left_mm_s, right_mm_s) of the last WHEEL_COMMAND
        self.commands_received = 0
        self._last_rx = None
        self.host_estop = False
        self.button_estop = False
        self.watchdog_tripped = False
        self.fault_flags_extra = 0
        self.battery = (24100, 1500, 80)
        self.rx_crc_errors = 0
        self._truncate_next = 0
        self._corrupt_next = 0

    # -- faults / inputs -------------------------------------------------------------------
    def press_estop(self, pressed=True):
        """The chassis' own e-stop button."""
        with self._lock:
            self.button_estop = bool(pressed)

    def truncate_next(self, count=1):
        """Cut the next `count` frames short (the rest of each is never sent)."""
        with self._lock:
            self._truncate_next += count

    def corrupt_next(self, count=1):
        """Flip a CRC bit of the next `count` frames."""
        with self._lock:
            self._corrupt_next += count

    # -- behaviour -------------------------------------------------------------------------
    def _on_reappear(self):
        # A replug is a reboot: counters and set-points start over.
        self._decoder = _base.FrameDecoder()
        self.target = [0.0, 0.0]
        self.speed = [0.0, 0.0]
        self._ticks = [0.0, 0.0]
        self._t0 = time.monotonic()
        self._last_rx = None
        self.watchdog_ms = self.default_watchdog_ms
        self.host_estop = False

    @property
    def estop(self):
        return self.host_estop or self.button_estop

    def _on_bytes(self, data):
        for frame in self._decoder.feed(data):
            m = frame.message
            now = time.monotonic()
            if isinstance(m, _base.WheelCommand):
                self.last_command = (m.left_mm_s, m.right_mm_s)
                self.commands_received += 1
                self._last_rx = now
                clip = self.max_wheel_speed
                self.target = [max(-clip, min(clip, m.left_mm_s / 1000.0)),
                               max(-clip, min(clip, m.right_mm_s / 1000.0))]
            elif isinstance(m, _base.Heartbeat):
                self._last_rx = now
            elif isinstance(m, _base.EStop):
                self.host_estop = m.engaged
            elif isinstance(m, _base.Config):
                self.watchdog_ms = m.watchdog_ms or self.default_watchdog_ms
        self.rx_crc_errors = self._decoder.stats.crc_errors

    def _send(self, message):
        frame = bytearray(_base.encode(message, self._seq))
        self._seq = (self._seq + 1) & 0xFF
        if self._corrupt_next > 0:
            self._corrupt_next -= 1
            frame[-1] ^= 0x01
        if self._truncate_next > 0:
            self._truncate_next -= 1
            frame = frame[: len(frame) // 2]
        self._write(bytes(frame))

    def _tick(self, now):
        dt = 0.0 if self._last_tick is None else now - self._last_tick
        self._last_tick = now
        watchdog = self._last_rx is None or (now - self._last_rx) * 1000.0 > self.watchdog_ms
        if watchdog and not self.watchdog_tripped and self._last_rx is not None:
            log.info("stm32 emulator: watchdog tripped, wheels stopped")
        self.watchdog_tripped = watchdog
        goal = [0.0, 0.0] if (watchdog or self.estop) else self.target
        dv = self.wheel_accel * dt
        for i in range(2):
            self.speed[i] += max(-dv, min(dv, goal[i] - self.speed[i]))
            if self.estop:
                self.speed[i] = 0.0  # e-stop brakes at once
            self._ticks[i] += self.speed[i] * dt * self.ticks_per_meter
        if dt > 0.0:
            x, y, yaw = self.pose
            self.pose = _devices.integrate_wheel_travel(x, y, yaw, self.speed[0] * dt, self.speed[1] * dt,
                                                        self.track_width)
        ms = int((now - self._t0) * 1000.0) & 0xFFFFFFFF
        if now >= self._next[0]:
            self._next[0] = now + self.periods[0]
            self._send(_base.WheelState(ms, _wrap32(self._ticks[0]), _wrap32(self._ticks[1]),
                                        _i16(self.speed[0] * 1000.0), _i16(self.speed[1] * 1000.0)))
        if now >= self._next[1]:
            self._next[1] = now + self.periods[1]
            flags = self.fault_flags_extra
            if self.estop:
                flags |= _base.FAULT_ESTOP
            if self.watchdog_tripped:
                flags |= _base.FAULT_WATCHDOG
            self._send(_base.StatusReport(ms, flags, self.rx_crc_errors & 0xFFFF,
                                          self._decoder.stats.frames & 0xFFFF))
        if now >= self._next[2]:
            self._next[2] = now + self.periods[2]
            self._send(_base.Battery(*self.battery))


def _wrap32(x):
    v = int(math.floor(x)) & 0xFFFFFFFF
    return v - (1 << 32) if v >= (1 << 31) else v


def _i16(x):
    return int(max(-32768, min(32767, round(x))))


def main(argv=None):
    """Run the emulators until Ctrl-C: ``python -m orchard_plugins.drivers.emulators``."""
    import argparse

    ap = argparse.ArgumentParser(description="RPLIDAR A1 and STM32 chassis emulators on pseudo-terminals")
    ap.add_argument("--lidar", default="/tmp/orchard_rplidar", help="link path of the lidar ('' = none)")
    ap.add_argument("--chassis", default="/tmp/orchard_stm32", help="link path of the chassis ('' = none)")
    ap.add_argument("--sample-rate", type=float, default=8000.0, help="lidar samples/s")
    ap.add_argument("--scan-hz", type=float, default=8.0, help="lidar revolutions/s")
    ap.add_argument("--duration", type=float, default=0.0, help="stop after this many seconds (0 = never)")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO)
    devices = []
    if args.lidar:
        devices.append(LidarEmulator(args.lidar, sample_rate=args.sample_rate, scan_hz=args.scan_hz).start())
    if args.chassis:
        devices.append(ChassisEmulator(args.chassis).start())
    for d in devices:
        print("%s emulator on %s" % (d.name, d.path), flush=True)
    try:
        end = time.monotonic() + args.duration if args.duration > 0 else None
        while end is None or time.monotonic() < end:
            time.sleep(0.2)
    except KeyboardInterrupt:
        pass
    finally:
        for d in devices:
            d.close()
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main())
